"""Algorithm 1: unit cases, the SPEC invariants as hypothesis properties, and a stateful
machine that drives random commands and pressures through the whole tick."""
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule

from sorx.core import Core
from sorx.pressure_control import (DEPRESSURIZE, OFF, PRESSURIZE, PressureController,
                                   default_actuator_map)
from sorx.safety import FAULT_NONE, OK
from sorx.ticks import ManualClock

from controller_props import PROPERTIES
from fake_hal import FakeHAL
from strength import examples


@pytest.mark.parametrize("name", sorted(PROPERTIES))
def test_invariant_holds(name):
    PROPERTIES[name](PressureController, max_examples=examples(300))()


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


def _ticks(c, readings, n, t0_us=0):
    for k in range(n):
        c.update(readings, t0_us + 10000 * (k + 1))
    return t0_us + 10000 * n


def test_vent_drives_to_atmosphere_settles_then_closes():
    c = PressureController([5000] * 8, [36000] * 8)
    c.vent(0, 20000)
    c.update([20000] + [0] * 7, 10000)
    assert c.open_out[0] and c.mode[0] == DEPRESSURIZE
    t = _ticks(c, [0] * 8, 1, 10000)
    assert not c.open_out[0] and c.mode[0] == DEPRESSURIZE     # closed, settling
    _ticks(c, [0] * 8, 12, t)
    assert c.mode[0] == OFF and not c.venting[0] and not c.failed[0]


def test_vent_up_from_vacuum_pressurizes_to_atmosphere():
    c = PressureController([5000] * 8, [36000] * 8)
    c.vent(3, -15000)
    c.update([0, 0, 0, -15000, 0, 0, 0, 0], 10000)
    assert c.open_in[3] and not c.open_out[3] and c.mode[3] == PRESSURIZE
    assert c.desired_pa[3] == 0


def test_a_reading_inside_eps_is_still_vented_to_within_the_band():
    """Algorithm 1's eps is 5 kPa: a vent that used it left up to 5 kPa trapped."""
    c = PressureController([5000] * 8, [36000] * 8, vent_band_pa=1000)
    c.vent(0, 4000)
    c.update([4000] + [0] * 7, 10000)
    assert c.open_out[0]
    c.vent(1, 900)                    # already inside the band: closed at once
    assert c.mode[1] == OFF and not c.venting[1]


def test_a_vent_that_settles_outside_the_band_aims_again():
    c = PressureController([5000] * 8, [36000] * 8, vent_band_pa=1000)
    c.vent(0, 20000)
    t = _ticks(c, [20000] + [0] * 7, 1)
    t = _ticks(c, [-100] + [0] * 7, 1, t)   # crossed: closes
    t = _ticks(c, [-3000] + [0] * 7, 12, t)  # overshot to -3 kPa and stays there
    assert c.mode[0] == PRESSURIZE and c.venting[0] and c.open_in[0]


def test_a_vent_ends_by_time_whatever_the_reading_says():
    c = PressureController([5000] * 8, [36000] * 8, vent_timeout_us=3000000,
                           follow_us=10 ** 8)
    c.vent(0, 40000, 0)
    t = _ticks(c, [40000] + [0] * 7, 299)
    assert c.open_out[0] and not c.failed[0]
    _ticks(c, [40000] + [0] * 7, 2, t)
    assert c.failed[0] and c.mode[0] == OFF and not c.open_out[0] and not any(c.pumps)


@pytest.mark.parametrize("stuck_pa, mode, desired", [(40000, DEPRESSURIZE, 0),
                                                     (5000, PRESSURIZE, 25000),
                                                     (-9000, DEPRESSURIZE, -15000)])
def test_an_open_path_whose_reading_does_not_move_closes_the_channel(stuck_pa, mode, desired):
    c = PressureController([5000] * 8, [36000] * 8, follow_pa=1500, follow_us=500000)
    c.command(2, mode, desired)
    readings = [0] * 8
    readings[2] = stuck_pa
    t = _ticks(c, readings, 49)
    assert (c.open_in[2] or c.open_out[2]) and not c.failed[2]
    _ticks(c, readings, 2, t)
    assert c.failed[2] and c.mode[2] == OFF and not c.open_in[2] and not c.open_out[2]
    assert not any(c.pumps)


def test_the_follow_check_waits_for_fresh_readings_on_a_slow_board():
    """A board whose ticks overrun (100 ms here) and whose inputs are read in turn (a
    reading fresh every 4th tick, ages 0-3): a stuck reading is judged once its window
    holds 4 fresh readings, not at follow_s alone; a reading 4 ticks old (a bus that
    stopped) is judged at follow_s."""
    for ages, first_fault_s in (((0, 1, 2, 3), 1.6), ((0, 1, 2, 3, 4, 5, 6, 7), 0.5)):
        c = PressureController([5000] * 8, [36000] * 8, follow_pa=1500, follow_us=500000)
        c.command(2, PRESSURIZE, 25000)
        readings = [0] * 8
        fault_s = None
        for k in range(40):
            c.age_ticks[2] = ages[k % len(ages)]
            c.update(readings, 100000 * (k + 1))
            if c.failed[2]:
                fault_s = k * 0.1
                break
        assert fault_s is not None and abs(fault_s - first_fault_s) < 0.15, (ages, fault_s)


def test_a_reading_that_follows_never_trips_the_check():
    c = PressureController([5000] * 8, [36000] * 8, follow_pa=1500, follow_us=500000)
    c.command(0, PRESSURIZE, 30000)
    readings = [0] * 8
    for k in range(200):                   # 2 kPa per 0.5 s: slow, but it follows
        readings[0] = -10000 + 40 * k
        c.update(readings, 10000 * (k + 1))
    assert c.open_in[0] and not c.failed[0]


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
        prev = (bytes(ctrl.open_in), bytes(ctrl.open_out), bytes(ctrl.mode), list(ctrl.desired_pa),
                bytes(ctrl.venting))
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
            # a vent has its own band (checked in test_vent_*); Algorithm 1's is eps
            same_cmd = (m == prev[2][i] and ctrl.desired_pa[i] == prev[3][i]
                        and not prev[4][i] and not ctrl.venting[i])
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


TickMachine.TestCase.settings = settings(max_examples=examples(150), stateful_step_count=40, deadline=None)
test_tick_machine = TickMachine.TestCase


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.sampled_from((OFF, PRESSURIZE, DEPRESSURIZE)),
                          st.integers(-20000, 36000), st.integers(-25000, 40000)),
                min_size=8, max_size=8),
       st.sampled_from(("all_off", "vent", "mixed")))
def test_a_batch_of_commands_leaves_what_each_command_alone_leaves(chans, how):
    """Commands given as a batch (every channel off, a vent of every channel, a gait
    segment's load) write the actuator buffers once at its end: the same buffers and
    channel state as the commands one by one, each closing path rewriting them."""
    def opened():
        c = PressureController([5000] * 8, [36000] * 8)
        for i, (mode, desired, _) in enumerate(chans):
            c.command(i, mode, desired)
        c.update([p for _, _, p in chans], 0)        # some paths open
        return c

    def apply(c):
        for i, (mode, desired, p) in enumerate(chans):
            if how == "all_off":
                c.off(i)
            elif how == "vent" or i & 1:
                c.vent(i, p, 1000)
            else:
                c.command(i, DEPRESSURIZE if mode == PRESSURIZE else PRESSURIZE, desired)
    one = opened()
    apply(one)                                         # each command on its own
    batch = opened()
    batch.batch = 1
    apply(batch)
    batch.end_batch()
    assert batch.batch == 0
    for name in ("valves", "pumps", "open_in", "open_out", "mode", "desired_pa", "venting",
                 "follow_on"):
        assert list(getattr(batch, name)) == list(getattr(one, name)), name
    if how == "all_off":
        ref = opened()
        ref.all_off()                                  # (a batch of its own)
        assert ref.batch == 0 and not any(ref.valves) and not any(ref.pumps)
        assert list(ref.mode) == list(one.mode) and list(ref.follow_on) == list(one.follow_on)


def _buffers(c):
    return [list(getattr(c, k)) for k in ("mode", "desired_pa", "open_in", "open_out",
                                          "venting", "valves", "pumps", "failed",
                                          "followed", "rate_pa", "since_fresh")]


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_update_skips_its_loop_only_where_the_loop_changes_nothing(data):
    """Every channel OFF, closed and not venting: update() skips its channel loop (four
    buffer compares); on drawn states, some of them that one, what it leaves is what the
    loop leaves (the reference: a controller whose skip never matches)."""
    import copy
    n = 8
    ctrl = PressureController([500] * n, [36000] * n)
    closed = data.draw(st.booleans())
    for i in range(n):
        if not closed:
            ctrl.command(i, data.draw(st.sampled_from((OFF, PRESSURIZE, DEPRESSURIZE))),
                         data.draw(st.integers(-20000, 30000)))
    ctrl.pumps[data.draw(st.integers(0, len(ctrl.pumps) - 1))] = 1  # (a stale pump)
    ref = copy.deepcopy(ctrl)
    ref._closed = [255] * n
    for _ in range(data.draw(st.integers(1, 4))):
        p = data.draw(st.lists(st.integers(-30000, 40000), min_size=n, max_size=n))
        now = data.draw(st.integers(0, 10 ** 6))
        ctrl.update(p, now)
        ref.update(p, now)
        assert _buffers(ctrl) == _buffers(ref)
