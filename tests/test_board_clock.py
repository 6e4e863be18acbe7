"""The host keeps the board's time (issue 25, points 6-7): a board's silence is judged
on its own clock (its telemetry ticks) within a wall-clock ceiling, a board slower
than real time is said so, and the tick's headroom is shown. Every clock here is
injected: a fake board behind a real Link, a fake wall clock, no waiting."""
import json

import pytest

from sorx import messages as M, protocol as P, scenarios
from sorx.desktop import track
from sorx.desktop.board_clock import BoardClock
from sorx.desktop.link import Link, LinkError
from sorx.desktop.paced_mocap import PacedSource
from sorx.desktop.pose_guard import PoseGuard
from sorx.desktop.telemetry_columns import tick_headroom


class Wall:
    """This computer's monotonic clock, moved by the test."""

    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


class Board:
    """A board on the far end of a Link's port: telemetry with its tick counter on
    demand, and an ack for every command (none with `mute`)."""

    def __init__(self, tick_hz=100):
        self.out = bytearray()
        self.ticks = 0
        self.mute = False
        self.tick_hz = tick_hz
        self.dec = P.Decoder()
        self.in_waiting = 0

    def telemetry(self, ticks=None):
        if ticks is not None:
            self.ticks = ticks
        raw = bytearray(P.TELEMETRY_LEN)
        P.put_u30(raw, M.T_TICKS, self.ticks)
        self.out += M.encode(P.TELEMETRY, 0, raw=bytes(raw))

    def write(self, data):
        for b in data:
            if self.dec.feed(b) != P.FRAME or self.mute:
                continue
            t, seq = self.dec.msg_type, self.dec.seq
            if t == P.HELLO:
                self.out += M.encode(P.VERSION_INFO, seq, 7, n_channels=8,
                                     tick_hz=self.tick_hz, telemetry_hz=10,
                                     link_timeout_ms=500)
            elif t != P.HEARTBEAT:
                self.out += M.encode(P.ACK, seq, 7, acked_seq=seq, acked_type=t)

    def read(self, n=1):
        out, self.out[:] = bytes(self.out), b""
        return out

    def close(self):
        pass


def _link(wall, board=None, timeout_s=1.0, ceiling_s=10.0):
    link = Link("loop://")
    link.port.close()
    link.port = board or Board()
    link.clock = BoardClock(timeout_s=timeout_s, ceiling_s=ceiling_s, wall=wall)
    return link


def _run_board(link, wall, rate, wall_s, every_s=0.1, polls=5):
    """The board at `rate` x real time for wall_s: a frame (10 of its ticks) every
    1 s / rate / 10 of wall, the host polling `polls` times between frames."""
    board = link.port
    period_s = 0.1 / rate
    t_end = wall.t + wall_s
    while wall.t < t_end:
        board.telemetry(board.ticks + 10)
        for _ in range(polls):
            link.poll()
            wall.t += period_s / polls


def _silent_until_lost(link, wall, lost, step_s=0.05, limit_s=60.0):
    """Poll a silent board until lost() says so; the wall time it took."""
    t0 = wall.t
    while wall.t - t0 < limit_s:
        link.poll()
        why = lost()
        if why:
            return wall.t - t0, why
        wall.t += step_s
    raise AssertionError("never lost")


# ---- the host's judgement of a board's silence ----------------------------------------

@pytest.mark.parametrize("rate, lost_after_s", [(1.0, 1.0), (0.2, 5.0), (0.05, 10.0),
                                                (4.0, 1.0)])
def test_a_board_that_stops_is_lost_after_its_timeout_on_its_own_clock(rate, lost_after_s):
    # 1 s of the board's clock: 1 s of wall at 1x, 5 s at 0.2x, the 10 s ceiling at
    # 0.05x (20 s of wall otherwise); never less than 1 s of wall (a faster twin)
    wall = Wall()
    link = _link(wall)
    _run_board(link, wall, rate, 4.0 / min(rate, 1.0))
    assert link.clock.rate() == pytest.approx(rate, rel=0.05)
    assert link.clock.silence() is None
    took_s, why = _silent_until_lost(link, wall, link.clock.silence)
    since_last = took_s + 0.1 / rate              # the last frame came a period earlier
    assert lost_after_s - 0.1 <= since_last <= lost_after_s + 0.15
    assert why.startswith("no telemetry from the board for")
    if rate == 0.2:
        assert "at 0.20x real time" in why


def test_a_board_whose_tick_counter_stands_still_is_lost_although_telemetry_arrives():
    wall = Wall()
    link = _link(wall)
    _run_board(link, wall, 1.0, 3.0)
    stuck = link.port.ticks
    took = None
    for k in range(200):                      # frames every 0.1 s, the same tick
        link.port.telemetry(stuck)
        link.poll()
        why = link.clock.silence()
        if why:
            took = k * 0.1
            break
        for _ in range(5):
            wall.t += 0.02
            link.poll()
    assert why and "tick counter has not moved" in why and "telemetry arrives" in why
    assert 0.9 <= took <= 1.2                 # 1 s of the board's clock at its 1x
    # and one that never moved from its first frame has no rate: the wall's ceiling
    wall2 = Wall()
    link2 = _link(wall2, ceiling_s=6.0)
    for k in range(200):
        link2.port.telemetry(5)
        for _ in range(5):
            link2.poll()
            wall2.t += 0.02
        if link2.clock.silence():
            break
    assert 6.0 <= wall2.t - 1000.0 <= 6.2


def test_a_stall_of_this_process_is_not_the_boards_silence():
    wall = Wall()
    link = _link(wall)
    _run_board(link, wall, 1.0, 2.0)
    wall.t += 30.0                    # this process stalled; the board's frames wait
    link.poll()
    assert link.clock.silence() is None       # one poll after the stall
    link.port.telemetry(link.port.ticks + 10)
    link.poll()
    assert link.clock.silence() is None


def test_a_board_at_a_fifth_of_real_time_keeps_its_link_and_is_said_slow():
    # the emulated Pico: 0.2x real time, frames 0.5 s of wall apart; a host on the
    # wall's 1 s would call it lost at each hiccup of 1 s between frames
    wall = Wall()
    link = _link(wall)
    assert link.hello()["tick_hz"] == 100
    _run_board(link, wall, 0.2, 3.0)
    assert link.clock.note() == "board runs at 0.20x real time"
    # 2 s of wall without a frame: 0.4 s of the board's clock, within its 1 s
    for _ in range(40):
        wall.t += 0.05
        link.poll()
    assert link.clock.silence() is None
    # heartbeats on the board's clock: 0.4 s of it passed (not 2 s)
    t0 = link.clock.now_s()
    wall.t += 1.0
    assert link.clock.now_s() - t0 == pytest.approx(0.2, abs=0.01)
    # a command's answer is waited for 1 s of the board's clock as its telemetry
    # reports it (a frame, 10 ticks, every 0.5 s of wall): 5 s of the wall
    link.port.mute = True
    t0 = wall.t

    def sleep(s):
        wall.t += 0.05
        if round((wall.t - t0) / 0.05) % 10 == 0:
            link.port.telemetry(link.port.ticks + 10)
    import sorx.desktop.link as L
    real_sleep, L.time.sleep = L.time.sleep, sleep
    try:
        with pytest.raises(LinkError, match=r"within 1.0 s of its clock \(it runs at 0.2"):
            link.request(P.CLEAR_FAULT, channel=1)
        assert 4.9 <= wall.t - t0 <= 5.6
        # one that stalls (an emulator starved of CPU: no frame, its ticks not moving)
        # has not had the time, whatever its rate was: the wall's ceiling ends the wait
        t0 = wall.t
        L.time.sleep = lambda s: setattr(wall, "t", wall.t + 0.05)
        with pytest.raises(LinkError):
            link.request(P.CLEAR_FAULT, channel=1)
        assert 9.9 <= wall.t - t0 <= 10.1
    finally:
        L.time.sleep = real_sleep
    assert BoardClock(wall=Wall()).note() is None        # nothing measured, nothing said


class _Sleep:
    """link.py's time.sleep moving the fake wall instead (the waits' polls)."""

    def __init__(self, wall, step_s=0.05):
        import sorx.desktop.link as L
        self.L, self.wall, self.step_s = L, wall, step_s

    def __enter__(self):
        self.real, self.L.time.sleep = self.L.time.sleep, self._sleep
        return self

    def _sleep(self, s):
        self.wall.t += self.step_s

    def __exit__(self, *exc):
        self.L.time.sleep = self.real


class _LateBoard(Board):
    """A board that holds what it sends until the wall reaches `from_t`; `chatter`,
    bytes it sends meanwhile that are no sorx frame (MicroPython's boot text)."""

    def __init__(self, wall, from_t, chatter=b""):
        Board.__init__(self)
        self.wall, self.from_t, self.chatter = wall, from_t, chatter

    def read(self, n=1):
        if self.wall.t < self.from_t:
            out, self.chatter = self.chatter, b""
            return out
        return Board.read(self, n)


@pytest.mark.parametrize("chatter", [b"", b"MicroPython v1.24 booting\r\n"])
def test_hello_waits_for_a_board_whose_clock_is_unknown_until_the_ceiling(chatter):
    # a fresh link (no telemetry yet) to an emulated Pico on a loaded computer: its
    # answer comes 4 s of the wall after HELLO; only the wall's ceiling ends the wait
    wall = Wall()
    link = _link(wall, _LateBoard(wall, wall.t + 4.0, chatter))
    with _Sleep(wall):
        assert link.hello()["tick_hz"] == 100
    assert 4.0 <= wall.t - 1000.0 <= 4.1
    # one that never answers is given up at the ceiling, in one line that says what
    # it sent meanwhile
    wall = Wall()
    link = _link(wall, _LateBoard(wall, wall.t + 60.0, chatter), ceiling_s=6.0)
    with _Sleep(wall), pytest.raises(LinkError) as e:
        link.hello()
    assert 6.0 <= wall.t - 1000.0 <= 6.1
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("the board did not answer hello within 6.0 s")
    assert ("it sent nothing" in msg) == (not chatter)
    assert ("%d bytes but no telemetry: is the sorx firmware running?" % len(chatter)
            in msg) == bool(chatter)


def test_sorx_board_takes_its_ceiling_and_says_why_in_one_line():
    # loop:// echoes the HELLO back: bytes, but no answer and no telemetry
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    r = CliRunner().invoke(cli, ["board", "--port", "loop://", "--link-ceiling", "0.2",
                                 "hello"])
    assert r.exit_code == 1 and r.output.count("\n") == 1, r.output
    assert "did not answer hello within 0.2 s of the wall" in r.output
    assert "is the sorx firmware running?" in r.output


def test_ticks_that_wrap_are_time_and_a_reset_is_not():
    wall = Wall()
    link = _link(wall)
    start = link.port.ticks = (1 << 30) - 25
    _run_board(link, wall, 1.0, 1.0)
    # the first frame (start + 10) starts the clock; on the wire the ticks wrapped
    moved_s = (link.port.ticks - start - 10) / 100.0
    assert link.port.ticks > 1 << 30 and moved_s > 0.5
    assert link.clock.board_s == pytest.approx(moved_s)
    link.port.telemetry(3)                   # a reset: the counter starts again
    link.poll()
    assert link.clock.board_s == pytest.approx(moved_s)


def test_limits_are_checked():
    with pytest.raises(ValueError, match="at most the ceiling"):
        BoardClock(timeout_s=5.0, ceiling_s=2.0)


# ---- sorx track: RobotRun judges the link on the board's clock --------------------------

class _Source:
    timeout_s = 0.5
    rate = 1.0

    def clock(self):
        return 0.0


def _robot_run(wall, **kw):
    link = _link(wall)
    statuses = []
    r = track.RobotRun(link, _Source(), scenarios.line(), status=statuses.append, **kw)
    r._commanded, r.board_rate = True, None
    return link, r, statuses


@pytest.mark.parametrize("stuck", [False, True])
def test_track_stops_with_link_lost_when_the_board_stops_or_its_ticks_stand_still(stuck):
    wall = Wall()
    link, r, statuses = _robot_run(wall)
    _run_board(link, wall, 0.2, 3.0)
    r._poll()
    assert statuses == ["board runs at 0.20x real time"] and r.board_rate == 0.2
    for k in range(400):
        if stuck and k % 10 == 0:
            link.port.telemetry(link.port.ticks)
        wall.t += 0.05
        try:
            r._poll()
        except track.Stop as s:
            assert s.reason == "link_lost"
            assert ("tick counter has not moved" in s.detail) == stuck
            # 1 s of the board's clock at 0.2x since its ticks last moved (a frame
            # period, 0.5 s, before the loop)
            assert 4.8 <= k * 0.05 + 0.5 <= 5.3
            return
    raise AssertionError("the run never stopped")


def test_track_takes_its_link_limits():
    wall = Wall()
    link, r, _ = _robot_run(wall, link_timeout_s=2.0, link_ceiling_s=3.0)
    assert (link.clock.timeout_s, link.clock.ceiling_s) == (2.0, 3.0)


# ---- sorx teleop -----------------------------------------------------------------------

def test_teleop_loses_a_silent_board_on_its_clock_and_shows_the_headroom():
    from sorx import calibration
    from sorx.desktop.teleop import Teleop
    wall = Wall()
    link = _link(wall)
    link.hello()
    s = Teleop(link, calibration.load())
    board = link.port
    for _ in range(30):                  # 0.25x: a frame every 0.4 s of wall
        board.telemetry(board.ticks + 10)
        for _ in range(8):
            s.tick()
            wall.t += 0.05
    h = s.health()
    assert h["board_rate"] == "board runs at 0.25x real time"
    assert h["headroom"].startswith("headroom 10.0 ms (100 %) of the 10 ms tick")
    t0 = wall.t
    while s.lost is None and wall.t - t0 < 20:
        s.tick()
        wall.t += 0.05
    assert s.lost.startswith("no telemetry from the board for")
    assert 3.5 <= wall.t - t0 <= 4.2            # 1 s of the board's clock at 0.25x


# ---- a mocap at no steady rate (rate=auto) ---------------------------------------------

class _Pose:
    valid = True
    yaw_rad = 0.0

    def __init__(self, t_s, rx_s, x_m):
        self.t_s, self.rx_s, self.x_m, self.y_m = t_s, rx_s, x_m, 0.0


class _Stream:
    """Poses every 10 ms of a server whose clock runs at a changing rate."""

    def __init__(self, wall):
        self.wall, self.timeout_s, self.q = wall, 0.5, []

    def clock(self):
        return self.wall()

    def get(self, block_s):
        return self.q.pop(0) if self.q else None


def test_a_mocap_at_the_emulators_pace_is_believed_and_a_step_is_not():
    wall = Wall()
    src = _Stream(wall)
    paced = PacedSource(src, 0.2)
    guard = PoseGuard(1.0, 0.2)
    t_s, x = 0.0, 0.0
    refused = 0
    for k in range(3000):                       # 30 s of the server's clock
        rate = 0.05 + 0.25 * ((k // 300) % 2)   # 0.05x and 0.3x, by turns
        t_s += 0.01
        x += 0.01 * 0.02                        # walking, 20 mm/s
        wall.t += 0.01 / rate
        src.q.append(_Pose(t_s, wall.t, x))
        refused += guard.check(paced.get(0)) is not None
    assert refused == 0
    assert paced.clock() == pytest.approx(t_s, abs=0.05)
    assert paced.timeout_s == 0.5 and src.timeout_s == 10.0   # loss on the server's clock
    for k in range(300):                        # the stream steps 2 s ahead and stays
        t_s += 0.01
        wall.t += 0.01 / 0.3
        src.q.append(_Pose(t_s + 2.0, wall.t, x))
        assert guard.check(paced.get(0)) == PoseGuard.CLOCK


# ---- the tick's headroom ---------------------------------------------------------------

def test_the_headroom_is_the_board_figure_unless_a_real_pico_factor_is_given(tmp_path):
    t = {"tick_max_us": 24800, "overruns": 40}
    text, fig = tick_headroom(t, 100, {"overruns": 37}, calibration=tmp_path / "none.json")
    assert fig["budget_ms"] == 10.0 and fig["worst_ms"] == 24.8
    assert fig["headroom_ms"] == pytest.approx(-14.8)
    assert fig["headroom_pct"] == pytest.approx(-148.0) and fig["new_overruns"] == 3
    assert "real_worst_ms" not in fig
    assert text == ("headroom -14.8 ms (-148 %) of the 10 ms tick (board-measured worst "
                    "24.8 ms), 40 overruns (+3)")
    f = tmp_path / "pico_calibration.json"
    f.write_text(json.dumps({"estimate_group": "interpreter",     # as pico_calibration.py
                             "real_per_emulated": {"interpreter": {"low": 0.2, "high": 0.3},
                                                   "all": {"low": 0.1, "high": 2.0}}}))
    text, fig = tick_headroom(t, 100, calibration=f)
    assert fig["real_worst_ms"] == pytest.approx([4.96, 7.44])
    assert fig["real_headroom_pct"] == pytest.approx([25.6, 50.4])
    assert text.endswith("if emulated, on a real Pico 5.0-7.4 ms: headroom 26-50 %")
    bad = tmp_path / "bad.json"
    bad.write_text("{\"real_per_emulated\": 3}")
    assert "real_worst_ms" not in tick_headroom(t, 100, calibration=bad)[1]
    # the repository's own file, as tools/pico_calibration.py --write leaves it
    assert tick_headroom(t, 100)[1]["real_worst_ms"][0] > 0
