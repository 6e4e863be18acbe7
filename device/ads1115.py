"""ADS1115 16-bit I2C ADC, round robin over its four inputs without blocking.

Each call to `poll()` reads the conversion that the previous call started and then
starts the next input, so one call per tick costs two short I2C transfers and never
waits for a conversion (1.2 ms at 860 SPS). With four inputs each is fresh every 4
ticks.

A reading is only ever filed under the input whose conversion was started: the mux
advances only once a conversion has started. A bus error costs a stale reading, not
the input: a failed read leaves that input's last value (its age grows: the core's
safety bounds what an old reading hides) and a failed config write starts nothing
(the next poll starts the input after it); an input not read for `_STALE` polls is
invalid, and a chip none of whose transfers succeeds for _DEAD polls in a row is off
the bus: all four of its inputs are invalid at once (the core then closes their
channels: on the emulated Pico a dead bus mid-fill held the pins on for 8 slow
ticks, 130-200 ms, of readings that aged unseen). One glitch invalidates none.
Buffers are preallocated; nothing allocates after construction. The config write
is one plain `writeto` of a prebuilt [register, hi, lo] buffer: the rp2 port's
`writeto_mem` allocates a buffer per call (MemoryError in a heap-locked tick, found on
the emulated Pico).
"""
try:
    from micropython import const
except ImportError:      # CPython: the twin's HAL polls its chambers with this driver
    def const(x):
        return x

_REG_CONV = const(0)
_REG_CFG = const(1)
_STALE = const(8)
_DEAD = const(2)
STALE_POLLS = _STALE          # (the name, for a caller's ageing: device/fast_sensors.py)
_PGA = {6.144: 0, 4.096: 1, 2.048: 2, 1.024: 3, 0.512: 4, 0.256: 5}


class ADS1115:
    def __init__(self, i2c, addr=0x48, full_scale_v=4.096, bufs=None):
        if full_scale_v not in _PGA:
            raise ValueError("ADS1115 full scale must be one of %s V" % sorted(_PGA))
        self.i2c = i2c
        self.addr = addr
        if bufs is None:
            bufs = ([0, 0, 0, 0], [False] * 4, bytearray(4))
        # (bufs: a caller's views of 4 entries each, so that its conversion of every
        # chip's inputs reads flat buffers: device/pressure_sensors.py)
        self.value = bufs[0]          # last counts of each input (single-ended: 0..32767)
        self.ok = bufs[1]
        self._age = bufs[2]           # polls since each input was last read
        for k in range(4):
            self.value[k] = 0
            self.ok[k] = False
            self._age[k] = _STALE
        self._buf = bytearray(2)
        self._cfg = []
        for mux in range(4):
            # OS=1 start, MUX=1xx single-ended AINx, PGA, MODE=single; 860 SPS, comparator off
            hi = 0x80 | ((4 + mux) << 4) | (_PGA[full_scale_v] << 1) | 0x01
            self._cfg.append(bytearray((_REG_CFG, hi, 0xE3)))
        self._mux = 0                 # the input whose conversion is running ...
        self._started = False         # ... if one is
        self._next = 0                # the input to start next
        self._dead = 0                # polls in a row without one transfer succeeding
        self._start_next()

    def _start_next(self):
        """Start a conversion of the next input; only then is it the input converting.
        A failed config write starts nothing and moves on to the next."""
        k = self._next
        self._next = (k + 1) & 3
        try:
            self.i2c.writeto(self.addr, self._cfg[k])
        except OSError:
            self._started = False             # (its reading ages: _STALE)
            return False
        self._mux = k
        self._started = True
        return True

    def poll(self):
        """Collect the running conversion (if one was started), start the next input."""
        self.age()
        self.collect()

    def age(self):
        """Every input a poll older; one _STALE polls old is invalid (a board's
        PressureSensors ages every chip's inputs in one machine-code call instead:
        device/fast_sensors.py)."""
        age = self._age
        ok = self.ok
        # (unrolled: each chip polls every tick)
        if age[0] < _STALE:
            age[0] += 1
        else:
            ok[0] = False
        if age[1] < _STALE:
            age[1] += 1
        else:
            ok[1] = False
        if age[2] < _STALE:
            age[2] += 1
        else:
            ok[2] = False
        if age[3] < _STALE:
            age[3] += 1
        else:
            ok[3] = False

    def collect(self):
        """The running conversion (if one was started) read, the next input started
        (_start_next, inlined: this runs every tick); a chip none of whose transfers
        succeeds for _DEAD polls in a row is off the bus (every input invalid)."""
        good = False
        if self._started:
            self._started = False
            m = self._mux
            buf = self._buf
            try:
                self.i2c.readfrom_mem_into(self.addr, _REG_CONV, buf)
                v = (buf[0] << 8) | buf[1]
                self.value[m] = v - 0x10000 if v & 0x8000 else v
                self.ok[m] = True
                self._age[m] = 0
                good = True
            except OSError:
                pass                          # its last value, a poll older (_STALE)
        k = self._next
        self._next = (k + 1) & 3
        try:
            self.i2c.writeto(self.addr, self._cfg[k])
            self._mux = k
            self._started = True
            good = True
        except OSError:
            pass                              # started nothing (its reading ages)
        if good:
            self._dead = 0
        elif self._dead < _DEAD:
            self._dead += 1
            if self._dead == _DEAD:           # off the bus: nothing it holds is current
                ok = self.ok
                age = self._age
                ok[0] = ok[1] = ok[2] = ok[3] = False
                age[0] = age[1] = age[2] = age[3] = _STALE
