"""`stop_firmware` (what `sorx deploy` does first) on scripted boards, judged by what
the board receives: it waits on the board's own clock (telemetry ticks) and words,
never on fixed wall-clock sleeps, and sends no STOP frame to a bare REPL (its 0x04
would soft-reset the REPL into main.py)."""
import pytest
import serial

from sorx import messages as M, protocol as P
from sorx.desktop import link as L


def telemetry(ticks):
    raw = bytearray(P.TELEMETRY_LEN)
    P.put_u30(raw, M.T_TICKS, ticks)
    return M.encode(P.TELEMETRY, 0, raw=bytes(raw))


class Board:
    """A serial port whose other end is a script: reply(board) -> bytes per read."""

    def __init__(self, reply):
        self.reply = reply
        self.got = bytearray()
        self.stops = []           # the board's tick when each STOP frame arrived
        self.ticks = 0
        self._dec = P.Decoder()
        self.in_waiting = 0

    def write(self, data):
        self.got += data
        for b in data:
            if self._dec.feed(b) == P.FRAME and self._dec.msg_type == P.STOP:
                self.stops.append((self.ticks, self._dec.seq))
        return len(data)

    def read(self, n):
        return self.reply(self)

    def close(self):
        pass


@pytest.fixture
def board_on(monkeypatch):
    def install(reply):
        b = Board(reply)
        monkeypatch.setattr(serial, "serial_for_url", lambda url, **kw: b)
        return b
    return install


def test_a_running_firmware_is_stopped_once_its_ack_and_free_repl_arrive(board_on):
    def reply(b):
        b.ticks += 10                                    # 100 ms of the board's time a read
        if len(b.stops) < 2:                             # the first STOP is lost
            return telemetry(b.ticks)
        if b.ticks < b.stops[1][0] + 30:
            return telemetry(b.ticks)
        if b.ticks == b.stops[1][0] + 30:
            return M.encode(P.ACK, 9, acked_seq=b.stops[1][1], acked_type=P.STOP)
        if b.ticks < b.stops[1][0] + 200:                # venting, resetting, booting
            return b""
        return b"sorx: stopped for maintenance ... the REPL is free; machine.reset() ..."
    b = board_on(reply)
    assert L.stop_firmware("x://") == "stopped"
    assert len(b.stops) == 2
    assert b.stops[1][0] - b.stops[0][0] >= L.RESEND_TICKS     # resent on the board's clock


def test_a_bare_repl_gets_the_probe_and_no_stop_frame(board_on):
    def reply(b):
        return b"\r\nMicroPython v1.29.0\r\n>>> " if L.PROBE in b.got else b""
    b = board_on(reply)
    assert L.stop_firmware("x://") == "repl"
    assert b.stops == [] and b"\x04" not in b.got and b"\x03" not in b.got


def test_a_board_that_says_nothing_is_left_to_mpremote_after_the_timeout(board_on):
    b = board_on(lambda b: b"")
    assert L.stop_firmware("x://", timeout_s=0.05) == "silent"
    assert b.stops == []
