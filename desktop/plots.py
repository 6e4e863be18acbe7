"""PNG figures a person can read: axes with units, legends, titles. Agg backend."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sorx.sim2d import draw  # noqa: E402


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def gait(path, report, data, cal):
    fig, ax = plt.subplots(figsize=(7, 5))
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
    fig, ax = plt.subplots(figsize=(9, 4))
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
