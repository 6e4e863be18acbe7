"""The corner planner (sorx.corner_plan): near a sharp corner or U-turn, a bounded
search over half phases keeps the robot near the least peak its gaits allow.
On the gait model itself (the plant is GaitModel.half) it comes within a few
per cent of turning.gait_bound_m; each decision's search is bounded in states and
does not grow with the path's point count; on the twin the horizon tracker with
corner_search=True comes near the turning bound on drawn corners and U-turns
(tools/bench_trackers.py --goals / --drawn print the figures)."""
import math

import pytest
from hypothesis import Phase, given, settings, strategies as st

from sorx import calibration, corner_plan, paths, trackers
from sorx.turning import turning_radius_m
from sorx.sim2d import closed_loop, path_shapes as S


@pytest.fixture(scope="module")
def model():
    return trackers.model_for(calibration.load()).at_height(132.0)


def _on_the_model(path, model, planner, s0=0.0):
    """Drive the gait model with the planner's gaits, half phase by half phase, from
    the path at s0 (its start); (peak distance to the path, per-decision states,
    reached)."""
    x, y, yaw, _ = path.at(s0)
    parity, progress, peak, states = 0, s0, 0.0, []
    for _ in range(200):
        n0 = planner.nodes
        gait = planner.plan(x, y, yaw, parity, progress)
        states.append(planner.nodes - n0)
        if gait is None:
            return peak, states, progress >= planner.windows[-1][1] - 1e-9
        for k in range(1, 9):
            px, py, _ = model.half(x, y, yaw, gait, parity, k / 8.0)
            d, s = paths.nearest(path, px, py)
            peak = max(peak, d)
        x, y, yaw = model.half(x, y, yaw, gait, parity)
        progress = max(progress, paths.nearest(path, x, y)[1])
        parity = 1 - parity
    return peak, states, False


def test_on_the_gait_model_a_corner_comes_within_a_few_percent_of_the_bound(model):
    path = S.corner(-120.0, leg_m=1.0)             # to the right: tripod B's turns
    # the search itself: without the shift toward the inside, a margin for a robot
    # that differs from its model (with it, 1.15x here)
    planner = corner_plan.CornerPlanner(path, model, inside_m=0.0)
    assert len(planner.windows) == 1
    peak, states, reached = _on_the_model(path, model, planner)
    bound = planner.windows[0][6]           # the continuous bound, 0.091 m at 132 mm
    assert reached
    assert bound < peak <= 1.12 * bound, (peak, bound)
    # every decision's search is bounded: the ladder's rungs, and the retries below
    p = planner
    assert max(states) <= (len(p.ladder) + 2) * p.max_nodes + len(p.ladder) * p.retry_nodes


def test_the_shift_toward_the_inside_is_a_margin_outside_not_room_inside(model):
    """A one-way window's distances: 5 mm more on the outside (where the swing out
    and a lagging turn put the peak), the true distance on the inside: a robot that
    turns tighter than its model is not let cut the corner deeper (inside_room, the
    distance to the shifted path, gave it 5 mm there: the 90 deg corner's peak on
    the twin, seed 0, was that cut)."""
    p = corner_plan.CornerPlanner(S.corner(90.0, leg_m=1.5), model)
    assert p.inside_m == 0.005
    assert p.kept_m(0.03, False, 0.005) == pytest.approx(0.035)
    assert p.kept_m(0.03, True, 0.005) == pytest.approx(0.03)
    assert p.kept_m(0.002, True, 0.005) == pytest.approx(0.002)
    roomy = corner_plan.CornerPlanner(S.corner(90.0, leg_m=1.5), model, inside_room=True)
    assert roomy.kept_m(0.03, True, 0.005) == pytest.approx(0.025)
    # on the gait model the margin costs less than the room did: 1.10x of the
    # continuous bound, where inside_room gives 1.14x (without the shift 1.07x)
    path = S.corner(-120.0, leg_m=1.0)
    planner = corner_plan.CornerPlanner(path, model)
    peak, _, reached = _on_the_model(path, model, planner)
    assert reached
    assert peak <= 1.11 * planner.windows[0][6], (peak, planner.windows[0][6])


def test_the_windows_do_not_depend_on_the_point_count(model):
    """A corner drawn with a point every millimetre is planned on the tracker's
    simplified path: the same windows as the two lines, so the same search."""
    z = 0.132
    dense = paths.polyline([(0.0, 0.001 * k, z) for k in range(1501)] +
                           [(-0.001 * k * math.sin(math.radians(60)),
                             1.5 - 0.001 * k * math.cos(math.radians(60)), z)
                            for k in range(1, 1501)])
    sparse = paths.polyline([(0.0, 0.0, z), (0.0, 1.5, z),
                             (-1.5 * math.sin(math.radians(60)),
                              1.5 - 1.5 * math.cos(math.radians(60)), z)])
    a = trackers.make("horizon", dense, cal=calibration.load(), corner_search=True)
    b = trackers.make("horizon", sparse, cal=calibration.load(), corner_search=True)
    assert len(a.path.segments) == len(b.path.segments) == 2
    assert len(a.corners.windows) == len(b.corners.windows) >= 1
    for wa, wb in zip(a.corners.windows, b.corners.windows):
        assert wa[:7] == pytest.approx(wb[:7], abs=1e-6)
        # the turns inside (height, angle, arc radius): what its bound is taken from
        assert len(wa[7]) == len(wb[7])
        for ea, eb in zip(wa[7], wb[7]):
            assert ea[:2] == pytest.approx(eb[:2], abs=1e-6) and ea[2] == eb[2]


def test_no_window_where_the_robot_hardly_turns_or_the_path_is_gentle(model):
    # a window from 25 deg: a 30 deg corner's is planned (on the twin its peak
    # 0.083 m against the horizon planner's 0.140, seeds 0-2), a 20 deg one is not
    assert len(corner_plan.CornerPlanner(S.corner(30.0, leg_m=1.5), model).windows) == 1
    gentle = S.corner(20.0, leg_m=1.5)
    assert corner_plan.CornerPlanner(gentle, model).windows == []
    high = S.corner(120.0, leg_m=1.5, z=0.141)      # R over 1 m there
    assert corner_plan.CornerPlanner(high, model).windows == []
    p = corner_plan.CornerPlanner(gentle, model)
    assert p.plan(0.0, 0.5, math.pi / 2, 0, 0.5) is None


def _bound(path, kind, v):
    m = trackers.model_for(calibration.load()).at_height(path.at(0.0)[3] * 1000.0)
    return S.turning_bound_m(m, kind, angle_deg=v, radius_m=v)


@settings(max_examples=1, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(st.sampled_from(["corner", "uturn"]), st.floats(0, 1), st.sampled_from([-1, 1]),
       st.integers(0, 2))
def test_on_the_twin_sharp_corners_and_u_turns_come_near_the_bound(kind, u, side, seed):
    """Drawn corners of 90-150 deg and U-turns of r 0.15-0.3 m (a right one
    mirrored), either way, 132 mm: every end reached, the peak within 1.6x the
    turning bound (the worst of tools/bench_trackers.py --goals, seeds 0-2: 1.36x,
    the 0.3 m U-turn, against both sides' mean radius;
    test_turn_heights draws the height and the legs too)."""
    if kind == "corner":
        v = 90.0 + 60.0 * u
        path = S.corner(side * v, leg_m=1.5)
    else:
        v = 0.15 + 0.15 * u
        path = S.hairpin(leg_m=1.0, radius_m=v)
        if side < 0:
            z = 0.132
            path = paths.Path([paths.Line(0, 0, 0, 1.0, z, z),
                               paths.Arc(v, 1.0, v, math.pi, -math.pi, z, z),
                               paths.Line(2 * v, 1.0, 2 * v, 0.0, z, z)])
    r = closed_loop.run(path=path, seed=seed, tracker_options={"corner_search": True})
    b = _bound(path, kind, v)
    assert r["reached_end"], r["stop_reason"]
    assert r["distance_m"]["max"] <= 1.6 * b, (r["distance_m"]["max"], b)


@settings(max_examples=2, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(st.floats(90.0, 150.0), st.sampled_from([-1, 1]))
def test_a_plan_keeps_its_peak_on_the_plants_whose_turns_lag_and_lead(model, angle, side):
    """Drawn corners of 90-150 deg, either way: the plan from the window's start
    keeps its peak at every move's end on the model and on the plants whose turns
    are worst_turn and lead_turn of the model's (their headings within
    plant_cap_deg of the model's): slack for a turn that lags or leads, which a
    robot turning every cycle at its limit cannot make up."""
    path = S.corner(side * angle, leg_m=1.5)
    p = corner_plan.CornerPlanner(path, model, worst_turn=0.95, lead_turn=1.05)
    assert p._plants() == (0.95, 1.05)
    assert corner_plan.CornerPlanner(path, model)._plants() == ()
    with pytest.raises(ValueError, match="worst_turn"):
        corner_plan.CornerPlanner(path, model, worst_turn=1.2)
    # the cap: a plant's heading is the model's, off by at most plant_cap_deg
    assert p._plant_yaw(0.0, math.radians(200), 0.95) == pytest.approx(
        math.radians(200 - 5))
    assert p._plant_yaw(0.0, math.radians(40), 1.05) == pytest.approx(math.radians(42))
    w = p.windows[0]
    x, y, yaw, _ = path.at(w[0])
    gait = p.plan(x, y, yaw, 0, w[0])
    assert gait is not None
    plan, peak = p._plan[1], p._peak
    moves, (th_l, th_r) = p._gait_moves(), p._turns
    for f in (1.0,) + p._plants():
        px, py, kl, kr, parity = x, y, 0, 0, 0
        for mi in plan:
            dx, dy, dl, dr, _, move_m = moves[parity][mi]
            h = p._plant_yaw(yaw, kl * th_l - kr * th_r, f)
            px += dx * math.cos(h) - dy * math.sin(h)
            py += dx * math.sin(h) + dy * math.cos(h)
            if move_m:
                assert paths.nearest(path, px, py)[0] <= peak + 1e-9, (f, peak)
            kl, kr, parity = kl + dl, kr + dr, 1 - parity


@settings(max_examples=2, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(st.sampled_from(["corner", "uturn"]), st.floats(0, 1))
def test_the_default_turns_lower_down_within_the_goal_of_the_paths_height(kind, u):
    """horizon+corner (the default) lowers the body around a sharp corner or U-turn
    at 132 mm to the highest height where the robot turns on a 0.262 m circle (0.38 m
    at 132 mm; trackers.CORNER_TURN_HEIGHTS; 124.5 mm on the shipped rates), and plans the corner there: on the gait
    model at that height its peak is within 1.3x the turning bound at the path's
    height (issue 24's goal; on the twin: tools/bench_trackers.py --goals).
    `horizon` keeps the height there, as does the default with turn_heights=False."""
    if kind == "corner":
        v = 90.0 + 60.0 * u
        path = S.corner(v, leg_m=1.5)
    else:
        v = 0.15 + 0.15 * u
        path = S.hairpin(leg_m=1.0, radius_m=v)
    cal = calibration.load()
    t = trackers.make("horizon+corner", path, cal=cal)
    # down to the highest height (0.5 mm steps) whose turning radius is the target's
    assert len(t.turn_windows) == 1
    h = t.turn_windows[0][2]
    model = trackers.model_for(cal)
    side = 1                                  # both turn left
    target = trackers.CORNER_TURN_HEIGHTS["target_radius_m"]
    assert h < 132.0 and turning_radius_m(model, h, side) <= target
    assert turning_radius_m(model, h + 0.5, side) > target
    assert trackers.make("horizon", path, cal=cal).turn_windows == []
    assert trackers.make("horizon+corner", path, cal=cal, turn_heights=False).turn_windows == []
    low = trackers.model_for(cal).at_height(t.turn_windows[0][2])
    planner = corner_plan.CornerPlanner(t.turn_path, low)
    peak, _, reached = _on_the_model(path, low, planner, planner.windows[0][0])
    b = _bound(path, kind, v)
    assert reached
    assert peak <= 1.3 * b, (peak, b)
