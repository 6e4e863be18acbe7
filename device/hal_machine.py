"""MicroPython HAL: valves and pumps on machine.Pin, pressure sensors on machine.ADC
or on ADS1115s over machine.I2C, as the board file says.

Constructing it drives every actuator pin to off before anything else; readings are
integer pascals (sorx.safety.INVALID_PA for a sensor at a rail or off the bus).
"""
import machine

from board_config import rails_v
from pressure_sensors import PressureSensors


def _convert():
    """The board's machine-code sensor conversion and ageing (fast_sensors.py, viper),
    or None (PressureSensors' plain ones) on a port without the native emitter."""
    try:
        from fast_sensors import age, convert
        return convert, age
    except (ImportError, SyntaxError, AttributeError, ValueError, NotImplementedError):
        return None


class MachineHAL:
    def __init__(self, cfg):
        on = 1 if cfg["active_high"] else 0
        self._on, self._off = on, 1 - on
        self.valve_pins = [machine.Pin(p, machine.Pin.OUT, value=self._off) for p in cfg["valves"]]
        self.pump_pins = [machine.Pin(p, machine.Pin.OUT, value=self._off) for p in cfg["pumps"]]
        self._valves = bytearray(len(self.valve_pins))
        self._pumps = bytearray(len(self.pump_pins))
        s = cfg["sensors"]
        rails = rails_v(cfg)
        bus, reads = None, None
        if s["kind"] == "ads1115":
            i = s.get("i2c", {})
            sda, scl = machine.Pin(i.get("sda", 0)), machine.Pin(i.get("scl", 1))
            # a short bus timeout: a chip that stops answering costs each transfer this
            # long (rp2's default, 50 ms, slowed the emulated Pico's tick to ~100 ms)
            try:
                bus = machine.I2C(i.get("id", 0), sda=sda, scl=scl, freq=i.get("freq", 400000),
                                  timeout=i.get("timeout_us", 2000))
            except TypeError:                 # a port whose I2C has no timeout
                bus = machine.I2C(i.get("id", 0), sda=sda, scl=scl, freq=i.get("freq", 400000))
        elif s["kind"] == "adc":
            atten = getattr(machine.ADC, "ATTN_%dDB" % s.get("atten_db", 11), None)
            reads = []
            for p in s["pins"]:
                a = machine.ADC(machine.Pin(p))
                if atten is not None and hasattr(a, "atten"):
                    a.atten(atten)
                reads.append(a.read_u16)
        self.sensors = PressureSensors(s, cfg["transfer"], rails, bus, reads, _convert())
        self.zero = self.sensors.zero
        self.zero_faults = self.sensors.zero_faults   # the core starts these faulted
        self.read_pressures_pa = self.sensors.read_pressures_pa
        self.over_rail = self.sensors.over_rail       # (the boot vent's)
        self.age_ticks = self.sensors.age_ticks       # how old each reading is

    def all_off(self):
        """Every pin written off, each on its own, whatever the HAL believes (the
        safe state after a fault). Raises if any pin could not be written. Runs
        under the heap lock, from an exception handler: it must allocate nothing."""
        bad = self._off_all(self.valve_pins, self._valves)
        if self._off_all(self.pump_pins, self._pumps):
            bad = 1
        if bad:
            raise OSError(5)

    def _off_all(self, pins, cur):
        off = self._off
        bad = 0
        for i in range(len(pins)):
            cur[i] = 1                        # unknown until the write below succeeds
            try:
                pins[i].value(off)
                cur[i] = 0
            except Exception:  # noqa: BLE001 - the other pins still go off
                bad = 1
        return bad

    def write_actuators(self, valves, pumps):
        # only the pins whose state changed (pin writes cost time on a tick; most
        # ticks change none: one comparison each, in C, says so, before any call)
        if valves != self._valves:
            self._apply(self.valve_pins, valves, self._valves)
        if pumps != self._pumps:
            self._apply(self.pump_pins, pumps, self._pumps)

    def _apply(self, pins, want, cur):
        """Drive the pins whose state differs from what was last written."""
        on, off = self._on, self._off
        for i in range(len(pins)):
            if want[i] != cur[i]:
                pins[i].value(on if want[i] else off)
                cur[i] = want[i]
