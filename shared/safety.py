"""Safety: command checks with reason codes, and the per-tick pressure safety.

Bad commands are refused with a reason and change nothing. Each tick, before the
controller runs, for every chamber (whatever its fault state):

* over the limit: a plausible reading above the channel's limit latches OVER_LIMIT,
  vents the chamber through its vacuum path (a distrusted reading: the vacuum path
  once, as a probe), and every pressure pump with a path to it stays off while it
  reads above the limit or its fault is latched;
* the fill bound: the board cannot see a chamber whose sensor does not follow, so
  it bounds the pressure the chamber can have reached since its last trusted reading
  (a reading that moved with an open path, or one above the bound): while its fill
  path is open (and once its sensor is distrusted, whenever its pump runs, whatever
  its valve is told: a valve can stick open), the bound rises at the calibrated
  worst-case fill rate, falling linearly with the
  bound to nothing at the pump's stall. When the bound, carried ``lead_s`` ahead,
  reaches the limit, the channel's fill path stays shut; a reading that lags the
  bound by more than three follow steps is then distrusted (SENSOR), and a
  distrusted chamber's pump stays off (``trip``). A closed chamber's bound follows a
  reading below it down no faster than a closed chamber leaks;
* an implausible reading (the HAL's INVALID_PA, a rail, or beyond the physical range)
  latches SENSOR and closes the channel.

``trip`` is set while a chamber is, or may be, at its limit (the core ends a gait).
A SENSOR fault clears only on evidence: the reading has been seen to move with an open path since
the fault (a VENT runs a faulted channel's vacuum path as a probe), never on request;
a clear does not reset the bound. A zero that was out of the sensor's tolerance at
boot (ZERO_OUT_OF_RANGE) clears only with the next boot's good zero.
"""
from ._compat import byte_array, const, int_array
from .ticks import ticks_diff

# The HAL returns this for a reading it could not make (bus error, rail, NaN).
INVALID_PA = const(-(1 << 29))

OK = const(0)
BAD_CHANNEL = const(1)
BAD_MODE = const(2)
OUT_OF_RANGE = const(3)
FAULTED = const(4)
BAD_GAIT = const(5)
UNREACHABLE = const(6)
NOT_A_NUMBER = const(7)
FAULT_PERSISTS = const(8)
BAD_MESSAGE = const(9)
BAD_VERSION = const(10)
INTERNAL = const(11)
STOPPING = const(12)
LOOP_FAULT = const(13)
UNPROVEN = const(14)          # a sensor fault's clear before its reading moved again
REASONS = ("ok", "bad_channel", "bad_mode", "out_of_range", "faulted", "bad_gait",
           "unreachable", "not_a_number", "fault_persists", "bad_message", "bad_version",
           "internal_error", "stopping", "loop_fault", "sensor_unproven")

FAULT_NONE = const(0)
FAULT_OVER_LIMIT = const(1)
FAULT_SENSOR = const(2)
FAULT_ZERO = const(3)         # the boot zero was out of the sensor's tolerance
FAULT_NAMES = ("none", "over_limit", "sensor", "zero_out_of_range")
_LONG_US = const(1000000)     # a tick gap this long with a pump on exhausts the bound
_LEAK_PA_MS = const(1)        # a closed chamber loses at most 1 kPa/s (the twin's leak:
                              # 0.6 kPa/s at 36 kPa)


def reason_name(code):
    return REASONS[code] if 0 <= code < len(REASONS) else "reason_%d" % code


class Safety:
    def __init__(self, cal, ctrl):
        n = ctrl.n
        self.ctrl = ctrl
        self.min_pa = int_array(n)
        self.max_pa = int_array(n)
        self.fill_pa_ms = int_array(n)
        self.stall_pa = int_array(n)
        for i in range(n):
            c = cal.channels[i]
            self.min_pa[i] = c.min_pa
            self.max_pa[i] = c.max_pa
            self.fill_pa_ms[i] = c.fill_pa_ms
            self.stall_pa[i] = c.stall_pa
        self.plausible_lo_pa = int(round(cal.plausible_kpa[0] * 1000))
        self.plausible_hi_pa = int(round(cal.plausible_kpa[1] * 1000))
        # the tick's one range test also catches INVALID_PA: the calibration keeps
        # the plausible range above -102 kPa, far above it
        self.fault = byte_array(n)
        self.lead_us = int(round(cal.lead_s * 1e6))
        self.follow_pa = int(round(cal.follow_kpa * 1000))
        # a reading this far below the bound when the bound runs out did not follow
        self.lag_pa = 3 * self.follow_pa
        self.hi_pa = int_array(n)           # the bound on each chamber's true pressure
        self.pumps_on = bytearray(len(ctrl.pumps))   # what the last tick wrote
        self.fed = byte_array(n)            # its fill path was open in the last tick
        self.last_us = 0
        self.evidence = byte_array(n)       # the reading moved since its sensor fault
        self.probing = byte_array(n)        # a VENT's probe of a faulted sensor runs
        self.over = byte_array(n)           # it read above its limit last tick
        self.trip = 0                       # a fault was latched (the core ends a gait)

    def start(self, now_us):
        """The bound's clock starts now (at boot, every pump off)."""
        self.last_us = now_us

    def check_command(self, ch, mode, desired_pa):
        """Reason code for a channel command (ch 1-based); OK changes nothing by itself."""
        if not isinstance(ch, int) or not 1 <= ch <= self.ctrl.n:
            return BAD_CHANNEL
        if not isinstance(mode, int) or not 0 <= mode <= 2:
            return BAD_MODE
        if desired_pa != desired_pa:
            return NOT_A_NUMBER
        i = ch - 1
        if not self.min_pa[i] <= desired_pa <= self.max_pa[i]:
            return OUT_OF_RANGE
        if self.fault[i]:
            return FAULTED
        return OK

    def implausible(self, v):
        return v == INVALID_PA or v < self.plausible_lo_pa or v > self.plausible_hi_pa

    def sensor_fault(self, i):
        """Channel i's reading is not the chamber's: latch SENSOR, close the channel."""
        if self.fault[i] != FAULT_ZERO:         # that one stays until the next boot
            self.fault[i] = FAULT_SENSOR
        self.evidence[i] = 0
        self.probing[i] = 0
        self.ctrl.off(i)

    def check_readings(self, real_pa, now_us=0):
        """Per tick, before the controller: the bound, the over-limit vent, the
        blocked pumps, sensor faults."""
        ctrl = self.ctrl
        dt = ticks_diff(now_us, self.last_us)
        self.last_us = now_us
        lo = self.plausible_lo_pa
        top = self.plausible_hi_pa
        limit = ctrl.limit_pa
        fault = self.fault
        hi = self.hi_pa
        on = self.pumps_on
        fed = self.fed
        p_in = ctrl.pump_in
        blocked = ctrl.blocked
        fill = self.fill_pa_ms
        stall_pa = self.stall_pa
        for j in range(len(blocked)):
            blocked[j] = 0
        no_fill = ctrl.no_fill
        follow = self.follow_pa
        over = self.over
        for i in range(ctrl.n):
            v = real_pa[i]
            h = hi[i]
            ok = lo <= v <= top            # INVALID_PA is far below lo
            if ok and v - follow > h:
                h = v - follow              # what is read, less its noise
            stall = stall_pa[i]
            r = 0
            if h < stall:
                r = fill[i] * (stall - (h if h > 0 else 0)) // stall
            j = p_in[i]
            f = fault[i]
            blind = f == FAULT_SENSOR
            # a trusted sensor would show a valve stuck open: its chamber fills only
            # while its path is open; a distrusted one may be filling whenever its
            # pump runs
            if fed[i] or (blind and on[j]):
                if dt > _LONG_US or dt < 0:
                    h = stall
                else:
                    h += (r * dt + 999) // 1000
                if h < 0:
                    h = 0                   # the fill bound starts at atmosphere
            elif not blind and ok and v + follow < h:
                # closed, and the reading is well below the bound: a closed chamber
                # loses air only slowly, so the bound follows it down at most that fast
                # (a sensor that drops at once gains no budget from it)
                d = dt if 0 < dt < _LONG_US else 0
                d = d // 1000 * _LEAK_PA_MS
                h = h - d if h - d > v + follow else v + follow
            hi[i] = h
            no_fill[i] = 0
            if ok and v > limit[i]:
                blocked[j] = 1
                self.trip = 1
                if f == FAULT_NONE:
                    fault[i] = FAULT_OVER_LIMIT
                if not blind:
                    if not ctrl.venting[i]:
                        ctrl.vent(i, v, now_us)     # the vacuum path
                elif not over[i] and not self.probing[i]:
                    # a distrusted reading that goes over: the vacuum path as a probe,
                    # once (it stops when the reading does not follow), never a vent
                    # run for as long as the reading says so
                    self.probe(i, v, now_us)
                over[i] = 1
                continue
            over[i] = 0
            if f == FAULT_OVER_LIMIT:
                blocked[j] = 1
            if h + r * self.lead_us // 1000 >= limit[i]:
                # it may be at its limit: no more air, whatever the sensor says
                no_fill[i] = 1
                if not blind and fed[i] and (not ok or v + self.lag_pa < h):
                    self.sensor_fault(i)        # it filled and the reading did not follow
                    blind = 1
                if blind:
                    blocked[j] = 1              # its pump may be filling it unseen
                    self.trip = 1
            if not ok and not blind:
                self.sensor_fault(i)

    def after_update(self, real_pa, now_us=0):
        """Per tick, after the controller: trusted readings lower the bound, failed
        checks latch sensor faults, and what the pumps do next is noted."""
        ctrl = self.ctrl
        if ctrl.any_failed:
            ctrl.any_failed = 0
            failed = ctrl.failed
            for i in range(ctrl.n):
                if failed[i]:
                    failed[i] = 0
                    self.sensor_fault(i)
        followed = ctrl.followed
        hi = self.hi_pa
        for i in range(ctrl.n):
            if followed[i]:
                followed[i] = 0
                v = real_pa[i]
                hi[i] = v if v > 0 else 0       # it moved with the pump: the chamber's
                if self.fault[i] == FAULT_SENSOR:
                    self.evidence[i] = 1
                if self.probing[i]:
                    self.probing[i] = 0
                    ctrl.vent(i, v, now_us)     # proven: now the vent to atmosphere
        on = self.pumps_on
        pumps = ctrl.pumps
        for j in range(len(on)):
            on[j] = pumps[j]
        fed = self.fed
        o_in = ctrl.open_in
        for i in range(ctrl.n):
            fed[i] = o_in[i]

    def probe(self, i, real_pa, now_us):
        """A VENT of a channel whose sensor is faulted: its vacuum path, until the
        reading falls two follow steps (evidence: then the vent to atmosphere) or the
        sensor check gives up (the channel closes)."""
        v = real_pa
        if self.implausible(v):
            self.ctrl.off(i)
            return
        # below the hysteresis band, so that the path opens
        self.ctrl.command(i, 2, v - 2 * self.follow_pa - self.ctrl.eps_pa[i])  # DEPRESSURIZE
        self.ctrl.follow_on[i] = 0          # followed from this reading
        self.probing[i] = 1

    def clear(self, ch, real_pa):
        """Clear channel ch's fault if its cause is gone; the channel is left OFF."""
        if not isinstance(ch, int) or not 1 <= ch <= self.ctrl.n:
            return BAD_CHANNEL
        i = ch - 1
        v = real_pa[i]
        if self.implausible(v) or v > self.ctrl.limit_pa[i]:
            return FAULT_PERSISTS
        f = self.fault[i]
        if f == FAULT_ZERO:
            return FAULT_PERSISTS
        if f == FAULT_SENSOR and not self.evidence[i]:
            return UNPROVEN
        if f:
            self.fault[i] = FAULT_NONE
            self.ctrl.off(i)
        return OK
