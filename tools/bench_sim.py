"""The twin's real-time factor (simulated seconds per wall second, one process) for a
walking run, and where the time goes: plant, core tick, legs + pymunk physics, mocap;
then closed-loop `sim run` per tracker on the paper's line and arc (seeds 0-2), as
sim_time_s / wall_time_s (issue goal: >= 400x, aim 1000x). Wall-clock figures move by
tens of percent between runs on a shared virtual machine; the reference loop printed
first says how fast this machine runs plain Python, and tools/bench_instructions.py
counts what does not move (CPU instructions).

    python tools/bench_sim.py [--cycles N] [--seed S] [--reps R]
"""
import argparse
import time

from sorx import gaits
from sorx.sim2d.twin import Twin


def rtf(cycles, seed):
    tw = Twin(seed=seed)
    tw.core.set_gait(gaits.WALK)
    sim_s = cycles * tw.cal.phase_s
    t0 = time.perf_counter()
    tw.run(sim_s)
    return sim_s / (time.perf_counter() - t0)


def breakdown(cycles, seed):
    tw = Twin(seed=seed)
    tw.core.set_gait(gaits.WALK)
    spent = {"plant": 0.0, "core tick (incl. HAL)": 0.0, "legs + physics": 0.0, "mocap": 0.0}

    def timed(obj, name, key):
        fn = getattr(obj, name)

        def wrapper(*a, **k):
            t = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent[key] += time.perf_counter() - t
        setattr(obj, name, wrapper)

    timed(tw.plant, "step", "plant")
    timed(tw.core, "tick", "core tick (incl. HAL)")
    timed(tw.legs, "step", "legs + physics")
    timed(tw.body, "step", "legs + physics")
    timed(tw.mocap, "sample", "mocap")
    t0 = time.perf_counter()
    tw.run(cycles * tw.cal.phase_s)
    total = time.perf_counter() - t0
    spent["twin glue"] = total - sum(spent.values())
    return total, spent, tw.ticks


def reference_ns():
    """This machine's speed for plain Python bytecode (ns per iteration of `s += i`,
    best of 5): the twin's figures scale with it, so state it beside them."""
    best = None
    for _ in range(5):
        s = 0
        t0 = time.perf_counter()
        for i in range(200000):
            s += i
        dt = (time.perf_counter() - t0) / 200000 * 1e9
        best = dt if best is None else min(best, dt)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--reps", type=int, default=5, help="closed-loop rounds (default 5)")
    a = ap.parse_args()
    print("this machine: %.1f ns per `s += i` loop iteration (CPython, best of 5)"
          % reference_ns())
    best = max(rtf(a.cycles, a.seed) for _ in range(3))
    print("walking, %d cycles (%.0f s simulated), 100 Hz ticks, 50 Hz physics"
          % (a.cycles, a.cycles * 6.6))
    print("  real-time factor: %.0fx (best of 3; goal >= 200x)" % best)
    total, spent, ticks = breakdown(a.cycles, a.seed)
    print("  where the time goes (instrumented run, %.1f us per tick):" % (total / ticks * 1e6))
    for k, v in sorted(spent.items(), key=lambda kv: -kv[1]):
        print("    %-24s %5.1f %%  %6.2f us/tick" % (k, 100 * v / total, v / ticks * 1e6))
    from sorx.sim2d import closed_loop
    reps = a.reps
    print("closed loop, sim_time_s / wall_time_s as `sim run` reports them (seeds 0-2 "
          "pooled; %d rounds, each round every tracker and path once, so a slow spell of "
          "this machine is not one tracker's; best and median of the rounds):" % reps)
    combos = [(trk, sc) for trk in ("corridor", "horizon", "pursuit") for sc in ("line", "arc")]
    ratios = {c: [] for c in combos}
    for _ in range(reps):
        for trk, sc in combos:
            sim = wall = 0.0
            for seed in (0, 1, 2):
                r = closed_loop.run(sc, tracker=trk, seed=seed)
                wall += r["wall_time_s"]
                sim += r["sim_time_s"]
            ratios[(trk, sc)].append(sim / wall)
    for trk in ("corridor", "horizon", "pursuit"):
        line = "  %-9s" % trk
        for sc in ("line", "arc"):
            v = sorted(ratios[(trk, sc)])
            line += "  %s %4.0fx (median %4.0fx)" % (sc, v[-1], v[len(v) // 2])
        print(line)


if __name__ == "__main__":
    main()
