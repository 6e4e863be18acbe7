"""Trajectory trackers: poses in (about 100 Hz), gait decisions out (10 Hz).

The trackers take the same inputs (``on_pose``) and give the same output
(``decide`` -> a Decision: gait, desired body height, why), and are chosen by name:

* ``corridor``: the paper's method. Inside the corridor walk; outside its right
  boundary turn left until the centre crosses the path; outside the left, right;
  heading back into the path at CORRIDOR_RETURN_RAD or more, walk straight in.
* ``horizon``: anticipates. Every decision it searches gait plans over a finite
  horizon (turn left or right for 1..N half phases, then walk; or walk on) with a
  kinematic model of the gaits (distance and turn per cycle), scores each by the
  predicted cross-track and heading errors plus a price per gait switch, and starts
  the best plan's first gait. A change is held for a half phase, the fastest the
  gait scheduler can follow.
* ``horizon+corner`` (DEFAULT): ``horizon``, with each sharp corner and U-turn
  planned by a search over half phases for the least peak distance (corner_plan).
* ``pursuit``: pure pursuit of a look-ahead point from the pose predicted at the next
  half-phase boundary, quantized to walk/left/right with hysteresis.

``horizon`` and ``pursuit`` steer on the path with its sharp corners and tight arcs
rounded to the robot's turning circle (sorx.turning: the least peak distance a robot
that cannot turn in place can keep), and are judged and end on the path itself.

Each stops at the path's end, and stops the robot (and says why) when poses stop
arriving for longer than ``pose_timeout_s``, resuming when they return.
"""
import math

from . import corner_plan, gaits, turn_heights, turning
from .paths import Projector, simplified

STOP = "stop"
JOINING = "joining the path"     # the reason of every decision before the path is joined
_isfinite = math.isfinite

PHASE_S = 6.6          # the paper's clock phase (s): calibration.json's gait.phase_s
CORRIDOR_M = 0.05      # the paper's corridor (m): every default corridor is this one
# the heading into the path at which the corridor tracker stops turning back and walks
# in: the paper gives none. Its rule without one (turn until the centre crosses the
# path) crosses at a steeper heading each time; an ideal robot at the paper's gait
# figures gives a line d1 of 0.063 m so, the paper's robot 0.029. 10 deg is the bound
# that gives the line's d1 (fitted: 0.032 +/- 0.021 m on the twin, seeds 0-4), and the
# curve's d2 it predicts is the paper's (tools/twin_gaps.py --d1; docs/twin.md)
CORRIDOR_RETURN_RAD = math.radians(10)
# the steepest return bound, far off the path (without one the rule circles a path that
# curves away as fast as it turns)
CORRIDOR_STEEPEST_RAD = math.radians(60)

GAIT_OF = {"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT, STOP: gaits.VENT,
           "trim_left": gaits.LEFT, "trim_right": gaits.RIGHT}
# A partial turning stroke (sorx.gaits: the bend at TRIM_STROKE_PCT % of gait.bend_kpa):
# the turns `trim_left` and `trim_right`, which turn a share of a whole turn (left,
# right) and go a share of its way, by body height (the twin, seeds 0-2, 3 cycles:
# `python tools/bench_trackers.py --strokes 68`); at 132 mm half a turn on three
# quarters of the way, at 128 mm nearly a whole turn on 0.61 of it (a tighter circle).
# The corner search may trim its heading with them (corner.trim).
TRIM_STROKE_PCT = 68
TRIM_RATES = {"height_mm": (126.0, 128.0, 130.0, 132.0, 134.0),
              "left": (0.95, 0.95, 0.71, 0.52, 0.31),
              "right": (0.96, 0.96, 0.85, 0.51, 0.29),
              "way": (0.61, 0.61, 0.68, 0.74, 0.73)}
TRIM_OF = {"trim_left": "left", "trim_right": "right"}


def trim_shares(height_mm):
    """(left turn, right turn, way) of a partial stroke over a whole one's at this
    body height (TRIM_RATES, interpolated, clamped to its heights; no height: the
    gait height, 132 mm)."""
    hs = TRIM_RATES["height_mm"]
    h = 132.0 if height_mm is None else max(hs[0], min(height_mm, hs[-1]))
    i = 0
    while i < len(hs) - 2 and hs[i + 1] < h:
        i += 1
    f = (h - hs[i]) / (hs[i + 1] - hs[i])
    return tuple(v[i] + f * (v[i + 1] - v[i])
                 for v in (TRIM_RATES["left"], TRIM_RATES["right"], TRIM_RATES["way"]))


def stroke_of(gait):
    """The stroke (percent of the bend pressure) a tracker's gait is commanded at."""
    return TRIM_STROKE_PCT if gait in TRIM_OF else 100


class Decision:
    __slots__ = ("t_s", "gait", "height_mm", "reason", "projection", "pose")

    def __init__(self, t_s, gait, height_mm, reason, projection, pose):
        self.t_s, self.gait, self.height_mm, self.reason = t_s, gait, height_mm, reason
        self.projection, self.pose = projection, pose


class GaitModel:
    """What one clock phase of each gait does: the paper's figures by default (turning
    moves forward during only half the phase, so at half the walking speed); with
    `rates` (a calibration's gait_rates section) the figures measured at each body
    height, interpolated at the height at_height() was last given (clamped to the
    measured range; a turn of less than 1 deg a cycle counts as 1 where a figure is
    divided by it)."""

    def __init__(self, phase_s=PHASE_S, walk_mm_s=24.5, turn_deg_per_cycle=10.0,
                 turn_mm_s=8.4, rates=None):
        self.phase_s = phase_s
        self.walk_m = walk_mm_s * phase_s / 1000.0
        self.turn_rad = self.left_rad = self.right_rad = math.radians(turn_deg_per_cycle)
        self.turn_m = turn_mm_s * phase_s / 1000.0
        self.inward_m = 0.0     # a turning cycle's drift toward the side it turns to
        self.rates = rates
        self.height_mm = None
        # the figures before scale() (what the calibration says, at the height)
        self.base_walk_m, self.base_left_rad = self.walk_m, self.left_rad
        self.base_right_rad, self.base_turn_m = self.right_rad, self.turn_m
        self._scale = (1.0, 1.0, 1.0, 1.0)
        if rates is not None:
            self.phase_s = rates["phase_s"]
            self.at_height(rates["height_mm"][0])

    def scale(self, walk, left, right, stride=1.0):
        """Scale the walking distance, each turn and a turning cycle's forward
        distance (stride) by these factors (a RateEstimator's) at every height from
        now on."""
        self._scale = (walk, left, right, stride)
        self._apply()

    def _apply(self):
        walk, left, right, stride = self._scale
        self.walk_m = self.base_walk_m * walk
        self.turn_m = self.base_turn_m * stride
        self.left_rad = self.base_left_rad * left
        self.right_rad = self.base_right_rad * right
        self.turn_rad = max(math.radians(1.0), (self.left_rad + self.right_rad) / 2)

    def at_height(self, height_mm):
        """Take the measured figures at this body height (no-op without rates)."""
        r = self.rates
        if r is None or height_mm == self.height_mm or height_mm != height_mm:
            return self
        self.height_mm = height_mm
        hs = r["height_mm"]
        i = 0
        while i < len(hs) - 2 and hs[i + 1] < height_mm:
            i += 1
        if len(hs) == 1:
            f, i = 0.0, 0
        else:
            f = (height_mm - hs[i]) / (hs[i + 1] - hs[i])
            f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)

        def at(key):
            v = r[key]
            return v[i] if len(v) == 1 else v[i] + f * (v[i + 1] - v[i])

        self.base_walk_m = at("walk_mm_per_cycle") / 1000.0
        self.base_turn_m = at("turn_mm_per_cycle") / 1000.0
        if "inward_mm_per_cycle" in r:
            self.inward_m = at("inward_mm_per_cycle") / 1000.0
        self.base_left_rad = math.radians(at("left_deg_per_cycle"))
        self.base_right_rad = math.radians(at("right_deg_per_cycle"))
        self._apply()
        return self

    def half(self, x, y, yaw, gait, half, part=1.0):
        """Pose after one half phase of `gait` in tripod A's half (half 0) or B's (1),
        or `part` of it: walking goes half a cycle's distance in each half; a turn
        bends, and goes forward, only in its own half (left in A's, right in B's: a
        whole cycle's turn there) and stands still in the other."""
        if gait == "walk":
            return self.advance(x, y, yaw, gait, 0.5 * part)
        g = TRIM_OF.get(gait, gait)
        if (g == "left" and half == 0) or (g == "right" and half == 1):
            return self.advance(x, y, yaw, gait, part)
        return x, y, yaw

    def turn_of(self, gait):
        """A cycle's turn of `gait`, rad (left positive)."""
        if gait == "left":
            return self.left_rad
        if gait == "right":
            return -self.right_rad
        if gait == "trim_left":
            return self.left_rad * trim_shares(self.height_mm)[0]
        if gait == "trim_right":
            return -self.right_rad * trim_shares(self.height_mm)[1]
        return 0.0

    def advance(self, x, y, yaw, gait, cycles):
        """Pose after `cycles` clock phases of `gait` (a unicycle on an arc)."""
        if gait == "walk":
            d, dyaw = self.walk_m * cycles, 0.0
        elif gait == "left":
            d, dyaw = self.turn_m * cycles, self.left_rad * cycles
        elif gait == "right":
            d, dyaw = self.turn_m * cycles, -self.right_rad * cycles
        elif gait in TRIM_OF:
            shares = trim_shares(self.height_mm)
            d, dyaw = self.turn_m * shares[2] * cycles, self.turn_of(gait) * cycles
        else:
            return x, y, yaw
        mid = yaw + dyaw / 2
        c, s = math.cos(mid), math.sin(mid)
        if gait != "walk" and self.inward_m:
            side = self.inward_m * cycles * (1 if TRIM_OF.get(gait, gait) == "left" else -1)
            if gait in TRIM_OF:
                side *= shares[gait == "trim_right"]
            return x + d * c - side * s, y + d * s + side * c, yaw + dyaw
        return x + d * c, y + d * s, yaw + dyaw


class RateEstimator:
    """Learns, from the poses, how the robot's gaits differ from its gait model: one
    factor each for the walking distance and the left and the right turn a cycle
    (1.0: as the model says), by which the model's figures are scaled.

    Every whole clock phase that one gait ran from start to end (poses a phase apart,
    so the yaw's wobble within a cycle cancels) gives a measured ratio: forward
    distance along the mean heading over the model's (walk), or yaw change over the
    model's (turns; only where the model's turn is >= min_turn_deg, a ratio of
    nothing says nothing). A ratio outside [1 / outlier, outlier] is a bad pose or a
    slip and is dropped; else, held within [lo, hi], the factor moves `gain` of the
    way to it (forgetting: the last few cycles count). So no pose, however wrong,
    moves a factor by more than gain x (hi - lo), nor outside [lo, hi].

    A fourth factor, stride, scales a turning cycle's forward distance (with the
    turns, the robot's turning radius): each whole turning cycle's forward distance
    along its mean heading over the model's. Until a turning cycle has measured it,
    it is the walking factor: a turn's stride is the same legs' extension as a
    walk's (on the twin a robot that walks 4 % less than its calibration goes 6 %
    less forward in a turning cycle), so a robot on a first corner, with no turn
    seen yet, is planned on a circle nearer its own. It is always measured and
    reported; the model is scaled by it only with `stride` (HorizonTracker's
    learn_stride: docs/trackers.md gives the figures both ways)."""

    def __init__(self, model, gain=0.3, lo=0.4, hi=2.5, outlier=3.0, min_turn_deg=2.0,
                 stride=False):
        self.model = model
        self.stride = stride
        self.gain, self.lo, self.hi, self.outlier = gain, lo, hi, outlier
        self.min_turn_rad = math.radians(min_turn_deg)
        self.factors = {"walk": 1.0, "left": 1.0, "right": 1.0, "stride": 1.0}
        self.updates = {"walk": 0, "left": 0, "right": 0, "stride": 0}
        self.rejected = 0
        self._since = None          # (t, x, y, yaw) where the running gait's cycle began
        self._gait = None
        self._settled_s = None

    def on_decision(self, t, x, y, yaw, gait):
        """The pose and the gait that ran up to it. The first phase after a change (of
        gait or of body height) is the gaits' hand-over (the body's posture turns the
        yaw by up to 15 deg once): measured from the end of it."""
        h = self.model.height_mm
        if gait != self._gait or (self._since is not None and h is not None and
                                  abs(h - self._since[4]) > 0.5):
            # (a new height, the body going down to turn: its rates are another's)
            self._gait, self._since = gait, None
            self._settled_s = t + self.model.phase_s
            return
        if self._since is None:
            if t >= self._settled_s - 1e-6:
                self._since = (t, x, y, yaw, h)
            return
        t0, x0, y0, yaw0, _ = self._since
        phase_s = self.model.phase_s
        if t - t0 < phase_s - 1e-6:
            return
        self._since = (t, x, y, yaw, h)
        if gait not in self.factors:
            return
        m = self.model
        cycles = (t - t0) / phase_s
        mid = (yaw + yaw0) / 2
        forward = (x - x0) * math.cos(mid) + (y - y0) * math.sin(mid)
        if gait == "walk":
            measured = forward
            nominal = m.base_walk_m * cycles
        else:
            # a turning cycle's forward distance against the model's: the stride factor
            if self._learn("stride", forward, m.base_turn_m * cycles):
                self._apply()
            measured = _wrap(yaw - yaw0) * (1 if gait == "left" else -1)
            nominal = (m.base_left_rad if gait == "left" else m.base_right_rad) * cycles
            if nominal < self.min_turn_rad * cycles:
                return
        if not self._learn(gait, measured, nominal):
            return
        if gait == "walk" and not self.updates["stride"]:
            self.factors["stride"] = self.factors["walk"]
        self._apply()

    def _learn(self, key, measured, nominal):
        """One factor's update from a measured and a nominal figure, bounded; False
        for an outlier or no nominal."""
        if not nominal > 0:
            return False
        ratio = measured / nominal
        if not 1.0 / self.outlier <= ratio <= self.outlier:
            self.rejected += 1
            return False
        ratio = self.lo if ratio < self.lo else (self.hi if ratio > self.hi else ratio)
        self.factors[key] += self.gain * (ratio - self.factors[key])
        self.updates[key] += 1
        return True

    def _apply(self):
        f = self.factors
        self.model.scale(f["walk"], f["left"], f["right"], f["stride"] if self.stride else 1.0)

    def report(self):
        return {"walk_factor": round(self.factors["walk"], 4),
                "left_factor": round(self.factors["left"], 4),
                "right_factor": round(self.factors["right"], 4),
                "stride_factor": round(self.factors["stride"], 4),
                "updates": dict(self.updates), "rejected": self.rejected}


def model_for(cal):
    """The gait model a calibration gives: its gait_rates by height, or the paper's
    figures at its phase when it has none."""
    rates = getattr(cal, "gait_rates", None) if cal is not None else None
    if rates is not None:
        return GaitModel(rates=rates)
    return GaitModel(phase_s=cal.phase_s) if cal is not None else GaitModel()


def _wrap(a):
    while a > math.pi:
        a -= 2 * math.pi
    while a <= -math.pi:
        a += 2 * math.pi
    return a


END_RULES = ("tolerance", "paper")
TERMINAL = ("end_reached", "missed_end", "stalled")


def check_end(path, end_rule, end_tolerance_m):
    """Refuse (ValueError, one line) a path the end rule would call reached where it
    starts: with the tolerance rule, one no longer than the end tolerance."""
    if end_rule == "tolerance" and path.length <= end_tolerance_m:
        raise ValueError("the path is %.3f m long, no longer than the %.3f m end tolerance: "
                         "it would count as reached before the robot moves (give a longer "
                         "path or a smaller end tolerance)" % (path.length, end_tolerance_m))


# while the centre is farther than the end tolerance from the path, turning toward it
# counts as progress for the stall rule: metres per radian of the bearing error
_JOIN_M_PER_RAD = 0.1


class _Tracker:
    """The common part: pose intake, the pose timeout, the end and stall rules.

    The end (end_rule "tolerance", the default): within end_tolerance_m of the final
    waypoint, with the progress along the path (which only grows, in order) within
    end_tolerance_m of its length; past the end line any farther away is
    "missed_end". end_rule "paper": crossing the line through the end, perpendicular
    to the path, as the paper's experiments stop. No progress of 1 cm for stall_s of
    the poses' clock, nor 1 cm toward the path: "stalled"; toward is nearer to it, or,
    while farther than end_tolerance_m from it, turned to face it (at _JOIN_M_PER_RAD
    of the bearing error: a robot that starts off the path, facing away, is joining it
    while it turns). Each of these stops the robot for good. A path the end rule would
    call reached at its start is refused (check_end)."""
    name = "?"

    def __init__(self, path, corridor_m=CORRIDOR_M, pose_timeout_s=0.5, decision_hz=10.0,
                 end_rule="tolerance", end_tolerance_m=0.15, stall_s=60.0, join_m=0.25,
                 phase_s=PHASE_S, simplify_m=0.001):
        if not corridor_m > 0:
            raise ValueError("corridor must be > 0 m, got %r" % (corridor_m,))
        if not pose_timeout_s > 0:
            raise ValueError("pose timeout must be > 0 s")
        if end_rule not in END_RULES:
            raise ValueError("end rule must be one of %s" % ", ".join(END_RULES))
        if not end_tolerance_m > 0 or not stall_s > 0:
            raise ValueError("end tolerance and stall time must be > 0")
        check_end(path, end_rule, end_tolerance_m)
        if simplify_m:      # a dense polyline costs what a sparse one does (simplified)
            path = simplified(path, simplify_m)
        self.simplify_m = simplify_m or 0.0
        if not join_m > 0:
            raise ValueError("join distance must be > 0 m")
        self.join_m = join_m
        self.phase_s = phase_s
        self._joining = None    # decided on the first pose: True while joining the path
        self._join_gait_s = None
        self.path = path
        self.corridor_m = corridor_m
        self.pose_timeout_s = pose_timeout_s
        self.decision_period_s = 1.0 / decision_hz
        self.end_rule, self.end_tolerance_m, self.stall_s = end_rule, end_tolerance_m, stall_s
        self.projector = Projector(path)
        self.pose = None        # (t_s, x, y, yaw)
        self.gait = "walk"
        self._clock0_s = None   # when the board's gait clock started (_clock)
        self._gait_log = []     # (t_s, gait) of the last changes since
        self._last = None       # the gait last decided
        self.done = None        # the terminal reason, once there is one
        self._best = (None, -1.0, 0.0, -1.0)  # (t_s, progress, merit, on the reference)
        self.reference = path   # what a planner steers on (_reference)
        self.ref_projector = self.projector
        self._ref_progress = 0.0
        self.turn_windows = []      # where the body goes down to turn (turn_heights)
        self.turn_path = path       # the path at those heights (what R is taken at)
        self._height_mm = None      # the body height asked for at the last decision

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
            self._log_gait(t_s, STOP)         # the robot is stopped: the clock too
            return Decision(t_s, STOP, None, "pose_timeout", None, self.pose)
        _, x, y, yaw = self.pose
        proj = self.projector.project(x, y)
        height_mm = proj.z * 1000.0
        if self.turn_windows:
            height_mm = turn_heights.height_at(self.turn_windows, proj.progress, height_mm)
        self._height_mm = height_mm
        self._ref_progress = (proj.progress if self.ref_projector is self.projector else
                              self.ref_projector.project(x, y).progress)
        if self.done is None:
            self.done = self._terminal(t_s, proj, x, y, yaw)
        if self.done is not None:
            return Decision(t_s, STOP, height_mm, self.done, proj, self.pose)
        if self._joining is None:
            self._joining = proj.distance > self.join_m
        if self._joining and proj.distance <= self.corridor_m:
            self._joining = False
        self._now_s = t_s
        if self._joining:
            gait, why = self._join(x, y, yaw, proj)
        else:
            gait, why = self._choose(x, y, yaw, proj)
        self._log_gait(t_s, gait)
        self.gait = gait
        return Decision(t_s, gait, height_mm, why, proj, self.pose)

    def _log_gait(self, t_s, gait):
        """Keep the board's gait clock: it starts when a gait follows a stop (or none),
        tripod A's half first, and a change waits for the next half-phase boundary."""
        if gait == STOP:
            self._clock0_s = None
        elif self._last is None or self._last == STOP:
            self._clock0_s = t_s
            self._gait_log = [(t_s, gait)]
        elif gait != self._last:
            log = self._gait_log
            log.append((t_s, gait))
            if len(log) > 4:
                log.pop(0)
        self._last = gait

    def _clock(self, t_s):
        """(half phase index since the clock started, fraction of it gone) at t_s, as
        the board's gait clock runs from the first gait decided; None while stopped.
        Half phases of even index are tripod A's."""
        if self._clock0_s is None:
            return None
        q = (t_s - self._clock0_s) / (self.phase_s / 2)
        if q < 0:
            return None
        j = int(q)
        return j, q - j

    def _gait_in_half(self, j):
        """The gait the board runs in half phase j: the last one decided before it
        began (the first from the clock's start)."""
        begin = self._clock0_s + j * self.phase_s / 2 - 1e-6
        log = self._gait_log
        g = log[0][1]
        for i in range(1, len(log)):
            if log[i][0] < begin:
                g = log[i][1]
        return g

    def _reference(self, round_corners, turn_margin, uturn_margin=1.0, lower=False,
                   **rounding):
        """The path a planner steers on: with round_corners, the path with its sharp
        corners and tight arcs replaced by what the gait model's turning circle (times
        turn_margin, room for its error) can follow with the least peak distance
        (turning.rounded); the tracker is still judged, and ends, on the path. An arc
        tighter than the circle (a U-turn) is rounded at uturn_margin instead: there
        every bit of margin is peak (the robot's half circle about the arc's centre
        is its offset, 1.1 R - r at 1.1 against the bound's R - r: 1.6x on a U-turn of
        r 0.3 m at 132 mm), and the robot turns at its full rate on the arc, so a lag
        is made up by turning on, not by a wider arc. With `lower`, the body goes down
        where the path turns sharper than the robot can at its height (turn_heights),
        and the corners there are rounded at the lowered height."""
        if not turn_margin >= 1.0 or not uturn_margin >= 1.0:
            raise ValueError("turn margins must be >= 1, got %r and %r" % (turn_margin,
                                                                          uturn_margin))
        self.turn_margin = turn_margin
        self.uturn_margin = uturn_margin
        if lower:
            # (a dict: turn_heights.windows' options, e.g. {"max_radius_m": 0.3})
            self.turn_windows = turn_heights.windows(
                self.path, self.model, **(lower if isinstance(lower, dict) else {}))
            self.turn_path = turn_heights.lowered(self.path, self.turn_windows)
        self._rounding = rounding if round_corners else None
        self._round()

    def _round(self):
        """Build the reference at the gait model's turning radius as it is now."""
        self.reference = self.path
        self.ref_projector = self.projector
        self._rounded_at = self.model._scale
        if self._rounding is None:
            return
        model, margin, u_margin = self.model, self.turn_margin, self.uturn_margin

        def radius(z_m, side):
            return margin * turning.turning_radius_m(model, z_m * 1000.0, side)

        def arc_radius(z_m, side):
            return u_margin * turning.turning_radius_m(model, z_m * 1000.0, side)
        self.reference = turning.rounded(self.turn_path, radius, arc_radius_of=arc_radius,
                                         **self._rounding)
        if self.reference is self.turn_path:
            self.reference = self.path
        if self.reference is not self.path:
            self.ref_projector = Projector(self.reference)
            # the robot leaves the path that far before a corner: the path's projection
            # must look that far ahead not to stay behind on the leg in
            if self.projector.window_m < self.reference.reach_m + 0.3:
                progress = self.projector.progress
                self.projector = Projector(self.path, window_m=self.reference.reach_m + 0.3)
                self.projector.progress = progress

    def _relearned(self, x, y, proj):
        """Rebuild the reference once the learned turns (RateEstimator) have moved a
        turning radius by more than 10 % since it was built, and find the robot on it
        near where it was on the old one. True when rebuilt."""
        if self._rounding is None:
            return False
        (_, l0, r0, s0), (_, l1, r1, s1) = self._rounded_at, self.model._scale
        # each side's turn over its stride (1 / the turning radius), against when built
        if abs(l1 * s0 / (l0 * s1) - 1.0) < 0.1 and abs(r1 * s0 / (r0 * s1) - 1.0) < 0.1:
            return False
        was = self._ref_progress
        self._round()
        if self.ref_projector is self.projector:
            self._ref_progress = proj.progress
        else:
            p = self.ref_projector.peek(x, y, max(0.0, was - 0.5), 1.0).progress
            self._ref_progress = self.ref_projector.progress = p
        return True

    def _join(self, x, y, yaw, proj):
        """A start farther than join_m from the path: every tracker first walks to it,
        aiming at the point join_m ahead of its projection (so it merges, not crosses),
        turning in place toward it when it is more than 0.3 rad off and walking once
        within 0.1 rad; a change held half a phase. Then the tracker's own rule takes
        over, inside the corridor (heading in at no more than about
        atan(corridor / join_m): the paper's rule, handed a steeper approach, swings
        across the path)."""
        t = self.pose[0]
        if self._join_gait_s is not None and t - self._join_gait_s < self.phase_s / 2:
            return self.gait, JOINING
        gx, gy, _, _ = self.path.at(proj.s + self.join_m)
        alpha = _wrap(math.atan2(gy - y, gx - x) - yaw)
        if self.gait in ("left", "right") and abs(alpha) > 0.1:
            gait = self.gait
        elif abs(alpha) > 0.3:
            gait = "left" if alpha > 0 else "right"
        else:
            gait = "walk"
        if gait != self.gait:
            self._join_gait_s = t
        return gait, JOINING

    def _terminal(self, t_s, proj, x=None, y=None, yaw=None):
        tol = self.end_tolerance_m
        if self.end_rule == "paper":
            if proj.beyond_end:
                return "end_reached"
        elif proj.progress >= self.path.length - tol and proj.to_end <= tol:
            return "end_reached"
        elif proj.beyond_end and proj.to_end > tol:
            return "missed_end"
        # progress along the path, or toward it (nearer, or turning to face it)
        merit = -proj.distance
        if yaw is not None and proj.distance > tol:
            merit -= _JOIN_M_PER_RAD * abs(_wrap(yaw - math.atan2(proj.y - y, proj.x - x)))
        best = self._best
        ref = self._ref_progress
        if best[0] is None or proj.progress >= best[1] + 0.01 or merit >= best[2] + 0.01 or \
                ref >= best[3] + 0.01:
            self._best = (t_s, proj.progress, merit, ref)
        elif t_s - best[0] > self.stall_s:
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
        if gait != "walk" and len(c) == self.n:
            mean += self.model.turn_of(gait) / 2
        return mean


class CorridorTracker(_Tracker):
    """The paper's rule, on the true signed distance (a robot past a corner is not on
    the path), with the return turn bounded: once heading into the path at
    max_return_rad or more it walks straight in instead of turning on (without the
    bound each return crosses the path steeper than the last, and it circles a path
    that curves away as fast as it turns; CORRIDOR_RETURN_RAD says why 10 deg)."""
    name = "corridor"

    def __init__(self, path, max_return_rad=CORRIDOR_RETURN_RAD, **common):
        _Tracker.__init__(self, path, **common)
        self.max_return_rad = max_return_rad
        # beyond the corridor the bound is the heading at a point this far ahead
        self._ahead_m = (self.corridor_m / math.tan(max_return_rad)
                         if 0 < max_return_rad < CORRIDOR_STEEPEST_RAD else None)

    def _return_bound(self, e):
        """The heading into the path at which a return walks straight in: max_return_rad
        within the corridor's edge; farther out the heading at the point as far ahead
        on the path as the edge's bound aims at, at most CORRIDOR_STEEPEST_RAD (a robot
        0.3 m off after a corner returns at 47 deg, not 10)."""
        if self._ahead_m is None:
            return self.max_return_rad
        return max(self.max_return_rad,
                   min(CORRIDOR_STEEPEST_RAD, math.atan2(abs(e), self._ahead_m)))

    def _choose(self, x, y, yaw, proj):
        e = proj.signed
        he = _wrap(yaw - proj.heading)          # + turned left of the path's direction
        bound = self._return_bound(e)
        if e < 0 and (self.gait == "left" or e < -self.corridor_m):
            if he >= bound:
                return "walk", "heading back to the path"
            return "left", ("returning to the path" if self.gait == "left"
                            else "outside the right boundary")
        if e > 0 and (self.gait == "right" or e > self.corridor_m):
            if he <= -bound:
                return "walk", "heading back to the path"
            return "right", ("returning to the path" if self.gait == "right"
                             else "outside the left boundary")
        return "walk", "inside the corridor"


class PursuitTracker(_Tracker):
    """Pure pursuit of a point lookahead_m ahead on the path it steers on (its
    corners rounded to the turning circle, _reference), seen from the pose
    predicted at the next half-phase boundary, on the filtered yaw; quantized to
    walk/left/right with hysteresis and held for half a phase. A turn starts beyond
    turn_on_rad off the point and ends within turn_off_rad, both widened where
    turn_on_frac of the turn a cycle its calibration gives at the height is more (a
    robot that turns 12 deg a cycle overshoots a 5 deg error by more than it had)."""
    name = "pursuit"

    def __init__(self, path, lookahead_m=0.25, latency_cycles=0.5, turn_on_rad=0.09,
                 turn_off_rad=0.03, dwell_s=None, model=None, learn=True, round_corners=True,
                 turn_margin=1.1, taper_rad=0.17, uturn_margin=1.0, turn_heights=True,
                 turn_on_frac=0.5, **common):
        _Tracker.__init__(self, path, **common)
        self.model = model or GaitModel()
        self.learner = RateEstimator(self.model) if learn else None
        self.turn_on_frac = turn_on_frac
        self._reference(round_corners, turn_margin, uturn_margin, lower=turn_heights,
                        max_taper_rad=taper_rad)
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
        self.model.at_height(self._height_mm)
        if self.learner is not None:
            self.learner.on_decision(t, x, y, yaw, self.gait)
            self._relearned(x, y, proj)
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
        ref = self.reference
        s_ahead = min(ref.length, self._ref_progress + self.lookahead_m)
        gx, gy, _, _ = ref.at(s_ahead)
        if s_ahead >= ref.length:   # past the end: aim along the last direction
            ex, ey, h, _ = ref.end()
            gx, gy = ex + self.lookahead_m * math.cos(h), ey + self.lookahead_m * math.sin(h)
        alpha = _wrap(math.atan2(gy - py, gx - px) - pyaw)
        on, off = self.turn_on_rad, self.turn_off_rad
        m = self.model
        k = self.turn_on_frac * (m.base_left_rad + m.base_right_rad) / (2 * on)
        if k > 1.0:
            # a robot calibrated to turn more a cycle: its thresholds that much wider
            on, off = on * k, off * k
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
    misses the end (tools/bench_zigzags.py counts the misses over random zig-zags).
    Distances and progress are on the path it steers on (_reference); the heading
    error is priced per cycle of turning needed to remove it, counting at least
    heading_floor_deg a cycle (where the robot hardly turns, a price per 1 deg makes
    it turn on and on to fix the heading instead of keeping near the path).

    With clock_phase the plans run on the board's gait clock (_choose_on_clock): a
    step is a half phase as it falls, tripod A's or B's, and a turn bends only in
    its own half (GaitModel.half); off by default (docs/trackers.md gives the
    figures both ways).

    With corner_search, inside a sharp corner's or a U-turn's window
    (corner_plan.CornerPlanner; corner_options, its parameters) the gait of each
    next half phase comes from a bounded search over half phases, from the pose to
    the corner's exit, for the least peak; replanned every half phase on the gait
    clock (_corner_on_clock). Elsewhere the plans above decide. The search plans
    its turning half phases as long as the robot's own, measured once a half phase
    (_observe_turn; turn_way_gain 0: the model's). With learn_stride the model's
    turning stride is the learned one (RateEstimator) and each window is planned
    at the circle learned so far (off by default: docs/trackers.md gives the
    figures both ways).

    With turn_heights (the default) the body goes down where the path turns and the
    robot cannot at the path's height (sorx.turn_heights), as with pursuit."""
    name = "horizon"

    def __init__(self, path, horizon_cycles=6, switch_cost=10.0, replan_s=1.0, model=None,
                 corridor_price=2.0, progress_gain=1.0, heading_cost=3.0, learn=True,
                 round_corners=True, turn_margin=1.1, uturn_margin=1.0, taper_rad=0.17,
                 s_turns=None,
                 heading_floor_deg=4.0, clock_phase=False, plan_frac=0.3, corner_search=False,
                 corner_options=None, turn_heights=True, turn_way_lo=0.8, turn_way_gain=0.3,
                 learn_stride=False, **common):
        _Tracker.__init__(self, path, **common)
        self.clock_phase = clock_phase
        self.plan_frac = plan_frac
        self._planned_half = None
        self._parity0 = None    # which tripod's half a plan's first step is (clock_phase)
        self.heading_floor_rad = math.radians(heading_floor_deg)
        self.model = model or GaitModel()
        self.learner = RateEstimator(self.model, stride=learn_stride) if learn else None
        self._reference(round_corners, turn_margin, uturn_margin, lower=turn_heights,
                        max_taper_rad=taper_rad)
        self.switch_cost = switch_cost
        self.replan_s = replan_s
        self.corridor_price = corridor_price
        self.progress_gain = progress_gain
        self.heading_cost = heading_cost
        self._changed_s = None
        self._planned_s = None
        self._plan = None
        self._yaw = _YawFilter(self.model, 1.0 / self.decision_period_s)
        self._auto_s = s_turns is None
        self.horizon_cycles = horizon_cycles
        self._plans(self.reference is not self.path if s_turns is None else s_turns)
        if learn_stride:
            corner_options = dict(corner_options or {}, relearn=True)
        self.corners = corner_plan.CornerPlanner(self.turn_path, self.model,
                                                 **(corner_options or {})) \
            if corner_search else None
        self.turn_way = 1.0         # the robot's turning way over the model's (_observe_turn)
        self.turn_gain = turn_way_gain      # 0: plan on the model's way
        self.turn_way_lo = turn_way_lo
        self._turn_seen = None

    def _plans(self, s_turns):
        """The plans, in half phases: walk on; or (after 0, 1, 2 or 4 half phases of
        walking) turn for whole cycles, then walk; with s_turns also an S (one or two
        cycles one way, then the other way: out to a rounded corner's offset and into
        the corner; the default is to have them only where corners are rounded). A
        left turn bends only in tripod A's half and a right turn only in B's: one full
        sequence turns ~10 deg."""
        horizon_cycles = self.horizon_cycles
        self.s_turns = s_turns
        h = 2 * horizon_cycles
        plans = [("walk",) * h]
        # on the gait clock a turn of an odd number of half phases bends in one more
        # or one fewer of them, as they fall: every length counts
        lengths = range(1, h + 1) if self.clock_phase else range(2, h + 1, 2)
        for g in ("left", "right"):
            for wait in (0, 1, 2, 4):
                for n in lengths:
                    if wait + n <= h:
                        plans.append(("walk",) * wait + (g,) * n + ("walk",) * (h - wait - n))
            plans.append((g,) * h)               # a turn all the way
            other = "right" if g == "left" else "left"
            for n in ((1, 2) if s_turns else ()):
                for m in range(1, horizon_cycles - n + 1):
                    plans.append((g,) * (2 * n) + (other,) * (2 * m) +
                                 ("walk",) * (h - 2 * n - 2 * m))
                    if self.clock_phase:
                        # out, a half phase's walk on the offset, and in
                        for gap in (1, 2):
                            if 2 * n + gap + 2 * m <= h:
                                plans.append((g,) * (2 * n) + ("walk",) * gap +
                                             (other,) * (2 * m) +
                                             ("walk",) * (h - 2 * n - gap - 2 * m))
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
        return self.model.phase_s * (0.5 if self.gait == "walk" else 1.0)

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
        return (self.corridor_m, step_m, self.end_tolerance_m, self.reference.length,
                self.switch_cost, self.progress_gain, self.corridor_price,
                self.heading_cost, max(self.model.turn_rad, self.heading_floor_rad),
                self._stepper(),
                self.ref_projector.plan_point, max(self.progress_gain, 0.0) / step_m)

    def _stepper(self):
        """A plan's step k on the gait model: half a cycle of its gait; knowing the
        gait clock (_parity0), the half phase as it falls, tripod A's or B's (a turn
        bends in only one of them, GaitModel.half)."""
        model, p0 = self.model, self._parity0
        if p0 is None:
            advance = model.advance
            return lambda x, y, yaw, g, k: advance(x, y, yaw, g, 0.5)
        half = model.half
        return lambda x, y, yaw, g, k: half(x, y, yaw, g, (p0 + k) & 1)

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
            nx, ny, nyaw = advance(x, y, yaw, g, k)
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
        # (no finite cost, e.g. at the path's end: the scan's first plan, not plans[-1])
        return self.plans[best[1] if best[1] >= 0 else 0]

    def _choose(self, x, y, yaw, proj):
        t = self.pose[0]
        self.model.at_height(self._height_mm)
        if self.learner is not None:
            self.learner.on_decision(t, x, y, yaw, self.gait)
            if self._relearned(x, y, proj):
                if self._auto_s:
                    self._plans(self.reference is not self.path)
                self._plan = None
                if self.corners is not None:
                    self.corners.refresh()
        filtered = self._yaw(yaw, self.gait)
        if self.corners is not None:
            self._observe_turn(x, y, yaw)
        if self.corners is not None and self.corners.window(proj.progress) is not None:
            clock = self._clock(self._now_s)
            if clock is not None:
                return self._corner_on_clock(x, y, yaw, clock, proj.progress)
        clock = self._clock(self._now_s) if self.clock_phase else None
        if clock is not None:
            return self._choose_on_clock(x, y, yaw, clock)
        yaw = filtered
        if self._changed_s is not None and t - self._changed_s < self._dwell_s():
            return self.gait, "holding the last change"
        if self._plan is None or t - self._planned_s >= self.replan_s:
            self._plan, self._planned_s = self._best_plan(x, y, yaw, self._ref_progress), t
        gait = self._plan[0]
        if gait != self.gait:
            self._changed_s = t
            self._plan = None
        return gait, "plan starts with %s" % gait


    def _choose_on_clock(self, x, y, yaw, clock):
        """Once a half phase, plan_frac into it (the body stands still in the first
        half of every half phase, so the pose and yaw are not in mid-step), plan from
        the pose this half phase ends at (the gait the board runs now, in this half)
        the gaits of the next half phases, and decide the first: it starts at the
        next boundary, as the board can."""
        j, f = clock
        if self._planned_half == j or f < self.plan_frac:
            return self.gait, "holding the plan for this half phase"
        self._planned_half = j
        part = 1.0 if f <= 0.5 else max(0.0, (1.0 - f) / 0.5)
        x, y, yaw = self.model.half(x, y, yaw, self._gait_in_half(j), j & 1, part)
        self._parity0 = 1 - (j & 1)
        plan = self._best_plan(x, y, yaw, self._ref_progress)
        return plan[0], "plan starts with %s" % plan[0]


    def _observe_turn(self, x, y, yaw):
        """Once a half phase, while the body stands (plan_frac into it, before its
        middle), measure how far the last half phase's turn went against the model's
        prediction of it from the pose a half phase before: the ratio along the
        predicted way, over ratios within [0.5, 2] (else a bad pose), moves
        turn_gain of the way to it held within [turn_way_lo, 1.5]. The corner
        planner plans its turning half phases that much longer
        (CornerPlanner.observed)."""
        clock = self._clock(self._now_s)
        if clock is None:
            self._turn_seen = None
            return
        j, f = clock
        if f < self.plan_frac or f > 0.5 or (self._turn_seen is not None and
                                              self._turn_seen[0] == j):
            return
        prev, self._turn_seen = self._turn_seen, (j, x, y, yaw)
        if prev is None or prev[0] != j - 1:
            return
        g = self._gait_in_half(j - 1)
        if not ((g == "left" and (j - 1) & 1 == 0) or (g == "right" and (j - 1) & 1 == 1)):
            return
        _, x0, y0, yaw0 = prev
        px, py, _ = self.model.half(x0, y0, yaw0, g, (j - 1) & 1)
        dx, dy = px - x0, py - y0
        n2 = dx * dx + dy * dy
        if n2 < 1e-4:
            return
        ratio = ((x - x0) * dx + (y - y0) * dy) / n2
        if not 0.5 <= ratio <= 2.0:
            return
        lo = self.turn_way_lo
        ratio = lo if ratio < lo else (1.5 if ratio > 1.5 else ratio)
        self.turn_way += self.turn_gain * (ratio - self.turn_way)
        self.corners.observed = self.turn_way

    def _corner_on_clock(self, x, y, yaw, clock, progress):
        """In a sharp corner's window (corner_plan): once a half phase, as
        _choose_on_clock, the next half phase's gait from the corner planner's search
        from the pose this half phase ends at; where it finds no plan, the clock
        planner's."""
        j, f = clock
        if self._planned_half == j or f < self.plan_frac:
            return self.gait, "holding the corner plan for this half phase"
        self._planned_half = j
        part = 1.0 if f <= 0.5 else max(0.0, (1.0 - f) / 0.5)
        x, y, yaw = self.model.half(x, y, yaw, self._gait_in_half(j), j & 1, part)
        parity = 1 - (j & 1)
        self._plan = None
        gait = self.corners.plan(x, y, yaw, parity, progress)
        if gait is not None:
            why = "corner plan (peak %.3f m) starts with %s" % (self.corners._peak, gait)
        else:
            was, self._parity0 = self._parity0, parity
            gait = self._best_plan(x, y, yaw, self._ref_progress)[0]
            self._parity0 = was if self.clock_phase else None
            why = "plan starts with %s" % gait
        if gait != self.gait:
            self._changed_s = self.pose[0]
        return gait, why


# Where horizon+corner lowers the body to turn (turn_heights.windows' options): around
# every sharp corner, U-turn and tight bend where the turning radius at the path's
# height is over 0.3 m (130 mm and up on the shipped calibration), down to the
# highest height whose radius is 0.262 m or less (128 mm there: 0.261 m, against
# 0.366 m at 132 mm), so it turns on a circle tighter than the path's height has.
CORNER_TURN_HEIGHTS = {"max_radius_m": 0.3, "target_radius_m": 0.262}


class CornerSearchTracker(HorizonTracker):
    """The horizon tracker with its corner search on (corner_search=True): near sharp
    corners and U-turns the least-peak search over half phases (corner_plan), the
    horizon planner elsewhere, the body lowered to turn where the path's height
    turns wider than 0.3 m (CORNER_TURN_HEIGHTS; turn_heights=True: only where it
    turns wider than 1 m, as horizon does; False: the path's height everywhere);
    `--tracker horizon+corner`."""
    name = "horizon+corner"

    def __init__(self, path, corner_search=True, **kw):
        kw.setdefault("turn_heights", dict(CORNER_TURN_HEIGHTS))
        HorizonTracker.__init__(self, path, corner_search=corner_search, **kw)


TRACKERS = {"corridor": CorridorTracker, "horizon": HorizonTracker,
            "horizon+corner": CornerSearchTracker, "pursuit": PursuitTracker}
# the best over the paper's paths and arbitrary ones (README, docs/trackers.md's goals):
# on paths without a sharp corner or a U-turn it decides as "horizon" does
DEFAULT = "horizon+corner"


def make(name, path, cal=None, **kw):
    """The tracker `name` on `path`; with `cal`, a planner's gait model is the
    calibration's (model_for), unless a model is given."""
    try:
        cls = TRACKERS[name]
    except KeyError:
        raise ValueError("unknown tracker %r; one of %s" % (name, ", ".join(sorted(TRACKERS))))
    if cal is not None:
        kw.setdefault("phase_s", cal.phase_s)
        if cls is not CorridorTracker and kw.get("model") is None:
            kw["model"] = model_for(cal)
    return cls(path, **kw)
