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

Those bounds are for a robot turning continuously. SoRX turns in whole turns of a
cycle, in one tripod's half, at half-phase boundaries: gait_bound_m searches the
least peak of that robot (the continuous bound where a corner is whole turns, a
little more where it is not: 1.02-1.10x at 132 mm).
"""
import math

from .paths import Arc, Line, Path

_INF = float("inf")


def corner_bound_m(radius_m, angle_rad):
    """The least peak distance on a corner of this angle of a robot turning
    continuously on a circle of this radius (gait_bound_m: of SoRX's gaits)."""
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


def rounded(path, radius_of, min_angle_rad=math.radians(20), keep_m=0.2, max_taper_rad=0.17,
            arc_radius_of=None):
    """The path with each corner of at least min_angle_rad between two lines, and each
    arc tighter than the turning radius between two lines, replaced by the least-peak
    construction at radius_of(z_m, side) (side +1 left, -1 right; an arc's at
    arc_radius_of, default the same): an arc of that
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
        r_turn = (radius_of if arc_i is None or arc_radius_of is None else
                  arc_radius_of)(z, side)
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


def gait_bound_m(path, model, height_mm=None, cell_m=0.004, end_m=0.3, tol_m=0.002,
                 extra_turns=3):
    """The least peak distance from `path` of a robot that moves only as the gait
    model's half phases do (GaitModel.half): in each half phase, tripod A's and B's
    in turn, it walks half a cycle straight, or bends (a left turn in A's half, a
    right turn in B's: a whole cycle's turn and forward distance, with the model's
    drift toward the turn), or stands (the other turn's half). The gaits have no
    turn in place.

    Why beside corner_bound_m: that bound is for a robot turning continuously on a
    circle of radius R anywhere it likes. This robot turns in chunks (10-12 deg a
    cycle at 132 mm), only at half-phase boundaries, and its heading takes only the
    values kL x left turn - kR x right turn; a corner that is not a whole number of
    chunks leaves a heading error to walk off. Its peak is therefore at least the
    continuous bound, less the drift's help, and can be more.

    Found by bisection on the peak P: a search over every sequence of half phases
    from the path's start (on the path, aligned, at every offset along it within one
    walking half phase, either tripod's half first) that stays within P of the path
    and comes within end_m of its end with its heading within half a turn of the
    path's. States within cell_m and of the same heading (kL, kR) and half are one,
    so the figure holds to about cell_m; tol_m is the bisection's. The model is
    taken at height_mm (default: the path's start height); at most extra_turns
    turns beyond those the path's total turn needs, each way. A figure for tools
    and docs, not for the control loop (it searches thousands of states); inf
    where no peak up to 5 m is kept."""
    was = model.height_mm
    x0, y0, h0, z0 = path.at(0.0)
    model.at_height(z0 * 1000.0 if height_mm is None else height_mm)
    try:
        return _gait_bound(path, model, cell_m, end_m, tol_m, extra_turns)
    finally:
        if was is not None:
            model.at_height(was)


def _gait_moves(model, step_m):
    """Per half phase (0: A's, 1: B's): its moves (body-frame dx, dy, left turns,
    right turns, the body-frame points along it every step_m or less, its end
    last, its length with 1 % to spare): walk, the turn that bends in this half,
    stand."""
    out = []
    for half in (0, 1):
        own = "left" if half == 0 else "right"
        moves = []
        for gait, dl, dr in (("walk", 0, 0), (own, 1 - half, half)):
            x, y, _ = model.half(0.0, 0.0, 0.0, gait, half)
            n = max(1, int(math.hypot(x, y) / step_m + 0.999))
            pts = tuple(model.half(0.0, 0.0, 0.0, gait, half, k / n)[:2]
                        for k in range(1, n + 1))
            move_m, px, py = 0.0, 0.0, 0.0
            for qx, qy in pts:
                move_m += math.hypot(qx - px, qy - py)
                px, py = qx, qy
            moves.append((x, y, dl, dr, pts, 1.01 * move_m))
        moves.append((0.0, 0.0, 0, 0, (), 0.0))     # stands
        out.append(tuple(moves))
    return out


def _total_turn(path, step_m=0.01):
    """The path's total left and right turn (rad), summed along it."""
    n = max(2, int(path.length / step_m))
    left = right = 0.0
    prev = path.at(0.0)[2]
    for k in range(1, n + 1):
        h = path.at(path.length * k / n)[2]
        d = _wrap(h - prev)
        if d > 0:
            left += d
        else:
            right -= d
        prev = h
    return left, right


def _gait_bound(path, model, cell_m, end_m, tol_m, extra_turns):
    from .paths import nearest
    moves = _gait_moves(model, 2 * cell_m)
    th_l, th_r = model.left_rad, model.right_rad
    left, right = _total_turn(path)
    max_l = int(left / th_l + 0.5) + extra_turns if th_l > 0 else extra_turns
    max_r = int(right / th_r + 0.5) + extra_turns if th_r > 0 else extra_turns
    x0, y0, h0, _ = path.at(0.0)
    walk_half = model.walk_m / 2
    starts = []
    n_off = max(1, int(walk_half / cell_m + 0.999))
    for j in range(n_off):
        sx, sy, _, _ = path.at(j * cell_m)
        for parity in (0, 1):
            starts.append((sx, sy, parity))
    end_s = path.length - end_m
    half_turn = max(th_l, th_r) / 2 + 1e-9
    trig = {}

    def feasible(peak):
        seen = set()
        stack = []
        for sx, sy, parity in starts:
            key = (int(math.floor(sx / cell_m)), int(math.floor(sy / cell_m)), 0, 0, parity)
            if key not in seen:
                seen.add(key)
                d, s = nearest(path, sx, sy)
                stack.append((sx, sy, 0, 0, parity, d, s))
        while stack:
            x, y, kl, kr, parity, d, s = stack.pop()
            yaw_k = (kl, kr)
            cs = trig.get(yaw_k)
            if cs is None:
                yaw = h0 + kl * th_l - kr * th_r
                cs = trig[yaw_k] = (math.cos(yaw), math.sin(yaw), yaw)
            c, sn, yaw = cs
            if s >= end_s and abs(_wrap(yaw - path.at(s)[2])) <= half_turn:
                return True
            for dx, dy, dl, dr, pts, move_m in moves[parity]:
                nl, nr = kl + dl, kr + dr
                if nl > max_l or nr > max_r:
                    continue
                nx, ny = x + dx * c - dy * sn, y + dx * sn + dy * c
                key = (int(math.floor(nx / cell_m)), int(math.floor(ny / cell_m)), nl, nr,
                       1 - parity)
                if key in seen:
                    continue
                d1, s1 = nearest(path, nx, ny) if move_m else (d, s)
                if d1 > peak:
                    continue
                # between the ends the distance is at most (d + d1 + length) / 2
                # (it changes no faster than the robot moves): look only where that
                # could pass the peak
                if (d + d1 + move_m) / 2 > peak:
                    out = False
                    for px, py in pts[:-1]:
                        if nearest(path, x + px * c - py * sn, y + px * sn + py * c)[0] > peak:
                            out = True
                            break
                    if out:
                        continue
                seen.add(key)
                stack.append((nx, ny, nl, nr, 1 - parity, d1, s1))
        return False

    lo, hi = 0.0, 0.05
    while not feasible(hi):
        lo, hi = hi, 2 * hi
        if hi > 5.0:
            return _INF
    while hi - lo > tol_m:
        mid = (lo + hi) / 2
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return hi
