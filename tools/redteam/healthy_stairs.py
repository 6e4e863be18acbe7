"""Healthy robots up and down staircases of commands (issue 21, the fill window's carried
lead, Safety.win_c): any fault latched, or a true peak over 38 kPa, is a false fault.

  python tools/redteam/healthy_stairs.py up|down|stand|ext|shared PROFILES SEEDS
      up:    every channel, 2/4/5 kPa steps (5/9/11 on the bending ones), from 0 and -20
      down:  33 kPa, down to -20 in 4/6/11 kPa steps, 30 kPa, then up in 3 kPa steps
      stand: STAND heights 120..142.9 mm in 1 and 2 mm steps
      ext:   the extension test (tripods A and B)
      shared: a channel told up with the others of its pump (2/3/5/8 kPa steps; the
             fill window's share as the pump's open paths change, Safety.win_sh)
  e.g. python tools/redteam/healthy_stairs.py up default,first 0,1
"""
import sys, os, io, contextlib
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attacks10 as A
from attacks7 import faults_of
from sorx.pressure_control import DEPRESSURIZE
what = sys.argv[1]
profs = sys.argv[2].split(",")
seeds = [int(x) for x in sys.argv[3].split(",")]
bad = 0; n = 0; worst = 0
def judge(tag, b, pk):
    global bad, n, worst
    n += 1; worst = max(worst, pk)
    f = faults_of(b)
    if any(f) or pk > 38:
        bad += 1; print("  FALSE", tag, f, "%.1f" % pk); sys.stdout.flush()
for prof in profs:
    for seed in seeds:
        if what == "up":
            for ch in range(1, 9):
                for st in (2, 4, 5):
                    for fr in (0, -20):
                        stp = st if ch in (1, 3, 5, 7) else (st * 2 + 1)
                        with contextlib.redirect_stdout(io.StringIO()):
                            b = A.staircase(ch, 1.0, stp, fr, 1.5 if ch in (1,3,5,7) else 2.0, profile=prof, seed=seed)
                        judge((prof, seed, ch, stp, fr), b, b.peak_kpa[ch - 1])
        elif what == "down":
            for ch in range(1, 9):
                for st in (4, 6, 11):
                    A.PROFILE[0] = None if prof == "default" else prof
                    b = A.Bench(seed)
                    i = ch - 1
                    b.channel(ch, 33.0); b.run(3.0)
                    k = 33.0
                    while k > -20:
                        k = max(-20.0, k - st)
                        b.channel(ch, k, mode=DEPRESSURIZE); b.run(1.5)
                    b.channel(ch, 30.0); b.run(3.0)
                    # and up again in small steps
                    k = 0.0
                    b.channel(ch, 0.0); b.run(1.0)
                    while k < 33:
                        k = min(33.0, k + 3); b.channel(ch, k); b.run(1.5)
                    b.run(2.0)
                    A.PROFILE[0] = None
                    judge((prof, seed, ch, st, "down"), b, b.peak_kpa[i])
        elif what == "stand":
            for dh in (1, 2):
                with contextlib.redirect_stdout(io.StringIO()):
                    b = A.stand_steps("1", 1.0, dh, 120, 142.9, 1.5, profile=prof, seed=seed)
                judge((prof, seed, "stand", dh), b, max(b.peak_kpa))
        elif what == "shared":
            import attacks11 as A11
            for ch, others in ((5, "678"), (7, "568"), (5, "7"), (1, "3"), (3, "1"), (1, "234"),
                               (6, "578")):
                for st in (5, 3, 8, 2):
                    b = A11.shared_stairs(ch, others, 1.0, st, None if prof == "default" else prof,
                                          seed)
                    judge((prof, seed, ch, others, st), b, max(b.peak_kpa))
        elif what == "ext":
            for tri in "AB":
                buf = io.StringIO()
                with contextlib.redirect_stdout(buf):
                    A.extension_test(1.0, "5", tri, profile=prof, seed=seed)
                s = buf.getvalue()
                n += 1
                fl = s.split("faults [")[1].split("]")[0]
                if any(int(x) for x in fl.split(",")) or "Abort" in s:
                    bad += 1; print("  FALSE ext", prof, seed, tri, s[:300])
                print("  ext", prof, seed, tri, s.split("true peak")[1][:20]); sys.stdout.flush()
print("%s %s %s: %d of %d false faults, worst %.1f" % (what, profs, seeds, bad, n, worst))
