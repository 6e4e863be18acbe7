"""Stepped fills on the emulated Pico's tick patterns, on the twin (issue 21): the
staircase of tools/redteam/attacks10.py (ch's sensor reads gain x its chamber from
power-on, ch told step, 2 x step, ... 33 kPa every 1.5 s) with every board tick
lasting as attacks6.py's PICO_PATTERNS say (20/40, 40/20, 10,10,10,40 and 30,30,40 ms,
a HAL call that blocks, the plant running through it). Prints each case's true peak
(kPa) and faults, and the worst; the emulated Pico itself: attacks10.py pico_staircase
(minutes a case).

    python tools/redteam/stairs_ticks.py [CHANNELS] [GAINS] [STEPS]
    e.g. python tools/redteam/stairs_ticks.py 13 0.85,1.0 3
"""
import io
import os
import sys
import contextlib
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attacks10 as A10  # noqa: E402  (it imports the working tree's sorx)
import attacks6 as A6  # noqa: E402
from attacks7 import faults_of  # noqa: E402


def case(ch, gain, step, pattern):
    real = A10.Bench.__init__

    def init(self, *a, **kw):
        real(self, *a, **kw)
        if pattern:
            A6.tick_pattern(self, A6.PICO_PATTERNS[pattern])
    A10.Bench.__init__ = init
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            b = A10.staircase(ch, gain, step)
    finally:
        A10.Bench.__init__ = real
    return b.peak_kpa[ch - 1], faults_of(b)[ch - 1]


def main(argv):
    chans = [int(c) for c in (argv[0] if argv else "13")]
    gains = [float(x) for x in (argv[1] if len(argv) > 1 else "0.85,1.0").split(",")]
    steps = [float(x) for x in (argv[2] if len(argv) > 2 else "3").split(",")]
    for g in gains:
        res = []
        for pattern in [None] + sorted(A6.PICO_PATTERNS):
            for ch in chans:
                for st in steps:
                    pk, f = case(ch, g, st, pattern)
                    res.append((pk, ch, st, pattern or "10 ms", f))
                    print("  gain %g ch%d %g kPa steps, ticks %-11s %5.1f kPa true, fault %d" % (
                        g, ch, st, pattern or "10 ms", pk, f))
                    sys.stdout.flush()
        print("gain %g: %d of %d over 38 kPa, %d faulted, worst %.1f" % (
            g, sum(1 for r in res if r[0] > 38), len(res), sum(1 for r in res if r[4]),
            max(res)[0]))


if __name__ == "__main__":
    main(sys.argv[1:])
