"""The twin's HAL: the same two methods a board's HAL has, over the simulated plant.

Readings are the board's end of each tube (the chamber plus the tube's drop, see
pneumatics.py), with sensor noise (from a seeded table, so runs repeat bit for bit) and the
ADC's quantization, and are handed to the core in integer pascals.

Sensor faults a test injects: ``override_pa[i] = v`` makes channel i read v whatever
the chamber holds; ``freeze(i)`` holds channel i at its next reading (a stuck sensor).
"""
import math
import random


class SimHAL:
    def __init__(self, plant, params, seed=0, noise_table=4096):
        self.plant = plant
        rng = random.Random(seed)
        sigma = params["sensor_noise_kpa"]
        self._noise = [rng.gauss(0.0, sigma) for _ in range(noise_table)]
        self._n_noise = noise_table
        self._noise += self._noise[:64]     # a read never has to wrap inside the table
        self._k = 0
        lo, hi = params["adc_span_kpa"]
        self._lo, self._hi = lo, hi
        self._lsb = (hi - lo) / (1 << params["adc_bits"])
        # each ADC count's reading in Pa (the middle of its step)
        self._top_count = (1 << params["adc_bits"]) - 1
        self._counts_pa = [int((lo + (c + 0.5) * self._lsb) * 1000.0 + 0.5)
                           for c in range(self._top_count + 1)]
        self.override_pa = {}   # channel index -> reading forced by a test (sensor faults)
        self._freeze = []       # channels to hold at their next reading

    def freeze(self, i):
        """Channel i reads, from its next reading on, that reading forever."""
        self._freeze.append(i)

    def read_pressures_pa(self, out):
        p = self.plant.pressure_kpa
        drop = self.plant.drop_kpa
        if drop is not None:
            p = [a + b for a, b in zip(p, drop)]
        noise = self._noise
        k = self._k
        lo, lsb, counts, top = self._lo, self._lsb, self._counts_pa, self._top_count
        floor = math.floor      # int() would truncate; below 0 both are clamped to 0
        for i in range(len(out)):
            c = floor((p[i] + noise[k + i] - lo) / lsb)
            if c < 0:                   # the sensor saturates at its span
                c = 0
            elif c > top:
                c = top
            out[i] = counts[c]
        k += len(out)
        if k >= self._n_noise:
            k -= self._n_noise
        self._k = k
        if self._freeze:
            for i in self._freeze:
                self.override_pa[i] = out[i]
            self._freeze = []
        if self.override_pa:
            for i, v in self.override_pa.items():
                out[i] = v

    def write_actuators(self, valves, pumps):
        self.plant.command(valves, pumps)
