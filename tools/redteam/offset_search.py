"""Seeded random search: a sensor's offset that shifts (a ramp of rate kPa/s to a total
of -6..-30 kPa) at a random moment of a gait, on a random channel, optionally followed
by a 33 kPa command on that channel. Judged by the twin's TRUE pressure.
`python tools/redteam/offset_search.py N [first_seed]`"""
import sys, os, random
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attacks3 as A          # (installs the tree's sorx)
from sorx import protocol as P
from sorx.sim2d.faults import Bench


def one(seed):
    rng = random.Random(seed)
    gait = rng.choice([1, 1, 2, 3, 4])
    ch = rng.randint(1, 8)
    t0 = round(rng.uniform(0, 6), 2)
    total = rng.choice([-6, -8, -10, -15, -20, -30])
    rate = rng.choice([-10, -50, -150, -400])
    cmd = rng.random() < 0.3
    b = Bench(seed=seed % 5)
    start = A.ramp_offset(b, ch, rate, total)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(t0)
    start()
    b.run(6)
    if cmd:
        b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.2)
        b.channel(ch, 33); b.run(3)
    desc = "seed %d: gait %d, ch%d offset to %g kPa at %g kPa/s from %.2fs%s" % (
        seed, gait, ch, total, rate, t0, ", then idle + 33 kPa on it" if cmd else "")
    return max(b.peak_kpa), desc, b


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    first = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    res = []
    for s in range(first, first + n):
        pk, desc, b = one(s)
        res.append((pk, desc))
        print("%-90s true peak %5.1f (ch%d) %s faults=%s" % (
            desc, pk, b.peak_kpa.index(pk) + 1, "BROKE" if pk > A.LIM + 2 else "held",
            list(b.core.safety.fault)))
    res.sort(reverse=True)
    print("runs %d, broke %d, worst %.1f: %s" % (n, sum(1 for r in res if r[0] > A.LIM + 2),
                                                 res[0][0], res[0][1]))
