"""`sorx reproduce`: every experiment of the paper on the twin, with both trackers over
N seeds in parallel processes, as the paper's Table IV side by side with the twin's
figures, and the paper's figures drawn from the twin's runs."""
import os
from multiprocessing import get_context

import numpy as np

from sorx.sim2d import closed_loop, experiments

PAPER = {
    "step_response_kpa": {"mean": -0.737, "std": 11.198},
    "position_height_mm": {"mean": -0.263, "std": 4.910},
    "position_roll_rad": {"mean": 0.006, "std": 0.073},
    "line_d1_m": {"mean": 0.029, "std": 0.019},
    "curve_d2_m": {"mean": 0.045, "std": 0.020},
    "varheight_d3_m": {"mean": 0.024, "std": 0.020},
    "varheight_h2_mm": {"mean": -1.474, "std": 2.245},
}
TRACKING = (("line", 0.0), ("line", 15.0), ("line", -15.0), ("arc", 0.0), ("varheight", 0.0))
DEFAULT_TRACKERS = ("corridor", "horizon")


# which rows the twin's parameters were fitted on (tools/fit_twin.py); the rest of
# Table IV is what the fitted twin predicts
FITTED = ("step_response_kpa", "line_d1_m", "position_height_mm")
# a profile fitted on other rows says so (sim2d/params.py's FITTED_ROWS)


def fitted_rows(profile=None):
    """The Table IV rows the named twin (None: the default) was fitted on."""
    from sorx.sim2d import params as _params
    return _params.FITTED_ROWS.get(profile, FITTED)
# a Table IV row is reproduced when its mean (sign included) and its std are each
# within this factor of the paper's
GOAL_RATIO = 1.3
# the paper's walking speed and turn per cycle (Sec. V-A), the twin's within 5 % / 1 deg
GAITS = ("walk", "left")
PAPER_GAIT = {"walk": ("walking speed (mm/s)", 24.5, "speed_mm_s"),
              "left": ("turn per cycle (deg)", 10.0, "heading_change_per_cycle_deg")}
GAIT_CYCLES = 4


def jobs(trials, trackers=DEFAULT_TRACKERS, calibration_path=None, profile=None):
    out = []
    tail = (profile,) if profile else ()      # (kind, heading, tracker, seed, cal[, profile])
    for seed in range(trials):
        out.append(("step_response", None, None, seed, calibration_path) + tail)
        out.append(("position", None, None, seed, calibration_path) + tail)
        for g in GAITS:
            out.append((g, None, None, seed, calibration_path) + tail)
        for sc, h in TRACKING:
            for tr in trackers:
                out.append((sc, h, tr, seed, calibration_path) + tail)
    return out


def run_job(job):
    kind, heading, tracker, seed, calibration_path = job[:5]
    profile = job[5] if len(job) > 5 else None
    from sorx import calibration
    from sorx.sim2d import params as _params
    cal = calibration.load(calibration_path)
    params = _params.profile(profile) if profile else None
    if kind == "step_response":
        r, d = experiments.step_response(seed=seed, cal=cal, params=params)
        err = [m - w for m, w in zip(d["measured"], d["desired"])]
        # every sample pooled: a sub-grid lines up with the step grid and over-weights
        # each step's first tick (it gave 5.34 kPa std against 5.01 over every sample)
        return {"kind": kind, "seed": seed, "report": r, "samples": err,
                "plot": {k: v[::5] for k, v in d.items()} if seed == 0 else None}
    if kind in GAITS:               # one cycle to settle, then GAIT_CYCLES measured
        from sorx.sim2d.twin import Twin
        tw = Twin(seed=seed, cal=cal, params=params)
        experiments.gait_run(kind, 1, twin=tw)
        r, _ = experiments.gait_run(kind, GAIT_CYCLES, twin=tw)
        return {"kind": kind, "seed": seed, "report": r,
                "samples": [r[PAPER_GAIT[kind][2]]]}
    if kind == "position":
        r, d = experiments.position_control(seed=seed, cal=cal, params=params)
        th, wh, gh = d["height"]
        tr_, wr, ex, gr = d["roll"]
        return {"kind": kind, "seed": seed, "report": r,
                "samples": {"height": [g - w for g, w in zip(gh, wh)],
                            "roll": [g - e for g, e in zip(gr, ex)]}}
    # the paper's stop rule (crossing the end line), as its experiments stopped
    r = closed_loop.run(kind, tracker=tracker, seed=seed, start_heading_deg=heading, cal=cal,
                        tracker_options={"end_rule": "paper"}, params=params)
    trace = r.pop("_trace")
    peaks = r.pop("_peaks", None)
    return {"kind": "tracking", "seed": seed, "report": r,
            "samples": [abs(e[1]) for e in trace["e"]],
            "peaks": peaks, "trace": trace}


def run_all(trials, n_jobs=1, trackers=DEFAULT_TRACKERS, progress=None,
            calibration_path=None, into=None, profile=None):
    """Every run, sorted; each finished run is appended to `into` as it finishes, so
    that a caller interrupted (Ctrl-C) keeps what was done. `profile`: a named twin
    (sim2d/params.py PROFILES) instead of the default one."""
    todo = jobs(trials, trackers, calibration_path, profile)
    results = into if into is not None else []
    if n_jobs <= 1:
        for j in todo:
            results.append(run_job(j))
            if progress:
                progress(1)
    else:
        with get_context("spawn").Pool(n_jobs) as pool:
            for res in pool.imap_unordered(run_job, todo):
                results.append(res)
                if progress:
                    progress(1)
    results.sort(key=lambda r: (r["kind"], r["report"].get("scenario", ""),
                                r["report"].get("tracker", ""),
                                r["report"].get("start_heading_deg", 0), r["seed"]))
    return results


def _stats(xs):
    if not xs:
        return {"mean": None, "std": None, "n": 0}
    a = np.asarray(xs, dtype=float)
    return {"mean": float(a.mean()), "std": float(a.std()), "n": int(a.size)}


def summarize(results, trackers=DEFAULT_TRACKERS):
    """Pooled over every sample of every run, as the paper pools its trials."""
    s = {"step_response_kpa": _stats([x for r in results if r["kind"] == "step_response"
                                       for x in r["samples"]]),
         "position_height_mm": _stats([x for r in results if r["kind"] == "position"
                                        for x in r["samples"]["height"]]),
         "position_roll_rad": _stats([x for r in results if r["kind"] == "position"
                                       for x in r["samples"]["roll"]])}
    for g in GAITS:
        s[g] = _stats([x for r in results if r["kind"] == g for x in r["samples"]])
    groups = {"line_d1_m": "line", "curve_d2_m": "arc", "varheight_d3_m": "varheight"}
    for tr in trackers:
        runs = [r for r in results if r["kind"] == "tracking" and r["report"]["tracker"] == tr]
        for key, sc in groups.items():
            sel = [r for r in runs if r["report"]["scenario"] == sc]
            st = _stats([x for r in sel for x in r["samples"]])
            prog = sum(r["report"]["progress_m"] for r in sel)
            st["switches_per_m"] = sum(r["report"]["gait_switches"] for r in sel) / max(prog, 1e-9)
            st["reached_end"] = "%d/%d" % (sum(r["report"]["reached_end"] for r in sel), len(sel))
            st["in_corridor"] = _stats([r["report"]["in_corridor_fraction"] for r in sel])["mean"]
            s["%s:%s" % (key, tr)] = st
        peaks = [(z - d) * 1000.0 for r in runs if r["report"]["scenario"] == "varheight"
                 for _, z, d in (r["peaks"] or [])]
        s["varheight_h2_mm:%s" % tr] = _stats(peaks)
    return s


def _fmt(st, digits=3):
    if not st or st.get("mean") is None:
        return "-"
    return "%.*f +/- %.*f" % (digits, st["mean"], digits, st["std"])


def ratios(twin, paper):
    """(mean ratio, std ratio) twin / paper; a mean of the other sign gives a negative
    ratio."""
    if not twin or twin.get("mean") is None:
        return None, None
    return twin["mean"] / paper["mean"], twin["std"] / paper["std"]


def within(ratio):
    return ratio is not None and 1.0 / GOAL_RATIO <= ratio <= GOAL_RATIO


def _ratio(twin, paper):
    m, s = ratios(twin, paper)
    if m is None:
        return "-"
    ok = "ok" if within(m) and within(s) else "off"
    return "%.2fx, %.2fx %s" % (m, s, ok)


TABLE_ROWS = (("step_response_kpa", "step response p (kPa)"),
              ("position_height_mm", "position height h1 (mm)"),
              ("position_roll_rad", "position roll phi (rad)"),
              ("line_d1_m", "line d1 (m)"), ("curve_d2_m", "curve d2 (m)"),
              ("varheight_d3_m", "var-height d3 (m)"),
              ("varheight_h2_mm", "var-height peak h2 (mm)"))
# Table IV's rows that depend on the tracker (the others are the same for each)
PER_TRACKER = ("line_d1_m", "curve_d2_m", "varheight_d3_m", "varheight_h2_mm")


def twin_stats(summary, key, tracker="corridor"):
    return summary["%s:%s" % (key, tracker)] if key in PER_TRACKER else summary[key]


def table(summary, trackers=DEFAULT_TRACKERS, fitted=FITTED):
    """Table IV beside the twin's figures; the ratio column is the twin's mean and std
    over the paper's for the paper's own tracker (corridor), 'ok' when both are within
    GOAL_RATIO; each row says whether the twin was fitted on it or predicts it."""
    rows = [("quantity", "paper (real robot)") + tuple("twin, %s" % t for t in trackers) +
            ("ratio (corridor)", "row")]
    for key, name in TABLE_ROWS:
        cells = tuple(_fmt(twin_stats(summary, key, t)) for t in trackers)
        rows.append((name, _fmt(PAPER[key])) + cells +
                    (_ratio(twin_stats(summary, key), PAPER[key]),
                     "fitted" if key in fitted else "predicted"))
    for g in GAITS:
        name, target, _ = PAPER_GAIT[g]
        st = summary.get(g)
        if st and st["mean"] is not None:
            off = st["mean"] / target - 1.0 if g == "walk" else st["mean"] - target
            ok = abs(off) <= (0.05 if g == "walk" else 1.0)
            cell = "%.3f +/- %.3f" % (st["mean"], st["std"])
            gap = ("%+.1f %%" % (100 * off) if g == "walk" else "%+.2f deg" % off) + \
                (" ok" if ok else " off")
        else:
            cell, gap = "-", "-"
        rows.append((name, "%.1f" % target, cell) + ("",) * (len(trackers) - 1) +
                    (gap, "fitted"))
    for key, name in (("line_d1_m", "line"), ("curve_d2_m", "curve"),
                      ("varheight_d3_m", "var-height")):
        rows.append(("  %s: switches/m, ends" % name, "-") + tuple(
            "%.2f, %s" % (summary["%s:%s" % (key, t)]["switches_per_m"],
                          summary["%s:%s" % (key, t)]["reached_end"]) for t in trackers) +
                    ("", ""))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def comparison(summary, base="corridor", better="horizon"):
    out = []
    for key, name in (("line_d1_m", "line"), ("curve_d2_m", "curve")):
        a, b = summary["%s:%s" % (key, base)], summary["%s:%s" % (key, better)]
        if a["mean"] and b["mean"] is not None:
            out.append("%s: %s mean |e| %.4f m vs %s %.4f m (%+.0f %%); switches/m %.2f vs %.2f"
                       % (name, better, b["mean"], base, a["mean"],
                          100.0 * (b["mean"] - a["mean"]) / a["mean"],
                          b["switches_per_m"], a["switches_per_m"]))
    return out


def figures(results, out_dir, trackers=DEFAULT_TRACKERS, cal_info=None, fitted=FITTED):
    """The paper's figures from every seed: PNG (300 dpi), PDF and SVG each."""
    from . import plots
    os.makedirs(out_dir, exist_ok=True)
    written = []
    track = [r for r in results if r["kind"] == "tracking" and r["trace"] is not None]
    seeds = sorted({r["seed"] for r in track})
    note = plots.provenance_note(cal_info, seeds="%d-%d" % (seeds[0], seeds[-1])
                                 if len(seeds) > 1 else (seeds[0] if seeds else None),
                                 trackers=" and ".join(trackers),
                                 end_rule="the paper's (crossing the end line)")
    for sc in ("line", "arc"):
        runs = [r for r in track if r["report"]["scenario"] == sc]
        path = os.path.join(out_dir, "tracking_%s.png" % sc)
        written += plots.tracking(path, sc, runs, trackers, note)
    runs = [r for r in track if r["report"]["scenario"] == "varheight"]
    path = os.path.join(out_dir, "varheight.png")
    written += plots.varheight(path, runs, trackers, note)
    written += row_figures(results, out_dir, note, fitted)
    sr = [r for r in results if r["kind"] == "step_response" and r["plot"] is not None]
    if sr:
        path = os.path.join(out_dir, "step_response.png")
        plots.step_response(path, sr[0]["report"], sr[0]["plot"])
        written.append(path)
    return written


def per_seed(results, key, tracker="corridor"):
    """Each seed's (mean, std) of a Table IV row: the spread a figure shows."""
    seeds = sorted({r["seed"] for r in results})
    out = []
    for seed in seeds:
        rs = [r for r in results if r["seed"] == seed]
        if key == "step_response_kpa":
            xs = [x for r in rs if r["kind"] == "step_response" for x in r["samples"]]
        elif key in ("position_height_mm", "position_roll_rad"):
            part = "height" if key == "position_height_mm" else "roll"
            xs = [x for r in rs if r["kind"] == "position" for x in r["samples"][part]]
        else:
            sc = {"line_d1_m": "line", "curve_d2_m": "arc", "varheight_d3_m": "varheight",
                  "varheight_h2_mm": "varheight"}[key]
            sel = [r for r in rs if r["kind"] == "tracking" and r["report"]["tracker"] ==
                   tracker and r["report"]["scenario"] == sc]
            if key == "varheight_h2_mm":
                xs = [(z - d) * 1000.0 for r in sel for _, z, d in (r["peaks"] or [])]
            else:
                xs = [x for r in sel for x in r["samples"]]
        st = _stats(xs)
        if st["mean"] is not None:
            out.append((seed, st["mean"], st["std"]))
    return out


def row_figures(results, out_dir, note="", fitted=FITTED):
    """One PNG per Table IV row: the twin's mean +/- std per seed (the paper's
    corridor tracker) against the paper's mean +/- std."""
    from matplotlib.figure import Figure
    written = []
    summary = summarize(results)
    for key, name in TABLE_ROWS:
        rows = per_seed(results, key)
        if not rows:
            continue
        fig = Figure(figsize=(5.5, 3.2))
        ax = fig.subplots()
        p = PAPER[key]
        ax.axhspan(p["mean"] - p["std"], p["mean"] + p["std"], color="0.85",
                   label="paper: mean +/- std")
        ax.axhline(p["mean"], color="k", lw=1)
        ax.errorbar([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows],
                    fmt="o", color="tab:red", capsize=3, label="twin, each seed")
        tw = twin_stats(summary, key)
        x = max(r[0] for r in rows) + 1.2
        ax.errorbar([x], [tw["mean"]], [tw["std"]], fmt="s", color="tab:purple",
                    capsize=4, label="twin, pooled")
        m, s = ratios(tw, p)
        ax.set_title("%s: %s (mean %.2fx, std %.2fx)"
                     % (name, "fitted" if key in fitted else "predicted", m, s), fontsize=9)
        ax.set_xticks([r[0] for r in rows] + [x])
        ax.set_xticklabels([str(r[0]) for r in rows] + ["pooled"])
        ax.set_xlabel("seed")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        if note:
            fig.text(0.01, 0.01, note, fontsize=5, color="0.4")
        fig.tight_layout()
        path = os.path.join(out_dir, "table_iv_%s.png" % key)
        fig.savefig(path, dpi=110)
        written.append(path)
    return written
