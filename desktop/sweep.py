"""Sweeps of `sorx sim run` over a TOML spec, on this machine's cores or a Ray cluster.

A spec's top-level keys are `sim run`'s options (scenario or path, tracker, seed,
start_heading, corridor, end_rule, end_tolerance, max_time), an optional `robot`
file, an `experiment` (track, the default, or one of the paper's other tests:
step_response, position, walk, left, right), a twin `profile` (sim2d/params.py's
PROFILES) and a `[twin]` table of twin parameters (sim2d/params.py's names); each
value is a scalar or a list, and the runs are the Cartesian product, in the spec's
order.
Each run is identified by its parameters; results.csv gets one row per run as it
finishes, so a sweep that is stopped resumes where it was.
"""
import csv
import hashlib
import itertools
import json
import math
import os

RUN_KEYS = ("scenario", "path", "tracker", "seed", "start_heading", "corridor", "end_rule",
            "end_tolerance", "max_time", "robot", "experiment", "profile")
EXPERIMENTS = ("track", "step_response", "position", "walk", "left", "right")
# the paper's other tests' figures, columns of a sweep that names `experiment`
EXPERIMENT_FIELDS = ("step_error_kpa.mean", "step_error_kpa.std", "height_error_mm.mean",
                     "height_error_mm.std", "roll_error_rad.mean", "roll_error_rad.std",
                     "speed_mm_s", "heading_change_per_cycle_deg")
# the walk/left/right experiments' cycles (the first one settles, not measured)
GAIT_CYCLES = 4
RESULT_FIELDS = (
    "reached_end", "stop_reason", "sim_time_s", "wall_time_s", "speedup",
    "path_length_m", "progress_m",
    "distance_m.mean", "distance_m.std", "distance_m.rms", "distance_m.max", "distance_m.p95",
    "cross_track_m.mean_abs", "cross_track_m.std", "cross_track_m.rms",
    "cross_track_m.max_abs", "cross_track_m.p95_abs", "in_corridor_fraction",
    "final_cross_track_m", "final_distance_m", "gait_switches", "switches_per_m",
    "height_peak_error_mm.mean", "height_peak_error_mm.std")


class SpecError(ValueError):
    pass


def _toml(path):
    try:
        import tomllib
    except ImportError:             # Python 3.10
        import tomli as tomllib
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise SpecError("%s: %s" % (path, e.strerror))
    except tomllib.TOMLDecodeError as e:
        raise SpecError("%s is not valid TOML: %s" % (path, e))
    except RecursionError:
        raise SpecError("%s is not a sweep spec: its TOML nests too deep" % path)


def _values(name, v):
    vals = v if isinstance(v, list) else [v]
    if not vals:
        raise SpecError("%s: an empty list sweeps nothing" % name)
    for x in vals:
        if isinstance(x, (dict, list)):
            raise SpecError("%s: give a value or a list of values, not %r" % (name, x))
    return vals


def _check(name, x, base_dir):
    from sorx import scenarios, trackers
    from sorx.sim2d import params
    num = isinstance(x, (int, float)) and not isinstance(x, bool)
    if name == "scenario":
        if x not in scenarios.SCENARIOS:
            raise SpecError("scenario %r: one of %s" % (x, ", ".join(scenarios.SCENARIOS)))
    elif name in ("path", "robot"):
        p = x if os.path.isabs(str(x)) else os.path.join(base_dir, str(x))
        if not os.path.isfile(p):
            raise SpecError("%s %r: no such file" % (name, x))
    elif name == "experiment":
        if x not in EXPERIMENTS:
            raise SpecError("experiment %r: one of %s" % (x, ", ".join(EXPERIMENTS)))
    elif name == "profile":
        if x not in params.PROFILES:
            raise SpecError("profile %r: one of %s" % (x, ", ".join(sorted(params.PROFILES))))
    elif name == "tracker":
        if x not in trackers.TRACKERS:
            raise SpecError("tracker %r: one of %s" % (x, ", ".join(sorted(trackers.TRACKERS))))
    elif name == "seed":
        if not isinstance(x, int) or isinstance(x, bool):
            raise SpecError("seed %r: a whole number" % (x,))
    elif name == "end_rule":
        if x not in trackers.END_RULES:
            raise SpecError("end_rule %r: one of %s" % (x, ", ".join(trackers.END_RULES)))
    elif name == "start_heading":
        if not num or not abs(x) <= 90:
            raise SpecError("start_heading %r: a number of degrees within +/-90" % (x,))
    elif name in ("corridor", "end_tolerance", "max_time"):
        if not num or not (math.isfinite(x) and x > 0):
            raise SpecError("%s %r: a positive number" % (name, x))
    elif name.startswith("twin."):
        key = name[5:]
        default = params.DEFAULTS[key]
        if isinstance(default, tuple) or not num or not math.isfinite(x):
            raise SpecError("twin.%s %r: a finite number (default %r)" % (key, x, default))
        if key == "mocap_dropout" and not 0 <= x < 1:
            raise SpecError("twin.mocap_dropout %r: a probability in [0, 1)" % (x,))
        if key not in ("mocap_dropout", "passive_bend", "side_stride_bias") and x < 0:
            raise SpecError("twin.%s %r: must not be negative" % (key, x))


def load_spec(path):
    """(names, runs): the swept names in the spec's order, and one dict per run."""
    from sorx.sim2d import params
    spec = _toml(path)
    base = os.path.dirname(os.path.abspath(path))
    twin = spec.pop("twin", {})
    if not isinstance(twin, dict):
        raise SpecError("[twin] must be a table of twin parameters")
    unknown = [k for k in spec if k not in RUN_KEYS]
    if unknown:
        raise SpecError("unknown key %s (sim run's options: %s; twin parameters go in "
                        "[twin])" % (", ".join(unknown), ", ".join(RUN_KEYS)))
    bad = [k for k in twin if k not in params.DEFAULTS]
    if bad:
        raise SpecError("[twin]: unknown parameter %s (see sim2d/params.py)" % ", ".join(bad))
    experiments = _values("experiment", spec.get("experiment", "track"))
    if "scenario" in spec and "path" in spec or \
            "track" in experiments and ("scenario" in spec) == ("path" in spec):
        raise SpecError("give scenario or path (one of them)")
    axes = [(k, _values(k, v)) for k, v in spec.items()] + \
           [("twin." + k, _values("twin." + k, v)) for k, v in twin.items()]
    for name, vals in axes:
        for x in vals:
            _check(name, x, base)
    names = [n for n, _ in axes]
    runs = []
    for combo in itertools.product(*[v for _, v in axes]):
        run = dict(zip(names, combo))
        for k in ("path", "robot"):
            if k in run and not os.path.isabs(str(run[k])):
                run["_" + k] = os.path.join(base, str(run[k]))
        runs.append(run)
    return names, runs


def run_id(run):
    public = {k: v for k, v in run.items() if not k.startswith("_")}
    return hashlib.sha256(json.dumps(public, sort_keys=True).encode()).hexdigest()[:12]


def flatten(report):
    out = {}
    for k, v in report.items():
        if k.startswith("_"):
            continue
        if isinstance(v, dict):
            for kk, vv in v.items():
                out["%s.%s" % (k, kk)] = vv
        elif isinstance(v, list):
            out[k] = json.dumps(v)          # one cell (e.g. lowered_to_turn's stretches)
        else:
            out[k] = v
    return out


def _experiment(kind, run, twin, robot):
    """One of the paper's other tests -> its row's figures (EXPERIMENT_FIELDS)."""
    from sorx.sim2d import experiments
    seed = run.get("seed", 0)
    if kind == "step_response":
        r, _ = experiments.step_response(seed=seed, robot=robot, params=twin)
        out = {"step_error_kpa.mean": r["error_kpa"]["mean"],
               "step_error_kpa.std": r["error_kpa"]["std"]}
    elif kind == "position":
        r, _ = experiments.position_control(seed=seed, robot=robot, params=twin)
        out = {"height_error_mm.mean": r["height_error_mm"]["mean"],
               "height_error_mm.std": r["height_error_mm"]["std"],
               "roll_error_rad.mean": r["roll_error_rad"]["mean"],
               "roll_error_rad.std": r["roll_error_rad"]["std"]}
    else:                   # a gait, one cycle to settle, then GAIT_CYCLES measured
        from sorx.sim2d.twin import Twin
        tw = Twin(seed=seed, robot=robot, params=twin)
        experiments.gait_run(kind, 1, twin=tw)
        r, _ = experiments.gait_run(kind, GAIT_CYCLES, twin=tw)
        out = {"speed_mm_s": r["speed_mm_s"],
               "heading_change_per_cycle_deg": r["heading_change_per_cycle_deg"]}
    out["sim_time_s"] = r["sim_time_s"]
    out["wall_time_s"] = r["wall_time_s"]
    return out


def run_one(run):
    """One twin run -> a results row (an error is a row too, never an exception)."""
    import time
    from sorx import calibration, paths
    from sorx.sim2d import closed_loop
    from sorx.sim2d import params as _params
    from sorx import trackers
    from sorx.trackers import CORRIDOR_M
    row = {"run_id": run_id(run), "error": ""}
    row.update({k: v for k, v in run.items() if not k.startswith("_")})
    t0 = time.perf_counter()
    try:
        twin = _params.profile(run["profile"]) if "profile" in run else {}
        twin.update({k[5:]: v for k, v in run.items() if k.startswith("twin.")})
        path = paths.load_csv(run.get("_path", run.get("path"))) if "path" in run else None
        robot = calibration.load(run.get("_robot", run.get("robot"))) if "robot" in run \
            else None
        kind = run.get("experiment", "track")
        if kind != "track":
            flat = _experiment(kind, run, twin or None, robot)
            flat["speedup"] = round(flat["sim_time_s"] / max(flat["wall_time_s"], 1e-9), 1)
            row.update({k: flat.get(k, "") for k in RESULT_FIELDS + EXPERIMENT_FIELDS})
            return row
        opts = {}
        if "end_rule" in run:
            opts["end_rule"] = run["end_rule"]
        if "end_tolerance" in run:
            opts["end_tolerance_m"] = run["end_tolerance"]
        r = closed_loop.run(run.get("scenario"), path, run.get("tracker", trackers.DEFAULT),
                            run.get("seed", 0), run.get("start_heading", 0.0),
                            run.get("corridor", CORRIDOR_M), max_time_s=run.get("max_time"),
                            params=twin or None, tracker_options=opts or None, robot=robot)
        flat = flatten(r)
        flat["speedup"] = round(flat["sim_time_s"] / max(flat["wall_time_s"], 1e-9), 1)
        row.update({k: flat.get(k, "") for k in RESULT_FIELDS})
        if "experiment" in run:
            row.update({k: "" for k in EXPERIMENT_FIELDS})
    except Exception as e:             # a failed run is a row with its error
        row["error"] = "%s: %s" % (type(e).__name__, e)
        row["wall_time_s"] = round(time.perf_counter() - t0, 3)
    return row


def columns(names):
    extra = list(EXPERIMENT_FIELDS) if "experiment" in names else []
    return ["run_id"] + list(names) + ["error"] + list(RESULT_FIELDS) + extra


def done_ids(results_csv, names):
    if not os.path.exists(results_csv):
        return set()
    with open(results_csv, newline="") as f:
        r = csv.DictReader(f)
        if list(r.fieldnames or []) != columns(names):
            raise SpecError("%s holds another sweep's columns; give another --out"
                            % results_csv)
        return {row["run_id"] for row in r if not row["error"]}


def engine_local(todo, jobs):
    """Yields rows as runs finish, on a spawn-based process pool."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    if jobs == 1:
        for run in todo:
            yield run_one(run)
        return
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(jobs, mp_context=ctx) as ex:
        futures = [ex.submit(run_one, run) for run in todo]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise


def engine_ray(todo, jobs, address=None):
    """Yields rows as runs finish, on Ray (a local one started for the sweep when no
    address is given)."""
    try:
        import ray
    except ImportError:
        raise SpecError("--engine ray needs Ray: pip install 'sorx[cluster]'")
    started = False
    if not ray.is_initialized():
        kw = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kw["address"] = address
        else:
            kw["num_cpus"] = jobs
        ray.init(**kw)
        started = True
    try:
        remote = ray.remote(num_cpus=1)(run_one)
        pending = [remote.remote(run) for run in todo]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                yield ray.get(ref)
    finally:
        if started:
            ray.shutdown()


def summarize(rows, names, metrics=("distance_m.mean", "switches_per_m", "reached_end")):
    """Per swept name and value: the mean of each metric over the runs that did not fail
    (and of the paper's other tests' figures when the sweep names an experiment)."""
    if "experiment" in names:
        metrics = tuple(metrics) + ("step_error_kpa.mean", "step_error_kpa.std",
                                    "height_error_mm.std", "speed_mm_s",
                                    "heading_change_per_cycle_deg")
    lines = []
    for n in names:
        vals = []
        for r in rows:
            if r[n] not in vals:
                vals.append(r[n])
        if len(vals) < 2:
            continue
        lines.append("%s:" % n)
        for v in vals:
            sel = [r for r in rows if r[n] == v and not r["error"]]
            parts = []
            for m in metrics:
                xs = [_num(r[m]) for r in sel if _num(r[m]) is not None]
                parts.append("%s %s" % (m, "%.4g" % (sum(xs) / len(xs)) if xs else "-"))
            lines.append("  %-14s %s  (%d runs)" % (v, "  ".join(parts), len(sel)))
    failed = [r for r in rows if r["error"]]
    lines.append("%d runs, %d failed" % (len(rows), len(failed)))
    for r in failed:
        lines.append("  failed %s: %s" % (r["run_id"], r["error"]))
    return "\n".join(lines)


def _num(v):
    if v in ("", None):
        return None
    if isinstance(v, bool) or v in ("True", "False"):
        return 1.0 if v in (True, "True") else 0.0
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def read_rows(results_csv):
    with open(results_csv, newline="") as f:
        return list(csv.DictReader(f))


def plot(rows, names, out_dir, metrics=("distance_m.mean", "switches_per_m")):
    """One PNG per metric: the metric against each swept numeric name (mean and the
    runs), one line per tracker if the tracker is swept."""
    from matplotlib.figure import Figure
    numeric = [n for n in names if n not in ("scenario", "path", "tracker", "end_rule",
                                             "robot", "seed")
               and all(_num(r[n]) is not None for r in rows)
               and len({r[n] for r in rows}) > 1]
    written = []
    for m in metrics:
        if not numeric:
            break
        fig = Figure(figsize=(5 * len(numeric), 4))
        axes = fig.subplots(1, len(numeric), squeeze=False)[0]
        groups = sorted({(r.get("tracker", ""), r.get("scenario") or r.get("path", ""))
                         for r in rows})
        for ax, n in zip(axes, numeric):
            for g in groups:
                sel = [r for r in rows if (r.get("tracker", ""), r.get("scenario") or
                                           r.get("path", "")) == g and not r["error"]
                       and _num(r[m]) is not None]
                xs = sorted({_num(r[n]) for r in sel})
                ys = [sum(_num(r[m]) for r in sel if _num(r[n]) == x) /
                      max(1, sum(1 for r in sel if _num(r[n]) == x)) for x in xs]
                ax.plot(xs, ys, "o-", ms=3, label=" / ".join(str(p) for p in g if p))
            ax.set_xlabel(n)
            ax.set_ylabel(m)
            ax.grid(True, alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
        fig.tight_layout()
        p = os.path.join(out_dir, "%s.png" % m.replace(".", "_"))
        fig.savefig(p, dpi=120)
        written.append(p)
    return written
