"""Fitting the pressure models from extension-test data (numpy): per model the
least-squares polynomial, R^2, RMSE, the data's pressure range and the residuals;
and the complete calibration that uses them. The controller's models are one_w and
two_w (the other side at 30 kPa, as in the experiments) and theta; the w/o cases are
fitted and reported, as the paper's Fig. 5 shows them, but not used."""
import csv
import math

import numpy as np

from sorx.polynomial import PressureModel, check_leg_models, falls_near

USED = ("one_w", "two_w", "theta")
ALL = ("one_wo", "one_w", "two_wo", "two_w", "theta")


class FitError(ValueError):
    pass


def load(path):
    """{case: (pressures kPa, values)} from an extension-test CSV, checked."""
    try:
        f = open(path, newline="")
    except OSError as e:
        raise FitError("%s: %s" % (path, e.strerror))
    with f:
        r = csv.DictReader(f)
        need = {"case", "measured_kpa", "length_mm", "angle_rad"}
        if not r.fieldnames or not need <= set(r.fieldnames):
            raise FitError("%s: not an extension test's CSV (needs the columns %s)" % (
                path, ", ".join(sorted(need))))
        data = {}
        for n, row in enumerate(r, start=2):
            case = row["case"]
            if case not in ALL:
                raise FitError("%s line %d: unknown case %r (one of %s)" % (
                    path, n, case, ", ".join(ALL)))
            col = "angle_rad" if case == "theta" else "length_mm"
            try:
                p, v = float(row["measured_kpa"]), float(row[col])
            except (TypeError, ValueError):
                raise FitError("%s line %d: %s needs a number in measured_kpa and %s" % (
                    path, n, case, col))
            if not (math.isfinite(p) and math.isfinite(v)):
                raise FitError("%s line %d: %s is not a finite number" % (path, n, case))
            try:
                want = float(row.get("desired_kpa") or "nan")
            except ValueError:
                want = float("nan")
            data.setdefault(case, ([], [], []))
            data[case][0].append(p)
            data[case][1].append(v)
            data[case][2].append(want)
    if not data:
        raise FitError("%s: no measurements" % path)
    return data


def fit_one(name, p, v, degree):
    p, v = np.asarray(p, float), np.asarray(v, float)
    levels = np.unique(np.round(p, 1))
    if len(p) < degree + 2:
        raise FitError("%s: %d measurements cannot fit a degree-%d polynomial (need at "
                       "least %d)" % (name, len(p), degree, degree + 2))
    if len(levels) < degree + 1:
        raise FitError("%s: only %d distinct pressure(s) (%s kPa); a degree-%d fit needs "
                       "%d" % (name, len(levels), ", ".join("%g" % x for x in levels),
                               degree, degree + 1))
    coeffs = np.polyfit(p, v, degree)
    pred = np.polyval(coeffs, p)
    res = v - pred
    ss_tot = float(np.sum((v - v.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss_tot if ss_tot > 0 else float("nan")
    lo, hi = float(p.min()), float(p.max())
    # the controller extends a leg (and bends it) by pressurizing: the fit must rise
    # over the positive pressures it has data for (the core's rule, which every
    # calibration load applies too: sorx.polynomial.check_leg_models)
    if hi > lo:
        at = falls_near(PressureModel(name, [float(c) for c in coeffs], "", lo, hi), 0.0)
        if at is not None:
            raise FitError("%s: the fit falls near %.1f kPa, within [%.1f, %.1f] kPa where "
                           "pressure must lengthen (or bend) the leg; its inverse would be "
                           "ambiguous: measure again or lower the degree"
                           % (name, at, max(lo, 0.0), hi))
    return {"coeffs": [float(c) for c in coeffs], "r2": r2,
            "rmse": float(np.sqrt(np.mean(res ** 2))), "range_kpa": [lo, hi], "n": int(len(p)),
            "residuals": [float(x) for x in res]}


def fit(data, degree=2, theta_degree=1):
    missing = [m for m in USED if m not in data]
    if missing:
        raise FitError("no measurements for %s (the controller needs %s)" % (
            ", ".join(missing), ", ".join(USED)))
    out = {}
    for name in ALL:
        if name not in data:
            continue
        p, v = data[name][0], data[name][1]
        if name == "theta":
            # a bending chamber bends only under pressure (below atmosphere the leg is
            # straight, the angle 0): fit where it responds
            keep = [k for k, x in enumerate(p) if x >= 0.0]
            p, v = [p[k] for k in keep], [v[k] for k in keep]
        out[name] = fit_one(name, p, v, theta_degree if name == "theta" else degree)
    return out


def load_gait_rates(path, phase_s):
    """A gait_rates section from a JSON file (sorx sim gait-rates --out), or from the
    CSV of sorx calibrate gait (measured at phase_s), checked as a calibration checks
    it."""
    import json
    from sorx import calibration
    if str(path).endswith(".csv"):         # sorx calibrate gait's measurements
        from .gait_calibration import load_rows, rates
        try:
            return dict(rates(load_rows(path), phase_s),
                        measured_with="sorx calibrate gait: %s" % path)
        except (OSError, ValueError) as e:
            raise FitError("%s: %s" % (path, getattr(e, "strerror", None) or e))
    try:
        with open(path) as f:
            d = json.load(f)
    except (OSError, ValueError) as e:
        raise FitError("%s: %s" % (path, getattr(e, "strerror", None) or e))
    except RecursionError:
        raise FitError("%s: its JSON nests too deep" % path)
    if isinstance(d, dict) and "gait_rates" in d:
        d = d["gait_rates"]
    try:
        calibration.check_keys(d, calibration.GAIT_RATE_KEYS, "gait_rates")
        calibration.gait_rates(d)
    except calibration.CalibrationError as e:
        raise FitError("%s: %s" % (path, e))
    return d


def calibration_with(base, models, source, gait_rates=None):
    """A complete calibration: `base` (a Calibration) with the fitted models (and a
    gait_rates section, when given), checked by the same code that loads calibrations
    on the board."""
    import copy
    from sorx import calibration
    data = copy.deepcopy(base.data)
    if gait_rates is not None:
        data["gait_rates"] = gait_rates
    for name in USED:
        m = models[name]
        # rounded inward: the calibration claims no pressure beyond the data (a value
        # already on the 0.01 grid stays: 32.3 * 100 is 3229.9999999999995 in floats)
        rng = [math.ceil(round(m["range_kpa"][0] * 100, 6)) / 100.0,
               math.floor(round(m["range_kpa"][1] * 100, 6)) / 100.0]
        data["models"][name].update(coeffs=[round(c, 6) for c in m["coeffs"]],
                                    range_kpa=rng)
        data["models"][name]["doc"] = ("%s; fitted: R^2 %.4f, RMSE %.3f, n %d" % (
            data["models"][name].get("doc", name).split("; fitted")[0], m["r2"], m["rmse"],
            m["n"]))
    data["source"] = source
    try:
        calibration.check_keys(data)
        check_leg_models(calibration.Calibration(data).models)
    except (calibration.CalibrationError, ValueError) as e:
        raise FitError("the fitted calibration does not check: %s" % e)
    return data


def means(p, v, desired):
    """(mean measured pressure, mean, std) per step (its desired pressure)."""
    groups = {}
    for x, y, d in zip(p, v, desired):
        groups.setdefault(d if d == d else round(x), []).append((x, y))
    out = []
    for k in sorted(groups):
        xs = [a for a, _ in groups[k]]
        ys = [b for _, b in groups[k]]
        out.append((sum(xs) / len(xs), float(np.mean(ys)), float(np.std(ys))))
    return out
