"""The host side fails safe (issue 22): hostile, cut and mistimed NatNet packets from a
real UDP sender on 127.0.0.1 against `sorx track` over sockets, clock steps, drift,
signals during every command that drives the robot, and what teleop shows.

Over sockets: one `sorx sim serve` twin for the module (at 5x), and between it and
`sorx track` a relay on 127.0.0.1 that forwards the twin's NatNet traffic and, on
request, alters it: shifts the timestamps, pauses the real stream and sends a
drifting one instead, or injects packets (from the server's address, or from
127.0.0.2, another host on loopback). Every sender is bounded in count and time.
"""
import csv
import json
import os
import re
import select
import signal
import socket
import subprocess
import threading
import time

import pytest

from sorx.desktop import natnet_wire as W
from sorx.desktop.recorder import read
from sorx.sim2d import natnet_server as NS

from test_track import Served
from tree_import import command

# the served twin's speed: its board vents after 500 ms of its time without a host
# frame, 250 ms of wall at 2x (at 5x a host stall of 100 ms on a loaded machine did)
SPEED = 2


class Relay:
    """NatNet between a client and a server, through this process: what the client
    receives comes from the relay's address, which is the server's (127.0.0.1)."""

    def __init__(self, server_port):
        self.server = ("127.0.0.1", server_port)
        self.c = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.c.bind(("127.0.0.1", 0))
        self.s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.s.bind(("127.0.0.1", 0))
        self.port = self.c.getsockname()[1]
        self.client = None
        self.version = None
        self.last = None               # (frame_no, t_s, bodies) of the last real frame
        self.shift_s = 0.0             # added to every forwarded frame's timestamp
        self.drift_m_s = None          # set: real frames dropped, a drifting stream sent
        self.frames = 0
        self.sent = 0
        self._drift0 = None
        self._stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        deadline = time.monotonic() + 120          # bounded: the relay never outlives this
        while not self._stop and time.monotonic() < deadline:
            ready, _, _ = select.select([self.c, self.s], [], [], 0.005)
            for sock in ready:
                try:
                    data, addr = sock.recvfrom(70000)
                except OSError:
                    continue
                if sock is self.c:
                    self.client = addr
                    self.s.sendto(data, self.server)
                else:
                    try:
                        self._from_server(data)
                    except (W.WireError, OSError):
                        self.send(data)
            if self.drift_m_s is not None and self.last is not None:
                self._drift()

    def _from_server(self, data):
        msg, r = W.split(data)
        if msg == W.NAT_SERVERINFO:
            self.version = W.server_info(r)["version"]
        if msg == W.NAT_FRAMEOFDATA and self.version is not None:
            n, t, bodies = W.frame(r, self.version)
            if self.drift_m_s is not None:
                return                                   # the real stream is paused
            self.last = (n, t, bodies)
            self.frames += 1
            if self.shift_s:
                data = NS.frame_packet(n, t + self.shift_s, bodies, self.version)
        self.send(data)

    def _drift(self):
        """At 100 Hz of the server's time: the last pose, moving along Motive's x at
        drift_m_s, its timestamp on the right clock."""
        now = time.monotonic()
        n, t, bodies = self.last
        if self._drift0 is None:
            self._drift0 = (now, 0)
        dt = (now - self._drift0[0]) * SPEED
        k = int(dt / 0.01)
        if k <= self._drift0[1] or self.sent > 20000:
            return
        self._drift0 = (self._drift0[0], k)
        moved = [(i, (p[0] + self.drift_m_s * dt, p[1], p[2]), q, v) for i, p, q, v in bodies]
        self.send(NS.frame_packet(n + k, t + dt, moved, self.version))

    def send(self, data, sock=None):
        if self.client is not None:
            (sock or self.c).sendto(data, self.client)
            self.sent += 1

    def close(self):
        self._stop = True
        self.thread.join(2)
        self.c.close()
        self.s.close()


@pytest.fixture(scope="module")
def twin():
    s = Served("--speed", str(SPEED), "--seed", "0", "--start-heading", "90")
    yield s
    s.close()


@pytest.fixture
def relay(twin):
    port = int(twin.natnet.split(":")[2].split("?")[0])
    r = Relay(port)
    yield r
    r.close()


def _track(twin, relay, tmp_path, *extra):
    log, rec = tmp_path / "run.csv", tmp_path / "run.mcap"
    url = "natnet://127.0.0.1:%d?body=1&rate=%d" % (relay.port, SPEED)
    proc = subprocess.Popen(command("track", "line", "--port", twin.port, "--mocap", url,
                                    "--json", "--log", str(log), "--record", str(rec),
                                    *extra),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, log, rec


def _rows(log):
    return list(csv.DictReader(open(log))) if log.exists() else []


def _until(cond, proc, timeout_s=60):
    """Poll for a condition of the run (not a timing: the bound is only a backstop)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if cond():
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("condition not met")


def _finish(proc):
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err


@pytest.mark.xdist_group("host_safety_twin")   # shares the module's twin
def test_spoofed_cut_and_foreign_packets_change_nothing_and_sigterm_vents(twin, relay,
                                                                           tmp_path):
    # the pose clock's bound widened to 2 s of the stream (a loaded machine stalls the
    # host's reading by more than the default's 0.4 s): the +-20 s frames still trip it
    proc, log, rec = _track(twin, relay, tmp_path, "--clock-bound", "1.0")
    _until(lambda: len(_rows(log)) >= 15 and relay.last is not None, proc)    # walking
    n, t, bodies = relay.last
    v = relay.version
    frame = NS.frame_packet(n, t, bodies, v)
    foreign = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    foreign.bind(("127.0.0.2", 0))
    try:
        relay.send(NS.frame_packet(n + 1, t + 20.0, bodies, v))    # right place, +20 s
        relay.send(NS.frame_packet(n + 2, t + 1000.0, bodies, v))  # +1000 s
        relay.send(NS.frame_packet(n + 3, t - 20.0, bodies, v))    # -20 s
        relay.send(frame[:40])                                     # a cut frame
        relay.send(b"\x07\x00" + frame[2:4] + b"\xff" * (len(frame) - 4))  # hostile counts
        relay.send(W.message(W.NAT_FRAMEOFDATA, b"\x00" * 8000)[:4] + b"\x00" * 60000)
        relay.send(frame, sock=foreign)                            # another host
    finally:
        foreign.close()
    at = len(_rows(log))
    _until(lambda: len(_rows(log)) >= at + 20, proc)         # decisions go on: 2 s more
    proc.send_signal(signal.SIGTERM)
    code, out, err = _finish(proc)
    assert code == 128 + signal.SIGTERM, err
    report = json.loads(out)                  # nothing a library printed is in stdout
    assert report["stop_reason"] == "interrupted" and "SIGTERM" in report["stop_detail"]
    assert report["vented"]
    assert report["mocap_clock_faults"] >= 3 and report["mocap_bad_packets"] >= 3
    assert report["mocap_foreign_packets"] == 1
    rows = _rows(log)
    ts = [float(r["t_s"]) for r in rows[:-1]]
    # decisions on the run's clock, in order, and no hole where the +20 s frame was
    assert all(0 < b - a < 10.0 for a, b in zip(ts, ts[1:]))
    assert rows[-1]["decision"] == "stop" and "SIGTERM" in rows[-1]["reason"]
    d = read(str(rec))                        # a closed MCAP: the default reader opens it
    assert d["/sorx/command"][-1]["gait"] == "vent"
    assert "SIGTERM" in d["/sorx/event"][-1]["text"]


@pytest.mark.xdist_group("host_safety_twin")   # shares the module's twin
def test_a_clock_step_of_the_whole_stream_vents_and_says_so(twin, relay, tmp_path):
    proc, log, rec = _track(twin, relay, tmp_path)
    _until(lambda: len(_rows(log)) >= 10, proc)
    relay.shift_s = 20.0                      # Motive restarted, or its clock stepped
    code, out, err = _finish(proc)
    assert code == 1, err
    report = json.loads(out)
    assert report["stop_reason"] == "mocap_clock" and report["vented"]
    off_s = float(re.search(r"timestamps are ([-+][\d.]+) s off", report["stop_detail"]).group(1))
    assert 19.0 < off_s < 21.0
    assert "bound %.2f s" % (0.2 * SPEED) in report["stop_detail"]
    assert _rows(log)[-1]["reason"].startswith("mocap_clock")


@pytest.mark.xdist_group("host_safety_twin")   # shares the module's twin
def test_a_sender_that_continues_the_pose_drifting_is_refused_and_vents(twin, relay,
                                                                      tmp_path):
    proc, log, rec = _track(twin, relay, tmp_path)
    _until(lambda: len(_rows(log)) >= 10, proc)
    at = float(_rows(log)[-1]["progress_m"] or 0)
    relay.drift_m_s = 0.4          # the real stream paused; a sender drifts 0.4 m/s
    code, out, err = _finish(proc)
    assert code == 1, err
    report = json.loads(out)
    assert report["stop_reason"] == "mocap_lost" and report["vented"]
    assert report["mocap_jumps"] > 10
    # the drift it believed before refusing: at most a few cm of the path
    assert report["progress_m"] < at + 0.1 and not report["reached_end"]


# ---- in process, against sim:// (the robot is the twin: its true chambers) -------------

def _vented(twin_):
    """What the robot feels once the command has ended: over the next 0.4 s, less than
    the board's own 0.5 s link timeout (so it is the host's vent, not the board's),
    every chamber's true pressure heads to atmosphere and their sum falls by a third.
    A chamber the vent meets mid-fill goes on filling for the valves' delay (20 ms at
    up to 98 kPa/s: 2 kPa; a walk vented at any of 100 phases: at most 1.3 kPa up,
    the sum at most 0.48 of its start)."""
    before = list(twin_.plant.pressure_kpa)
    for _ in range(40):
        twin_.step()
    after = twin_.plant.pressure_kpa
    return all(abs(a) <= abs(b) + 2.0 for a, b in zip(after, before)) and \
        sum(map(abs, after)) < max(4.0, 0.67 * sum(map(abs, before)))


def _sim_tracker(wrap=None, **kw):
    from sorx import scenarios
    from sorx.desktop.link import Link
    from sorx.desktop.mocap import open_source
    from sorx.desktop.track import RobotRun
    link = Link("sim://?lockstep=1")       # the board's time is the twin's: no wall clock
    src = open_source("sim", port=link.port)
    if wrap is not None:
        get = src.get
        state = {"n": 0}

        def get_(block_s=0.05):
            p = get(block_s)
            if p is not None:
                state["n"] += 1
                wrap(p, state["n"])
            return p
        src.get = get_
    return link, RobotRun(link, src, scenarios.line(), **kw)


@pytest.mark.parametrize("step_s", [20.0, -20.0])
def test_a_clock_step_forward_or_back_is_a_clock_fault_never_a_silent_stall(step_s):
    def step(p, n):
        if n > 300:                    # 3 s in, every pose from then on
            p.t_s += step_s
    link, t = _sim_tracker(step)
    report = t.run()
    assert report["stop_reason"] == "mocap_clock" and report["vented"], report["stop_detail"]
    assert ("%+.1f" % step_s) in report["stop_detail"]
    # decisions went on the run's clock until the stop: about 3.5 s, not 20
    assert 3.0 < report["sim_time_s"] < 4.5
    assert _vented(link.port.twin)
    link.close()


def test_poses_that_pass_the_gate_but_outrun_the_gait_are_a_mocap_fault():
    v = 0.035                          # 35 mm/s sideways: well under the 122.5 mm/s gate
    start = {}

    def drift(p, n):
        if n > 300:
            start.setdefault("t", p.t_s)
            p.y_m += v * (p.t_s - start["t"])      # sideways: the robot faces +x
    link, t = _sim_tracker(drift)
    report = t.run()
    assert report["stop_reason"] == "mocap_fault", report["stop_detail"]
    assert "more than the commanded gaits can" in report["stop_detail"]
    assert report["vented"]
    assert report["sim_time_s"] < 3.0 + 2 * t.guard.window_s + 1.0
    link.close()


def test_the_jump_gate_follows_the_gait_models_walking_speed():
    from sorx import trackers
    from sorx.desktop.mocap import Pose
    from sorx.desktop.pose_guard import PoseGuard
    fast = PoseGuard(model=trackers.GaitModel(walk_mm_s=49.0))
    slow = PoseGuard()
    assert fast.gate_m_s == pytest.approx(2 * slow.gate_m_s)
    assert slow.gate_m_s == pytest.approx(5 * 0.0245)

    def run(guard, v):
        """Poses at 100 Hz moving at v m/s: how many are believed."""
        ok = 0
        for k in range(200):
            p = Pose(k * 0.01, k, 1, (v * k * 0.01, 0.0, 0.13), (0, 0, 0, 1), True, k * 0.01)
            ok += guard.check(p) is None
        return ok
    assert run(PoseGuard(), 0.1) == 200              # 4 walking speeds: believed
    assert run(PoseGuard(), 0.4) < 10                 # 0.4 m/s: refused within 0.1 s
    assert run(PoseGuard(model=trackers.GaitModel(walk_mm_s=100.0)), 0.4) == 200


def _cli(args, hook_target, hook_name, after, sig, monkeypatch):
    """Invoke the CLI in this process; the `after`-th call of hook_target.hook_name
    sends this process `sig` (as `kill`, `timeout` or a closing terminal would).
    Returns (result, the Link the command opened)."""
    from click.testing import CliRunner
    from sorx.desktop import link as L
    from sorx.desktop.cli import cli
    links = []
    init = L.Link.__init__

    def link_init(self, *a, **k):
        init(self, *a, **k)
        links.append(self)
    monkeypatch.setattr(L.Link, "__init__", link_init)
    orig = getattr(hook_target, hook_name)
    calls = [0]

    def hooked(*a, **k):
        r = orig(*a, **k)
        calls[0] += 1
        if calls[0] == after:
            os.kill(os.getpid(), sig)
        return r
    monkeypatch.setattr(hook_target, hook_name, hooked)
    res = CliRunner().invoke(cli, args)
    return res, links[0]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signal_during_track_vents_writes_the_report_and_exits_128_plus_n(
        sig, tmp_path, monkeypatch):
    from sorx.desktop import track as T
    log, rec = tmp_path / "r.csv", tmp_path / "r.mcap"
    res, link = _cli(["track", "line", "--port", "sim://?lockstep=1", "--mocap", "sim", "--json",
                      "--log", str(log), "--record", str(rec)],
                     T.RobotRun, "_record", 30, sig, monkeypatch)
    assert res.exit_code == 128 + sig, res.output
    name = signal.Signals(sig).name
    report = json.loads(res.stdout)
    assert report["stop_reason"] == "interrupted" and name in report["stop_detail"]
    assert report["vented"]
    rows = _rows(log)
    assert rows[-1]["decision"] == "stop" and name in rows[-1]["reason"]
    assert read(str(rec))["/sorx/command"][-1]["gait"] == "vent"
    assert _vented(link.port.twin)


@pytest.mark.parametrize("args", [["gait", "walk", "--duration", "60"],
                                  ["channel", "3", "pressurize", "25", "--duration", "60"]])
def test_a_signal_during_board_gait_or_channel_vents(args, monkeypatch):
    from sorx.desktop import link as L
    res, link = _cli(["board", "--port", "sim://?lockstep=1"] + args, L.Link, "heartbeat", 30,
                     signal.SIGTERM, monkeypatch)
    assert res.exit_code == 128 + signal.SIGTERM, res.output
    assert "interrupted (SIGTERM): the robot is venting" in res.output
    assert _vented(link.port.twin)


def test_a_signal_during_calibrate_extension_vents(tmp_path, monkeypatch):
    from sorx.desktop import extension_test as E
    res, link = _cli(["calibrate", "extension", "--port", "sim://?lockstep=1", "--mocap", "sim",
                      "--out", str(tmp_path / "ext.csv")], E.Procedure, "_set", 3,
                     signal.SIGHUP, monkeypatch)
    assert res.exit_code == 128 + signal.SIGHUP, res.output
    assert "interrupted (SIGHUP): the robot was vented" in res.output
    assert _vented(link.port.twin)


# ---- teleop -------------------------------------------------------------------------

def test_teleop_shows_the_fault_banner_and_the_link_line_at_every_size():
    from test_teleop import _drive, _session, _until
    link, s = _session()
    twin_ = link.port.twin
    seen = {}

    async def script(pilot, app):
        await _until(pilot, lambda: s.telemetry is not None)
        twin_.hal.override_pa[3] = 50000           # channel 4's sensor reads 50 kPa
        await _until(pilot, lambda: "FAULT" in str(app.query_one("#banner").render()))
        for size in ((80, 24), (120, 40), (200, 60)):
            await pilot.resize_terminal(*size)
            await pilot.pause(0.2)
            for wid in ("#banner", "#status", "#link", "#help"):
                w = app.query_one(wid)
                r = w.region
                # one row each (the link two: the link, then the board's tick), on the
                # screen, none over another
                rows_ = 2 if wid == "#link" else 1
                assert r.height == rows_ and 0 <= r.y and r.y + rows_ <= size[1] \
                    and r.width > 0, (size, wid, r)
                seen[(size, wid)] = (r.y, str(w.render()))
            rows = [seen[(size, k)][0] for k in ("#banner", "#status", "#link", "#help")]
            assert len(set(rows)) == 4, (size, rows)
            assert seen[(size, "#banner")][1].strip().startswith("FAULT ch4 ")
            assert seen[(size, "#link")][1].startswith("link: ")
            assert "\ntick: " in seen[(size, "#link")][1]
            assert seen[(size, "#link")][0] + 2 == seen[(size, "#help")][0]
        await pilot.press("q")
    app, vented = _drive(s, script, size=(80, 24))
    assert vented


def test_teleop_space_vents_from_the_kpa_entry_and_no_link_lost_before_a_command():
    from test_teleop import _drive, _session, _until
    link, s = _session()
    twin_ = link.port.twin

    async def script(pilot, app):
        await _until(pilot, lambda: s.telemetry is not None)
        # the board reports its link lost until a host commands it: not a fault here
        for _ in range(10):
            await pilot.pause(0.05)
            assert s.status()["fault"] is None, s.status()
            assert "link lost" not in str(app.query_one("#banner").render())
        s.select(3)
        s.manual("pressurize", 8.0)              # as `3`, `p`, `8`, Enter would
        await _until(pilot, lambda: twin_.plant.pressure_kpa[2] > 3.0, 30)
        await pilot.press("p")                          # the entry is open again ...
        entry = app.query_one("#entry")
        await _until(pilot, lambda: entry.display and entry.has_focus, 10)
        await pilot.press("space")                      # ... and SPACE is the stop key
        await _until(pilot, lambda: twin_.plant.pressure_kpa[2] < 1.0, 30)
        assert not entry.display and entry.value == ""
        await pilot.press("q")
    app, vented = _drive(s, script)
    assert vented


def test_teleop_sigterm_vents_and_leaves():
    from test_teleop import _drive, _session, _until
    from sorx.desktop.signals import on_signals
    link, s = _session()
    twin_ = link.port.twin
    state = {}

    async def script(pilot, app):
        await _until(pilot, lambda: s.telemetry is not None)
        await pilot.press("w")
        await _until(pilot, lambda: s.status()["gait"] == "walk")
        await _until(pilot, lambda: max(twin_.plant.pressure_kpa) > 5.0, 30)
        with on_signals(on_signal=app.on_signal) as sig:
            os.kill(os.getpid(), signal.SIGTERM)
            await pilot.pause(0.1)
            state["sig"] = sig.signum
        if app.exit_timer is not None:
            app.exit_timer.cancel()             # this process is the test's: stay
    app, vented = _drive(s, script)
    assert state["sig"] == signal.SIGTERM and app.why == "SIGTERM" and vented
    assert _vented(twin_)
