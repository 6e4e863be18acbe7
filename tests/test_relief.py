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
