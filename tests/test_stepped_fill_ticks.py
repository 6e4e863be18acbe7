"""Stepped fills on slow ticks (issue 21): a sensor that reads low (a static gain) on a
chamber told up in 3-5 kPa steps while every board tick lasts 20-40 ms (the emulated
Pico's patterns: a HAL call that blocks, the plant running through it). Each fill lasts
3-4 ticks, of which the slowest-rise window judges one or none; the fill ledger
(Safety.fl_l) judges each fill whole, from its opening reading to the next fill's,
against the slowest fill over the time its path was open less half the valves' delay
(sensor_check.valve_s; the reading as the fill runs, less all of it). Judged by the twin's TRUE pressure (limit 36 + 2 kPa); a healthy
sensor up the same staircase on the same ticks latches nothing.
tools/redteam/stairs_ticks.py prints the sweep."""
from hypothesis import example, given, settings, strategies as st

from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0
TOP_KPA = 33.0
# every tick hangs this many 10 ms periods more, tick by tick (tools/redteam/attacks6.py
# PICO_PATTERNS: 20/40, 40/20, 30,30,40 ms)
PATTERNS = ((1, 3), (3, 1), (2, 2, 3))


def _staircase(ch, gain, step_kpa, extra):
    """ch's sensor reads gain x its chamber; ch told step_kpa, 2 x step_kpa, ... up to
    TOP_KPA, 150 ticks apart, on ticks `extra` (stops once a fault is latched)."""
    b = F.Bench()
    b.slow_ticks(extra)
    if gain != 1.0:
        b.distort("gain", ch, gain)
    k = 0.0
    while k < TOP_KPA:
        k = min(TOP_KPA, k + step_kpa)
        b.channel(ch, k)
        b.run(1.5)
        if b.core.safety.fault[ch - 1]:
            break
    b.run(0.5)
    return b


@settings(max_examples=1, deadline=None)
@example(ch=5, gain=0.75, step_kpa=3.0, extra=(1, 3))
@given(ch=st.sampled_from((1, 3, 5, 7)), gain=st.floats(0.7, 0.77),
       step_kpa=st.sampled_from((3.0, 4.0, 5.0)), extra=st.sampled_from(PATTERNS))
def test_a_low_reading_told_up_in_small_steps_on_slow_ticks_never_takes_its_chamber_past_the_limit(
        ch, gain, step_kpa, extra):
    b = _staircase(ch, gain, step_kpa, extra)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]


def test_a_healthy_chamber_told_up_in_small_steps_on_slow_ticks_latches_nothing():
    """(tools/redteam/stairs_ticks.py 1357 1.0 2,3,5: 60 such runs, none faulted)"""
    b = _staircase(3, 1.0, 3.0, (1, 3))
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert b.peak_kpa[2] <= LIMIT_KPA, b.peak_kpa[2]


def test_a_gain_of_0_85_told_up_in_3_kpa_steps_on_slow_ticks_never_takes_its_chamber_past_the_limit():
    """The ledger asks half of each fill's first valve_s from one opening to the next
    (Safety._fl_open; tools/redteam/stairs_ticks.py 13 0.85 3: 7 of 10 over 38 kPa
    true without it, worst 39.9: ch1 on 30,30,40 ms ticks, ch3 on 40/20)"""
    for ch, extra in ((1, (2, 2, 3)), (3, (3, 1))):
        b = _staircase(ch, 0.85, 3.0, extra)
        assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, (ch, extra, b.peak_kpa[ch - 1])
