"""The board file: which pin drives which valve and pump, and how sensor counts become
pascals. Checked on load, so a wrong file stops the board before any pin moves."""
from array import array

from sorx._compat import load_json


class BoardError(ValueError):
    pass


# The longest watchdog timeout a board file may ask for, ms. A tick that hangs with a
# fill path open fills on until the reset (and the valves' delay after it): the fastest
# calibrated chamber (95 kPa/s, stalling at 70 kPa, limit 36) needs 128 ms from its
# limit's shut point (31.9 kPa) to pass the limit + 2 kPa; less the valves' delay
# (40 ms) and a tick, 78 ms; rounded down to whole ticks. python tools/wdt_ceiling.py
# prints the derivation and the twin's worst true peak for a hang that long.
WDT_MAX_MS = 70


# Every key a board file may hold, by object ("doc" anywhere): a misspelt key would
# otherwise be ignored and its default used without a word.
_KEYS = {
    "": ("valves", "pumps", "pump_in", "pump_out", "sensors", "transfer", "tick_hz",
         "telemetry_hz", "link_timeout_ms", "wdt_ms", "active_high", "zero_samples",
         "boot_vent_s", "rails_v", "name", "runtime"),
    "sensors": ("kind", "full_scale_v", "pins", "atten_db", "chips", "i2c"),
    "sensors.i2c": ("id", "sda", "scl", "freq", "timeout_us"),
    "sensors.chips": ("addr", "channels"),
    "transfer": ("kpa_per_volt", "zero_v", "zero_tol_kpa"),
}
# I2C clocks a board may ask for, Hz: below standard mode's 100 kHz by half (long
# wires), up to fast mode plus; the ADS1115 runs to 3.4 MHz, MicroPython's ports not.
I2C_FREQ_HZ = (50000, 1000000)


def _known(d, name, where):
    if not isinstance(d, dict):
        return
    known = _KEYS[name]
    for k in d:
        if k != "doc" and k not in known:
            raise BoardError("%s: unknown key %s%s (known here: %s)"
                             % (where, name + "." if name else "", k, ", ".join(known)))


def _is_num(v):
    return not isinstance(v, bool) and isinstance(v, (int, float)) and v == v


def _is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def _pin_list(cfg, key, n, where):
    v = cfg.get(key)
    if not isinstance(v, list):
        raise BoardError("%s: %s must be a list of %d pins, got %r" % (where, key, n, v))
    if len(v) != n:
        raise BoardError("%s: need %d %s, got %d" % (where, n, key, len(v)))
    for p in v:
        if isinstance(p, bool) or not isinstance(p, (int, str)) or (isinstance(p, int) and
                                                                      p < 0):
            raise BoardError("%s: %s holds %r, not a pin number or name" % (where, key, p))
    return v


def _number(cfg, key, lo, hi, where, integer=False):
    v = cfg[key]
    if not _is_num(v) or (integer and not isinstance(v, int)) or not lo <= v <= hi:
        raise BoardError("%s: %s must be %s in [%s, %s], got %r"
                         % (where, key, "an integer" if integer else "a number", lo, hi, v))
    return v


def check(cfg, where="board file"):
    """Refuse a board file that would not run, naming the key; fill the defaults.
    The board runs this at boot and `sorx deploy` before it copies anything."""
    if not isinstance(cfg, dict):
        raise BoardError("%s must hold a JSON object" % where)
    for key in ("valves", "pumps", "sensors", "transfer"):
        if key not in cfg:
            raise BoardError("%s: %s is missing" % (where, key))
    _known(cfg, "", where)
    _known(cfg["sensors"], "sensors", where)
    _known(cfg["transfer"], "transfer", where)
    pins = [("valves", p) for p in _pin_list(cfg, "valves", 16, where)] + \
        [("pumps", p) for p in _pin_list(cfg, "pumps", 6, where)]
    for key, n_pumps in (("pump_in", 6), ("pump_out", 6)):
        if key in cfg:
            v = cfg[key]
            if not isinstance(v, list) or len(v) != 8 or \
                    not all(isinstance(j, int) and not isinstance(j, bool) and
                            0 <= j < n_pumps for j in v):
                raise BoardError("%s: %s must list 8 pump indices 0-5, got %r" % (where, key, v))
    cfg.setdefault("tick_hz", 100)
    cfg.setdefault("telemetry_hz", 10)
    cfg.setdefault("link_timeout_ms", 500)
    cfg.setdefault("wdt_ms", 60)          # a few ticks: a hung tick costs no more
    cfg.setdefault("active_high", True)
    cfg.setdefault("zero_samples", 32)
    # the boot vent ends when every chamber reads vented; this only bounds it (all
    # eight chambers at 35 kPa on the twin's shared vacuum pumps: 3.1 s)
    cfg.setdefault("boot_vent_s", 10.0)
    _number(cfg, "tick_hz", 1, 2000, where, True)
    _number(cfg, "telemetry_hz", 1, cfg["tick_hz"], where, True)
    _number(cfg, "link_timeout_ms", 1, 60000, where, True)
    v = cfg["wdt_ms"]
    if not _is_num(v) or not isinstance(v, int) or not 1 <= v <= WDT_MAX_MS:
        raise BoardError("%s: wdt_ms must be an integer in [1, %d] ms (a hung tick fills on "
                         "until the reset: longer passes the limit + 2 kPa), got %r"
                         % (where, WDT_MAX_MS, v))
    _number(cfg, "zero_samples", 1, 1000, where, True)
    _number(cfg, "boot_vent_s", 0, 60, where)
    if not isinstance(cfg["active_high"], bool):
        raise BoardError("%s: active_high must be true or false" % where)
    s = cfg["sensors"]
    if not isinstance(s, dict) or s.get("kind") not in ("adc", "ads1115"):
        raise BoardError("%s: sensors.kind must be adc or ads1115" % where)
    if not _is_num(s.get("full_scale_v")) or not s["full_scale_v"] > 0:
        raise BoardError("%s: sensors.full_scale_v must be a number > 0" % where)
    if s["kind"] == "adc":
        if not isinstance(s.get("pins"), list) or len(s["pins"]) != 8:
            raise BoardError("%s: sensors.pins must list 8 analog pins" % where)
        pins += [("sensors.pins", p) for p in _pin_list(s, "pins", 8, where)]
    else:
        chips = s.get("chips")
        if not isinstance(chips, list) or not chips:
            raise BoardError("%s: sensors.chips must list the ADS1115s" % where)
        seen = []
        addrs = []
        i = s.get("i2c", {})
        if not isinstance(i, dict):
            raise BoardError("%s: sensors.i2c must be an object (id, sda, scl, freq)" % where)
        _known(i, "sensors.i2c", where)
        f = i.get("freq", 400000)
        if not _is_int(f) or not I2C_FREQ_HZ[0] <= f <= I2C_FREQ_HZ[1]:
            raise BoardError("%s: sensors.i2c.freq must be an integer in [%d, %d] Hz, got %r"
                             % (where, I2C_FREQ_HZ[0], I2C_FREQ_HZ[1], f))
        f = i.get("timeout_us", 2000)
        if not _is_int(f) or not 100 <= f <= 1000 * WDT_MAX_MS:
            raise BoardError("%s: sensors.i2c.timeout_us must be an integer in [100, %d] us "
                             "(a longer one outlasts the watchdog), got %r"
                             % (where, 1000 * WDT_MAX_MS, f))
        for k in ("id", "sda", "scl"):
            if k in i and not (_is_int(i[k]) and i[k] >= 0 or isinstance(i[k], str)):
                raise BoardError("%s: sensors.i2c.%s must be a pin or bus number >= 0, got %r"
                                 % (where, k, i[k]))
        if cfg.get("runtime") != "circuitpython":     # machine.I2C's pins (the HAL's defaults)
            pins += [("sensors.i2c.sda", i.get("sda", 0)), ("sensors.i2c.scl", i.get("scl", 1))]
        for c in chips:
            _known(c, "sensors.chips", where)
            if not isinstance(c, dict) or not isinstance(c.get("channels"), list) or \
                    not 1 <= len(c["channels"]) <= 4:
                raise BoardError("%s: each sensors.chips entry needs addr and 1-4 channels"
                                 % where)
            a = c.get("addr")
            if not _is_int(a) or not 0x08 <= a <= 0x77 or a in addrs:
                raise BoardError("%s: each sensors.chips addr must be a distinct 7-bit I2C "
                                 "address in [8, 119] (0x48-0x4b for an ADS1115), got %r"
                                 % (where, a))
            addrs.append(a)
            for ch in c["channels"]:
                if not _is_int(ch) or not 1 <= ch <= 8:
                    raise BoardError("%s: sensors.chips channels must be integers 1-8, got %r"
                                     % (where, ch))
            seen += c["channels"]
        if sorted(seen) != list(range(1, 9)):
            raise BoardError("%s: sensors.chips must cover channels 1-8 once each, got %r"
                             % (where, seen))
    # one pin, one job: a pump on a sensor's or the bus's pin would switch with
    # whatever else drives that pin
    for n, (key, p) in enumerate(pins):
        for key2, p2 in pins[n + 1:]:
            if p2 == p:
                raise BoardError("%s: pin %r is used twice (%s and %s)" % (where, p, key, key2))
    t = cfg["transfer"]
    if not isinstance(t, dict) or not _is_num(t.get("kpa_per_volt")) or \
            not 0 < t["kpa_per_volt"] <= 1000:
        raise BoardError("%s: transfer.kpa_per_volt must be a number in (0, 1000] kPa/V (a "
                         "sensor whose output rises with pressure), got %r"
                         % (where, t.get("kpa_per_volt") if isinstance(t, dict) else t))
    t.setdefault("zero_v", s["full_scale_v"] / 2)
    t.setdefault("zero_tol_kpa", 2.5)
    if not _is_num(t["zero_v"]) or not 0 < t["zero_v"] < s["full_scale_v"]:
        raise BoardError("%s: transfer.zero_v (the sensor's output at atmosphere, at the ADC) "
                         "must be a number in (0, sensors.full_scale_v)" % where)
    if not _is_num(t["zero_tol_kpa"]) or not 0 < t["zero_tol_kpa"] <= 20:
        raise BoardError("%s: transfer.zero_tol_kpa (the datasheet's offset tolerance) must be "
                         "in (0, 20] kPa" % where)
    if "rails_v" in cfg:
        r = cfg["rails_v"]
        if not isinstance(r, list) or len(r) != 2 or not (_is_num(r[0]) and _is_num(r[1])) \
                or not 0 <= r[0] < t["zero_v"] < r[1] <= s["full_scale_v"]:
            raise BoardError("%s: rails_v must be [low, high] V with 0 <= low < transfer.zero_v "
                             "< high <= sensors.full_scale_v (%g V), got %r"
                             % (where, s["full_scale_v"], r))
    return cfg


def load(path="board.json"):
    with open(path) as f:
        try:
            cfg = load_json(f)
        except ValueError as e:
            raise BoardError("board file %s is not valid JSON: %s" % (path, e))
        except RuntimeError:          # RecursionError (CPython), MicroPython's own
            raise BoardError("board file %s is not a board file: its JSON nests too deep"
                             % path)
    return check(cfg, "board file %s" % path)


def pins_off(cfg, machine=None):
    """Every valve and pump pin driven off, straight through machine.Pin and each pin
    on its own, whatever state the HAL believes they are in (MicroPython)."""
    if machine is None:
        import machine
    off = 0 if cfg.get("active_high", True) else 1
    bad = 0
    for p in list(cfg["valves"]) + list(cfg["pumps"]):
        try:
            machine.Pin(p, machine.Pin.OUT, value=off)
        except Exception:  # noqa: BLE001 - the other pins still go off
            bad += 1
    return bad


def boot_vent(hal, cfg, sleep_ms, invalid_pa=-(1 << 29)):
    """Let every pressurized chamber out before the sensors are zeroed, through the
    path that really moves air: the vacuum pump behind the open depressurize valve (a
    stopped diaphragm pump passes next to nothing; in the twin, nothing). The sensors
    read through the board file's nominal transfer (zero_v) until the zero is taken:
    a chamber reading more than half transfer.zero_tol_kpa above atmosphere (or past
    its high rail: it may be past its limit) has its vacuum path run until it reads
    within a quarter of it, for at most boot_vent_s;
    then everything closes (but the vacuum path of a chamber still venting: the
    caller hands those to the core as the HAL's ``venting``, a relief) and the
    readings settle for 100 ms. (A chamber the vent
    leaves, read by a sensor at the low end of its tolerance, reads at most 1.5 x the
    tolerance low.)

    Only down: a sensor reading low would have an upward vent fill its chamber until
    the reading looked right (and the zero then looked right too); a sensor reading
    high, vented down, ends with a zero that reads high, the safe side. A chamber
    left below the tolerance (under vacuum at power-on) fails the zero check instead.
    Returns the channels (0-based) still venting when the time ran out."""
    vin, pin_, vout, pout, n_valves, n_pumps = actuator_map(cfg)
    open_pa, close_pa = vent_band_pa(cfg)
    p = array("i", [0] * 8)      # (an int array, as the core's: the HAL's conversion fills it)
    down = [0] * 8
    valves = bytearray(n_valves)
    pumps = bytearray(n_pumps)
    over = getattr(hal, "over_rail", None)
    for k in range(int(cfg["boot_vent_s"] * 100)):
        hal.read_pressures_pa(p)
        for j in range(n_pumps):
            pumps[j] = 0
        busy = 0
        for ch in range(8):
            v = p[ch]
            d = down[ch]
            if v <= invalid_pa:
                # past the high rail the chamber may be past its limit: it vents (a
                # pump the board does not run filled it to its stall, 69 kPa on the
                # emulated Pico, behind a rail of 50); no reading at all (a low rail,
                # a bus error): nothing is run on it
                d = 1 if over is not None and over(ch) else 0
            elif not d:
                d = 1 if v > open_pa else 0
            elif v <= close_pa:
                d = 0                 # near atmosphere: the valves' delay ends it there
            down[ch] = d
            valves[vout[ch]] = d
            if d:
                pumps[pout[ch]] = 1
                busy = 1
        hal.write_actuators(valves, pumps)
        if not busy and k >= 4:
            # (from the fifth read on: an ADS1115 converts its four inputs one a poll,
            # so before that a chamber may have no reading yet; one left at its stall
            # behind a pump the board does not run, 69 kPa on the emulated Pico)
            break
        sleep_ms(10)
    # every path closes but the vacuum path of a chamber still above atmosphere when
    # the time ran out (a pump the board does not run may be filling it: closed, it
    # refills): the core starts it in a relief (its HAL's `venting`)
    for j in range(n_pumps):
        pumps[j] = 0
    for ch in range(8):
        valves[vout[ch]] = down[ch]
        if down[ch]:
            pumps[pout[ch]] = 1
    hal.write_actuators(valves, pumps)
    sleep_ms(100)
    return [ch for ch in range(8) if down[ch]]


def actuator_map(cfg):
    """The core's actuator map from the board file (the default pump grouping if absent)."""
    from sorx.pressure_control import default_actuator_map
    vin, pin_, vout, pout, nv, npumps = default_actuator_map(8)
    return (vin, cfg.get("pump_in", pin_), vout, cfg.get("pump_out", pout), nv, npumps)


def rails_v(cfg):
    """The sensor's valid output band at the ADC, V (the board file's, or 50 mV inside
    the full scale): a reading outside it is no reading."""
    return cfg.get("rails_v", (0.05, cfg["sensors"]["full_scale_v"] - 0.05))


def vent_band_pa(cfg):
    """(open, close) Pa for a vent before the zero: a chamber read more than half
    transfer.zero_tol_kpa above atmosphere has its vacuum path run until it reads
    within a quarter of it (boot_vent, and boot_guard before it)."""
    tol = int(cfg["transfer"].get("zero_tol_kpa", 2.5) * 1000)
    return tol // 2, tol // 4


class CountsToPa:
    """Integer conversion of raw sensor counts to gauge pascals, zeroed at boot.

    pa = (counts - zero) * num >> shift, with num and shift chosen so that every
    product stays a small int: no float and no allocation per reading.
    """

    def __init__(self, full_scale_v, full_counts, kpa_per_volt, rails_v, invalid_pa,
                 zero_v=None, zero_tol_kpa=2.5):
        pa_per_count = full_scale_v / full_counts * kpa_per_volt * 1000.0
        shift = 0
        while shift < 16 and (full_counts * pa_per_count * (1 << (shift + 1))) < (1 << 29):
            shift += 1
        self.num = int(round(pa_per_count * (1 << shift)))
        self.shift = shift
        self.lo = int(rails_v[0] / full_scale_v * full_counts)
        self.hi = int(rails_v[1] / full_scale_v * full_counts)
        self.invalid = invalid_pa
        # the transfer function's output at atmosphere, and how far a sensor's own
        # zero may lie from it (the datasheet's offset tolerance), in counts
        if zero_v is None:
            zero_v = full_scale_v / 2
        self.nominal = int(round(zero_v / full_scale_v * full_counts))
        self.tol_counts = int(zero_tol_kpa * 1000.0 / abs(pa_per_count))
        self.zero = array("i", [self.nominal] * 8)   # until the boot zero is taken
        self.zeroed = bytearray(b"\x01" * 8)   # cleared for a sensor that could not be zeroed

    def pa(self, i, counts):
        if counts <= self.lo or counts >= self.hi or not self.zeroed[i]:
            return self.invalid
        return ((counts - self.zero[i]) * self.num) >> self.shift
