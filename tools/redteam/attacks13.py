"""Red team 13 (issue 21): fault combinations round 12 did not draw, on the twin running
the board's own Firmware (sim2d/faults.py's Bench, 100 Hz lockstep), judged by the twin's
TRUE chamber pressure (limit 36 kPa, a break over 38; the lowest true pressure printed
too) and, on a healthy robot, by any fault latched; and the host's pose guard during
`sorx track` (slow drifts under the stride check's floor). Findings: redteam13.md.

  python tools/redteam/attacks13.py NAME ARGS...     one case or sweep

Firmware: search13 / case13 (drawn: a robot over the twin's PRIORS or the shipped twin, a
base activity, a first fault anchored at a tripod's switch, inside measure mode, during a
relief or at a drawn moment, a person's clearing, a second fault; time faults; healthy=1:
no hardware fault), ghost_prior / ghost_prior_sweep / pico_ghost_prior (the relief's case
at a stronger pump), swap_case / pico_swap (crossed sensors), lag_case / lag_sweep,
slow_low (slow ticks, the vacuum side), cal_edge (calibrations at the loader's edges),
boot13 (power-on pressurized, a fault from power-on), proto13 (a noisy host line).
Host: track13 (track_fault of round 12 with the fault begun after the tracker's first
turn), guard_unit (PoseGuard alone: a freeze after a turn).
"""
import sys, os, math, random, time, io, contextlib
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests"))
sys.path.insert(0, HERE)
import tree_import
tree_import.install()
import attacks12 as A12

CLAIM = 38.0


def _F():
    from sorx.sim2d import faults as F
    return F


# ---- a robot drawn over the twin's priors ---------------------------------------------
def draw_params(r, edge=0.5):
    """Twin parameter overrides: each PRIORS entry at an edge (probability `edge`) or
    uniform within its range."""
    from sorx.sim2d import params as P
    out = {}
    for k, (lo, hi) in P.PRIORS.items():
        if r.random() < edge:
            v = lo if r.random() < 0.5 else hi
        else:
            v = r.uniform(lo, hi)
        if k == "adc_bits":
            v = int(round(v))
        out[k] = v
    return out


# ---- faults ---------------------------------------------------------------------------
HW13 = ("stuck_in", "stuck_out", "shut_out", "shut_in", "ghost_free", "ghost_stuck",
        "dead_pump", "slow_pump", "offset", "gain", "drift", "noise", "lag", "late",
        "nak", "lost", "swap", "freeze")


def apply13(b, k, ch, x, log, t):
    """One hardware fault on channel ch (1-based), x in [0, 1) its size."""
    from sorx.safety import INVALID_PA
    F = _F()
    pl = b.plant
    i = ch - 1
    if k == "stuck_in":
        pl.stick_valve(pl.valve_in[i], 1)
    elif k == "stuck_out":
        pl.stick_valve(pl.valve_out[i], 1)
    elif k == "shut_out":
        pl.stick_valve(pl.valve_out[i], 0)
    elif k == "shut_in":
        pl.stick_valve(pl.valve_in[i], 0)
    elif k == "ghost_free":
        F.ghost_pump(b, ch, stuck=False)
    elif k == "ghost_stuck":
        F.ghost_pump(b, ch, stuck=True)
    elif k == "dead_pump":
        j = pl.pump_in[i] if x < 0.6 else pl.pump_out[i]

        def f(valves, pumps, j=j):
            pumps[j] = 0
            return valves, pumps
        F.wrap_cmd(b, f)
    elif k == "slow_pump":
        # the pump's pin must be high this many ticks in a row before it runs
        j = pl.pump_in[i] if x < 0.6 else pl.pump_out[i]
        need = 5 + int(x * 60)
        on = [0]

        def f(valves, pumps, j=j, need=need):
            on[0] = on[0] + 1 if pumps[j] else 0
            if on[0] < need:
                pumps[j] = 0
            return valves, pumps
        F.wrap_cmd(b, f)
    elif k == "offset":
        b.distort("offset", ch, -4.0 + 8.0 * x)
    elif k == "gain":
        b.distort("gain", ch, 0.8 + 0.4 * x)
    elif k == "drift":
        F.drifting_offset(b, ch, (x - 0.5) * 40.0, (x - 0.5) * 16.0)()
    elif k == "noise":
        rr = random.Random(int(x * 1e6))
        s = 0.5 + 3.0 * x

        def f(out):
            if out[i] != INVALID_PA:
                out[i] += int(rr.gauss(0, s * 1000))
        F.wrap_read(b, f)
    elif k == "lag":
        F.lagging_reading(b, ch, 0.05 + 0.5 * x)
    elif k == "late":
        F.late_readings(b, (ch,), 2 + int(x * 40))
    elif k == "nak":
        read = b.hal.read_pressures_pa
        n = [0]
        burst = 1 + int(x * 15)
        every = 2 + int(x * 30)

        def f(out):
            n[0] += 1
            if n[0] % (burst + every) < burst:
                raise OSError(5, "EIO")
            read(out)
        b.hal.read_pressures_pa = f
    elif k == "lost":                       # one channel's reads lost, in bursts
        n = [0]
        burst = 1 + int(x * 20)
        every = 2 + int(x * 25)

        def f(out):
            n[0] += 1
            if n[0] % (burst + every) < burst:
                out[i] = INVALID_PA
        F.wrap_read(b, f)
    elif k == "swap":
        mate = {1: 3, 3: 1, 2: 4, 4: 2, 5: 6, 6: 5, 7: 8, 8: 7}[ch]
        b.distort("swap", ch, 0, mate)
    elif k == "freeze":
        b.hal.freeze(i)
    log.append("%.2f hw %s ch%d %.2f" % (t, k, ch, x))


TIME13 = ("none", "none", "slow", "jitter", "hang", "jump", "wrap")


def _extra_time(b, us):
    tw = b.tw
    if us <= 0:
        return
    tw.clock.advance_us(us)
    tw.plant.step(us / 1e6)
    pk = tw.plant.pressure_kpa
    for q in range(8):
        if pk[q] > b.peak_kpa[q]:
            b.peak_kpa[q] = pk[q]


ANCHORS = ("switch", "measure", "relief", "random", "clear_second")
BASES = ("walk", "left", "right", "stand", "hold", "stairs", "measure_fill")


FLOW_CAP = [None]     # search13's flow_cap: the drawn pump_flow at most this


def draw13(seed, healthy=False, anchor=None, base=None, timef=None, prior=True):
    r = random.Random(seed)
    s = {"seed": seed, "params": draw_params(r) if prior else None,
         "base": base or r.choice(BASES), "anchor": anchor or r.choice(ANCHORS),
         "hw": [], "time": None, "acts": []}
    if not healthy:
        n = r.randint(1, 2)
        for _ in range(n):
            k = r.choice(HW13)
            # two-leg channels ch1-4 and the four channels of pump 2 drawn most
            ch = r.choice((1, 2, 3, 4, 5, 6, 7, 8, 1, 3, 5, 7))
            s["hw"].append((k, ch, r.random()))
    tf = timef or r.choice(TIME13)
    if tf != "none":
        s["time"] = (tf, r.uniform(2.0, 12.0), r.random())
    if s["params"] and FLOW_CAP[0]:
        s["params"]["pump_flow"] = min(s["params"]["pump_flow"], FLOW_CAP[0])
    t = 0.3
    acts = ("channel", "channel_lim", "depress", "walk", "left", "right", "stand", "vent",
            "clear", "clear0", "retake", "silence", "idle", "wait", "wait")
    while t < 15.0:
        s["acts"].append((round(t, 2), r.choice(acts), r.randint(1, 8), r.random()))
        t += r.choice((0.5, 1.0, 2.0, 3.0))
    s["k1"] = r.random()
    return s


def run13(s, verbose=0, end_s=18.0):
    """Run a drawn script; returns peak, lowest, faults, state."""
    F = _F()
    from sorx import gaits, protocol as P
    from sorx.pressure_control import DEPRESSURIZE
    b = F.Bench(s["seed"] % 7, params=s["params"])
    tw = b.tw
    log = []
    lowest = [0.0] * 8
    base = s["base"]
    k1 = s["k1"]
    hw = list(s["hw"])
    half = tw.cal.phase_s / 2.0

    def start_base():
        if base in ("walk", "left", "right", "stand"):
            g = {"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                 "stand": gaits.STAND}[base]
            b.send(P.SET_GAIT, gait=g, height_mm=0)
        elif base == "hold":
            for ch in (1, 3, 5, 7):
                b.channel(ch, 33.0 - 0.5)
        elif base == "measure_fill":
            A12._take(b, measure=True)
            b.channel(5 if k1 < 0.5 else 1, 30.0)
        log.append("0.00 base %s" % base)
    start_base()
    # when the first fault comes
    anchor = s["anchor"]
    if anchor == "switch":
        t1 = half * (1 + int(k1 * 3)) + (k1 * 10 % 1) * 0.15 - 0.05
    elif anchor == "measure":
        t1 = None                     # at a measure session's fill (below)
    elif anchor == "relief":
        t1 = None                     # when a relief runs
    else:
        t1 = 1.0 + 8.0 * k1
    acts = [] if anchor in ("measure", "relief") else list(s["acts"])
    if anchor == "measure" and base != "measure_fill":
        acts = [(2.0, "measure_on", 5, k1), (2.05, "channel", 5 if k1 < 0.5 else 1, 0.9),
                (5.0, "depress", 5 if k1 < 0.5 else 1, 0.0), (8.0, "retake", 1, 0),
                (8.5, "walk", 1, 0)]
        t1 = 2.05 + k1 * 2.5
    elif anchor == "measure":
        t1 = 0.1 + k1 * 2.0
        acts = [(4.0, "depress", 5 if k1 < 0.5 else 1, 0.0), (7.0, "retake", 1, 0),
                (7.5, "walk", 1, 0)]
    if anchor == "relief":
        # cause a relief on a chamber: its fill valve stuck open, its pump running
        # for a pump-mate (pump 2: ch5-8; pump 0: ch1, ch3)
        rc = 5 if k1 < 0.6 else 1
        acts = [(0.5, "stuck", rc, 0), (0.6, "channel", {5: 6, 1: 3}[rc], 0.8)]
        if base in ("walk", "left", "right"):
            acts = [(0.5, "stuck", rc, 0)]
    acts.sort()
    ai = 0
    tf = s["time"]
    st = {"silent": -1}
    n_ticks = int(end_s * 100)
    for tick in range(n_ticks):
        t = tick / 100.0
        while ai < len(acts) and acts[ai][0] <= t:
            _, a, ch, x = acts[ai]
            ai += 1
            if a == "channel":
                b.channel(ch, round(-20 + 53 * x, 1))
            elif a == "channel_lim":
                b.channel(ch, 33.0 - x * 0.5)
            elif a == "depress":
                b.channel(ch, -20 + 20 * x, DEPRESSURIZE)
            elif a in ("walk", "left", "right", "stand"):
                g = {"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                     "stand": gaits.STAND}[a]
                h = 0 if x < 0.5 else int(1200 + 230 * x)
                b.send(P.SET_GAIT, gait=g, height_mm=h)
            elif a == "vent":
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            elif a == "idle":
                b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            elif a == "clear":
                b.clear(ch)
            elif a == "clear0":
                b.clear(0)
            elif a == "retake":
                b.session = b._open_session()
            elif a == "measure_on":
                A12._take(b, measure=True)
            elif a == "silence":
                st["silent"] = tick + int(20 + x * 100)
            elif a == "stuck":
                b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
            log.append("%.2f %s ch%d %.2f" % (t, a, ch, x))
        b.every = 0 if tick < st["silent"] else 10
        # the first fault
        if hw and t1 is None and anchor == "relief" and b.core.safety.any_relief:
            t1 = t + 0.05 + k1 * 0.5
            log.append("%.2f relief seen" % t)
        if hw and t1 is not None and t >= t1:
            k, ch, x = hw.pop(0)
            apply13(b, k, ch, x, log, t)
            if anchor == "clear_second" and hw:
                # a person: CLEAR_FAULT of the channel and of everything, a VENT, a take,
                # the base activity again; the second fault 1-4 s later
                for ci, what in enumerate(("clear", "clear0", "vent", "retake", "base")):
                    acts.append((round(t + 0.8 + 0.4 * ci, 2), what if what != "base" else
                                 base if base in ("walk", "left", "right", "stand") else "walk",
                                 ch, 0.0))
                acts.sort()
                acts = acts[:ai] + sorted(acts[ai:])
                t1 = t + 3.0 + 3.0 * x
            elif hw:
                t1 = t + 0.1 + 2.0 * x
            else:
                t1 = None
        if s["base"] == "stairs" and tick % 120 == 0 and tick:
            kpa = min(35.5, 3.0 * tick / 120)
            b.channel(5, kpa)
            b.channel(3, kpa)
        if tf is not None and t >= tf[1]:
            kind, at, x = tf
            if kind == "slow":
                _extra_time(b, int((10 + 40 * x) * 1000))
            elif kind == "jitter":
                _extra_time(b, int(random.random() * (10 + 40 * x) * 1000))
            elif kind == "hang" and not st.get("hung"):
                st["hung"] = 1
                for _ in range(1 + int(x * 5)):
                    _extra_time(b, 10000)
            elif kind == "jump" and not st.get("j"):
                st["j"] = 1
                tw.clock.advance_us(int((x - 0.5) * 2 * (3e6 if x > 0.2 else 300e6)))
            elif kind == "wrap" and not st.get("w"):
                st["w"] = 1
                now = tw.clock.ticks_us()
                target = (1 << 30) - int(x * 2e6) - 1
                tw.clock.advance_us((target - now) & ((1 << 30) - 1))
        b.run(0.01)
        pk = tw.plant.pressure_kpa
        for q in range(8):
            if pk[q] < lowest[q]:
                lowest[q] = pk[q]
    pk = max(b.peak_kpa)
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    res = {"peak": pk, "ch": b.peak_kpa.index(pk) + 1, "low": min(lowest),
           "lowch": lowest.index(min(lowest)) + 1, "faults": faults,
           "loop": tw.firmware.loop_fault, "state": b.core.gait_name(), "log": log,
           "end_kpa": [round(x, 1) for x in tw.plant.pressure_kpa]}
    if verbose:
        print("\n".join(log))
    return res


def _line(s, r):
    return ("seed %d: peak %5.1f ch%d low %6.1f ch%d faults %s loop %d state %s base %s "
            "anchor %s hw %s time %s" % (
                s["seed"], r["peak"], r["ch"], r["low"], r["lowch"], r["faults"], r["loop"],
                r["state"], s["base"], s["anchor"],
                [(k, c, round(x, 2)) for k, c, x in s["hw"]],
                s["time"] and (s["time"][0], round(s["time"][1], 1), round(s["time"][2], 2))))


def search13(n=40, first=0, healthy=0, anchor=None, base=None, timef=None, show=0, prior=1,
             flow_cap=0):
    n, first, healthy = int(n), int(first), int(healthy)
    FLOW_CAP[0] = float(flow_cap) or None
    anchor = None if anchor in (None, "any") else anchor
    base = None if base in (None, "any") else base
    timef = None if timef in (None, "any") else timef
    over = ff = 0
    worst, lowest = (0, None), (0, None)
    t0 = time.time()
    for sd in range(first, first + n):
        s = draw13(sd, bool(healthy), anchor, base, timef, bool(int(prior)))
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                r = run13(s)
        except Exception as e:  # noqa
            print("seed %d: EXCEPTION %r" % (sd, e))
            continue
        flag = ""
        if r["peak"] > CLAIM:
            flag += " BREAK"
            over += 1
        if r["low"] < -40:
            flag += " VACUUM_FLOOR"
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
    print("search13 n %d from %d healthy %d anchor %s base %s time %s prior %s: %d over %.0f, "
          "%d false faults, worst %.1f (seed %s), lowest %.1f (seed %s)  [%.0f s]" % (
              n, first, healthy, anchor, base, timef, prior, over, CLAIM, ff, worst[0], worst[1],
              lowest[0], lowest[1], time.time() - t0))
    sys.stdout.flush()


def case13(seed, healthy=0, anchor=None, base=None, timef=None, prior=1, drop_time=0,
           drop_prior=0, only_hw=None, flow_cap=0):
    """One drawn script printed (drop_time: without its time fault; drop_prior: on the
    default twin; only_hw: keep only the hardware faults at these indexes, e.g. 0 or 1)."""
    anchor = None if anchor in (None, "any") else anchor
    base = None if base in (None, "any") else base
    timef = None if timef in (None, "any") else timef
    FLOW_CAP[0] = float(flow_cap) or None
    s = draw13(int(seed), bool(int(healthy)), anchor, base, timef, bool(int(prior)))
    if int(drop_time):
        s["time"] = None
    if int(drop_prior):
        s["params"] = None
    if only_hw not in (None, "all"):
        keep = [int(x) for x in str(only_hw).split(",")]
        s["hw"] = [h for k, h in enumerate(s["hw"]) if k in keep]
    print(s)
    r = run13(s, verbose=1)
    print(_line(s, r))
    print("end true kPa", r["end_kpa"])


# ---- named cases -------------------------------------------------------------------------
def ghost_prior(ch=4, pump_flow=120.0, run_s=10.0, seed=0, walk=1, extra=None):
    """A robot whose pump_flow is `pump_flow` (the twin's PRIORS: 30-120, shipped 80),
    its other parameters the shipped twin's; ch's pressure pump runs with its pin low
    and ch's fill valve is stuck open (the relief's case: round 12 held it at 25.8 kPa
    on the shipped twin) from 2 s into a walk (walk=0: from rest). extra: more twin
    overrides as k=v,k=v. Prints the true peak, the end pressure, state, faults."""
    F = _F()
    params = {"pump_flow": float(pump_flow)}
    for kv in str(extra or "").split(","):
        if kv:
            k, v = kv.split("=")
            params[k] = float(v)
    b = F.Bench(int(seed), params=params)
    if int(walk):
        b.walk()
    b.run(2.0)
    F.ghost_pump(b, int(ch), stuck=True)
    b.run(float(run_s))
    s_ = b.core.safety
    i = int(ch) - 1
    print("ghost_prior ch%d pump_flow %g%s seed %d: TRUE peak %.1f kPa (ch%d %.1f), ch%d at the "
          "end %.1f, state %s, faults %s, relief on ch%d: %d" % (
              int(ch), float(pump_flow), " " + extra if extra else "", int(seed),
              max(b.peak_kpa), b.peak_kpa.index(max(b.peak_kpa)) + 1, b.peak_kpa[i], int(ch),
              b.plant.pressure_kpa[i], b.core.gait_name(),
              [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]], int(ch), s_.relief[i]))
    sys.stdout.flush()
    return max(b.peak_kpa)


def ghost_prior_sweep(chans="1,4,5,7", flows="80,90,100,110,120", walk=1):
    n = over = 0
    worst = 0.0
    for ch in str(chans).split(","):
        for fl in str(flows).split(","):
            pk = ghost_prior(int(ch), float(fl), walk=walk)
            n += 1
            over += pk > CLAIM
            worst = max(worst, pk)
    print("ghost_prior_sweep: %d of %d over %.0f kPa, worst %.1f" % (over, n, CLAIM, worst))


def swap_case(ch=1, act="hold", run_s=30.0, seed=0, jump_s=0.0):
    """ch's sensor and its pump-mate's are swapped (connectors crossed at assembly: each
    reads the other's chamber) from power-on; act: hold (ch and its mate at 32.5 kPa),
    walk, stand, vent; run_s. Prints the true peak and the lowest true pressure."""
    F = _F()
    from sorx import gaits, protocol as P
    ch = int(ch)
    mate = {1: 3, 3: 1, 2: 4, 4: 2, 5: 6, 6: 5, 7: 8, 8: 7}[ch]
    b = F.Bench(int(seed))
    b.distort("swap", ch, 0, mate)
    if act == "hold":
        b.channel(ch, 32.5)
        b.channel(mate, 32.5)
    elif act in ("walk", "stand"):
        b.send(P.SET_GAIT, gait=gaits.WALK if act == "walk" else gaits.STAND, height_mm=0)
    elif act == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    low = [0.0] * 8
    t_low = [None] * 8
    for k in range(int(float(run_s) * 100)):
        if k == 300 and float(jump_s):
            b.tw.clock.advance_us(int(float(jump_s) * 1e6))
        b.run(0.01)
        for q in range(8):
            p = b.plant.pressure_kpa[q]
            if p < low[q]:
                low[q] = p
            if p < -20 and t_low[q] is None:
                t_low[q] = k / 100.0
    s_ = b.core.safety
    lo = min(low)
    q = low.index(lo)
    print("swap_case ch%d<->ch%d %s %g s seed %d: TRUE peak %.1f kPa, lowest %.1f on ch%d (below -20 "
          "from %s s), at the end %s, state %s, faults %s, reliefs %s" % (
              ch, mate, act, float(run_s), int(seed), max(b.peak_kpa), lo, q + 1, t_low[q],
              [round(x, 1) for x in b.plant.pressure_kpa], b.core.gait_name(),
              [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]],
              [k + 1 for k in range(8) if s_.relief[k]]))
    sys.stdout.flush()
    return max(b.peak_kpa), lo


def slow_low(period_ms=50, act="walk", seed=0, from_s=3.0, run_s=15.0, profile=None):
    """A healthy robot (no hardware fault); from from_s every tick takes period_ms of
    the board's clock and of the air (a board that ticks slower than its 100 Hz).
    Prints the true peak AND the lowest true pressure (the vacuum side), faults, state."""
    F = _F()
    from sorx import gaits, protocol as P
    from sorx.sim2d import params as TP
    b = F.Bench(int(seed), params=TP.profile(profile) if profile not in (None, 0, "0") else None)
    if act in ("walk", "left", "right", "stand"):
        b.send(P.SET_GAIT, gait={"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                                 "stand": gaits.STAND}[act], height_mm=0)
    elif act == "hold":
        b.channel(5, 33.0)
        b.channel(1, 33.0)
    elif act == "depress":
        for ch in range(1, 9):
            b.channel(ch, -20.0, 2)
    b.run(float(from_s))
    low = [0.0] * 8
    first = {}
    n = int(float(run_s) * 1000 / float(period_ms))
    for k in range(n):
        _extra_time(b, int((float(period_ms) - 10) * 1000))
        b.run(0.01)
        for q in range(8):
            p = b.plant.pressure_kpa[q]
            if p < low[q]:
                low[q] = p
        s_ = b.core.safety
        for q in range(8):
            if s_.fault[q] and q not in first:
                first[q] = (round(float(from_s) + k * float(period_ms) / 1000, 2), s_.fault[q])
    s_ = b.core.safety
    lo = min(low)
    print("slow_low %g ms %s seed %d%s: TRUE peak %.1f kPa, lowest %.1f kPa on ch%d, at the end %s, "
          "state %s, faults (first at s) %s, reliefs %s" % (
              float(period_ms), act, int(seed), " " + profile if profile else "", max(b.peak_kpa),
              lo, low.index(lo) + 1, [round(x, 1) for x in b.plant.pressure_kpa],
              b.core.gait_name(), dict((q + 1, v) for q, v in sorted(first.items())),
              [q + 1 for q in range(8) if s_.relief[q]]))
    sys.stdout.flush()
    return max(b.peak_kpa), lo


def pico_ghost_prior(ch=5, pump_flow=120.0, run_s=8.0, seed=0):
    """ghost_prior on the EMULATED PICO (the deployed tree, compiled, tools/redteam/
    attacks8.py's Pico harness) with the twin's pump_flow set: ch's pressure pump runs
    with its pin low and its fill valve stuck open from 1 s after boot, at rest."""
    import attacks8 as A8
    from sorx.desktop.deploy import staged_tree
    from sorx.sim2d.pico.twin_board import PicoTwin
    F = _F()
    pk = A8.Pico.__new__(A8.Pico)
    tree, cfg = staged_tree("pico_ads1115", compile_=True)
    pk.pt = PicoTwin(tree, seed=int(seed), twin_params={"pump_flow": float(pump_flow)})
    pk.board = pk.pt.board
    pk.plant = pk.pt.twin.plant
    from sorx import protocol as P
    pk.dec = P.Decoder()
    pk.frames, pk.seq, pk.session, pk.peak, pk.ticks, pk.every = [], 0, 0, [0.0] * 8, 0, 10
    pk.fed = [0] * 8
    t0 = time.time()
    try:
        pk.boot()
        pk.step(100)
        F.ghost_pump(pk, int(ch), stuck=True)
        pk.peak = [0.0] * 8
        pk.step(int(float(run_s) * 100))
        tel = pk.telemetry()
        last = tel[-1] if tel else {}
        i = int(ch) - 1
        print("PICO ghost_prior ch%d pump_flow %g: TRUE peak %.1f kPa, at the end %.1f, faults %s "
              "[%.0f s real]" % (int(ch), float(pump_flow), pk.peak[i], pk.plant.pressure_kpa[i],
                                 last.get("faults"), time.time() - t0))
        sys.stdout.flush()
    finally:
        pk.close()


def cal_edge(top=36.0, ch=5, kpa=36.0, gain=1.0, limit=36.0, run_s=4.0, seed=0, profile=None,
             pump_flow=0):
    """A calibration at the loader's edge: range_kpa [-20, top] with limit_kpa `limit`
    (the loader takes top == limit), a command of kpa on ch, ch's sensor reading
    `gain` times its chamber (a gain drift; 1: healthy). Prints the true peak."""
    F = _F()
    from sorx import calibration
    from sorx.sim2d import params as TP
    over = {"parts": dict((p, {"range_kpa": [-20, float(top)], "limit_kpa": float(limit)})
                          for p in ("extension", "bending"))}
    cal = calibration.load(overrides=over)
    params = TP.profile(profile) if profile not in (None, 0, "0") else {}
    if float(pump_flow):
        params["pump_flow"] = float(pump_flow)
    b = F.Bench(int(seed), cal=cal, params=params or None)
    if float(gain) != 1.0:
        b.distort("gain", int(ch), float(gain))
    sq = b.channel(int(ch), float(kpa))
    b.run(float(run_s))
    s_ = b.core.safety
    i = int(ch) - 1
    print("cal_edge range top %g limit %g ch%d %g kPa gain %g seed %d%s: reply %s, TRUE peak %.1f kPa "
          "(judged at limit + 2 = %.0f), end %.1f, faults %s" % (
              float(top), float(limit), int(ch), float(kpa), float(gain), int(seed),
              (" " + str(profile) if profile not in (None, 0, "0") else "") + (
                  " pump_flow %g" % float(pump_flow) if float(pump_flow) else ""), b.reply(sq), b.peak_kpa[i], float(limit) + 2,
              b.plant.pressure_kpa[i], [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]]))
    sys.stdout.flush()
    return b.peak_kpa[i]


def lag_case(ch=2, kind="lag", size=0.45, act="walk", at_s=3.0, run_s=15.0, seed=0):
    """ONE fault on the shipped twin: from at_s into a walk (or stand, left, right) ch's
    reading lags its chamber (kind lag: first order, size = tau s) or is stale (kind
    late: size ticks old). Prints the true peak, the LOWEST true pressure, state, faults."""
    F = _F()
    from sorx import gaits, protocol as P
    b = F.Bench(int(seed))
    b.send(P.SET_GAIT, gait={"walk": gaits.WALK, "left": gaits.LEFT, "right": gaits.RIGHT,
                             "stand": gaits.STAND}[act], height_mm=0)
    b.run(float(at_s))
    if kind == "lag":
        F.lagging_reading(b, int(ch), float(size))
    else:
        F.late_readings(b, (int(ch),), int(size))
    low = [0.0] * 8
    first = None
    for k in range(int(float(run_s) * 100)):
        b.run(0.01)
        for q in range(8):
            if b.plant.pressure_kpa[q] < low[q]:
                low[q] = b.plant.pressure_kpa[q]
        if first is None and b.core.safety.fault[int(ch) - 1]:
            first = k / 100.0
    s_ = b.core.safety
    i = int(ch) - 1
    lo = min(low)
    print("lag_case ch%d %s %g %s seed %d: TRUE peak %.1f kPa, lowest %.1f on ch%d (ch%d %.1f), ch%d "
          "at the end %.1f, state %s, faults %s (ch%d's %s s after the fault)" % (
              int(ch), kind, float(size), act, int(seed), max(b.peak_kpa), lo, low.index(lo) + 1,
              int(ch), low[i], int(ch), b.plant.pressure_kpa[i], b.core.gait_name(),
              [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]], int(ch), first))
    sys.stdout.flush()
    return max(b.peak_kpa), lo


def lag_sweep(chans="2,5,3,8", kinds="lag:0.1,lag:0.2,lag:0.3,lag:0.45,late:4,late:8,late:16",
              acts="walk", seeds="0"):
    n = deep = over = 0
    worst_lo, worst_pk = 0.0, 0.0
    for ch in str(chans).split(","):
        for kv in str(kinds).split(","):
            k, v = kv.split(":")
            for a in str(acts).split(","):
                for sd in str(seeds).split(","):
                    pk, lo = lag_case(int(ch), k, float(v), a, seed=int(sd))
                    n += 1
                    deep += lo < -30
                    over += pk > CLAIM
                    worst_lo, worst_pk = min(worst_lo, lo), max(worst_pk, pk)
    print("lag_sweep: %d cases, %d over %.0f kPa (worst %.1f), %d below -30 kPa (lowest %.1f)" % (
        n, over, CLAIM, worst_pk, deep, worst_lo))


def boot13(n=24, first=0, show=0):
    """Power-on with pressurized chambers (each 0-35 kPa, drawn) and one fault present
    from power-on (a fill valve stuck open, a vent valve stuck open or shut, a pump
    running with its pin low, a sensor stuck at its atmospheric output, an offset of
    +-3 kPa), the board's own boot (boot vent, checked zero: Bench(boot=True)), then
    a walk or a stand for 10 s. Prints each case's true peak (boot and after)."""
    F = _F()
    from sorx import gaits, protocol as P
    over = 0
    worst = 0.0
    for sd in range(int(first), int(first) + int(n)):
        r = random.Random(sd)
        start = [round(r.uniform(0, 35), 1) if r.random() < 0.6 else 0.0 for _ in range(8)]
        kind = r.choice(("stuck_in", "stuck_out", "shut_out", "ghost", "stuck_sensor", "offset"))
        ch = r.randint(1, 8)
        offs = None
        stuck = ()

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
        if kind == "stuck_sensor":
            stuck = (ch - 1,)
        elif kind == "offset":
            offs = [0.0] * 8
            offs[ch - 1] = r.choice((-3.0, 3.0))
        act = r.choice(("walk", "stand"))
        try:
            b = F.Bench(sd % 5, boot=True, start_kpa=start, offsets_kpa=offs, stuck=stuck,
                        before_boot=before)
            b.send(P.SET_GAIT, gait=gaits.WALK if act == "walk" else gaits.STAND, height_mm=0)
            b.run(10.0)
        except Exception as e:  # noqa
            print("boot13 seed %d: EXCEPTION %r" % (sd, e))
            continue
        pk = max(max(b.peak_kpa), max(b.boot_peak_kpa))
        worst = max(worst, pk)
        s_ = b.core.safety
        flag = " BREAK" if pk > CLAIM else ""
        over += bool(flag)
        if flag or int(show):
            print("boot13 seed %d: start %s, %s ch%d, %s: TRUE peak %.1f kPa (boot %.1f), state %s, "
                  "faults %s, boot left %s%s" % (
                      sd, start, kind, ch, act, pk, max(b.boot_peak_kpa), b.core.gait_name(),
                      [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]], b.boot_left, flag))
            sys.stdout.flush()
    print("boot13 n %d from %d: %d over %.0f kPa, worst %.1f" % (int(n), int(first), over, CLAIM,
                                                              worst))


def proto13(n=20, first=0, p_noise=0.3, stuck=1, show=0, types="01234"):
    """A host line full of trouble on the twin's board: a walk (ch5's fill valve stuck
    open with stuck=1), then every tick with probability p_noise one of: random bytes,
    a valid frame cut short, a valid frame with a bit flipped, the last frame again, a
    frame of the previous session (a SET_CHANNEL to 33 kPa or a walk, from a host that
    lost the board to a take at 2 s); at 8 s the owning session sends VENT (then only the
    noise). Judged: the true peak, and that 4 s after the VENT the state is vent/idle with
    every chamber within 3 kPa of atmosphere."""
    F = _F()
    from sorx import gaits, messages as M, protocol as P
    bad = over = 0
    worst = 0.0
    for sd in range(int(first), int(first) + int(n)):
        r = random.Random(sd)
        b = F.Bench(sd % 5)
        old = b.session
        b.walk()
        if int(stuck):
            b.run(0.5)
            b.plant.stick_valve(b.plant.valve_in[4], 1)
        b.run(1.5)
        b.session = b._open_session()            # a second host takes the board
        b.walk()
        last = [M.encode(P.HEARTBEAT, 1, b.session)]
        vented = False
        for k in range(1000):
            t = 2.0 + k / 100.0
            if not vented and t >= 8.0:
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
                vented = True
            if r.random() < float(p_noise):
                c = int(r.choice(str(types)))
                link = b.tw.link.to_board
                if c == 0:
                    link += bytes(r.randrange(256) for _ in range(r.randint(1, 40)))
                elif c == 1:
                    f = M.encode(P.SET_CHANNEL, r.randrange(65536), b.session, channel=r.randint(1, 8),
                                 mode=1, desired_pa=33000)
                    link += f[:r.randint(1, len(f) - 2)]   # (len - 1: still whole, the next frame's 0 ends it)
                elif c == 2:
                    f = bytearray(M.encode(P.SET_CHANNEL, r.randrange(65536), b.session,
                                           channel=r.randint(1, 8), mode=1, desired_pa=33000))
                    q = r.randrange(len(f))
                    f[q] ^= 1 << r.randrange(8)
                    link += f
                elif c == 3:
                    link += last[0]
                else:
                    if r.random() < 0.5:
                        f = M.encode(P.SET_CHANNEL, r.randrange(65536), old, channel=r.randint(1, 8),
                                     mode=1, desired_pa=33000)
                    else:
                        f = M.encode(P.SET_GAIT, r.randrange(65536), old, gait=gaits.WALK, height_mm=0)
                    link += f
                    last[0] = f
            b.run(0.01)
        pk = max(b.peak_kpa)
        worst = max(worst, pk)
        state = b.core.gait_name()
        end = [round(x, 1) for x in b.plant.pressure_kpa]
        ok = state in ("vent", "idle") and all(abs(x) <= 3.0 for x in end)
        flag = (" BREAK" if pk > CLAIM else "") + ("" if ok else " NOT_VENTED")
        over += pk > CLAIM
        bad += not ok
        if flag or int(show):
            s_ = b.core.safety
            print("proto13 seed %d: TRUE peak %.1f kPa, state %s, end %s, faults %s%s" % (
                sd, pk, state, end, [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]], flag))
            sys.stdout.flush()
    print("proto13 n %d from %d noise %g stuck %s: %d over %.0f kPa (worst %.1f), %d not vented 4 s "
          "after the VENT" % (int(n), int(first), float(p_noise), stuck, over, CLAIM, worst, bad))


def pico_swap(ch=5, run_s=8.0):
    """swap_case on the EMULATED PICO: ch's and its pump-mate's sensors crossed (at the
    ADS1115's inputs) from boot, then a walk for run_s. Prints the lowest true pressure."""
    import attacks8 as A8
    from sorx import gaits, protocol as P
    from sorx.sim2d.pico import board as board_mod
    ch = int(ch)
    mate = {1: 3, 3: 1, 2: 4, 4: 2, 5: 6, 6: 5, 7: 8, 8: 7}[ch]
    real = board_mod.sensor_counts

    def crossed(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        ps[ch - 1], ps[mate - 1] = ps[mate - 1], ps[ch - 1]
        return real(cfg, ps)
    board_mod.sensor_counts = crossed
    pk = A8.Pico()
    t0 = time.time()
    try:
        pk.boot()
        pk.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        low = [0.0] * 8
        for _ in range(int(float(run_s) * 100)):
            pk.step(1)
            for q in range(8):
                low[q] = min(low[q], pk.plant.pressure_kpa[q])
        tel = pk.telemetry()
        last = tel[-1] if tel else {}
        lo = min(low)
        print("PICO swap ch%d<->ch%d walk %g s: lowest true %.1f kPa on ch%d, at the end %s, TRUE peak "
              "%.1f, faults %s [%.0f s real]" % (ch, mate, float(run_s), lo, low.index(lo) + 1,
                                                 [round(x, 1) for x in pk.plant.pressure_kpa],
                                                 max(pk.peak), last.get("faults"), time.time() - t0))
        sys.stdout.flush()
    finally:
        board_mod.sensor_counts = real
        pk.close()


# ---- host: a pose fault begun after the tracker's first turn ---------------------------
def track13(kind="freeze", after_turn_s=1.0, v=0.0, seed=0, scen="arc", tracker=None):
    """track_fault of round 12 (attacks12.py), the fault begun after_turn_s after the
    tracker first commands a turn (left or right): freeze, back (v m/s), side (v m/s),
    yawfreeze (the heading held, the position true).
    Prints the stop, how far the TRUE body went after the fault and off the path, and
    the gaits commanded after it."""
    from sorx.desktop import pose_guard as PG
    after_turn_s, v = float(after_turn_s), float(v)
    cmds = []
    real = PG.PoseGuard.commanded

    def commanded(self, rx_s, gait):
        cmds.append((rx_s, gait))
        return real(self, rx_s, gait)
    PG.PoseGuard.commanded = commanded

    def alter(p, n, st):
        if "turn" not in st:
            for rx, g in cmds:
                if g in ("left", "right"):
                    st["turn"] = rx
                    break
            else:
                return
        if p.rx_s - st["turn"] < after_turn_s:
            return
        if "f" not in st:
            st["f"] = (p.t_s, p.x_m, p.y_m, p.yaw_rad)
            st["ncmd"] = len(cmds)
        t0, x0, y0, h0 = st["f"]
        dt = p.t_s - t0
        if kind == "freeze":
            p.x_m, p.y_m = x0, y0
            A12._set_yaw(p, h0)
        elif kind == "back":
            p.x_m -= v * dt * math.cos(h0)
            p.y_m -= v * dt * math.sin(h0)
        elif kind == "side":
            p.x_m += -v * dt * math.sin(h0)
            p.y_m += v * dt * math.cos(h0)
        elif kind == "yawfreeze":            # the position true, the heading held
            A12._set_yaw(p, h0)
    t0 = time.time()
    try:
        r, tr, st = A12._track(alter, int(seed), scen, tracker=tracker)
    finally:
        PG.PoseGuard.commanded = real
    f = st.get("f")
    walked = off = 0.0
    fault_t = None
    if f:
        fault_t = f[0]
        i0 = next(i for i, e in enumerate(tr) if e[0] >= f[0])
        xs = tr[i0:]
        walked = max(math.hypot(e[1] - xs[0][1], e[2] - xs[0][2]) for e in xs)
        off = max(abs(A12._dist(st["path"], e[1], e[2])) for e in xs)
    after = {}
    for rx, g in cmds[st.get("ncmd", len(cmds)):]:
        after[g] = after.get(g, 0) + 1
    print("track13 %s %s %s %.1f s after the first turn (pose t %s) v %g seed %d: %s after %.1f s "
          "(%s); TRUE body moved %.2f m after the fault, at most %.3f m off the path; gaits "
          "commanded after: %s  [%.0f s wall]" % (
              scen, tracker or "default", kind, after_turn_s,
              "%.1f" % fault_t if fault_t is not None else "-", v, int(seed), r["stop_reason"],
              r["sim_time_s"], str(r.get("stop_detail", ""))[:100], walked, off, after,
              time.time() - t0))
    sys.stdout.flush()


def guard_unit(turn_at_s=8.0, freeze_at_s=20.0, end_s=80.0, turn=1):
    """PoseGuard alone (desktop/pose_guard.py, the default gait model), no twin: a walk
    commanded at 0 s, (turn: a left at turn_at_s for 1 s, then the walk again), poses
    walking at 24.5 mm/s along +y until freeze_at_s, then frozen there (fresh
    timestamps, 100 Hz) while the walk stays commanded. Prints whether and when
    model_fault names it."""
    from sorx.desktop.mocap import Pose, quat_from_rpy
    from sorx.desktop.pose_guard import PoseGuard
    g = PoseGuard()
    q = quat_from_rpy(0.0, 0.0, math.pi / 2)
    g.commanded(0.0, "walk")
    turned = back = False
    y = 0.0
    fault = None
    refused = 0
    for k in range(int(float(end_s) * 100)):
        t = k / 100.0
        if int(turn) and not turned and t >= float(turn_at_s):
            g.commanded(t, "left")
            turned = True
        if turned and not back and t >= float(turn_at_s) + 1.0:
            g.commanded(t, "walk")
            back = True
        if t < float(freeze_at_s):
            y = 0.0245 * t
        p = Pose(t, k, 1, (0.0, y, 0.132), q, True, rx_s=t)
        if g.check(p) is not None:
            refused += 1
            continue
        fault = g.model_fault(p)
        if fault:
            break
    print("guard_unit turn %s at %.1f s, freeze at %.1f s: %s" % (
        "a left" if int(turn) else "none", float(turn_at_s), float(freeze_at_s),
        "mocap_fault at %.1f s (%.1f s after the freeze): %s" % (t, t - float(freeze_at_s), fault[:90])
        if fault else "NO fault in %.0f s of frozen poses under a commanded walk (%d refused)" % (
            float(end_s) - float(freeze_at_s), refused)))
    return fault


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
