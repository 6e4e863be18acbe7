"""A chamber that a pump the board does not run is filling (its pin low, a MOSFET
failed short, behind a fill valve stuck open) stays at or below its limit + 2 kPa on
the twin running the board's own Firmware, judged by the twin's TRUE pressure (issue
21; tools/redteam/attacks6.py relief_ratchet, relief_then, boot_ghost print the
figures)."""
from hypothesis import given, settings, strategies as st

from sorx import gaits, protocol as P
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def _ghost(b, ch):
    """ch's pressure pump runs whatever its pin says and ch's fill valve sticks open."""
    pump = b.plant.pump_in[ch - 1]

    def f(valves, pumps):
        pumps[pump] = 1
        return valves, pumps
    F.wrap_cmd(b, f)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()


@settings(max_examples=3, deadline=None, derandomize=True)
@given(at_s=st.sampled_from([5.2, 5.3, 5.5]))
def test_an_over_limit_vent_takes_its_vacuum_pump_from_the_gaits_end(at_s):
    """ch6's ghost fill as the walk pressurizes it: the over-limit vent opens its vacuum
    path while the gait's end vents ch5/ch7/ch8 on the same vacuum pump; sharing it
    for the 0.2 s before the relief took it cost 39.2 kPa true (at 5.2 s)."""
    b = F.Bench()
    b.walk()
    b.run(at_s)
    _ghost(b, 6)
    b.run(4.0)
    assert b.peak_kpa[5] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[5]


@settings(max_examples=3, deadline=None, derandomize=True)
@given(ch_flows=st.sampled_from([(8, 35.0, 100.0), (8, 25.0, 80.0), (6, 30.0, 80.0)]))
def test_a_relief_that_falls_slowly_keeps_its_vacuum_path(ch_flows):
    """A weaker vacuum pump, or a stronger pump the board does not run, walking: the
    relief's reading falls slower than two follow steps in 0.3 s (or sits over the
    limit with the path open, ch8 at 25 l/min: 37.5 kPa is the physics); a pause that
    closed the path on a reading that moved ratcheted the chamber up (43.3 and 48.1 kPa
    true). Only a reading that stands still pauses (tests/test_twin.py: a stuck one)."""
    ch, vacuum, pump = ch_flows
    b = F.Bench(params={"vacuum_flow": vacuum, "pump_flow": pump})
    b.walk()
    b.run(2.0)
    _ghost(b, ch)
    b.run(5.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
