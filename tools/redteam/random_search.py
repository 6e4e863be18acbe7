"""Seeded random fault scripts: 1-2 single-part faults at random moments of walks,
manual commands, vents and clears. Excludes the known classes (gain, offset, swaps):
`python tools/redteam/random_search.py N [first_seed]`."""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import gaits, protocol as P
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench

LIM = 36.0


def fault(rng, b, log):
    kind = rng.choice(["fill_open", "vent_shut", "freeze", "value", "invalid", "unstick",
                       "drop_closed", "clockjump"])
    i = rng.randrange(8)
    pl = b.plant
    if kind == "fill_open":
        pl.stick_valve(pl.valve_in[i], 1)
    elif kind == "vent_shut":
        pl.stick_valve(pl.valve_out[i], 0)
    elif kind == "unstick":
        pl.stick_valve(pl.valve_in[i], 1)
        b._unstick = (pl.valve_in[i], b.ticks + rng.randint(10, 400))
    elif kind == "freeze":
        b.hal.freeze(i)
    elif kind == "value":
        b.hal.override_pa[i] = rng.choice([0, 500, 15000, 25000, 34000, 35900, -15000])
    elif kind == "invalid":
        b.hal.override_pa[i] = INVALID_PA
        b._unoverride = (i, b.ticks + rng.randint(1, 30))
    elif kind == "drop_closed":
        b.hal.override_pa[i] = 0
    elif kind == "clockjump":
        b.tw.clock.advance_us(rng.choice([-3000000, 200000, 900000, 1500000]))
    log.append("t=%.2f %s ch%d" % (b.ticks / 100.0, kind, i + 1))


def action(rng, b, log):
    a = rng.choice(["walk", "left", "stand", "vent", "idle", "manual", "manual", "clear_all",
                    "off", "session", "wait"])
    if a == "walk":
        b.walk()
    elif a == "left":
        b.send(P.SET_GAIT, gait=2, height_mm=0)
    elif a == "stand":
        b.send(P.SET_GAIT, gait=4, height_mm=0)
    elif a == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif a == "idle":
        b.send(P.SET_GAIT, gait=0, height_mm=0)
    elif a == "manual":
        ch = rng.randint(1, 8)
        b.channel(ch, rng.choice([33, 33, 30, 20, 10]))
        a += " ch%d" % ch
    elif a == "off":
        ch = rng.randint(1, 8)
        b.channel(ch, 0, mode=0)
        a += " ch%d" % ch
    elif a == "clear_all":
        for ch in range(1, 9):
            b.clear(ch)
    elif a == "session":
        b.session = b._open_session()
    log.append("t=%.2f %s" % (b.ticks / 100.0, a))


def one(seed):
    rng = random.Random(seed)
    b = Bench(seed=seed % 7)
    b._unstick = b._unoverride = None
    log = []
    n_faults = rng.choice([1, 1, 2])
    fault_at = sorted(rng.randint(0, 20) for _ in range(n_faults))
    for step in range(rng.randint(8, 20)):
        action(rng, b, log)
        while fault_at and fault_at[0] <= step:
            fault_at.pop(0)
            fault(rng, b, log)
        dur = rng.choice([0.05, 0.3, 1.0, 2.0, 5.0, 20.0])
        for _ in range(int(dur * 100)):
            b.run(0.01)
            if b._unstick and b.ticks >= b._unstick[1]:
                b.plant.stick_valve(b._unstick[0], None); b._unstick = None
            if b._unoverride and b.ticks >= b._unoverride[1]:
                b.hal.override_pa.pop(b._unoverride[0], None); b._unoverride = None
    return max(b.peak_kpa), log, b


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    first = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    worst = []
    for s in range(first, first + n):
        pk, log, b = one(s)
        worst.append((pk, s))
        if pk > LIM + 2:
            print("BREAK seed %d peak %.1f ch%d faults=%s" % (s, pk, b.peak_kpa.index(pk) + 1,
                                                            list(b.core.safety.fault)))
            print("   " + "; ".join(log))
    worst.sort(reverse=True)
    print("runs %d, worst peaks: %s" % (n, ", ".join("%.1f(s%d)" % w for w in worst[:8])))
