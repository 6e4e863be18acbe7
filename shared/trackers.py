"""Trajectory trackers: poses in (about 100 Hz), gait decisions out (10 Hz).

The three trackers take the same inputs (``on_pose``) and give the same output
(``decide`` -> a Decision: gait, desired body height, why), and are chosen by name:

* ``corridor``: the paper's method. Inside the corridor walk; outside its right
  boundary turn left until the centre crosses the path; outside the left, right.
* ``horizon``: anticipates. Every decision it searches gait plans over a finite
  horizon (turn left or right for 1..N half phases, then walk; or walk on) with a
  kinematic model of the gaits (distance and turn per cycle), scores each by the
  predicted cross-track and heading errors plus a price per gait switch, and starts
  the best plan's first gait. A change is held for a half phase, the fastest the
  gait scheduler can follow.
* ``pursuit``: pure pursuit of a look-ahead point from the pose predicted at the next
  half-phase boundary, quantized to walk/left/right with hysteresis.

Each stops at the path's end, and stops the robot (and says why) when poses stop
arriving for longer than ``pose_timeout_s``, resuming when they return.
"""
import math

from . import gaits
from .paths import Projector

STOP = "stop"
_isfinite = math.isfinite

CORRIDOR_M = 0.05      # the paper's corridor (m): every default corridor is this one

GAIT_OF = {"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT, STOP: gaits.VENT}


class Decision:
    __slots__ = ("t_s", "gait", "height_mm", "reason", "projection", "pose")

    def __init__(self, t_s, gait, height_mm, reason, projection, pose):
        self.t_s, self.gait, self.height_mm, self.reason = t_s, gait, height_mm, reason
        self.projection, self.pose = projection, pose


class GaitModel:
    """What one clock phase of each gait does: the paper's figures by default (turning
    moves forward during only half the phase, so at half the walking speed)."""

    def __init__(self, phase_s=6.6, walk_mm_s=24.5, turn_deg_per_cycle=10.0,
                 turn_mm_s=8.4):
        self.phase_s = phase_s
        self.walk_m = walk_mm_s * phase_s / 1000.0
        self.turn_rad = math.radians(turn_deg_per_cycle)
        self.turn_m = turn_mm_s * phase_s / 1000.0

    def advance(self, x, y, yaw, gait, cycles):
        """Pose after `cycles` clock phases of `gait` (a unicycle on an arc)."""
        if gait == "walk":
            d, dyaw = self.walk_m * cycles, 0.0
        elif gait in ("left", "right"):
            d = self.turn_m * cycles
            dyaw = self.turn_rad * cycles * (1 if gait == "left" else -1)
        else:
            return x, y, yaw
        mid = yaw + dyaw / 2
        return x + d * math.cos(mid), y + d * math.sin(mid), yaw + dyaw


def _wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


END_RULES = ("tolerance", "paper")
TERMINAL = ("end_reached", "missed_end", "stalled")


class _Tracker:
    """The common part: pose intake, the pose timeout, the end and stall rules.

    The end (end_rule "tolerance", the default): within end_tolerance_m of the final
    waypoint, with the progress along the path (which only grows, in order) within
    end_tolerance_m of its length; past the end line any farther away is
    "missed_end". end_rule "paper": crossing the line through the end, perpendicular
    to the path, as the paper's experiments stop. No progress of 1 cm for stall_s of
    the poses' clock: "stalled". Each of these stops the robot for good."""
    name = "?"

    def __init__(self, path, corridor_m=CORRIDOR_M, pose_timeout_s=0.5, decision_hz=10.0,
                 end_rule="tolerance", end_tolerance_m=0.15, stall_s=60.0):
        if not corridor_m > 0:
            raise ValueError("corridor must be > 0 m, got %r" % (corridor_m,))
        if not pose_timeout_s > 0:
            raise ValueError("pose timeout must be > 0 s")
        if end_rule not in END_RULES:
            raise ValueError("end rule must be one of %s" % ", ".join(END_RULES))
        if not end_tolerance_m > 0 or not stall_s > 0:
            raise ValueError("end tolerance and stall time must be > 0")
        self.path = path
        self.corridor_m = corridor_m
        self.pose_timeout_s = pose_timeout_s
        self.decision_period_s = 1.0 / decision_hz
        self.end_rule, self.end_tolerance_m, self.stall_s = end_rule, end_tolerance_m, stall_s
        self.projector = Projector(path)
        self.pose = None        # (t_s, x, y, yaw)
        self.gait = "walk"
        self.done = None        # the terminal reason, once there is one
        self._best = (None, -1.0)     # (t_s, progress) when progress last grew 1 cm

    def on_pose(self, t_s, x_m, y_m, yaw_rad):
        """A motion-capture pose of the body centre (world frame). Bad values are
        refused (ValueError) and change nothing."""
        try:
            ok = _isfinite(t_s) and _isfinite(x_m) and _isfinite(y_m) and _isfinite(yaw_rad)
        except TypeError:           # not a number at all
            ok = False
        if not ok:
            raise ValueError("pose values must be finite numbers")
        if self.pose is not None and t_s < self.pose[0]:
            raise ValueError("pose from the past (%.3f s < %.3f s)" % (t_s, self.pose[0]))
        self.pose = (t_s, x_m, y_m, yaw_rad)

    def decide(self, t_s):
        if self.pose is None or t_s - self.pose[0] > self.pose_timeout_s:
            return Decision(t_s, STOP, None, "pose_timeout", None, self.pose)
        _, x, y, yaw = self.pose
        proj = self.projector.project(x, y)
        height_mm = proj.z * 1000.0
        if self.done is None:
            self.done = self._terminal(t_s, proj)
        if self.done is not None:
            return Decision(t_s, STOP, height_mm, self.done, proj, self.pose)
        gait, why = self._choose(x, y, yaw, proj)
        self.gait = gait
        return Decision(t_s, gait, height_mm, why, proj, self.pose)

    def _terminal(self, t_s, proj):
        tol = self.end_tolerance_m
        if self.end_rule == "paper":
            if proj.beyond_end:
                return "end_reached"
        elif proj.progress >= self.path.length - tol and proj.to_end <= tol:
            return "end_reached"
        elif proj.beyond_end and proj.to_end > tol:
            return "missed_end"
        if self._best[0] is None or proj.progress >= self._best[1] + 0.01:
            self._best = (t_s, proj.progress)
        elif t_s - self._best[0] > self.stall_s:
            return "stalled"
        return None


class _YawFilter:
    """The body's yaw wobbles by several degrees within a cycle (the tripods' sides fill
    at different rates): its mean over the last cycle, advanced by half a cycle of the
    running gait's nominal turn rate (the mean lags by that much)."""

    def __init__(self, model, decision_hz):
        self.model = model
        self.n = max(1, int(round(model.phase_s * decision_hz)))
        self.c = []
        self.s = []

    def __call__(self, yaw, gait):
        c, s = self.c, self.s
        c.append(math.cos(yaw))
        s.append(math.sin(yaw))
        if len(c) > self.n:
            c.pop(0)
            s.pop(0)
        mean = math.atan2(sum(s), sum(c))
        if gait in ("left", "right") and len(c) == self.n:
            mean += self.model.turn_rad / 2 * (1 if gait == "left" else -1)
        return mean


class CorridorTracker(_Tracker):
    """The paper's rule, on the true signed distance (a robot past a corner is not on
    the path), with the return turn bounded: once heading into the path at
    max_return_rad or more it walks straight in instead of turning on (without the
    bound it circles a path that curves away as fast as it turns)."""
    name = "corridor"

    def __init__(self, path, max_return_rad=math.radians(60), **common):
        _Tracker.__init__(self, path, **common)
        self.max_return_rad = max_return_rad

    def _choose(self, x, y, yaw, proj):
        e = proj.signed
        he = _wrap(yaw - proj.heading)          # + turned left of the path's direction
        if e < 0 and (self.gait == "left" or e < -self.corridor_m):
            if he >= self.max_return_rad:
                return "walk", "heading back to the path"
            return "left", ("returning to the path" if self.gait == "left"
                            else "outside the right boundary")
        if e > 0 and (self.gait == "right" or e > self.corridor_m):
            if he <= -self.max_return_rad:
                return "walk", "heading back to the path"
            return "right", ("returning to the path" if self.gait == "right"
                             else "outside the left boundary")
        return "walk", "inside the corridor"


class PursuitTracker(_Tracker):
    """Pure pursuit of a point lookahead_m ahead on the path, seen from the pose
    predicted at the next half-phase boundary, on the filtered yaw; quantized to
    walk/left/right with hysteresis and held for half a phase."""
    name = "pursuit"

    def __init__(self, path, lookahead_m=0.25, latency_cycles=0.5, turn_on_rad=0.09,
                 turn_off_rad=0.03, dwell_s=None, model=None, **common):
        _Tracker.__init__(self, path, **common)
        self.model = model or GaitModel()
        # a gait cannot change faster than every half phase: hold a change that long
        self.dwell_s = self.model.phase_s / 2 if dwell_s is None else dwell_s
        self._changed_s = None
        self.lookahead_m = lookahead_m
        self.latency_cycles = latency_cycles
        self.turn_on_rad = turn_on_rad
        self.turn_off_rad = turn_off_rad
        self._yaw = _YawFilter(self.model, 1.0 / self.decision_period_s)

    def _choose(self, x, y, yaw, proj):
        t = self.pose[0]
        yaw = self._yaw(yaw, self.gait)
        if self._changed_s is not None and t - self._changed_s < self.dwell_s:
            return self.gait, "holding the last change"
        gait, why = self._steer(x, y, yaw, proj)
        if gait != self.gait:
            self._changed_s = t
        return gait, why

    def _steer(self, x, y, yaw, proj):
        # where the robot will be when the next gait can start
        px, py, pyaw = self.model.advance(x, y, yaw, self.gait, self.latency_cycles)
        s_ahead = min(self.path.length, proj.s + self.lookahead_m)
        gx, gy, _, _ = self.path.at(s_ahead)
        if s_ahead >= self.path.length:   # past the end: aim along the last direction
            ex, ey, h, _ = self.path.end()
            gx, gy = ex + self.lookahead_m * math.cos(h), ey + self.lookahead_m * math.sin(h)
        alpha = _wrap(math.atan2(gy - py, gx - px) - pyaw)
        on, off = self.turn_on_rad, self.turn_off_rad
        if self.gait == "left":
            return ("left", "steering left") if alpha > off else ("walk", "aligned")
        if self.gait == "right":
            return ("right", "steering right") if alpha < -off else ("walk", "aligned")
        if alpha > on:
            return "left", "look-ahead point to the left"
        if alpha < -on:
            return "right", "look-ahead point to the right"
        return "walk", "look-ahead point ahead"


_PLAN_WINDOW_M = 0.6      # how far ahead of a plan's progress its next point is searched


class HorizonTracker(_Tracker):
    """Receding horizon over gait plans, on the gait model. A plan's cost, per half
    phase: the predicted true distance to the path (in corridor widths), plus
    corridor_price per width outside the corridor, minus progress_gain per walking
    half phase's worth of progress along the path; plus switch_cost per gait change
    and, at the horizon's end, the heading error against the path there (so a corner
    beyond the horizon is turned into in time). A plan that reaches the end stops
    there: each remaining step costs its miss beyond half the end tolerance (a plan
    that passes the end far off is not cheaper for having fewer steps). Half: a
    margin for the gait model's error; aiming at the tolerance's edge, a plan that
    creeps into it by turning beats paying a switch back to walking, and the robot
    misses the end (tools/bench_zigzags.py counts the misses over random zig-zags)."""
    name = "horizon"

    def __init__(self, path, horizon_cycles=6, switch_cost=10.0, replan_s=1.0, model=None,
                 corridor_price=2.0, progress_gain=1.0, heading_cost=3.0, **common):
        _Tracker.__init__(self, path, **common)
        self.model = model or GaitModel()
        self.switch_cost = switch_cost
        self.replan_s = replan_s
        self.corridor_price = corridor_price
        self.progress_gain = progress_gain
        self.heading_cost = heading_cost
        self._changed_s = None
        self._planned_s = None
        self._plan = None
        self._yaw = _YawFilter(self.model, 1.0 / self.decision_period_s)
        # plans in half phases: walk on; or (after 0, 1, 2 or 4 half phases of walking)
        # turn for whole cycles, then walk. A left turn bends only in tripod A's half
        # and a right turn only in B's: one full sequence turns ~10 deg.
        h = 2 * horizon_cycles
        plans = [("walk",) * h]
        for g in ("left", "right"):
            for wait in (0, 1, 2, 4):
                for n in range(1, horizon_cycles + 1):
                    if wait + 2 * n <= h:
                        plans.append(("walk",) * wait + (g,) * (2 * n) +
                                     ("walk",) * (h - wait - 2 * n))
            plans.append((g,) * h)               # a turn all the way
        self.plans = plans
        # the plans as a tree of shared prefixes: each prefix is predicted once
        self._tree = {}
        for i, plan in enumerate(plans):
            node = self._tree
            for g in plan:
                node = node.setdefault(g, [[], {}])
                node[0].append(i)
                node = node[1]

    def _dwell_s(self):
        """How long the running gait is held: a full cycle for a turn, half for walking."""
        return self.model.phase_s * (1.0 if self.gait in ("left", "right") else 0.5)

    def _costs(self, x, y, yaw, progress):
        """Every plan's cost, walking the tree of shared prefixes: each prefix is
        predicted once (a third of the predictions of scoring the plans one by one)."""
        costs = [None] * len(self.plans)
        self._walk(self._tree, x, y, yaw, progress, 0.0, self.gait, 0, len(self.plans[0]),
                   costs, self._constants())
        return costs

    def _constants(self):
        """What every node of a plan walk reads, looked up once per walk."""
        step_m = self.model.walk_m / 2
        return (self.corridor_m, step_m, self.end_tolerance_m, self.path.length,
                self.switch_cost, self.progress_gain, self.corridor_price,
                self.heading_cost, self.model.turn_rad, self.model.advance,
                self.projector.plan_point, max(self.progress_gain, 0.0) / step_m)

    def _prunable(self):
        """Every cost term but progress is >= 0, so a subtree can be bounded (see
        _best_plan): the prices must not be negative."""
        return self.switch_cost >= 0 and self.corridor_price >= 0 and self.heading_cost >= 0

    def _walk(self, tree, x, y, yaw, progress, cost, prev, k, h, costs, const, best=None):
        """Score the plans under `tree` from a node at depth k into costs[plan]. With
        `best` ([cost, plan index] of the best plan scored so far), a subtree none of
        whose plans can beat it is skipped (its costs stay None): the rest of a plan
        costs at least -gain x the progress still possible / step, and progress
        grows at most _PLAN_WINDOW_M a step and never past the path's end."""
        (w, step_m, tol, length, switch_cost, gain, price, h_cost, turn, advance, point,
         reach) = const
        aim = tol / 2             # where a plan counts as arrived (see the docstring)
        for g, (idx, sub) in tree.items():
            c = cost
            if g != prev:
                c += switch_cost
            nx, ny, nyaw = advance(x, y, yaw, g, 0.5)
            p_progress, p_distance, beyond, to_end, heading = point(nx, ny, progress,
                                                                    _PLAN_WINDOW_M)
            c -= gain * (p_progress - progress) / step_m
            c += p_distance / w
            if p_distance > w:
                c += price * (p_distance - w) / w
            if beyond or (to_end <= aim and p_progress >= length - tol):
                miss = max(0.0, to_end - aim)
                c = c + (h - k - 1) * (miss / w)
            elif k + 1 == h:
                c += h_cost * abs(_wrap(nyaw - heading)) / turn
            else:
                if best is not None and c - reach * min(
                        length - p_progress, (h - k - 1) * _PLAN_WINDOW_M) > best[0] + 1e-9:
                    continue            # nothing under here beats the best plan so far
                self._walk(sub, nx, ny, nyaw, p_progress, c, g, k + 1, h, costs, const,
                           best)
                continue
            for i in idx:
                costs[i] = c
            # the first plan of the lowest cost wins, as a scan of every plan picks it
            if best is not None and (c < best[0] or (c == best[0] and idx[0] < best[1])):
                best[0] = c
                best[1] = idx[0]

    def _best_plan(self, x, y, yaw, progress):
        """The plan a scan of every plan's cost picks (the first of the lowest cost),
        with the subtrees that cannot hold it skipped."""
        if not self._prunable():
            costs = self._costs(x, y, yaw, progress)
            return self.plans[costs.index(min(costs))]
        best = [math.inf, -1]
        self._walk(self._tree, x, y, yaw, progress, 0.0, self.gait, 0, len(self.plans[0]),
                   [None] * len(self.plans), self._constants(), best)
        return self.plans[best[1]]

    def _choose(self, x, y, yaw, proj):
        t = self.pose[0]
        yaw = self._yaw(yaw, self.gait)
        if self._changed_s is not None and t - self._changed_s < self._dwell_s():
            return self.gait, "holding the last change"
        if self._plan is None or t - self._planned_s >= self.replan_s:
            self._plan, self._planned_s = self._best_plan(x, y, yaw, proj.progress), t
        gait = self._plan[0]
        if gait != self.gait:
            self._changed_s = t
            self._plan = None
        return gait, "plan starts with %s" % gait


TRACKERS = {"corridor": CorridorTracker, "horizon": HorizonTracker, "pursuit": PursuitTracker}
DEFAULT = "horizon"      # the best over the paper's paths and arbitrary ones (README)


def make(name, path, **kw):
    try:
        cls = TRACKERS[name]
    except KeyError:
        raise ValueError("unknown tracker %r; one of %s" % (name, ", ".join(sorted(TRACKERS))))
    return cls(path, **kw)
