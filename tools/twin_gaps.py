"""What sets the two Table IV rows the fit leaves furthest from the paper, on the twin:
the step response's spread against the length of its steps, and the line's d1 by
start heading (the paper pools starts of 0 and +/-15 deg) for the corridor tracker.

    python tools/twin_gaps.py [--seeds 0,1] [--profiles fit,first]

Prints, per profile: the step response's error (mean +/- std, kPa, every tick as
Table IV) with its steps (sim2d.experiments.STEPS_KPA) 3, 2 and 1 s long; and the
line's mean and peak distance (m) for each start heading, seed by seed; and how far
a walking cycle turns with each seed's legs (leg_stride_spread) and with every leg
alike (leg_stride_spread 0), with and without the passive bend (the paper's robot
walked straight for 1.2 m); and where a fill of ch5 to 33 kPa closes, with and
without the tube's drop and the pump's pulsation.

    python tools/twin_gaps.py --default-check [--seeds 0,1,2]

prints what stands between the fitted pneumatics and the twin's default instead:
where a fill of ch5 to 33 kPa ends (true, after 3 s) and the step response's mean,
over the tube's drop and the pump's pulsation (the fit's other values); and on which
seeds the board latches a sensor fault on ch5's reading drifting down 0.3 kPa/s
while it holds 33 kPa (tests/test_redteam.py's seed 0), and how high ch5 peaks
holding behind a stuck fill valve with a pump the board does not run
(tests/test_pressure_safety.py), by sensor noise.

    python tools/twin_gaps.py --d1 [--seeds 0,1] [--profiles fit]

prints what moves the line's d1 with the corridor tracker (Table IV pools every
sample of the starts 0 and +/-15 deg): first an ideal robot (a unicycle that walks
24.5 mm/s, turns 10 deg a cycle at half that speed, with no legs, latency or noise)
driven by the same tracker, with and without the paper's drift (the robot reached the
corridor's edge after 1.2 m of its straight start, about 0.64 deg a cycle), by the
paper's rule as its text gives it (no bound on the return) and with the return
bounded (max_return_rad); then the twin with that bound, and (at the tracker's
default bound) the mocap's latency and noise, the feet's grip, the robot's asymmetry
and the passive bend each moved.

    python tools/twin_gaps.py --h2 [--seeds 0,1] [--profiles fit]

prints what moves the var-height run's peak error h2 (and d3): the tube's drop, the
leg's lag and play, the sensor's noise and the pump's pulsation each moved.

    python tools/twin_gaps.py --h2-peaks [--seeds 0,1,2] [--profiles default]

prints each var-height peak's error, seed by seed (those within a half phase of the
desired height's switch marked *), and h2 pooled over every peak and over the peaks
away from the switch.

    python tools/twin_gaps.py --priors [--seeds 0,1]

prints the rows outside the goal against the physics at its priors' edges
(sim2d/params.py's PRIORS, on the profile fit): the step response's error with each
pneumatic parameter at an edge (and all the widening edges at once), "refused" where
the board's sensor check latches a fault and the test cannot run; then the leg's lag
(extension_tau_s and extension_lift_tau_s, both ways) with the lateral stiffness
fitted again to the turn, as a fit on h2 would choose it: h2 (the row it would be
fitted on) beside h1, phi and d3 (predicted) and the turn per cycle (fitted).

    python tools/twin_gaps.py --step-budget [--seeds 0] [--profiles fit]

prints each step of the step response (sim2d.experiments.STEPS_KPA, 3 s each): its
mean error, its extremes, its steady error (its last tick) and its share of the
test's squared error, and what a steady error at the steps at or below zero would
have to be for the paper's spread, with the mean it would bring.

    python tools/twin_gaps.py --position [--seeds 0,1,2,3,4] [--profiles fit]

prints the position test's h1 and phi (pooled, as Table IV) with the body resting on
its lowest feet (support_pose) and without (first's stance mean), and h1 split into
each target's first (the transient) and second half (the steady error) of its holds.

    python tools/twin_gaps.py --pump-flow 80,40,20 [--seeds 0,1]

prints the step response on a slower pump (pump_flow, the fitted twin otherwise),
each with the rate tables `sorx calibrate rates` measures on it (the shipped ones
refuse a pump below their fill_min_kpa_s), beside how long its tripod (E1+E3) takes
to fill to 20 kPa told 30 (the gait gives it a quarter phase, 1.65 s).
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx.pressure_control import PRESSURIZE  # noqa: E402
from sorx.sim2d import closed_loop, experiments, params  # noqa: E402
from sorx.sim2d.twin import Twin  # noqa: E402


def fill_true_kpa(p, seed, ch=5, to_kpa=33.0, s=3.0):
    """The chamber's true pressure once a fill from atmosphere to to_kpa has closed."""
    tw = Twin(seed=seed, params=p)
    tw.core.set_channel(ch, PRESSURIZE, int(to_kpa * 1000))
    tw.run(s)
    return tw.plant.pressure_kpa[ch - 1]


def drift_latched(p, seed, ch=5, kpa_s=-0.3, s=20.0):
    """Does the board latch a sensor fault on channel ch's reading drifting kpa_s
    while it holds 33 kPa (the red team's attack, sim2d.faults)?"""
    from sorx.safety import FAULT_SENSOR
    from sorx.sim2d import faults
    b = faults.Bench(seed, params=p)
    b.mark_fault()
    b.distort("drift", ch, kpa_s)
    b.channel(ch, 33)
    b.run(s)
    return b.core.safety.fault[ch - 1] == FAULT_SENSOR


def ghost_hold_peak_kpa(p, seed, ch=5):
    """ch5 holding 25 kPa, then told 33, its fill valve stuck open and its pump run
    whatever the board writes (tests/test_pressure_safety.py's hold): the chamber's
    true peak (the check's bound: its limit 36 + 2)."""
    from sorx.sim2d import faults
    b = faults.Bench(seed, params=p)
    b.channel(ch, 25)
    b.run(2.0)
    command = b.plant.command
    pump = b.plant.pump_in[ch - 1]

    def ghost(valves, pumps):
        q = bytearray(pumps)
        q[pump] = 1
        command(valves, q)
    b.plant.command = ghost
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    b.channel(ch, 33)
    b.run(6.0)
    return b.peak_kpa[ch - 1]


def default_check(seeds):
    fit = params.profile("fit")
    print("fit's pneumatics, the tube's drop (kPa) x the pump's pulsation, seeds %s:"
          % ",".join(map(str, seeds)))
    for drop in (0.0, 0.5, 1.0, 2.0):
        for ripple in (0.0, 0.2, 0.4):
            q = dict(fit, tube_drop_kpa=drop, pump_ripple=ripple)
            ends = ", ".join("%.2f" % fill_true_kpa(q, seed) for seed in seeds)
            steps = ", ".join("%+.2f" % experiments.step_response(seed=seed, params=q)[0][
                "error_kpa"]["mean"] for seed in seeds)
            print("  drop %.1f, pulsation %.1f: ch5 told 33 kPa ends at %s kPa true; "
                  "step response mean %s kPa" % (drop, ripple, ends, steps))
    for prof in ("first", "fit"):
        for noise in (0.2, 0.4):
            q = dict(params.profile(prof), sensor_noise_kpa=noise)
            got = ", ".join("%d:%s" % (seed, "latched" if drift_latched(q, seed) else "missed")
                            for seed in seeds)
            print("%-6s sensor noise %.1f kPa: ch5 drifting -0.3 kPa/s while holding: %s"
                  % (prof, noise, got))
            peaks = ", ".join("%.2f" % ghost_hold_peak_kpa(q, seed) for seed in seeds)
            print("%-6s sensor noise %.1f kPa: ch5 holding behind a stuck fill valve, its "
                  "pump run by a failed pin: true peak %s kPa" % (prof, noise, peaks),
                  flush=True)


def pooled_d1(runs):
    """Every sample of every run pooled, as Table IV pools them: (mean, std) m."""
    xs = [x for r in runs for x in r]
    m = sum(xs) / len(xs)
    return m, (sum((x - m) ** 2 for x in xs) / len(xs)) ** 0.5


def unicycle_line(start_heading_deg, drift_deg_cycle=0.0, walk_mm_s=24.5,
                  turn_deg_cycle=10.0, turn_speed=0.5, phase_s=6.6, dt_s=0.1,
                  **tracker_options):
    """The line's |x| samples (10 Hz) of an ideal robot driven by the shipped corridor
    tracker: it walks walk_mm_s, turns turn_deg_cycle a cycle at turn_speed of that
    speed, drifts drift_deg_cycle (left +) walking, and obeys each decision at once."""
    from sorx import scenarios, trackers
    path = scenarios.SCENARIOS["line"]()
    x, y, yaw = scenarios.start_pose(path, start_heading_deg)
    trk = trackers.make("corridor", path, end_rule="paper", **tracker_options)
    w = math.radians(turn_deg_cycle) / phase_s
    drift = math.radians(drift_deg_cycle) / phase_s
    v = walk_mm_s / 1000.0
    out, t = [], 0.0
    while t < 600.0:
        trk.on_pose(t, x, y, yaw)
        d = trk.decide(t)
        if d.reason in trackers.TERMINAL:
            break
        out.append(abs(d.projection.signed))
        g = d.gait
        speed, rate = (v, drift) if g == "walk" else (v * turn_speed, w if g == "left" else -w)
        for _ in range(10):
            yaw += rate * dt_s / 10
            x += speed * math.cos(yaw) * dt_s / 10
            y += speed * math.sin(yaw) * dt_s / 10
        t += dt_s
    return out


def twin_line(p, seeds, **tracker_options):
    runs = []
    for seed in seeds:
        for heading in (0.0, 15.0, -15.0):
            r = closed_loop.run("line", tracker="corridor", seed=seed,
                                start_heading_deg=heading, params=p,
                                tracker_options=dict(tracker_options, end_rule="paper"))
            runs.append([abs(e[1]) for e in r["_trace"]["e"]])
    return runs


def d1_study(profiles, seeds):
    print("ideal robot, the corridor tracker (line d1, starts 0/+15/-15 deg, m; "
          "paper 0.029 +/- 0.019):")
    for drift in (0.0, -0.64):
        for speed in (0.5, 1.0):
            for turn in (10.0, 20.0):
                runs = [unicycle_line(h, drift, turn_deg_cycle=turn, turn_speed=speed,
                                      max_return_rad=float("inf"))
                        for h in (0.0, 15.0, -15.0)]
                each = " / ".join("%.3f" % pooled_d1([r])[0] for r in runs)
                print("  drift %+.2f deg/cycle, turning %2.0f deg/cycle at %.1f of the "
                      "speed, no return bound: %.4f +/- %.4f (each start %s)" % (
                          (drift, turn, speed) + pooled_d1(runs) + (each,)))
    for deg in (60.0, 30.0, 20.0, 15.0, 10.0):
        runs = [unicycle_line(h, -0.64, max_return_rad=math.radians(deg))
                for h in (0.0, 15.0, -15.0)]
        print("  drift -0.64 deg/cycle, 10 deg/cycle at 0.5 of the speed, max_return_rad "
              "%2.0f deg: %.4f +/- %.4f" % ((deg,) + pooled_d1(runs)))
    moves = (("mocap_latency_s", (0.1, 0.3)), ("mocap_noise_mm", (2.0,)),
             ("friction", (0.5, 0.8)), ("side_stride_bias", (-0.02, 0.02)),
             ("passive_bend", (0.0, 0.5)))
    for prof in profiles:
        p = params.profile(prof)
        print("%s, the corridor tracker (line d1 m, seeds %s):" % (
            prof, ",".join(map(str, seeds))))
        for deg in (60.0, 30.0, 20.0, 15.0, 10.0):
            print("  max_return_rad %2.0f deg: %.4f +/- %.4f" % (
                (deg,) + pooled_d1(twin_line(p, seeds, max_return_rad=math.radians(deg)))),
                flush=True)
        for name, values in moves:
            for v in values:
                print("  %s %g: %.4f +/- %.4f" % ((name, v) + pooled_d1(
                    twin_line(dict(p, **{name: v}), seeds))), flush=True)


# what moves h2: each an override of the profile (the leg's lag both ways, rising and
# falling, as `extension_tau_s` and `extension_lift_tau_s` together)
H2_MOVES = ({"tube_drop_kpa": 1.0}, {"tube_drop_kpa": 2.0},
            {"extension_tau_s": 0.4, "extension_lift_tau_s": 0.4},
            {"extension_tau_s": 0.6, "extension_lift_tau_s": 0.6},
            {"extension_lift_tau_s": 0.6}, {"extension_lift_tau_s": 0.8},
            {"leg_length_spread_mm": 1.5}, {"leg_length_spread_mm": 3.0},
            {"extension_hysteresis_mm": 2.0}, {"sensor_noise_kpa": 0.4},
            {"sensor_noise_kpa": 0.6}, {"pump_ripple": 0.4})


def h2_study(profiles, seeds):
    for prof in profiles:
        p = params.profile(prof)
        print("%s, var-height with the corridor tracker (seeds %s; paper h2 -1.474 +/- "
              "2.245 mm, d3 0.024 +/- 0.020 m):" % (prof, ",".join(map(str, seeds))))
        for over in (None,) + H2_MOVES:
            q = p if over is None else dict(p, **over)
            peaks, d3 = [], []
            for seed in seeds:
                r = closed_loop.run("varheight", tracker="corridor", seed=seed, params=q,
                                    tracker_options={"end_rule": "paper"})
                peaks += [(z - d) * 1000.0 for _, z, d in (r["_peaks"] or [])]
                d3.append([abs(e[1]) for e in r["_trace"]["e"]])
            print("  %-28s h2 %+.3f +/- %.3f mm (%d peaks), d3 %.4f +/- %.4f m" % (
                (("as %s" % prof) if over is None else _name(over),) +
                pooled_d1([peaks]) + (len(peaks),) + pooled_d1(d3)), flush=True)


def h2_peaks(profiles, seeds):
    """Each var-height peak's error (the corridor tracker, the paper's stop rule), and
    the pooled h2 with and without the peaks within a half phase of the desired
    height's switches (the path's 135 to 140 mm at y = 0.5 m; the phase is the
    shipped 6.6 s)."""
    for prof in profiles:
        p = params.profile(prof) if prof != "default" else None
        every, away = [], []
        for seed in seeds:
            r = closed_loop.run("varheight", tracker="corridor", seed=seed, params=p,
                                tracker_options={"end_rule": "paper"})
            e = r["_trace"]["e"]
            # every time the desired height changes (a robot whose centre crosses
            # y = 0.5 m back and forth switches it each time)
            switches = [b[0] for a_, b in zip(e, e[1:]) if b[3] != a_[3]]
            half = 6.6 / 2
            errs = []
            for t, z, d in r["_peaks"] or []:
                err = (z - d) * 1000.0
                near = any(abs(t - ts) <= half for ts in switches)
                errs.append("%+.2f%s" % (err, "*" if near else ""))
                every.append(err)
                if not near:
                    away.append(err)
            print("%s seed %d (the height switches at %s s; * within a half phase of "
                  "a switch): %s" % (prof, seed, ", ".join("%.1f" % ts for ts in switches)
                                     or "-", " ".join(errs)), flush=True)
        print("%s h2, every peak: %+.3f +/- %.3f mm (%d); away from the switch: %+.3f +/- "
              "%.3f mm (%d)" % ((prof,) + _stats(every) + (len(every),) + _stats(away) +
                                (len(away),)))


# each pneumatic parameter at the edges of its prior, and the edges that widen the
# step response's spread at once
STEP_EDGES = ({"valve_delay_s": 0.01}, {"valve_delay_s": 0.03}, {"adc_bits": 10},
              {"sensor_noise_kpa": 0.1}, {"sensor_noise_kpa": 0.6},
              {"pump_ripple": 0.5, "pump_ripple_hz": 5.0},
              {"pump_ripple": 0.5, "pump_ripple_hz": 50.0}, {"pump_pulse_kpa": 1.0},
              {"pump_pulse_kpa": 3.0}, {"tube_drop_kpa": 2.0}, {"tube_drop_kpa": 10.0},
              {"pump_spinup_s": 0.3}, {"pump_flow": 30.0}, {"pump_flow": 120.0},
              {"valve_delay_s": 0.03, "adc_bits": 10, "sensor_noise_kpa": 0.6,
               "pump_ripple": 0.5, "pump_ripple_hz": 5.0})
# the leg's lag, and the lateral stiffness that turns 10 deg a cycle beside it
# (tools/calibrate_twin.py's measure: 39 N/m at 0.25 s, 47 at 0.6 s)
LAG_MOVES = ({}, {"extension_tau_s": 0.4, "extension_lift_tau_s": 0.4},
             {"extension_tau_s": 0.6, "extension_lift_tau_s": 0.6},
             {"extension_tau_s": 0.6, "extension_lift_tau_s": 0.6,
              "leg_lateral_stiffness_n_m": 47.0})


def _name(over):
    return ", ".join("%s %g" % kv for kv in sorted(over.items())) or "the default"


def _stats(xs):
    n = len(xs)
    m = sum(xs) / n
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / n)


def priors_study(seeds):
    # on fit: the default's pneumatics, its legs' lift as fast as their fall (the lag
    # rows below set both ways, on fit's 39 N/m)
    p = params.make(profile_name="fit")
    print("step response at the priors' edges (kPa, seeds %s pooled; paper -0.737 +/- "
          "11.198):" % ",".join(map(str, seeds)))
    for over in ({},) + STEP_EDGES:
        errs = []
        try:
            for seed in seeds:
                _, d = experiments.step_response(seed=seed, params=dict(p, **over))
                errs += [m - w for m, w in zip(d["measured"], d["desired"])]
            got = "%+.3f +/- %.3f" % _stats(errs)
        except ValueError as e:             # the board refused a step: a sensor fault
            got = "refused (%s)" % e
        print("  %-62s %s" % (_name(over), got), flush=True)
    print("the leg's lag (seeds %s; paper h2 -1.474 +/- 2.245 mm, h1 -0.263 +/- 4.910 "
          "mm, phi 0.006 +/- 0.073 rad, d3 0.024 +/- 0.020 m, 10 deg a cycle):"
          % ",".join(map(str, seeds)))
    for over in LAG_MOVES:
        q = dict(p, **over)
        peaks, d3, h1, phi, turn = [], [], [], [], []
        for seed in seeds:
            r = closed_loop.run("varheight", tracker="corridor", seed=seed, params=q,
                                tracker_options={"end_rule": "paper"})
            peaks += [(z - w) * 1000.0 for _, z, w in (r["_peaks"] or [])]
            d3 += [abs(e[1]) for e in r["_trace"]["e"]]
            _, d = experiments.position_control(seed=seed, params=q)
            _, want, got = d["height"]
            h1 += [g - w for g, w in zip(got, want)]
            _, _, exact, got = d["roll"]
            phi += [g - e for g, e in zip(got, exact)]
            tw = Twin(seed=seed, params=q)
            experiments.gait_run("left", 1, twin=tw)
            turn.append(experiments.gait_run("left", 5, twin=tw)[0][
                "heading_change_per_cycle_deg"])
        print("  %-45s fitted: h2 %+.3f +/- %.3f mm, turn %.2f deg; predicted: h1 %+.3f "
              "+/- %.3f mm, phi %+.4f +/- %.4f rad, d3 %.4f +/- %.4f m" % (
                  (_name(over),) + _stats(peaks) + (sum(turn) / len(turn),) + _stats(h1)
                  + _stats(phi) + _stats(d3)), flush=True)


def tripod_fill_s(p, seed=0, to_kpa=20.0, cal=None):
    """Seconds for ch3 (E1+E3), told 30 kPa, from atmosphere to to_kpa true (as
    tools/calibrate_twin.py times it; None: not within 5 s)."""
    tw = Twin(seed=seed, params=p, cal=cal)
    tw.core.set_channel(3, PRESSURIZE, 30000)
    while tw.t_s < 5.0:
        tw.step()
        if tw.plant.pressure_kpa[2] >= to_kpa:
            return tw.t_s
    return None


def slow_pump_study(flows, seeds):
    import tempfile
    from click.testing import CliRunner
    from sorx import calibration
    from sorx.desktop.cli import cli
    keep = dict(params.DEFAULTS)
    for flow in flows:
        # what sim:// serves to the calibration: the fitted twin with this pump
        params.DEFAULTS.update(params.profile("fit"), pump_flow=flow)
        try:
            with tempfile.TemporaryDirectory() as d:
                out = os.path.join(d, "rates.json")
                r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", "sim://?lockstep=1",
                                             "--repeats", "2", "--out", out])
                if r.exit_code != 0:
                    print("pump_flow %g: sorx calibrate rates failed: %s" % (
                        flow, r.output.strip().splitlines()[-1]))
                    continue
                cal = calibration.load(out)
            p = params.make()
            steps = []
            for seed in seeds:
                e = experiments.step_response(seed=seed, cal=cal, params=p)[0]["error_kpa"]
                steps.append("%+.2f +/- %.2f" % (e["mean"], e["std"]))
            fill = tripod_fill_s(p, cal=cal)
            print("pump_flow %g, its own rate tables: step response (kPa, seeds %s) %s; "
                  "E1+E3 to 20 kPa in %s s" % (flow, ",".join(map(str, seeds)),
                                               ", ".join(steps),
                                               "> 5" if fill is None else "%.2f" % fill),
                  flush=True)
        finally:
            params.DEFAULTS.clear()
            params.DEFAULTS.update(keep)


def step_budget(profiles, seeds):
    paper_var = 11.198 ** 2
    for prof in profiles:
        for seed in seeds:
            _, d = experiments.step_response(seed=seed, params=params.profile(prof))
            err = [m - w for m, w in zip(d["measured"], d["desired"])]
            n = int(round(experiments.STEP_S * 100))
            total = sum(e * e for e in err)
            m, s = _stats(err)
            print("%s seed %d: %+.3f +/- %.3f kPa (paper -0.737 +/- 11.198)" % (prof, seed, m, s))
            low = 0
            for k, w in enumerate(experiments.STEPS_KPA):
                e = err[k * n:(k + 1) * n]
                low += w <= 0
                print("  step to %+6.1f kPa: mean %+6.2f, min %+6.2f, max %+6.2f, last %+6.2f,"
                      " %4.1f %% of the squared error" % (
                          w, sum(e) / n, min(e), max(e), e[-1], 100.0 * sum(x * x for x in e)
                          / total))
            share = low / len(experiments.STEPS_KPA)
            need = math.sqrt(max(0.0, paper_var - s * s) / share)
            print("  for the paper's spread, the %d steps at or below zero would need a "
                  "steady error of %.1f kPa rms: one-signed, a mean of %+.1f kPa" % (
                      low, need, m - share * need), flush=True)


def position_study(profiles, seeds):
    for prof in profiles:
        p = params.profile(prof)
        for what, over in (("resting on its lowest feet", {"support_pose": True}),
                           ("stance mean (first's)", {"support_pose": False})):
            h1, phi, split = [], [], {}
            for seed in seeds:
                _, d = experiments.position_control(seed=seed, params=dict(p, **over))
                _, want, got = d["height"]
                n = len(got) // 10
                for k, (g, w) in enumerate(zip(got, want)):
                    h1.append(g - w)
                    split.setdefault((w, k % n >= n // 2), []).append(g - w)
                _, _, exact, got = d["roll"]
                phi += [g - e for g, e in zip(got, exact)]
            print("%s, %s (seeds %s): h1 %+.3f +/- %.3f mm (paper -0.263 +/- 4.910), phi "
                  "%+.4f +/- %.4f rad (paper 0.006 +/- 0.073)" % (
                      (prof, what, ",".join(map(str, seeds))) + _stats(h1) + _stats(phi)))
            for (w, second), e in sorted(split.items()):
                print("  h1 at %.0f mm, %s half: %+.3f mm" % (
                    w, "second" if second else "first", sum(e) / len(e)), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--profiles", default="fit,first")
    ap.add_argument("--default-check", action="store_true",
                    help="what stands between the fitted pneumatics and the default")
    ap.add_argument("--d1", action="store_true", help="what moves the line's d1")
    ap.add_argument("--h2", action="store_true", help="what moves the peaks' h2")
    ap.add_argument("--h2-peaks", action="store_true",
                    help="each var-height peak, and h2 away from the height's switch "
                         "(--profiles default: the default twin)")
    ap.add_argument("--pump-flow", help="the step response on these pump flows")
    ap.add_argument("--priors", action="store_true",
                    help="the rows outside the goal at the priors' edges")
    ap.add_argument("--step-budget", action="store_true",
                    help="each step's share of the step response's squared error")
    ap.add_argument("--position", action="store_true",
                    help="the position test's h1 and phi, resting on the lowest feet or not")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    if a.step_budget or a.position:
        profiles = a.profiles.split(",") if a.profiles != "fit,first" else ["fit"]
        (step_budget if a.step_budget else position_study)(profiles, seeds)
        return
    if a.priors:
        priors_study(seeds)
        return
    if a.pump_flow:
        slow_pump_study([float(f) for f in a.pump_flow.split(",")], seeds)
        return
    if a.h2_peaks:
        h2_peaks(a.profiles.split(",") if a.profiles != "fit,first" else ["default"], seeds)
        return
    if a.d1 or a.h2:
        profiles = a.profiles.split(",") if a.profiles != "fit,first" else ["fit"]
        (d1_study if a.d1 else h2_study)(profiles, seeds)
        return
    if a.default_check:
        default_check(seeds)
        return
    for prof in a.profiles.split(","):
        p = params.profile(prof)
        for step_s in (3.0, 2.0, 1.0):
            errs = []
            for seed in seeds:
                r, _ = experiments.step_response(seed=seed, step_s=step_s, params=p)
                errs.append("%+.2f +/- %.2f" % (r["error_kpa"]["mean"], r["error_kpa"]["std"]))
            print("%-6s step response, %.0f s steps (kPa, seeds %s): %s" % (
                prof, step_s, a.seeds, ", ".join(errs)))
        for what, over in (("", {}), (", no tube drop", {"tube_drop_kpa": 0.0}),
                           (", no pulsation", {"pump_ripple": 0.0})):
            q = dict(p, **over)
            print("%-6s ch5 told 33 kPa from atmosphere%s: true kPa after 3 s: %s" % (
                prof, what, ", ".join("%.2f" % fill_true_kpa(q, seed) for seed in seeds)))
        for what, over in (("legs as each seed draws them", {}),
                           ("legs alike", {"leg_stride_spread": 0.0}),
                           ("legs alike, no passive bend", {"leg_stride_spread": 0.0,
                                                            "passive_bend": 0.0})):
            turns = [experiments.gait_run("walk", cycles=5, seed=seed, params=dict(
                p, **over))[0]["heading_change_per_cycle_deg"] for seed in seeds]
            print("%-6s walk, %s: heading change per cycle (deg): %s" % (
                prof, what, ", ".join("%+.2f" % t for t in turns)))
        for heading in (0.0, 15.0, -15.0):
            runs = []
            for seed in seeds:
                r = closed_loop.run("line", tracker="corridor", seed=seed,
                                    start_heading_deg=heading, params=p)
                runs.append("%.3f / %.3f%s" % (r["distance_m"]["mean"], r["distance_m"]["max"],
                                               "" if r["reached_end"] else " (missed end)"))
            print("%-6s line d1, corridor, start %+3.0f deg (mean / peak m): %s" % (
                prof, heading, ", ".join(runs)))


if __name__ == "__main__":
    main()
