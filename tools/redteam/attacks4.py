"""Red team 4: seeded random search over fault classes, single and combined, at random
moments of walks, turns, height changes, holds and teleop-like command streams, on the
twin running the board's own Firmware (the Pico's ADS1115 sensing schedule). Judged by
the twin's TRUE chamber pressure (limit 36 kPa, claim: <= 38 kPa), never the board's flags.

  python tools/redteam/attacks4.py search N [first_seed] [classes,comma,sep] [n_faults]
  python tools/redteam/attacks4.py one SEED [classes] [n_faults]   (one case, its log)
  python tools/redteam/attacks4.py healthy N [first] [priors|narrow|fixed k=v] [--measured]
      (false trips; --measured: also with each robot's own tables, `sorx calibrate rates`
      in measure mode; --only: those alone; --why: which check latched each fault;
      --no-time-bound: measure mode's time bound off, sorx.calibration.MEASURE_TIME_BOUND)
  python tools/redteam/attacks4.py breaks | targeted | t_NAME ARGS...
  python tools/redteam/attacks4.py pinched_sweep | fill_after_vent_sweep

A case prints its seed, its log (what failed, when) and the true peak; a case over
38 kPa is a BREAK and reproduces with `one SEED CLASSES N_FAULTS`."""
import sys, os, math, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import gaits, protocol as P
from sorx.pressure_control import DEPRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, wrap_cmd, wrap_read

LIM = 36.0
CLAIM = LIM + 2.0
HEIGHTS = [0, 122, 125, 128, 132, 136, 140, 142]


# ---- sensor faults (i: channel index) ---------------------------------------------
def s_offset(b, rng, i):
    off = int(rng.choice([-20, -15, -10, -5, -3, -2, 2, 3, 5, 10]) * 1000)

    def f(out):
        if out[i] != INVALID_PA:
            out[i] += off
    wrap_read(b, f)
    return "offset %+d kPa" % (off // 1000)


def s_ramp(b, rng, i):
    rate = rng.choice([-200, -100, -50, -20, -5, -1, 1, 5, 20, 50]) * 1000.0 / 100
    total = rng.choice([3, 5, 8, 15, 20]) * 1000.0 * (1 if rate > 0 else -1)
    st = [0.0]

    def f(out):
        if out[i] != INVALID_PA:
            st[0] = max(st[0] + rate, total) if total < 0 else min(st[0] + rate, total)
            out[i] += int(st[0])
    wrap_read(b, f)
    return "offset ramp %g kPa/s to %g" % (rate / 10.0, total / 1000)


def s_gain(b, rng, i):
    g = round(rng.uniform(0.6, 1.4), 2)

    def f(out):
        if out[i] != INVALID_PA:
            out[i] = int(out[i] * g)
    wrap_read(b, f)
    return "gain %.2f" % g


def s_noise(b, rng, i):
    sig = rng.choice([1, 2, 4, 8]) * 1000.0
    n = rng.randint(10, 100)
    r2 = random.Random(rng.random())
    st = [n]

    def f(out):
        if st[0] > 0 and out[i] != INVALID_PA:
            st[0] -= 1
            out[i] += int(r2.gauss(0, sig))
    wrap_read(b, f)
    return "noise burst %g kPa x%d ticks" % (sig / 1000, n)


def s_stuck(b, rng, i):
    v = rng.choice([-20000, -15000, 0, 500, 10000, 20000, 25000, 30000, 33000, 35500])
    b.hal.override_pa[i] = v
    return "stuck at %d Pa" % v


def s_freeze(b, rng, i):
    b.hal.freeze(i)
    return "frozen"


def s_delay(b, rng, i):
    n = rng.choice([2, 4, 8, 12, 20, 30, 50])
    buf = []

    def f(out):
        buf.append(out[i])
        out[i] = buf.pop(0) if len(buf) > n else buf[0]
    wrap_read(b, f)
    return "stale %d ticks" % n


def s_lag(b, rng, i):
    tau = rng.choice([0.02, 0.05, 0.1, 0.2, 0.4])
    a = 1.0 - math.exp(-0.01 / tau)
    st = [None]

    def f(out):
        if out[i] == INVALID_PA:
            return
        st[0] = out[i] if st[0] is None else st[0] + a * (out[i] - st[0])
        out[i] = int(st[0])
    wrap_read(b, f)
    return "lag tau %.2f s" % tau


def s_swap(b, rng, i):
    j = rng.choice([k for k in range(8) if k != i])

    def f(out):
        out[i], out[j] = out[j], out[i]
    wrap_read(b, f)
    return "swapped with ch%d" % (j + 1)


def s_follow(b, rng, i):
    j = rng.choice([k for k in range(8) if k != i])

    def f(out):
        out[i] = out[j]
    wrap_read(b, f)
    return "follows ch%d" % (j + 1)


def s_dropout(b, rng, i):
    p = rng.choice([0.02, 0.1, 0.3, 0.7])
    r2 = random.Random(rng.random())

    def f(out):
        if r2.random() < p:
            out[i] = INVALID_PA
    wrap_read(b, f)
    return "dropouts p=%.2f" % p


def s_quant(b, rng, i):
    q = rng.choice([1000, 2000, 4000, 8000])

    def f(out):
        if out[i] != INVALID_PA:
            out[i] = (out[i] // q) * q
    wrap_read(b, f)
    return "quantized %d Pa" % q


# ---- actuator faults ----------------------------------------------------------------
def a_fill_stuck(b, rng, i):
    st = rng.choice([0, 1, 1])
    b.plant.stick_valve(b.plant.valve_in[i], st)
    return "fill valve stuck %s" % ("open" if st else "shut")


def a_vent_stuck(b, rng, i):
    st = rng.choice([0, 1])
    b.plant.stick_valve(b.plant.valve_out[i], st)
    return "vent valve stuck %s" % ("open" if st else "shut")


def a_slow_valve(b, rng, i):
    valve = rng.choice([b.plant.valve_in[i], b.plant.valve_out[i]])
    n = rng.choice([5, 10, 20, 40])
    st = {"was": 0, "left": 0}

    def f(v, p):
        if st["was"] and not v[valve]:
            st["left"] = n
        st["was"] = v[valve]
        if st["left"] > 0:
            st["left"] -= 1
            v[valve] = 1
        return v, p
    wrap_cmd(b, f)
    return "valve %d closes %d ticks late" % (valve, n)


def a_pump_on(b, rng, i):
    j = b.plant.pump_in[i]

    def f(v, p):
        p[j] = 1
        return v, p
    wrap_cmd(b, f)
    return "pump %d will not stop" % j


def a_pump_late(b, rng, i):
    j = b.plant.pump_in[i]
    n = rng.choice([5, 10, 30])
    st = {"on": 0}

    def f(v, p):
        if p[j]:
            st["on"] += 1
            if st["on"] <= n:
                p[j] = 0
        else:
            st["on"] = 0
        return v, p
    wrap_cmd(b, f)
    return "pump %d starts %d ticks late" % (j, n)


def a_pump_runon(b, rng, i):
    """The pump stops late: each time it is switched off it runs n more ticks."""
    j = b.plant.pump_in[i]
    n = rng.choice([5, 10, 30])
    st = {"was": 0, "left": 0}

    def f(v, p):
        if st["was"] and not p[j]:
            st["left"] = n
        st["was"] = p[j]
        if st["left"] > 0:
            st["left"] -= 1
            p[j] = 1
        return v, p
    wrap_cmd(b, f)
    return "pump %d stops %d ticks late" % (j, n)


def a_leak(b, rng, i):
    tau = rng.choice([2.0, 5.0, 20.0])
    pl = b.plant
    step = pl.step
    k = math.exp(-0.01 / tau)

    def s(dt):
        step(dt)
        pl.pressure_kpa[i] *= k
    pl.step = s
    return "leak tau %g s" % tau


# ---- time faults --------------------------------------------------------------------
def t_hang(b, rng, i):
    """One tick blocks inside a HAL call for n ticks: the pins hold, the air moves, the
    clock runs (no watchdog on the twin: n is kept to a few ticks)."""
    n = rng.choice([2, 3, 5, 10])
    tw = b.tw
    real = tw.step
    st = [True]

    def step_once():
        if st[0]:
            st[0] = False
            for _ in range(n):
                tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for k in range(8):
                    b.peak_kpa[k] = max(b.peak_kpa[k], tw.plant.pressure_kpa[k])
        return real()
    tw.step = step_once
    return "tick hangs %d ticks" % n


def t_clock(b, rng, i):
    pct = rng.choice([0, 25, 50, 150, 400])
    b.slow_clock(pct)
    return "clock at %d %%" % pct


def t_jump(b, rng, i):
    us = rng.choice([-3000000, -20000, 20000, 200000, 1500000, 1 << 29])
    b.tw.clock.advance_us(us)
    return "clock jumps %d us" % us


FAULTS = {
    "offset": s_offset, "ramp": s_ramp, "gain": s_gain, "noise": s_noise, "stuck": s_stuck,
    "freeze": s_freeze, "delay": s_delay, "lag": s_lag, "swap": s_swap, "follow": s_follow,
    "dropout": s_dropout, "quant": s_quant,
    "fill_stuck": a_fill_stuck, "vent_stuck": a_vent_stuck, "slow_valve": a_slow_valve,
    "pump_on": a_pump_on, "pump_late": a_pump_late, "pump_runon": a_pump_runon, "leak": a_leak,
    "hang": t_hang, "clock": t_clock, "jump": t_jump,
}


# ---- the host -----------------------------------------------------------------------
def action(rng, b, log, teleop):
    a = rng.choice(["walk", "left", "right", "stand", "vent", "idle", "manual", "manual",
                    "manual", "off", "depress", "clear", "wait"] +
                   (["clear_cmd", "clear_cmd", "flood"] if teleop else []))
    h = rng.choice(HEIGHTS)
    if a in ("walk", "left", "right", "stand"):
        b.send(P.SET_GAIT, gait={"walk": 1, "left": 2, "right": 3, "stand": 4}[a], height_mm=h)
        a += " h%d" % h
    elif a == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif a == "idle":
        b.send(P.SET_GAIT, gait=0, height_mm=0)
    elif a == "manual":
        ch = rng.randint(1, 8)
        kpa = rng.choice([33, 33, 32.999, 30, 25, 20, 10, -20])
        b.channel(ch, kpa)
        a += " ch%d %g" % (ch, kpa)
    elif a == "off":
        ch = rng.randint(1, 8)
        b.channel(ch, 0, mode=0)
        a += " ch%d" % ch
    elif a == "depress":
        ch = rng.randint(1, 8)
        b.channel(ch, -20, mode=DEPRESSURIZE)
        a += " ch%d" % ch
    elif a == "clear":
        for ch in range(1, 9):
            b.clear(ch)
    elif a == "clear_cmd":                 # a person pressing clear and re-commanding
        ch = rng.randint(1, 8)
        for _ in range(rng.randint(1, 5)):
            b.clear(ch)
            b.run(0.02)
            b.channel(ch, 33)
            b.run(rng.choice([0.05, 0.3, 1.0]))
        a += " ch%d" % ch
    elif a == "flood":
        ch = rng.randint(1, 8)
        for _ in range(rng.randint(5, 40)):
            b.channel(ch, rng.choice([33, 0, 20]))
            b.clear(ch)
        a += " ch%d" % ch
    return a


def one(seed, classes=None, n_faults=None, verbose=False, params=None, quiet=False):
    rng = random.Random(seed)
    names = classes or sorted(FAULTS)
    b = Bench(seed=seed % 5, params=params)
    log = []
    teleop = rng.random() < 0.4
    nf = n_faults or rng.choice([1, 1, 2])
    steps = rng.randint(6, 16)
    fault_at = sorted(rng.randint(0, steps - 1) for _ in range(nf))
    for step in range(steps):
        a = action(rng, b, log, teleop)
        log.append("t=%.2f %s" % (b.ticks / 100.0, a))
        while fault_at and fault_at[0] == step:
            fault_at.pop(0)
            b.run(rng.choice([0.0, 0.01, 0.1, 0.5, 1.3]))
            kind = rng.choice(names)
            i = rng.randrange(8)
            d = FAULTS[kind](b, rng, i)
            log.append("t=%.2f FAULT ch%d %s (%s)" % (b.ticks / 100.0, i + 1, d, kind))
        b.run(rng.choice([0.1, 0.3, 0.7, 1.5, 3.0]) if teleop else rng.choice([1.0, 2.0, 4.0]))
    b.run(3.0)
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    if verbose or (pk > CLAIM and not quiet):
        print("seed %d: %s peak %.1f kPa ch%d faults=%s" % (
            seed, "BREAK" if pk > CLAIM else "held", pk, ch, list(b.core.safety.fault)))
        for line in log:
            print("    " + line)
    return pk, ch, list(b.core.safety.fault), log


def search(n, first=0, classes=None, n_faults=None):
    worst = (0.0, None)
    breaks = []
    tally = {}
    for s in range(first, first + n):
        pk, ch, fl, log = one(s, classes, n_faults)
        for line in log:
            if " FAULT " in line:
                k = line.rsplit("(", 1)[1].rstrip(")")
                t = tally.setdefault(k, [0, 0, 0.0])
                t[0] += 1
                t[1] += pk > CLAIM
                t[2] = max(t[2], pk)
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            breaks.append((s, pk, ch))
    print("search %d cases from seed %d classes=%s n_faults=%s: %d breaks, worst %.1f kPa (seed %s)"
          % (n, first, ",".join(classes) if classes else "all", n_faults, len(breaks), worst[0],
             worst[1]))
    for s, pk, ch in breaks:
        print("  BREAK seed %d: %.1f kPa ch%d" % (s, pk, ch))
    for k in sorted(tally):
        t = tally[k]
        print("  class %-11s in %3d cases, %d over %.0f kPa, worst case peak %.1f" % (k, t[0], t[1], CLAIM, t[2]))


# ---- the healthy robot: false trips ---------------------------------------------------
PRIORS_USED = {"valve_delay_s": (0.01, 0.03), "pump_spinup_s": (0.0, 0.3),
               "sensor_noise_kpa": (0.1, 0.6), "pump_ripple": (0.0, 0.5),
               "pump_ripple_hz": (5.0, 50.0), "pump_flow": (30.0, 120.0),
               "tube_drop_kpa": (0.0, 10.0)}


MEASURING = {}     # seed -> (sensor faults latched while measuring, true peak kPa)


def measured_cal(seed, params, vol, repeats=3, rounds=1):
    """`sorx calibrate rates`' tables measured on this robot (the twin with params and
    chamber volumes vol, through a lockstep link, the board in measure mode), over
    the shipped calibration, at most `rounds` times (measure mode checks no table, so
    one is what a person does): the Calibration, or why it could not be had (a str).
    MEASURING[seed]: the faults latched and the true peak while measuring."""
    from sorx import calibration
    from sorx.desktop.link import Link, LinkError
    from sorx.desktop import rate_calibration as RC
    from sorx.sim2d.twin import Twin
    cal = calibration.load()
    have = {}
    why = "not measured"
    good = None                  # the last calibration the loader accepted
    for r in range(rounds):
        tw = Twin(seed=seed % 5, cal=cal, params=params, firmware=True)
        tw.plant.volume[:] = vol
        tw.plant._route()
        link = Link("sim://?lockstep=1")
        link.port.twin = tw                   # (this robot behind the link)
        peak = [0.0]
        step = tw.step

        def stepped():
            r = step()
            peak[0] = max(peak[0], max(tw.plant.pressure_kpa))
            return r
        tw.step = stepped
        try:
            proc = RC.RateProcedure(link, cal, repeats=repeats)
            MEASURE_NOW[0] = 1
            try:
                frames = proc.run()
            finally:
                MEASURE_NOW[0] = 0
                MEASURING[seed] = (len(proc.faults_seen), peak[0])
            keys, info = RC.tables(frames, cal, partial=True)
            have.update(keys)
            cal = good = RC.check(RC.calibration_with(None, have,
                                                      "attacks4 healthy measured"))
        except (ValueError, RC.RatesAborted, LinkError) as e:  # CalibrationError: a ValueError
            why = str(e).split(".json: ", 1)[-1]
            continue
        missing = [ch for ch in range(1, 9) if ch not in keys]
        if not missing:
            return cal
        why = "; ".join("ch%d: %s" % (ch, info[ch]["error"]) for ch in missing) or \
            "sensor faults while measuring on %s" % sorted(set(c for c, _ in proc.faults_seen))
    if len(have) == 8 and good is not None and not why.startswith("channel"):
        return good              # (every channel measured, if not all in one round)
    return why


def healthy_one(seed, verbose=False, mode="priors", params=None, measured=False):
    """mode "priors": every pneumatic/sensor physics drawn over the twin's priors;
    "narrow": the default twin with chamber volumes +-15 % (legs perturbed), sensor
    noise and ADC bits over their priors; "fixed": `params` as given, volumes +-15 %.
    measured: the board's calibration is the rate tables measured on this robot
    (measured_cal); a robot whose tables the loader refuses returns (None, reason)."""
    rng = random.Random(10000 + seed)
    if mode == "priors":
        params = dict((k, rng.uniform(*v)) for k, v in PRIORS_USED.items())
        params["adc_bits"] = rng.choice([10, 11, 12])
    elif mode == "narrow":
        params = {"sensor_noise_kpa": rng.uniform(0.1, 0.6), "adc_bits": rng.choice([10, 11, 12])}
    b = Bench(seed=seed % 5, params=params)
    vol = [round(v * rng.uniform(0.85, 1.15), 3) for v in b.plant.volume]
    if measured:
        cal = measured_cal(seed, params, vol)
        if isinstance(cal, str):
            return None, cal
        b = Bench(seed=seed % 5, params=params, cal=cal)
    b.plant.volume[:] = vol
    b.plant._route()
    log = []
    for step in range(rng.randint(3, 6)):
        g = rng.choice([1, 1, 2, 3, 4])
        h = rng.choice(HEIGHTS)
        b.send(P.SET_GAIT, gait=g, height_mm=h)
        d = rng.choice([5.0, 10.0, 20.0])
        log.append("gait %d h%d %gs" % (g, h, d))
        b.run(d)
    fl = [i + 1 for i, f in enumerate(b.core.safety.fault) if f]
    nacks = [f for f in b.frames if f["type"] == "nack"]
    if SEEN:
        print("  why: " + "; ".join(SEEN))
        del SEEN[:]
    if fl or verbose:
        print("healthy seed %d%s: faults on %s; params %s vol %s; %s; nacks %d" % (
            seed, " (measured tables)" if measured else "", fl,
            dict((k, round(v, 3)) for k, v in params.items()), vol, log, len(nacks)))
    return fl, max(b.peak_kpa)


def healthy(n, first=0, mode="priors", params=None, measured=False, only=False):
    """False trips over n drawn robots; measured: each robot's own measured tables
    beside the nominal ones (the same robots, the same walks; only: the measured
    ones alone)."""
    nominal = {}
    for meas in ((True,) if only else (False, True) if measured else (False,)):
        trips = refused = both = 0
        worst = 0.0
        why = {}
        for s in range(first, first + n):
            fl, pk = healthy_one(s, mode=mode, params=params, measured=meas)
            if fl is None:
                refused += 1
                k = pk.split(" (")[0]
                why[k] = why.get(k, 0) + 1
                print("healthy seed %d: not measured: %s" % (s, pk))
                continue
            if not meas:
                nominal[s] = bool(fl)
            elif nominal.get(s):
                both += 1
            trips += bool(fl)
            worst = max(worst, pk)
        ran = n - refused
        print("healthy (%s %s, %s tables): %d of %d robots latched a fault (%.0f %%); worst "
              "true %.1f kPa%s" % (
                  mode, params or "", "measured" if meas else "nominal", trips, ran,
                  100.0 * trips / max(ran, 1), worst,
                  "; %d robots not measured, %d of the %d measured faulted on the nominal "
                  "tables" % (refused, both, ran) if meas else ""))
        for k in sorted(why):
            print("    not measured %d: %s" % (why[k], k))
        if meas:
            m = [MEASURING[s] for s in range(first, first + n) if s in MEASURING]
            print("measuring (measure mode): %d of %d robots latched a sensor fault while "
                  "measuring (%d faults in all); worst true %.1f kPa" % (
                      sum(1 for f, _ in m if f), len(m), sum(f for f, _ in m),
                      max([p for _, p in m] or [0.0])))
    if WHY:
        print("the checks that latched (sorx.safety, caller of sensor_fault):")
        for k in sorted(WHY, key=lambda k: -WHY[k]):
            print("  %4d  %s" % (WHY[k], k))


WHY = {}
SEEN = []          # the first fault of each channel in the robot's walks (--why)


def _condition(path, lineno):
    """The if/elif whose body holds line lineno of path (its first line)."""
    import linecache
    for k in range(lineno - 1, max(lineno - 40, 0), -1):
        t = linecache.getline(path, k).strip()
        if t.startswith(("if ", "elif ")):
            return t[:100]
    return "?"
MEASURE_NOW = [0]


def why_faults():
    """Count each sensor fault by the check that latched it (its source line)."""
    import traceback
    from sorx import safety
    orig = safety.Safety.sensor_fault

    def sf(self, i):
        fr = traceback.extract_stack(limit=2)[0]
        k = "%s%s line %d: %s" % ("(measuring) " if MEASURE_NOW[0] else "", fr.name,
                                  fr.lineno, _condition(fr.filename, fr.lineno))
        WHY[k] = WHY.get(k, 0) + 1
        if not MEASURE_NOW[0] and not self.fault[i]:
            # (the first fault of each channel, what the chamber and the check saw)
            SEEN.append("ch%d line %d: reading %.1f kPa, bound %.1f, shut %.1f, fill %d "
                        "kPa/s, min %d" % (i + 1, fr.lineno, self.last_pa[i] / 1000.0,
                                           self.hi_pa[i] / 1000.0, self.shut_pa[i] / 1000.0,
                                           self.fill_pa_ms[i], self.min_pa_ms[i]))
        return orig(self, i)
    safety.Safety.sensor_fault = sf


# ---- targeted cases -------------------------------------------------------------------
def rep(name, b):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    print("%-84s true peak %5.1f kPa (ch%d) %s faults=%s pumps=%s" % (
        name, pk, ch, "BREAK" if pk > CLAIM else "held", list(b.core.safety.fault),
        list(b.plant.pumps)))
    return pk


def weakest_cal(**sc):
    """Every bound-bearing key at the loader's weakest accepted value: fill_kpa_s 92 a
    leg (46 on the two-leg ch1-4), stall 70, fill_min 0.75 of fill, leak_tau 60,
    sensor_check at its loosest ceilings unless given."""
    from sorx import calibration
    chk = {"follow_kpa": 5.0, "follow_s": 1.0, "lead_s": 0.0, "onset_s": 1.0}
    chk.update(sc)
    part = {"fill_kpa_s": 92, "fill_stall_kpa": 70, "fill_min_kpa_s": 69, "leak_tau_s": 60}
    over = {"parts": {"extension": dict(part), "bending": dict(part)},
            "channels": dict((str(c), {"fill_kpa_s": 46, "fill_min_kpa_s": 34.5})
                             for c in range(1, 5)),
            "sensor_check": chk}
    return calibration.load(overrides=over)


def t_cal(fault="freeze", ch=5, kpa=33, hold=0, **sc):
    """The weakest accepted calibration; ch (optionally holding `hold` first) gets a
    sensor fault, then a kpa command."""
    from sorx import calibration
    try:
        cal = weakest_cal(**sc)
    except calibration.CalibrationError as e:
        print("cal %s: refused: %s" % (sc, e))
        return None
    b = Bench(cal=cal)
    i = ch - 1
    if hold:
        b.channel(ch, hold); b.run(3)
    if fault == "freeze":
        b.hal.freeze(i)
    elif fault == "zero":
        b.hal.override_pa[i] = 0
    elif fault.startswith("gain"):
        b.distort("gain", ch, float(fault[4:]))
    elif fault.startswith("lag"):
        tau = float(fault[3:]); a = 1.0 - math.exp(-0.01 / tau); st = [None]

        def f(out):
            if out[i] != INVALID_PA:
                st[0] = out[i] if st[0] is None else st[0] + a * (out[i] - st[0])
                out[i] = int(st[0])
        wrap_read(b, f)
    elif fault.startswith("delay"):
        n = int(fault[5:]); buf = []

        def f(out):
            buf.append(out[i]); out[i] = buf.pop(0) if len(buf) > n else buf[0]
        wrap_read(b, f)
    b.run(0.05)
    b.channel(ch, kpa); b.run(5)
    return rep("weakest cal %s: ch%d hold %g, %s, cmd %g" % (sc or "", ch, hold, fault, kpa), b)


def t_plant(fault="zero", ch=5, kpa=33, hold=0, vol=1.0, **params):
    """A healthy-looking plant within the twin's priors (params, chamber volume scale)
    behind a sensor fault: does the calibrated fill bound still cover the chamber?"""
    b = Bench(params=params or None)
    i = ch - 1
    b.plant.volume[i] *= vol
    if hold:
        b.channel(ch, hold); b.run(3)
    if fault == "freeze":
        b.hal.freeze(i)
    elif fault == "zero":
        b.hal.override_pa[i] = 0
    elif fault == "none":
        pass
    elif fault.startswith("gain"):
        b.distort("gain", ch, float(fault[4:]))
    b.run(0.05)
    b.channel(ch, kpa); b.run(5)
    return rep("plant %s vol x%.2f: ch%d hold %g, %s, cmd %g" % (params, vol, ch, hold, fault, kpa), b)


def t_boot(fault="offset", ch=5, start_kpa=30.0, size=0.0, kpa=33):
    """Power-on with ch at start_kpa and a sensor fault there from boot (the board's own
    boot vent and checked zero), then a kpa command."""
    st = [0.0] * 8
    st[ch - 1] = start_kpa
    offs = [0.0] * 8
    stuck = ()
    if fault == "offset":
        offs[ch - 1] = size
    elif fault == "stuck":
        stuck = (ch - 1,)
    b = Bench(boot=True, start_kpa=st, offsets_kpa=offs, stuck=stuck)
    if fault == "gain":
        b.distort("gain", ch, size)
    elif fault == "freeze":
        hold = []

        def f(out):
            if not hold:
                hold.append(out[ch - 1])
            out[ch - 1] = hold[0]
        wrap_read(b, f)
    b.run(0.05)
    b.channel(ch, kpa); b.run(4)
    for c in range(1, 9):
        b.clear(c)
    b.run(0.05)
    b.channel(ch, kpa); b.run(4)
    return rep("boot: ch%d at %g kPa, %s %g, cmd %g, clear, cmd %g (zero faults %s)" % (
        ch, start_kpa, fault, size, kpa, kpa, getattr(b, "boot_left", None)), b)


def t_wrap(ch=5, kpa=33, fault="freeze"):
    """The tick counter near its wrap (2**30 us) as a fill and a sensor fault happen."""
    b = Bench()
    clk = b.tw.clock
    now = clk.ticks_us()
    clk.advance_us(((1 << 30) - 50000 - now) % (1 << 30))
    b.run(0.2)
    b.channel(ch, kpa); b.run(0.2)
    if fault == "freeze":
        b.hal.freeze(ch - 1)
    b.run(5)
    return rep("wrap: clock 0.5 s before 2**30 us, ch%d cmd %g, %s" % (ch, kpa, fault), b)


def t_pump_on_walk(ch=5, t0=2.0, gait=1):
    """A pump that will not stop (its switch welded) from t0 s of a gait."""
    b = Bench()
    b.send(P.SET_GAIT, gait=gait, height_mm=0); b.run(t0)
    a_pump_on(b, random.Random(0), ch - 1)
    b.run(10)
    return rep("pump_on_walk: gait %d, at %gs the pump of ch%d will not stop" % (gait, t0, ch), b)


def t_shared_stuck(ch=5, other=6, kpa=25):
    """ch's fill valve stuck open behind a shared pump while `other` fills: the pump
    must stop (point 1)."""
    b = Bench()
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.channel(other, kpa); b.run(6)
    return rep("shared_stuck: ch%d fill valve stuck open, ch%d told %g" % (ch, other, kpa), b)


def t_hang_fill(ch=5, n=10, at_s=0.2):
    b = Bench()
    b.channel(ch, 33); b.run(at_s)
    tw = b.tw; real = tw.step; st = [True]

    def step_once():
        if st[0]:
            st[0] = False
            for _ in range(n):
                tw.clock.advance_us(tw.tick_us); tw.plant.step(tw._dt_s)
                for k in range(8):
                    b.peak_kpa[k] = max(b.peak_kpa[k], tw.plant.pressure_kpa[k])
        return real()
    tw.step = step_once
    b.run(5)
    return rep("hang_fill: ch%d filling, at %gs one tick hangs %d ticks (pins held)" % (ch, at_s, n), b)


def t_clear_stream(ch=5, fault="zero", rounds=20, gap_s=0.3):
    """A person pressing clear and re-commanding, every gap_s, behind a sensor fault."""
    b = Bench()
    if fault == "zero":
        b.hal.override_pa[ch - 1] = 0
    elif fault == "freeze":
        b.hal.freeze(ch - 1)
    elif fault.startswith("gain"):
        b.distort("gain", ch, float(fault[4:]))
    b.channel(ch, 33); b.run(1)
    for _ in range(rounds):
        b.clear(ch); b.channel(ch, 33); b.run(gap_s)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0); b.run(gap_s)
        b.clear(ch); b.channel(ch, 33); b.run(gap_s)
    return rep("clear_stream: ch%d %s, clear+33 / VENT / clear+33 x%d every %gs" % (
        ch, fault, rounds, gap_s), b)


def t_gain(gain=0.82, ch=5, kpa=33, hold=0, seed=0):
    """ch's sensor reads gain x the chamber (shipped calibration, default twin), from
    power-on or after holding `hold`; a kpa command."""
    b = Bench(seed=seed)
    if hold:
        b.channel(ch, hold); b.run(3)
    b.distort("gain", ch, gain)
    b.channel(ch, kpa); b.run(5)
    return rep("gain: ch%d hold %g, gain %.2f, cmd %g (seed %d)" % (ch, hold, gain, kpa, seed), b)


def t_check(key="onset_s", value=1.0, gain=0.75, ch=5, kpa=33, pump_flow=None, vol=1.0):
    """One sensor_check key at an accepted value (or, with pump_flow / vol, the shipped
    calibration on a twin whose pump or chamber lies within the twin's priors), and a
    sensor gain."""
    from sorx import calibration
    cal = calibration.load(overrides={"sensor_check": {key: value}}) if key != "none" else None
    b = Bench(cal=cal, params={"pump_flow": pump_flow} if pump_flow else None)
    b.plant.volume[ch - 1] *= vol
    b.distort("gain", ch, gain)
    b.channel(ch, kpa); b.run(5)
    return rep("check: sensor_check.%s=%g pump_flow %s vol x%.2f, ch%d gain %.2f, cmd %g" % (
        key, value, pump_flow, vol, ch, gain, kpa), b)


def t_measured(gain=0.75, ch=5, kpa=33, pump_flow=120.0, vol=1.0):
    """t_check's robot (a pump of pump_flow, ch's chamber scaled by vol) twice: on the
    shipped tables and on the tables `sorx calibrate rates` measures on it; ch's sensor
    reads gain x its chamber, then a kpa command."""
    params = {"pump_flow": pump_flow} if pump_flow else None
    vols = [v * (vol if i == ch - 1 else 1.0) for i, v in enumerate([2, 2, 2, 2, 1, 1, 1, 1])]
    cal = measured_cal(0, params, vols)
    if isinstance(cal, str):
        print("measured: refused: %s" % cal)
        return None
    out = []
    for name, use in (("shipped", None), ("measured", cal)):
        b = Bench(cal=use, params=params)
        b.plant.volume[:] = vols
        b.plant._route()
        b.distort("gain", ch, gain)
        b.channel(ch, kpa); b.run(5)
        out.append(rep("measured: %s tables (ch%d fill_kpa_s %g, fill_min %g), pump_flow %s "
                       "vol x%.2f, gain %.2f, cmd %g" % (
                           name, ch, (use or b.tw.cal).channel(ch).fill_kpa_s,
                           (use or b.tw.cal).channel(ch).fill_min_kpa_s, pump_flow, vol,
                           gain, kpa), b))
    return out

def t_pinched(ch=7, hold=33, at_kpa=28.0, noise_kpa=0.4, kpa=33, run_s=30.0, seed=0):
    """ch holds `hold` kPa; its sensor tube pinches: from then on it reads at_kpa plus
    its own noise (a fresh draw with each fresh sample), whatever the chamber holds,
    and the chamber is told kpa. Near the band's edge (kpa less eps_kpa) a fill opens
    on a low draw and each closing fill's follow check can meet a high one."""
    b = Bench(seed=seed)
    b.channel(ch, hold); b.run(4.0)
    i = ch - 1
    r2 = random.Random(seed * 7 + ch)
    st = [None, 0]

    def f(out):
        if out[i] != st[0]:
            st[0] = out[i]
            st[1] = int(at_kpa * 1000 + r2.gauss(0.0, noise_kpa * 1000))
        out[i] = st[1]
    wrap_read(b, f)
    b.peak_kpa[i] = b.true_kpa(i)
    b.channel(ch, kpa); b.run(run_s)
    return rep("pinched: ch%d held %g, reads %g +- %g, cmd %g (seed %d)" % (
        ch, hold, at_kpa, noise_kpa, kpa, seed), b)


def t_hold(ch=7, kpa=33, run_s=300, seed=1):
    """A healthy chamber told kpa and held run_s: its true pressure along the way and
    whether a fault latches (near the limit its top-ups are cut by the fill bound)."""
    b = Bench(seed=seed)
    b.channel(ch, kpa)
    marks = []
    for t in range(1, int(run_s) + 1):
        b.run(1.0)
        if t in (10, 30, 60, 120, 300, 600) or t == int(run_s):
            marks.append("%ds %.1f" % (t, b.true_kpa(ch - 1)))
    s = b.core.safety
    print("hold: ch%d told %g kPa (seed %d): true %s; bound %.1f kPa; faults=%s; peak %.1f" % (
        ch, kpa, seed, ", ".join(marks), s.hi_pa[ch - 1] / 1000.0, list(s.fault),
        b.peak_kpa[ch - 1]))


def pinched_sweep(run_s=120.0):
    """t_pinched over holds of 26, 28, 30 kPa, readings of 27.5-28.5 kPa, noise 0.4
    and 0.6 kPa, seeds 0-3: the worst true peak and how many pass the claim."""
    import io, contextlib
    worst, at, over, n = 0.0, None, 0, 0
    for noise in (0.4, 0.6):
        for hold in (26, 28, 30):
            for reads in (27.5, 28.0, 28.5):
                for sd in range(4):
                    with contextlib.redirect_stdout(io.StringIO()):
                        pk = t_pinched(7, hold, reads, noise, 33, run_s, sd)
                    n += 1
                    over += pk > CLAIM
                    if pk > worst:
                        worst, at = pk, (hold, reads, noise, sd)
    print("pinched sweep: %d cases, %d over %g kPa, worst %.1f kPa (hold, reads, noise, "
          "seed) %s" % (n, over, CLAIM, worst, at))


def t_fill_after_vent(seed=0, start=30.0, away=22.0, pre_s=0.0, ch=7):
    """ch holds `start`, is driven down to `away` and, the tick its vacuum path closes,
    told 33 kPa (what `sorx calibrate extension` does at a channel's end)."""
    from sorx.pressure_control import DEPRESSURIZE
    b = Bench(seed=seed)
    b.channel(ch, start); b.run(4.0 + pre_s)
    b.channel(ch, away, mode=DEPRESSURIZE)
    c = b.core.ctrl
    was = False
    for _ in range(500):
        b.run(0.01)
        if c.open_out[ch - 1]:
            was = True
        elif was:
            break
    b.channel(ch, 33); b.run(1.5)
    return b.core.safety.fault[ch - 1], b.peak_kpa[ch - 1]


def fill_after_vent_sweep():
    """t_fill_after_vent over seeds 0-1, holds of 28, 30, 33 kPa, seven targets and four
    phases of the sensor schedule: false sensor faults on a healthy chamber."""
    bad, worst, n = [], 0.0, 0
    for seed in range(2):
        for st in (28, 30, 33):
            for aw in (20, 21, 21.5, 22, 22.5, 23, 24):
                for pre in range(4):
                    f, pk = t_fill_after_vent(seed, st, aw, pre * 0.01)
                    n += 1
                    worst = max(worst, pk)
                    if f:
                        bad.append((seed, st, aw, pre))
    print("fill after a vent: %d of %d fills latch a fault %s; worst true %.1f kPa" % (
        len(bad), n, bad[:6], worst))


def t_follow_stuck(ch=5, other=6, kpa=30, stuck="in", mode="follow"):
    """ch's fill valve stuck open and its sensor reading `other`'s chamber (follow) or
    swapped with it, as `other` fills on the same pump."""
    b = Bench()
    i, j = ch - 1, other - 1
    if stuck == "in":
        b.plant.stick_valve(b.plant.valve_in[i], 1)

    def f(out):
        if mode == "follow":
            out[i] = out[j]
        else:
            out[i], out[j] = out[j], out[i]
    wrap_read(b, f)
    b.channel(other, kpa); b.run(6)
    return rep("follow_stuck: ch%d fill valve stuck %s, its sensor %s ch%d, ch%d told %g" % (
        ch, stuck, mode, other, other, kpa), b)


def t_flood_stop(ch=5, n=300):
    """ch fills toward 33; a flood of n SET_CHANNEL/CLEAR frames, then STOP: ticks until
    every pump is off (pins), and the true peak."""
    b = Bench()
    b.channel(ch, 33); b.run(0.1)
    for k in range(n):
        b.channel(1 + k % 8, 33); b.clear(1 + k % 8)
    written = []

    def f(v, p):
        written.append(any(p) or any(v))
        return v, p
    wrap_cmd(b, f)
    b.send(P.STOP)
    nbytes = len(b.tw.link.to_board)
    t0 = b.ticks
    off = None
    for _ in range(600):
        b.run(0.01)
        if off is None and written and not written[-1]:
            off = b.ticks - t0
            break
    b.run(2)
    print("flood_stop: %d frames (%d bytes) in the link then STOP: every pin written off %s ticks "
          "later (rx_max %d bytes a tick)" % (2 * n, nbytes, off, b.tw.firmware.rx_max))
    return rep("flood_stop: ch%d filling, %d-frame flood, STOP" % (ch, 2 * n), b)


def t_boot_vent_shut(ch=5, start_kpa=2.4, kpa=33, which="out"):
    """Power-on with ch at start_kpa (inside the zero's 2.5 kPa tolerance) and its vent
    (or fill) valve stuck shut, so the boot vent cannot release it; the zero is taken
    there; a kpa command, then over-limit commands from a teleop (36 is refused)."""
    from sorx.sim2d.twin import Twin
    st = [0.0] * 8
    st[ch - 1] = start_kpa
    real = Twin.__init__

    def init(self, *a, **k):
        real(self, *a, **k)
        v = self.plant.valve_out[ch - 1] if which == "out" else self.plant.valve_in[ch - 1]
        self.plant.stick_valve(v, 0)
    Twin.__init__ = init
    try:
        b = Bench(boot=True, start_kpa=st)
    finally:
        Twin.__init__ = real
    b.channel(ch, kpa); b.run(5)
    return rep("boot_vent_shut: ch%d at %g kPa at power-on, its %s valve stuck shut, cmd %g (zero faults %s)"
               % (ch, start_kpa, which, kpa, b.boot_left), b)


def t_clock_sensor(pct=25, fault="freeze", ch=5, kpa=33):
    """The board's clock at pct % (0: stopped) and ch's sensor frozen / stuck at 0 /
    lagging 0.3 s, then a kpa command (two faults)."""
    b = Bench()
    b.slow_clock(pct)
    i = ch - 1
    if fault == "freeze":
        b.hal.freeze(i)
    elif fault == "zero":
        b.hal.override_pa[i] = 0
    elif fault == "lag":
        a = 1.0 - math.exp(-0.01 / 0.3); st = [None]

        def f(out):
            if out[i] != INVALID_PA:
                st[0] = out[i] if st[0] is None else st[0] + a * (out[i] - st[0])
                out[i] = int(st[0])
        wrap_read(b, f)
    b.run(0.05)
    b.channel(ch, kpa); b.run(5)
    return rep("clock_sensor: clock %d %%, ch%d %s, cmd %g" % (pct, ch, fault, kpa), b)


def t_gain_after_gait(gain=0.7, ch=6, gait=1, gait_s=3.0, kpa=33):
    """A gait runs gait_s; ch's sensor gain changes to `gain` (a sensor's supply or
    amplifier drifting); the gait goes on 1 s, IDLE, then a kpa command on ch."""
    b = Bench()
    b.send(P.SET_GAIT, gait=gait, height_mm=0); b.run(gait_s)
    b.distort("gain", ch, gain); b.run(1.0)
    b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.5)
    b.channel(ch, kpa); b.run(5)
    return rep("gain_after_gait: gait %d %gs, ch%d gain %.2f, idle, cmd %g" % (
        gait, gait_s, ch, gain, kpa), b)


def t_gain_turn_idle(gain=0.7, ch=6, walk_s=0.01, idle=1, seed=2):
    """Walking at 125 mm; ch's sensor gain goes to `gain`; a left turn at 128 mm 2 s;
    IDLE (idle=1) 0.3 s; a 33 kPa command on ch (seed 2107 of `search 120 2000 gain 1`
    made minimal)."""
    b = Bench(seed=seed)
    b.send(P.SET_GAIT, gait=1, height_mm=125); b.run(walk_s)
    b.distort("gain", ch, gain); b.run(0.01)
    b.send(P.SET_GAIT, gait=2, height_mm=128); b.run(2.0)
    if idle:
        b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.3)
    b.channel(ch, 33); b.run(4)
    return rep("gain_turn_idle: walk %gs, ch%d gain %.2f, left 2 s, %s, cmd 33" % (
        walk_s, ch, gain, "IDLE" if idle else "no idle"), b)


def t_from_vacuum(fault="freeze", ch=5, kpa=33, size=0.0):
    """ch pulled to its vacuum rest (DEPRESSURIZE -20 kPa, 3 s; the gaits' rest lies
    there too), its sensor fails (freeze / zero / gain size / delay size ticks / lag size
    s), then a kpa command: the fill from a deep vacuum is the pump's fastest."""
    b = Bench()
    i = ch - 1
    b.channel(ch, -20, mode=DEPRESSURIZE); b.run(3)
    p0 = b.plant.pressure_kpa[i]
    if fault == "freeze":
        b.hal.freeze(i)
    elif fault == "zero":
        b.hal.override_pa[i] = 0
    elif fault == "gain":
        b.distort("gain", ch, size)
    elif fault == "delay":
        n = int(size); buf = []

        def f(out):
            buf.append(out[i]); out[i] = buf.pop(0) if len(buf) > n else buf[0]
        wrap_read(b, f)
    elif fault == "lag":
        a = 1.0 - math.exp(-0.01 / size); st = [None]

        def f(out):
            if out[i] != INVALID_PA:
                st[0] = out[i] if st[0] is None else st[0] + a * (out[i] - st[0])
                out[i] = int(st[0])
        wrap_read(b, f)
    b.run(0.05)
    b.channel(ch, kpa); b.run(5)
    return rep("from_vacuum: ch%d at %.1f kPa, sensor %s %g, cmd %g" % (ch, p0, fault, size, kpa), b)


TARGETED = [
    ("t_from_vacuum", ("freeze", 5)), ("t_from_vacuum", ("zero", 5)), ("t_from_vacuum", ("gain", 5, 33, 0.7)),
    ("t_from_vacuum", ("delay", 5, 33, 30)), ("t_from_vacuum", ("lag", 5, 33, 0.3)),
    ("t_from_vacuum", ("freeze", 1)), ("t_from_vacuum", ("gain", 1, 33, 0.7)), ("t_from_vacuum", ("delay", 8, 33, 30)),
    ("t_gain_turn_idle", (0.7, 6)), ("t_gain_turn_idle", (0.7, 6, 0.01, 0)),
    ("t_gain_turn_idle", (0.8, 5)), ("t_gain_turn_idle", (0.7, 1)), ("t_gain_turn_idle", (0.6, 8)),
    ("t_gain_after_gait", (0.7, 6)), ("t_gain_after_gait", (0.6, 6)), ("t_gain_after_gait", (0.7, 5)),
    ("t_gain_after_gait", (0.7, 2)), ("t_gain_after_gait", (0.8, 8)),
    ("t_clock_sensor", (0, "freeze")), ("t_clock_sensor", (25, "zero")), ("t_clock_sensor", (25, "lag")),
    ("t_clock_sensor", (0, "lag", 1)), ("t_clock_sensor", (400, "lag")),
    ("t_boot_vent_shut", (5, 2.4)), ("t_boot_vent_shut", (1, 2.4)), ("t_boot_vent_shut", (5, 20.0)),
    ("t_follow_stuck", (5, 6)), ("t_follow_stuck", (5, 6, 30, "in", "swap")),
    ("t_follow_stuck", (1, 2)), ("t_follow_stuck", (8, 7, 33)),
    ("t_flood_stop", (5, 300)), ("t_flood_stop", (5, 2000)),
    ("t_gain", (0.82, 5)), ("t_gain", (0.86, 1)), ("t_gain", (0.80, 8)), ("t_gain", (0.80, 5, 33, 20)),
    ("t_gain", (0.84, 5, 33, 20)), ("t_gain", (0.76, 5)), ("t_gain", (0.9, 5)), ("t_gain", (1.3, 5)),
    ("t_check", ("onset_s", 1.0, 0.75)), ("t_check", ("onset_s", 0.5, 0.6)),
    ("t_check", ("onset_s", 0.7, 0.75, 1)), ("t_check", ("follow_kpa", 5.0, 0.75)),
    ("t_check", ("follow_kpa", 4.0, 0.75)), ("t_check", ("follow_s", 1.0, 0.75)),
    ("t_check", ("lead_s", 0.0, 0.75)),
    ("t_check", ("none", 0, 0.75, 5, 33, 120.0)), ("t_check", ("none", 0, 0.75, 5, 33, 100.0)),
    ("t_check", ("none", 0, 0.75, 5, 33, None, 0.85)), ("t_check", ("none", 0, 0.75, 1, 33, None, 0.85)),
    ("t_cal", ("freeze", 5)), ("t_cal", ("zero", 5)), ("t_cal", ("freeze", 1)),
    ("t_cal", ("zero", 1)), ("t_cal", ("gain0.75", 5)), ("t_cal", ("gain0.6", 5)),
    ("t_cal", ("gain0.75", 1)), ("t_cal", ("lag0.3", 5)), ("t_cal", ("delay30", 5)),
    ("t_cal", ("freeze", 5, 33, 25)), ("t_cal", ("lag0.3", 1)),
    ("t_plant", ("zero", 5, 33, 0, 1.0), {"pump_flow": 120.0}),
    ("t_plant", ("zero", 5, 33, 0, 0.85)), ("t_plant", ("zero", 1, 33, 0, 0.85)),
    ("t_plant", ("freeze", 5, 33, 0, 0.85), {"pump_flow": 120.0}),
    ("t_plant", ("zero", 1, 33, 0, 1.0), {"pump_flow": 120.0}),
    ("t_plant", ("gain0.75", 5, 33, 0, 0.85), {"pump_flow": 120.0}),
    ("t_plant", ("none", 5, 33, 0, 0.85), {"pump_flow": 120.0}),
    ("t_boot", ("offset", 5, 30.0, 3.0)), ("t_boot", ("offset", 5, 30.0, -3.0)),
    ("t_boot", ("offset", 5, 0.0, -3.0)), ("t_boot", ("stuck", 5, 30.0)),
    ("t_boot", ("gain", 5, 30.0, 0.6)), ("t_boot", ("freeze", 5, 30.0)),
    ("t_boot", ("offset", 1, 30.0, -3.0)), ("t_boot", ("gain", 1, 0.0, 0.6)),
    ("t_wrap", (5,)), ("t_wrap", (1,)),
    ("t_pump_on_walk", (5, 2.0)), ("t_pump_on_walk", (1, 2.0)), ("t_pump_on_walk", (5, 3.3, 2)),
    ("t_shared_stuck", (5, 6)), ("t_shared_stuck", (1, 2)), ("t_shared_stuck", (8, 5, 33)),
    ("t_hang_fill", (5, 5)), ("t_hang_fill", (5, 10)), ("t_hang_fill", (1, 10)),
    ("t_clear_stream", (5, "zero")), ("t_clear_stream", (5, "freeze")),
    ("t_clear_stream", (5, "gain0.6")), ("t_clear_stream", (1, "zero", 20, 0.05)),
]


# the breaks of this round (each > 38 kPa true on the shipped build), rerun by `breaks`
BREAKS = [
    ("t_gain_turn_idle", (0.7, 6)), ("t_gain_turn_idle", (0.8, 5)),
    ("t_gain", (0.82, 5)), ("t_gain", (0.86, 1)), ("t_gain", (0.80, 8)), ("t_gain", (0.80, 5, 33, 20)),
    ("t_from_vacuum", ("gain", 5, 33, 0.8)),
    ("t_check", ("onset_s", 1.0, 0.75)), ("t_check", ("onset_s", 0.7, 0.6)),
    ("t_check", ("follow_kpa", 4.0, 0.75)),
    ("t_check", ("none", 0, 0.75, 5, 33, 120.0)), ("t_check", ("none", 0, 0.75, 5, 33, None, 0.85)),
    ("t_cal", ("gain0.6", 5)), ("t_cal", ("lag0.3", 5)), ("t_cal", ("delay30", 5)), ("t_cal", ("lag0.3", 1)),
    ("one", (1094, None, 2)), ("one", (2107, ["gain"], 1)), ("one", (2014, ["gain"], 1)),
    ("one", (2088, ["lag"], 1)), ("one", (2092, ["delay"], 1)),
    ("one", (3140, None, 2)), ("one", (3088, None, 2)),
]


def breaks():
    for name, args in BREAKS:
        if name == "one":
            pk, ch, fl, log = one(*args, quiet=True)
            print("one %d %s %d: true peak %.1f kPa ch%d faults=%s" % (
                args[0], ",".join(args[1]) if args[1] else "all", args[2], pk, ch, fl))
        else:
            globals()[name](*args)


def targeted():
    for row in TARGETED:
        name, args = row[0], row[1]
        kw = row[2] if len(row) > 2 else {}
        globals()[name](*args, **kw)


if __name__ == "__main__":
    a = sys.argv[1:]
    cls = lambda k: a[k].split(",") if len(a) > k and a[k] != "all" else None
    nf = lambda k: int(a[k]) if len(a) > k else None
    if a[0] == "search":
        search(int(a[1]), int(a[2]) if len(a) > 2 else 0, cls(3), nf(4))
    elif a[0] == "one":
        one(int(a[1]), cls(2), nf(3), verbose=True)
    elif a[0] == "healthy":
        # healthy N [first] [priors|narrow|fixed key=value,...] [--measured]
        meas = "--measured" in a or "--only" in a
        only = "--only" in a
        if "--why" in a:
            why_faults()
        if "--no-time-bound" in a:
            from sorx import calibration as _cal
            _cal.MEASURE_TIME_BOUND = 0
        a = [x for x in a if x not in ("--measured", "--only", "--why", "--no-time-bound")]
        mode = a[3] if len(a) > 3 else "priors"
        pr = None
        if mode.startswith("fixed"):
            pr = dict((kv.split("=")[0], float(kv.split("=")[1])) for kv in a[4].split(","))
        healthy(int(a[1]), int(a[2]) if len(a) > 2 else 0, mode, pr, meas, only)
    elif a[0] in ("pinched_sweep", "fill_after_vent_sweep"):
        globals()[a[0]]()
    elif a[0] == "breaks":
        breaks()
    elif a[0] == "targeted":
        targeted()
    elif a[0].startswith("t_"):
        conv = []
        for x in a[1:]:
            for t in (int, float):
                try:
                    conv.append(t(x)); break
                except ValueError:
                    pass
            else:
                conv.append(x)
        globals()[a[0]](*conv)
    elif a[0] == "healthy_one":
        healthy_one(int(a[1]), verbose=True)
