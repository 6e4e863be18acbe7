"""The twin senses on the board's schedule (sim2d/hal.py, ``sensor_board``): the board's
own ADS1115 driver polls the twin's chambers, so each channel's reading is fresh every
4th tick and one tick old when it arrives; without a board, every channel every tick."""
import pytest

from sorx.device.ads1115 import ADS1115
from sorx.safety import INVALID_PA
from sorx.sim2d import params as twin_params
from sorx.sim2d.hal import SimHAL


class Plant:
    def __init__(self):
        self.pressure_kpa = [0.0] * 8
        self.drop_kpa = None            # ideal tubing

    def command(self, valves, pumps):
        pass


def hal(board, **over):
    p = twin_params.make(dict({"sensor_board": board, "sensor_noise_kpa": 0.0}, **over))
    return SimHAL(Plant(), p)


def pressures(t):
    """A distinct pressure per channel and tick (kPa), 12-bit steps apart."""
    return [-40.0 + 3.0 * t + 0.5 * i for i in range(8)]


def history(h, ticks):
    """Per tick: what the core reads, with the chambers at pressures(t)."""
    out = []
    for t in range(ticks):
        h.plant.pressure_kpa[:] = pressures(t)
        buf = [0] * 8
        h.read_pressures_pa(buf)
        out.append((buf, h.sample_ages()))
    return out


def test_each_channel_is_read_every_4th_tick_one_tick_late():
    board, ideal = hal("pico_ads1115"), hal(None)
    assert all(isinstance(c, ADS1115) for c in board.chips) and len(board.chips) == 2
    got, want = history(board, 16), history(ideal, 16)
    assert all(a == [0] * 8 for _, a in want)           # no board: all fresh, now
    for t in range(4, 16):
        read, ages = got[t]
        for i in range(8):
            # the reading holds the chamber as it was `age` ticks ago
            assert 1 <= ages[i] <= 4
            assert read[i] == want[t - ages[i]][0][i], (t, i)
        # per tick each chip hands over one input, both the same (the driver's round
        # robin), and the four ages of a chip's inputs are 1..4
        assert sorted(ages[:4]) == sorted(ages[4:]) == [1, 2, 3, 4]
        assert ages[:4] == ages[4:]
        fresh = [i for i in range(8) if ages[i] == 1]
        assert len(fresh) == 2 and fresh[1] - fresh[0] == 4
        for i in range(8):                              # a reading changes only when fresh
            assert (read[i] != got[t - 1][0][i]) == (ages[i] == 1)


def test_a_sensor_fault_reaches_the_core_at_the_channels_next_read():
    h = hal("pico_ads1115")
    history(h, 5)
    buf = [0] * 8
    h.override_pa[6] = INVALID_PA                       # ch7's sensor fails now
    seen = None
    for t in range(6):
        h.read_pressures_pa(buf)
        if buf[6] == INVALID_PA and seen is None:
            seen = t + 1
    assert seen is not None and 2 <= seen <= 5          # its next conversion, then its read


def test_a_tick_shorter_than_a_conversion_is_refused():
    with pytest.raises(ValueError, match="longer than a conversion"):
        hal("pico_ads1115", tick_hz=1000)


def test_a_healthy_chamber_held_closed_on_the_boards_schedule_is_not_taken_for_a_drift():
    """The hold check compares two windows' mean readings; on the board's schedule a
    window holds a quarter of the fresh readings, so its mean is twice as noisy: with a
    margin that does not grow with how few readings were fresh, at the fit's sensor
    noise (0.6 kPa) a 30 kPa hold latches FAULT_SENSOR on a healthy chamber (seed 1)."""
    from sorx.pressure_control import PRESSURIZE
    from sorx.sim2d.twin import Twin
    # (the hold check's margin, on the twin without a tube: the default's 0.5 kPa drop
    # closes the fill short, and 30 s later the leak has it at 26.83 kPa true)
    tw = Twin(seed=1, params=dict(twin_params.profile("first"), sensor_noise_kpa=0.6))
    assert tw.params["sensor_board"] == "pico_ads1115"      # the board's schedule
    tw.core.set_channel(5, PRESSURIZE, 30000)
    tw.run(30.0)
    assert list(tw.core.safety.fault) == [0] * 8
    assert abs(tw.plant.pressure_kpa[4] - 30.0) < 3.0       # and it held
