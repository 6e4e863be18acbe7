"""A chamber filled in small steps (issue 21): a sensor that reads low (a static gain,
a span that does not match) lags the slowest fill by a few kPa a fill, less than the
window's two follow steps in any one short fill; the window carries what is left of
its lead from fill to fill (Safety.win_c) until a vacuum path takes the reading back
to atmosphere, so a staircase of 3-5 kPa commands is judged as one fill. Judged by the
twin's TRUE pressure (limit 36 + 2 kPa); a healthy sensor up the same staircase latches
nothing. tools/redteam/attacks10.py staircase_sweep prints the sweep."""
from hypothesis import example, given, settings, strategies as st

from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0
TOP_KPA = 33.0


def _staircase(ch, gain, step_kpa, hold_s):
    """ch's sensor reads gain x its chamber from the start; ch told step_kpa, 2 x
    step_kpa, ... up to TOP_KPA, hold_s apart (stops early once a fault is latched)."""
    b = F.Bench()
    b.mark_fault()
    if gain != 1.0:
        b.distort("gain", ch, gain)
    k = 0.0
    while k < TOP_KPA:
        k = min(TOP_KPA, k + step_kpa)
        b.channel(ch, k)
        b.run(hold_s)
        if b.core.safety.fault[ch - 1]:
            break
    b.run(1.0)
    return b


@settings(max_examples=3, deadline=None)
@example(ch=1, gain=0.75, step_kpa=5.0)
@given(ch=st.sampled_from((1, 3, 7)), gain=st.floats(0.7, 0.8),
       step_kpa=st.sampled_from((3.0, 4.0, 5.0)))
def test_a_low_reading_told_up_in_small_steps_never_takes_its_chamber_past_the_limit(
        ch, gain, step_kpa):
    b = _staircase(ch, gain, step_kpa, 1.5)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]


@settings(max_examples=2, deadline=None)
@example(ch=7, step_kpa=3.0)
@given(ch=st.sampled_from((1, 3, 5, 7)), step_kpa=st.sampled_from((2.0, 3.0, 4.0, 5.0)))
def test_a_healthy_chamber_told_up_in_small_steps_latches_nothing(ch, step_kpa):
    b = _staircase(ch, 1.0, step_kpa, 1.0)
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA, b.peak_kpa[ch - 1]


def test_a_noisy_healthy_chamber_told_up_in_2_kpa_steps_from_vacuum_latches_nothing():
    """Profile first (0.4 kPa of sensor noise): each low step's hold adds its windows'
    noise to the hold ledger (Safety.dl_q) as a share of a small mean; taken of 25 kPa
    below it, 26 steps from -20 kPa stay clear of its 3 % (red team 11: SENSOR at 16.5
    kPa true when the share was the mean's)."""
    from sorx.pressure_control import DEPRESSURIZE
    from sorx.sim2d import params as twin_params
    b = F.Bench(seed=0, params=twin_params.profile("first"))
    b.channel(5, -20.0, mode=DEPRESSURIZE)
    b.run(2.5)
    k = -20.0
    while k < TOP_KPA:
        k = min(TOP_KPA, k + 2.0)
        b.channel(5, k)
        b.run(1.5)
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert b.peak_kpa[4] <= LIMIT_KPA, b.peak_kpa[4]
