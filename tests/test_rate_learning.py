"""Learned online: the planners re-estimate how far the robot walks and turns a cycle
from the poses they get, with a bounded, forgetting estimate that a bad pose cannot
run away with; the run's JSON and a plot report it."""
import json

import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from sorx import calibration, trackers
from sorx.desktop.cli import cli
from sorx.sim2d import experiments

SHIPPED = calibration.load()
ROBOT = {"models": {"theta": {"coeffs": [0.0085, 0.0153], "unit": "rad",
                              "range_kpa": [-20, 50]}}}          # bends 15 % less


def _model():
    return trackers.model_for(SHIPPED).at_height(132.0)


def _feed(est, truth, plan, t0=0.0, pose=(0.0, 0.0, 0.0), bad=None):
    """Poses at 10 Hz of a robot moving as `truth` (a GaitModel) through `plan`
    [(gait, cycles)]; bad(k, pose) may replace a pose."""
    t, (x, y, yaw) = t0, pose
    dt = 0.1
    k = 0
    for gait, cycles in plan:
        for _ in range(int(round(cycles * truth.phase_s / dt))):
            x, y, yaw = truth.advance(x, y, yaw, gait, dt / truth.phase_s)
            t += dt
            k += 1
            seen = bad(k, (x, y, yaw)) if bad else (x, y, yaw)
            est.on_decision(t, seen[0], seen[1], seen[2], gait)
    return t


def test_it_learns_a_robot_that_walks_and_turns_less_than_its_calibration():
    model, truth = _model(), _model()
    truth.scale(0.8, 0.6, 1.3)
    est = trackers.RateEstimator(model)
    _feed(est, truth, [("walk", 6), ("left", 6), ("right", 6)] * 2)
    f = est.factors
    assert f["walk"] == pytest.approx(0.8, abs=0.03)
    assert f["left"] == pytest.approx(0.6, abs=0.03)
    assert f["right"] == pytest.approx(1.3, abs=0.05)
    # and the model the planner predicts with now says so
    assert model.walk_m == pytest.approx(0.8 * model.base_walk_m, rel=0.04)
    assert est.rejected == 0 and est.updates["left"] >= 8


def test_it_forgets_a_robot_that_changes():
    model, truth = _model(), _model()
    est = trackers.RateEstimator(model)
    truth.scale(1.0, 0.6, 1.0)
    t = _feed(est, truth, [("left", 8)])
    truth.scale(1.0, 1.0, 1.0)
    _feed(est, truth, [("left", 12)], t0=t)
    assert est.factors["left"] == pytest.approx(1.0, abs=0.05)


def test_a_ratio_at_the_outlier_limit_moves_a_factor_at_most_gain_x_the_bounds():
    model, truth = _model(), _model()
    est = trackers.RateEstimator(model)
    est.factors["walk"] = est.lo
    truth.scale(2.9, 1.0, 1.0)                 # walks 2.9x as far: not an outlier
    _feed(est, truth, [("walk", 2.05)])        # one settling phase, one measured
    assert est.updates["walk"] == 1
    assert est.factors["walk"] == pytest.approx(est.lo + est.gain * (est.hi - est.lo))


def test_a_wild_pose_is_rejected_and_changes_nothing():
    model, truth = _model(), _model()
    est = trackers.RateEstimator(model)
    _feed(est, truth, [("walk", 4)])
    before = dict(est.factors)

    def jump(k, pose):          # motion capture swaps in a marker 2 m away, once a cycle
        return (pose[0] + 2.0, pose[1], pose[2] + 3.0) if k % 66 == 33 else pose
    _feed(est, truth, [("walk", 6)], t0=4 * 6.6 + 0.05, bad=jump)
    assert est.rejected >= 1
    assert est.factors["walk"] == pytest.approx(before["walk"], abs=0.02)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["walk", "left", "right", "stop"]),
                          st.floats(-50, 50), st.floats(-50, 50), st.floats(-10, 10)),
                min_size=5, max_size=300))
def test_no_stream_of_poses_moves_a_factor_out_of_bounds_or_far_in_one_cycle(poses):
    est = trackers.RateEstimator(_model())
    est.factors["walk"] = est.lo           # the worst start: a bound, the ratio far off
    t = 0.0
    for gait, x, y, yaw in poses:
        before = dict(est.factors)
        t += 1.7
        est.on_decision(t, x, y, yaw, gait)
        for k, v in est.factors.items():
            assert est.lo <= v <= est.hi
            assert abs(v - before[k]) <= est.gain * (est.hi - est.lo) + 1e-12


@pytest.fixture(scope="module")
def robot_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("robot") / "bends_less.json"
    f.write_text(json.dumps(ROBOT))
    return str(f)


def test_on_the_twin_the_estimate_finds_the_robots_rates_and_is_reported(robot_file,
                                                                        tmp_path):
    png = tmp_path / "rates.png"
    r = CliRunner().invoke(cli, ["sim", "run", "arc", "--robot", robot_file, "--json",
                                 "--rates-plot", str(png)])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output[r.output.index("{"):])
    est = rep["rate_estimates"]
    truth = experiments.gait_rates((132.0,), cycles=2, robot=calibration.load(robot_file))
    i = SHIPPED.gait_rates["height_mm"].index(132.0)
    # the arc turns left: the left factor is learned, nearer the robot's ratio (about
    # 0.65) than the calibration's 1 (in a run's short turns the robot turns a little
    # more a cycle than in a long one)
    ratio = truth["left_deg_per_cycle"][0] / SHIPPED.gait_rates["left_deg_per_cycle"][i]
    assert est["updates"]["left"] >= 3
    assert abs(est["left_factor"] - ratio) < 0.5 * abs(1.0 - ratio), (est, ratio)
    walk = truth["walk_mm_per_cycle"][0] / SHIPPED.gait_rates["walk_mm_per_cycle"][i]
    assert est["walk_factor"] < 1.0 and abs(est["walk_factor"] - walk) < \
        abs(1.0 - walk), (est, walk)
    assert png.stat().st_size > 1000
    assert "learned gait rates" not in r.output        # JSON only with --json
