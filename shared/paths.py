"""Desired trajectories: lines, circular arcs, polylines, CSV waypoints; and the
minimum-distance projection of the body centre onto them with monotone progress.

A path is a chain of segments in the world frame (x, y in metres, REP-103 z up), each
carrying the desired body height z (metres) at its ends, linearly interpolated. The
cross-track error is signed: positive when the centre is left of the path's direction.
Float math; used by the trackers at their decision rate, not in the board's tick.
"""
import math


class PathError(ValueError):
    pass


def _finite(*vals):
    for v in vals:
        if not isinstance(v, (int, float)) or v != v or v in (float("inf"), float("-inf")):
            return False
    return True


class Line:
    def __init__(self, x0, y0, x1, y1, z0, z1):
        if not _finite(x0, y0, x1, y1, z0, z1):
            raise PathError("line: coordinates must be finite numbers")
        self.x0, self.y0, self.z0, self.z1 = x0, y0, z0, z1
        dx, dy = x1 - x0, y1 - y0
        self.length = math.hypot(dx, dy)
        if self.length <= 0.0:
            raise PathError("line: zero length")
        self.tx, self.ty = dx / self.length, dy / self.length
        self.heading = math.atan2(self.ty, self.tx)

    def at(self, s):
        """(x, y, heading_rad, z) at arc length s along the segment."""
        return (self.x0 + self.tx * s, self.y0 + self.ty * s, self.heading,
                self.z0 + (self.z1 - self.z0) * s / self.length)

    def local(self, x, y):
        """(s unclamped, signed lateral offset) of a point in the segment's frame."""
        dx, dy = x - self.x0, y - self.y0
        return dx * self.tx + dy * self.ty, self.tx * dy - self.ty * dx

    def near(self, x, y, lo, hi):
        """(squared distance, s, x, y, heading) of the point nearest (x, y) with s in
        [lo, hi]: local() and at() in one call, for a projector's search."""
        x0, y0, tx, ty = self.x0, self.y0, self.tx, self.ty
        s = (x - x0) * tx + (y - y0) * ty
        if lo > s:
            s = lo
        if hi < s:
            s = hi
        px = x0 + tx * s
        py = y0 + ty * s
        return (px - x) ** 2 + (py - y) ** 2, s, px, py, self.heading

    def heading_at(self, s):
        return self.heading

    def bound(self):
        """(x, y, r): a circle holding every point of the segment."""
        return self.x0 + self.tx * self.length / 2, self.y0 + self.ty * self.length / 2, \
            self.length / 2


class Arc:
    """A circular arc about (cx, cy): from angle a0 (rad), sweeping `sweep` rad
    (positive: counter-clockwise, a left turn)."""

    def __init__(self, cx, cy, radius, a0, sweep, z0, z1):
        if not _finite(cx, cy, radius, a0, sweep, z0, z1):
            raise PathError("arc: parameters must be finite numbers")
        if radius <= 0 or sweep == 0:
            raise PathError("arc: radius must be > 0 and sweep non-zero")
        self.cx, self.cy, self.r, self.a0, self.sweep = cx, cy, radius, a0, sweep
        self.dir = 1.0 if sweep > 0 else -1.0
        self.length = abs(sweep) * radius
        self.z0, self.z1 = z0, z1
        self._mid = abs(sweep) / 2

    def at(self, s):
        a = self.a0 + self.dir * s / self.r
        x, y = self.cx + self.r * math.cos(a), self.cy + self.r * math.sin(a)
        return x, y, a + self.dir * math.pi / 2, self.z0 + (self.z1 - self.z0) * s / self.length

    def local(self, x, y):
        dx, dy = x - self.cx, y - self.cy
        rho = math.hypot(dx, dy)
        a = math.atan2(dy, dx)
        da = (a - self.a0) * self.dir
        # unwrap into (-pi + mid, pi + mid] around the arc's middle
        mid = self._mid
        while da - mid > math.pi:
            da -= 2 * math.pi
        while da - mid <= -math.pi:
            da += 2 * math.pi
        # left of a CCW arc is inside (rho < r)
        return da * self.r, (self.r - rho) * self.dir

    def near(self, x, y, lo, hi):
        """(squared distance, s, x, y, heading) of the point nearest (x, y) with s in
        [lo, hi] (local()'s s, without its lateral offset)."""
        da = (math.atan2(y - self.cy, x - self.cx) - self.a0) * self.dir
        mid = self._mid
        while da - mid > math.pi:
            da -= 2 * math.pi
        while da - mid <= -math.pi:
            da += 2 * math.pi
        s = da * self.r
        if lo > s:
            s = lo
        if hi < s:
            s = hi
        a = self.a0 + self.dir * s / self.r
        px, py = self.cx + self.r * math.cos(a), self.cy + self.r * math.sin(a)
        return (px - x) ** 2 + (py - y) ** 2, s, px, py, a + self.dir * math.pi / 2

    def heading_at(self, s):
        return self.a0 + self.dir * s / self.r + self.dir * math.pi / 2

    def bound(self):
        """(x, y, r): a circle about the arc's middle through its ends (the chord from
        the middle to an end is the farthest any point of it is)."""
        x, y, _, _ = self.at(self.length / 2)
        return x, y, 2 * self.r * math.sin(min(abs(self.sweep), 2 * math.pi) / 4)


_LEAF = 4        # segments a leaf of a SegmentIndex scans one by one


class SegmentIndex:
    """The nearest point of a path's segments to (x, y) with arc length in [lo, hi],
    exactly as a scan of every segment finds it (the lowest segment of equal distance
    wins), at a cost that grows with the log of the segment count: a tree over runs of
    consecutive segments, each node a circle holding its run, and a node no point of
    which can beat the best found so far is skipped. `visits` counts segments asked."""

    def __init__(self, path):
        self.path = path
        self.visits = 0
        # nodes: [first, last (exclusive), s0, s1, cx, cy, r, left, right]
        self.nodes = []
        self.root = self._build(0, len(path.segments))

    def _build(self, a, b):
        path = self.path
        if b - a <= _LEAF:
            xs0 = ys0 = math.inf
            xs1 = ys1 = -math.inf
            for seg in path.segments[a:b]:
                x, y, r = seg.bound()
                xs0, ys0 = min(xs0, x - r), min(ys0, y - r)
                xs1, ys1 = max(xs1, x + r), max(ys1, y + r)
            left = right = -1
        else:
            m = (a + b) // 2
            left, right = self._build(a, m), self._build(m, b)
            xs0 = ys0 = math.inf
            xs1 = ys1 = -math.inf
            for k in (left, right):
                n = self.nodes[k]
                xs0, ys0 = min(xs0, n[4] - n[6]), min(ys0, n[5] - n[6])
                xs1, ys1 = max(xs1, n[4] + n[6]), max(ys1, n[5] + n[6])
        cx, cy = (xs0 + xs1) / 2, (ys0 + ys1) / 2
        # half the box's diagonal, a hair wider so rounding never prunes a tie
        r = math.hypot(xs1 - xs0, ys1 - ys0) / 2 * (1 + 1e-9) + 1e-9
        self.nodes.append([a, b, path.starts[a], path.ends[b - 1], cx, cy, r, left, right])
        return len(self.nodes) - 1

    def nearest(self, x, y, lo, hi, within_m=None):
        """(d2, s, segment index, x, y) of the nearest point with s in [lo, hi] (the
        segments that end at or after lo and start at or before hi). within_m: a
        distance the nearest point is known to be within (a tighter start for the
        search; if wrong, the search is done again without it)."""
        best = [math.inf, 0.0, -1, 0.0, 0.0]
        if within_m is not None:
            best[0] = (within_m * (1 + 1e-9) + 1e-9) ** 2
        nodes = self.nodes
        root = nodes[self.root]
        d = math.hypot(x - root[4], y - root[5]) - root[6]
        if within_m is None or d <= 0 or d * d <= best[0]:
            self._visit(root, x, y, lo, hi, best)
        if best[2] < 0 and within_m is not None:
            return self.nearest(x, y, lo, hi)
        return best[0], best[1], best[2], best[3], best[4]

    def _visit(self, n, x, y, lo, hi, best):
        if n[3] < lo or n[2] > hi:
            return
        if n[7] < 0:
            path = self.path
            segments, starts, ends = path.segments, path.starts, path.ends
            for i in range(n[0], n[1]):
                s0 = starts[i]
                if ends[i] < lo or s0 > hi:
                    continue
                seg = segments[i]
                s_lo = lo - s0
                if s_lo < 0.0:
                    s_lo = 0.0
                s_hi = hi - s0
                if seg.length < s_hi:
                    s_hi = seg.length
                self.visits += 1
                d2, s_loc, px, py, _ = seg.near(x, y, s_lo, s_hi)
                if d2 < best[0] or (d2 == best[0] and i < best[2]):
                    best[0], best[1], best[2], best[3], best[4] = d2, s0 + s_loc, i, px, py
            return
        nodes = self.nodes
        a, b = nodes[n[7]], nodes[n[8]]
        la = math.hypot(x - a[4], y - a[5]) - a[6]
        la = la * la if la > 0 else 0.0
        lb = math.hypot(x - b[4], y - b[5]) - b[6]
        lb = lb * lb if lb > 0 else 0.0
        if lb < la:
            a, b, la, lb = b, a, lb, la
        if la <= best[0]:
            self._visit(a, x, y, lo, hi, best)
        if lb <= best[0]:
            self._visit(b, x, y, lo, hi, best)


class Path:
    def __init__(self, segments, name="path"):
        if not segments:
            raise PathError("a path needs at least one segment")
        self.segments = list(segments)
        self.name = name
        self.starts = []
        self.ends = []
        s = 0.0
        for seg in self.segments:
            self.starts.append(s)
            s += seg.length
            self.ends.append(s)
        self.length = s
        self._segment_index = None

    def index(self):
        """The path's SegmentIndex, built on first use."""
        if self._segment_index is None:
            self._segment_index = SegmentIndex(self)
        return self._segment_index

    def at(self, s):
        s = min(max(s, 0.0), self.length)
        i = self._index(s)
        return self.segments[i].at(s - self.starts[i])

    def _index(self, s):
        """The last segment starting at or before s (a binary search)."""
        starts = self.starts
        a, b = 0, len(starts)
        while b - a > 1:
            m = (a + b) // 2
            if starts[m] > s:
                b = m
            else:
                a = m
        return a

    def end(self):
        return self.at(self.length)


class Projection:
    """Where the centre is against the path: the nearest point (s, x, y, heading, z)
    in the search window; `cross_track`, the paper's signed lateral offset (+ left)
    from that point's tangent; `distance`, the true distance to that point (never
    below |cross_track|: past a corner the lateral offset reads 0 while the distance
    does not); `signed`, the distance with the side it is on (judged against the
    next segment once past a segment's end); progress (never decreasing) and whether
    the centre is past the path's end line."""
    __slots__ = ("s", "x", "y", "heading", "z", "cross_track", "progress", "beyond_end",
                 "distance", "signed", "to_end")

    def __init__(self, s, x, y, heading, z, cross_track, progress, beyond_end,
                 distance=None, signed=None, to_end=None):
        self.s, self.x, self.y, self.heading, self.z = s, x, y, heading, z
        self.cross_track, self.progress, self.beyond_end = cross_track, progress, beyond_end
        self.distance = abs(cross_track) if distance is None else distance
        self.signed = cross_track if signed is None else signed
        self.to_end = to_end


class Projector:
    """Minimum-distance projection onto `path`, searched only in a window around the
    progress made so far, and progress that never goes back: a path that returns near
    itself is not confused with its earlier part."""

    def __init__(self, path, window_m=0.5, back_m=0.05):
        self.path = path
        self.window_m = window_m
        self.back_m = back_m
        self.progress = 0.0
        self._end = path.end()
        self._h = self._cos_h = self._sin_h = None
        # what plan_point reads of the path, looked up once
        self._one = path.segments[0] if len(path.segments) == 1 else None
        self._last_i = len(path.segments) - 1
        self._end_s = path.length - 1e-9
        self._end_x, self._end_y = self._end[0], self._end[1]

    def project(self, x, y):
        p = self.peek(x, y, self.progress)
        self.progress = p.progress
        return p

    def peek(self, x, y, progress, window_m=None):
        """The projection from a given progress, without moving this projector's."""
        if not _finite(x, y):
            raise PathError("position must be finite")
        return self._peek(x, y, progress, window_m)

    def _peek(self, x, y, progress, window_m=None):
        """peek without the finiteness check (for a planner's own predicted points)."""
        d2, s, i, px, py, heading, z, beyond, to_end = self._nearest(x, y, progress, window_m)
        path = self.path
        seg = path.segments[i]
        s_seg = s - path.starts[i]
        # signed: + left of the path's direction
        if heading != self._h:              # a line's heading is constant: cached
            self._h, self._cos_h, self._sin_h = heading, math.cos(heading), math.sin(heading)
        cross = self._cos_h * (y - py) - self._sin_h * (x - px)
        dist = math.sqrt(d2)
        side = cross
        if s_seg >= seg.length - 1e-9 and i + 1 < len(path.segments):
            side_h = path.segments[i + 1].at(0.0)[2]     # past a corner: the next leg
            side = math.cos(side_h) * (y - py) - math.sin(side_h) * (x - px)
        signed = dist if side >= 0 else -dist
        return Projection(s, px, py, heading, z, cross, max(progress, s), beyond,
                          dist, signed, to_end)

    def _nearest(self, x, y, progress, window_m=None):
        """(d2, s, segment index, x, y, heading, z, past the end line, distance to
        the end) of the nearest point in the window: the search every projection
        starts with."""
        d2, s, i, px, py = self._search(x, y, progress, window_m)
        s0 = self.path.starts[i]
        if s0 == 0.0:                   # s is the segment's own s: its point is known
            _, _, heading, z = self.path.segments[i].at(s)
        else:
            px, py, heading, z = self.path.segments[i].at(s - s0)
        return d2, s, i, px, py, heading, z, self._beyond(x, y, s, i), self._to_end(x, y)

    def _search(self, x, y, progress, window_m):
        """(d2, s, segment index, x, y) of the nearest point in the window
        [progress - back_m, progress + window_m], clamped to the path; x, y as the
        segment computed them at its own s (a segment that does not start at 0 is
        asked again at the path's s, as a projection reports it)."""
        path = self.path
        lo = progress - self.back_m
        if not lo > 0.0:
            lo = 0.0
        hi = progress + (self.window_m if window_m is None else window_m)
        if not hi < path.length:
            hi = path.length
        return path.index().nearest(x, y, lo, hi)

    def _beyond(self, x, y, s, i):
        """Past the path's end line (beyond its last point, in the last segment)."""
        path = self.path
        segments = path.segments
        return (i == len(segments) - 1 and s >= path.length - 1e-9 and
                segments[-1].local(x, y)[0] >= segments[-1].length)

    def _to_end(self, x, y):
        ex, ey, _, _ = self._end
        return math.hypot(x - ex, y - ey)

    def plan_point(self, x, y, progress, window_m):
        """What a planner needs of a predicted point, without building a Projection:
        (progress, distance, past the end line, distance to the end, heading there),
        each as _peek computes it. A planner asks this of every node of its plans, so
        a one-segment path (a line, an arc) skips the search over segments."""
        one = self._one
        if one is None:
            d2, s, i, _, _ = self._search(x, y, progress, window_m)
            path = self.path
            seg = path.segments[i]
            heading = seg.heading_at(s - path.starts[i])
            last = i == self._last_i
        else:
            # _search's window, and its one segment's own s, which is the path's
            lo = progress - self.back_m
            if not lo > 0.0:
                lo = 0.0
            hi = progress + window_m
            length = one.length
            if not hi < length:
                hi = length
            d2, s, _, _, heading = one.near(x, y, lo, hi)
            seg = one
            last = True
        beyond = last and s >= self._end_s and seg.local(x, y)[0] >= seg.length
        return (progress if progress >= s else s), math.sqrt(d2), beyond, \
            math.hypot(x - self._end_x, y - self._end_y), heading


def nearest(path, x, y, within_m=None):
    """(distance, s) of the point of the whole path nearest to (x, y): the true
    distance, with every segment's ends clamped (no window, no progress); of equal
    distances the earliest along the path. within_m: see SegmentIndex.nearest."""
    d2, s, _, _, _ = path.index().nearest(x, y, 0.0, path.length, within_m)
    return math.sqrt(d2), s


def _off_chord(ax, ay, bx, by, px, py):
    """(distance from p to the segment a-b, p's parameter along it in [0, 1])."""
    dx, dy = bx - ax, by - ay
    n = dx * dx + dy * dy
    u = ((px - ax) * dx + (py - ay) * dy) / n if n > 0 else 0.0
    u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    return math.hypot(ax + u * dx - px, ay + u * dy - py), u


def _keep(pts, tol_m, tol_z_m):
    """Douglas-Peucker on (x, y, z) waypoints: which to keep so that every dropped one
    is within tol_m of its chord and its height within tol_z_m of the chord's."""
    keep = [False] * len(pts)
    keep[0] = keep[-1] = True
    todo = [(0, len(pts) - 1)]
    while todo:
        a, b = todo.pop()
        ax, ay, az = pts[a]
        bx, by, bz = pts[b]
        worst, at = -1.0, -1
        for k in range(a + 1, b):
            d, u = _off_chord(ax, ay, bx, by, pts[k][0], pts[k][1])
            if d > tol_m or abs(az + u * (bz - az) - pts[k][2]) > tol_z_m:
                d += 1.0                 # must be kept: split here first
            if d > worst:
                worst, at = d, k
        if at >= 0 and worst > tol_m:
            keep[at] = True
            todo.append((a, at))
            todo.append((at, b))
    return keep


def simplified(path, tol_m=0.001, tol_z_m=0.0001):
    """The path with every run of joined lines reduced to the fewest lines within
    tol_m of it (heights within tol_z_m): a dense polyline (a waypoint every
    millimetre) is then as cheap to follow as a sparse one. Arcs, corners and height
    steps stay; a path with nothing to drop is returned as it is."""
    out = []
    run = []

    def flush():
        if len(run) > 1:
            pts = [(run[0].x0, run[0].y0, run[0].z0)]
            for seg in run:
                x, y, _, _ = seg.at(seg.length)
                pts.append((x, y, seg.z1))
            keep = _keep(pts, tol_m, tol_z_m)
            kept = [p for p, k in zip(pts, keep) if k]
            for (x0, y0, z0), (x1, y1, z1) in zip(kept, kept[1:]):
                out.append(Line(x0, y0, x1, y1, z0, z1))
        else:
            out.extend(run)
        del run[:]

    for seg in path.segments:
        if isinstance(seg, Line):
            if run:
                ex, ey, _, _ = run[-1].at(run[-1].length)
                if abs(ex - seg.x0) > 1e-12 or abs(ey - seg.y0) > 1e-12 or \
                        run[-1].z1 != seg.z0:
                    flush()
            run.append(seg)
        else:
            flush()
            out.append(seg)
    flush()
    if len(out) == len(path.segments):
        return path
    return Path(out, path.name)


def placed(path, x_m, y_m, yaw_rad):
    """The same path, moved rigidly so that its start is at (x_m, y_m) heading
    yaw_rad (heights unchanged): a path drawn from the origin, placed where the robot
    stands."""
    x0, y0, h0, _ = path.at(0.0)
    rot = yaw_rad - h0
    c, s_ = math.cos(rot), math.sin(rot)

    def move(x, y):
        dx, dy = x - x0, y - y0
        return x_m + c * dx - s_ * dy, y_m + s_ * dx + c * dy

    segs = []
    for seg in path.segments:
        if isinstance(seg, Line):
            ex, ey, _, _ = seg.at(seg.length)
            a, b = move(seg.x0, seg.y0)
            e, f = move(ex, ey)
            segs.append(Line(a, b, e, f, seg.z0, seg.z1))
        else:
            cx, cy = move(seg.cx, seg.cy)
            segs.append(Arc(cx, cy, seg.r, seg.a0 + rot, seg.sweep, seg.z0, seg.z1))
    return Path(segs, path.name)


# No arena is a kilometre across, and at SoRX's 25 mm/s 10 km is about five days'
# walk: a path past either is in the wrong unit or frame (mm, a map's coordinates),
# and planning over it would take minutes.
MAX_EXTENT_M = 1000.0
MAX_LENGTH_M = 10000.0


def polyline(points, name="polyline"):
    """A path through (x, y, z) waypoints. A repeated (x, y) with a new z is a step
    in the desired height there."""
    pts = [tuple(float(v) for v in p) for p in points]
    if len(pts) < 2:
        raise PathError("%s: need at least two waypoints" % name)
    for x, y, _z in pts:
        if not (abs(x) <= MAX_EXTENT_M and abs(y) <= MAX_EXTENT_M):
            raise PathError("%s: the waypoint (%g, %g) m is over %g m from the origin: give "
                            "x_m, y_m in metres in the arena's frame"
                            % (name, x, y, MAX_EXTENT_M))
    segs = []
    for (x0, y0, z0), (x1, y1, z1) in zip(pts, pts[1:]):
        if math.hypot(x1 - x0, y1 - y0) < 1e-9:
            continue
        segs.append(Line(x0, y0, x1, y1, z0, z1))
    if not segs:
        raise PathError("%s: all waypoints coincide" % name)
    length_m = sum(sg.length for sg in segs)
    if length_m > MAX_LENGTH_M:
        raise PathError("%s is %.0f m long, over %g m: give x_m, y_m in metres"
                        % (name, length_m, MAX_LENGTH_M))
    return Path(segs, name)


def line(x0, y0, x1, y1, z_m, name="line"):
    return Path([Line(x0, y0, x1, y1, z_m, z_m)], name)


def arc(cx, cy, radius, a0, sweep, z_m, name="arc"):
    return Path([Arc(cx, cy, radius, a0, sweep, z_m, z_m)], name)


def _is_number(cell):
    try:
        float(cell)
    except ValueError:
        return False
    return True


def load_csv(path_file, name=None):
    """Waypoints from a CSV with columns x_m, y_m, z_m: by a header's names (any order,
    other columns ignored, a spreadsheet's UTF-8 BOM is fine), or, without a header,
    the first three columns in that order; # comments and blank lines are skipped.
    Every problem is reported with its line number."""
    pts = []
    cols = None
    with open(path_file, "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeError as e:         # Latin-1, UTF-16, a binary file
        at = getattr(e, "start", None)
        raise PathError("%s is not UTF-8 text%s: save it as a UTF-8 CSV of x_m,y_m,z_m"
                        % (path_file, "" if at is None else " (byte %d)" % at))
    if "\x00" in text:
        raise PathError("%s is not a text file (it holds NUL bytes): give a UTF-8 CSV of "
                        "x_m,y_m,z_m" % path_file)
    for n, raw in enumerate(text.split("\n"), 1):
        line_ = raw.strip()
        if n == 1 and line_.startswith("\ufeff"):
            line_ = line_[1:]
        if not line_ or line_.startswith("#"):
            continue
        cells = [c.strip() for c in line_.split(",")]
        if cols is None:
            if not all(_is_number(c) for c in cells if c):
                names = [c.lower() for c in cells]
                missing = [k for k in ("x_m", "y_m", "z_m") if k not in names]
                if missing:
                    raise PathError("%s:%d: the header has no %s column (columns: %s)"
                                    % (path_file, n, ", ".join(missing), line_))
                cols = [names.index(k) for k in ("x_m", "y_m", "z_m")]
                continue
            cols = [0, 1, 2]
        if len(cells) <= max(cols) or (cols == [0, 1, 2] and len(cells) != 3):
            raise PathError("%s:%d: expected x_m,y_m,z_m, got %r" % (path_file, n, line_))
        try:
            vals = [float(cells[c]) for c in cols]
        except ValueError:
            raise PathError("%s:%d: not a number in %r" % (path_file, n, line_))
        if not _finite(*vals):
            raise PathError("%s:%d: not a finite number in %r" % (path_file, n, line_))
        if not 0.0 < vals[2] < 1.0:
            raise PathError("%s:%d: z_m %g is not a body height in metres" % (path_file, n, vals[2]))
        pts.append(vals)
    return polyline(pts, name or str(path_file))
