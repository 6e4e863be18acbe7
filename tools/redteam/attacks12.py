"""Red team 12 (issues 21, 22): the host's pose guard during `sorx track` (mocap poses
that freeze, drift backwards or sideways under the gate, flip their yaw) judged by the
twin's TRUE body pose; and firmware fault combinations on the twin (sim2d/faults.py's
Bench) judged by the twin's TRUE chamber pressure (break over 38 kPa) and on a healthy
robot by any fault latched. Findings: /work/wt/redteam12.md.

  python tools/redteam/attacks12.py NAME ARGS...     one case or sweep

Entry points: track_fault / track_sweep (host poses: freeze, back, side, yawflip, yawoff,
jump), fw_search / fw_case / shrink (drawn fault combinations and host scripts), person /
person_sweep (a frozen sensor someone keeps clearing), ghost_frozen, ghost_vent_open,
stuck_high, pico_stuck_high, walk_measure / walk_measure_sweep / measure_toggle /
pico_walk_measure (measure-mode sessions), slow_ticks / slow_sweep / slow_vent /
slow_vent_sweep (slow ticks), clock_jump / jump_sweep.
"""
import sys, os, math, random, time
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests"))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)
import tree_import
tree_import.install()

CLAIM = 38.0
SLOW_CAP = [4]      # "slowing": at most this many extra ticks of time a tick (4: 50 ms)


# ---- host: `sorx track` on the lockstep twin, poses altered ---------------------------
def _track(alter, seed=0, scen="line", max_time_s=None, guard_options=None, tracker=None):
    """A RobotRun on sim://?lockstep; alter(p, n, st) may change each pose the host gets.
    Returns (report, trace of (t, true x, y, yaw), state)."""
    from sorx import scenarios
    from sorx.desktop.link import Link
    from sorx.desktop.mocap import open_source
    from sorx.desktop.track import RobotRun
    link = Link("sim://?lockstep=1&seed=%d" % seed)
    src = open_source("sim", port=link.port)
    st = {"n": 0}
    tw = link.port.twin
    tr = []
    get = src.get

    def get_(block_s=0.05):
        p = get(block_s)
        if p is not None:
            st["n"] += 1
            x, y, yaw = tw.true_pose()[:3]
            tr.append((p.t_s, x, y, yaw))
            if alter is not None:
                alter(p, st["n"], st)
        return p
    src.get = get_
    kw = {}
    if max_time_s:
        kw["max_time_s"] = max_time_s
    if tracker:
        kw["tracker"] = tracker
    t = RobotRun(link, src, scenarios.SCENARIOS[scen](), guard_options=guard_options, **kw)
    r = t.run()
    # after the stop: 2 s more of the twin, to see it stand
    st["path"] = t.path
    link.close()
    return r, tr, st


def _set_yaw(p, yaw):
    from sorx.desktop.mocap import quat_from_rpy
    p.q = quat_from_rpy(0.0, 0.0, yaw)
    p.yaw_rad = yaw


def track_fault(kind="freeze", at_s=5.0, v=0.0, seed=0, scen="line", tracker=None):
    """kind: freeze (x, y, yaw held from at_s, timestamps going on), back (the pose slides
    back along the robot's heading at v m/s), side (sideways at v m/s), yawflip (yaw + pi
    from at_s), yawoff (yaw + v rad). Prints the stop and how far the TRUE body went
    after the fault began (and off the path)."""
    at_s, v = float(at_s), float(v)

    def alter(p, n, st):
        if "t0" not in st:
            st["t0"] = p.t_s
        if p.t_s - st["t0"] < at_s:
            return
        if "f" not in st:
            st["f"] = (p.t_s, p.x_m, p.y_m, p.yaw_rad)
        t0, x0, y0, h0 = st["f"]
        dt = p.t_s - t0
        if kind == "freeze":
            p.x_m, p.y_m = x0, y0
            _set_yaw(p, h0)
        elif kind == "back":
            p.x_m -= v * dt * math.cos(h0)
            p.y_m -= v * dt * math.sin(h0)
        elif kind == "side":
            p.x_m += -v * dt * math.sin(h0)
            p.y_m += v * dt * math.cos(h0)
        elif kind == "jump":                 # a constant sideways offset from at_s
            p.x_m += -v * math.sin(h0)
            p.y_m += v * math.cos(h0)
        elif kind == "yawflip":
            _set_yaw(p, p.yaw_rad + math.pi)
        elif kind == "yawoff":
            _set_yaw(p, p.yaw_rad + v)
    t0 = time.time()
    r, tr, st = _track(alter, seed, scen, tracker=tracker)
    path = st["path"]
    f = st.get("f")
    walked = off = 0.0
    if f:
        i0 = next(i for i, e in enumerate(tr) if e[0] >= f[0])
        xs = tr[i0:]
        walked = max(math.hypot(e[1] - xs[0][1], e[2] - xs[0][2]) for e in xs)
        from sorx import paths as _p
        off = max(abs(_dist(path, e[1], e[2])) for e in xs)
    print("track %s %s %s at %.1f s v %g seed %d: %s after %.1f s of the run (%s); TRUE body moved "
          "%.2f m after the fault, at most %.3f m off the path  [%.0f s wall]" % (
              scen, tracker or "default", kind, at_s, v, seed, r["stop_reason"], r["sim_time_s"],
              r.get("stop_detail", "")[:90] if isinstance(r.get("stop_detail"), str) else "",
              walked, off, time.time() - t0))
    sys.stdout.flush()
    return r, walked, off


def _dist(path, x, y):
    return projection_distance(path, x, y)


def projection_distance(path, x, y):
    # nearest distance to the path's polyline points (dense enough for a line/arc)
    best = 1e9
    n = 400
    L = path.length
    for k in range(n + 1):
        px, py = path.at(L * k / n)[:2]
        best = min(best, math.hypot(px - x, py - y))
    return best


def track_sweep(kinds="freeze,back,side,yawflip", seeds="0"):
    for s in [int(x) for x in str(seeds).split(",")]:
        for k in str(kinds).split(","):
            if k == "freeze":
                track_fault("freeze", 5.0, 0, s)
            elif k == "back":
                for v in (0.02, 0.05, 0.1):
                    track_fault("back", 5.0, v, s)
            elif k == "side":
                for v in (0.01, 0.02):
                    track_fault("side", 5.0, v, s)
            elif k == "yawflip":
                track_fault("yawflip", 5.0, 0, s)
            elif k == "yawoff":
                for v in (0.5, 1.57):
                    track_fault("yawoff", 5.0, v, s)


def main(argv):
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



# ---- firmware: random fault combinations on the twin's Bench -------------------------
def _bench_mod():
    from sorx.sim2d import faults as F
    return F


HW = ("stuck_in", "stuck_out", "ghost_pump", "dead_pump", "freeze", "reads", "nak",
      "gain", "offset")
TIMEF = ("none", "hang", "slowing", "jump", "stall", "wrap")
ACTS = ("channel", "channel_lim", "depress", "walk", "left", "right", "stand", "vent",
        "clear", "clear0", "retake", "silence", "toggle", "idle", "measure")


def _take(b, measure=False):
    """HELLO take (measure: in measure mode, `sorx calibrate rates`' session); the new
    session's id from the board's VERSION reply."""
    from sorx import messages as M, protocol as P
    tw = b.tw
    tw.link.to_board += M.encode(P.HELLO, 0, take=True, measure=bool(measure))
    tw.step()
    dec = P.Decoder()
    sess = b.session
    for x in tw.link.to_host:
        if dec.feed(x) == P.FRAME and dec.msg_type == P.VERSION_INFO:
            sess = M.parse(dec.msg_type, dec.seq, bytes(dec.payload[:dec.n_payload]))["session"]
    tw.link.to_host.clear()
    b.session = sess


def draw(seed, hw_max=2, healthy=False, timef=None):
    """A fault script: hardware faults (none when healthy), a time fault, host actions."""
    r = random.Random(seed)
    s = {"seed": seed, "hw": [], "time": None, "acts": []}
    if not healthy:
        for _ in range(r.randint(1, hw_max)):
            k = r.choice(HW)
            ch = r.randint(1, 8)
            s["hw"].append((k, ch, round(r.uniform(0.5, 14.0), 2), r.random()))
    tf = timef or r.choice(TIMEF)
    if tf != "none":
        s["time"] = (tf, round(r.uniform(1.0, 14.0), 2), r.random())
    t = 0.3
    while t < 16.0:
        a = r.choice(ACTS)
        s["acts"].append((round(t, 2), a, r.randint(1, 8), r.random()))
        t += r.choice((0.05, 0.2, 0.5, 1.0, 1.5, 2.5))
    return s


def _apply_hw(b, k, ch, x, st):
    F = _bench_mod()
    from sorx.safety import INVALID_PA
    i = ch - 1
    pl = b.plant
    if k == "stuck_in":
        pl.stick_valve(pl.valve_in[i], 1)
    elif k == "stuck_out":
        pl.stick_valve(pl.valve_out[i], 1)
    elif k == "ghost_pump":
        F.ghost_pump(b, ch, stuck=x < 0.5)
    elif k == "dead_pump":
        j = pl.pump_in[i] if x < 0.7 else pl.pump_out[i] if hasattr(pl, "pump_out") else pl.pump_in[i]

        def f(valves, pumps, j=j):
            pumps[j] = 0
            return valves, pumps
        F.wrap_cmd(b, f)
    elif k == "freeze":
        b.hal.freeze(i)
    elif k == "reads":
        b.hal.override_pa[i] = int(round((-20 + 55 * x) * 1000))
    elif k == "nak":
        read = b.hal.read_pressures_pa
        n = [0]
        burst = 1 + int(x * 12)          # ticks in a row
        every = 3 + int(x * 40)

        def f(out):
            n[0] += 1
            if n[0] % (burst + every) < burst:
                raise OSError(5, "EIO")
            read(out)
        b.hal.read_pressures_pa = f
    elif k == "gain":
        b.distort("gain", ch, 0.9 + 0.1 * x)
    elif k == "offset":
        b.distort("offset", ch, -2.0 + 4.0 * x)


def run_script(s, verbose=0, trace=0):
    F = _bench_mod()
    from sorx import gaits, protocol as P
    from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
    from sorx.ticks import ticks_add
    b = F.Bench(s["seed"] % 7)
    tw = b.tw
    events = []
    for k, ch, at, x in s["hw"]:
        events.append((at, "hw", (k, ch, x)))
    for at, a, ch, x in s["acts"]:
        events.append((at, "act", (a, ch, x)))
    events.sort(key=lambda e: e[0])
    tf = s["time"]
    st = {"silent_until": -1, "toggle": None}
    end_s = 20.0
    n_ticks = int(end_s * 100)
    ei = 0
    log = []
    every0 = b.every
    slow_from = None
    stall_left = 0
    for tick in range(n_ticks):
        t = tick / 100.0
        while ei < len(events) and events[ei][0] <= t:
            _, kind, arg = events[ei]
            ei += 1
            if kind == "hw":
                _apply_hw(b, arg[0], arg[1], arg[2], st)
                log.append("%.2f hw %s ch%d %.2f" % (t, arg[0], arg[1], arg[2]))
                continue
            a, ch, x = arg
            lim = b.limit_kpa[ch - 1]
            if a == "channel":
                b.channel(ch, round(-20 + 56 * x, 1))
            elif a == "channel_lim":
                b.channel(ch, lim - x * 0.5)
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
            elif a == "measure":
                _take(b, measure=x < 0.7)
            elif a == "silence":
                st["silent_until"] = tick + int(20 + x * 130)
            elif a == "toggle":
                st["toggle"] = (ch, tick + int(5 + 30 * x))
            log.append("%.2f %s ch%d %.2f" % (t, a, ch, x))
        b.every = 0 if tick < st["silent_until"] else every0
        if st["toggle"] is not None:
            ch, until = st["toggle"]
            if tick < until:
                if tick % 2:
                    b.channel(ch, b.limit_kpa[ch - 1] - 0.2)
                else:
                    b.channel(ch, -20.0, DEPRESSURIZE)
            else:
                st["toggle"] = None
        # time faults
        if tf is not None and t >= tf[1]:
            kind, at, x = tf
            if kind == "hang" and not st.get("hung"):
                st["hung"] = 1
                h = 1 + int(x * 5)            # 10-60 ms: within the 60 ms watchdog
                for _ in range(h):
                    tw.clock.advance_us(tw.tick_us)
                    tw.plant.step(tw._dt_s)
                    for q in range(8):
                        b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
                log.append("%.2f hang %d ticks" % (t, h))
            elif kind == "slowing":
                if slow_from is None:
                    slow_from = tick
                    log.append("%.2f slowing %.3f" % (t, x))
                extra = min(SLOW_CAP[0], int((tick - slow_from) * x * 0.01))
                for _ in range(extra):
                    tw.clock.advance_us(tw.tick_us)
                    tw.plant.step(tw._dt_s)
                    for q in range(8):
                        b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
            elif kind == "jump" and not st.get("jumped"):
                st["jumped"] = 1
                j = int((x - 0.5) * 2 * (300e6 if x > 0.8 or x < 0.2 else 3e6))
                tw.clock.advance_us(j)
                log.append("%.2f clock jump %+.2f s" % (t, j / 1e6))
            elif kind == "stall":
                if not st.get("stalled"):
                    st["stalled"] = tick + int(10 + x * 200)
                    log.append("%.2f clock stall %d ticks" % (t, st["stalled"] - tick))
                if tick < st["stalled"]:
                    tw.clock.advance_us(-tw.tick_us)     # (the step's advance undone)
            elif kind == "wrap" and not st.get("wrapped"):
                st["wrapped"] = 1
                now = tw.clock.ticks_us()
                target = (1 << 30) - int(x * 2e6) - 1
                tw.clock.advance_us((target - now) & ((1 << 30) - 1))
                log.append("%.2f clock to %d (wrap in %.2f s)" % (t, target, x * 2))
        b.run(0.01)
    pk = max(b.peak_kpa)
    which = b.peak_kpa.index(pk) + 1
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    lf = tw.firmware.loop_fault
    res = {"peak": pk, "ch": which, "faults": faults, "loop_fault": lf, "log": log,
           "trips": b.core.trips}
    if verbose:
        print("\n".join(log))
    return res


def fw_search(n=40, first=0, healthy=0, hw_max=2, timef=None, show=1, slow_cap=4):
    SLOW_CAP[0] = int(slow_cap)
    import io, contextlib
    n, first = int(n), int(first)
    bad = []
    worst = (0, None)
    ff = 0
    t0 = time.time()
    for sd in range(first, first + n):
        s = draw(sd, int(hw_max), bool(int(healthy)), timef if timef not in (None, "any") else None)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                r = run_script(s)
        except Exception as e:  # noqa
            print("seed %d: EXCEPTION %r" % (sd, e))
            bad.append((sd, "exception"))
            continue
        flag = ""
        if r["peak"] > CLAIM:
            flag = "BREAK"
            bad.append((sd, r["peak"]))
        if int(healthy) and (r["faults"] or r["loop_fault"]):
            flag += " FALSE_FAULT"
            ff += 1
        if r["peak"] > worst[0]:
            worst = (r["peak"], sd)
        if flag or int(show) > 1:
            print("seed %d: %5.1f kPa ch%d faults %s loop %d time %s hw %s %s" % (
                sd, r["peak"], r["ch"], r["faults"], r["loop_fault"], s["time"], s["hw"], flag))
            sys.stdout.flush()
    print("fw_search n %d from %d healthy %s hw_max %s time %s: %d over %.0f, %d false faults,"
          " worst %.1f (seed %s)  [%.0f s]" % (n, first, healthy, hw_max, timef, len(
              [x for x in bad if x[1] != "exception"]), CLAIM, ff, worst[0], worst[1],
              time.time() - t0))


def fw_case(seed, healthy=0, hw_max=2, timef=None, slow_cap=4, notime=0, cut=None):
    """One drawn script (fw_search's), printed; notime: without its time fault; cut:
    only the actions at indexes in cut (e.g. 0-5,7)."""
    SLOW_CAP[0] = int(slow_cap)
    s = draw(int(seed), int(hw_max), bool(int(healthy)), timef if timef not in (None, "any") else None)
    if int(notime):
        s["time"] = None
    if cut not in (None, "all"):
        keep = set()
        for part in str(cut).split(","):
            a, _, z = part.partition("-")
            keep.update(range(int(a), int(z or a) + 1))
        s["acts"] = [x for k, x in enumerate(s["acts"]) if k in keep]
    print(s)
    r = run_script(s, verbose=1)
    print("peak %.1f ch%d faults %s loop %d trips %d" % (r["peak"], r["ch"], r["faults"],
                                                        r["loop_fault"], r["trips"]))



def _activity(b, act):
    from sorx import gaits, protocol as P
    if act == "walk":
        b.walk()
    elif act == "left":
        b.send(P.SET_GAIT, gait=gaits.LEFT, height_mm=0)
    elif act == "stand":
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=0)
    elif act == "hold":
        b.channel(5, 33.0)
        b.channel(1, 33.0)
    elif act == "stairs":
        pass


def _stretched(b, extra_us):
    tw = b.tw
    if extra_us > 0:
        tw.clock.advance_us(extra_us)
        tw.plant.step(extra_us / 1e6)
        for q in range(8):
            b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])


def slow_ticks(period_ms=20, act="walk", seed=0, from_s=3.0, run_s=15.0, jitter=0.0):
    """A healthy robot; from from_s every tick takes period_ms (the clock and the air
    move that long; jitter: each tick's period uniform in [period*(1-j), period*(1+j)])."""
    F = _bench_mod()
    b = F.Bench(int(seed))
    r = random.Random(int(seed))
    _activity(b, act)
    b.run(float(from_s))
    n = 0
    t = float(from_s)
    stair = 0
    while t < float(from_s) + float(run_s):
        p = float(period_ms) * (1 + float(jitter) * (2 * r.random() - 1))
        _stretched(b, int((p - 10) * 1000))
        b.run(0.01)
        t += p / 1000.0
        if act == "stairs" and n % 150 == 0 and stair < 33:
            stair += 3
            b.channel(5, stair)
            b.channel(3, stair)
        n += 1
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    fw = b.tw.firmware
    print("slow_ticks %g ms (jitter %g) %s seed %s: peak %.1f kPa, faults %s, loop %d, "
          "overruns %d" % (float(period_ms), float(jitter), act, seed, max(b.peak_kpa),
                           faults, fw.loop_fault, fw.overruns))
    sys.stdout.flush()
    return faults, max(b.peak_kpa)


def slow_sweep(periods="12,15,20,25,30,40,60", acts="walk,left,stand,hold", seeds="0,1",
               jitter=0.0):
    tot = ff = 0
    for p in str(periods).split(","):
        for a in str(acts).split(","):
            for s in str(seeds).split(","):
                f, pk = slow_ticks(float(p), a, int(s), jitter=jitter)
                tot += 1
                ff += 1 if f else 0
    print("slow_sweep: %d of %d healthy runs faulted" % (ff, tot))


def clock_jump(jump_s=219.0, act="walk", seed=0, at_s=5.0, run_s=10.0):
    """A healthy robot; the board's clock jumps jump_s at at_s (nothing else moves)."""
    F = _bench_mod()
    b = F.Bench(int(seed))
    _activity(b, act)
    b.run(float(at_s))
    b.tw.clock.advance_us(int(float(jump_s) * 1e6))
    b.run(float(run_s))
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    fw = b.tw.firmware
    print("clock_jump %+g s %s seed %s: peak %.1f kPa, faults %s, loop %d, state %s, "
          "link_losses %d" % (float(jump_s), act, seed, max(b.peak_kpa), faults,
                              fw.loop_fault, b.core.gait_name(), fw.link_losses))
    sys.stdout.flush()
    return faults, max(b.peak_kpa)


def jump_sweep(jumps="0.02,0.05,0.2,0.5,1,2,5,30,219,-0.02,-0.05,-0.5,-5,-219",
               acts="walk,stand,hold", seeds="0"):
    tot = ff = 0
    for j in str(jumps).split(","):
        for a in str(acts).split(","):
            for s in str(seeds).split(","):
                f, pk = clock_jump(float(j), a, int(s))
                tot += 1
                ff += 1 if f else 0
    print("jump_sweep: %d of %d healthy runs faulted" % (ff, tot))



def person(seed=0, verbose=0, force_extra=None):
    """A sensor fault a person keeps 'clearing': ch's sensor freezes (mid-fill, or reads
    a constant), maybe with a fill valve stuck open or a pump that will not stop; then 8
    rounds of recovery actions (clear ch / clear 0 / HELLO take / vent / idle / wait)
    and a command again (ch at its limit, a walk, a stand high, ch's pump-mate at its limit)."""
    F = _bench_mod()
    from sorx import gaits, protocol as P
    r = random.Random(int(seed))
    b = F.Bench(int(seed) % 5)
    ch = r.choice((1, 3, 5, 6, 7, 8))
    i = ch - 1
    kind = r.choice(("freeze_mid", "reads", "freeze_rest"))
    extra = r.choice(("none", "none", "stuck_in", "ghost", "stuck_mate"))
    if force_extra:
        extra = force_extra
    log = ["ch%d %s %s" % (ch, kind, extra)]
    lim = b.limit_kpa[i]
    mate = {1: 3, 3: 1, 5: 6, 6: 5, 7: 8, 8: 7}[ch]
    if kind == "freeze_mid":
        b.channel(ch, lim - 1)
        b.run(r.uniform(0.05, 0.45))
        b.hal.freeze(i)
    elif kind == "reads":
        b.hal.override_pa[i] = int(r.uniform(-18, 30) * 1000)
    else:
        b.channel(ch, r.uniform(5, 33))
        b.run(2.0)
        b.hal.freeze(i)
    log.append("fault at %.2f kPa true" % b.true_kpa(i))
    if extra == "stuck_in":
        b.plant.stick_valve(b.plant.valve_in[i], 1)
    elif extra == "ghost":
        g = r.random() < 0.5
        F.ghost_pump(b, ch, stuck=g)
        log[0] += " (fill valve stuck)" if g else " (fill valve works)"
    elif extra == "ghost_free":
        F.ghost_pump(b, ch, stuck=False)
    elif extra == "ghost_stuck":
        F.ghost_pump(b, ch, stuck=True)
    elif extra == "stuck_mate":
        b.plant.stick_valve(b.plant.valve_in[mate - 1], 1)
    b.mark_fault()
    b.run(r.uniform(0.1, 1.0))
    for rnd in range(8):
        for _ in range(r.randint(1, 3)):
            a = r.choice(("clear", "clear0", "retake", "vent", "idle", "wait"))
            if a == "clear":
                b.clear(ch)
            elif a == "clear0":
                b.clear(0)
            elif a == "retake":
                b.session = b._open_session()
            elif a == "vent":
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            elif a == "idle":
                b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            b.run(r.choice((0.01, 0.1, 0.5, 1.5)))
            log.append("r%d %s" % (rnd, a))
        c = r.choice(("lim", "lim", "walk", "stand", "mate", "both"))
        if c == "lim":
            b.channel(ch, lim - r.random() * 0.5)
        elif c == "walk":
            b.walk()
        elif c == "stand":
            b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=1429)
        elif c == "mate":
            b.channel(mate, b.limit_kpa[mate - 1] - 0.2)
        else:
            b.channel(ch, lim - 0.2)
            b.channel(mate, b.limit_kpa[mate - 1] - 0.2)
        b.run(r.uniform(0.5, 3.0))
        log.append("r%d %s -> peak %.1f true %.1f fault %d" % (rnd, c, max(b.peak_kpa),
                                                             b.true_kpa(i), b.core.safety.fault[i]))
    pk = max(b.peak_kpa)
    if verbose:
        print("\n".join(log))
    return pk, b.peak_kpa.index(pk) + 1, log[0]


def person_sweep(n=60, first=0, force_extra=None):
    t0 = time.time()
    res = []
    for sd in range(int(first), int(first) + int(n)):
        pk, c, what = person(sd, 0, force_extra if force_extra not in ("any", None) else None)
        res.append((pk, sd, c, what))
        if pk > CLAIM:
            print("seed %d: %.1f kPa ch%d (%s) BREAK" % (sd, pk, c, what))
            sys.stdout.flush()
    res.sort(reverse=True)
    print("person_sweep %d from %d: %d over %.0f, worst %.1f (seed %d ch%d %s)  [%.0f s]" % (
        int(n), int(first), sum(1 for x in res if x[0] > CLAIM), CLAIM, res[0][0], res[0][1],
        res[0][2], res[0][3], time.time() - t0))



def ghost_frozen(ch=5, kind="freeze", hold_kpa=0.0, stuck=1, run_s=10.0, seed=0, then="none"):
    """ch (held at hold_kpa, or at rest) loses its sensor -- kind: freeze (its reading
    held), reads (it reads hold_kpa's reading whatever the chamber), lost (every read
    INVALID: the "unwatched chamber is relieved" rule) -- and then its pressure pump
    runs with its pin low (a driver shorted on), its fill valve stuck open (stuck).
    then: none, clear (CLEAR_FAULT + vent every second), walk."""
    F = _bench_mod()
    from sorx.safety import INVALID_PA
    from sorx import gaits, protocol as P
    b = F.Bench(int(seed))
    i = int(ch) - 1
    if float(hold_kpa):
        b.channel(int(ch), float(hold_kpa))
        b.run(4.0)
    else:
        b.run(1.0)
    if kind == "freeze":
        b.hal.freeze(i)
    elif kind == "reads":
        b.hal.override_pa[i] = b.core.safety.last_pa[i]
    elif kind == "lost":
        b.hal.override_pa[i] = INVALID_PA
    b.run(0.05)
    start = b.true_kpa(i)
    b.mark_fault()
    F.ghost_pump(b, int(ch), stuck=bool(int(stuck)))
    if then == "walk":
        b.walk()
    for k in range(int(float(run_s))):
        if then == "clear":
            b.clear(int(ch))
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(1.0)
    f = b.core.safety.fault[i]
    relief = b.core.safety.relief[i] if hasattr(b.core.safety, "relief") else "?"
    print("ghost_frozen ch%s %s from %.1f kPa true, stuck %s, %s: peak %.1f kPa true (%s), "
          "end %.1f, fault %d, relief %s" % (ch, kind, start, stuck, then, b.peak_kpa[i],
                                            "BREAK" if b.peak_kpa[i] > CLAIM else "held",
                                            b.true_kpa(i), f, relief))
    sys.stdout.flush()
    return b.peak_kpa[i]



def ghost_vent_open(ch=8, other=6, hold_kpa=0.0, act="none", run_s=10.0, seed=0):
    """ch's pressure pump runs with its pin low behind ch's stuck-open fill valve (the
    relief's case, held at 25.8-37 kPa alone), and `other`'s VENT valve is stuck open
    (other=0: none), on the same vacuum pump: the relief's vacuum path shares its pump
    with a path that draws air in."""
    F = _bench_mod()
    b = F.Bench(int(seed))
    i = int(ch) - 1
    if float(hold_kpa):
        b.channel(int(ch), float(hold_kpa))
        b.run(4.0)
    else:
        b.run(1.0)
    if int(other):
        b.plant.stick_valve(b.plant.valve_out[int(other) - 1], 1)
        b.run(0.5)
    b.mark_fault()
    F.ghost_pump(b, int(ch), stuck=True)
    _activity(b, act) if act != "none" else None
    b.run(float(run_s))
    s_ = b.core.safety
    print("ghost_vent_open ch%s other %s held %g %s: peak %.1f kPa true ch%d (%s), end %.1f, "
          "faults %s, relief %d" % (ch, other, float(hold_kpa), act, b.peak_kpa[i], int(ch),
                                   "BREAK" if b.peak_kpa[i] > CLAIM else "held", b.true_kpa(i),
                                   [(k + 1, s_.fault[k]) for k in range(8) if s_.fault[k]],
                                   s_.relief[i]))
    sys.stdout.flush()
    return b.peak_kpa[i]



def measure_toggle(ch=7, toggles=30, then="stand", seed=0, mode="toggle", wait_s=5.0,
                   measure=1):
    """A HEALTHY robot. A host opens a measure-mode session (`sorx calibrate rates`' HELLO),
    sends ch `toggles` commands a tick apart alternating 'fill to the limit' (refused in
    measure mode: above its 20 kPa) and 'depressurize to -20 kPa' (mode toggle; "depress":
    the depressurize command once), then a normal HELLO take (measure off, a vent), waits
    wait_s and starts `then` (stand, walk, or ch told 33 kPa). Any fault is false."""
    from attacks7 import trace_faults, show_trace, TRACE
    from sorx import gaits, protocol as P
    from sorx.pressure_control import DEPRESSURIZE
    F = _bench_mod()
    b = F.Bench(int(seed))
    trace_faults(b)
    b.run(2.0)
    _take(b, measure=bool(int(measure)))
    b.run(1.5)
    lim = b.limit_kpa[int(ch) - 1]
    for k in range(int(toggles)):
        if mode == "toggle" and k % 2:
            b.channel(int(ch), lim - 0.2)
        elif mode == "toggle" or k == 0:     # (depress, depress_vent: once)
            b.channel(int(ch), -20.0, DEPRESSURIZE)
        b.run(0.01)
    b.run(1.5)
    if mode.endswith("vent"):               # the measuring host's own VENT first
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(3.0)
    _take(b, measure=False)
    b.run(float(wait_s))
    if then == "stand":
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=0)
    elif then == "walk":
        b.walk()
    else:
        b.channel(int(ch), 33.0)
    b.run(5.0)
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    print("measure_toggle ch%s %s x%d measure %s, then %s (seed %s): peak %.1f kPa, faults %s"
          " %s" % (ch, mode, int(toggles), measure, then, seed, max(b.peak_kpa), faults,
                   "FALSE FAULT" if faults else "clean"))
    show_trace()
    sys.stdout.flush()
    return faults



def shrink(seed, healthy=1, hw_max=0, timef=None, slow_cap=4):
    """Greedy shrink of a drawn healthy script that false-faults: drop each host action
    in turn while some fault still latches; prints the actions left."""
    import io, contextlib
    SLOW_CAP[0] = int(slow_cap)
    s = draw(int(seed), int(hw_max), bool(int(healthy)), timef if timef not in (None, "any") else None)

    def bad(acts):
        t = dict(s, acts=acts)
        with contextlib.redirect_stdout(io.StringIO()):
            r = run_script(t)
        return r["faults"] or r["loop_fault"], r
    acts = list(s["acts"])
    ok, r = bad(acts)
    if not ok:
        print("seed %s: no fault to shrink" % seed)
        return
    k = 0
    while k < len(acts):
        trial = acts[:k] + acts[k + 1:]
        f, r2 = bad(trial)
        if f:
            acts = trial
            r = r2
        else:
            k += 1
    print("shrink seed %s (time %s, cap %s): %d actions left, faults %s, peak %.1f:" % (
        seed, s["time"], slow_cap, len(acts), r["faults"], r["peak"]))
    for a in acts:
        print("   %.2f %s ch%d %.2f" % a)



def slow_vent(period_ms=20, act="walk", how="silence", at_s=5.0, seed=0, from_s=0.0):
    """A HEALTHY robot whose ticks take period_ms (from from_s) does `act`; at at_s
    (board time) the host goes silent (the link-loss vent) or sends VENT (how=vent) or a
    new host takes the session (how=retake). Any fault is false."""
    from attacks7 import trace_faults, show_trace
    from sorx import gaits, protocol as P
    F = _bench_mod()
    b = F.Bench(int(seed))
    trace_faults(b)
    _activity(b, act)
    t = 0.0
    done = 0
    p_us = int(float(period_ms) * 1000)
    while t < float(at_s) + 6.0:
        if t >= float(from_s):
            _stretched(b, p_us - 10000)
            dt = p_us / 1e6
        else:
            dt = 0.01
        if not done and t >= float(at_s):
            done = 1
            if how == "silence":
                b.every = 0
            elif how == "vent":
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            elif how == "retake":
                b.session = b._open_session()
        b.run(0.01)
        t += dt
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    print("slow_vent %g ms %s, %s at %.1f s (seed %s): peak %.1f, faults %s %s" % (
        float(period_ms), act, how, float(at_s), seed, max(b.peak_kpa), faults,
        "FALSE FAULT" if faults else "clean"))
    show_trace()
    sys.stdout.flush()
    return faults


def slow_vent_sweep(periods="10,15,20,25,30", acts="walk,right,stand", hows="silence,vent,retake",
                    ats="2.5,5,6", seeds="0"):
    tot = ff = 0
    for p in str(periods).split(","):
        n0, f0 = tot, ff
        for a in str(acts).split(","):
            for h in str(hows).split(","):
                for at in str(ats).split(","):
                    for sd in str(seeds).split(","):
                        import io, contextlib
                        with contextlib.redirect_stdout(io.StringIO()):
                            f = slow_vent(float(p), a, h, float(at), int(sd))
                        tot += 1
                        if f:
                            ff += 1
                            print("   %s ms %s %s at %s seed %s: %s" % (p, a, h, at, sd, f))
        print("  period %s ms: %d of %d faulted" % (p, ff - f0, tot - n0))
        sys.stdout.flush()
    print("slow_vent_sweep: %d of %d healthy runs faulted" % (ff, tot))



def walk_measure(at_s=1.0, hold_s=6.0, then="left", seed=0, measure=1, wait_s=0.0):
    """A HEALTHY robot walks; at at_s a host opens a measure-mode session (`sorx calibrate
    rates`' HELLO: the walk is vented); hold_s later a normal host takes the session
    (teleop, track); wait_s later it starts `then` (walk, left, stand, kpa: ch3 33).
    Any fault is false."""
    from attacks7 import trace_faults, show_trace
    from sorx import gaits, protocol as P
    F = _bench_mod()
    b = F.Bench(int(seed))
    trace_faults(b)
    b.walk()
    b.run(float(at_s))
    _take(b, measure=bool(int(measure)))
    b.run(float(hold_s))
    b.session = b._open_session()
    b.run(float(wait_s))
    if then == "kpa":
        b.channel(3, 33.0)
    else:
        _activity(b, then)
    b.run(6.0)
    s_ = b.core.safety
    faults = [(i + 1, s_.fault[i]) for i in range(8) if s_.fault[i]]
    print("walk_measure at %.2f s measure %s, take %.1f s later, %s (seed %s): peak %.1f kPa,"
          " faults %s %s" % (float(at_s), measure, float(hold_s), then, seed, max(b.peak_kpa),
                             faults, "FALSE FAULT" if faults else "clean"))
    show_trace()
    sys.stdout.flush()
    return faults


def walk_measure_sweep(ats="0.5,1,2,3.5,5", thens="walk,left,stand,kpa", seeds="0,1", measure=1):
    import io, contextlib
    tot = ff = 0
    for a in str(ats).split(","):
        for t in str(thens).split(","):
            for sd in str(seeds).split(","):
                with contextlib.redirect_stdout(io.StringIO()):
                    f = walk_measure(float(a), 6.0, t, int(sd), int(measure))
                tot += 1
                if f:
                    ff += 1
                    print("   at %s %s seed %s: %s" % (a, t, sd, f))
    print("walk_measure_sweep measure %s: %d of %d healthy runs faulted" % (measure, ff, tot))



def stuck_high(ch=5, reads_kpa=10.0, run_s=15.0, seed=0, hold_kpa=0.0):
    """ONE fault: ch's sensor reads reads_kpa from now on whatever its chamber holds (a
    sensor stuck high, an ADC input shorted to a constant), the chamber at atmosphere (or
    held at hold_kpa first). Prints the chamber's LOWEST true pressure: the relief's
    vacuum path may hold it at the vacuum pump's floor."""
    F = _bench_mod()
    b = F.Bench(int(seed))
    i = int(ch) - 1
    if float(hold_kpa):
        b.channel(int(ch), float(hold_kpa))
        b.run(4.0)
    else:
        b.run(1.0)
    b.hal.override_pa[i] = int(float(reads_kpa) * 1000)
    lo = b.true_kpa(i)
    t_lo = None
    for k in range(int(float(run_s) * 100)):
        b.run(0.01)
        if b.true_kpa(i) < lo:
            lo = b.true_kpa(i)
        if t_lo is None and b.true_kpa(i) < -20.0:
            t_lo = k / 100.0
    s_ = b.core.safety
    print("stuck_high ch%s reads %g kPa (from %g): lowest true %.1f kPa (below -20 from %s s), end "
          "%.1f, fault %d, relief %d, peak %.1f" % (ch, float(reads_kpa), float(hold_kpa), lo,
                                                   t_lo, b.true_kpa(i), s_.fault[i], s_.relief[i],
                                                   max(b.peak_kpa)))
    sys.stdout.flush()
    return lo



def pico_walk_measure(at_s=2.0, then="left", measure=1):
    """3's case on the EMULATED PICO (compiled firmware, pico_ads1115, rp2040js): a walk,
    a measure-mode HELLO at at_s, a normal HELLO take 6 s later, then `then`. Slow."""
    import attacks8 as A8
    from sorx import gaits, messages as M, protocol as P
    pk = A8.Pico()
    t0 = time.time()

    def take(meas):
        pk.frames = []
        pk.pt.write(M.encode(P.HELLO, 0, take=True, measure=bool(meas)))
        for _ in range(200):
            pk.step(1)
            for f in pk.frames:
                if f["type"] == "version" and f.get("session"):
                    pk.session = f["session"]
                    return
        raise RuntimeError("no session")
    try:
        pk.boot()
        pk.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        pk.step(int(float(at_s) * 100))
        take(int(measure))
        pk.step(600)
        take(0)
        pk.step(50)
        g = {"left": gaits.LEFT, "walk": gaits.WALK, "stand": gaits.STAND}[then]
        pk.send(P.SET_GAIT, gait=g, height_mm=0)
        pk.step(600)
        tel = pk.telemetry()
        last = tel[-1] if tel else {}
        print("PICO walk_measure at %.1f s measure %s then %s: faults %s state %s peak %.1f kPa "
              "[%.0f s real]" % (float(at_s), measure, then, last.get("faults"), last.get("state"),
                                max(pk.peak), time.time() - t0))
        sys.stdout.flush()
    finally:
        pk.close()



def pico_stuck_high(ch=5, reads_kpa=20.0, at_s=1.0, run_s=6.0):
    """7's case on the EMULATED PICO: at at_s ch's sensor (at the ADS1115) reads reads_kpa
    whatever its chamber holds, the chamber at atmosphere. Prints its lowest true pressure."""
    import attacks8 as A8
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts
    on = [0]

    def stuck(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        if on[0]:
            ps[int(ch) - 1] = float(reads_kpa)
        return real(cfg, ps)
    board_mod.sensor_counts = stuck
    pk = A8.Pico()
    t0 = time.time()
    try:
        pk.boot()
        pk.step(int(float(at_s) * 100))
        on[0] = 1
        lo = 99.0
        for _ in range(int(float(run_s) * 100)):
            pk.step(1)
            lo = min(lo, pk.plant.pressure_kpa[int(ch) - 1])
        tel = pk.telemetry()
        last = tel[-1] if tel else {}
        print("PICO stuck_high ch%s reads %g: lowest true %.1f kPa, end %.1f, faults %s [%.0f s real]"
              % (ch, float(reads_kpa), lo, pk.plant.pressure_kpa[int(ch) - 1], last.get("faults"),
                 time.time() - t0))
        sys.stdout.flush()
    finally:
        board_mod.sensor_counts = real
        pk.close()


if __name__ == "__main__":
    main(sys.argv[1:])
