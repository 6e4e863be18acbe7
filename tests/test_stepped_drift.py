"""Stepped fills behind a sensor that drifts or shares its pump (issue 21, red team
11): a gain that walks low while the commands step up (its fall comes while the
chamber is closed between steps: Safety.win_e takes it from the carried lead), a low
gain stepped up together with a channel of the same pump (the window's share as the
pump's open paths change: Safety.win_sh), and a gain and an offset each under its own
check's threshold (the bound counts from the chamber's lower bound). Judged by the
twin's TRUE pressure (limit 36 + 2 kPa) and, once a fault is latched, by the pins: the
channel's fill path closed. tools/redteam/attacks11.py stairs_plus_sweep ... drift,
shared_stairs_sweep and attacks10.py gain_offset_sweep print the sweeps."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx.safety import INVALID_PA
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0
TOP_KPA = 33.0
HOLD_S = 1.5


def _walk_in(b, ch, g_end, off_kpa, ramp_s):
    """From now on ch's reading is its chamber's times a gain walking from 1 to g_end,
    plus an offset walking from 0 to off_kpa, both over ramp_s."""
    i = ch - 1
    n = [0]
    tick_s = b.tw.tick_us / 1e6

    def f(out):
        if out[i] != INVALID_PA:
            x = min(1.0, n[0] * tick_s / ramp_s)
            n[0] += 1
            out[i] = int(out[i] * (1.0 + (g_end - 1.0) * x) + off_kpa * 1000 * x)
    F.wrap_read(b, f)


def _judge(b, chans):
    s = b.core.safety
    for ch in chans:
        i = ch - 1
        assert b.peak_kpa[i] <= LIMIT_KPA + MARGIN_KPA, (ch, b.peak_kpa[i], list(s.fault))
        if s.fault[i]:
            pl = b.plant
            assert not (pl.valves[pl.valve_in[i]] and pl.pumps[pl.pump_in[i]]), ch


def _stairs(b, chans, step_kpa):
    k = 0.0
    while k < TOP_KPA:
        k = min(TOP_KPA, k + step_kpa)
        for ch in chans:
            b.channel(ch, k)
        b.run(HOLD_S)
    b.run(3.0)


@settings(max_examples=3, deadline=None)
@example(ch=3, g_end=0.8, step_kpa=3.0, off_kpa=0.0)
@example(ch=7, g_end=0.7, step_kpa=5.0, off_kpa=0.0)
@example(ch=3, g_end=0.85, step_kpa=3.0, off_kpa=-2.0)
@given(ch=st.sampled_from((1, 3, 5, 7)), g_end=st.floats(0.7, 0.85),
       step_kpa=st.sampled_from((3.0, 5.0)), off_kpa=st.sampled_from((0.0, -2.0)))
def test_a_gain_drifting_low_while_the_commands_step_up_keeps_the_chamber_in_bounds(
        ch, g_end, step_kpa, off_kpa):
    """Red team 11: a gain walking from 1.0 to 0.7-0.85 over the staircase (told 0 ->
    33 kPa, 3-5 kPa every 1.5 s): 39.0 kPa true (40.5 with an offset walking to -2 kPa
    beside it), mostly no fault."""
    b = F.Bench()
    n_steps = -(-int(TOP_KPA) // int(step_kpa))
    _walk_in(b, ch, g_end, off_kpa, n_steps * HOLD_S)
    _stairs(b, (ch,), step_kpa)
    _judge(b, (ch,))


@settings(max_examples=3, deadline=None)
@example(chans=(1, 3), gain=0.8, step_kpa=5.0)
@given(chans=st.sampled_from(((1, 3), (3, 1), (5, 7), (7, 5), (1, 2, 3, 4), (5, 6, 7, 8))),
       gain=st.floats(0.75, 0.82), step_kpa=st.sampled_from((3.0, 5.0)))
def test_a_low_gain_stepped_up_beside_a_channel_of_its_pump_keeps_the_chamber_in_bounds(
        chans, gain, step_kpa):
    """Red team 11: ch1's gain 0.8 told up in 5 kPa steps with ch3 (pump 1): 40.0 kPa
    true, no fault, where alone it latched at 34.4."""
    b = F.Bench()
    b.distort("gain", chans[0], gain)
    _stairs(b, chans, step_kpa)
    _judge(b, chans[:1])


@settings(max_examples=4, deadline=None)
@example(ch=1, gain=0.9, off_kpa=-2.2)
@given(ch=st.sampled_from((1, 3, 5, 7)), gain=st.sampled_from((0.88, 0.9, 0.92)),
       off_kpa=st.floats(-2.5, -1.5))
def test_a_gain_and_an_offset_each_under_its_check_keep_one_command_in_bounds(
        ch, gain, off_kpa):
    """Red team 10's 1b: a gain of 0.9, then an offset of -2.2 kPa at rest (at
    atmosphere), then 33 kPa: 38.2 kPa true, no fault. (Gains between these, 0.895 on
    ch1, reach 38.0 with or without the offset: the gain's own band, a fill its bound
    ends; docs/firmware-safety.md, What it does not cover.)"""
    b = F.Bench()
    b.run(1.0)
    b.distort("gain", ch, gain)
    b.run(0.5)
    b.distort("offset", ch, off_kpa)
    b.run(1.0)
    b.channel(ch, TOP_KPA)
    b.run(4.0)
    _judge(b, (ch,))


def test_a_healthy_pair_on_one_pump_told_up_together_latches_nothing():
    """The share's mend costs healthy robots nothing: four channels of pump 2 told up
    together in 5 kPa steps (their shares change as each fill shuts)."""
    b = F.Bench()
    _stairs(b, (5, 6, 7, 8), 5.0)
    assert not any(b.core.safety.fault), list(b.core.safety.fault)
    assert max(b.peak_kpa) <= LIMIT_KPA, b.peak_kpa


STAIRS_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
hal.age_ticks = bytearray((1, 4, 1, 1, 1, 1, 1, 1))   # (ch2 on the ADS1115's schedule)
clock = ManualClock((1 << 30) - 1000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
r = hal.readings_pa
v = hal.valves
s = core.safety

def step():
    clock.advance_us(10000)
    if v[0]:
        r[0] += 300                 # ch1 fills beside ch2 (pump 1: the share changes)
    if v[2]:
        r[1] += 400                 # ch2 fills
    elif r[1] > 0:
        # closed: it leaks (tau 60 s), and its reading falls 15 Pa a tick more (a
        # gain that drifts while the chamber holds between the steps)
        r[1] -= r[1] // 6000 + 15
    core.tick()

for k in range(10):
    step()
lowest = s.win_c0
micropython.heap_lock()
try:
    k = 0
    while k < 33000 and not s.fault[1]:
        k += 5000
        core.set_channel(1, 1, k - 1000)
        core.set_channel(2, 1, k)
        for t in range(150):
            step()
            if s.win_c[1] < lowest:
                lowest = s.win_c[1]
finally:
    micropython.heap_unlock()
print(list(s.fault), lowest, s.win_c0)
"""


@pytest.mark.micropython
def test_stepped_fills_beside_a_shared_pump_allocate_nothing_in_micropython():
    """Under heap_lock: ch2 told up in 5 kPa steps beside ch1 (pump 1), its reading
    falling between the steps; the fall is taken from its carried lead (win_e) and the
    share's changes run (win_sh)."""
    import mpy
    out, _ = mpy.run(STAIRS_TICKS)
    fl, rest = out.split("]")
    faults = [int(x) for x in fl.strip("[ ").split(",")]
    lowest, c0 = (int(x) for x in rest.split())
    assert lowest < c0, out                 # (the fall came off the lead)
    assert faults[2:] == [0] * 6, out
