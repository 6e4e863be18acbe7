"""CircuitPython HAL and clock: digitalio for valves and pumps, analogio or ADS1115s
(through busio.I2C, which has the same readfrom_mem_into/writeto_mem as machine.I2C
via a small adapter) for the sensors; usb_cdc's data port as the host stream."""
import board
import digitalio

from board_config import CountsToPa
from sorx.safety import INVALID_PA
from sorx.ticks import ticks_add


class CircuitPythonClock:
    """Microsecond ticks from supervisor.ticks_ms (period 2**29 ms), wrap-safe and
    allocation-free: an accumulator advanced by the (small) elapsed milliseconds."""

    def __init__(self):
        import supervisor
        self._ms = supervisor.ticks_ms
        self._last = self._ms()
        self._us = 0

    def ticks_us(self):
        now = self._ms()
        d = (now - self._last) & 0x1FFFFFFF
        self._last = now
        self._us = ticks_add(self._us, d * 1000)
        return self._us


class _I2CMem:
    """machine.I2C's register calls on top of busio.I2C."""

    def __init__(self, i2c):
        self.i2c = i2c
        self._reg = bytearray(1)
        self._w = bytearray(3)

    def readfrom_mem_into(self, addr, reg, buf):
        while not self.i2c.try_lock():
            pass
        try:
            self._reg[0] = reg
            self.i2c.writeto_then_readfrom(addr, self._reg, buf)
        finally:
            self.i2c.unlock()

    def writeto_mem(self, addr, reg, buf):
        while not self.i2c.try_lock():
            pass
        try:
            self._w[0] = reg
            self._w[1] = buf[0]
            self._w[2] = buf[1]
            self.i2c.writeto(addr, self._w)
        finally:
            self.i2c.unlock()


class CircuitPythonHAL:
    def __init__(self, cfg):
        on = bool(cfg["active_high"])
        self._on = on

        def out(name):
            d = digitalio.DigitalInOut(getattr(board, name))
            d.switch_to_output(value=not on)
            return d
        self.valve_pins = [out(p) for p in cfg["valves"]]
        self.pump_pins = [out(p) for p in cfg["pumps"]]
        s, t = cfg["sensors"], cfg["transfer"]
        rails = cfg.get("rails_v", (0.05, s["full_scale_v"] - 0.05))
        self.kind = s["kind"]
        if self.kind == "ads1115":
            from ads1115 import ADS1115
            bus = _I2CMem(board.I2C())
            self.chips = [ADS1115(bus, c["addr"], s["full_scale_v"]) for c in s["chips"]]
            self._where = [None] * 8
            for ci, c in enumerate(s["chips"]):
                for k, ch in enumerate(c["channels"]):
                    self._where[ch - 1] = (self.chips[ci], k)
            counts = 32767
        else:
            import analogio
            self.adcs = [analogio.AnalogIn(getattr(board, p)) for p in s["pins"]]
            counts = 65535
        self.conv = CountsToPa(s["full_scale_v"], counts, t["kpa_per_volt"], rails, INVALID_PA)

    def _counts(self, i):
        if self.kind != "ads1115":
            return self.adcs[i].value
        chip, k = self._where[i]
        return chip.value[k] if chip.ok[k] else -1

    def zero(self, samples, sleep_ms):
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
        for i in range(len(out)):
            out[i] = self.conv.pa(i, self._counts(i))

    def write_actuators(self, valves, pumps):
        on = self._on
        for i in range(len(self.valve_pins)):
            self.valve_pins[i].value = on if valves[i] else not on
        for i in range(len(self.pump_pins)):
            self.pump_pins[i].value = on if pumps[i] else not on


class CdcStream:
    """usb_cdc.data (enabled in boot.py) as a non-blocking byte stream."""

    def __init__(self):
        import usb_cdc
        self.port = usb_cdc.data
        if self.port is None:
            raise RuntimeError("usb_cdc data port is off: boot.py must enable it")
        self.port.timeout = 0
        self.port.write_timeout = 0

    def readinto(self, buf):
        if not self.port.in_waiting:
            return 0
        return self.port.readinto(buf) or 0

    def write(self, buf):
        self.port.write(buf)
