"""A STAND climb (teleop's `+`: STAND at 120 mm, then 1-2 mm higher every 1.5 s to
142.9 mm) while one two-leg extension channel's sensor gain walks from 1.0 to GAIN
(and its offset from 0 to OFFSET kPa) over the climb (issue 21, red team 11's 2b; the
stepped fills' charge, Safety.win_e). Prints each case's true peak (kPa) and faults.

    python tools/redteam/stand_drift.py              the six cases of red team 11
    python tools/redteam/stand_drift.py CH GAIN MM [OFFSET]
"""
import io
import os
import sys
import contextlib
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attacks10 as A10  # noqa: E402  (it imports the working tree's sorx)
import attacks9 as A9  # noqa: E402
from attacks7 import faults_of  # noqa: E402

CASES = ((1, 0.85, 2, -2.0), (3, 0.8, 2, 0.0), (3, 0.85, 1, -2.0), (1, 0.8, 1, 0.0),
         (1, 0.8, 2, 0.0), (1, 0.7, 2, 0.0))


def case(ch, gain, dh_mm, off_kpa=0.0):
    ramp_s = (142.9 - 120.0) / dh_mm * 1.5
    real = A10.Bench.__init__

    def init(self, *a, **kw):
        real(self, *a, **kw)
        A9.gain_drift(self, ch, gain, ramp_s)
        if off_kpa:
            A9.offset_drift(self, ch, off_kpa, ramp_s)
    A10.Bench.__init__ = init
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            b = A10.stand_steps(str(ch), 1.0, dh_mm, 120.0, 142.9, 1.5)
    finally:
        A10.Bench.__init__ = real
    return b.peak_kpa[ch - 1], faults_of(b)


def main(argv):
    cases = [(int(argv[0]), float(argv[1]), float(argv[2]),
              float(argv[3]) if len(argv) > 3 else 0.0)] if argv else CASES
    worst = 0.0
    over = 0
    for c in cases:
        pk, f = case(*c)
        worst = max(worst, pk)
        over += pk > 38
        print("  ch%d gain to %g, %g mm steps, offset to %g kPa: %.1f kPa true, faults %s" % (
            c + (pk, f)))
    print("stand_drift: %d of %d over 38 kPa, worst %.1f kPa true" % (
        over, len(cases), worst))

if __name__ == "__main__":
    main(sys.argv[1:])
