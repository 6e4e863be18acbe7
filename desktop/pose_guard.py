"""Which motion-capture poses `sorx track` believes: every pose is checked against
this computer's receive clock, against how fast the robot can move, and against what
the gait it was commanded makes it do.

- The clock: a pose carries the server's timestamp t_s and its receive time rx_s (the
  source's monotonic clock). The server's clock runs `rate` times the receive clock
  (1 for Motive; X for the twin served at --speed X); their offset is anchored at the
  first pose and follows the accepted poses slowly (a server that drifts, or a
  twin that falls behind under load, stays anchored). A pose whose offset differs
  from the anchor by more than `clock_bound_s` (seconds of this computer) is refused
  as a clock fault; a pose no newer than the last accepted one is refused as stale.
  Nothing re-anchors the clock: a stream that stays off it (a Motive restart, a
  clock step, a spoofed stream) is refused until the tracker's loss timeout stops
  the run with reason `mocap_clock`.
- The jump gate: a pose may be no farther from the last accepted pose, nor from the
  accepted poses about 0.1 s and `baseline_s` before it, than `gate_factor` times
  the gait model's walking speed (its fastest, at any body height its calibration
  states) over the receive-clock time between them, plus
  `noise_m`. The body moves in lurches (the twin: up to 12 mm in 0.1 s and 52 mm in
  0.5 s at a 24.5 mm/s walk, tools/bench_pose_guard.py), so the factor is 5; the
  longer baselines catch a slow drift that every 10 ms step hides.
- The gait model: over the last `window_s` the poses may move no faster sideways
  than one walking speed (no gait moves the body sideways: the twin 13 mm/s at
  most) and no faster forward than 4 walking speeds while a gait that moves was
  commanded in that window (half a phase more for the robot to stop), one walking
  speed otherwise; poses that disagree for longer than `window_s` are a mocap fault
  (`mocap_fault`), even though each passed the gate.
- The yaw gate: a pose's heading may differ from those of the same accepted poses by
  no more than `yaw_factor` times the gait model's fastest turn (its calibration's
  largest turn a cycle, at any body height) over the time between them, up to
  `yaw_lurch_rad`, plus twice that turn over the time (at most 1 s) and
  `yaw_noise_rad`. The body's heading lurches and wobbles (the twin: up to 1 deg in
  10 ms walking, 6.8 deg in 10 ms as its height changes, 4.6 deg in 0.1 s, 11.4 deg
  in 0.5 s, 14 deg in 3.3 s at a 1.9 deg/s turn), so the factor is 20, the lurch 12
  deg and the noise 8.6 deg: a 180-degree flip of a symmetric marker set, or any step
  of the heading over 26 deg, is refused (`yaw`) until the run stops (smaller steps
  fall to the gait model's sideways bound).
- The gait model from below: once moving gaits (walk, left, right) have been
  commanded for `stride_window_s` (one gait cycle) plus half a cycle to start, the
  poses of the last cycle must have gone forward, along their mean heading, at least
  `stride_spread` of the walk's stride (its calibration's shortest, at any body
  height; with a turn among the gaits of that cycle and the half cycle before it,
  not backward beyond `noise_m`) and sideways at most `side_ratio` of the way forward (0.15
  walking, 0.4 with a turn: the twin 0.07 and 0.31 at most over a cycle): a pose
  that freezes, slides back or drifts sideways while the robot is commanded to walk
  is a mocap fault (`mocap_fault`; a robot that is stuck gets the same stop). A turn
  that has stood alone for the cycle and the half cycle before it must move the poses
  of the cycle more than `still_m` or `still_deg` (a frozen pose under a turn); with
  a turn among gaits that change, the poses of two cycles must.
- The progress bound: over the last `progress_window_s` (three gait cycles) the
  believed poses must have gone forward (each step along its heading) at least
  `progress_spread` of what the commanded walks make the body go: the calibration's
  walk at the commanded body height (the paper's figure without gait rates), from
  half a cycle after each change of gait (a change holds the body back), turns
  counting nothing. The spread is 0.7: a robot's legs within 15 % of its calibration
  (0.85) and the losses of the trackers' changes of gait (the twin's healthy runs:
  0.90 of the due over three cycles at the least; legs 15 % short 0.84, slipping
  feet 0.92: tools/bench_pose_guard.py healthy, progress), with a margin for slip.
  A pose that drifts back slowly (a mocap frame that drifts) or a body that slides
  back is a mocap fault; the run's end is believed only if the whole run meets the
  same bound (`end_fault`). The poses cannot tell a drift from a slow robot: a
  drift is named when the robot's own speed less the drift is under the spread of
  its calibration's (a robot as calibrated: over 7.6 mm/s; 15 % long: 11.3).
"""
import collections
import itertools
import math

from sorx import trackers


def _slowest(model, key, now):
    """The least a cycle of the gait does at any body height the model's rates
    state, else its figure."""
    rates = model.rates
    if rates is None:
        return now
    return min(now, min(rates[key]) / 1000.0)


def _fastest_m(model, key, now_m):
    """The farthest a cycle of the gait goes at any body height the model's rates
    state (a bound on the robot, whatever height it walks at), else its figure."""
    rates = model.rates
    if rates is None:
        return now_m
    return max(now_m, max(rates[key]) / 1000.0)


class PoseGuard:
    CLOCK, STALE, JUMP, INVALID, YAW = "clock", "stale", "jump", "invalid", "yaw"
    MOVING = ("walk", "left", "right", "trim_left", "trim_right")

    def __init__(self, rate=1.0, clock_bound_s=0.2, model=None, gate_factor=5.0,
                 noise_m=0.005, baseline_s=0.5, window_s=1.0, follow=0.02,
                 yaw_factor=20.0, yaw_lurch_rad=0.21, yaw_noise_rad=0.15, stride_spread=0.5,
                 side_ratio=(0.15, 0.4), stride_window_s=None, still_m=0.005,
                 still_deg=2.0, progress_window_s=None, progress_spread=0.7):
        self.rate = float(rate)
        self.clock_bound_s = clock_bound_s
        self.model = model or trackers.GaitModel()
        ph = self.model.phase_s
        self.walk_m_s = _fastest_m(self.model, "walk_mm_per_cycle", self.model.walk_m) / ph
        turn_m_s = _fastest_m(self.model, "turn_mm_per_cycle", self.model.turn_m) / ph
        self.speed_m_s = {"walk": self.walk_m_s, "left": turn_m_s, "right": turn_m_s,
                          "trim_left": turn_m_s, "trim_right": turn_m_s}   # (a part of one)
        self.gate_m_s = gate_factor * self.walk_m_s
        m = self.model
        turn_rad = max(m.left_rad, m.right_rad)
        if m.rates is not None:
            turn_rad = max([turn_rad] + [math.radians(v) for k in
                                         ("left_deg_per_cycle", "right_deg_per_cycle")
                                         for v in m.rates[k]])
        self.turn_rad_s = turn_rad / ph
        self.yaw_gate_rad_s = yaw_factor * self.turn_rad_s
        self.yaw_noise_rad, self.yaw_lurch_rad = yaw_noise_rad, yaw_lurch_rad
        self.stride_window_s = ph if stride_window_s is None else stride_window_s
        self.stride_spread, self.side_ratio = stride_spread, side_ratio
        # a turn that has stood for the window and half a cycle more must move the
        # poses of a cycle: the twin's turns spread 16 mm and 7.9 deg a cycle at the
        # least (122-142 mm); a change of gait may hold the body still for a cycle
        self.still_m, self.still_rad = still_m, math.radians(still_deg)
        # a turn's stride is short and changes with the body's height (the twin: 14 mm
        # a cycle at 122 mm, under its calibration's 27): a turn need only not go back
        self.least_m_s = {"walk": _slowest(m, "walk_mm_per_cycle", m.walk_m) / ph,
                          "left": 0.0, "right": 0.0, "trim_left": 0.0, "trim_right": 0.0}
        self._moving_since = None     # when the commanded gaits began all moving
        # the progress bound: the walk's speed by the calibration's height (its own
        # model: the tracker's may be scaled by what it learns from these poses)
        self._heights = trackers.GaitModel(rates=m.rates) if m.rates is not None else None
        self.progress_window_s = 3 * ph if progress_window_s is None else progress_window_s
        self.progress_spread = progress_spread
        self._walk_since = None       # when the commanded walk began (None: not walking)
        self._walk_m_s = 0.0          # the commanded walk's speed at its height
        self._fwd_m = self._due_m = 0.0   # believed forward, and the walks' due, so far
        self._last = None             # the last pose model_fault saw (rt, x, y, yaw)
        self._t0 = None               # the first one's time
        self._progress = collections.deque()     # (rt, fwd_m, due_m) of progress_window_s
        self.least_progress = None    # the least forward / due over a full window seen
        self._stride = collections.deque()       # (rt, x, y, sin, cos) of stride_window_s
        self._still_win = collections.deque()    # the same, of two stride windows
        self._sin = self._cos = 0.0
        self.noise_m = noise_m
        self.baseline_s, self.window_s, self.follow = baseline_s, window_s, follow
        self.offset_s = None          # t_s / rate - rx_s, anchored
        self.last_error_s = 0.0       # the last refused pose's clock error, server s
        self.refused_rate = None      # the server's clock rate the refused poses show
        self.first_error_s = 0.0      # the first refused pose's error since one was believed
        self._refusing = False
        self._accepted = collections.deque()     # (rt, t_s, x, y, yaw) of accepted poses
        self._gaits = collections.deque()        # (rt, gait) as commanded
        self._fast_since = None
        self._win = collections.deque()          # accepted poses of the last window_s
        self.counts = {self.CLOCK: 0, self.STALE: 0, self.JUMP: 0, self.INVALID: 0,
                       self.YAW: 0}
        self.yaw_step_deg = 0.0       # the last refused heading step

    # ---- the clock --------------------------------------------------------------------
    def server_time(self, rx_s):
        """The server's time at receive time rx_s (the run's clock), once anchored."""
        return (rx_s + self.offset_s) * self.rate

    def anchored(self):
        return self.offset_s is not None

    def clock_error_s(self, p):
        return p.t_s / self.rate - p.rx_s - self.offset_s

    # ---- the gait -----------------------------------------------------------------------
    def commanded(self, rx_s, gait, height_mm=None):
        """The gait commanded at receive time rx_s (and its body height, mm, if any)."""
        rt = rx_s * self.rate
        self._gaits.append((rt, gait))
        if gait != "walk":
            self._walk_since = None
        else:
            if self._walk_since is None:
                self._walk_since = rt
            self._walk_m_s = self.walk_speed_m_s(height_mm)
        if gait not in self.MOVING:
            self._moving_since = None
        elif self._moving_since is None:
            self._moving_since = rt

    def _gaits_of(self, rt, span_s):
        """The gaits commanded over the span_s before rt and the half cycle before it
        (the one standing at its start, and those since); the record keeps the longest
        span asked of it (the jump gate's window, the stride window)."""
        g = self._gaits
        half = self.model.phase_s / 2
        keep = rt - max(self.window_s, self.stride_window_s) - half
        while len(g) > 1 and g[1][0] <= keep:
            g.popleft()
        cut, first = rt - span_s - half, 0
        for j, (t, _) in enumerate(g):
            if t > cut:
                break
            first = j
        return [k for _, k in itertools.islice(g, first, None)]

    def walk_speed_m_s(self, height_mm=None):
        """The calibration's walking speed at this body height (its slowest at any
        height, when none is given), else the gait model's figure."""
        ph = self.model.phase_s
        if self._heights is None:
            return self.model.base_walk_m / ph
        if height_mm is None or height_mm != height_mm:
            return _slowest(self.model, "walk_mm_per_cycle", float("inf")) / ph
        return self._heights.at_height(height_mm).base_walk_m / ph

    def _allowed_m_s(self, rt):
        return max([self.speed_m_s.get(k, 0.0) for k in self._gaits_of(rt, self.window_s)]
                   or [0.0])

    # ---- one pose -------------------------------------------------------------------------
    def check(self, p):
        """None if the pose is believed, else why not (CLOCK, STALE, JUMP, INVALID,
        YAW: a heading step)."""
        why = self._check(p)
        if why is not None:
            self.counts[why] += 1
        return why

    def _check(self, p):
        if not p.valid or p.t_s != p.t_s or p.rx_s != p.rx_s:
            return self.INVALID
        if self.offset_s is None:
            self.offset_s = p.t_s / self.rate - p.rx_s
        err = self.clock_error_s(p)
        if abs(err) > self.clock_bound_s:
            self.last_error_s = err * self.rate         # in the server's seconds
            if not self._refusing:                       # a step, or a drifting rate?
                self.first_error_s = self.last_error_s
                self._refusing = True
            if self._accepted:
                rt0, t0 = self._accepted[-1][:2]
                drt = p.rx_s * self.rate - rt0
                if drt > 0.05 * self.rate:
                    self.refused_rate = self.rate * (p.t_s - t0) / drt
            return self.CLOCK
        acc = self._accepted
        rt = p.rx_s * self.rate
        if acc and p.t_s <= acc[-1][1]:
            return self.STALE
        if acc:
            mid = acc[0]
            for e in reversed(acc):          # the newest accepted pose >= 0.1 s old
                if e[0] <= rt - 0.1:
                    mid = e
                    break
            for old in (acc[-1], mid, acc[0]):
                dt = min(max(0.0, rt - old[0]), 1.0)
                if math.hypot(p.x_m - old[2], p.y_m - old[3]) > self.gate_m_s * dt + self.noise_m:
                    return self.JUMP
                dyaw = (p.yaw_rad - old[4] + math.pi) % (2 * math.pi) - math.pi
                if abs(dyaw) > min(self.yaw_gate_rad_s * dt, self.yaw_lurch_rad) + \
                        2 * self.turn_rad_s * dt + self.yaw_noise_rad:
                    self.yaw_step_deg = math.degrees(dyaw)
                    return self.YAW
        self.offset_s += self.follow * err
        self._refusing = False
        acc.append((rt, p.t_s, p.x_m, p.y_m, p.yaw_rad))
        while len(acc) > 2 and acc[1][0] <= rt - self.baseline_s:
            acc.popleft()
        return None

    def model_fault(self, p):
        """A text when the accepted poses have moved otherwise than the commanded
        gaits can for longer than window_s (a mocap fault), else None; call after an
        accepted pose."""
        rt = p.rx_s * self.rate
        slow = self._stride_fault(rt, p)
        if slow is None:
            slow = self._progress_fault(rt, p)
        if slow is not None:
            return slow
        base = self._window_base(rt, p)
        if base is None:
            return None
        dt = rt - base[0]
        dx, dy = p.x_m - base[2], p.y_m - base[3]
        h = math.atan2(math.sin(p.yaw_rad) + math.sin(base[4]),
                       math.cos(p.yaw_rad) + math.cos(base[4]))
        fwd = (dx * math.cos(h) + dy * math.sin(h)) / dt
        lat = abs(-dx * math.sin(h) + dy * math.cos(h)) / dt
        w = self.walk_m_s
        fwd_max = 4 * w if self._allowed_m_s(rt) > 0 else w
        if fwd <= fwd_max and lat <= w:
            self._fast_since = None
            return None
        if self._fast_since is None:
            self._fast_since = rt
        if rt - self._fast_since > self.window_s:
            return ("for %.1f s the poses moved %.0f mm/s forward and %.0f mm/s sideways, "
                    "more than the commanded gaits can (%.0f and %.0f mm/s)" % (
                        rt - self._fast_since, fwd * 1000, lat * 1000, fwd_max * 1000,
                        w * 1000))
        return None

    def _progress_fault(self, rt, p):
        """A text when the poses of the last progress_window_s went forward less than
        progress_spread of what the commanded walks make the body go, else None."""
        last = self._last
        self._last = (rt, p.x_m, p.y_m, p.yaw_rad)
        w = self._progress
        if last is None:
            self._t0 = rt
        else:
            h = math.atan2(math.sin(p.yaw_rad) + math.sin(last[3]),
                           math.cos(p.yaw_rad) + math.cos(last[3]))
            self._fwd_m += (p.x_m - last[1]) * math.cos(h) + (p.y_m - last[2]) * math.sin(h)
            if self._walk_since is not None:
                start = max(last[0], self._walk_since + self.model.phase_s / 2)
                if rt > start:
                    self._due_m += (rt - start) * self._walk_m_s
        w.append((rt, self._fwd_m, self._due_m))
        span = self.progress_window_s
        while len(w) > 2 and w[1][0] <= rt - span:
            w.popleft()
        if rt - w[0][0] < span * 0.99:
            return None
        fwd_m, due_m = self._fwd_m - w[0][1], self._due_m - w[0][2]
        if due_m >= self.least_m_s["walk"] * self.model.phase_s:
            r = fwd_m / due_m
            if self.least_progress is None or r < self.least_progress:
                self.least_progress = r
        return self._progress_text(rt - w[0][0], fwd_m, due_m)

    def _progress_text(self, dt, fwd_m, due_m):
        least_m = self.progress_spread * due_m - self.noise_m
        # at least a cycle of the slowest walk due: less says nothing
        if due_m < self.least_m_s["walk"] * self.model.phase_s or fwd_m >= least_m:
            return None
        return ("in %.1f s the poses went %.0f mm forward; the commanded walks go %.0f mm "
                "in that time by the gait model, a robot at least %.0f mm (%.0f %% of it): "
                "a pose that drifts back (a drifting mocap frame), or a robot that slides "
                "back or is stuck" % (dt, fwd_m * 1000, due_m * 1000, least_m * 1000,
                                      self.progress_spread * 100))

    def end_fault(self):
        """A text when the whole run's believed poses went forward less than the
        progress bound asks of its commanded walks (the end of the path is then not
        believed), else None."""
        if self._last is None:
            return None
        return self._progress_text(self._last[0] - self._t0, self._fwd_m, self._due_m)

    def _window_base(self, rt, p):
        w = self._win
        w.append((rt, p.t_s, p.x_m, p.y_m, p.yaw_rad))
        while len(w) > 2 and w[1][0] <= rt - self.window_s:
            w.popleft()
        if rt - w[0][0] < self.window_s * 0.9:
            return None
        return w[0]

    def _still(self, h, w=None):
        """Whether the poses of the stride window (or w) stayed within still_m of
        position and still_rad of heading (h about their mean): a frozen pose."""
        w = self._stride if w is None else w
        x0, y0 = w[0][1], w[0][2]
        lo = hi = 0.0
        for e in w:
            if abs(e[1] - x0) > self.still_m or abs(e[2] - y0) > self.still_m:
                return False
            d = math.atan2(e[3] * math.cos(h) - e[4] * math.sin(h),
                           e[4] * math.cos(h) + e[3] * math.sin(h))
            lo, hi = min(lo, d), max(hi, d)
            if hi - lo > self.still_rad:
                return False
        return True

    def _stride_fault(self, rt, p):
        """A text when the poses of the last stride_window_s went forward less, or
        sideways more, than the moving gaits commanded all that time make the body
        go (a frozen, backward or sideways pose), else None."""
        w = self._stride
        w.append((rt, p.x_m, p.y_m, math.sin(p.yaw_rad), math.cos(p.yaw_rad)))
        self._sin += w[-1][3]
        self._cos += w[-1][4]
        span = self.stride_window_s
        while len(w) > 2 and w[1][0] <= rt - span:
            old = w.popleft()
            self._sin -= old[3]
            self._cos -= old[4]
        since = self._moving_since
        if since is None or rt - since < span + self.model.phase_s / 2 \
                or rt - w[0][0] < span * 0.99:
            return None
        b = w[0]
        dt = rt - b[0]
        h = math.atan2(self._sin, self._cos)        # the window's mean heading
        dx, dy = p.x_m - b[1], p.y_m - b[2]
        fwd = dx * math.cos(h) + dy * math.sin(h)
        lat = abs(-dx * math.sin(h) + dy * math.cos(h))
        gaits = self._gaits_of(rt, self.stride_window_s)
        gait = min(gaits, key=self.least_m_s.get)
        turned = any(k != "walk" for k in gaits)
        least_m = self.stride_spread * self.least_m_s[gait] * dt - self.noise_m
        side_m = self.side_ratio[turned] * max(fwd, 0.0) + self.noise_m
        still = turned and len(gaits) == 1 and self._still(h)
        # gaits that change (a walk and a turn alternating; a change can hold the
        # body still for a cycle): the poses of two cycles must move
        sw = self._still_win
        sw.append(w[-1])
        while len(sw) > 2 and sw[1][0] <= rt - 2 * span:
            sw.popleft()
        if turned and not still and rt - since >= 2 * span + self.model.phase_s / 2 \
                and rt - sw[0][0] >= 2 * span * 0.99:
            still = self._still(h, sw)
            dt = rt - sw[0][0] if still else dt
        if fwd >= least_m and lat <= side_m and not still:
            return None
        if fwd >= least_m and lat <= side_m:
            return ("in %.1f s with a commanded %s the poses stayed within %.0f mm and %.1f deg; "
                    "every moving gait moves the body more in a cycle (a frozen pose, or a "
                    "stuck robot)" % (dt, gait, self.still_m * 1000,
                                      math.degrees(self.still_rad)))
        return ("in %.1f s of a commanded %s the poses went %.0f mm forward and %.0f mm "
                "sideways; the gait goes at least %.0f mm forward and at most %.0f mm "
                "sideways in that time (a frozen, sliding or drifting pose, or a stuck "
                "robot)" % (dt, gait, fwd * 1000, lat * 1000, least_m * 1000, side_m * 1000))
