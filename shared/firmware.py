"""The board's firmware logic, against a byte stream, the HAL (inside Core) and the
clock, so that the very same loop runs on a board and in the twin.

Each tick, at a fixed rate with deadline scheduling: read what the host sent (never
waiting for it), decode and answer commands (ack/nack with a reason), run the core's
tick, send telemetry when due, and feed the watchdog only when the actuators are
known to be where the loop wants them.

Faults, each injected by a test (tests/test_firmware_faults.py):

* Only frames of host-to-board types keep the link alive. Board-to-host frames
  (telemetry, ack, nack, version: a tty or a half-duplex line that echoes) are
  counted in ``echoes`` and otherwise ignored, so an echo cannot hold a link open.
* An exception anywhere in a tick (the host stream, a command handler, the sensors,
  the control, the actuator writes, telemetry) writes every actuator off in that
  same tick and latches a loop fault (``loop_fault``: where it happened). The loop
  then *goes on* in that safe state rather than halting, so that telemetry still
  reports the fault and the host can see it: every tick reads the sensors and
  drives every actuator off, and every command but HELLO, HEARTBEAT and STOP is
  refused (``loop_fault``) until a CLEAR_FAULT of channel 0, which is accepted once
  the safe state has run clean for 100 ms. If even the off write raises, the
  watchdog is no longer fed, so a board with one resets (and boot.py drives every
  pin off); without a watchdog the loop keeps retrying the off write every tick.
* STOP vents, and every later command is refused (``stopping``); the loop ends
  when the vent is done (at most ``stop_grace_s``) with everything off.

With ``heap_lock``/``heap_unlock`` (micropython's, on a board), each tick runs with
the heap locked and only a command's handler runs unlocked: an allocation in the
tick is an exception (and so a fault), never a silent GC pause.
"""
from . import messages as M
from . import protocol as P
from ._compat import const
from .core import STAGE_READ, STAGE_WRITE
from .gaits import GAIT_NAMES
from .safety import BAD_MESSAGE, FAULT_PERSISTS, INTERNAL, LOOP_FAULT, OK, STOPPING
from .ticks import ticks_add, ticks_diff

# where a loop fault happened (telemetry's loop_fault field)
E_NONE = const(0)
E_INPUT = const(1)       # reading the host stream
E_COMMAND = const(2)     # a command's handler
E_SENSORS = const(3)     # the HAL's sensor read
E_CONTROL = const(4)     # safety, gaits, Algorithm 1
E_ACTUATORS = const(5)   # the HAL's actuator write
E_OUTPUT = const(6)      # sending telemetry or a reply
E_WATCHDOG = const(7)    # feeding the watchdog
LOOP_FAULT_NAMES = ("none", "input", "command", "sensors", "control", "actuators",
                    "output", "watchdog")
_WRAP = const(0xFFFFFFF)  # counters wrap at 2**28: always a small int


def _nop():
    return 0


class Firmware:
    def __init__(self, core, stream, clock, tick_hz=100, telemetry_hz=10, wdt_feed=None,
                 heap_lock=None, heap_unlock=None, mem_free=None, timer=None):
        if not 1 <= tick_hz <= 2000 or not 0 < telemetry_hz <= tick_hz:
            raise ValueError("need 1 <= tick_hz <= 2000 and 0 < telemetry_hz <= tick_hz")
        self.core = core
        self.stream = stream
        self.clock = clock
        # what tick_us is measured on: the clock, unless a twin whose clock only moves
        # between ticks hands in a real one
        self.timer = timer or clock
        self.tick_hz = tick_hz
        self.telemetry_hz = telemetry_hz
        self.period_us = 1000000 // tick_hz
        self.telemetry_every = tick_hz // telemetry_hz
        self.wdt_feed = wdt_feed
        self._lock = heap_lock or _nop
        self._unlock = heap_unlock or _nop
        self._mem_free = mem_free          # gc.mem_free on a board: telemetry reports it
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
        self.echoes = 0
        self.link_losses = 0
        self.stopped = 0
        self.loop_fault = E_NONE       # the first place a tick raised, until cleared
        self.loop_errors = 0           # every exception caught in the loop
        self.off_failed = 0            # the safe state's own write raised this tick
        self.clean_ticks = 0           # safe-state ticks without an exception
        self.steps = 0                 # ticks run (wraps at 2**28)
        self.fault_step = -1           # the tick of the first exception
        self._tick_ok = 1
        self._was_lost = 0
        self.deadline_us = clock.ticks_us()

    # ---- faults ------------------------------------------------------------------
    def _fail(self, where):
        """An exception at `where`: latch it and put every actuator off now."""
        self.loop_errors = (self.loop_errors + 1) & _WRAP
        if self.loop_fault == E_NONE:
            self.loop_fault = where
            self.fault_step = self.steps
        self.clean_ticks = 0
        self._tick_ok = 0
        try:
            self.core.safe_off()
            self.off_failed = 0
        except Exception:  # noqa: BLE001 - nothing more can be done from here
            self.off_failed = 1

    def heap_free_blocks(self):
        """Free heap in 16-byte blocks (MicroPython's GC block), -1 if unknown."""
        if self._mem_free is None:
            return -1
        return self._mem_free() >> 4

    # ---- output ------------------------------------------------------------------
    def _send(self, msg_type, n_payload):
        n = self.encoder.finish(msg_type, self.seq, n_payload)
        self.seq = (self.seq + 1) & 0xFFFF
        try:
            self.stream.write(self._views[n])
        except Exception:  # noqa: BLE001 - the frame is lost; the loop is not
            self._fail(E_OUTPUT)

    def _reply(self, reason):
        d = self.decoder
        if reason == OK:
            self._send(P.ACK, M.fill_ack(self.encoder, d.seq, d.msg_type))
        else:
            self.nacks = (self.nacks + 1) & _WRAP
            self._send(P.NACK, M.fill_nack(self.encoder, d.seq, d.msg_type, reason))

    # ---- input -------------------------------------------------------------------
    def _handle(self):
        d = self.decoder
        p = d.payload
        t = d.msg_type
        if t & 0x80:
            # a board-to-host frame: our own output heard back. Never a sign of a host.
            self.echoes = (self.echoes + 1) & _WRAP
            return
        core = self.core
        core.heartbeat()                      # a host frame: the link is alive
        if t == P.HEARTBEAT:
            return
        if t == P.HELLO:
            self._send(P.VERSION_INFO, M.fill_version(self.encoder, core.n, self.tick_hz,
                                                      self.telemetry_hz, core.timeout_us // 1000))
            return
        if self.stopped:
            self._reply(STOPPING)
            return
        if t == P.STOP:
            if not self.loop_fault:
                core.vent()
            self.stopped = 1
            self._reply(OK)
            return
        if self.loop_fault:
            if t == P.CLEAR_FAULT and p[0] == 0:
                if self.clean_ticks >= self.tick_hz // 10 and not self.off_failed:
                    self.loop_fault = E_NONE
                    self._reply(OK)
                else:
                    self._reply(FAULT_PERSISTS)
            else:
                self._reply(LOOP_FAULT)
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
            self._reply(OK if p[0] == 0 else core.clear_fault(p[0]))
        else:
            self._reply(BAD_MESSAGE)

    def poll_input(self):
        n = self.stream.readinto(self.rx)
        if not n:
            return
        dec = self.decoder
        rx = self.rx
        for i in range(n):
            if dec.feed(rx[i]) == P.FRAME:
                self._unlock()                 # a command may allocate (set-gait's floats)
                try:
                    self._handle()
                except Exception:  # noqa: BLE001 - a command must never stop the loop
                    self._lock()
                    self._fail(E_COMMAND)
                    self._reply(INTERNAL)
                    continue
                self._lock()

    # ---- the tick ----------------------------------------------------------------
    def step(self):
        """One tick: input, the core (or the safe state), telemetry, watchdog."""
        t0 = self.timer.ticks_us()
        self._lock()
        try:
            self._step()
        finally:
            self._unlock()
        dt = ticks_diff(self.timer.ticks_us(), t0)
        self.tick_us = dt
        if dt > self.tick_max_us:
            self.tick_max_us = dt
        if dt > self.period_us:
            self.overruns = (self.overruns + 1) & _WRAP
        if self.wdt_feed is not None and (self._tick_ok or not self.off_failed):
            try:
                self.wdt_feed()
            except Exception:  # noqa: BLE001
                self._fail(E_WATCHDOG)
        self.steps = (self.steps + 1) & _WRAP

    def _step(self):
        self._tick_ok = 1
        try:
            self.poll_input()
        except Exception:  # noqa: BLE001
            self._fail(E_INPUT)
        core = self.core
        if self.loop_fault:
            try:
                core.hold_off()
                self.off_failed = 0
                if self._tick_ok and self.clean_ticks < 0xFFFF:
                    self.clean_ticks += 1
            except Exception:  # noqa: BLE001
                self.loop_errors = (self.loop_errors + 1) & _WRAP
                self.clean_ticks = 0
                self.off_failed = 1
                self._tick_ok = 0
        else:
            try:
                core.tick()
            except Exception:  # noqa: BLE001
                s = core.stage
                self._fail(E_SENSORS if s == STAGE_READ else E_ACTUATORS if s == STAGE_WRITE
                           else E_CONTROL)
        lost = core.timed_out
        if lost and not self._was_lost:
            self.link_losses = (self.link_losses + 1) & _WRAP
        self._was_lost = lost
        self.ticks += 1
        if self.ticks >= self.telemetry_every:
            self.ticks = 0
            try:
                n = M.fill_telemetry(self.encoder, core, self)
            except Exception:  # noqa: BLE001
                self._fail(E_CONTROL)
            else:
                self._send(P.TELEMETRY, n)

    def run(self, sleep_us, max_ticks=0, stop_grace_s=5):
        """Tick at the deadline, forever (or max_ticks ticks). After STOP it keeps
        ticking until the vent is done (at most stop_grace_s), closes everything and
        returns the number of ticks run (counted only with max_ticks)."""
        n = 0
        grace = 0
        self.deadline_us = self.clock.ticks_us()
        while True:
            self.step()
            if max_ticks:                     # counted only when bounded: never a big int
                n += 1
                if n >= max_ticks:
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
            self.core.safe_off()
        return n
