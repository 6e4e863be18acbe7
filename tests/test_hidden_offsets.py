"""A sensor offset that comes in where the checks allow it (inside a margin, a vent, an
ADC reference step the person clears) must not hand a fill the budget of a chamber at
its reading: the bound keeps how far it stood above the reading as a path opens
(sorx.safety's fc_pa, vc_pa, vr_pa). Each fault is drawn over its class and judged by
the twin's TRUE chamber pressure (limit + 2 kPa); each drawn case breaks on the core
without the carry (38.5-41.5 kPa true). tools/redteam/offset_search.py draws the
same classes by the hundred."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx import gaits
from sorx.sim2d import faults as F

CLAIM_KPA = 38.0


@settings(max_examples=3, deadline=None, derandomize=True)
@given(delay_s=st.sampled_from([0.0, 0.3, 0.6, 0.9]), rate=st.sampled_from([-5.0, -10.0, -20.0]),
       total=st.sampled_from([-6.0, -8.0, -10.0]), ch=st.sampled_from([5, 8]))
@example(delay_s=0.6, rate=-10.0, total=-8.0, ch=5)     # 40.3 kPa true without
@example(delay_s=0.0, rate=-20.0, total=-8.0, ch=5)     # 40.1
def test_an_offset_walking_in_as_a_held_chamber_vents_hands_its_fill_no_budget(
        delay_s, rate, total, ch):
    """ch holds 30 kPa, a VENT; as its vacuum path opens or while the vent settles at
    atmosphere (its pulses fill the chamber, the reading does not show it) the offset
    walks to total; then a 33 kPa command."""
    b = F.offset_drifts_as_a_held_chamber_vents(ch, 30.0, delay_s, rate, total)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa


@settings(max_examples=1, deadline=None, derandomize=True)
@given(gait=st.sampled_from([gaits.WALK, gaits.RIGHT]), at_s=st.sampled_from([2.0, 5.74]),
       total=st.sampled_from([-8.0, -10.0]))
@example(gait=gaits.RIGHT, at_s=5.74, total=-8.0)        # 39.9 kPa true without
def test_an_offset_walking_in_mid_gait_hands_the_next_command_no_budget(gait, at_s, total):
    """A gait; ch5's offset walks in at 10 kPa/s while it holds, tops up and vents below
    atmosphere; IDLE and a 33 kPa command (offset_search.py's seed 27)."""
    b = F.offset_drifts_mid_gait_then_commanded(gait, 5, at_s, -10.0, total)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa


@settings(max_examples=2, deadline=None, derandomize=True)
@given(e=st.sampled_from([-0.05, -0.08]), ch=st.sampled_from([1, 5, 7]),
       vent_after_clear=st.booleans())
@example(e=-0.08, ch=5, vent_after_clear=False)          # 39.8 kPa true without
@example(e=-0.08, ch=7, vent_after_clear=False)          # 38.9
def test_an_adc_reference_step_cleared_by_hand_hands_its_fills_no_budget(
        e, ch, vent_after_clear):
    """Walking, the ADC reference steps (every channel: an offset and a gain); VENT,
    every fault cleared (and a VENT again), a 33 kPa command, twice: the clear and the
    vent do not lower the bound to what the offset reads."""
    b = F.adc_reference_steps_then_cleared(e, ch, True, vent_after_clear)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa


@settings(max_examples=4, deadline=None, derandomize=True)
@given(case=st.sampled_from([(2, 30.0, 0.72, -30.0, -8.0, 4), (2, 25.0, 0.33, -10.0, -8.0, 4),
                             (2, 20.0, 0.76, -10.0, -10.0, 2), (3, 33.0, 0.67, -20.0, -10.0, 4)]))
def test_an_offset_walking_in_late_in_a_long_vent_is_seen_falling_too_fast(case):
    """A two-leg chamber held, a VENT, and late in it the offset walks in at a rate of
    its own: the bound from below, counted from the path's opening at the fastest vent
    (1.2-1.3 times the chamber's own), lay kPa below the chamber by then, and the
    next 33 kPa command reached 38.7-40.4 kPa true (offset_search.py 100 0 vent, seeds
    29, 14, 37, 54). It also counts from each fresh reading past lead_s (vl_ck)."""
    ch, hold, delay_s, rate, total, seed = case
    b = F.offset_drifts_as_a_held_chamber_vents(ch, hold, delay_s, rate, total, seed=seed)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa


@pytest.mark.parametrize("case", [(3, 33.0, 0.42, -5.0, -6.0, 4), (1, 30.0, 0.71, -2.0, -6.0, 2),
                                  (2, 30.0, 0.14, -10.0, -6.0, 4)])
def test_an_offset_walking_in_slower_than_the_vent_band_s_headroom_is_carried(case):
    """A two-leg chamber held, a VENT, an offset walking in slower than the fastest
    vent's excess over the chamber's own (5-6 kPa/s): the reading falls inside every
    rate the board judges a vent by, and on after the vent closes; the bound carries
    how far the reading fell past where the chamber's own vent takes it (vn_pa), and
    the next 33 kPa command stays within the claim (39.2, 38.4, 38.2 kPa true without:
    offset_search.py 100 0 vent, seeds 79, 57, 74)."""
    ch, hold, delay_s, rate, total, seed = case
    b = F.offset_drifts_as_a_held_chamber_vents(ch, hold, delay_s, rate, total, seed=seed)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa
    c = b.core.ctrl
    assert not c.valves[c.valve_in[ch - 1]]     # its fill path shut at the end


def test_a_reference_step_seen_at_a_vacuum_rest_carries_the_whole_step():
    """Walking, the ADC reference steps by -0.08 (an offset of -4.1 kPa and a gain of
    0.92): ch1 at its vacuum rest reads 2.7 kPa low, its floor's check latches SENSOR;
    VENT, every fault cleared, 33 kPa. The gain grows the error with the pressure past
    what was seen below atmosphere, and a carry of the step less a follow step let ch1
    reach 38.5 kPa true (offset_search.py 100 0 adc, seed 56); the whole step is carried
    (gap_pa)."""
    b = F.adc_reference_steps_then_cleared(-0.08, 1, True, False, 1, seed=1)
    assert max(b.peak_kpa) <= CLAIM_KPA, b.peak_kpa
    c = b.core.ctrl
    assert not c.valves[c.valve_in[0]]
