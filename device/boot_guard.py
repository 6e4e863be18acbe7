"""The power-on guard (MicroPython): from boot.py until main.py's boot vent, a hard
timer reads the sensors every 10 ms and runs the vacuum path (depressurize valve and
its vacuum pump) of every chamber that reads above atmosphere.

Why: main.py's imports take seconds (from source on the emulated Pico, 5.2 s to its
boot vent; compiled, 0.8 s), and a pump that runs with its pin low behind a fill valve
stuck open fills its chamber from 0 to 36 kPa in 0.6 s. The guard's timer interrupt
runs while the modules compile. Readings go through the board file's nominal transfer
(no zero yet), as the boot vent's do: a chamber more than half `transfer.zero_tol_kpa`
above atmosphere, or past the high rail, is vented until it reads within a quarter of
it. Only down, only air out: no pressure pump and no fill valve is ever driven. main.py
stops it (`stop()`) before its HAL takes the pins; its boot vent carries on from the
readings. The callback allocates nothing (a hard interrupt runs with the heap locked).
"""
import machine
import time

from ads1115 import ADS1115
from board_config import CountsToPa, rails_v, vent_band_pa

# every 20 ms: each ADS1115 input fresh every 80 ms (four inputs a chip, one a poll);
# its interrupt costs main.py's imports some 5 % of the CPU
PERIOD_MS = 20

_guard = None


class Guard:
    def __init__(self, cfg):
        s = cfg["sensors"]
        self.on = 1 if cfg.get("active_high", True) else 0
        off = 1 - self.on
        self.chips = []
        val, ok, age, inp = [None] * 8, [None] * 8, [None] * 8, bytearray(8)
        self.reads = None
        if s["kind"] == "ads1115":
            i = s.get("i2c", {})
            bus = machine.I2C(i.get("id", 0), sda=machine.Pin(i.get("sda", 0)),
                              scl=machine.Pin(i.get("scl", 1)), freq=i.get("freq", 400000),
                              timeout=i.get("timeout_us", 2000))
            for c in s["chips"]:
                chip = ADS1115(bus, c["addr"], s["full_scale_v"])
                self.chips.append(chip)
                for k, ch in enumerate(c["channels"]):
                    val[ch - 1], ok[ch - 1], inp[ch - 1] = chip.value, chip.ok, k
                    age[ch - 1] = chip._age
            counts = 32767
        else:
            self.reads = [machine.ADC(machine.Pin(p)).read_u16 for p in s["pins"]]
            counts = 65535
        self._val, self._ok, self._age, self._inp = val, ok, age, inp
        t = cfg["transfer"]
        self.conv = CountsToPa(s["full_scale_v"], counts, t["kpa_per_volt"], rails_v(cfg),
                               -(1 << 29), t.get("zero_v"), t.get("zero_tol_kpa", 2.5))
        self.open_pa, self.close_pa = vent_band_pa(cfg)
        # the core's map (board_config.actuator_map): channel i's vacuum valve is the
        # board file's valve 2i+1; its vacuum pump pump_out[i] (the default map's only
        # where the board file has none: that import costs the core's modules here)
        pout = cfg.get("pump_out")
        if pout is None:
            from board_config import actuator_map
            pout = actuator_map(cfg)[3]
        n_pumps = len(cfg["pumps"])
        self.pout = bytearray(pout)
        self.valve = [machine.Pin(cfg["valves"][2 * ch + 1], machine.Pin.OUT, value=off)
                      for ch in range(8)]
        self.pump = [machine.Pin(p, machine.Pin.OUT, value=off) for p in cfg["pumps"]]
        self.down = bytearray(8)          # each chamber's vacuum path, as driven
        self.want = bytearray(n_pumps)
        self.pumps = bytearray(n_pumps)   # each pump's pin, as driven
        self.ticks = 0
        self.timer = None

    def start(self):
        self.timer = machine.Timer(-1, mode=machine.Timer.PERIODIC, period=PERIOD_MS,
                                   callback=self.tick, hard=True)

    def _pa(self, ch):
        """Channel ch's reading in Pa through the nominal transfer; 1 << 29 past the
        high rail (the chamber may be past its limit); None for no reading and for
        an ADS1115 input this poll did not read (nothing new to decide on)."""
        conv = self.conv
        if self.reads is not None:
            c = self.reads[ch]()
        elif self._age[ch][self._inp[ch]]:
            return None                   # not read this poll
        elif self._ok[ch][self._inp[ch]]:
            c = self._val[ch][self._inp[ch]]
        else:
            return None
        if c >= conv.hi:
            return 1 << 29
        if c <= conv.lo:
            return None
        return ((c - conv.nominal) * conv.num) >> conv.shift

    def tick(self, _timer=None):
        try:
            t = self.ticks
            for c in self.chips:
                # a chip off the bus (the driver's verdict) is tried every 8th tick only:
                # each failed transfer costs its timeout, which main.py's imports pay
                if not c._dead or not (t & 7):
                    c.poll()
            self.ticks = t + 1
            down, want = self.down, self.want
            for j in range(len(want)):
                want[j] = 0
            for ch in range(8):
                p = self._pa(ch)
                d = down[ch]
                if p is not None:
                    if not d and p > self.open_pa:
                        d = 1
                    elif d and p <= self.close_pa:
                        d = 0
                if d != down[ch]:
                    self.valve[ch].value(self.on if d else 1 - self.on)
                    down[ch] = d
                if d:
                    want[self.pout[ch]] = 1
            for j in range(len(want)):
                if want[j] != self.pumps[j]:
                    self.pump[j].value(self.on if want[j] else 1 - self.on)
                    self.pumps[j] = want[j]
        except Exception:  # noqa: BLE001 - an interrupt must not die: the next tick tries again
            pass

    def stop(self):
        if self.timer is not None:
            self.timer.deinit()
            self.timer = None
            # a conversion it started ends (1.3 ms at 860 SPS) before the HAL's first
            # config write, which an ADS1115 ignores during one
            getattr(time, "sleep_ms", lambda ms: None)(3)
        return [ch for ch in range(8) if self.down[ch]]


def start(cfg):
    """Start the guard on the board file `cfg` (boot.py)."""
    global _guard
    stop()
    g = Guard(cfg)
    g.start()
    _guard = g
    return g


def stop():
    """Stop the guard if it runs (main.py, before its HAL takes the pins); the
    channels whose vacuum paths it had open (they stay as they are until the HAL's
    pins-off), or [] if none ran."""
    global _guard
    g, _guard = _guard, None
    return g.stop() if g is not None else []
