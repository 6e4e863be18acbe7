"""How often a shared pump serves two or more open channels at once, while walking on
the twin (the default actuator map of sorx.pressure_control): the figure behind that
map's docstring.

    python tools/pump_sharing.py [--cycles N] [--seed S]
"""
import argparse

from sorx import gaits
from sorx.sim2d.twin import Twin


def measure(cycles=3, seed=0):
    tw = Twin(seed=seed)
    tw.core.set_gait(gaits.WALK)
    ctrl = tw.core.ctrl
    shared = [0] * len(ctrl.pumps)
    n = int(round(cycles * tw.cal.phase_s * 1e6 / tw.tick_us))
    for _ in range(n):
        tw.step()
        users = [0] * len(ctrl.pumps)
        for i in range(ctrl.n):
            if ctrl.open_in[i]:
                users[ctrl.pump_in[i]] += 1
            if ctrl.open_out[i]:
                users[ctrl.pump_out[i]] += 1
        for j, u in enumerate(users):
            if u >= 2:
                shared[j] += 1
    return [s / n for s in shared], n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    frac, n = measure(a.cycles, a.seed)
    print("walking %d cycles (%d ticks), seed %d: share of ticks on which a pump serves "
          ">= 2 open channels" % (a.cycles, n, a.seed))
    for j, f in enumerate(frac):
        print("  pump %d (%s): %5.1f %%" % (j, "pressure" if j < 3 else "vacuum", 100 * f))


if __name__ == "__main__":
    main()
