"""Closed-loop trajectory tracking on the twin: simulated mocap -> tracker (10 Hz)
-> gait commands to the core, as the companion computer does with the real robot."""
import math
import time

from sorx import paths, scenarios, trackers, tracking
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


def run(scenario=None, path=None, tracker=trackers.DEFAULT, seed=0, start_heading_deg=0.0,
        corridor_m=trackers.CORRIDOR_M, log=None, max_time_s=None, params=None, progress=None,
        tracker_options=None, cal=None, robot=None, watch=None, start=None, made=None):
    """Track a path on the twin. `log(row)` gets one dict per decision (LOG_FIELDS);
    `watch(twin, frames, decision or None)` is called every tick (a recorder).
    `start`: (x_m, y_m, yaw_rad) in the path's frame, anywhere (default: the path's
    start, turned start_heading_deg off its direction). `made(tracker)` is told the
    tracker (for a benchmark's counters)."""
    path = resolve(scenario, path)
    pose0 = scenarios.start_pose(path, start_heading_deg) if start is None else start
    tw = Twin(seed=seed, cal=cal, params=params, robot=robot, start=pose0)
    # the planners' gait model: the rates the controller's calibration states
    trk = trackers.make(tracker, path, cal=tw.cal, corridor_m=corridor_m,
                        **(tracker_options or {}))
    if made is not None:
        made(trk)
    if max_time_s is None:
        max_time_s = tracking.default_max_time_s(
            path, 0.0 if start is None else paths.nearest(path, start[0], start[1])[0])
    every = max(1, int(round(trk.decision_period_s * 1e6 / tw.tick_us)))
    t0 = time.perf_counter()
    rec = tracking.Run(path, trk)
    rec.t0_s = 0.0                       # the twin's clock starts with the run
    state = {"last_progress": 0.0}

    def each(twin, frames):
        for f in frames:
            rec.on_pose(f.t_s, f.x_m, f.y_m, f.z_m, f.yaw_rad)
        if twin.ticks % every:
            if watch is not None:
                watch(twin, frames)
            return True
        d, cmd = rec.decide(twin.t_s)
        if cmd is not None:
            r = twin.core.set_gait(trackers.GAIT_OF[cmd[0]], cmd[1], 0.0,
                                   trackers.stroke_of(cmd[0]))
            if r != 0:
                raise RuntimeError("the core refused %s at %s mm (reason %d)" % (cmd + (r,)))
            rec.sent(cmd)
        if log is not None:
            log(_row(twin, d))
        if progress is not None and d.projection is not None:
            progress(d.projection.progress - state["last_progress"])
            state["last_progress"] = d.projection.progress
        if watch is not None:
            watch(twin, frames, d)
        return d.reason not in trackers.TERMINAL

    tw.run(max_time_s, each)
    rec.t_s = tw.t_s
    report = rec.report(scenario or path.name, time.perf_counter() - t0, seed,
                        start_heading_deg, corridor_m, tw.cal.phase_s)
    report["start"] = {"x_m": round(pose0[0], 4), "y_m": round(pose0[1], 4),
                       "heading_deg": round(math.degrees(pose0[2]), 2)}
    return report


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


