"""A scripted host and a plant for the firmware tests, identical on both runtimes.

ScriptedStream hands the firmware, at each readinto (one per tick), the bytes that the
script schedules for that tick, and records what the firmware writes. FakeClock's
sleep_us moves time, lets the plant breathe (open valves move each channel's sensor
counts), runs the fake watchdog and records, per tick, whether any actuator pin was
high (`high[k]`). Both streams take the fake machine's fault plan ("read", "write").
All buffers are preallocated.
"""
import machine


class ScriptedStream:
    def __init__(self, data, starts, out_size=65536):
        self.data = data            # every scheduled byte, in order
        self.starts = starts        # starts[k]: offset of tick k's bytes; one more at the end
        self.k = 0
        self.out = bytearray(out_size)
        self.n_out = 0

    def readinto(self, buf):
        machine.maybe_fail("read")
        k = self.k
        self.k += 1
        if k + 1 >= len(self.starts):
            return 0
        a = self.starts[k]
        b = self.starts[k + 1]
        n = b - a
        if n > len(buf):
            n = len(buf)
        for i in range(n):
            buf[i] = self.data[a + i]
        return n

    def write(self, buf):
        machine.maybe_fail("write")
        n = len(buf)
        o = self.n_out
        if o + n > len(self.out):
            return
        for i in range(n):
            self.out[o + i] = buf[i]
        self.n_out = o + n


class FakeClock:
    def __init__(self, plant=None, start_us=0, pins=(), n_ticks=0):
        self.now = start_us & 0x3FFFFFFF
        self.plant = plant
        self.pins = pins              # actuator pin ids whose levels are recorded
        self.high = bytearray(n_ticks + 1)
        self.k = 0

    def ticks_us(self):
        return self.now

    def sleep_us(self, us):
        self.now = (self.now + us) & 0x3FFFFFFF
        machine.NOW_US[0] += us
        machine.WDT.check()
        if self.k < len(self.high):
            h = 0
            for p in self.pins:
                if machine.PINS[p].level:
                    h = 1
            self.high[self.k] = h
            self.k += 1
            machine.TICK[0] = self.k
        if self.plant is not None:
            self.plant.step()


class AdsPlant:
    """Sensor counts move 60 counts (about 190 Pa) per tick while a valve is open."""

    def __init__(self, valves, chips=((0x48, 0), (0x49, 4))):
        self.valves = valves        # the 16 valve pin ids, in order
        self.rate = 60

    def step(self):
        pins = machine.PINS
        c = machine.I2C.COUNTS
        for ch in range(8):
            addr = 0x48 if ch < 4 else 0x49
            k = ch & 3
            if pins[self.valves[2 * ch]].level:
                c[addr][k] += self.rate
            if pins[self.valves[2 * ch + 1]].level:
                c[addr][k] -= self.rate
