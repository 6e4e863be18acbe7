"""The safe state keeps what releases air, and a bus glitch costs a stale reading (issue
21): on the twin running the board's own Firmware, judged by the twin's TRUE chamber
pressure (the limit + 2 kPa) and by the pins the board writes.

A pump that runs with its pin low (a MOSFET failed short) behind a fill valve stuck
open fills its chamber whatever the board writes: the safety's relief holds the
chamber's vacuum path open. STOP, a loop fault and a boot each write "every actuator
off"; with the relief's vacuum path closed too the chamber refills to the pump's stall
(69.0 kPa after STOP on the core whose safe state closed it).
"""
import pytest

from sorx import protocol as P
from sorx.core import READ_AGE_MAX, S_GAIT
from sorx.firmware import LOOP_FAULT_NAMES
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0
PUMP2 = 2              # ch5-8's pressure pump


def _ghost(b, ch):
    """Pump 2 (ch5-8's) runs whatever its pin says and ch's fill valve sticks open."""
    assert b.plant.pump_in[ch - 1] == PUMP2
    F.ghost_pump(b, ch)


def _held_on_its_vacuum(b, ch, ticks=100):
    """The last `ticks`: ch's vacuum path written open every tick, pump 2 and every
    fill valve written off, the chamber well under its limit."""
    i = ch - 1
    vout, pout = b.plant.valve_out[i], b.plant.pump_out[i]
    last = b.trace[-ticks:]
    assert all(v[vout] and u[pout] for t, p, v, u in last)
    assert not any(u[PUMP2] for t, p, v, u in last)
    assert not any(v[b.plant.valve_in[k]] for t, p, v, u in last for k in range(8))
    assert b.true_kpa(i) < LIMIT_KPA - 5.0


def _walk_then_ghost(ch, after_s):
    b = F.Bench()
    b.walk()
    b.run(2.0)
    _ghost(b, ch)
    b.mark_fault()
    b.run(after_s)
    return b


# ---- point 1: a relief survives every all-off path ----------------------------------

@pytest.mark.parametrize("ch, after_s", [(5, 0.3), (5, 1.0), (8, 0.3), (1, 1.0)])
def test_stop_keeps_a_reliefs_vacuum_path_and_the_loop_until_it_ends(ch, after_s):
    """STOP during a walk behind a ghost pump (before its relief began, or during it):
    every pump off but the relief's vacuum, and the loop does not leave while it runs
    (main.py would write every pin off and reset)."""
    if ch == 1:
        b = F.Bench()
        b.walk()
        b.run(2.0)

        def f(valves, pumps):
            pumps[0] = 1                 # ch1-4's pressure pump
            return valves, pumps
        F.wrap_cmd(b, f)
        b.plant.stick_valve(b.plant.valve_in[0], 1)
        b.mark_fault()
        b.run(after_s)
    else:
        b = _walk_then_ghost(ch, after_s)
    seq = b.send(P.STOP)
    b.trace = []
    b.run(4.0)
    fw = b.tw.firmware
    assert b.reply(seq) == "ack" and fw.stopped
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    i = ch - 1
    vout, pout = b.plant.valve_out[i], b.plant.pump_out[i]
    last = b.trace[-100:]
    assert all(v[vout] and u[pout] for t, p, v, u in last)
    # every other pin off: the relief's vacuum valve and pump are all that run
    assert all(sum(v) == 1 and sum(u) == 1 for t, p, v, u in last)
    assert b.true_kpa(i) < LIMIT_KPA - 5.0
    assert b.core.safety.relief[i]
    # the loop goes on (run() does not return) while the relief runs
    assert fw.run(lambda us: None, max_ticks=300) == 300


def test_a_loop_fault_mid_relief_keeps_its_vacuum_path():
    """An exception in the control (a bug) while ch5's relief runs: the loop fault's
    safe state keeps the relief (on the core that wrote every pin off: 69.0 kPa)."""
    b = _walk_then_ghost(5, 1.0)
    assert b.core.safety.relief[4]
    ctrl = b.core.ctrl
    state = {"n": 0}

    def bug(*a):
        state["n"] += 1
        raise RuntimeError("a bug")
    ctrl.update = bug              # (Algorithm 1's pass: the control stage)
    b.trace = []
    b.run(4.0)
    fw = b.tw.firmware
    assert LOOP_FAULT_NAMES[fw.loop_fault] == "control" and state["n"] == 1
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    _held_on_its_vacuum(b, 5)


def test_a_link_loss_beside_a_probe_fighting_a_ghost_pump_is_a_relief():
    """A walk ends on the ghost pump's first rise (ch5's sensor distrusted, its probe
    on the vacuum pump); the host falls silent: the link loss vents every chamber beside
    the probe on that pump, and the probe's reading rises with its vacuum path open (on
    the core without that rule: 38.4 kPa true, a relief only once the probe gave up)."""
    b = _walk_then_ghost(5, 0.3)
    b.every = 0                     # no heartbeats: the link is lost 0.5 s on
    b.trace = []
    b.run(4.0)
    assert b.tw.core.timed_out
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    _held_on_its_vacuum(b, 5)


def test_a_boot_vent_that_runs_out_of_time_hands_the_chamber_to_a_relief():
    """Power-on with ch5 at 30 kPa behind the ghost pump: the boot vent cannot bring it
    down, so its vacuum path stays open through the zero and the core starts it in a
    relief (on the boot that closed it: the chamber refilled to 69 kPa, zero fault)."""
    start = [0.0] * 8
    start[4] = 30.0
    b = F.Bench(boot=True, start_kpa=start, before_boot=lambda b: _ghost(b, 5),
                board_overrides={"boot_vent_s": 1.0})
    assert b.boot_left == [4] and b.core.safety.relief[4]
    b.trace = []
    b.walk()
    b.run(3.0)
    assert max(b.boot_peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.boot_peak_kpa
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    _held_on_its_vacuum(b, 5)


# ---- point 2: a sensor-bus error costs a stale reading ------------------------------

def _eio(b, when):
    """From now on, the HAL's read raises OSError(EIO) on the ticks when(n) says."""
    read = b.hal.read_pressures_pa
    n = [0]

    def bad(out):
        n[0] += 1
        if when(n[0]):
            raise OSError(5, "EIO")
        read(out)
    b.hal.read_pressures_pa = bad
    return n


@pytest.mark.parametrize("when", [lambda n: n == 1, lambda n: n % 7 == 0],
                         ids=["once", "one_in_7"])
def test_a_transient_bus_error_costs_a_stale_reading_not_the_walk(when):
    """A single EIO during a walk (or one read in seven): no loop fault, no channel
    fault, the walk goes on (on the core that latched loop_fault at the first one, and
    every pin stayed off until a reset)."""
    b = F.Bench()
    b.walk()
    b.run(3.0)
    _eio(b, when)
    b.run(4.0)
    fw = b.tw.firmware
    assert fw.loop_fault == 0 and fw.loop_errors == 0
    assert b.core.read_errors >= 1 and b.core.state == S_GAIT
    assert list(b.core.safety.fault) == [0] * 8
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa


def test_a_bus_that_stays_down_latches_the_loop_fault_within_the_budget():
    """Every read raises from now on: the stale readings are handed over while each is
    at most READ_AGE_MAX ticks old, then the loop fault (sensors) writes every pin off."""
    b = F.Bench()
    b.channel(5, 33)
    b.run(0.2)                       # ch5 filling: its fill pins are on
    assert b.core.ctrl.pumps[PUMP2]
    b.trace = []
    fw = b.tw.firmware
    s0 = fw.steps
    _eio(b, lambda n: True)
    b.run(0.5)
    assert LOOP_FAULT_NAMES[fw.loop_fault] == "sensors"
    k = fw.fault_step - s0          # the fault's tick, from the first failed read
    assert 1 <= k <= READ_AGE_MAX, k
    assert all(not any(u) and not any(v) for t, p, v, u in b.trace[k:])
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa


def test_a_safety_that_raises_in_the_safe_state_leaves_every_pin_off():
    """A bug in the safety's own hold (where the loop fault may have come from): the
    safe state writes every pin off, the relief's vacuum path too, and runs clean."""
    b = _walk_then_ghost(5, 1.0)
    core = b.core

    def bug(*a):
        raise RuntimeError("a bug")
    core.ctrl.update = bug
    core.safety.hold = bug
    b.trace = []
    b.run(0.5)
    fw = b.tw.firmware
    assert LOOP_FAULT_NAMES[fw.loop_fault] == "control" and not fw.off_failed
    assert all(not any(v) and not any(u) for t, p, v, u in b.trace[2:])
    assert fw.clean_ticks >= 40


def test_a_bus_down_in_the_safe_state_keeps_the_relief_and_feeds_the_loop():
    """ch5's relief runs behind the ghost pump; STOP; then every read raises: the safe
    state keeps the relief's vacuum path (the readings unjudged) and runs clean."""
    b = _walk_then_ghost(5, 1.0)
    b.send(P.STOP)
    b.run(0.2)
    _eio(b, lambda n: True)
    b.trace = []
    b.run(2.0)
    fw = b.tw.firmware
    assert fw.stopped and not fw.off_failed and fw.loop_fault == 0
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    _held_on_its_vacuum(b, 5)
