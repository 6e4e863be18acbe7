"""The robot's own turning circle, learned online: the rate estimator measures a
turning cycle's forward distance (its stride) beside the turn, taking the walking
factor until a turning cycle has measured it, bounded as the other factors; the
corner search plans each window at the circle learned so far (its ladder's bound
and its reference). Cheap: on the gait model, no twin (tools/bench_trackers.py
--goals / --drawn print the figures on the twin)."""

import pytest
from hypothesis import given, settings, strategies as st

from sorx import calibration, corner_plan, trackers, turning
from sorx.sim2d import path_shapes as S

SHIPPED = calibration.load()


def _model():
    return trackers.model_for(SHIPPED).at_height(132.0)


def _feed(est, truth, plan, t0=0.0):
    """Poses at 10 Hz of a robot moving as `truth` (a GaitModel) through `plan`
    [(gait, cycles)]."""
    t, x, y, yaw = t0, 0.0, 0.0, 0.0
    for gait, cycles in plan:
        for _ in range(int(round(cycles * truth.phase_s / 0.1))):
            x, y, yaw = truth.advance(x, y, yaw, gait, 0.1 / truth.phase_s)
            t += 0.1
            est.on_decision(t, x, y, yaw, gait)
    return t


def test_the_stride_follows_the_walk_until_a_turn_measures_it():
    model, truth = _model(), _model()
    truth.scale(0.85, 1.0, 1.0, 0.7)        # walks 15 % less, turns on a tighter circle
    est = trackers.RateEstimator(model, stride=True)
    t = _feed(est, truth, [("walk", 12)])
    assert est.updates["stride"] == 0
    assert est.factors["stride"] == pytest.approx(est.factors["walk"])
    assert est.factors["walk"] == pytest.approx(0.85, abs=0.03)
    r0 = turning.turning_radius_m(model, 132.0, 1)
    assert r0 == pytest.approx(0.85 * model.base_turn_m / model.left_rad, rel=0.04)
    _feed(est, truth, [("left", 12)], t0=t)
    assert est.updates["stride"] >= 5
    assert est.factors["stride"] == pytest.approx(0.7, abs=0.03)
    assert model.turn_m == pytest.approx(0.7 * model.base_turn_m, rel=0.04)
    assert est.report()["stride_factor"] == pytest.approx(0.7, abs=0.03)


def test_without_stride_the_model_keeps_its_turning_stride_but_reports_it():
    model, truth = _model(), _model()
    truth.scale(1.0, 1.0, 1.0, 0.7)
    est = trackers.RateEstimator(model)
    _feed(est, truth, [("left", 14)])
    assert model.turn_m == pytest.approx(model.base_turn_m)
    assert est.factors["stride"] == pytest.approx(0.7, abs=0.03)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["walk", "left", "right"]),
                          st.floats(-50, 50), st.floats(-50, 50), st.floats(-10, 10)),
                min_size=5, max_size=200))
def test_no_stream_of_poses_moves_the_stride_out_of_bounds_or_far(poses):
    est = trackers.RateEstimator(_model(), stride=True)
    t = 0.0
    for gait, x, y, yaw in poses:
        before = est.factors["stride"]
        t += 1.7
        est.on_decision(t, x, y, yaw, gait)
        v = est.factors["stride"]
        assert est.lo <= v <= est.hi
        assert abs(v - before) <= est.gain * (est.hi - est.lo) + 1e-12


def test_the_corner_search_plans_a_window_at_the_learned_circle():
    model = _model()
    path = S.hairpin(leg_m=1.0, radius_m=0.3, name="u")
    planner = corner_plan.CornerPlanner(path, model, relearn=True)
    (w,) = planner.windows
    r = turning.turning_radius_m(model, 132.0, 1)
    assert planner._bound(w) == pytest.approx(r - 0.3)
    ref_before = planner.reference
    model.scale(1.0, 1.0, 1.0, 0.9)          # a tighter circle, learned
    x, y, yaw, _ = path.at(w[0] + 0.01)
    assert planner.plan(x, y, yaw, 0, w[0] + 0.01) is not None
    assert planner._p0 == pytest.approx(0.9 * r - 0.3)
    assert planner.reference is not ref_before
    # the reference's U-turn is the learned circle's: its farthest point R - r out
    far = max(abs(planner.reference.at(planner.reference.length * k / 400)[0] + 0.3) - 0.3
              for k in range(401))
    assert far == pytest.approx(0.9 * r - 0.3, abs=0.003)
