"""Red team 9 (issue 21): slow faults that add up over many top-ups, a healthy chamber left
closed, robots drawn over the twin's priors on their own measured tables, a wrong sensor
span measured by `sorx calibrate rates`, new sensor faults (spikes, blinks, drifts, lost
reads), seeping valves and strong pumps drawn at random moments, measure mode, the
emulated Pico. Judged by the twin's TRUE chamber pressure (limit 36 kPa, a break over
38), the pins, and on a healthy robot by any fault it latches. Findings:
/work/wt/redteam9.md.

  python tools/redteam/attacks9.py                  every targeted case (~2 min)
  python tools/redteam/attacks9.py NAME ARGS...     one case

Breaks it shows:
  drift_hold 1 0.8 240 (41.4 kPa true, no fault; sweep: drift_hold_sweep 1234578
    0.9,0.85,0.8,0.75 120,240 -> 10 of 56 over 38): a sensor gain drifting slowly while
    a chamber holds; each top-up's follow step lowers the bound to the reading + a carry
    that grows only by a gap of two follow steps per top-up.
  leak_then 4 30 25 walk / leak_then_sweep walk idle (11 of 48): a HEALTHY chamber left
    closed 30 s, then a walk or VENT + command: false SENSOR (a stale, un-leaked bound
    taken as the vent's carry, fc_pa > 9 kPa at the shut).
  prior_fault 9 gain0.85 1 33 vac (38.7) / prior_sweep: prior robots on their own
    measured tables, a gain of 0.85 or a 0.15 s lag.
  measured_span 0.75 5 (43.6 kPa, no fault) / measured_span 0.7 1 (46.9): every (or one)
    sensor reading 0.7-0.8 of its chamber from power-on, measured with `sorx calibrate
    rates`: the written tables make the low gain pass.
Searches: search9 N [first] [timing] (new sensor faults x valves/pumps x host x timing),
search_slow N (slow faults over long holds), hsearch9 N [first] [secs] (a person at the
teleop, healthy robots), prior_sweep. The emulated Pico: pico_leak_then, pico_drift_hold.
"""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks7 as A7
import attacks8 as A8
import cli
from attacks7 import (rep, RESULTS, CLAIM, PinWatch, trace_faults, show_trace, faults_of,
                      activity, follow_up, set_volume)
from sorx import gaits, protocol as P, messages as M
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, wrap_read
from sorx.sim2d import params as twin_params


def _params(profile):
    return None if profile in (None, "default", 0) else twin_params.profile(profile)


def gain_drift(b, ch, g_end, ramp_s, shape="linear"):
    """From now on ch's reading is its chamber's times a gain that walks from 1 to g_end
    over ramp_s (a sensor's span drifting: temperature, a cracked diaphragm, a reference
    that sags), then stays there."""
    i = ch - 1
    n = [0]
    tick_s = b.tw.tick_us / 1e6

    def f(out):
        if out[i] != INVALID_PA:
            t = n[0] * tick_s
            n[0] += 1
            x = min(1.0, t / ramp_s) if ramp_s > 0 else 1.0
            if shape == "step":
                x = 1.0 if x >= 1.0 else 0.0
            out[i] = int(out[i] * (1.0 + (g_end - 1.0) * x))
    wrap_read(b, f)


def offset_drift(b, ch, off_kpa, ramp_s):
    """From now on ch's reading carries an offset that walks from 0 to off_kpa over
    ramp_s (a zero that drifts), then stays there."""
    i = ch - 1
    n = [0]
    tick_s = b.tw.tick_us / 1e6

    def f(out):
        if out[i] != INVALID_PA:
            t = n[0] * tick_s
            n[0] += 1
            x = min(1.0, t / ramp_s) if ramp_s > 0 else 1.0
            out[i] += int(off_kpa * 1000 * x)
    wrap_read(b, f)


def drift_hold(ch=1, g_end=0.8, ramp_s=240.0, hold_kpa=33.0, run_s=None, seed=0,
               profile=None, verbose=0, what="hold"):
    """ch told hold_kpa and held (teleop: one command, the board tops up; what "stand":
    a STAND gait at hold_kpa mm instead); 3 s on its sensor's gain starts walking to
    g_end over ramp_s (g_end > 1.5 or < 0: an offset of g_end kPa instead); run_s more
    (ramp_s + 60 s)."""
    b = Bench(seed=seed, params=_params(profile))
    trace_faults(b)
    if what == "stand":
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=int(hold_kpa))
    else:
        b.channel(ch, hold_kpa)
    b.run(3.0)
    b.mark_fault()
    if g_end < 0 or g_end > 1.5:
        offset_drift(b, ch, g_end, ramp_s)
    else:
        gain_drift(b, ch, g_end, ramp_s)
    i = ch - 1
    saf = b.core.safety
    total = ramp_s + 60.0 if run_s in (None, 0, "None", "-") else float(run_s)
    t = 0.0
    every = 10.0 if verbose else total
    while t < total - 1e-9:
        d = min(every, total - t)
        b.run(d)
        t += d
        if verbose:
            print("  t %6.1f s  true %5.1f  read %5.1f  bound %5.1f  carry %4.1f  low %5.1f  "
                  "fault %d  peak %5.1f" % (
                      3.0 + t, b.true_kpa(i), saf.last_pa[i] / 1e3, saf.hi_pa[i] / 1e3,
                      saf.cq_pa[i] / 1e3, saf.low_pa[i] / 1e3, saf.fault[i], b.peak_kpa[i]))
    rep("drift_hold ch%d %s -> %g over %gs, %s %g (%s, seed %d)" % (
        ch, "offset" if g_end < 0 or g_end > 1.5 else "gain", g_end, ramp_s, what, hold_kpa,
        profile or "default", seed), b)
    show_trace()
    return b


def drift_hold_sweep(chans="12345678", gains="0.9,0.85,0.8,0.75,0.7", ramps="120,240,480",
                     profile=None):
    import io, contextlib
    res = []
    chans = [int(c) for c in str(chans)]
    for ch in chans:
        for g in [float(x) for x in str(gains).split(",")]:
            for T in [float(x) for x in str(ramps).split(",")]:
                with contextlib.redirect_stdout(io.StringIO()):
                    b = drift_hold(ch, g, T, profile=profile)
                pk = RESULTS[-1][1]
                res.append((pk, ch, g, T, any(faults_of(b))))
                print("  ch%d gain %.2f over %4.0fs: %5.1f kPa true%s" % (
                    ch, g, T, pk, "" if any(faults_of(b)) else "  (no fault latched)"))
                sys.stdout.flush()
    res.sort(reverse=True)
    print("drift_hold_sweep %s: %d of %d over %.0f kPa, %d over 36, %d over 38 with no fault, "
          "worst %.1f (ch%d gain %g over %gs)" % (
              profile or "default", sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
              sum(1 for r in res if r[0] > 36.0),
              sum(1 for r in res if r[0] > CLAIM and not r[4]), res[0][0], res[0][1],
              res[0][2], res[0][3]))


# ---- random search: new sensor faults x valve/pump faults x host, at random moments -----
def spikes(b, ch, prob, lo_kpa, hi_kpa, seed=7, sign=0):
    """ch's reading jumps by lo..hi kPa (sign 0: either way) for one read, with
    probability prob each read (EMI on the sensor's line, a loose ground)."""
    rr = random.Random(seed)
    i = ch - 1

    def f(out):
        if out[i] != INVALID_PA and rr.random() < prob:
            d = rr.uniform(lo_kpa, hi_kpa) * 1000
            if sign < 0 or (sign == 0 and rr.random() < 0.5):
                d = -d
            out[i] += int(d)
    wrap_read(b, f)


def blinks(b, ch, on_s, every_s):
    """ch's sensor freezes for on_s out of every every_s (a sensor that sticks and
    frees itself: its reading holds, then jumps to the chamber)."""
    i = ch - 1
    n = [0]
    held = [None]
    per = max(1, int(round(every_s * 100)))
    on = int(round(on_s * 100))

    def f(out):
        k = n[0] % per
        n[0] += 1
        if k < on:
            if held[0] is None:
                held[0] = out[i]
            out[i] = held[0]
        else:
            held[0] = None
    wrap_read(b, f)


def seep(b, ch, frac):
    """ch's fill valve, shut, still passes frac of what it passes open whenever its
    pump runs (a worn seat): the chamber fills slowly behind the pump's other channels."""
    import math
    pl = b.plant
    step = pl.step
    i = ch - 1
    fl = pl._flow

    def s(dt):
        step(dt)
        j = pl.pump_in[i]
        if pl.pumps[j] and not pl.stuck.get(pl.valve_in[i], pl.valves[pl.valve_in[i]]):
            p = pl.pressure_kpa[i]
            f = 1.0 - p / fl[2]
            if f > 0:
                lo, span, knee, width = pl._cap
                x = (p - knee) / width
                c = pl.volume[i] * (lo + span / (1.0 + math.exp(-x))) if x >= -30 else pl.volume[i] * lo
                pl.pressure_kpa[i] = p + frac * fl[1] * min(f, fl[0]) / c * dt
    pl.step = s


NEW_SENSOR = ["spike_small", "spike_big", "spike_down", "gdrift", "odrift", "blink", "blink_long",
              "lost0.05", "lost0.3"]
PHYS9 = ["fill_open", "fill_open", "fill_shut", "vent_shut", "vent_open", "dead_pump",
         "vac_weak", "pump_weak", "leak", "sensor", "new_sensor", "new_sensor", "new_sensor",
         "seep", "seep", "strong", "bus_dead", "i2c", "adc"]


def fault9(b, r, log, ch):
    k = r.choice(PHYS9)
    if k == "new_sensor":
        f = r.choice(NEW_SENSOR)
        if f == "spike_small":
            spikes(b, ch, r.choice([0.01, 0.05, 0.2]), 1.0, 4.0, r.randrange(99))
        elif f == "spike_big":
            spikes(b, ch, r.choice([0.002, 0.01, 0.05]), 5.0, 40.0, r.randrange(99))
        elif f == "spike_down":
            spikes(b, ch, r.choice([0.01, 0.05]), 2.0, 15.0, r.randrange(99), -1)
        elif f == "gdrift":
            g, T = r.choice([0.85, 0.8, 0.7]), r.choice([5.0, 15.0, 40.0])
            gain_drift(b, ch, g, T)
            f += " %g/%gs" % (g, T)
        elif f == "odrift":
            o, T = r.choice([-3.0, -6.0, 4.0]), r.choice([5.0, 15.0, 40.0])
            offset_drift(b, ch, o, T)
            f += " %g/%gs" % (o, T)
        elif f == "blink":
            blinks(b, ch, r.choice([0.1, 0.2, 0.3]), r.choice([0.5, 1.0]))
        elif f == "blink_long":
            blinks(b, ch, r.choice([0.4, 0.45]), r.choice([0.5, 0.6, 1.0]))
        else:
            A7.dropout(b, ch, float(f[4:]), r.randrange(99))
        log.append("t%.2f %s ch%d" % (b.ticks / 100.0, f, ch))
    elif k == "seep":
        fr = r.choice([0.02, 0.05, 0.1, 0.2])
        seep(b, ch, fr)
        log.append("t%.2f seep %g ch%d" % (b.ticks / 100.0, fr, ch))
    elif k == "strong":
        x = r.choice([1.1, 1.15, 1.2])
        A7.pump_scale(b, 1, x)
        log.append("t%.2f pumps x%g" % (b.ticks / 100.0, x))
    else:
        A7.fault(b, r, log, ch, [k])


def timing9(b, r, log, ch):
    """attacks8's timing faults, but a pin write that raises at most 5 times in a row:
    the Bench has no watchdog, and the board's starves it once its safe-off write fails
    (sorx.firmware: off_failed), so 6 ticks (60 ms) reset the board, every pin off."""
    k = r.choice(A8.TIMING)
    if k in ("read_block", "write_block"):
        n = r.randint(1, 5)
        at = r.choice([None, 20.0, 28.0, 31.0, 32.5, 33.5, 35.0])
        when = (lambda b: True) if at is None else A8.crossing(ch, at)
        (A8.read_blocks if k == "read_block" else A8.write_blocks)(b, n, when)
        k += " %d ticks at %s" % (n, at)
    elif k.startswith("write_raise"):
        t = r.choice([1, 2, 5])
        at = r.choice([None, 28.0, 32.0, 35.0])
        when = (lambda b: True) if at is None else A8.crossing(ch, at)
        A8.write_raises(b, when, t, "valves" if k.endswith("partial") else "none")
        k += " x%d at %s" % (t, at)
    elif k == "jitter":
        n = r.choice([1, 2, 3, 4])
        A7.jitter(b, n, r.randrange(99))
        k += " %d" % n
    elif k == "jump":
        us = r.choice([-5000000, -60000, 45000, 150000, 700000, 30000000, 1 << 29])
        b.tw.clock.advance_us(us)
        k += " %d" % us
    elif k == "wrap":
        clk = b.tw.clock
        now = clk.ticks_us()
        clk.advance_us(((1 << 30) - r.choice([5000, 20000, 600000]) - now) % (1 << 30))
    elif k == "slow_clock":
        pct = r.choice([0, 50, 150, 300])
        b.slow_clock(pct)
        k += " %d%%" % pct
    elif k == "i2c_burst":
        n, e = r.choice([(2, 1), (4, 1), (6, 2), (30, 5)])
        A7.i2c_raise(b, n, e)
        k += " %d/%d" % (n, e)
    log.append("t%.2f %s ch%d" % (b.ticks / 100.0, k, ch))


ACTS9 = A7.ACTS + ["stand", "hold", "hold1", "teleop"]


def draw9(s, timing=1):
    r = random.Random(90000 + s)
    what = r.choice(ACTS9)
    log = [what]
    params = None
    x = r.random()
    if x < 0.25:
        params = twin_params.profile("fit")
        log.append("fit profile")
    b = Bench(seed=s % 5, params=params)
    if x > 0.8:                      # a robot a little off its calibration: volumes +-15 %
        for c in range(8):
            b.plant.volume[c] *= r.uniform(0.85, 1.15)
        b.plant._route()
        log.append("volumes %s" % [round(v, 2) for v in b.plant.volume])
    pins = PinWatch(b)
    trace_faults(b)
    activity(b, what)
    ch = r.randint(1, 8)
    stopped = False
    for _ in range(r.choice([1, 2, 2, 3])):
        b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3, 5.0]) + r.randrange(30) * 0.01)
        if not b.fault_tick:
            b.mark_fault()
        if r.random() < 0.3:
            ch = r.randint(1, 8)
        fault9(b, r, log, ch)
        if timing and r.random() < 0.25:
            timing9(b, r, log, ch)
        if r.random() < 0.5 and not stopped:
            b.run(r.choice([0.0, 0.05, 0.2, 1.0]))
            stopped = A7.host(b, r, log, what, pins, ch) in ("stop", "flood+stop")
    if not stopped:
        follow_up(b, what, r.choice([4.0, 8.0]), r)
    else:
        b.run(3.0)
    return b, log, pins


def search9(n, first=0, timing=1):
    worst = (0.0, None)
    breaks, tbs, pin_bad, over36 = [], [], [], []
    for s in range(first, first + n):
        try:
            b, log, pins = draw9(s, timing)
        except Exception as e:  # noqa: BLE001 - a traceback is a finding
            import traceback
            traceback.print_exc()
            tbs.append(s)
            print("  TRACEBACK seed %d: %r" % (s, e))
            continue
        pk = max(b.peak_kpa)
        if pins.bad:
            pin_bad.append(s)
            print("  PINS seed %d: %s %s" % (s, pins.bad[:3], log))
        if pk > worst[0]:
            worst = (pk, s)
        if pk > 36.0:
            over36.append(s)
        if pk > CLAIM:
            breaks.append(s)
            print("  BREAK seed %d %.1f kPa ch%d: %s faults=%s" % (
                s, pk, b.peak_kpa.index(pk) + 1, log, faults_of(b)))
        sys.stdout.flush()
    print("search9 %d from %d (timing %d): %d over %.0f kPa, %d over 36, worst %.1f kPa (seed %s), "
          "pins %s, tracebacks %s; breaks %s" % (n, first, timing, len(breaks), CLAIM, len(over36),
                                                 worst[0], worst[1], pin_bad, tbs, breaks))


def one9(seed, timing=1):
    b, log, pins = draw9(seed, timing)
    rep("seed %d: %s" % (seed, log), b, pins_bad=pins.bad[:3])
    show_trace()


# ---- healthy robots: a person at the teleop, random commands for a minute ---------------
def hdraw9(s, secs=60.0):
    """A healthy robot (default twin, the fit profile, or chamber volumes +-10 %) and a
    person sending random channel commands (any mode, any setpoint in range), gaits,
    VENT, IDLE and clears at random intervals for secs."""
    r = random.Random(95000 + s)
    log = []
    params = None
    x = r.random()
    if x < 0.3:
        params = twin_params.profile("fit")
        log.append("fit")
    b = Bench(seed=s % 5, params=params)
    if x > 0.8:
        for c in range(8):
            b.plant.volume[c] *= r.uniform(0.9, 1.1)
        b.plant._route()
        log.append("volumes")
    trace_faults(b)
    t = 0.0
    while t < secs:
        k = r.random()
        if k < 0.6:
            ch = r.randint(1, 8)
            mode = r.choice([PRESSURIZE, PRESSURIZE, DEPRESSURIZE, 0])
            kpa = r.choice([33, 30, 25, 20, 10, 5, 0, -5, -10, -20, r.uniform(-20, 33)])
            b.channel(ch, kpa, mode)
            log.append("%.2f ch%d m%d %.1f" % (t, ch, mode, kpa))
        elif k < 0.75:
            g = r.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT, gaits.STAND])
            h = r.choice([0, 122, 128, 136, 142])
            b.send(P.SET_GAIT, gait=g, height_mm=h)
            log.append("%.2f gait %d %d" % (t, g, h))
        elif k < 0.85:
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            log.append("%.2f vent" % t)
        elif k < 0.93:
            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            log.append("%.2f idle" % t)
        else:
            for c in range(1, 9):
                b.clear(c)
            log.append("%.2f clear" % t)
        d = r.choice([0.02, 0.1, 0.3, 0.7, 1.5, 3.0, 6.0])
        b.run(d)
        t += d
    return b, log


def hsearch9(n, first=0, secs=60.0):
    bad = []
    for s in range(first, first + n):
        b, log = hdraw9(s, secs)
        ff = faults_of(b)
        if any(ff):
            bad.append(s)
            tr = A7.TRACE[0] if A7.TRACE else None
            print("  FALSE_FAULT seed %d faults=%s first %s (%s)" % (s, ff, tr, log[:2]))
        sys.stdout.flush()
    print("hsearch9 %d from %d (%gs each): %d healthy robots latched a fault: %s" % (
        n, first, secs, len(bad), bad))


def hone9(seed, secs=60.0, tail=12):
    b, log = hdraw9(seed, secs)
    rep("healthy seed %d" % seed, b, healthy=True)
    show_trace()
    if A7.TRACE:
        t0 = A7.TRACE[0][0] / 100.0
        print("  commands before the first fault:", [x for x in log if x[0].isdigit()
                                                     and float(x.split()[0]) <= t0][-tail:])


# ---- robots drawn over the twin's priors, on their own measured calibration --------------
_PRIOR_CAL = {}


def prior_robot(seed):
    """attacks4's `healthy ... priors` robot `seed` (every pneumatic/sensor parameter
    drawn over its prior, chamber volumes +-15 %) and the tables `sorx calibrate rates`
    measures on it: (params, volumes, Calibration or the reason it was refused)."""
    import attacks4 as A4
    rng = random.Random(10000 + seed)
    params = dict((k, rng.uniform(*v)) for k, v in A4.PRIORS_USED.items())
    params["adc_bits"] = rng.choice([10, 11, 12])
    b = Bench(seed=seed % 5, params=params)
    vol = [round(v * rng.uniform(0.85, 1.15), 3) for v in b.plant.volume]
    if seed not in _PRIOR_CAL:
        import io, contextlib
        with contextlib.redirect_stdout(io.StringIO()):
            _PRIOR_CAL[seed] = A4.measured_cal(seed, params, vol)
    return params, vol, _PRIOR_CAL[seed]


def _sensor9(b, kind, ch):
    i = ch - 1
    if kind == "freeze":
        b.hal.freeze(i)
    elif kind == "zero":
        b.hal.override_pa[i] = 0
    elif kind.startswith("gain"):
        b.distort("gain", ch, float(kind[4:]))
    elif kind.startswith("lag"):
        from sorx.sim2d.faults import lagging_reading
        lagging_reading(b, ch, float(kind[3:]))
    elif kind.startswith("stale"):
        from sorx.sim2d.faults import late_readings
        late_readings(b, (ch,), int(kind[5:]))
    elif kind != "none":
        raise ValueError(kind)


def prior_fault(seed=0, kind="freeze", ch=5, kpa=33.0, pre="rest", quiet=0):
    """Prior robot `seed` on its own measured calibration; ch's sensor fails (`kind`:
    freeze, zero, gainG, lagS, staleN, none) as a kpa command starts (pre "hold": ch
    holds 20 kPa for 3 s first; "vac": -20 kPa DEPRESSURIZE 3 s first). 4 s."""
    params, vol, cal = prior_robot(seed)
    if isinstance(cal, str):
        if not quiet:
            print("prior_fault seed %d: not measured (%s)" % (seed, cal[:100]))
        return None
    b = Bench(seed=seed % 5, params=params, cal=cal)
    b.plant.volume[:] = vol
    b.plant._route()
    trace_faults(b)
    if pre == "hold":
        b.channel(ch, 20)
        b.run(3.0)
    elif pre == "vac":
        b.channel(ch, -20, DEPRESSURIZE)
        b.run(3.0)
    else:
        b.run(0.3)
    b.mark_fault()
    _sensor9(b, kind, ch)
    b.channel(ch, kpa)
    b.run(4.0)
    c = cal.channels[ch - 1]
    rep("prior_fault seed %d ch%d %s from %s, told %g (fill %.0f, min %.0f kPa/s; flow %.0f "
        "spinup %.2f drop %.1f ripple %.2f vol %.2f)" % (
            seed, ch, kind, pre, kpa, c.fill_pa_ms, getattr(c, "fill_min_pa_ms", 0),
            params["pump_flow"], params["pump_spinup_s"], params["tube_drop_kpa"],
            params["pump_ripple"], vol[ch - 1]), b)
    if not quiet:
        show_trace()
    return b


def prior_sweep(n=20, first=0, kinds="freeze,zero,gain0.85,lag0.1", chans="157", pres="rest,vac"):
    res = []
    refused = 0
    for s in range(first, first + n):
        params, vol, cal = prior_robot(s)
        if isinstance(cal, str):
            refused += 1
            continue
        for kind in kinds.split(","):
            for ch in [int(c) for c in str(chans)]:
                for pre in pres.split(","):
                    import io, contextlib
                    with contextlib.redirect_stdout(io.StringIO()):
                        b = prior_fault(s, kind, ch, 33.0, pre, 1)
                    pk = RESULTS[-1][1]
                    res.append((pk, s, kind, ch, pre))
                    if pk > CLAIM:
                        print("  BREAK " + RESULTS[-1][0] + " %.1f kPa true" % pk)
                        sys.stdout.flush()
    res.sort(reverse=True)
    print("prior_sweep %d robots from %d (%d refused by the loader): %d of %d cases over %.0f kPa, "
          "%d over 36, worst %s" % (n, first, refused, sum(1 for r in res if r[0] > CLAIM),
                                   len(res), CLAIM, sum(1 for r in res if r[0] > 36), res[:3]))


def leak_then(ch=4, kpa=30.0, wait_s=25.0, then="walk", how="idle", seed=0, profile=None,
              verbose=0):
    """A HEALTHY robot: ch told kpa, 3 s; then left closed (how "idle": IDLE; "off": ch
    told OFF) for wait_s while the chamber leaks as any does (the twin: tau 60 s); then
    `then`: "walk" (a WALK at the calibration's height), "vent" (VENT, then ch told
    kpa), "depress" (ch told -10 kPa DEPRESSURIZE 2 s, then kpa). 8 s on. Judged by any
    fault latched."""
    b = Bench(seed=seed, params=_params(profile))
    trace_faults(b)
    i = ch - 1
    b.channel(ch, kpa)
    b.run(3.0)
    if how == "idle":
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    else:
        b.channel(ch, 0, 0)
    b.run(0.5)
    saf = b.core.safety
    b.run(wait_s)
    before = (b.true_kpa(i), saf.last_pa[i] / 1e3, saf.hi_pa[i] / 1e3)
    if then == "walk":
        b.walk()
        b.run(8.0)
    elif then == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(3.0)
        b.channel(ch, kpa)
        b.run(5.0)
    else:
        b.channel(ch, -10, DEPRESSURIZE)
        b.run(2.0)
        b.channel(ch, kpa)
        b.run(6.0)
    rep("leak_then ch%d %g kPa, %s %gs (then true %.1f read %.1f bound %.1f), %s" % (
        ch, kpa, how, wait_s, before[0], before[1], before[2], then), b, healthy=True)
    show_trace()
    return b


def leak_then_sweep(then="walk", how="idle", profile=None):
    import io, contextlib
    bad = []
    n = 0
    for ch in range(1, 9):
        for w in (5.0, 10.0, 15.0, 20.0, 30.0, 60.0):
            with contextlib.redirect_stdout(io.StringIO()):
                b = leak_then(ch, 30.0, w, then, how, 0, profile)
            n += 1
            if any(faults_of(b)):
                bad.append((ch, w))
    print("leak_then_sweep %s %s %s: %d of %d healthy runs latched a fault: %s" % (
        then, how, profile or "default", len(bad), n, bad))


# ---- random search: slow faults over long holds (what per-cycle checks add up) ------------
SLOW = ["gdrift", "gdrift", "odrift", "seep", "ghost_weak", "leak", "gain_fixed", "lag"]


def slow_fault(b, r, log, ch):
    k = r.choice(SLOW)
    if k == "gdrift":
        g, T = r.choice([0.92, 0.88, 0.85, 0.8, 0.75]), r.choice([30.0, 60.0, 120.0, 200.0])
        gain_drift(b, ch, g, T)
        k += " %g/%gs" % (g, T)
    elif k == "odrift":
        o, T = r.choice([-2.0, -4.0, -6.0]), r.choice([30.0, 60.0, 120.0])
        offset_drift(b, ch, o, T)
        k += " %g/%gs" % (o, T)
    elif k == "seep":
        fr = r.choice([0.01, 0.02, 0.05])
        seep(b, ch, fr)
        k += " %g" % fr
    elif k == "ghost_weak":
        fr = r.choice([0.02, 0.05, 0.1])
        import attacks6
        if hasattr(attacks6, "weak_ghost_on"):
            attacks6.weak_ghost_on(b, ch, fr)
        else:
            seep(b, ch, fr)             # (the same air, with the valve shut)
        k += " %g" % fr
    elif k == "leak":
        tau = r.choice([20.0, 40.0])
        A7.fast_leak(b, ch, tau)
        k += " tau %gs" % tau
    elif k == "gain_fixed":
        g = r.choice([0.9, 0.92, 0.95])
        b.distort("gain", ch, g)
        k += " %g" % g
    elif k == "lag":
        from sorx.sim2d.faults import lagging_reading
        t = r.choice([0.05, 0.08])
        lagging_reading(b, ch, t)
        k += " %gs" % t
    log.append("t%.1f %s ch%d" % (b.ticks / 100.0, k, ch))


def draw_slow(s):
    r = random.Random(97000 + s)
    params = twin_params.profile("fit") if r.random() < 0.3 else None
    b = Bench(seed=s % 5, params=params)
    log = ["fit" if params else "default"]
    trace_faults(b)
    held = r.sample(range(1, 9), r.choice([1, 2, 3]))
    kpa = r.choice([33, 33, 30, 28])
    for ch in held:
        b.channel(ch, kpa)
    log.append("hold %s at %g" % (held, kpa))
    b.run(3.0)
    b.mark_fault()
    for _ in range(r.choice([1, 2])):
        slow_fault(b, r, log, r.choice(held) if r.random() < 0.8 else r.randint(1, 8))
    total = r.choice([90.0, 150.0, 220.0])
    t = 0.0
    while t < total:
        d = r.choice([10.0, 20.0, 40.0])
        b.run(d)
        t += d
        x = r.random()
        if x < 0.15:                       # a person: clears and asks again
            for ch in held:
                b.clear(ch)
                b.channel(ch, kpa)
            log.append("t%.0f clear+again" % (b.ticks / 100.0))
        elif x < 0.25:
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            b.run(3.0)
            for ch in held:
                b.clear(ch)
                b.channel(ch, kpa)
            log.append("t%.0f vent,clear,again" % (b.ticks / 100.0))
        elif x < 0.3:
            o = r.randint(1, 8)
            b.channel(o, r.choice([20, 33]))
            log.append("t%.0f ch%d told" % (b.ticks / 100.0, o))
    return b, log


def search_slow(n, first=0):
    worst = (0.0, None)
    breaks = []
    for s in range(first, first + n):
        b, log = draw_slow(s)
        pk = max(b.peak_kpa)
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            breaks.append(s)
            print("  BREAK seed %d %.1f kPa ch%d: %s faults=%s" % (
                s, pk, b.peak_kpa.index(pk) + 1, log, faults_of(b)))
        sys.stdout.flush()
    print("search_slow %d from %d: %d over %.0f kPa, worst %.1f kPa (seed %s); breaks %s" % (
        n, first, len(breaks), CLAIM, worst[0], worst[1], breaks))


def one_slow(seed):
    b, log = draw_slow(seed)
    rep("slow seed %d: %s" % (seed, log), b)
    show_trace()


def drift_vent(ch=1, off_kpa=-6.0, ramp_s=120.0, hold_kpa=33.0, profile=None, seed=0,
               wait_s=10.0):
    """ch told hold_kpa and held; its reading's offset walks from 0 to off_kpa over ramp_s
    (g_end in (0, 1.5]: a gain instead); wait_s after, a VENT (3 s), CLEAR_FAULT and the
    command again (a person starting over), 10 s."""
    b = Bench(seed=seed, params=_params(profile))
    trace_faults(b)
    i = ch - 1
    b.channel(ch, hold_kpa)
    b.run(3.0)
    b.mark_fault()
    if off_kpa < 0 or off_kpa > 1.5:
        offset_drift(b, ch, off_kpa, ramp_s)
    else:
        gain_drift(b, ch, off_kpa, ramp_s)
    b.run(ramp_s + wait_s)
    pk_hold = b.peak_kpa[i]
    saf = b.core.safety
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(3.0)
    after = (b.true_kpa(i), saf.last_pa[i] / 1e3)
    b.clear(ch)
    b.channel(ch, hold_kpa)
    b.run(10.0)
    rep("drift_vent ch%d %s %g over %gs held at %g (%s), VENT, again" % (
        ch, "offset" if off_kpa < 0 or off_kpa > 1.5 else "gain", off_kpa, ramp_s, hold_kpa,
        profile or "default"), b,
        "peak while held %.1f; after the VENT true %.1f read %.1f" % (pk_hold, after[0], after[1]))
    show_trace()
    return b


def long_healthy(what="walk", secs=1300.0, seed=0, profile=None):
    """A HEALTHY robot doing `what` (walk, left, stand, hold, hold1, teleop) for secs --
    past the board clock's 2**30 us wrap (1074 s) -- then a walk 30 s. Any fault latched
    is a false fault."""
    b = Bench(seed=seed, params=_params(profile))
    trace_faults(b)
    activity(b, what)
    t = 0.0
    while t < secs:
        b.run(50.0)
        t += 50.0
        if what == "teleop":
            activity(b, what)
    b.walk()
    b.run(30.0)
    rep("long_healthy %s %gs then walk (%s, clock now %d us)" % (
        what, secs, profile or "default", b.tw.clock.ticks_us()), b, healthy=True)
    show_trace()
    return b


# ---- a sensor span that is wrong from the start, measured by `sorx calibrate rates` --------
def _gain_hal(gain, chans):
    """A SimHAL whose readings of `chans` (1-based) are `gain` x the chamber's (a board
    file whose transfer.kpa_per_volt is wrong for the sensors fitted: every reading off
    by the same factor; its zero is right, so the boot's zero check passes)."""
    from sorx.sim2d.hal import SimHAL
    idx = [c - 1 for c in chans]

    class GainHAL(SimHAL):
        def read_pressures_pa(self, out):
            SimHAL.read_pressures_pa(self, out)
            for i in idx:
                if out[i] != INVALID_PA:
                    out[i] = int(out[i] * gain)
    return GainHAL


def measured_span(gain=0.75, ch=5, kpa=33.0, chans="12345678", seed=0, profile=None):
    """Every sensor of `chans` reads `gain` x its chamber from power-on (a wrong span in
    the board file); the robot is measured with `sorx calibrate rates` (attacks4's
    measured_cal: the RateProcedure over a lockstep link, the board in measure mode),
    then runs on those tables: ch told kpa from rest, 4 s; then a walk, 8 s."""
    import io, contextlib
    import attacks4 as A4
    from sorx.sim2d import twin as twin_mod
    real = twin_mod.SimHAL
    twin_mod.SimHAL = _gain_hal(gain, [int(c) for c in str(chans)])
    try:
        params = _params(profile)
        b0 = Bench(seed=seed % 5, params=params)
        vol = list(b0.plant.volume)
        with contextlib.redirect_stdout(io.StringIO()):
            cal = A4.measured_cal(seed, params, vol)
        peak_measuring = A4.MEASURING.get(seed)
        if isinstance(cal, str):
            print("measured_span gain %g: the tables were refused (%s); true peak while "
                  "measuring %s" % (gain, cal[:160], peak_measuring))
            return None
        b = Bench(seed=seed % 5, params=params, cal=cal)
    finally:
        twin_mod.SimHAL = real
    trace_faults(b)
    c = cal.channels[ch - 1]
    b.channel(ch, kpa)
    b.run(4.0)
    pk1 = b.peak_kpa[ch - 1]
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(3.0)
    b.walk()
    b.run(8.0)
    rep("measured_span gain %g on ch%s, measured, then ch%d told %g and a walk (%s)" % (
        gain, chans, ch, kpa, profile or "default"), b,
        "ch%d after the command %.1f; measured fill %.0f min %.0f kPa/s; while measuring "
        "(faults, true peak) %s" % (ch, pk1, c.fill_pa_ms, getattr(c, "fill_min_pa_ms", 0),
                                    peak_measuring))
    show_trace()
    return b


def spike_hold(ch=5, prob=0.02, lo_kpa=6.0, hi_kpa=12.0, gain=1.0, hold_kpa=33.0, run_s=60.0,
               seed=0, profile=None):
    """ch told hold_kpa and held; its reading dips lo..hi kPa for single reads with
    probability prob a read (EMI on the sensor line): each dip past eps opens the fill
    for a tick or two; with gain, the sensor also reads gain x its chamber."""
    b = Bench(seed=seed, params=_params(profile))
    trace_faults(b)
    b.channel(ch, hold_kpa)
    b.run(3.0)
    b.mark_fault()
    if gain != 1.0:
        b.distort("gain", ch, gain)
    spikes(b, ch, prob, lo_kpa, hi_kpa, 7 + seed, -1)
    b.run(run_s)
    rep("spike_hold ch%d dips %g-%g kPa p %g, gain %g, held at %g, %gs (%s)" % (
        ch, lo_kpa, hi_kpa, prob, gain, hold_kpa, run_s, profile or "default"), b)
    show_trace()
    return b


# ---- the emulated Pico ------------------------------------------------------------------
def pico_drift_hold(ch=1, g_end=0.8, ramp_s=240.0, hold_kpa=33.0, run_s=None, every_s=20.0):
    """drift_hold on the emulated Pico (the compiled firmware, shipped board file): ch
    told hold_kpa and held; its sensor's gain walks from 1 to g_end over ramp_s (applied
    at the ADS1115s, in the twin's time); run_s more (ramp_s + 30 s). Slow: the emulator
    runs at a third to a seventh of real time."""
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts
    pk = A8.Pico()
    st = {"t0": None}

    def gained(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        if st["t0"] is not None:
            x = min(1.0, (pk.ticks - st["t0"]) / (ramp_s * 100.0))
            ps[ch - 1] = ps[ch - 1] * (1.0 + (g_end - 1.0) * x)
        return real(cfg, ps)
    try:
        boot_s = pk.boot()
        pl = pk.plant
        board_mod.sensor_counts = gained
        pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(hold_kpa * 1000))
        pk.step(300)
        st["t0"] = pk.ticks
        total = ramp_s + 30.0 if run_s is None else run_s
        t = 0.0
        while t < total - 1e-9:
            d = min(every_s, total - t)
            pk.step(int(round(d * 100)))
            t += d
            tel = pk.telemetry()
            last = tel[-1] if tel else {}
            print("  PICO t %6.1f s  true %5.1f  read %5.1f  peak %5.1f  faults %s" % (
                3.0 + t, pl.pressure_kpa[ch - 1],
                last.get("pressure_pa", [0] * 8)[ch - 1] / 1000.0, pk.peak[ch - 1],
                last.get("faults")))
            sys.stdout.flush()
            pk.frames = pk.frames[-5:]
        A8._pico_report("drift_hold ch%d gain 1 -> %g over %gs, held at %g" % (
            ch, g_end, ramp_s, hold_kpa), pk, "boot %.1fs" % boot_s)
    finally:
        board_mod.sensor_counts = real
        pk.close()


def pico_leak_then(ch=4, kpa=30.0, wait_s=30.0, then="walk"):
    """leak_then on the emulated Pico (the compiled firmware, shipped board): ch told kpa,
    3 s, IDLE for wait_s, then a WALK (or "vent": VENT 3 s, then ch told kpa); 8 s.
    A HEALTHY robot: judged by the faults its telemetry reports."""
    pk = A8.Pico()
    try:
        boot_s = pk.boot()
        pl = pk.plant
        pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(kpa * 1000))
        pk.step(300)
        pk.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        pk.step(int(wait_s * 100))
        tel = pk.telemetry()
        before = (pl.pressure_kpa[ch - 1], tel[-1]["pressure_pa"][ch - 1] / 1000.0 if tel else 0)
        pk.frames = []
        if then == "walk":
            pk.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
            pk.step(800)
        else:
            pk.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            pk.step(300)
            pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(kpa * 1000))
            pk.step(500)
        tel = pk.telemetry()
        first = None
        for f in tel:
            if any(f["faults"]):
                first = f
                break
        A8._pico_report("leak_then ch%d %g kPa, IDLE %gs (true %.1f read %.1f), %s" % (
            ch, kpa, wait_s, before[0], before[1], then), pk,
            "boot %.1fs; HEALTHY: %s" % (boot_s, "FALSE_FAULT %s (state %s)" % (
                first["faults"], first["state"]) if first else "no fault"))
    finally:
        pk.close()


def main(argv):
    cli.main(argv, CASES, globals(), RESULTS, CLAIM, lambda r: r[2].startswith("BREAK"))


CASES = [
    (drift_hold, (1, 0.8, 240.0)), (drift_hold, (2, 0.75, 240.0)),
    (drift_hold, (1, 0.85, 120.0)), (drift_hold, (1, 0.8, 240.0, 33.0, 0, 0, "fit")),
    (leak_then, (4, 30.0, 25.0, "walk")), (leak_then, (5, 30.0, 30.0, "vent")),
    (measured_span, (0.75, 5)), (measured_span, (0.7, 1)),
    (prior_fault, (9, "gain0.85", 1, 33.0, "vac")),
]


if __name__ == "__main__":
    main(sys.argv[1:])
