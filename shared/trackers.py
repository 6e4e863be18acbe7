"""Trajectory trackers: poses in (about 100 Hz), gait decisions out (10 Hz).

Both trackers take the same inputs (``on_pose``) and give the same output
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

Both stop at the path's end, and stop the robot (and say why) when poses stop
arriving for longer than ``pose_timeout_s``, resuming when they return.
"""
import math

from . import gaits
from .paths import Projector

STOP = "stop"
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
                 turn_mm_s=12.25):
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


class _Tracker:
    name = "?"

    def __init__(self, path, corridor_m=0.05, pose_timeout_s=0.5, decision_hz=10.0):
        if not corridor_m > 0:
            raise ValueError("corridor must be > 0 m, got %r" % (corridor_m,))
        if not pose_timeout_s > 0:
            raise ValueError("pose timeout must be > 0 s")
        self.path = path
        self.corridor_m = corridor_m
        self.pose_timeout_s = pose_timeout_s
        self.decision_period_s = 1.0 / decision_hz
        self.projector = Projector(path)
        self.pose = None        # (t_s, x, y, yaw)
        self.gait = "walk"
        self.done = False

    def on_pose(self, t_s, x_m, y_m, yaw_rad):
        """A motion-capture pose of the body centre (world frame). Bad values are
        refused (ValueError) and change nothing."""
        for v in (t_s, x_m, y_m, yaw_rad):
            if not isinstance(v, (int, float)) or v != v or abs(v) == float("inf"):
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
        if self.done or proj.beyond_end:
            self.done = True
            return Decision(t_s, STOP, height_mm, "end_reached", proj, self.pose)
        gait, why = self._choose(x, y, yaw, proj)
        self.gait = gait
        return Decision(t_s, gait, height_mm, why, proj, self.pose)


class CorridorTracker(_Tracker):
    name = "corridor"

    def _choose(self, x, y, yaw, proj):
        e = proj.cross_track
        if self.gait == "left" and e < 0:
            return "left", "returning to the path"
        if self.gait == "right" and e > 0:
            return "right", "returning to the path"
        if e < -self.corridor_m:
            return "left", "outside the right boundary"
        if e > self.corridor_m:
            return "right", "outside the left boundary"
        return "walk", "inside the corridor"


class PursuitTracker(_Tracker):
    name = "pursuit"

    def __init__(self, path, corridor_m=0.05, pose_timeout_s=0.5, decision_hz=10.0,
                 lookahead_m=0.25, latency_cycles=0.5, turn_on_rad=0.09,
                 turn_off_rad=0.03, dwell_s=None, model=None):
        _Tracker.__init__(self, path, corridor_m, pose_timeout_s, decision_hz)
        self.model = model or GaitModel()
        # a gait cannot change faster than every half phase: hold a change that long
        self.dwell_s = self.model.phase_s / 2 if dwell_s is None else dwell_s
        self._changed_s = None
        self.lookahead_m = lookahead_m
        self.latency_cycles = latency_cycles
        self.turn_on_rad = turn_on_rad
        self.turn_off_rad = turn_off_rad

    def _choose(self, x, y, yaw, proj):
        t = self.pose[0]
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


class HorizonTracker(_Tracker):
    name = "horizon"

    def __init__(self, path, corridor_m=0.05, pose_timeout_s=0.5, decision_hz=10.0,
                 horizon_cycles=6, switch_cost=4.0, replan_s=1.0, model=None):
        _Tracker.__init__(self, path, corridor_m, pose_timeout_s, decision_hz)
        self.model = model or GaitModel()
        self.switch_cost = switch_cost
        self.replan_s = replan_s
        self._changed_s = None
        self._planned_s = None
        self._plan = None
        # the body's yaw wobbles by several degrees within a cycle (the tripods' sides
        # fill at different rates): plan on its mean over the last cycle
        self._yaw_n = max(1, int(round(self.model.phase_s * decision_hz)))
        self._yaw_c = []
        self._yaw_s = []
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
        self.plans = plans

    def _dwell_s(self):
        """How long the running gait is held: a full cycle for a turn, half for walking."""
        return self.model.phase_s * (1.0 if self.gait in ("left", "right") else 0.5)

    def _score(self, plan, x, y, yaw, progress):
        """Predicted sum of |cross-track| in corridor widths, plus a price per switch."""
        cost = 0.0
        prev = self.gait
        for g in plan:
            if g != prev:
                cost += self.switch_cost
                prev = g
            x, y, yaw = self.model.advance(x, y, yaw, g, 0.5)
            p = self.projector.peek(x, y, progress, window_m=0.6)
            progress = p.progress
            cost += abs(p.cross_track) / self.corridor_m
            if p.beyond_end:
                break
        return cost

    def _mean_yaw(self, yaw):
        c, s = self._yaw_c, self._yaw_s
        c.append(math.cos(yaw))
        s.append(math.sin(yaw))
        if len(c) > self._yaw_n:
            c.pop(0)
            s.pop(0)
        return math.atan2(sum(s), sum(c))

    def _choose(self, x, y, yaw, proj):
        t = self.pose[0]
        yaw = self._mean_yaw(yaw)
        if self._changed_s is not None and t - self._changed_s < self._dwell_s():
            return self.gait, "holding the last change"
        if self._plan is None or t - self._planned_s >= self.replan_s:
            best, best_cost = None, None
            for plan in self.plans:
                c = self._score(plan, x, y, yaw, proj.progress)
                if best_cost is None or c < best_cost:
                    best, best_cost = plan, c
            self._plan, self._planned_s = best, t
        gait = self._plan[0]
        if gait != self.gait:
            self._changed_s = t
            self._plan = None
        return gait, "plan starts with %s" % gait


TRACKERS = {"corridor": CorridorTracker, "horizon": HorizonTracker, "pursuit": PursuitTracker}


def make(name, path, **kw):
    try:
        cls = TRACKERS[name]
    except KeyError:
        raise ValueError("unknown tracker %r; one of %s" % (name, ", ".join(sorted(TRACKERS))))
    return cls(path, **kw)
