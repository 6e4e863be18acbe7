"""The bound's carry (sorx.safety's fc_pa) on a healthy robot: what a healthy held
chamber's bound stands above its reading (its leak waiting a follow step, the
reading's noise at a top-up's opening) is no new gap, so its top-ups do not ratchet
the carry up (cq_pa). On the carry that did, the extension test's other side (ch3
held at 30 kPa while ch7 steps through its range) topped up ever lower and latched a
false SENSOR once its carry passed 9 kPa; ch7 stopped short of 33 kPa."""
from sorx.pressure_control import PRESSURIZE
from sorx.sim2d import faults as F
from sorx.sim2d import params as twin_params


def test_a_healthy_chamber_held_through_its_top_ups_keeps_its_command():
    """ch3 told 30 kPa and held 100 s (about ten top-ups): each top-up brings the
    chamber back to its command (TRUE pressure within 0.5 kPa of it), no fault. On
    the ratcheting carry they fell to 28.6 kPa true and went on falling."""
    # (the carry's mechanism on the twin without a tube: the default's 0.5 kPa drop
    # closes each fill on a reading that leads the chamber, 29.41 kPa true, by design)
    b = F.Bench(params=twin_params.profile("first"))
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


# sensor_check's follow_kpa and lead_s and the parts' fill_stall_kpa at the loader's
# accepted edges at once (sorx.calibration's CEILINGS)
FLOORS = {"sensor_check": {"lead_s": 0.06, "follow_kpa": 1.0},
          "parts": {"extension": {"fill_stall_kpa": 80}, "bending": {"fill_stall_kpa": 80}}}


def test_healthy_robots_on_the_calibration_s_edges_latch_no_fault():
    """The checks that judge a reading against its own noise and its lag (the lag behind
    the bound as it reaches its shut, a shut chamber's rise and floor, a vent's bound
    from below) count follow steps of at least 1.5 kPa, and a fill on a shared pump is
    held to its share of the bound's rise: with follow_kpa at 1.0 they latched a false
    SENSOR on these healthy twins (teleop's ch5 beside ch6 on one pump, a turn's ch5
    and ch7, a stand's ch8 vent; tools/redteam/attacks6.py cal_healthy floors: 5 of 40
    healthy runs, 0 with these)."""
    from sorx import calibration, gaits, protocol as P
    cal = calibration.load(overrides=FLOORS)
    for seed, what, secs in ((5, "teleop", 2.0), (20, "left", 4.5), (22, "left", 5.0),
                             (2, "stand", 1.0)):
        b = F.Bench(seed=seed, cal=cal)
        if what == "teleop":
            for ch in (5, 6, 1):
                b.channel(ch, 30)
        elif what == "left":
            b.send(P.SET_GAIT, gait=gaits.LEFT, height_mm=0)
        else:
            b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=136)
        b.run(secs)
        assert list(b.tw.core.safety.fault) == [0] * 8, (seed, what, list(b.tw.core.safety.fault))
        assert max(b.peak_kpa) <= 38.0, (seed, what, b.peak_kpa)


def test_stand_steps_on_pumps_that_spin_up_latch_no_fault():
    """STAND raised 2 mm every 1.5 s (teleop's `+`) on pumps spinning up 0.3 s from rest,
    spinup_s at the pumps' own: each short top-up's bound rose at the pump's full rate
    from its first tick while the pump gave a share of it, the fill's carry took that
    for a gap and top-up on top-up passed 9 kPa: SENSOR on a healthy ch5 (red team 11's
    1: 6 of 12 healthy runs at 0.25-0.3 s). The rise beyond the share the pump reached
    is the bound's slack (fx_pa), as a shared pump's is."""
    from sorx import calibration, gaits, protocol as P
    cal = calibration.load(None, {"channels": dict((str(c), {"spinup_s": 0.3})
                                                   for c in range(1, 9))})
    b = F.Bench(seed=0, cal=cal, params={"pump_spinup_s": 0.3, "tube_drop_kpa": 0.0})
    h = 120.0
    b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
    b.run(3.0)
    while h < 142.9:
        h = min(142.9, h + 2)
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
        b.run(1.5)
    assert list(b.tw.core.safety.fault) == [0] * 8
    assert b.tw.core.trips == 0
    assert max(b.peak_kpa) <= 38.0, b.peak_kpa
    assert max(b.peak_kpa) > 25.0               # (it did stand up)
