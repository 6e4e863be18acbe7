"""check_readings calls a distrusted channel's floor bound tick (Safety._floor_step)
only where it may do something: not for a floor that ran out (fl_shut 2), nor for an
open floor (fl_shut 0) whose vacuum path is closed, with no relief and a reading that
is not standing (the board's distrusted channels at rest, each a call a tick
otherwise; a shut floor is called: below atmosphere its lowest creeps up with the
leak). On every combination of a channel's states and readings
about those edges, where that skip holds, a call leaves the safety and the controller
alike in every buffer and flag (a call touches its own channel's state alone, so the
skip of one is the skip of each)."""
import itertools

from fake_hal import FakeHAL
from sorx import calibration
from sorx.core import Core
from sorx.safety import FAULT_SENSOR, INVALID_PA
from sorx.ticks import ManualClock

CAL = calibration.load()


def _core():
    hal = FakeHAL()
    hal.age_ticks = bytearray((1, 2, 3, 4, 1, 2, 3, 4))
    clock = ManualClock()
    return Core(hal, clock, CAL, None, 0), clock


def _state(obj):
    return {k: (bytes(v) if isinstance(v, bytearray) else list(v)
                if isinstance(v, list) or hasattr(v, "typecode") else v)
            for k, v in vars(obj).items()
            if isinstance(v, (int, bytearray, list)) or hasattr(v, "typecode")}


def _skipped(s, i, v):
    # check_readings' test, as it reads it
    k = s.fl_shut[i]
    if k == 2:
        return True
    return not k and not s.ctrl.open_out[i] and not s.relief[i] and s.still[i] != 2


SHUT = (0, 1, 2)
OPEN_OUT = (0, 1)
RELIEF = (0, 1)
FLOOR = (-5000, -41000)
AT = (-2000, 0, 3000, "high", "top")
STILL = (0, 1, 2)
V = ("at", "at-1", "at+1", "at+f/2", "at+f", "at+2f", "limit", "invalid", "low")


def _set(core, i, shut, open_out, relief, floor, at, still, v):
    s = core.safety
    ctrl = core.ctrl
    f = s.step_pa
    s.fault[i] = FAULT_SENSOR
    s.fl_pa[i] = floor
    s.fl_shut[i] = shut
    # ("high": where a step above it the fastest fill over lead_s may reach the limit,
    # or not, by channel; "top": a step above it is the limit)
    a = {"high": ctrl.limit_pa[i] - 2 * f - s.fill_pa_ms[i] * (s.lead_us // 1000) - 50 * i,
         "top": ctrl.limit_pa[i] - f - 1}.get(at, at)
    s.fl_at[i] = a
    ctrl.open_out[i] = open_out
    ctrl.mode[i] = 2 if open_out else 0
    s.relief[i] = relief
    s.relief_low[i] = a - f
    s.still[i] = still
    s.still_pa[i] = a - 3 * f
    s.any_fl = 1
    return {"at": a, "at-1": a - 1, "at+1": a + 1, "at+f/2": a + f // 2, "at+f": a + f,
            "at+2f": a + 2 * f + 1, "limit": ctrl.limit_pa[i] - 100, "invalid": INVALID_PA,
            "low": s.plausible_lo_pa - 1}[v]


def test_a_skipped_floor_step_does_nothing():
    core, _ = _core()
    s = core.safety
    n = 0
    for i in (0, 4, 7):                  # (the two pumps' fill rates)
        for shut, oo, rl, fl, at, sl, vk in itertools.product(SHUT, OPEN_OUT, RELIEF,
                                                              FLOOR, AT, STILL, V):
            v = _set(core, i, shut, oo, rl, fl, at, sl, vk)
            if not _skipped(s, i, v):
                continue
            n += 1
            before = (_state(s), _state(core.ctrl))
            s._floor_step(i, v, 10000)
            assert (_state(s), _state(core.ctrl)) == before, (i, shut, oo, rl, fl, at, sl,
                                                             vk)
    assert n > 100
