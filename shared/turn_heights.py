"""Where a path turns sharper than the robot can at the path's height: the body height
the trackers lower it to there.

SoRX's turning radius grows with the body height (turning.turning_radius_m): 0.36 m at
132 mm, 1.5 m at 138, 3.2 m at 140, no turn at all at 142 mm on the shipped
calibration. A 137 deg corner with 1.5 m legs, or a U-turn, at 139-142 mm cannot be
followed there at all: the robot walks past the end or stalls. So around each sharp
corner (or tight arc) where the turning radius at the path's height is over
max_radius_m, and around each other bend tighter than that radius, the body goes
down to the highest height at which the radius is target_radius_m or less (or,
where none is, the height of the least radius), from before the turn starts to
after it ends, on ramps of ramp_m, and back up.
"""
import math

from .paths import Arc, Line, Path
from .turning import turning_radius_m


def _wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


def _height_for(model, z_mm, side, target_m, step_mm=0.5):
    """The highest height <= z_mm (within the model's measured heights) whose turning
    radius is at most target_m; where none is, the one of the least radius."""
    hs = model.rates["height_mm"]
    lo = hs[0]
    h = min(z_mm, hs[-1])
    best_h, best_r = h, turning_radius_m(model, h, side)
    while h >= lo - 1e-9:
        r = turning_radius_m(model, h, side)
        if r <= target_m:
            return h
        if r < best_r:
            best_h, best_r = h, r
        h -= step_mm
    return best_h


def windows(path, model, min_angle_rad=math.radians(60), max_radius_m=1.0,
            target_radius_m=0.4, lead_m=0.5, exit_m=0.3, min_bend_rad=math.radians(20),
            bend_m=0.5, step_m=0.05):
    """[(s_lo, s_hi, height_mm)], in order, for the path's corners (>= min_angle_rad
    between two lines) and arcs sweeping >= min_angle_rad and tighter than the robot's
    turning radius, and its other bends (a heading change >= min_bend_rad within
    bend_m, tighter than the turning radius), where that radius at the path's height
    is over max_radius_m. The window reaches lead_m before the turn at its new height
    (1.1 R tan(a / 2) before a corner's vertex, R before an arc or a bend) starts and
    exit_m after it ends; windows that overlap merge at the lower height. [] for a
    model without measured rates (its radius is the same at every height)."""
    if getattr(model, "rates", None) is None:
        return []
    segs, starts, ends = path.segments, path.starts, path.ends
    found = []
    for i in range(len(segs)):
        s = segs[i]
        if isinstance(s, Line) and i + 1 < len(segs) and isinstance(segs[i + 1], Line):
            a = _wrap(segs[i + 1].heading - s.heading)
            s0 = s1 = ends[i]
            z_mm, path_r = s.z1 * 1000.0, 0.0
        elif isinstance(s, Arc):
            a = s.sweep
            s0, s1 = starts[i], ends[i]
            z_mm, path_r = s.z0 * 1000.0, s.r
        else:
            continue
        if abs(a) < min_angle_rad:
            continue
        side = 1 if a > 0 else -1
        r = turning_radius_m(model, z_mm, side)
        if not r > max_radius_m or r <= path_r:
            continue
        h = _height_for(model, z_mm, side, target_radius_m)
        if h >= z_mm - 0.5:
            continue            # nothing lower turns tighter
        r_h = turning_radius_m(model, h, side)
        reach = r_h if path_r else 1.1 * r_h * math.tan(min(abs(a), 2.8) / 2)
        found.append([max(0.0, s0 - reach - lead_m), min(path.length, s1 + reach + exit_m),
                      h])
    # any other bend: the heading's change over bend_m, every step_m along the path
    # (outside the corners' and arcs' windows)
    sharp = [(w[0], w[1]) for w in found]
    k, n = 0, int((path.length - bend_m) / step_m) if path.length > bend_m else 0
    while k <= n and n:
        s0 = k * step_m
        k += 1
        if any(lo <= s0 <= hi for lo, hi in sharp):
            continue
        _, _, h0, z0 = path.at(s0)
        a = _wrap(path.at(s0 + bend_m)[2] - h0)
        if abs(a) < min_bend_rad:
            continue
        side = 1 if a > 0 else -1
        r = turning_radius_m(model, z0 * 1000.0, side)
        if not r > max_radius_m or r <= bend_m / abs(a):
            continue
        h = _height_for(model, z0 * 1000.0, side, target_radius_m)
        if h >= z0 * 1000.0 - 0.5:
            continue
        found.append([max(0.0, s0 - turning_radius_m(model, h, side) - lead_m),
                      min(path.length, s0 + bend_m + exit_m), h])
    found.sort()
    out = []
    for w in found:
        if out and w[0] <= out[-1][1]:
            out[-1][1] = max(out[-1][1], w[1])
            out[-1][2] = min(out[-1][2], w[2])
        else:
            out.append(w)
    return [(w[0], w[1], w[2]) for w in out]


def height_at(wins, s, z_mm, ramp_m=0.3):
    """The body height at progress s: the path's z_mm, or lower inside a window (on a
    ramp of ramp_m into it and out of it, in steps of 1 mm: each step is a new gait
    command, whose table the board solves over a few ticks)."""
    h = z_mm
    for lo, hi, wh in wins:
        if s < lo - ramp_m or s > hi + ramp_m or wh >= h:
            continue
        if s < lo:
            f = (lo - s) / ramp_m
        elif s > hi:
            f = (s - hi) / ramp_m
        else:
            f = 0.0
        v = wh + math.floor(f * (z_mm - wh))
        if v < h:
            h = v
    return h


def lowered(path, wins):
    """The path with every segment a window overlaps at the window's height (what
    the robot's turning radius is taken at there: turning.rounded, corner_plan);
    the path itself where there are no windows."""
    if not wins:
        return path
    segs = []
    for i, seg in enumerate(path.segments):
        a, b = path.starts[i], path.ends[i]
        h = None
        for lo, hi, wh in wins:
            if a < hi and b > lo and (h is None or wh < h):
                h = wh
        if h is None or h / 1000.0 >= min(seg.z0, seg.z1):
            segs.append(seg)
            continue
        z = h / 1000.0
        if isinstance(seg, Line):
            segs.append(Line(seg.x0, seg.y0, seg.x0 + seg.tx * seg.length,
                             seg.y0 + seg.ty * seg.length, z, z))
        else:
            segs.append(Arc(seg.cx, seg.cy, seg.r, seg.a0, seg.sweep, z, z))
    return Path(segs, path.name)
