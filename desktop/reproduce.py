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


def jobs(trials, trackers=DEFAULT_TRACKERS, calibration_path=None):
    out = []
    for seed in range(trials):
        out.append(("step_response", None, None, seed, calibration_path))
        out.append(("position", None, None, seed, calibration_path))
        for sc, h in TRACKING:
            for tr in trackers:
                out.append((sc, h, tr, seed, calibration_path))
    return out


def run_job(job):
    kind, heading, tracker, seed, calibration_path = job
    from sorx import calibration
    cal = calibration.load(calibration_path)
    if kind == "step_response":
        r, d = experiments.step_response(seed=seed, cal=cal)
        err = [m - w for m, w in zip(d["measured"], d["desired"])]
        # every sample pooled: a sub-grid lines up with the step grid and over-weights
        # each step's first tick (it gave 5.34 kPa std against 5.01 over every sample)
        return {"kind": kind, "seed": seed, "report": r, "samples": err,
                "plot": {k: v[::5] for k, v in d.items()} if seed == 0 else None}
    if kind == "position":
        r, d = experiments.position_control(seed=seed, cal=cal)
        th, wh, gh = d["height"]
        tr_, wr, ex, gr = d["roll"]
        return {"kind": kind, "seed": seed, "report": r,
                "samples": {"height": [g - w for g, w in zip(gh, wh)],
                            "roll": [g - e for g, e in zip(gr, ex)]}}
    # the paper's stop rule (crossing the end line), as its experiments stopped
    r = closed_loop.run(kind, tracker=tracker, seed=seed, start_heading_deg=heading, cal=cal,
                        tracker_options={"end_rule": "paper"})
    trace = r.pop("_trace")
    peaks = r.pop("_peaks", None)
    return {"kind": "tracking", "seed": seed, "report": r,
            "samples": [abs(e[1]) for e in trace["e"]],
            "peaks": peaks, "trace": trace}


def run_all(trials, n_jobs=1, trackers=DEFAULT_TRACKERS, progress=None,
            calibration_path=None, into=None):
    """Every run, sorted; each finished run is appended to `into` as it finishes, so
    that a caller interrupted (Ctrl-C) keeps what was done."""
    todo = jobs(trials, trackers, calibration_path)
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


def table(summary, trackers=DEFAULT_TRACKERS):
    rows = [("quantity", "paper (real robot)") + tuple("twin, %s" % t for t in trackers)]
    one = lambda k: (_fmt(summary[k]),) * len(trackers)  # noqa: E731 (tracker-independent)
    rows.append(("step response p (kPa)", _fmt(PAPER["step_response_kpa"])) +
                one("step_response_kpa"))
    rows.append(("position height h1 (mm)", _fmt(PAPER["position_height_mm"])) +
                one("position_height_mm"))
    rows.append(("position roll phi (rad)", _fmt(PAPER["position_roll_rad"])) +
                one("position_roll_rad"))
    for key, name in (("line_d1_m", "line d1 (m)"), ("curve_d2_m", "curve d2 (m)"),
                      ("varheight_d3_m", "var-height d3 (m)"),
                      ("varheight_h2_mm", "var-height peak h2 (mm)")):
        rows.append((name, _fmt(PAPER[key])) +
                    tuple(_fmt(summary["%s:%s" % (key, t)]) for t in trackers))
    for key, name in (("line_d1_m", "line"), ("curve_d2_m", "curve"),
                      ("varheight_d3_m", "var-height")):
        rows.append(("  %s: switches/m, ends" % name, "-") + tuple(
            "%.2f, %s" % (summary["%s:%s" % (key, t)]["switches_per_m"],
                          summary["%s:%s" % (key, t)]["reached_end"]) for t in trackers))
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


def figures(results, out_dir, trackers=DEFAULT_TRACKERS, cal_info=None):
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
    sr = [r for r in results if r["kind"] == "step_response" and r["plot"] is not None]
    if sr:
        path = os.path.join(out_dir, "step_response.png")
        plots.step_response(path, sr[0]["report"], sr[0]["plot"])
        written.append(path)
    return written
