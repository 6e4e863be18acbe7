"""No chamber goes past its limit, whatever fails (issue 21): every fault injected on
the twin running the board's own Firmware and Core, judged by the twin's TRUE chamber
pressure (never the board's flags) and by the pins the board writes.

The margin is the limit + 2 kPa. Each test here fails on the core without the
pressure safety (stuck valves reached 57 kPa, frozen sensors 44-64 kPa, a chamber
pressurized at power-on 51 kPa).
"""
import json
import subprocess
import sys

import pytest
from hypothesis import example, given, settings, strategies as st

from sorx import calibration, gaits
from sorx import protocol as P
from sorx.core import S_GAIT
from sorx import safety as S
from sorx.safety import (FAULT_NAMES, FAULT_OVER_LIMIT, FAULT_SENSOR, INVALID_PA, NOT_OWNER, REASONS,
                         UNPROVEN)
from sorx.sim2d import faults as F, params as twin_params

FAULT_ZERO = getattr(S, "FAULT_ZERO", 3)   # (each test runs, and fails, on a core without it)
MARGIN_KPA = 2.0
LIMIT_KPA = 36.0
PUMP2 = 2              # ch5-8's pressure pump
V5_IN, V5_OUT, PUMP5_OUT = 8, 9, 5


def within_limit(b):
    return all(p <= lim + MARGIN_KPA for p, lim in zip(b.peak_kpa, b.limit_kpa))


# ---- point 1: over the limit, no pump reaches the chamber --------------------------

@pytest.fixture(scope="module")
def stuck_while_ch6_fills():
    """ch5 holds 30 kPa; its fill valve sticks open; ch6 (same pump) is told 33. The
    slow-fill check off (set on the loaded calibration: the loader refuses it): with
    it, ch6's fill, half of it going to ch5, is seen slow and both are distrusted
    before ch5 reaches its limit (32.8 kPa true); and so is ch5's reading rising, its
    paths closed, while pump 2 runs for ch6 (sorx.safety's _pump_rise, off here too);
    here the stuck valve takes ch5 up to it: what is left is the shut chamber's rise
    toward the limit (a relief) or the over-limit rule."""
    cal = calibration.load()
    for c in cal.channels:
        c.fill_min_pa_ms = 0
    b = F.Bench(cal=cal)
    b.core.safety._pump_rise = lambda i, v, dt: 0
    b.channel(5, 30)
    b.run(3.0)
    b.mark_fault()
    b.plant.stick_valve(V5_IN, 1)
    b.trace = []
    b.channel(6, 33)
    b.run(3.0)
    return b


def test_over_the_limit_the_shared_pump_stays_off_and_the_chamber_vents(stuck_while_ch6_fills):
    b = stuck_while_ch6_fills
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
    # caught by its shut reading's rise toward the limit (a relief: SENSOR, its vacuum
    # path held open) or, past it, by the over-limit rule
    f = b.core.safety.fault[4]
    assert f == FAULT_OVER_LIMIT or (f == FAULT_SENSOR and b.core.safety.reliefs), f
    over = [t for t, p, v, u in b.trace if p[4] > LIMIT_KPA]
    vent = [t for t, p, v, u in b.trace if v[V5_OUT]]
    assert over or vent, "the stuck valve took ch5 to its limit"
    first = min(over + vent[:1])
    # from 2 ticks after the chamber first passes the limit or its vacuum path opens
    # (the sensor, then the tick), and as many more as the twin's reading can be older
    # than one tick (the board's schedule: each channel sampled every 4th tick, read a
    # tick later, so the sample that sees the crossing is taken up to 3 ticks after
    # it), pump 2 is never written on again while the fault is latched
    late = max(b.tw.hal.age_ticks) - 1 if b.tw.params["sensor_board"] else 0
    assert not any(u[PUMP2] for t, p, v, u in b.trace if t >= first + 2 + late)
    # and ch5's vacuum path ran: it ends at atmosphere
    assert any(v[V5_OUT] and u[PUMP5_OUT] for t, p, v, u in b.trace if t >= first)
    assert b.true_kpa(4) < 2.0
    tel = b.telemetry()[-1]
    assert FAULT_NAMES[tel["faults"][4]] == FAULT_NAMES[f]


def test_a_reading_over_the_limit_ends_a_gait_and_says_why():
    b = F.Bench()
    b.walk()
    b.run(2.0)
    b.hal.override_pa[6] = 37000            # ch7 reads over its limit
    b.run(0.1)
    assert b.core.state != S_GAIT
    b.run(4.0)
    tel = b.telemetry()[-1]
    assert tel["state"] in (0, 3) and tel["gait"] == gaits.IDLE       # idle or venting
    assert FAULT_NAMES[tel["faults"][6]] in ("over_limit", "sensor")
    assert not b.plant.pumps[PUMP2]


def test_over_the_limit_blocks_the_pump_whatever_the_fault_state():
    """ch5's sensor glitched (a sensor fault is latched) and reads again; then its
    fill valve sticks and ch6 fills on the same pump: ch5's distrusted reading going
    over the limit (and its bound) still keeps pump 2 off."""
    b = F.Bench()
    b.channel(5, 20)
    b.run(2.0)
    b.hal.override_pa[4] = INVALID_PA
    b.run(0.05)
    del b.hal.override_pa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR
    b.mark_fault()
    b.plant.stick_valve(V5_IN, 1)
    b.channel(6, 33)
    b.run(3.0)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


@pytest.mark.parametrize("ch", [5, 8])
def test_a_fill_valve_stuck_open_while_walking_costs_the_gait_never_the_chamber(ch):
    b = F.stuck_fill_valve_walking(ch)
    assert within_limit(b), b.peak_kpa
    assert b.core.state != S_GAIT                     # the gait ended
    # and says where: the channel, or the one on its pump whose fill the stuck valve
    # slowed (sorx.safety's slow-fill check sees the stolen air first)
    pump = b.core.ctrl.pump_in
    assert any(b.core.safety.fault[k] for k in range(8) if pump[k] == pump[ch - 1])
    assert b.time_to_safe_s(ch - 1) < 6.0


# ---- point 2: the board bounds what it cannot see ----------------------------------

@pytest.mark.parametrize("hold_kpa", [15, 20, 25])
def test_a_sensor_frozen_while_holding_gets_only_the_budget_left(hold_kpa):
    """ch5 holds, its sensor freezes, a 33 kPa command: the pump runs only for what
    the worst-case fill allows from the last trusted reading to the limit."""
    b = F.Bench()
    b.channel(5, hold_kpa)
    b.run(3.0)
    b.hal.freeze(4)
    b.run(0.05)
    b.trace = []
    b.channel(5, 33)
    b.run(3.0)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
    assert b.core.safety.fault[4] == FAULT_SENSOR
    # the fill pump stopped within the budget: (36 - hold) at the worst-case rate,
    # the valves' delay and the lead
    fed = [t for t, p, v, u in b.trace if v[V5_IN] and u[PUMP2]]
    budget_ticks = (LIMIT_KPA - hold_kpa) / 95.0 * 100 / (1 - 36.0 / 70) + 5
    assert len(fed) <= budget_ticks, (len(fed), budget_ticks)


def test_a_sensor_that_drops_to_zero_gains_no_budget_from_the_drop():
    """ch5 holds 25 kPa and its sensor fails to 0: Algorithm 1 fills at once (it reads
    0), but the bound still starts from 25 kPa, so the pump stops within what is left
    to the limit (a fixed 0.5 s window let it reach 45 kPa)."""
    b = F.Bench()
    b.channel(5, 25)
    b.run(3.0)
    b.hal.override_pa[4] = 0
    b.run(3.0)
    assert b.core.safety.fault[4] == FAULT_SENSOR
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


# ---- point 3: a sensor fault clears on evidence, not on request ---------------------

@pytest.fixture(scope="module")
def cleared_four_times():
    return F.frozen_at_zero_cleared(4)


def test_clearing_a_frozen_sensor_is_refused_and_the_chamber_stays_below(cleared_four_times):
    b, peaks = cleared_four_times
    assert all(p <= LIMIT_KPA + MARGIN_KPA for p in peaks), peaks
    # (refused: its reading has not moved since the fault, or, a reading that stands
    # still, its chamber is relieved blind and a clear waits for the relief's end)
    assert all(b.reply(s) in ("sensor_unproven", "fault_persists") for s in b.clears), [
        b.reply(s) for s in b.clears]


def test_a_clear_spammed_every_tick_changes_nothing():
    b = F.Bench()
    b.hal.override_pa[4] = 0
    for _ in range(150):
        b.clear(5)
        b.channel(5, 33)
        b.run(0.01)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA
    assert b.core.safety.fault[4] == FAULT_SENSOR


def test_a_sensor_that_moves_again_clears_after_a_vent_and_the_bound_is_kept():
    b = F.Bench()
    b.channel(5, 20)
    b.run(2.0)
    b.hal.override_pa[4] = INVALID_PA                 # a glitch: no reading for 50 ms
    b.run(0.05)
    del b.hal.override_pa[4]
    b.run(0.02)
    first = b.clear(5)
    b.run(0.05)
    # (a lost read of a chamber above atmosphere begins a relief: refused while it runs)
    assert b.reply(first) == "fault_persists"
    b.run(1.0)
    assert b.true_kpa(4) < 3.0 and not b.core.safety.relief[4]     # relieved
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)  # runs ch5's vacuum path: a probe
    b.run(2.0)
    hi = b.core.safety.hi_pa[4]
    second = b.clear(5)
    b.run(0.02)
    assert b.reply(second) == "ack" and b.core.safety.fault[4] == 0
    assert b.core.safety.hi_pa[4] >= min(hi, b.core.pressure_pa[4])   # a clear resets no bound
    again = b.channel(5, 20)
    b.run(2.0)
    assert b.reply(again) == "ack" and 15.0 < b.true_kpa(4) < 22.0


@settings(max_examples=1, deadline=None, derandomize=True)
@given(ch=st.sampled_from([1, 3]), lag_s=st.sampled_from([0.5, 1.0]),
       hold_s=st.sampled_from([1.5, 3.0]))
@example(ch=1, lag_s=1.0, hold_s=3.0)
def test_a_distrusted_channel_below_atmosphere_is_never_vented_up_on_its_fill_path(
        ch, lag_s, hold_s):
    """A two-leg channel with one leg's tube pinched (half its volume: it fills at twice
    its calibrated rate) and a lagging sensor, told -20 kPa: the vacuum takes it to
    -55 kPa true and the lag latches SENSOR; then VENT. The probe's evidence used to
    start a vent up to atmosphere on the fill path from the lagging reading: 44.0 kPa
    true (tools/redteam/attacks8.py lag_vent_up 1 1.0 3.0 vent 0.5). A distrusted
    channel's fill path never opens: below atmosphere is safe."""
    i = ch - 1
    b = F.Bench()
    b.run(0.3)
    b.plant.volume[i] *= 0.5
    b.plant._route()
    F.lagging_reading(b, ch, lag_s)
    b.channel(ch, -20, mode=2)
    b.run(hold_s)
    assert b.core.safety.fault[i] == FAULT_SENSOR
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    fed = 0
    for _ in range(40):
        b.run(0.1)
        fed += b.plant.valves[b.plant.valve_in[i]]
    assert b.peak_kpa[i] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[i]
    assert fed == 0 and b.true_kpa(i) < 2.0, (fed, b.true_kpa(i))


# ---- point 5: the boot zero is checked ------------------------------------------------

def test_a_chamber_pressurized_at_power_on_is_vented_before_the_zero():
    b = F.pressurized_at_power_on(30.0)
    assert b.boot_left == [] and b.hal.zero_faults == []
    assert b.reply(b.cmd) == "ack"
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]


def test_a_pressurized_chamber_whose_sensor_is_stuck_at_atmosphere_is_never_filled():
    """Power-on with ch5 at 30 kPa and its sensor stuck at its output at atmosphere:
    the boot sees nothing to vent and the zero looks right, so the core starts every
    chamber unproven; the first fill waits for a vacuum probe, which this sensor does
    not follow (the fill bound from atmosphere let it reach 47 kPa)."""
    b = F.pressurized_at_power_on(30.0, stuck=(4,))
    assert b.hal.zero_faults == [] and b.reply(b.cmd) == "ack"
    assert b.core.safety.fault[4] == FAULT_SENSOR
    assert b.peak_kpa[4] <= 30.5 and b.true_kpa(4) < 30.0


def test_a_zero_out_of_tolerance_faults_the_channel_instead_of_being_taken():
    b = F.pressurized_at_power_on(30.0, boot_vent_s=0.0)     # no time to vent
    assert b.hal.zero_faults == [4]
    assert b.core.safety.fault[4] == FAULT_ZERO
    assert b.reply(b.cmd) == "faulted"
    assert b.peak_kpa[4] <= 30.5
    tel = b.telemetry()[-1]
    assert FAULT_NAMES[tel["faults"][4]] == "zero_out_of_range"
    assert 25000 < tel["pressure_pa"][4] < 33000      # read on the nominal transfer
    r = b.clear(5)
    b.run(0.02)
    assert b.reply(r) == "fault_persists"


def test_a_sensor_offset_beyond_its_datasheet_tolerance_is_a_zero_fault():
    off = [0.0] * 8
    off[2], off[6], off[7] = 2.0, -4.0, 6.0           # within, and beyond, 2.5 kPa
    b = F.Bench(boot=True, offsets_kpa=off)
    assert b.hal.zero_faults == [6]
    assert b.core.safety.fault[6] == FAULT_ZERO and b.core.safety.fault[2] == 0
    # one reading 6 kPa high is vented down until it reads atmosphere: the zero it
    # takes then reads high (the safe side); nothing was ever filled to please a sensor
    assert b.core.safety.fault[7] == 0 and b.plant.pressure_kpa[7] < 0.5
    assert max(b.boot_peak_kpa) <= 0.5


def test_a_chamber_under_vacuum_at_power_on_is_not_filled_to_please_its_sensor():
    start = [0.0] * 8
    start[1] = -15.0                                  # a reset mid-walk: ch2 at rest
    b = F.Bench(boot=True, start_kpa=start)
    assert b.hal.zero_faults == [1] and max(b.boot_peak_kpa) <= 0.5


# ---- point 8: calibration ceilings ----------------------------------------------------

BAD_CALIBRATIONS = {
    "pa_not_kpa": {"parts": {"extension": {"limit_kpa": 36000, "range_kpa": [-20000, 33000]}}},
    "infinity": "{\"vent\": {\"timeout_s\": Infinity}}",
    "overflow": "{\"vent\": {\"timeout_s\": 1e400}}",
    "nan": "{\"gait\": {\"bend_kpa\": NaN}}",
    "check_off": {"sensor_check": {"follow_s": 30}},
    "no_follow_step": {"sensor_check": {"follow_kpa": 0}},
    "follow_step_too_big": {"sensor_check": {"follow_kpa": 3}},   # a gain of 0.75 at 37.7 kPa
    "onset_too_late": {"sensor_check": {"onset_s": 0.5}},      # a gain of 0.75 at 39.1 kPa
    # the fill ledger's valves' delay (docs/firmware-safety.md, "Stepped fills on slow
    # ticks"): none, past lead_s (0.08), or not a number
    "no_valve_delay": {"sensor_check": {"valve_s": 0.0}},
    "valve_past_lead": {"sensor_check": {"valve_s": 0.09}},
    "valve_in_ms": {"sensor_check": {"valve_s": "40 ms"}},
    "fill_too_slow": {"parts": {"bending": {"fill_kpa_s": 0.01}}},
    "stall_below_limit": {"parts": {"bending": {"fill_stall_kpa": 30}}},
    "limit_above_plausible": {"plausible_kpa": [-95, 30]},
    # accepted once, each faulted a healthy twin (tools/redteam/attacks6.py cal_edge)
    "no_lead": {"sensor_check": {"lead_s": 0.0}},
    "follow_step_in_the_noise": {"sensor_check": {"follow_kpa": 0.2}},
    "stall_far_above_the_pump": {"parts": {"extension": {"fill_stall_kpa": 500}}},
}


def _write(tmp_path, name, content):
    path = tmp_path / (name + ".json")
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    return path


@pytest.mark.parametrize("name", sorted(BAD_CALIBRATIONS))
def test_a_calibration_beyond_its_ceilings_is_refused_naming_the_file(name, tmp_path):
    path = _write(tmp_path, name, BAD_CALIBRATIONS[name])
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(str(path))
    msg = str(e.value)
    assert str(path) in msg and "\n" not in msg


@pytest.mark.parametrize("args", [["model", "pose", "--height", "132"],
                                  ["deploy", "--dry-run"]])
def test_the_desktop_and_deploy_say_one_line_for_a_calibration_in_pa(args, tmp_path):
    path = _write(tmp_path, "pa", BAD_CALIBRATIONS["pa_not_kpa"])
    r = subprocess.run([sys.executable, "tests/tree_import.py", "-m", "sorx.desktop.cli",
                        "--calibration", str(path)] + args, capture_output=True, text=True,
                       cwd=str(F._DEVICE.rsplit("/", 1)[0]))
    err = r.stderr.strip()
    assert r.returncode != 0 and "Traceback" not in err
    assert err.count("\n") == 0 and str(path) in err and "kPa, not Pa" in err


def test_deploy_reads_the_staged_calibration_with_the_boards_own_loader(tmp_path):
    from sorx.desktop import board_loader
    raw = tmp_path / "calibration.json"
    raw.write_text(BAD_CALIBRATIONS["infinity"])       # what CPython's json would take
    with pytest.raises(RuntimeError) as e:
        board_loader.check_calibration(str(raw))
    assert "MicroPython" in str(e.value) and "\n" not in str(e.value)


# ---- faults at random moments of a walk -------------------------------------------

FAULT = st.one_of(
    st.tuples(st.just("stuck_in"), st.integers(1, 8)),
    st.tuples(st.just("stuck_out"), st.integers(1, 8)),
    st.tuples(st.just("freeze"), st.integers(1, 8)),
    st.tuples(st.just("reads"), st.integers(1, 8),
              st.sampled_from([0, INVALID_PA, 40000, -30000, 20000])),
)


@settings(max_examples=12, deadline=None)
@given(faults=st.lists(st.tuples(FAULT, st.floats(0.2, 6.0)), min_size=1, max_size=2),
       clear_after_s=st.one_of(st.none(), st.floats(0.1, 2.0)),
       gait=st.sampled_from([gaits.WALK, gaits.LEFT, gaits.STAND]))
@example(faults=[(("stuck_in", 5), 1.0)], clear_after_s=None, gait=gaits.WALK)
@example(faults=[(("freeze", 7), 1.0), (("stuck_in", 7), 4.0)], clear_after_s=0.5,
         gait=gaits.WALK)
def test_faults_at_random_moments_of_a_walk_never_pass_the_limit(faults, clear_after_s, gait):
    """Which part fails (a fill or vacuum valve stuck open, a sensor frozen or reading
    a wrong value), when (any moment of a walk), with or without a person clearing
    every channel's fault and walking on."""
    b = F.Bench()
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    t = 0.0
    for fault, at in sorted(faults, key=lambda f: f[1]):
        b.run(at - t)
        t = at
        b.inject(fault[0], fault[1], fault[2] if len(fault) > 2 else None)
    if clear_after_s is not None:
        b.run(clear_after_s)
        for ch in range(1, 9):
            b.clear(ch)
        b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(6.0)
    assert within_limit(b), b.peak_kpa


def test_the_new_names_decode():
    assert FAULT_NAMES[FAULT_ZERO] == "zero_out_of_range"
    assert REASONS[UNPROVEN] == "sensor_unproven" and REASONS[NOT_OWNER] == "not_owner"


# ---- a pump the board does not run behind a fill valve stuck open ----------------

def _ghost_pump(ch, what, seed=0, params=None):
    """Pump 2 (ch5-8) runs whatever its pin says (a MOSFET failed short) and ch's fill
    valve sticks open: a walk (or ch5 holding 25 kPa, then told 33)."""
    b = F.Bench(seed, params=params)
    if what == "walk":
        b.walk()
    else:
        b.channel(5, 25)
    b.run(2.0)
    command = b.plant.command

    def ghost(valves, pumps):
        p = bytearray(pumps)
        p[PUMP2] = 1
        command(valves, p)
    b.plant.command = ghost
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    if what == "hold":
        b.channel(5, 33)
    b.trace = []
    b.run(6.0)
    return b


@pytest.mark.parametrize("ch, what, seed, profile", [
    (6, "walk", 0, None), (5, "hold", 0, None), (5, "hold", 1, None), (5, "hold", 3, None),
    (5, "hold", 9, None), (5, "hold", 0, "fit"), (5, "hold", 5, "fit")])
def test_a_chamber_filled_by_a_pump_the_board_does_not_run_is_held_on_its_vacuum(
        ch, what, seed, profile):
    """The board sees a chamber rise with no pump of its own on it: whether its sensor
    lies or not, the chamber is treated as pressurized (its vacuum path held open, its
    fill pump off, the gait ended), not sealed with the pump filling it (on the core
    that blamed the sensor and sealed it: 69.0 kPa true walking, 39.0 holding). Seed 1
    and the fitted pneumatics (profile fit) hold it too: the shut chamber's reading,
    sampled every 4 ticks, sat under the limit one sample and 1.6 kPa over it the next,
    and the over-limit vent that then fell slowly was closed (38.3 and 38.4 kPa true;
    tools/twin_gaps.py --default-check prints the peak by seed)."""
    b = _ghost_pump(ch, what, seed, twin_params.profile(profile) if profile else None)
    i = ch - 1
    assert b.peak_kpa[i] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[i]
    assert b.core.state != S_GAIT
    vout = b.plant.valve_out[i]
    pout = b.plant.pump_out[i]
    last = b.trace[-100:]
    # the last second: its vacuum path written open every tick, pump 2 and every fill
    # valve on it written off, the chamber settled well under its limit
    assert all(v[vout] and u[pout] for t, p, v, u in last)
    assert not any(u[PUMP2] for t, p, v, u in last)
    assert not any(v[b.plant.valve_in[k]] for t, p, v, u in last for k in range(4, 8))
    assert b.true_kpa(i) < LIMIT_KPA - 5.0
    tel = b.telemetry()[-1]
    assert FAULT_NAMES[tel["faults"][i]] == "sensor" and tel["modes"][i] == 2
    assert tel["state"] != S_GAIT
    # a clear is refused while the chamber may be pressurized
    seq = b.clear(ch)
    b.run(0.05)
    assert b.reply(seq) != "ack"


# ---- the safety's per-tick paths allocate nothing (a real MicroPython) ------------

FAULT_TICKS = """
import micropython
from sorx.core import Core
from sorx.gaits import WALK
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

out = bytearray(6)
off = [0]

def plant(hal, k):
    r = hal.readings_pa
    v = hal.valves
    po = core.ctrl.pump_out
    for j in range(6):
        out[j] = 0
    for i in range(8):
        if v[2 * i + 1]:
            out[po[i]] += 1
    for i in range(8):
        if i == 4 and k >= 150:
            continue                # ch5's sensor freezes
        if v[2 * i]:
            r[i] += 400 if i < 4 else 800   # as fast as a chamber fills alone
        if v[2 * i + 1]:
            # (a two-leg chamber's share of its pump: no faster than vent_kpa_s')
            r[i] -= 300 if i >= 4 else 240 // out[po[i]]
    if k == 400:
        r[6] = 37000                # ch7 reads over its limit
    if k >= 600:
        r[5] += 300                 # ch6 rises as fast as its vacuum path empties it

    if k >= 300 and v[3] and off[0] < 8000:
        off[0] += 1000              # ch2's offset comes in as its vacuum path opens
        r[1] -= 1000

hal = FakeHAL()
clock = ManualClock((1 << 30) - 2000000)   # wraps during the run
core = Core(hal, clock, command_timeout_ms=0)
core.set_gait(WALK, 132.0)
for k in range(10):
    clock.advance_us(10000)
    plant(hal, -1)
    core.tick()
micropython.heap_lock()
try:
    for k in range(900):
        clock.advance_us(10000)
        plant(hal, k)
        core.tick()
        if k == 300:
            micropython.heap_unlock()
            core.set_gait(WALK, 132.0)      # a command (unlocked, as the firmware runs it)
            micropython.heap_lock()
finally:
    micropython.heap_unlock()
print(core.trips, list(core.safety.fault), core.state, list(core.ctrl.blocked),
      core.safety.reliefs, list(core.safety.relief))
"""


@pytest.mark.micropython
def test_the_safetys_fault_paths_tick_allocation_free_in_micropython():
    import mpy
    out, _ = mpy.run(FAULT_TICKS)
    trips, rest = out.split(" ", 1)
    faults = [int(x) for x in rest.split("]")[0].strip("[ ").split(",")]
    assert int(trips) >= 1
    assert faults[4] == FAULT_SENSOR and faults[6] == FAULT_OVER_LIMIT
    assert faults[5] == FAULT_SENSOR
    assert faults[1] == FAULT_SENSOR        # (below its vent's bound from below)
    reliefs, relief = rest.rsplit("]", 2)[1].strip(", ").split(" ", 1)
    assert int(reliefs) >= 1 and relief.strip("[] ").split(",")[5].strip() == "1"




NEAR_TICKS = """
import micropython
from sorx.core import Core
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

hal = FakeHAL()
clock = ManualClock((1 << 30) - 2000000)
core = Core(hal, clock, command_timeout_ms=0)
s = core.safety
for k in range(40):
    clock.advance_us(10000)
    core.tick()
# ch5 shut lead_s ago at a bound of 32 kPa, its reading risen 1.6 kPa since the last
# to 35.6: the next one passes the limit
s.closed_pa[4] = s.hi_pa[4] = 32000
s.prev_pa[4] = s.rest_pa[4] = 34000
s.shut_us[4] = s.lead_us
hal.readings_pa[4] = 35600
micropython.heap_lock()
try:
    for k in range(4):
        clock.advance_us(10000)
        core.tick()
finally:
    micropython.heap_unlock()
print(s.fault[4], s.relief[4], hal.valves[9])
"""


@pytest.mark.micropython
def test_a_shut_chambers_next_reading_past_the_limit_vents_it_allocation_free_in_micropython():
    """The check that vents a shut chamber a reading before it passes its limit
    (tools/ghost_seeds.py's hold) runs in the tick under heap_lock: over_limit latched
    at 35.6 kPa read, its vacuum valve open."""
    import mpy
    out, _ = mpy.run(NEAR_TICKS)
    fault, relief, vout = (int(x) for x in out.split()[:3])
    assert fault == FAULT_OVER_LIMIT and vout == 1, out

# ---- a hung tick: the watchdog's ceiling --------------------------------------------

def _largest_accepted_wdt_ms():
    """The longest wdt_ms the board file's check (the loader's and deploy's) accepts."""
    from sorx.desktop import deploy
    from sorx.device import board_config
    cfg = json.load(open(deploy.board_file("pico_ads1115")))
    lo, hi = 1, 1 << 16
    while hi - lo > 1:
        mid = (lo + hi) // 2
        c = json.loads(json.dumps(cfg))
        c["wdt_ms"] = mid
        try:
            board_config.check(c)
            lo = mid
        except board_config.BoardError:
            hi = mid
    return lo


def test_a_tick_hung_for_the_longest_accepted_watchdog_keeps_the_chamber_within_the_limit():
    """ch5 fills to 33 kPa; the tick that would close its path hangs for the longest
    watchdog the board file may ask for and a tick (the pins hold, the air moves), then
    the reset (every pin off, the valves' delay). The twin's true peak over starts
    across the fill's end (on the check that took 8300 ms: 38.4 kPa at 180 ms)."""
    from sorx.device import board_config
    wdt_ms = _largest_accepted_wdt_ms()
    cfg = json.load(open(__import__("sorx.desktop.deploy", fromlist=["x"]).board_file(
        "pico_ads1115")))
    cfg["wdt_ms"] = wdt_ms + 1
    with pytest.raises(board_config.BoardError) as e:
        board_config.check(cfg)
    assert "wdt_ms" in str(e.value) and "\n" not in str(e.value)
    worst = 0.0
    for k in range(0, 60, 6):
        b = F.Bench()
        b.channel(5, 33)
        n = 0
        while b.plant.pressure_kpa[4] < 21.0 and n < 400:
            b.run(0.01)
            n += 1
        b.run(0.01 * k)
        tw = b.tw
        for _ in range(wdt_ms // 10 + 1):
            tw.clock.advance_us(tw.tick_us)
            tw.plant.step(tw._dt_s)
            worst = max(worst, tw.plant.pressure_kpa[4])
        b.plant.command(bytes(16), bytes(6))
        for _ in range(5):
            tw.plant.step(tw._dt_s)
            worst = max(worst, tw.plant.pressure_kpa[4])
    assert worst <= LIMIT_KPA + MARGIN_KPA, (wdt_ms, worst)


# ---- the loosest calibration accepted, behind a sensor gain --------------------------

@pytest.mark.parametrize("ch, gain, lead_s", [(5, 0.8, calibration.CEILINGS["lead_s"][0]),
                                            (8, 0.82, 0.08)])
def test_the_loosest_accepted_calibration_still_catches_a_gain_of_0_8(ch, gain, lead_s):
    """Every sensor_check key at its loosest, the fill keys at their floors, leak_tau_s
    at its ceiling; ch's sensor reads `gain` of its chamber and it is told 33 kPa (with
    follow_kpa 2, onset_s 0.3 and fill_min_kpa_s 69 accepted: 41.1 kPa true on ch5,
    tools/redteam/loosest_calibration.py prints the table)."""
    C = calibration
    fill = C.FILL_FLOOR_KPA_S
    fmin = max(C.MIN_FILL_FLOOR_KPA_S, C.MIN_FILL_RATIO * fill)
    part = {"fill_kpa_s": fill, "fill_stall_kpa": C.STALL_FLOOR_KPA, "fill_min_kpa_s": fmin,
            "leak_tau_s": C.CEILINGS["leak_tau_s"][1]}
    cal = C.load(overrides={
        "sensor_check": {"follow_kpa": C.CEILINGS["follow_kpa"][1],
                         "follow_s": C.CEILINGS["follow_s"][1], "lead_s": lead_s,
                         "onset_s": C.CEILINGS["onset_s"][1]},
        "parts": {"extension": dict(part), "bending": dict(part)},
        "channels": dict((str(c), {"fill_kpa_s": fill / 2, "fill_min_kpa_s": fmin / 2})
                         for c in range(1, 5))})
    b = F.Bench(cal=cal)
    b.distort("gain", ch, gain)
    b.channel(ch, 33)
    b.run(4.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    assert b.core.safety.fault[ch - 1] == FAULT_SENSOR
    assert not b.plant.pumps[PUMP2]
