"""`sorx model ...`: the static models, evaluated on the desktop with the core's own code."""
import json
import math

import click

from ..number_types import FINITE

from sorx import pose
from sorx.polynomial import UnreachableError


@click.group()
def model():
    """The static geometric and pressure models (no robot needed)."""


@model.command("pose")
@click.option("--height", "height_mm", type=FINITE, required=True, help="Body height, mm.")
@click.option("--roll", "roll_rad", type=FINITE, default=0.0, show_default=True,
              help="Body roll, rad (REP-103: + when the left side is higher).")
@click.option("--tripod", type=click.Choice(["A", "B"]), default="A", show_default=True,
              help="Stance tripod: A = legs 1,3,5; B = legs 2,4,6.")
@click.option("--roll-model", type=click.Choice(list(pose.ROLL_MODELS)), default=pose.PUBLISHED,
              show_default=True, help="published: the paper's eq. 2; exact: the plane through the feet.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
@click.pass_obj
def pose_cmd(obj, height_mm, roll_rad, tripod, roll_model, as_json):
    """Leg lengths and the eight channels' setpoints for a body pose.

    The stance tripod's extension channels get the inverse of their side's fit; the
    others rest depressurized. An unreachable pose is refused (exit code 1).

    \b
    Example: sorx model pose --height 125 --roll 0.05 --tripod B
    """
    for name, v in (("--height", height_mm), ("--roll", roll_rad)):
        if not math.isfinite(v):
            raise click.BadParameter("must be a finite number", param_hint=name)
    try:
        ff = pose.feedforward(obj.cal, height_mm, roll_rad, tripod, roll_model)
    except UnreachableError as e:
        raise click.ClickException(str(e))
    out = {
        "tripod": tripod,
        "height_mm": height_mm,
        "roll_rad": roll_rad,
        "roll_model": roll_model,
        "leg_lengths_mm": {str(k): round(v, 3) for k, v in sorted(ff["leg_lengths_mm"].items())},
        "channels": {str(ch): {"mode": m, "desired_kpa": round(kpa, 3)}
                     for ch, (m, kpa) in sorted(ff["channels"].items())},
    }
    if as_json:
        click.echo(json.dumps(out, indent=2))
        return
    click.echo("tripod %s  height %.1f mm  roll %.3f rad (%s)" % (tripod, height_mm, roll_rad, roll_model))
    click.echo("leg lengths L_i (mm): " + "  ".join(
        "%s: %.2f" % (k, v) for k, v in out["leg_lengths_mm"].items()))
    click.echo("ch  mode          desired kPa")
    for ch, c in out["channels"].items():
        click.echo("%-3s %-13s %8.2f" % (ch, c["mode"], c["desired_kpa"]))


@model.command("fit")
@click.argument("data_csv", type=click.Path(dir_okay=False))
@click.option("--degree", type=click.IntRange(1, 4), default=2, show_default=True,
              help="Degree of the extension-length polynomials (the paper: 2).")
@click.option("--theta-degree", type=click.IntRange(1, 4), default=1, show_default=True,
              help="Degree of the bending-angle polynomial (the paper: 1).")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Write the complete calibration (--calibration's, or the shipped one, "
                   "with the fitted models), checked as the board checks it.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False), default=None,
              help="The paper's Fig. 5: mean +/- 1 std per step, and the fits.")
@click.option("--gait-rates", "rates_path", type=click.Path(dir_okay=False), default=None,
              help="A gait_rates section (JSON, from `sorx sim gait-rates --out` or `sorx "
                   "calibrate gait`) to write into --out: the trackers' gait model.")
@click.option("--json", "as_json", is_flag=True, help="Print the fit as JSON.")
@click.pass_obj
def fit_cmd(obj, data_csv, degree, theta_degree, out_path, plot_path, as_json,
            rates_path=None):
    """Fit the pressure models to DATA_CSV (from `sorx sim extension-test` or `sorx
    calibrate extension`): coefficients, R^2, RMSE and valid range (the pressures
    measured) per model, and the body heights the robot reaches and walks at, with
    the current calibration (--calibration's, or the shipped one) and with the fit.

    \b
    Example: sorx model fit ext.csv --out my_cal.json --plot fit.png
    """
    from ..options import check_out_file
    from ..fit import FitError, calibration_with, fit, load
    check_out_file(out_path, "--out")
    check_out_file(plot_path, "--plot")
    rates = None
    if rates_path is not None:
        if out_path is None:
            raise click.UsageError("--gait-rates goes into the calibration --out writes: "
                                   "give --out too")
        from ..fit import load_gait_rates
        try:
            rates = load_gait_rates(rates_path, obj.cal.phase_s)
        except FitError as e:
            raise click.ClickException(str(e))
    from sorx import calibration
    from ..options import height_ranges_mm
    try:
        data = load(data_csv)
        models = fit(data, degree, theta_degree)
    except FitError as e:
        raise click.ClickException(str(e))
    try:
        cal_data = calibration_with(obj.cal, models, "fitted by sorx model fit from %s"
                                    % data_csv, gait_rates=rates)
        after = height_ranges_mm(calibration.Calibration(cal_data))
    except FitError as e:
        if out_path:
            raise click.ClickException(str(e))
        cal_data, after = None, None    # reported; only --out needs a calibration
    before = height_ranges_mm(obj.cal)
    if out_path:
        with open(out_path, "w") as f:
            json.dump(cal_data, f, indent=1, sort_keys=True)
    if plot_path:
        from .. import plots
        from ..provenance import provenance
        plots.model_fit(plot_path, data, models, plots.provenance_note(
            provenance(obj.cal, obj.calibration_path), data=data_csv, degree=degree))
    report = {"models": {k: {kk: v[kk] for kk in ("coeffs", "r2", "rmse", "range_kpa", "n",
                                                  "residuals")}
                         for k, v in models.items()},
              "used": ["one_w", "two_w", "theta"], "out": out_path, "plot": plot_path,
              "heights_mm": {k: None if r is None else
                             {"reachable": [round(x, 2) for x in r[0]],
                              "walkable": [round(x, 2) for x in r[1]]}
                             for k, r in (("before", before), ("after", after))}}
    if as_json:
        click.echo(json.dumps(report, indent=1))
        return
    click.echo("model   coefficients (highest power first)          R^2     RMSE     range kPa"
               "       n")
    for k, m in models.items():
        click.echo("%-7s %-43s %.4f  %-8s [%g, %g]  %d%s" % (
            k, " ".join("%.5g" % c for c in m["coeffs"]), m["r2"],
            "%.3f" % m["rmse"], m["range_kpa"][0], m["range_kpa"][1], m["n"],
            "" if k in ("one_w", "two_w", "theta") else "  (reported, not used)"))
    if after is None:
        click.echo("heights: the fitted models make no calibration (--out would refuse "
                   "them)")
    else:
        for i, what, why in ((0, "reachable", "roll 0, both tripods"),
                             (1, "walkable ", "reachable and within gait.walkable_mm")):
            click.echo("%s heights: [%.1f, %.1f] -> fitted [%.1f, %.1f] mm (%s)" % (
                what, before[i][0], before[i][1], after[i][0], after[i][1], why))
    if out_path:
        click.echo("calibration: %s (use it with --calibration, or sorx deploy "
                   "--calibration)" % out_path)
    if plot_path:
        click.echo("plot: %s" % plot_path)
