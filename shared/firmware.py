"""The board's firmware logic, against a byte stream, the HAL (inside Core) and the
clock, so that the very same loop runs on a board and in the twin.

Each tick, at a fixed rate with deadline scheduling: read what the host sent (never
waiting for it), decode and answer commands (ack/nack with a reason), run the core's
tick, send telemetry when due, and feed the watchdog only when all of that completed.
A stream has ``readinto(buf)`` returning how many bytes it put in buf (0 or None
when there are none) and ``write(buf)``. Any valid frame keeps the link alive; when
none arrives within the core's timeout the core vents everything (a link loss, which
telemetry reports) and only an explicit command resumes.
"""
from . import messages as M
from . import protocol as P
from .gaits import GAIT_NAMES
from .safety import BAD_MESSAGE, INTERNAL, OK
from .ticks import ticks_add, ticks_diff


class Firmware:
    def __init__(self, core, stream, clock, tick_hz=100, telemetry_hz=10, wdt_feed=None):
        if not 1 <= tick_hz <= 2000 or not 0 < telemetry_hz <= tick_hz:
            raise ValueError("need 1 <= tick_hz <= 2000 and 0 < telemetry_hz <= tick_hz")
        self.core = core
        self.stream = stream
        self.clock = clock
        self.tick_hz = tick_hz
        self.telemetry_hz = telemetry_hz
        self.period_us = 1000000 // tick_hz
        self.telemetry_every = tick_hz // telemetry_hz
        self.wdt_feed = wdt_feed
        self.decoder = P.Decoder()
        self.encoder = P.Encoder()
        self.rx = bytearray(64)
        # one view per length, made once: sending n bytes then allocates nothing
        mv = memoryview(self.encoder.wire)
        self._views = [mv[:n] for n in range(P.MAX_WIRE + 1)]
        self.seq = 0
        self.ticks = 0
        self.tick_us = 0
        self.tick_max_us = 0
        self.overruns = 0
        self.nacks = 0
        self.link_losses = 0
        self.stopped = 0
        self._was_lost = 0
        self.deadline_us = clock.ticks_us()

    # ---- output ------------------------------------------------------------------
    def _send(self, msg_type, n_payload):
        n = self.encoder.finish(msg_type, self.seq, n_payload)
        self.seq = (self.seq + 1) & 0xFFFF
        self.stream.write(self._views[n])

    def _reply(self, reason):
        d = self.decoder
        if reason == OK:
            self._send(P.ACK, M.fill_ack(self.encoder, d.seq, d.msg_type))
        else:
            self.nacks += 1
            self._send(P.NACK, M.fill_nack(self.encoder, d.seq, d.msg_type, reason))

    # ---- input -------------------------------------------------------------------
    def _handle(self):
        d = self.decoder
        p = d.payload
        t = d.msg_type
        core = self.core
        core.heartbeat()                      # any valid frame: the link is alive
        if t == P.HEARTBEAT:
            return
        if t == P.HELLO:
            self._send(P.VERSION_INFO, M.fill_version(self.encoder, core.n, self.tick_hz,
                                                      self.telemetry_hz, core.timeout_us // 1000))
            return
        if t == P.SET_CHANNEL:
            self._reply(core.set_channel(p[0], p[1], P.get_i24(p, 2)))
        elif t == P.SET_GAIT:
            g = p[0]
            if g >= len(GAIT_NAMES):
                self._reply(BAD_MESSAGE)
                return
            h = P.get_u16(p, 1)
            self._reply(core.set_gait(g, None if h == 0 else h / 10.0, P.get_i16(p, 3) / 1000.0))
        elif t == P.CLEAR_FAULT:
            self._reply(core.clear_fault(p[0]))
        elif t == P.STOP:
            core.vent()
            self.stopped = 1
            self._reply(OK)
        else:                                 # a board-to-host type sent to the board
            self._reply(BAD_MESSAGE)

    def poll_input(self):
        n = self.stream.readinto(self.rx)
        if not n:
            return
        dec = self.decoder
        rx = self.rx
        for i in range(n):
            if dec.feed(rx[i]) == P.FRAME:
                try:
                    self._handle()
                except Exception:  # noqa: BLE001 - a command must never stop the loop
                    self._reply(INTERNAL)      # counted with the other nacks

    # ---- the tick ----------------------------------------------------------------
    def step(self):
        """One tick: input, the core, telemetry, watchdog. Allocates nothing (except
        a set-gait command, whose feedforward is float math)."""
        t0 = self.clock.ticks_us()
        self.poll_input()
        core = self.core
        core.tick()
        lost = core.timed_out
        if lost and not self._was_lost:
            self.link_losses += 1
        self._was_lost = lost
        self.ticks += 1
        if self.ticks >= self.telemetry_every:
            self.ticks = 0
            self._send(P.TELEMETRY, M.fill_telemetry(self.encoder, core, self))
        dt = ticks_diff(self.clock.ticks_us(), t0)
        self.tick_us = dt
        if dt > self.tick_max_us:
            self.tick_max_us = dt
        if dt > self.period_us:
            self.overruns += 1
        if self.wdt_feed is not None:
            self.wdt_feed()

    def run(self, sleep_us, max_ticks=0, stop_grace_s=5):
        """Tick at the deadline, forever (or max_ticks ticks). After STOP it keeps
        ticking until the vent is done (at most stop_grace_s), closes everything and
        returns the number of ticks run."""
        n = 0
        grace = 0
        self.deadline_us = self.clock.ticks_us()
        while True:
            self.step()
            n += 1
            if max_ticks and n >= max_ticks:
                break
            if self.stopped:
                grace += 1
                if self.core.state == 0 or grace >= stop_grace_s * self.tick_hz:
                    break
            self.deadline_us = ticks_add(self.deadline_us, self.period_us)
            wait = ticks_diff(self.deadline_us, self.clock.ticks_us())
            if wait > 0:
                sleep_us(wait)
            elif wait < -self.period_us:      # far behind: do not try to catch up
                self.deadline_us = self.clock.ticks_us()
        if self.stopped:
            self.core.ctrl.all_off()
            self.core.hal.write_actuators(self.core.ctrl.valves, self.core.ctrl.pumps)
        return n
