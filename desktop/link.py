"""The host's end of the serial link: pyserial (any URL it knows, and sim:// for the
twin) speaking sorx.protocol through sorx.messages -- the same code as the board.

A link that commands holds a session: its first command (STOP and VENT aside, which
the board obeys from anyone) sends HELLO with take, and the board, venting whatever
another session was running, answers with the id that every later frame carries.
Until then the link commands nothing and its heartbeats are not sent: a watcher keeps
no gait alive.

The link keeps the board's time (sorx.desktop.board_clock): every telemetry frame's
tick counter, so that a host judges a board's silence, and spaces its heartbeats, on
the board's clock (an emulated Pico runs at a fraction of real time)."""
import time

import serial

from sorx import gaits, messages as M, protocol as P
from sorx.safety import reason_name

from .board_clock import SLOW, BoardClock

serial.protocol_handler_packages.append("sorx.desktop.urlhandler")


class LinkError(RuntimeError):
    pass


class Link:
    def __init__(self, url, baudrate=115200):
        try:
            self.port = serial.serial_for_url(url, baudrate=baudrate, timeout=0)
        except (serial.SerialException, ValueError) as e:
            raise LinkError("cannot open %s: %s" % (url, e))
        self.decoder = P.Decoder()
        self.seq = 0
        self.telemetry = None
        self.replies = {}         # seq -> reply, only for requests still waiting
        self.pending = {}         # seq -> message type of a request waiting for its reply
        self.late = 0             # replies that matched no waiting request: dropped
        self.version = None
        self.session = 0          # the board's id for this link's session (0: none)
        self.clock = BoardClock()

    def close(self):
        self.port.close()

    def send(self, msg_type, **fields):
        self.seq = (self.seq + 1) & 0xFFFF
        self.port.write(M.encode(msg_type, self.seq, self.session, **fields))
        return self.seq

    def poll(self):
        """Read what arrived; returns the frames (dicts)."""
        # everything there is (the port has timeout 0): socket://'s in_waiting is only
        # 0 or 1, and reading that much a poll starved telemetry
        data = self.port.read(max(4096, self.port.in_waiting))
        self.clock.polled(len(data))
        out = []
        d = self.decoder
        for b in data:
            if d.feed(b) == P.FRAME:
                f = M.parse(d.msg_type, d.seq, bytes(d.payload[:d.n_payload]), d.session)
                out.append(f)
                if f["type"] == "telemetry":
                    self.telemetry = f
                    self.clock.telemetry(f["ticks"])
                elif f["type"] in ("ack", "nack"):
                    want = self.pending.get(f["acked_seq"])
                    if want is not None and want == f["acked_type"]:
                        self.replies[f["acked_seq"]] = f
                    else:
                        self.late += 1    # late, or for a request not made by this link
                elif f["type"] == "version":
                    self.version = f
                    if f["tick_hz"]:
                        self.clock.tick_hz = f["tick_hz"]
        return out

    def board_time_s(self):
        """The board's time now, s: a sim:// twin's own, else the link's estimate from
        the board's telemetry ticks (for heartbeats on the board's clock)."""
        twin = getattr(self.port, "twin", None)
        return twin.t_s if twin is not None else self.clock.now_s()

    def request(self, msg_type, timeout_s=1.0, **fields):
        """Send and wait for the ack (timeout_s of the board's clock: BoardClock.waited);
        a nack raises LinkError with its reason. A command (not STOP, not a vent)
        first opens this link's session if it has none."""
        vent = msg_type == P.SET_GAIT and fields.get("gait") == gaits.VENT
        if not self.session and msg_type != P.STOP and not vent:
            self.hello(max(timeout_s, 1.0), take=True)
        seq = self.send(msg_type, **fields)
        self.pending[seq] = msg_type
        c = self.clock
        since = c.wall(), c.board_s, c.bytes_in
        try:
            while not c.waited(since[0], since[1], timeout_s):
                self.poll()
                r = self.replies.pop(seq, None)
                if r is not None:
                    if r["type"] == "nack":
                        why = reason_name(r["reason"])
                        if why == "not_owner":
                            why += " (another host opened a session on the board)"
                        raise LinkError("%s refused: %s" % (P.TYPE_NAMES[msg_type], why))
                    return r
                time.sleep(0.002)
        finally:
            # a reply after this is late: it can never answer a later request, even
            # once the sequence number wraps around to this one
            self.pending.pop(seq, None)
            self.replies.pop(seq, None)
        raise LinkError("no answer to %s %s" % (
            P.TYPE_NAMES[msg_type], self._gave_up(timeout_s, since, None)))

    def hello(self, timeout_s=1.0, take=False, ceiling_s=None, measure=False):
        """The board's VERSION. take=True opens this link's session (the board vents
        what another session was running), in measure mode with measure=True (for
        `sorx calibrate rates`: sorx.core.Core.measure); False only asks, changing
        nothing.
        Waited for timeout_s of the board's clock once its telemetry shows its rate,
        else up to the wall's ceiling (`ceiling_s`, else the clock's: --link-ceiling):
        a board slower than real time that has not yet sent two frames is not silent."""
        self.version = None
        self.send(P.HELLO, take=bool(take), measure=bool(take and measure))
        c = self.clock
        since = c.wall(), c.board_s, c.bytes_in
        while not c.waited(since[0], since[1], timeout_s, ceiling_s):
            self.poll()
            v = self.version
            if v:
                if take:
                    if not v["session"]:
                        raise LinkError("the board opened no session (it is stopping)")
                    self.session = v["session"]
                return v
            time.sleep(0.002)
        raise LinkError("the board did not answer hello %s"
                        % self._gave_up(timeout_s, since, ceiling_s))

    def _gave_up(self, timeout_s, since, ceiling_s):
        """Why a wait begun at `since` (wall, board s, bytes in) ended, for its one-line
        error: on the board's clock (and its rate, when slow), or at the wall's ceiling
        with what the board sent meanwhile."""
        c = self.clock
        r = c.rate()
        if r:
            return "within %.1f s%s" % (
                timeout_s, "" if r >= SLOW else " of its clock (it runs at %.2fx real time)" % r)
        n = c.bytes_in - since[2]
        return "within %.1f s of the wall (--link-ceiling; its clock unknown: %s)" % (
            c.wall() - since[0], "it sent nothing" if n == 0 else
            "it sent %d bytes but no telemetry: is the sorx firmware running?" % n
            if not c.frames else "its telemetry's tick counter did not move")

    def set_gait(self, name, height_mm=None, roll_rad=0.0, stroke_pct=100):
        """None: the board's calibration's gait height (0 on the wire); 0 is refused.
        stroke_pct: the bend pressure, percent of the calibration's (1-100, sorx.gaits)."""
        if height_mm is not None and not height_mm > 0:
            raise ValueError("height %r mm: give a body height > 0 (or none for the "
                             "calibration's gait height)" % (height_mm,))
        return self.request(P.SET_GAIT, gait=gaits.gait_id(name),
                            height_mm=0 if height_mm is None else height_mm, roll_rad=roll_rad,
                            stroke_pct=stroke_pct)

    def set_channel(self, channel, mode, desired_kpa):
        if not -8388.0 <= desired_kpa <= 8388.0:
            raise ValueError("%g kPa does not fit the protocol's +/-8388 kPa" % desired_kpa)
        return self.request(P.SET_CHANNEL, channel=channel, mode=mode,
                            desired_pa=int(round(desired_kpa * 1000)))

    def heartbeat(self):
        """Keep this link's session alive; without one there is nothing to keep."""
        if self.session:
            self.send(P.HEARTBEAT)


# what a board says once its REPL is free: main.py after STOP's reset (maintenance), or
# MicroPython's own prompt (no sorx firmware, or main.py returned)
REPL_FREE = (b"REPL is free", b">>> ")
# Ctrl-B: a bare REPL (friendly or raw) prints its banner and prompt, and nothing runs;
# the firmware (Ctrl-C off) reads it as a bad frame, ended by the 0x00. A STOP frame
# is no probe: it holds 0x04, which soft-resets a REPL into main.py.
PROBE = b"\x02\x00"
RESEND_TICKS = 50         # the board's own ticks without STOP's ack before it goes again


def stop_firmware(url, timeout_s=60.0, probe_s=1.0):
    """Ask a running sorx firmware to vent and leave its loop (before a deploy), and
    wait until the board's REPL is free: it acknowledged STOP and then said so (or
    its USB port went away in the reset and came back), or it never ran the
    firmware and its REPL prompts. Polls, on the board's clock where it has one
    (telemetry ticks), so a slow board (the emulator, a busy host) is waited for as
    long as it takes and no longer; a board that says nothing within `timeout_s` is
    left to mpremote. Returns "stopped", "repl" or "silent"."""
    link = Link(url)
    acked = False
    sent_at = None            # the board's tick when STOP last went (None: not yet)
    seen = bytearray()
    end = time.monotonic() + timeout_s
    next_probe = time.monotonic()
    try:
        while time.monotonic() < end:
            now = time.monotonic()
            if sent_at is None and now >= next_probe:
                link.port.write(PROBE)
                next_probe = now + probe_s
            try:
                data = link.port.read(4096)
            except (serial.SerialException, OSError):
                if acked:                                 # a USB board resetting itself
                    return _reopen(url, end)
                raise
            tick = None
            d = link.decoder
            for b in data:
                if d.feed(b) != P.FRAME:
                    continue
                f = M.parse(d.msg_type, d.seq, bytes(d.payload[:d.n_payload]))
                if f["type"] == "telemetry":
                    tick = f["ticks"]
                elif f["type"] == "ack" and f["acked_type"] == P.STOP and not acked:
                    acked = True
                    del seen[:]                           # the REPL after the STOP
            seen += data
            del seen[:-256]
            if any(m in seen for m in REPL_FREE):
                return "stopped" if acked else "repl"
            if not acked and tick is not None and (
                    sent_at is None or ((tick - sent_at) & 0x3FFFFFFF) >= RESEND_TICKS):
                link.send(P.STOP)                         # the firmware runs: STOP it
                sent_at = tick
            if not data:
                time.sleep(0.005)
        return "silent"
    finally:
        link.close()


def _reopen(url, end):
    """Until the port opens again (a USB board back from its reset)."""
    while time.monotonic() < end:
        try:
            Link(url).close()
            return "stopped"
        except LinkError:
            time.sleep(0.1)
    return "silent"