"""What a host or a HAL can do to the tick, on the emulated Pico running the exact
firmware a lab flashes (one board booted for the module; the tests run in order and
the last one resets it): a host that stops reading, a tick hung inside a HAL call.
Judged by the twin's TRUE chamber pressure (<= limit + 2 kPa) and by the Pico's pin
levels. The same faults, and STOP/VENT in a flood, on the twin: test_firmware_io.py;
a flood on the emulated Pico is measured by tools/bench_firmware_io.py (MicroPython
reads its USB stdin one polled byte at a time, ~50 us each: far slower than the twin).

The hung HAL call is injected as a test's files over the staged tree: hal_machine.py
becomes the board's own MachineHAL (as hal_real.py) whose actuator write hangs forever,
after writing its pins, while GPIO 28 is high (and whose sensor read hangs while GPIO 27
is), so the watchdog, started just before the first tick, is all that ends it."""
import shutil

import pytest

import mpy
from sorx import gaits, protocol as P
from sorx.pressure_control import PRESSURIZE

from test_pico import Host

pytestmark = [pytest.mark.pico,
              pytest.mark.skipif(shutil.which("node") is None,
                                 reason="the emulated Pico needs Node.js (not on PATH)")]

HANG_READ_PIN = 27
HANG_WRITE_PIN = 28
HANG_HAL = '''"""A test's fault injection: the board's own HAL, whose calls hang forever while
GPIO %(r)d (the sensor read, before reading) or GPIO %(w)d (the actuator write, after
writing) is high."""
import machine

from hal_real import MachineHAL as _Real


class MachineHAL(_Real):
    def __init__(self, cfg):
        _Real.__init__(self, cfg)
        hang_read = machine.Pin(%(r)d, machine.Pin.IN, machine.Pin.PULL_DOWN)
        self._hang_write = machine.Pin(%(w)d, machine.Pin.IN, machine.Pin.PULL_DOWN)
        read = self.read_pressures_pa

        def hanging_read(out):
            while hang_read.value():
                pass
            return read(out)
        self.read_pressures_pa = hanging_read

    def write_actuators(self, valves, pumps):
        _Real.write_actuators(self, valves, pumps)
        while self._hang_write.value():
            pass
''' % {"r": HANG_READ_PIN, "w": HANG_WRITE_PIN}
LIMIT_KPA = 36.0
PUMP_IN = (0, 1, 0, 1, 2, 2, 2, 2)


def hang_files():
    return {"hal_real.py": (mpy.DEVICE / "hal_machine.py").read_text(),
            "hal_machine.py": HANG_HAL}


class PicoRig(Host):
    """The scripted host, and the twin's true pressures tick by tick."""

    def __init__(self):
        Host.__init__(self, files=hang_files())
        self.kpa = []
        self.peak_kpa = [0.0] * 8

    def run(self, n, heartbeat=True, until=None):
        def track(h):
            p = list(h.pt.twin.plant.pressure_kpa)
            h.kpa.append(p)
            h.peak_kpa = [max(a, b) for a, b in zip(h.peak_kpa, p)]
            return until is not None and until(h)
        return Host.run(self, n, heartbeat, track)


def inflating(lv, kpa):
    """A chamber at or above atmosphere open to its running pressure pump."""
    return any(lv[2 * i] and lv[16 + PUMP_IN[i]] and kpa[i] > -0.5 for i in range(8))


@pytest.fixture(scope="module")
def pico():
    h = PicoRig()
    h.boot()
    yield h
    h.pt.close()


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_a_host_that_stops_reading_never_blocks_the_picos_tick(pico):
    h = pico
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.pt.board.host_reads(False)
    start = len(h.levels)
    h.run(120)
    h.pt.board.host_reads(True)
    assert max(h.peak_kpa) <= LIMIT_KPA + 2.0, h.peak_kpa
    assert 31.0 < h.kpa[-1][4] <= LIMIT_KPA              # filled to 33 kPa meanwhile
    assert not inflating(h.levels[-1], h.kpa[-1])
    assert any(lv[8] for lv in h.levels[start:])         # it did fill, in time
    seen = len(h.telemetry())
    # what the board's buffers held comes first, then the frames written since
    h.run(60, until=lambda h: h.telemetry()[-1]["tx_dropped"])
    tel = h.telemetry()[-1]
    # the frames the host did not take were dropped and counted, never waited for
    assert tel["tx_dropped"] >= 2 and tel["loop_errors"] == 0
    ticks = [t["ticks"] for t in h.telemetry()[seen - 1:]]
    assert max(b - a for a, b in zip(ticks, ticks[1:])) >= 10 * (tel["tx_dropped"] + 1) - 5


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_a_tick_hung_in_the_actuator_write_resets_the_pico_with_every_pin_off(pico):
    """Channels 5 and 6 fill on their shared pump; the actuator write hangs after
    driving the pins. The watchdog (the board file's wdt_ms, started just before the
    first tick) resets the board: every pin low within wdt_ms + 2 ticks."""
    h = pico
    wdt_ms = h.pt.cfg["wdt_ms"]
    assert wdt_ms <= 100
    h.send(P.CLEAR_FAULT, channel=5)
    h.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)       # both empty, so both fill
    h.run(400, until=lambda h: h.kpa[-1][4] < 3.0 and h.kpa[-1][5] < 3.0)
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.run(2)
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=33000)
    # (ch6 is unproven since power-on: its first fill waits for a vacuum probe)
    h.run(100, until=lambda h: h.levels[-1][8] and h.levels[-1][10] and h.levels[-1][18])
    assert h.levels[-1][18], "pump 2 fills channels 5 and 6"
    resets = h.pt.board.resets
    h.pt.board.gpio_in(HANG_WRITE_PIN, True)
    k0 = len(h.levels)
    h.run(wdt_ms // 10 + 20, heartbeat=False, until=lambda h: h.pt.board.resets > resets
          and not any(h.levels[-1]))
    assert h.pt.board.resets == resets + 1                # a starved watchdog resets it
    off = next(k for k in range(k0, len(h.levels)) if not any(h.levels[k]))
    assert off - k0 <= wdt_ms // 10 + 2, (off - k0)
    assert all(not any(lv) for lv in h.levels[off:])
    assert max(h.peak_kpa) <= LIMIT_KPA + 2.0, h.peak_kpa
