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
    """Sensor counts move while a valve is open, at about the twin's rates (within the
    calibration's fill_min_kpa_s, fill_below_kpa_s and vent_kpa_s, which sorx.safety
    checks): a fill alone on its pump 800 Pa a tick from atmosphere up on channels
    5-8 (a chamber near its minimum volume, below -5 and -10 kPa, fills faster), a
    vent 400 Pa a tick above atmosphere (faster below it), shared by the vents open
    on its pump; half of each on the two-leg channels 1-4. Integers: it steps inside
    heap-locked ticks. 1 count is 3.125 Pa (128 counts 400 Pa), 16000 counts at
    atmosphere."""

    def __init__(self, valves, chips=((0x48, 0), (0x49, 4))):
        self.valves = valves        # the 16 valve pin ids, in order
        self.vents = bytearray(3)   # open vent valves per vacuum pump (ch1+3, 2+4, 5-8)

    def step(self):
        pins = machine.PINS
        c = machine.I2C.COUNTS
        n = self.vents
        n[0] = n[1] = n[2] = 0
        for ch in range(8):
            if pins[self.valves[2 * ch + 1]].level:
                n[(ch & 1) if ch < 4 else 2] += 1
        for ch in range(8):
            addr = 0x48 if ch < 4 else 0x49
            k = ch & 3
            p = (c[addr][k] - 16000) * 25 // 8          # Pa
            two = ch < 4
            if pins[self.valves[2 * ch]].level:
                r = 5500 if p < -10000 else 1600 if p < -5000 else 800
                c[addr][k] += (r >> 1 if two else r) * 8 // 25
            if pins[self.valves[2 * ch + 1]].level:
                r = 1200 if p < -10000 else 800 if p < -5000 else 500 if p < 0 else 400
                r = (r >> 1 if two else r) // n[(ch & 1) if ch < 4 else 2]
                c[addr][k] -= r * 8 // 25
