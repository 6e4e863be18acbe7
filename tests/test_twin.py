"""The twin: physics sanity, calibration to the paper, determinism, that the core's
own tick drives it, and that safety keeps the plant under the limits."""
import json
import math

import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from sorx import gaits
from sorx.desktop.cli import cli
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE, PressureController
from sorx.sim2d import experiments
from sorx.sim2d.twin import Twin


@pytest.fixture(scope="module")
def runs():
    return {g: experiments.gait_run(g, cycles=5, seed=3)[0] for g in ("walk", "left", "right")}


def test_vented_robot_does_not_move():
    tw = Twin(seed=1)
    tw.run(1.0)
    x0, y0, yaw0 = tw.body.pose()
    tw.core.vent()
    tw.run(20.0)
    x, y, yaw = tw.body.pose()
    assert math.hypot(x - x0, y - y0) < 1e-3 and abs(yaw - yaw0) < 1e-3


@pytest.mark.xdist_group("gait_runs")   # shares a module fixture
def test_walking_is_forward_straight_and_at_the_papers_speed(runs):
    r = runs["walk"]
    assert abs(r["speed_mm_s"] - 24.5) <= 2.45                   # within 10 %
    assert r["final_pose"]["x_m"] > 0.7                          # forward is +x
    assert abs(r["heading_change_per_cycle_deg"]) < 1.0


@pytest.mark.xdist_group("gait_runs")   # shares a module fixture
@pytest.mark.parametrize("gait,sign", [("left", 1), ("right", -1)])
def test_turns_come_out_near_ten_degrees_per_cycle(runs, gait, sign):
    per_cycle = runs[gait]["heading_change_per_cycle_deg"]
    assert abs(per_cycle - sign * 10.0) <= 2.0, per_cycle
    assert runs[gait]["speed_mm_s"] < runs["walk"]["speed_mm_s"] / 1.5


def test_step_response_has_small_positive_overshoot_and_large_errors_near_zero():
    report, data = experiments.step_response(channel=7, seed=0)
    per_step = int(experiments.STEP_S * 100)
    errs = {}
    for k, d in enumerate(experiments.STEPS_KPA):
        seg = data["measured"][k * per_step + per_step // 2:(k + 1) * per_step]
        errs[d] = max(abs(m - d) for m in seg)
    assert max(errs[d] for d in errs if d >= 15) < 2.5        # small at positive setpoints
    assert max(errs[d] for d in errs if d <= 0) > 2.5         # large near and below zero
    assert report["max_pressure_kpa"] < 36


def test_same_seed_same_json_bit_for_bit():
    args = ["sim", "gait", "left", "--cycles", "2", "--seed", "7", "--json"]
    a = json.loads(CliRunner().invoke(cli, args).stdout)
    b = json.loads(CliRunner().invoke(cli, args).stdout)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    c = json.loads(CliRunner().invoke(cli, args[:-2] + ["8", "--json"]).stdout)
    assert c["final_pose"] != a["final_pose"]          # the seed matters


def test_the_cores_own_tick_drives_the_twin(monkeypatch):
    calls = []
    real = PressureController.update

    def counting(self, real_pa, now_us=-1):
        calls.append(1)
        return real(self, real_pa, now_us)

    monkeypatch.setattr(PressureController, "update", counting)
    tw = Twin(seed=0)
    tw.core.set_gait(gaits.WALK)
    tw.run(1.0)
    assert len(calls) == 100                          # one Algorithm 1 pass per tick
    monkeypatch.setattr(PressureController, "update", lambda self, p, now_us=-1: None)
    tw = Twin(seed=0)
    tw.core.set_gait(gaits.WALK)
    tw.run(13.2)
    assert max(tw.plant.pressure_kpa) == 0.0          # no controller, no air, no walk
    assert abs(tw.body.pose()[0]) < 0.005


@settings(max_examples=8, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 8), st.booleans(), st.floats(-20, 33)),
                min_size=3, max_size=8))
def test_plant_stays_under_the_limits_with_safety_active(cmds):
    tw = Twin(seed=2)
    for ch, up, kpa in cmds:
        c = tw.cal.channel(ch)
        kpa = min(kpa, c.max_kpa)
        assert tw.core.set_channel(ch, PRESSURIZE if up else DEPRESSURIZE,
                                   int(kpa * 1000)) == 0
        for _ in range(150):
            tw.step()
            for i in range(8):
                assert tw.core.pressure_pa[i] <= tw.cal.channels[i].limit_pa


def test_a_bypassed_command_is_cut_by_the_fill_bound_below_the_limit():
    tw = Twin(seed=2)
    tw.core.set_channel(7, PRESSURIZE, 1000)
    tw.core.ctrl.command(6, PRESSURIZE, 60000)       # beyond validation, straight in
    peak = 0.0
    for _ in range(600):
        tw.step()
        peak = max(peak, tw.plant.pressure_kpa[6])
    # the bound closes the path before the chamber can pass the limit: no reading
    # ever goes over it, the fill path stays shut
    assert peak < tw.cal.channel(7).limit_kpa
    assert tw.core.ctrl.no_fill[6] and not tw.core.ctrl.open_in[6]
    assert tw.core.safety.fault[6] == 0


def test_sensor_fault_in_the_twin_closes_the_channel():
    tw = Twin(seed=2)
    tw.core.set_channel(3, PRESSURIZE, 20000)
    tw.run(0.3)
    tw.hal.override_pa[2] = -(1 << 29)
    tw.run(0.1)
    assert tw.core.safety.fault[2] == 2 and not tw.plant.valves[4]


def test_plots_are_written(tmp_path):
    out = tmp_path / "walk.png"
    r = CliRunner().invoke(cli, ["sim", "gait", "walk", "--cycles", "1", "--plot", str(out)])
    assert r.exit_code == 0, r.output
    assert out.stat().st_size > 10000
    out2 = tmp_path / "sr.png"
    r = CliRunner().invoke(cli, ["sim", "step-response", "--plot", str(out2)])
    assert r.exit_code == 0 and "paper" in r.output and out2.stat().st_size > 10000


def test_cli_refuses_bad_arguments():
    r = CliRunner().invoke(cli, ["sim", "step-response", "--channel", "4"])
    assert r.exit_code == 2 and "bending" in r.output
    r = CliRunner().invoke(cli, ["sim", "gait", "walk", "--height", "300"])
    assert r.exit_code == 2 and "reachable" in r.output
    r = CliRunner().invoke(cli, ["sim", "gait", "hop"])
    assert r.exit_code == 2


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_vent_ends_within_1_kpa_of_atmosphere_from_anywhere(seed):
    """Every channel, from pressures across its range, on three robots: the vent ends
    (mode off) within 1 kPa of atmosphere, true chamber pressure, in under 3 s."""
    from sorx.pressure_control import DEPRESSURIZE, OFF, PRESSURIZE
    worst = 0.0
    for ch in range(1, 9):
        for start_kpa in (33, 20, 5, 2, -2, -5, -15, -20):
            tw = Twin(seed=seed)
            tw.core.set_channel(ch, PRESSURIZE if start_kpa > 0 else DEPRESSURIZE,
                                start_kpa * 1000)
            tw.run(3.0)        # at its hold by then (at most 1.6 kPa from its 6 s value)
            tw.core.vent()
            ticks = 0
            while tw.core.ctrl.mode[ch - 1] != OFF and ticks < 300:
                tw.step()
                ticks += 1
            tw.run(0.3)
            assert ticks < 300 and not any(tw.core.safety.fault), (ch, start_kpa)
            worst = max(worst, abs(tw.plant.pressure_kpa[ch - 1]))
    assert worst < 1.0, worst


@pytest.mark.parametrize("ch, stuck_pa", [(1, 40000), (5, 40000), (3, -30000), (8, 40000)])
def test_a_stuck_sensor_runs_no_pump_for_long(ch, stuck_pa):
    """A sensor stuck over the limit (or far below atmosphere) while its chamber is at
    30 kPa: the vent it triggers cannot follow the reading, so its pump stops within
    0.6 s (a reading over the limit gets 0.3 s of relief to move with its vacuum path:
    sorx.safety's _RELIEF_PROOF_US) and the channel latches a sensor fault; the
    chamber stays in a sane range (it went to -59 kPa when the vacuum pump ran on the
    reading's word)."""
    from sorx.safety import FAULT_SENSOR
    tw = Twin(seed=0)
    tw.core.set_channel(ch, PRESSURIZE, 30000)
    tw.run(4.0)
    tw.hal.override_pa[ch - 1] = stuck_pa
    if stuck_pa < 0:
        tw.core.vent()
    pump_ticks = 0
    lo, hi = 1e9, -1e9
    for _ in range(800):
        tw.step()
        p = tw.plant.pressure_kpa[ch - 1]
        lo, hi = min(lo, p), max(hi, p)
        if any(tw.plant.pumps):
            pump_ticks += 1
    assert tw.core.safety.fault[ch - 1] == FAULT_SENSOR
    assert pump_ticks <= 63                          # 0.6 s + the valves' delay
    assert -25.0 < lo and hi < 40.0, (lo, hi)


def test_reproduce_pools_every_step_response_sample_as_the_plot_does():
    """The table's step-response row and the plot's title are the same statistic."""
    from sorx.desktop import reproduce
    r = reproduce.run_job(("step_response", None, None, 0, None))
    pooled = reproduce._stats(r["samples"])
    assert pooled["std"] == pytest.approx(r["report"]["error_kpa"]["std"], abs=5e-4)
    assert pooled["mean"] == pytest.approx(r["report"]["error_kpa"]["mean"], abs=5e-4)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-40.0, 60.0), min_size=8, max_size=8), st.floats(0.005, 0.05))
def test_the_legs_unrolled_fits_are_the_general_polynomial(pressures, dt_s):
    """The legs evaluate the paper's quadratic lengths and linear angles unrolled; the
    same legs with every fit through the general Horner loop move identically."""
    from sorx.sim2d.legs import Legs
    from sorx.sim2d import params as P
    tw = Twin()
    fast, slow = Legs(tw.robot, P.make(None)), Legs(tw.robot, P.make(None))
    assert fast._quadratic and fast._linear_angle       # the paper's fits take the short way
    slow._general = tuple((j,) + f for j, f in enumerate(slow._fits))
    slow._quadratic = slow._linear_angle = ()
    for k in range(3):
        p = [v * (1.0 - 0.3 * k) for v in pressures]
        assert fast.step(p, dt_s) == slow.step(p, dt_s)
        assert fast.theta_rad == slow.theta_rad and fast.stance == slow.stance


def test_the_bodys_direct_chipmunk_calls_are_pymunks_public_api(monkeypatch):
    """The body calls pymunk's C functions under its setters and Space.step directly
    (when this pymunk keeps them where 7.x does); the public API gives the same walk."""
    from sorx.sim2d import body as B
    assert B._CP is not None, "this pymunk hides its C functions: the twin runs slower"

    def walk():
        tw = Twin(seed=3)
        tw.core.set_gait(gaits.LEFT)
        tw.run(8.0)
        return tw.true_pose(), tw.body.feet_xy()
    direct = walk()
    monkeypatch.setattr(B, "_CP", None)
    assert walk() == direct


def _vent_rate(start_kpa, others_kpa, dt_s=0.001):
    """ch5's fall (kPa/s) on its vacuum pump, with the channels `others_kpa`
    ({index: kPa}) venting on the same pump (the middle legs' vacuum pump 5)."""
    from sorx.pressure_control import default_actuator_map
    from sorx.sim2d import params as _params
    from sorx.sim2d.pneumatics import Pneumatics
    vi, pi, vo, po, nv, npump = default_actuator_map(8)
    p = _params.make({"valve_delay_s": 0.0, "tube_drop_kpa": 0.0, "pump_ripple": 0.0,
                      "leak_tau_s": 1e12})
    pl = Pneumatics(p, vi, pi, vo, po, npump)
    valves, pumps = bytearray(nv), bytearray(npump)
    chambers = dict(others_kpa)
    chambers[4] = start_kpa
    for i, kpa in chambers.items():
        assert po[i] == 5
        pl.pressure_kpa[i] = kpa
        valves[vo[i]] = 1
    pumps[5] = 1
    pl.command(valves, pumps)
    pl.step(dt_s)
    return (start_kpa - pl.pressure_kpa[4]) / dt_s


def test_a_pumps_flow_goes_to_the_paths_that_draw_it():
    """A pump's flow is split by each path's draw (the pump's curve at its pressure): a
    chamber at the vacuum's floor draws no air and takes none from its pump-mates;
    chambers at one pressure split it evenly."""
    alone = _vent_rate(20.0, {})
    floor = -60.0                           # vacuum_stall_kpa: the pump draws nothing
    assert _vent_rate(20.0, {5: floor}) == pytest.approx(alone, rel=1e-9)
    assert _vent_rate(20.0, {5: floor, 6: floor, 7: floor}) == pytest.approx(alone, rel=1e-9)
    # at one pressure: a quarter each of the pump's curve there
    assert _vent_rate(20.0, {5: 20.0, 6: 20.0, 7: 20.0}) == pytest.approx(alone / 4, rel=1e-9)
    # a pump-mate nearer the floor draws less than ch5 and takes less than half
    half_way = _vent_rate(20.0, {5: -30.0})
    assert alone / 2 < half_way < alone
