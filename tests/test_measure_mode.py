"""Measure mode (HELLO's measure bit, sorx.core.Core.measure), which `sorx calibrate
rates` measures in: the board checks none of the path-rate tables being measured,
bounds fills at the measurement's ceiling under a lowered limit and maximum, and
refuses gaits; a new session without the bit ends it. Judged by the twin's true
chamber pressure: a frozen sensor on the strongest pump of the twin's priors stays
within the limit + 2 kPa, any gain within the limit (measure mode's time bound);
robots drawn over the priors
where the board's checks hold (a quick pump spin-up, a small tube drop) are
measured within measure mode's limit, the loader takes their tables and they walk
on them without a fault."""
import random

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from sorx import calibration, gaits, messages as M, protocol as P
from sorx.desktop import link as L, rate_calibration as RC
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import FAULT_SENSOR
from sorx.sim2d.faults import Bench
from sorx.sim2d.twin import Twin

LIMIT_KPA = 36.0
# the twin's priors as tools/redteam/attacks4.py's `healthy ... priors` draws them
PRIORS = {"valve_delay_s": (0.01, 0.03), "pump_spinup_s": (0.0, 0.3),
          "sensor_noise_kpa": (0.1, 0.6), "pump_ripple": (0.0, 0.5),
          "pump_ripple_hz": (5.0, 50.0), "pump_flow": (30.0, 120.0),
          "tube_drop_kpa": (0.0, 10.0)}


def test_the_measure_bit_and_flag_are_on_the_wire():
    d = P.Decoder()
    for b in M.encode(P.HELLO, 1, take=True, measure=True):
        d.feed(b)
    f = M.parse(d.msg_type, d.seq, bytes(d.payload[:d.n_payload]))
    assert f["take"] and f["measure"] and P.VERSION == 7
    b = Bench()
    b.run(0.2)
    assert b.telemetry()[-1]["measuring"] is False
    _measure_session(b)
    b.run(0.2)
    assert b.telemetry()[-1]["measuring"] is True


def _hello(b, measure):
    """HELLO take (with or without measure) on a Bench's board: its session from
    then on."""
    tw = b.tw
    tw.link.to_board += M.encode(P.HELLO, 0, take=True, measure=measure)
    tw.step()
    dec = P.Decoder()
    for x in tw.link.to_host:
        if dec.feed(x) == P.FRAME and dec.msg_type == P.VERSION_INFO:
            b.session = M.parse(dec.msg_type, dec.seq,
                                bytes(dec.payload[:dec.n_payload]))["session"]
    tw.link.to_host.clear()


def _measure_session(b):
    """HELLO take + measure: the board measuring for its session from then on."""
    _hello(b, True)
    assert b.core.safety.measuring


def test_a_measure_session_lowers_the_limits_refuses_gaits_and_ends_with_the_next():
    link = L.Link("sim://?lockstep=1")
    try:
        link.hello(2.0, take=True, measure=True)
        link.set_gait("idle")
        for _ in range(30):
            link.poll()
        assert link.telemetry["measuring"]
        with pytest.raises(L.LinkError, match="measuring"):
            link.set_gait("walk")
        top = calibration.MEASURE_MAX_KPA
        with pytest.raises(L.LinkError, match="out_of_range"):
            link.set_channel(5, PRESSURIZE, top + 1.0)
        link.set_channel(5, PRESSURIZE, top)
        core = link.port.twin.core
        assert core.ctrl.limit_pa[4] == int(calibration.MEASURE_LIMIT_KPA * 1000)
        link.hello(2.0, take=True)                  # a session without the bit
        for _ in range(30):
            link.poll()
        assert not link.telemetry["measuring"]
        assert core.ctrl.limit_pa[4] == 36000 and core.state == 3   # (venting)
        link.set_channel(5, PRESSURIZE, 30.0)
    finally:
        link.close()


def _strongest(ch):
    """The strongest pump of the priors (flow 120) into ch's chamber 15 % small."""
    b = Bench(params={"pump_flow": 120.0})
    b.plant.volume[ch - 1] *= 0.85
    b.plant._route()
    _measure_session(b)
    return b


@pytest.mark.parametrize("ch", [5, 1])
def test_a_frozen_sensor_in_measure_mode_on_the_strongest_prior_pump(ch):
    b = _strongest(ch)
    b.inject("freeze", ch)
    b.channel(ch, calibration.MEASURE_MAX_KPA)
    b.run(3.0)
    assert max(b.peak_kpa) <= LIMIT_KPA + 2.0, b.peak_kpa
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR
    assert not b.core.ctrl.valves[b.core.ctrl.valve_in[ch - 1]]


@pytest.mark.parametrize("gain,ch", [(0.7, 5), (0.6, 7), (0.5, 5), (0.5, 1), (0.3, 7),
                                     (0.1, 5)])
def test_a_low_gain_in_measure_mode(gain, ch):
    b = _strongest(ch)
    b.distort("gain", ch, gain)
    b.channel(ch, calibration.MEASURE_MAX_KPA)
    b.run(3.0)
    # (no check of measure mode tells a low reading from a weak pump: the time bound
    # holds it, a fill ending where the strongest prior pump could reach the limit
    # whatever the reading; without it a gain of 0.5 reaches 39.8-40.1 kPa true, 0.1
    # 50.9-56.0: docs/robot-calibrate.md, "A sensor that reads low")
    assert max(b.peak_kpa) <= LIMIT_KPA, b.peak_kpa


@settings(max_examples=8, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(gain=st.floats(0.0, 1.0), ch=st.integers(1, 8),
       kpa=st.floats(2.0, calibration.MEASURE_MAX_KPA), again=st.integers(0, 2),
       vent_kpa=st.sampled_from([0.0, -5.0]), together=st.booleans())
def test_any_gain_in_measure_mode_with_its_time_bound_holds_the_limit(gain, ch, kpa, again,
                                                                     vent_kpa, together):
    """Measure mode's time bound (sorx.calibration.MEASURE_TIME_BOUND): a sensor that
    reads `gain` of its chamber on the strongest prior pump, a fill commanded to kpa
    (with `together`, every channel on its pump at once, as `sorx calibrate rates`
    fills them), then `again` times a vent to vent_kpa and the fill once more: whatever the
    gain, the twin's true chamber pressure stays within the limit (without the time
    bound a gain of 0.1-0.55 reaches 36.6-62.0 kPa true:
    tools/redteam/measure_gain.py)."""
    old = calibration.MEASURE_TIME_BOUND
    calibration.MEASURE_TIME_BOUND = 1
    try:
        b = _strongest(ch)
    finally:
        calibration.MEASURE_TIME_BOUND = old
    assert b.core.safety.time_bound
    b.distort("gain", ch, gain)
    pin = b.plant.pump_in
    chs = [c for c in range(1, 9) if pin[c - 1] == pin[ch - 1]] if together else [ch]

    def fill():
        for c in chs:
            b.channel(c, kpa)
        b.run(1.5)
    fill()
    for _ in range(again):
        for c in chs:
            b.channel(c, vent_kpa, mode=DEPRESSURIZE)
        b.run(1.0)
        fill()
    assert max(b.peak_kpa) <= LIMIT_KPA, (gain, ch, b.peak_kpa)


# where the board's checks hold a measured robot (docs/robot-calibrate.md): a pump
# that spins up within 0.05 s behind a tube that drops at most 1 kPa (the rest of the
# priors as drawn); a slower spin-up or a larger drop latches false faults on the
# robot's own tables (tools/redteam/attacks4.py healthy 60 0 priors --only --why)
CLEAN = dict(PRIORS, pump_spinup_s=(0.0, 0.05), tube_drop_kpa=(0.0, 1.0))


@settings(max_examples=2, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(seed=st.integers(0, 10 ** 6), gait=st.sampled_from([1, 2, 4]))
def test_a_drawn_robot_measured_walks_on_its_own_tables_without_a_fault(seed, gait):
    rng = random.Random(seed)
    params = dict((k, rng.uniform(*v)) for k, v in CLEAN.items())
    params["adc_bits"] = rng.choice([10, 11, 12])
    vol = [v * rng.uniform(0.85, 1.15) for v in (2, 2, 2, 2, 1, 1, 1, 1)]
    cal = calibration.load()
    tw = Twin(seed=seed % 5, cal=cal, params=params, firmware=True)
    tw.plant.volume[:] = vol
    tw.plant._route()
    peak = [0.0]
    step = tw.step

    def stepped():
        r = step()
        peak[0] = max(peak[0], max(tw.plant.pressure_kpa))
        return r
    tw.step = stepped
    link = L.Link("sim://?lockstep=1")
    link.port.twin = tw
    try:
        frames = RC.RateProcedure(link, cal, repeats=2).run()
    finally:
        link.close()
    assert peak[0] <= calibration.MEASURE_LIMIT_KPA       # (measuring)
    assert not tw.core.safety.measuring                   # (left as it ends)
    keys, info = RC.tables(frames, cal)
    own = RC.check(RC.calibration_with(None, keys, "test"))     # (the loader takes it)
    b = Bench(seed=seed % 5, cal=own, params=params)
    b.plant.volume[:] = vol
    b.plant._route()
    b.send(P.SET_GAIT, gait=gait, height_mm=132)
    b.run(8.0)
    assert not any(b.core.safety.fault), (params, b.core.safety.fault)
    assert max(b.peak_kpa) <= LIMIT_KPA


@pytest.mark.parametrize("fault", ["freeze", "gain"])
def test_a_sensor_fault_while_a_pump_fills_its_channels_together_is_caught(fault):
    """The strongest prior pump (flow 120) filling ch5-8 together in `sorx calibrate
    rates`; ch5's sensor freezes (or reads 0.6 of its chamber) as the fill passes 5
    kPa: frozen, the board latches a sensor fault (22.9 kPa true) and the procedure
    stops, its clear refused for want of evidence; at 0.6, nothing tells it from a
    weak pump and the time bound holds the chamber; no chamber goes past the limit,
    and the robot is vented as the procedure ends."""
    cal = calibration.load()
    tw = Twin(seed=0, cal=cal, params={"pump_flow": 120.0}, firmware=True)
    vin = tw.core.ctrl.valve_in
    peak, hit = [0.0], []
    step = tw.step

    def stepped():
        v = tw.core.ctrl.valves
        if (not hit and all(v[vin[k]] for k in range(4, 8))
                and tw.plant.pressure_kpa[4] > 5.0):
            hit.append(1)
            if fault == "freeze":
                tw.hal.freeze(4)
            else:
                read = tw.hal.read_pressures_pa

                def low(out):
                    read(out)
                    out[4] = out[4] * 6 // 10
                tw.hal.read_pressures_pa = low
        r = step()
        peak[0] = max(peak[0], max(tw.plant.pressure_kpa))
        return r
    tw.step = stepped
    link = L.Link("sim://?lockstep=1")
    link.port.twin = tw
    proc = RC.RateProcedure(link, cal, channels=(5,), repeats=1, pairs=False)
    try:
        proc.run()
        stopped = None
    except RC.RatesAborted as e:
        stopped = str(e)
    finally:
        link.close()
    assert hit and peak[0] <= LIMIT_KPA, (peak, proc.faults_seen)
    if fault == "freeze":
        assert [ch for ch, _ in proc.faults_seen] == [5], proc.faults_seen
        assert stopped and "channel 5's sensor fault did not clear" in stopped
    assert not tw.core.safety.measuring and tw.core.state in (0, 3)   # (vented)


MEASURE_TICKS = """
import micropython
from sorx.core import Core
from sorx.pressure_control import PRESSURIZE, DEPRESSURIZE
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

def plant(hal):
    # a fill 800 Pa a tick (half on the two-leg ch1-4), a vent 400, and a sensor
    # stepping down by a tube's drop as ch5's fill closes (the lower bound's check,
    # off in measure mode)
    r = hal.readings_pa
    v = hal.valves
    for i in range(8):
        if v[2 * i]:
            r[i] += 400 if i < 4 else 800
        if v[2 * i + 1]:
            r[i] -= 200 if i < 4 else 400

def ticks(core, hal, clock, n):
    for k in range(n):
        clock.advance_us(10000)
        plant(hal)
        if k % 40 == 0:
            core.heartbeat()
            core.set_channel(3, PRESSURIZE, 12000)
            core.set_channel(4, PRESSURIZE, 12000)     # (ch3's pump shared)
            core.set_channel(5, PRESSURIZE, 20000)
        if k % 40 == 20:
            core.set_channel(3, DEPRESSURIZE, -5000)
            core.set_channel(4, DEPRESSURIZE, -5000)
            core.set_channel(5, DEPRESSURIZE, -5000)
        core.tick()

hal = FakeHAL()
clock = ManualClock((1 << 30) - 1000000)
core = Core(hal, clock, command_timeout_ms=500)
from sorx import calibration
calibration.MEASURE_TIME_BOUND = 1       # (its time bound's branch too)
core.measure(1)
ticks(core, hal, clock, 10)
micropython.heap_lock()
try:
    ticks(core, hal, clock, 300)
finally:
    micropython.heap_unlock()
print(core.tick_count, core.safety.measuring, max(core.safety.hi_pa), list(core.safety.fault),
      "time_bound", core.safety.time_bound)
"""


@pytest.mark.micropython
def test_measure_mode_ticks_allocate_nothing_under_heap_lock():
    import mpy
    out, _ = mpy.run(MEASURE_TICKS, fuel=1_300_000_000)   # 1.07e9 used
    n, measuring, hi = (int(x) for x in out.split()[:3])
    assert n == 310 and measuring == 1 and hi > 10000, out
    assert "time_bound 1" in out, out


@pytest.mark.parametrize("then", ["depress", "walk"])
def test_a_measure_session_taken_over_leaves_the_next_sessions_fills_unfaulted(then):
    """A healthy robot: a measure-mode session (`sorx calibrate rates`) takes it mid-walk
    (its vent ends just above atmosphere, the time bound standing) or depressurizes a
    chamber to -20 kPa (the vent's model of it left at atmosphere), then a normal host
    takes it and stands: no fill carries what measure mode left (it latched SENSOR,
    tools/redteam/attacks12.py walk_measure_sweep: 72 of 80 runs)."""
    from sorx.pressure_control import DEPRESSURIZE
    from sorx.sim2d import faults as F
    b = F.Bench(seed=0)
    if then == "walk":
        b.walk()
        b.run(1.0)
        _hello(b, True)
        b.run(6.0)
    else:
        b.run(1.0)
        _hello(b, True)
        b.run(1.0)
        b.channel(7, -20.0, DEPRESSURIZE)
        b.run(3.0)
    _hello(b, False)
    b.run(3.0)
    b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=0)
    b.run(4.0)
    s = b.core.safety
    assert not any(s.fault), list(s.fault)
    assert max(b.peak_kpa) <= 36.0


@pytest.mark.parametrize("ch", [5, 1])
def test_a_frozen_sensor_alone_in_measure_mode_keeps_its_chamber_off_the_vacuums_floor(ch):
    """A measure session zeroes the vent tables and the slowest fill it measures: its
    frozen reading's blind relief still has a sentinel (timed on the calibration's own
    slowest fill) and a floor bound (the calibration's fastest vent), so the vacuum
    path closes near the range's floor, not at the vacuum's (-59.7 kPa true without)."""
    b = Bench()
    _measure_session(b)
    b.run(0.5)
    b.inject("freeze", ch)
    low = 0.0
    for _ in range(250):
        b.run(0.01)
        low = min(low, b.true_kpa(ch - 1))
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR
    assert low > -20.0, low
