"""The board file: which pin drives which valve and pump, and how sensor counts become
pascals. Checked on load, so a wrong file stops the board before any pin moves."""
import json


class BoardError(ValueError):
    pass


def load(path="board.json"):
    with open(path) as f:
        cfg = json.load(f)
    for key in ("valves", "pumps", "sensors", "transfer"):
        if key not in cfg:
            raise BoardError("board file %s: %s is missing" % (path, key))
    if len(cfg["valves"]) != 16:
        raise BoardError("board file %s: need 16 valves, got %d" % (path, len(cfg["valves"])))
    if len(cfg["pumps"]) != 6:
        raise BoardError("board file %s: need 6 pumps, got %d" % (path, len(cfg["pumps"])))
    pins = list(cfg["valves"]) + list(cfg["pumps"])
    for p in pins:
        if pins.count(p) > 1:
            raise BoardError("board file %s: pin %r is used twice" % (path, p))
    cfg.setdefault("tick_hz", 100)
    cfg.setdefault("telemetry_hz", 10)
    cfg.setdefault("link_timeout_ms", 500)
    cfg.setdefault("wdt_ms", 2000)
    cfg.setdefault("active_high", True)
    cfg.setdefault("zero_samples", 32)
    cfg.setdefault("boot_vent_s", 2.0)
    return cfg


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


def boot_vent(hal, cfg, sleep_ms):
    """Let every chamber out to atmosphere before the sensors are zeroed: each
    channel's depressurize valve open with the pumps off (a stopped diaphragm pump
    passes air), for boot_vent_s, then everything closed again. The readings cannot
    be trusted yet, so this is timed, not measured."""
    valves = bytearray(16)
    for ch in range(8):
        valves[2 * ch + 1] = 1
    hal.write_actuators(valves, bytearray(6))
    sleep_ms(int(cfg["boot_vent_s"] * 1000))
    hal.write_actuators(bytearray(16), bytearray(6))


def actuator_map(cfg):
    """The core's actuator map from the board file (the default pump grouping if absent)."""
    from sorx.pressure_control import default_actuator_map
    vin, pin_, vout, pout, nv, npumps = default_actuator_map(8)
    return (vin, cfg.get("pump_in", pin_), vout, cfg.get("pump_out", pout), nv, npumps)


class CountsToPa:
    """Integer conversion of raw sensor counts to gauge pascals, zeroed at boot.

    pa = (counts - zero) * num >> shift, with num and shift chosen so that every
    product stays a small int: no float and no allocation per reading.
    """

    def __init__(self, full_scale_v, full_counts, kpa_per_volt, rails_v, invalid_pa):
        pa_per_count = full_scale_v / full_counts * kpa_per_volt * 1000.0
        shift = 0
        while shift < 16 and (full_counts * pa_per_count * (1 << (shift + 1))) < (1 << 29):
            shift += 1
        self.num = int(round(pa_per_count * (1 << shift)))
        self.shift = shift
        self.lo = int(rails_v[0] / full_scale_v * full_counts)
        self.hi = int(rails_v[1] / full_scale_v * full_counts)
        self.invalid = invalid_pa
        self.zero = [0] * 8
        self.zeroed = bytearray(b"\x01" * 8)   # cleared for a sensor that could not be zeroed

    def pa(self, i, counts):
        if counts <= self.lo or counts >= self.hi or not self.zeroed[i]:
            return self.invalid
        return ((counts - self.zero[i]) * self.num) >> self.shift
