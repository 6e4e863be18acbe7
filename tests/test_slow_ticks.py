"""Occasional slow ticks (each under the 70 ms watchdog) on a healthy robot (issue 21):
a tick that runs long gives every check a longer interval, and the readings' age,
counted in ticks, then spans more time; the checks count the time the last ticks
took (Safety._aged, _slow_us) and a shut chamber's wait lasts lead_s in ticks too,
so no healthy chamber is faulted (tools/redteam/attacks6.py healthy 10 0 5 10: 6 of
10 robots faulted without it, none with it)."""
import pytest

from sorx import gaits, protocol as P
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
