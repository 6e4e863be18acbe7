"""A fake `machine` for running the firmware in MicroPython (and CPython): pins that
remember their level, an ADC and ADS1115s whose counts the test sets, a watchdog that
counts feeds and, like the real one, cannot be stopped, and a fault plan that makes
any of them raise. Nothing here allocates after construction (a raise under
heap_lock uses MicroPython's emergency exception object).

Fault plan: ``FAULT[where] = [first_tick, n_calls, kind, 0]``: from the firmware's
tick `first_tick` on (the fake clock counts them in TICK), the next `n_calls` calls
at `where` raise (0: every call from then on); kind 0 raises OSError (what a bus
error is), kind 1 RuntimeError (a bug). Places: "pin" (Pin.value writes), "i2c",
"wdt" (feed), "read" and "write" (the host stream).
"""

PINS = {}
FAULT = {}
TICK = [0]            # the firmware's tick, as the fake clock counts them
NOW_US = [0]          # the fake clock's time, for the watchdog
RESETS = [0]


def reset_state():
    PINS.clear()
    FAULT.clear()
    TICK[0] = 0
    NOW_US[0] = 0
    RESETS[0] = 0
    WDT.FEEDS[0] = 0
    WDT.STARTED[0] = 0
    WDT.FIRED[0] = 0
    WDT.LAST_US[0] = 0
    I2C.COUNTS[0x48][:] = [16000] * 4
    I2C.COUNTS[0x49][:] = [16000] * 4


def maybe_fail(where):
    plan = FAULT.get(where)
    if plan is None or TICK[0] < plan[0] or (plan[1] and plan[3] >= plan[1]):
        return
    plan[3] += 1
    if plan[2]:
        raise RuntimeError("injected")
    raise OSError(5)


def reset():
    """machine.reset(): recorded; a real one would not return."""
    RESETS[0] += 1


class Pin:
    OUT = 1
    IN = 0

    def __init__(self, pin_id, mode=None, value=None):
        # like a port's static pin objects: a pin keeps its history across Pin() calls,
        # and Pin(id, OUT, value=v) drives it (a write, unless it is the first)
        prev = PINS.get(pin_id)
        self.id = pin_id
        self.writes = prev.writes if prev is not None else 0
        if value is None:
            self.level = prev.level if prev is not None else 0
        else:
            self.level = value
            if prev is not None:
                self.writes += 1
        PINS[pin_id] = self

    def value(self, v=None):
        if v is None:
            return self.level
        maybe_fail("pin")
        self.level = v
        self.writes += 1


class ADC:
    ATTN_11DB = 3
    COUNTS = {}

    def __init__(self, pin):
        self.pin = pin.id
        ADC.COUNTS.setdefault(self.pin, 32768)

    def atten(self, a):
        pass

    def read_u16(self):
        return ADC.COUNTS[self.pin]


class I2C:
    """Two ADS1115 at 0x48/0x49: COUNTS[addr][input] is what a conversion returns."""
    COUNTS = {0x48: [16000, 16000, 16000, 16000], 0x49: [16000, 16000, 16000, 16000]}

    def __init__(self, bus_id, sda=None, scl=None, freq=None, timeout=None):
        self.mux = {0x48: 0, 0x49: 0}

    def writeto(self, addr, buf):
        """[register, data...]: a config write (register 1) sets the input converted."""
        maybe_fail("i2c")
        if buf[0] == 1:
            self.mux[addr] = ((buf[1] >> 4) & 7) - 4

    def readfrom_mem_into(self, addr, reg, buf):
        maybe_fail("i2c")
        v = I2C.COUNTS[addr][self.mux[addr]] & 0xFFFF
        buf[0] = v >> 8
        buf[1] = v & 0xFF


class WDT:
    """Started by construction; there is no way to stop it (no deinit), as on an
    RP2040 or an ESP32. FIRED counts the times it would have reset the board."""
    FEEDS = [0]
    STARTED = [0]
    FIRED = [0]
    LAST_US = [0]
    TIMEOUT_US = [0]

    def __init__(self, timeout=5000):
        WDT.STARTED[0] += 1
        WDT.TIMEOUT_US[0] = timeout * 1000
        WDT.LAST_US[0] = NOW_US[0]

    def feed(self):
        maybe_fail("wdt")
        WDT.FEEDS[0] += 1
        WDT.LAST_US[0] = NOW_US[0]

    @staticmethod
    def check():
        """Called by the fake clock as time passes."""
        if WDT.STARTED[0] and NOW_US[0] - WDT.LAST_US[0] > WDT.TIMEOUT_US[0]:
            WDT.FIRED[0] += 1
            WDT.LAST_US[0] = NOW_US[0]
