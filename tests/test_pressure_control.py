"""Algorithm 1: unit cases, the SPEC invariants as hypothesis properties, and a stateful
machine that drives random commands and pressures through the whole tick."""
import pytest
from hypothesis import settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from sorx.core import Core
from sorx.pressure_control import (DEPRESSURIZE, OFF, PRESSURIZE, PressureController,
                                   default_actuator_map)
from sorx.safety import FAULT_NONE, OK
from sorx.ticks import ManualClock

from controller_props import PROPERTIES
from fake_hal import FakeHAL


@pytest.mark.parametrize("name", sorted(PROPERTIES))
def test_invariant_holds(name):
    PROPERTIES[name](PressureController)()


def test_algorithm_1_trace():
    c = PressureController([5000] * 8, [36000] * 8)
    c.command(0, PRESSURIZE, 20000)
    for p, expect in ((0, 1), (14000, 1), (19999, 1), (20000, 0), (16000, 0), (15001, 0),
                      (14999, 1)):
        c.update([p] + [0] * 7)
        assert c.open_in[0] == expect, p
        assert c.valves[0] == expect and c.pumps[0] == expect
    c.command(0, DEPRESSURIZE, -10000)
    assert not c.open_in[0]
    for p, expect in ((0, 1), (-9000, 1), (-10000, 0), (-6000, 0), (-4999, 1)):
        c.update([p] + [0] * 7)
        assert c.open_out[0] == expect, p
        assert c.valves[1] == expect and c.pumps[3] == expect


def test_shared_pump_runs_while_any_channel_needs_it():
    c = PressureController([5000] * 8, [36000] * 8)
    vin, pin, _, _, _, _ = default_actuator_map()
    assert pin[0] == pin[2]          # channels 1 and 3 share a pressure pump
    c.command(0, PRESSURIZE, 20000)
    c.command(2, PRESSURIZE, 20000)
    c.update([0, 0, 0, 0, 0, 0, 0, 0])
    assert c.pumps[pin[0]] == 1
    c.update([25000, 0, 0, 0, 0, 0, 0, 0])     # channel 1 done, channel 3 still filling
    assert c.valves[vin[0]] == 0 and c.valves[vin[2]] == 1 and c.pumps[pin[0]] == 1
    c.update([25000, 0, 25000, 0, 0, 0, 0, 0])
    assert c.pumps[pin[0]] == 0


def test_vent_drives_to_atmosphere_then_closes():
    c = PressureController([5000] * 8, [36000] * 8)
    c.vent(0, 20000)
    c.update([20000] + [0] * 7)
    assert c.open_out[0] and c.mode[0] == DEPRESSURIZE
    c.update([0] + [0] * 7)
    assert c.mode[0] == OFF and not c.open_out[0]


def test_actuator_map_is_validated():
    with pytest.raises(ValueError, match="valve is named twice"):
        PressureController([1] * 2, [1] * 2, ([0, 1], [0, 0], [1, 2], [1, 1], 3, 2))
    with pytest.raises(ValueError, match="out of range"):
        PressureController([1] * 2, [1] * 2, ([0, 1], [0, 0], [2, 9], [1, 1], 4, 2))


class TickMachine(RuleBasedStateMachine):
    """Random commands, readings and time through Core.tick, invariants after each."""

    @initialize()
    def setup(self):
        self.hal = FakeHAL()
        self.clock = ManualClock()
        self.core = Core(self.hal, self.clock, command_timeout_ms=0)
        self.prev_open = None

    @rule(ch=st.integers(0, 9), mode=st.integers(-1, 3), desired=st.integers(-30000, 60000))
    def command(self, ch, mode, desired):
        ctrl = self.core.ctrl
        before = (bytes(ctrl.mode), list(ctrl.desired_pa))
        r = self.core.set_channel(ch, mode, desired)
        if r != OK:
            assert (bytes(ctrl.mode), list(ctrl.desired_pa)) == before, "refused command changed state"
        else:
            assert ctrl.mode[ch - 1] == mode and ctrl.desired_pa[ch - 1] == desired

    @rule(gait=st.integers(0, 6), height=st.floats(110, 150))
    def gait(self, gait, height):
        self.core.set_gait(gait, height)

    @rule(ch=st.integers(0, 7), p=st.integers(-40000, 60000))
    def reading(self, ch, p):
        self.hal.readings_pa[ch] = p

    @rule(ch=st.integers(1, 8))
    def clear(self, ch):
        self.core.clear_fault(ch)

    @rule(dt=st.integers(1, 2000000))
    def tick(self, dt):
        core = self.core
        ctrl = core.ctrl
        prev = (bytes(ctrl.open_in), bytes(ctrl.open_out), bytes(ctrl.mode), list(ctrl.desired_pa))
        self.clock.advance_us(dt)
        core.tick()
        p = core.pressure_pa
        assert self.hal.valves == ctrl.valves and self.hal.pumps == ctrl.pumps
        for i in range(8):
            assert not (ctrl.open_in[i] and ctrl.open_out[i])
            if p[i] > ctrl.limit_pa[i]:
                assert not ctrl.open_in[i]
                assert core.safety.fault[i] != FAULT_NONE
            m = ctrl.mode[i]
            same_cmd = m == prev[2][i] and ctrl.desired_pa[i] == prev[3][i]
            d, e = ctrl.desired_pa[i], ctrl.eps_pa[i]
            if same_cmd and m == PRESSURIZE and d - e <= p[i] < d and p[i] <= ctrl.limit_pa[i]:
                assert ctrl.open_in[i] == prev[0][i], "chatter"
            if same_cmd and m == DEPRESSURIZE and d < p[i] <= d + e:
                assert ctrl.open_out[i] == prev[1][i], "chatter"

    @invariant()
    def outputs_match_demand(self):
        ctrl = self.core.ctrl
        for j in range(len(ctrl.pumps)):
            need = any((ctrl.pump_in[i] == j and ctrl.open_in[i]) or
                       (ctrl.pump_out[i] == j and ctrl.open_out[i]) for i in range(8))
            assert bool(ctrl.pumps[j]) == need


TickMachine.TestCase.settings = settings(max_examples=150, stateful_step_count=40, deadline=None)
test_tick_machine = TickMachine.TestCase
