"""MicroPython HAL: valves and pumps on machine.Pin, pressure sensors on machine.ADC
or on ADS1115s over machine.I2C, as the board file says.

Constructing it drives every actuator pin to off before anything else; readings are
integer pascals (sorx.safety.INVALID_PA for a sensor at a rail or off the bus).
"""
import machine

from board_config import CountsToPa
from sorx.safety import INVALID_PA


class MachineHAL:
    def __init__(self, cfg):
        on = 1 if cfg["active_high"] else 0
        self._on, self._off = on, 1 - on
        self.valve_pins = [machine.Pin(p, machine.Pin.OUT, value=self._off) for p in cfg["valves"]]
        self.pump_pins = [machine.Pin(p, machine.Pin.OUT, value=self._off) for p in cfg["pumps"]]
        self._valves = bytearray(len(self.valve_pins))
        self._pumps = bytearray(len(self.pump_pins))
        s = cfg["sensors"]
        t = cfg["transfer"]
        rails = cfg.get("rails_v", (0.05, s["full_scale_v"] - 0.05))
        self.kind = s["kind"]
        if self.kind == "ads1115":
            from ads1115 import ADS1115
            i = s.get("i2c", {})
            bus = machine.I2C(i.get("id", 0), sda=machine.Pin(i.get("sda", 0)),
                              scl=machine.Pin(i.get("scl", 1)), freq=i.get("freq", 400000))
            self.chips = [ADS1115(bus, c["addr"], s["full_scale_v"]) for c in s["chips"]]
            self._where = [None] * 8          # channel -> (chip, input)
            for ci, c in enumerate(s["chips"]):
                for k, ch in enumerate(c["channels"]):
                    self._where[ch - 1] = (self.chips[ci], k)
            counts = 32767
        elif self.kind == "adc":
            atten = getattr(machine.ADC, "ATTN_%dDB" % s.get("atten_db", 11), None)
            self.adcs = []
            for p in s["pins"]:
                a = machine.ADC(machine.Pin(p))
                if atten is not None and hasattr(a, "atten"):
                    a.atten(atten)
                self.adcs.append(a)
            counts = 65535
        else:
            raise ValueError("unknown sensor kind %r (ads1115 or adc)" % self.kind)
        self.conv = CountsToPa(s["full_scale_v"], counts, t["kpa_per_volt"], rails, INVALID_PA)
        self.write_actuators(self._valves, self._pumps)

    def _counts(self, i):
        if self.kind == "adc":
            return self.adcs[i].read_u16()
        chip, k = self._where[i]
        return chip.value[k] if chip.ok[k] else -1

    def zero(self, samples, sleep_ms):
        """Atmospheric offset of each sensor, measured at boot while vented."""
        acc = [0] * 8
        for _ in range(samples):
            self._poll()
            sleep_ms(5)
            for i in range(8):
                acc[i] += self._counts(i)
        for i in range(8):
            self.conv.zero[i] = acc[i] // samples

    def _poll(self):
        if self.kind == "ads1115":
            for c in self.chips:
                c.poll()

    def read_pressures_pa(self, out):
        self._poll()
        conv = self.conv
        for i in range(len(out)):
            out[i] = conv.pa(i, self._counts(i))

    def write_actuators(self, valves, pumps):
        on, off = self._on, self._off
        cur = self._valves
        pins = self.valve_pins
        for i in range(len(pins)):
            if valves[i] != cur[i] or valves[i] == 0:
                pins[i].value(on if valves[i] else off)
                cur[i] = valves[i]
        cur = self._pumps
        pins = self.pump_pins
        for i in range(len(pins)):
            if pumps[i] != cur[i] or pumps[i] == 0:
                pins[i].value(on if pumps[i] else off)
                cur[i] = pumps[i]
