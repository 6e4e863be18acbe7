"""The figures the twin's calibrated parameters (sim2d/params.py) aim at, and how far
the twin is from each, over a few robots (seeds).

    python tools/calibrate_twin.py [--seeds N] [--cycles N] [--profile NAME]

(tools/fit_twin.py fits them, with the rest of the twin's physics, by sweeps.)
"""
import argparse

from sorx.pressure_control import PRESSURIZE
from sorx.sim2d import experiments, params
from sorx.sim2d.twin import Twin


def fill_s(seed, ch=3, to_kpa=20.0, overrides=None):
    """Seconds for an extension channel to fill from atmosphere to `to_kpa` (channel 3
    feeds two legs: the slower kind)."""
    tw = Twin(seed=seed, params=overrides)
    tw.core.set_channel(ch, PRESSURIZE, 30000)
    for k in range(1, 1000):
        tw.step()
        if tw.plant.pressure_kpa[ch - 1] >= to_kpa:
            return k / tw.params["tick_hz"]
    return float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=5)
    ap.add_argument("--profile", default=None, help="a named twin (sim2d/params.py)")
    a = ap.parse_args()
    seeds = range(a.seeds)
    ov = params.profile(a.profile) if a.profile else None

    def gait(name, key):
        """One cycle to settle, then `cycles` measured (as sorx sweep and sorx
        reproduce measure them)."""
        out = []
        for s in seeds:
            tw = Twin(seed=s, params=ov)
            experiments.gait_run(name, 1, twin=tw)
            out.append(experiments.gait_run(name, a.cycles, twin=tw)[0][key])
        return out
    walk = gait("walk", "speed_mm_s")
    left = gait("left", "heading_change_per_cycle_deg")
    right = gait("right", "heading_change_per_cycle_deg")
    fill = [fill_s(s, overrides=ov) for s in seeds]
    rows = (
        ("stride_gain", "walking speed, mm/s", 24.5, walk),
        ("leg_lateral_stiffness_n_m", "left turn, deg per cycle", 10.0, left),
        ("leg_lateral_stiffness_n_m", "right turn, deg per cycle", -10.0, right),
    )
    quarter = Twin().cal.phase_s / 4
    print("seeds 0-%d, %d cycles after one to settle" % (a.seeds - 1, a.cycles))
    print("%-27s %-38s %8s %18s %9s" % ("parameter", "aims at", "target", "twin (min..max)",
                                        "worst"))
    for name, what, target, xs in rows:
        worst = max(xs, key=lambda x: abs(x - target))
        print("%-27s %-38s %8.1f %8.2f..%-8.2f %+8.1f%%"
              % (name, what, target, min(xs), max(xs), 100.0 * (worst - target) / abs(target)))
    print("%-27s %-38s %8s %8.2f..%-8.2f %9s"
          % ("pump_flow", "E1+E3 fills to 20 kPa, s (a quarter: %.2f)" % quarter,
             "<=%.2f" % quarter, min(fill), max(fill),
             "ok" if max(fill) <= quarter else "SLOW"))
    print("vacuum_flow, capacity_min: fast negative pressures (the paper's Fig. 9, no figure "
          "to aim at); see tools/bench_sim.py and sorx sim step-response")


if __name__ == "__main__":
    main()
