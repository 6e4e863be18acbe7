"""Honest ends and starts: a path the end rule would call reached before the robot
moves is refused in one line; `sim run --start X,Y,HEADING_DEG` starts anywhere, and
every tracker then joins the path (1 m off, facing away, included) and reaches its end."""
import math

import pytest
from click.testing import CliRunner

from sorx import paths, trackers
from sorx.desktop.cli import cli
from sorx.sim2d import closed_loop


@pytest.mark.parametrize("name", sorted(trackers.TRACKERS))
def test_a_path_no_longer_than_the_end_tolerance_is_refused(name):
    short = paths.line(0.0, 0.0, 0.0, 0.1, 0.132)
    with pytest.raises(ValueError, match="0.100 m long, no longer than the 0.150 m"):
        trackers.make(name, short)
    trackers.make(name, short, end_tolerance_m=0.05)          # a smaller tolerance: fine
    trackers.make(name, short, end_rule="paper")              # the end line: fine


def test_sim_run_refuses_a_short_path_in_one_line_before_moving(tmp_path):
    f = tmp_path / "short.csv"
    f.write_text("x_m,y_m,z_m\n0,0,0.132\n0,0.1,0.132\n")
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(f)])
    assert r.exit_code == 1 and "Traceback" not in r.output, r.output
    assert r.output.strip().splitlines() == [
        "Error: the path is 0.100 m long, no longer than the 0.150 m end tolerance: it "
        "would count as reached before the robot moves (give a longer path or a smaller "
        "end tolerance)"]


@pytest.mark.parametrize("args, says", [
    (["--start", "1,0"], "give X,Y,HEADING_DEG"),
    (["--start", "1,nan,0"], "give X,Y,HEADING_DEG"),
    (["--start", "a,b,c"], "give X,Y,HEADING_DEG"),
    (["--start", "1,0,0", "--start-heading", "10"], "not both")])
def test_sim_run_refuses_a_bad_start(args, says):
    r = CliRunner().invoke(cli, ["sim", "run", "line"] + args)
    assert r.exit_code == 2 and says in r.output and "Traceback" not in r.output, r.output


def test_a_far_start_facing_away_is_not_a_stall():
    """Turning about in place makes no progress along the path for longer than the
    stall time: while the centre is off the path, turning toward it counts."""
    path = paths.line(0.0, 0.0, 0.0, 3.0, 0.132)
    t = trackers.make("horizon", path, stall_s=5.0)
    yaw = 0.0                                   # 1 m to the right, facing away (+x)
    for k in range(200):                        # 20 s turning left at 9 deg/s
        yaw += math.radians(0.9)
        t.on_pose(0.1 * k, 1.0, 0.5, yaw)
        d = t.decide(0.1 * k)
        assert d.reason != "stalled", k
    for k in range(200, 300):                   # then it stands still: a stall
        t.on_pose(0.1 * k, 1.0, 0.5, yaw)
        d = t.decide(0.1 * k)
    assert d.reason == "stalled"


@pytest.fixture(scope="module")
def far_starts():
    path = paths.line(0.0, 0.0, 0.0, 3.0, 0.132, name="line3")
    return {name: closed_loop.run(path=path, tracker=name, seed=1, start=(1.0, 0.5, 0.0))
            for name in sorted(trackers.TRACKERS)}


@pytest.mark.parametrize("name", sorted(trackers.TRACKERS))
def test_every_tracker_joins_the_path_from_1m_off_facing_away(far_starts, name):
    r = far_starts[name]
    assert r["start"] == {"x_m": 1.0, "y_m": 0.5, "heading_deg": 0.0}
    assert r["reached_end"] and r["final_distance_m"] <= 0.15, r["stop_reason"]
    assert r["joined_path_s"] is not None
    # once joined, the centre keeps to the path (the paper's corridor rule swings
    # across it, as it does on its own line: 0.124 m mean, 0.205 m at most here)
    after = [d for t, _, _, _, d in r["_trace"]["e"] if t >= r["joined_path_s"] + 20.0]
    goal, most = (0.13, 0.22) if name == "corridor" else (0.05, 0.2)
    assert after and sum(after) / len(after) <= goal and max(after) <= most, (
        sum(after) / len(after), max(after))


def test_the_corner_search_has_a_tracker_name_and_is_the_default():
    """`--tracker horizon+corner` (sim run, track, the bench) is the horizon tracker
    with its corner search; it is the default, and an unknown name is refused in one
    line naming the four."""
    path = paths.line(0.0, 0.0, 0.0, 1.0, 0.132)
    t = trackers.make("horizon+corner", path)
    assert isinstance(t, trackers.HorizonTracker) and t.corners is not None
    assert trackers.make("horizon", path).corners is None
    assert trackers.DEFAULT == "horizon+corner"
    r = CliRunner().invoke(cli, ["sim", "run", "line", "--tracker", "nope"])
    assert r.exit_code == 2 and "horizon+corner" in r.output and "Traceback" not in r.output
    for cmd in (["sim", "run", "--help"], ["track", "--help"]):
        out = " ".join(CliRunner().invoke(cli, cmd).output.split())
        assert "[corridor|horizon|horizon+corner|pursuit]" in out, out
        assert "[default: horizon+corner]" in out, out


def test_pursuit_turns_at_half_the_calibrated_turn_where_that_is_more():
    """A look-ahead point 0.1 rad off: pursuit turns on a robot calibrated to turn
    10 deg a cycle (threshold 0.09 rad), walks on one calibrated to 12.4 deg (half of
    it, 0.108 rad: its turn would overshoot the error by more than it had)."""
    path = paths.line(0.0, 0.0, 0.0, 3.0, 0.132)
    got = {}
    for deg in (10.0, 12.4):
        t = trackers.PursuitTracker(path, model=trackers.GaitModel(turn_deg_per_cycle=deg),
                                    learn=False, round_corners=False, turn_heights=False,
                                    latency_cycles=0.0)
        got[deg] = t._steer(0.0, 0.0, math.pi / 2 - 0.1, None)[0]
    assert got == {10.0: "left", 12.4: "walk"}
