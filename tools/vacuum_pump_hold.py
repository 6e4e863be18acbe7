"""What holding a vacuum pump off would buy against a vent valve stuck open (an
experiment, not the board's rule): after the board's own tick, the vacuum pump of a
chamber whose vacuum path is closed and whose plausible reading lies a noise step below
its range's floor is switched off, unless a chamber on that pump is relieved or reads
over its limit. The twin's chamber behind a stuck-open vent valve is closed while its
vacuum pump is off (sim2d/pneumatics.py), so it stops falling; the pump-mates' vents
stop too. Runs tools/redteam/attacks13.py's drawn scripts both ways and prints the true
peak, the lowest true pressure and the faults latched.

  python tools/vacuum_pump_hold.py [SEED ...]      (default: 3140 3015, search13's)
"""
import contextlib
import io
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
sys.path.insert(0, os.path.join(HERE, "redteam"))
import tree_import  # noqa: E402
tree_import.install()
import attacks13 as A  # noqa: E402
from sorx import safety as S  # noqa: E402

_after = S.Safety.after_update
HOLD = [0]


def _after_update(self, real_pa, now_us=0):
    _after(self, real_pa, now_us)
    if not HOLD[0]:
        return
    c = self.ctrl
    for k in range(c.n):
        v = real_pa[k]
        if not c.open_out[k] and self.plausible_lo_pa <= v < self.fl_min[k] - self.step_pa:
            j = c.pump_out[k]
            if not any(c.pump_out[q] == j and (self.relief[q] or real_pa[q] > c.limit_pa[q])
                       for q in range(c.n)):
                c.pumps[j] = 0


S.Safety.after_update = _after_update


def case(seed):
    out = []
    for hold in (0, 1):
        HOLD[0] = hold
        s = A.draw13(seed, False, None, None, None, False)
        with contextlib.redirect_stdout(io.StringIO()):
            r = A.run13(s)
        out.append("%s: peak %.1f, lowest %.1f on ch%d, faults %s" % (
            "pump held off" if hold else "as is", r["peak"], r["low"], r["lowch"],
            [ch for ch, _ in r["faults"]]))
    print("seed %d %s %s | %s" % (seed, s["base"], [(k, c) for k, c, _ in s["hw"]],
                                  " | ".join(out)))


if __name__ == "__main__":
    for sd in [int(x) for x in sys.argv[1:]] or [3140, 3015]:
        case(sd)
