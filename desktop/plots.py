"""PNG figures a person can read: axes with units, legends, titles. Figures are made
with matplotlib's object API (no pyplot), so importing this module leaves the user's
backend and pyplot state as they were."""
from matplotlib.figure import Figure

from sorx.sim2d import draw


def _subplots(*args, **kw):
    fig = Figure(figsize=kw.pop("figsize", None))
    return fig, fig.subplots(*args, **kw)


def _save(fig, path, note=None, formats=None):
    """Write the figure; `note` (what produced it: seed, tracker, calibration) goes
    in small print at the bottom; `formats` adds copies beside a PNG (e.g. pdf, svg)."""
    if note:
        fig.text(0.01, 0.005, note, fontsize=6, color="0.35", ha="left", va="bottom")
        fig.tight_layout(rect=(0, 0.025, 1, 1))
    else:
        fig.tight_layout()
    fig.savefig(path, dpi=300 if formats else 120)
    out = [path]
    import os
    stem, ext = os.path.splitext(path)
    for f in formats or ():
        if "." + f != ext.lower():
            fig.savefig(stem + "." + f)
            out.append(stem + "." + f)
    return out


def provenance_note(cal_info, **what):
    """'seed 0 | tracker horizon | calibration PATH (sha ...) | sorx X' for a figure."""
    parts = ["%s %s" % (k.replace("_", " "), v) for k, v in what.items() if v is not None]
    if cal_info:
        c = cal_info["calibration"]
        parts.append("calibration %s (sha256 %s)" % (c["path"], c["sha256_16"]))
        parts.append("sorx %s" % cal_info["sorx_version"])
    return " | ".join(parts)


def gait(path, report, data, cal):
    fig, ax = _subplots(figsize=(7, 5))
    p = data["path"]
    ax.plot([q[1] for q in p], [q[2] for q in p], color="k", lw=1, label="body centre")
    draw.snapshots(ax, cal, data["snapshots"])
    ax.plot([], [], "o", color="tab:blue", label="foot in stance")
    ax.plot([], [], "o", color="tab:blue", markerfacecolor="white", label="foot lifted")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("%s, %d cycles: %.1f mm/s, heading %+.1f deg" % (
        report["gait"], report["cycles"], report["speed_mm_s"], report["heading_change_deg"]))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    _save(fig, path)


def step_response(path, report, data):
    fig, ax = _subplots(figsize=(9, 4))
    t, modes = data["t"], data["modes"]
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or modes[i] != modes[start]:
            if modes[start] == 1:
                ax.axvspan(t[start], t[i - 1], color="0.85", lw=0)
            start = i
    ax.plot(t, data["desired"], color="k", lw=1.5, label="desired")
    ax.plot(t, data["measured"], color="tab:red", lw=1, label="measured")
    ax.axvspan(0, 0, color="0.85", label="mode: pressurize (white: depressurize)")
    e, s = report["error_kpa"], report["steady_error_kpa"]
    ax.set_title("Channel %d step response: error %.2f +/- %.2f kPa (steady %.2f +/- %.2f; "
                 "paper -0.737 +/- 11.198)" % (report["channel"], e["mean"], e["std"],
                                               s["mean"], s["std"]), fontsize=9)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("gauge pressure (kPa)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=8)
    _save(fig, path)


TURN_COLOURS = {"left": "tab:green", "right": "tab:blue"}


def _path_and_corridor(ax, path, corridor_m):
    import math
    n = 200
    pts = [path.at(path.length * i / n) for i in range(n + 1)]
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "k-", lw=1.5, label="desired path")
    for sign in (1, -1):
        ax.plot([p[0] - sign * corridor_m * math.sin(p[2]) for p in pts],
                [p[1] + sign * corridor_m * math.cos(p[2]) for p in pts],
                "k--", lw=0.8, label="corridor" if sign == 1 else None)


def _track(ax, xy, label, colour):
    """The measured centre in the run's own colour, on top of a faint halo where a
    turn was commanded (so every trial's colour stays visible under the markers)."""
    ax.plot([p[1] for p in xy], [p[2] for p in xy], "-", color=colour, lw=0.9, alpha=0.95,
            label=label, zorder=3)
    for gait, c in TURN_COLOURS.items():
        pts = [p for p in xy if p[3] == gait]
        if pts:
            ax.plot([p[1] for p in pts], [p[2] for p in pts], "o", ms=3.2, color=c,
                    alpha=0.35, mew=0, zorder=2)


def _error_panel(ax, runs, colours, labels):
    """The paper's metric: cross-track error against the distance along the path."""
    for r, c, lab in zip(runs, colours, labels):
        e = r["trace"]["e"]
        ax.plot([p[2] for p in e], [p[1] for p in e], "-", color=c, lw=0.8, label=lab)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("distance along the path (m)")
    ax.set_ylabel("cross-track error e (m, + left)")
    ax.grid(True, alpha=0.3)


def _xy_axes(ax, fontsize):
    """Metres on equal axes, and legend entries for the turn commands."""
    for gait, c in TURN_COLOURS.items():
        ax.plot([], [], ".", color=c, label="%s turn commanded" % gait)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=fontsize)


PALETTE = ["tab:red", "tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive",
           "tab:cyan", "tab:gray", "gold"]


def tracking(path_png, scenario, runs, trackers, note=None):
    """Every run (seed and start heading in the legend) of each tracker on the path,
    above its cross-track error against the distance along the path; PNG at 300
    dpi, with PDF and SVG beside it."""
    from sorx import scenarios
    from sorx.trackers import CORRIDOR_M
    path = scenarios.SCENARIOS[scenario]()
    fig, axes = _subplots(2, len(trackers), figsize=(5.4 * len(trackers), 9.5),
                          squeeze=False, gridspec_kw={"height_ratios": [2.2, 1]})
    for col, tr in enumerate(trackers):
        ax, ax_e = axes[0][col], axes[1][col]
        _path_and_corridor(ax, path, runs[0]["report"]["corridor_m"] if runs else CORRIDOR_M)
        sel = sorted((r for r in runs if r["report"]["tracker"] == tr),
                     key=lambda r: (r["report"]["start_heading_deg"], r["seed"]))
        colours = [PALETTE[k % len(PALETTE)] for k in range(len(sel))]
        labels = []
        for r, c in zip(sel, colours):
            rep = r["report"]
            lab = "seed %d, start %+.0f deg: |e| %.3f m" % (
                r["seed"], rep["start_heading_deg"], rep["cross_track_m"]["mean_abs"])
            labels.append(lab)
            _track(ax, r["trace"]["xy"], lab, c)
        ax.set_title("%s tracker, %s" % (tr, scenario))
        _xy_axes(ax, fontsize=6)
        _error_panel(ax_e, sel, colours, labels)
        ax_e.set_title("cross-track error, %s tracker" % tr, fontsize=9)
    return _save(fig, path_png, note, formats=("pdf", "svg"))


def varheight(path_png, runs, trackers, note=None):
    fig, ax = _subplots(figsize=(8, 4))
    styles = {"corridor": "tab:red", "horizon": "tab:purple"}
    drew_desired = False
    for r in runs:
        tr = r["report"]["tracker"]
        z = r["trace"]["z"]
        e = r["trace"]["e"]
        xy = r["trace"]["xy"]
        if not xy:
            continue
        # distance along the path against time, from the decisions
        ts = [p[0] for p in e]
        ss = [p[2] for p in e]

        def s_at(t):
            j = 0
            while j + 1 < len(ts) and ts[j + 1] <= t:
                j += 1
            return ss[j]
        ax.plot([s_at(t) for t, _ in z], [v * 1000 for _, v in z], lw=0.7,
                ls="--" if tr == "corridor" else "-", alpha=0.85,
                color=styles.get(tr, "tab:gray"),
                label="measured, %s, seed %d" % (tr, r["seed"]))
        if not drew_desired:
            ax.plot(ss, [p[3] * 1000 for p in e], "k-", lw=1.5, label="desired maximal height")
            drew_desired = True
        peaks = r.get("peaks") or []
        ax.plot([s_at(t) for t, _, _ in peaks], [z_ * 1000 for _, z_, _ in peaks], "v",
                ms=4, color=styles.get(tr, "tab:gray"))
    ax.set_xlabel("distance along the path (m)")
    ax.set_ylabel("body height (mm)")
    ax.set_title("Variable-height trajectory: height of the centre (triangles: local maxima)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=7)
    return _save(fig, path_png, note, formats=("pdf", "svg"))


def _height_panel(ax, report, trace, peaks):
    """Measured height (mocap z) and the desired height, against the distance along
    the path, with the local maxima h2 is computed from."""
    e = trace["e"]
    ts = [p[0] for p in e]
    ss = [p[2] for p in e]
    import bisect

    def s_at(t):
        j = max(0, bisect.bisect_right(ts, t) - 1)
        return ss[j] if ss else 0.0
    z = trace["z"]
    ax.plot([s_at(t) for t, _ in z], [v * 1000 for _, v in z], lw=0.8, color="tab:red",
            label="measured")
    ax.plot(ss, [p[3] * 1000 for p in e], "k-", lw=1.5, label="desired maximal height")
    if peaks:
        ax.plot([s_at(t) for t, _, _ in peaks], [z_ * 1000 for _, z_, _ in peaks], "v",
                ms=4, color="tab:red", label="local maxima")
    h = report.get("height_peak_error_mm") or {}
    ax.set_title("height: peak error h2 %.2f +/- %.2f mm" % (h.get("mean") or 0,
                                                            h.get("std") or 0), fontsize=9)
    ax.set_xlabel("distance along the path (m)")
    ax.set_ylabel("body height (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=7)


def run(path_png, path, report, trace, peaks=None, note=None):
    """One run: the path, the corridor and the centre; with height steps, the height
    against the distance along the path beside it."""
    steps = "height_peak_error_mm" in report
    fig, axes = _subplots(1, 2 if steps else 1, figsize=(12 if steps else 6, 6),
                          squeeze=False)
    ax = axes[0][0]
    _path_and_corridor(ax, path, report["corridor_m"])
    _track(ax, trace["xy"], "centre (%s)" % report["tracker"], "tab:red")
    d = report.get("distance_m") or {}
    ax.set_title("%s, %s: distance %.3f m mean, %.3f max; %d switches" % (
        report["scenario"], report["tracker"], d.get("mean") or 0, d.get("max") or 0,
        report["gait_switches"]), fontsize=9)
    _xy_axes(ax, fontsize=8)
    if steps:
        _height_panel(axes[0][1], report, trace, peaks)
    return _save(fig, path_png, note)


def model_fit(path_png, data, models, note=None):
    """The paper's Fig. 5: mean +/- 1 std of each step for the four cases, the fits of
    the models the controller uses; and the bending angle with its fit."""
    import numpy as np
    from .fit import means
    fig, (ax, axb) = _subplots(1, 2, figsize=(12, 5))
    colours = {"one_wo": "tab:orange", "one_w": "tab:red", "two_wo": "tab:cyan",
               "two_w": "tab:blue"}
    for case, c in colours.items():
        if case not in data:
            continue
        m = means(*data[case])
        ax.errorbar([a for a, _, _ in m], [b for _, b, _ in m], yerr=[e for _, _, e in m],
                    fmt="o", ms=3, capsize=2, color=c, label=case.replace("_w", "_w/")
                    .replace("/o", "/o"))
        if case in models and case.endswith("_w"):
            f = models[case]
            xs = np.linspace(f["range_kpa"][0], f["range_kpa"][1], 100)
            ax.plot(xs, np.polyval(f["coeffs"], xs), "-", color=c, lw=1.2,
                    label="%s fit: R^2 %.4f, RMSE %.2f mm" % (case, f["r2"], f["rmse"]))
    ax.set_xlabel("measured pressure (kPa)")
    ax.set_ylabel("extension length (mm)")
    ax.set_title("Extension: mean +/- 1 std per step", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    if "theta" in data:
        m = means(*data["theta"])
        axb.errorbar([a for a, _, _ in m], [b for _, b, _ in m], yerr=[e for _, _, e in m],
                     fmt="o", ms=3, capsize=2, color="tab:green", label="theta")
        f = models["theta"]
        xs = np.linspace(f["range_kpa"][0], f["range_kpa"][1], 100)
        axb.plot(xs, np.polyval(f["coeffs"], xs), "-", color="tab:green",
                 label="fit: R^2 %.4f, RMSE %.4f rad" % (f["r2"], f["rmse"]))
    axb.set_xlabel("measured pressure (kPa)")
    axb.set_ylabel("bending angle (rad)")
    axb.set_title("Bending", fontsize=10)
    axb.grid(True, alpha=0.3)
    axb.legend(fontsize=7, loc="upper left")
    return _save(fig, path_png, note)


def rate_estimates(path_png, report, trace, note=None):
    """A run's learned gait-rate factors over time (1: as the calibration says)."""
    fig, ax = _subplots(figsize=(7, 4))
    rows = trace.get("rates") or []
    if rows:
        t = [r[0] for r in rows] + [report["sim_time_s"]]
        for k, (name, colour) in enumerate((("walk", "tab:green"), ("left", "tab:blue"),
                                            ("right", "tab:red"))):
            ax.step(t, [r[k + 1] for r in rows] + [rows[-1][k + 1]], where="post",
                    color=colour, label="%s factor" % name)
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--", label="the calibration's")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("measured / calibrated, per cycle")
    ax.set_title("%s, %s: gait rates learned online" % (report["scenario"],
                                                        report["tracker"]), fontsize=9)
    ax.legend(fontsize=8)
    return _save(fig, path_png, note)
