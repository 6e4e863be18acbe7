"""A healthy robot whose chambers share a pump latches no fault: several channels told
to fill at once on one pressure pump (each gets its share of it, the fill bound's
rise is the pump's alone), and a VENT of two two-leg chambers on one vacuum pump
(slower than the vent's time limit from its start); and a vent that really does not
empty still fails within follow_s (tools/redteam/attacks7.py four_fill_sweep,
stand_vent_sweep print the figures)."""
from hypothesis import given, settings, strategies as st

from sorx import gaits, protocol as P
from sorx.pressure_control import DEPRESSURIZE
from sorx.safety import FAULT_SENSOR
from sorx.sim2d import faults as F


@settings(max_examples=3, deadline=None, derandomize=True)
@given(case=st.sampled_from([("5678", 33.0, "none", 0), ("5678", 33.0, "rest", 1),
                             ("567", 33.0, "none", 0), ("5678", 25.0, "none", 3),
                             ("12345678", 33.0, "none", 2)]))
def test_channels_told_to_fill_at_once_on_one_pump_latch_no_fault(case):
    """ch5-8 on pump 2 told 33 kPa at once (teleop): 15 of 15 runs latched SENSOR at
    the fill's shut, the reading lagging the bound's unshared rise (ch5-7: 10 of 15;
    25 kPa: 9 of 15); each chamber stays at or below its command + 2 kPa."""
    chans, kpa, pre, seed = case
    b = F.Bench(seed=seed)
    chans = [int(c) for c in chans]
    if pre == "rest":
        for ch in chans:
            b.channel(ch, -15, mode=DEPRESSURIZE)
        b.run(3.0)
    b.run(0.5)
    for ch in chans:
        b.channel(ch, kpa)
    b.run(4.0)
    assert not any(b.tw.core.safety.fault), list(b.tw.core.safety.fault)
    assert max(b.peak_kpa) <= 36.0, b.peak_kpa


@settings(max_examples=3, deadline=None, derandomize=True)
@given(case=st.sampled_from([(142, 0, 2.0, "vent"), (140, 1, 2.0, "hello"),
                             (142, 1, 4.0, "lost"), (138, 0, 2.0, "vent")]))
def test_a_vent_after_standing_tall_latches_no_fault(case):
    """STAND at 138-142 mm, then VENT (or a new host's HELLO, or the link lost): ch1 and
    ch3 (two legs each, about 29.5 kPa, one vacuum pump) take 2.75-3.7 s to atmosphere,
    past the vent's 3 s from its start: a false SENSOR (13 of 108 in the sweep)."""
    height, seed, secs, how = case
    b = F.Bench(seed=seed)
    b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=height)
    b.run(secs)
    if how == "hello":
        b.session = b._open_session()
    elif how == "lost":
        b.every = 0
    else:
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(4.5)
    assert not any(b.tw.core.safety.fault), list(b.tw.core.safety.fault)
    assert all(-2.0 <= b.true_kpa(i) <= 2.0 for i in (0, 2)), b.plant.pressure_kpa


def test_a_vent_that_does_not_empty_fails_within_follow_s():
    """ch1's vacuum valve stuck shut, or its sensor frozen, from a 142 mm stand: the
    vent's follow check latches SENSOR 0.51-0.66 s after the VENT (0.51 before its
    time ran from the last follow step; a vacuum path that opens as a fill closes
    counts from its highest early reading, which the noise may move one follow step
    from: at most one follow_s more)."""
    for kind in ("valve_shut", "freeze"):
        b = F.Bench()
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=142)
        b.run(2.0)
        if kind == "valve_shut":
            b.plant.stick_valve(b.plant.valve_out[0], 0)
        else:
            b.inject("freeze", 1)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(1.0)
        assert b.tw.core.safety.fault[0] == FAULT_SENSOR, kind
