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
while it holds 33 kPa (tests/test_redteam.py's seed 0), by sensor noise.
"""
import argparse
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--profiles", default="fit,first")
    ap.add_argument("--default-check", action="store_true",
                    help="what stands between the fitted pneumatics and the default")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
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
