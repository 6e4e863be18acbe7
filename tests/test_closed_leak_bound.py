"""A healthy chamber left closed while it leaks (every chamber does: the twin's tau is
60 s), then vented by a walk or a VENT and filled again, latches no fault: its fill
bound, which waits while the channel is not about to fill, falls with the leak as the
vent opens instead of handing the vent (and the next fill) its unleaked height as air
it could not see (tools/redteam/attacks9.py leak_then and leak_then_sweep print the
figures)."""
import pytest

from sorx import gaits, protocol as P
from sorx.sim2d import faults as F


@pytest.mark.parametrize("ch, wait_s, then", [(4, 25.0, "walk"), (5, 30.0, "vent")])
def test_a_chamber_that_leaked_closed_is_vented_and_filled_without_a_fault(ch, wait_s, then):
    """ch told 30 kPa for 3 s, then IDLE for wait_s (30 -> 19 / 17 kPa true, its bound
    waiting at 29.6 / 29.2), then a walk (its first vent) or a VENT and 30 kPa again:
    the vent's carry was the bound's 10.8 kPa above the reading, the fill after it
    carried that past 9 kPa and latched SENSOR at its shut (24.1 / 20.9 kPa true)."""
    b = F.Bench()
    b.channel(ch, 30.0)
    b.run(3.0)
    b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    b.run(0.5 + wait_s)
    assert b.true_kpa(ch - 1) < 21.0               # (it leaked)
    if then == "walk":
        b.walk()
        b.run(4.0)
    else:
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(3.0)
        b.channel(ch, 30.0)
        b.run(2.0)
        assert b.true_kpa(ch - 1) > 25.0, b.true_kpa(ch - 1)   # the fill ran
    assert not any(b.tw.core.safety.fault), list(b.tw.core.safety.fault)
    assert max(b.peak_kpa) <= 36.0, b.peak_kpa
