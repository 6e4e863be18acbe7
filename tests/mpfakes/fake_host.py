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
    """`sched` is flat: tick, start, end, tick, start, end, ... for the ticks that have
    bytes (data[start:end]), in tick order. With `echo`, every byte the firmware
    writes comes back to it at the next read, as on a tty that echoes or a
    half-duplex line."""

    def __init__(self, data, sched, out_size=65536, echo=False):
        self.data = data
        self.sched = sched
        self.j = 0                  # the next schedule entry
        self.k = 0                  # the tick (one readinto per tick)
        self.out = bytearray(out_size)
        self.n_out = 0
        self.echo = echo
        self.ring = bytearray(4096)
        self.r_head = 0
        self.r_tail = 0

    def readinto(self, buf):
        machine.maybe_fail("read")
        k = self.k
        self.k += 1
        n = 0
        room = len(buf)
        sched = self.sched
        j = self.j
        if j < len(sched) and sched[j] == k:
            a = sched[j + 1]
            b = sched[j + 2]
            self.j = j + 3
            while a < b and n < room:
                buf[n] = self.data[a]
                n += 1
                a += 1
        ring = self.ring
        while self.r_tail != self.r_head and n < room:
            buf[n] = ring[self.r_tail]
            self.r_tail = (self.r_tail + 1) & 4095
            n += 1
        return n

    def write(self, buf):
        machine.maybe_fail("write")
        n = len(buf)
        if self.echo:
            ring = self.ring
            for i in range(n):
                ring[self.r_head] = buf[i]
                self.r_head = (self.r_head + 1) & 4095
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
        room = 0x3FFFFFFF - self.now          # wrap without ever making a big int
        self.now = us - room - 1 if us > room else self.now + us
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
    """Sensor counts move while a valve is open: a fill as fast as a chamber fills alone
    on its pump (at least the calibration's fill_min_kpa_s, sorx.safety's slow-reading
    check), 128 counts (400 Pa) per tick on the two-leg channels 1-4, 256 on channels
    5-8; a vent 60 counts (about 190 Pa) per tick."""

    def __init__(self, valves, chips=((0x48, 0), (0x49, 4))):
        self.valves = valves        # the 16 valve pin ids, in order
        self.rates = (128, 128, 128, 128, 256, 256, 256, 256)

    def step(self):
        pins = machine.PINS
        c = machine.I2C.COUNTS
        for ch in range(8):
            addr = 0x48 if ch < 4 else 0x49
            k = ch & 3
            if pins[self.valves[2 * ch]].level:
                c[addr][k] += self.rates[ch]
            if pins[self.valves[2 * ch + 1]].level:
                c[addr][k] -= 60
