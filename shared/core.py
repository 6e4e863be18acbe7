"""The tick: read eight pressures, safety, gait clock, Algorithm 1, write actuators.

``Core`` owns no I/O: the HAL and the clock are injected. A HAL has two methods,

* ``read_pressures_pa(out)``: fill the int array `out` (one gauge pressure per
  channel, Pa) -- INVALID_PA for a reading it could not make;
* ``write_actuators(valves, pumps)``: apply two bytearrays of 0/1;

and a clock has ``ticks_us()``; a HAL may also have ``age_ticks`` (a bytearray it
keeps: per channel, how many ticks ago the reading it hands over was sampled; the
controller carries old readings ahead, sorx.pressure_control) and ``all_off()``, which drives every
actuator off whatever it believes they are (the safe state after a fault).
``tick()`` allocates nothing. A read that raises OSError (a bus error) costs a stale
reading: the last readings are handed over a tick older each until some reading would
be more than READ_AGE_MAX ticks old, and only then does the tick raise (the firmware's
loop fault). A HAL may report ``venting`` (channel indices whose boot vent ran out of
time, their vacuum paths still open): those start in a relief (sorx.safety).
``safe_off()`` (STOP, a loop fault) writes every actuator off but a running relief's
vacuum path, and ``hold_off()`` is the safe state's tick. Commands (set_channel, set_gait -- or begin_gait and
solve_gait, its pose solving in parts --, vent, clear_fault, heartbeat) return a reason
code from ``sorx.safety`` and change nothing unless it is OK (a walk or turn at a height
the legs reach but outside the calibration's walkable range: UNWALKABLE). With
``command_timeout_ms`` > 0, no valid command for that long vents every channel and then
closes everything; only an explicit command (not a heartbeat) resumes. A vent that runs
out of time (``vent.timeout_s``), or an open path whose reading does not move
``sensor_check.follow_kpa`` toward its target every ``sensor_check.follow_s``, latches a
sensor fault and closes the channel: its reading is not following the chamber, so no
pump may run on it. The pressure safety of ``sorx.safety`` runs around Algorithm 1 every
tick; when it latches a fault, a gait in progress ends (every channel vents; telemetry's
state and the channel's fault say why). A HAL may report ``zero_faults`` (channel
indices whose boot zero was out of tolerance): those channels start faulted
(zero_out_of_range), and every channel starts unproven (sorx.safety: its first fill
waits for its sensor to follow a vacuum probe).
"""
from . import calibration as _calibration
from ._compat import const, int_array
from .gaits import GAIT_NAMES, IDLE, LEFT, RIGHT, VENT, WALK, GaitScheduler
from .polynomial import UnreachableError
from .pose import reachable_range_mm, walkable_range_mm
from .pressure_control import OFF, PressureController
from .safety import (BAD_GAIT, FAULT_SENSOR, FAULT_ZERO, MEASURING, NOT_A_NUMBER, OK, UNREACHABLE,
                     UNWALKABLE,
                     Safety)
from .robot import CHANNELS
from .ticks import ticks_diff

# what drives the channels
S_IDLE = const(0)     # everything closed
S_MANUAL = const(1)   # per-channel commands
S_GAIT = const(2)     # the gait scheduler
S_VENT = const(3)     # venting to atmosphere, then S_IDLE
STATE_NAMES = ("idle", "manual", "gait", "vent")
# begin_gait / solve_gait: the gait's poses are still being solved, or none is
SOLVING = const(-1)
NO_GAIT_SOLVING = const(-2)
_MASK = const((1 << 30) - 1)
_COUNT_MASK = const(0xFFFFFFF)      # event counters wrap at ticks.COUNT_PERIOD
# a bus error's stale readings are handed over while each is at most this many ticks
# old (a Pico's ADS1115 round robin hands over readings up to 4 ticks old, and its
# driver invalidates an input unread for 8 polls)
READ_AGE_MAX = const(8)

# where a tick is, for the firmware's report of an exception
STAGE_IDLE = const(0)
STAGE_READ = const(1)
STAGE_CONTROL = const(2)
STAGE_WRITE = const(3)


class Core:
    def __init__(self, hal, clock, cal=None, actuator_map=None, command_timeout_ms=500):
        self.cal = cal if cal is not None else _calibration.load()
        self.hal = hal
        self.clock = clock
        chans = self.cal.channels
        self.ctrl = PressureController([c.eps_pa for c in chans],
                                       [c.limit_pa for c in chans], actuator_map,
                                       int(round(self.cal.vent_band_kpa * 1000)),
                                       int(round(self.cal.vent_timeout_s * 1e6)),
                                       follow_pa=int(round(self.cal.follow_kpa * 1000)),
                                       follow_us=int(round(self.cal.follow_s * 1e6)))
        self.n = self.ctrl.n
        ages = getattr(hal, "age_ticks", None)
        if ages is not None:
            self.ctrl.age_ticks = ages          # how old each reading is (the HAL's)
        self.safety = Safety(self.cal, self.ctrl)
        zero_faults = getattr(hal, "zero_faults", None)
        if zero_faults is not None:
            # a board's HAL, zeroed at boot: what the chambers hold is not known
            self.safety.unproven()
            for i in zero_faults:
                self.safety.fault[i] = FAULT_ZERO
        self.trips = 0                         # gaits ended by the pressure safety
        self.gaits = GaitScheduler(self.cal)
        # a walk or turn only within the walkable heights (reachable but outside them:
        # UNWALKABLE; beyond the reachable: the solving's UNREACHABLE), float mm
        self.reachable_mm = reachable_range_mm(self.cal)
        self.walkable_mm = walkable_range_mm(self.cal)
        self.pressure_pa = int_array(self.n)
        self.state = S_IDLE
        if not 0 <= command_timeout_ms <= 60000:
            raise ValueError("command_timeout_ms must be in [0, 60000] (0: no timeout)")
        self.timeout_us = int(command_timeout_ms) * 1000
        self.last_command_us = clock.ticks_us()
        self.timed_out = 0
        self.tick_count = 0
        self.stage = STAGE_IDLE
        self._hal_off = getattr(hal, "all_off", None)
        # a read that raises OSError (a bus error) hands the last readings over, older
        # by a tick, while every one is at most READ_AGE_MAX ticks old (the safety
        # bounds what a stale reading hides); past that it raises (a loop fault)
        self.read_errors = 0                   # reads that raised (a count, wrapped)
        self.read_fails = 0                    # ... in a row, until the next good one
        self._own_ages = ages is None          # (the HAL keeps none: the core does)
        self.ctrl.all_off()
        # a chamber the boot vent left above atmosphere (its vacuum path still open,
        # a HAL's `venting`: a pump the board does not run may be filling it) starts
        # in a relief: the path stays open from the boot vent on
        for i in getattr(hal, "venting", None) or ():
            self.safety.begin_relief(i)
        self.ctrl.all_off()
        self.safety.relief_vents()
        hal.write_actuators(self.ctrl.valves, self.ctrl.pumps)
        self.safety.start(self.last_command_us)
        # measure mode's ceilings per channel (Pa, Pa per ms; measure()), made once
        self._measure_fill = int_array(self.n)
        self._measure_limit = int_array(self.n)
        self._measure_max = int_array(self.n)
        for i in range(self.n):
            legs = len(CHANNELS[i + 1][1]) if i + 1 in CHANNELS else 1
            self._measure_fill[i] = int(_calibration.MEASURE_FILL_KPA_S) // legs
            self._measure_limit[i] = int(_calibration.MEASURE_LIMIT_KPA * 1000)
            self._measure_max[i] = int(_calibration.MEASURE_MAX_KPA * 1000)

    # ---- the tick -------------------------------------------------------------
    def tick(self):
        now = self.clock.ticks_us()
        p = self.pressure_pa
        self.stage = STAGE_READ
        self._read(p)
        self.stage = STAGE_CONTROL
        safety = self.safety
        safety.check_readings(p, now)
        if safety.trip:
            safety.trip = 0
            if self.state == S_GAIT:
                self.trips = (self.trips + 1) & _COUNT_MASK
                self._vent_all()              # the gait ends: every channel vents
        if (self.timeout_us and not self.timed_out
                and ticks_diff(now, self.last_command_us) > self.timeout_us):
            self.timed_out = 1
            self._vent_all()
        state = self.state
        if state == S_GAIT:
            self.gaits.update(now, self.ctrl, p, self.safety.fault)
        elif state == S_VENT:
            mode = self.ctrl.mode
            done = 1
            for i in range(self.n):
                if mode[i] != OFF:
                    done = 0
                    break
            if done:
                self.state = S_IDLE
        ctrl = self.ctrl
        ctrl.update(p, now)
        safety.after_update(p, now)
        self.stage = STAGE_WRITE
        self.hal.write_actuators(ctrl.valves, ctrl.pumps)
        self.stage = STAGE_IDLE
        t = self.tick_count                    # 30 bits, wrapped before it leaves a small int
        self.tick_count = t + 1 if t < _MASK else 0

    def _read(self, p):
        """The HAL's readings into p; a bus error (OSError) costs a stale reading:
        p keeps the last ones, a tick older each, while every one is at most
        READ_AGE_MAX ticks old; past that (a bus that stays down) it raises."""
        try:
            self.hal.read_pressures_pa(p)
        except OSError:
            self.read_errors = (self.read_errors + 1) & _COUNT_MASK
            self.read_fails += 1
            ages = self.ctrl.age_ticks
            worst = 0
            for i in range(self.n):
                a = ages[i] + 1
                if a > 255:
                    a = 255
                ages[i] = a
                if a > worst:
                    worst = a
            if worst > READ_AGE_MAX:
                raise
            return
        if self.read_fails:
            self.read_fails = 0
            if self._own_ages:
                ages = self.ctrl.age_ticks
                for i in range(self.n):
                    ages[i] = 0

    def safe_off(self, relief=1):
        """Every actuator off and nothing driving them (after a fault in the loop,
        STOP) but a running relief's vacuum path (sorx.safety: a chamber that a pump
        the board does not run may be filling; with every pin off it fills): the
        HAL's own all_off() if it has one and no relief runs, else a write of the
        buffers. May raise if the HAL cannot write; the caller decides what that
        means."""
        self.gaits.stop()
        self.ctrl.all_off()
        grow = self.safety.grow               # every fill pump is off: no bound rises
        for i in range(self.n):
            grow[i] = 0
        self.state = S_IDLE
        self.stage = STAGE_WRITE
        if relief and self.safety.any_relief and self.safety.relief_vents():
            self.hal.write_actuators(self.ctrl.valves, self.ctrl.pumps)
        elif self._hal_off is not None:
            self._hal_off()
        else:
            self.hal.write_actuators(self.ctrl.valves, self.ctrl.pumps)
        self.stage = STAGE_IDLE

    def hold_off(self):
        """A tick of the safe state: read the sensors (for telemetry and the reliefs),
        keep every actuator off but a relief's vacuum path (the safety's hold: a
        reading over its limit begins one, a relief ends at atmosphere). A hold that
        raises (a bug in the safety, which the loop fault may have come from) leaves
        every actuator off, the relief's path too; a read that keeps raising OSError
        (a bus that stays down) keeps the reliefs' paths as they are, unjudged (the
        safe side: a chamber emptied, never filled)."""
        self.stage = STAGE_READ
        ok = 1
        try:
            self._read(self.pressure_pa)
        except OSError:
            ok = 2                      # a bus that stays down: the reliefs as they are
        self.stage = STAGE_CONTROL
        if ok == 1:
            try:
                self.safety.hold(self.pressure_pa, self.clock.ticks_us())
            except Exception:  # noqa: BLE001 - the safety itself fails: every pin off
                ok = 0
        self.safe_off(ok)
        t = self.tick_count
        self.tick_count = t + 1 if t < _MASK else 0

    # ---- commands -------------------------------------------------------------
    def _accepted(self):
        self.last_command_us = self.clock.ticks_us()
        self.timed_out = 0

    def heartbeat(self):
        """Keeps the link alive; does not resume after a timeout."""
        self.last_command_us = self.clock.ticks_us()
        return OK

    def set_channel(self, ch, mode, desired_pa):
        """Command channel ch (1..8): mode OFF/PRESSURIZE/DEPRESSURIZE, desired in Pa."""
        r = self.safety.check_command(ch, mode, desired_pa)
        if r != OK:
            return r
        if self.state == S_GAIT or self.state == S_VENT:
            self.gaits.stop()
        self.gaits.solving = 0                 # a gait being solved is dropped
        self.state = S_MANUAL
        self.ctrl.command(ch - 1, mode, int(desired_pa))
        self._accepted()
        return OK

    def set_gait(self, gait, height_mm=None, roll_rad=0.0, stroke_pct=100):
        """Walk, turn, stand (table gaits), vent or idle. A table gait that is already
        running changes at the next half-phase boundary. stroke_pct: the bending parts'
        pressure, percent of gait.bend_kpa (sorx.gaits; BAD_GAIT outside 1-100). Float
        math: command time."""
        r = self.begin_gait(gait, height_mm, roll_rad, stroke_pct)
        while r == SOLVING:
            r = self.solve_gait()
        return r

    def begin_gait(self, gait, height_mm=None, roll_rad=0.0, stroke_pct=100):
        """set_gait's checks, and vent or idle at once; a table gait's poses are then
        solved by solve_gait(), a part a call (a board's ticks: sorx.firmware): SOLVING
        until then. A gait being solved is replaced by the next begin_gait and dropped
        by anything that stops the gaits (vent, idle, a channel command, a fault)."""
        if not isinstance(gait, int) or not 0 <= gait < len(GAIT_NAMES) or \
                not isinstance(stroke_pct, int) or not 1 <= stroke_pct <= 100:
            return BAD_GAIT
        if gait == VENT:
            self.vent()
            self._accepted()
            return OK
        if gait == IDLE:
            self.gaits.stop()
            self.ctrl.all_off()
            self.state = S_IDLE
            self._accepted()
            return OK
        if self.safety.measuring:
            return MEASURING
        if height_mm is None:
            height_mm = self.cal.gait_height_mm
        if height_mm != height_mm or roll_rad != roll_rad:
            return NOT_A_NUMBER
        if gait == WALK or gait == LEFT or gait == RIGHT:
            r, w = self.reachable_mm, self.walkable_mm
            if r[0] <= height_mm <= r[1] and not w[0] <= height_mm <= w[1]:
                return UNWALKABLE               # (the running gait goes on unchanged)
        self.gaits.begin(gait, float(height_mm), float(roll_rad), stroke_pct)
        return SOLVING

    def solve_gait(self):
        """One part of the gait begun by begin_gait: SOLVING while parts remain, then
        the command's reason (OK: the gait runs, or waits for the running one's next
        half-phase boundary; UNREACHABLE: nothing changed). NO_GAIT_SOLVING (-2) if no
        gait is being solved (none begun, or dropped since)."""
        if not self.gaits.solving:
            return NO_GAIT_SOLVING
        try:
            if not self.gaits.solve():
                return SOLVING
        except UnreachableError:
            return UNREACHABLE
        if self.state != S_GAIT:
            self.gaits.start(self.clock.ticks_us())
        self.state = S_GAIT
        self._accepted()
        return OK

    def vent(self):
        self._vent_all()
        return OK

    def measure(self, on):
        """Measure mode on or off (a session's: sorx.firmware's HELLO_MEASURE): the
        rate tables that ``sorx calibrate rates`` measures go unchecked, the fill bound
        rises at the measurement's ceiling, the limit and the commandable maximum are
        lowered (sorx.calibration's MEASURE_*; Safety.set_measure), and table gaits are
        refused (``measuring``). Switching vents whatever runs."""
        on = 1 if on else 0
        if on == self.safety.measuring:
            return OK
        if self.state != S_IDLE:
            self._vent_all()
        self.safety.set_measure(on, self._measure_fill, self._measure_limit,
                                self._measure_max, _calibration.MEASURE_TIME_BOUND)
        return OK

    def _vent_all(self):
        self.gaits.stop()
        p = self.pressure_pa
        fault = self.safety.fault
        now = self.clock.ticks_us()
        ctrl = self.ctrl
        ctrl.batch = 1                        # (the actuator buffers once, at the end)
        try:
            for i in range(self.n):
                if fault[i] == FAULT_SENSOR:
                    self.safety.probe(i, p[i], now)   # its vacuum path, until it follows
                else:
                    ctrl.vent(i, p[i], now)
        finally:
            ctrl.end_batch()
        self.state = S_VENT

    def clear_fault(self, ch):
        r = self.safety.clear(ch, self.pressure_pa)
        if r == OK:
            self._accepted()
        return r

    # ---- what telemetry reports ---------------------------------------------
    def gait_name(self):
        return GAIT_NAMES[self.gaits.gait] if self.state == S_GAIT else STATE_NAMES[self.state]

