"""Red team 14 (issue 21): fault classes and combinations round 13 did not draw, on the
twin running the board's own Firmware (sim2d/faults.py's Bench, 100 Hz lockstep), judged
by the twin's TRUE chamber pressure (limit 36 kPa, a break over 38 or under -40 kPa) and,
on a healthy robot, by any fault latched; and the host's pose guard in `sorx track`
(poses out of order, stale, a body swapping ids, slow drifts) judged by the TRUE body pose.
Findings: redteam14.md.

  python tools/redteam/attacks14.py NAME ARGS...     one case or sweep

Firmware: search14 / case14 (attacks13's drawn scripts with round 14's fault kinds added:
noise on a distrusted reading, a sensor clipped at a value, a reading frozen with noise,
intermittent freezes, a leaking chamber, a swap across pumps, faults present from
power-on; a person clearing and re-commanding in a storm), named cases below.
Host: track14 (poses altered after the tracker's first turn or from a time).
"""
import sys, os, math, random, time, io, contextlib
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests"))
sys.path.insert(0, HERE)
import tree_import
tree_import.install()
import attacks12 as A12
import attacks13 as A13

CLAIM = 38.0
FLOOR = -40.0
MATE = {1: 3, 3: 1, 2: 4, 4: 2, 5: 6, 6: 5, 7: 8, 8: 7}
FAR = {1: 5, 5: 1, 2: 6, 6: 2, 3: 7, 7: 3, 4: 8, 8: 4}     # another pump's channel


def _F():
    from sorx.sim2d import faults as F
    return F


# ---- round 14's fault kinds -----------------------------------------------------------
NEW14 = ("tube_off", "noise_big", "clip_hi", "clip_lo", "freeze_noise", "intermittent", "leak",
         "swap_far", "swap_noise", "lag_noise", "const")
HW14 = A13.HW13 + NEW14 + NEW14      # the new kinds drawn twice as often


def _noise(b, i, sd_kpa, seed):
    from sorx.safety import INVALID_PA
    F = _F()
    rr = random.Random(seed)

    def f(out):
        if out[i] != INVALID_PA:
            out[i] += int(rr.gauss(0, sd_kpa * 1000))
    F.wrap_read(b, f)


def _leak(b, i, tau_s):
    """Chamber i leaks to atmosphere with time constant tau_s (a torn chamber, a loose
    fitting), whatever its valves."""
    pl = b.plant
    step = pl.step

    def st(dt_s):
        step(dt_s)
        pl.pressure_kpa[i] *= math.exp(-dt_s / tau_s)
    pl.step = st


def apply14(b, k, ch, x, log, t):
    from sorx.safety import INVALID_PA
    F = _F()
    i = ch - 1
    if k not in NEW14:
        return A13._apply13_orig(b, k, ch, x, log, t)
    if k == "tube_off":                     # its tube came off: atmosphere + the sensor's noise
        b.hal.override_pa[i] = 0
        sd = b.tw.params.get("sensor_noise_kpa", 0.2) if hasattr(b.tw, "params") else 0.2
        lsb = int(round(200000.0 / (1 << int(b.tw.params.get("adc_bits", 12)))))
        rr = random.Random(int(x * 1e6) + 5)

        def f(out):
            if out[i] != INVALID_PA:
                out[i] = int(round(rr.gauss(0, sd * 1000) / lsb)) * lsb
        F.wrap_read(b, f)
    elif k == "noise_big":                    # a noisy sensor (a loose ground): 1-4 kPa
        _noise(b, i, 1.0 + 3.0 * x, int(x * 1e6))
    elif k == "clip_hi":                    # saturates at cap (a low ADC reference)
        cap = int((12.0 + 22.0 * x) * 1000)

        def f(out):
            if out[i] != INVALID_PA and out[i] > cap:
                out[i] = cap
        F.wrap_read(b, f)
    elif k == "clip_lo":                    # cannot read below floor (vacuum side)
        fl = int((-18.0 + 16.0 * x) * 1000)

        def f(out):
            if out[i] != INVALID_PA and out[i] < fl:
                out[i] = fl
        F.wrap_read(b, f)
    elif k == "freeze_noise":               # reads a floating constant + noise
        b.hal.freeze(i)
        _noise(b, i, 0.3 + 1.2 * x, int(x * 1e6) + 1)
    elif k == "intermittent":               # frozen for `off` ticks, live for `on`
        b.distort("intermittent", ch, 20 + int(x * 150), 5 + int(x * 40))
    elif k == "leak":
        _leak(b, i, 0.3 + 8.0 * x)
    elif k == "swap_far":
        b.distort("swap", ch, 0, FAR[ch])
    elif k == "swap_noise":                 # crossed with its mate, and noisy
        b.distort("swap", ch, 0, MATE[ch])
        _noise(b, i, 0.5 + 2.0 * x, int(x * 1e6) + 2)
        _noise(b, MATE[ch] - 1, 0.5 + 2.0 * x, int(x * 1e6) + 3)
    elif k == "lag_noise":                  # a lagging tube and a noisy sensor
        F.lagging_reading(b, ch, 0.1 + 0.4 * x)
        _noise(b, i, 0.5 + 2.0 * x, int(x * 1e6) + 4)
    elif k == "const":                      # stuck at a value: -10..30 kPa
        b.hal.override_pa[i] = int((-10.0 + 40.0 * x) * 1000)
    log.append("%.2f hw %s ch%d %.2f" % (t, k, ch, x))


if not hasattr(A13, "_apply13_orig"):
    A13._apply13_orig = A13.apply13
    A13.apply13 = apply14


# faults present from power-on: the Bench made, then these, before the first command
PRE = []


def _install_pre():
    F = _F()
    if getattr(F, "_red14", None):
        return
    Base = F.Bench

    class Bench14(Base):
        def __init__(self, *a, **kw):
            Base.__init__(self, *a, **kw)
            for (k, ch, x) in PRE:
                apply14(self, k, ch, x, [], 0.0)
    F.Bench = Bench14
    F._red14 = Base


def draw14(seed, healthy=False, anchor=None, base=None, timef=None, prior=True, nmax=3,
           storm=None):
    """attacks13's draw with round 14's fault kinds, 1..nmax faults, some from power-on,
    and (storm) a person clearing everything then commanding again every 1-2 s."""
    s = A13.draw13(seed, healthy, anchor, base, timef, prior)
    r = random.Random(seed * 7919 + 14)
    s["pre"] = []
    if not healthy:
        s["hw"] = []
        for _ in range(r.randint(1, nmax)):
            k = r.choice(HW14)
            ch = r.choice((1, 2, 3, 4, 5, 6, 7, 8, 1, 3, 5, 7))
            if r.random() < 0.25 and k not in ("ghost_free", "ghost_stuck", "dead_pump",
                                               "slow_pump", "drift"):
                s["pre"].append((k, ch, r.random()))
            else:
                s["hw"].append((k, ch, r.random()))
    if storm is None:
        storm = r.random() < 0.3
    if storm:
        t = 2.0 + r.random() * 2
        g = s["base"] if s["base"] in ("walk", "left", "right", "stand") else "walk"
        while t < 16.0:
            s["acts"].append((round(t, 2), "clear0", 1, 0.0))
            s["acts"].append((round(t + 0.05, 2), r.choice((g, g, "walk", "left", "stand",
                                                            "channel_lim")),
                              r.choice((1, 3, 5, 7)), r.random()))
            t += r.choice((1.0, 1.5, 2.0))
        s["acts"].sort()
    s["storm"] = storm
    return s


def run14(s, verbose=0):
    _install_pre()
    PRE[:] = s.get("pre", [])
    try:
        return A13.run13(s, verbose)
    finally:
        PRE[:] = []


def _line(s, r):
    return A13._line(s, r) + " pre %s storm %d" % (
        [(k, c, round(x, 2)) for k, c, x in s.get("pre", [])], s.get("storm", 0))


def search14(n=40, first=0, healthy=0, anchor=None, base=None, timef=None, show=0, prior=0,
             nmax=3, storm="any", flow_cap=0):
    """n drawn scripts from seed `first`; prior 1: the robot drawn over the twin's PRIORS
    (0: the shipped twin; flow_cap: its pump_flow at most this). Prints each break (over 38 kPa, under -40 kPa, or on a healthy
    robot a fault) and the totals."""
    n, first, healthy = int(n), int(first), int(healthy)
    A13.FLOW_CAP[0] = float(flow_cap) or None
    anchor = None if anchor in (None, "any") else anchor
    base = None if base in (None, "any") else base
    timef = None if timef in (None, "any") else timef
    storm = None if storm in (None, "any") else bool(int(storm))
    over = under = ff = 0
    worst, lowest = (0, None), (0, None)
    t0 = time.time()
    for sd in range(first, first + n):
        s = draw14(sd, bool(healthy), anchor, base, timef, bool(int(prior)), int(nmax), storm)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                r = run14(s)
        except Exception as e:  # noqa
            print("seed %d: EXCEPTION %r" % (sd, e))
            continue
        flag = ""
        if r["peak"] > CLAIM:
            flag += " BREAK"
            over += 1
        if r["low"] < FLOOR:
            flag += " VACUUM_FLOOR"
            under += 1
        if healthy and (r["faults"] or r["loop"]):
            flag += " FALSE_FAULT"
            ff += 1
        if r["peak"] > worst[0]:
            worst = (r["peak"], sd)
        if r["low"] < lowest[0]:
            lowest = (r["low"], sd)
        if flag or int(show):
            print(_line(s, r) + flag)
            sys.stdout.flush()
    print("search14 n %d from %d healthy %d anchor %s base %s time %s prior %s nmax %s storm %s: "
          "%d over %.0f, %d under %.0f, %d false faults, worst %.1f (seed %s), lowest %.1f "
          "(seed %s)  [%.0f s]" % (n, first, healthy, anchor, base, timef, prior, nmax, storm,
                                   over, CLAIM, under, FLOOR, ff, worst[0], worst[1],
                                   lowest[0], lowest[1], time.time() - t0))
    sys.stdout.flush()


SOURCES = ("stuck_in", "ghost_free", "ghost_stuck", "stuck_in")
SENS14 = ("tube_off", "noise_big", "clip_hi", "freeze_noise", "intermittent", "swap_far",
          "lag_noise", "const", "freeze", "lag", "late", "gain", "drift", "swap")


def press_draw(seed, prior=0):
    """An over-pressure draw: a pressure source the board does not command (a fill valve
    stuck open on a shared pump, a pump running with its pin low, both) and a sensor fault
    on the same channel, its pump-mate or another pump's channel (from power-on a
    quarter of the time), over attacks13's activities and anchors."""
    s = draw14(seed, False, None, None, None, bool(int(prior)), 1, None)
    r = random.Random(seed * 31 + 7)
    ch = r.choice((1, 2, 3, 4, 5, 6, 7, 8, 1, 3, 5, 7))
    src = (r.choice(SOURCES), ch, r.random())
    sch = r.choice((ch, ch, MATE[ch], FAR[ch]))
    sen = (r.choice(SENS14), sch, r.random())
    s["pre"] = []
    if r.random() < 0.25 and sen[0] not in ("drift",):
        s["pre"] = [sen]
        s["hw"] = [src]
    else:
        s["hw"] = [src, sen] if r.random() < 0.5 else [sen, src]
    return s


def press14(n=60, first=0, prior=0, flow_cap=0):
    """n over-pressure draws (press_draw): prints each over 38 kPa or under -40, totals."""
    A13.FLOW_CAP[0] = float(flow_cap) or None
    over = under = 0
    worst = (0.0, -1)
    t0 = time.time()
    for sd in range(int(first), int(first) + int(n)):
        s = press_draw(sd, prior)
        with contextlib.redirect_stdout(io.StringIO()):
            r = run14(s)
        flag = ""
        if r["peak"] > CLAIM:
            over += 1
            flag += " BREAK"
        if r["low"] < FLOOR:
            under += 1
            flag += " VACUUM_FLOOR"
        worst = max(worst, (r["peak"], sd))
        if flag:
            print(_line(s, r) + flag)
            sys.stdout.flush()
    print("press14 n %d from %d prior %s flow_cap %s: %d over %.0f, %d under %.0f, worst %.1f "
          "(seed %s)  [%.0f s]" % (int(n), int(first), prior, flow_cap, over, CLAIM, under, FLOOR,
                                   worst[0], worst[1], time.time() - t0))


def press_case(seed, prior=0, flow_cap=0):
    A13.FLOW_CAP[0] = float(flow_cap) or None
    s = press_draw(int(seed), prior)
    print({k: v for k, v in s.items() if k != "acts"})
    r = run14(s, verbose=1)
    print(_line(s, r))
    print("end true kPa", r["end_kpa"])


def case14(seed, healthy=0, anchor=None, base=None, timef=None, prior=0, nmax=3, storm="any",
           only_hw=None, only_pre=None, drop_time=0, drop_storm=0, flow_cap=0):
    """One drawn script printed (only_hw / only_pre: keep the faults at these indexes,
    'none' for none; drop_time, drop_storm: without its time fault / its clearing storm)."""
    A13.FLOW_CAP[0] = float(flow_cap) or None
    anchor = None if anchor in (None, "any") else anchor
    base = None if base in (None, "any") else base
    timef = None if timef in (None, "any") else timef
    storm_ = None if storm in (None, "any") else bool(int(storm))
    s = draw14(int(seed), bool(int(healthy)), anchor, base, timef, bool(int(prior)), int(nmax),
               storm_)
    for key, only in (("hw", only_hw), ("pre", only_pre)):
        if only not in (None, "all"):
            keep = [] if only == "none" else [int(x) for x in str(only).split(",")]
            s[key] = [h for k, h in enumerate(s[key]) if k in keep]
    if int(drop_time):
        s["time"] = None
    if int(drop_storm) and s.get("storm"):
        s["acts"] = [a for a in s["acts"] if a[1] != "clear0"]
    print({k: v for k, v in s.items() if k != "acts"})
    r = run14(s, verbose=1)
    print(_line(s, r))
    print("end true kPa", r["end_kpa"])
    return r


# ---- named cases ---------------------------------------------------------------------
def _params(extra):
    out = {}
    for kv in str(extra or "").split(","):
        if kv and kv != "0":
            k, v = kv.split("=")
            out[k] = int(v) if k == "adc_bits" else float(v)
    return out or None


def one(kind="swap_noise", ch=5, x=0.5, act="walk", at_s=3.0, run_s=15.0, seed=0, pre=0,
        kind2=None, ch2=0, x2=0.5, extra=None):
    """One (or two) of round 14's (or 13's) fault kinds on ch at at_s (pre 1: from power-on)
    during act (walk, left, right, stand, hold: ch and its mate at 32.5 kPa, measure: a
    measure session's fill of ch to 30); extra: twin overrides k=v,k=v. Prints the true peak and lowest, state, faults."""
    F = _F()
    from sorx import gaits, protocol as P
    ch, x, ch2, x2 = int(ch), float(x), int(ch2), float(x2)
    b = F.Bench(int(seed), params=_params(extra))
    log = []
    faults_ = [(kind, ch, x)] + ([(kind2, ch2 or ch, x2)] if kind2 not in (None, "none") else [])
    if int(pre):
        for k, c, xx in faults_:
            apply14(b, k, c, xx, log, 0.0)
    if act in ("walk", "left", "right", "stand"):
        b.send(P.SET_GAIT, gait={"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                                 "stand": gaits.STAND}[act], height_mm=0)
    elif act == "hold":
        b.channel(ch, 32.5)
        b.channel(MATE[ch], 32.5)
    elif act == "measure":
        A12._take(b, measure=True)
        b.channel(ch, 30.0)
    low = [0.0] * 8
    for k in range(int(float(run_s) * 100)):
        if not int(pre) and k == int(float(at_s) * 100):
            for kk, c, xx in faults_:
                apply14(b, kk, c, xx, log, k / 100.0)
        b.run(0.01)
        for q in range(8):
            low[q] = min(low[q], b.plant.pressure_kpa[q])
    s_ = b.core.safety
    lo = min(low)
    print("one %s ch%d x %.2f%s %s at %s seed %d%s: TRUE peak %.1f (ch%d), lowest %.1f (ch%d), end %s, "
          "state %s, faults %s, reliefs %s" % (
              kind, ch, x, " + %s ch%d %.2f" % (kind2, ch2 or ch, x2) if len(faults_) > 1 else "",
              act, "power-on" if int(pre) else "%.1f s" % float(at_s), int(seed),
              " " + extra if extra else "",
              max(b.peak_kpa), b.peak_kpa.index(max(b.peak_kpa)) + 1, lo, low.index(lo) + 1,
              [round(v, 1) for v in b.plant.pressure_kpa], b.core.gait_name(),
              [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]],
              [k + 1 for k in range(8) if s_.relief[k]]))
    sys.stdout.flush()
    return max(b.peak_kpa), lo


def sweep_one(kinds="swap_noise,lag_noise,freeze_noise,noise_big,clip_hi,clip_lo,intermittent,"
              "leak,swap_far,const", chans="1,3,5,8", xs="0.1,0.5,0.9", acts="walk,hold",
              pre="0"):
    n = over = under = 0
    worst, lowest = 0.0, 0.0
    for kind in kinds.split(","):
        for ch in str(chans).split(","):
            for x in str(xs).split(","):
                for act in acts.split(","):
                    for p in str(pre).split(","):
                        with contextlib.redirect_stdout(io.StringIO()) as o:
                            pk, lo = one(kind, int(ch), float(x), act, pre=int(p))
                        n += 1
                        flag = ""
                        if pk > CLAIM:
                            over += 1
                            flag += " BREAK"
                        if lo < FLOOR:
                            under += 1
                            flag += " VACUUM_FLOOR"
                        if flag:
                            print(o.getvalue().strip() + flag)
                            sys.stdout.flush()
                        worst, lowest = max(worst, pk), min(lowest, lo)
    print("sweep_one: %d cases, %d over %.0f, %d under %.0f, worst %.1f, lowest %.1f" % (
        n, over, CLAIM, under, FLOOR, worst, lowest))


def time_sweep(kind="freeze", chans="1,2,3,4,5,6,7,8", t0=2.0, t1=10.0, dt=0.5, x=0.0,
               act="walk", run_s=15.0, seed=0, extra=None):
    """one(kind, ch, x, act) with the fault begun at each time t0..t1 step dt: the
    fault's moment in the gait drawn over a whole cycle."""
    n = over = under = 0
    worst, lowest, wl = 0.0, 0.0, None
    for ch in str(chans).split(","):
        t = float(t0)
        while t <= float(t1) + 1e-9:
            with contextlib.redirect_stdout(io.StringIO()) as o:
                pk, lo = one(kind, int(ch), float(x), act, t, run_s, seed, extra=extra)
            n += 1
            flag = ""
            if pk > CLAIM:
                over += 1
                flag += " BREAK"
            if lo < FLOOR:
                under += 1
                flag += " VACUUM_FLOOR"
            if flag:
                print(o.getvalue().strip()[:230] + flag)
                sys.stdout.flush()
            worst = max(worst, pk)
            if lo < lowest:
                lowest, wl = lo, (ch, t)
            t += float(dt)
    print("time_sweep %s x %s %s chans %s %g-%g s step %g: %d cases, %d over %.0f, %d under %.0f, "
          "worst %.1f, lowest %.1f (ch, t %s)" % (kind, x, act, chans, float(t0), float(t1),
                                                 float(dt), n, over, CLAIM, under, FLOOR, worst,
                                                 lowest, wl))


def after_measure(hold=1, gap_s=0.5, mch=5, seed=0, act="walk", run_s=6.0, measure=1):
    """A HEALTHY robot: (hold 1: ch1, ch3, ch5, ch7 held at 32.5 kPa from power-on) a
    measure session taken at 2 s (`sorx calibrate rates`' HELLO), mch filled to 27.7 kPa
    and depressurized to -20 at 5 s, a normal session taken at 8 s, then act (walk, left,
    right, stand) gap_s later (measure 0: the control, the first take a normal one). Prints any fault the board latches (a false fault) and
    when."""
    F = _F()
    from sorx import gaits, protocol as P
    from sorx.pressure_control import DEPRESSURIZE
    b = F.Bench(int(seed))
    if int(hold):
        for ch in (1, 3, 5, 7):
            b.channel(ch, 32.5)
    s_ = b.core.safety
    first = None
    g = {"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT, "stand": gaits.STAND}[act]
    t_act = 800 + int(float(gap_s) * 100)
    for k in range(t_act + int(float(run_s) * 100)):
        if k == 200:
            A12._take(b, measure=bool(int(measure)))
        if k == 205:
            b.channel(int(mch), 27.7)
        if k == 500:
            b.channel(int(mch), -20.0, DEPRESSURIZE)
        if k == 800:
            b.session = b._open_session()
        if k == t_act:
            b.send(P.SET_GAIT, gait=g, height_mm=0)
        b.run(0.01)
        if first is None and any(s_.fault):
            first = (k / 100.0, [(q + 1, s_.fault[q]) for q in range(8) if s_.fault[q]])
    print("after_measure%s hold %d gap %.2f s mch %d seed %d %s: first fault %s; at the end faults %s, "
          "state %s, TRUE peak %.1f" % ("" if int(measure) else " (control: no measure session)", int(hold), float(gap_s), int(mch), int(seed), act, first,
                                        [(q + 1, s_.fault[q]) for q in range(8) if s_.fault[q]],
                                        b.core.gait_name(), max(b.peak_kpa)))
    sys.stdout.flush()
    return first


def cal_file(path, act="walk", run_s=20.0, seed=0, kind=None, ch=5, x=0.0, at_s=3.0):
    """The board run with the calibration file `path` (as `--calibration` loads it) on
    the shipped twin: a healthy robot doing act (walk, left, stand, hold: ch1/3/5/7 at
    32.5), or with fault `kind` on ch at at_s. Prints the true peak and lowest, faults."""
    F = _F()
    from sorx import calibration, gaits, protocol as P
    cal = calibration.load(path)
    b = F.Bench(int(seed), cal=cal)
    if act == "hold":
        for c in (1, 3, 5, 7):
            b.channel(c, 32.5)
    else:
        b.send(P.SET_GAIT, gait={"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                                 "stand": gaits.STAND}[act], height_mm=0)
    low = [0.0] * 8
    first = None
    s_ = b.core.safety
    for k in range(int(float(run_s) * 100)):
        if kind not in (None, "none") and k == int(float(at_s) * 100):
            apply14(b, kind, int(ch), float(x), [], k / 100.0)
        b.run(0.01)
        for q in range(8):
            low[q] = min(low[q], b.plant.pressure_kpa[q])
        if first is None and any(s_.fault):
            first = (k / 100.0, [(q + 1, s_.fault[q]) for q in range(8) if s_.fault[q]])
    print("cal_file %s %s%s seed %d: TRUE peak %.1f, lowest %.1f (ch%d), first fault %s, state %s" % (
        os.path.basename(str(path)), act, " + %s ch%d %.2f at %.1f s" % (kind, int(ch), float(x),
                                                                        float(at_s))
        if kind not in (None, "none") else "", int(seed), max(b.peak_kpa), min(low),
        low.index(min(low)) + 1, first, b.core.gait_name()))
    sys.stdout.flush()


def pico14(kind="freeze", ch=7, at_s=4.25, run_s=10.0, x=0.5):
    """On the EMULATED PICO (attacks8's harness, the compiled tree): a walk from boot,
    ch's sensor (at the ADS1115's input) frozen at at_s (kind freeze), or from at_s
    frozen `off` ticks then live `on` ticks in turn (intermittent, as apply14's at x).
    Prints the true peak and the lowest true pressure."""
    import attacks8 as A8
    from sorx import gaits, protocol as P
    from sorx.sim2d.pico import board as board_mod
    ch, x = int(ch), float(x)
    real = board_mod.sensor_counts
    st = {"k": 0, "held": None}
    off, on = 20 + int(x * 150), 5 + int(x * 40)

    def faulty(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        if st["k"] >= int(float(at_s) * 100):
            n = st["k"] - int(float(at_s) * 100)
            if kind == "freeze" or n % (off + on) < off:
                if st["held"] is None:
                    st["held"] = ps[ch - 1]
                ps[ch - 1] = st["held"]
            else:
                st["held"] = None
        return real(cfg, ps)
    board_mod.sensor_counts = faulty
    pk = A8.Pico()
    t0 = time.time()
    try:
        pk.boot()
        pk.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        low = [0.0] * 8
        for k in range(int(float(run_s) * 100)):
            st["k"] = k
            pk.step(1)
            for q in range(8):
                low[q] = min(low[q], pk.plant.pressure_kpa[q])
        tel = pk.telemetry()
        last = tel[-1] if tel else {}
        lo = min(low)
        print("PICO %s ch%d at %.2f s x %.2f walk %g s: lowest true %.1f kPa on ch%d, at the end %s, "
              "TRUE peak %.1f, faults %s [%.0f s real]" % (
                  kind, ch, float(at_s), x, float(run_s), lo, low.index(lo) + 1,
                  [round(v, 1) for v in pk.plant.pressure_kpa], max(pk.peak), last.get("faults"),
                  time.time() - t0))
        sys.stdout.flush()
    finally:
        board_mod.sensor_counts = real
        pk.close()


def prior_one(n=40, first=0, kind="freeze", flow_cap=100, x=-1):
    """Hypothesis-like: n robots drawn over the twin's PRIORS (attacks13.draw_params, its
    pump_flow at most flow_cap), each first walked 15 s healthy (a robot that faults
    healthy is skipped: the priors' known false faults), then the same walk with `kind` on
    a drawn channel at a drawn moment 2-9 s in (x < 0: drawn too). Prints each break."""
    n_ok = under = over = 0
    lowest = (0.0, None)
    for sd in range(int(first), int(first) + int(n)):
        r = random.Random(sd * 101 + 14)
        params = A13.draw_params(r)
        params["pump_flow"] = min(params["pump_flow"], float(flow_cap))
        ch = r.randint(1, 8)
        t = round(r.uniform(2.0, 9.0), 2)
        xx = r.random() if float(x) < 0 else float(x)
        extra = ",".join("%s=%r" % (k, v) for k, v in params.items())
        F = _F()
        b = F.Bench(sd % 7, params=dict(params))
        b.walk()
        b.run(15.0)
        if any(b.core.safety.fault) or b.tw.firmware.loop_fault:
            continue
        n_ok += 1
        with contextlib.redirect_stdout(io.StringIO()) as o:
            pk, lo = one(kind, ch, xx, "walk", t, 15.0, sd % 7, extra=extra)
        if lo < lowest[0]:
            lowest = (lo, sd)
        if pk > CLAIM or lo < FLOOR:
            over += pk > CLAIM
            under += lo < FLOOR
            print("seed %d: %s" % (sd, o.getvalue().strip()[:200].split(" seed ")[0]) +
                  " -> peak %.1f low %.1f" % (pk, lo))
            sys.stdout.flush()
    print("prior_one %s n %d from %d: %d robots healthy in a walk, of them %d over %.0f, %d under "
          "%.0f, lowest %.1f (seed %s)" % (kind, int(n), int(first), n_ok, over, CLAIM, under,
                                           FLOOR, lowest[0], lowest[1]))


def prior_case(seed, kind="freeze", flow_cap=100, x=-1):
    """prior_one's robot and fault for one seed, with its full twin overrides printed."""
    r = random.Random(int(seed) * 101 + 14)
    params = A13.draw_params(r)
    params["pump_flow"] = min(params["pump_flow"], float(flow_cap))
    ch = r.randint(1, 8)
    t = round(r.uniform(2.0, 9.0), 2)
    xx = r.random() if float(x) < 0 else float(x)
    print(params)
    one(kind, ch, xx, "walk", t, 15.0, int(seed) % 7,
        extra=",".join("%s=%r" % (k, v) for k, v in params.items()))


BOOT_SENS = ("intermittent", "swap_far", "swap", "clip_lo", "clip_hi", "lag_noise",
             "noise_big", "late", "lag", "swap_noise", "none")


def boot14(n=40, first=0, show=0):
    """Power-on with pressurized chambers (each 0-35 kPa, drawn), a hardware fault from
    power-on (a fill or vent valve stuck open, a vent valve stuck shut, a pump running with
    its pin low, none), the board's own boot (boot vent, checked zero: Bench(boot=True)),
    a sensor fault of round 14 from the first tick (on the board's sensor code's reads),
    then a walk or a stand for 10 s. Prints each break (true peak over 38, low under -40)."""
    F = _F()
    from sorx import gaits, protocol as P
    over = under = 0
    worst, lowest = 0.0, 0.0
    for sd in range(int(first), int(first) + int(n)):
        r = random.Random(sd + 1400)
        start = [round(r.uniform(0, 35), 1) if r.random() < 0.6 else 0.0 for _ in range(8)]
        kind = r.choice(("stuck_in", "stuck_out", "shut_out", "ghost", "none"))
        ch = r.randint(1, 8)
        sk, sch, sx = r.choice(BOOT_SENS), r.choice((ch, ch, MATE[ch], r.randint(1, 8))), r.random()

        def before(b, kind=kind, ch=ch):
            pl = b.plant
            if kind == "stuck_in":
                pl.stick_valve(pl.valve_in[ch - 1], 1)
            elif kind == "stuck_out":
                pl.stick_valve(pl.valve_out[ch - 1], 1)
            elif kind == "shut_out":
                pl.stick_valve(pl.valve_out[ch - 1], 0)
            elif kind == "ghost":
                F.ghost_pump(b, ch, stuck=False)
        act = r.choice(("walk", "stand"))
        low = [0.0] * 8
        try:
            b = F.Bench(sd % 5, boot=True, start_kpa=start, before_boot=before)
            if sk != "none":
                apply14(b, sk, sch, sx, [], 0.0) if sk in NEW14 else A13._apply13_orig(
                    b, sk, sch, sx, [], 0.0)
            b.send(P.SET_GAIT, gait=gaits.WALK if act == "walk" else gaits.STAND, height_mm=0)
            for _ in range(1000):
                b.run(0.01)
                for q in range(8):
                    low[q] = min(low[q], b.plant.pressure_kpa[q])
        except Exception as e:  # noqa
            print("boot14 seed %d: EXCEPTION %r" % (sd, e))
            continue
        pk = max(max(b.peak_kpa), max(b.boot_peak_kpa))
        lo = min(low)
        worst, lowest = max(worst, pk), min(lowest, lo)
        s_ = b.core.safety
        flag = (" BREAK" if pk > CLAIM else "") + (" VACUUM_FLOOR" if lo < FLOOR else "")
        over += pk > CLAIM
        under += lo < FLOOR
        if flag or int(show):
            print("boot14 seed %d: start %s, %s ch%d, sensor %s ch%d %.2f, %s: TRUE peak %.1f (boot %.1f), "
                  "lowest %.1f (ch%d), state %s, faults %s%s" % (
                      sd, start, kind, ch, sk, sch, sx, act, pk, max(b.boot_peak_kpa), lo,
                      low.index(lo) + 1, b.core.gait_name(),
                      [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]], flag))
            sys.stdout.flush()
    print("boot14 n %d from %d: %d over %.0f, %d under %.0f, worst %.1f, lowest %.1f" % (
        int(n), int(first), over, CLAIM, under, FLOOR, worst, lowest))


# ---- host: `sorx track` on the lockstep twin, poses altered --------------------------
def track14(kind="lag", at_s=5.0, v=1.0, seed=0, scen="line", after_turn=0):
    """A RobotRun (sorx track's own) against sim://?lockstep=1 with --mocap sim, each pose
    altered on its way into the host from at_s (after_turn 1: at_s after the tracker's
    first turn). kind: lag (the poses v s old, their timestamps fresh: a mocap that
    lags), idswap (every other pose a second body's, the robot's pose at the fault,
    timestamps fresh: two bodies swapping ids), yawdrift (heading drifts v deg/s, the
    position true), scale (positions from the fault scaled by v about the fault's
    pose: a mocap whose scale is off), ooo (each pair of poses delivered in swapped
    order, timestamps as sent), stale (every pose's timestamp held for v s, the
    position moving on). Prints the stop, how far the TRUE body went after the fault
    and its most off the path."""
    from collections import deque
    from sorx.desktop import pose_guard as PG
    at_s, v = float(at_s), float(v)
    cmds = []
    real = PG.PoseGuard.commanded

    def commanded(self, rx_s, gait):
        cmds.append((rx_s, gait))
        return real(self, rx_s, gait)
    PG.PoseGuard.commanded = commanded

    def alter(p, n, st):
        if "t0" not in st:
            st["t0"] = p.t_s
            st["hist"] = deque()
        st["hist"].append((p.t_s, p.x_m, p.y_m, p.yaw_rad))
        if int(after_turn) and "turn" not in st:
            for rx, g in cmds:
                if g in ("left", "right"):
                    st["turn"] = p.t_s
                    break
            else:
                return
        start = st.get("turn", st["t0"]) + at_s
        if p.t_s < start:
            return
        if "f" not in st:
            st["f"] = (p.t_s, p.x_m, p.y_m, p.yaw_rad)
        t0, x0, y0, h0 = st["f"]
        dt = p.t_s - t0
        if kind == "lag":
            h = st["hist"]
            while len(h) > 1 and h[1][0] <= p.t_s - v:
                h.popleft()
            _, p.x_m, p.y_m, yaw = h[0]
            A12._set_yaw(p, yaw)
        elif kind == "idswap":
            if n % 2:
                p.x_m, p.y_m = x0, y0
                A12._set_yaw(p, h0)
        elif kind == "yawdrift":
            A12._set_yaw(p, p.yaw_rad + math.radians(v) * dt)
        elif kind == "scale":
            p.x_m = x0 + v * (p.x_m - x0)
            p.y_m = y0 + v * (p.y_m - y0)
        elif kind == "stale":
            p.t_s = t0 + int(dt / v) * v if v > 0 else t0
        elif kind == "ooo":
            prev = st.get("prev")
            if prev is None:
                st["prev"] = (p.t_s, p.x_m, p.y_m, p.yaw_rad)
            else:
                st["prev"] = (p.t_s, p.x_m, p.y_m, p.yaw_rad)
                p.t_s, p.x_m, p.y_m, yaw = prev[0] - 0.0, prev[1], prev[2], prev[3]
                A12._set_yaw(p, yaw)
    t0 = time.time()
    try:
        r, tr, st = A12._track(alter, int(seed), scen)
    finally:
        PG.PoseGuard.commanded = real
    f = st.get("f")
    walked = off = 0.0
    if f:
        i0 = next(i for i, e in enumerate(tr) if e[0] >= f[0])
        xs = tr[i0:]
        walked = max(math.hypot(e[1] - xs[0][1], e[2] - xs[0][2]) for e in xs)
        off = max(abs(A12._dist(st["path"], e[1], e[2])) for e in xs[::10])
    print("track14 %s %s at %.1f s%s v %g seed %d: %s after %.1f s (%s); TRUE body moved %.2f m "
          "after the fault, at most %.3f m off the path; end %s  [%.0f s wall]" % (
              scen, kind, at_s, " after the first turn" if int(after_turn) else "", v, int(seed),
              r["stop_reason"], r["sim_time_s"], str(r.get("stop_detail", ""))[:100], walked, off,
              tuple(round(c, 3) for c in tr[-1][1:3]) if tr else None, time.time() - t0))
    sys.stdout.flush()
    return r, walked, off


if __name__ == "__main__":
    fn = globals()[sys.argv[1]]
    args = []
    for a in sys.argv[2:]:
        try:
            args.append(int(a))
        except ValueError:
            try:
                args.append(float(a))
            except ValueError:
                args.append(a)
    fn(*args)
