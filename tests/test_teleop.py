"""`sorx teleop`: the Textual app driven headless (its pilot) against sim://, and once
in a real terminal (tmux: send keys, capture the pane)."""
import asyncio
import os
import shutil
import subprocess
import time

import pytest
import textual.app as textual_app

from sorx import calibration, gaits
from sorx.desktop.link import Link
from sorx.desktop.recorder import Recorder, read
from sorx.desktop.teleop import Teleop, trail_canvas
from sorx.desktop.teleop_app import TeleopApp

from tree_import import command


def _drive(session, script, size=(150, 45)):
    """Run the app headless; script(pilot, app) is a coroutine. Closes the session
    as `sorx teleop` does; returns (app, vented)."""
    app = TeleopApp(session)

    async def go():
        async with app.run_test(size=size) as pilot:
            async def settle(min_sleep=0.0, max_sleep=1.0):
                # Textual's pilot, after each key, waits for this process to idle (under
                # 1 ms of CPU in 20 ms of wall) for up to 1 s, twice; a UI that polls a
                # lockstep twin every 20 ms never idles, so every key cost 2 s of wall
                # (55 s of the manual test's 61). In its place: the key's messages
                # handled, from the app to the widget with the focus and back (a
                # command's reply is waited for inside the key's handler; Textual waits
                # twice a key)
                for _ in range(2):
                    await pilot._wait_for_screen()
            textual_app.wait_for_idle, idle = settle, textual_app.wait_for_idle
            try:
                await script(pilot, app)
                await pilot.pause(0.2)
            finally:
                textual_app.wait_for_idle = idle
    try:
        asyncio.run(go())
    finally:
        vented = session.close(app.why)
    return app, vented


async def _until(pilot, cond, timeout_s=20.0, session=None):
    """cond within timeout_s of the BOARD's time: the lockstep twin runs a tick each
    time the UI polls, so a loaded machine stretches the wall's time, never the
    board's. The wall's clock only ends a UI that stopped polling altogether."""
    session = session or _LAST[0]
    twin = session.link.port.twin
    end_tick = twin.ticks + int(timeout_s * twin.params["tick_hz"])
    hung_s = time.monotonic() + max(120.0, 10 * timeout_s)
    while twin.ticks < end_tick and time.monotonic() < hung_s:
        await pilot.pause(0.05)
        if cond():
            return True
    why = ""
    if session is not None:
        t = session.telemetry or {}
        why = ": status %s, lost %s, message %r, frames %d, cycles %s, seen %s" % (
            session.status(), session.lost, session.message, session.frames,
            t.get("cycles"), getattr(session, "_seen", None))
    raise AssertionError("condition not met within %.0f s%s" % (timeout_s, why))


async def _type_kpa(pilot, app, text, key="p"):
    """p (or v), then the kPa once the entry has the focus: a key typed before that
    would be the app's (a digit selects a channel)."""
    await pilot.press(key)
    entry = app.query_one("#entry")
    await _until(pilot, lambda: entry.display and entry.has_focus, 10)
    await pilot.press(*text, "enter")


def _session(tmp_path=None, ticks=1, **kw):
    # the twin in lockstep: it runs a tick each time the UI polls, so a stall of this
    # process (a busy CI machine) stalls the board with it. On the wall's clock a
    # stall of 0.5 s is the board's whole link timeout, and CI, twice, stalled that
    # long: the board vented mid-walk ("board: link lost", even at speed 1).
    # `ticks`: the board ticks each read of the port runs (a poll reads it twice; the
    # UI polls every 20 ms of the wall): 4 runs the board at 4x real time, so that a
    # test waits a quarter of the wall for the same board time, still in lockstep
    link = Link("sim://?lockstep=1")
    if ticks > 1:
        port, step = link.port, link.port.twin.step

        def advance():
            for _ in range(ticks):
                port.mocap_frames.extend(step())
        port._advance = advance
    _LAST[0] = Teleop(link, calibration.load(), **kw)
    return link, _LAST[0]


_LAST = [None]      # the session a failing _until describes
FAST = 4            # the board's ticks a port read runs in the tests of long board waits


def test_w_walks_the_twin_space_vents_q_exits_with_every_channel_off(tmp_path):
    link, s = _session(ticks=FAST, recorder=Recorder(str(tmp_path / "t.mcap")))
    twin = link.port.twin
    seen = {"close": [False] * 8}
    s._seen = seen

    async def script(pilot, app):
        await _until(pilot, lambda: s.telemetry is not None)
        await pilot.press("w")
        await _until(pilot, lambda: s.status()["gait"] == "walk")

        def followed():
            t = s.telemetry
            for i in range(8):
                d, p = t["desired_pa"][i], t["pressure_pa"][i]
                if abs(d) > 5000 and abs(p - d) < 4000:
                    seen["close"][i] = True
            return all(seen["close"]) and t["cycles"] >= 1
        await _until(pilot, followed, 30)          # every channel reached its setpoints
        assert "gait walk" in str(app.query_one("#status").render())
        await pilot.press("space")
        await _until(pilot, lambda: s.status()["gait"] in ("vent", "idle"))
        await _until(pilot, lambda: not any(s.telemetry["valves"]) and
                     not any(s.telemetry["pumps"]), 30)
        await pilot.press("q")
    app, vented = _drive(s, script)
    assert app.why == "quit" and vented
    for _ in range(300):        # the board's loop goes on: the vent sent on quit ends
        twin.step()
    assert all(abs(p) < 2.0 for p in twin.plant.pressure_kpa)
    assert not any(twin.plant.valves) and not any(twin.plant.pumps)
    d = read(str(tmp_path / "t.mcap"))
    assert [c["gait"] for c in d["/sorx/command"]] == ["walk", "vent", "vent"]
    assert len(d["/sorx/telemetry"]) > 50
    assert d["/sorx/event"][0]["text"] == "teleop closed (quit); vent acknowledged"


def test_manual_pressure_height_roll_and_refusals_named_with_their_range():
    link, s = _session(ticks=FAST)

    async def script(pilot, app):
        await _until(pilot, lambda: s.telemetry is not None)
        await pilot.press("3")
        await _type_kpa(pilot, app, "12.5")
        await _until(pilot, lambda: s.telemetry["desired_pa"][2] == 12500
                     and s.status()["state"] == "manual")
        await _until(pilot, lambda: abs(s.telemetry["pressure_pa"][2] - 12500) < 3000)
        assert s.message == "channel 3 pressurize 12.5 kPa"
        await _type_kpa(pilot, app, "50")
        assert s.refused and "out_of_range" in s.message and "[-20, 33] kPa" in s.message
        await _type_kpa(pilot, app, "abc")
        assert s.refused and "not a pressure" in s.message
        await pilot.press("o")
        await _until(pilot, lambda: s.telemetry["modes"][2] == 0
                     and s.message == "channel 3 off 0 kPa")
        await pilot.press("s")
        await _until(pilot, lambda: s.status()["gait"] == "stand")
        await pilot.press("plus", "plus", "right_square_bracket")
        await _until(pilot, lambda: s.status()["height_mm"] == 134.0 and
                     s.status()["roll_rad"] == 0.01)
        for _ in range(12):                     # 146 mm: beyond what the legs reach
            await pilot.press("plus")
        assert s.refused and "unreachable" in s.message and "reachable at roll 0" in s.message
        assert s.height_mm <= 142.9             # the UI keeps what the board keeps
        await pilot.press("x")
        await pilot.press("q")
    app, vented = _drive(s, script)
    assert vented


def test_a_board_fault_shows_at_once_in_colour():
    link, s = _session(ticks=FAST)
    twin = link.port.twin

    async def script(pilot, app):
        await pilot.press("w")
        await _until(pilot, lambda: s.status()["gait"] == "walk")
        # channel 5's sensor jumps to 50 kPa: faster than its chamber can fill, so the
        # board distrusts the reading (a sensor fault) and keeps its pump off
        twin.hal.override_pa[4] = 50000
        await _until(pilot, lambda: "FAULT" in str(app.query_one("#banner").render()))
        text = app.query_one("#banner").render()
        # a reading that jumps past the limit is both implausible and over it: which of
        # the two faults the board latches first depends on where the gait is
        assert ("FAULT ch5 sensor" in str(text)) or ("FAULT ch5 over_limit" in str(text))
        assert any("red" in str(span.style) for span in text.spans)
        await pilot.press("q")
    app, vented = _drive(s, script)
    assert vented


def test_a_lost_link_and_an_exception_end_the_app_and_vent():
    link, s = _session()

    def dead(size=1):
        raise OSError("device disconnected")

    async def script(pilot, app):
        await pilot.press("w")
        await _until(pilot, lambda: s.status()["gait"] == "walk")
        link.port.read = dead
        await _until(pilot, lambda: app.why.startswith("link lost"), 5)
    app, vented = _drive(s, script)
    assert "device disconnected" in app.why and not vented   # the port is gone

    link, s = _session()
    calls = {"n": 0}
    tick = s.tick

    def flaky():
        calls["n"] += 1
        if calls["n"] == 20:
            raise ZeroDivisionError("a bug")
        tick()
    s.tick = flaky

    async def script2(pilot, app):
        await pilot.press("w")
        await _until(pilot, lambda: app.why == "error", 10)
    app, vented = _drive(s, script2)
    assert app.error == "ZeroDivisionError: a bug" and vented
    assert gaits.GAIT_NAMES[s.telemetry["gait"]] in ("walk", "vent")
    # the vent was acknowledged: the board is venting or done
    for _ in range(50):
        s.link.poll()
        time.sleep(0.01)
    assert gaits.GAIT_NAMES[s.link.telemetry["gait"]] in ("vent", "idle")


def test_a_stall_of_this_process_is_not_a_lost_link_but_a_silent_board_is():
    from sorx.desktop.board_clock import BoardClock
    wall = [100.0]                          # this computer's clock, moved by the test
    link = Link("sim://?lockstep=1")
    link.clock = BoardClock(wall=lambda: wall[0])
    s = Teleop(link, calibration.load())
    while s.frames < 5:                     # the twin in lockstep: a tick each poll
        s.tick()
        wall[0] += 0.01
    link.port.read = lambda size=1: b""     # the board says nothing from now on ...
    wall[0] += 1.2                      # ... and this process stalls past the 1 s timeout
    s.tick()                            # one poll after a stall: not yet a silence
    assert s.lost is None
    polls = 0
    while s.lost is None and polls < 100:
        s.tick()
        polls += 1
    assert s.lost and s.lost.startswith("no telemetry from the board for") and polls >= 9


def test_trail_canvas_draws_the_pose_inside_the_box():
    pts = [(0.01 * i, 0.02 * i) for i in range(50)]
    rows = trail_canvas(pts, 20, 6, pts[-1])
    assert len(rows) == 6 and all(len(r) == 20 for r in rows)
    assert sum(r.count("@") for r in rows) == 1 and rows[0].count("@") == 1   # up-right
    assert trail_canvas([], 10, 3)[0].startswith("(no poses)")


needs_tmux = pytest.mark.skipif(shutil.which("tmux") is None, reason="needs tmux")


def _tmux(*args):
    return subprocess.run(["tmux", "-L", "sorx-test"] + list(args), capture_output=True,
                          text=True, timeout=20)


def _pane():
    return _tmux("capture-pane", "-p", "-t", "t").stdout


def _wait_pane(text, timeout_s=30):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        out = _pane()
        if text in out:
            return out
        time.sleep(0.2)
    raise AssertionError("%r not on the screen:\n%s" % (text, _pane()))


@needs_tmux
@pytest.mark.xdist_group("tmux")   # one tmux server, -L sorx-test
def test_in_a_real_terminal_the_screen_shows_eight_channels_and_the_gait(tmp_path):
    rec = tmp_path / "t.mcap"
    argv = command("teleop", "--port", "sim://?lockstep=1", "--record", str(rec))
    shell = " ".join("'%s'" % a for a in argv) + "; echo EXITED $?; sleep 30"
    env = dict(os.environ, TERM="xterm-256color")
    subprocess.run(["tmux", "-L", "sorx-test", "new-session", "-d", "-s", "t", "-x", "150",
                    "-y", "45", shell], env=env, check=True, timeout=20)
    try:
        _wait_pane("frames/s")
        _tmux("send-keys", "-t", "t", "w")
        out = _wait_pane("gait walk")
        lines = out.splitlines()
        for ch in range(1, 9):
            assert any(line.startswith(" %d " % ch) and ("pressurize" in line or
                       "depressurize" in line or " off " in line) for line in lines), out
        assert "SPACE VENT" in out
        _tmux("send-keys", "-t", "t", "q")
        out = _wait_pane("EXITED 0")
        assert "teleop ended (quit): robot vented" in out
    finally:
        _tmux("kill-server")
    assert read(str(rec))["/sorx/command"][-1]["gait"] == "vent"


@needs_tmux
@pytest.mark.xdist_group("tmux")   # one tmux server, -L sorx-test
def test_closing_the_terminal_vents_the_robot(tmp_path):
    rec = tmp_path / "t.mcap"
    argv = command("teleop", "--port", "sim://?lockstep=1", "--record", str(rec))
    env = dict(os.environ, TERM="xterm-256color")
    subprocess.run(["tmux", "-L", "sorx-test", "new-session", "-d", "-s", "t", "-x", "150",
                    "-y", "45", " ".join("'%s'" % a for a in argv)], env=env, check=True,
                   timeout=20)
    try:
        _wait_pane("frames/s")
        _tmux("send-keys", "-t", "t", "w")
        _wait_pane("gait walk")
    finally:
        _tmux("kill-server")                # the terminal goes away: SIGHUP
    end = time.monotonic() + 30
    d = {}
    while time.monotonic() < end:
        try:
            d = read(str(rec))
            if d.get("/sorx/event"):
                break
        except Exception:       # not finished yet
            pass
        time.sleep(0.2)
    assert d["/sorx/event"][0]["text"] == ("teleop closed (the terminal closed); "
                                           "vent acknowledged")
    assert [c["gait"] for c in d["/sorx/command"]] == ["walk", "vent"]


def test_the_csv_has_every_telemetry_frame_in_watch_columns(tmp_path):
    from sorx.desktop.telemetry_columns import WATCH_FIELDS
    import csv as _csv
    f = tmp_path / "t.csv"
    link, s = _session(csv_path=str(f))
    for _ in range(2000):       # the twin in lockstep: a tick each read, a frame in 10
        s.tick()
        if s.frames >= 20:
            break
    s.close("test")
    rows = list(_csv.DictReader(open(f)))
    assert list(rows[0]) == WATCH_FIELDS and len(rows) == s.frames >= 5
    assert rows[-1]["gait"] in ("vent", "idle")


def test_r_with_a_live_view_only_says_so_and_keeps_streaming():
    class LiveOnly:                 # a Recorder made for --foxglove without --record
        path = None
    link, s = _session(recorder=LiveOnly())
    try:
        assert s.recording
        s.toggle_recording()
        assert s.recording                                   # still streaming
        assert "--record F.mcap" in s.message and "None" not in s.message
    finally:
        link.close()
