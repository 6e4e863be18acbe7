"""`sorx track`: the closed loop over a board link and a mocap stream. End to end with
`sorx sim serve` and `sorx track` as two processes on 127.0.0.1 (the twin at 2x real
time, NatNet over UDP, the board's protocol over TCP), with faults injected into the
server; and in-process against sim:// for the board's own faults."""
import csv
import json
import math
import os
import re
import signal
import subprocess
import time

import pytest

from sorx import paths, scenarios, trackers
from sorx.desktop.link import Link
from sorx.desktop.mocap import open_source
from sorx.desktop.recorder import read
from sorx.desktop.track import RobotRun
from sorx.sim2d import closed_loop

from tree_import import command


class Served:
    """`sorx sim serve` in a subprocess, on free ports; its addresses from stderr."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(
            command("sim", "serve", "--listen", "127.0.0.1:0", "--natnet", "127.0.0.1:0",
                    *args), stderr=subprocess.PIPE, text=True)
        self.port = self.natnet = None
        end = time.monotonic() + 60
        while self.port is None and time.monotonic() < end:
            line = self.proc.stderr.readline()
            if not line:
                break
            m = re.search(r"NatNet on .*--mocap '(natnet://[^']+)'", line)
            if m:
                self.natnet = m.group(1)
            m = re.search(r"listening on (socket://[\d.]+:\d+)", line)
            if m:
                self.port = m.group(1)
        assert self.port and self.natnet, "sorx sim serve did not start"

    def close(self):
        self.proc.terminate()
        self.proc.wait(10)
        self.proc.stderr.close()


@pytest.fixture
def served():
    servers = []

    def start(*args):
        s = Served(*args)
        servers.append(s)
        return s
    yield start
    for s in servers:
        s.close()


# The served twin runs on the wall clock, times SPEED, and vents once its host has
# been silent for 500 ms of its time: a host process this machine's load holds back
# for 500 ms / SPEED of wall loses the link. 2x leaves it 250 ms; the host's own
# telemetry timeout is 5 s of wall for the same reason.
SPEED = 2


def _track(served_, tmp_path, *extra):
    log, rec = tmp_path / "run.csv", tmp_path / "run.mcap"
    what = () if "--path" in extra else ("line",)
    proc = subprocess.Popen(command("track", *what, "--port", served_.port, "--mocap",
                                    served_.natnet, "--json", "--log", str(log),
                                    "--record", str(rec), "--link-timeout", "5", *extra),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, log, rec


# the line scenario's first 0.6 m (it runs 1.5 m): the served twin runs on the wall's
# clock, so the run's length is the test's
SHORT_LINE = "x_m,y_m,z_m\n0,0,%s\n0,0.6,%s\n" % ((scenarios.GAIT_HEIGHT_M,) * 2)


def test_track_over_sockets_reaches_the_end_like_sim_run(served, tmp_path):
    # facing the line as `sim run` starts (+y): the same geometry, the same noise
    s = served("--speed", str(SPEED), "--seed", "0", "--start-heading", "90")
    line = tmp_path / "line.csv"
    line.write_text(SHORT_LINE)
    proc, log, rec = _track(s, tmp_path, "--path", str(line))
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    report = json.loads(out)
    assert report["reached_end"] and report["stop_reason"] == "end_reached"
    assert report["vented"] and report["mocap_invalid"] == 0
    ref = closed_loop.run(path=paths.load_csv(str(line)), seed=0)   # the same (default) tracker
    assert ref["reached_end"]
    # over sockets, when a decision lands in the board's time jitters with this
    # machine's load (50 ms of wall is 0.1 s of the twin's at 2x), and the tracker
    # takes other plans: 0.007-0.032 m measured against sim run's 0.010 (up to a CPU hog
    # and another suite beside it), so the bound is the paper's corridor, not sim run's
    assert report["cross_track_m"]["mean_abs"] <= trackers.CORRIDOR_M
    # the twin's time, not the wall's: about the same simulated duration as sim run
    assert 0.6 * ref["sim_time_s"] < report["sim_time_s"] < 1.6 * ref["sim_time_s"]
    rows = list(csv.DictReader(open(log)))
    assert rows[-1]["decision"] == "stop" and rows[-1]["reason"].startswith("end_reached")
    # 10 Hz of the poses' clock: decisions 0.1 s apart in t_s
    ts = [float(r["t_s"]) for r in rows[:-1]]
    gaps = [b - a for a, b in zip(ts, ts[1:])]
    assert abs(sum(gaps) / len(gaps) - 0.1) < 0.01
    d = read(str(rec))
    assert len(d["/sorx/mocap"]) > 9 * len(rows) and len(d["/sorx/telemetry"]) > len(rows) / 2
    assert d["/sorx/command"][-1]["gait"] == "vent"
    assert d["/sorx/event"][-1]["text"].startswith("end_reached")


def _wait_rows(log, n, proc, timeout_s=120):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if log.exists() and sum(1 for _ in open(log)) > n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    raise AssertionError("no decisions logged")


def _board_after(served_):
    """A new session's first telemetry: what the board did once the host was gone."""
    link = Link(served_.port)
    try:
        end = time.monotonic() + 10
        while time.monotonic() < end:
            link.poll()
            if link.telemetry is not None:
                return link.telemetry
            time.sleep(0.01)
    finally:
        link.close()


@pytest.mark.parametrize("fault, reason", [("mocap", "mocap_lost"), ("link", "link_lost")])
def test_mocap_loss_and_link_loss_mid_run_vent_the_robot(served, tmp_path, fault, reason):
    s = served("--speed", str(SPEED))
    proc, log, rec = _track(s, tmp_path)
    _wait_rows(log, 60, proc)                    # walking, 6 s into the run
    os.kill(s.proc.pid, signal.SIGUSR1 if fault == "mocap" else signal.SIGUSR2)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    report = json.loads(out)
    assert report["stop_reason"] == reason and not report["reached_end"]
    rows = list(csv.DictReader(open(log)))
    assert rows[-1]["decision"] == "stop" and rows[-1]["reason"].startswith(reason)
    assert reason in err
    if fault == "mocap":
        # detected once the source's timeout (0.5 s of wall, as a real mocap's) ran
        # out -- how late after it depends on this machine's load -- the vent acknowledged
        lost_s = float(re.search(r"no (?:valid|usable) pose for ([\d.]+) s",
                                 report["stop_detail"]).group(1))
        assert lost_s >= 0.5
        assert report["vented"]
        assert read(str(rec))["/sorx/command"][-1]["gait"] == "vent"
    else:
        # the socket is gone, so the vent cannot be acknowledged: the board's own link
        # timeout vents it, which a new session sees
        assert not report["vented"]
        assert "vents itself" in err
        t = _board_after(s)
        from sorx import gaits
        assert t["link_lost"] and gaits.GAIT_NAMES[t["gait"]] in ("vent", "idle")


# ---- in process, against sim:// ------------------------------------------------------

def _sim_tracker(tmp_path, **kw):
    # the twin in lockstep: the board's time is the twin's, so a stall of this process
    # is not a lost link (at speed 50, 10 ms of wall were the board's 0.5 s timeout)
    link = Link("sim://?lockstep=1")
    src = open_source("sim", port=link.port)
    return link, src, RobotRun(link, src, scenarios.line(), **kw)


def test_a_board_fault_mid_run_stops_and_vents(tmp_path):
    link, src, t = _sim_tracker(tmp_path, max_time_s=30)
    twin = link.port.twin
    # channel 3's sensor sticks at 50 kPa 5 s into the run: over its 36 kPa limit
    read = twin.hal.read_pressures_pa

    def stuck(out):
        r = read(out)
        if twin.t_s > 5.0:
            out[2] = 50000
        return r
    twin.hal.read_pressures_pa = stuck
    report = t.run()
    assert report["stop_reason"] == "board_fault", report["stop_detail"]
    # (a reading that jumps to 50 kPa in a tick while its chamber vents is faster than
    # any fill: the board names it a sensor fault; in a fill, over its limit)
    assert re.search(r"ch3 (over_limit|sensor)\b", report["stop_detail"]), report["stop_detail"]
    assert report["vented"]
    # at once: the last decision was on poses of 5 s (the mocap lags by its latency)
    assert 4.8 <= report["sim_time_s"] + t.run_.t0_s < 5.5
    # the pins: the pumps are off and every other chamber vents to atmosphere
    for _ in range(400):
        twin.step()
    assert not any(twin.plant.pumps)
    assert max(abs(p) for i, p in enumerate(twin.plant.pressure_kpa) if i != 2) < 3.0
    link.close()


def test_poses_that_jump_are_refused_then_read_as_loss(tmp_path):
    link, src, t = _sim_tracker(tmp_path)
    get = src.get
    state = {"n": 0}

    def jumpy(block_s=0.05):
        p = get(block_s)
        if p is not None:
            state["n"] += 1
            if state["n"] > 300:             # 3 s in: the rigid body "teleports" 2 m
                p.x_m += 2.0
        return p
    src.get = jumpy
    report = t.run()
    assert report["stop_reason"] == "mocap_lost" and report["vented"]
    assert report["mocap_jumps"] > 10 and "jumped" in report["stop_detail"]
    link.close()


def test_track_cli_refuses_bad_input_in_one_line(tmp_path):
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    r = CliRunner()
    cases = [
        (["track", "line", "--port", "sim://", "--mocap", "bogus://x"], "unknown mocap source"),
        (["track", "--port", "sim://", "--mocap", "sim"], "SCENARIO or --path"),
        (["track", "line", "--port", "socket://127.0.0.1:1", "--mocap", "sim"], "cannot open"),
        (["track", "line", "--port", "sim://", "--mocap", "sim", "--corridor", "-1"],
         "positive"),
        (["track", "line", "--port", "sim://", "--mocap", "sim", "--log",
          str(tmp_path / "no" / "x.csv")], "does not exist"),
        (["track", "line", "--port", "sim://", "--mocap", "natnet://127.0.0.1:9?body=1&up=q"],
         "up=y"),
    ]
    for args, message in cases:
        res = r.invoke(cli, args)
        assert res.exit_code in (1, 2), (args, res.output)
        assert message in res.output and "Traceback" not in res.output, (args, res.output)


@pytest.mark.parametrize("drift_m_s", [0.0, 0.012])
def test_a_short_run_whose_pose_drifts_back_does_not_end_at_the_end(drift_m_s):
    """A path of 0.35 m (its end 0.2 m along: shorter than the progress bound's three
    cycles) on the lockstep twin; the pose drifts back along the heading at 12 mm/s
    from the start (under the stride bound): the run stops mocap_fault at the end, not
    end_reached (exit 0). Without the drift it ends."""
    link = Link("sim://?lockstep=1")
    src = open_source("sim", port=link.port)
    get = src.get
    t0 = []

    def drifting(block_s=0.05):
        p = get(block_s)
        if p is not None:
            t0.append((p.t_s, p.yaw_rad))
            d = drift_m_s * (p.t_s - t0[0][0])         # back along the first heading
            p.x_m -= d * math.cos(t0[0][1])
            p.y_m -= d * math.sin(t0[0][1])
        return p
    src.get = drifting
    path = paths.line(0.0, 0.0, 0.0, 0.35, scenarios.GAIT_HEIGHT_M, name="short")
    try:
        report = RobotRun(link, src, path, max_time_s=60).run()
    finally:
        link.close()
    if drift_m_s:
        assert report["stop_reason"] == "mocap_fault", report["stop_detail"]
        assert report["stop_detail"].startswith("at the end of the path: ")
    else:
        assert report["stop_reason"] == "end_reached", report["stop_detail"]
    assert report["vented"]
