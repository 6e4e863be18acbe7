"""The board walks and turns only within the walkable heights its own calibration gives
(sorx.pose.walkable_range_mm: gait.walkable_mm within both tripods' reach, [121.0,
142.9] mm shipped): a walk or turn at a height the legs reach but outside them is
refused (NACK `unwalkable`, which the desktop prints with the range in mm) and the
running gait goes on at its old pose. Through the real link, on the twin running the
board's Firmware (sim://, in lockstep)."""
import json

import pytest
from click.testing import CliRunner

from sorx import calibration
from sorx.desktop.cli import cli
from sorx.desktop.link import Link, LinkError
from sorx.pose import reachable_range_mm, walkable_range_mm


def _run(link, ticks):
    """`ticks` board ticks (a poll a tick: the lockstep twin's step), heartbeats
    every tenth; returns the telemetry frames read."""
    seen = []
    for k in range(ticks):
        if k % 10 == 0:
            link.heartbeat()
        for f in link.poll():
            if f["type"] == "telemetry":
                seen.append(f)
    return seen


@pytest.fixture
def walking():
    """A walk at 132 mm on the lockstep twin, through a first half phase."""
    link = Link("sim://?lockstep=1")
    link.set_gait("walk", 132.0)
    _run(link, 200)
    yield link
    link.close()


def test_the_walkable_range_is_the_calibrations_within_the_reach():
    cal = calibration.load()
    lo, hi = reachable_range_mm(cal)
    assert walkable_range_mm(cal) == (max(lo, 121.0), min(hi, 142.9))
    assert lo < 120.0 < 121.0          # 120 mm: the legs reach it, the robot barely walks


@pytest.fixture(scope="module")
def setpoints_132():
    """Every setpoint vector of a 132 mm walk, on a fresh twin."""
    link = Link("sim://?lockstep=1")
    try:
        link.set_gait("walk", 132.0)
        return {tuple(t["desired_pa"]) for t in _run(link, 700)}
    finally:
        link.close()


@pytest.mark.parametrize("gait,height_mm", [("walk", 120.0), ("left", 120.0),
                                            ("right", 119.5)])
def test_a_walk_or_turn_at_an_unwalkable_height_is_refused_and_the_walk_goes_on(
        walking, setpoints_132, gait, height_mm):
    link = walking
    twin = link.port.twin
    before = _run(link, 20)[-1]
    assert before["state"] == 2 and before["height_mm"] == 132.0
    with pytest.raises(LinkError, match="set_gait refused: unwalkable"):
        link.set_gait(gait, height_mm)
    # past the next half-phase boundary (3.3 s), where a new pose would take over
    after = _run(link, 400)
    assert after and all(t["state"] == 2 and t["gait"] == 1 and t["height_mm"] == 132.0
                         for t in after)
    assert twin.core.gaits.height_dmm == 1320 and twin.core.gaits.next_height_dmm == 1320
    stance = {tuple(t["desired_pa"]) for t in after}
    assert stance <= setpoints_132, stance - setpoints_132


def test_a_stand_takes_any_reachable_height(walking):
    link = walking
    link.set_gait("stand", 120.0)
    t = _run(link, 400)[-1]            # (from the next half-phase boundary)
    assert t["gait"] == 4 and t["height_mm"] == 120.0


def test_the_board_refuses_by_its_own_calibration_and_the_desktop_prints_the_range(tmp_path):
    """The board's calibration walks at [125, 140] mm; the desktop's is the shipped one
    (which would walk at 122 mm): the board refuses, and `sorx board gait` says so in
    one line with the range in mm."""
    data = json.loads(open(calibration.DEFAULT_PATH).read())
    data["gait"]["walkable_mm"] = [125.0, 140.0]
    p = tmp_path / "board.json"
    p.write_text(json.dumps(data))
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1&calibration=%s" % p,
                                 "gait", "walk", "--height", "122", "--duration", "0"])
    assert r.exit_code == 1, r.output
    line = r.output.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "set_gait refused: unwalkable" in line and "122.0 mm" in line, line
    assert "[121.0, 142.9] mm" in line, line
    r = CliRunner().invoke(cli, ["sim", "gait", "walk", "--height", "120"])
    assert r.exit_code == 2 and "outside the walkable [121.0, 142.9] mm" in r.output, r.output
