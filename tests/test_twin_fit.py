"""The twin's fitted physics (sim2d/params.py PRIORS): each parameter does what its
name says, the profiles and priors hold together, `sorx sweep` runs the paper's other
tests, and `sorx reproduce` prints the ratio column with fitted and predicted rows."""
import math

import pytest
from click.testing import CliRunner

from sorx.desktop import reproduce, sweep as S
from sorx.desktop.cli import cli
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.sim2d import experiments, params
from sorx.sim2d.twin import Twin


def _fill(overrides, ticks, ch=7):
    """Channel `ch` told to 30 kPa; (chamber kPa, what the sensor read, in kPa) per tick,
    on the twin before the fit (each effect alone) with a quiet sensor read every tick
    (on the board's schedule a reading moves only every 4th tick)."""
    p = params.profile("every_tick_sensing")
    p.update(overrides, sensor_noise_kpa=0.0)
    tw = Twin(seed=0, params=p)
    tw.core.set_channel(ch, PRESSURIZE, 30000)
    out = []
    for _ in range(ticks):
        tw.step()
        out.append((tw.plant.pressure_kpa[ch - 1], tw.core.pressure_pa[ch - 1] / 1000.0))
    return out


def test_the_tube_drop_reads_high_while_filling_and_the_chamber_once_closed():
    run = _fill({"tube_drop_kpa": 4.0}, 150)
    filling = run[10]
    assert filling[1] - filling[0] > 2.0          # the board's end of the tube leads
    chamber, read = run[-1]                       # at rest (valve shut): the chamber
    assert abs(read - chamber) < 0.2
    assert chamber < 30.0 - 1.0                   # it stopped on the high reading
    ideal = _fill({}, 150)[-1]
    assert abs(ideal[1] - ideal[0]) < 0.2


def test_a_pump_spinning_up_fills_later_and_pulsation_wobbles_the_flow():
    plain = _fill({}, 20)
    slow = _fill({"pump_spinup_s": 0.3}, 20)
    assert slow[9][0] < 0.6 * plain[9][0]
    ripple = _fill({"pump_ripple": 0.4, "tube_drop_kpa": 4.0}, 40)
    steps = [b[1] - a[1] for a, b in zip(ripple[5:30], ripple[6:31])]
    smooth = _fill({"tube_drop_kpa": 4.0}, 40)
    steps0 = [b[1] - a[1] for a, b in zip(smooth[5:30], smooth[6:31])]
    spread = lambda xs: max(xs) - min(xs)        # noqa: E731
    assert spread(steps) > 2 * spread(steps0)


def test_the_pumps_beat_at_the_sensor_swings_the_reading_not_the_chamber():
    beat = _fill({"pump_pulse_kpa": 2.0}, 25)
    plain = _fill({}, 25)
    swing = [r - c for c, r in beat[3:25]]
    assert max(swing) > 0.8 and min(swing) < -0.8      # the board's reading beats ...
    # ... while the chamber fills as it would without the beat, within its reading's
    # own error (what the core closed on differs by a tick at most)
    assert all(abs(a[0] - b[0]) < 2.0 for a, b in zip(beat[:15], plain[:15]))


def test_a_leg_with_play_is_shorter_rising_than_falling():
    from sorx import calibration
    from sorx.sim2d.legs import Legs
    cal = calibration.load()
    p = params.make(dict(params.profile("first"), extension_hysteresis_mm=3.0,
                         extension_tau_s=1e-3, extension_lift_tau_s=1e-3))
    legs = Legs(cal, p)
    at = {}
    for branch, ramp in (("up", range(0, 31)), ("down", range(30, -1, -1))):
        for kpa in ramp:
            legs.step([float(kpa)] * 8, 0.02)
            if kpa == 15:
                at[branch] = legs.length_mm[5]
    assert at["down"] - at["up"] == pytest.approx(3.0, abs=0.05)


def test_longer_right_strokes_turn_a_walk_left():
    turn = {b: experiments.gait_run("walk", 2, seed=0, params=dict(
        params.profile("first"), side_stride_bias=b, leg_stride_spread=0.0))[0][
            "heading_change_per_cycle_deg"] for b in (-0.03, 0.03)}
    assert turn[0.03] - turn[-0.03] > 1.0, turn


def test_priors_name_parameters_and_every_profile_is_a_twin():
    for k, (lo, hi) in params.PRIORS.items():
        assert k in params.DEFAULTS and lo < hi, k
    for name in params.PROFILES:
        p = params.make(params.profile(name))
        for k, (lo, hi) in params.PRIORS.items():
            assert lo <= p[k] <= hi, (name, k, p[k])
    with pytest.raises(KeyError, match="unknown twin profile 'nope'"):
        params.profile("nope")


def test_a_sweep_runs_the_papers_other_tests(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('experiment = ["step_response", "walk"]\nprofile = "first"\n'
                 '[twin]\ntube_drop_kpa = [0.0, 4.0]\n')
    names, runs = S.load_spec(str(f))
    assert names == ["experiment", "profile", "twin.tube_drop_kpa"] and len(runs) == 4
    cols = S.columns(names)
    assert "step_error_kpa.std" in cols and "speed_mm_s" in cols
    rows = {(r["experiment"], r["twin.tube_drop_kpa"]): S.run_one(r) for r in runs}
    assert all(not r["error"] for r in rows.values())
    assert rows[("step_response", 0.0)]["step_error_kpa.std"] != \
        rows[("step_response", 4.0)]["step_error_kpa.std"]
    assert 15.0 < rows[("walk", 0.0)]["speed_mm_s"] < 35.0
    assert rows[("walk", 0.0)]["step_error_kpa.std"] == ""
    for text, message in (('experiment = "dance"', "experiment 'dance'"),
                          ('experiment = "walk"\nprofile = "nope"', "profile 'nope'"),
                          ('experiment = ["walk", "track"]', "give scenario or path")):
        f.write_text(text)
        with pytest.raises(S.SpecError, match=message):
            S.load_spec(str(f))


def test_a_sweep_runs_the_position_test(monkeypatch):
    """The position test's row has its h1 and phi columns and its times (short holds)."""
    full = experiments.position_control
    monkeypatch.setattr(experiments, "position_control",
                        lambda **kw: full(hold_s=0.1, repeats=1, **kw))
    row = S.run_one({"experiment": "position", "seed": 0})
    assert not row["error"], row["error"]
    assert row["sim_time_s"] == pytest.approx(0.4) and row["wall_time_s"] > 0
    assert row["height_error_mm.std"] > 0 and row["roll_error_rad.std"] > 0


def test_the_table_has_a_ratio_column_and_says_fitted_or_predicted():
    summary = {k: dict(v) for k, v in reproduce.PAPER.items() if k in (
        "step_response_kpa", "position_height_mm", "position_roll_rad")}
    summary["step_response_kpa"]["std"] *= 2.0                # off by 2x
    for key in reproduce.PER_TRACKER:
        for t in reproduce.DEFAULT_TRACKERS:
            st = dict(reproduce.PAPER[key], switches_per_m=1.0, reached_end="1/1")
            summary["%s:%s" % (key, t)] = st
    summary["varheight_h2_mm:corridor"]["mean"] *= -1.0        # the other sign
    summary["walk"] = {"mean": 24.5 * 1.06, "std": 0.1, "n": 3}
    summary["left"] = {"mean": 10.5, "std": 0.1, "n": 3}
    lines = {ln.split("  ")[0]: ln for ln in reproduce.table(summary).splitlines()}
    assert "ratio (corridor)" in lines["quantity"]
    assert "1.00x, 2.00x off" in lines["step response p (kPa)"]
    assert lines["step response p (kPa)"].endswith("fitted")
    assert "1.00x, 1.00x ok" in lines["curve d2 (m)"] and \
        lines["curve d2 (m)"].endswith("predicted")
    assert "-1.00x, 1.00x off" in lines["var-height peak h2 (mm)"]
    assert "+6.0 % off" in lines["walking speed (mm/s)"]
    assert "+0.50 deg ok" in lines["turn per cycle (deg)"]
    assert reproduce.within(1.29) and not reproduce.within(-1.0) and \
        not reproduce.within(1 / 1.31)
    # a profile fitted on h2 as well says so; the default and first on the default's
    lag = {ln.split("  ")[0]: ln for ln in reproduce.table(
        summary, fitted=reproduce.fitted_rows("fit_lag")).splitlines()}
    assert lag["var-height peak h2 (mm)"].endswith("fitted")
    assert lag["curve d2 (m)"].endswith("predicted")
    assert lines["var-height peak h2 (mm)"].endswith("predicted")
    assert reproduce.fitted_rows(None) == reproduce.fitted_rows("fit_lift") == reproduce.FITTED
    assert "position_height_mm" in reproduce.FITTED
    assert reproduce.fitted_rows("fit") == reproduce.fitted_rows("first") == (
        "step_response_kpa", "line_d1_m")


def test_reproduce_refuses_an_unknown_profile_in_one_line(tmp_path):
    r = CliRunner().invoke(cli, ["reproduce", "--profile", "nope", "--out",
                                 str(tmp_path / "o")])
    assert r.exit_code == 2 and "unknown twin profile 'nope'" in r.output
    assert "Traceback" not in r.output and not (tmp_path / "o").exists()


def test_fit_lift_is_the_default_fit_its_legs_and_first_without_the_fitted_pneumatics():
    assert params.make(profile_name="fit_lift") == params.make()
    fit = params.make(profile_name="fit")
    lift = [k for k in params.PRIORS if fit[k] != params.DEFAULTS[k]]
    assert lift == ["extension_lift_tau_s"], lift
    assert fit["extension_lift_tau_s"] == fit["extension_tau_s"] < \
        params.DEFAULTS["extension_lift_tau_s"]
    first = params.make(profile_name="first")
    off = [k for k in params.PRIORS if first[k] != fit[k]]
    assert set(off) == {"tube_drop_kpa", "valve_delay_s", "pump_ripple",
                        "sensor_noise_kpa"}, off
    assert first["stride_gain"] == fit["stride_gain"] == params.DEFAULTS["stride_gain"]
    assert first["pump_ripple"] == 0 and first["tube_drop_kpa"] == 0
    bend = params.make(profile_name="fit_bend")
    assert bend["passive_bend"] > 0 and all(bend[k] == fit[k] for k in off + lift)


def test_the_first_profile_is_the_twin_before_the_fit():
    """The old twin stays one name away: its step response is the one issue 27
    started from on the board's schedule (seed 0 alone: -0.36 +/- 5.28 kPa, measured),
    and without that schedule (every_tick_sensing) the one of issue 3's twin."""
    r, _ = experiments.step_response(seed=0, params=params.profile("first"))
    assert r["error_kpa"]["std"] == pytest.approx(5.276, abs=0.01)
    r, _ = experiments.step_response(seed=0, params=params.profile("every_tick_sensing"))
    assert r["error_kpa"]["std"] == pytest.approx(5.010, abs=0.01)
    assert math.isfinite(r["error_kpa"]["mean"])


def test_the_fits_cost_puts_a_faulted_run_and_a_mean_of_the_other_sign_last():
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(
        "fit_twin", Path(__file__).resolve().parent.parent / "tools" / "fit_twin.py")
    F = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(F)

    def rows(d1_mean, step_mean, stalled=0, error=0):
        out = [{"experiment": "step_response", "error": "", "step_error_kpa.mean": step_mean,
                "step_error_kpa.std": 11.198},
               {"experiment": "walk", "error": "", "speed_mm_s": 24.5},
               {"experiment": "left", "error": "", "heading_change_per_cycle_deg": 10.0}]
        for k in range(3):
            out.append({"experiment": "track", "error": "", "distance_m.mean": d1_mean,
                        "distance_m.std": 0.019, "sim_time_s": 100.0,
                        "reached_end": "False" if k < stalled else "True"})
        for r in out[:error]:
            r["error"] = "ValueError: step 15 kPa refused by the core (reason 4)"
        return out
    exact = F.cost(rows(0.029, -0.737))
    assert exact["cost"] == pytest.approx(0.0, abs=1e-9) and exact["failed"] == 0
    far = F.cost(rows(0.029 * 4, -0.737 * 4))            # 4x off on both rows
    stalled = F.cost(rows(0.029, -0.737, stalled=1))
    faulted = F.cost(rows(0.029, -0.737, error=1))       # the step response refused
    assert stalled["failed"] == faulted["failed"] == 1
    assert min(stalled["cost"], faulted["cost"]) > far["cost"] > 0
    other_sign = F.cost(rows(0.029, 0.737))
    assert other_sign["cost"] > F.cost(rows(0.029, -0.737 * 7))["cost"]


def test_a_passive_bend_widens_the_turn_and_leaves_a_walk_straight():
    """An unactuated stance leg bends with its own tripod's actuated legs (leg 5
    beside 1 and 3 in a left turn, as the paper saw): a turning cycle covers more
    ground for each degree (seed 0: 1.09x at 0.3), and a walk, whose tripods bend
    alike, stays straight with every leg alike (a bend taken from the other
    tripod's pinned legs turned it 1.6-2.0 deg a cycle)."""
    def left(bend):
        r = experiments.gait_run("left", 2, seed=0, params=dict(
            params.profile("first"), passive_bend=bend))[0]
        return r["speed_mm_s"] / abs(r["heading_change_per_cycle_deg"])
    assert left(0.3) > 1.05 * left(0.0)
    walk = experiments.gait_run("walk", 5, seed=0, params=dict(
        params.profile("fit_bend"), leg_stride_spread=0.0))[0]
    assert abs(walk["heading_change_per_cycle_deg"]) < 0.5, walk


def test_the_fitted_twins_board_walks_the_papers_line_to_its_end_without_a_fault(monkeypatch):
    """The paper's robot walked its runs: on the fitted twin the board's sensor check
    latches no fault on the line with the corridor tracker (seed 1, the one where the
    sweeps' tube drop of 2 kPa with their pulsation of 0.4 latched a false sensor fault
    on ch2 and stalled the tracker)."""
    from sorx.sim2d import closed_loop
    twins = []
    make = closed_loop.Twin

    def kept(*a, **k):
        twins.append(make(*a, **k))
        return twins[-1]
    monkeypatch.setattr(closed_loop, "Twin", kept)
    r = closed_loop.run("line", tracker="corridor", seed=1, params=params.profile("fit"))
    assert r["stop_reason"] == "end_reached", (r["stop_reason"], r["progress_m"])
    assert not any(twins[0].core.safety.fault), list(twins[0].core.safety.fault)


def _ideal_line(start_heading_deg, **tracker_options):
    """An ideal robot on the paper's line under the corridor tracker: it walks 24.5
    mm/s, turns 10 deg a 6.6 s cycle at half that speed and obeys each 10 Hz decision
    at once; its |cross-track| per decision (m)."""
    from sorx import scenarios, trackers
    path = scenarios.SCENARIOS["line"]()
    x, y, yaw = scenarios.start_pose(path, start_heading_deg)
    trk = trackers.make("corridor", path, end_rule="paper", **tracker_options)
    out, t = [], 0.0
    while t < 400.0:
        trk.on_pose(t, x, y, yaw)
        d = trk.decide(t)
        if d.reason in trackers.TERMINAL:
            return out
        out.append(abs(d.projection.signed))
        v, w = (0.0245, 0.0) if d.gait == "walk" else (
            0.01225, math.radians(10) / 6.6 * (1 if d.gait == "left" else -1))
        yaw += w * 0.1
        x, y = x + v * math.cos(yaw) * 0.1, y + v * math.sin(yaw) * 0.1
        t += 0.1
    raise AssertionError("the ideal robot never crossed the line's end")


def test_the_corridor_rule_without_a_return_bound_swings_wider_each_return():
    """The paper's rule as its text gives it (turn until the centre crosses the path)
    returns steeper each swing; the tracker's default bound (10 deg, identified from the
    paper's d1 = 0.029 +/- 0.019 m) keeps an ideal robot from 15 deg off near it."""
    from sorx import trackers
    free = _ideal_line(15.0, max_return_rad=float("inf"))
    bounded = _ideal_line(15.0)
    assert trackers.CORRIDOR_RETURN_RAD == pytest.approx(math.radians(10))
    mean = lambda xs: sum(xs) / len(xs)          # noqa: E731
    assert mean(free) > 0.07 and max(free) > 0.15
    assert mean(bounded) < 0.045 and max(bounded) < 0.08
    # each swing of the free rule peaks further out than the one before
    peaks, top = [], 0.0
    for e in free:
        if e > trackers.CORRIDOR_M:
            top = max(top, e)
        elif top:
            peaks.append(top)
            top = 0.0
    assert len(peaks) >= 2 and all(b > a for a, b in zip(peaks, peaks[1:])), peaks


@pytest.mark.parametrize("heading_in_deg, gait", [(25.0, "left"), (40.0, "walk")])
def test_the_corridors_return_is_steeper_farther_out(heading_in_deg, gait):
    """0.2 m right of the line the bound is the heading at the point 0.28 m ahead
    (35 deg), not the corridor edge's 10 deg: heading in at 25 deg it turns on."""
    from sorx import scenarios, trackers
    trk = trackers.make("corridor", scenarios.SCENARIOS["line"](), end_rule="paper")
    trk.on_pose(0.0, 0.2, 0.5, math.radians(90.0 + heading_in_deg))
    assert trk.decide(0.0).gait == gait


def test_a_sim_port_runs_a_named_twin_and_refuses_an_unknown_one_in_one_line():
    import serial
    from serial.serialutil import SerialException
    from sorx.desktop import link  # noqa: F401  (registers sim://)
    port = serial.serial_for_url("sim://?lockstep=1&profile=first")
    assert port.twin.params == params.make(profile_name="first")
    assert serial.serial_for_url("sim://?lockstep=1").twin.params == params.make()
    with pytest.raises(SerialException, match="unknown twin profile 'nope'") as e:
        serial.serial_for_url("sim://?profile=nope")
    assert "\n" not in str(e.value)


def _cal():
    from sorx import calibration
    return calibration.load()


def test_a_body_on_three_feet_of_one_side_tips_onto_the_other_and_rolls():
    """The left legs longest (4, 5, 6: 67 mm), the right ones short (55, 53.8, 55):
    three feet in a line hold no body up; it rests on two left feet and the right
    side's longest, rolled left side up by the plane through them."""
    from sorx import pose
    from sorx.sim2d import support
    cal = _cal()
    lengths = [0.0, 55.0, 53.8, 55.0, 67.0, 67.0, 67.0]
    h, roll, pitch, legs = support.support_pose(cal, lengths, [0.0] * 7)
    assert {l for l in legs if l <= 3} and {l for l in legs if l >= 4}
    assert roll == pytest.approx(math.atan(12.0 / cal.body_width_mm), abs=1e-3)
    # a lone tripod carrying it rests on its own plane, as pose.exact_pose has it
    lengths = [0.0, 67.0, 53.8, 61.0, 55.0, 64.0, 55.0]
    h, roll, pitch, legs = support.support_pose(cal, lengths, [0.0] * 7)
    assert sorted(legs) == [1, 3, 5]
    assert (h, roll, pitch) == pytest.approx(pose.exact_pose(cal, lengths, "A"))


def test_the_roll_test_rolls_the_twin_and_first_keeps_its_flat_stance_mean():
    """Tripod A told the paper's roll (+0.17 rad by eq. 2: L5 - L1 = 12 mm) at 126 mm:
    the default twin rolls toward the plane's 0.085 rad; `first` (support_pose off)
    reads the stance legs' mean with no roll when four or more feet are in its band."""
    from sorx import pose
    got = {}
    for name in ("fit", "first"):
        tw = Twin(seed=0, params=params.profile(name))
        ff = pose.feedforward(tw.cal, 126.0, 0.17, "A")
        for ch in (3, 7):
            _, kpa = ff["channels"][ch]
            tw.core.set_channel(ch, PRESSURIZE if kpa > 0 else DEPRESSURIZE,
                               int(round(kpa * 1000)))
        tw.run(1.5)
        got[name] = tw.height_roll()[1]
    assert got["fit"] == pytest.approx(0.085, abs=0.01)
    assert got["first"] == 0.0


def test_a_stance_leg_lifting_the_body_lags_by_its_own_time_and_falls_as_before():
    from sorx.sim2d.legs import Legs
    cal = _cal()
    out = {}
    for lift in (0.25, 0.6):
        legs = Legs(cal, params.make({"extension_lift_tau_s": lift}))
        for _ in range(10):                          # 0.2 s at 30 kPa: rising
            legs.step([30.0] * 8, 0.02)
        up = legs.length_mm[5]
        for _ in range(600):                         # settled (12 s)
            legs.step([30.0] * 8, 0.02)
        top = legs.length_mm[5]
        for _ in range(10):                          # 0.2 s back at 0 kPa: falling
            legs.step([0.0] * 8, 0.02)
        out[lift] = (up, top, top - legs.length_mm[5])
    assert out[0.6][0] < out[0.25][0] - 2.0          # the slower lift, 0.2 s in
    assert out[0.6][1] == pytest.approx(out[0.25][1], abs=1e-6)
    assert out[0.6][2] == pytest.approx(out[0.25][2], abs=1e-6)


def test_hand_made_legs_differ_in_length_per_robot_and_the_same_seed_is_the_same_robot():
    from sorx.sim2d.legs import Legs
    cal = _cal()
    # on fit's legs (the lift as fast as the fall: settled within the 2 s below)
    p = params.make({"leg_length_spread_mm": 3.0}, profile_name="fit")
    a, b, c = Legs(cal, p, seed=1), Legs(cal, p, seed=1), Legs(cal, p, seed=2)
    assert a.offset_mm == b.offset_mm != c.offset_mm
    offs = [o for s in range(40) for o in Legs(cal, p, seed=s).offset_mm[1:]]
    sd = math.sqrt(sum(o * o for o in offs) / len(offs))
    assert 2.5 < sd < 3.5
    plain = Legs(cal, params.make(profile_name="fit"), seed=1)
    for legs in (a, plain):
        for _ in range(100):
            legs.step([10.0] * 8, 0.02)
    assert [x - y for x, y in zip(a.length_mm[1:], plain.length_mm[1:])] == pytest.approx(
        a.offset_mm[1:], abs=1e-6)


def test_a_stance_legs_lift_lag_moves_h1_to_the_papers_sign():
    """h1's mean is the transients': a leg that rises as fast as it falls errs high
    (fit, +0.5 mm), one lagging the body's weight as it extends (fit_lift, the default)
    errs low, at the paper's -0.263 mm within 1.3x (seed 0), its spread within 1.3x too."""
    paper = reproduce.PAPER["position_height_mm"]
    fit = experiments.position_control(
        seed=0, params=params.profile("fit"))[0]["height_error_mm"]
    lift = experiments.position_control(seed=0)[0]["height_error_mm"]
    assert fit["mean"] > 0 > lift["mean"]
    assert 1 / 1.3 < lift["mean"] / paper["mean"] < 1.3
    assert 1 / 1.3 < lift["std"] / paper["std"] < 1.3
