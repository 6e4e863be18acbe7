"""Trackers: the paper's corridor logic, pose timeouts, and closed loop on the twin."""
import csv
import json
import math

import pytest
from click.testing import CliRunner
from hypothesis import assume, example, given, settings, strategies as st

from sorx import paths, scenarios, trackers
from sorx.desktop.cli import cli
from sorx.sim2d import closed_loop


def test_corridor_tracker_follows_the_papers_rule():
    t = trackers.make("corridor", scenarios.line(), corridor_m=0.05)
    t.on_pose(0.0, 0.0, 0.2, math.pi / 2)
    assert t.decide(0.0).gait == "walk"
    t.on_pose(0.1, 0.06, 0.3, math.pi / 2)           # outside the right boundary
    assert t.decide(0.1).gait == "left"
    t.on_pose(0.2, 0.01, 0.35, math.pi / 2)          # back inside, not yet across
    assert t.decide(0.2).gait == "left"
    t.on_pose(0.3, -0.001, 0.4, math.pi / 2)         # crossed the path
    assert t.decide(0.3).gait == "walk"
    t.on_pose(0.4, -0.06, 0.45, math.pi / 2)         # outside the left
    assert t.decide(0.4).gait == "right"


@pytest.mark.parametrize("name", sorted(trackers.TRACKERS))
def test_pose_timeout_stops_and_poses_resume(name):
    t = trackers.make(name, scenarios.line(), pose_timeout_s=0.5)
    assert t.decide(0.0).reason == "pose_timeout"
    t.on_pose(1.0, 0.0, 0.1, math.pi / 2)
    assert t.decide(1.2).gait == "walk"
    d = t.decide(1.6)
    assert d.gait == trackers.STOP and d.reason == "pose_timeout"
    t.on_pose(1.7, 0.0, 0.12, math.pi / 2)
    assert t.decide(1.7).gait == "walk"
    t.on_pose(1.8, 0.0, 1.6, math.pi / 2)
    # progress needs to get there; walk the projector along
    for k in range(16):
        t.on_pose(1.9 + k * 0.1, 0.0, 0.1 * k, math.pi / 2)
        t.decide(1.9 + k * 0.1)
    t.on_pose(3.6, 0.0, 1.55, math.pi / 2)
    assert t.decide(3.6).reason == "end_reached"


def test_bad_poses_are_refused_and_change_nothing():
    t = trackers.make("corridor", scenarios.line())
    t.on_pose(1.0, 0.0, 0.1, 0.0)
    for bad in ((float("nan"), 0, 0, 0), (2.0, float("inf"), 0, 0), (0.5, 0, 0, 0)):
        with pytest.raises(ValueError):
            t.on_pose(*bad)
    assert t.pose == (1.0, 0.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="unknown tracker"):
        trackers.make("magic", scenarios.line())


# Every scenario reaches its end on both trackers. The corridor tracker (the paper's
# method, judged by the paper's stop rule) on these runs is seed 0 of `reproduce`, which
# test_reproduce_writes_the_table_and_figures_in_parallel judges by the same bounds; the
# horizon tracker (the default) on the lines and the arc: test_any_path.py's paper runs
# (PAPER_RUNS: seeds 0-2 among them), judged there by the same bounds.
SCENARIOS = [("line", 0), ("line", 15), ("line", -15), ("arc", 0), ("varheight", 0)]


def test_the_varheight_scenario_reaches_its_end():
    r = closed_loop.run("varheight", tracker="horizon", seed=0)
    assert r["reached_end"] and r["stop_reason"] == "end_reached"
    assert r["cross_track_m"]["max_abs"] < 0.3
    assert r["final_distance_m"] <= 0.15


def _corners_deg(pts):
    hs = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]
    return [abs(math.degrees(math.atan2(math.sin(b - a), math.cos(b - a))))
            for a, b in zip(hs, hs[1:])]


@settings(max_examples=4, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.25, 0.25), st.floats(0.25, 0.45),
                          st.floats(0.125, 0.134)), min_size=2, max_size=4))
# the horizon tracker once turned on into the end zone here rather than pay a switch
# back to walking (corners 25, 6 and 21 deg), and passed the end 0.19 m off
@example(legs=[(-0.185546875, 0.404296875, 0.1328125), (0.03125, 0.296875, 0.125),
               (0.0, 0.375, 0.126953125), (0.1328125, 0.34375, 0.125)])
def test_a_generated_csv_path_is_followed_to_its_end(tmp_path_factory, legs):
    """Paths no test names: random zig-zags written to CSV and read back. Corners up
    to 30 deg and heights up to 134 mm: SoRX turns about 10 deg a cycle there, half
    that at 140 mm, and a sharper corner or a higher path can miss its end (README)."""
    pts, x, y = [(0.0, 0.0, 0.132)], 0.0, 0.0
    for dx, dy, z in legs:
        x, y = x + dx, y + dy
        pts.append((x, y, z))
    assume(max(_corners_deg(pts)) <= 30.0)
    f = tmp_path_factory.mktemp("p") / "path.csv"
    f.write_text("x_m,y_m,z_m\n" + "".join("%r,%r,%r\n" % p for p in pts))
    path = paths.load_csv(str(f))
    r = closed_loop.run(path=path, tracker="horizon", seed=1)
    assert r["reached_end"], r


def test_sim_run_json_log_and_plot(tmp_path):
    log, png = tmp_path / "run.csv", tmp_path / "run.png"
    res = CliRunner().invoke(cli, ["sim", "run", "varheight", "--tracker", "horizon", "--json",
                                   "--log", str(log), "--plot", str(png)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for key in ("scenario", "tracker", "reached_end", "sim_time_s", "wall_time_s",
                "cross_track_m", "in_corridor_fraction", "gait_switches", "switches_per_m",
                "height_peak_error_mm", "stop_reason"):
        assert key in out
    assert set(out["cross_track_m"]) == {"mean_abs", "std", "rms", "max_abs", "p95_abs"}
    rows = list(csv.DictReader(log.open()))
    assert len(rows) > 100 and rows[0]["decision"] == "walk" and rows[-1]["reason"] == "end_reached"
    assert "ch8_desired_kpa" in rows[0] and png.stat().st_size > 10000


def test_interrupted_run_leaves_a_complete_log(tmp_path, monkeypatch):
    log = tmp_path / "run.csv"
    calls = []
    real = closed_loop.Twin.step

    def step(self):
        calls.append(1)
        if len(calls) == 1500:
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(closed_loop.Twin, "step", step)
    res = CliRunner().invoke(cli, ["sim", "run", "line", "--log", str(log)])
    assert res.exit_code == 130
    text = log.read_text()
    assert text.endswith("\n")
    rows = list(csv.DictReader(text.splitlines()))
    assert len(rows) == 149 and all(len(r) == len(closed_loop.LOG_FIELDS) + 3 for r in rows)
    assert all(None not in r.values() for r in rows)     # no row cut short


def test_sim_run_refuses_bad_input(tmp_path):
    r = CliRunner().invoke(cli, ["sim", "run"])
    assert r.exit_code == 2 and "SCENARIO" in r.output
    r = CliRunner().invoke(cli, ["sim", "run", "line", "--corridor", "-1"])
    assert r.exit_code == 2
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0,0.13\nfoo\n")
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(bad)])
    assert r.exit_code == 1 and ":2:" in r.output


def test_reproduce_writes_the_table_and_figures_in_parallel(tmp_path):
    r = CliRunner().invoke(cli, ["reproduce", "--trials", "1", "--jobs", "2",
                                 "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "paper (real robot)" in r.output and "twin, horizon" in r.output
    assert "0.029 +/- 0.019" in r.output
    for name in ("tracking_line.png", "tracking_arc.png", "varheight.png",
                 "step_response.png", "report.json"):
        assert (tmp_path / name).stat().st_size > 1000
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["jobs"] == 2 and len(rep["runs"]) == 14      # 12 + the walk and the turn
    for stem in ("tracking_line", "tracking_arc", "varheight"):    # for a paper, too
        assert (tmp_path / (stem + ".pdf")).read_bytes()[:4] == b"%PDF"
        assert b"<svg" in (tmp_path / (stem + ".svg")).read_bytes()[:2000]
    from PIL import Image
    with Image.open(tmp_path / "tracking_line.png") as im:
        assert im.info["dpi"][0] == pytest.approx(300, abs=1)
    # every run, with its seed, is in the paper's end rule: each scenario reaches its end
    # on both trackers, never 0.3 m off the path
    tracking = [r for r in rep["runs"] if r["kind"] == "tracking"]
    assert sorted((r["scenario"], r["start_heading_deg"], r["tracker"]) for r in tracking) == \
        sorted((s, h, t) for s, h in SCENARIOS for t in ("corridor", "horizon"))
    assert all(r["reached_end"] and r["stop_reason"] == "end_reached"
               and r["cross_track_m"]["max_abs"] < 0.3 for r in tracking)


def test_lost_motion_capture_stops_the_robot_until_poses_return(monkeypatch):
    from sorx.sim2d.mocap import Mocap
    real = Mocap.sample

    def blackout(self, t_s, pose):
        frames = real(self, t_s, pose)
        return [] if 20.0 <= t_s < 25.0 else frames

    monkeypatch.setattr(Mocap, "sample", blackout)
    rows = []
    r = closed_loop.run("line", tracker="horizon", seed=0, log=rows.append)
    dark = [row for row in rows if 21.0 <= row["t_s"] < 25.0]
    assert dark and all(row["reason"] == "pose_timeout" and row["decision"] == "stop"
                        for row in dark)
    assert all(row["core_gait"] in ("vent", "idle") for row in dark[5:])
    assert rows[-1]["reason"] == "end_reached" and r["reached_end"]


def test_mocap_noise_latency_and_dropouts():
    from sorx.sim2d import params as P
    from sorx.sim2d.mocap import Mocap
    m = Mocap(P.make({"mocap_latency_s": 0.05, "mocap_dropout": 0.3}), seed=1)
    got = []
    for k in range(1, 1001):
        got += m.sample(k * 0.01, (1.0, 2.0, 0.13, 0.5, 0.0))
    assert 600 < len(got) < 800 and m.dropped + len(got) + len(m._pending) == 1001
    assert all(f.t_s <= 10.0 - 0.05 + 1e-9 for f in got)                # delivered late
    assert abs(sum(f.x_m for f in got) / len(got) - 1.0) < 1e-4        # unbiased noise
    assert any(f.x_m != 1.0 for f in got)
