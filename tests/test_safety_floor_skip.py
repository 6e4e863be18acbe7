"""check_readings calls a distrusted channel's floor bound tick (Safety._floor_step)
only where it may do something: not for a floor that ran out (fl_shut 2), nor for one
whose vacuum path is closed, with no relief, the floor open (fl_shut 0) or shut with
the reading where it shut (the board's distrusted channels at rest, each a call a
tick otherwise). On drawn states of a channel, where that skip holds, a call leaves
the safety and the controller alike in every buffer and flag (a call touches its own
channel's state alone, so the skip of one is the skip of each)."""
from hypothesis import given, settings, strategies as st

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
    return k == 2 or (not s.ctrl.open_out[i] and not s.relief[i]
                      and (not k or v == s.fl_at[i]))


channel = st.fixed_dictionaries({
    "shut": st.sampled_from((0, 0, 1, 1, 2)),
    "open_out": st.sampled_from((0, 0, 0, 1)),
    "relief": st.sampled_from((0, 0, 0, 1)),
    "fl": st.sampled_from((-5000, -20000, -39000, -41000)),
    "at": st.sampled_from((-2000, 0, 3000)),
    "v": st.sampled_from(("at", "at", "at-1", "at+1", "at+f", "limit", "invalid", "low")),
})


def _setup(core, chans):
    s = core.safety
    ctrl = core.ctrl
    f = s.step_pa
    vs = []
    for i, c in enumerate(chans):
        s.fault[i] = FAULT_SENSOR
        s.fl_pa[i] = c["fl"]
        s.fl_shut[i] = c["shut"]
        s.fl_at[i] = c["at"]
        ctrl.open_out[i] = c["open_out"]
        if c["open_out"]:
            ctrl.mode[i] = 2
        s.relief[i] = c["relief"]
        s.relief_low[i] = c["at"] - f
        a = c["at"]
        v = {"at": a, "at-1": a - 1, "at+1": a + 1, "at+f": a + 2 * f + 1,
             "limit": ctrl.limit_pa[i] - 100, "invalid": INVALID_PA,
             "low": s.plausible_lo_pa - 1}[c["v"]]
        vs.append(v)
    s.any_fl = 1
    return vs


@settings(max_examples=25, deadline=None)
@given(st.lists(channel, min_size=8, max_size=8))
def test_a_skipped_floor_step_does_nothing(chans):
    core, _ = _core()
    s = core.safety
    vs = _setup(core, chans)
    for i in range(8):
        if not _skipped(s, i, vs[i]):
            continue
        before = (_state(s), _state(core.ctrl))
        s._floor_step(i, vs[i], 10000)
        assert (_state(s), _state(core.ctrl)) == before, (i, chans[i], vs[i])
