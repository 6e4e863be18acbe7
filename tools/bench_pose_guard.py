"""Figures for `sorx track`'s pose guard (docs/host-safety.md), on the twin in lockstep:

1. how the body moves (the gate's margin): the largest displacement of the body
   centre over windows of 10 ms to 2 s while walking, turning and standing;
2. clean runs: how many true poses the guard refuses over whole line and arc runs;
3. injected faults: how long until the run stops, and how far the believed pose was
   off the true one by then (a drift at 0.4, 0.2 and 0.1 m/s, a sideways drift at
   35 mm/s, a clock step of +-20 s).

    python tools/bench_pose_guard.py

4. healthy runs (the paper's paths, drawn smooth paths, the twin's other robots:
   noisy sensors, lagging or unequal legs, a passively bending leg): how each ends
   (a false stop would be mocap_fault or mocap_lost):

    python tools/bench_pose_guard.py healthy [PART of N, e.g. 0/2]

   each with the least progress the guard saw: the poses' forward distance over the
   commanded walks' due in a window of three cycles (the progress bound asks 0.7).

5. the progress bound, with the shipped calibration as `sorx track` takes it: a robot
   whose legs walk 15 % short or long of it, feet that slip (grip 0.3 of the twin's
   0.8), both short legs and slipping feet, on the line and the arc; and a pose drifting back at 4-16 mm/s along the
   robot's heading from 5 s into the line, on the calibrated robot and on one 15 %
   long (how it stops, and where the TRUE body ends: along the path past its end
   (+) or short of it (-), and its largest distance off the path):

    python tools/bench_pose_guard.py progress [PART of N]
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx import scenarios  # noqa: E402
from sorx.desktop.link import Link  # noqa: E402
from sorx.desktop.mocap import open_source  # noqa: E402
from sorx.desktop.track import RobotRun  # noqa: E402


def envelope(gait, seed, n=6000):
    link = Link("sim://?lockstep=1&seed=%d" % seed)
    link.hello(2.0)
    src = open_source("sim", port=link.port)
    link.set_gait(gait)
    fr = []
    while len(fr) < n:
        link.heartbeat()
        link.poll()
        p = src.get(0)
        if p is not None:
            fr.append((p.t_s, p.x_m, p.y_m, p.yaw_rad))
    link.close()
    fr = fr[500:]
    out = {}
    for w in (0.01, 0.1, 0.5, 1.0, 2.0):
        best = lat_best = 0.0
        j = 0
        for i in range(len(fr)):
            while fr[i][0] - fr[j][0] > w:
                j += 1
            if fr[i][0] - fr[j][0] >= 0.9 * w:
                dx, dy = fr[i][1] - fr[j][1], fr[i][2] - fr[j][2]
                h = math.atan2(math.sin(fr[i][3]) + math.sin(fr[j][3]),
                               math.cos(fr[i][3]) + math.cos(fr[j][3]))
                best = max(best, math.hypot(dx, dy))
                lat_best = max(lat_best, abs(-dx * math.sin(h) + dy * math.cos(h)))
        out[w] = (best * 1000, lat_best * 1000)
    return out


def _robot(twin, legs=1.0, grip=None):
    """The twin's legs' strides times legs, its feet's grip this (of its weight)."""
    b = twin.body
    for k in b.leg_gain:
        b.leg_gain[k] *= legs
    b._per_leg = tuple(t[:3] + (b.leg_gain[t[0]],) + t[4:] for t in b._per_leg)
    if grip is not None:
        b._friction_n *= grip / twin.params["friction"]


def run(name, alter=None, seed=0, profile=None, cal=None, legs=1.0, grip=None, trace=None):
    link = Link("sim://?lockstep=1&seed=%d%s" % (seed, "&profile=" + profile if profile else ""))
    _robot(link.port.twin, legs, grip)
    src = open_source("sim", port=link.port)
    if trace is not None:                # the TRUE body at each pose
        get0 = src.get

        def traced(block_s=0.05):
            p = get0(block_s)
            if p is not None:
                trace.append(link.port.twin.true_pose()[:2])
            return p
        src.get = traced
    off = {"max_m": 0.0}
    if alter is not None:
        get = src.get
        k = {"n": 0}

        def get_(block_s=0.05):
            p = get(block_s)
            if p is not None:
                k["n"] += 1
                x, y = p.x_m, p.y_m
                alter(p, k["n"])
                off["last"] = math.hypot(p.x_m - x, p.y_m - y)
            return p
        src.get = get_
    path = scenarios.SCENARIOS[name]() if isinstance(name, str) else name
    t = RobotRun(link, src, path, tracker_options={"cal": cal} if cal is not None else None)
    track_pose = t._next_pose

    def believed(block_s=0.005):
        p = track_pose(block_s)
        if p is not None and "last" in off:
            off["max_m"] = max(off["max_m"], off["last"])
        return p
    t._next_pose = believed
    r = t.run()
    link.close()
    if trace is not None:
        trace.insert(0, t.path)
    return r, t.guard, off["max_m"]


def main():
    print("1. the body centre's largest displacement, mm (sideways in brackets), "
          "twin seeds 0-1:")
    print("   %-6s %s" % ("gait", "  ".join("%7s" % ("%g s" % w) for w in
                                           (0.01, 0.1, 0.5, 1.0, 2.0))))
    for gait in ("walk", "left", "stand"):
        env = [envelope(gait, s) for s in (0, 1)]
        cells = []
        for w in (0.01, 0.1, 0.5, 1.0, 2.0):
            d = max(e[w][0] for e in env)
            lat = max(e[w][1] for e in env)
            cells.append("%5.1f(%.0f)" % (d, lat))
        print("   %-6s %s" % (gait, "  ".join(cells)))
    g = run("line")[1]
    print("   the gate: %.1f mm/s (5 x %.1f walking) x dt + %.0f mm, against 10 ms, 0.1 s "
          "and 0.5 s back" % (g.gate_m_s * 1000, g.walk_m_s * 1000, g.noise_m * 1000))
    print("2. clean runs (true poses refused / believed poses):")
    for name in ("line", "arc"):
        for seed in (0, 1):
            r, g, _ = run(name, seed=seed)
            print("   %-4s seed %d: %s, %d poses; refused: %s" % (
                name, seed, r["stop_reason"], r["mocap_poses"],
                ", ".join("%s %d" % kv for kv in sorted(g.counts.items()))))
    print("3. injected at 3 s into the line (stop, run time, believed pose off by):")

    def drift(v, axis):
        start = {}

        def f(p, n):
            if n > 300:
                start.setdefault("t", p.t_s)
                d = v * (p.t_s - start["t"])
                if axis == "x":
                    p.x_m += d
                else:
                    p.y_m += d
        return f

    def step(s):
        def f(p, n):
            if n > 300:
                p.t_s += s
        return f
    for label, alter in (("drift 0.4 m/s", drift(0.4, "y")), ("drift 0.2 m/s", drift(0.2, "y")),
                         ("drift 0.1 m/s", drift(0.1, "y")),
                         ("sideways 35 mm/s", drift(0.035, "y")),
                         ("clock +20 s", step(20.0)), ("clock -20 s", step(-20.0))):
        r, g, off = run("line", alter)
        print("   %-17s %-12s at %5.2f s of the run, believed pose off by at most %3.0f mm"
              % (label, r["stop_reason"], r["sim_time_s"], off * 1000))


HEALTHY = ([(n, s, None) for n in ("line", "arc", "varheight") for s in (0, 1)] +
           [(n, 0, p) for n in ("line", "arc") for p in ("first", "fit_legs", "fit_lag",
                                                        "fit_bend")] +
           [("smooth%d" % k, k, None) for k in (1, 2, 3)])


def healthy(part="0/1"):
    from sorx.sim2d import path_shapes
    i, n = (int(v) for v in part.split("/"))
    for name, seed, prof in HEALTHY[i::n]:
        path = path_shapes.random_smooth(int(name[6:])) if name.startswith("smooth") else name
        r, g, _ = run(path, seed=seed, profile=prof)
        print("   %-9s seed %d %-8s: %-11s at %5.1f s, %d poses; refused: %s; least "
              "progress %s; %s" % (
                  name, seed, prof or "fit", r["stop_reason"], r["sim_time_s"],
                  r["mocap_poses"], ", ".join("%s %d" % kv for kv in sorted(g.counts.items())),
                  _least(g),
                  r["stop_detail"][:100]), flush=True)


def _least(g):
    least = getattr(g, "least_progress", None)      # (a tree before the bound: none)
    return "-" if least is None else "%.2f" % least


def _ends(trace):
    """Where the TRUE body ended along the path past its end (m, + past), and its
    largest distance off the path."""
    path, pts = trace[0], trace[1:]
    ex, ey = path.at(path.length)[:2]
    bx, by = path.at(path.length * 0.99)[:2]
    n = math.hypot(ex - bx, ey - by)
    fx, fy = pts[-1]
    along = ((fx - ex) * (ex - bx) + (fy - ey) * (ey - by)) / n
    marks = [path.at(path.length * k / 400)[:2] for k in range(401)]
    off = max(min(math.hypot(px - x, py - y) for px, py in marks) for x, y in pts[::20])
    return along, off


def progress(part="0/1"):
    from sorx import calibration
    cal = calibration.load()
    i, n = (int(v) for v in part.split("/"))

    def back(v):
        start = {}

        def f(p, k):
            start.setdefault("t", p.t_s)
            d = v * (p.t_s - start["t"] - 5.0)
            if d > 0:
                h = start.setdefault("h", p.yaw_rad)
                p.x_m -= d * math.cos(h)
                p.y_m -= d * math.sin(h)
        return f
    cases = ([(name, None, legs, grip) for name in ("line", "arc")
              for legs, grip in ((0.85, None), (1.15, None), (1.0, 0.3), (0.85, 0.3))] +
             [("line", v, legs, None) for legs in (1.0, 1.15) for v in (0.004, 0.008, 0.012, 0.016)])
    for name, v, legs, grip in cases[i::n]:
        trace = []
        r, g, _ = run(name, back(v) if v else None, cal=cal, legs=legs, grip=grip, trace=trace)
        along, off = _ends(trace)
        print("   %-4s legs %.2f grip %-4s drift %2.0f mm/s: %-11s at %5.1f s; TRUE body ends "
              "%+.2f m along the path's end, %.3f m off it at most; least progress %s; %s" % (
                  name, legs, "%.1f" % grip if grip else "0.8", (v or 0) * 1000,
                  r["stop_reason"], r["sim_time_s"], along, off,
                  _least(g),
                  r["stop_detail"][:110]), flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["healthy"]:
        healthy(*sys.argv[2:3])
    elif sys.argv[1:2] == ["progress"]:
        progress(*sys.argv[2:3])
    else:
        main()
