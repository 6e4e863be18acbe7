"""Draw the robot seen from above on a matplotlib axis: body outline, feet (filled
when in stance), heading arrow. Headless: the caller picks the Agg backend."""
import math


def robot(ax, cal, pose, feet=None, stance=None, color="tab:blue", alpha=1.0, label=None):
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    hl, hw = cal.body_length_mm / 2000.0, cal.body_width_mm / 2000.0
    corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw), (hl, hw)]
    xs = [x + c * u - s * v for u, v in corners]
    ys = [y + s * u + c * v for u, v in corners]
    ax.plot(xs, ys, color=color, alpha=alpha, lw=1.2, label=label)
    ax.annotate("", xy=(x + c * hl * 1.3, y + s * hl * 1.3), xytext=(x, y),
                arrowprops={"arrowstyle": "->", "color": color, "alpha": alpha})
    for leg, (fx, fy) in (feet or {}).items():
        on = stance.get(leg, False) if stance else False
        ax.plot([fx], [fy], "o", ms=4, color=color, alpha=alpha,
                markerfacecolor=color if on else "white")


def snapshots(ax, cal, snaps, color="tab:blue"):
    n = len(snaps)
    for i, sn in enumerate(snaps):
        robot(ax, cal, sn["pose"], sn["feet"], sn["stance"], color=color,
              alpha=0.25 + 0.75 * (i + 1) / n)
