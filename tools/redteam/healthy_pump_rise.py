"""Healthy robots: how far a trusted, closed chamber's reading rises above its rest while
its fill pump runs for another channel (sorx.safety's _pump_rise, which latches SENSOR
at 1.5 follow steps, 2.25 kPa), and any fault latched. attacks6.py's healthy draw
(walks, turns, holds, teleop on the default twin) and the floors calibration's every
activity.

  python tools/redteam/healthy_pump_rise.py [N] [FIRST] [CAL_SEEDS]
"""
import sys, os, io, contextlib, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks6 as A6
from sorx import calibration
from sorx.safety import Safety
from sorx.sim2d.faults import Bench

TOP = {}
_rise = Safety._pump_rise


def _watched(self, i, v, dt):
    if self.ps_us[i] >= self.lead_us or (not self.ps_us[i] and self.shut_us[i] >= self.lead_us):
        k = v - (self.ps_pa[i] if self.ps_us[i] else self.rest_pa[i])
        if k > TOP.get("pa", -1 << 30):
            TOP["pa"], TOP["where"] = k, (RUN[0], i + 1, v)
    return _rise(self, i, v, dt)


RUN = [""]


def main(n=100, first=0, cal_seeds=5):
    Safety._pump_rise = _watched
    bad = []
    runs = []
    for s in range(first, first + n):
        what = random.Random(s).choice(["walk", "left", "right", "hold", "teleop"])
        runs.append(("default seed %d %s" % (s, what), s, None, what))
    cal = calibration.load(overrides=A6.CALS["floors"])
    for what in ("walk", "left", "right", "stand", "hold", "teleop"):
        for s in range(cal_seeds):
            runs.append(("floors seed %d %s" % (s, what), s, cal, what))
    for name, s, c, what in runs:
        RUN[0] = name
        b = Bench(seed=s, cal=c)
        A6.activity(b, what)
        with contextlib.redirect_stdout(io.StringIO()):
            A6.follow_up(b, what, 12.0)
        if any(b.core.safety.fault):
            bad.append((name, list(b.core.safety.fault)))
    print("healthy_pump_rise: %d runs, the most a closed chamber's reading rose above its "
          "rest while its pump ran for another: %.2f kPa (%s, ch%d at %.1f kPa); "
          "faulted: %d %s" % (len(runs), TOP.get("pa", 0) / 1000.0, TOP["where"][0],
                              TOP["where"][1], TOP["where"][2] / 1000.0, len(bad), bad))


if __name__ == "__main__":
    main(*[int(a) for a in sys.argv[1:]])
