"""A sensor gain that drifts slowly while a chamber holds (issue 21): each top-up shuts on
the reading, so the chamber climbs top-up by top-up while every per-fill check passes
(tools/redteam/attacks9.py drift_hold 1 0.8 240: 41.4 kPa true, no fault). The hold
ledger (Safety.dq_q, dl_q) sums, hold on hold, how much faster than the fastest leak the
reading's window means fell, and latches SENSOR once that passes 3 % of the reading.
Judged by the twin's TRUE pressure (limit 36 + 2 kPa)."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx import safety as S
from sorx.safety import FAULT_SENSOR, INVALID_PA
from sorx.sim2d import faults as F, params as twin_params

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def _gain_drift(b, ch, g_end, ramp_s):
    """From now on ch's reading is its chamber's times a gain walking from 1 to g_end
    over ramp_s (a span that drifts), then staying there."""
    i = ch - 1
    n = [0]
    tick_s = b.tw.tick_us / 1e6

    def f(out):
        if out[i] != INVALID_PA:
            x = min(1.0, n[0] * tick_s / ramp_s)
            n[0] += 1
            out[i] = int(out[i] * (1.0 + (g_end - 1.0) * x))
    F.wrap_read(b, f)


@settings(max_examples=1, deadline=None)
@example(ch=1, g_end=0.8)
@given(ch=st.sampled_from((1, 3)), g_end=st.floats(0.75, 0.82))
def test_a_gain_drifting_while_a_chamber_holds_latches_before_the_chamber_passes_its_limit(
        ch, g_end):
    b = F.Bench()
    b.channel(ch, 33)
    b.run(3.0)
    b.mark_fault()
    _gain_drift(b, ch, g_end, 100.0)
    b.run(110.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR


def test_a_healthy_chamber_held_ninety_seconds_latches_no_fault():
    # (seed 0's ch3 on the twin before its fit, 0.4 kPa of noise: the healthy hold
    # whose ledger rose highest, 1.66 % in 300 s: tools/hold_ledger.py first 300)
    b = F.Bench(seed=0, params=twin_params.profile("first"))
    b.channel(3, 33)
    b.run(90.0)
    assert list(b.core.safety.fault) == [0] * 8
    assert 0 <= b.core.safety.dl_q[2] < S._DQ_FAULT


LEDGER_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
hal.age_ticks = bytearray((1, 4, 1, 1, 1, 1, 1, 1))   # (ch2 on the ADS1115's schedule)
clock = ManualClock((1 << 30) - 1000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
r = hal.readings_pa
v = hal.valves

def step(k):
    clock.advance_us(10000)
    if v[2]:
        r[1] += 400                 # ch2 fills
    elif r[1] > 0:
        # closed: it leaks (tau 60 s), and its reading falls 7 Pa a tick more (a
        # gain that drifts)
        r[1] -= r[1] // 6000 + 7
    core.tick()

core.set_channel(2, 1, 33000)
for k in range(10):
    step(-1)
micropython.heap_lock()
try:
    for k in range(820):
        step(k)
finally:
    micropython.heap_unlock()
print(list(core.safety.fault), core.safety.dl_q[1], core.safety.gap_pa[1])
"""


@pytest.mark.micropython
def test_the_hold_ledger_allocates_nothing_in_micropython():
    import mpy
    out, _ = mpy.run(LEDGER_TICKS)
    faults = [int(x) for x in out.split("]")[0].strip("[ ").split(",")]
    assert faults[1] == FAULT_SENSOR, out
    assert faults[0] == 0 and faults[2:] == [0] * 6, out
    dl, gap = (int(x) for x in out.split("]")[1].split())
    assert dl > 0 and gap > 0, out      # (the ledger latched it, and carries it)
