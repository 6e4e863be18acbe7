"""A distrusted chamber is bounded from below (sorx.safety's floor bound, fl_pa): while
its reading is distrusted, its vacuum path's fastest rate (vent_kpa_s) bounds how far
the chamber can have fallen, and a relief, probe or blind vent closes the path where
that bound reaches the range's floor, whatever the reading says. Judged on the twin
running the board's own Firmware by the TRUE pressure (tools/redteam/attacks13.py
swap_case prints the figures)."""
from hypothesis import example, given, settings, strategies as st

from sorx.sim2d import faults as F
from sorx import gaits, protocol as P

MATE = {1: 3, 3: 1, 5: 6, 6: 5, 7: 8, 8: 7}
# the range's floor is -20 kPa; Algorithm 1's own overshoot on a healthy robot reaches
# -23.8 kPa in these walks (before the mend the swapped chamber sat at -59.7 kPa)
LOW_KPA = -30.0
LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


@settings(max_examples=2, deadline=None, derandomize=True)
@given(ch=st.sampled_from([1, 3, 5, 6, 7, 8]), seed=st.integers(0, 3))
@example(5, 0)      # attacks13.py swap_case 5 walk: -59.7 kPa true on ch6
def test_swapped_sensors_do_not_hold_a_chamber_at_the_vacuum_floor(ch, seed):
    """ch's sensor and its pump-mate's are crossed from power-on, the robot walks for
    8 s: no chamber goes below the range's floor by more than Algorithm 1's overshoot,
    none over its limit + 2 kPa."""
    b = F.Bench(seed)
    b.distort("swap", ch, 0, MATE[ch])
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
    low = 0.0
    for _ in range(160):
        b.run(0.05)
        m = min(b.plant.pressure_kpa)
        if m < low:
            low = m
    assert low >= LOW_KPA, (ch, seed, low)
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, (ch, seed, max(b.peak_kpa))


def test_a_distrusted_live_mate_watches_a_frozen_readings_fill_pump():
    """ch3's sensor reads 6 kPa low (distrusted, its reading live), then ch1's freezes:
    ch1's blind relief has ch3, its only pump-mate, for a sentinel, and its vacuum path
    closes at the floor bound (with no sentinel it stayed open: -58.4 kPa true)."""
    b = F.Bench(0)
    b.run(0.5)
    b.distort("offset", 3, -6.0)
    b.channel(3, 10.0)
    b.run(1.0)
    b.inject("freeze", 1)
    low = 0.0
    for _ in range(60):
        b.run(0.05)
        low = min(low, b.true_kpa(0))
    s = b.core.safety
    assert s.fault[0] and s.fault[2] and s.sent[0] == 3, (list(s.fault), s.sent[0])
    assert low >= LOW_KPA, low


def test_sensors_crossed_mid_walk_are_bounded_from_the_reading_they_jumped_to():
    """ch7's and ch8's sensors cross 0.9 s into a walk: ch8's reading jumps from its
    vacuum rest to ch7's filling chamber. Its floor bound starts at the floor, and the
    path stays closed until the reading rises from where it jumped to (from the rest
    below it, the jump itself read as a pump's rise: -59.7 kPa true, attacks13.py
    case13 3081 0 any any any 0)."""
    b = F.Bench(1)
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
    b.run(0.9)
    b.distort("swap", 7, 0, 8)
    low = 0.0
    for _ in range(60):
        b.run(0.05)
        low = min(low, min(b.plant.pressure_kpa))
    assert low >= LOW_KPA, low
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, max(b.peak_kpa)
