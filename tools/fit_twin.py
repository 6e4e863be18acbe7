"""Identify the twin's missing physics (sim2d/params.py PRIORS) from part of the paper's
figures, by `sorx sweep`s: coordinate descent, one parameter at a time over a grid of
its prior, every figure fitted on measured at every grid point.

Fitted on: the step response (Table IV's p), the line d1 with the paper's corridor
tracker (starts 0 and +/-15 deg), the walking speed (24.5 mm/s) and the turn per cycle
(10 deg). One cost holds them all (`cost`): each row's mean (sign included) and std
as squared log ratios to the paper's, the gait's misses in units of its goal (5 %,
1 deg), and a run that faults or stalls (the board's own safety checks, on the twin)
costs more than any figure. Everything else in Table IV (h1, phi, d2, d3, h2) is left
to predict: `sorx reproduce` prints it. Each stage is one sweep in OUT/STAGE (a rerun
resumes it, and a stage already chosen is not rerun: OUT/fit.json records each
stage's grid, figures and choice). The search starts from the `first` profile, sensing
on the board's schedule (sensor_board pico_ads1115, as the default twin does). Every
grid point is judged at the paper's speed and turn: its stride gain and lateral
stiffness are rescaled by its own gait figures and its gaits and line run at those
(OUT/STAGE/at_VALUE), so that no parameter is chosen for the turn it changes; the
last gait calibration walks FINAL_SEEDS seeds. Run it with --jobs 1 from a working
tree: a sweep's worker processes import the installed sorx, not the tree's.

    python tools/fit_twin.py OUT [--jobs 2] [--engine local|ray] [--seeds 2] [--passes 2]

    python tools/fit_twin.py OUT --legs --seeds 5

fits the legs' two mechanisms on the var-height run's peaks h2 (Table IV's mean and
std) and the line's d1 (the legs' lengths turn a walk) from the profile fit (the fitted
pneumatics, the default's but for its lift lag): a stance leg's lag lifting the body
(extension_lift_tau_s) and the legs' length spread (leg_length_spread_mm), jointly over
LEG_GRID (the lag sets h2's mean, the spread its std), each point at the paper's speed
and turn (gains rescaled by its own gait, its gaits run again at them); h1, phi, d2
and d3 stay predicted. Recorded in OUT/fit.json as the stage legs. Each seed is
a robot of its own legs: fit on as many as `sorx reproduce --trials 5` runs (on 2, the
choice fits those two robots: examples/fit_twin/fit_legs_2seeds.json).

    python tools/fit_twin.py OUT --refine NAME=V1,V2,... [--seeds 2]

judges one parameter over that grid from the profile fit (the fitted pneumatics) instead, as
a stage of the descent judges it (each point at the paper's speed and turn, on the
fitted rows alone), and records it in OUT/fit.json as the stage refine_NAME.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

PAPER = {"step": (-0.737, 11.198), "d1": (0.029, 0.019), "h2": (-1.474, 2.245)}
SPEED_MM_S = 24.5
TURN_DEG = 10.0
# the final gait calibration's seeds
FINAL_SEEDS = 5
# a run that faults or stalls costs this much (a figure's miss is ~1)
FAILED = 10.0
# each parameter's grid inside its prior (sim2d/params.py PRIORS), in search order:
# the pneumatics first (the step response), then the legs and feet (the line's d1)
GRIDS = (("tube_drop_kpa", [0.0, 1.0, 2.0, 3.0]),
         ("pump_spinup_s", [0.0, 0.1, 0.2]),
         ("valve_delay_s", [0.02, 0.03]),
         ("pump_ripple", [0.0, 0.2, 0.4]),
         ("sensor_noise_kpa", [0.2, 0.4]),
         ("friction", [0.65, 0.8, 1.0]),
         ("passive_bend", [0.0, 0.2, 0.3, 0.4, 0.5]),
         ("side_stride_bias", [-0.02, 0.0, 0.02]),
         ("extension_hysteresis_mm", [0.0, 1.0, 2.0]))
# the legs' joint grid (--legs), each inside its prior
LEG_GRID = (("extension_lift_tau_s", [0.4, 0.6, 0.8]),
            ("leg_length_spread_mm", [1.0, 2.0, 3.0]))


def _toml_value(v):
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return '"%s"' % v
    return repr(v)


def sweep(out, name, top, twin, jobs, engine, profile="first"):
    """Run (or resume) one `sorx sweep` from the named profile; its rows."""
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    spec = os.path.join(d, "spec.toml")
    with open(spec, "w") as f:
        # every parameter not named is the profile's (first's), whatever the default
        for k, v in dict(top, profile=profile).items():
            f.write("%s = %s\n" % (k, _toml_value(v)))
        f.write("[twin]\n")
        for k, v in twin.items():
            f.write("%s = %s\n" % (k, _toml_value(v)))
    cmd = tree_import.command("sweep", spec, "--out", d, "--jobs", str(jobs),
                              "--engine", engine)
    # a failed run is a row with its error (a fault the core refused a command on): it
    # is a cost here, not a stop
    subprocess.run(cmd, stdout=subprocess.DEVNULL)
    with open(os.path.join(d, "results.csv"), newline="") as f:
        return list(csv.DictReader(f))


def pooled(rows, mean_key, std_key, weight_key=None):
    """Every sample of every run pooled (as the paper and sorx reproduce pool them)."""
    rows = [r for r in rows if not r["error"]]
    if not rows:
        return 0.0, 0.0
    w = [float(r[weight_key]) if weight_key else 1.0 for r in rows]
    m = [float(r[mean_key]) for r in rows]
    s = [float(r[std_key]) for r in rows]
    W = sum(w)
    mean = sum(a * b for a, b in zip(w, m)) / W
    second = sum(a * (b * b + c * c) for a, b, c in zip(w, m, s)) / W
    return mean, math.sqrt(max(0.0, second - mean * mean))


def miss(twin, paper):
    """How far a (mean, std) is from the paper's, in squared log ratios; a mean of the
    other sign costs as a ratio of e^2."""
    (m, s), (pm, ps) = twin, paper
    if m * pm > 0:
        a = math.log(abs(m) / abs(pm))
    else:
        a = 2.0 + abs(m - pm) / abs(pm)
    return a * a + math.log(max(s, 1e-9) / ps) ** 2


def points(rows, names):
    """Rows grouped by their swept twin values."""
    out = {}
    for r in rows:
        out.setdefault(tuple(float(r["twin." + n]) for n in names), []).append(r)
    return out


def gait_figures(sel):
    walk = [float(r["speed_mm_s"]) for r in sel if r["experiment"] == "walk" and not r["error"]]
    left = [float(r["heading_change_per_cycle_deg"]) for r in sel
            if r["experiment"] == "left" and not r["error"]]
    return (sum(walk) / len(walk) if walk else 0.0), (sum(left) / len(left) if left else 0.0)


def gait_miss(speed, turn):
    return (math.log(max(speed, 1e-3) / SPEED_MM_S) / math.log(1.05)) ** 2 + \
        (turn - TURN_DEG) ** 2


def failed(sel):
    """Runs that errored (a fault the core refused a command on) or whose tracking
    stalled (a fault ended its gait)."""
    return sum(1 for r in sel if r["error"] or (r["experiment"] == "track" and
                                                r["reached_end"] != "True"))


def cost(sel):
    """The figures fitted on, from one grid point's runs, and their cost."""
    st = pooled([r for r in sel if r["experiment"] == "step_response"],
                "step_error_kpa.mean", "step_error_kpa.std")
    d1 = pooled([r for r in sel if r["experiment"] == "track"],
                "distance_m.mean", "distance_m.std", "sim_time_s")
    speed, turn = gait_figures(sel)
    bad = failed(sel)
    c = miss(st, PAPER["step"]) + miss(d1, PAPER["d1"]) + gait_miss(speed, turn) + \
        FAILED * bad
    return {"step": st, "d1": d1, "speed": speed, "turn": turn, "failed": bad, "cost": c}


def legs_cost(sel):
    """The legs' figures from one grid point's runs: h2 (each var-height run's peaks
    pooled), the line's d1 (the legs' lengths turn a walk: the paper's robot walked
    straight for 1.2 m) and the gait at its rescaled gains, and their cost."""
    h2 = pooled([r for r in sel if r["experiment"] == "track" and
                 r["scenario"] == "varheight"],
                "height_peak_error_mm.mean", "height_peak_error_mm.std")
    d1 = pooled([r for r in sel if r["experiment"] == "track" and r["scenario"] == "line"],
                "distance_m.mean", "distance_m.std", "sim_time_s")
    speed, turn = gait_figures(sel)
    bad = failed(sel)
    return {"h2": h2, "d1": d1, "speed": speed, "turn": turn, "failed": bad,
            "cost": miss(h2, PAPER["h2"]) + miss(d1, PAPER["d1"]) + gait_miss(speed, turn)
            + FAILED * bad}


def fit_legs(a, state, state_path, seeds):
    """The stage legs (--legs): LEG_GRID jointly, from the profile fit, on h2."""
    from sorx.sim2d import params
    if "legs" in [s["stage"] for s in state["stages"]]:
        return
    names = [n for n, _ in LEG_GRID]
    base = params.make(profile_name="fit")
    fixed = {}                  # the sweeps run from the profile fit: every other value
    twin = {n: list(g) for n, g in LEG_GRID}
    rows = sweep(a.out, "legs/gait", {"experiment": ["walk", "left"], "seed": seeds}, twin,
                 a.jobs, a.engine, "fit")
    table = []
    for key, sel in sorted(points(rows, names).items()):
        if failed(sel):
            table.append((key, {"failed": failed(sel), "cost": FAILED * failed(sel)}))
            continue
        speed, turn = gait_figures(sel)
        g = round(base["stride_gain"] * SPEED_MM_S / max(speed, 1e-3), 3)
        k = round(base["leg_lateral_stiffness_n_m"] * max(turn, 1.0) / TURN_DEG, 1)
        tw = dict(fixed, **dict(zip(names, [[v] for v in key])))
        tw.update(stride_gain=[g], leg_lateral_stiffness_n_m=[k])
        at = "legs/at_%s" % "_".join("%g" % v for v in key)
        sel = sweep(a.out, at + "/gait", {"experiment": ["walk", "left"], "seed": seeds},
                    tw, a.jobs, a.engine, "fit") + \
            sweep(a.out, at + "/varheight", {"experiment": "track", "scenario": "varheight",
                                             "tracker": "corridor", "end_rule": "paper",
                                             "seed": seeds}, tw, a.jobs, a.engine, "fit") + \
            sweep(a.out, at + "/line", {"experiment": "track", "scenario": "line",
                                        "tracker": "corridor", "end_rule": "paper",
                                        "start_heading": [0.0, 15.0, -15.0], "seed": seeds},
                  tw, a.jobs, a.engine, "fit")
        c = dict(legs_cost(sel), stride_gain=g, leg_lateral_stiffness_n_m=k)
        table.append((key, c))
        print("  %s: h2 %+.3f +/- %.3f mm, d1 %.3f +/- %.3f m, %.2f mm/s, %.2f deg, cost "
              "%.3f" % (", ".join("%s %g" % nv for nv in zip(names, key)), c["h2"][0],
                        c["h2"][1], c["d1"][0], c["d1"][1], c["speed"], c["turn"],
                        c["cost"]), flush=True)
    best = min(table, key=lambda t: t[1]["cost"])
    chosen = dict(zip(names, best[0]))
    chosen.update(stride_gain=best[1]["stride_gain"],
                  leg_lateral_stiffness_n_m=best[1]["leg_lateral_stiffness_n_m"])
    state["stages"].append({"stage": "legs", "names": list(chosen),
                            "best": list(chosen.values()), "table": table})
    with open(state_path, "w") as f:
        json.dump(state, f, indent=1)
    print("legs: %s" % ", ".join("%s = %g" % nv for nv in chosen.items()), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--engine", choices=("local", "ray"), default="local")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--passes", type=int, default=1, help="coordinate-descent passes")
    ap.add_argument("--refine", metavar="NAME=V1,V2",
                    help="one parameter's grid, judged from the profile fit")
    ap.add_argument("--legs", action="store_true",
                    help="the legs' lift lag and length spread, fitted on h2")
    a = ap.parse_args()
    from sorx.sim2d import params
    if a.legs:
        os.makedirs(a.out, exist_ok=True)
        state_path = os.path.join(a.out, "fit.json")
        state = json.load(open(state_path)) if os.path.exists(state_path) else {
            "chosen": {}, "stages": []}
        fit_legs(a, state, state_path, list(range(a.seeds)))
        return
    grids, start = GRIDS, "first"
    if a.refine:
        name, _, vals = a.refine.partition("=")
        if name not in params.PRIORS or not vals:
            sys.exit("--refine takes NAME=V1,V2,... with NAME one of %s"
                     % ", ".join(sorted(params.PRIORS)))
        grids, start = ((name, [float(v) for v in vals.split(",")]),), "fit"
    os.makedirs(a.out, exist_ok=True)
    state_path = os.path.join(a.out, "fit.json")
    names = [n for n, _ in GRIDS + grids] + ["stride_gain", "leg_lateral_stiffness_n_m"]
    state = json.load(open(state_path)) if os.path.exists(state_path) else {
        "chosen": {k: params.PROFILES[start][k] for k in names
                   if k in params.PROFILES[start]}, "stages": []}
    chosen = state["chosen"]
    for n, _ in GRIDS + grids:
        chosen.setdefault(n, params.DEFAULTS[n])
    seeds = list(range(a.seeds))

    def done(stage):
        return stage in [s["stage"] for s in state["stages"]]

    def record(stage, names, best, table):
        best = [int(v) if isinstance(params.DEFAULTS[n], int) else v
                for n, v in zip(names, best)]
        chosen.update(dict(zip(names, best)))
        state["stages"].append({"stage": stage, "names": names, "best": list(best),
                                "table": table})
        with open(state_path, "w") as f:
            json.dump(state, f, indent=1)
        print("%s: %s" % (stage, ", ".join("%s = %g" % nv for nv in zip(names, best))),
              flush=True)

    def fixed(names):
        return {k: [v] for k, v in chosen.items() if k not in names}

    def fitted_runs(stage, twin, step=True):
        """Every figure fitted on, at every grid point: the step response and the
        gaits, and the line with the corridor tracker from 0 and +/-15 deg."""
        rows = sweep(a.out, stage + "/pneumatics_gait",
                     {"experiment": (["step_response"] if step else []) + ["walk", "left"],
                      "seed": seeds}, twin, a.jobs, a.engine)
        return rows + sweep(a.out, stage + "/line",
                            {"experiment": "track", "scenario": "line",
                             "tracker": "corridor", "end_rule": "paper",
                             "start_heading": [0.0, 15.0, -15.0], "seed": seeds},
                            twin, a.jobs, a.engine)

    def calibrate(stage, grid=(0.85, 0.925, 1.0, 1.075, 1.15), on=None):
        """Stride gain and lateral stiffness for 24.5 mm/s and 10 deg a cycle: speed is
        proportional to the gain; the turn is interpolated over a stiffness grid."""
        if done(stage):
            return
        on = on or seeds
        g0 = chosen["stride_gain"]
        k0 = chosen["leg_lateral_stiffness_n_m"]
        ks = sorted({round(k0 * f, 1) for f in grid})
        names = ["leg_lateral_stiffness_n_m"]
        twin = dict(fixed(names + ["stride_gain"]), stride_gain=[g0],
                    leg_lateral_stiffness_n_m=ks)
        rows = sweep(a.out, stage, {"experiment": ["walk", "left"], "seed": on}, twin,
                     a.jobs, a.engine)
        table = []
        for key, sel in sorted(points(rows, names).items()):
            table.append((key, gait_figures(sel)))
        speed = sum(t[1][0] for t in table) / len(table)
        turn = [(t[0][0], t[1][1]) for t in table]
        k = k0
        for (ka, ta), (kb, tb) in zip(turn, turn[1:]):
            if (ta - TURN_DEG) * (tb - TURN_DEG) <= 0 and ta != tb:
                k = ka + (TURN_DEG - ta) * (kb - ka) / (tb - ta)
                break
        else:
            k = min(turn, key=lambda t: abs(t[1] - TURN_DEG))[0]
        record(stage, ["stride_gain", "leg_lateral_stiffness_n_m"],
               (round(g0 * SPEED_MM_S / max(speed, 1e-3), 3), round(k, 1)), table)

    n = 0
    for p in range(1 if a.refine else a.passes):
        for name, grid in grids:
            n += 1
            stage = "refine_%s" % name if a.refine else "%02d_%s" % (n, name)
            if done(stage):
                continue
            lo, hi = params.PRIORS[name]
            values = sorted({float(v) for v in grid + [chosen[name]] if lo <= v <= hi})
            twin = dict(fixed([name]), **{name: values})
            # every parameter here moves the stride or the turn a little (a tube's drop
            # slows a fill, a leg's bend lengthens a stroke): each grid point is judged
            # walking 24.5 mm/s and turning 10 deg a cycle, its stride gain and lateral
            # stiffness rescaled by its own gait figures (the speed goes as the gain,
            # the turn about as 1 / stiffness) before its gaits and line are run
            rows = sweep(a.out, stage + "/pneumatics_gait",
                         {"experiment": ["step_response", "walk", "left"], "seed": seeds},
                         twin, a.jobs, a.engine)
            table = []
            gains = {}
            for key, sel in sorted(points(rows, [name]).items()):
                if failed(sel):             # it faults: no gait to rescale
                    table.append((key, cost(sel)))
                    continue
                speed, turn = gait_figures(sel)
                g = round(chosen["stride_gain"] * SPEED_MM_S / max(speed, 1e-3), 3)
                k = round(chosen["leg_lateral_stiffness_n_m"] * max(turn, 1.0) / TURN_DEG, 1)
                gains[key] = (g, k)
                tw = dict(fixed([name, "stride_gain", "leg_lateral_stiffness_n_m"]),
                          **{name: [key[0]], "stride_gain": [g],
                             "leg_lateral_stiffness_n_m": [k]})
                sel = [r for r in sel if r["experiment"] == "step_response"] + \
                    fitted_runs("%s/at_%g" % (stage, key[0]), tw, step=False)
                table.append((key, dict(cost(sel), stride_gain=g,
                                        leg_lateral_stiffness_n_m=k)))
            best = min(table, key=lambda t: t[1]["cost"])[0]
            if best in gains:
                record(stage, [name, "stride_gain", "leg_lateral_stiffness_n_m"],
                       list(best) + list(gains[best]), table)
            else:
                record(stage, [name], best, table)
        if a.refine:                # its points' gains are in its table
            break
        # the last one on as many seeds as `sorx reproduce --trials 5` walks (the
        # seeds' robots differ: a gain right on 3 of them can be 5 % off on 5)
        calibrate("%02d_gait_end" % n, on=None if p < a.passes - 1 else
                  list(range(max(a.seeds, FINAL_SEEDS))))
    print(json.dumps(chosen, indent=1))


if __name__ == "__main__":
    main()
