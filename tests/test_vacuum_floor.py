"""One sensor fault mid-walk does not take its chamber past the range's floor to the
vacuum pump's (-59.7 kPa on the twin): a reading frozen in a trusted vent, a reading
that freezes and comes back in turn, two sensors crossed across pumps. Judged on the
twin running the board's own Firmware by the TRUE pressure (the red team's cases:
tools/redteam/attacks14.py one freeze 7 0 walk 4.25, one intermittent 5 0.5 walk,
one swap_far 3 0.5 walk). `before`: the case's lowest TRUE kPa by run_s on the rules before."""
import pytest

from sorx.sim2d import faults as F
from sorx import gaits, protocol as P

FLOOR_KPA = -40.0


def _walk_lowest(at_s, run_s, fault):
    b = F.Bench(0)
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
    b.run(at_s)
    fault(b)
    lo = 0.0
    for _ in range(int(round((run_s - at_s) * 100))):
        b.run(0.01)
        lo = min(lo, min(b.plant.pressure_kpa))
    return lo, b


def _intermittent(ch, off, on):
    return lambda b: b.distort("intermittent", ch, off, on)


@pytest.mark.parametrize("at_s,run_s,fault,before", [
    # frozen at -1.7 kPa in tripod A's vent: the trusted vent ran on to -21.8 kPa, then
    # the blind relief (its sentinel taken from a fill's tail) held the path open
    (4.25, 5.6, lambda b: b.inject("freeze", 7), -56.5),
    # frozen at 19 kPa: its sentinel ch1, closed at its -16 kPa rest, leaked up 3 kPa in
    # 11 s, taken for a pump that runs: the path open with no floor bound
    (2.0, 14.5, lambda b: b.inject("freeze", 3), -47.7),
    # held 95 ticks, live 25, in turn: each catch-up dropped the floor bound
    (3.0, 6.2, _intermittent(5, 95, 25), -51.2),
    # held 65 ticks, live 17: closed at -22.4 kPa, its leak up taken for a pump
    (3.0, 12.0, _intermittent(6, 65, 17), -58.9),
    # ch3's and ch7's connectors crossed: the relief proven by ch3's own vent
    (3.0, 4.3, lambda b: b.distort("swap", 3, 0, 7), -55.5),
])
def test_one_sensor_fault_mid_walk_holds_the_range_floor(at_s, run_s, fault, before):
    lo, b = _walk_lowest(at_s, run_s, fault)
    assert lo > FLOOR_KPA, (lo, before, list(b.core.safety.fault))
