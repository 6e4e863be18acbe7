"""Occasional slow ticks (each under the 70 ms watchdog) on a healthy robot (issue 21):
a tick that runs long gives every check a longer interval, and the readings' age,
counted in ticks, then spans more time; the checks count the time the last ticks
took (Safety._aged, _slow_us) and a shut chamber's wait lasts lead_s in ticks too,
so no healthy chamber is faulted (tools/redteam/attacks6.py healthy 10 0 5 10: 6 of
10 robots faulted without it, none with it). A closed chamber's leak counts over the time
its hold windows spanned, and a vent's bound from below ages a reading over at most the
ticks its path has been open (attacks6.py healthy 20 0 3 4 and pico_walks: 6 of 20 and 3
of 48 robots faulted without them, none with them); the faults those checks exist for
are still caught on the same ticks."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx import calibration, gaits, protocol as P
from sorx.safety import FAULT_SENSOR, INVALID_PA
from sorx.sim2d import faults as F


def _slow_every(b, extra, every):
    """Every `every`-th tick hangs `extra` periods inside a HAL call, the board's clock
    and the plant running through it, the pins held."""
    tw = b.tw
    real = tw.step
    n = [0]

    def step():
        n[0] += 1
        if n[0] % every == 0:
            for _ in range(extra):
                tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for q in range(8):
                    b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        return real()
    tw.step = step


@pytest.mark.parametrize("seed, gait", [(2, gaits.WALK), (8, gaits.LEFT)])
def test_a_healthy_robot_with_a_60_ms_tick_every_tenth_latches_no_fault(seed, gait):
    b = F.Bench(seed=seed)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    _slow_every(b, 5, 10)
    b.run(5.0)
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= 38.0


def test_a_healthy_walk_on_the_emulated_picos_overrunning_ticks_latches_no_fault():
    """The emulated Pico's walk (tests/test_pico.py: a 2 s cycle at 132 mm) ticks at
    20-30 ms on the board's sampling schedule; its controller judged a vent's follow
    on a reading up to 4 ticks (120 ms) old, which spans that much less of the window,
    and latched a false SENSOR fault (a chamber at its shut then ended the walk)."""
    from sorx import calibration
    b = F.Bench(seed=2, cal=calibration.load(overrides={"gait": {"phase_s": 2.0}}))
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    tw = b.tw
    real = tw.step
    n = [0]

    def step():                 # ticks of 20 ms and 40 ms in turn, the clock through them
        n[0] += 1
        for _ in range(1 if n[0] % 2 else 3):
            tw.clock.advance_us(tw.tick_us)
            tw.plant.step(tw._dt_s)
        return real()
    tw.step = step
    b.run(2.0)                  # 200 board ticks, 6 s
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= 38.0


def _start(what, seed):
    if what == "pico_walk":         # (tests/test_pico.py's walk: a 2 s cycle at 132 mm)
        b = F.Bench(seed=seed, cal=calibration.load(overrides={"gait": {"phase_s": 2.0}}))
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    else:
        b = F.Bench(seed=seed)
        if what in ("hold5", "hold1"):
            b.channel(5 if what == "hold5" else 1, 33)      # and it holds there
        else:
            b.send(P.SET_GAIT, gait=gaits.LEFT if what == "left" else gaits.WALK,
                   height_mm=0)
    return b


@settings(max_examples=6, deadline=None, derandomize=True)
@given(what=st.sampled_from(["hold5", "hold1", "walk", "left", "pico_walk"]),
       seed=st.integers(0, 30),
       extra=st.lists(st.integers(0, 3), min_size=1, max_size=4).filter(any))
@example(what="hold5", seed=0, extra=[0, 0, 0, 3])      # _hold: 30.1 kPa true
@example(what="left", seed=8, extra=[0, 0, 0, 3])       # _vent_low, tick 572
@example(what="pico_walk", seed=2, extra=[3, 1])        # _vent_low, tick 5
@example(what="hold5", seed=0, extra=[3])   # the shut's "did not follow", tick 13
@example(what="walk", seed=0, extra=[3])    # ... ch8 (its carry), tick 393
def test_a_healthy_robot_on_slow_ticks_latches_no_fault(what, seed, extra):
    """Ticks of 10-40 ms in any repeating pattern (each under the watchdog): a healthy
    robot holding, walking or turning latches no fault. The examples faulted on main:
    a hold's leak counted as 128 ticks of the judging tick's 10 ms (the window spanned
    2.2 s); a vent's bound from below raised by a reading's age of 4 ticks (70 ms with
    a 40 ms tick) as its path opened, 6 ticks' fall above where the chamber stood; on
    40 ms ticks a fill's bound raised by its reading's shortfall from the slowest fill
    as the reading aged 4 ticks (160 ms), 7.0 kPa above it, where the shut judged the
    reading by one tick's age (hold5 [3]: bound 33.4 kPa, reading 26.4, 6.9 allowed)."""
    b = _start(what, seed)
    b.slow_ticks(extra)
    b.run(6.0)                      # 600 board ticks
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= 38.0


def _drift(b, ch, kpa_s):
    """ch's reading drifts kpa_s per second of the board's clock from now on."""
    read = b.hal.read_pressures_pa
    clk = b.tw.clock
    t0 = clk.ticks_us()

    def f(out):
        read(out)
        if out[ch - 1] != INVALID_PA:
            out[ch - 1] += int(kpa_s * (clk.ticks_us() - t0) / 1000)
    b.hal.read_pressures_pa = f


def _latched_by(b, name):
    """Record the Safety method that called sensor_fault (the check that latched it)."""
    import sys
    saf = b.core.safety
    real = saf.sensor_fault
    seen = []

    def f(i):
        seen.append((i + 1, sys._getframe(1).f_code.co_name))
        return real(i)
    saf.sensor_fault = f
    return seen


def test_a_sensor_drifting_down_while_holding_on_slow_ticks_is_still_distrusted():
    """The hold check's own fault (tests/test_redteam.py: 0.3 kPa/s down while ch5 holds
    33 kPa, 39.2 kPa true without it), every 4th tick 40 ms: the windows' leak counts
    their time, and the drift still shows."""
    b = F.Bench()
    seen = _latched_by(b, "sensor_fault")
    b.slow_ticks((0, 0, 0, 3))
    _drift(b, 5, -0.3)
    b.channel(5, 33)
    b.run(8.0)
    assert b.core.safety.fault[4] == FAULT_SENSOR and (5, "_hold") in seen, seen
    assert b.peak_kpa[4] <= 38.0


@pytest.mark.parametrize("extra", [(0, 0, 0, 3), (3, 1)])
def test_an_offset_that_comes_in_as_a_vent_opens_on_slow_ticks_is_still_distrusted(extra):
    """The vent's bound from below's own fault (tests/test_redteam.py: ch5 held at 30
    kPa, VENT, -10 kPa at 150 kPa/s as the path opens: 41.1 kPa true at the next 33 kPa
    command without it), on slow ticks: _vent_low still latches it."""
    b = F.Bench()
    seen = _latched_by(b, "sensor_fault")
    b.slow_ticks(extra)
    b.channel(5, 30)
    b.run(1.5)
    start = F.drifting_offset(b, 5, -150.0, -10.0)
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    start()
    b.run(1.0)
    b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    b.run(0.05)
    b.channel(5, 33)
    b.run(1.5)
    assert b.core.safety.fault[4] == FAULT_SENSOR and (5, "_vent_low") in seen, seen
    assert b.peak_kpa[4] <= 38.0


@pytest.mark.parametrize("gait,seed,n", [(gaits.LEFT, 0, 3), (gaits.LEFT, 3, 4)])
def test_one_hal_read_hung_at_a_turns_half_phase_switch_latches_no_fault(gait, seed, n):
    """A healthy turn; at its half-phase switch (3.3 s, one tripod's chambers begin to
    vent) the HAL's read blocks 30-40 ms once, under the watchdog, the plant running on
    (red team round 8: 20 of 280 such runs latched SENSOR at _vent_low, a vent's bound
    from below raised by the blocked tick as its path opened)."""
    b = F.Bench(seed=seed)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(3.30)
    tw = b.tw
    read = b.hal.read_pressures_pa
    done = [0]

    def blocked(out):
        if not done[0]:
            done[0] = 1
            for _ in range(n):
                tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
        read(out)
    b.hal.read_pressures_pa = blocked
    b.run(4.0)
    assert done[0] and not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= 38.0


@pytest.mark.parametrize("gait, at, tick_ms", [(gaits.STAND, 200, 20), (gaits.WALK, 200, 30),
                                              (gaits.STAND, 120, 30)])
def test_a_healthy_robot_vented_on_20_to_30_ms_ticks_latches_no_fault(gait, at, tick_ms):
    """A board ticking at 20-30 ms (the emulated Pico's tick with a command: 15.7 ms
    mean, 34.3 ms max) vents a stand or a walk: the vent's pulses and settles run in
    ticks, so its time limit counts 100 Hz ticks, and a pulse's one-tick step over the
    band ends it (healthy single-leg chambers ran out of the vent's time near
    atmosphere and latched SENSOR: tools/redteam/attacks12.py slow_vent_sweep, 21 of
    81 runs at 10-30 ms)."""
    b = F.Bench(seed=0)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    tw = b.tw
    extra_us = (tick_ms - 10) * 1000
    for k in range(at + 300):   # every tick tick_ms of the board's clock and of the air
        tw.clock.advance_us(extra_us)
        tw.plant.step(extra_us / 1e6)
        if k == at:
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(0.01)
    s = b.core.safety
    assert not any(s.fault), list(s.fault)
    assert not any(s.ctrl.venting), list(s.ctrl.venting)
    assert max(abs(tw.plant.pressure_kpa[q]) for q in range(8)) < 2.5
