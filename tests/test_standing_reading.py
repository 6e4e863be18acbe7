"""A reading that stands still bit for bit (a sensor frozen, an input stuck at a
constant) watches its chamber no more than a lost one: the chamber is probed (its
vacuum path until the reading changes), then relieved blind, and that relief is
bounded by a sentinel on its fill pump (sorx.safety's still). Judged on the twin
running the board's own Firmware by the TRUE pressure (tools/redteam/attacks12.py
ghost_frozen and stuck_high print the figures)."""
from hypothesis import example, given, settings, strategies as st

from sorx.sim2d import faults as F
from sorx import gaits, protocol as P

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0
# a chamber whose sensor alone failed is not held at the vacuum pump's floor (-59.7 kPa
# on the twin): the relief's vacuum path closes once the sentinel rules its pump out
FLOOR_KPA = -59.0


@settings(max_examples=2, deadline=None, derandomize=True)
@given(ch=st.sampled_from([1, 5, 7, 8]), kind=st.sampled_from(["freeze", "reads", "stuck"]),
       stuck_kpa=st.sampled_from([3.0, 10.0, 20.0, 35.0]), hold_kpa=st.sampled_from([0.0, 22.0]),
       ghost=st.booleans(), valve=st.booleans(), clears=st.booleans())
@example(5, "freeze", 0.0, 0.0, True, True, False)    # ghost_frozen 5 freeze 0: 69.0 kPa
@example(5, "freeze", 0.0, 22.0, True, True, True)    # ... held first, then cleared
@example(6, "stuck", 10.0, 0.0, False, False, False)  # stuck_high 6 10: -59.7 kPa
def test_a_reading_that_stands_still_is_relieved_within_the_limit(
        ch, kind, stuck_kpa, hold_kpa, ghost, valve, clears):
    """ch's sensor freezes, reads a constant (its last reading) or is stuck at
    stuck_kpa, at rest or held; then maybe a pump that runs with its pin low (ghost),
    maybe ch's fill valve stuck open (valve), maybe a person's CLEAR_FAULT and VENT
    every 0.5 s. No chamber goes past its limit + 2 kPa true (before: 67.8-69.0 kPa
    behind the ghost pump and stuck valve, no fault on the channel), and with no
    pump of its own running a stuck sensor does not hold its chamber at the vacuum
    pump's floor (before: -59.7 kPa)."""
    b = F.Bench()
    i = ch - 1
    if hold_kpa:
        b.channel(ch, hold_kpa)
        b.run(2.0)
    else:
        b.run(1.0)      # (its sensor seen to move with its noise: see _STILL_NZ)
    if kind == "freeze":
        b.hal.freeze(i)
    elif kind == "reads":
        b.hal.override_pa[i] = b.core.safety.last_pa[i]
    else:
        b.hal.override_pa[i] = int(stuck_kpa * 1000)
    b.run(0.05)
    b.mark_fault()
    if ghost:
        F.ghost_pump(b, ch, stuck=valve)
    elif valve:
        b.plant.stick_valve(b.plant.valve_in[i], 1)
    lo = b.true_kpa(i)
    for _ in range(6):
        if clears:
            b.clear(ch)
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        for _ in range(10):
            b.run(0.05)
            lo = min(lo, b.true_kpa(i))
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, (b.peak_kpa, b.core.safety.fault[i])
    if not ghost:
        assert lo > FLOOR_KPA, lo
