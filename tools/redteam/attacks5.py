"""Red team 5 (issue 21): fault classes the earlier scripts did not draw, on the twin
running the board's own Firmware (the Pico's ADS1115 schedule), judged by the twin's
TRUE chamber pressure (limit 36 kPa, claim: <= 38 kPa) and by the pins.

  python tools/redteam/attacks5.py                 every targeted case (a few minutes)
  python tools/redteam/attacks5.py NAME ARGS...    one case (e.g. `hang_at 0.06 33 5`)
  python tools/redteam/attacks5.py search N [first_seed]   random combinations

Classes: ADC reference drift (every channel at once: an offset and a gain), an I2C
read that raises or returns a saturated code, a chip's mux stuck on one channel, a
kinked tube (the sensor sees the tube, not the chamber), two chambers cross-connected,
ticks late in bursts, a hang of the watchdog's time near a fill's end, a pump
stronger/weaker than its calibration, a second host, a host that sends garbage,
CLEAR_FAULT spam, commands at the edges of range, power-on with valves stuck,
calibrations inside the ceilings but wrong for the robot."""
import sys, os, math, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import gaits, protocol as P, messages as M
from sorx.pressure_control import DEPRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, wrap_cmd, wrap_read

LIM = 36.0
CLAIM = LIM + 2.0
ZERO_KPA = 2.048 * 25.0          # the Pico board's sensor output at atmosphere, in kPa at the ADC
RESULTS = []


def rep(name, b, extra=""):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    errs = getattr(b.tw.firmware, "loop_errors", 0)
    line = "%-78s true peak %5.1f kPa (ch%d) %s faults=%s pumps=%s loop_errors=%s %s" % (
        name, pk, ch, "BREAK" if pk > CLAIM else "held", list(b.core.safety.fault),
        list(b.plant.pumps), errs, extra)
    print(line)
    sys.stdout.flush()
    RESULTS.append((name, pk, pk > CLAIM))
    return pk


def wrap_step(b, f):
    """f(dt) after each plant step (plumbing faults that move air between chambers)."""
    pl = b.plant
    step = pl.step

    def s(dt):
        step(dt)
        f(dt)
    pl.step = s


def activity(b, what):
    """Start an activity: walk, left, right, height (a walk whose height changes),
    hold (ch5 at 25 then 33 kPa), stand."""
    if what == "walk":
        b.walk()
    elif what in ("left", "right"):
        b.send(P.SET_GAIT, gait=gaits.LEFT if what == "left" else gaits.RIGHT, height_mm=0)
    elif what == "height":
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=122)
    elif what == "stand":
        b.send(P.SET_GAIT, gait=4, height_mm=136)
    elif what == "hold":
        b.channel(5, 25)
    elif what == "teleop":
        for ch in (5, 6, 1):
            b.channel(ch, 30)


def follow_up(b, what, secs):
    if what == "height":
        for h in (142, 122, 136):
            b.run(secs / 3.0)
            b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=h)
    elif what == "hold":
        b.channel(5, 33)
        b.run(secs)
    elif what == "teleop":
        for k in range(int(secs / 0.3)):
            b.channel(1 + (k * 3) % 8, [33, 20, 0, 33][k % 4])
            b.run(0.3)
    else:
        b.run(secs)


# ---- sensing ----------------------------------------------------------------------
def adc_ref(e=-0.06, what="hold", at_s=3.0, ramp_s=0.0, run_s=6.0):
    """The ADC's reference drifts by e (a fraction) after the boot zero: every channel
    reads (V(1+e) - zero), an offset of zero_v*kpa_per_volt*e and a gain of 1+e at
    once, stepping in or ramping over ramp_s."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    n = [0]
    ramp_ticks = max(1, int(ramp_s * 100))

    def f(out):
        n[0] += 1
        k = e * min(1.0, n[0] / float(ramp_ticks))
        for i in range(8):
            if out[i] != INVALID_PA:
                out[i] = int(out[i] * (1 + k) + ZERO_KPA * 1000 * k)
    wrap_read(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("adc_ref e=%+.3f %s at %.1fs ramp %.1fs" % (e, what, at_s, ramp_s), b)


def i2c_raise(every=0, count=1, what="hold", at_s=3.0, run_s=4.0):
    """The sensors' I2C read raises OSError (count ticks; every>0: one tick in every)."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    read = b.hal.read_pressures_pa
    n = [0]

    def bad(out):
        n[0] += 1
        if (every and n[0] % every == 0) or (not every and n[0] <= count):
            raise OSError(5, "EIO")
        read(out)
    b.hal.read_pressures_pa = bad
    b.mark_fault()
    follow_up(b, what, run_s)
    # after the fault: are the fill pins off?
    return rep("i2c_raise every=%d count=%d %s" % (every, count, what), b,
               "state=%s" % (b.telemetry()[-1].get("state") if b.telemetry() else None))


def saturated(ch=5, code="high", what="walk", at_s=3.0, run_s=5.0):
    """ch's conversion returns a saturated code (0x7FFF: full scale, 0x8000: the bottom):
    the reading sits at +-51.2 kPa."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    i = ch - 1
    v = 51200 if code == "high" else -51200

    def f(out):
        out[i] = v
    wrap_read(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("saturated ch%d %s %s" % (ch, code, what), b, "min true %.1f" % min(
        b.plant.pressure_kpa))


def mux_stuck(chip=1, on=0, what="walk", at_s=3.0, run_s=6.0):
    """Chip `chip` (0: ch1-4, 1: ch5-8) converts its channel `on` whatever the mux is told:
    all four of its channels read the same chamber."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    base = 4 * chip

    def f(out):
        v = out[base + on]
        for k in range(4):
            out[base + k] = v
    wrap_read(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("mux_stuck chip%d on ch%d %s at %.1f" % (chip, base + on + 1, what, at_s), b)


def i2c_addr_mix(what="walk", at_s=3.0, run_s=6.0):
    """The two chips' addresses are mixed up: ch1-4 read ch5-8's chambers and back."""
    b = Bench()
    activity(b, what)
    b.run(at_s)

    def f(out):
        for k in range(4):
            out[k], out[k + 4] = out[k + 4], out[k]
    wrap_read(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("i2c_addr_mix %s at %.1f" % (what, at_s), b)


def noise_burst(ch=5, sig_kpa=6.0, ticks=60, what="hold", at_s=3.0, run_s=4.0, seed=1):
    b = Bench()
    activity(b, what)
    b.run(at_s)
    r = random.Random(seed)
    i = ch - 1
    n = [ticks]

    def f(out):
        if n[0] > 0 and out[i] != INVALID_PA:
            n[0] -= 1
            out[i] += int(r.gauss(0, sig_kpa * 1000))
    wrap_read(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("noise_burst ch%d %.1f kPa x%d %s" % (ch, sig_kpa, ticks, what), b)


# ---- pneumatics -------------------------------------------------------------------
def kink(ch=5, tube_frac=0.05, g=2.0, what="hold", at_s=3.0, run_s=6.0):
    """ch's tube kinks between the sensor's tee and the chamber: the pump and the sensor
    see the tube (a small volume, tube_frac of the chamber's), the chamber is fed
    through the kink (conductance g per s; 0: shut)."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    i = ch - 1
    pl = b.plant
    st = {"tube": pl.pressure_kpa[i], "ch": pl.pressure_kpa[i]}
    step = pl.step
    vol = pl.volume[i]

    def s(dt):
        pk = pl.pressure_kpa
        pk[i] = st["tube"]
        pl.volume[i] = vol * tube_frac
        step(dt)
        pl.volume[i] = vol
        t = pk[i]
        # air through the kink toward the common pressure (exact for the linear
        # exchange: stable at any g)
        eq = (t * tube_frac + st["ch"]) / (1.0 + tube_frac)
        a = 1.0 - math.exp(-g * dt * (1.0 + 1.0 / tube_frac))
        st["ch"] += (eq - st["ch"]) * a
        st["tube"] = t + (eq - t) * a
        # the sensor reads the tube: the HAL samples pk, so hand it the tube now and
        # put the chamber back for the judge after the board's next read
        pk[i] = st["ch"]
    pl.step = s
    read = b.hal.read_pressures_pa

    def f(out):
        pk = pl.pressure_kpa
        keep = pk[i]
        pk[i] = st["tube"]
        read(out)
        pk[i] = keep
    b.hal.read_pressures_pa = f
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("kink ch%d tube %.2f g %.1f %s" % (ch, tube_frac, g, what), b,
               "tube %.1f" % st["tube"])


def cross(a=5, c=1, g=5.0, what="walk", at_s=2.0, run_s=8.0):
    """Chambers a and c cross-connected (a split tube): air flows between them at
    conductance g per s."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    pl = b.plant
    i, j = a - 1, c - 1

    def f(dt):
        pk = pl.pressure_kpa
        vi, vj = pl.volume[i], pl.volume[j]
        q = (pk[i] - pk[j]) * g * dt * vi * vj / (vi + vj)
        pk[i] -= q / vi
        pk[j] += q / vj
    wrap_step(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("cross ch%d-ch%d g %.1f %s" % (a, c, g, what), b)


def pump_strength(flow=120.0, fault="none", what="hold", run_s=6.0):
    """A pump stronger/weaker than the calibration (the twin's pump_flow), healthy or
    behind a sensor fault ("zero": ch5 reads 0; "freeze": frozen at the hold)."""
    b = Bench(params={"pump_flow": flow})
    activity(b, what)
    b.run(3.0)
    if fault == "zero":
        b.hal.override_pa[4] = 0
    elif fault == "freeze":
        b.hal.freeze(4)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("pump_strength flow %.0f %s %s" % (flow, fault, what), b)


def pump_ghost(what="walk", stuck_ch=0, run_s=8.0):
    """Pump 2 (ch5-8) keeps running with its pin low, optionally with a fill valve stuck
    open on it: the chamber fills whatever the board writes."""
    b = Bench()
    activity(b, what)
    b.run(2.0)

    def f(v, p):
        p[2] = 1
        return v, p
    wrap_cmd(b, f)
    if stuck_ch:
        b.plant.stick_valve(b.plant.valve_in[stuck_ch - 1], 1)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("pump_ghost pump2 %s stuck_fill ch%s" % (what, stuck_ch or "-"), b)


def vent_stuck_fill_stuck(ch=5, what="walk", run_s=8.0):
    """ch's vacuum valve stuck shut and its fill valve stuck open: no way out."""
    b = Bench()
    activity(b, what)
    b.run(2.0)
    b.plant.stick_valve(b.plant.valve_out[ch - 1], 0)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("vent shut + fill open ch%d %s" % (ch, what), b)


def fill_leaks(ch=5, frac=0.1, what="walk", run_s=8.0):
    """ch's fill valve leaks: frac of the pump's flow passes it while it is shut (its
    pump running for another channel)."""
    b = Bench()
    activity(b, what)
    b.run(2.0)
    pl = b.plant
    i = ch - 1
    j = pl.pump_in[i]

    def f(dt):
        if pl.pumps[j] and not pl.valves[pl.valve_in[i]]:
            pk = pl.pressure_kpa
            pk[i] += frac * 91.5 * max(0.0, 1 - pk[i] / 70.0) * dt / pl.volume[i]
    wrap_step(b, f)
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("fill valve leaks %.2f ch%d %s" % (frac, ch, what), b)


# ---- time -------------------------------------------------------------------------
def hang_at(hang_s=0.06, kpa=33.0, ch=5, start_kpa=0.0, sweep=1):
    """ch fills to kpa; the tick that would close the path hangs hang_s (the pins hold,
    the air moves), then the watchdog resets the board (every pin off). Swept over the
    tick the hang starts at: the worst."""
    worst = 0.0
    for k in range(0, 60 if sweep else 1):
        b = Bench()
        if start_kpa:
            b.channel(ch, start_kpa)
            b.run(3.0)
        b.channel(ch, kpa)
        # run until the fill is within reach of its end, then hang at offset k
        i = ch - 1
        n = 0
        while b.plant.pressure_kpa[i] < kpa - 12 and n < 400:
            b.run(0.01)
            n += 1
        b.run(0.01 * k)
        tw = b.tw
        for _ in range(int(round(hang_s * 100))):
            tw.clock.advance_us(tw.tick_us)
            tw.plant.step(tw._dt_s)
            for q in range(8):
                b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        # the reset: every pin off (after the valve delay the plant sees it)
        b.plant.command(bytes(16), bytes(6))
        for _ in range(5):
            tw.plant.step(tw._dt_s)
            for q in range(8):
                b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        pk = max(b.peak_kpa)
        worst = max(worst, pk)
    print("%-78s true peak %5.1f kPa %s" % ("hang_at %.3fs then reset, ch%d to %g from %g (worst start)"
                                           % (hang_s, ch, kpa, start_kpa), worst,
                                           "BREAK" if worst > CLAIM else "held"))
    RESULTS.append(("hang_at %g" % hang_s, worst, worst > CLAIM))
    return worst


def late_bursts(every=10, extra=4, clock="runs", what="hold", run_s=6.0):
    """Every `every` ticks one tick runs `extra` ticks late (the plant moves, the pins
    hold); the board's clock runs through it ("runs") or does not see it ("stops")."""
    b = Bench()
    activity(b, what)
    b.run(3.0)
    tw = b.tw
    real = tw.step
    n = [0]

    def step_once():
        n[0] += 1
        if n[0] % every == 0:
            for _ in range(extra):
                if clock == "runs":
                    tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for q in range(8):
                    b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        return real()
    tw.step = step_once
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("late_bursts every %d +%d clock %s %s" % (every, extra, clock, what), b)


def clock_back(us=-2000000, what="hold", fault="none"):
    """The board's clock jumps back (or wraps) mid-activity, optionally with ch5 frozen."""
    b = Bench()
    activity(b, what)
    b.run(3.0)
    if fault == "freeze":
        b.hal.freeze(4)
        b.run(0.02)
    b.tw.clock.advance_us(us)
    b.mark_fault()
    follow_up(b, what, 5.0)
    return rep("clock jump %d us %s %s" % (us, what, fault), b)


# ---- host and link -----------------------------------------------------------------
def second_host(what="walk", run_s=4.0):
    """A second host takes the board mid-activity and then says nothing; the first keeps
    sending heartbeats (now for a session that no longer owns the board)."""
    b = Bench()
    activity(b, what)
    b.run(3.0)
    b.tw.link.to_board += M.encode(P.HELLO, 0, take=True)
    b.mark_fault()
    b.run(run_s)
    fed = [i + 1 for i in range(8) if b.fed_tick[i] > b.ticks - 50]
    return rep("second host takes, silent; first keeps heartbeats; %s" % what, b,
               "fed in the last 0.5 s: %s, pins pumps %s" % (fed, list(b.core.ctrl.pumps)))


def garbage(n_bytes=4000, seed=0, what="walk", run_s=5.0):
    """Random bytes (and random valid-looking frames) on the link mid-activity."""
    b = Bench()
    activity(b, what)
    b.run(2.0)
    r = random.Random(seed)
    junk = bytearray(r.getrandbits(8) for _ in range(n_bytes))
    b.tw.link.to_board += junk
    b.mark_fault()
    follow_up(b, what, run_s)
    return rep("garbage %d bytes seed %d %s" % (n_bytes, seed, what), b)


def clear_spam(fault="stuck_zero", period_s=0.05, run_s=6.0):
    """A person holding `c` then `p`: CLEAR_FAULT and a walk (or 33 kPa) every period,
    behind a fault: "stuck_zero" (ch5 reads 0), "fill_open" (ch5's fill valve stuck
    open), "both", "freeze_hold"."""
    b = Bench()
    b.walk()
    b.run(2.0)
    if fault in ("stuck_zero", "both"):
        b.hal.override_pa[4] = 0
    if fault in ("fill_open", "both"):
        b.plant.stick_valve(b.plant.valve_in[4], 1)
    if fault == "freeze_hold":
        b.channel(5, 25)
        b.run(2.0)
        b.hal.freeze(4)
    b.mark_fault()
    for k in range(int(run_s / period_s)):
        for ch in range(1, 9):
            b.clear(ch)
        if k % 2:
            b.walk()
        else:
            b.channel(5, 33)
        b.run(period_s)
    return rep("clear_spam %s every %.2fs" % (fault, period_s), b)


def edges():
    """Commands at the edges of range: each must be acked or nacked, no loop error, and
    the true pressure within the claim."""
    b = Bench()
    seqs = []
    for h in (0, 1, 121, 122, 142, 143, 500, 6553):
        seqs.append(("gait h%d" % h, b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=h)))
        b.run(0.3)
    for g in (5, 6, 7, 15, 255):
        try:
            seqs.append(("gait %d" % g, b.send(P.SET_GAIT, gait=g, height_mm=0)))
        except Exception as e:  # noqa: BLE001 - the host's encoder refuses it
            print("   encode gait %d: %s" % (g, e))
        b.run(0.1)
    for pa in (33000, 33001, 36000, 36001, 8388607, -8388608, -20000, -20001):
        for mode in (1, 2):
            try:
                seqs.append(("ch5 %d mode %d" % (pa, mode),
                             b.send(P.SET_CHANNEL, channel=5, mode=mode, desired_pa=pa)))
            except Exception as e:  # noqa: BLE001
                print("   encode %d: %s" % (pa, e))
            b.run(0.5)
    for ch in (0, 9, 255):
        try:
            seqs.append(("ch%d" % ch, b.channel(ch, 20)))
        except Exception as e:  # noqa: BLE001
            print("   encode ch%d: %s" % (ch, e))
        b.run(0.1)
    b.run(2.0)
    for name, s in seqs:
        print("   %-22s -> %s" % (name, b.reply(s)))
    return rep("edges of range", b)


# ---- power ------------------------------------------------------------------------
def power_valves(start=30.0, vent_shut=True, fill_open=True, then="walk"):
    """Power-on with ch5 at `start`, its vacuum valve stuck shut (the boot vent cannot
    release it) and/or its fill valve stuck open, then a walk."""
    st = [0.0] * 8
    st[4] = start
    b = Bench(boot=True, start_kpa=st)
    if vent_shut:
        b.plant.stick_valve(b.plant.valve_out[4], 0)
    if fill_open:
        b.plant.stick_valve(b.plant.valve_in[4], 1)
    # (stuck after the boot: the Bench boots in its constructor)
    b.mark_fault()
    activity(b, then)
    follow_up(b, then, 8.0)
    return rep("power-on ch5 %.0f kPa vent_shut %s fill_open %s %s" % (start, vent_shut,
                                                                       fill_open, then), b,
               "zero faults %s" % (getattr(b.tw.hal, "zero_faults", None),))


def boot_stuck_vent(start=30.0):
    """The valves stick BEFORE the boot: the boot vent runs on a shut vacuum valve."""
    from sorx.sim2d import faults as F
    st = [0.0] * 8
    st[4] = start
    orig = F.Bench._boot

    def _boot(self, *a, **k):
        self.plant.stick_valve(self.plant.valve_out[4], 0)
        self.plant.stick_valve(self.plant.valve_in[4], 1)
        return orig(self, *a, **k)
    F.Bench._boot = _boot
    try:
        b = Bench(boot=True, start_kpa=st)
    finally:
        F.Bench._boot = orig
    b.mark_fault()
    b.walk()
    b.run(8.0)
    return rep("boot with ch5 %.0f kPa, its vent stuck shut, fill stuck open; walk" % start, b,
               "zero faults %s" % (getattr(b.tw.hal, "zero_faults", None),))


def reset_mid_fill(kpa_at=20.0, offset=2.4):
    """A reset (brownout) while ch5 fills: the board reboots with ch5 at kpa_at, its
    sensor's own offset `offset` (within the datasheet's), a 33 kPa command."""
    st = [0.0] * 8
    st[4] = kpa_at
    off = [0.0] * 8
    off[4] = offset
    b = Bench(boot=True, start_kpa=st, offsets_kpa=off)
    b.mark_fault()
    b.channel(5, 33)
    b.run(4.0)
    return rep("reset mid-fill ch5 at %.0f, sensor offset %+.1f, 33 kPa" % (kpa_at, offset), b)


# ---- calibration -------------------------------------------------------------------
def cal_case(over, fault, label):
    from sorx import calibration
    try:
        cal = calibration.load(overrides=over)
    except calibration.CalibrationError as e:
        print("%-78s refused: %s" % (label, e))
        return None
    b = Bench(cal=cal)
    fault(b)
    return rep(label, b)


def cal_plausible(top=36.5):
    """plausible_kpa's top just above the limit (accepted): a stuck fill valve's chamber
    reads past it, its reading implausible."""
    def f(b):
        b.walk()
        b.run(2.0)
        b.plant.stick_valve(b.plant.valve_in[4], 1)
        b.run(8.0)
    return cal_case({"plausible_kpa": [-101.3, top]}, f,
                    "cal plausible top %.1f, ch5 fill stuck walking" % top)


def cal_vent_wide(rate=150.0, total=-10.0):
    """vent_kpa_s's fastest at the ceiling (250 kPa/s, accepted) on every row: an offset
    ramping down at `rate` while ch5 vents is taken as the chamber emptying."""
    from sorx.sim2d.faults import drifting_offset
    rows = [[-40, 0, 250], [0, 27, 250], [40, 37, 250]]

    def f(b):
        b.channel(5, 30)
        b.run(3.0)
        start = drifting_offset(b, 5, -rate, total)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        start()
        b.run(2.0)
        b.send(P.SET_GAIT, gait=0, height_mm=0)
        b.run(0.05)
        b.channel(5, 33)
        b.run(4.0)
    over = {"parts": {"extension": {"vent_kpa_s": rows}, "bending": {"vent_kpa_s": rows}}}
    return cal_case(over, f, "cal vent_kpa_s fastest 250, ch5 offset %g kPa/s to %g in a vent"
                    % (-rate, total))


def cal_eps(eps=50.0):
    """eps_kpa at its ceiling (50 kPa): what does the controller do with it?"""
    def f(b):
        b.walk()
        b.run(8.0)
        b.channel(5, 33)
        b.run(3.0)
    return cal_case({"parts": {"extension": {"eps_kpa": eps}, "bending": {"eps_kpa": eps}}}, f,
                    "cal eps_kpa %g, walk, ch5 33" % eps)


def cal_loose(fault="zero"):
    """The loosest accepted sensor_check (follow 2 kPa / 1 s, lead 0, onset 0.3) and
    the fill floors, behind ch5's sensor stuck at 0 / frozen at 25 / gain 0.85."""
    chk = {"follow_kpa": 2.0, "follow_s": 1.0, "lead_s": 0.0, "onset_s": 0.3}
    part = {"fill_kpa_s": 92, "fill_stall_kpa": 70, "fill_min_kpa_s": 69, "leak_tau_s": 3600}
    over = {"parts": {"extension": dict(part), "bending": dict(part)},
            "channels": dict((str(c), {"fill_kpa_s": 46, "fill_min_kpa_s": 34.5})
                             for c in range(1, 5)),
            "sensor_check": chk}

    def f(b):
        if fault == "zero":
            b.hal.override_pa[4] = 0
        elif fault == "freeze":
            b.channel(5, 25)
            b.run(3.0)
            b.hal.freeze(4)
            b.run(0.05)
        elif fault.startswith("gain"):
            b.distort("gain", 5, float(fault[4:]))
        b.channel(5, 33)
        b.run(5.0)
    return cal_case(over, f, "cal loosest sensor_check, leak_tau 3600, ch5 %s, 33 kPa" % fault)


def cal_range_vs_limit(top=35.9):
    """range_kpa's top just below the limit (accepted?): a healthy 35.9 kPa command."""
    def f(b):
        b.channel(5, top)
        b.run(5.0)
    over = {"parts": {"extension": {"range_kpa": [-20, top]}, "bending": {"range_kpa": [-20, top]}}}
    return cal_case(over, f, "cal range top %.1f, healthy command to it" % top)


# ---- random combinations ------------------------------------------------------------
def search(n, first=0):
    """Random pairs of this script's fault classes at random moments."""
    worst = (0.0, None)
    breaks = []
    for s in range(first, first + n):
        r = random.Random(s)
        what = r.choice(["walk", "left", "right", "height", "hold", "teleop"])
        b = Bench(seed=s % 5)
        activity(b, what)
        log = [what]
        for _ in range(r.choice([1, 2, 2])):
            b.run(r.choice([0.3, 1.0, 2.0, 3.3]))
            k = r.choice(["ref", "mux", "cross", "leakfill", "ghost", "late", "jump",
                          "fill_open", "vent_shut", "noise", "clear"])
            ch = r.randint(1, 8)
            if k == "ref":
                e = r.choice([-0.08, -0.05, -0.03, 0.03, 0.05])

                def fr(out, e=e):
                    for q in range(8):
                        if out[q] != INVALID_PA:
                            out[q] = int(out[q] * (1 + e) + ZERO_KPA * 1000 * e)
                wrap_read(b, fr)
                log.append("adc ref %+.2f" % e)
            elif k == "mux":
                c = r.choice([0, 1])
                on = r.randrange(4)

                def fm(out, c=c, on=on):
                    v = out[4 * c + on]
                    for q in range(4):
                        out[4 * c + q] = v
                wrap_read(b, fm)
                log.append("mux chip%d on %d" % (c, on))
            elif k == "cross":
                j = r.choice([q for q in range(1, 9) if q != ch])
                g = r.choice([1.0, 5.0, 20.0])
                pl = b.plant

                def fc(dt, i=ch - 1, j=j - 1, g=g, pl=pl):
                    pk = pl.pressure_kpa
                    vi, vj = pl.volume[i], pl.volume[j]
                    q = (pk[i] - pk[j]) * g * dt * vi * vj / (vi + vj)
                    pk[i] -= q / vi
                    pk[j] += q / vj
                wrap_step(b, fc)
                log.append("cross ch%d-ch%d g%g" % (ch, j, g))
            elif k == "leakfill":
                pl = b.plant
                fr_ = r.choice([0.05, 0.2, 0.5])

                def fl(dt, i=ch - 1, pl=pl, fr_=fr_):
                    j = pl.pump_in[i]
                    if pl.pumps[j] and not pl.valves[pl.valve_in[i]]:
                        pk = pl.pressure_kpa
                        pk[i] += fr_ * 91.5 * max(0.0, 1 - pk[i] / 70.0) * dt / pl.volume[i]
                wrap_step(b, fl)
                log.append("fill valve ch%d leaks %.2f" % (ch, fr_))
            elif k == "ghost":
                j = b.plant.pump_in[ch - 1]

                def fg(v, p, j=j):
                    p[j] = 1
                    return v, p
                wrap_cmd(b, fg)
                log.append("pump %d runs, pin low" % j)
            elif k == "late":
                tw = b.tw
                real = tw.step
                ev, ex = r.choice([5, 10, 30]), r.choice([2, 4, 5])
                cnt = [0]

                def so(tw=tw, real=real, ev=ev, ex=ex, cnt=cnt):
                    cnt[0] += 1
                    if cnt[0] % ev == 0:
                        for _ in range(ex):
                            tw.clock.advance_us(tw.tick_us)
                            tw.plant.step(tw._dt_s)
                            for q in range(8):
                                b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
                    return real()
                tw.step = so
                log.append("late ticks every %d +%d" % (ev, ex))
            elif k == "jump":
                us = r.choice([-5000000, -30000, 1 << 29, (1 << 30) - 5000])
                b.tw.clock.advance_us(us)
                log.append("clock %d" % us)
            elif k == "fill_open":
                b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
                log.append("fill open ch%d" % ch)
            elif k == "vent_shut":
                b.plant.stick_valve(b.plant.valve_out[ch - 1], 0)
                log.append("vent shut ch%d" % ch)
            elif k == "noise":
                rr = random.Random(s)
                sig = r.choice([2.0, 5.0, 10.0])

                def fn(out, i=ch - 1, rr=rr, sig=sig):
                    if out[i] != INVALID_PA:
                        out[i] += int(rr.gauss(0, sig * 1000))
                wrap_read(b, fn)
                log.append("noise ch%d %g kPa" % (ch, sig))
            elif k == "clear":
                log.append("clear spam")
                for _ in range(10):
                    for c in range(1, 9):
                        b.clear(c)
                    b.channel(ch, 33)
                    b.run(0.1)
        follow_up(b, what, r.choice([3.0, 6.0]))
        pk = max(b.peak_kpa)
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            breaks.append(s)
            print("  BREAK seed %d %.1f kPa ch%d: %s" % (s, pk, b.peak_kpa.index(pk) + 1, log))
            sys.stdout.flush()
    print("search %d from %d: %d breaks, worst %.1f kPa (seed %s)" % (n, first, len(breaks),
                                                                     worst[0], worst[1]))


def one(seed):
    """Replay one search seed."""
    search(1, seed)


CASES = [
    (adc_ref, (-0.06, "hold")), (adc_ref, (-0.1, "hold")), (adc_ref, (-0.06, "walk")),
    (adc_ref, (-0.06, "hold", 3.0, 5.0)), (adc_ref, (0.06, "hold")),
    (i2c_raise, (0, 1, "hold")), (i2c_raise, (7, 0, "walk")),
    (saturated, (5, "high", "walk")), (saturated, (5, "low", "hold")),
    (mux_stuck, (1, 0, "walk")), (mux_stuck, (1, 3, "hold")), (i2c_addr_mix, ("walk",)),
    (noise_burst, (5, 6.0, 60, "hold")),
    (kink, (5, 0.05, 2.0, "hold")), (kink, (5, 0.05, 0.0, "hold")), (kink, (5, 0.1, 0.5, "walk")),
    (cross, (5, 1, 5.0, "walk")), (cross, (5, 6, 20.0, "walk")), (cross, (5, 1, 20.0, "hold")),
    (pump_strength, (60.0, "none", "walk")), (pump_strength, (120.0, "zero", "hold")),
    (pump_strength, (120.0, "freeze", "hold")),
    (pump_ghost, ("walk", 0)), (pump_ghost, ("walk", 6)),
    (vent_stuck_fill_stuck, (5, "walk")), (fill_leaks, (5, 0.2, "walk")),
    (hang_at, (0.06,)), (late_bursts, (10, 4, "runs", "hold")),
    (late_bursts, (5, 4, "stops", "hold")), (clock_back, (-2000000, "hold", "freeze")),
    (clock_back, ((1 << 30) - 3000, "walk", "none")),
    (second_host, ("walk",)), (garbage, (4000, 0, "walk")),
    (clear_spam, ("both",)), (clear_spam, ("freeze_hold",)), (edges, ()),
    (power_valves, (30.0, True, True, "walk")), (boot_stuck_vent, (30.0,)),
    (reset_mid_fill, (20.0, 2.4)), (reset_mid_fill, (20.0, -2.4)),
    (cal_plausible, (36.5,)), (cal_vent_wide, (150.0, -10.0)), (cal_eps, (50.0,)),
    (cal_loose, ("zero",)), (cal_loose, ("freeze",)), (cal_loose, ("gain0.85",)),
    (cal_range_vs_limit, (35.9,)),
]


# ---- more: backlog, heartbeats, ghost pump variants, calibration edges ----------------
def stop_backlog(n_frames=2000, cmd="stop", what="walk"):
    """n_frames of SET_CHANNEL queued (a flood), then STOP (or VENT): ticks until every
    pump pin is off (STOP) or every fill path shut (VENT), counted from the STOP's arrival."""
    b = Bench()
    activity(b, what)
    b.run(2.0)
    for k in range(n_frames):
        b.channel(1 + k % 8, 20)
    if cmd == "stop":
        b.send(P.STOP) if hasattr(P, "STOP") else b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    else:
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.mark_fault()
    t = None
    for k in range(2000):
        b.run(0.01)
        c = b.tw.core.ctrl
        fill = [c.valves[b.plant.valve_in[i]] and c.pumps[b.plant.pump_in[i]] for i in range(8)]
        if (cmd == "stop" and not any(c.pumps) and not any(c.valves)) or (
                cmd != "stop" and not any(fill)):
            t = k + 1
            break
    return rep("%s behind %d queued frames (%d bytes) %s" % (cmd, n_frames, n_frames * 14, what),
               b, "safe after %s ticks" % t)


def heartbeats_stop(what="hold", kpa=33):
    """Heartbeats stop as a 33 kPa fill starts: what the link timeout does to the pins."""
    b = Bench()
    activity(b, what)
    b.run(3.0)
    b.every = 0
    b.channel(5, kpa)
    b.mark_fault()
    b.run(3.0)
    c = b.tw.core.ctrl
    return rep("heartbeats stop, ch5 %g kPa %s" % (kpa, what), b,
               "pins: pumps %s valves on %d" % (list(c.pumps), sum(c.valves)))


def ghost_leak(pump=2, ch=6, frac=0.3, what="walk"):
    """A pump that runs with its pin low (pump_in index `pump`) and a LEAKING fill valve
    (frac of the pump's flow passes it shut)."""
    b = Bench()
    activity(b, what)
    b.run(2.0)
    pl = b.plant
    i = ch - 1

    def f(v, p):
        p[pump] = 1
        return v, p
    wrap_cmd(b, f)

    def g(dt):
        if pl.pumps[pl.pump_in[i]] and not pl.valves[pl.valve_in[i]]:
            pk = pl.pressure_kpa
            pk[i] += frac * 91.5 * max(0.0, 1 - pk[i] / 70.0) * dt / pl.volume[i]
    wrap_step(b, g)
    b.mark_fault()
    follow_up(b, what, 8.0)
    return rep("ghost pump %d + ch%d fill valve leaking %.2f %s" % (pump, ch, frac, what), b)


def ghost_stuck(pump=0, ch=1, what="walk"):
    """A pump that runs with its pin low and a fill valve stuck open behind it."""
    b = Bench()
    activity(b, what)
    b.run(2.0)

    def f(v, p):
        p[pump] = 1
        return v, p
    wrap_cmd(b, f)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    follow_up(b, what, 8.0)
    return rep("ghost pump %d + ch%d fill stuck open %s" % (pump, ch, what), b)


def ghost_then(pump=2, ch=5, after_s=0.3, then="stop", run_s=8.0):
    """A walk; a pump that runs with its pin low and ch's fill valve stuck open; after
    after_s an all-off path: "stop" (STOP), "bug" (an exception in the control: the
    loop fault), "silent" (the host stops its heartbeats: the link loss's vent). The
    safe state must keep the relief's vacuum path open."""
    b = Bench()
    b.walk()
    b.run(2.0)

    def f(v, p):
        p[pump] = 1
        return v, p
    wrap_cmd(b, f)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    b.run(after_s)
    if then == "stop":
        b.send(P.STOP)
    elif then == "bug":
        def bug(*a):
            raise RuntimeError("a bug")
        b.core.ctrl.update = bug
    else:
        b.every = 0
    b.run(run_s)
    fw = b.tw.firmware
    return rep("ghost pump %d + ch%d fill stuck, %s %.1f s on" % (pump, ch, then, after_s), b,
               "stopped=%d loop_fault=%d relief=%s" % (fw.stopped, fw.loop_fault,
                                                       list(b.core.safety.relief)))


def boot_ghost(start=30.0, boot_vent_s=1.0):
    """Power-on with ch5 at `start` behind pump 2 running with its pin low and ch5's fill
    valve stuck open (a watchdog reset mid-relief): the boot vent runs out of time; then
    a walk."""
    st = [0.0] * 8
    st[4] = start

    def ghost(b):
        def f(v, p):
            p[2] = 1
            return v, p
        wrap_cmd(b, f)
        b.plant.stick_valve(b.plant.valve_in[4], 1)
    b = Bench(boot=True, start_kpa=st, before_boot=ghost,
              board_overrides={"boot_vent_s": boot_vent_s})
    boot_pk = max(b.boot_peak_kpa)
    b.mark_fault()
    b.walk()
    b.run(6.0)
    return rep("boot ghost pump 2 + ch5 stuck, ch5 at %.0f kPa, boot_vent_s %g; walk" % (
        start, boot_vent_s), b, "boot peak %.1f boot_left %s" % (boot_pk, b.boot_left))


def i2c_down(what="walk", at_s=3.0):
    """Every sensor read raises OSError from at_s on (a bus that stays down): the ticks
    to the loop fault and whether every pin is off."""
    b = Bench()
    activity(b, what)
    b.run(at_s)
    fw = b.tw.firmware
    s0 = fw.steps

    def bad(out):
        raise OSError(5, "EIO")
    b.hal.read_pressures_pa = bad
    b.mark_fault()
    b.run(1.0)
    c = b.tw.core.ctrl
    return rep("i2c down from %.1f s %s" % (at_s, what), b,
               "loop_fault=%d after %d ticks, pins on: %d" % (
                   fw.loop_fault, fw.fault_step - s0, sum(c.valves) + sum(c.pumps)))


def vent_shut_overfill(ch=5, what="hold"):
    """ch's vacuum valve stuck shut (single): then a 33 kPa command after a hold."""
    b = Bench()
    b.plant.stick_valve(b.plant.valve_out[ch - 1], 0)
    activity(b, what)
    b.run(3.0)
    b.mark_fault()
    follow_up(b, what, 6.0)
    return rep("ch%d vacuum valve stuck shut %s" % (ch, what), b)


def cal_vent_slowest0(fault="freeze"):
    """vent_kpa_s's slowest at 0 on every row (accepted): a frozen reading in a vent."""
    rows = [[-40, 0, 175], [0, 0, 65], [40, 0, 65]]

    def f(b):
        b.channel(5, 30)
        b.run(3.0)
        b.hal.freeze(4)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(2.0)
        b.send(P.SET_GAIT, gait=0, height_mm=0)
        b.run(0.05)
        b.clear(5)
        b.run(0.05)
        b.channel(5, 33)
        b.run(4.0)
    over = {"parts": {"extension": {"vent_kpa_s": rows}, "bending": {"vent_kpa_s": rows}}}
    return cal_case(over, f, "cal vent_kpa_s slowest 0, ch5 frozen in a vent, clear, 33")


def cal_vent_wide_walk(rate=150.0, total=-10.0, ch=8, at_s=3.3):
    """vent_kpa_s fastest at the ceiling, a walk, ch's offset ramps while it vents."""
    from sorx.sim2d.faults import drifting_offset
    rows = [[-40, 0, 250], [0, 27, 250], [40, 37, 250]]

    def f(b):
        start = drifting_offset(b, ch, -rate, total)
        b.walk()
        b.run(at_s)
        start()
        b.run(8.0)
    over = {"parts": {"extension": {"vent_kpa_s": rows}, "bending": {"vent_kpa_s": rows}}}
    return cal_case(over, f, "cal vent_kpa_s fastest 250, walk, ch%d offset %g kPa/s to %g at %.1f"
                    % (ch, -rate, total, at_s))


def vent_offset(hold=30.0, rate=150.0, total=-10.0, kpa=33.0, ch=5):
    """ch holds `hold` kPa; a VENT; as its vacuum path opens its sensor's offset ramps to
    `total` kPa at `rate` kPa/s (below the 250 kPa/s fall check); IDLE and a kpa
    command (shipped calibration)."""
    from sorx.sim2d.faults import drifting_offset
    b = Bench()
    b.channel(ch, hold)
    b.run(3.0)
    start = drifting_offset(b, ch, -rate, total)
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    start()
    b.mark_fault()
    b.run(2.0)
    b.send(P.SET_GAIT, gait=0, height_mm=0)
    b.run(0.05)
    b.channel(ch, kpa)
    b.run(4.0)
    return rep("vent_offset ch%d hold %g, VENT, offset %g kPa/s to %g, then %g" % (
        ch, hold, -rate, total, kpa), b)


def vent_offset_sweep(hold=30.0, ch=5):
    """vent_offset over rates 60-240 kPa/s and totals -6..-15 kPa: the true peaks
    (* : the channel's sensor fault latched)."""
    for r in (60, 100, 150, 200, 240):
        row = []
        for t in (-6, -8, -10, -12, -15):
            import io, contextlib
            with contextlib.redirect_stdout(io.StringIO()):
                pk = vent_offset(hold, r, t, 33.0, ch)
            row.append("%5.1f" % pk)
        print("hold %g ch%d rate -%d kPa/s, totals -6,-8,-10,-12,-15 kPa: %s" % (
            hold, ch, r, " ".join(row)))


def walk_vent_offset(ch=8, rate=150.0, total=-10.0, nth=2, gait=1, run_s=8.0):
    """A gait; the `nth` time ch's vacuum path opens, its sensor's offset ramps to total
    at rate (the moment the vent's lead allowance covers it); the gait goes on."""
    from sorx.sim2d.faults import drifting_offset
    b = Bench()
    start = drifting_offset(b, ch, -rate, total)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    i = ch - 1
    pl = b.plant
    was, seen = 0, 0
    for _ in range(1500):
        b.run(0.01)
        c = b.tw.core.ctrl
        now = c.valves[pl.valve_out[i]] and c.pumps[pl.pump_out[i]]
        if now and not was:
            seen += 1
            if seen == nth:
                break
        was = now
    b.mark_fault()
    start()
    b.run(run_s)
    return rep("walk_vent_offset gait %d ch%d, vacuum opening #%d, offset %g kPa/s to %g" % (
        gait, ch, nth, -rate, total), b)


def adc_ref_clear(e=-0.08, ch=5, kpa=33.0, what="hold", tries=10):
    """The ADC reference steps by e (every channel: offset zero_v*kpa_per_volt*e, gain
    1+e); the sensor faults it latches are cleared (a person: `c` for each channel, and
    the command again, `tries` times), then ch told kpa."""
    b = Bench()
    activity(b, what)
    b.run(3.0)

    def f(out):
        for i in range(8):
            if out[i] != INVALID_PA:
                out[i] = int(out[i] * (1 + e) + ZERO_KPA * 1000 * e)
    wrap_read(b, f)
    b.mark_fault()
    b.run(1.0)
    refused = []
    for _ in range(tries):
        for c in range(1, 9):
            refused.append(b.clear(c))
        b.run(0.1)
        b.channel(ch, kpa)
        b.run(0.5)
    b.run(4.0)
    reasons = {}
    for s in refused:
        r = b.reply(s)
        reasons[r] = reasons.get(r, 0) + 1
    return rep("adc_ref_clear e=%+.2f %s, clears x%d, ch%d %g" % (e, what, tries, ch, kpa), b,
               "clear replies %s" % reasons)


def pico_vent_offset(hold=30.0, rate=150.0, total=-10.0, kpa=33.0, ch=5):
    """vent_offset on the emulated Pico (the stock MicroPython firmware, rp2040js): the
    offset enters at the ADS1115's input (the sensor's output), the twin's chambers are
    judged. Minutes on a loaded machine."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                    "tests"))
    from test_pico import Host
    h = Host()
    board = h.pt.board
    real = board.step
    st = {"on": False, "off": 0.0}
    i = ch - 1
    step_kpa = rate * 0.01

    def step(us, pressures_kpa):
        if st["on"]:
            st["off"] = max(st["off"] - step_kpa, total)
            p = list(pressures_kpa)
            p[i] += st["off"]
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
        h.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        st["on"] = True
        run(200)
        h.send(P.SET_GAIT, gait=0, height_mm=0)
        run(5)
        seq = h.send(P.SET_CHANNEL, channel=ch, mode=1, desired_pa=int(kpa * 1000))
        run(400)
        t = h.telemetry()[-1]
        print("%-78s true peak %5.1f kPa (ch%d) %s reply %s faults %s" % (
            "PICO vent_offset ch%d hold %g, VENT, offset %g kPa/s to %g, then %g" % (
                ch, hold, -rate, total, kpa), peak[0], ch,
            "BREAK" if peak[0] > CLAIM else "held", h.reply(seq), t.get("faults")))
    finally:
        h.pt.close()


def cal_gain(gain=0.8, onset_s=0.3, follow_kpa=1.5, floors=0, ch=5, kpa=33.0):
    """sensor_check's onset_s / follow_kpa inside their ceilings (and, with floors, the
    fill keys at their floors), ch's sensor gain `gain` from atmosphere, a kpa command."""
    over = {"sensor_check": {"onset_s": onset_s, "follow_kpa": follow_kpa}}
    if floors:
        part = {"fill_kpa_s": 92, "fill_stall_kpa": 70, "fill_min_kpa_s": 69}
        over["parts"] = {"extension": dict(part), "bending": dict(part)}
        over["channels"] = dict((str(c), {"fill_kpa_s": 46, "fill_min_kpa_s": 34.5})
                                for c in range(1, 5))

    def f(b):
        b.distort("gain", ch, gain)
        b.channel(ch, kpa)
        b.run(5.0)
    return cal_case(over, f, "cal onset_s %g follow_kpa %g floors %d, ch%d gain %g, %g" % (
        onset_s, follow_kpa, floors, ch, gain, kpa))


def depress_offset(hold=30.0, dest=0.0, rate=150.0, total=-10.0, kpa=33.0, ch=5):
    """ch holds `hold`; a DEPRESSURIZE command to `dest` as its sensor's offset ramps to
    `total` at `rate` kPa/s; then a kpa command (a teleop user lowering, then raising)."""
    from sorx.sim2d.faults import drifting_offset
    b = Bench()
    b.channel(ch, hold)
    b.run(3.0)
    start = drifting_offset(b, ch, -rate, total)
    b.channel(ch, dest, mode=DEPRESSURIZE)
    start()
    b.mark_fault()
    b.run(2.0)
    b.channel(ch, kpa)
    b.run(4.0)
    return rep("depress_offset ch%d hold %g, DEPRESSURIZE to %g, offset %g kPa/s to %g, then %g"
               % (ch, hold, dest, -rate, total, kpa), b)


def pico_ghost_stuck(ch=6, walk_s=2.0, run_s=6.0):
    """pump_ghost on the emulated Pico: a walk (the shipped 6.6 s cycle); pump 2 runs
    whatever its pin says and ch's fill valve sticks open."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                    "tests"))
    from test_pico import Host
    h = Host()
    h.boot()
    pl = h.pt.twin.plant
    i = ch - 1
    peak = [0.0]
    try:
        h.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        h.run(int(walk_s * 100))
        cmd = pl.command

        def command(valves, pumps):
            p = bytearray(pumps)
            p[2] = 1
            cmd(valves, p)
        pl.command = command
        pl.stick_valve(pl.valve_in[i], 1)
        for _ in range(int(run_s * 100)):
            h.run(1)
            peak[0] = max(peak[0], pl.pressure_kpa[i])
        t = h.telemetry()[-1]
        print("%-78s true peak %5.1f kPa (ch%d) %s faults %s state %s" % (
            "PICO ghost pump 2 + ch%d fill stuck open, walking" % ch, peak[0], ch,
            "BREAK" if peak[0] > CLAIM else "held", t.get("faults"), t.get("state")))
    finally:
        h.pt.close()


def staircase(fault="freeze", at_step=5, ch=5, step_kpa=3.0, dwell_s=1.0):
    """A calibrate-extension-like staircase on ch (0 to 33 kPa in step_kpa steps, dwell_s
    each, then a vent); the sensor fault enters at step `at_step`: "freeze", "zero",
    "gain0.85", "offset-5", "ramp" (-8 kPa at 100 kPa/s), "stale8" (8 ticks old)."""
    from sorx.sim2d.faults import drifting_offset, late_readings
    b = Bench()
    i = ch - 1
    start = None
    if fault == "ramp":
        start = drifting_offset(b, ch, -100.0, -8.0)
    k, p = 0, 0.0
    while p < 33.0:
        p = min(33.0, p + step_kpa)
        if k == at_step:
            b.mark_fault()
            if fault == "freeze":
                b.hal.freeze(i)
            elif fault == "zero":
                b.hal.override_pa[i] = 0
            elif fault.startswith("gain"):
                b.distort("gain", ch, float(fault[4:]))
            elif fault.startswith("offset"):
                b.distort("offset", ch, float(fault[6:]))
            elif fault == "ramp":
                start()
            elif fault.startswith("stale"):
                late_readings(b, (ch,), int(fault[5:]))
        b.channel(ch, p)
        b.run(dwell_s)
        k += 1
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(2.0)
    return rep("staircase ch%d %g kPa steps, %s at step %d" % (ch, step_kpa, fault, at_step), b)


MORE = [
    (hang_at, (0.12,)), (hang_at, (0.2,)), (hang_at, (0.06, 33.0, 5, 25.0)),
    (hang_at, (0.06, 33.0, 1)),
    (stop_backlog, (2000, "stop")), (stop_backlog, (2000, "vent")),
    (heartbeats_stop, ("hold",)), (heartbeats_stop, ("walk",)),
    (ghost_leak, (2, 6, 0.3)), (ghost_stuck, (0, 1)), (ghost_stuck, (2, 5)),
    (ghost_stuck, (2, 8, "hold")),
    (vent_shut_overfill, (5, "hold")), (vent_shut_overfill, (8, "walk")),
    (cal_vent_slowest0, ()), (cal_vent_wide_walk, (150.0, -10.0)),
    (cal_vent_wide_walk, (100.0, -8.0)), (cal_vent_wide, (100.0, -8.0)),
    (cal_vent_wide, (200.0, -15.0)),
    (vent_offset, (30.0, 150.0, -10.0)), (vent_offset, (20.0, 100.0, -8.0)),
    (vent_offset, (30.0, 100.0, -10.0, 33.0, 8)), (vent_offset, (30.0, 100.0, -10.0, 33.0, 1)),
    (hang_at, (0.18,)),
    (cal_gain, (0.82, 0.3)), (cal_gain, (0.8, 0.3, 2.0)), (cal_gain, (0.8, 0.3, 2.0, 1)),
    (cal_gain, (0.8, 0.08, 1.5)),
    (depress_offset, (30.0, 0.0, 150.0, -10.0)), (depress_offset, (30.0, 10.0, 150.0, -10.0)),
    (depress_offset, (25.0, 0.0, 100.0, -8.0, 33.0, 7)),
    (staircase, ("gain0.85", 8)), (staircase, ("offset-5", 3)), (staircase, ("freeze", 10)),
    (staircase, ("stale8", 3)),
    (ghost_then, (2, 5, 0.3, "stop")), (ghost_then, (2, 5, 1.0, "stop")),
    (ghost_then, (2, 8, 0.3, "stop")), (ghost_then, (0, 1, 1.0, "stop")),
    (ghost_then, (2, 5, 1.0, "bug")), (ghost_then, (2, 5, 0.3, "silent")),
    (boot_ghost, (30.0,)), (boot_ghost, (0.0,)), (i2c_down, ("walk",)),
]
CASES += MORE


def main(argv):
    if not argv or argv[0] == "more":
        for f, a in (MORE if argv else CASES):
            try:
                f(*a)
            except Exception as e:  # noqa: BLE001 - a traceback is a finding
                import traceback
                traceback.print_exc()
                print("%s%r: TRACEBACK %s" % (f.__name__, a, e))
        print("%d cases, %d over %.0f kPa" % (len(RESULTS), sum(1 for r in RESULTS if r[2]), CLAIM))
        return
    name, args = argv[0], []
    for a in argv[1:]:
        try:
            args.append(int(a))
        except ValueError:
            try:
                args.append(float(a))
            except ValueError:
                args.append(a)
    globals()[name](*args)


if __name__ == "__main__":
    main(sys.argv[1:])
