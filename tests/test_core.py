"""The tick: gaits over the clock phase, safety, command refusal, the timeout vent."""
import pytest

from sorx import gaits
from sorx.pressure_control import DEPRESSURIZE, OFF, PRESSURIZE
from sorx.safety import (BAD_CHANNEL, BAD_GAIT, BAD_MODE, FAULT_OVER_LIMIT, FAULT_PERSISTS,
                         FAULT_SENSOR, FAULTED, INVALID_PA, NOT_A_NUMBER, OK, OUT_OF_RANGE,
                         UNREACHABLE)
from sorx.ticks import ManualClock, TICKS_PERIOD, ticks_add, ticks_diff

import still_calibration

HALF_US = 3300000
QUARTER_US = 1650000


@pytest.fixture(scope="module")
def still_cal():
    """still_calibration's (conftest's follow_s 30 is beyond the ceiling)."""
    return still_calibration.load()


def run(core, clock, us, step=10000):
    for _ in range(us // step):
        clock.advance_us(step)
        core.tick()


def ramp(core, clock, hal, i, to_pa, pa_per_tick=1000, step=10000):
    """Channel i's reading moves to to_pa as a chamber's air does (100 kPa/s: no
    chamber vents faster than 250, sorx.safety), a tick at a time."""
    while hal.readings_pa[i] != to_pa:
        d = to_pa - hal.readings_pa[i]
        hal.readings_pa[i] += max(-pa_per_tick, min(pa_per_tick, d))
        run(core, clock, step, step)


def snapshot(core):
    c = core.ctrl
    return bytes(c.mode), list(c.desired_pa), bytes(c.valves), bytes(c.pumps), core.state


def test_boot_closes_everything(rig):
    core, hal, _ = rig
    assert hal.writes == 1 and not any(hal.valves) and not any(hal.pumps)


def test_ticks_wrap():
    near = TICKS_PERIOD - 5
    assert ticks_diff(ticks_add(near, 10), near) == 10
    assert ticks_diff(near, ticks_add(near, 10)) == -10
    assert ticks_add(near, 10) == 5


def test_walk_sequence_follows_the_paper(rig):
    core, hal, clock = rig
    assert core.set_gait(gaits.WALK, 132.0) == OK
    run(core, clock, 10000)
    m, d = core.ctrl.mode, core.ctrl.desired_pa
    # tripod A's first quarter: E1+E3 (ch3) and E5 (ch7) pressurize, the rest rest
    assert m[2] == PRESSURIZE and d[2] == 19999 and m[6] == PRESSURIZE and d[6] == 16927
    assert all(m[i] == DEPRESSURIZE and d[i] == -15000 for i in (0, 1, 3, 4, 5, 7))
    run(core, clock, QUARTER_US)   # second quarter: A's bending (ch4, ch8) too
    assert m[3] == PRESSURIZE and m[7] == PRESSURIZE and d[3] == 30000
    assert m[2] == PRESSURIZE   # extension holds
    run(core, clock, QUARTER_US)   # tripod B's half
    assert m[0] == PRESSURIZE and m[4] == PRESSURIZE and m[2] == DEPRESSURIZE
    assert m[1] == DEPRESSURIZE and m[3] == DEPRESSURIZE
    run(core, clock, QUARTER_US)
    assert m[1] == PRESSURIZE and m[5] == PRESSURIZE
    run(core, clock, QUARTER_US)
    assert core.gaits.cycles == 1 and core.gaits.half == 0


@pytest.mark.parametrize("gait,a_bend,b_bend", [(gaits.LEFT, {3}, set()),
                                                 (gaits.RIGHT, set(), {1})])
def test_turns_bend_only_the_legs_opposite_the_turn(rig, gait, a_bend, b_bend):
    core, hal, clock = rig
    core.set_gait(gait, 132.0)
    run(core, clock, QUARTER_US + 20000)
    bent = {i for i in (1, 3, 5, 7) if core.ctrl.mode[i] == PRESSURIZE}
    assert bent == a_bend
    run(core, clock, HALF_US)
    bent = {i for i in (1, 3, 5, 7) if core.ctrl.mode[i] == PRESSURIZE}
    assert bent == b_bend


@pytest.mark.parametrize("gait,leg", [(gaits.LEFT, 3), (gaits.RIGHT, 1), (gaits.WALK, 3)])
def test_a_partial_stroke_bends_at_its_share_of_the_bend_pressure(rig, gait, leg):
    """stroke_pct sets the bending parts' pressure to that percent of gait.bend_kpa
    (the turn's own bend, or a walk's), nothing else; outside 1-100 it is refused
    and changes nothing."""
    core, hal, clock = rig
    full = int(round(core.cal.bend_kpa * 1000))
    before = snapshot(core)
    for bad in (0, 101, 68.0, "68"):
        assert core.set_gait(gait, 132.0, 0.0, bad) == BAD_GAIT
        assert snapshot(core) == before
    assert core.set_gait(gait, 132.0, 0.0, 68) == OK
    assert core.gaits.stroke_pct == 68
    bend = [core.gaits.desired_pa[k] for k in gaits._BEND_AT[gait]]
    assert bend and all(v == (full * 68 + 50) // 100 for v in bend)
    stance = [core.gaits.desired_pa[k] for k in gaits._TEMPLATES[gait][2]]
    core.set_gait(gait, 132.0)
    run(core, clock, 2 * HALF_US)
    assert core.gaits.stroke_pct == 100
    assert [core.gaits.desired_pa[k] for k in gaits._BEND_AT[gait]] == [full] * len(bend)
    assert [core.gaits.desired_pa[k] for k in gaits._TEMPLATES[gait][2]] == stance


def test_new_gait_waits_for_the_half_phase_boundary(rig):
    core, hal, clock = rig
    core.set_gait(gaits.WALK, 132.0)
    run(core, clock, QUARTER_US + 20000)
    assert core.set_gait(gaits.LEFT, 140.0) == OK
    run(core, clock, 100000)
    assert core.gaits.gait == gaits.WALK and core.ctrl.mode[7] == PRESSURIZE
    run(core, clock, HALF_US - QUARTER_US)
    assert core.gaits.gait == gaits.LEFT and core.gaits.half == 1
    assert core.ctrl.desired_pa[0] > 19999   # 140 mm needs more than 132 mm


@pytest.mark.parametrize("gait", gaits.TABLE_GAITS)
def test_a_gait_table_filled_over_its_base_is_its_template_entry_by_entry(gait):
    """A table's fill (a board's set-gait, in the tick of its last inverse) copies the
    gait's rest and bend entries from its base and writes only the stance entries: the
    same table as the template read entry by entry (a stance setpoint's PRESSURIZE at
    or below rest is a DEPRESSURIZE)."""
    import random
    rnd = random.Random(gait)
    src, tmodes, _ = gaits._TEMPLATES[gait]
    for t in range(20):
        values = [rnd.randint(-20000, 36000) for _ in range(6)]
        if t % 4 == 0:
            values[2 + t % 3] = values[0]                    # a setpoint at rest
        want_m = bytearray(32)
        want_d = [0] * 32
        for k in range(32):
            m = tmodes[k]
            if m == PRESSURIZE and src[k] >= 2 and values[src[k]] <= values[0]:
                m = DEPRESSURIZE
            want_m[k], want_d[k] = m, values[src[k]]
        for base in (None, gaits.base_table(gait, values)):
            modes, desired = bytearray(b"\x07" * 32), [-1] * 32    # (stale: overwritten)
            gaits.fill_table(gait, values, modes, desired, base)
            assert modes == want_m and list(desired) == want_d


def test_stand_holds_both_tripods(rig):
    core, hal, clock = rig
    core.set_gait(gaits.STAND, 125.0)
    run(core, clock, 8 * HALF_US, step=100000)
    m = core.ctrl.mode
    assert all(m[i] != OFF for i in (0, 2, 4, 6))
    assert all(m[i] == DEPRESSURIZE for i in (1, 3, 5, 7))


def test_bad_commands_are_refused_and_change_nothing(rig):
    core, hal, clock = rig
    core.set_channel(3, PRESSURIZE, 10000)
    before = snapshot(core)
    for args, reason in (((0, PRESSURIZE, 0), BAD_CHANNEL), ((9, PRESSURIZE, 0), BAD_CHANNEL),
                         ((3, 7, 0), BAD_MODE), ((3, PRESSURIZE, 33001), OUT_OF_RANGE),
                         ((3, PRESSURIZE, -20001), OUT_OF_RANGE),
                         ((3, PRESSURIZE, float("nan")), NOT_A_NUMBER),
                         (("3", PRESSURIZE, 0), BAD_CHANNEL)):
        assert core.set_channel(*args) == reason, args
        assert snapshot(core) == before
    assert core.set_gait(99) == BAD_GAIT
    assert core.set_gait(gaits.WALK, 200.0) == UNREACHABLE
    assert core.set_gait(gaits.WALK, float("nan")) == NOT_A_NUMBER
    assert snapshot(core) == before
    # the paper's actuators risk breaking above 36 kPa: bending is limited as extension
    assert core.set_channel(4, PRESSURIZE, 33001) == OUT_OF_RANGE
    assert core.set_channel(4, PRESSURIZE, 33000) == OK


def test_over_limit_cuts_latches_and_vents(rig):
    core, hal, clock = rig
    core.set_channel(3, PRESSURIZE, 30000)
    run(core, clock, 10000)
    assert core.ctrl.open_in[2]
    hal.readings_pa[2] = 36001
    run(core, clock, 10000)
    assert not core.ctrl.open_in[2] and core.safety.fault[2] == FAULT_OVER_LIMIT
    assert core.ctrl.open_out[2]                       # venting down
    assert core.set_channel(3, PRESSURIZE, 10000) == FAULTED
    assert core.clear_fault(3) == FAULT_PERSISTS
    ramp(core, clock, hal, 2, 0)
    run(core, clock, 200000)                           # the vent settles, then ends
    assert core.ctrl.mode[2] == OFF
    assert core.safety.fault[2] == FAULT_OVER_LIMIT    # still latched
    assert core.clear_fault(3) == OK
    assert core.set_channel(3, PRESSURIZE, 10000) == OK


@pytest.mark.parametrize("reading", [INVALID_PA, -99000, 151000])
def test_implausible_reading_faults_the_channel_closed(rig, reading):
    core, hal, clock = rig
    core.set_channel(1, PRESSURIZE, 30000)
    run(core, clock, 10000)
    hal.readings_pa[0] = reading
    run(core, clock, 10000)
    assert core.safety.fault[0] == FAULT_SENSOR
    assert not core.ctrl.open_in[0] and not core.ctrl.open_out[0] and not hal.valves[0]


def test_no_command_within_timeout_vents_then_closes(still_cal):
    from fake_hal import FakeHAL
    from sorx.core import Core, S_IDLE, S_VENT
    hal, clock = FakeHAL(), ManualClock()
    core = Core(hal, clock, still_cal, command_timeout_ms=500)
    core.set_channel(3, PRESSURIZE, 20000)
    for k in range(40):                  # it fills as a chamber can (50 kPa/s)
        hal.readings_pa[2] = 500 * (k + 1)
        run(core, clock, 10000)
    core.heartbeat()
    run(core, clock, 400000)
    assert core.state != S_VENT and core.ctrl.mode[2] == PRESSURIZE
    run(core, clock, 200000)
    assert core.timed_out and core.state == S_VENT and core.ctrl.open_out[2]
    hal.readings_pa[2] = 0
    run(core, clock, 200000)
    assert core.state == S_IDLE and not any(hal.valves) and not any(hal.pumps)
    core.heartbeat()                     # a heartbeat does not resume
    assert core.timed_out
    assert core.set_channel(3, PRESSURIZE, 10000) == OK and not core.timed_out


# ---- behaviours each shown to fail on a core broken the way they guard against
# (tests/test_mutants.py runs the same checks on the broken cores)

def check_sensor_fault_keeps_its_channel_off_for_the_rest_of_the_gait(core, hal, clock):
    core.set_gait(gaits.WALK, 132.0)
    run(core, clock, QUARTER_US // 2)
    assert core.ctrl.mode[2] == PRESSURIZE                  # ch3 (E1+E3) filling
    hal.readings_pa[2] = INVALID_PA
    run(core, clock, 10000)
    hal.readings_pa[2] = 0                                   # it reads again, but ...
    assert core.safety.fault[2] == FAULT_SENSOR
    for _ in range(3 * 4):                                   # ... three cycles later
        run(core, clock, QUARTER_US)
        assert core.ctrl.mode[2] == OFF and not core.ctrl.open_in[2]
        assert not core.ctrl.open_out[2] and not hal.valves[4] and not hal.valves[5]
    assert core.state == S_GAIT_STATE and core.gaits.cycles >= 3


def check_vent_up_from_vacuum_pressurizes_to_atmosphere(core, hal, clock):
    core.set_channel(5, DEPRESSURIZE, -15000)
    run(core, clock, 10000)                  # the vacuum path opens, then the reading falls
    ramp(core, clock, hal, 4, -15000)
    core.vent()
    run(core, clock, 10000)
    assert core.ctrl.mode[4] == PRESSURIZE and core.ctrl.desired_pa[4] == 0
    assert core.ctrl.open_in[4] and hal.valves[8] and not hal.valves[9]
    hal.readings_pa[4] = 0
    run(core, clock, 200000)
    assert core.ctrl.mode[4] == OFF and not any(hal.valves) and not any(hal.pumps)


def check_a_manual_command_after_a_gait_reports_manual(core, hal, clock):
    from sorx import messages as M
    from sorx.protocol import Encoder, TELEMETRY_LEN

    class FW:                                               # the counters telemetry reads
        tick_us = tick_max_us = tick_max_period_us = overruns = nacks = link_losses = 0
        loop_fault = loop_errors = echoes = stopped = 0
        session = tx_dropped = cmd_dropped = foreign = rx_max = 0

        @staticmethod
        def heap_free_blocks():
            return -1

        class decoder:
            frames = bad_crc = 0

            @staticmethod
            def dropped():
                return 0
    core.set_gait(gaits.WALK, 132.0, 0.03)
    run(core, clock, QUARTER_US)
    enc = Encoder()
    M.fill_telemetry(enc, core, FW)
    t = M.parse(0x82, 0, bytes(enc.body[enc.payload_at:enc.payload_at + TELEMETRY_LEN]))
    assert t["height_mm"] == 132.0 and t["roll_rad"] == 0.03 and t["gait"] == gaits.WALK
    assert t["desired_pa"] == list(core.ctrl.desired_pa) and any(t["desired_pa"])
    assert core.set_channel(3, PRESSURIZE, 10000) == OK
    run(core, clock, 2 * QUARTER_US)
    enc = Encoder()
    M.fill_telemetry(enc, core, FW)
    t = M.parse(0x82, 0, bytes(enc.body[enc.payload_at:enc.payload_at + TELEMETRY_LEN]))
    assert t["state"] == 1 and t["gait"] == gaits.IDLE and core.gait_name() == "manual"
    assert t["modes"][2] == PRESSURIZE and core.ctrl.desired_pa[2] == 10000
    assert t["desired_pa"][2] == 10000 and t["height_mm"] == 0.0      # no gait runs


S_GAIT_STATE = 2


def test_a_sensor_fault_during_a_gait_keeps_its_channel_off(rig):
    check_sensor_fault_keeps_its_channel_off_for_the_rest_of_the_gait(*rig)


def test_a_vent_up_from_vacuum_pressurizes_to_atmosphere(rig):
    check_vent_up_from_vacuum_pressurizes_to_atmosphere(*rig)


def test_a_manual_command_after_a_gait_reports_the_manual_state(rig):
    check_a_manual_command_after_a_gait_reports_manual(*rig)
