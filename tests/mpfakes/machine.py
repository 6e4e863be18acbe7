"""A fake `machine` for running the firmware in MicroPython (and CPython): pins that
remember their level, an ADC and ADS1115s whose counts the test sets, a watchdog that
counts feeds. Nothing here allocates after construction."""

PINS = {}


class Pin:
    OUT = 1
    IN = 0

    def __init__(self, pin_id, mode=None, value=None):
        self.id = pin_id
        self.level = 0 if value is None else value
        self.writes = 0
        PINS[pin_id] = self

    def value(self, v=None):
        if v is None:
            return self.level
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
    FAIL = {}

    def __init__(self, bus_id, sda=None, scl=None, freq=None):
        self.mux = {0x48: 0, 0x49: 0}

    def writeto_mem(self, addr, reg, buf):
        if self.FAIL.get(addr):
            raise OSError(19)
        if reg == 1:
            self.mux[addr] = ((buf[0] >> 4) & 7) - 4

    def readfrom_mem_into(self, addr, reg, buf):
        if self.FAIL.get(addr):
            raise OSError(19)
        v = I2C.COUNTS[addr][self.mux[addr]] & 0xFFFF
        buf[0] = v >> 8
        buf[1] = v & 0xFF


class WDT:
    FEEDS = [0]

    def __init__(self, timeout=0):
        self.timeout = timeout

    def feed(self):
        WDT.FEEDS[0] += 1
