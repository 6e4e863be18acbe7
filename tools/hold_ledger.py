"""The hold ledger on healthy robots (sorx.safety: dq_q, dl_q): a channel told a pressure
and held, how high its ledger rose (in % of the reading; SENSOR at 3 %) and any fault
latched, per seed and channel, on the twin running the board's Firmware.

  python tools/hold_ledger.py [profile] [secs] [kpa] [channels] [seeds]
  python tools/hold_ledger.py default 900 33 138 012     (~5 min quiet)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()
from sorx.sim2d.faults import Bench  # noqa: E402
from sorx.sim2d import params as twin_params  # noqa: E402


def main(profile="default", secs=300.0, kpa=33.0, chans="12358", seeds="012"):
    params = None if profile == "default" else twin_params.profile(profile)
    worst = (0.0, None)
    faulted = 0
    runs = 0
    for seed in [int(s) for s in str(seeds)]:
        for ch in [int(c) for c in str(chans)]:
            b = Bench(seed=seed, params=params)
            b.channel(ch, float(kpa))
            saf = b.core.safety
            top = 0
            t = 0.0
            while t < float(secs):
                b.run(1.0)
                t += 1.0
                top = max(top, saf.dl_q[ch - 1])
            pct = top * 100.0 / 16384
            f = list(saf.fault)
            runs += 1
            faulted += any(f)
            if pct > worst[0]:
                worst = (pct, (seed, ch))
            print("  %s seed %d ch%d held at %g kPa %gs: ledger max %.2f %%, faults %s"
                  % (profile, seed, ch, float(kpa), float(secs), pct, f))
            sys.stdout.flush()
    print("hold_ledger %s: %d of %d healthy holds latched a fault; highest ledger %.2f %% "
          "(seed, ch %s); SENSOR at 3 %%" % (profile, faulted, runs, worst[0], worst[1]))


if __name__ == "__main__":
    main(*sys.argv[1:])
