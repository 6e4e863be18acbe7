"""A shut chamber's reading that falls with no vacuum path open (issue 21): a closed
chamber leaks far slower than its floor (Safety.sag_pa) follows, so a fill that opens
on a reading 1.5 follow steps below that floor finds a sensor that changed (a gain
that dropped while the chamber held), not the chamber: SENSOR, and the command that
would fill it is refused. Judged by the twin's TRUE pressure (limit 36 + 2 kPa);
tools/redteam/attacks6.py gain_on_hold_sweep prints the sweep (25 of 144 two-leg
cases over 38 kPa without the floor)."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx.safety import FAULT_SENSOR
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


@settings(max_examples=8, deadline=None)
@example(ch=1, hold=25.0, gain=0.82, wait_s=0.5)
@given(ch=st.integers(1, 8), hold=st.sampled_from((20.0, 25.0, 30.0)),
       gain=st.floats(0.75, 0.86), wait_s=st.sampled_from((0.0, 0.5)))
def test_a_gain_that_drops_while_a_chamber_holds_never_hands_the_next_fill_its_budget(
        ch, hold, gain, wait_s):
    b = F.Bench()
    b.channel(ch, hold)
    b.run(3.0)
    b.mark_fault()
    b.distort("gain", ch, gain)
    b.run(wait_s)
    b.channel(ch, 33)
    b.run(3.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    if (1 - gain) * hold > 2.5:          # (1.5 follow steps, and the noise)
        assert b.core.safety.fault[ch - 1] == FAULT_SENSOR


SAG_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
hal.age_ticks = bytearray((1, 2, 3, 4, 1, 2, 3, 4))
clock = ManualClock((1 << 30) - 1000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
r = hal.readings_pa
v = hal.valves

def step(k):
    n = 6 if k % 10 == 9 else 1     # a slow tick (60 ms) every 10th
    clock.advance_us(10000 * n)
    if v[0]:
        r[0] += 400 * n             # ch1 fills
    if v[8]:
        r[4] += 800 * n             # ch5 fills ...
    if v[9]:
        r[4] -= 450 * n             # ... and vents (45 kPa/s: within vent_kpa_s above 0)
    if k == 150:
        r[0] = r[0] * 82 // 100     # ch1's gain drops while it holds
    if k == 100:
        core.set_channel(5, 2, 5000)
    core.tick()

core.set_channel(1, 1, 25000)
core.set_channel(5, 1, 30000)
for k in range(10):
    step(-1)
micropython.heap_lock()
try:
    for k in range(300):
        step(k)
finally:
    micropython.heap_unlock()
print(list(core.safety.fault), core.trips, core.safety.dts_k)
"""


@pytest.mark.micropython
def test_the_shut_floor_and_slow_ticks_allocate_nothing_in_micropython():
    import mpy
    out, _ = mpy.run(SAG_TICKS)
    faults = [int(x) for x in out.split("]")[0].strip("[ ").split(",")]
    assert faults[0] == FAULT_SENSOR, out
    assert faults[4] == 0, out              # (ch5 filled and vented across slow ticks)
