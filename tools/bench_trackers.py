"""Every tracker on the paper's paths and on paths it never saw (sim2d.path_shapes),
seeds 0-2 on the twin: the mean true distance from the centre to the path, switches
per metre, how many runs reached their end, and the final distance to the end.

    python tools/bench_trackers.py [--jobs 2] [--seeds 0,1,2] [--trackers corridor,horizon,pursuit]

--density: the cost against the path's point count instead: the same 3 m S-curve with
a waypoint every 20, 5 and 1 mm, each tracker, interleaved rounds, one process (the
best wall time of --rounds, as real-time factors, and the ratio to 20 mm).

    python tools/bench_trackers.py --density [--rounds 3] [--trackers horizon]

--goals: issue 24's goals: single corners of 30-150 deg and U-turns of r 0.15 / 0.3 m
against the turning bound at the calibration's radius of the side they turn to
(peak <= 1.3x; beside it the gait-aware bound, turning.gait_bound_m, and the
peak's ratio to that; each seed's peak over the bound; and the twin's own turning
circle by seed, twin_radius_m, the bound at it and each peak's ratio to that), smooth paths at 122/132/142 mm and a
spiral (mean <= 0.04 m), 30 deg corners at 140 mm (mean <= 0.05 m); and a robot
whose legs differ (extension +10 %, bending -15 %) with the shipped calibration,
with gait rates measured on it, and with a calibration fitted to it
(fitted_calibration: the extension test, model fit and gait rates, written to
--fit-dir and reused from there), on the square and a smooth path (goal names
square, smooth1).

    python tools/bench_trackers.py --goals [--seeds 0,1] [--jobs 2] [--goal-names corner90,uturn_r0.3,square]
        [--fit-dir DIR]

--drawn N: N drawn sharp corners (90-150 deg) and U-turns (r 0.15-0.3 m), either
way, at 122-142 mm, on robots whose legs' extension and bending are each off by up
to +-15 % (the controller keeps the shipped calibration), a twin seed 0-2 each.

    python tools/bench_trackers.py --drawn 8 --trackers horizon,horizon+corner

--strokes PCT: what a partial turning stroke does on the twin (sorx.gaits' stroke_pct;
the trackers' trim_left and trim_right): its turn and its way over a whole stroke's,
left and right, at each height (sim2d.experiments.gait_rates, seeds --seeds).

    python tools/bench_trackers.py --strokes 68 --seeds 0,1,2

--profile NAME: every run on that twin profile (sim2d/params.py's PROFILES; default:
the default twin, profile "fit_lift"); each table's header names the profile it was
measured on. The calibration fitted to the perturbed robot (--goals) is fitted on
the default twin whatever the profile.

    python tools/bench_trackers.py --goals --profile first --goal-names corner90

A tracker named "horizon+clock" is the horizon tracker planning on the board's gait
clock (clock_phase=True: each step a half phase as it falls, a turn bending only in
its own tripod's half); "horizon+corner" the horizon tracker with corner_search=True
(near sharp corners and U-turns, sorx.corner_plan's search over half phases). A name
may carry options after "@", for tuning: "horizon+corner@turn_way_lo=1.0", and
corner_options as "corner.NAME" ("horizon+corner@corner.turn_stretch=1.1"). Every
cell with a turning bound gives the bound at the
path's height (the shipped calibration's turning radius R there), the peak distance
and their ratio, and the ratio of the steered path's own peak (what the tracker
would reach following it exactly: the rest is the tracking).
"""
import argparse
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx import scenarios  # noqa: E402
from sorx.sim2d import closed_loop, params as P, path_shapes as S  # noqa: E402

# the twin profile every run is on (--profile; None: the default twin)
PROFILE = None


def _set_profile(name):
    """Every run of this process on twin profile `name` (None: the default twin);
    the pool's initializer, so the workers measure on the same twin."""
    global PROFILE
    if name is not None:
        P.profile(name)         # a one-line KeyError on an unknown name
    PROFILE = name


def twin_params():
    """The twin overrides of the profile runs are on (None: the default twin)."""
    return None if PROFILE is None else P.profile(PROFILE)


def profile_line():
    """Which twin the figures below are measured on."""
    return "twin profile: %s" % ("fit_lift (the default twin)"
                                 if PROFILE in (None, "fit_lift") else PROFILE)


def pool(n_jobs):
    """A process pool whose workers run on this process's twin profile."""
    return ProcessPoolExecutor(n_jobs, initializer=_set_profile, initargs=(PROFILE,))

# (family, path factory name, start heading deg); the paper's line pools 0 and +/-15
CASES = [("line", "line", 0.0), ("line", "line", 15.0), ("line", "line", -15.0),
         ("arc", "arc", 0.0), ("square", "square", 0.0), ("zigzag", "zigzag", 0.0),
         ("figure_eight", "figure_eight", 0.0), ("hairpin", "hairpin", 0.0),
         ("smooth", "smooth1", 0.0), ("smooth", "smooth2", 0.0), ("smooth", "smooth3", 0.0),
         ("height_steps", "height_steps", 0.0),
         # issue 24's: corners at the robot's limit, a tight U-turn, 140 mm, a spiral
         ("corner60", "corner60", 0.0), ("corner120", "corner120", 0.0),
         ("uturn_r0.2", "uturn_r0.2", 0.0), ("corners30_140", "corners30_140", 0.0),
         ("spiral", "spiral", 0.0)]

# the geometric bound of the peak distance (path_shapes.turning_bound_m): kind, corner
# angle or U-turn radius, height
BOUNDS = {"corner60": ("corner", 60.0, 0.132), "corner120": ("corner", 120.0, 0.132),
          "uturn_r0.2": ("uturn", 0.2, 0.132), "corners30_140": ("corner", 30.0, 0.140),
          "square": ("corner", 90.0, 0.132), "zigzag": ("corner", 90.0, 0.132)}


def split_trackers(text):
    """A --trackers list: names split on commas, an option after a name's "@" kept
    with it ("horizon,horizon+corner@corner.heading_m=0.3,corner.inside_m=0" is two
    trackers)."""
    out = []
    for part in text.split(","):
        if out and "@" in out[-1] and "=" in part and "@" not in part:
            out[-1] += "," + part
        else:
            out.append(part)
    return out


def tracker_and_options(name, opts=None):
    """The tracker's name and options for a bench tracker name ("horizon+clock")."""
    opts = dict(opts or {})
    if "@" in name:             # "horizon@turn_margin=1.0,horizon_cycles=8": for tuning
        name, extra = name.split("@", 1)
        for kv in extra.split(","):
            k, v = kv.split("=", 1)
            try:
                v = {"True": True, "False": False}[v] if v in ("True", "False") else (
                    int(v) if v.isdigit() else float(v))
            except ValueError:          # a word: "turn_widens=lookahead"
                pass
            if k.startswith("corner."):     # "corner.turn_stretch=1.1": corner_options
                opts.setdefault("corner_options", {})[k[7:]] = v
            elif k.startswith("lower."):    # "lower.max_radius_m=0.3": turn_heights'
                th = opts.get("turn_heights")
                opts["turn_heights"] = th = th if isinstance(th, dict) else {}
                th[k[6:]] = v
            else:
                opts[k] = v
    if name == "horizon+clock":
        name = "horizon"
        opts["clock_phase"] = True
    return name, (opts or None)


def make_path(name):
    if name in scenarios.SCENARIOS:
        return scenarios.SCENARIOS[name]()
    if name.startswith("smooth"):
        return S.random_smooth(int(name[6:]))
    if name.startswith("corner") and name[6:].isdigit():
        return S.corner(float(name[6:]))
    if name == "uturn_r0.2":
        return S.hairpin(leg_m=1.0, radius_m=0.2, name=name)
    if name == "corners30_140":       # 30 deg corners, alternating, at 140 mm
        return S.zigzag(leg_m=0.8, angle_deg=15.0, legs=4, z=0.140, name=name)
    return S.SHAPES[name]()


def bound_m(family):
    """The family's turning bound on the shipped calibration's rates, or None."""
    b = bound_and_radius(family)
    return None if b is None else b[0]


def bound_and_radius(family, cal=None):
    """(bound m, turning radius m) of the family at its height, on `cal`'s gait rates
    (default: the shipped calibration's), or None."""
    if family not in BOUNDS:
        return None
    from sorx import calibration, trackers
    kind, v, z = BOUNDS[family]
    model = trackers.model_for(cal or calibration.load()).at_height(z * 1000.0)
    return (S.turning_bound_m(model, kind, angle_deg=v, radius_m=v),
            S.turning_radius_m(model))


def one(job):
    family, name, heading, tracker, seed, opts = job
    path = make_path(name)
    t0 = time.perf_counter()
    name_, opts = tracker_and_options(tracker, opts if tracker.startswith("horizon") else None)
    r = closed_loop.run(path=path, tracker=name_, seed=seed, start_heading_deg=heading,
                        tracker_options=opts, params=twin_params())
    return {"family": family, "path": name, "heading": heading, "tracker": tracker,
            "seed": seed, "mean_m": r["distance_m"]["mean"], "progress_m": r["progress_m"],
            "max_m": r["distance_m"]["max"],
            "switches": r["gait_switches"], "reached": r["reached_end"],
            "final_m": r["final_distance_m"], "stop": r["stop_reason"],
            "wall_s": time.perf_counter() - t0, "sim_s": r["sim_time_s"]}


def table(rows, trackers):
    fams = []
    for f, _, _ in CASES:
        if f not in fams:
            fams.append(f)
    w = 40
    out = ["%-14s %-15s " % ("path", "bound m (R m)") + "".join("%-*s" % (w, t)
                                                           for t in trackers),
           "%-14s %-15s " % ("", "") + "".join(
               "%-*s" % (w, "mean / peak m (x bound) / sw/m / ends") for _ in trackers)]
    for f in fams:
        if not any(r["family"] == f for r in rows):
            continue
        br = bound_and_radius(f)
        b = None if br is None else br[0]
        line = "%-14s %-15s " % (f, "-" if b is None else "%.3f (%.3f)" % br)
        for t in trackers:
            rs = [r for r in rows if r["family"] == f and r["tracker"] == t]
            if not rs:
                line += "%-*s" % (w, "-")
                continue
            n = sum(1 for r in rs if r["mean_m"] is not None)
            mean = sum(r["mean_m"] for r in rs if r["mean_m"] is not None) / max(n, 1)
            peak = max(r["max_m"] or 0.0 for r in rs)
            prog = sum(r["progress_m"] for r in rs)
            sw = sum(r["switches"] for r in rs) / max(prog, 1e-9)
            ends = sum(1 for r in rs if r["reached"])
            ratio = "" if not b else " (%.1fx)" % (peak / b)
            line += "%-*s" % (w, "%.4f / %.3f%s / %.2f / %d/%d" % (mean, peak, ratio, sw,
                                                                  ends, len(rs)))
        out.append(line)
    return "\n".join(out)


# a corner's legs: long enough to set up the sharpest (at 150 deg the least-peak arc
# leaves the legs 0.9 m from the vertex at 132 mm)
CORNER_LEG_M = 1.5

# --goals: issue 24's point 8 on generated paths and a perturbed robot
# (name, path factory, goal kind, goal): "bound" = peak <= goal x the turning bound,
# "mean" = mean distance <= goal m
GOALS = [("corner%d" % a, (lambda a=a: S.corner(float(a), leg_m=CORNER_LEG_M)), "bound", 1.3)
         for a in (30, 60, 90, 120, 150)] + [
    ("uturn_r0.15", lambda: S.hairpin(leg_m=1.0, radius_m=0.15, name="uturn_r0.15"),
     "bound", 1.3),
    ("uturn_r0.3", lambda: S.hairpin(leg_m=1.0, radius_m=0.3, name="uturn_r0.3"),
     "bound", 1.3)] + [
    ("smooth_%d" % h, (lambda h=h: S.random_smooth(4, z=h / 1000.0, name="smooth_%d" % h)),
     "mean", 0.04) for h in (122, 132, 142)] + [
    ("corners30_140", lambda: make_path("corners30_140"), "mean", 0.05),
    ("spiral", lambda: S.spiral(), "mean", 0.04)]
# a robot that differs from the shipped calibration: extension +10 %, bending -15 %
PERTURBED = {"models": {"one_w": {"coeffs": [0.0187, 0.5412, 59.181], "unit": "mm",
                                  "range_kpa": [-20, 36]},
                        "two_w": {"coeffs": [0.011, 0.3399, 62.503], "unit": "mm",
                                  "range_kpa": [-20, 36]},
                        "theta": {"coeffs": [0.0085, 0.0153], "unit": "rad",
                                  "range_kpa": [-20, 50]}}}


def _goal_bound(name, path, cal=None):
    """(bound m, turning radius m at the path's height) on `cal`'s gait rates (default:
    the shipped calibration's); the bound is None on a path without one. The radius
    is the one of the side the path turns to (turning.turning_radius_m: a left
    turn's forward distance over its turn): the goals' corners and U-turns turn
    left; the square's and the 30 deg corners' sides alternate (both sides' mean)."""
    from sorx import calibration, trackers, turning
    z = path.at(0.0)[3] * 1000.0
    model = trackers.model_for(cal or calibration.load()).at_height(z)
    r_turn = S.turning_radius_m(model)
    if name.startswith("corner") and name[6:].isdigit():
        r_turn = turning.turning_radius_m(model, z, 1)
        return turning.corner_bound_m(r_turn, math.radians(float(name[6:]))), r_turn
    if name.startswith("uturn_r"):
        r_turn = turning.turning_radius_m(model, z, 1)
        return turning.uturn_bound_m(r_turn, float(name[7:])), r_turn
    if name in ("corners30_140", "square"):
        return S.turning_bound_m(model, "corner", angle_deg=30.0 if name != "square"
                                 else 90.0), r_turn
    return None, r_turn


def twin_radius_m(height_mm, side, seed, cycles=9, robot=None):
    """The twin's own turning circle: the radius of the circle fitted (least squares)
    through the body centre at the start of each of `cycles` + 1 clock phases of a
    turn (after one to settle) at this height, seed and side: what the robot does,
    beside what its calibration says (turning.turning_radius_m)."""
    from sorx import gaits
    from sorx.sim2d.twin import Twin
    tw = Twin(seed=seed, robot=robot, params=twin_params())
    tw.core.set_gait(gaits.gait_id("left" if side > 0 else "right"), height_mm)
    tw.run(tw.cal.phase_s)
    pts = []
    for _ in range(cycles + 1):
        pts.append(tw.body.pose()[:2])
        tw.run(tw.cal.phase_s)
    return _circle_radius(pts)


def _circle_radius(pts):
    """The radius of the least-squares circle through the points (Kasa's fit)."""
    n = len(pts)
    mx, my = sum(p[0] for p in pts) / n, sum(p[1] for p in pts) / n
    u = [(p[0] - mx, p[1] - my) for p in pts]
    suu, svv = sum(a * a for a, _ in u), sum(b * b for _, b in u)
    suv = sum(a * b for a, b in u)
    ru = sum(a ** 3 + a * b * b for a, b in u) / 2
    rv = sum(b ** 3 + b * a * a for a, b in u) / 2
    det = suu * svv - suv * suv
    uc, vc = (ru * svv - suv * rv) / det, (suu * rv - suv * ru) / det
    return math.sqrt(uc * uc + vc * vc + (suu + svv) / n)


def _twin_bound(name, path, seed):
    """The goal's bound at the twin's own turning circle (twin_radius_m) for the
    seed, and that radius; None for a path without a bound."""
    if not (name.startswith("corner") and name[6:].isdigit() or name.startswith("uturn_r")):
        return None
    from sorx import turning
    r = twin_radius_m(path.at(0.0)[3] * 1000.0, 1, seed)
    if name.startswith("corner"):
        return turning.corner_bound_m(r, math.radians(float(name[6:]))), r
    return turning.uturn_bound_m(r, float(name[7:])), r


def fitted_calibration(out_dir, seed=0, heights_mm=(128, 130, 132, 134, 136, 138, 140, 142)):
    """The calibration a user fits to the PERTURBED robot, by the commands the docs
    give (robot-calibrate.md): `sorx sim extension-test --robot`, `sorx model fit`,
    `sorx --calibration FIT sim gait-rates --robot` (at heights the fitted robot
    walks at: below 128 mm it hardly moves), `sorx model fit --gait-rates`; its
    path (written under out_dir, reused when there)."""
    import json
    import subprocess
    from sorx import calibration
    final = os.path.join(out_dir, "fitted.json")
    if os.path.exists(final):
        return final
    robot = os.path.join(out_dir, "perturbed_robot.json")
    with open(robot, "w") as f:
        json.dump(calibration.load(overrides=PERTURBED).data, f)
    cli = [sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                        "tests", "tree_import.py"), "-m", "sorx.desktop.cli"]
    ext, first = os.path.join(out_dir, "ext.csv"), os.path.join(out_dir, "fitted0.json")
    rates = os.path.join(out_dir, "rates.json")
    for args in (["sim", "extension-test", "--seed", str(seed), "--robot", robot, "--out", ext],
                 ["model", "fit", ext, "--out", first],
                 ["--calibration", first, "sim", "gait-rates", "--robot", robot, "--seed",
                  str(seed), "--cycles", "3", "--heights",
                  ",".join(str(h) for h in heights_mm), "--out", rates],
                 ["model", "fit", ext, "--gait-rates", rates, "--out", final]):
        subprocess.run(cli + args, check=True, stdout=subprocess.DEVNULL)
    return final


def one_goal(job):
    name, tracker, seed, robot = job[:4]
    from sorx import calibration
    factories = dict((g[0], g[1]) for g in GOALS)
    path = factories[name]() if name in factories else make_path(name)
    cal = rob = None
    if robot != "shipped":
        import copy
        rob = calibration.load(overrides=PERTURBED)
        if robot == "perturbed+rates":
            from sorx.sim2d import experiments
            data = copy.deepcopy(calibration.load().data)
            data["gait_rates"] = experiments.gait_rates(cycles=2, robot=rob,
                                                        params=twin_params())
            cal = calibration.Calibration(data)
        elif robot == "perturbed+fitted":      # job[4]: fitted_calibration's file
            cal = calibration.load(job[4])
    name_, opts = tracker_and_options(tracker)
    made = []
    r = closed_loop.run(path=path, tracker=name_, seed=seed, cal=cal, robot=rob,
                        tracker_options=opts, made=made.append, params=twin_params())
    ref = getattr(made[0], "reference", path)
    bound, r_turn = _goal_bound(name, path)
    # the same on the rates the controller planned with (the fitted ones, if any)
    own_bound, own_r = _goal_bound(name, path, cal) if cal is not None else (bound, r_turn)
    return {"name": name, "tracker": tracker, "seed": seed, "robot": robot,
            "mean_m": r["distance_m"]["mean"], "max_m": r["distance_m"]["max"],
            "reached": r["reached_end"], "bound_m": bound, "radius_m": r_turn,
            "ref_peak_m": None if ref is made[0].path else _peak(ref, path),
            "own_bound_m": own_bound, "own_radius_m": own_r, "sim_s": r["sim_time_s"]}


def gait_bound(name, cell_m=0.006):
    """The goal path's gait-aware bound on the shipped calibration's gait model at the
    path's height (turning.gait_bound_m; to about cell_m)."""
    from sorx import calibration, trackers, turning
    path = dict((g[0], g[1]) for g in GOALS)[name]()
    return turning.gait_bound_m(path, trackers.model_for(calibration.load()), cell_m=cell_m)


def _peak(ref, path, n=1000):
    """The peak distance of the steered path (ref) from the path."""
    from sorx import paths
    return max(paths.nearest(path, *ref.at(ref.length * k / n)[:2])[0] for k in range(n + 1))


ROBOTS = ("shipped", "perturbed", "perturbed+rates", "perturbed+fitted")


def _twin_bound_job(a):
    name, seed = a
    return _twin_bound(name, dict((g[0], g[1]) for g in GOALS)[name](), seed)


def goals(trackers, seeds, n_jobs, names=None, fit_dir=None):
    goal_list = [g for g in GOALS if names is None or g[0] in names]
    robots = [n for n in ("square", "smooth1") if names is None or n in names]
    jobs = [(g[0], t, s, "shipped") for g in goal_list for t in trackers for s in seeds]
    fitted = None
    if robots:
        import tempfile
        fitted = fitted_calibration(fit_dir or tempfile.mkdtemp(prefix="sorx-fit-"))
    jobs += [(n, t, s, rb, fitted) for n in robots for t in trackers for s in seeds
             for rb in ROBOTS]
    bounded = [g[0] for g in goal_list if g[2] == "bound"]
    with pool(n_jobs) as ex:
        gait_bounds = ex.map(gait_bound, bounded)
        twin = ex.map(_twin_bound_job, [(n, s) for n in bounded for s in seeds])
        rows = list(ex.map(one_goal, jobs))
        gait_bounds = dict(zip(bounded, gait_bounds))
        twin = dict(zip([(n, s) for n in bounded for s in seeds], twin))
    print(profile_line())
    print("gait bound: the least peak of a robot that moves only as the gait model's half "
          "phases do (turning.gait_bound_m); each peak's ratio to it after the '/'")
    print("%-14s %-12s %15s  %s" % ("path", "goal", "bound m (R m)", "  ".join(
        "%-30s" % t for t in trackers)))
    for name, _, kind, goal in goal_list:
        line = "%-14s %-12s " % (name, ("peak<=%.1fxB" % goal) if kind == "bound"
                                 else "mean<=%.2f" % goal)
        b = None
        cells = []
        for t in trackers:
            rs = [r for r in rows if r["name"] == name and r["tracker"] == t and
                  r["robot"] == "shipped"]
            b, r_turn = rs[0]["bound_m"], rs[0]["radius_m"]
            mean = sum(r["mean_m"] or 0 for r in rs) / len(rs)
            peak = max(r["max_m"] or 0 for r in rs)
            ends = sum(1 for r in rs if r["reached"])
            if kind == "bound":
                met = peak <= goal * b
                own = rs[0]["ref_peak_m"]
                gb = gait_bounds[name]
                cells.append("%-30s" % ("peak %.3f (%.2fx / %.2fx; steered %s) %d/%d %s" % (
                    peak, peak / b, peak / gb, "-" if own is None else "%.2fx" % (own / b),
                    ends, len(rs), "met" if met and ends == len(rs) else "NOT")))
            else:
                met = mean <= goal
                cells.append("%-30s" % ("mean %.3f %d/%d %s" % (
                    mean, ends, len(rs), "met" if met and ends == len(rs) else "NOT")))
        line += "%15s  " % ("- (%.3f)" % r_turn if b is None else
                            "%.3f (%.3f)" % (b, r_turn)) + "  ".join(cells)
        if kind == "bound":
            line += "  gait bound %.3f (%.2fx)" % (gait_bounds[name], gait_bounds[name] / b)
            line += "; the twin's own R by seed %s, bound %s" % (
                "/".join("%.3f" % twin[(name, sd)][1] for sd in seeds),
                "/".join("%.3f" % twin[(name, sd)][0] for sd in seeds))
            for t in trackers:
                rs = dict((r["seed"], r["max_m"] or 0.0) for r in rows if r["name"] == name
                          and r["tracker"] == t and r["robot"] == "shipped")
                line += "; %s peak / bound by seed %s" % (t, "/".join(
                    "%.2fx" % (rs[sd] / b) for sd in seeds))
                line += "; %s peak / own bound %s" % (t, "/".join(
                    "%.2fx" % (rs[sd] / twin[(name, sd)][0]) if twin[(name, sd)][0] > 0
                    else "-" for sd in seeds))
        print(line)
    if not robots:
        return
    print("a robot with extension +10 %%, bending -15 %% (mean / peak distance m, ends; "
          "'perturbed+rates' is planned with gait rates measured on it, 'perturbed+fitted' "
          "with a calibration fitted to it (fitted_calibration: %s), each with its own "
          "turning radius and bound in brackets; the goal: within 1.2x of the shipped "
          "robot's; the fit on the default twin, the runs on %s):" % (
              fitted, PROFILE or "fit_lift"))
    for n in robots:
        for t in trackers:
            out = []
            ref = None
            for rb in ROBOTS:
                rs = [r for r in rows if r["name"] == n and r["tracker"] == t and
                      r["robot"] == rb]
                mean = sum(r["mean_m"] or 0 for r in rs) / len(rs)
                peak = max(r["max_m"] or 0 for r in rs)
                ends = sum(r["reached"] for r in rs)
                cell = "%s %.3f / %.3f %d/%d" % (rb, mean, peak, ends, len(rs))
                if rb == "shipped":
                    ref = (mean, peak)
                elif rb in ("perturbed+rates", "perturbed+fitted"):
                    own = rs[0]
                    cell += " (R %.3f%s) %.2fx / %.2fx of shipped%s" % (
                        own["own_radius_m"], "" if own["own_bound_m"] is None else
                        ", bound %.3f" % own["own_bound_m"], mean / ref[0], peak / ref[1],
                        " met" if mean <= 1.2 * ref[0] and peak <= 1.2 * ref[1] and
                        ends == len(rs) else " NOT")
                out.append(cell)
            print("  %-8s %-8s %s" % (n, t, "; ".join(out)))


def drawn_case(i):
    """Case i of --drawn: a corner of 90-150 deg or a U-turn of r 0.15-0.3 m, either
    way, at 122-142 mm, on a robot whose legs' extension and bending are each
    perturbed by up to +-15 %, a twin seed 0-2 (all drawn from i)."""
    import random
    rng = random.Random(1000 + i)
    kind = rng.choice(["corner", "uturn"])
    side = rng.choice([-1, 1])
    z = round(rng.uniform(0.122, 0.142), 4)
    f_ext, f_bend = rng.uniform(0.85, 1.15), rng.uniform(0.85, 1.15)
    if kind == "corner":
        v = rng.uniform(90.0, 150.0)
        path = S.corner(side * v, leg_m=CORNER_LEG_M, z=z, name="corner%.0f" % v)
    else:
        v = rng.uniform(0.15, 0.3)
        path = S.hairpin(leg_m=1.0, radius_m=v, z=z, name="uturn_r%.2f" % v)
        if side < 0:        # the same to the right
            from sorx import paths
            path = paths.Path([paths.Line(0, 0, 0, 1.0, z, z),
                               paths.Arc(v, 1.0, v, math.pi, -math.pi, z, z),
                               paths.Line(2 * v, 1.0, 2 * v, 0.0, z, z)], path.name)
    return kind, v, side, z, f_ext, f_bend, rng.randint(0, 2), path


def one_drawn(job):
    i, tracker = job
    import copy
    from sorx import calibration, trackers as T
    kind, v, side, z, f_ext, f_bend, seed, path = drawn_case(i)
    models = copy.deepcopy(calibration.load().data["models"])
    for k in ("one_w", "two_w"):
        models[k]["coeffs"] = [c * f_ext for c in models[k]["coeffs"]]
    models["theta"]["coeffs"][0] *= f_bend
    rob = calibration.load(overrides={"models": models})
    name_, opts = tracker_and_options(tracker)
    r = closed_loop.run(path=path, tracker=name_, seed=seed, robot=rob, tracker_options=opts,
                        params=twin_params())
    from sorx import turn_heights
    model = T.model_for(calibration.load())
    # the height the trackers turn at: the path's, or where the robot hardly turns
    # there, the one they lower the body to (sorx.turn_heights)
    wins = turn_heights.windows(path, model)
    h_mm = min(w[2] for w in wins) if wins else z * 1000.0
    b = S.turning_bound_m(model.at_height(h_mm), kind, angle_deg=v, radius_m=v)
    at = "" if not wins else " (turns at %.0f)" % h_mm
    return {"i": i, "tracker": tracker, "case": "%s %s %s, %.0f mm%s, ext %+.0f %%, bend "
            "%+.0f %%, seed %d" % (path.name, "left" if side > 0 else "right", kind,
                                   z * 1000, at, 100 * (f_ext - 1), 100 * (f_bend - 1), seed),
            "bound_m": b, "max_m": r["distance_m"]["max"], "mean_m": r["distance_m"]["mean"],
            "reached": r["reached_end"]}


def drawn(trackers, n, n_jobs):
    """--drawn N: N drawn cases (drawn_case), each tracker: the peak and its ratio to
    the turning bound of the shipped calibration at the height the trackers turn at
    (the path's, or the one sorx.turn_heights lowers the body to; the robot's own
    bound differs with its legs), the mean, the end."""
    jobs = [(i, t) for i in range(n) for t in trackers]
    with pool(n_jobs) as ex:
        rows = list(ex.map(one_drawn, jobs))
    print(profile_line())
    print("%-78s %s" % ("case", "  ".join("%-30s" % t for t in trackers)))
    worst = dict((t, 0.0) for t in trackers)
    for i in range(n):
        rs = [r for t in trackers for r in rows if r["i"] == i and r["tracker"] == t]
        cells = []
        for r in rs:
            # (no ratio where the bound is 0: a U-turn no tighter than R there)
            ratio = r["max_m"] / r["bound_m"] if r["bound_m"] > 0.005 else None
            if ratio is not None:
                worst[r["tracker"]] = max(worst[r["tracker"]], ratio)
            cells.append("%-30s" % ("peak %.3f (%s) mean %.3f %s" % (
                r["max_m"], "-" if ratio is None else "%.2fx" % ratio, r["mean_m"],
                "end" if r["reached"] else "NO END")))
        print("%-78s %s" % (rs[0]["case"], "  ".join(cells)))
    print("worst peak / bound: " + ", ".join("%s %.2fx" % (t, worst[t]) for t in trackers))
    print("ends reached: " + ", ".join("%s %d/%d" % (t, sum(
        1 for r in rows if r["tracker"] == t and r["reached"]), n) for t in trackers))


def density(trackers, rounds, steps_mm=(20, 5, 1)):
    best = {}
    for _ in range(rounds):
        for t in trackers:
            for mm in steps_mm:
                path = S.s_curve(step_m=mm / 1000.0)
                made = []
                t0 = time.process_time()      # CPU time: less at the mercy of the load
                r = closed_loop.run(path=path, tracker=t, seed=0, made=made.append,
                                    params=twin_params())
                cpu = time.process_time() - t0
                visits = path.index().visits + made[0].path.index().visits
                k = (t, mm)
                if k not in best or cpu < best[k][0]:
                    best[k] = (cpu, r["sim_time_s"], r["reached_end"], len(path.segments),
                               visits / (10 * r["sim_time_s"]))
    print(profile_line())
    print("%-9s %6s %9s %14s %9s %17s %5s" % ("tracker", "step", "segments",
                                              "real time/CPU", "vs 20 mm",
                                              "segments/decision", "end"))
    for t in trackers:
        w20 = best[(t, steps_mm[0])]
        for mm in steps_mm:
            cpu, sim, ok, n, vis = best[(t, mm)]
            print("%-9s %4d mm %9d %13.1fx %8.2fx %17.1f %5s" % (
                t, mm, n, sim / cpu, (cpu / sim) / (w20[0] / w20[1]), vis,
                "yes" if ok else "NO"))


def strokes(pct, seeds, heights_mm=(126.0, 128.0, 130.0, 132.0, 134.0)):
    """A partial turning stroke's turn and way over a whole one's, by height and
    side, on the twin (the mean over seeds)."""
    from sorx import trackers
    from sorx.sim2d import experiments
    rows = {}
    for stroke in (100, pct):
        for seed in seeds:
            r = experiments.gait_rates(heights_mm, cycles=3, seed=seed,
                                       params=twin_params(), stroke_pct=stroke)
            for i, h in enumerate(r["height_mm"]):
                acc = rows.setdefault((stroke, h), [0.0, 0.0, 0.0])
                acc[0] += r["left_deg_per_cycle"][i] / len(seeds)
                acc[1] += r["right_deg_per_cycle"][i] / len(seeds)
                acc[2] += r["turn_mm_per_cycle"][i] / len(seeds)
    print(profile_line())
    print("stroke %d %% over a whole stroke (seeds %s; the trackers' model at %d %%: "
          "sorx.trackers.TRIM_RATES)" % (pct, ",".join(map(str, seeds)),
                                        trackers.TRIM_STROKE_PCT))
    print("height mm  left deg (x)        right deg (x)       turn mm (x)")
    for h in heights_mm:
        f, p = rows[(100, h)], rows[(pct, h)]
        print("%9.1f  %5.2f / %5.2f (%.2f)  %5.2f / %5.2f (%.2f)  %5.1f / %5.1f (%.2f)" % (
            h, p[0], f[0], p[0] / f[0], p[1], f[1], p[1] / f[1], p[2], f[2], p[2] / f[2]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--density", action="store_true",
                    help="the cost against the point count (see the docstring)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--goals", action="store_true",
                    help="issue 24's goals on generated paths and a perturbed robot")
    ap.add_argument("--goal-names", default=None,
                    help="--goals: only these (e.g. corner90,uturn_r0.3,square)")
    ap.add_argument("--drawn", type=int, default=0,
                    help="N drawn corners and U-turns on robots with perturbed legs")
    ap.add_argument("--fit-dir", default=None,
                    help="--goals: where the calibration fitted to the perturbed robot is "
                         "written (and reused from; default: a new temporary directory)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--trackers", default="corridor,horizon,pursuit")
    ap.add_argument("--families", default=None, help="only these path families")
    ap.add_argument("--profile", default=None, metavar="NAME",
                    help="the twin profile every run is on (sim2d/params.py's PROFILES; "
                         "default: the default twin, fit_lift)")
    ap.add_argument("--opt", action="append", default=[],
                    help="NAME=VALUE: a horizon tracker option (for tuning)")
    ap.add_argument("--strokes", type=int, default=0, metavar="PCT",
                    help="a partial turning stroke's turn and way over a whole one's")
    a = ap.parse_args()
    if a.profile is not None and a.profile not in P.PROFILES:
        ap.error("unknown twin profile %r; one of %s" % (a.profile, ", ".join(sorted(P.PROFILES))))
    _set_profile(a.profile)
    if a.strokes:
        strokes(a.strokes, [int(s) for s in a.seeds.split(",")])
        return
    if a.density:
        density(split_trackers(a.trackers), a.rounds)
        return
    if a.drawn:
        drawn(split_trackers(a.trackers), a.drawn, a.jobs)
        return
    if a.goals:
        goals(split_trackers(a.trackers), [int(s) for s in a.seeds.split(",")], a.jobs,
              None if a.goal_names is None else a.goal_names.split(","), a.fit_dir)
        return
    opts = {k: float(v) for k, v in (o.split("=", 1) for o in a.opt)}
    cases = [c for c in CASES if a.families is None or c[0] in a.families.split(",")]
    seeds = [int(s) for s in a.seeds.split(",")]
    trackers = split_trackers(a.trackers)
    jobs = [(f, n, h, t, s, opts) for f, n, h in cases for t in trackers for s in seeds]
    t0 = time.perf_counter()
    with pool(a.jobs) as ex:
        rows = list(ex.map(one, jobs))
    print(profile_line())
    print(table(rows, trackers))
    missed = [r for r in rows if not r["reached"]]
    for r in missed:
        print("did not reach the end: %(tracker)s on %(path)s (heading %(heading)+g, seed "
              "%(seed)d): %(stop)s, %(final_m)s m from the end" % r)
    sim = sum(r["sim_s"] for r in rows)
    print("%d runs, %.0f s simulated in %.0f s" % (len(rows), sim, time.perf_counter() - t0))


if __name__ == "__main__":
    main()
