"""The board's firmware logic, against a byte stream, the HAL (inside Core) and the
clock, so that the very same loop runs on a board and in the twin.

Each tick, at a fixed rate with deadline scheduling: read everything the host sent
(never waiting for it, up to RX_MAX bytes), act at once on STOP and VENT wherever they
are in those bytes, queue the other commands (at most CMD_QUEUE, the oldest dropped
and counted) and run one of them (none in a tick that sends a telemetry frame or fills its
counters: no tick pays for both), run the core's tick, send telemetry when due, and feed the
watchdog only when the actuators are known to be where the loop wants them.

Output never blocks the tick: a stream with ``room()`` (the USB CDC's, device/
usb_stream.py) says how many bytes it takes now, and a frame that does not fit is
dropped and counted (``tx_dropped``, in the next telemetry that goes out).

A session owns the board. HELLO with HELLO_TAKE opens one (the board returns its id):
the board first vents and drops whatever the previous session was running. With
HELLO_MEASURE as well the session runs in measure mode (sorx.core.Core.measure, for
``sorx calibrate rates``); every other new session ends it. Only
frames carrying the current session keep the link alive or command; another
session's commands are refused (``not_owner``) and its heartbeats ignored, both
counted in ``foreign``. STOP and VENT are obeyed from anyone.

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
* STOP writes every actuator off in the tick its last byte is read (each chamber
  holds what it has, never more), every later command is refused (``stopping``),
  and the loop ends 100 ms later, once the queued commands are answered (at most
  ``stop_grace_s``) and no relief runs.
* "Every actuator off" (STOP, a loop fault) keeps one thing open: a relief's vacuum
  path (sorx.safety: a chamber that a pump the board does not run may be filling,
  behind a fill valve stuck open). The safe state's ticks go on reading the sensors
  and run the safety's hold: a reading over its limit begins a relief, a relief ends
  once its reading is back at atmosphere; every other pin stays off.
* A sensor read that raises OSError (a bus error) costs a stale reading, not the
  robot: the core hands the last readings over a tick older each, and only a read
  that keeps failing until some reading is older than READ_AGE_MAX ticks
  (sorx.core) latches the loop fault (``sensors``).

With ``heap_lock``/``heap_unlock`` (micropython's, on a board), each tick runs with
the heap locked and only a command's handler runs unlocked: an allocation in the
tick is an exception (and so a fault), never a silent GC pause.
"""
from . import messages as M
from . import protocol as P
from ._compat import const
from .core import SOLVING, STAGE_READ, STAGE_WRITE
from .gaits import GAIT_NAMES, VENT
from .protocol import (ACK, CLEAR_FAULT, FRAME, HEARTBEAT, HELLO, HELLO_MEASURE, HELLO_TAKE, NACK,
                       SET_CHANNEL,
                       SET_GAIT, STOP, TELEMETRY, VERSION_INFO)
from .safety import (BAD_MESSAGE, FAULT_PERSISTS, INTERNAL, LOOP_FAULT, NOT_OWNER, OK,
                     STOPPING)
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
RX_MAX = const(1024)      # host bytes read a tick: more than a Pico's USB buffers hold
CMD_QUEUE = const(8)      # commands waiting to run; one runs a tick
_SLOT = const(11)         # a queued command: seq u16, type, session u16, payload (6),
_SLOT_PAYLOAD = const(6)  # as the frame's body holds them from its second byte (one copy)
HEAP_EVERY = const(10)    # telemetry frames between two samples of the free heap, at most
COLLECT_EVERY = const(20)  # queued commands run between two collections, at most


def _nop():
    return 0


class Firmware:
    def __init__(self, core, stream, clock, tick_hz=100, telemetry_hz=10, wdt_feed=None,
                 heap_lock=None, heap_unlock=None, mem_free=None, timer=None,
                 session_base=0, wdt_ms=0, codec=None, collect=None):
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
        # the pressure safety counts at least a period per tick (a clock that stops or
        # runs slow must not stop its fill bound: sorx.safety)
        core.safety.tick_us = self.period_us
        self.telemetry_every = e = tick_hz // telemetry_hz
        # a queued command runs in a tick whose count (self.ticks before it) is below
        # this: not in the tick that sends a frame, nor (a frame every 4th tick or less
        # often) in the one before it, which fills the frame's counters; with a frame
        # every tick or every other one, in any
        self._run_before = e - 2 if e > 3 else e - 1 if e == 3 else e
        self.wdt_feed = wdt_feed
        self._lock = heap_lock or _nop
        self._unlock = heap_unlock or _nop
        self._mem_free = mem_free          # gc.mem_free on a board: telemetry reports it
        self._collect = collect            # gc.collect on a board: run between ticks
        self._garbage = 0                  # queued commands run since the last collection
        self._collect_cost_us = 0          # what the last collection took
        self.wdt_ms = wdt_ms
        # codec: the board's fast CRC and COBS (device/fast_codec.py), else the core's
        self.decoder = P.Decoder(codec)
        self.encoder = P.Encoder(codec)
        # telemetry's own body (its fields are filled over several ticks, between which
        # replies go out), sharing the one wire buffer
        self.tel_encoder = P.Encoder(codec, self.encoder.wire)
        self._heap_blocks = -1
        self._heap_due = 0           # frames sent since the last sample
        self._heap_cost_us = 0       # what the last sample took
        self._sample_heap()
        self.rx = bytearray(RX_MAX)
        self._room = getattr(stream, "room", None)   # None: a stream that never blocks
        self._q = bytearray(CMD_QUEUE * _SLOT)
        self._q_head = 0
        self._q_n = 0
        # views made once, so that a command is queued and taken with a slice copy each
        self._rx_slot = memoryview(self.decoder.body)[1:1 + _SLOT]
        qv = memoryview(self._q)
        self._slot_payload = [qv[j * _SLOT + 5:(j + 1) * _SLOT] for j in range(CMD_QUEUE)]
        self._cur_type = 0
        self._cur_seq = 0
        self._solving = 0             # a set-gait's poses are being solved, a part a tick
        self._solve_seq = 0           # ... its seq, for the reply once solved
        # sessions: ids count up from session_base (a boot-random one on a board, so a
        # host left over from before a reset cannot hold a new boot's session)
        self.session = 0
        self._next_session = session_base & 0xFFFF
        self.tx_dropped = 0
        self.cmd_dropped = 0
        self.foreign = 0
        self.rx_max = 0
        # a view of the wire per length a board's frame takes, made once: sending one
        # then allocates nothing. A frame of p payload bytes is p + 11 on the wire
        # (header 6, CRC 2, COBS's one code byte: a body under 254 bytes, the two
        # delimiters); one per length, not per byte of MAX_WIRE, is 2 kB of heap less
        mv = memoryview(self.encoder.wire)
        self._views = {}
        for t in P.PAYLOAD_LEN:
            if t & 0x80:
                n = P.PAYLOAD_LEN[t] + P.HEADER + 5
                self._views[n] = mv[:n]
        self.seq = 0
        self.ticks = 0
        self.tick_us = 0
        self.tick_max_us = 0          # the longest tick since boot
        self.tick_max_period_us = 0   # ... since the last telemetry frame's counters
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
        """Free heap in 16-byte blocks (MicroPython's GC block), -1 if unknown, as last
        sampled. gc.mem_free walks the heap's whole block table (8 ms on the emulated
        Pico: longer than the rest of a tick), so no tick runs it: run() samples it
        between ticks (the heap only changes in a command's handler or a collection:
        the tick itself runs heap-locked), after a frame went out where the wait for
        the next deadline is longer than the last sample took, and after HEAP_EVERY
        frames whatever the wait (the next tick then starts that much late)."""
        return self._heap_blocks

    def collect_garbage(self):
        """A collection (gc.collect on a board) of what the commands' handlers left (the
        tick itself allocates nothing; STOP, VENT, HELLO and heartbeats allocate nothing
        either): run() runs it between two ticks after a queued command (or a set-gait's
        part) ran, where the wait for the next deadline is longer than the last one took,
        and after COLLECT_EVERY of them whatever the wait (the next tick then
        starts that much late), so that the heap stays free enough that no handler's
        allocation collects inside a tick."""
        self._garbage = 0
        if self._collect is None:
            return
        t0 = self.timer.ticks_us()
        self._collect()
        self._collect_cost_us = ticks_diff(self.timer.ticks_us(), t0)

    def _sample_heap(self):
        self._heap_due = 0
        if self._mem_free is None:
            return
        t0 = self.timer.ticks_us()
        self._heap_blocks = self._mem_free() >> 4
        self._heap_cost_us = ticks_diff(self.timer.ticks_us(), t0)

    # ---- output ------------------------------------------------------------------
    def _send(self, msg_type, n_payload, enc=None):
        n = (enc or self.encoder).finish(msg_type, self.seq, n_payload, self.session)
        self.seq = (self.seq + 1) & 0xFFFF
        try:
            if self._room is not None and self._room() < n:
                self.tx_dropped = (self.tx_dropped + 1) & _WRAP   # the host is not reading
                return
            self.stream.write(self._views[n])
        except Exception:  # noqa: BLE001 - the frame is lost; the loop is not
            self._fail(E_OUTPUT)

    def _reply(self, reason):
        # (messages.fill_ack and fill_nack, in place: a reply is most of a command's
        # tick after its handler)
        enc = self.encoder
        b = enc.body
        o = enc.payload_at
        s = self._cur_seq
        b[o] = s & 0xFF
        b[o + 1] = (s >> 8) & 0xFF
        b[o + 2] = self._cur_type
        if reason == OK:
            self._send(ACK, 3)
        else:
            self.nacks = (self.nacks + 1) & _WRAP
            b[o + 3] = reason
            self._send(NACK, 4)

    # ---- input -------------------------------------------------------------------
    def _frame(self):
        """A frame just decoded that acts now: STOP, VENT, HELLO, HEARTBEAT, an echo
        (poll_input queues every other command itself: _queue)."""
        d = self.decoder
        t = d.msg_type
        if t & 0x80:
            # a board-to-host frame: our own output heard back. Never a sign of a host.
            self.echoes = (self.echoes + 1) & _WRAP
            return
        self._cur_type = t
        self._cur_seq = d.seq
        p = d.payload
        if t == STOP or (t == SET_GAIT and p[0] == VENT):
            self._drop_queue()               # what came before is overtaken
            if t == STOP:
                self._stop()
            elif self.stopped:
                self._reply(STOPPING)
            elif self.loop_fault:
                self._reply(LOOP_FAULT)
            else:
                if d.session != 0 and d.session == self.session:
                    self.core.set_gait(VENT)  # the owner's vent: a command like any
                else:
                    self.core.vent()          # anyone may vent; it keeps no link alive
                self._reply(OK)
            return
        if t == HELLO:
            if p[0] & HELLO_TAKE and not self.stopped:
                self._take(p[0] & HELLO_MEASURE)
            self._send(VERSION_INFO, M.fill_version(
                self.encoder, self.core.n, self.tick_hz, self.telemetry_hz,
                self.core.timeout_us // 1000, self.session, self.wdt_ms))
            return
        if t == HEARTBEAT:
            if d.session != 0 and d.session == self.session:
                self.core.heartbeat()
            else:
                self.foreign = (self.foreign + 1) & _WRAP
            return
        self._queue()                          # (a type poll_input did not queue)

    def _queue(self):
        """The frame just decoded joins the command queue (the oldest dropped when it
        is full)."""
        q = self._q
        if self._q_n == CMD_QUEUE:
            self.cmd_dropped = (self.cmd_dropped + 1) & _WRAP
            self._q_head = (self._q_head + 1) % CMD_QUEUE
            self._q_n -= 1
        k = ((self._q_head + self._q_n) % CMD_QUEUE) * _SLOT
        q[k:k + _SLOT] = self._rx_slot        # (one copy, no allocation)
        n = self.decoder.n_payload
        if n < _SLOT_PAYLOAD:
            for i in range(n, _SLOT_PAYLOAD):
                q[k + 5 + i] = 0              # (past a short payload: its CRC)
        self._q_n += 1

    def _drop_queue(self):
        n = self._q_n + self._solving
        if n:
            self.cmd_dropped = (self.cmd_dropped + n) & _WRAP
            self._q_n = 0
            self._solving = 0

    def _stop(self):
        """STOP: every actuator off now, whoever sent it; the loop then leaves."""
        self.stopped = 1
        try:
            self.core.safe_off()
        except Exception:  # noqa: BLE001 - the off write failed: a fault like any
            self._fail(E_ACTUATORS)
        self._reply(OK)

    def _take(self, measure=0):
        """A new session: vent and drop whatever the previous one was running; in
        measure mode if asked (sorx.core.Core.measure), else out of it."""
        core = self.core
        if not self.loop_fault and core.state != 0:
            core.vent()
        core.measure(measure)
        if self._solving:                     # the previous session's set-gait
            self._solving = 0
            core.gaits.stop()
            self.cmd_dropped = (self.cmd_dropped + 1) & _WRAP
        s = (self._next_session + 1) & 0xFFFF
        if s == 0:
            s = 1
        self._next_session = s
        self.session = s
        core.heartbeat()

    def _run_queued(self):
        """The oldest queued command, checked against the session that owns the board."""
        q = self._q
        h = self._q_head
        k = h * _SLOT
        self._q_head = (h + 1) % CMD_QUEUE
        self._q_n -= 1
        t = q[k + 2]
        self._cur_type = t
        self._cur_seq = q[k] | (q[k + 1] << 8)
        # its payload where it waited (a view made once: nothing queues while a
        # command runs, so the slot holds it until the next tick's input)
        p = self._slot_payload[h]
        if self.stopped:
            self._reply(STOPPING)
            return
        s = q[k + 3] | (q[k + 4] << 8)
        if s == 0 or s != self.session:
            self.foreign = (self.foreign + 1) & _WRAP
            self._reply(NOT_OWNER)
            return
        core = self.core
        core.heartbeat()                      # the owner's command: the link is alive
        if self.loop_fault:
            if t == CLEAR_FAULT and p[0] == 0:
                if self.clean_ticks >= self.tick_hz // 10 and not self.off_failed:
                    self.loop_fault = E_NONE
                    self._reply(OK)
                else:
                    self._reply(FAULT_PERSISTS)
            else:
                self._reply(LOOP_FAULT)
            return
        if t == SET_CHANNEL:
            v = p[2] | (p[3] << 8) | (p[4] << 16)           # (get_i24, in place)
            self._reply(core.set_channel(p[0], p[1], v - 0x1000000 if v & 0x800000 else v))
        elif t == SET_GAIT:
            g = p[0]
            if g >= len(GAIT_NAMES):
                self._reply(BAD_MESSAGE)
                return
            h = P.get_u16(p, 1)
            r = core.begin_gait(g, None if h == 0 else h / 10.0, P.get_i16(p, 3) / 1000.0, p[5])
            if r == SOLVING:
                r = core.solve_gait()         # its first inverse now, the rest a tick each
                if r == SOLVING:
                    self._solving = 1
                    self._solve_seq = self._cur_seq
                    return
            self._reply(r)
        elif t == CLEAR_FAULT:
            self._reply(OK if p[0] == 0 else core.clear_fault(p[0]))
        else:
            self._reply(BAD_MESSAGE)

    def _solve_more(self):
        """The next part of a set-gait's pose solving; its reply once it is solved."""
        self._cur_type = SET_GAIT
        self._cur_seq = self._solve_seq
        r = self.core.solve_gait()
        if r == SOLVING:
            return
        self._solving = 0
        self._reply(r)

    def poll_input(self):
        """Every byte there is (up to RX_MAX), then a part of a set-gait's pose solving
        or else one queued command, except in the tick that sends a telemetry frame
        (with a frame every third tick or less often) and the one before it, which fills
        the frame's counters (with a frame every fourth tick or less often), so that no
        tick pays for both: a command waits at most two ticks more. A set-gait is solved an inverse a tick (the
        commands behind it wait) and answered once solved; one that the core dropped
        meanwhile (a vent, STOP, a fault, a lost link) is counted in cmd_dropped."""
        n = self.stream.readinto(self.rx)
        if n:
            if n > self.rx_max:
                self.rx_max = n
            dec = self.decoder
            rx = self.rx
            i = 0
            while i < n:
                i = dec.feed_from(rx, i, n)
                if dec.result == FRAME:
                    t = dec.msg_type
                    if t == SET_CHANNEL or t == CLEAR_FAULT or (
                            t == SET_GAIT and dec.payload[0] != VENT):
                        # a command that waits its turn: queued here, not through
                        # _frame (a flood's frames are most of its tick)
                        self._unlock()                    # (the slot's slice copy)
                        self._queue()
                        self._lock()
                        continue
                    # (_guarded(0), inlined: a call a frame)
                    self._unlock()            # a command may allocate
                    try:
                        self._frame()
                    except Exception:  # noqa: BLE001 - a command must never stop the loop
                        self._lock()
                        self._fail(E_COMMAND)
                        self._reply(INTERNAL)
                        continue
                    self._lock()
        if self._solving and not self.core.gaits.solving:
            self._solving = 0                 # dropped by the core: no reply, as a queued one
            self.cmd_dropped = (self.cmd_dropped + 1) & _WRAP
        if self._solving or self._q_n:
            if self.ticks < self._run_before:
                self._guarded(2 if self._solving else 1)

    def _guarded(self, queued):
        self._unlock()                 # a command may allocate (set-gait's floats)
        if queued and self._garbage < COLLECT_EVERY:
            self._garbage += 1         # a queued command or a set-gait's part
        try:
            if queued == 2:
                self._solve_more()
            elif queued:
                self._run_queued()
            else:
                self._frame()
        except Exception:  # noqa: BLE001 - a command must never stop the loop
            self._lock()
            self._fail(E_COMMAND)
            self._reply(INTERNAL)
            return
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
        if dt > self.tick_max_period_us:
            self.tick_max_period_us = dt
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
        if self.loop_fault or self.stopped:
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
        # telemetry in two slices, so that no tick pays for a whole frame: the
        # counters a tick before the frame, the robot's state and the frame at its tick
        self.ticks += 1
        t = self.ticks
        e = self.telemetry_every
        try:
            if t >= e:
                self.ticks = 0
                if e == 1:
                    M.fill_telemetry_counters(self.tel_encoder, self)
                    self.tick_max_period_us = 0
                n = M.fill_telemetry_state(self.tel_encoder, core, self)
            elif t == e - 1:
                M.fill_telemetry_counters(self.tel_encoder, self)
                self.tick_max_period_us = 0       # the next frame's period starts
                return
            else:
                return
        except Exception:  # noqa: BLE001
            self._fail(E_OUTPUT)
            return
        self._heap_due += 1
        self._send(TELEMETRY, n, self.tel_encoder)

    def run(self, sleep_us, max_ticks=0, stop_grace_s=5):
        """Tick at the deadline, forever (or max_ticks ticks). After STOP (every
        actuator already off) it ticks 100 ms more, refusing what comes (`stopping`),
        and until the queued commands are answered (at most stop_grace_s), closes
        everything and returns the number of ticks run (counted only with max_ticks)."""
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
                # not while a relief holds a vacuum path open (sorx.safety: every pin
                # off would let a pump the board does not run fill the chamber)
                if not self.core.safety.any_relief and (
                        (self._q_n == 0 and grace >= self.tick_hz // 10)
                        or grace >= stop_grace_s * self.tick_hz):
                    break
            self.deadline_us = ticks_add(self.deadline_us, self.period_us)
            wait = ticks_diff(self.deadline_us, self.clock.ticks_us())
            if self._garbage and (wait > self._collect_cost_us + (self.period_us >> 3)
                                  or self._garbage >= COLLECT_EVERY):
                self.collect_garbage()        # in the slack, so that no tick collects
                wait = ticks_diff(self.deadline_us, self.clock.ticks_us())
            if self._heap_due and (wait > self._heap_cost_us + (self.period_us >> 3)
                                   or self._heap_due >= HEAP_EVERY):
                self._sample_heap()           # in the slack, where it fits
                wait = ticks_diff(self.deadline_us, self.clock.ticks_us())
            if wait > self.period_us:
                # a deadline more than a period ahead: the clock stepped back; one
                # period's wait, not the step's (the safety counts such a tick as one
                # period: sorx.safety), and the deadlines go on from now
                wait = self.period_us
                self.deadline_us = ticks_add(self.clock.ticks_us(), wait)
            if wait > 0:
                sleep_us(wait)
            elif wait < -self.period_us:      # far behind: do not try to catch up
                self.deadline_us = self.clock.ticks_us()
        if self.stopped:
            self.core.safe_off()
        return n
