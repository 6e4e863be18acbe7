"""Rates from the calibration, by height: the twin measures what a cycle of each gait
does at each body height (`sorx sim gait-rates`), `sorx model fit --gait-rates` writes
it into a calibration, and the planners' gait model takes it at the path's height."""
import csv
import json
import math

import pytest
from click.testing import CliRunner

from sorx import calibration, paths, trackers
from sorx.desktop.cli import cli
from sorx.desktop.extension_test import FIELDS
from sorx.sim2d import experiments

SHIPPED = calibration.load()


@pytest.fixture(scope="module")
def measured():
    # as the shipped calibration was measured (its measured_with): on the board's
    # schedule one turning cycle differs from the next by about a degree (1 sigma)
    return experiments.gait_rates((132.0, 140.0), cycles=3)


def test_the_twin_turns_slower_the_higher_it_stands(measured):
    r = measured
    assert r["height_mm"] == [132.0, 140.0] and r["phase_s"] == SHIPPED.phase_s
    # 24.5 mm/s, 10 deg a cycle at 132 mm: the paper's figures
    assert 150 <= r["walk_mm_per_cycle"][0] <= 175
    for side in ("left_deg_per_cycle", "right_deg_per_cycle"):
        assert 8.5 <= r[side][0] <= 12.0, r
        assert r[side][1] < 0.5 * r[side][0], r
    # and the shipped calibration states what the twin does, within a degree
    for side in ("left_deg_per_cycle", "right_deg_per_cycle"):
        for k, h in enumerate(r["height_mm"]):
            i = SHIPPED.gait_rates["height_mm"].index(h)
            assert abs(SHIPPED.gait_rates[side][i] - r[side][k]) <= 1.0, (side, h)


def test_the_gait_model_takes_the_rates_at_the_height():
    m = trackers.model_for(SHIPPED)
    rates = SHIPPED.gait_rates
    i132, i140 = rates["height_mm"].index(132.0), rates["height_mm"].index(140.0)
    m.at_height(132.0)
    assert math.degrees(m.left_rad) == pytest.approx(rates["left_deg_per_cycle"][i132])
    assert m.walk_m * 1000 == pytest.approx(rates["walk_mm_per_cycle"][i132])
    m.at_height(140.0)
    assert math.degrees(m.right_rad) == pytest.approx(rates["right_deg_per_cycle"][i140])
    m.at_height(133.0)                            # between two heights: interpolated
    lo, hi = rates["left_deg_per_cycle"][i132], rates["left_deg_per_cycle"][i132 + 1]
    assert math.degrees(m.left_rad) == pytest.approx((lo + hi) / 2)
    m.at_height(200.0)                            # beyond: the last measured
    assert math.degrees(m.left_rad) == pytest.approx(rates["left_deg_per_cycle"][-1])
    # a left turn predicted at 140 mm turns as far as the robot does there
    x, y, yaw = m.at_height(140.0).advance(0.0, 0.0, 0.0, "left", 1.0)
    assert math.degrees(yaw) == pytest.approx(rates["left_deg_per_cycle"][i140])


@pytest.mark.parametrize("name", ["horizon", "pursuit"])
def test_a_planner_on_a_140mm_path_plans_with_140mm_rates(name):
    path = paths.line(0.0, 0.0, 0.0, 2.0, 0.140)
    trk = trackers.make(name, path, cal=SHIPPED)
    trk.on_pose(0.0, 0.0, 0.0, math.pi / 2)
    trk.decide(0.0)
    i = SHIPPED.gait_rates["height_mm"].index(140.0)
    assert math.degrees(trk.model.left_rad) == pytest.approx(
        SHIPPED.gait_rates["left_deg_per_cycle"][i])
    # without rates: the paper's constant 10 deg a cycle
    plain = trackers.make(name, path)
    plain.on_pose(0.0, 0.0, 0.0, math.pi / 2)
    plain.decide(0.0)
    assert math.degrees(plain.model.left_rad) == pytest.approx(10.0)


@pytest.mark.parametrize("change, says", [
    ({"height_mm": [132.0, 130.0]}, "must increase"),
    ({"left_deg_per_cycle": [10.0]}, "has 1 values, height_mm 2"),
    ({"walk_mm_per_cycle": [160.0, float("nan")]}, "not a finite number"),
    ({"turn_mm_per_cycle": [-1.0, 60.0]}, "must be >= 0"),
    ({"speed": 3}, "unknown key gait_rates.speed"),
])
def test_a_bad_gait_rates_section_is_refused_by_name(change, says):
    data = json.loads(json.dumps(SHIPPED.data))
    data["gait_rates"] = {"phase_s": 6.6, "height_mm": [132.0, 140.0],
                          "walk_mm_per_cycle": [162.0, 167.0],
                          "left_deg_per_cycle": [10.0, 1.0],
                          "right_deg_per_cycle": [10.0, 1.4],
                          "turn_mm_per_cycle": [62.0, 80.0]}
    data["gait_rates"].update(change)
    with pytest.raises(calibration.CalibrationError, match=says):
        calibration.check_keys(data)
        calibration.Calibration(data)


def _extension_csv(path):
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        for case in ("one_w", "two_w", "theta"):
            for p in range(-20 if case != "theta" else 0, 32, 4):
                v = 0.01 * p + 0.015 if case == "theta" else 0.017 * p * p + 0.49 * p + 54
                w.writerow({"case": case, "legs": "5", "channel": 7, "desired_kpa": p,
                            "measured_kpa": p, "sample": 0,
                            "length_mm": "" if case == "theta" else v,
                            "angle_rad": v if case == "theta" else "", "board_time_s": 0,
                            "ruler": "manual"})


def test_sim_gait_rates_then_model_fit_writes_them_into_the_calibration(tmp_path):
    rates = tmp_path / "rates.json"
    r = CliRunner().invoke(cli, ["sim", "gait-rates", "--heights", "132,140", "--cycles",
                                 "1", "--out", str(rates)])
    assert r.exit_code == 0, r.output
    assert "140.0" in r.output and "left deg/cycle" in r.output
    data = tmp_path / "ext.csv"
    _extension_csv(data)
    out = tmp_path / "cal.json"
    r = CliRunner().invoke(cli, ["model", "fit", str(data), "--gait-rates", str(rates),
                                 "--out", str(out)])
    assert r.exit_code == 0, r.output
    cal = calibration.load(str(out))
    assert cal.gait_rates["height_mm"] == [132.0, 140.0]
    assert cal.gait_rates["measured_with"].startswith("sorx sim gait-rates")
    # refusals: one line, no traceback, nothing written
    for args, says in (
            (["sim", "gait-rates", "--heights", "140,132"], "increasing heights"),
            (["sim", "gait-rates", "--heights", "200"], "outside the reachable"),
            (["model", "fit", str(data), "--gait-rates", str(data), "--out",
              str(tmp_path / "x.json")], "ext.csv"),
            (["model", "fit", str(data), "--gait-rates", str(rates)], "give --out too")):
        r = CliRunner().invoke(cli, args)
        assert r.exit_code != 0 and says in r.output and "Traceback" not in r.output, \
            (args, r.output)
    assert not (tmp_path / "x.json").exists()


# ---- sorx calibrate gait: a robot's rates from motion capture --------------------------

def _gait_run(out, heights=(132.0,), interrupt_at=None):
    from sorx.desktop.gait_calibration import GaitProcedure
    from sorx.desktop.link import Link
    from sorx.desktop.mocap import open_source
    link = Link("sim://?lockstep=1")
    src = open_source("sim", port=link.port)
    # two cycles: one turning cycle differs from the next by about a degree (1 sigma)
    proc = GaitProcedure(link, SHIPPED, src, out, heights, cycles=2)
    if interrupt_at is not None:
        real = proc._measure
        count = [0]

        def measure(step, w, f):
            if count[0] == interrupt_at:
                raise KeyboardInterrupt
            count[0] += 1
            return real(step, w, f)
        proc._measure = measure
    return link, proc


def test_calibrate_gait_is_vented_on_an_interrupt_and_resumes_without_repeating(tmp_path):
    from sorx.desktop.gait_calibration import load_rows, rates
    out = str(tmp_path / "gait.csv")
    link, proc = _gait_run(out, interrupt_at=1)
    with pytest.raises(KeyboardInterrupt):
        proc.run()
    twin = link.port.twin
    for _ in range(400):                       # the vent it was sent finishes
        twin.step()
    assert max(abs(p) for p in twin.plant.pressure_kpa) < 2.0 and not any(twin.plant.pumps)
    link.close()
    assert list(load_rows(out)) == [(132.0, "walk")]
    link, proc = _gait_run(out)
    assert proc.run() == 2                     # left and right; walk is not measured again
    twin = link.port.twin
    for _ in range(400):
        twin.step()
    assert max(abs(p) for p in twin.plant.pressure_kpa) < 2.0       # vented at the end
    link.close()
    section = rates(load_rows(out), SHIPPED.phase_s)
    i = SHIPPED.gait_rates["height_mm"].index(132.0)
    # the robot measured through its mocap, as the twin's own measurement says
    assert section["walk_mm_per_cycle"][0] == pytest.approx(
        SHIPPED.gait_rates["walk_mm_per_cycle"][i], rel=0.1)
    assert section["left_deg_per_cycle"][0] == pytest.approx(
        SHIPPED.gait_rates["left_deg_per_cycle"][i], abs=2.0)
    # and model fit takes the CSV
    data = tmp_path / "ext.csv"
    _extension_csv(data)
    r = CliRunner().invoke(cli, ["model", "fit", str(data), "--gait-rates", out, "--out",
                                 str(tmp_path / "cal.json")])
    assert r.exit_code == 0, r.output
    assert calibration.load(str(tmp_path / "cal.json")).gait_rates["height_mm"] == [132.0]


def test_the_pose_guards_gate_is_the_fastest_walk_the_rates_state():
    """The jump gate bounds how fast the robot can move, at whatever height it walks:
    the fastest walking cycle of the calibration's gait_rates, not the figure at the
    model's first height (122 mm, where the robot walks slowest)."""
    from sorx.desktop.pose_guard import PoseGuard
    m = trackers.model_for(SHIPPED)
    fastest_m_s = max(SHIPPED.gait_rates["walk_mm_per_cycle"]) / 1000.0 / SHIPPED.phase_s
    assert m.walk_m / m.phase_s < fastest_m_s          # (the model stands at 122 mm)
    g = PoseGuard(model=m)
    assert g.walk_m_s == pytest.approx(fastest_m_s)
    assert g.gate_m_s == pytest.approx(5 * fastest_m_s)
    turn_m_s = max(SHIPPED.gait_rates["turn_mm_per_cycle"]) / 1000.0 / SHIPPED.phase_s
    assert g.speed_m_s["left"] == g.speed_m_s["right"] == pytest.approx(turn_m_s)
