"""Sharp corners and U-turns planned the way turning.gait_bound_m finds the robot's
least peak: a search over sequences of half phases (walk half a cycle; bend a whole
cycle's turn in the turn's own tripod half, left in A's, right in B's; stand), on
the gait model, that stays within a peak P of the path and comes out past the
corner on the path with its heading aligned.

Why not the horizon planner's plans: they score a mean distance to a rounded path
over 6 cycles, so the swing out before a corner and the turn into it are not planned
together, and the peak falls where they meet. Here the plan runs from the robot's
pose (the next half-phase boundary) to the corner's exit, and P is what it keeps.

What makes the search cheap enough to run every half phase: it keeps within a band
of the path rounded at the turning radius (turning.rounded at margin 1, the
continuous bound's own construction) and tries first the move that keeps nearest
to it, in position and heading, a gait switch counting as a little farther (each
switch costs the twin a transient the model does not know). Depth first, the
states within a cell of one another, of the same heading and half, are one.

Receding: the tracker asks once a half phase, from the pose motion capture gives
(predicted to the next boundary). The last plan, one half phase on, is checked from
there first: its peak from the new pose is known without a search. Then searches
try lower peaks: the ladder's rungs (multiples of the continuous bound) below it,
and a step below it. With no plan that still reaches the exit, the ladder is
climbed from the bound (or the last peak) up. Each search stops after a fixed
number of states, so a decision costs a bounded number of predictions, whatever
the path's point count (the nearest-point queries go through the path's segment
index, limited to the corner's window).
"""
import math

from . import turning

_WALK, _OWN, _STAND, _TRIM = 0, 1, 2, 3
# the gait a move is (0 walk, 1 left, 2 right, 3 trim_left, 4 trim_right), by half: a
# stand is the other turn
_GAIT = ((0, 1, 2, 3), (0, 2, 1, 4))
_NAMES = (("walk", "left", "right", "trim_left"), ("walk", "right", "left", "trim_right"))
# with trims, headings are counted in 1/_UNITS of a whole turn (a trim's share rounded)
_UNITS = 2


def _wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


def _half_move(model, gait, half, step_m):
    """One half phase of `gait` as turning._gait_moves gives its moves (its turn
    counts as none: the caller sets it)."""
    x, y, _ = model.half(0.0, 0.0, 0.0, gait, half)
    n = max(1, int(math.hypot(x, y) / step_m + 0.999))
    pts = tuple(model.half(0.0, 0.0, 0.0, gait, half, k / n)[:2] for k in range(1, n + 1))
    move_m, px, py = 0.0, 0.0, 0.0
    for qx, qy in pts:
        move_m += math.hypot(qx - px, qy - py)
        px, py = qx, qy
    return (x, y, 0, 0, pts, 1.01 * move_m)


class CornerPlanner:
    """Windows around the path's sharp corners (>= min_angle_rad between two lines)
    and tight arcs (tighter than the robot's turning radius, sweeping >=
    min_angle_rad), each planned by a bounded search over half phases.

    window(progress) says whether progress is inside a window; plan(...) the gait
    for the next half phase, or None (the caller's own planner then decides)."""

    def __init__(self, path, model, min_angle_rad=math.radians(25), max_radius_m=1.0,
                 cell_m=0.008, max_nodes=4000, retry_nodes=1000, band_m=0.05,
                 heading_m=0.6, switch_m=0.02, step_m=0.005, lead_m=0.6, exit_m=0.25,
                 converge_m=0.02, max_depth=200,
                 ladder=(1.0, 1.05, 1.1, 1.2, 1.35, 1.6, 2.0, 3.0), turn_stretch=1.0,
                 relearn=False, inside_m=0.005, turn_factor=1.0, inside_room=False,
                 worst_turn=1.0, lead_turn=1.0, plant_cap_deg=5.0, trim=False,
                 trim_m=0.02, trim_first=False):
        """A window for each corner and tight arc whose turning radius is at most
        max_radius_m (where the robot hardly turns there is nothing to plan).
        States within cell_m and of the same heading and half are one. A search
        keeps within band_m of the path rounded at the turning radius (the
        continuous bound's construction: refresh), and tries first the move nearest
        to it, heading_m metres counting as a radian of heading off it and switch_m
        as a gait switch. The peaks it tries are the ladder's multiples of the
        window's continuous bound (max_nodes states each); with a plan in hand, the
        rungs below its peak (retry_nodes each), then a step_m (or 5 %) lower. From
        a pose off the path the allowed distance falls to the peak by converge_m a
        half phase. A window starts lead_m before the turn needs the robot to leave
        the leg and ends exit_m after it rejoins. Where a window turns one way only,
        its distances on the outside are inside_m more (kept_m: a margin there;
        with inside_room the inside gets as much more room, the distance to the path
        shifted inside_m toward the inside; docs/trackers.md gives the figures).
        turn_factor scales the turn each turning half phase is planned to make (a
        robot that turns more than its model). A turning half phase is planned to
        go turn_stretch times (and `observed` times: the tracker's measure of the
        robot's own) as far as the model says: room for a robot that turns on a
        wider circle than its model. With relearn, each window is planned at the
        turning circle the model's learned factors give (refresh, _bound) rather
        than the one it had when the planner was made. With worst_turn below 1 a
        plan must also keep its peak on a second plant, one whose every turn is
        worst_turn of the model's (the same half phases; each move's end checked):
        slack for a turn that lags, which the robot, turning every cycle at its
        limit, could not make up; lead_turn above 1 adds a plant whose turns lead
        (one that cuts the corner); a plant's heading stays within plant_cap_deg
        of the model's. With trim, a half phase may also be a partial turning stroke
        (trackers.TRIM_OF: the turn of its own half at part of a whole turn), tried
        after the other moves of a state (trim_m counting as that much farther), and
        only in the searches for a lower peak than a plan in hand (unless
        trim_first: in every search)."""
        self.path = path
        self.model = model
        self.min_angle_rad, self.max_radius_m = min_angle_rad, max_radius_m
        self.cell_m, self.max_nodes, self.retry_nodes = cell_m, max_nodes, retry_nodes
        self.band_m, self.heading_m, self.switch_m = band_m, heading_m, switch_m
        self.step_m, self.lead_m, self.exit_m = step_m, lead_m, exit_m
        self.converge_m, self.max_depth, self.ladder = converge_m, max_depth, ladder
        self.turn_stretch = turn_stretch
        self.inside_m = inside_m
        self.inside_room = inside_room
        self.relearn = relearn
        self.observed = 1.0     # the robot's turning way over the model's (set by the caller)
        self.turn_factor = turn_factor
        if not (0.0 < worst_turn <= 1.0 and 1.0 <= lead_turn < 2.0 and plant_cap_deg > 0):
            raise ValueError("worst_turn %r must be in (0, 1], lead_turn %r in [1, 2), "
                             "plant_cap_deg %r deg above 0" % (worst_turn, lead_turn,
                                                               plant_cap_deg))
        self.worst_turn = worst_turn
        self.lead_turn = lead_turn
        self.plant_cap_rad = math.radians(plant_cap_deg)
        self.trim = bool(trim)
        self.trim_m, self.trim_first = trim_m, trim_first
        self._n_moves = 3
        self._q = _UNITS if self.trim else 1    # heading units in a whole turn
        self.windows = self._windows(path)
        self.refresh()
        self._moves_key = None
        self._moves = None
        self._plan = None       # (window, moves of the half phases from the next one)
        self._peak = None       # the peak the last plan keeps
        self.searches = 0       # counters, for a benchmark
        self.nodes = 0

    # ---- where -----------------------------------------------------------------

    def _radius(self, z_m, side):
        return turning.turning_radius_m(self.model, z_m * 1000.0, side)

    def _windows(self, path):
        """[(s_in, s_goal, lo, hi, left rad, right rad, continuous bound)]: the
        search starts at s_in and ends past s_goal; distances are to the path's part
        in [lo, hi]; left and right: the turns inside. Windows that overlap merge."""
        from .paths import Arc, Line
        segs, starts, ends = path.segments, path.starts, path.ends
        n = len(segs)
        found = []
        for i in range(n):
            s = segs[i]
            if isinstance(s, Line) and i + 1 < n and isinstance(segs[i + 1], Line):
                a = _wrap(segs[i + 1].heading - s.heading)
                if abs(a) < self.min_angle_rad:
                    continue
                r = self._radius(s.z1, 1 if a > 0 else -1)
                if not r <= self.max_radius_m:
                    continue
                c = math.cos(abs(a) / 2)
                need = r * (1 + c) / (2 * c) * math.sin(abs(a) / 2)
                bound = turning.corner_bound_m(r, a)
                s_v = ends[i]
                found.append([s_v - need - self.lead_m - 2 * bound / math.tan(0.3),
                              s_v + need + self.exit_m + bound / math.tan(0.3),
                              max(0.0, a), max(0.0, -a), bound, [(s.z1, a, None)]])
            elif isinstance(s, Arc) and abs(s.sweep) >= self.min_angle_rad:
                a = s.sweep
                r = self._radius(s.z0, 1 if a > 0 else -1)
                if not (s.r < r <= self.max_radius_m):
                    continue
                bound = turning.uturn_bound_m(r, s.r)
                found.append([starts[i] - self.lead_m - bound / math.tan(0.3),
                              ends[i] + self.exit_m + bound / math.tan(0.3),
                              max(0.0, a), max(0.0, -a), bound, [(s.z0, a, s.r)]])
        out = []
        for w in found:
            w[0] = max(0.0, w[0])
            w[1] = min(path.length - 0.05, w[1])
            if out and w[0] <= out[-1][1]:
                last = out[-1]
                last[1] = max(last[1], w[1])
                last[2] += w[2]
                last[3] += w[3]
                last[4] = max(last[4], w[4])
                last[5] = last[5] + w[5]
            else:
                out.append(w)
        return [(w[0], w[1], max(0.0, w[0] - 0.3), min(path.length, w[1] + 0.3),
                 w[2], w[3], w[4], tuple(w[5])) for w in out if w[1] > w[0]]

    def _bound(self, w):
        """The window's continuous bound at the model's turning radius as it is now
        (its turns learned: trackers.RateEstimator), the most of its corners' and
        arcs'."""
        b = 0.0
        for z, a, arc_r in w[7]:
            r = self._radius(z, 1 if a > 0 else -1)
            b = max(b, turning.corner_bound_m(r, a) if arc_r is None else
                    turning.uturn_bound_m(r, arc_r))
        return b

    def refresh(self):
        """Build the path whose nearness orders the moves a search tries: the path
        rounded at the model's turning radius as it is now (turning.rounded, margin 1:
        the continuous bound's construction)."""
        def radius(z_m, side):
            return self._radius(z_m, side)
        self.reference = turning.rounded(self.path, radius, arc_radius_of=radius)
        self._refreshed_at = getattr(self.model, "_scale", None)

    def _moved(self, by=0.02):
        """True where the learned factors (GaitModel.scale) have moved a turning
        radius (stride / turn) by more than `by` since the last refresh."""
        now, was = getattr(self.model, "_scale", None), self._refreshed_at
        if now is None or was is None or now == was:
            return False
        _, l0, r0, s0 = was
        _, l1, r1, s1 = now
        return abs(l0 * s1 / (l1 * s0) - 1.0) > by or abs(r0 * s1 / (r1 * s0) - 1.0) > by

    def window(self, progress):
        """The window progress is in, or None."""
        for w in self.windows:
            if w[0] <= progress < w[1]:
                return w
        return None

    # ---- how -------------------------------------------------------------------

    def _gait_moves(self):
        """The model's half-phase moves (turning._gait_moves), rebuilt when the
        model's figures change (its height, the learned factors)."""
        m = self.model
        k = self.turn_stretch * self.observed
        fl = fr = self.turn_factor
        key = (m.walk_m, m.left_rad, m.right_rad, m.turn_m, m.inward_m, k, fl, fr,
               getattr(m, "height_mm", None))
        if key != self._moves_key:
            self._moves_key = key
            l0, r0 = m.left_rad, m.right_rad
            m.left_rad, m.right_rad = l0 * fl, r0 * fr
            q = self._q
            try:
                moves = [list(h) for h in turning._gait_moves(m, 2 * self.cell_m)]
                self._turns = (m.left_rad / q, m.right_rad / q)
                if self.trim:
                    from .trackers import trim_shares
                    shares = trim_shares(getattr(m, "height_mm", None))
                    for half, gait in ((0, "trim_left"), (1, "trim_right")):
                        moves[half].append(_half_move(m, gait, half, 2 * self.cell_m))
                        # its turn in heading units
                        share = int(shares[half] * q + 0.5)
                        mv = moves[half][_TRIM]
                        moves[half][_TRIM] = (mv[0], mv[1], share * (1 - half),
                                              share * half, mv[4], mv[5])
            finally:
                m.left_rad, m.right_rad = l0, r0
            out = []
            for half in moves:
                row = []
                for mi, (dx, dy, dl, dr, pts, move_m) in enumerate(half):
                    if mi == _OWN:
                        dl, dr = dl * q, dr * q
                    if k != 1.0 and mi in (_OWN, _TRIM):
                        # a turning half phase's way, stretched (its yaw stays the model's)
                        dx, dy, move_m = dx * k, dy * k, move_m * k
                        pts = tuple((px * k, py * k) for px, py in pts)
                    row.append((dx, dy, dl, dr, pts, move_m))
                out.append(tuple(row))
            self._moves = out
        return self._moves

    def plan(self, x, y, yaw, parity, progress):
        """The gait of the next half phase (tripod A's when parity is 0, else B's),
        planned from the pose (x, y, yaw) the robot has at its start; None outside a
        window or where no plan is found (the caller decides then)."""
        w = self.window(progress)
        if w is None:
            self._plan = None
            return None
        moves = self._gait_moves()
        th_l, th_r = self._turns
        if not (th_l > 0 and th_r > 0):
            return None
        index = self.path.index()
        lo, hi = w[2], w[3]
        prev = self._plan
        if self.relearn and self._moved():
            # planned at the turning circle learned so far (the search's reference
            # and its ladder's bound)
            self.refresh()
        self._p0 = max(self._bound(w) if self.relearn else w[6], 0.01)

        m = self.inside_m if (w[4] > 0) != (w[5] > 0) else 0.0
        inside = 1.0 if w[4] > 0 else -1.0      # a left turn's inside is on the left
        segs = self.path.segments
        room = self.inside_room

        def near(px, py):
            d2, s, i, _, _ = index.nearest(px, py, lo, hi)
            d = math.sqrt(d2)
            if m:
                # as kept_m, inline (the search's innermost call)
                if segs[i].local(px, py)[1] * inside <= 0.0:
                    d += m
                elif room:
                    d = abs(d - m)
            return d, s

        d0, s0 = near(x, y)
        ctx = (x, y, yaw, parity, d0, s0, w, moves, th_l, th_r, near)
        best = None
        same = prev is not None and prev[0] is w and prev[2] == 1 - parity
        if same and len(prev[1]) > 1:
            shifted = prev[1][1:]
            peak = self._check(ctx, shifted)
            if peak is not None:
                best = (peak, shifted)
        band = self.band_m
        full = len(moves[0])
        self._n_moves = full if best is not None or self.trim_first else 3
        if best is not None and self.retry_nodes:
            # lower, from the last plan on: the ladder's rungs below its peak
            p0 = self._p0
            for f in self.ladder:
                if p0 * f >= best[0] - self.step_m:
                    break
                found = self._search(ctx, p0 * f, best[1], self.retry_nodes, band)
                if found is not None:
                    best = found
                    break
        if best is not None:
            # a step lower, from the last plan on
            self._n_moves = full
            found = self._search(ctx, best[0] - max(self.step_m, 0.05 * best[0]), best[1],
                                 self.max_nodes, band)
            if found is not None:
                best = found
        else:
            # a new window, or the last plan no longer reaches the exit: the least
            # peak of the ladder from the continuous bound (or the last peak) up
            p0 = self._p0
            if same and self._peak is not None and self._peak > p0:
                p0 = self._peak
            hint = prev[1][1:] if same else None
            for f in self.ladder:
                best = self._search(ctx, p0 * f, hint, self.max_nodes, band)
                if best is not None:
                    break
            if best is None:
                best = self._search(ctx, p0 * self.ladder[-1], hint, self.max_nodes, 2 * band)
        if best is None:
            self._plan = None
            return None
        self._peak, plan = best
        self._plan = (w, plan, parity)
        return _NAMES[parity][plan[0]]

    def _plants(self):
        """The turn factors of the plants a plan must also keep its peak on, beside
        the model (worst_turn, lead_turn; those at 1 are the model itself)."""
        return tuple(f for f in (self.worst_turn, self.lead_turn) if f != 1.0)

    def _plant_yaw(self, yaw0, turned, f):
        """The heading of a plant whose turns are f of the model's, after the model
        has turned `turned` from yaw0: within plant_cap_rad of the model's."""
        off = turned * (f - 1.0)
        cap = self.plant_cap_rad
        return yaw0 + turned + (cap if off > cap else (-cap if off < -cap else off))

    def _plant_move(self, yaw0, turned, f, at, dx, dy):
        """Where that plant goes from `at` with the move (dx, dy) of the body's frame."""
        yaw = self._plant_yaw(yaw0, turned, f)
        c, sn = math.cos(yaw), math.sin(yaw)
        return at[0] + dx * c - dy * sn, at[1] + dx * sn + dy * c

    def kept_m(self, d, on_inside, m):
        """The distance a search keeps for a point d from the path, on the turn's
        inside or not, where the window's distances are shifted m toward the inside:
        on the outside d + m (a margin where the swing out and a turn that lags put
        the peak); on the inside d itself, or with inside_room the distance to the
        shifted path, |d - m| (the inside given the margin as room: a robot that
        turns tighter than its model cuts the corner by that much more)."""
        if not on_inside:
            return d + m
        return abs(d - m) if self.inside_room else d

    def _limit(self, d0, peak, k):
        """The distance allowed after k half phases: the peak, or, from a pose
        farther off, a way back to it at converge_m a half phase."""
        return max(peak, d0 - self.converge_m * (k - 1))

    def _goal(self, s, yaw, w, th_l, th_r):
        return s >= w[1] and abs(_wrap(yaw - self.path.at(s)[2])) <= \
            max(th_l, th_r) * self._q / 2 + 1e-9

    def _step(self, ctx, x, y, c, sn, move, k, peak, d):
        """The pose after a move from (x, y) at heading (c, sn) as step k; None where
        it leaves the allowed distance anywhere along it; else (x, y, d, s)."""
        _, _, _, _, d0, _, _, _, _, _, near = ctx
        dx, dy, _, _, pts, move_m = move
        nx, ny = x + dx * c - dy * sn, y + dx * sn + dy * c
        if move_m:
            d1, s1 = near(nx, ny)
        else:
            return nx, ny, d, None
        lim = self._limit(d0, peak, k)
        if d1 > lim:
            return None
        if (d + d1 + move_m) / 2 > lim:
            for px, py in pts[:-1]:
                if near(x + px * c - py * sn, y + px * sn + py * c)[0] > lim:
                    return None
        return nx, ny, d1, s1

    def _check(self, ctx, plan):
        """The least peak with which `plan` (from the context's pose) reaches the
        goal, or None where it does not (past the converging steps: _limit)."""
        x, y, yaw0, parity, d0, s, w, moves, th_l, th_r, near = ctx
        kl = kr = 0
        peak = 0.0
        plants = self._plants()
        others = [(x, y)] * len(plants)
        for k, mi in enumerate(plan):
            yaw = yaw0 + kl * th_l - kr * th_r
            if k > 0 and self._goal(s, yaw, w, th_l, th_r):
                return peak
            dx, dy, dl, dr, pts, move_m = moves[parity][mi]
            c, sn = math.cos(yaw), math.sin(yaw)
            if move_m:
                free = d0 - self.converge_m * k
                for px, py in pts:
                    d, s1 = near(x + px * c - py * sn, y + px * sn + py * c)
                    if d > free and d > peak:
                        peak = d
                s = s1
                x, y = x + dx * c - dy * sn, y + dx * sn + dy * c
                for j, fw in enumerate(plants):
                    others[j] = wx, wy = self._plant_move(yaw0, kl * th_l - kr * th_r, fw,
                                                          others[j], dx, dy)
                    d = near(wx, wy)[0]
                    if d > free and d > peak:
                        peak = d
            kl += dl
            kr += dr
            parity = 1 - parity
        yaw = yaw0 + kl * th_l - kr * th_r
        return peak if self._goal(s, yaw, w, th_l, th_r) else None

    def _search(self, ctx, peak, hint, max_nodes, band_m=1.0):
        """A plan that keeps `peak` and reaches the goal, as (peak, moves), depth
        first (the hint's moves first, then the nearer to the path), within
        max_nodes states; or None."""
        x0, y0, yaw0, parity0, d0, s0, w, moves, th_l, th_r, near = ctx
        self.searches += 1
        max_l = int(w[4] / th_l + 0.999) + 3 * self._q
        max_r = int(w[5] / th_r + 0.999) + 3 * self._q
        cell = self.cell_m
        conv_k = int(max(0.0, d0 - peak) / self.converge_m) + 2
        plants = self._plants()
        nodes = [(x0, y0, 0, 0, parity0, 0, d0, s0, -1, -1, True,
                  ((x0, y0),) * len(plants))]
        stack = [0]
        seen = set()
        trig = {}
        budget = max_nodes
        ref_near = self.reference.index().nearest
        ref_at = self.reference.at
        rd0 = math.sqrt(ref_near(x0, y0, 0.0, 1e9)[0])
        band2 = band_m * band_m
        while stack:
            i = stack.pop()
            budget -= 1
            if budget < 0:
                break
            x, y, kl, kr, parity, k, d, s, _, _, on_hint, others = nodes[i]
            cs = trig.get((kl, kr))
            if cs is None:
                yaw = yaw0 + kl * th_l - kr * th_r
                cs = trig[(kl, kr)] = (math.cos(yaw), math.sin(yaw), yaw)
            c, sn, yaw = cs
            if k > 0 and self._goal(s, yaw, w, th_l, th_r):
                plan = []
                while nodes[i][8] >= 0:
                    plan.append(nodes[i][9])
                    i = nodes[i][8]
                plan.reverse()
                self.nodes += max_nodes - budget
                return peak, plan
            if k >= self.max_depth:
                continue
            kids = []
            for mi, mv in enumerate(moves[parity]):
                if mi >= self._n_moves:
                    break
                nl, nr = kl + mv[2], kr + mv[3]
                if nl > max_l or nr > max_r:
                    continue
                out = self._step(ctx, x, y, c, sn, mv, k + 1, peak, d)
                if out is None:
                    continue
                nx, ny, d1, s1 = out
                nothers = others
                if plants and mv[5]:
                    # the other plants: the same move from each one's own pose and
                    # heading (its turns so far times its factor)
                    lim = self._limit(d0, peak, k + 1)
                    nothers = []
                    for j, fw in enumerate(plants):
                        wx, wy = self._plant_move(yaw0, kl * th_l - kr * th_r, fw,
                                                  others[j], mv[0], mv[1])
                        if near(wx, wy)[0] > lim:
                            break
                        nothers.append((wx, wy))
                    if len(nothers) < len(plants):
                        continue
                    nothers = tuple(nothers)
                key = (int(math.floor(nx / cell)), int(math.floor(ny / cell)), nl, nr,
                       1 - parity, min(k + 1, conv_k))
                if key in seen:
                    continue
                seen.add(key)
                hinted = on_hint and hint is not None and k < len(hint) and hint[k] == mi
                rd2, rs, _, _, _ = ref_near(nx, ny, 0.0, 1e9)
                lim = rd0 - self.converge_m * k
                if rd2 > band2 and (lim < 0.0 or rd2 > lim * lim):
                    continue
                nyaw = yaw + (mv[2] * th_l - mv[3] * th_r)
                order = math.sqrt(rd2) + self.heading_m * abs(_wrap(nyaw - ref_at(rs)[2]))
                if k > 0 and _GAIT[parity][mi] != _GAIT[1 - parity][nodes[i][9]]:
                    order += self.switch_m
                if mi == _TRIM:
                    order += self.trim_m
                kids.append((0 if hinted else 1, order + (1e-6 if mi == _STAND else 0.0),
                             (nx, ny, nl, nr, 1 - parity, k + 1, d1,
                              s if s1 is None else s1, i, mi, hinted, nothers)))
            kids.sort(key=lambda t: (t[0], t[1]))
            for kid in reversed(kids):
                nodes.append(kid[2])
                stack.append(len(nodes) - 1)
        self.nodes += max_nodes - max(budget, 0)
        return None
