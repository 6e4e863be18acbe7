"""A reading that stands still (a frozen sensor, an ADC input stuck at a constant) while
the chamber's path is open behind a running pump is not the chamber's: once it stands
longer than the pump's worst fill to the limit takes, the chamber is relieved as one
whose reads are lost (sorx.safety's _still); judged on the twin by the TRUE pressure.
A closed chamber's reading may stand still: it trips nothing.
(tools/redteam/attacks12.py ghost_frozen, person_sweep print the figures.)"""
from hypothesis import example, given, settings, strategies as st

from sorx.safety import FAULT_NONE, FAULT_SENSOR
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def _frozen(ch, kind, hold_kpa, ghost, stuck, fill_kpa, seed=0):
    """ch held at hold_kpa (or at rest), its sensor frozen (or reading a constant),
    maybe a pump running with its pin low behind its stuck fill valve, then a fill."""
    b = F.Bench(seed)
    i = ch - 1
    if hold_kpa:
        b.channel(ch, hold_kpa)
        b.run(3.0)
    else:
        b.run(0.5)
    if kind == "freeze":
        b.hal.freeze(i)
    else:
        b.hal.override_pa[i] = b.core.safety.last_pa[i]
    b.run(0.05)
    b.mark_fault()
    if ghost:
        F.ghost_pump(b, ch, stuck=stuck)
    if fill_kpa:
        b.channel(ch, fill_kpa)
    b.run(6.0)
    return b


@settings(max_examples=5, deadline=None, derandomize=True)
@given(ch=st.sampled_from([5, 1, 7]), kind=st.sampled_from(["freeze", "reads"]),
       hold_kpa=st.sampled_from([0.0, 15.0, 25.0]), up_kpa=st.floats(6.0, 25.0))
@example(5, "freeze", 0.0, 25.0)
@example(5, "freeze", 25.0, 6.0)
def test_a_reading_that_stands_still_through_a_fill_is_relieved(ch, kind, hold_kpa, up_kpa):
    """Its sensor frozen, a pump running with its pin low behind its stuck fill valve,
    then a fill asked above its reading: the reading stands still with the fill path
    open (asked below it, no path opens: see docs/firmware-safety.md). Before: SENSOR
    latched, the channel closed, nothing vented it, the pump took it to its stall (69.0
    kPa true on ch5 from atmosphere, 69.0 from 25 kPa)."""
    b = _frozen(ch, kind, hold_kpa, True, True, min(hold_kpa + up_kpa, b_max(ch)))
    i = ch - 1
    assert b.peak_kpa[i] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[i]
    assert b.true_kpa(i) <= LIMIT_KPA
    assert b.core.safety.fault[i] == FAULT_SENSOR and b.core.safety.relief[i]


def b_max(ch):
    """The calibration's highest command on ch (kPa): a fill asked within it."""
    from sorx import calibration
    return calibration.load().channels[ch - 1].max_kpa - 0.5


def test_a_closed_chamber_whose_reading_stands_still_trips_nothing():
    """Held at 25 kPa, closed, its reading constant from then on (a quiet sensor at a
    hold reads the same): no fault, no relief, no vacuum pulled."""
    b = _frozen(5, "reads", 25.0, False, False, 0.0)
    s = b.core.safety
    assert s.fault[4] == FAULT_NONE and not s.relief[4]
    assert b.true_kpa(4) > 20.0
