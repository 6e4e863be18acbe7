"""device/code.py (CircuitPython) on fake CircuitPython modules (board, digitalio,
supervisor, microcontroller, watchdog), on CPython: no CircuitPython interpreter is at
hand, so this checks the entry point, the HAL, the clock and the STOP flag, with and
without a watchdog, by pin level."""
import json
import sys

import pytest

from host_script import Script
from sorx import messages as M, protocol as P
from sorx.firmware import LOOP_FAULT_NAMES
from sorx.pressure_control import PRESSURIZE

import mpy

CPFAKES = mpy.TESTS / "cpfakes"
BOARD = mpy.DEVICE / "boards" / "feather_rp2040_cp.json"
MODULES = ("board", "digitalio", "supervisor", "microcontroller", "watchdog", "machine",
           "micropython", "fake_host", "code", "hal_circuitpython", "board_config",
           "pressure_sensors", "ads1115")


@pytest.fixture
def cp(monkeypatch, tmp_path):
    monkeypatch.syspath_prepend(str(mpy.TESTS / "mpfakes"))
    monkeypatch.syspath_prepend(str(mpy.DEVICE))
    monkeypatch.syspath_prepend(str(CPFAKES))
    for m in MODULES:
        monkeypatch.delitem(sys.modules, m, raising=False)
    cfg = json.loads(BOARD.read_text())
    cfg["boot_vent_s"] = 0.01
    path = tmp_path / "board.json"
    path.write_text(json.dumps(cfg))
    import board
    import digitalio
    import machine
    import microcontroller
    import code as entry
    monkeypatch.setattr(entry.time, "sleep", lambda s: None)
    machine.reset_state()
    digitalio.reset_state()
    board.reset_state(cfg["valves"])
    microcontroller.reset_state()
    yield entry, cfg, str(path)
    for m in MODULES:
        sys.modules.pop(m, None)


def run(cp, script, n, has_watchdog=True, write_fault=None):
    entry, cfg, path = cp
    import board
    import digitalio
    import microcontroller
    import supervisor
    from fake_host import ScriptedStream
    microcontroller.HAS_WATCHDOG[0] = has_watchdog
    data, sched = script.build(n + 1)
    stream = ScriptedStream(data, sched, 1 << 20)
    pins = cfg["valves"] + cfg["pumps"]
    high = []

    def sleep_us(us):
        supervisor.NOW_MS[0] += us // 1000
        high.append(any(digitalio.level(p) for p in pins))
        board.step()
        if write_fault is not None and len(high) == write_fault:
            digitalio.FAULT[0], digitalio.FAULT[1] = digitalio.WRITES[0], 1

    fw = entry.start(path, stream=stream, sleep_us=sleep_us, max_ticks=n, session_base=0)
    frames, _ = M.decode_all(bytes(stream.out[:stream.n_out]))
    return fw, frames, high, [digitalio.level(p) for p in pins]


def host(n):
    s = Script()
    s.send(0, P.HELLO)
    s.send(5, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    s.heartbeats(10, n)
    s.send(50, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=10000)
    return s


def test_code_py_runs_the_firmware_and_follows_commands(cp):
    import microcontroller
    fw, frames, high, pins = run(cp, host(100), 100)
    assert frames[0]["type"] == "version"
    tel = [f for f in frames if f["type"] == "telemetry"]
    # ch3 filled toward its 20 kPa (its fill valve open on the way) without a fault
    assert tel[-1]["pressure_pa"][2] > 15000 and any(t["valves"][4] for t in tel)
    assert not any(tel[-1]["faults"])
    assert any(high[10:]) and not any(pins)        # code.py wrote every pin off on exit
    assert microcontroller.FEEDS[0] == 100 and fw.loop_errors == 0


@pytest.mark.parametrize("has_watchdog", [True, False])
def test_a_pin_write_that_raises_leaves_every_pin_off(cp, has_watchdog):
    """No watchdog must not mean no safety: the loop's own fault handling drives every
    pin off in the tick of the exception, with or without one."""
    import microcontroller
    fw, frames, high, pins = run(cp, host(120), 120, has_watchdog, write_fault=50)
    k = fw.fault_step
    assert LOOP_FAULT_NAMES[fw.loop_fault] == "actuators" and 50 <= k <= 52
    assert any(high[10:k]) and not any(high[k:])
    assert fw.steps == 120                          # it went on, in the safe state
    assert microcontroller.FEEDS[0] == (120 if has_watchdog else 0)


def test_stop_sets_the_nvm_flag_and_the_next_boot_stays_idle(cp):
    import microcontroller
    s = host(100)
    s.send(60, P.STOP)
    fw, frames, high, pins = run(cp, s, 1000)
    assert fw.stopped and fw.steps < 1000 and not any(pins)
    assert microcontroller.nvm[0] == 0xA5 and microcontroller.RESETS[0] == 1
    fw2, frames2, high2, pins2 = run(cp, host(50), 50)
    assert fw2 is None and frames2 == [] and not any(pins2)
    assert microcontroller.nvm[0] == 0                # taken: the next boot runs again


def test_the_circuitpython_clock_is_wrap_safe(cp):
    import supervisor
    from hal_circuitpython import CircuitPythonClock
    from sorx.ticks import ticks_diff
    supervisor.NOW_MS[0] = (1 << 29) - 25            # ticks_ms wraps in 25 ms
    c = CircuitPythonClock()
    t0 = c.ticks_us()
    for _ in range(10):
        supervisor.NOW_MS[0] += 10
    assert ticks_diff(c.ticks_us(), t0) == 100000
