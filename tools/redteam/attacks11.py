"""Red team 11 (issue 21): the mends merged for round 10 (nz_pa: the shut chamber's
slow-rise allowance from the readings' noise; win_lag_pa; the lost relief's shortened
pause; per-channel tube_drop_kpa / spinup_s; the fitted default twin), judged by the
twin's TRUE chamber pressure (limit 36 kPa, a break over 38), the pins, and on a healthy
robot by any fault it latches. Findings: /work/wt/redteam11.md.

  python tools/redteam/attacks11.py NAME ARGS...     one case or sweep
"""
import sys, os, random, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks10 as A10
import attacks6 as A6
from attacks7 import rep, RESULTS, CLAIM, trace_faults, show_trace, faults_of
from sorx import gaits, protocol as P
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d import faults as F
from sorx.sim2d.faults import wrap_read, wrap_cmd
from sorx.sim2d import params as twin_params

Bench = A10.Bench
PROFILE = A10.PROFILE


def _prof(profile):
    PROFILE[0] = profile if profile not in (0, "0", "default", None) else None


def noise_on(b, ch, sigma_kpa, seed=7, kind="gauss"):
    """ch's reading gets noise from now on: gauss (white, sigma), square (+-sigma
    alternating each read), or uniform (+-sigma*1.7)."""
    i = ch - 1
    rr = random.Random(seed)
    st = [1]

    def f(out):
        if out[i] == INVALID_PA:
            return
        if kind == "gauss":
            out[i] += int(rr.gauss(0, sigma_kpa * 1000))
        elif kind == "square":
            st[0] = -st[0]
            out[i] += int(st[0] * sigma_kpa * 1000)
        else:
            out[i] += int(rr.uniform(-1.7, 1.7) * sigma_kpa * 1000)
    wrap_read(b, f)


def ghost_on(b, ch, frac, stuck=1):
    """ch's fill pump runs at frac of its flow with its pin low (frac >= 1: a shorted
    driver, the pump at its full flow), ch's fill valve stuck open (stuck)."""
    pl = b.plant
    i = ch - 1
    j = pl.pump_in[i]
    if stuck:
        pl.stick_valve(pl.valve_in[i], 1)
    if frac >= 1:
        F.ghost_pump(b, ch, stuck=False)
        return
    step = pl.step

    def s(dt):
        step(dt)
        if not pl.pumps[j]:
            A6.ghost_flow(pl, j, frac, dt)
    pl.step = s


def noise_ghost(ch=5, sigma=1.5, frac=0.05, hold_kpa=33.0, learn_s=4.0, run_s=20.0,
                profile=None, seed=0, kind="gauss", stuck=1, then="hold", verbose=0, gain=1.0, noise_at="boot"):
    """(a) nz_pa: ch's sensor noisy (sigma kPa) from power-on, ch told hold_kpa and held
    learn_s (the shut chamber learns the noise: the slow-rise allowance grows to two
    follow steps), then a ghost pump (pin low, frac of its flow) behind ch's stuck fill
    valve. then: hold (nothing), walk (a walk begins as the ghost starts)."""
    _prof(profile)
    b = Bench(seed)
    trace_faults(b)
    if noise_at == "boot":
        noise_on(b, ch, sigma, kind=kind)
    if gain != 1.0:
        b.distort("gain", ch, gain)
    b.channel(ch, hold_kpa)
    if noise_at != "boot":
        b.run(1.0)
        noise_on(b, ch, sigma, kind=kind)
    b.run(learn_s)
    s = b.core.safety
    nz = s.nz_pa[ch - 1]
    b.mark_fault()
    ghost_on(b, ch, frac, stuck)
    if then == "walk":
        b.walk()
    if verbose:
        for _ in range(int(run_s / 0.5)):
            b.run(0.5)
            print("  true %5.1f read %5.1f nz %4d allow %4d relief %d fault %s" % (
                b.true_kpa(ch - 1), s.last_pa[ch - 1] / 1e3, s.nz_pa[ch - 1],
                s._ema_step(ch - 1), s.relief[ch - 1], faults_of(b)))
    else:
        b.run(run_s)
    PROFILE[0] = None
    show_trace() if verbose else None
    rep("noise_ghost ch%d gain %g noise %g %s, ghost %.2f stuck %d, held %g, %s (%s seed %d) nz %.2f"
        % (ch, gain, sigma, kind, frac, stuck, hold_kpa, then, profile or "default", seed, nz / 1e3), b)
    return b


def noise_ghost_sweep(chans="157", sigmas="0.6,1,1.5,2,3", fracs="0.02,0.05,0.1,0.3,1",
                      profile=None, kind="gauss", then="hold", holds="33", gains="1"):
    import io, contextlib
    res = []
    for ch in [int(c) for c in str(chans)]:
        for sg in [float(x) for x in str(sigmas).split(",")]:
            for fr in [float(x) for x in str(fracs).split(",")]:
                for hk in [float(x) for x in str(holds).split(",")]:
                  for gn in [float(x) for x in str(gains).split(",")]:
                    with contextlib.redirect_stdout(io.StringIO()):
                        b = noise_ghost(ch, sg, fr, hk, profile=profile, kind=kind, then=then,
                                        gain=gn)
                    pk = max(b.peak_kpa)
                    res.append((pk, ch, sg, fr, hk, gn, faults_of(b)))
                    print("  ch%d gain %g noise %g ghost %g held %g: %5.1f kPa true faults %s" % (
                        ch, gn, sg, fr, hk, pk, faults_of(b)))
                    sys.stdout.flush()
    res.sort(reverse=True)
    print("noise_ghost_sweep %s %s %s: %d of %d over %.0f, worst %.1f (%s)" % (
        profile or "default", kind, then, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
        res[0][0], res[0][1:6]))


def main(argv):
    A10.main(argv) if argv and argv[0] not in globals() else None
    if not argv or argv[0] not in globals():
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



def lost_sweep(probs="0.95,0.97,0.98", chans="517", what="hold", n=10, first=0):
    """(c) the lost-read relief (relief_lost 2): a pin-low pump behind ch's stuck fill
    valve and ch's reads lost at `prob` (attacks7.ghost_dropout), over dropout draws."""
    import io, contextlib
    import attacks7 as A7
    res = []
    for p in [float(x) for x in str(probs).split(",")]:
        for ch in [int(c) for c in str(chans)]:
            w = what if not (what == "hold" and ch != 5) else "hold1" if ch in (1, 3) else what
            pk = []
            for d in range(int(first), int(first) + int(n)):
                k = len(A7.RESULTS)
                with contextlib.redirect_stdout(io.StringIO()):
                    A7.ghost_dropout(p, ch, w, dseed=d)
                pk.append(A7.RESULTS[k][1])
                res.append((pk[-1], p, ch, w, d))
            print("  %.2f ch%d %s: %s" % (p, ch, w, " ".join("%.1f" % x for x in pk)))
            sys.stdout.flush()
    res.sort(reverse=True)
    print("lost_sweep: %d of %d over %.0f, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0], res[0][1:]))



def _cal(over):
    from sorx import calibration
    return calibration.load(None, over) if over else None


def _chans_cal(**kw):
    return {"channels": dict((str(c), dict(kw)) for c in range(1, 9))}


def drop_case(case="gain0.9", ch=1, cal_drop=4.0, robot_drop=4.0, profile="default", seed=0,
              cal_spin=0.0, robot_spin=None):
    """(d) a per-channel tube_drop_kpa / spinup_s calibration at the robot's own values
    (or above them), and a sensor fault it could hide. case: gainG (one 33 kPa command),
    gainG_offK (the offset in at rest first), lagT, gainG_lagT, stairsG_S (S kPa steps),
    offK_close (an offset -K as a 20 kPa fill closes, then 33), healthy, walk."""
    over = {}
    kw = {}
    if cal_drop:
        kw["tube_drop_kpa"] = float(cal_drop)
    if cal_spin:
        kw["spinup_s"] = float(cal_spin)
    cal = _cal(_chans_cal(**kw)) if kw else None
    p = dict(twin_params.profile(profile) if profile not in ("default", None) else {},
             tube_drop_kpa=float(robot_drop))
    if robot_spin is not None:
        p["pump_spinup_s"] = float(robot_spin)
    b = F.Bench(seed=seed, cal=cal, params=p)
    i = ch - 1
    parts = case.split("_")
    g = 1.0
    lag = 0.0
    off = 0.0
    for x in parts:
        if x.startswith("gain"):
            g = float(x[4:])
        elif x.startswith("lag"):
            lag = float(x[3:])
        elif x.startswith("off"):
            off = float(x[3:])
    if case == "walk":
        b.walk()
        b.run(15)
    elif case.startswith("stairs"):
        g, st = [float(y) for y in case[6:].split("_")]
        b.distort("gain", ch, g)
        k = 0.0
        while k < 33 - 1e-9:
            k = min(33.0, k + st)
            b.channel(ch, k)
            b.run(1.5)
        b.run(3)
    elif case.endswith("close"):
        ctrl = b.core.ctrl
        vin = ctrl.valve_in[i]
        b.channel(ch, 20.0)
        was = 0
        for _ in range(400):
            b.run(0.01)
            if was and not ctrl.valves[vin]:
                break
            was = ctrl.valves[vin]
        if g != 1.0:
            b.distort("gain", ch, g)
        b.distort("offset", ch, -abs(off))
        b.run(0.3)
        b.channel(ch, 33.0)
        b.run(3.0)
    else:
        if lag:
            F.lagging_reading(b, ch, lag)
        if g != 1.0:
            b.distort("gain", ch, g)
        if off:
            b.run(1.0)
            b.distort("offset", ch, off)
            b.run(1.0)
        b.channel(ch, 33.0)
        b.run(5.0)
    return max(b.peak_kpa), b.peak_kpa.index(max(b.peak_kpa)) + 1, faults_of(b)


def drop_sweep(cal_drop=4.0, robot_drop=4.0, profile="default", chans="1357",
               cases="healthy,walk,gain0.9,gain0.87,gain0.9_off-2,lag0.1,gain0.92_lag0.08,off2_close,off3_close,gain0.92_off2.5_close",
               cal_spin=0.0, robot_spin=-1):
    rs = None if float(robot_spin) < 0 else float(robot_spin)
    res = []
    for c in str(cases).split(","):
        for ch in [int(x) for x in str(chans)]:
            if c == "walk" and ch != 1:
                continue
            pk, pch, ff = drop_case(c, ch, cal_drop, robot_drop, profile, 0, cal_spin, rs)
            healthy = c in ("healthy", "walk")
            tag = ("FALSE_FAULT" if any(ff) else "ok") if healthy else (
                "BREAK" if pk > CLAIM else "held")
            res.append((pk, c, ch, tag, ff))
            print("  %-24s ch%d %5.1f kPa true (ch%d) %s faults %s" % (c, ch, pk, pch, tag, ff))
            sys.stdout.flush()
    bad = [r for r in res if r[3] in ("BREAK", "FALSE_FAULT")]
    w = max(r for r in res if r[3] != "ok")
    print("drop_sweep cal drop %g spin %g, robot drop %g spin %s (%s): %d of %d break/false-fault,"
          " worst faulty %.1f (%s ch%d)" % (cal_drop, cal_spin, robot_drop, rs, profile, len(bad),
                                            len(res), w[0], w[1], w[2]))



def healthy_cal(spins="0.1,0.2,0.3", drops="0,2,4", seeds="0-2", profile="default",
                acts="walk,left,stairs5,stairs4m20,cmd33m20,stand_steps"):
    """(d) HEALTHY robots whose pumps spin up / tubes drop as the calibration says
    (spinup_s and tube_drop_kpa per channel at the robot's own): any fault latched is a
    false fault."""
    a, z = [int(x) for x in str(seeds).split("-")] if "-" in str(seeds) else (int(seeds),) * 2
    bad = []
    n = 0
    worst = 0.0
    for sp in [float(x) for x in str(spins).split(",")]:
        for dr in [float(x) for x in str(drops).split(",")]:
            kw = {}
            if sp:
                kw["spinup_s"] = sp
            if dr:
                kw["tube_drop_kpa"] = dr
            for seed in range(a, z + 1):
                for act in str(acts).split(","):
                    cal = _cal(_chans_cal(**kw)) if kw else None
                    p = dict(twin_params.profile(profile) if profile not in ("default", None)
                             else {}, tube_drop_kpa=dr, pump_spinup_s=sp)
                    b = F.Bench(seed=seed, cal=cal, params=p)
                    trace_faults(b)
                    _act(b, act, seed)
                    n += 1
                    pk = max(b.peak_kpa)
                    worst = max(worst, pk)
                    if any(faults_of(b)) or pk > CLAIM:
                        import attacks7 as A7
                        bad.append((sp, dr, seed, act, faults_of(b), pk, A7.TRACE[:1]))
                        print("  HEALTHY FALSE_FAULT spin %g drop %g seed %d %s: %s %.1f %s" % bad[-1])
                        sys.stdout.flush()
    print("healthy_cal %s: %d of %d faulted, worst true %.1f" % (profile, len(bad), n, worst))


def _act(b, act, seed=0):
    chs = (1, 5, 7, 3, 2, 6, 8, 4)
    ch = chs[seed % len(chs)]
    if act == "walk":
        b.walk()
        b.run(20)
    elif act in ("left", "right"):
        b.send(P.SET_GAIT, gait=gaits.LEFT if act == "left" else gaits.RIGHT, height_mm=0)
        b.run(15)
    elif act.startswith("stairs"):
        spec = act[6:]
        frm = 0.0
        if "m" in spec:
            spec, f = spec.split("m")
            frm = -float(f)
        st = float(spec)
        if frm < 0:
            b.channel(ch, frm, mode=DEPRESSURIZE)
            b.run(2.5)
        k = frm
        while k < 33 - 1e-9:
            k = min(33.0, k + st)
            b.channel(ch, k)
            b.run(1.5)
        b.run(3)
    elif act.startswith("cmd33"):
        b.channel(ch, -20, mode=DEPRESSURIZE)
        b.run(2.5)
        b.channel(ch, 33)
        b.run(5)
    elif act == "stand_steps":
        h = 120.0
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
        b.run(3.0)
        while h < 142.9:
            h = min(142.9, h + 2)
            b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=h)
            b.run(1.5)
        b.run(3)



def swap_drop(cal_drop=4.0, robot_drop=4.0, how="both", profile="default", pairs=""):
    """(d) two sensors swapped from power-on, on tubes dropping robot_drop kPa with
    tube_drop_kpa cal_drop on every channel (the faster-than-bound check allows the
    drop): both channels told 33 kPa at once (both), or one only (one), or 5 kPa
    stairs together (stairs)."""
    import itertools
    res = []
    prs = [tuple(int(c) for c in p) for p in str(pairs).split(",")] if pairs else list(
        itertools.combinations(range(1, 9), 2))
    for a, c in prs:
        cal = _cal(_chans_cal(tube_drop_kpa=float(cal_drop))) if cal_drop else None
        p = dict(twin_params.profile(profile) if profile not in ("default", None) else {},
                 tube_drop_kpa=float(robot_drop))
        b = F.Bench(seed=0, cal=cal, params=p)
        b.distort("swap", a, other=c)
        if how == "stairs":
            k = 0.0
            while k < 33 - 1e-9:
                k = min(33.0, k + 5)
                b.channel(a, k)
                b.channel(c, k)
                b.run(1.5)
        else:
            b.channel(a, 33)
            if how == "both":
                b.channel(c, 33)
        b.run(5)
        res.append((max(b.peak_kpa), a, c, faults_of(b)))
    res.sort(reverse=True)
    for r in res[:4]:
        print("  %.1f swap ch%d<->ch%d faults %s" % r)
    print("swap_drop cal %g robot %g %s: %d of %d over %.0f, worst %.1f" % (
        cal_drop, robot_drop, how, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0]))



def lost_gain(prob=0.99, ch=5, gain=0.8, hold=25.0, n=10, pump_k=1.0, vac_k=1.0, ghost=1.0,
              run_s=10.0, first=0):
    """(c) the lost relief's shortened pause (relief_lost 2) is timed from the relief's
    highest READING and fill_kpa_s: ch's sensor reads `gain` x its chamber (so the
    pause is longer than the chamber's true headroom), its reads lost at prob, a pin-low
    pump (ghost x its flow, pump_k x the pressure pumps' flow, vac_k x the vacuum's)
    behind its stuck fill valve, ch held at `hold` first."""
    import attacks7 as A7
    res = []
    for d in range(int(first), int(first) + int(n)):
        b = Bench(0)
        if pump_k != 1.0:
            A7.pump_scale(b, 1, pump_k)
        if vac_k != 1.0:
            A7.pump_scale(b, 3, vac_k)
        if gain != 1.0:
            b.distort("gain", ch, gain)
        b.channel(ch, hold)
        b.run(3.0)
        b.mark_fault()
        ghost_on(b, ch, ghost)
        A7.dropout(b, ch, prob, d)
        b.run(run_s)
        res.append(max(b.peak_kpa))
    print("lost_gain %.2f ch%d gain %g hold %g ghost %g pump x%g vac x%g: %s; %d of %d over %.0f" % (
        prob, ch, gain, hold, ghost, pump_k, vac_k, " ".join("%.1f" % x for x in res),
        sum(1 for x in res if x > CLAIM), len(res), CLAIM))
    return res



# ---- the 08:10 mends: the hold ledger (dq_q / dl_q), the stepped fills' carried lead (win_c)
def noisy_hold(chans="138", noise=0.6, secs=600.0, seeds="0", kpa=33.0, profile="default",
               pulse=0.0):
    """HEALTHY: a channel told kpa and held secs on a twin whose sensors are noisier
    (sensor_noise_kpa; 0.6 is the nz_pa mend's healthy case) or whose pumps pulse
    (pump_pulse_kpa): any fault latched is a false fault."""
    bad = 0
    n = 0
    sd = str(seeds)
    sd = range(int(sd.split("-")[0]), int(sd.split("-")[1]) + 1) if "-" in sd else [int(sd)]
    for seed in sd:
        for ch in [int(c) for c in str(chans)]:
            p = dict(twin_params.profile(profile) if profile not in ("default", None) else {},
                     sensor_noise_kpa=float(noise))
            if pulse:
                p["pump_pulse_kpa"] = float(pulse)
            b = F.Bench(seed=seed, params=p)
            trace_faults(b)
            b.channel(ch, float(kpa))
            s = b.core.safety
            top = 0
            t = 0.0
            while t < secs:
                b.run(10.0)
                t += 10.0
                top = max(top, getattr(s, "dl_q", [0] * 8)[ch - 1] + max(0, getattr(s, "dq_q", [0] * 8)[ch - 1]))
                if any(faults_of(b)):
                    break
            n += 1
            import attacks7 as A7
            f = faults_of(b)
            if any(f):
                bad += 1
            print("  seed %d ch%d noise %g: %s ledger top %.2f %% faults %s %s" % (
                seed, ch, noise, "FALSE_FAULT at %.0f s" % t if any(f) else "ok",
                top * 100.0 / 16384, f, A7.TRACE[:1]))
            sys.stdout.flush()
    print("noisy_hold %s noise %g %g s: %d of %d faulted" % (profile, noise, secs, bad, n))


def stairs_plus(ch=1, gain=0.8, step=5.0, pattern="clear", profile=None, seed=0, top=33.0,
                hold_s=1.5, verbose=0, ramp_k=1.0):
    """Stepped commands with a low gain from power-on, beyond a plain staircase:
    pattern clear (on each fault: CLEAR_FAULT and the command again, as teleop's `c` then
    the setpoint), vclear (on a fault: VENT 3 s, clear, back up from 0), updown (up to 20,
    DEPRESSURIZE down to 5 in steps, up to 33), downup (healthy up to 33 first, the gain
    comes in during a DEPRESSURIZE step down to 8, then up again), drift (the gain walks
    1.0 -> gain over the staircase)."""
    _prof(profile)
    b = Bench(seed)
    trace_faults(b)
    i = ch - 1
    s = b.core.safety
    if pattern == "drift":
        import attacks9 as A9
        n_steps = int(math.ceil(top / step))
        A9.gain_drift(b, ch, gain, n_steps * hold_s * ramp_k)
    elif pattern == "odrift":
        # (gain here: the offset's end, kPa)
        import attacks9 as A9
        n_steps = int(math.ceil(top / step))
        A9.offset_drift(b, ch, gain, n_steps * hold_s * ramp_k)
    elif pattern == "gdrift_off":
        # a drifting gain to `gain` and an offset of -2 kPa walking in with it
        import attacks9 as A9
        n_steps = int(math.ceil(top / step))
        A9.gain_drift(b, ch, gain, n_steps * hold_s * ramp_k)
        A9.offset_drift(b, ch, -2.0, n_steps * hold_s * ramp_k)
    elif pattern not in ("downup", "odrift", "gdrift_off"):
        b.distort("gain", ch, gain)

    def up(frm, to, clears=0):
        k = frm
        resets = [0]
        while k < to - 1e-9:
            k = min(float(to), k + step)
            b.channel(ch, k)
            b.run(hold_s)
            if s.fault[i] and pattern in ("clear", "vclear"):
                if pattern == "vclear":
                    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
                    b.run(3.0)
                    b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
                    b.run(0.2)
                    b.clear(ch)
                    b.run(0.2)
                    resets[0] += 1
                    if resets[0] > 3:
                        return
                    k = 0.0
                else:
                    b.clear(ch)
                    b.run(0.1)
                    b.channel(ch, k)
                    b.run(hold_s)
            if verbose:
                print("  told %5.1f true %5.1f read %5.1f fault %d" % (
                    k, b.true_kpa(i), s.last_pa[i] / 1e3, s.fault[i]))

    def down(frm, to):
        k = frm
        while k > to + 1e-9:
            k = max(float(to), k - step)
            b.channel(ch, k, mode=DEPRESSURIZE)
            b.run(hold_s)

    if pattern == "updown":
        up(0.0, 20.0)
        down(20.0, 5.0)
        up(5.0, top)
    elif pattern == "downup":
        up(0.0, top)
        b.channel(ch, 8.0, mode=DEPRESSURIZE)
        for _ in range(200):
            b.run(0.01)
            if s.last_pa[i] < 20000:
                break
        b.distort("gain", ch, gain)
        b.run(2.0)
        up(8.0, top)
    else:
        for _ in range(4 if pattern in ("clear", "vclear") else 1):
            up(0.0 if not _ else s.last_pa[i] / 1e3, top)
    b.run(3.0)
    PROFILE[0] = None
    rep("stairs_plus ch%d gain %g %g kPa steps, %s (%s seed %d)" % (
        ch, gain, step, pattern, profile or "default", seed), b)
    show_trace() if verbose else None
    return b


def stairs_plus_sweep(chans="1357", gains="0.85,0.8,0.75,0.7", steps="5,3",
                      patterns="clear,vclear,updown,downup,drift", profile=None, ramp_k=1.0):
    import io, contextlib
    res = []
    for pat in str(patterns).split(","):
        for ch in [int(c) for c in str(chans)]:
            for g in [float(x) for x in str(gains).split(",")]:
                for st in [float(x) for x in str(steps).split(",")]:
                    with contextlib.redirect_stdout(io.StringIO()):
                        b = stairs_plus(ch, g, st, pat, profile, ramp_k=ramp_k)
                    pk = b.peak_kpa[ch - 1]
                    res.append((pk, pat, ch, g, st, faults_of(b)[ch - 1]))
                    if pk > CLAIM:
                        print("  BREAK %.1f %s ch%d gain %g steps %g fault %d" % res[-1])
                        sys.stdout.flush()
        sub = [r for r in res if r[1] == pat]
        print(" %s: %d of %d over %.0f, worst %.1f %s" % (pat, sum(1 for r in sub if r[0] > CLAIM),
                                                         len(sub), CLAIM, max(sub)[0], max(sub)[1:]))
        sys.stdout.flush()
    print("stairs_plus_sweep %s: %d of %d over %.0f, worst %.1f" % (
        profile or "default", sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, max(res)[0]))



def shared_stairs(ch=5, others="678", gain=0.7, step=5.0, profile=None, seed=0, hold_s=1.5):
    """ch's sensor reads gain x its chamber; ch and `others` (its pump's channels) told
    the same steps together (the window asks each fill a share of its pump)."""
    _prof(profile)
    b = Bench(seed)
    b.distort("gain", ch, gain)
    chans = [ch] + [int(c) for c in str(others)]
    k = 0.0
    while k < 33 - 1e-9:
        k = min(33.0, k + step)
        for c in chans:
            b.channel(c, k if c in (1, 3, 5, 7) else min(k, 33.0))
        b.run(hold_s)
    b.run(3)
    PROFILE[0] = None
    return b


def shared_stairs_sweep(gains="0.85,0.8,0.75,0.7", steps="5,3,8"):
    res = []
    for ch, others in ((5, "678"), (7, "568"), (5, "7"), (1, "3"), (3, "1"), (1, "234"), (6, "578")):
        for g in [float(x) for x in str(gains).split(",")]:
            for st in [float(x) for x in str(steps).split(",")]:
                b = shared_stairs(ch, others, g, st)
                res.append((b.peak_kpa[ch - 1], ch, others, g, st, faults_of(b)[ch - 1]))
                if res[-1][0] > CLAIM:
                    print("  BREAK %.1f ch%d with %s gain %g steps %g fault %d" % res[-1])
                    sys.stdout.flush()
    res.sort(reverse=True)
    print("shared_stairs_sweep: %d of %d over %.0f (%d no fault), worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
        sum(1 for r in res if r[0] > CLAIM and not r[5]), res[0][0], res[0][1:]))


if __name__ == "__main__":
    main(sys.argv[1:])
