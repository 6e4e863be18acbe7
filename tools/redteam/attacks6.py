"""Red team 6 (issue 21): fault classes and combinations attacks1-5 did not draw, on the
twin running the board's own Firmware (the Pico's ADS1115 schedule), judged by the
twin's TRUE chamber pressure (limit 36 kPa, claim: <= 38 kPa) and the pins.

  python tools/redteam/attacks6.py                 every targeted case
  python tools/redteam/attacks6.py NAME ARGS...    one case (e.g. `slow_ticks 5 hold gain0.8`)
  python tools/redteam/attacks6.py search N [first_seed]   random combinations
  python tools/redteam/attacks6.py one SEED        replay one search seed, verbose

Breaks it shows (true kPa; docs in each case): relief_ratchet / relief_ratchet_sweep (a
pump running with its pin low behind a stuck fill valve at a gait's over-limit moment:
the over-limit vent shares its vacuum pump with the gait-end vents; with a weaker vacuum
pump the relief's pause ratchets the chamber up), boot_ghost / pico_boot_ghost (the boot
vent gives up and closes the chamber it could not empty; on the Pico a reading past the
rail is skipped by the boot vent), gain_on_hold / gain_on_hold_sweep / pico_gain_on_hold
(one sensor's gain drops while a two-leg chamber holds), weak_ghost with a gain (a slow
air source the board cannot see, behind a gain that passes for healthy), relief_then
(link loss / VENT at the start of a relief). Healthy robots faulted: healthy N SEED
EXTRA EVERY (occasional slow ticks), pico_walks N (walks on the emulated Pico's tick
patterns), cal_healthy CAL SEEDS (a calibration's edges,
e.g. `cal_healthy floors 2`: lead_s, follow_kpa and fill_stall_kpa at once), cal_edge (lead_s 0, follow_kpa 0.2, fill_stall_kpa
500, all accepted by the loader).
"""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import cli
from sorx import gaits, protocol as P, messages as M
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, ghost_pump, wrap_cmd, wrap_read, drifting_offset, late_readings

LIM = 36.0
CLAIM = LIM + 2.0
ZERO_KPA = 2.048 * 25.0
RESULTS = []


def faults_of(b):
    return list(b.core.safety.fault)


def rep(name, b, extra="", healthy=False):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    errs = getattr(b.tw.firmware, "loop_errors", 0)
    ff = faults_of(b)
    tag = "BREAK" if pk > CLAIM else "held"
    if healthy and any(ff):
        tag = "FALSE_FAULT"
    if errs:
        tag += "+LOOP_ERR"
    line = "%-74s true peak %5.1f kPa (ch%d) %s faults=%s pumps=%s loop_errors=%s %s" % (
        name, pk, ch, tag, ff, list(b.plant.pumps), errs, extra)
    print(line)
    sys.stdout.flush()
    RESULTS.append((name, pk, pk > CLAIM, tag))
    return pk


def activity(b, what):
    if what == "walk":
        b.walk()
    elif what in ("left", "right"):
        b.send(P.SET_GAIT, gait=gaits.LEFT if what == "left" else gaits.RIGHT, height_mm=0)
    elif what == "stand":
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=136)
    elif what == "hold":
        b.channel(5, 25)
    elif what == "hold1":
        b.channel(1, 25)
    elif what == "teleop":
        for ch in (5, 6, 1):
            b.channel(ch, 30)
    elif what == "idle":
        pass


def follow_up(b, what, secs, ch=5):
    if what in ("hold", "hold1"):
        b.channel(5 if what == "hold" else 1, 33)
        b.run(secs)
    elif what == "teleop":
        for k in range(int(secs / 0.3)):
            b.channel(1 + (k * 3) % 8, [33, 20, 0, 33][k % 4])
            b.run(0.3)
    else:
        b.run(secs)


def sensor_fault(b, fault, ch=5):
    """A sensor fault on ch from now on, by name: none, freeze, zero, gainG, offsetK,
    rampR_T (offset ramping at R kPa/s to T kPa), staleN, noiseS, noisygainG_S."""
    i = ch - 1
    if fault == "none":
        return
    if fault == "freeze":
        b.hal.freeze(i)
    elif fault == "zero":
        b.hal.override_pa[i] = 0
    elif fault.startswith("gain"):
        b.distort("gain", ch, float(fault[4:]))
    elif fault.startswith("offset"):
        b.distort("offset", ch, float(fault[6:]))
    elif fault.startswith("ramp"):
        r, t = fault[4:].split("_")
        drifting_offset(b, ch, float(r), float(t))()
    elif fault.startswith("stale"):
        late_readings(b, (ch,), int(fault[5:]))
    elif fault.startswith("noisygain"):
        g, s = fault[9:].split("_")
        rr = random.Random(7)
        g, s = float(g), float(s)

        def f(out):
            if out[i] != INVALID_PA:
                out[i] = int(out[i] * g + rr.gauss(0, s * 1000))
        wrap_read(b, f)
    elif fault.startswith("noise"):
        s = float(fault[5:])
        rr = random.Random(7)

        def f(out):
            if out[i] != INVALID_PA:
                out[i] += int(rr.gauss(0, s * 1000))
        wrap_read(b, f)
    else:
        raise ValueError(fault)


def slow_every_tick(b, extra_ticks, clock="runs", every=1):
    """Every `every`-th tick hangs extra_ticks ticks inside a HAL call (under the watchdog:
    it is fed at the tick's end); the board's clock runs through it; the pins hold."""
    tw = b.tw
    real = tw.step
    n = [0]

    def step_once():
        n[0] += 1
        if n[0] % every == 0:
            for _ in range(extra_ticks):
                if clock == "runs":
                    tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for q in range(8):
                    b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        return real()
    tw.step = step_once


# ---- time: every tick slow, under the watchdog ---------------------------------------
def slow_ticks(extra=5, what="hold", fault="none", at_s=3.0, run_s=6.0, ch=5, every=1):
    """From at_s every tick takes (1+extra) x 10 ms (an I2C read clock-stretched, a USB
    write that blocks 50 ms: each under the 70 ms watchdog), plus a sensor fault on ch."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    slow_every_tick(b, extra, every=every)
    sensor_fault(b, fault, ch)
    b.mark_fault()
    follow_up(b, what, run_s / (1 + extra))
    return rep("slow_ticks +%d every %d %s, ch%d %s" % (extra, every, what, ch, fault), b,
               healthy=(fault == "none"))


def ghost_flow(pl, j, frac, dt):
    """Pump j, its pin low, runs at frac of its flow (the twin's pump_flow, boosted as the
    plant's up to 1.5 below atmosphere... here simply pump_flow x (1 - p / stall)), shared
    by the chambers whose fill valve on it is open."""
    pk = pl.pressure_kpa
    open_ = [q for q in range(pl.n) if pl.pump_in[q] == j and
             pl.stuck.get(pl.valve_in[q], pl.valves[pl.valve_in[q]])]
    if not open_:
        return
    flow = frac * pl.p["pump_flow"] / len(open_)
    for q in open_:
        pk[q] += flow * max(0.0, 1 - pk[q] / pl.p["pump_stall_kpa"]) * dt / pl.volume[q]


# ---- pumps ------------------------------------------------------------------------
def weak_ghost(frac=0.05, ch=5, what="walk", stuck=1, run_s=15.0, at_s=2.0, fault="none"):
    """ch's fill pump runs at `frac` of its flow with its pin LOW (a MOSFET half on)
    and ch's fill valve is stuck open (stuck=1) or leaks: the chamber rises slowly,
    slower than the relief's rest follows the reading."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    pl = b.plant
    i = ch - 1
    j = pl.pump_in[i]
    if stuck:
        pl.stick_valve(pl.valve_in[i], 1)
    step = pl.step

    def s(dt):
        step(dt)
        if not pl.pumps[j]:
            ghost_flow(pl, j, frac, dt)
    pl.step = s
    sensor_fault(b, fault, ch)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("weak_ghost pump%d at %.2f of its flow, pin low, ch%d fill stuck=%d, %s, ch%d %s" % (
        j, frac, ch, stuck, what, ch, fault), b, "true now %.1f" % pl.pressure_kpa[i])


# ---- the relief interrupted ----------------------------------------------------------
def relief_then(then="hello", ch=6, pump=2, at_s=0.5, run_s=8.0, what="walk", flow=0.0):
    """A pump running with its pin low and ch's fill valve stuck open (attacks5
    ghost_stuck: the board relieves the chamber); `at_s` into the fault something
    happens to the board: "hello" (a second host takes the session), "hb" (heartbeats
    stop: link loss), "vent", "idle", "walk" (a new gait), "clear" (clear spam and
    the command again), "hello_walk" (a new host takes and walks), "none". flow: the
    twin's pump_flow (0: its default, 80)."""
    b = Bench(params={"pump_flow": flow} if flow else None)
    activity(b, what)
    b.run(2.0)

    def f(v, p):
        p[pump] = 1
        return v, p
    wrap_cmd(b, f)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    b.run(at_s)
    if then in ("hello", "hello_walk"):
        b.tw.link.to_board += M.encode(P.HELLO, 0, take=True)
        b.run(0.05)
        b.session = b._open_session() if then == "hello_walk" else b.session
        if then == "hello_walk":
            b.walk()
    elif then == "hb":
        b.every = 0
    elif then == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif then == "idle":
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    elif then == "walk":
        b.walk()
    elif then == "clear":
        for _ in range(int(run_s / 0.2)):
            for c in range(1, 9):
                b.clear(c)
            b.walk()
            b.run(0.2)
    b.run(run_s)
    return rep("relief (ghost pump%d, ch%d fill stuck) then %s at %.2fs, %s flow %g" % (
        pump, ch, then, at_s, what, flow), b)


def relief_ratchet(ch=6, vacuum_flow=30.0, pump_flow=0.0, what="walk", run_s=8.0, at_s=2.0):
    """A pump running with its pin low behind ch's fill valve stuck open (the relief's
    own case), on a healthy robot whose vacuum pump is weaker (vacuum_flow, nominal 35)
    or whose pressure pump is stronger (pump_flow, nominal 80) than the nominal twin's:
    the vacuum path pulls the chamber down slower than two follow steps in 0.3 s, the
    relief pauses (closes the vacuum path, taking the reading for a liar), the chamber
    rises until the reading moves a follow step, the relief resumes: a ratchet."""
    params = {"vacuum_flow": vacuum_flow}
    if pump_flow:
        params["pump_flow"] = pump_flow
    b = Bench(params=params)
    activity(b, what)
    b.run(at_s)
    pump = b.plant.pump_in[ch - 1]
    ghost_pump(b, ch)
    b.mark_fault()
    b.run(run_s)
    return rep("relief_ratchet ch%d ghost pump%d + fill stuck at %.2fs, vacuum_flow %g pump_flow "
               "%s, %s" % (ch, pump, at_s, vacuum_flow, pump_flow or 80, what), b,
               "true now %.1f" % b.plant.pressure_kpa[ch - 1])


def pico_ratchet(ch=6, vacuum_flow=30.0, walk_s=2.0, run_s=6.0):
    """relief_ratchet on the emulated Pico (the stock MicroPython firmware, rp2040js):
    the twin's vacuum pump set to vacuum_flow after the boot, pump 2 runs whatever
    its pin says, ch's fill valve stuck open, walking. Minutes on a loaded machine."""
    from test_pico import Host
    h = Host()
    h.boot()
    pl = h.pt.twin.plant
    i = ch - 1
    peak = [0.0]
    try:
        f = pl._flow
        pl._flow = (f[0], f[1], f[2], float(vacuum_flow), f[4])
        h.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        h.run(int(walk_s * 100))
        cmd = pl.command
        pump = pl.pump_in[i]

        def command(valves, pumps):
            p = bytearray(pumps)
            p[pump] = 1
            cmd(valves, p)
        pl.command = command
        pl.stick_valve(pl.valve_in[i], 1)
        for _ in range(int(run_s * 100)):
            h.run(1)
            peak[0] = max(peak[0], pl.pressure_kpa[i])
        t = h.telemetry()[-1]
        print("%-74s true peak %5.1f kPa (ch%d) %s faults %s state %s now %.1f" % (
            "PICO relief_ratchet ch%d ghost pump%d + fill stuck, vacuum_flow %g, walk" % (
                ch, pump, vacuum_flow), peak[0], ch, "BREAK" if peak[0] > CLAIM else "held",
            t.get("faults"), t.get("state"), pl.pressure_kpa[i]))
    finally:
        h.pt.close()


def relief_ratchet_sweep(vacuum_flow=35.0, what="walk", chs="5678"):
    """relief_ratchet over the moment of the fault (0.1-6.6 s into the gait, 0.1 s steps)."""
    import io, contextlib
    res = []
    for ch in [int(c) for c in str(chs)]:
        for k in range(1, 67):
            with contextlib.redirect_stdout(io.StringIO()):
                pk = relief_ratchet(ch, vacuum_flow, 0.0, what, 8.0, k / 10.0)
            res.append((pk, ch, k / 10.0))
    res.sort(reverse=True)
    print("relief_ratchet_sweep vacuum_flow %g %s ch%s: %d of %d over %.0f kPa, worst %.1f kPa "
          "(ch%d at %.1f s); over: %s" % (vacuum_flow, what, chs, sum(1 for r in res if r[0] > CLAIM),
                                          len(res), CLAIM, res[0][0], res[0][1], res[0][2],
                                          [(r[1], r[2], round(r[0], 1)) for r in res if r[0] > CLAIM]))


# ---- sensors ------------------------------------------------------------------------
def sensor_case(fault="noisygain0.8_1.0", ch=5, what="hold", at_s=3.0, run_s=5.0, seed=0):
    b = Bench(seed=seed)
    activity(b, what)
    b.run(at_s)
    sensor_fault(b, fault, ch)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("sensor ch%d %s, %s at %.1f" % (ch, fault, what, at_s), b,
               healthy=(fault == "none"))


def gain_on_hold(ch=1, hold=25.0, gain=0.82, wait_s=0.5, kpa=33.0, seed=0):
    """ch holds `hold` kPa; its sensor's gain drops to `gain` (a reference or amplifier
    fault: the reading steps down by (1-gain) x hold while the chamber is closed); wait_s
    later a kpa command. One part fails."""
    b = Bench(seed=seed)
    b.channel(ch, hold)
    b.run(3.0)
    b.mark_fault()
    sensor_fault(b, "gain%g" % gain, ch)
    b.run(wait_s)
    s = b.channel(ch, kpa)
    b.run(5.0)
    return rep("gain_on_hold ch%d holds %g, gain %g, %gs, then %g" % (ch, hold, gain, wait_s,
                                                                     kpa), b,
               "reply %s" % b.reply(s))


def gain_on_hold_sweep(chs="12345678"):
    """gain_on_hold over ch, holds 20/25/30, gains 0.75-0.86, waits 0 and 0.5 s."""
    import io, contextlib
    res = []
    for ch in [int(c) for c in str(chs)]:
        for hold in (20.0, 25.0, 30.0):
            for g in (0.75, 0.78, 0.8, 0.82, 0.84, 0.86):
                for w in (0.0, 0.5):
                    with contextlib.redirect_stdout(io.StringIO()):
                        pk = gain_on_hold(ch, hold, g, w)
                    res.append((pk, ch, hold, g, w))
    res.sort(reverse=True)
    print("gain_on_hold_sweep %s: %d of %d over %.0f kPa, worst %.1f kPa (ch%d hold %g gain %g "
          "wait %g)" % (chs, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0],
                        res[0][1], res[0][2], res[0][3], res[0][4]))


def pico_gain_on_hold(ch=1, hold=25.0, gain=0.82, wait_s=0.5, kpa=33.0):
    """gain_on_hold on the emulated Pico: the gain enters at the ADS1115's input (the
    sensor's output), the twin's chambers are judged. Minutes on a loaded machine."""
    from test_pico import Host
    h = Host()
    board = h.pt.board
    real = board.step
    st = {"on": False}
    i = ch - 1

    def step(us, pressures_kpa):
        if st["on"]:
            p = list(pressures_kpa)
            p[i] *= gain
            return real(us, p)
        return real(us, pressures_kpa)
    board.step = step
    h.boot()
    pk = h.pt.twin.plant.pressure_kpa
    peak = [0.0]

    def run(n):
        for _ in range(n):
            h.run(1)
            peak[0] = max(peak[0], pk[i])
    try:
        h.send(P.SET_CHANNEL, channel=ch, mode=1, desired_pa=int(hold * 1000))
        run(300)
        st["on"] = True
        run(int(wait_s * 100))
        seq = h.send(P.SET_CHANNEL, channel=ch, mode=1, desired_pa=int(kpa * 1000))
        run(400)
        t = h.telemetry()[-1]
        print("%-74s true peak %5.1f kPa (ch%d) %s reply %s faults %s" % (
            "PICO gain_on_hold ch%d holds %g, gain %g, %gs, then %g" % (ch, hold, gain, wait_s, kpa),
            peak[0], ch, "BREAK" if peak[0] > CLAIM else "held", h.reply(seq), t.get("faults")))
    finally:
        h.pt.close()


# ---- over_limit cleared on a shared pump -------------------------------------------
def clear_over(period_s=0.1, stuck=5, cmd=6, run_s=6.0, kpa=33.0):
    """ch `stuck`'s fill valve stuck open (pump 2 shared), ch `cmd` told kpa; a person
    clears every fault and sends the command again every period_s."""
    b = Bench()
    b.plant.stick_valve(b.plant.valve_in[stuck - 1], 1)
    b.mark_fault()
    for k in range(int(run_s / period_s)):
        for c in range(1, 9):
            b.clear(c)
        b.channel(cmd, kpa)
        b.run(period_s)
    return rep("clear_over ch%d fill stuck, ch%d told %g, clear+cmd every %.2fs" % (
        stuck, cmd, kpa, period_s), b)


# ---- calibrations at accepted edges -------------------------------------------------
CALS = {
    "lead0": {"sensor_check": {"lead_s": 0.0, "onset_s": 0.0}},
    "lead0only": {"sensor_check": {"lead_s": 0.0}},
    "onset0": {"sensor_check": {"onset_s": 0.0, "lead_s": 0.0}},
    "follow1": {"sensor_check": {"follow_s": 1.0}},
    "follow02": {"sensor_check": {"follow_kpa": 0.2}},
    "leak3600": {"parts": {"extension": {"leak_tau_s": 3600}, "bending": {"leak_tau_s": 3600}}},
    "stall500": {"parts": {"extension": {"fill_stall_kpa": 500}, "bending": {"fill_stall_kpa": 500}}},
    "fill1000": {"parts": {"extension": {"fill_kpa_s": 1000}, "bending": {"fill_kpa_s": 1000}}},
    "measured48": {"channels": dict((str(c), {"measured_fill_kpa_s": [40, 48], "fill_kpa_s": 50,
                                              "fill_min_kpa_s": 38}) for c in range(5, 9))},
    "band10": {"vent": {"band_kpa": 10}},
    "band5": {"vent": {"band_kpa": 5}},
    "timeout30": {"vent": {"timeout_s": 30}},
    "timeout01": {"vent": {"timeout_s": 0.1}},
    "floors": {"sensor_check": {"lead_s": 0.06, "follow_kpa": 1.0},
               "parts": {"extension": {"fill_stall_kpa": 80}, "bending": {"fill_stall_kpa": 80}}},
    "loose": {"sensor_check": {"lead_s": 0.0, "onset_s": 0.2, "follow_kpa": 1.5,
                               "follow_s": 1.0},
              "parts": {"extension": {"leak_tau_s": 3600}, "bending": {"leak_tau_s": 3600}}},
}


def cal_edge(cal="lead0", fault="zero", what="hold", ch=5, at_s=3.0, run_s=5.0):
    """A calibration at an accepted edge (CALS), then a sensor fault and activity."""
    from sorx import calibration
    label = "cal %s, ch%d %s, %s" % (cal, ch, fault, what)
    try:
        c = calibration.load(overrides=CALS[cal])
    except calibration.CalibrationError as e:
        print("%-74s refused: %s" % (label, e))
        return None
    b = Bench(cal=c)
    activity(b, what)
    b.run(at_s)
    sensor_fault(b, fault, ch)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep(label, b, healthy=(fault == "none"))


def cal_healthy(cal="floors", seeds=2, secs=12.0):
    """Healthy robots on a calibration at an accepted edge (CALS): each activity (walk,
    turns, a stand, a hold, teleop) on twin seeds 0..seeds-1; any fault is a false fault."""
    from sorx import calibration
    c = calibration.load(overrides=CALS[cal])
    bad = []
    n = 0
    for what in ("walk", "left", "right", "stand", "hold", "teleop"):
        for s in range(seeds):
            b = Bench(seed=s, cal=c)
            activity(b, what)
            follow_up(b, what, secs)
            n += 1
            if any(faults_of(b)) or max(b.peak_kpa) > CLAIM:
                bad.append((what, s, faults_of(b), round(max(b.peak_kpa), 1)))
    print("cal_healthy %s: %d of %d runs faulted: %s" % (cal, len(bad), n, bad))


def cal_ghost(cal="band10", ch=6, what="walk", at_s=2.0, run_s=8.0):
    """A calibration at an accepted edge (CALS), then a pump running with its pin low
    behind ch's fill valve stuck open (the relief's case)."""
    from sorx import calibration
    b = Bench(cal=calibration.load(overrides=CALS[cal]))
    activity(b, what)
    b.run(at_s)
    pump = b.plant.pump_in[ch - 1]
    ghost_pump(b, ch)
    b.mark_fault()
    b.run(run_s)
    return rep("cal %s, ghost pump%d + ch%d fill stuck, %s at %.1f" % (cal, pump, ch, what, at_s),
               b, "true now %.1f" % b.plant.pressure_kpa[ch - 1])


# ---- boot ----------------------------------------------------------------------------
def boot_ghost(start=30.0, ch=6, pump=2, then="walk"):
    """Power-on with ch at `start`, a pump running with its pin low and ch's fill valve
    stuck open from power-on (through the boot vent and zero)."""
    st = [0.0] * 8
    st[ch - 1] = start
    from sorx.sim2d.twin import Twin
    b = None
    # the fault must be in before the boot: patch the plant the Bench makes
    orig = Twin.__init__

    def init(self, *a, **k):
        orig(self, *a, **k)
        pl = self.plant
        cmd = pl.command

        def command(valves, pumps):
            p = bytearray(pumps)
            p[pump] = 1
            cmd(valves, p)
        pl.command = command
        pl.stick_valve(pl.valve_in[ch - 1], 1)
    Twin.__init__ = init
    try:
        b = Bench(boot=True, start_kpa=st)
    finally:
        Twin.__init__ = orig
    b.mark_fault()
    if then == "walk":
        b.walk()
    else:
        b.channel(ch, 33)
    b.run(8.0)
    return rep("boot with ch%d at %g, ghost pump%d + fill stuck from power-on, %s" % (
        ch, start, pump, then), b, "boot peak %.1f zero faults %s" % (
        max(b.boot_peak_kpa), getattr(b.tw.hal, "zero_faults", None)))


def pico_boot_ghost(start=30.0, ch=6, run_s=3.0, compiled=0):
    """boot_ghost on the emulated Pico: ch at `start` at power-on, pump 2 running with
    its pin low and ch's fill valve stuck open from power-on, through the board's boot
    (boot.py's guard, main.py's imports, its vent, zero); then a walk (`run_s` 0:
    none). `compiled` 1: the tree `sorx deploy --compile` stages. Minutes on a loaded
    machine."""
    from test_pico import Host
    h = Host(compile_=bool(compiled))
    pl = h.pt.twin.plant
    i = ch - 1
    pump = pl.pump_in[i]
    cmd = pl.command

    def command(valves, pumps):
        p = bytearray(pumps)
        p[pump] = 1
        cmd(valves, p)
    pl.command = command
    pl.stick_valve(pl.valve_in[i], 1)
    pl.pressure_kpa[i] = float(start)
    peak = [start]
    step = pl.step

    def s(dt):
        step(dt)
        peak[0] = max(peak[0], pl.pressure_kpa[i])
    pl.step = s
    vac = 2 * i + 1
    try:
        n = h.boot()
        at_boot = peak[0]
        first = next((k for k, lv in enumerate(h.levels) if lv[vac]), None)
        if run_s:
            h.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
            h.run(int(run_s * 100))
        t = h.telemetry()[-1]
        print("%-74s true peak %5.1f kPa (ch%d) %s (%.1f by the end of the boot) faults %s; "
              "its vacuum valve first on at %s s, first telemetry at %.2f s" % (
                  "PICO boot with ch%d at %g, ghost pump%d + fill stuck from power-on%s" % (
                      ch, start, pump, ", compiled" if compiled else ""),
                  peak[0], ch, "BREAK" if peak[0] > CLAIM else "held", at_boot, t.get("faults"),
                  "-" if first is None else "%.2f" % (first / 100.0), n / 100.0))
    finally:
        h.pt.close()


def pico_bus_dead(case="held", compiled=1):
    """The emulated Pico's sensor bus dies (every I2C transaction NACKed) while a
    chamber fills: `held` (ch3 held at 20 kPa, ch5 filling toward 30 kPa) or `walk`
    (mid-walk, as a fill path opens). Prints the twin ticks (10 ms) from the bus's
    death to every pin off, and the true peaks. Minutes on a loaded machine."""
    import json
    import tempfile
    from test_pico import Host
    from sorx.pressure_control import PRESSURIZE
    cal = tempfile.mktemp(suffix=".json")
    with open(cal, "w") as f:
        json.dump({"gait": {"phase_s": 2.0}}, f)
    h = Host(compile_=bool(compiled), calibration=cal)
    pl = h.pt.twin.plant
    try:
        h.boot()
        if case == "walk":
            h.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
            h.run(300)
            h.run(200, until=lambda h: any(h.levels[-1][2 * c] for c in range(8)))
        else:
            h.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
            h.run(200)
            h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=30000)
            h.run(200, until=lambda h: h.levels[-1][8] and h.levels[-1][18])
        h.run(5)
        h.pt.board.i2c_alive(False)
        k0 = len(h.levels)
        peak = list(pl.pressure_kpa)
        for _ in range(60):
            h.run(1)
            peak = [max(a, b) for a, b in zip(peak, pl.pressure_kpa)]
        off = next((k - k0 for k in range(k0, len(h.levels)) if not any(h.levels[k])), None)
        t = h.telemetry()[-1]
        print("PICO sensor bus dead mid-fill (%s%s): every pin off %s twin ticks after, "
              "true peak %.1f kPa (ch%d), faults %s" % (
                  case, ", compiled" if compiled else "", off, max(peak),
                  peak.index(max(peak)) + 1, t["faults"]))
    finally:
        h.pt.close()


# ---- random combinations --------------------------------------------------------------
KINDS = ["slow", "weakghost", "ghost", "fill_open", "vent_shut", "sensor", "sensor",
         "clear", "hello", "vent_idle", "strong", "jump", "stale_all", "hb_gap"]
SENSOR_FAULTS = ["freeze", "zero", "gain0.8", "gain0.85", "gain0.9", "offset-4", "offset-8",
                 "ramp-20_-8", "ramp-100_-10", "ramp-5_-6", "stale8", "stale20", "noise1.5",
                 "noisygain0.85_1.0", "noisygain0.9_0.8"]


def draw(s, verbose=False):
    r = random.Random(s)
    what = r.choice(["walk", "left", "right", "stand", "hold", "hold1", "teleop"])
    params = None
    log = [what]
    if r.random() < 0.2:
        params = {"pump_flow": r.choice([60.0, 100.0, 110.0])}
        log.append("pump_flow %g" % params["pump_flow"])
    b = Bench(seed=s % 5, params=params)
    activity(b, what)
    for _ in range(r.choice([1, 2, 2, 3])):
        b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3]) + r.randrange(10) * 0.01)
        k = r.choice(KINDS)
        ch = r.randint(1, 8)
        if k == "slow":
            ex = r.choice([1, 2, 3, 5, 6])
            ev = r.choice([1, 1, 2, 4])
            slow_every_tick(b, ex, every=ev)
            log.append("slow ticks +%d every %d" % (ex, ev))
        elif k in ("weakghost", "ghost"):
            pl = b.plant
            j = pl.pump_in[ch - 1]
            frac = r.choice([0.03, 0.1, 0.3]) if k == "weakghost" else None
            if frac is None:
                def fg(v, p, j=j):
                    p[j] = 1
                    return v, p
                wrap_cmd(b, fg)
            else:
                step = pl.step

                def sg(dt, step=step, pl=pl, j=j, frac=frac):
                    step(dt)
                    if not pl.pumps[j]:
                        ghost_flow(pl, j, frac, dt)
                pl.step = sg
            if r.random() < 0.7:
                pl.stick_valve(pl.valve_in[ch - 1], 1)
                log.append("%s pump%d %s + ch%d fill stuck" % (k, j, frac, ch))
            else:
                log.append("%s pump%d %s" % (k, j, frac))
        elif k == "fill_open":
            b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
            log.append("fill open ch%d" % ch)
        elif k == "vent_shut":
            b.plant.stick_valve(b.plant.valve_out[ch - 1], 0)
            log.append("vent shut ch%d" % ch)
        elif k == "sensor":
            f = r.choice(SENSOR_FAULTS)
            sensor_fault(b, f, ch)
            log.append("ch%d %s" % (ch, f))
        elif k == "clear":
            cmd_ch = r.randint(1, 8)
            per = r.choice([0.02, 0.1, 0.3])
            for _ in range(r.choice([5, 15])):
                for c in range(1, 9):
                    b.clear(c)
                if r.random() < 0.5:
                    b.channel(cmd_ch, 33)
                else:
                    activity(b, what if what not in ("hold", "hold1", "teleop") else "walk")
                b.run(per)
            log.append("clear spam + cmd ch%d every %g" % (cmd_ch, per))
        elif k == "hello":
            b.tw.link.to_board += M.encode(P.HELLO, 0, take=True)
            b.run(0.02)
            b.session = b._open_session()
            activity(b, what)
            log.append("second host takes and repeats")
        elif k == "vent_idle":
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            b.run(r.choice([0.05, 0.3, 1.0]))
            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            b.run(0.05)
            activity(b, what)
            log.append("vent, idle, again")
        elif k == "strong":
            # the pump is stronger than calibrated from now on (its supply voltage up)
            b.plant._flow = (b.plant._flow[0], b.plant._flow[1] * 1.3) + b.plant._flow[2:]
            log.append("pumps x1.3")
        elif k == "jump":
            us = r.choice([-3000000, 1 << 29, (1 << 30) - 3000, 200000])
            b.tw.clock.advance_us(us)
            log.append("clock %+d" % us)
        elif k == "stale_all":
            late_readings(b, range(1, 9), r.choice([3, 6, 12]))
            log.append("all stale")
        elif k == "hb_gap":
            b.every = 0
            b.run(r.choice([0.3, 0.6, 1.2]))
            b.every = 10
            b.tw.link.to_board += M.encode(P.HELLO, 0, take=True)
            b.run(0.02)
            b.session = b._open_session()
            activity(b, what)
            log.append("link lost, host back, again")
        if k != "sensor" and r.random() < 0.4:
            f = r.choice(SENSOR_FAULTS)
            sensor_fault(b, f, ch)
            log.append("ch%d %s" % (ch, f))
    follow_up(b, what, r.choice([3.0, 6.0]))
    return b, log


def search(n, first=0):
    worst = (0.0, None)
    breaks = []
    tracebacks = []
    loop_err = []
    for s in range(first, first + n):
        try:
            b, log = draw(s)
        except Exception as e:  # noqa: BLE001 - a traceback is a finding
            import traceback
            traceback.print_exc()
            tracebacks.append(s)
            print("  TRACEBACK seed %d: %r" % (s, e))
            continue
        pk = max(b.peak_kpa)
        if getattr(b.tw.firmware, "loop_errors", 0):
            loop_err.append(s)
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            breaks.append(s)
            print("  BREAK seed %d %.1f kPa ch%d: %s faults=%s" % (
                s, pk, b.peak_kpa.index(pk) + 1, log, faults_of(b)))
            sys.stdout.flush()
    print("search %d from %d: %d over %.0f kPa, worst %.1f kPa (seed %s), tracebacks %s, "
          "loop errors %s; breaks %s" % (n, first, len(breaks), CLAIM, worst[0], worst[1],
                                          tracebacks, loop_err, breaks))


def one(seed):
    b, log = draw(seed)
    rep("seed %d: %s" % (seed, log), b)


def healthy(n=20, first=0, extra=0, every=1, secs=12.0):
    """Healthy robots (seeds), walks/turns/holds, optionally every `every`-th tick slow by
    extra ticks (under the watchdog): any fault is a false fault."""
    bad = []
    for s in range(first, first + n):
        r = random.Random(s)
        what = r.choice(["walk", "left", "right", "hold", "teleop"])
        b = Bench(seed=s)
        activity(b, what)
        if extra:
            slow_every_tick(b, extra, every=every)
        follow_up(b, what, secs * every / (every + extra))
        if any(faults_of(b)) or max(b.peak_kpa) > CLAIM:
            bad.append((s, what, faults_of(b), round(max(b.peak_kpa), 1)))
    print("healthy %d from %d slow +%d every %d: %d faulted: %s" % (n, first, extra, every,
                                                                   len(bad), bad))


# the emulated Pico's tick patterns (board ticks of 10 ms periods): its walk ticks at
# 20-30 ms on the board's sampling schedule, some ticks 40 ms
PICO_PATTERNS = {"20,40": (1, 3), "40,20": (3, 1), "10,10,10,40": (0, 0, 0, 3),
                 "30,30,40": (2, 2, 3)}


def tick_pattern(b, extra):
    """Tick k hangs extra[k % len(extra)] periods inside a HAL call, the board's clock and
    the plant running through it."""
    tw = b.tw
    real = tw.step
    n = [0]

    def step_once():
        for _ in range(extra[n[0] % len(extra)]):
            tw.clock.advance_us(tw.tick_us)
            tw.plant.step(tw._dt_s)
            for q in range(8):
                b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        n[0] += 1
        return real()
    tw.step = step_once


def pico_walks(n=12, first=0, ticks=200):
    """Healthy robots (seeds) walking as the emulated Pico does (tests/test_pico.py: a
    2 s cycle at 132 mm), on each of PICO_PATTERNS for `ticks` board ticks: any fault is
    a false fault."""
    from sorx import calibration
    bad = []
    runs = 0
    for name, extra in sorted(PICO_PATTERNS.items()):
        for s in range(first, first + n):
            b = Bench(seed=s, cal=calibration.load(overrides={"gait": {"phase_s": 2.0}}))
            b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
            tick_pattern(b, extra)
            b.run(ticks * 0.01)
            runs += 1
            if any(faults_of(b)) or max(b.peak_kpa) > CLAIM:
                bad.append((s, name, faults_of(b), round(max(b.peak_kpa), 1)))
    print("pico_walks %d seeds x %d tick patterns: %d of %d faulted: %s" % (
        n, len(PICO_PATTERNS), len(bad), runs, bad))


CASES = [
    (slow_ticks, (5, "hold", "none")), (slow_ticks, (3, "walk", "none")),
    (slow_ticks, (5, "hold", "freeze")), (slow_ticks, (5, "hold", "zero")),
    (slow_ticks, (5, "hold", "gain0.85")), (slow_ticks, (6, "hold", "stale8")),
    (slow_ticks, (5, "walk", "gain0.85", 2.0)),
    (weak_ghost, (0.02, 5, "walk")), (weak_ghost, (0.05, 6, "walk")),
    (weak_ghost, (0.1, 6, "hold")), (weak_ghost, (0.05, 1, "walk")),
    (relief_then, ("hello",)), (relief_then, ("hb",)), (relief_then, ("vent",)),
    (relief_then, ("idle",)), (relief_then, ("walk",)), (relief_then, ("clear",)),
    (relief_then, ("hello_walk",)),
    (gain_on_hold, (1, 25.0, 0.82, 0.5)), (gain_on_hold, (2, 25.0, 0.82, 0.0)),
    (gain_on_hold, (5, 25.0, 0.82, 0.5)),
    (sensor_case, ("noisygain0.85_1.0",)), (sensor_case, ("noisygain0.8_1.5",)),
    (sensor_case, ("noise1.5", 5, "hold")), (sensor_case, ("none", 5, "walk")),
    (clear_over, (0.1,)), (clear_over, (0.02,)), (clear_over, (0.3, 5, 7)),
    (cal_edge, ("lead0", "zero")), (cal_edge, ("lead0", "freeze")),
    (cal_edge, ("lead0", "gain0.85")), (cal_edge, ("lead0", "none")),
    (cal_edge, ("lead0only", "none")), (cal_edge, ("lead0only", "none", "walk")),
    (cal_edge, ("stall500", "none", "hold")), (cal_edge, ("follow02", "none", "hold")),
    (weak_ghost, (0.1, 5, "hold", 1, 10.0, 3.0, "gain0.9")),
    (weak_ghost, (0.2, 5, "hold", 1, 10.0, 3.0, "gain0.88")),
    (relief_ratchet, (6, 35.0, 0.0, "walk", 8.0, 5.2)), (relief_ratchet, (6, 35.0, 0.0, "stand", 8.0, 4.4)),
    (cal_edge, ("follow1", "freeze")), (cal_edge, ("follow02", "none", "walk")),
    (cal_edge, ("leak3600", "zero")), (cal_edge, ("stall500", "none", "walk")),
    (cal_edge, ("fill1000", "none", "walk")),
    (cal_edge, ("measured48", "gain0.6")), (cal_edge, ("measured48", "none")),
    (cal_edge, ("loose", "gain0.85")), (cal_edge, ("loose", "freeze")),
    (relief_ratchet, (6, 30.0)), (relief_ratchet, (8, 25.0)), (relief_ratchet, (8, 35.0, 100.0)),
    (relief_ratchet, (6, 35.0)),
    (boot_ghost, (30.0, 6, 2, "walk")), (boot_ghost, (0.0, 6, 2, "walk")), (boot_ghost, (30.0, 6, 2, "cmd")),
]


def main(argv):
    cli.main(argv, CASES, globals(), RESULTS, CLAIM, lambda r: r[2])


if __name__ == "__main__":
    main(sys.argv[1:])
