"""False reliefs on a healthy, idle twin by sensor noise: a shut chamber whose reading
rises two follow steps above its rest is relieved (sorx.safety's begin_relief), so the
rest must sit at the noise's middle, not its lowest. Prints, per noise and seed, the
reliefs begun and the faults latched over RUN_S of an idle twin.

  python tools/redteam/relief_noise.py [RUN_S] [NOISE,NOISE,...] [SEEDS]"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import  # noqa: E402
tree_import.install()
from sorx.sim2d.twin import Twin  # noqa: E402


def main(argv):
    run_s = float(argv[0]) if argv else 120.0
    noises = [float(x) for x in argv[1].split(",")] if len(argv) > 1 else [0.4, 0.5, 0.6, 0.7]
    seeds = range(int(argv[2])) if len(argv) > 2 else range(3)
    for noise in noises:
        for seed in seeds:
            tw = Twin(seed=seed, params={"sensor_noise_kpa": noise})
            tw.run(run_s)
            s = tw.core.safety
            print("noise %.2f kPa seed %d: %d reliefs in %g s, faults %s" % (
                noise, seed, s.reliefs, run_s, list(s.fault)))


if __name__ == "__main__":
    main(sys.argv[1:])
