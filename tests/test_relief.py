"""A chamber that a pump the board does not run is filling (its pin low, a MOSFET
failed short, behind a fill valve stuck open) stays at or below its limit + 2 kPa on
the twin running the board's own Firmware, judged by the twin's TRUE pressure (issue
21; tools/redteam/attacks6.py relief_ratchet, relief_then, boot_ghost print the
figures)."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx.sim2d import faults as F, params as twin_params

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def _ghost(b, ch, mark=True):
    """ch's pressure pump runs whatever its pin says and ch's fill valve sticks open."""
    F.ghost_pump(b, ch)
    if mark:
        b.mark_fault()


@settings(max_examples=3, deadline=None, derandomize=True)
@given(at_s=st.sampled_from([5.2, 5.3, 5.5]))
def test_an_over_limit_vent_takes_its_vacuum_pump_from_the_gaits_end(at_s):
    """ch6's ghost fill as the walk pressurizes it: the over-limit vent opens its vacuum
    path while the gait's end vents ch5/ch7/ch8 on the same vacuum pump; sharing it
    for the 0.2 s before the relief took it cost 39.2 kPa true (at 5.2 s)."""
    b = F.Bench()
    b.walk()
    b.run(at_s)
    _ghost(b, 6)
    b.run(4.0)
    assert b.peak_kpa[5] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[5]


@settings(max_examples=3, deadline=None, derandomize=True)
@given(ch_flows=st.sampled_from([(8, 35.0, 100.0), (8, 25.0, 80.0), (6, 30.0, 80.0)]))
def test_a_relief_that_falls_slowly_keeps_its_vacuum_path(ch_flows):
    """A weaker vacuum pump, or a stronger pump the board does not run, walking: the
    relief's reading falls slower than two follow steps in 0.3 s (or sits over the
    limit with the path open, ch8 at 25 l/min: 37.5 kPa is the physics); a pause that
    closed the path on a reading that moved ratcheted the chamber up (43.3 and 48.1 kPa
    true). Only a reading that stands still pauses (tests/test_twin.py: a stuck one)."""
    ch, vacuum, pump = ch_flows
    b = F.Bench(params={"vacuum_flow": vacuum, "pump_flow": pump})
    b.walk()
    b.run(2.0)
    _ghost(b, ch)
    b.run(5.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]


@pytest.mark.parametrize("seed", [0, 3])
def test_a_fast_ghost_fill_on_the_fitted_pneumatics_is_vented_before_its_reading_passes(seed):
    """ch8 behind a stronger pump the board does not run (100 l/min), a weaker vacuum
    pump (35), on the fitted pneumatics (profile fit) at 0.4 kPa of sensor noise: the
    shut chamber rose 0.5 kPa a tick, its reading (sampled every 4 ticks) sat under the
    limit one sample and 1.5 kPa over it the next, and the vacuum took 3 ticks more
    to turn it: 39.0 kPa true. A shut chamber whose next reading passes the limit is
    vented as one over it."""
    q = dict(twin_params.profile("fit"), sensor_noise_kpa=0.4, vacuum_flow=35.0,
             pump_flow=100.0)
    b = F.Bench(seed, params=q)
    b.walk()
    b.run(2.0)
    _ghost(b, 8)
    b.run(5.0)
    assert b.peak_kpa[7] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[7]


def _rail_at_50_kpa(monkeypatch):
    """The twin's board sensors with the high rail at 50 kPa (the emulated Pico's board
    file; the twin's own rails sit at the ADC's ends)."""
    init = F.BoardSensorsHAL.__init__

    def at_50(self, *a, **k):
        init(self, *a, **k)
        t, s = self.cfg["transfer"], self.cfg["sensors"]
        self.sensors.conv.hi = int((t["zero_v"] + 50.0 / t["kpa_per_volt"])
                                   / s["full_scale_v"] * 65535)
    monkeypatch.setattr(F.BoardSensorsHAL, "__init__", at_50)


@settings(max_examples=2, deadline=None, derandomize=True)
@given(start_kpa=st.sampled_from([55.0, 65.0]))
def test_a_boot_reading_past_the_rail_is_vented_not_skipped(start_kpa):
    """Power-on (a watchdog reset mid-relief) with ch6 past the 50 kPa rail, a pump the
    board does not run behind its stuck fill valve: the boot vent took the rail for "no
    reading", ran nothing on it, and the chamber reached the pump's stall (68.7 kPa true
    after the walk). It vents, past its time the core takes it in a relief, and the
    walk's ch6 stays under its limit."""
    import _pytest.monkeypatch
    mp = _pytest.monkeypatch.MonkeyPatch()
    try:
        _rail_at_50_kpa(mp)
        start = [0.0] * 8
        start[5] = start_kpa
        b = F.Bench(boot=True, start_kpa=start, before_boot=lambda b: _ghost(b, 6, False),
                    board_overrides={"boot_vent_s": 1.0})
    finally:
        mp.undo()
    assert b.boot_left == [5] and b.core.safety.relief[5]
    assert max(b.boot_peak_kpa) <= start_kpa + 0.5, b.boot_peak_kpa
    b.walk()
    b.run(3.0)
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa


class _LateHAL:
    """A board whose channels have no reading until their ADS1115 input has been
    converted (one input a poll: ch6, its chip's second, from the second read), ch6
    past its high rail (`over_rail`), beside seven chambers at atmosphere."""

    def __init__(self, first_read):
        self.reads = 0
        self.first_read = first_read
        self.writes = []

    def read_pressures_pa(self, out):
        from sorx.safety import INVALID_PA
        self.reads += 1
        for i in range(8):
            out[i] = INVALID_PA if self.reads < self.first_read or i == 5 else 0

    def over_rail(self, i):
        return 1 if i == 5 and self.reads >= self.first_read else 0

    def write_actuators(self, valves, pumps):
        self.writes.append((bytes(valves), bytes(pumps)))


@settings(max_examples=3, deadline=None, derandomize=True)
@given(first_read=st.sampled_from([2, 3, 4]))
def test_the_boot_vent_waits_for_every_input_s_first_reading(first_read):
    """An ADS1115 converts its four inputs one a poll: at the boot vent's first read
    three of each chip's channels have no reading yet, and the vent, seeing nothing to
    do, ended there (the emulated Pico: ch6 left at its pump's stall, 69.0 kPa true).
    It reads until every input has been converted, and vents ch6 past its rail."""
    from sorx.device import board_config
    cfg = board_config.load(str(board_config.__file__).replace(
        "board_config.py", "boards/pico_ads1115.json"))
    vin, pin_, vout, pout, nv, npumps = board_config.actuator_map(cfg)
    hal = _LateHAL(first_read)
    left = board_config.boot_vent(hal, cfg, lambda ms: None)
    assert left == [5]
    valves, pumps = hal.writes[-1]
    assert valves[vout[5]] and pumps[pout[5]]


@settings(max_examples=4, deadline=None, derandomize=True)
@given(case=st.sampled_from([(5, 25.0, -8.0), (5, 20.0, -10.0), (6, 25.0, -6.0),
                             (8, 25.0, -8.0)]))
def test_a_reading_that_steps_down_rests_where_it_stepped_to(case):
    """A shut chamber holding, a pump the board does not run fills it through its stuck
    fill valve and, as it starts, the sensor's offset steps down (the sensor fault
    latches): its rest was left at the held reading, falling 20 Pa a tick, and the
    chamber filled 13 kPa before the reading rose two follow steps past it (38.5 kPa
    true, tools/redteam/attacks6.py one 17). The rest is taken afresh where it stepped."""
    ch, hold, offset = case
    b = F.Bench(seed=2)
    b.channel(ch, hold)
    b.run(1.0)
    _ghost(b, ch)
    b.distort("offset", ch, offset)
    b.run(3.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    assert b.core.safety.fault[ch - 1] == 2           # FAULT_SENSOR


def _weak_ghost(b, ch, frac):
    """ch's pressure pump runs at frac of its flow while its pin is low (a MOSFET half
    on) and ch's fill valve sticks open: the chamber rises slowly, shut."""
    pl = b.plant
    i = ch - 1
    j = pl.pump_in[i]
    pl.stick_valve(pl.valve_in[i], 1)
    step = pl.step

    def s(dt):
        step(dt)
        if not pl.pumps[j]:
            p = pl.pressure_kpa
            p[i] += (frac * pl.p["pump_flow"] * max(0.0, 1 - p[i] / pl.p["pump_stall_kpa"])
                     * dt / pl.volume[i])
    pl.step = s


@settings(max_examples=2, deadline=None, derandomize=True)
@given(frac=st.sampled_from([0.05, 0.1, 0.15, 0.2]), gain=st.sampled_from([0.9, 0.95]))
@example(frac=0.1, gain=0.9)
@example(frac=0.2, gain=0.9)
def test_a_slow_rise_of_a_chamber_held_shut_is_relieved_before_two_follow_steps(frac, gain):
    """ch5 held at 25 kPa, then told 33 behind a sensor gain of 0.9 (which passes for
    healthy: the 33 kPa hold is 36.2 kPa true), a pump the board does not run filling
    it at a tenth (a fifth) of its flow behind its stuck fill valve: one reading had to
    stand two follow steps above a rest that follows it up at 2 kPa/s, 39.7 kPa true
    (tools/redteam/attacks6.py weak_ghost 0.1 5 hold 1 10 3.0 gain0.9); the running
    mean of its readings a follow step above its lowest began the relief, 38.5 kPa
    true at a fifth (weak_ghost 0.2 ...): the mean starts from the readings' top as
    the valves close, its lowest is taken from _EMA_SETTLE ticks after, and it may
    rise _EMA_MIN_PA (2/3 of a follow step) where the sensor is quiet."""
    b = F.Bench()
    b.channel(5, 25.0)
    b.run(3.0)
    _weak_ghost(b, 5, frac)
    b.distort("gain", 5, gain)
    b.mark_fault()
    b.channel(5, 33.0)
    b.run(4.0)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
    assert b.core.safety.fault[4] == 2 and b.true_kpa(4) < 30.0
