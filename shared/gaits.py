"""The gait scheduler: per-channel setpoint tables over the clock phase.

A cycle (default 6.6 s) has four segments: tripod A's half (extension pressurized
first, then held while its bending parts pressurize) and then tripod B's half; the
resting tripod's parts are depressurized to ``gait.rest_kpa``. Turning keeps the
extension sequence and actuates only the bending parts of the two same-side legs
opposite the turn (left: B1+B3 in A's half; right: B4+B6 in B's half). STAND holds
both tripods at a height. Tables are built at command time (float math) into
preallocated buffers; the tick only indexes them. A new table waits for the next
half-phase boundary.
"""
from ._compat import const, int_array
from .pose import stance_pressures_kpa
from .pressure_control import DEPRESSURIZE, PRESSURIZE
from .robot import CHANNELS, EXTENSION, N_CHANNELS
from .safety import FAULT_NONE
from .ticks import ticks_add, ticks_diff

_COUNT_MASK = const(0xFFFFFFF)      # counters wrap at ticks.COUNT_PERIOD
IDLE = const(0)
WALK = const(1)
LEFT = const(2)
RIGHT = const(3)
STAND = const(4)
VENT = const(5)
GAIT_NAMES = ("idle", "walk", "left", "right", "stand", "vent")
TABLE_GAITS = (WALK, LEFT, RIGHT, STAND)

# mode resolved when a segment starts: toward the desired value from the reading
AUTO = const(3)
N_SEGMENTS = const(4)
_TABLE = const(32)  # N_SEGMENTS * N_CHANNELS

# bending channels actuated in (tripod A's half, tripod B's half)
_BENDING_BY_GAIT = {
    WALK: ((4, 8), (2, 6)),
    LEFT: ((4,), ()),
    RIGHT: ((), (2,)),
    STAND: ((), ()),
}


def gait_id(name):
    try:
        return GAIT_NAMES.index(name)
    except ValueError:
        raise ValueError("unknown gait %r; one of %s" % (name, ", ".join(GAIT_NAMES[1:])))


def build_table(cal, gait, height_mm, roll_rad, modes, desired_pa):
    """Fill `modes` (bytearray) and `desired_pa` (int array), 4 segments x 8 channels.

    Raises UnreachableError (from the models) or ValueError for an unknown gait
    before writing anything. Lean on purpose (a board runs it between two ticks):
    four inverses in closed form, no containers.
    """
    if gait not in TABLE_GAITS:
        raise ValueError("gait %r has no table" % (gait,))
    (ra, pra), (la, pla) = stance_pressures_kpa(cal, height_mm, roll_rad, "A")
    (rb, prb), (lb, plb) = stance_pressures_kpa(cal, height_mm, roll_rad, "B")
    rest = int(round(cal.rest_kpa * 1000))
    bend = int(round(cal.bend_kpa * 1000))
    bending = _BENDING_BY_GAIT[gait]
    for seg in range(N_SEGMENTS):
        half = seg // 2
        for ch in range(1, N_CHANNELS + 1):
            part = CHANNELS[ch][0]
            k = seg * N_CHANNELS + ch - 1
            mode = DEPRESSURIZE
            value = rest
            if part == EXTENSION:
                # this channel's setpoint when its tripod stands (0: it is not a stance
                # channel of that tripod)
                if ch == ra or ch == la:
                    stand_a = 1
                    kpa = pra if ch == ra else pla
                else:
                    stand_a = 0
                    kpa = prb if ch == rb else plb
                if gait == STAND:
                    mode, value = AUTO, int(round(kpa * 1000))
                elif stand_a == (half == 0):
                    # it starts from rest, so it pressurizes unless asked to go lower
                    value = int(round(kpa * 1000))
                    mode = PRESSURIZE if value > rest else DEPRESSURIZE
            elif gait != STAND and seg % 2 == 1 and ch in bending[half]:
                mode, value = PRESSURIZE, bend
            modes[k] = mode
            desired_pa[k] = value


class GaitScheduler:
    def __init__(self, cal):
        self.cal = cal
        self.half_us = int(round(cal.phase_s * 1e6)) // 2
        self.quarter_us = self.half_us // 2
        self.modes = bytearray(_TABLE)
        self.desired_pa = int_array(_TABLE)
        self.next_modes = bytearray(_TABLE)
        self.next_desired_pa = int_array(_TABLE)
        self.gait = IDLE
        self.next_gait = IDLE
        self.height_dmm = self.next_height_dmm = 0     # what telemetry reports
        self.roll_mrad = self.next_roll_mrad = 0
        self.pending = 0
        self.half_start_us = 0
        self.half = 0
        self.segment = -1
        self.cycles = 0

    def prepare(self, gait, height_mm, roll_rad):
        """Build the next table (command time). Raises on an unreachable pose."""
        build_table(self.cal, gait, height_mm, roll_rad, self.next_modes,
                    self.next_desired_pa)
        self.next_gait = gait
        self.next_height_dmm = int(height_mm * 10 + 0.5)
        self.next_roll_mrad = int(roll_rad * 1000 + (0.5 if roll_rad >= 0 else -0.5))
        self.pending = 1

    def start(self, now_us):
        """Begin the prepared table now (from idle): tripod A's half first."""
        self._swap()
        self.half_start_us = now_us
        self.half = 0
        self.segment = -1
        self.cycles = 0

    def stop(self):
        self.gait = IDLE
        self.pending = 0
        self.segment = -1
        self.height_dmm = self.roll_mrad = 0

    def _swap(self):
        self.modes, self.next_modes = self.next_modes, self.modes
        self.desired_pa, self.next_desired_pa = self.next_desired_pa, self.desired_pa
        self.gait = self.next_gait
        self.height_dmm, self.roll_mrad = self.next_height_dmm, self.next_roll_mrad
        self.pending = 0

    def update(self, now_us, ctrl, real_pa, fault):
        """Per tick: advance the clock phase and load a new segment when it starts."""
        if self.gait == IDLE:
            return
        elapsed = ticks_diff(now_us, self.half_start_us)
        if elapsed >= self.half_us:
            self.half_start_us = ticks_add(self.half_start_us, self.half_us)
            elapsed -= self.half_us
            if elapsed >= self.half_us:  # fell far behind: restart the half here
                self.half_start_us = now_us
                elapsed = 0
            self.half ^= 1
            if self.half == 0:
                self.cycles = (self.cycles + 1) & _COUNT_MASK
            if self.pending:
                self._swap()
                self.segment = -1
        seg = self.half * 2 + (1 if elapsed >= self.quarter_us else 0)
        if seg == self.segment:
            return
        self.segment = seg
        base = seg * N_CHANNELS
        modes = self.modes
        desired = self.desired_pa
        for i in range(ctrl.n):
            if fault[i] != FAULT_NONE:
                continue
            m = modes[base + i]
            d = desired[base + i]
            if m == AUTO:
                m = PRESSURIZE if real_pa[i] < d else DEPRESSURIZE
            ctrl.command(i, m, d)
