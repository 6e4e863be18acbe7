"""PNG figures a person can read: axes with units, legends, titles. Figures are made
with matplotlib's object API (no pyplot), so importing this module leaves the user's
backend and pyplot state as they were."""
from matplotlib.figure import Figure

from sorx.sim2d import draw


def _subplots(*args, **kw):
    fig = Figure(figsize=kw.pop("figsize", None))
    return fig, fig.subplots(*args, **kw)


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)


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
    """The measured centre, with the stretches under turn commands coloured."""
    ax.plot([p[1] for p in xy], [p[2] for p in xy], "-", color=colour, lw=1, alpha=0.8,
            label=label)
    for gait, c in TURN_COLOURS.items():
        pts = [p for p in xy if p[3] == gait]
        if pts:
            ax.plot([p[1] for p in pts], [p[2] for p in pts], ".", ms=2.5, color=c)


def _xy_axes(ax, fontsize):
    """Metres on equal axes, and legend entries for the turn commands."""
    for gait, c in TURN_COLOURS.items():
        ax.plot([], [], ".", color=c, label="%s turn commanded" % gait)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=fontsize)


def tracking(path_png, scenario, runs, trackers):
    from sorx import scenarios
    path = scenarios.SCENARIOS[scenario]()
    fig, axes = _subplots(1, len(trackers), figsize=(5.2 * len(trackers), 6), squeeze=False)
    styles = ["tab:red", "tab:purple", "tab:orange", "tab:brown"]
    for ax, tr in zip(axes[0], trackers):
        _path_and_corridor(ax, path, runs[0]["report"]["corridor_m"] if runs else 0.05)
        sel = [r for r in runs if r["report"]["tracker"] == tr]
        for k, r in enumerate(sel):
            rep = r["report"]
            _track(ax, r["trace"]["xy"], "start %+.0f deg: |e| %.3f m" % (
                rep["start_heading_deg"], rep["cross_track_m"]["mean_abs"]), styles[k % 4])
        ax.set_title("%s tracker, %s" % (tr, scenario))
        _xy_axes(ax, fontsize=7)
    _save(fig, path_png)


def varheight(path_png, runs, trackers):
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
        ax.plot([s_at(t) for t, _ in z], [v * 1000 for _, v in z], lw=0.8,
                ls="--" if tr == "corridor" else "-",
                color=styles.get(tr, "tab:gray"), label="measured, %s" % tr)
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
    ax.legend(loc="lower right", fontsize=8)
    _save(fig, path_png)


def run(path_png, path, report, trace):
    fig, ax = _subplots(figsize=(6, 6))
    _path_and_corridor(ax, path, report["corridor_m"])
    _track(ax, trace["xy"], "centre (%s)" % report["tracker"], "tab:red")
    c = report["cross_track_m"]
    ax.set_title("%s, %s: |e| %.3f +/- %.3f m, %d switches" % (
        report["scenario"], report["tracker"], c["mean_abs"] or 0, c["std"] or 0,
        report["gait_switches"]), fontsize=9)
    _xy_axes(ax, fontsize=8)
    _save(fig, path_png)
