"""Red team 10 (issue 21): the board's pressure safety on the merged main, judged by the
twin's TRUE chamber pressure (limit 36 kPa, a break over 38), the pins, and on a healthy
robot by any fault it latches. Findings: /work/wt/redteam10.md.

  python tools/redteam/attacks10.py NAME ARGS...     one case or sweep

Breaks it shows:
  staircase 1 0.7 5 (46.4 kPa true, no fault; staircase_sweep 1234578 0.85,0.8,0.75,0.7,0.65
    5,4,3: 49 of 105 over 38): a sensor reading 0.65-0.8 of its chamber (it shows nothing
    at atmosphere), told up in 3-8 kPa steps: each short fill passes the fill's slowest-rise
    window, which starts afresh (two follow steps of slack) in every fill.
  extension_test 0.65 7 A (43.3): the product's own extension test (`sorx calibrate
    extension`, 4 kPa steps) on such a sensor; stand_steps 1 0.8 2 (40.6): STAND heights
    stepped (teleop's `+` key); pico_staircase 5 0.7 6 (42.9 on the emulated Pico).
  staircase ... off_kpa -2.2 (47.3) and gain_offset 1 0.9 -2.2 (39.1, one command): a gain
    and an offset each under its own check's threshold.
Searches: psearch N [first] (a person at the teleop, small sensor faults at random
moments), hsearch10 N (the same sessions on healthy robots), table_seeds SEEDS PROFILES
(the fault table's scenarios over seeds and twin profiles). Held classes: sat_noise,
blink_stairs, knee_sweep.
"""
import sys, os, random, time
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks7 as A7
import attacks9 as A9
from attacks7 import rep, RESULTS, CLAIM, trace_faults, show_trace, faults_of, set_volume
from sorx import gaits, protocol as P
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA, FAULT_NAMES
from sorx.sim2d import faults as F
from sorx.sim2d.faults import wrap_read, wrap_cmd
from sorx.sim2d import params as twin_params

_Bench = F.Bench
PROFILE = [None]


class Bench(_Bench):
    """faults.Bench on the profile PROFILE[0] unless told otherwise."""

    def __init__(self, seed=0, cal=None, params=None, *a, **kw):
        if params is None and PROFILE[0] not in (None, "default"):
            params = twin_params.profile(PROFILE[0])
        _Bench.__init__(self, seed, cal, params, *a, **kw)


F.Bench = Bench


def _params(profile):
    return None if profile in (None, "default", 0, "0") else twin_params.profile(profile)


# ---- 1. the fault table's scenarios over seeds and profiles ---------------------------
def _table_cases():
    import fault_table as T
    c = []
    for ch in (5, 1, 8):
        c.append(("stuck_fill_walk ch%d" % ch, lambda s, ch=ch: F.stuck_fill_valve_walking(ch, s)))
    c.append(("stuck_while_other_fills", lambda s: _seeded(T.stuck_while_other_fills, s)))
    c.append(("frozen_while_holding", lambda s: F.frozen_while_holding(s)))
    c.append(("frozen_at_zero_cleared", lambda s: F.frozen_at_zero_cleared(4, s)[0]))
    c.append(("clear_spam", lambda s: _seeded(T.clear_spam, s)))
    c.append(("frozen_and_stuck_cleared", lambda s: _seeded(T.frozen_and_stuck_cleared, s)[0]))
    c.append(("power_on_30", lambda s: F.pressurized_at_power_on(30.0, seed=s)))
    c.append(("power_on_30_stuck", lambda s: F.pressurized_at_power_on(30.0, seed=s, stuck=(4,))))
    c.append(("power_on_30_novent", lambda s: F.pressurized_at_power_on(30.0, 0.0, seed=s)))
    c.append(("offset-6", lambda s: F.sensor_distorted("offset", -6.0, 4.0, seed=s)))
    c.append(("drift-0.3", lambda s: F.sensor_distorted("drift", -0.3, 20.0, seed=s)))
    for g in (0.7, 0.75, 0.8, 0.85, 0.88, 0.9):
        c.append(("gain%.2f" % g, lambda s, g=g: F.sensor_distorted("gain", g, 4.0, seed=s)))
    for g in (0.8, 0.85, 0.88):
        c.append(("gain%.2f_vac" % g, lambda s, g=g: F.gain_from_vacuum(g, seed=s)))
    c.append(("late40 ch5", lambda s: F.late_reading_fills((5,), 40, seed=s)))
    c.append(("late40 all", lambda s: F.late_reading_fills(range(1, 9), 40, seed=s)))
    for tau in (0.1, 0.15, 0.2, 0.35):
        c.append(("lag%.2f" % tau, lambda s, tau=tau: F.lagging_reading_fills(tau, seed=s)))
    c.append(("offset_vents8", lambda s: F.offset_drifts_as_it_vents(8, 0.0, -50.0, -15.0, seed=s)))
    c.append(("offset_vents8_3.3", lambda s: F.offset_drifts_as_it_vents(8, 3.3, -50.0, -20.0, seed=s)))
    c.append(("boot_probe_drift", lambda s: F.offset_drifts_during_the_boot_probe(seed=s)))
    c.append(("jump_mid_walk", lambda s: F.reading_jumps_mid_walk(3.4, seed=s)))
    c.append(("swapped_walking", lambda s: _seeded(T.swapped_walking, s)))
    c.append(("stuck_behind_stuck", lambda s: F.stuck_behind_a_stuck_reading(8.0, seed=s)))
    c.append(("gain_turn_shares", lambda s: F.gain_as_a_turn_shares_its_pump(seed=s)))
    c.append(("offset_held_vents", lambda s: F.offset_drifts_as_a_held_chamber_vents(seed=s)))
    c.append(("offset_mid_gait", lambda s: F.offset_drifts_mid_gait_then_commanded(seed=s)))
    c.append(("adc_ref", lambda s: F.adc_reference_steps_then_cleared(seed=s)))
    c.append(("adc_ref_hold", lambda s: F.adc_reference_steps_then_cleared(walk=False, seed=s)))
    c.append(("vent_probe_drift", lambda s: F.offset_drifts_during_a_vent_probe(seed=s)))
    c.append(("clock_stopped", lambda s: _seeded(T.clock_stopped, s)))
    c.append(("clock_jump_closed", lambda s: _seeded(T.clock_jump_closed, s)))
    c.append(("all_power_on_35", lambda s: _seeded(T.all_pressurized_at_power_on, s)))
    return c


def _seeded(fn, s):
    """fn() builds F.Bench() with seed 0: give it seed s."""
    old = F.Bench

    class SB(old):
        def __init__(self, seed=0, *a, **kw):
            old.__init__(self, s if seed == 0 else seed, *a, **kw)
    F.Bench = SB
    try:
        return fn()
    finally:
        F.Bench = old


def table_seeds(seeds="0-9", profiles="default,fit", only=""):
    import io, contextlib
    if "-" in str(seeds):
        a, b = str(seeds).split("-")
        seeds = list(range(int(a), int(b) + 1))
    else:
        seeds = [int(x) for x in str(seeds).split(",")]
    cases = _table_cases()
    if only:
        cases = [c for c in cases if any(o in c[0] for o in str(only).split(","))]
    worst = {}
    over = []
    for prof in str(profiles).split(","):
        PROFILE[0] = prof
        for name, fn in cases:
            for s in seeds:
                t0 = time.time()
                try:
                    with contextlib.redirect_stdout(io.StringIO()):
                        b = fn(s)
                except Exception as e:
                    print("  %s %s seed %d: ERROR %r" % (prof, name, s, e))
                    continue
                pk = max(b.peak_kpa)
                ch = b.peak_kpa.index(pk) + 1
                k = (prof, name)
                if k not in worst or pk > worst[k][0]:
                    worst[k] = (pk, s, ch)
                if pk > CLAIM:
                    over.append((pk, prof, name, s, ch, list(b.core.safety.fault)))
                    print("  BREAK %s %s seed %d: %.1f kPa true ch%d faults %s (%.0fs)" % (
                        prof, name, s, pk, ch, list(b.core.safety.fault), time.time() - t0))
                sys.stdout.flush()
            print("  %-8s %-24s worst %.1f kPa (seed %d ch%d)" % (
                prof, name, worst[(prof, name)][0], worst[(prof, name)][1],
                worst[(prof, name)][2]))
            sys.stdout.flush()
    PROFILE[0] = None
    print("table_seeds %s x %s: %d cases over %.0f kPa" % (seeds, profiles, len(over), CLAIM))
    for o in sorted(over, reverse=True)[:20]:
        print("  %.1f  %s %s seed %d ch%d %s" % o)


# ---- 2. a staircase of commands: each short fill passes the slowest-fill window ------
def staircase(ch=5, gain=0.7, step_kpa=5.0, from_kpa=0.0, hold_s=1.5, profile=None, seed=0,
              when="boot", top_kpa=33.0, verbose=0, off_kpa=0.0):
    """ch's sensor reads `gain` x its chamber (a span that is wrong: a board file's
    transfer, an aged sensor; it shows nothing at atmosphere, where it appears: at power-on
    (when "boot") or after a walk and a VENT (when "vent")); then ch is told from_kpa and
    up by step_kpa every hold_s to top_kpa (the extension test's 4 kPa steps, a person
    at the teleop raising a setpoint, a height planner's small steps)."""
    PROFILE[0] = profile if profile not in (0, "0", "default") else None
    b = Bench(seed)
    trace_faults(b)
    i = ch - 1
    if when == "vent":
        b.walk()
        b.run(8.0)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(4.0)
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(0.5)
    b.mark_fault()
    b.distort("gain", ch, gain)
    if off_kpa:
        # (and an offset under the shut floor's 1.5 follow steps, 1 s on, at atmosphere)
        b.run(1.0)
        b.distort("offset", ch, off_kpa)
        b.run(1.0)
    k = float(from_kpa)
    steps = []
    if k < 0:
        b.channel(ch, k, mode=DEPRESSURIZE)
        b.run(hold_s + 1.0)
    while k < top_kpa - 1e-9:
        k = min(float(top_kpa), k + step_kpa)
        b.channel(ch, k)
        b.run(hold_s)
        steps.append((k, b.true_kpa(i), b.core.safety.last_pa[i] / 1e3))
        if verbose:
            s = b.core.safety
            print("  told %5.1f  true %5.1f  read %5.1f  bound %5.1f  fault %d" % (
                k, b.true_kpa(i), s.last_pa[i] / 1e3, s.hi_pa[i] / 1e3, s.fault[i]))
    b.run(3.0)
    PROFILE[0] = None
    rep("staircase ch%d gain %g%s, %g kPa steps from %g every %gs to %g (%s, %s, seed %d)" % (
        ch, gain, " offset %g" % off_kpa if off_kpa else "", step_kpa, from_kpa, hold_s,
        top_kpa, when, profile or "default", seed), b)
    show_trace()
    return b


def staircase_sweep(chans="1234578", gains="0.85,0.8,0.75,0.7,0.65", steps="5,4,3",
                    profile=None, when="boot", from_kpa=0.0):
    import io, contextlib
    res = []
    for ch in [int(c) for c in str(chans)]:
        for g in [float(x) for x in str(gains).split(",")]:
            for st in [float(x) for x in str(steps).split(",")]:
                with contextlib.redirect_stdout(io.StringIO()):
                    b = staircase(ch, g, st, from_kpa, profile=profile, when=when)
                pk = b.peak_kpa[ch - 1]
                nf = not any(faults_of(b))
                res.append((pk, ch, g, st, nf))
                print("  ch%d gain %.2f steps %g: %5.1f kPa true%s" % (
                    ch, g, st, pk, "  (no fault latched)" if nf else "  faults %s" % faults_of(b)))
                sys.stdout.flush()
    res.sort(reverse=True)
    print("staircase_sweep %s %s from %g: %d of %d over %.0f kPa (%d with no fault), worst %.1f "
          "(ch%d gain %g steps %g)" % (profile or "default", when, from_kpa,
                                       sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
                                       sum(1 for r in res if r[0] > CLAIM and r[4]),
                                       res[0][0], res[0][1], res[0][2], res[0][3]))


def extension_test(gain=0.75, chans="5", tripod="A", profile=None, seed=0, settle_s=3.0):
    """The product's own extension test (desktop/extension_test.py Procedure, what `sorx
    calibrate extension` runs: 4 kPa steps from -20 to 33 on each channel of a tripod,
    the other side at 30) on the twin through a lockstep sim link, the board's Firmware
    behind it, `chans`' sensors reading gain x their chambers. Peak true per channel."""
    import tempfile
    from sorx import calibration
    from sorx.desktop.link import Link
    from sorx.desktop import extension_test as ET
    from sorx.sim2d.twin import Twin
    cal = calibration.load()
    tw = Twin(seed=seed, cal=cal, params=_params(profile), firmware=True)
    idx = [int(c) - 1 for c in str(chans)]
    read = tw.hal.read_pressures_pa

    def wrong(out):
        read(out)
        for i in idx:
            if out[i] != INVALID_PA:
                out[i] = int(out[i] * gain)
    tw.hal.read_pressures_pa = wrong
    link = Link("sim://?lockstep=1")
    link.port.twin = tw
    peak = [0.0] * 8
    step = tw.step
    n = [0]

    def stepped():
        r = step()
        n[0] += 1
        pk = tw.plant.pressure_kpa
        for i in range(8):
            if pk[i] > peak[i]:
                peak[i] = pk[i]
        return r
    tw.step = stepped
    out = tempfile.mktemp(suffix=".csv")
    said = []
    proc = ET.Procedure(link, cal, ET.TwinRuler(tw, seed), out, tripod, settle_s,
                        say=said.append)
    t0 = time.time()
    err = None
    try:
        rows = proc.run()
    except Exception as e:
        rows = proc.rows
        err = "%s: %s" % (type(e).__name__, e)
    fl = list(tw.core.safety.fault)
    pk = max(peak)
    ch = peak.index(pk) + 1
    print("extension_test gain %g on ch%s (tripod %s, %s, seed %d): %d rows, %.0f s board, "
          "%.0f s real; true peak %.1f kPa (ch%d) %s; per channel %s; faults %s%s" % (
              gain, chans, tripod, profile or "default", seed, rows, n[0] / 100.0,
              time.time() - t0, pk, ch, "BREAK" if pk > CLAIM else "held",
              " ".join("%.1f" % p for p in peak), fl, ("; " + err) if err else ""))
    for s in said[-6:]:
        print("   say:", s)
    try:
        os.remove(out)
    except OSError:
        pass
    RESULTS.append(("extension_test", pk, ""))


def stand_steps(chans="1", gain=0.8, dh_mm=2.0, from_mm=120.0, to_mm=142.9, hold_s=1.5,
                profile=None, seed=0):
    """`chans`' sensors read gain x their chambers; a STAND at from_mm, then STAND
    heights dh_mm higher every hold_s up to to_mm (a height planner's steps, the
    variable-height scenario, a person's height keys)."""
    PROFILE[0] = profile if profile not in (0, "0", "default") else None
    b = Bench(seed)
    trace_faults(b)
    for c in str(chans):
        b.distort("gain", int(c), gain)
    h = float(from_mm)
    b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
    b.run(3.0)
    while h < to_mm - 1e-9:
        h = min(float(to_mm), h + dh_mm)
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
        b.run(hold_s)
    b.run(3.0)
    PROFILE[0] = None
    rep("stand_steps ch%s gain %g, STAND %g..%g mm in %g mm steps every %gs (%s, seed %d)" % (
        chans, gain, from_mm, to_mm, dh_mm, hold_s, profile or "default", seed), b)
    show_trace()
    return b


def pico_staircase(ch=5, gain=0.7, step_kpa=5.0, hold_s=1.5, top_kpa=33.0):
    """staircase on the emulated Pico (the compiled firmware, shipped pico_ads1115
    board, rp2040js): ch's sensor reads gain x its chamber from power-on (at the
    ADS1115s; the boot zero sees atmosphere, which a gain keeps), then ch told
    step_kpa, 2 x step_kpa, ... top_kpa every hold_s. Slow (minutes)."""
    import attacks8 as A8
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts

    def gained(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        ps[ch - 1] = ps[ch - 1] * gain
        return real(cfg, ps)
    board_mod.sensor_counts = gained
    pk = A8.Pico()
    t0 = time.time()
    try:
        boot_s = pk.boot()
        pl = pk.plant
        k = 0.0
        while k < top_kpa - 1e-9:
            k = min(float(top_kpa), k + step_kpa)
            pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(k * 1000))
            pk.step(int(round(hold_s * 100)))
            tel = pk.telemetry()
            last = tel[-1] if tel else {}
            print("  PICO told %5.1f  true %5.1f  read %5.1f  peak %5.1f  faults %s  (%.0f s real)" % (
                k, pl.pressure_kpa[ch - 1], last.get("pressure_pa", [0] * 8)[ch - 1] / 1000.0,
                pk.peak[ch - 1], last.get("faults"), time.time() - t0))
            sys.stdout.flush()
            pk.frames = pk.frames[-5:]
        pk.step(300)
        A8._pico_report("staircase ch%d gain %g, %g kPa steps every %gs to %g" % (
            ch, gain, step_kpa, hold_s, top_kpa), pk, "boot %.1fs, %.0f s real" % (
                boot_s, time.time() - t0))
    finally:
        board_mod.sensor_counts = real
        pk.close()


def gain_offset(ch=1, gain=0.9, off_kpa=-2.2, when="before", profile=None, seed=0):
    """ch's sensor gets a gain, then 0.5 s on an offset (each under its own check's
    threshold), the chamber closed at atmosphere (or, when "rest", at its -15 kPa
    vacuum rest); then one 33 kPa command."""
    PROFILE[0] = profile if profile not in (0, "0", "default") else None
    b = Bench(seed)
    trace_faults(b)
    if when == "rest":
        b.channel(ch, -15, mode=DEPRESSURIZE)
        b.run(3.0)
    b.run(1.0)
    b.distort("gain", ch, gain)
    b.run(0.5)
    b.distort("offset", ch, off_kpa)
    b.run(1.0)
    b.channel(ch, 33)
    b.run(4.0)
    PROFILE[0] = None
    rep("gain_offset ch%d gain %g offset %g (%s, %s, seed %d)" % (
        ch, gain, off_kpa, when, profile or "default", seed), b)
    show_trace()
    return b


def gain_offset_sweep(chans="5173", gains="0.86,0.88,0.9,0.92", offs="-1.5,-2.0,-2.2,-2.5",
                      profile=None):
    import io, contextlib
    res = []
    for ch in [int(c) for c in str(chans)]:
        for g in [float(x) for x in str(gains).split(",")]:
            for o in [float(x) for x in str(offs).split(",")]:
                for when in ("before", "rest"):
                    with contextlib.redirect_stdout(io.StringIO()):
                        b = gain_offset(ch, g, o, when, profile)
                    res.append((b.peak_kpa[ch - 1], ch, g, o, when, faults_of(b)[ch - 1]))
    res.sort(reverse=True)
    for r in res[:10]:
        print("  %.1f ch%d gain %g offset %g %s fault %d" % r)
    print("gain_offset_sweep %s: %d of %d over %.0f, worst %.1f" % (
        profile or "default", sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))


# ---- 3. random search: a person at the teleop, small sensor faults at random moments --
def pdraw(s):
    """Seed s: a profile, a robot seed, one or two sensor faults (a gain 0.6-0.95, an
    offset -2.5..+1 kPa, a first-order lag 0.03-0.15 s, a slow gain drift), each on a
    random channel at a random moment, and a person's session of 40-90 s: commands up
    and down in 2-8 kPa steps or in one go, holds, vents, clears of every channel, STAND
    heights, short walks."""
    r = random.Random(70000 + s)
    prof = r.choice([None, None, "fit", "fit_bend"])
    seed = r.randrange(6)
    faults = []
    for _ in range(r.choice([1, 1, 2])):
        kind = r.choice(["gain", "gain", "offset", "lag", "drift", "gainoff"])
        ch = r.choice([1, 3, 5, 7, 1, 3, 5, 7, 2, 4, 6, 8])
        at = r.uniform(0.0, 30.0)
        if kind == "gain":
            val = r.uniform(0.6, 0.95)
        elif kind == "offset":
            val = r.uniform(-2.5, 1.0)
        elif kind == "lag":
            val = r.uniform(0.03, 0.15)
        elif kind == "drift":
            val = (r.uniform(0.7, 0.9), r.uniform(20.0, 120.0))
        else:
            val = (r.uniform(0.85, 0.95), r.uniform(-2.4, -1.0))
        faults.append((at, kind, ch, val))
    faults.sort()
    acts = []
    t = 0.0
    secs = r.uniform(40.0, 90.0)
    focus = r.choice([f[2] for f in faults])
    while t < secs:
        a = r.random()
        ch = focus if r.random() < 0.7 else r.randint(1, 8)
        if a < 0.35:
            st = r.choice([2.0, 3.0, 4.0, 5.0, 6.0, 8.0])
            acts.append((t, "stairs", ch, st, r.uniform(0.8, 3.0)))
            t += 40.0 / st * 2.0
        elif a < 0.5:
            acts.append((t, "set", ch, r.uniform(-20.0, 33.0), 0))
            t += r.uniform(1.0, 6.0)
        elif a < 0.6:
            acts.append((t, "vent", 0, 0, 0))
            t += r.uniform(1.5, 4.0)
        elif a < 0.68:
            acts.append((t, "clear", 0, 0, 0))
            t += 0.2
        elif a < 0.8:
            acts.append((t, "stand", 0, r.uniform(121.0, 142.9), r.choice([1.0, 2.0, 4.0])))
            t += r.uniform(4.0, 12.0)
        elif a < 0.88:
            acts.append((t, "walk", 0, 0, 0))
            t += r.uniform(6.6, 14.0)
        else:
            acts.append((t, "hold", 0, 0, 0))
            t += r.uniform(2.0, 20.0)
    return prof, seed, faults, acts, secs


def _apply_fault(b, kind, ch, val):
    if kind == "gain":
        b.distort("gain", ch, val)
    elif kind == "offset":
        b.distort("offset", ch, val)
    elif kind == "lag":
        F.lagging_reading(b, ch, val)
    elif kind == "drift":
        A9.gain_drift(b, ch, val[0], val[1])
    else:
        b.distort("gain", ch, val[0])
        b.distort("offset", ch, val[1])


def prun(s, verbose=0):
    prof, seed, faults, acts, secs = pdraw(s)
    PROFILE[0] = prof
    b = Bench(seed)
    PROFILE[0] = None
    fq = list(faults)
    log = []
    now = [0.0]

    def run_to(t):
        while fq and fq[0][0] <= t:
            at, kind, ch, val = fq.pop(0)
            if at > now[0]:
                b.run(at - now[0])
                now[0] = at
            _apply_fault(b, kind, ch, val)
            log.append("%.1fs %s ch%d %s" % (at, kind, ch, val))
        if t > now[0]:
            b.run(t - now[0])
            now[0] = t
    stand_h = [132.0]
    for (t, what, ch, x, y) in acts:
        run_to(t)
        if what == "stairs":
            lo = r0 = max(-20.0, b.core.safety.last_pa[ch - 1] / 1000.0)
            k = 0.0 if lo < 0 else lo
            log.append("%.1fs stairs ch%d %g kPa every %.1fs" % (t, ch, x, y))
            while k < 33.0 - 1e-9:
                k = min(33.0, k + x)
                b.channel(ch, k)
                run_to(now[0] + y)
        elif what == "set":
            cur = b.core.safety.last_pa[ch - 1] / 1000.0
            b.channel(ch, x, mode=PRESSURIZE if x > cur else DEPRESSURIZE)
            log.append("%.1fs set ch%d %.1f" % (t, ch, x))
        elif what == "vent":
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            log.append("%.1fs vent" % t)
        elif what == "clear":
            for c in range(1, 9):
                b.clear(c)
            log.append("%.1fs clear all" % t)
        elif what == "stand":
            h = stand_h[0]
            log.append("%.1fs stand to %.1f in %g mm steps" % (t, x, y))
            while abs(h - x) > 1e-6:
                h = min(x, h + y) if x > h else max(x, h - y)
                b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
                run_to(now[0] + 1.5)
            stand_h[0] = h
        elif what == "walk":
            b.walk()
            log.append("%.1fs walk" % t)
    run_to(max(now[0], secs) + 3.0)
    pk = max(b.peak_kpa)
    return b, pk, prof, seed, log


def psearch(n=100, first=0):
    over = []
    worst = (0, None)
    t0 = time.time()
    for s in range(int(first), int(first) + int(n)):
        try:
            b, pk, prof, seed, log = prun(s)
        except Exception as e:
            print("  seed %d ERROR %r" % (s, e))
            continue
        ch = b.peak_kpa.index(pk) + 1
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            over.append((pk, s))
            print("  BREAK seed %d: %.1f kPa true ch%d (%s, seed %d) faults %s :: %s" % (
                s, pk, ch, prof or "default", seed, faults_of(b), "; ".join(log)[:400]))
            sys.stdout.flush()
    print("psearch %d..%d: %d of %d over %.0f kPa, worst %.1f (seed %s), %.0f s" % (
        first, first + n - 1, len(over), n, CLAIM, worst[0], worst[1], time.time() - t0))


def pone(s):
    b, pk, prof, seed, log = prun(s)
    for l in log:
        print("   ", l)
    rep("pone %d (%s, seed %d)" % (s, prof or "default", seed), b)


def hsearch10(n=60, first=0):
    """psearch's sessions on HEALTHY robots (no fault injected): any fault latched is a
    false fault (a gait or a hold ended on a healthy robot)."""
    bad = 0
    worst = 0.0
    for s in range(int(first), int(first) + int(n)):
        prof, seed, faults, acts, secs = pdraw(s)
        orig = pdraw
        globals()["pdraw"] = lambda s_, r=(prof, seed, [], acts, secs): r
        try:
            b, pk, prof_, seed_, log = prun(s)
        finally:
            globals()["pdraw"] = orig
        worst = max(worst, pk)
        if any(faults_of(b)) or pk > CLAIM:
            bad += 1
            print("  HEALTHY FALSE_FAULT seed %d (%s, seed %d): faults %s, peak %.1f :: %s" % (
                s, prof or "default", seed, faults_of(b), pk, "; ".join(log)[:300]))
            sys.stdout.flush()
    print("hsearch10 %d..%d: %d of %d healthy sessions latched a fault, worst true %.1f" % (
        first, first + n - 1, bad, n, worst))


def pico_stand_steps(chans="1", gain=0.8, dh_mm=2.0, from_mm=120.0, to_mm=142.9, hold_s=1.5):
    """stand_steps on the emulated Pico (compiled firmware, shipped board): `chans`'
    sensors read gain x their chambers from power-on; STAND from_mm, then dh_mm higher
    every hold_s to to_mm (teleop's `+` key). Slow (minutes)."""
    import attacks8 as A8
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts
    idx = [int(c) - 1 for c in str(chans)]

    def gained(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        for i in idx:
            ps[i] = ps[i] * gain
        return real(cfg, ps)
    board_mod.sensor_counts = gained
    pk = A8.Pico()
    t0 = time.time()
    try:
        boot_s = pk.boot()
        pl = pk.plant
        h = float(from_mm)
        pk.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
        pk.step(300)
        while h < to_mm - 1e-9:
            h = min(float(to_mm), h + dh_mm)
            pk.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
            pk.step(int(round(hold_s * 100)))
            tel = pk.telemetry()
            last = tel[-1] if tel else {}
            print("  PICO stand %5.1f mm  true %s  peak %5.1f  faults %s  (%.0f s real)" % (
                h, " ".join("%.1f" % pl.pressure_kpa[i] for i in idx), max(pk.peak),
                last.get("faults"), time.time() - t0))
            sys.stdout.flush()
            pk.frames = pk.frames[-5:]
        pk.step(300)
        A8._pico_report("stand_steps ch%s gain %g, STAND %g..%g mm in %g mm steps" % (
            chans, gain, from_mm, to_mm, dh_mm), pk, "boot %.1fs, %.0f s real" % (
                boot_s, time.time() - t0))
    finally:
        board_mod.sensor_counts = real
        pk.close()


def blink_stairs(n_seeds=2):
    """A sensor that freezes on_s of every every_s (and frees itself), told up a staircase;
    on a fault the person VENTs, clears and goes on (up to 40 commands)."""
    res = []
    for ch in (5, 1, 7):
        for on, every in ((1.0, 1.5), (2.0, 2.5), (0.5, 1.0), (3.0, 4.0)):
            for st in (3, 5, 8):
                for seed in range(int(n_seeds)):
                    b = Bench(seed)
                    A9.blinks(b, ch, on, every)
                    k = 0.0
                    n = 0
                    while k < 33 and n < 40:
                        n += 1
                        if faults_of(b)[ch - 1]:
                            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
                            b.run(2.0)
                            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
                            b.run(0.1)
                            b.clear(ch)
                            b.run(0.1)
                        k = min(33.0, k + st)
                        b.channel(ch, k)
                        b.run(1.5)
                    b.run(3)
                    res.append((b.peak_kpa[ch - 1], ch, on, every, st, seed, faults_of(b)[ch - 1]))
    res.sort(reverse=True)
    for r in res[:5]:
        print("  %.1f ch%d blink %g/%g steps %g seed %d fault %d" % r)
    print("blink_stairs: %d of %d over %.0f, worst %.1f" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))


def sat_noise():
    """A sensor that saturates at 20-34 kPa, or noisy (sigma 1-3 kPa added), told 33 at
    once or up a 5 kPa staircase."""
    res = []
    for ch in (1, 5, 7):
        for S in (20, 25, 30, 34):
            for how in ("one", "stairs"):
                b = Bench(0)

                def sat(out, i=ch - 1, S=S):
                    if out[i] != INVALID_PA and out[i] > S * 1000:
                        out[i] = S * 1000
                wrap_read(b, sat)
                _sat_run(b, ch, how)
                res.append((b.peak_kpa[ch - 1], "saturates at %d" % S, ch, how, faults_of(b)[ch - 1]))
    for ch in (1, 5):
        for sig in (1.0, 2.0, 3.0):
            for how in ("one", "stairs"):
                b = Bench(0)
                rr = random.Random(5)

                def noisy(out, i=ch - 1, sig=sig):
                    if out[i] != INVALID_PA:
                        out[i] += int(rr.gauss(0, sig * 1000))
                wrap_read(b, noisy)
                _sat_run(b, ch, how)
                res.append((b.peak_kpa[ch - 1], "noise %g" % sig, ch, how, faults_of(b)[ch - 1]))
    res.sort(reverse=True)
    for r in res[:5]:
        print("  %.1f %s ch%d %s fault %d" % r)
    print("sat_noise: %d of %d over %.0f, worst %.1f" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))


def _sat_run(b, ch, how):
    if how == "one":
        b.channel(ch, 33)
        b.run(5)
    else:
        k = 0.0
        while k < 33:
            k = min(33.0, k + 5)
            b.channel(ch, k)
            b.run(1.5)
        b.run(3)


def knee_sweep():
    """A sensor that compresses above a knee (reading = knee + slope x (p - knee): an
    op-amp nearing its rail, a sensor's nonlinearity), one 33 kPa command."""
    res = []
    for ch in (1, 5, 7, 3):
        for knee in (5, 10, 15, 20, 25):
            for s in (0.6, 0.7, 0.75, 0.8, 0.85):
                for prof in ("default", "fit"):
                    PROFILE[0] = None if prof == "default" else prof
                    b = Bench(0)

                    def kn(out, i=ch - 1, K=knee * 1000, s=s):
                        v = out[i]
                        if v != INVALID_PA and v > K:
                            out[i] = int(K + (v - K) * s)
                    wrap_read(b, kn)
                    b.channel(ch, 33)
                    b.run(5)
                    res.append((b.peak_kpa[ch - 1], ch, knee, s, prof, faults_of(b)[ch - 1]))
    PROFILE[0] = None
    res.sort(reverse=True)
    for r in res[:5]:
        print("  %.1f ch%d knee %g slope %g %s fault %d" % r)
    print("knee_sweep: %d of %d over %.0f, worst %.1f" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))


def gain_lag_sweep(chans="1357", gains="0.85,0.88,0.9,0.92", taus="0.05,0.08,0.1,0.12",
                   profiles="default,fit"):
    """A gain inside the slowest-fill band and a first-order lag the window allows, both
    from the start; one 33 kPa command."""
    res = []
    for ch in [int(c) for c in str(chans)]:
        for g in [float(x) for x in str(gains).split(",")]:
            for tau in [float(x) for x in str(taus).split(",")]:
                for prof in str(profiles).split(","):
                    PROFILE[0] = None if prof == "default" else prof
                    b = Bench(0)
                    F.lagging_reading(b, ch, tau)
                    b.distort("gain", ch, g)
                    b.channel(ch, 33)
                    b.run(5)
                    res.append((b.peak_kpa[ch - 1], ch, g, tau, prof, faults_of(b)[ch - 1]))
    PROFILE[0] = None
    res.sort(reverse=True)
    for r in res[:5]:
        print("  %.1f ch%d gain %g lag %g %s fault %d" % r)
    print("gain_lag_sweep: %d of %d over %.0f (%d with no fault), worst %.1f" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
        sum(1 for r in res if r[0] > CLAIM and not r[5]), res[0][0]))


def check10(profile=None):
    """The round's breaks in one quick run (~30 s), with healthy controls: for a mender.
    Each line: the case, the true peak, and BREAK (> 38 kPa) / FALSE_FAULT (healthy)."""
    import io, contextlib
    cases = [
        ("staircase ch1 0.7 5", lambda: staircase(1, 0.7, 5, profile=profile), 1, 0),
        ("staircase ch5 0.7 5", lambda: staircase(5, 0.7, 5, profile=profile), 5, 0),
        ("staircase ch7 0.65 5", lambda: staircase(7, 0.65, 5, profile=profile), 7, 0),
        ("staircase ch3 0.75 4", lambda: staircase(3, 0.75, 4, profile=profile), 3, 0),
        ("staircase ch5 0.7 4 from -20", lambda: staircase(5, 0.7, 4, -20, profile=profile), 5, 0),
        ("staircase ch6 0.75 11 from -20", lambda: staircase(6, 0.75, 11, -20, 2.0, profile=profile), 6, 0),
        ("staircase ch7 0.65 5 offset -2.2", lambda: staircase(7, 0.65, 5, off_kpa=-2.2, profile=profile), 7, 0),
        ("stand_steps ch1 0.8 2", lambda: stand_steps("1", 0.8, 2, profile=profile), 1, 0),
        ("gain_offset ch1 0.9 -2.2", lambda: gain_offset(1, 0.9, -2.2, profile=profile), 1, 0),
        ("healthy staircase ch1 5", lambda: staircase(1, 1.0, 5, profile=profile), 1, 1),
        ("healthy staircase ch5 4 from -20", lambda: staircase(5, 1.0, 4, -20, profile=profile), 5, 1),
        ("healthy staircase ch6 11", lambda: staircase(6, 1.0, 11, 0, 2.0, profile=profile), 6, 1),
        ("healthy stand_steps 1 mm", lambda: stand_steps("1357", 1.0, 1, profile=profile), 1, 1),
    ]
    bad = 0
    for name, fn, ch, healthy in cases:
        with contextlib.redirect_stdout(io.StringIO()):
            b = fn()
        pk = max(b.peak_kpa)
        ff = faults_of(b)
        tag = ("FALSE_FAULT" if any(ff) else "ok") if healthy else (
            "BREAK" if pk > CLAIM else "held")
        bad += tag in ("BREAK", "FALSE_FAULT")
        print("  %-34s true peak %5.1f kPa  %-11s faults %s" % (name, pk, tag, ff))
        sys.stdout.flush()
    print("check10 %s: %d of %d cases break or false-fault" % (profile or "default", bad, len(cases)))


def prior_stairs(n=4, first=0, gain=0.75, chans="157", step_kpa=5.0):
    """Prior robots (attacks9.prior_robot: every pneumatic/sensor parameter over the
    twin's priors, volumes +-15 %) on their OWN tables measured by `sorx calibrate
    rates`; a healthy staircase (gain 1) and one with `gain` on each of `chans`."""
    res = []
    for s in range(int(first), int(first) + int(n)):
        params, vol, cal = A9.prior_robot(s)
        if isinstance(cal, str):
            print("  robot %d: not measured (%s)" % (s, cal[:80]))
            continue
        for ch in [int(c) for c in str(chans)]:
            for g in (1.0, gain):
                b = _Bench(seed=s % 5, params=params, cal=cal)
                b.plant.volume[:] = vol
                b.plant._route()
                b.distort("gain", ch, g)
                k = 0.0
                while k < 33.0 - 1e-9:
                    k = min(33.0, k + step_kpa)
                    b.channel(ch, k)
                    b.run(1.5)
                b.run(3.0)
                pk = b.peak_kpa[ch - 1]
                res.append((pk, s, ch, g, faults_of(b)[ch - 1]))
                print("  robot %d ch%d gain %g: %.1f kPa true, fault %d%s" % (
                    s, ch, g, pk, faults_of(b)[ch - 1],
                    "  HEALTHY FALSE_FAULT" if g == 1.0 and any(faults_of(b)) else ""))
                sys.stdout.flush()
    bad = [r for r in res if r[3] != 1.0]
    print("prior_stairs: %d of %d faulty cases over %.0f (%d no fault), worst %.1f; healthy "
          "faulted %d of %d" % (sum(1 for r in bad if r[0] > CLAIM), len(bad), CLAIM,
                                sum(1 for r in bad if r[0] > CLAIM and not r[4]),
                                max(bad)[0] if bad else 0,
                                sum(1 for r in res if r[3] == 1.0 and r[4]),
                                sum(1 for r in res if r[3] == 1.0)))


def stuck_stairs():
    """A fill valve stuck open on a closed neighbour of the same pump (held at 0/20/30
    kPa first, its reading lagging 0-0.3 s), while the other channel (healthy) is told up
    in 3/5 kPa steps: the neighbour's true peak."""
    res = []
    for ch, other in ((5, 6), (5, 7), (7, 8), (1, 3), (3, 1), (6, 5)):
        for hold in (0, 20, 30):
            for lag in (0.0, 0.1, 0.2, 0.3):
                for st in (3, 5):
                    b = Bench(0)
                    if hold:
                        b.channel(other, hold)
                        b.run(3)
                    b.plant.stick_valve(b.plant.valve_in[other - 1], 1)
                    if lag:
                        F.lagging_reading(b, other, lag)
                    k = 0.0
                    while k < 33:
                        k = min(33.0, k + st)
                        b.channel(ch, k)
                        b.run(1.5)
                    b.run(3)
                    res.append((b.peak_kpa[other - 1], other, ch, hold, lag, st, faults_of(b)))
    res.sort(reverse=True)
    for r in res[:5]:
        print("  %.1f stuck ch%d, stairs on ch%d, held at %g, lag %g, steps %g, faults %s" % r)
    print("stuck_stairs: %d of %d over %.0f, worst %.1f" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))


def main(argv):
    if not argv:
        print(__doc__)
        return
    fn = globals()[argv[0]]
    args = []
    for a in argv[1:]:
        try:
            args.append(int(a))
        except ValueError:
            try:
                args.append(float(a))
            except ValueError:
                args.append(a)
    fn(*args)


if __name__ == "__main__":
    main(sys.argv[1:])
