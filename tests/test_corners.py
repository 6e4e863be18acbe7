"""Corners at the robot's limit (issue 24, point 3): the path a planner steers on
(turning.rounded) keeps the least peak distance a robot of turning radius R can keep,
and on the twin the default tracker's peak on generated sharp corners and U-turns
comes near that bound. tools/bench_trackers.py --goals prints the figures."""
import math

import pytest
from hypothesis import Phase, given, settings, strategies as st

from sorx import calibration, paths, trackers, turn_heights, turning
from sorx.sim2d import closed_loop, path_shapes as S


def _corner(angle_rad, leg_m, heading, z=0.132):
    """One corner at the origin's leg end, the first leg heading `heading`."""
    x1, y1 = leg_m * math.cos(heading), leg_m * math.sin(heading)
    h2 = heading + angle_rad
    return paths.polyline([(0.0, 0.0, z), (x1, y1, z),
                           (x1 + leg_m * math.cos(h2), y1 + leg_m * math.sin(h2), z)])


def _peak(ref, path, n=1500):
    return max(paths.nearest(path, *ref.at(ref.length * k / n)[:2])[0] for k in range(n + 1))


def _joined(ref):
    for a, b in zip(ref.segments, ref.segments[1:]):
        ax, ay, _, _ = a.at(a.length)
        bx, by, _, _ = b.at(0.0)
        assert math.hypot(ax - bx, ay - by) < 1e-9


@settings(max_examples=40, deadline=None)
@given(st.floats(25, 150), st.sampled_from([-1, 1]), st.floats(0.1, 0.6),
       st.floats(-math.pi, math.pi))
def test_a_rounded_corner_keeps_exactly_the_turning_bound(angle_deg, side, r_turn, heading):
    a = side * math.radians(angle_deg)
    leg = 2.5 * r_turn + 0.5            # room to set the corner up
    path = _corner(a, leg, heading)
    ref = turning.rounded(path, lambda z, s: r_turn)
    assert ref is not path
    _joined(ref)
    bound = turning.corner_bound_m(r_turn, a)
    assert _peak(ref, path) == pytest.approx(bound, rel=0.02, abs=2e-4)
    # nothing tighter than the robot turns, and the same start and end
    assert all(seg.r >= r_turn - 1e-9 for seg in ref.segments if isinstance(seg, paths.Arc))
    assert ref.at(0.0)[:2] == pytest.approx(path.at(0.0)[:2], abs=1e-9)
    assert ref.end()[:2] == pytest.approx(path.end()[:2], abs=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.15, 0.3), st.floats(0.32, 0.6))
def test_a_u_turn_tighter_than_the_robot_is_rounded_to_r_minus_r(r_path, r_turn):
    path = S.hairpin(leg_m=1.5, radius_m=r_path)
    ref = turning.rounded(path, lambda z, s: r_turn)
    _joined(ref)
    assert _peak(ref, path) == pytest.approx(turning.uturn_bound_m(r_turn, r_path),
                                             rel=0.02)


def test_where_a_corner_is_whole_turns_the_gait_bound_is_the_continuous_one():
    """turning.gait_bound_m on the paper's gait model (10 deg and 55 mm a turning
    half phase, no drift): a 60 deg corner is six whole turns, and the least peak the
    search finds is the continuous bound R (1 - cos(a / 2)) / 2 (to the search's 6 mm
    cells); a 45 deg corner is not, and the robot keeps no less than that bound (its
    path is made of arcs of R and straights, no tighter than the continuous robot)."""
    model = trackers.GaitModel()
    r_turn = model.turn_m / model.turn_rad
    exact = turning.gait_bound_m(S.corner(60.0, leg_m=1.0), model, cell_m=0.006)
    assert exact == pytest.approx(turning.corner_bound_m(r_turn, math.radians(60)),
                                  abs=0.003)
    part = turning.gait_bound_m(S.corner(45.0, leg_m=1.0), model, cell_m=0.006)
    assert part >= turning.corner_bound_m(r_turn, math.radians(45)) - 0.002


def test_a_u_turn_is_steered_on_the_robots_own_circle():
    """A U-turn tighter than the robot turns: the steered path's peak is the bound R - r
    at the gait model's R (uturn_margin 1.0; the corners' 1.1 margin there would add
    0.1 R, 1.6x the bound at r = 0.3 m), and 1.1 R - r with uturn_margin=1.1."""
    cal = calibration.load()
    path = S.hairpin(leg_m=1.0, radius_m=0.2)
    r_turn = turning.turning_radius_m(trackers.model_for(cal), 132.0, 1)
    for margin in (1.0, 1.1):
        t = trackers.make("horizon", path, cal=cal, uturn_margin=margin)
        assert _peak(t.reference, path) == pytest.approx(
            turning.uturn_bound_m(margin * r_turn, 0.2), rel=0.02)
    with pytest.raises(ValueError, match="turn margins must be >= 1"):
        trackers.make("pursuit", path, cal=cal, uturn_margin=0.9)


def test_legs_too_short_to_set_up_get_the_widest_tangent_arc():
    """0.5 m legs less the 0.2 m kept at each end leave 0.3 m: the arc tangent to both
    legs 0.3 m from the vertex (radius 0.3 m at 90 deg), though the robot needs 0.6."""
    path = _corner(math.radians(90), 0.5, math.pi / 2)
    ref = turning.rounded(path, lambda z, s: 0.6)
    _joined(ref)
    arcs = [seg for seg in ref.segments if isinstance(seg, paths.Arc)]
    assert len(arcs) == 1 and arcs[0].r == pytest.approx(0.3, rel=1e-9)
    assert arcs[0].at(0.0)[:2] == pytest.approx((0.0, 0.2), abs=1e-9)
    assert _peak(ref, path) == pytest.approx(0.3 * (1 - math.cos(math.pi / 4)), rel=0.01)


def test_gentle_turns_and_wide_arcs_are_left_as_they_are():
    for path in (S.spiral(), S.random_smooth(1), scenarios_line()):
        assert turning.rounded(path, lambda z, s: 0.35) is path


def scenarios_line():
    return paths.line(0.0, 0.0, 0.0, 1.5, 0.132)


@settings(max_examples=15, deadline=None)
@given(st.floats(122, 142), st.floats(30, 150), st.sampled_from([-1, 1]))
def test_at_any_walkable_height_the_tracker_steers_on_the_bound_at_its_turning_radius(
        height_mm, angle_deg, side):
    """The horizon tracker's steered path on the shipped calibration: the bound at
    1.1x the turning radius of the gait rates at the height it turns at and side:
    the path's, or on a corner of 60 deg or more where R there is over 1 m, the
    lower one it takes the body to (sorx.turn_heights); at 142 mm, a gentle corner
    as it is."""
    cal = calibration.load()
    model = trackers.model_for(cal)
    a = side * math.radians(angle_deg)
    probe = _corner(a, 2.0, math.pi / 2, z=height_mm / 1000)
    wins = turn_heights.windows(probe, model)
    turn_mm = wins[0][2] if wins else height_mm
    r_turn = turning.turning_radius_m(model, turn_mm, side)
    leg = 4.0 * r_turn + 0.5 if r_turn < float("inf") else 2.0
    path = _corner(a, leg, math.pi / 2, z=height_mm / 1000)
    t = trackers.make("horizon", path, cal=cal)
    assert [w[2] for w in t.turn_windows] == [w[2] for w in wins]
    if r_turn == float("inf"):
        assert t.reference is t.path
        return
    assert _peak(t.reference, path) == pytest.approx(
        turning.corner_bound_m(1.1 * r_turn, a), rel=0.02, abs=2e-4)


def test_the_reference_follows_what_the_robot_learns():
    """A robot that turns less than its calibration: once the learned factor moves
    the turning radius by 10 %, the corners are rounded wider."""
    t = trackers.make("horizon", S.corner(90.0, leg_m=1.5), cal=calibration.load())
    first = [seg.r for seg in t.reference.segments if isinstance(seg, paths.Arc)]
    t.model.scale(1.0, 0.8, 0.8)
    x, y, _, _ = t.reference.at(0.3)
    proj = t.projector.project(x, y)
    assert t._relearned(x, y, proj)
    again = [seg.r for seg in t.reference.segments if isinstance(seg, paths.Arc)]
    assert again[0] == pytest.approx(first[0] / 0.8, rel=1e-6)
    assert t._ref_progress == pytest.approx(0.3, abs=0.02)
    assert not t._relearned(x, y, proj)          # no change since: no rebuild


# ---- on the twin -----------------------------------------------------------------------

def _bound(path, kind, v):
    model = trackers.model_for(calibration.load()).at_height(path.at(0.0)[3] * 1000.0)
    return S.turning_bound_m(model, kind, angle_deg=v, radius_m=v)


@settings(max_examples=3, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.reuse, Phase.generate])   # (a shrink: minutes)
@given(st.sampled_from(["corner", "uturn"]), st.floats(0, 1), st.sampled_from([-1, 1]),
       st.integers(0, 2))
def test_sharp_corners_and_u_turns_come_near_the_turning_bound(kind, u, side, seed):
    """Generated corners of 90-150 deg (either way) and U-turns of r 0.15-0.3 m at
    132 mm: every end reached, the peak within 2.5x the bound (the worst measured:
    2.17x, a U-turn of r 0.3 m, tools/bench_trackers.py --goals seeds 0-2; steered
    on the corners' 1.1 R, U-turns reach 2.39x; the corridor tracker, which plans
    nothing: 2.1-7.6x, a 150 deg corner not ended)."""
    if kind == "corner":
        v = 90.0 + 60.0 * u
        path = _corner(side * math.radians(v), 1.5, math.pi / 2)
    else:
        v = 0.15 + 0.15 * u
        path = S.hairpin(leg_m=1.0, radius_m=v)
    r = closed_loop.run(path=path, seed=seed)
    b = _bound(path, kind, v)
    assert r["reached_end"], r["stop_reason"]
    assert r["distance_m"]["max"] <= 2.5 * b, (r["distance_m"]["max"], b)


def test_a_150_degree_corner_comes_within_1_3x_of_the_turning_bound():
    """Issue 24's goal where it is met (tools/bench_trackers.py --goals: 1.27x at
    most over seeds 0-2): the default tracker on a 150 deg corner at 132 mm."""
    path = S.corner(150.0, leg_m=1.5)
    r = closed_loop.run(path=path, seed=0)
    b = _bound(path, "corner", 150.0)
    assert r["reached_end"], r["stop_reason"]
    assert r["distance_m"]["max"] <= 1.3 * b, (r["distance_m"]["max"], b)


# ---- the board's gait clock ----------------------------------------------------------

def test_a_half_phase_of_a_turn_bends_only_in_its_own_tripods_half():
    """GaitModel.half: walking goes half a cycle in either half; a left turn a whole
    cycle's turn and distance in tripod A's half and nothing in B's, a right turn the
    other way round (gaits.py: left bends in A's half, right in B's)."""
    m = trackers.model_for(calibration.load()).at_height(132.0)
    assert m.half(0.0, 0.0, 0.0, "walk", 1) == pytest.approx(
        m.advance(0.0, 0.0, 0.0, "walk", 0.5))
    assert m.half(0.0, 0.0, 0.0, "left", 0) == pytest.approx(
        m.advance(0.0, 0.0, 0.0, "left", 1.0))
    assert m.half(0.1, 0.2, 0.3, "left", 1) == (0.1, 0.2, 0.3)
    assert m.half(0.0, 0.0, 0.0, "right", 1) == pytest.approx(
        m.advance(0.0, 0.0, 0.0, "right", 1.0))
    assert m.half(0.1, 0.2, 0.3, "right", 0) == (0.1, 0.2, 0.3)
    x, y, yaw = m.half(0.0, 0.0, 0.0, "left", 0, part=0.5)
    assert yaw == pytest.approx(m.left_rad / 2)


def test_the_twin_turns_only_in_the_turns_own_half():
    """What GaitModel.half stands on: on the twin, with the gait changed a third into a
    half phase (as the clock planner does), a left turn changes the yaw in tripod A's
    halves only and a right turn in B's only, each by about a cycle's turn; the
    body stands still in the first half of every half phase. With every reading
    fresh: on the board's sensor schedule (the twin's default) the half after a turn's
    gives back up to 4.9 deg of its 10, one reason the clock planner is an option."""
    from sorx import gaits
    from sorx.sim2d.params import PROFILES
    from sorx.sim2d.twin import Twin
    tw = Twin(seed=0, params=dict(PROFILES["every_tick_sensing"]))
    half = tw.cal.phase_s / 2
    m = trackers.model_for(tw.cal).at_height(132.0)
    assert tw.core.set_gait(gaits.WALK, 132.0) == 0
    tw.run(2 * half + 0.3 * half)                    # a third into half 2 (A's)
    for gait, own in ((gaits.LEFT, 0), (gaits.RIGHT, 1)):
        assert tw.core.set_gait(gait, 132.0) == 0    # starts at the next boundary
        tw.run(0.7 * half)
        turns = []
        for k in range(4):                            # halves of parity own+1, own, ...
            x0, y0, yaw0 = tw.body.pose()
            tw.run(0.25 * half)
            x1, y1, _ = tw.body.pose()
            tw.run(0.75 * half)
            turns.append(math.degrees(_wrap(tw.body.pose()[2] - yaw0)))
            assert math.hypot(x1 - x0, y1 - y0) < 0.006
        # half k is clock half 3 + k (left) or 8 + k (right)
        rate = math.degrees(m.left_rad if gait == gaits.LEFT else m.right_rad)
        sign = 1 if gait == gaits.LEFT else -1
        for k, turn in enumerate(turns):
            parity = (3 + k) & 1 if gait == gaits.LEFT else (8 + k) & 1
            if parity == own:
                assert 0.7 * rate <= sign * turn <= 1.5 * rate, turns
            else:
                assert abs(turn) < 0.35 * rate, turns
        tw.run(0.3 * half)                            # a third into the next half


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_the_tracker_keeps_the_boards_gait_clock():
    """The clock starts with the first gait decided (tripod A's half first), a change
    runs from the next half-phase boundary, and a stop restarts it."""
    t = trackers.make("horizon", scenarios_line(), cal=calibration.load(), clock_phase=True)
    half = t.phase_s / 2
    assert t._clock(1.0) is None
    t._log_gait(0.5, "walk")
    t._log_gait(0.5 + 1.2 * half, "left")
    j, f = t._clock(0.5 + 2.25 * half)
    assert j == 2 and f == pytest.approx(0.25)
    assert [t._gait_in_half(k) for k in range(4)] == ["walk", "walk", "left", "left"]
    t._log_gait(0.5 + 4.5 * half, "stop")
    assert t._clock(0.5 + 4.6 * half) is None
    t._log_gait(20.0, "right")
    assert t._clock(20.0 + 0.5 * half) == (0, pytest.approx(0.5))
    assert t._gait_in_half(0) == "right"
    # poses stop arriving: the tracker stops the robot, and the clock
    t.on_pose(20.0, 0.0, 0.1, math.pi / 2)
    assert t.decide(21.0).gait == "stop" and t._clock(21.0) is None


@settings(max_examples=15, deadline=None)
@given(st.floats(122, 134), st.floats(90, 150), st.sampled_from([-1, 1]),
       st.floats(0.85, 1.15))
def test_a_robot_that_turns_15_percent_off_gets_corners_rounded_to_its_own_circle(
        height_mm, angle_deg, side, factor):
    """Legs perturbed +-15 %: once the learned turn factor says so, the steered path
    keeps the bound at 1.1x the turning radius the robot has (R / factor), at any
    height where the robot turns."""
    cal = calibration.load()
    model = trackers.model_for(cal)
    r_turn = turning.turning_radius_m(model, height_mm, side) / factor
    a = side * math.radians(angle_deg)
    path = _corner(a, 4.0 * r_turn + 0.5, math.pi / 2, z=height_mm / 1000)
    t = trackers.make("horizon", path, cal=cal)
    t.model.scale(1.0, factor, factor)
    t._round()
    assert _peak(t.reference, path) == pytest.approx(
        turning.corner_bound_m(1.1 * r_turn, a), rel=0.02, abs=2e-4)


@settings(max_examples=6, deadline=None)
@given(st.floats(-0.3, 0.3), st.floats(0.0, 1.4), st.floats(-3.1, 3.1), st.integers(0, 1),
       st.sampled_from(["walk", "left", "right"]))
def test_on_the_gait_clock_the_pruned_search_still_picks_the_scans_plan(x, y, yaw, parity,
                                                                         gait):
    """clock_phase: more plans (turns of any number of half phases, S-turns with a
    walk between) on the half-phase steps; the pruned search picks what a scan of
    every plan's cost picks."""
    path = S.corner(120.0, leg_m=1.5)
    t = trackers.make("horizon", path, cal=calibration.load(), clock_phase=True)
    assert len(t.plans) > len(trackers.make("horizon", path, cal=calibration.load()).plans)
    t.gait, t._parity0 = gait, parity
    costs = t._costs(x, y, yaw, y)
    assert t._best_plan(x, y, yaw, y) is t.plans[costs.index(min(costs))]
