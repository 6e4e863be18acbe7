"""Faults a red team found past the pressure safety (tools/redteam/attacks.py), on the twin
running the board's own Firmware, judged by the TRUE chamber pressure."""
import pytest
from hypothesis import given, settings, strategies as st

from sorx import calibration, gaits, protocol as P
from sorx.core import S_GAIT
from sorx.pressure_control import DEPRESSURIZE, OFF
from sorx.safety import FAULT_SENSOR
from sorx.sim2d import faults as F, params as twin_params
from sorx.sim2d.params import PROFILES

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


@pytest.mark.parametrize("hold_kpa,wait_s", [(30, 25), (33, 32)])
def test_a_sensor_dropped_to_zero_beside_a_closed_chamber_gains_no_budget_by_waiting(
        hold_kpa, wait_s):
    """ch5 filled and closed (OFF: it holds its air), its sensor drops to 0, and the
    chamber waits; then a 33 kPa command. The bound may fall only as fast as the
    chamber leaks: falling 1 kPa/s (the twin's chamber at 30 kPa loses 0.5), it reached
    the reading and the fill got an empty chamber's budget (39.5 and 40.7 kPa true)."""
    b = F.Bench()
    b.channel(5, hold_kpa)
    b.run(2.0)
    b.channel(5, 0, mode=OFF)
    b.run(0.2)
    b.hal.override_pa[4] = 0
    b.run(wait_s)
    b.channel(5, 33)
    b.run(1.5)
    assert b.core.safety.fault[4] == FAULT_SENSOR
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


def test_a_leaking_chamber_tops_up_without_a_false_sensor_fault():
    """The slower bound still lets a healthy chamber that leaked refill: ch5 holds
    33 kPa, closed, 30 s (true leak to about 20 kPa), then is told 33 again."""
    b = F.Bench()
    b.channel(5, 33)
    b.run(2.0)
    b.channel(5, 0, mode=OFF)
    b.run(30.0)
    b.channel(5, 33)
    b.run(2.0)
    assert b.core.safety.fault[4] == 0
    assert 30.0 <= b.true_kpa(4) <= LIMIT_KPA + MARGIN_KPA


@pytest.mark.parametrize("seed,other,hold_s", [(1, None, 60.0), (2, 8, 30.0)])
def test_a_chamber_held_near_its_limit_tops_up_without_a_false_sensor_fault(
        seed, other, hold_s):
    """ch7 told 33 kPa and held (its band starts at 28 kPa, near where the fill bound
    shuts): its top-ups are cut short before the reading moves a follow step, the bound
    rose at the pump's worst rate alone and fell only as the chamber leaks, and top-up
    on top-up it reached its shut point 5 kPa above the reading: FAULT_SENSOR on a
    healthy chamber after 49 s alone on its pump, 23 s with ch8 (the same pump) cycling
    between 30 and -20 kPa every second. The closing fill's follow check, again on a
    fresh reading after the valves' delay, trusts the reading that moved with it."""
    b = F.Bench(seed)
    b.channel(7, 33)
    t = 0.0
    while t < hold_s:
        if other:
            up = int(t) % 2 == 0
            b.channel(other, 30 if up else -20, mode=1 if up else 2)
        b.run(1.0)
        t += 1.0
    assert list(b.core.safety.fault) == [0] * 8
    assert 27.0 <= b.true_kpa(6) and b.peak_kpa[6] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[6]


@pytest.mark.parametrize("start_kpa,away_kpa,pre_s", [(30, 22, 0.03), (33, 22.5, 0.0)])
def test_a_fill_right_after_a_vent_follows_from_where_the_vacuum_left_the_reading(
        start_kpa, away_kpa, pre_s):
    """ch7 driven down from its hold to away_kpa and, the tick its vacuum path closes,
    told 33 kPa (what `sorx calibrate extension` does at a channel's end): the fill's
    follow check started from a reading taken before the vacuum's last pull, up to
    2.4 kPa above the chamber, and the bound ran out before the reading had moved a
    follow step from it: FAULT_SENSOR on a healthy chamber."""
    from sorx.pressure_control import DEPRESSURIZE
    b = F.Bench()
    b.channel(7, start_kpa)
    b.run(4.0 + pre_s)
    b.channel(7, away_kpa, mode=DEPRESSURIZE)
    ctrl = b.core.ctrl
    opened = False
    for _ in range(500):
        b.run(0.01)
        if ctrl.open_out[6]:
            opened = True
        elif opened:
            break
    assert opened and not ctrl.open_out[6]
    b.channel(7, 33)
    b.run(1.5)
    assert list(b.core.safety.fault) == [0] * 8
    assert 30.0 <= b.true_kpa(6) and b.peak_kpa[6] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[6]


LEAK_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
clock = ManualClock((1 << 30) - 2000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
core.set_channel(5, 1, 30000)
core.set_channel(6, 0, 0)
r = hal.readings_pa
for k in range(200):
    clock.advance_us(10000)
    if hal.valves[8]:
        r[4] += 800             # as fast as a chamber fills alone on its pump
    if hal.valves[10]:
        r[5] += 800
    core.tick()
core.set_channel(6, 1, 20000)
for k in range(40):
    clock.advance_us(10000)
    if hal.valves[10]:
        r[5] += 800
    core.tick()
core.set_channel(6, 0, 0)
h5 = core.safety.hi_pa[4]
h6 = core.safety.hi_pa[5]
r[4] = 26000                    # ch5 closed, within its band, read well below its bound
r[5] -= 2000                    # ch6 closed (OFF), read 2 kPa lower (within its low bound and its floor)
micropython.heap_lock()
try:
    for k in range(3000):       # 30 s, across the clock's wrap
        clock.advance_us(10000)
        core.tick()
finally:
    micropython.heap_unlock()
core.set_channel(6, 1, 20000)   # its bound is worked out from 30 s of leak at once
micropython.heap_lock()
try:
    clock.advance_us(10000)
    core.tick()
finally:
    micropython.heap_unlock()
print(h5, core.safety.hi_pa[4], h6, core.safety.hi_pa[5])
"""


@pytest.mark.micropython
def test_the_leak_bound_ticks_allocation_free_in_micropython():
    import mpy
    out, _ = mpy.run(LEAK_TICKS, fuel=3_300_000_000)   # (3240 ticks of the core)
    h5, h5_after, h6, h6_after = (int(x) for x in out.split())
    # 30 s of a 60 s leak: the bound falls by at most a third of it, and does fall
    assert h5 * 0.6 <= h5_after < h5, (h5, h5_after)
    assert h6 * 0.6 <= h6_after < h6, (h6, h6_after)


def test_a_sensor_drifting_low_while_holding_does_not_walk_the_chamber_up():
    """ch5 told 33 kPa, its sensor drifting down 1 kPa/s: the bound fell with the
    drift, so every top-up had a full budget (50.8 kPa true in 20 s)."""
    b = F.Bench()
    hal = b.hal
    read = hal.read_pressures_pa
    n = [0]

    def drifting(out):
        read(out)
        n[0] += 1
        out[4] -= n[0] * 10             # 1 kPa/s at 100 Hz

    hal.read_pressures_pa = drifting
    b.channel(5, 33)
    b.run(20.0)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


# ---- sensors that read wrong while they follow, and what the calibration may say -----
# (tools/redteam/attacks.py, more_attacks.py, cal_attacks.py, clock_attacks.py;
# tools/fault_table.py prints these rows)

PUMP2 = 2                          # ch5-8's pressure pump


def held(b, ch=None):
    """True peak within the limit + 2 kPa (one channel, or all)."""
    peaks = b.peak_kpa if ch is None else [b.peak_kpa[ch - 1]]
    return max(peaks) <= LIMIT_KPA + MARGIN_KPA


def test_a_sensor_reading_6_kpa_low_is_distrusted_before_it_fills():
    """ch5's sensor reads 6 kPa low from the start (the twin's chambers start at
    atmosphere: it reads lower than its chamber can be); then a 33 kPa command (39.8
    kPa true without the lower bound)."""
    b = F.sensor_distorted("offset", -6.0, 2.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR
    assert not b.plant.pumps[PUMP2] and b.time_to_safe_s(4) < 0.1


def test_an_offset_appearing_while_a_chamber_holds_is_distrusted():
    b = F.Bench()
    b.channel(5, 33)
    b.run(2.0)
    b.mark_fault()
    b.distort("offset", 5, -6.0)
    b.run(4.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR and not b.plant.pumps[PUMP2]


@pytest.mark.parametrize("seed, profile", [(0, None), (1, None), (3, None), (3, "fit")])
def test_a_sensor_drifting_down_slowly_while_holding_keeps_the_chamber_held(seed, profile):
    """0.3 kPa/s down while ch5 holds 33 kPa: its reading falls faster than a closed
    chamber leaks, window on window (39.2 kPa true in 20 s without the check). Judged
    by the true pressure: within 20 s the drift is distrusted on some seeds only (0, 5,
    6, 9 of 0-9), and on every seed the chamber stays at 31.6-33.6 kPa true (by 60 s
    each seed is distrusted; tools/twin_gaps.py --default-check prints the seeds that
    latch); distrusted, pump 2 is off."""
    b = F.Bench(seed, params=twin_params.profile(profile) if profile else None)
    b.mark_fault()
    b.distort("drift", 5, -0.3)
    b.channel(5, 33)
    b.run(20.0)
    assert b.peak_kpa[4] <= LIMIT_KPA, b.peak_kpa[4]
    assert held(b, 5), b.peak_kpa[4]
    if b.core.safety.fault[4] == FAULT_SENSOR:
        assert not b.plant.pumps[PUMP2]


def test_a_sensor_with_a_gain_of_0_6_is_distrusted_while_it_fills():
    """It rises slower than the slowest fill of a chamber alone on its pump
    (fill_min_kpa_s), from lead_s after its path opens (the valves' delay and the
    reading's worst age): 50 kPa true without the check."""
    b = F.sensor_distorted("gain", 0.6, 3.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR and not b.plant.pumps[PUMP2]


@pytest.mark.parametrize("a,z,at_s", [(1, 5, 0.0), (4, 6, 5.89)])
def test_two_sensors_swapped_while_walking(a, z, at_s):
    """ch1 (two legs) and ch5 (one) fill together: ch1's reading rises faster than its
    chamber can (40.8 kPa true on ch5 without the check). ch4's and ch6's swapped
    mid-walk: both distrusted at once, their probes must not prove each other (43.5)."""
    b = F.Bench()
    b.walk()
    b.run(at_s)
    b.distort("swap", a, other=z)
    b.run(8.0)
    assert held(b), b.peak_kpa
    assert b.core.safety.fault[a - 1] or b.core.safety.fault[z - 1]
    assert b.core.state != S_GAIT


@pytest.mark.parametrize("over,key", [
    ({"parts": {"extension": {"fill_kpa_s": 1}}}, "fill_kpa_s"),
    ({"channels": {"1": {"fill_kpa_s": 40}}}, "fill_kpa_s"),
    ({"parts": {"bending": {"fill_stall_kpa": 36.01}}}, "fill_stall_kpa"),
    ({"parts": {"extension": {"leak_tau_s": 30}}}, "leak_tau_s"),
    ({"parts": {"extension": {"fill_min_kpa_s": 10}}}, "fill_min_kpa_s"),
    # above the floor per leg, below 0.75 of the fill: a gain of 0.55 reached 55 kPa
    ({"parts": {"extension": {"fill_min_kpa_s": 50}}}, "fill_min_kpa_s"),
    ({"channels": {"2": {"fill_min_kpa_s": 30}}}, "fill_min_kpa_s"),
])
def test_a_calibration_cannot_weaken_the_bound_below_the_pneumatics(over, key):
    """fill_kpa_s 1 with follow_s 1 was accepted and let a sensor stuck at 0 or frozen
    mid-fill take ch5 to 47.7-51.1 kPa true (tools/redteam/cal_attacks.py)."""
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(overrides=over)
    msg = str(e.value)
    assert key in msg and "\n" not in msg


@pytest.mark.parametrize("fault", ["stuck0", "freeze_mid"])
def test_the_weakest_calibration_accepted_still_holds(fault):
    """At the floors (92 kPa/s a leg, stall 70 kPa, the slow-fill check at 72 a leg)
    with the slowest follow check (1 s)."""
    weak = {"fill_kpa_s": 92, "fill_stall_kpa": 70,
            "fill_min_kpa_s": max(calibration.MIN_FILL_FLOOR_KPA_S, 0.75 * 92)}
    cal = calibration.load(overrides={"parts": {"extension": weak, "bending": weak},
                                      "sensor_check": {"follow_s": 1.0}})
    b = F.Bench(cal=cal)
    if fault == "stuck0":
        b.hal.override_pa[4] = 0
        b.channel(5, 33)
    else:
        b.channel(5, 33)
        b.run(0.15)
        b.hal.freeze(4)
    b.run(3.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR


@pytest.mark.parametrize("rate_pct", [0, 10])
def test_a_clock_that_stops_or_runs_slow_does_not_stop_the_fill_bound(rate_pct):
    """ch5 fills, its sensor frozen, the clock stopped or at 10 %: the bound counts a
    period a tick (65.4 kPa true without it: neither it nor the follow check moved)."""
    b = F.Bench()
    b.channel(5, 33)
    b.run(0.1)
    b.slow_clock(rate_pct)
    b.hal.freeze(4)
    b.run(3.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR and not b.plant.pumps[PUMP2]


def test_a_clock_jump_gives_a_closed_chamber_no_leak():
    """ch5 at 30 kPa, closed, its sensor drops to 0, the clock jumps 300 s: the leak
    allowance counts at most a few periods a tick (45.3 kPa true without the cap)."""
    b = F.Bench()
    b.channel(5, 30)
    b.run(2.0)
    b.channel(5, 0, mode=OFF)
    b.run(0.2)
    b.hal.override_pa[4] = 0
    b.run(0.1)
    b.tw.clock.advance_us(300 * 1000000)
    b.channel(5, 33)
    b.run(3.0)
    assert held(b, 5), b.peak_kpa[4]


@pytest.mark.parametrize("sensing, reads_pa", [(None, -15000), ("every_tick_sensing", -12000)])
def test_a_stuck_fill_valve_behind_a_sensor_stuck_at_rest_costs_the_pump(sensing, reads_pa):
    """Turning left, ch8's fill valve sticks open and its sensor reads about its rest
    whatever the chamber holds; every fault is cleared and the turn goes on (54-55 kPa
    true without the slow-fill check: tools/redteam/random_search.py seed 58; 56-62 kPa
    when a reading stuck a few kPa above where its chamber rests counted as rising and
    so excused every slow fill on the pump)."""
    b = F.stuck_behind_a_stuck_reading(
        5.0, params=dict(PROFILES[sensing]) if sensing else None, reads_pa=reads_pa)
    assert held(b, 8), b.peak_kpa[7]
    assert any(b.core.safety.fault[k] for k in range(4, 8))
    assert not b.plant.pumps[PUMP2]


def test_a_boot_with_every_chamber_at_35_kpa_vents_them_all_before_the_zero():
    """The boot vent runs until every chamber reads vented (at most boot_vent_s, 10 s):
    2 s left all eight at 10 kPa and zero_out_of_range."""
    b = F.Bench(boot=True, start_kpa=[35.0] * 8)
    assert b.boot_left == [] and b.hal.zero_faults == []
    assert max(b.plant.pressure_kpa) < 2.0
    b.channel(3, 33)
    b.run(3.0)
    assert held(b), b.peak_kpa
    assert not any(b.core.safety.fault)


def test_the_leak_time_constant_comes_from_the_calibration():
    """A calibration that says closed chambers leak no faster than exp(-t / 600 s):
    the twin's leak at 60 s is then faster than any chamber may leak, so its reading
    is taken for a drift; at the shipped 60 s the same hold is healthy."""
    for tau_s, faulted in ((600, True), (60, False)):
        tau = {"leak_tau_s": tau_s}
        b = F.Bench(cal=calibration.load(overrides={"parts": {"extension": tau,
                                                              "bending": tau}}))
        assert b.core.safety.leak_ms[4] == tau_s * 1000
        b.channel(5, 33)
        b.run(5.0)
        assert (b.core.safety.fault[4] == FAULT_SENSOR) == faulted, tau_s


@settings(max_examples=8, deadline=None, derandomize=True)
@given(kind=st.sampled_from(["offset", "gain", "drift", "swap"]),
       ch=st.integers(1, 8), other=st.integers(1, 8),
       offset=st.one_of(st.floats(-8.0, -6.0), st.floats(-3.0, 8.0)),
       gain=st.floats(0.5, 1.5),
       drift=st.floats(-1.0, 1.0), walk=st.booleans(), at_s=st.floats(0.0, 6.0),
       seed=st.integers(0, 2))
def test_a_sensor_that_reads_wrong_at_any_moment_never_costs_a_chamber(
        kind, ch, other, offset, gain, drift, walk, at_s, seed):
    """Which sensor fault (offset, gain, drift, two swapped), on which channel, when
    (a walk or a 33 kPa hold) and how big; the band the board cannot tell from a
    healthy sensor (offsets of 3-6 kPa appearing as a fill starts:
    docs/firmware-safety.md) is left out, its worst measured there."""
    if kind == "swap" and other == ch:
        other = ch % 8 + 1
    size = {"offset": offset, "gain": gain, "drift": drift, "swap": 0.0}[kind]
    b = F.Bench(seed=seed)
    if walk:
        b.walk()
    else:
        b.channel(ch, 33)
    b.run(at_s)
    b.distort(kind, ch, size, other)
    b.run(6.0)
    assert held(b), (b.peak_kpa, list(b.core.safety.fault))


@pytest.mark.parametrize("at_s", [2.3, 3.4])
def test_a_reading_that_falls_faster_than_any_vent_is_distrusted(at_s):
    """ch8's sensor jumps to -30 kPa mid-walk, while its vacuum path may be open: a
    reading that followed the path would hand the bound an empty chamber while it
    still holds air (43.6 kPa true at 3.4 s without the fall check)."""
    b = F.reading_jumps_mid_walk(at_s)
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    assert b.core.safety.fault[7] == FAULT_SENSOR


# ---- readings that follow late or drift as a chamber vents (tools/redteam/attacks3.py) --

@pytest.mark.parametrize("ch,gain", [(5, 0.75), (3, 0.85)])
def test_a_gain_of_0_65_to_0_92_is_distrusted_while_it_fills(ch, gain):
    """From lead_s after the fill path opens the reading must rise as the slowest
    fill, with no more slack than two follow steps: a gain of 0.75 passed for healthy
    (42.1 kPa true on ch5)."""
    b = F.sensor_distorted("gain", gain, 3.0, ch=ch)
    assert held(b, ch), b.peak_kpa[ch - 1]


@pytest.mark.parametrize("ch,gain", [(5, 0.8), (1, 0.8)])
def test_a_low_gain_filling_from_a_vacuum_banks_no_lead_below_atmosphere(ch, gain):
    """From the vacuum rest the fill runs far faster than its slowest below
    atmosphere: the lead a low reading banks there may not excuse it rising too slowly
    above (a gain of 0.8: 39.8 kPa true on ch5, 41.1 on the two-leg ch1, no fault, without
    the cap on the lead)."""
    b = F.gain_from_vacuum(gain, ch=ch)
    assert held(b, ch), b.peak_kpa[ch - 1]
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR


def test_a_gain_of_0_82_filling_from_atmosphere_is_distrusted():
    """Above atmosphere the true fill outruns the slowest by a quarter: a gain of 0.82
    banked that lead early and passed (38.4 kPa true)."""
    b = F.sensor_distorted("gain", 0.82, 3.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR


@pytest.mark.parametrize("chans", [(5,), tuple(range(1, 9))])
def test_a_reading_that_follows_0_4_s_late_is_distrusted_as_the_fill_starts(chans):
    """ch5's reading (or every one: the ADC) 40 ticks stale: it follows its path, but
    from lead_s after the fill path opens it must rise as the slowest fill (46.4 kPa
    true without it)."""
    b = F.late_reading_fills(chans, 40, run_s=2.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR and not b.plant.pumps[PUMP2]


def test_a_reading_that_lags_0_35_s_is_distrusted_as_the_fill_starts():
    """A restricted sensor tube (a first-order lag of 0.35 s): 45.0 kPa true without."""
    b = F.lagging_reading_fills(0.35, run_s=2.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR


@settings(max_examples=4, deadline=None, derandomize=True)
@given(ch=st.sampled_from([5, 6, 7, 8]), at_s=st.sampled_from([0.0, 3.3]),
       rate=st.floats(-100.0, -40.0), total=st.floats(-20.0, -12.0))
def test_an_offset_drifting_down_as_a_chamber_vents_mid_walk_is_distrusted(
        ch, at_s, rate, total):
    """A walk; at at_s ch's offset walks down (slower than the fall check) while its
    vacuum path runs: the reading then reads below what the chamber holds, and its
    next fill rises slower than a chamber that low fills (fill_below_kpa_s), or it
    fell faster than the path empties a chamber (vent_kpa_s): 45.9-48.8 kPa true
    without (walk_offset 8 0.0 -50 -15, 8 3.3 -50 -20)."""
    b = F.offset_drifts_as_it_vents(ch, at_s, rate, total, run_s=5.0)
    assert held(b), b.peak_kpa
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR


def test_an_offset_drifting_down_during_the_boots_proving_probe_is_distrusted():
    """A board's boot with ch5 at 20 kPa; its first fill's proving probe (its vacuum
    path) runs while its offset walks to -20 kPa at 100 kPa/s: proven at the wrong
    offset, the fill reached 49.2 kPa true."""
    b = F.offset_drifts_during_the_boot_probe(run_s=2.0)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR


def test_a_low_gain_gets_no_fresh_window_when_its_pumps_other_paths_change():
    """ch8's gain 0.79 as a turn begins, then a command on ch7 (the same pump) while ch8
    fills: a fresh window at each change of the pump's open paths handed the reading
    two follow steps and lead_s unchecked each time (38.7 kPa true, no fault)."""
    b = F.gain_as_a_turn_shares_its_pump()
    assert held(b, 8), b.peak_kpa[7]
    assert b.core.safety.fault[7] == FAULT_SENSOR


def test_an_offset_drifting_in_during_a_vent_probe_costs_no_fill():
    """ch5 frozen mid-fill, a VENT's probe while its sensor comes back 15 kPa low (the
    fall it sees proves it), then clear and 33 kPa three times: the chamber holds
    15 kPa that reads 0, and its fill banked lead early (41.9 kPa true without the cap
    on the fill's lead)."""
    b = F.offset_drifts_during_a_vent_probe(rounds=3)
    assert held(b, 5), b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR


def vent_with_offset(ch, hold_kpa, rate_kpa_s, total_kpa, onset_ticks=0, dest_kpa=None):
    """ch holds hold_kpa; a VENT (or a DEPRESSURIZE to dest_kpa); onset_ticks from the
    tick its vacuum path opens (before it, if negative) its sensor's offset ramps to
    total_kpa at rate_kpa_s (slower than the fall check); IDLE and a 33 kPa command."""
    b = F.Bench()
    b.channel(ch, hold_kpa)
    b.run(1.5)
    start = F.drifting_offset(b, ch, -rate_kpa_s, total_kpa)
    if onset_ticks < 0:
        start()
        b.run(-onset_ticks * 0.01)
    if dest_kpa is None:
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    else:
        b.channel(ch, dest_kpa, mode=DEPRESSURIZE)
    if onset_ticks >= 0:
        b.run(onset_ticks * 0.01)
        start()
    b.run(1.0)
    if dest_kpa is None:
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    b.run(0.05)
    b.channel(ch, 33)
    b.run(1.5)
    return b


@pytest.mark.parametrize("ch,hold_kpa,rate,total,dest_kpa", [
    (5, 30, 150, -10, None), (7, 25, 100, -8, 0), (8, 30, 100, -10, None)])
def test_an_offset_that_comes_in_as_a_vacuum_path_opens_is_distrusted(
        ch, hold_kpa, rate, total, dest_kpa):
    """The vent check allows lead_s at the fastest vent rate and two follow steps as
    the path opens (8-12 kPa): an offset inside it looked like the chamber emptying,
    the vent's follow steps trusted it and the next fill's bound started from it
    (41.1, 40.4 and 42.1 kPa true, no fault). From the reading before the path opened,
    the chamber falls no faster than vent_kpa_s' fastest: the reading falls below."""
    b = vent_with_offset(ch, hold_kpa, rate, total, dest_kpa=dest_kpa)
    assert held(b, ch), b.peak_kpa[ch - 1]
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR


@settings(max_examples=10, deadline=None, derandomize=True)
@given(ch=st.sampled_from([5, 6, 7, 8]), hold_kpa=st.sampled_from([25, 30]),
       rate=st.floats(60.0, 240.0), total=st.floats(-12.0, -8.0),
       onset_ticks=st.integers(-3, 6), dest_kpa=st.sampled_from([None, 0]))
def test_an_offset_around_a_vents_opening_never_costs_the_chamber(
        ch, hold_kpa, rate, total, onset_ticks, dest_kpa):
    """An offset of 8-12 kPa at 60-240 kPa/s, from 3 ticks before a vacuum path opens
    to 6 after it (docs/firmware-safety.md: what stays past the limit + 2 kPa)."""
    b = vent_with_offset(ch, hold_kpa, rate, total, onset_ticks, dest_kpa)
    assert held(b, ch), b.peak_kpa[ch - 1]


@pytest.mark.parametrize("seed,noise_kpa,bits,vol", [
    (0, 0.389, 11, [2.279, 2.114, 2.124, 2.092, 1.038, 0.851, 1.093, 1.001]),
    (0, 0.531, 11, [2.274, 1.75, 2.216, 1.805, 1.032, 0.864, 1.027, 0.946])])
def test_a_healthy_vent_whose_first_reading_is_old_is_not_distrusted(
        seed, noise_kpa, bits, vol):
    """Two healthy robots of `attacks4.py healthy 100 0 narrow` (seeds 0 and 80: the
    twin, volumes drawn +-15 %) walking: 0.7 s in, ch8's reading, 1-4 ticks old where
    the vent's fastest check starts, showed those ticks' fall at once and latched a
    false FAULT_SENSOR."""
    b = F.Bench(seed, params={"sensor_noise_kpa": noise_kpa, "adc_bits": bits})
    b.plant.volume[:] = vol
    b.plant._route()
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=140)
    b.run(1.5)
    assert list(b.core.safety.fault) == [0] * 8


@pytest.mark.parametrize("over,key", [
    ({"parts": {"extension": {"vent_kpa_s": [[0, 30, 20], [10, 30, 40]]}}}, "vent_kpa_s"),
    ({"parts": {"bending": {"vent_kpa_s": [[0, 10, 300], [10, 10, 40]]}}}, "vent_kpa_s"),
    ({"parts": {"bending": {"vent_kpa_s": [[10, 10, 40], [0, 10, 40]]}}}, "vent_kpa_s"),
    ({"parts": {"bending": {"vent_kpa_s": [[0, 10, 40]] * 17}}}, "vent_kpa_s"),
    # a vacuum path that moves no air (attacks14.py cal_file vent_zero.json: SENSOR 0.19 s
    # into a healthy walk)
    ({"parts": {"extension": {"vent_kpa_s": [[-10, 0, 0], [10, 0, 0]]}}}, "vent_kpa_s"),
    ({"channels": {"5": {"fill_below_kpa_s": [[-10, 50], [0, 80]]}}}, "fill_below_kpa_s"),
    ({"channels": {"5": {"fill_below_kpa_s": [[-10, 80], [5, 80]]}}}, "fill_below_kpa_s"),
    ({"channels": {"5": {"fill_below_kpa_s": [[-10, 1e400], [0, 80]]}}}, "fill_below_kpa_s"),
    # a one-leg chamber's rows: on the two-leg ch2, 60 is 30 a leg, below its 36
    ({"channels": {"2": {"fill_below_kpa_s": [[-10, 60], [0, 60]]}}}, "fill_below_kpa_s"),
])
def test_a_rate_table_that_would_blind_the_checks_is_refused_in_one_line(over, key):
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(overrides=over)
    msg = str(e.value)
    assert key in msg and "\n" not in msg
