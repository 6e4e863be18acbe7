"""The pose guard against faults of the pose itself (a mocap that flips, freezes,
slides or drifts while the robot walks), on poses drawn from the gait model: a body
that lurches forward and wobbles in heading as the twin's does
(tools/bench_pose_guard.py), at 100 Hz on an injected clock."""
import math
import random

from hypothesis import given, settings, strategies as st

from sorx import trackers
from sorx.desktop.mocap import Pose, quat_from_rpy
from sorx.desktop.pose_guard import PoseGuard

DT_S = 0.01
PHASE_S = trackers.PHASE_S
LOSS_S = 0.5          # the twin's mocap source timeout: a run stops after it


def _body(t_s, gait, rng, model):
    """The true pose at t_s of a body walking (or turning left) since 0: forward in
    lurches (each half cycle, down to a tenth of the mean speed), the heading
    wobbling +-4 deg, the centre +-3 mm sideways, the mocap's noise."""
    half = PHASE_S / 2
    w = 2 * math.pi / half
    if gait == "walk":
        v, turn = model.walk_m / PHASE_S, 0.0
        s = v * t_s - 0.9 * v / w * math.sin(w * t_s)
    else:           # a left turn moves only in its own half of the cycle
        v, turn = model.turn_m / half, model.left_rad / PHASE_S
        n, r = divmod(t_s, PHASE_S)
        s = v * (n * half + min(r, half))
    yaw = turn * t_s + math.radians(4.0) * math.sin(w * t_s)
    side = 0.003 * math.sin(w * t_s)
    h = turn * t_s / 2           # the chord of the arc so far
    x = s * math.cos(h) - side * math.sin(h) + rng.gauss(0, 0.0003)
    y = s * math.sin(h) + side * math.cos(h) + rng.gauss(0, 0.0003)
    return x, y, yaw + rng.gauss(0, 0.002)


def _pose(t_s, x, y, yaw):
    return Pose(t_s, int(t_s * 100), 1, (x, y, 0.13), quat_from_rpy(0.0, 0.0, yaw), True, t_s)


def _run(gait, until_s, fault=None, seed=0):
    """Feed a guard the poses of a commanded gait; fault(t_s, x, y, yaw) alters them.
    Returns (times of the poses refused, the time of the first mocap fault or None)."""
    model = trackers.GaitModel()
    guard = PoseGuard(model=model)
    rng = random.Random(seed)
    refused, fault_t = [], None
    for k in range(int(until_s / DT_S)):
        t = k * DT_S
        if k == 10:
            guard.commanded(t, gait)
        x, y, yaw = _body(t, gait, rng, model)
        if fault is not None:
            x, y, yaw = fault(t, x, y, yaw)
        p = _pose(t, x, y, yaw)
        if guard.check(p) is not None:
            refused.append(t)
            continue
        if guard.model_fault(p) is not None and fault_t is None:
            fault_t = t
    return refused, fault_t


def test_a_healthy_walk_and_turn_are_believed_throughout():
    for gait in ("walk", "left"):
        refused, fault_t = _run(gait, 40.0)
        assert refused == [] and fault_t is None, (gait, refused[:3], fault_t)


@settings(max_examples=12, deadline=None)
@given(at_s=st.floats(1.0, 20.0), turn_rad=st.floats(0.45, math.pi),
       sign=st.sampled_from((-1, 1)), gait=st.sampled_from(("walk", "left")))
def test_a_heading_step_is_refused_until_the_run_stops(at_s, turn_rad, sign, gait):
    """A 180-degree flip (a symmetric marker set) or any heading step of 26 deg or
    more: no pose is believed from the step for the loss timeout."""
    def flip(t, x, y, yaw):
        return x, y, yaw + (sign * turn_rad if t >= at_s else 0.0)
    refused, _ = _run(gait, at_s + LOSS_S + 0.05, flip)
    after = [t for t in refused if t >= at_s - 1e-9]
    assert len(after) >= int(LOSS_S / DT_S), (at_s, turn_rad, len(after))
    assert all(t >= at_s - 1e-9 for t in refused)


@settings(max_examples=12, deadline=None)
@given(at_s=st.floats(0.5, 20.0), kind=st.sampled_from(("freeze", "back", "side")),
       v_m_s=st.floats(0.0, 1.0), heading=st.floats(-math.pi, math.pi),
       sign=st.sampled_from((-1, 1)))
def test_a_pose_that_freezes_slides_back_or_drifts_sideways_is_a_mocap_fault(
        at_s, kind, v_m_s, heading, sign):
    """Drawn: when, which fault, how fast (back 20-100 mm/s against the walk, sideways
    8-20 mm/s, under the one walking speed the bound from above allows), which way
    the robot faces. The fault is named within a gait cycle and a half of its start
    (the check waits a cycle and a half of commanded walking), and never before."""
    v = {"freeze": 0.0, "back": 0.02 + 0.08 * v_m_s, "side": 0.008 + 0.012 * v_m_s}[kind]
    c, s = math.cos(heading), math.sin(heading)
    held = {}

    def alter(t, x, y, yaw):
        x, y = x * c - y * s, x * s + y * c        # the robot faces `heading`
        yaw += heading
        if t < at_s:
            return x, y, yaw
        held.setdefault("p", (x, y, yaw))
        d = t - at_s
        if kind == "freeze":
            return held["p"]
        if kind == "back":
            return x - v * d * c, y - v * d * s, yaw
        return x - sign * v * d * s, y + sign * v * d * c, yaw
    limit_s = max(at_s, 1.5 * PHASE_S) + PHASE_S + 0.1
    refused, fault_t = _run("walk", limit_s + 0.5, alter)
    assert fault_t is not None, (kind, v, at_s)
    assert at_s <= fault_t <= limit_s, (kind, v, at_s, fault_t)


@settings(max_examples=6, deadline=None)
@given(turns=st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(0.2, 8.0),
                                st.sampled_from(("left", "right"))), min_size=1, max_size=4),
       stands=st.booleans(), freeze_u=st.floats(0.0, 1.0))
def test_a_pose_that_freezes_among_or_after_the_trackers_turns_is_a_mocap_fault(
        turns, stands, freeze_u):
    """Drawn: corrective turns (when, how long, which way) among a commanded walk, the
    last one standing to the end or followed by the walk, and when the pose freezes
    (from the first turn to 12 s after the last turn's start or end). A turn loosens
    the bound from below only while it is in the stride window: with the walk again,
    a freeze is named within 4.5 s of it once walking alone fills the window; a turn
    that stands must move the poses, a freeze is named within a cycle of it once the
    turn has stood a cycle and a half. The healthy poses before it are never a fault."""
    model = trackers.GaitModel()
    guard = PoseGuard(model=model)
    rng = random.Random(0)
    cmds, t0 = [], 1.0
    for frac, dur, way in turns:           # the turns in order
        start = t0 + frac * 6.0
        cmds += [(start, way), (start + dur, "walk")]
        t0 = start + dur
    first_s = cmds[0][0]
    if stands:
        cmds.pop()
        t0 = cmds[-1][0]                   # the standing turn's start
    freeze_s = first_s + freeze_u * (t0 + 12.0 - first_s)
    if stands:
        limit_s = max(freeze_s + PHASE_S, t0 + 1.5 * PHASE_S) + 0.5
    else:
        limit_s = max(freeze_s + 4.5, t0 + 1.5 * PHASE_S + 0.6)
    held, fault_t = None, None
    guard.commanded(0.0, "walk")
    for k in range(int((limit_s + 0.5) / DT_S)):
        t = k * DT_S
        while cmds and cmds[0][0] <= t:
            guard.commanded(t, cmds.pop(0)[1])
        x, y, yaw = _body(t, "walk", rng, model)
        if t >= freeze_s:
            held = held or (x, y, yaw)
            x, y, yaw = held
        p = _pose(t, x, y, yaw)
        assert guard.check(p) is None, t
        if guard.model_fault(p) is not None:
            fault_t = t
            break
    assert fault_t is not None and freeze_s <= fault_t <= limit_s, (
        turns, stands, freeze_s, fault_t, limit_s)


@settings(max_examples=3, deadline=None)
@given(at_s=st.floats(0.0, 10.0), v_m_s=st.floats(0.008, 0.012),
       heading=st.floats(-math.pi, math.pi))
def test_a_pose_that_drifts_back_slower_than_the_stride_bound_is_a_mocap_fault(
        at_s, v_m_s, heading):
    """Drawn: when, how fast (8-12 mm/s back against the 24.5 mm/s walk: the poses
    still go 12.5-16.5 mm/s forward, more than the stride bound's half), which way
    the robot faces. The progress bound (three cycles of the commanded walk's due)
    names it within the window and a second of the drift filling it, never before."""
    c, s = math.cos(heading), math.sin(heading)

    def alter(t, x, y, yaw):
        d = v_m_s * max(0.0, t - at_s)
        x -= d
        return x * c - y * s, x * s + y * c, yaw + heading
    limit_s = max(at_s, 0.5 * PHASE_S) + 3 * PHASE_S + 1.0
    refused, fault_t = _run("walk", limit_s + 0.5, alter)
    assert refused == [] and fault_t is not None, (v_m_s, at_s)
    assert at_s <= fault_t <= limit_s, (v_m_s, at_s, fault_t)


def test_a_robot_whose_legs_walk_15_percent_short_and_a_short_drifting_run():
    """A robot 15 % slower than its gait model (legs off their calibration) walks 40 s
    without a fault, and its whole run meets the end's bound; a run shorter than the
    window (2.9 cycles) whose pose drifts back at 12 mm/s from its start, under the
    stride bound, is not believed at its end."""
    def short(t, x, y, yaw):
        return 0.85 * x, 0.85 * y, yaw
    model = trackers.GaitModel()
    for alter, until_s, ends in ((short, 40.0, None), (lambda t, x, y, yaw: (
            x - 0.012 * t, y, yaw), 2.9 * PHASE_S, "fault")):
        guard = PoseGuard(model=model)
        rng = random.Random(1)
        for k in range(int(until_s / DT_S)):
            t = k * DT_S
            if k == 10:
                guard.commanded(t, "walk", 132.0)
            p = _pose(t, *alter(t, *_body(t, "walk", rng, model)))
            assert guard.check(p) is None and guard.model_fault(p) is None, t
        assert (guard.end_fault() is not None) == (ends is not None), guard.end_fault()
