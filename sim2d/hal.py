"""The twin's HAL: the same two methods a board's HAL has, over the simulated plant.

Readings get sensor noise (from a seeded table, so runs repeat bit for bit) and the
ADC's quantization, and are handed to the core in integer pascals.
"""
import random


class SimHAL:
    def __init__(self, plant, params, seed=0, noise_table=4096):
        self.plant = plant
        rng = random.Random(seed)
        sigma = params["sensor_noise_kpa"]
        self._noise = [rng.gauss(0.0, sigma) for _ in range(noise_table)]
        self._k = 0
        lo, hi = params["adc_span_kpa"]
        self._lo, self._hi = lo, hi
        self._lsb = (hi - lo) / (1 << params["adc_bits"])
        self.override_pa = {}   # channel index -> reading forced by a test (sensor faults)

    def read_pressures_pa(self, out):
        p = self.plant.pressure_kpa
        noise = self._noise
        k = self._k
        lo, top, lsb = self._lo, self._hi - self._lsb, self._lsb
        n = len(noise)
        for i in range(len(out)):
            v = p[i] + noise[k]
            k += 1
            if k == n:
                k = 0
            if v < lo:                  # the sensor saturates at its span
                v = lo
            elif v > top:
                v = top
            out[i] = int((lo + (int((v - lo) / lsb) + 0.5) * lsb) * 1000.0 + 0.5)
        self._k = k
        if self.override_pa:
            for i, v in self.override_pa.items():
                out[i] = v

    def write_actuators(self, valves, pumps):
        self.plant.command(valves, pumps)
