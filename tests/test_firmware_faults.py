"""Every way the board's loop can fail, injected at its place, on CPython and in a real
MicroPython (device/main.py on the fake `machine`), judged by pin level: every
actuator pin is low in the very tick of the fault, the loop goes on in the safe
state, telemetry names the fault, commands are refused until it is cleared.
"""
import pytest

from board_harness import RUNTIMES, run_board
from host_script import Script
from sorx import protocol as P
from sorx.firmware import LOOP_FAULT_NAMES
from sorx.pressure_control import PRESSURIZE
from sorx.safety import FAULT_SENSOR, REASONS

FAULT_TICK = 50

# place -> (fault plan, bug, the loop_fault name telemetry must report)
PLACES = {
    "input": ({"read": [FAULT_TICK, 1, 0, 0]}, "", "input"),
    "command": ({}, "command", "command"),
    "sensors": ({"i2c": [FAULT_TICK, 1, 1, 0]}, "", "sensors"),
    "control": ({}, "control", "control"),
    "actuators": ({"pin": [FAULT_TICK, 1, 0, 0]}, "", "actuators"),
    "output": ({"write": [FAULT_TICK, 1, 0, 0]}, "", "output"),
    "watchdog": ({"wdt": [FAULT_TICK, 1, 0, 0]}, "", "watchdog"),
}


def host(n_ticks):
    s = Script()
    s.send(0, P.HELLO)
    s.send(5, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    s.heartbeats(10, n_ticks)
    # at the fault tick: a command that writes pins, and the handler bug's trigger
    s.send(FAULT_TICK, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=10000)
    s.send(FAULT_TICK, P.SET_CHANNEL, channel=2, mode=PRESSURIZE, desired_pa=10000)
    return s


@pytest.mark.parametrize("runtime", RUNTIMES)
@pytest.mark.parametrize("place", sorted(PLACES))
def test_an_exception_anywhere_leaves_every_actuator_off(place, runtime, tmp_path):
    fault, bug, name = PLACES[place]
    s = host(200)
    refused = s.send(70, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    clear = s.send(80, P.CLEAR_FAULT, channel=0)
    again = s.send(90, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    r = run_board(s, 200, runtime, tmp_path=tmp_path, fault=fault, bug=bug,
                  bug_tick=FAULT_TICK)
    assert r.error == ""
    assert any(r.high[10:FAULT_TICK]), "channel 3 was pressurizing before the fault"
    k = r.fault_step
    assert FAULT_TICK - 1 <= k <= FAULT_TICK + 10, k
    assert r.loop_fault == 0 and r.loop_errors == 1       # cleared at tick 80
    # every pin low in the tick of the fault, and from then on until the clear
    assert not any(r.high[k:81]), (k, r.high[k:81])
    tel = {t["ticks"]: t for t in r.telemetry}
    after = [t for n, t in tel.items() if k + 2 <= n < 80]
    assert after and all(LOOP_FAULT_NAMES[t["loop_fault"]] == name for t in after)
    rep = r.replies()
    assert REASONS[rep[refused]["reason"]] == "loop_fault"
    assert rep[clear]["type"] == "ack" and rep[again]["type"] == "ack"
    assert any(r.high[95:]), "after the clear the board works again"
    # it went on, and the watchdog was fed every tick (but the one whose feed raised)
    assert r.steps == 200 and r.feeds == 200 - (place == "watchdog") and r.fired == 0


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_an_actuator_that_cannot_be_written_off_starves_the_watchdog(runtime, tmp_path):
    """If even the safe state cannot be written, the watchdog is no longer fed: the
    board resets and boot.py drives every pin off."""
    s = host(300)
    r = run_board(s, 300, runtime, tmp_path=tmp_path, fault={"pin": [FAULT_TICK, 0, 0, 0]},
                  after="machine.FAULT.clear()\nimport boot")
    assert r.feeds <= FAULT_TICK + 1 and r.fired >= 1
    assert r.loop_fault and r.all_low()               # after boot.py


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_a_dead_sensor_bus_closes_every_channel(runtime, tmp_path):
    """I2C OSErrors are the driver's to catch: every reading goes invalid within two
    rounds of the ADS1115s (8 ticks), every channel latches a sensor fault."""
    s = host(150)
    r = run_board(s, 150, runtime, tmp_path=tmp_path, fault={"i2c": [FAULT_TICK, 0, 0, 0]})
    assert r.loop_fault == 0 and any(r.high[10:FAULT_TICK])
    assert not any(r.high[FAULT_TICK + 8:])
    last = r.telemetry[-1]
    assert last["faults"] == [FAULT_SENSOR] * 8 and last["pressure_pa"] == [-0x800000] * 8


def test_an_allocation_in_the_tick_is_a_fault_not_a_gc_pause(tmp_path):
    """main.py locks the heap around each tick: a tick that allocates raises there
    (and is handled as any fault) instead of silently growing the heap."""
    s = host(120)
    r = run_board(s, 120, "micropython", bug="alloc", bug_tick=FAULT_TICK)
    assert LOOP_FAULT_NAMES[r.loop_fault] == "control"
    assert not any(r.high[r.fault_step:])
