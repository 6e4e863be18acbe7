"""A fake HAL that runs on CPython and MicroPython alike: readings are set by the
test, actuator writes are counted and kept. Allocation-free in both methods."""


class FakeHAL:
    def __init__(self, n_channels=8, n_valves=16, n_pumps=6):
        self.readings_pa = [0] * n_channels
        self.valves = bytearray(n_valves)
        self.pumps = bytearray(n_pumps)
        self.reads = 0
        self.writes = 0

    def read_pressures_pa(self, out):
        r = self.readings_pa
        for i in range(len(out)):
            out[i] = r[i]
        self.reads += 1

    def write_actuators(self, valves, pumps):
        v = self.valves
        for i in range(len(valves)):
            v[i] = valves[i]
        p = self.pumps
        for i in range(len(pumps)):
            p[i] = pumps[i]
        self.writes += 1
