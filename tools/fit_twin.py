"""Identify the twin's missing physics (sim2d/params.py PRIORS) from part of the paper's
figures, by staged `sorx sweep`s, one or two parameters at a time.

Fitted on: the step response (Table IV's p), the line d1 with the paper's corridor
tracker, the walking speed (24.5 mm/s) and the turn per cycle (10 deg). Everything
else in Table IV (h1, phi, d2, d3, h2) is left to predict: `sorx reproduce --profile
fit` prints it. Each stage is one sweep in OUT/STAGE (a rerun resumes it, and a stage
already chosen is not rerun: OUT/fit.json records each stage's choice).

    python tools/fit_twin.py OUT [--jobs 2] [--engine local|ray] [--seeds 3]
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

PAPER = {"step": (-0.737, 11.198), "d1": (0.029, 0.019)}
SPEED_MM_S = 24.5
TURN_DEG = 10.0
START = {"stride_gain": 4.05, "leg_lateral_stiffness_n_m": 42.0}


def _toml_value(v):
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return '"%s"' % v
    return repr(v)


def sweep(out, name, top, twin, jobs, engine):
    """Run (or resume) one `sorx sweep`; its rows."""
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    spec = os.path.join(d, "spec.toml")
    with open(spec, "w") as f:
        for k, v in top.items():
            f.write("%s = %s\n" % (k, _toml_value(v)))
        f.write("[twin]\n")
        for k, v in twin.items():
            f.write("%s = %s\n" % (k, _toml_value(v)))
    cmd = [sys.executable, "-m", "sorx.desktop.cli", "sweep", spec, "--out", d,
           "--jobs", str(jobs), "--engine", engine]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(d, "results.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    bad = [r for r in rows if r["error"]]
    if bad:
        raise SystemExit("%s: %d failed runs, e.g. %s" % (name, len(bad), bad[0]["error"]))
    return rows


def pooled(rows, mean_key, std_key, weight_key=None):
    """Every sample of every run pooled (as the paper and sorx reproduce pool them)."""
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
    walk = [float(r["speed_mm_s"]) for r in sel if r["experiment"] == "walk"]
    left = [float(r["heading_change_per_cycle_deg"]) for r in sel if r["experiment"] == "left"]
    return sum(walk) / len(walk), sum(left) / len(left)


def gait_miss(speed, turn):
    return (math.log(speed / SPEED_MM_S) / math.log(1.05)) ** 2 + (turn - TURN_DEG) ** 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--engine", choices=("local", "ray"), default="local")
    ap.add_argument("--seeds", type=int, default=3)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    state_path = os.path.join(a.out, "fit.json")
    state = json.load(open(state_path)) if os.path.exists(state_path) else {"chosen": {},
                                                                           "stages": []}
    chosen = state["chosen"]
    seeds = list(range(a.seeds))

    def done(stage):
        return stage in [s["stage"] for s in state["stages"]]

    def record(stage, names, best, table):
        from sorx.sim2d import params
        best = [int(v) if isinstance(params.DEFAULTS[n], int) else v
                for n, v in zip(names, best)]
        chosen.update(dict(zip(names, best)))
        state["stages"].append({"stage": stage, "names": names, "best": list(best),
                                "table": table})
        with open(state_path, "w") as f:
            json.dump(state, f, indent=1)
        print("%s: %s" % (stage, ", ".join("%s = %g" % nv for nv in zip(names, best))))

    def fixed(names):
        return {k: [v] for k, v in chosen.items() if k not in names}

    # A: the tubing and the valves, on the step response
    # valve delays beyond the valves' share of the calibration's lead_s (0.04 s of
    # 0.08: "the valves' and pumps' delay plus one tick", the rest a reading's age) would let the fill bound miss a chamber's last rise, and
    # a pump slower than 0.3 s to spin up fails its sensor check (1.5 kPa in 0.5 s) in
    # some seeds' gaits: the grids
    # stay inside what the shipped calibration states of the board
    grids = [("A_pump_valves", {"pump_spinup_s": [0.0, 0.1, 0.2, 0.3],
                                "valve_delay_s": [0.02, 0.025, 0.03]}),
             ("B_tube_pulsation", {"tube_drop_kpa": [0.0, 2.0, 4.0],
                                   "pump_ripple": [0.0, 0.2, 0.4]}),
             ("B2_sensor", {"sensor_noise_kpa": [0.2, 0.4, 0.6], "adc_bits": [10, 12]})]
    for stage, grid in grids:
        if done(stage):
            continue
        names = list(grid)
        twin = dict(fixed(names), **grid)
        rows = sweep(a.out, stage, {"experiment": "step_response", "seed": seeds}, twin,
                     a.jobs, a.engine)
        table = []
        for key, sel in sorted(points(rows, names).items()):
            st = pooled(sel, "step_error_kpa.mean", "step_error_kpa.std")
            table.append((key, st, miss(st, PAPER["step"])))
        best = min(table, key=lambda t: t[2])[0]
        record(stage, names, best, table)

    def calibrate(stage, grid=(0.7, 0.85, 1.0, 1.2, 1.4)):
        """Stride gain and lateral stiffness for 24.5 mm/s and 10 deg a cycle: speed is
        proportional to the gain; the turn is interpolated over a stiffness grid (the
        turn grows with the stroke too: a second, finer pass follows a large change)."""
        if done(stage):
            return
        g0 = chosen.get("stride_gain", START["stride_gain"])
        k0 = chosen.get("leg_lateral_stiffness_n_m", START["leg_lateral_stiffness_n_m"])
        ks = [round(k0 * f, 1) for f in grid]
        names = ["leg_lateral_stiffness_n_m"]
        twin = dict(fixed(names + ["stride_gain"]), stride_gain=[g0],
                    leg_lateral_stiffness_n_m=ks)
        rows = sweep(a.out, stage, {"experiment": ["walk", "left"], "seed": seeds}, twin,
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
               (round(g0 * SPEED_MM_S / speed, 3), round(k, 1)), table)

    calibrate("C_gait")

    # D: foot slip, passive bending and the robot's asymmetry, on the line's d1 (with the
    # gait calibrated again after it)
    tracks = [("E_asymmetry", {"side_stride_bias": [-0.02, -0.01, 0.0, 0.01, 0.02]}),
              ("G_slip_bend", {"friction": [0.6, 0.8, 1.0],
                               "passive_bend": [0.0, 0.2, 0.4]}),
              # the passive bend turns the walk: the asymmetry again, after it
              ("J_asymmetry", {"side_stride_bias": [0.0, 0.005, 0.01, 0.015, 0.02]})]
    for i, (stage, grid) in enumerate(tracks):
        if not done(stage):
            names = list(grid)
            twin = dict(fixed(names), **grid)
            rows = sweep(a.out, stage, {"experiment": ["track", "walk", "left"],
                                        "scenario": "line", "tracker": "corridor",
                                        "end_rule": "paper", "start_heading": [0.0, 15.0, -15.0],
                                        "seed": seeds}, twin, a.jobs, a.engine)
            table = []
            for key, sel in sorted(points(rows, names).items()):
                tr = [r for r in sel if r["experiment"] == "track"]
                g = [r for r in sel if r["experiment"] != "track" and
                     float(r["start_heading"]) == 0.0]
                st = pooled(tr, "distance_m.mean", "distance_m.std", "sim_time_s")
                speed, turn = gait_figures(g)
                # speed and turn are calibrated after this stage: only a little of
                # their miss counts here (the stroke and stiffness take up the rest)
                stalled = sum(r["reached_end"] != "True" for r in tr)
                table.append((key, st, speed, turn, stalled,
                              miss(st, PAPER["d1"]) + 0.05 * gait_miss(speed, turn) +
                              10.0 * stalled))
            best = min(table, key=lambda t: t[-1])[0]
            record(stage, names, best, table)
        if stage == "G_slip_bend":
            calibrate("H_gait")
            calibrate("I_gait_fine", (0.9, 1.0, 1.1, 1.2, 1.3))
        elif stage == "J_asymmetry":
            calibrate("K_gait_fine", (0.85, 0.925, 1.0, 1.075, 1.15))
        else:
            calibrate("%s_gait" % chr(ord(stage[0]) + 1))
    print(json.dumps(chosen, indent=1))


if __name__ == "__main__":
    main()
