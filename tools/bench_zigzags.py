"""Random zig-zag paths (as tests/test_tracking.py draws them: 2-4 legs, 0.25-0.45 m
ahead and up to 0.25 m aside each, heights 125-134 mm) tracked by the horizon tracker
on the twin: how many reach their end, by the path's sharpest corner.

    python tools/bench_zigzags.py [--paths 400] [--jobs 2] [--tracker horizon]
"""
import argparse
import math
import os
import random
import sys
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx import paths  # noqa: E402
from sorx.sim2d import closed_loop  # noqa: E402


def zigzag(k):
    rng = random.Random(k)
    pts, x, y = [(0.0, 0.0, 0.132)], 0.0, 0.0
    for _ in range(rng.randint(2, 4)):
        x, y = x + rng.uniform(-0.25, 0.25), y + rng.uniform(0.25, 0.45)
        pts.append((x, y, rng.uniform(0.125, 0.134)))
    hs = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts, pts[1:])]
    corners = [abs(math.degrees(math.atan2(math.sin(b - a), math.cos(b - a))))
               for a, b in zip(hs, hs[1:])]
    return pts, max(corners)


def one(job):
    k, tracker = job
    pts, corner = zigzag(k)
    r = closed_loop.run(path=paths.polyline(pts), tracker=tracker, seed=1)
    return k, corner, r["reached_end"], r["final_distance_m"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=400)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--tracker", default="horizon")
    a = ap.parse_args()
    with ProcessPoolExecutor(a.jobs) as ex:
        res = list(ex.map(one, [(k, a.tracker) for k in range(a.paths)]))
    for lim in (20, 30, 40, 60, 90):
        sub = [r for r in res if r[1] <= lim]
        print("sharpest corner <= %2d deg: %3d paths, %d missed their end"
              % (lim, len(sub), sum(1 for r in sub if not r[2])))
    for k, corner, reached, final in res:
        if not reached:
            print("  path %d (sharpest corner %.0f deg): %.3f m from the end" % (k, corner, final))


if __name__ == "__main__":
    main()
