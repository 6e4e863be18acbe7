"""Corners at the robot's limit: the least peak distance from a path that a robot
turning no tighter than its turning circle can keep, and the path it should aim at
to keep it.

SoRX's gaits cannot turn in place: a turning cycle also walks forward, so the robot
turns on a circle of radius R = forward distance / turn of a turning cycle (by body
height and side, from the gait model). A corner of angle a (the change of heading)
followed on an arc of radius R tangent to both legs cuts R (1 - cos(a / 2)) inside
it; with both legs offset outward by e the cut is that less e, so the least peak is
R (1 - cos(a / 2)) / 2, with e the same. A U-turn of radius r < R: R - r (the
robot's half circle about the path's centre). rounded() builds exactly those paths:
each sharp corner and each arc tighter than R replaced by an arc of R, reached from
the legs by shallow tapers; the trackers plan on it and are judged on the path.
"""
import math

from .paths import Arc, Line, Path

_INF = float("inf")


def corner_bound_m(radius_m, angle_rad):
    """The least peak distance on a corner of this angle at this turning radius."""
    return radius_m * (1.0 - math.cos(abs(angle_rad) / 2)) / 2


def uturn_bound_m(radius_m, path_radius_m):
    """The least peak distance on an arc of path_radius_m at this turning radius."""
    return max(0.0, radius_m - path_radius_m)


def turning_radius_m(model, height_mm, side):
    """R of the gait model at a height, for a left (side > 0) or right turn; inf
    where the model hardly turns (under 0.5 deg a cycle). Leaves the model at the
    height it was at."""
    was = model.height_mm
    model.at_height(height_mm)
    turn = model.left_rad if side > 0 else model.right_rad
    r = model.turn_m / turn if turn > math.radians(0.5) else _INF
    if was is not None:
        model.at_height(was)
    return r


def _end(seg):
    x, y, h, _ = seg.at(seg.length)
    return x, y, h


def _wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


def _joined(a, b):
    """True where segment b starts where a ends, in the same height."""
    x, y, _ = _end(a)
    x1, y1, _, z1 = b.at(0.0)
    return abs(x - x1) < 1e-9 and abs(y - y1) < 1e-9 and abs(a.z1 - z1) < 1e-9


def rounded(path, radius_of, min_angle_rad=math.radians(20), keep_m=0.2, max_taper_rad=0.17):
    """The path with each corner of at least min_angle_rad between two lines, and each
    arc tighter than the turning radius between two lines, replaced by the least-peak
    construction at radius_of(z_m, side) (side +1 left, -1 right): an arc of that
    radius, its ends offset outward by the bound, joined to the legs by tapers of at
    most max_taper_rad. A replacement takes at most 45 % of a line it shares with
    another and leaves keep_m of the path's first and last line. A corner whose legs
    are too short to set it up gets the arc tangent to both legs, as wide as they
    allow (the turn then starts where it must); an arc that does not fit stays as it
    is. Returns the path
    itself when nothing changes; else a new one whose reach_m is the farthest a
    replacement leaves a leg before its vertex (or an arc's start)."""
    segs = path.segments
    n = len(segs)
    events = []         # (line in, line out, the arc's index or None, signed angle)
    for i in range(n):
        s = segs[i]
        if isinstance(s, Line) and i + 1 < n and isinstance(segs[i + 1], Line) and \
                _joined(s, segs[i + 1]):
            a = _wrap(segs[i + 1].heading - s.heading)
            if abs(a) >= min_angle_rad:
                events.append((i, i + 1, None, a))
        elif isinstance(s, Arc) and 0 < i < n - 1 and isinstance(segs[i - 1], Line) and \
                isinstance(segs[i + 1], Line) and _joined(segs[i - 1], s) and \
                _joined(s, segs[i + 1]):
            events.append((i - 1, i + 1, i, s.sweep))
    if not events:
        return path
    touched = {}
    for j_in, j_out, _, _ in events:
        touched[j_in] = touched.get(j_in, 0) + 1
        touched[j_out] = touched.get(j_out, 0) + 1

    def avail(j):
        seg = segs[j]
        if touched[j] < 2 and (j == 0 or j == n - 1):
            return seg.length - keep_m
        return seg.length * 0.45

    reach = 0.0         # the most a replacement leaves a leg before its vertex
    trim = {}           # line index -> [taken at its start, taken at its end]
    after = {}          # line index -> (arc start, arc, arc end, the line after)
    dropped = set()
    for j_in, j_out, arc_i, a in events:
        side = 1 if a > 0 else -1
        li, lo = segs[j_in], segs[j_out]
        z = li.z1
        r_turn = radius_of(z, side)
        if not r_turn < _INF:
            continue
        if arc_i is None:
            vx, vy, _ = _end(li)
            c = math.cos(abs(a) / 2)
            e = r_turn * (1 - c) / 2
            d = r_turn * (1 + c) / (2 * c)
            need = d * math.sin(abs(a) / 2)
            bx, by = lo.tx - li.tx, lo.ty - li.ty
            bn = math.hypot(bx, by)
            cx, cy = vx + d * bx / bn, vy + d * by / bn
            a0 = math.atan2(-side * li.tx, side * li.ty)    # the centre to the arc's start
            taper_rad = min(max_taper_rad, abs(a) / 4)
        else:
            arc = segs[arc_i]
            if arc.r >= r_turn:
                continue
            e = r_turn - arc.r
            need = 0.0
            cx, cy, a0 = arc.cx, arc.cy, arc.a0
            taper_rad = max_taper_rad
        room = min(avail(j_in), avail(j_out)) - need
        if room >= e / math.tan(0.6):
            take = need + min(e / math.tan(taper_rad), room)
        elif arc_i is None:
            # no room to set it up: the arc tangent to the legs, as wide as they allow
            # (the robot then starts its turn where it must, if tighter than it can)
            take = min(avail(j_in), avail(j_out))
            r_turn = min(r_turn, take / math.tan(abs(a) / 2))
            take = r_turn * math.tan(abs(a) / 2)
            d = r_turn / math.cos(abs(a) / 2)
            cx, cy = vx + d * bx / bn, vy + d * by / bn
        else:
            continue                    # does not fit: the arc stays
        reach = max(reach, take)
        trim.setdefault(j_in, [0.0, 0.0])[1] = take
        trim.setdefault(j_out, [0.0, 0.0])[0] = take
        a1 = a0 + a
        after[j_in] = ((cx + r_turn * math.cos(a0), cy + r_turn * math.sin(a0)),
                       Arc(cx, cy, r_turn, a0, a, z, z),
                       (cx + r_turn * math.cos(a1), cy + r_turn * math.sin(a1)), j_out)
        if arc_i is not None:
            dropped.add(arc_i)
    if not after:
        return path

    def cut(j):
        seg = segs[j]
        t0, t1 = trim.get(j, (0.0, 0.0))
        if not (t0 or t1):
            return seg
        x0, y0, _, z0 = seg.at(t0)
        x1, y1, _, z1 = seg.at(seg.length - t1)
        return Line(x0, y0, x1, y1, z0, z1)

    out = []
    for j, seg in enumerate(segs):
        if j in dropped:
            continue
        out.append(cut(j))
        if j in after:
            (px, py), arc, (qx, qy), j_out = after[j]
            ex, ey, _, ez = out[-1].at(out[-1].length)
            nx, ny, _, nz = cut(j_out).at(0.0)
            if math.hypot(px - ex, py - ey) > 1e-9:
                out.append(Line(ex, ey, px, py, ez, arc.z0))
            out.append(arc)
            if math.hypot(nx - qx, ny - qy) > 1e-9:
                out.append(Line(qx, qy, nx, ny, arc.z1, nz))
    out = Path(out, path.name)
    out.reach_m = reach
    return out
