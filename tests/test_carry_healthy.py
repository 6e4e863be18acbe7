"""The bound's carry (sorx.safety's fc_pa) on a healthy robot: what a healthy held
chamber's bound stands above its reading (its leak waiting a follow step, the
reading's noise at a top-up's opening) is no new gap, so its top-ups do not ratchet
the carry up (cq_pa). On the carry that did, the extension test's other side (ch3
held at 30 kPa while ch7 steps through its range) topped up ever lower and latched a
false SENSOR once its carry passed 9 kPa; ch7 stopped short of 33 kPa."""
from sorx.pressure_control import PRESSURIZE
from sorx.sim2d import faults as F


def test_a_healthy_chamber_held_through_its_top_ups_keeps_its_command():
    """ch3 told 30 kPa and held 100 s (about ten top-ups): each top-up brings the
    chamber back to its command (TRUE pressure within 0.5 kPa of it), no fault. On
    the ratcheting carry they fell to 28.6 kPa true and went on falling."""
    b = F.Bench()
    ch, i = 3, 2
    b.channel(ch, 30.0, PRESSURIZE)
    c = b.tw.core.ctrl
    peaks = []
    top = 0.0
    was = 0
    for _ in range(10000):
        b.run(0.01)
        o = c.valves[c.valve_in[i]]
        if o and not was:
            peaks.append(top)           # the last top-up's (or the first fill's) peak
            top = 0.0
        top = max(top, b.true_kpa(i))
        was = o
    peaks.append(top)
    assert len(peaks) >= 8, peaks       # (peaks[0]: before the first fill)
    assert min(peaks[1:]) >= 29.5, peaks
    assert list(b.tw.core.safety.fault) == [0] * 8
    assert max(b.peak_kpa) <= b.limit_kpa[i] + 2.0, b.peak_kpa
