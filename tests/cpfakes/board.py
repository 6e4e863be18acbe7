"""A fake CircuitPython `board` (with `busio`-like I2C): named pins, and two ADS1115s
at 0x48/0x49 whose counts rise while a channel's pressurize valve pin is high and fall
while its depressurize pin is high (step() advances them one tick)."""
import digitalio


class _Pin:
    def __init__(self, name):
        self.name = name


def __getattr__(name):                 # board.D4, board.SCK, ...: any name is a pin
    if name.startswith("__"):
        raise AttributeError(name)
    return _Pin(name)


COUNTS = {0x48: [16000] * 4, 0x49: [16000] * 4}
VALVES = []                             # the board file's valve pin names, in order
FAIL = {"i2c": 0}


def reset_state(valves):
    COUNTS[0x48][:] = [16000] * 4
    COUNTS[0x49][:] = [16000] * 4
    VALVES[:] = valves
    FAIL["i2c"] = 0


def step():
    """One tick of the counts, at about the twin's rates (within the calibration's
    fill_min_kpa_s, fill_below_kpa_s and vent_kpa_s): a fill 800 Pa a tick from
    atmosphere up on channels 5-8 (faster below -5 and -10 kPa), a vent 400 Pa (faster
    below atmosphere) shared by the vents open on its pump; half on the two-leg ch1-4.
    1 count is 3.125 Pa, 16000 counts at atmosphere."""
    n = [0, 0, 0]
    for ch in range(8):
        if digitalio.level(VALVES[2 * ch + 1]):
            n[(ch & 1) if ch < 4 else 2] += 1
    for ch in range(8):
        addr, k = (0x48 if ch < 4 else 0x49), ch & 3
        p = (COUNTS[addr][k] - 16000) * 25 // 8          # Pa
        two = ch < 4
        if digitalio.level(VALVES[2 * ch]):
            r = 5500 if p < -10000 else 1600 if p < -5000 else 800
            COUNTS[addr][k] += (r >> 1 if two else r) * 8 // 25
        if digitalio.level(VALVES[2 * ch + 1]):
            r = 1200 if p < -10000 else 800 if p < -5000 else 500 if p < 0 else 400
            r = (r >> 1 if two else r) // n[(ch & 1) if ch < 4 else 2]
            COUNTS[addr][k] -= r * 8 // 25


class _I2C:
    def __init__(self):
        self.mux = {0x48: 0, 0x49: 0}
        self.locked = False

    def try_lock(self):
        if self.locked:
            return False
        self.locked = True
        return True

    def unlock(self):
        self.locked = False

    def writeto(self, addr, buf):
        if FAIL["i2c"]:
            raise OSError(19)
        if buf[0] == 1:
            self.mux[addr] = ((buf[1] >> 4) & 7) - 4

    def writeto_then_readfrom(self, addr, out, into):
        if FAIL["i2c"]:
            raise OSError(19)
        v = COUNTS[addr][self.mux[addr]] & 0xFFFF
        into[0], into[1] = v >> 8, v & 0xFF


def I2C():
    return _I2C()
