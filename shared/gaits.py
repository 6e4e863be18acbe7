"""The gait scheduler: per-channel setpoint tables over the clock phase.

A cycle (default 6.6 s) has four segments: tripod A's half (extension pressurized
first, then held while its bending parts pressurize) and then tripod B's half; the
resting tripod's parts are depressurized to ``gait.rest_kpa``. Turning keeps the
extension sequence and actuates only the bending parts of the two same-side legs
opposite the turn (left: B1+B3 in A's half; right: B4+B6 in B's half). A gait's
stroke (percent, 1-100; 100 by default) sets its bending parts' pressure to that share
of ``gait.bend_kpa``: a turn that bends less turns less (a partial turning stroke,
which a tracker uses to trim its heading by less than a whole turn). STAND holds
both tripods at a height. Tables are built at command time (float math) into
preallocated buffers, from a template per gait made at import (which entry holds rest,
bend or which stance setpoint); the tick only indexes them. A board solves a new
table's poses an inverse a tick (begin(), solve()). A new table waits for the next
half-phase boundary.
"""
from ._compat import const, int_array
from .pose import stance_channels, stance_pressures_kpa, stance_side_kpa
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


def _template(gait):
    """What each of a gait's 32 table entries holds, whatever the pose: per entry a
    source (0: rest, 1: bend, 2-5: the stance setpoint of tripod A's right and left
    side, then B's) and a mode (AUTO, or PRESSURIZE/DEPRESSURIZE; a stance setpoint's
    PRESSURIZE becomes DEPRESSURIZE when it is below rest). Made once, at import."""
    if gait not in TABLE_GAITS:
        raise ValueError("gait %r has no table" % (gait,))
    (ra, la), (rb, lb) = stance_channels("A"), stance_channels("B")
    stance = (ra, la, rb, lb)
    src = bytearray(_TABLE)
    modes = bytearray(_TABLE)
    bending = _BENDING_BY_GAIT[gait]
    for seg in range(N_SEGMENTS):
        half = seg // 2
        for ch in range(1, N_CHANNELS + 1):
            k = seg * N_CHANNELS + ch - 1
            mode, source = DEPRESSURIZE, 0
            if CHANNELS[ch][0] == EXTENSION:
                j = stance.index(ch)
                if gait == STAND:
                    mode, source = AUTO, 2 + j
                elif (j < 2) == (half == 0):
                    # its tripod stands: it starts from rest, so it pressurizes unless
                    # asked to go lower
                    mode, source = PRESSURIZE, 2 + j
            elif gait != STAND and seg % 2 == 1 and ch in bending[half]:
                mode, source = PRESSURIZE, 1
            src[k] = source
            modes[k] = mode
    # (the entries a stance setpoint fills: a table's fill writes only these, over a
    # copy of the gait's rest and bend entries, see base_table)
    stance_at = bytes(k for k in range(_TABLE) if src[k] >= 2)
    return src, modes, stance_at


_TEMPLATES = {g: _template(g) for g in TABLE_GAITS}
# the entries that hold the bend pressure, by gait (a stroke below 100 % rewrites them)
_BEND_AT = {g: bytes(k for k in range(_TABLE) if _TEMPLATES[g][0][k] == 1)
            for g in TABLE_GAITS}


def base_table(gait, values_pa):
    """The gait's table of desired pressures with its rest and bend entries filled from
    `values_pa` (rest, bend, Pa) and its stance entries 0: what fill_table copies
    before the stance setpoints (made once per calibration: the table's fill on a
    board's tick then writes only the stance entries)."""
    src = _TEMPLATES[gait][0]
    base = int_array(_TABLE)
    for k in range(_TABLE):
        s = src[k]
        base[k] = values_pa[s] if s < 2 else 0
    return base


def fill_table(gait, values_pa, modes, desired_pa, base=None):
    """Fill `modes` and `desired_pa` from the gait's template and `values_pa` (an int
    array: rest, bend, then the four stance setpoints, Pa); `base`, if given, is
    base_table(gait, values_pa). Integers only."""
    src, tmodes, stance_at = _TEMPLATES[gait]
    if base is None:
        for k in range(_TABLE):
            desired_pa[k] = values_pa[src[k]]
    else:
        desired_pa[:] = base                  # (the rest and bend entries: one copy)
    modes[:] = tmodes
    rest = values_pa[0]
    for k in stance_at:
        v = values_pa[src[k]]
        desired_pa[k] = v
        if tmodes[k] == PRESSURIZE and v <= rest:
            modes[k] = DEPRESSURIZE


def stroke_table(gait, stroke_pct, values_pa, modes, desired_pa):
    """A filled table's bending entries at `stroke_pct` percent of the bend pressure
    (values_pa[1]); 100 leaves them as they are. Integers only (command time)."""
    if stroke_pct == 100:
        return
    v = (values_pa[1] * stroke_pct + 50) // 100
    m = PRESSURIZE if v > values_pa[0] else DEPRESSURIZE
    for k in _BEND_AT[gait]:
        desired_pa[k] = v
        modes[k] = m


def _stance_pa(cal, height_mm, roll_rad, tripod, values_pa):
    (_, p_right), (_, p_left) = stance_pressures_kpa(cal, height_mm, roll_rad, tripod)
    j = 2 if tripod == "A" else 4
    values_pa[j] = int(round(p_right * 1000))
    values_pa[j + 1] = int(round(p_left * 1000))


def build_table(cal, gait, height_mm, roll_rad, modes, desired_pa):
    """Fill `modes` (bytearray) and `desired_pa` (int array), 4 segments x 8 channels.

    Raises UnreachableError (from the models) or ValueError for an unknown gait
    before writing anything: four inverses in closed form, then the gait's template.
    """
    if gait not in TABLE_GAITS:
        raise ValueError("gait %r has no table" % (gait,))
    values = int_array(6)
    values[0] = int(round(cal.rest_kpa * 1000))
    values[1] = int(round(cal.bend_kpa * 1000))
    _stance_pa(cal, height_mm, roll_rad, "A", values)
    _stance_pa(cal, height_mm, roll_rad, "B", values)
    fill_table(gait, values, modes, desired_pa)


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
        self.stroke_pct = self.next_stroke_pct = 100
        self.pending = 0
        # a gait being solved (begin(), solve()): 0 none, else the part to solve next
        self.solving = 0
        self._req_gait = IDLE
        self._req_height_mm = self._req_roll_rad = 0.0
        self._req_stroke = 100
        self._values = int_array(6)          # rest, bend, the four stance setpoints (Pa)
        self._values[0] = int(round(cal.rest_kpa * 1000))
        self._values[1] = int(round(cal.bend_kpa * 1000))
        self._base = {g: base_table(g, self._values) for g in TABLE_GAITS}
        self.half_start_us = 0
        self.half = 0
        self.segment = -1
        self.cycles = 0

    def prepare(self, gait, height_mm, roll_rad, stroke_pct=100):
        """Build the next table (command time). Raises on an unreachable pose."""
        self.begin(gait, height_mm, roll_rad, stroke_pct)
        while not self.solve():
            pass

    def begin(self, gait, height_mm, roll_rad, stroke_pct=100):
        """Start solving a table gait's poses (command time), in place of any solving
        begun before; solve() does it a part a call. stroke_pct: its bending parts'
        pressure, percent of the calibration's bend pressure (1-100)."""
        if gait not in TABLE_GAITS:
            raise ValueError("gait %r has no table" % (gait,))
        if not 1 <= stroke_pct <= 100:
            raise ValueError("stroke %r%% is not in 1-100 %%" % (stroke_pct,))
        self._req_gait = gait
        self._req_stroke = stroke_pct
        self._req_height_mm = height_mm
        self._req_roll_rad = roll_rad
        self.solving = 1

    def solve(self):
        """One part of the solving begun by begin(): an inverse a call (tripod A's right
        and left side, then B's), the last one with the table from the gait's template
        (pending: it starts at the next half-phase boundary, or at start()), then a
        call that does nothing, so that a board's gait starts in a tick of its own. 1
        after that one, else 0. An unreachable pose raises UnreachableError and ends the
        solving with nothing changed."""
        s = self.solving
        if not s:
            raise ValueError("no gait is being solved")
        if s == 5:
            self.solving = 0
            return 1
        h = self._req_height_mm
        r = self._req_roll_rad
        try:
            _, kpa = stance_side_kpa(self.cal, h, r, "A" if s <= 2 else "B", (s - 1) & 1)
        except Exception:
            self.solving = 0
            raise
        values = self._values
        values[1 + s] = int(round(kpa * 1000))
        if s < 4:
            self.solving = s + 1
            return 0
        self.solving = 5
        gait = self._req_gait
        fill_table(gait, values, self.next_modes, self.next_desired_pa, self._base[gait])
        stroke_table(gait, self._req_stroke, values, self.next_modes, self.next_desired_pa)
        self.next_gait = gait
        self.next_stroke_pct = self._req_stroke
        self.next_height_dmm = int(h * 10 + 0.5)
        self.next_roll_mrad = int(r * 1000 + (0.5 if r >= 0 else -0.5))
        self.pending = 1
        return 0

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
        self.solving = 0
        self.segment = -1
        self.height_dmm = self.roll_mrad = 0

    def _swap(self):
        self.modes, self.next_modes = self.next_modes, self.modes
        self.desired_pa, self.next_desired_pa = self.next_desired_pa, self.desired_pa
        self.gait = self.next_gait
        self.height_dmm, self.roll_mrad = self.next_height_dmm, self.next_roll_mrad
        self.stroke_pct = self.next_stroke_pct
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
        ctrl.batch = 1                # (the actuator buffers once, at the segment's end)
        try:
            for i in range(ctrl.n):
                if fault[i] != FAULT_NONE:
                    continue
                m = modes[base + i]
                d = desired[base + i]
                if m == AUTO:
                    m = PRESSURIZE if real_pa[i] < d else DEPRESSURIZE
                ctrl.command(i, m, d)
        finally:
            ctrl.end_batch()
