"""Safety cases judged seed by seed and on the fitted pneumatics: the true peak (kPa) of

  hold   ch5 holding 25 kPa, then told 33, its fill valve stuck open and its pump run by
         a failed pin (tests/test_pressure_safety.py's hold; tools/twin_gaps.py's)
  fast   ch8 behind that pump at 100 l/min and a vacuum pump of 35, walking
         (tests/test_relief.py)
  drift  ch5 told 33 kPa, its sensor drifting down 0.3 kPa/s for 20 s (tests/test_redteam.py),
         with the seeds whose sensor fault latched (L)

on profile first (the twin before its fit) and the default (fit_lift) at its own noise and at
0.4 kPa.
The bound is the limit 36 + 2 kPa.

    python tools/ghost_seeds.py [--seeds 0-9] [--cases hold,fast,drift]
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx.safety import FAULT_SENSOR  # noqa: E402
from sorx.sim2d import faults, params  # noqa: E402


def hold(q, seed):
    b = faults.Bench(seed, params=q)
    b.channel(5, 25)
    b.run(2.0)
    faults.ghost_pump(b, 5)
    b.channel(5, 33)
    b.run(6.0)
    return b.peak_kpa[4], ""


def fast(q, seed):
    b = faults.Bench(seed, params=dict(q, vacuum_flow=35.0, pump_flow=100.0))
    b.walk()
    b.run(2.0)
    faults.ghost_pump(b, 8)
    b.run(5.0)
    return b.peak_kpa[7], ""


def drift(q, seed):
    b = faults.Bench(seed, params=q)
    b.distort("drift", 5, -0.3)
    b.channel(5, 33)
    b.run(20.0)
    return b.peak_kpa[4], "L" if b.core.safety.fault[4] == FAULT_SENSOR else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--cases", default="hold,fast,drift")
    a = ap.parse_args()
    lo, _, hi = a.seeds.partition("-")
    seeds = range(int(lo), int(hi or lo) + 1)
    cases = {"hold": hold, "fast": fast, "drift": drift}
    for name in a.cases.split(","):
        for prof, noise in (("first", None), ("fit_lift", None), ("fit_lift", 0.4)):
            q = params.make(profile_name=prof)
            if noise is not None:
                q["sensor_noise_kpa"] = noise
            got = [cases[name](q, s) for s in seeds]
            print("%-5s %-8s noise %-4s: %s; max %.2f kPa" % (
                name, prof, "%.1f" % q["sensor_noise_kpa"],
                " ".join("%.2f%s" % g for g in got), max(g[0] for g in got)), flush=True)


if __name__ == "__main__":
    main()
