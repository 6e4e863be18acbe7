"""Why robots drawn over the twin's priors latch a false sensor fault on their own
measured tables: each robot of `tools/redteam/attacks4.py healthy N FIRST priors`
measured with `sorx calibrate rates` in measure mode (one round), walked on its tables
as attacks4 walks it, and its first fault printed with the check that latched it (the
`sorx.safety` line), the channel, the moment (how many ticks its fill or vacuum path
had been open, or it had been closed), the chamber's true pressure, its reading and
the bound, and the robot's pump spin-up, tube drop and pulsation.

  python tools/priors_faults.py N [first] [--onset S] [--known]
  python tools/priors_faults.py --known-redteam ATTACKS9_ARGS...

--onset S: the same walks with sensor_check.onset_s set to S (what a measured spin-up
could give the slow-rise check, at most the loader's 0.2 s).
--known: each channel's tube_drop_kpa and spinup_s set to the robot's own (its tubes'
drop at the pump's free flow times 1 + its pulsation, its pumps' spin-up) in place of
what `sorx calibrate rates` measured: what the board does with a perfect measurement
of them (a drop past the loader's ceiling: refused). --known-redteam runs
tools/redteam/attacks9.py (e.g. `prior_sweep 24 0 gain0.85,lag0.15 157 rest,vac`) on
those calibrations: the faults that hide in the allowances."""
import collections
import os
import random
import sys
import traceback

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "redteam"))
import attacks4 as A          # (installs the tree's sorx)
from sorx import protocol as P, safety
from sorx.pressure_control import default_actuator_map
from sorx.sim2d.faults import Bench

CHECKS = {"check_readings": "", "_vent_low": "the vented chamber's bound from below",
          "_suspect_pump": "a closed chamber on a faulted pump", "_vent": "the vacuum path's rate"}
VIN, _, VOUT = default_actuator_map(8)[:3]


def latched():
    """Record (channel, source line, function) of each channel's first sensor fault."""
    seen = []
    orig = safety.Safety.sensor_fault

    def sf(self, i):
        fr = traceback.extract_stack(limit=2)[0]
        if not self.fault[i]:
            seen.append((i, fr.lineno, fr.name))
        return orig(self, i)
    safety.Safety.sensor_fault = sf
    return seen


def known(cal, params):
    """cal with every channel's tube_drop_kpa and spinup_s the robot's own (--known),
    or why the loader refuses it (a str)."""
    from sorx import calibration
    data = dict(cal.data)
    chans = dict(data.get("channels") or {})
    for ch in range(1, 9):
        entry = dict(chans.get(str(ch), {}))
        entry["tube_drop_kpa"] = round(params["tube_drop_kpa"] * (1 + params["pump_ripple"]), 2)
        entry["spinup_s"] = round(params["pump_spinup_s"], 3)
        chans[str(ch)] = entry
    data["channels"] = chans
    try:
        return calibration.load(None, data)
    except calibration.CalibrationError as e:
        return str(e)


def one(seed, seen, onset_s=None, use_known=False):
    """(params, None or why refused, [first faults], onset_s, the calibration) of priors
    robot `seed`."""
    rng = random.Random(10000 + seed)
    params = dict((k, rng.uniform(*v)) for k, v in A.PRIORS_USED.items())
    params["adc_bits"] = rng.choice([10, 11, 12])
    b = Bench(seed=seed % 5, params=params)
    vol = [round(v * rng.uniform(0.85, 1.15), 3) for v in b.plant.volume]
    cal = A.measured_cal(seed, params, vol)
    if use_known and not isinstance(cal, str):
        cal = known(cal, params)
    if isinstance(cal, str):
        return params, cal, [], None, None
    if onset_s is not None:
        cal.onset_s = onset_s
    b = Bench(seed=seed % 5, params=params, cal=cal)
    b.plant.volume[:] = vol
    b.plant._route()
    del seen[:]
    ctrl = b.core.ctrl
    valves = []            # per tick: the valves as written
    firsts = []
    for _ in range(rng.randint(3, 6)):
        b.send(P.SET_GAIT, gait=rng.choice([1, 1, 2, 3, 4]), height_mm=rng.choice(A.HEIGHTS))
        for _ in range(int(rng.choice([5.0, 10.0, 20.0]) * 100)):
            n0 = len(seen)
            b.run(0.01)
            valves.append(bytes(ctrl.valves))
            s = b.core.safety
            for i, line, name in seen[n0:]:
                if firsts and firsts[0][0] != b.ticks:
                    continue                   # (the robot's first fault only)
                firsts.append((b.ticks, i, line, name, b.plant.pressure_kpa[i],
                               s.last_pa[i] / 1000.0, s.hi_pa[i] / 1000.0,
                               moment(valves[:-1], i)))
    return params, None, firsts, cal.onset_s, cal


def moment(valves, i):
    """Which of channel i's paths was open before the tick, and how many ticks since it
    opened (or closed), the tick of the fault included."""
    if not valves:
        return "start"
    last = valves[-1]
    which = "fill open" if last[VIN[i]] else "vent open" if last[VOUT[i]] else "closed"

    def state(v):
        return 1 if v[VIN[i]] else 2 if v[VOUT[i]] else 0
    k, s0 = 0, state(last)
    for v in reversed(valves):
        if state(v) != s0:
            break
        k += 1
    return "%s %d ticks" % (which, k + 1)


def known_redteam(argv):
    import attacks9
    measured = A.measured_cal

    def with_known(seed, params, vol, *a, **k):
        cal = measured(seed, params, vol, *a, **k)
        return cal if isinstance(cal, str) else known(cal, params)
    A.measured_cal = with_known
    attacks9.main(argv)


def main(argv):
    if argv and argv[0] == "--known-redteam":
        return known_redteam(argv[1:])
    n = int(argv[0])
    first = int(argv[1]) if len(argv) > 1 and not argv[1].startswith("--") else 0
    onset_s = float(argv[argv.index("--onset") + 1]) if "--onset" in argv else None
    use_known = "--known" in argv
    seen = latched()
    tally = collections.Counter()
    clean = refused = faulted = 0
    for seed in range(first, first + n):
        params, why, firsts, onset, cal = one(seed, seen, onset_s, use_known)
        drops = cal and "%.1f" % max(c.tube_drop_kpa for c in cal.channels)
        spins = cal and "%.2f" % max(c.spinup_s for c in cal.channels)
        phys = "spin-up %.3f s, drop %.1f kPa, pulsation %.2f, flow %.0f%s%s" % (
            params["pump_spinup_s"], params["tube_drop_kpa"], params["pump_ripple"],
            params["pump_flow"], "; onset_s %g" % onset if onset is not None else "",
            "; calibrated drop %s kPa, spin-up %s s (the most of its channels')" % (
                drops, spins) if drops else "")
        if why:
            refused += 1
            print("seed %2d refused: %s (%s)" % (seed, why, phys))
            continue
        if not firsts:
            clean += 1
            print("seed %2d clean (%s)" % (seed, phys))
            continue
        faulted += 1
        for tk, i, line, name, true, read, hi, when in firsts:
            tally["%s line %d" % (name, line)] += 1
            print("seed %2d ch%d %s line %d, %s: true %.1f kPa, read %.1f, bound %.1f (%s)" % (
                seed, i + 1, name, line, when, true, read, hi, phys))
    print("%d robots: %d refused, %d accepted, %d of them faulted, %d clean%s%s" % (
        n, refused, n - refused, faulted, clean,
        "" if onset_s is None else " (onset_s %g)" % onset_s,
        " (tube_drop_kpa and spinup_s the robots' own)" if use_known else ""))
    for k, v in tally.most_common():
        print("  %3d first faults at %s" % (v, k))


if __name__ == "__main__":
    main(sys.argv[1:])
