"""CircuitPython HAL and clock: digitalio for valves and pumps, analogio or ADS1115s
(through busio.I2C, which has the same readfrom_mem_into/writeto_mem as machine.I2C
via a small adapter) for the sensors; usb_cdc's data port as the host stream."""
import board
import digitalio

from board_config import rails_v
from pressure_sensors import PressureSensors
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
    """The two machine.I2C calls the ADS1115 driver makes, on top of busio.I2C."""

    def __init__(self, i2c):
        self.i2c = i2c
        self._reg = bytearray(1)

    def readfrom_mem_into(self, addr, reg, buf):
        while not self.i2c.try_lock():
            pass
        try:
            self._reg[0] = reg
            self.i2c.writeto_then_readfrom(addr, self._reg, buf)
        finally:
            self.i2c.unlock()

    def writeto(self, addr, buf):
        while not self.i2c.try_lock():
            pass
        try:
            self.i2c.writeto(addr, buf)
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
        s = cfg["sensors"]
        rails = rails_v(cfg)
        bus, reads = None, None
        if s["kind"] == "ads1115":
            bus = _I2CMem(board.I2C())
        else:
            import analogio
            reads = [(lambda a: lambda: a.value)(analogio.AnalogIn(getattr(board, p)))
                     for p in s["pins"]]
        self.sensors = PressureSensors(s, cfg["transfer"], rails, bus, reads)
        self.zero = self.sensors.zero
        self.zero_faults = self.sensors.zero_faults   # the core starts these faulted
        self.read_pressures_pa = self.sensors.read_pressures_pa
        self.over_rail = self.sensors.over_rail       # (the boot vent's)
        self.age_ticks = self.sensors.age_ticks       # how old each reading is

    def write_actuators(self, valves, pumps):
        on = self._on
        for i in range(len(self.valve_pins)):
            self.valve_pins[i].value = on if valves[i] else not on
        for i in range(len(self.pump_pins)):
            self.pump_pins[i].value = on if pumps[i] else not on

    def all_off(self):
        """Every pin written off, each on its own (the safe state after a fault);
        raises if any pin could not be written."""
        bad = self._off_all(self.valve_pins)
        if self._off_all(self.pump_pins):
            bad = 1
        if bad:
            raise OSError(5)

    def _off_all(self, pins):
        off = not self._on
        bad = 0
        for i in range(len(pins)):
            try:
                pins[i].value = off
            except Exception:  # noqa: BLE001 - the other pins still go off
                bad = 1
        return bad


class NvmFlag:
    """The STOP flag in microcontroller.nvm (CIRCUITPY is read-only to code.py, so
    no file): one byte, kept across a reset. Boards without nvm keep no flag, and
    after STOP and a watchdog reset code.py runs the firmware again."""
    MARK = 0xA5

    def __init__(self, index=0):
        import microcontroller
        self.nvm = getattr(microcontroller, "nvm", None)
        self.index = index

    def set(self):
        if self.nvm is not None:
            self.nvm[self.index] = self.MARK

    def take(self):
        if self.nvm is None or self.nvm[self.index] != self.MARK:
            return False
        self.nvm[self.index] = 0
        return True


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
