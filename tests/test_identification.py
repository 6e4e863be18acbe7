"""Parameter identification: the twin's true legs apart from the controller's belief,
the extension test (twin, prompt), the fit and the calibration it writes, and the loop
closing: a fit of legs that differ from the paper's recovers them and improves
position control."""
import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner

from sorx import calibration
from sorx.desktop.cli import cli
from sorx.desktop.extension_test import FIELDS, Procedure, TwinRuler, plan
from sorx.desktop.fit import FitError, fit, load
from sorx.desktop.link import Link
from sorx.sim2d import experiments

LEGS = {"models": {"one_w": {"coeffs": [0.017, 0.492, 56.801]},      # +3 mm
                   "two_w": {"coeffs": [0.010, 0.309, 54.821]}}}     # -2 mm


@pytest.fixture(scope="module")
def robot_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("robot") / "legs.json"
    f.write_text(json.dumps(LEGS))
    return str(f)


@pytest.fixture(scope="module")
def measured(tmp_path_factory, robot_file):
    out = tmp_path_factory.mktemp("ext") / "ext.csv"
    r = CliRunner().invoke(cli, ["sim", "extension-test", "--robot", robot_file, "--out",
                                 str(out), "--seed", "1"])
    assert r.exit_code == 0, r.output
    return str(out)


@pytest.mark.xdist_group("extension_test")   # shares a module fixture
def test_the_extension_test_covers_table_one_and_the_bending_angle(measured):
    rows = list(csv.DictReader(open(measured)))
    cal = calibration.load()
    steps = plan(cal)
    assert len(rows) == 4 * len(steps)
    cases = {r["case"] for r in rows}
    assert cases == {"one_wo", "one_w", "two_wo", "two_w", "theta"}
    desired = sorted({float(r["desired_kpa"]) for r in rows if r["case"] == "one_w"})
    # from the commandable minimum every 4 kPa, and the maximum itself
    assert desired[0] == -20.0 and desired[1] - desired[0] == 4.0 and desired[-1] == 33.0
    assert {r["legs"] for r in rows if r["case"].startswith("two")} == {"1+3"}
    assert all(r["ruler"] == "twin" for r in rows)


@pytest.mark.xdist_group("extension_test")   # shares a module fixture
def test_the_fit_recovers_legs_that_differ_and_position_control_improves(measured,
                                                                         robot_file,
                                                                         tmp_path):
    out = tmp_path / "fitted.json"
    r = CliRunner().invoke(cli, ["model", "fit", measured, "--out", str(out), "--json",
                                 "--plot", str(tmp_path / "fit.png")])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.stdout)
    for name in ("one_w", "two_w", "theta"):
        m = rep["models"][name]
        assert set(m) == {"coeffs", "r2", "rmse", "range_kpa", "n", "residuals"}
        assert m["r2"] > 0.98 and m["n"] >= 20
    fitted = calibration.load(str(out))           # complete and valid
    truth = calibration.load(robot_file)
    for name in ("one_w", "two_w"):
        lo, hi = fitted.models[name].p_min_kpa, fitted.models[name].p_max_kpa
        for p in np.linspace(lo, hi, 50):
            assert abs(fitted.models[name](p) - truth.models[name](p)) < 1.0, (name, p)
    shipped = calibration.load()
    before, _ = experiments.position_control(seed=0, cal=shipped, robot=truth)
    after, _ = experiments.position_control(seed=0, cal=fitted, robot=truth)
    assert abs(after["steady_height_error_mm"]["mean"]) < \
        abs(before["steady_height_error_mm"]["mean"])
    assert after["steady_height_error_mm"]["std"] < before["steady_height_error_mm"]["std"]
    # the whole run's mean holds the transients as well (a stance leg's lift lag errs
    # low, seed 0: -0.26 mm on the legs the shipped calibration knows): the fitted
    # calibration brings it back to what a robot its calibration knows errs
    known = experiments.position_control(seed=0)[0]["height_error_mm"]["mean"]
    assert abs(after["height_error_mm"]["mean"] - known) < \
        abs(before["height_error_mm"]["mean"] - known)
    assert (tmp_path / "fit.png").stat().st_size > 10000
    # the board takes it: deploy merges and checks it
    r = CliRunner().invoke(cli, ["deploy", "--dry-run", "--calibration", str(out)])
    assert r.exit_code == 0, r.output


def _csv(tmp_path, rows, name="d.csv"):
    f = tmp_path / name
    with open(f, "w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        for case, p, v in rows:
            w.writerow({"case": case, "legs": "5", "channel": 7, "desired_kpa": p,
                        "measured_kpa": p, "sample": 0,
                        "length_mm": "" if case == "theta" else v,
                        "angle_rad": v if case == "theta" else "", "board_time_s": 0,
                        "ruler": "manual"})
    return str(f)


def _good(case, lo=-20, hi=32):
    if case == "theta":
        return [(case, p, 0.01 * p + 0.015) for p in range(0, hi, 4)]
    return [(case, p, 0.017 * p * p + 0.49 * p + 54) for p in range(lo, hi, 4)]


@pytest.mark.parametrize("bad, message", [
    (lambda: _good("one_w") + _good("theta"), "no measurements for two_w"),
    (lambda: _good("one_w") + [("two_w", 10.0, 60.0)] * 8 + _good("theta"),
     "only 1 distinct pressure"),
    (lambda: _good("one_w") + _good("two_w")[:2] + _good("theta"), "cannot fit"),
    (lambda: _good("one_w") + [("two_w", p, 80 - p) for p in range(0, 30, 4)]
     + _good("theta"), "falls near"),
    (lambda: _good("one_w") + _good("two_w") + _good("theta") + [("one_w", "nan", 3)],
     "not a finite number"),
    (lambda: _good("one_w") + _good("two_w") + [("bend", 3.0, 0.1)], "unknown case"),
])
def test_bad_data_is_refused_with_the_reason(tmp_path, bad, message):
    path = _csv(tmp_path, bad())
    with pytest.raises(FitError, match=message):
        fit(load(path))
    r = CliRunner().invoke(cli, ["model", "fit", path, "--out", str(tmp_path / "c.json")])
    assert r.exit_code == 1 and message in r.output and "Traceback" not in r.output
    assert not (tmp_path / "c.json").exists()          # nothing written


def test_not_a_data_file_is_refused(tmp_path):
    f = tmp_path / "x.csv"
    f.write_text("a,b\n1,2\n")
    r = CliRunner().invoke(cli, ["model", "fit", str(f)])
    assert r.exit_code == 1 and "not an extension test's CSV" in r.output


class Interrupting(TwinRuler):
    def __init__(self, twin, after):
        TwinRuler.__init__(self, twin)
        self.left = after

    def length_mm(self, legs, p):
        self.left -= 1
        if self.left < 0:
            raise KeyboardInterrupt
        return TwinRuler.length_mm(self, legs, p)


@pytest.fixture(scope="module")
def shipped_measured(tmp_path_factory):
    """The shipped robot's extension test, interrupted after 37 rows and resumed: the
    CSV, the rows after the interruption, the twin's state after the vent it was sent,
    and the rows the resumed run wrote."""
    out = str(tmp_path_factory.mktemp("shipped") / "ext.csv")
    cal = calibration.load()
    link = Link("sim://?lockstep=1")
    with pytest.raises(KeyboardInterrupt):
        Procedure(link, cal, Interrupting(link.port.twin, 37), out).run()
    rows_then = len(list(csv.DictReader(open(out))))
    twin = link.port.twin
    for _ in range(400):                       # the vent it was sent finishes
        twin.step()
    vented = (max(abs(p) for p in twin.plant.pressure_kpa), any(twin.plant.pumps))
    link.close()
    link = Link("sim://?lockstep=1")
    n = Procedure(link, cal, TwinRuler(link.port.twin), out).run()
    link.close()
    return {"csv": out, "rows_then": rows_then, "vented": vented, "n": n}


@pytest.mark.xdist_group("extension_test_shipped")   # shares a module fixture
def test_an_interrupted_test_vents_and_resumes_without_repeating(shipped_measured):
    cal = calibration.load()
    assert shipped_measured["rows_then"] == 37
    most_kpa, pumping = shipped_measured["vented"]
    assert most_kpa < 2.0 and not pumping
    rows = list(csv.DictReader(open(shipped_measured["csv"])))
    keys = [(r["case"], r["desired_kpa"], r["sample"]) for r in rows]
    assert shipped_measured["n"] == 4 * len(plan(cal)) - 37
    assert len(keys) == len(set(keys)) == 4 * len(plan(cal))


@pytest.mark.xdist_group("extension_test_shipped")   # shares a module fixture
def test_the_fit_of_the_shipped_robot_keeps_the_heights_it_reaches(shipped_measured,
                                                                     tmp_path):
    """Each chamber is measured where it really gets at both ends of its commandable
    range, so the fitted calibration reaches (and walks at) the heights the shipped
    one does, within the fit's noise, and its ranges are the pressures measured."""
    from sorx.desktop.options import height_ranges_mm
    rows = list(csv.DictReader(open(shipped_measured["csv"])))
    shipped = calibration.load()
    for case in ("one_w", "two_w"):
        got = [float(r["measured_kpa"]) for r in rows if r["case"] == case]
        c = shipped.channel(int(next(r["channel"] for r in rows if r["case"] == case)))
        # the chamber got to both ends (within the sensor's noise), vacuum included
        assert min(got) <= c.min_kpa and max(got) >= c.max_kpa - 0.8, (case, min(got),
                                                                       max(got))
    out = tmp_path / "fitted.json"
    r = CliRunner().invoke(cli, ["model", "fit", shipped_measured["csv"], "--out", str(out)])
    assert r.exit_code == 0, r.output
    fitted = calibration.load(str(out))
    for case in ("one_w", "two_w"):
        got = [float(x["measured_kpa"]) for x in rows if x["case"] == case]
        lo, hi = fitted.models[case].p_min_kpa, fitted.models[case].p_max_kpa
        assert min(got) <= lo < min(got) + 0.01 and max(got) - 0.01 < hi <= max(got)
    (r_lo, r_hi), (w_lo, w_hi) = height_ranges_mm(shipped)
    (f_lo, f_hi), (fw_lo, fw_hi) = height_ranges_mm(fitted)
    assert abs(f_lo - r_lo) <= 0.5 and abs(f_hi - r_hi) <= 0.5, (f_lo, f_hi, r_lo, r_hi)
    assert abs(fw_lo - w_lo) <= 0.5 and abs(fw_hi - w_hi) <= 0.5
    # model fit says so: before -> fitted
    assert ("reachable heights: [%.1f, %.1f] -> fitted [%.1f, %.1f] mm"
            % (r_lo, r_hi, f_lo, f_hi)) in r.output
    assert ("walkable  heights: [%.1f, %.1f] -> fitted [%.1f, %.1f] mm"
            % (w_lo, w_hi, fw_lo, fw_hi)) in r.output
    # and a path at the top of the walkable heights is taken
    from sorx import paths
    from sorx.desktop.options import check_path_heights
    check_path_heights(paths.line(0.0, 0.0, 1.0, 0.0, 0.142), fitted, "path")


def test_calibrate_extension_at_the_prompt_and_refusals(tmp_path):
    out = tmp_path / "m.csv"
    r = CliRunner().invoke(cli, ["calibrate", "extension", "--port", "sim://?lockstep=1",
                                 "--manual", "--out", str(out)],
                           input="abc\n500\n" + "55\n" * 400)
    assert r.exit_code == 0, r.output[-500:]
    assert "give a value within [10, 200]" in r.output
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 4 * len(plan(calibration.load()))
    assert rows[0]["length_mm"] == "55.0" and rows[0]["ruler"] == "manual"
    r = CliRunner().invoke(cli, ["calibrate", "extension", "--port", "sim://", "--out",
                                 str(out)])
    assert r.exit_code == 2 and "--mocap SRC or --manual" in r.output
    # the prompt's end of input (a closed terminal) stops it; the board was vented
    out2 = tmp_path / "m2.csv"
    r = CliRunner().invoke(cli, ["calibrate", "extension", "--port", "sim://?lockstep=1",
                                 "--manual", "--out", str(out2)], input="55\n" * 5)
    assert r.exit_code == 130 and "vented" in r.output
    assert len(list(csv.DictReader(open(out2)))) == 5


def test_position_control_command_and_robot_files(robot_file, tmp_path):
    r = CliRunner().invoke(cli, ["sim", "position-control", "--json"])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.stdout)
    for k in ("height_error_mm", "roll_error_rad"):
        assert {"mean", "std"} <= set(rep[k])
    r2 = CliRunner().invoke(cli, ["sim", "position-control", "--json", "--robot", robot_file])
    assert json.loads(r2.stdout)["height_error_mm"] != rep["height_error_mm"]
    g1 = CliRunner().invoke(cli, ["sim", "gait", "walk", "--cycles", "2", "--json"])
    g2 = CliRunner().invoke(cli, ["sim", "gait", "walk", "--cycles", "2", "--json", "--robot",
                                  robot_file])
    assert json.loads(g1.stdout)["distance_m"] != json.loads(g2.stdout)["distance_m"]
    bad = tmp_path / "bad.json"
    bad.write_text('{"models": {"one_w": {"coeffs": "x"}}}')
    for cmd in (["sim", "gait", "walk"], ["sim", "run", "line"], ["sim", "position-control"],
                ["sim", "step-response"], ["sim", "extension-test", "--out",
                                           str(tmp_path / "e.csv")]):
        r = CliRunner().invoke(cli, cmd + ["--robot", str(bad)])
        assert r.exit_code == 2 and "--robot" in r.output and "Traceback" not in r.output, \
            (cmd, r.output)


def test_a_chamber_that_does_not_get_to_an_end_is_measured_where_it_stopped(tmp_path):
    """Given too little time to fill (as with a pump that cannot), the test says so,
    with the reading, and goes on."""
    said = []
    link = Link("sim://?lockstep=1")
    try:
        proc = Procedure(link, calibration.load(), TwinRuler(link.port.twin),
                         str(tmp_path / "e.csv"), say=said.append, reach_timeout_s=0.1)
        proc.tick_hz = link.hello(2.0)["tick_hz"]
        proc._to_end(7, 33.0)
    finally:
        link.close()
    assert len(said) == 1 and said[0].startswith(
        "channel 7 did not reach 33 kPa within 0.1 s (it reads "), said
    reads = float(said[0].split("it reads ")[1].split(" kPa")[0])
    assert 0.0 < reads < 28.0, said


# a robot 30 % stiffer than the paper's: its legs extend (and shorten) less per kPa,
# so tripod A reaches [120.2, 136.6] mm: not the paper's 120 mm
STIFF = {"models": {"one_w": {"coeffs": [0.0119, 0.3444, 53.801]},
                    "two_w": {"coeffs": [0.007, 0.2163, 56.821]}}}


def test_position_control_on_a_robot_that_cannot_reach_the_papers_heights(tmp_path):
    """Tested at heights inside its own reachable range, and one line says so."""
    from sorx.pose import height_range_mm
    f = tmp_path / "stiff.json"
    f.write_text(json.dumps(STIFF))
    stiff = calibration.load(str(f))
    lo, hi = height_range_mm(stiff, "A")
    assert lo > 120.0 and hi > 132.0
    (high, low), (roll_h, roll), note = experiments.position_targets(stiff)
    assert lo < low < high <= hi and high == 132.0 and roll == 0.17
    assert lo < roll_h - 6 and roll_h + 6 < hi
    assert note.startswith("tripod A reaches [%.1f, %.1f] mm" % (lo, hi))
    r = CliRunner().invoke(cli, ["--calibration", str(f), "sim", "position-control"])
    assert r.exit_code == 0, r.output
    lines = r.output.splitlines()
    assert lines[0] == note and sum("tripod A reaches" in x for x in lines) == 1
    assert "tested at 132.0 / %.1f mm, roll +/-0.17 rad at %.1f mm" % (low, roll_h) in note
    steady = float(lines[2].split(":")[1].split("+/-")[0])
    assert abs(steady) < 2.0                 # it did hold the heights it was given
    # the shipped robot reaches the paper's: its targets, no note
    assert experiments.position_targets(calibration.load()) == ((132.0, 120.0),
                                                                (126.0, 0.17), None)


def test_the_mocap_ruler_reads_a_legs_length_off_the_body_pose():
    import math
    from sorx.desktop.extension_test import MocapRuler
    from sorx.desktop.mocap import Pose
    from sorx.frames import quat_from_rpy
    cal = calibration.load()

    class Still:
        def __init__(self, pose):
            self.pose = pose

        def get(self, block_s):
            return self.pose
    # body level at 130 mm: every leg is 130 - l0 long
    r = MocapRuler(Still(Pose(0.0, 1, 1, (0.0, 0.0, 0.130), (0, 0, 0, 1), True)), cal, None)
    assert r.length_mm((5,), 10.0) == pytest.approx(130.0 - cal.l0_mm)
    # rolled 0.1 rad (left side up): a left leg is longer by W/2 sin(roll)
    from sorx.robot import leg_attachment_mm
    for leg in (1, 5):
        ax, ay = leg_attachment_mm(leg, cal.body_length_mm, cal.body_width_mm)
        pose = Pose(0.0, 1, 1, (0.0, 0.0, 0.130), quat_from_rpy(0.1, 0.0, 0.3), True)
        got = MocapRuler(Still(pose), cal, None).length_mm((leg,), 10.0)
        assert got == pytest.approx(130.0 + ay * math.sin(0.1) - cal.l0_mm, abs=1e-6)
