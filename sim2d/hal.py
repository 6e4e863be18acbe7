"""The twin's HAL: the same two methods a board's HAL has, over the simulated plant.

Readings are the board's end of each tube (the chamber plus the tube's drop, see
pneumatics.py), with sensor noise (from a seeded table, so runs repeat bit for bit) and the
ADC's quantization, and are handed to the core in integer pascals.

With the twin's ``sensor_board`` set (a board file under device/boards), the
chambers are sampled on that board's own schedule: on an ADS1115 board the board's
own driver (device/ads1115.py) polls the twin's chambers as it polls its chips: each
tick every chip hands over the conversion it started on the last tick and starts its
next input, so a channel is fresh every fourth tick and its reading is one tick old
when it arrives (``sample_ages``). Unset (the default), or an analog board: every
channel is sampled every tick.

Sensor faults a test injects act at the sensor, so they reach the core through the
same schedule: ``override_pa[i] = v`` makes channel i's sensor read v whatever the
chamber holds; ``freeze(i)`` holds channel i's sensor at its next sample (a stuck
sensor).
"""
import json
import math
import os
import random

from sorx.device.ads1115 import ADS1115
from sorx.safety import INVALID_PA

_BOARDS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                       "device", "boards")
_SPS_860_SLOW_US = 1292     # an 860 SPS conversion at the data rate's -10 % (datasheet)


def board_sensors(name):
    """The `sensors` section of the board file device/boards/NAME.json."""
    with open(os.path.join(_BOARDS, name + ".json")) as f:
        return json.load(f)["sensors"]


class _ChipBus:
    """The twin's chambers behind a board's ADS1115s, as the driver's I2C sees them:
    a config write with OS=1 starts a conversion of its input, which samples that
    chamber's sensor; a conversion-register read hands that sample over. A conversion
    (1.29 ms at most) ends well inside the twin's tick, so a read on the next tick
    always finds it done."""

    def __init__(self, hal, chips):
        self.hal = hal
        self.channels = {}        # addr -> the channel index behind each input
        self.conv = {}            # addr -> (channel, sample Pa): the conversion register
        for c in chips:
            self.channels[c["addr"]] = [ch - 1 for ch in c["channels"]] + [None] * (
                4 - len(c["channels"]))
            self.conv[c["addr"]] = (None, INVALID_PA)

    def writeto(self, addr, buf):
        if buf[0] == 1 and buf[1] & 0x80:           # config, OS=1: a conversion starts
            i = self.channels[addr][((buf[1] >> 4) & 7) - 4]
            self.conv[addr] = (i, self.hal.sample(i) if i is not None else INVALID_PA)

    def readfrom_mem_into(self, addr, reg, buf):
        i, v = self.conv[addr]
        if i is not None:
            self.hal.held_pa[i] = v
            self.hal.sampled_tick[i] = self.hal.ticks - 1
        buf[0] = buf[1] = 0


class SimHAL:
    def __init__(self, plant, params, seed=0, noise_table=4096):
        self.plant = plant
        rng = random.Random(seed)
        sigma = params["sensor_noise_kpa"]
        self._noise = [rng.gauss(0.0, sigma) for _ in range(noise_table)]
        self._n_noise = noise_table
        self._k = 0
        lo, hi = params["adc_span_kpa"]
        self._lo, self._hi = lo, hi
        self._lsb = (hi - lo) / (1 << params["adc_bits"])
        # each ADC count's reading in Pa (the middle of its step)
        self._top_count = (1 << params["adc_bits"]) - 1
        self._counts_pa = [int((lo + (c + 0.5) * self._lsb) * 1000.0 + 0.5)
                           for c in range(self._top_count + 1)]
        self.override_pa = {}   # channel index -> reading forced by a test (sensor faults)
        self._freeze = []       # channels to hold at their next sample
        n = len(plant.pressure_kpa)
        self.held_pa = [0] * n          # what each channel's last conversion read
        self.ticks = 0                  # read_pressures_pa calls (the board's ticks)
        self.sampled_tick = [0] * n     # the tick whose chamber each reading sampled
        self.age_ticks = bytearray(n)   # the core's view of sample_ages (the board's)
        board = params["sensor_board"]
        s = board_sensors(board) if board else {"kind": "every tick"}
        self.chips = []
        self._where = None
        if s["kind"] == "ads1115":
            if 1e6 / params["tick_hz"] < _SPS_860_SLOW_US:
                raise ValueError("the twin's ADS1115s need a tick longer than a conversion "
                                 "(%d us), got %g Hz" % (_SPS_860_SLOW_US, params["tick_hz"]))
            bus = _ChipBus(self, s["chips"])
            self._where = [None] * n
            for c in s["chips"]:
                chip = ADS1115(bus, c["addr"], s["full_scale_v"])
                self.chips.append(chip)
                for k, ch in enumerate(c["channels"]):
                    self._where[ch - 1] = (chip, k)
            for _ in range(4):          # one round, as the board's boot zero reads them
                self._poll()

    def freeze(self, i):
        """Channel i's sensor reads, from its next sample on, that sample forever."""
        self._freeze.append(i)

    def sample(self, i):
        """Channel i's sensor now: the chamber with noise, quantized (or a fault's).
        Each sample takes the noise table's next value, a fault's too."""
        k = self._k
        p = self.plant.pressure_kpa[i]
        drop = self.plant.drop_kpa
        if drop is not None:            # the tube between the chamber and the board
            p += drop[i]
        c = math.floor((p + self._noise[k] - self._lo) / self._lsb)
        self._k = k + 1 if k + 1 < self._n_noise else 0
        if c < 0:                       # the sensor saturates at its span
            c = 0
        elif c > self._top_count:
            c = self._top_count
        v = self.override_pa.get(i)
        if v is None:
            v = self._counts_pa[c]
        if i in self._freeze:
            self.override_pa[i] = v
            self._freeze.remove(i)
        return v

    def sample_ages(self):
        """Per channel, how many ticks ago the chamber its reading holds was sampled."""
        if self._where is None:
            return [0] * len(self.sampled_tick)
        return [self.ticks - t for t in self.sampled_tick]

    def _poll(self):
        self.ticks += 1
        for c in self.chips:
            c.poll()

    def read_pressures_pa(self, out):
        if self._where is None:                     # every channel now
            self._read_all(out)
            return
        self._poll()
        held = self.held_pa
        where = self._where
        ages = self.age_ticks
        for i in range(len(out)):
            chip, k = where[i]
            out[i] = held[i] if chip.ok[k] else INVALID_PA
            ages[i] = chip._age[k] + 1          # as device/pressure_sensors.py

    def _read_all(self, out):
        """sample() of every channel, inline (the twin's every tick)."""
        self.ticks += 1
        p = self.plant.pressure_kpa
        drop = self.plant.drop_kpa
        if drop is not None:
            p = [a + b for a, b in zip(p, drop)]
        noise = self._noise
        k = self._k
        lo, lsb, counts, top = self._lo, self._lsb, self._counts_pa, self._top_count
        floor = math.floor      # int() would truncate; below 0 both are clamped to 0
        n = len(out)
        if k + n > self._n_noise:                   # (a read that wraps the table)
            for i in range(n):
                out[i] = self.sample(i)
        else:
            for i in range(n):
                c = floor((p[i] + noise[k + i] - lo) / lsb)
                if c < 0:                   # the sensor saturates at its span
                    c = 0
                elif c > top:
                    c = top
                out[i] = counts[c]
            k += n
            self._k = k if k < self._n_noise else k - self._n_noise
            if self._freeze:
                for i in self._freeze:
                    self.override_pa[i] = out[i]
                self._freeze = []
            if self.override_pa:
                for i, v in self.override_pa.items():
                    out[i] = v

    def write_actuators(self, valves, pumps):
        self.plant.command(valves, pumps)
