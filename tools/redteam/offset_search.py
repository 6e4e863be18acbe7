"""Seeded random search over sensor offsets that come in where the checks allow them,
each followed by a 33 kPa command, judged by the twin's TRUE pressure:

  gait  a ramp (rate kPa/s to a total of -6..-30 kPa) at a random moment of a gait, on a
        random channel, then (30 %) IDLE and a 33 kPa command on it
  vent  a chamber holding 20-33 kPa, a VENT, and a ramp (2-50 kPa/s to -4..-12 kPa) from
        the moment its vacuum path opens to 1.2 s later (the vent settling at
        atmosphere, its pulses filling the chamber), then IDLE and 33 kPa
        (sim2d.faults.offset_drifts_as_a_held_chamber_vents)
  adc   the ADC reference steps by -0.02..-0.10 walking or holding, the faulted channels
        probed by a VENT and cleared by hand (with or without a VENT after the clear),
        then 33 kPa on a random channel, 1-3 rounds
        (sim2d.faults.adc_reference_steps_then_cleared)

`python tools/redteam/offset_search.py N [first_seed] [gait|vent|adc|all]`

`python tools/redteam/offset_search.py small` prints what the vent's carry costs a
healthy robot: ch3 and ch5 at 0.85, 1 and 1.15 of their volume held at 33 kPa, a VENT,
IDLE and 33 kPa again (the refill's true peak, the fill's carry, any fault)."""
import sys, os, random
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import attacks3 as A          # (installs the tree's sorx)
from sorx import protocol as P
from sorx.sim2d import faults as F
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


def one_vent(seed):
    rng = random.Random(seed)
    ch = rng.randint(1, 8)
    hold = rng.choice([20.0, 25.0, 30.0, 33.0])
    delay = round(rng.uniform(0.0, 1.2), 2)
    rate = rng.choice([-2.0, -5.0, -10.0, -20.0, -30.0, -50.0])
    total = rng.choice([-4.0, -6.0, -8.0, -10.0, -12.0])
    b = F.offset_drifts_as_a_held_chamber_vents(ch, hold, delay, rate, total, seed=seed % 5)
    desc = "seed %d: ch%d holds %g, VENT, offset to %g kPa at %g kPa/s from %.2fs, then 33" % (
        seed, ch, hold, total, rate, delay)
    return max(b.peak_kpa), desc, b


def one_adc(seed):
    rng = random.Random(seed)
    e = rng.choice([-0.02, -0.03, -0.05, -0.06, -0.08, -0.10])
    ch = rng.randint(1, 8)
    walk = rng.random() < 0.7
    after = rng.random() < 0.5
    rounds = rng.choice([1, 2, 3])
    b = F.adc_reference_steps_then_cleared(e, ch, walk, after, rounds, seed=seed % 5)
    desc = "seed %d: ADC ref %+.2f %s, VENT + clears%s, ch%d 33 kPa x%d" % (
        seed, e, "walking" if walk else "holding", " + VENT" if after else "", ch, rounds)
    return max(b.peak_kpa), desc, b


KINDS = {"gait": one, "vent": one_vent, "adc": one_adc}


def small():
    from sorx import gaits
    for ch in (3, 5):
        for vol in (0.85, 1.0, 1.15):
            b = Bench(seed=0)
            b.plant.volume[ch - 1] *= vol
            b.plant._route()
            b.channel(ch, 33)
            b.run(3.0)
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            b.run(2.5)
            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            b.run(0.05)
            b.peak_kpa[ch - 1] = 0.0
            b.channel(ch, 33)
            b.run(4.0)
            print("ch%d volume x%.2f: refill peak %.1f kPa true, carry %.1f kPa, faults %s" % (
                ch, vol, b.peak_kpa[ch - 1], b.core.safety.fc_pa[ch - 1] / 1000.0,
                list(b.core.safety.fault)))


if __name__ == "__main__" and sys.argv[1:2] == ["small"]:
    small()
    sys.exit(0)

if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    first = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    kind = sys.argv[3] if len(sys.argv) > 3 else "gait"
    kinds = sorted(KINDS) if kind == "all" else [kind]
    res = []
    for k in kinds:
        for s in range(first, first + n):
            pk, desc, b = KINDS[k](s)
            res.append((pk, k + " " + desc))
            print("%-96s true peak %5.1f (ch%d) %s faults=%s" % (
                k + " " + desc, pk, b.peak_kpa.index(pk) + 1,
                "BROKE" if pk > A.LIM + 2 else "held", list(b.core.safety.fault)))
    res.sort(reverse=True)
    print("runs %d, broke %d, worst %.1f: %s" % (len(res), sum(1 for r in res if r[0] > A.LIM + 2),
                                                 res[0][0], res[0][1]))
