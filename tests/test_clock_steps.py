"""A board clock that steps back (an RTC-disciplined or reset clock source; a board's
ticks_us never does): each such tick counts one period, as a stopped clock's does, and
the firmware's wait for its next deadline lasts at most a period, so the tick is
never longer than the safety counts it (tools/redteam/attacks8.py clock_back_sweep:
23 of 36 healthy runs latched a false SENSOR fault with the clock stepping back 20 ms
or more)."""
import sys
from pathlib import Path

import pytest

import still_calibration
from sorx import gaits, protocol as P
from sorx.core import Core
from sorx.firmware import Firmware
from sorx.sim2d import faults as F

from fake_hal import FakeHAL
from host_script import Script

sys.path.insert(0, str(Path(__file__).parent / "mpfakes"))
from fake_host import FakeClock, ScriptedStream  # noqa: E402


@pytest.mark.parametrize("what,us,at_s", [("hold1", -20000, 0.24), ("walk", -2000000, 0.5),
                                          ("hold5", -20000, 0.5)])
def test_a_healthy_robot_whose_clock_steps_back_latches_no_fault(what, us, at_s):
    b = F.Bench()
    if what == "walk":
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
    else:
        b.channel(1 if what == "hold1" else 5, 33)
    b.run(at_s)
    b.tw.clock.advance_us(us)
    b.run(4.0)
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= 38.0


def test_a_clock_stepping_back_every_tick_still_shuts_the_fill_at_its_bound():
    """Each tick counts a period whatever the clock says: ch5's fill, its sensor frozen at
    0 kPa, with the clock 20 ms back every tick: the bound still shuts it."""
    b = F.Bench()
    tw = b.tw
    real = tw.step

    def step():
        tw.clock.advance_us(-20000)
        return real()
    b.hal.override_pa[4] = 0
    b.channel(5, 33)
    tw.step = step
    b.run(3.0)
    assert b.peak_kpa[4] <= 38.0, b.peak_kpa[4]


def test_the_firmware_waits_at_most_a_period_when_its_clock_steps_back():
    """The deadline is then seconds ahead: the wait is one period, and the ticks go on at
    their rate (a 2 s wait with the pumps as the last tick left them, counted as 10 ms
    by the safety, before)."""
    class Stepping(FakeHAL):
        reads = 0

        def read_pressures_pa(self, out):
            Stepping.reads += 1
            if Stepping.reads == 20:
                clock.now -= 2000000            # the clock steps 2 s back
            FakeHAL.read_pressures_pa(self, out)
    s = Script()
    s.send(0, P.HELLO)
    s.heartbeats(1, 60)
    clock = FakeClock(start_us=5000000)
    core = Core(Stepping(), clock, still_calibration.load(), command_timeout_ms=500)
    data, sched = s.build(60)
    stream = ScriptedStream(data, sched, out_size=1 << 20)
    fw = Firmware(core, stream, clock, tick_hz=100, telemetry_hz=10)
    waits = []

    def sleep_us(us):
        waits.append(us)
        clock.sleep_us(us)
    assert fw.run(sleep_us, max_ticks=60) == 60
    assert max(waits) <= fw.period_us, max(waits)
    assert len(waits) >= 55
