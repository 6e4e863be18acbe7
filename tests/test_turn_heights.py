"""Where the robot cannot turn at the path's height (sorx.turn_heights): the trackers
lower the body around the corner to a height where it turns, and back up after; on
drawn corners and U-turns at 122-142 mm, on robots whose legs are off by up to
+-15 %, every end is reached and the peak stays near the turning bound at the
height the robot turns at (tools/bench_trackers.py --drawn prints the figures)."""
import copy
import math

import pytest
from hypothesis import Phase, example, given, settings, strategies as st

from sorx import calibration, paths, trackers, turn_heights, turning
from sorx.sim2d import closed_loop, path_shapes as S


@pytest.fixture(scope="module")
def model():
    return trackers.model_for(calibration.load())


def test_a_sharp_corner_high_up_is_turned_lower_down(model):
    path = S.corner(-137.0, leg_m=1.5, z=0.139)
    assert turning.turning_radius_m(model, 139.0, -1) > 1.5     # no way round at 139 mm
    wins = turn_heights.windows(path, model)
    assert len(wins) == 1
    lo, hi, h = wins[0]
    assert lo < 1.5 < hi                    # around the vertex
    assert 125.0 <= h < 139.0
    assert turning.turning_radius_m(model, h, -1) <= 0.4
    assert turning.turning_radius_m(model, h + 0.5, -1) > 0.4      # the highest such
    assert turn_heights.height_at(wins, 1.5, 139.0) == h
    assert turn_heights.height_at(wins, hi + 1.0, 139.0) == 139.0
    assert h < turn_heights.height_at(wins, hi + 0.15, 139.0) < 139.0   # the ramp up


def test_no_lowering_where_the_robot_turns_or_the_path_is_gentle(model):
    assert turn_heights.windows(S.corner(137.0, leg_m=1.5, z=0.132), model) == []
    assert turn_heights.windows(S.corner(15.0, leg_m=1.5, z=0.140), model) == []
    assert turn_heights.windows(S.hairpin(1.0, 0.2, z=0.128), model) == []
    # the paper's constant rates turn alike at every height: nothing to gain
    assert turn_heights.windows(S.hairpin(1.0, 0.2, z=0.142), trackers.GaitModel()) == []


@pytest.mark.parametrize("name", ["horizon", "pursuit"])
def test_the_decision_asks_for_the_lower_height(name):
    path = S.hairpin(leg_m=1.0, radius_m=0.2, z=0.142)
    t = trackers.make(name, path, cal=calibration.load())
    assert t.turn_windows
    h = t.turn_windows[0][2]
    t.on_pose(0.0, 0.0, 1.0, math.pi / 2)           # at the U-turn's start
    d = t.decide(0.0)
    assert d.height_mm == pytest.approx(h)
    # and the corners there are rounded at that height's radius: the steered path
    # turns about the U-turn's centre on a circle of R there, not of R at 142 mm
    r = turning.turning_radius_m(t.model, h, 1)
    assert t.reference is not t.path
    far = max(paths.nearest(path, *t.reference.at(t.reference.length * k / 200)[:2])[0]
              for k in range(201))
    assert far == pytest.approx(r - 0.2, abs=0.03)
    off = trackers.make(name, path, cal=calibration.load(), turn_heights=False)
    assert off.turn_windows == []
    off.on_pose(0.0, 0.0, 1.0, math.pi / 2)
    assert off.decide(0.0).height_mm == pytest.approx(142.0)


def _robot(f_ext, f_bend):
    models = copy.deepcopy(calibration.load().data["models"])
    for k in ("one_w", "two_w"):
        models[k]["coeffs"] = [c * f_ext for c in models[k]["coeffs"]]
    models["theta"]["coeffs"][0] *= f_bend
    return calibration.load(overrides={"models": models})


@settings(max_examples=1, deadline=None, derandomize=True,
          phases=[Phase.explicit, Phase.reuse, Phase.generate])
@example("uturn", 0.5, -1, 0.1415, 1.03, 1.06, 0, True)     # where no robot turns
@given(st.sampled_from(["corner", "uturn"]), st.floats(0, 1), st.sampled_from([-1, 1]),
       st.floats(0.122, 0.142), st.floats(0.85, 1.15), st.floats(0.85, 1.15),
       st.integers(0, 2), st.booleans())
def test_drawn_corners_and_u_turns_at_any_height_reach_their_end(kind, u, side, z, f_ext,
                                                                  f_bend, seed, corner):
    """A corner of 90-150 deg (1 m legs) or a U-turn of r 0.15-0.3 m (0.9 m legs),
    either way, at 122-142 mm, legs off by up to +-15 %, the horizon tracker with or
    without its corner search: the end is reached, the peak within 1.6x the bound
    at the height the robot turns at (or 0.12 m where that is below a walk's own
    wobble; the worst of --drawn 10 is 1.6x, on a U-turn where the bound is 0)."""
    if kind == "corner":
        v = 90.0 + 60.0 * u
        path = S.corner(side * v, leg_m=1.0, z=z)
    else:
        v = 0.15 + 0.15 * u
        path = S.hairpin(leg_m=0.9, radius_m=v, z=z)
        if side < 0:
            path = paths.Path([paths.Line(0, 0, 0, 0.9, z, z),
                               paths.Arc(v, 0.9, v, math.pi, -math.pi, z, z),
                               paths.Line(2 * v, 0.9, 2 * v, 0.0, z, z)])
    made = []
    r = closed_loop.run(path=path, tracker="horizon", seed=seed, robot=_robot(f_ext, f_bend),
                        tracker_options={"corner_search": corner}, made=made.append)
    wins = getattr(made[0], "turn_windows", [])
    h = min(w[2] for w in wins) if wins else z * 1000.0
    m = trackers.model_for(calibration.load()).at_height(h)
    b = S.turning_bound_m(m, kind, angle_deg=v, radius_m=v)
    assert r["reached_end"], (r["stop_reason"], h)
    assert r["distance_m"]["max"] <= max(1.6 * b, 0.12), (r["distance_m"]["max"], b, h)
    # the report says where the body went down, and to what height
    assert [(w["from_m"], w["to_m"], w["height_mm"]) for w in r["lowered_to_turn"]] == [
        (round(lo, 3), round(hi, 3), round(hh, 1)) for lo, hi, hh in wins]


def test_a_bending_path_high_up_is_followed_lower_down(model):
    """Bends gentler than a corner, where the robot does not turn at all (142 mm):
    lowered too; the same path at 132 mm keeps its height."""
    high = S.random_smooth(4, z=0.142)
    wins = turn_heights.windows(high, model)
    assert wins and all(turning.turning_radius_m(model, w[2], 1) <= 0.4 for w in wins)
    assert turn_heights.windows(S.random_smooth(4, z=0.132), model) == []


@pytest.mark.parametrize("flag, lowered", [([], True), (["--keep-height"], False)])
def test_keep_height_holds_the_paths_height_from_the_command_line(tmp_path, monkeypatch,
                                                                  flag, lowered):
    """`sim run --keep-height` builds the tracker without the lowering; the default
    lowers (the run itself is cut short: only the tracker it builds is looked at)."""
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    built = []

    class Built(Exception):
        pass

    orig = trackers.make

    def make(*args, **kw):
        built.append(orig(*args, **kw))
        raise Built()

    monkeypatch.setattr(trackers, "make", make)
    csv = tmp_path / "hairpin.csv"
    p = S.hairpin(leg_m=1.0, radius_m=0.2, z=0.142)
    csv.write_text("x_m,y_m,z_m\n" + "".join(
        "%.4f,%.4f,0.142\n" % p.at(p.length * k / 60)[:2] for k in range(61)))
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(csv), "--tracker", "horizon"]
                           + flag)
    assert isinstance(r.exception, Built), r.output
    assert bool(built[0].turn_windows) is lowered
