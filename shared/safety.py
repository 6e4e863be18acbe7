"""Safety: command checks with reason codes, and the per-tick sensor and limit checks.

Bad commands are refused with a reason and change nothing. In the tick, an implausible
reading (the HAL's INVALID_PA, a rail, or beyond the physical range) closes the channel
and latches a SENSOR fault; a reading above the channel's limit cuts pressurization
(the controller does that too), latches OVER_LIMIT and vents the channel. Faults stay
latched until cleared, and a fault whose cause persists cannot be cleared.
"""
from ._compat import byte_array, const, int_array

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
NOT_OWNER = const(14)    # the command's session does not own the board (sorx.firmware)
REASONS = ("ok", "bad_channel", "bad_mode", "out_of_range", "faulted", "bad_gait",
           "unreachable", "not_a_number", "fault_persists", "bad_message", "bad_version",
           "internal_error", "stopping", "loop_fault", "not_owner")

FAULT_NONE = const(0)
FAULT_OVER_LIMIT = const(1)
FAULT_SENSOR = const(2)
FAULT_NAMES = ("none", "over_limit", "sensor")


def reason_name(code):
    return REASONS[code] if 0 <= code < len(REASONS) else "reason_%d" % code


class Safety:
    def __init__(self, cal, ctrl):
        n = ctrl.n
        self.ctrl = ctrl
        self.min_pa = int_array(n)
        self.max_pa = int_array(n)
        for i in range(n):
            c = cal.channels[i]
            self.min_pa[i] = c.min_pa
            self.max_pa[i] = c.max_pa
        self.plausible_lo_pa = int(round(cal.plausible_kpa[0] * 1000))
        self.plausible_hi_pa = int(round(cal.plausible_kpa[1] * 1000))
        # the tick's one range test also catches INVALID_PA: the calibration keeps
        # the plausible range above -1000 kPa, far above it
        self.fault = byte_array(n)
        # per channel, the top of the readings that need nothing done: plausible and
        # not over the controller's limit (the limits are fixed once built)
        self.quiet_hi_pa = int_array(n)
        for i in range(n):
            self.quiet_hi_pa[i] = min(self.plausible_hi_pa, ctrl.limit_pa[i])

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

    def check_readings(self, real_pa, now_us=0):
        """Per tick: latch sensor and over-limit faults and put the channel safe."""
        ctrl = self.ctrl
        lo = self.plausible_lo_pa
        quiet = self.quiet_hi_pa
        for i in range(ctrl.n):
            v = real_pa[i]
            if lo <= v <= quiet[i]:         # the common case: nothing to do
                continue
            limit = ctrl.limit_pa
            fault = self.fault
            if lo <= v <= self.plausible_hi_pa:     # INVALID_PA is far below lo
                if v > limit[i] and fault[i] == FAULT_NONE:
                    fault[i] = FAULT_OVER_LIMIT
                    ctrl.vent(i, v, now_us)
            elif fault[i] != FAULT_SENSOR:
                fault[i] = FAULT_SENSOR
                ctrl.off(i)

    def clear(self, ch, real_pa):
        """Clear channel ch's fault if its cause is gone; the channel is left OFF."""
        if not isinstance(ch, int) or not 1 <= ch <= self.ctrl.n:
            return BAD_CHANNEL
        i = ch - 1
        v = real_pa[i]
        if self.implausible(v) or v > self.ctrl.limit_pa[i]:
            return FAULT_PERSISTS
        if self.fault[i]:
            self.fault[i] = FAULT_NONE
            self.ctrl.off(i)
        return OK
