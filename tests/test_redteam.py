"""Faults a red team found past the pressure safety (tools/redteam/attacks.py), on the twin
running the board's own Firmware, judged by the TRUE chamber pressure."""
import pytest

from sorx.pressure_control import OFF
from sorx.safety import FAULT_SENSOR
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


@pytest.mark.parametrize("hold_kpa,wait_s", [(30, 25), (33, 32)])
def test_a_sensor_dropped_to_zero_beside_a_closed_chamber_gains_no_budget_by_waiting(
        hold_kpa, wait_s):
    """ch5 filled and closed (OFF: it holds its air), its sensor drops to 0, and the
    chamber waits; then a 33 kPa command. The bound may fall only as fast as the
    chamber leaks: falling 1 kPa/s (the twin's chamber at 30 kPa loses 0.5), it reached
    the reading and the fill got an empty chamber's budget (39.5 and 40.7 kPa true)."""
    b = F.Bench()
    b.channel(5, hold_kpa)
    b.run(2.0)
    b.channel(5, 0, mode=OFF)
    b.run(0.2)
    b.hal.override_pa[4] = 0
    b.run(wait_s)
    b.channel(5, 33)
    b.run(1.5)
    assert b.core.safety.fault[4] == FAULT_SENSOR
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


def test_a_leaking_chamber_tops_up_without_a_false_sensor_fault():
    """The slower bound still lets a healthy chamber that leaked refill: ch5 holds
    33 kPa, closed, 30 s (true leak to about 20 kPa), then is told 33 again."""
    b = F.Bench()
    b.channel(5, 33)
    b.run(2.0)
    b.channel(5, 0, mode=OFF)
    b.run(30.0)
    b.channel(5, 33)
    b.run(2.0)
    assert b.core.safety.fault[4] == 0
    assert 30.0 <= b.true_kpa(4) <= LIMIT_KPA + MARGIN_KPA


LEAK_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
clock = ManualClock((1 << 30) - 2000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
core.set_channel(5, 1, 30000)
core.set_channel(6, 0, 0)
r = hal.readings_pa
for k in range(200):
    clock.advance_us(10000)
    if hal.valves[8]:
        r[4] += 800             # as fast as a chamber fills alone on its pump
    if hal.valves[10]:
        r[5] += 800
    core.tick()
core.set_channel(6, 1, 20000)
for k in range(40):
    clock.advance_us(10000)
    if hal.valves[10]:
        r[5] += 800
    core.tick()
core.set_channel(6, 0, 0)
h5 = core.safety.hi_pa[4]
h6 = core.safety.hi_pa[5]
r[4] = 26000                    # ch5 closed, within its band, read well below its bound
r[5] -= 2500                    # ch6 closed (OFF), read 2.5 kPa lower (within its low bound)
micropython.heap_lock()
try:
    for k in range(3000):       # 30 s, across the clock's wrap
        clock.advance_us(10000)
        core.tick()
finally:
    micropython.heap_unlock()
core.set_channel(6, 1, 20000)   # its bound is worked out from 30 s of leak at once
micropython.heap_lock()
try:
    clock.advance_us(10000)
    core.tick()
finally:
    micropython.heap_unlock()
print(h5, core.safety.hi_pa[4], h6, core.safety.hi_pa[5])
"""


@pytest.mark.micropython
def test_the_leak_bound_ticks_allocation_free_in_micropython():
    import mpy
    out, _ = mpy.run(LEAK_TICKS)
    h5, h5_after, h6, h6_after = (int(x) for x in out.split())
    # 30 s of a 60 s leak: the bound falls by at most a third of it, and does fall
    assert h5 * 0.6 <= h5_after < h5, (h5, h5_after)
    assert h6 * 0.6 <= h6_after < h6, (h6, h6_after)


def test_a_sensor_drifting_low_while_holding_does_not_walk_the_chamber_up():
    """ch5 told 33 kPa, its sensor drifting down 1 kPa/s: the bound fell with the
    drift, so every top-up had a full budget (50.8 kPa true in 20 s)."""
    b = F.Bench()
    hal = b.hal
    read = hal.read_pressures_pa
    n = [0]

    def drifting(out):
        read(out)
        n[0] += 1
        out[4] -= n[0] * 10             # 1 kPa/s at 100 Hz

    hal.read_pressures_pa = drifting
    b.channel(5, 33)
    b.run(20.0)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
