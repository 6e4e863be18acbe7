"""CPU instructions per 10 ms twin tick of a closed-loop `sim run`, counted by
valgrind's cachegrind: unlike wall time, the same on every run of this Python build,
so a change to the twin or the core can be judged by it on a noisy machine.

Each figure is (instructions of a whole run - instructions of a run stopped at once)
/ the run's ticks, so start-up is not counted.

    python tools/bench_instructions.py [--trackers corridor,horizon,pursuit]
                                       [--scenarios line,arc] [--seed 0]

Needs `valgrind` on PATH (apt install valgrind); about 10 s per figure.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CHILD = """
import sys
sys.path.insert(0, %r)
import tree_import
tree_import.install()
from sorx.sim2d import closed_loop
r = closed_loop.run(sys.argv[1], tracker=sys.argv[2], seed=int(sys.argv[3]),
                    max_time_s=float(sys.argv[4]))
print("SIM_TIME_S", r["sim_time_s"])
""" % os.path.join(HERE, "..", "tests")


def count(scenario, tracker, seed, max_time_s):
    """(instructions, simulated seconds) of one run under cachegrind."""
    out = subprocess.run(
        ["valgrind", "--tool=cachegrind", "--cache-sim=no",
         "--cachegrind-out-file=/dev/null", sys.executable, "-c", CHILD, scenario, tracker,
         str(seed), str(max_time_s)], capture_output=True, text=True, check=True)
    refs = re.search(r"I\s+refs:\s+([\d,]+)", out.stderr)
    sim = re.search(r"SIM_TIME_S (\S+)", out.stdout)
    if refs is None or sim is None:
        raise SystemExit("cachegrind gave no count:\n" + out.stderr[-2000:])
    return int(refs.group(1).replace(",", "")), float(sim.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trackers", default="corridor,horizon,pursuit")
    ap.add_argument("--scenarios", default="line,arc")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not on PATH (apt install valgrind)")
    print("closed loop, CPU instructions per 10 ms tick (cachegrind, seed %d):" % a.seed)
    for trk in a.trackers.split(","):
        line = "  %-9s" % trk
        for sc in a.scenarios.split(","):
            base, _ = count(sc, trk, a.seed, 0.01)
            full, sim_s = count(sc, trk, a.seed, 1e6)
            line += "  %s %6.1f k" % (sc, (full - base) / (sim_s * 100) / 1000.0)
        print(line, flush=True)


if __name__ == "__main__":
    main()
