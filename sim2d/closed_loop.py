"""Closed-loop trajectory tracking on the twin: simulated mocap -> tracker (10 Hz)
-> gait commands to the core, as the companion computer does with the real robot."""
import math
import time

from sorx import scenarios, trackers
from sorx.pressure_control import MODE_NAMES

from .twin import Twin

LOG_FIELDS = (["t_s", "x_m", "y_m", "z_m", "yaw_rad", "progress_m", "proj_x_m", "proj_y_m",
               "cross_track_m", "path_heading_rad", "desired_z_m", "decision", "reason",
               "core_gait", "height_mm"] +
              ["ch%d_%s" % (c, k) for c in range(1, 9) for k in ("mode", "desired_kpa")])


def resolve(scenario=None, path=None):
    if (scenario is None) == (path is None):
        raise ValueError("give a scenario name or a path, not both or neither")
    if path is not None:
        return path
    try:
        return scenarios.SCENARIOS[scenario]()
    except KeyError:
        raise ValueError("unknown scenario %r; one of %s" % (scenario, ", ".join(scenarios.SCENARIOS)))


def run(scenario=None, path=None, tracker="corridor", seed=0, start_heading_deg=0.0,
        corridor_m=0.05, log=None, max_time_s=None, params=None, progress=None,
        tracker_options=None, cal=None):
    """Track a path on the twin. `log(row)` gets one dict per decision (LOG_FIELDS)."""
    path = resolve(scenario, path)
    trk = trackers.make(tracker, path, corridor_m=corridor_m, **(tracker_options or {}))
    tw = Twin(seed=seed, cal=cal, params=params,
              start=scenarios.start_pose(path, start_heading_deg))
    if max_time_s is None:   # slow turning the whole way, and then some
        max_time_s = 60.0 + 3.0 * path.length / 0.0095
    every = max(1, int(round(trk.decision_period_s * 1e6 / tw.tick_us)))
    t0 = time.perf_counter()
    rec = {"e": [], "switches": 0, "z": [], "xy": []}
    state = {"gait": None, "height": None, "reason": "max_time", "last_progress": 0.0}

    def each(twin, frames):
        for f in frames:
            trk.on_pose(f.t_s, f.x_m, f.y_m, f.yaw_rad)
            rec["z"].append((f.t_s, f.z_m))
        if twin.ticks % every:
            return True
        d = trk.decide(twin.t_s)
        _apply(twin, d, state, rec)
        if log is not None:
            log(_row(twin, d))
        if progress is not None and d.projection is not None:
            progress(d.projection.progress - state["last_progress"])
            state["last_progress"] = d.projection.progress
        if d.reason == "end_reached":
            state["reason"] = "end_reached"
            return False
        return True

    finished = not tw.run(max_time_s, each)
    wall = time.perf_counter() - t0
    return _report(path, trk, tw, rec, state, finished, wall, seed, start_heading_deg,
                   scenario or path.name, corridor_m)


def _apply(tw, d, state, rec):
    if d.projection is not None and d.gait != trackers.STOP:
        rec["e"].append((d.t_s, d.projection.cross_track, d.projection.s, d.projection.z))
    if d.gait != state["gait"] and state["gait"] in ("walk", "left", "right") \
            and d.gait in ("walk", "left", "right"):
        rec["switches"] += 1
    if d.pose is not None:
        rec["xy"].append((d.t_s, d.pose[1], d.pose[2], d.gait))
    height = None if d.height_mm is None else round(d.height_mm, 1)
    if d.gait != state["gait"] or (height != state["height"] and d.gait != trackers.STOP):
        r = tw.core.set_gait(trackers.GAIT_OF[d.gait], height)
        if r != 0:
            raise RuntimeError("the core refused %s at %s mm (reason %d)" % (d.gait, height, r))
        state["gait"], state["height"] = d.gait, height


def _row(tw, d):
    p = d.projection
    t, x, y, yaw = d.pose if d.pose else (d.t_s, float("nan"), float("nan"), float("nan"))
    ctrl = tw.core.ctrl
    row = {"t_s": round(d.t_s, 3), "x_m": x, "y_m": y, "z_m": tw.true_pose()[2], "yaw_rad": yaw,
           "progress_m": p.progress if p else "", "proj_x_m": p.x if p else "",
           "proj_y_m": p.y if p else "", "cross_track_m": p.cross_track if p else "",
           "path_heading_rad": p.heading if p else "", "desired_z_m": p.z if p else "",
           "decision": d.gait, "reason": d.reason, "core_gait": tw.core.gait_name(),
           "height_mm": "" if d.height_mm is None else round(d.height_mm, 2)}
    for i in range(8):
        row["ch%d_mode" % (i + 1)] = MODE_NAMES[ctrl.mode[i]]
        row["ch%d_desired_kpa" % (i + 1)] = ctrl.desired_pa[i] / 1000.0
    return row


def _stats(xs):
    n = len(xs)
    if not n:
        return {"mean": None, "std": None}
    m = sum(xs) / n
    return {"mean": m, "std": math.sqrt(sum((x - m) ** 2 for x in xs) / n)}


def height_peaks(z_samples, e_samples, phase_s, t_start_s=None):
    """Local maxima of the measured height, one per half phase, against the desired
    height where the robot was then: (t, measured_m, desired_m) each."""
    if not z_samples or not e_samples:
        return []
    half = phase_s / 2
    t0 = z_samples[0][0] if t_start_s is None else t_start_s
    windows = {}
    for t, z in z_samples:
        k = int((t - t0) // half)
        if k >= 1 and (k not in windows or z > windows[k][1]):
            windows[k] = (t, z)
    out = []
    j = 0
    for k in sorted(windows)[:-1]:             # the last window may be cut short
        t, z = windows[k]
        while j + 1 < len(e_samples) and e_samples[j + 1][0] <= t:
            j += 1
        out.append((t, z, e_samples[j][3]))
    return out


def _report(path, trk, tw, rec, state, finished, wall, seed, start_heading_deg, name, corridor):
    e = [abs(v[1]) for v in rec["e"]]
    n = len(e)
    srt = sorted(e)
    progress = trk.projector.progress
    cross = {"mean_abs": None, "std": None, "rms": None, "max_abs": None, "p95_abs": None}
    if n:
        st = _stats(e)
        cross = {"mean_abs": st["mean"], "std": st["std"],
                 "rms": math.sqrt(sum(v * v for v in e) / n), "max_abs": srt[-1],
                 "p95_abs": srt[min(n - 1, int(math.ceil(0.95 * n)) - 1)]}
    report = {
        "scenario": name, "tracker": trk.name, "seed": seed,
        "start_heading_deg": start_heading_deg, "corridor_m": corridor,
        "reached_end": state["reason"] == "end_reached",
        "sim_time_s": round(tw.t_s, 3), "wall_time_s": round(wall, 3),
        "path_length_m": round(path.length, 4), "progress_m": round(progress, 4),
        "cross_track_m": {k: (None if v is None else round(v, 5)) for k, v in cross.items()},
        "in_corridor_fraction": round(sum(1 for v in e if v <= corridor) / n, 4) if n else None,
        "final_cross_track_m": round(rec["e"][-1][1], 5) if rec["e"] else None,
        "gait_switches": rec["switches"],
        "switches_per_m": round(rec["switches"] / max(progress, 1e-9), 3),
        "stop_reason": state["reason"],
    }
    if name == "varheight":
        peaks = height_peaks(rec["z"], rec["e"], tw.cal.phase_s)
        st = _stats([(z - d) * 1000.0 for _, z, d in peaks])
        report["height_peak_error_mm"] = {k: (None if v is None else round(v, 3))
                                          for k, v in st.items()}
        report["_peaks"] = peaks
    report["_trace"] = {"e": rec["e"], "xy": rec["xy"], "z": rec["z"][::10]}
    return report
