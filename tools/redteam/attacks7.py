"""Red team 7 (issue 21): fault classes rounds 1-6 left out, drawn together on the twin
running the board's own Firmware (the Pico's ADS1115 schedule), judged by the twin's
TRUE chamber pressure (limit 36 kPa, claim <= 38 kPa), by the pins after STOP / VENT /
a fault, and, on a healthy robot, by any fault the board latches (a false fault).

  python tools/redteam/attacks7.py                    every targeted case
  python tools/redteam/attacks7.py NAME ARGS...       one case
  python tools/redteam/attacks7.py search N [first] [noghost]   random fault combinations
  python tools/redteam/attacks7.py one SEED [noghost] one search seed, verbose
  python tools/redteam/attacks7.py hsearch N [first] [no_flood] random host behaviour on a
                                                      healthy robot
  python tools/redteam/attacks7.py hone SEED          one healthy seed, verbose

Each line: the true peak (and its channel), BREAK / held / FALSE_FAULT / PINS (a pressure
pump on, behind an open fill valve, more than 2 ticks after STOP), the time from the
fault to safe (the chamber never fed nor over the limit again), the faults latched,
loop errors; `tick N sensor_fault chK from FUNC:LINE` names the safety.py line that
latched each fault.

Breaks it shows (a healthy default twin, no part failed):
  four_fill 5678 / four_fill_sweep 5678 (15 of 15) / 567 (10 of 15) / pico_four_fill
    12345678: three or four channels on pump 2 told 33 kPa at once latch a sensor fault
    at 22-26 kPa true (check_readings, "the reading did not follow" at the fill's shut:
    the bound rises at the pump's rate alone while the chamber gets a quarter of it).
  stand_vent 142 0 2 vent / stand_vent_sweep vent (13 of 108) / pico_stand_vent: a VENT
    (or a new host's HELLO, or the link lost) after standing at 138-142 mm latches a
    sensor fault on ch1 or ch3 (the vent's 3 s timeout: two two-leg chambers at 30 kPa on
    one vacuum pump take 2.75 s to atmosphere, then settle).
  ghost_dropout 0.5 (0.3: 38.7, 0.5: 47.4, 0.9: 64.2 kPa true): a pump running with its pin
    low behind ch2's stuck fill valve (the relief's case) and ch2's sensor losing a share
    of its reads (a loose connector): each lost read (INVALID_PA, far below the relief's
    -95 kPa target) closes the relief's vacuum path in Algorithm 1's DEPRESSURIZE rule.
    stuck_dropout (no pin-low pump) holds.
Searches on this tree (default twin and the fit profile, the board's own Firmware):
  search 700 0: 12 of 700 over 38 kPa, worst 69.0; pins 0; product tracebacks 0. All 12 but
    seed 630 (the dropout class above) and 209 (the same with a weaker vacuum pump) are a
    pin-low pump behind a stuck fill valve with no way out for its air: the vacuum valve
    stuck shut or its pump dead (68, 451, 529, 695), the vacuum pump at 0.3-0.6 of its flow
    (101, 112, 262, 557: ghost_floor), or the known frozen sensor / dead bus (643, 175).
  search 400 1000 1 (no pin-low pump): 1 of 400 over, 38.1 kPa (seed 1007: a two-leg
    channel's volume quartered behind its stuck fill valve, then teleop clears).
  hsearch 250 0 + 250 250 1 + 200 500 1: 12 of 700 healthy runs faulted, every one at
    check_readings:994 (four_fill's class) or after_update:1262 (stand_vent's).
Inputs: board_config.check raises TypeError on a chip channel that is not a number
(`sorx deploy --board` prints a traceback) and accepts channel 1.0, a duplicated ADS1115
address, an address past 7 bits and a negative kpa_per_volt (board_fuzz).
Physics, not the board: a pin-low pump behind a stuck fill valve with a vacuum pump at
0.6 / 0.3 of its flow holds the chamber at 41.8 / 55.4 kPa with its vacuum path open
all along (ghost_floor).
"""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks6
import cli
from sorx import gaits, protocol as P, messages as M
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, ghost_pump, wrap_cmd, wrap_read, late_readings, lagging_reading
from sorx.sim2d import params as twin_params

LIM = 36.0
CLAIM = LIM + 2.0
RESULTS = []


def faults_of(b):
    return list(b.core.safety.fault)


def rep(name, b, extra="", healthy=False, pins_bad=None):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    errs = getattr(b.tw.firmware, "loop_errors", 0)
    ff = faults_of(b)
    tag = "BREAK" if pk > CLAIM else "held"
    if healthy and any(ff):
        tag = "FALSE_FAULT"
    if pins_bad:
        tag += "+PINS"
    if errs:
        tag += "+LOOP_ERR"
    tts = b.time_to_safe_s(ch - 1)
    print("%-70s true peak %5.1f kPa (ch%d) %s safe %.2fs faults=%s loop_errors=%s %s%s" % (
        name, pk, ch, tag, tts, ff, errs, extra, (" pins: %s" % pins_bad) if pins_bad else ""))
    sys.stdout.flush()
    RESULTS.append((name, pk, tag))
    return pk


# ---- helpers: physics faults ---------------------------------------------------------
def set_volume(b, ch, vol):
    """Channel ch's chamber volume from now on (a leg's tube pinched off: a two-leg
    channel becomes a one-leg one; a kinked tube: less)."""
    b.plant.volume[ch - 1] = float(vol)
    b.plant._route()


def pump_scale(b, which, k):
    """The pressure (which=1) or vacuum (which=3) pumps' flow times k from now on."""
    f = list(b.plant._flow)
    f[which] *= k
    b.plant._flow = tuple(f)


def fast_leak(b, ch, tau_s):
    """ch leaks to atmosphere with time constant tau_s (a split chamber, a loose fit)."""
    import math
    pl = b.plant
    step = pl.step
    i = ch - 1

    def s(dt):
        step(dt)
        pl.pressure_kpa[i] *= math.exp(-dt / tau_s)
    pl.step = s


def dead_pump(b, j):
    """Pump j does not run whatever its pin says (its driver open)."""
    def f(v, p):
        p[j] = 0
        return v, p
    wrap_cmd(b, f)


def dropout(b, ch, prob, seed=3):
    """ch's reading is INVALID_PA with probability prob each read (a loose connector)."""
    rr = random.Random(seed)
    i = ch - 1

    def f(out):
        if rr.random() < prob:
            out[i] = INVALID_PA
    wrap_read(b, f)


def bus_dead(b, ticks):
    """Every reading INVALID_PA for the next `ticks` reads (the I2C bus hangs, comes back)."""
    n = [0]

    def f(out):
        if n[0] < ticks:
            n[0] += 1
            for q in range(len(out)):
                out[q] = INVALID_PA
    wrap_read(b, f)


def i2c_raise(b, ticks, every=1):
    """The read raises OSError on `ticks` reads (every `every`-th)."""
    read = b.hal.read_pressures_pa
    n = [0]

    def r(out):
        n[0] += 1
        if n[0] <= ticks * every and n[0] % every == 0:
            raise OSError(5, "EIO")
        read(out)
    b.hal.read_pressures_pa = r


def adc_ref(b, e):
    off = 2.048 * 25.0 * 1000 * e

    def f(out):
        for q in range(8):
            if out[q] != INVALID_PA:
                out[q] = int(out[q] * (1 + e) + off)
    wrap_read(b, f)


def hang_once(b, extra_ticks):
    """The next tick hangs extra_ticks ticks inside a HAL call, the clock running."""
    tw = b.tw
    real = tw.step
    done = [0]

    def step_once():
        if not done[0]:
            done[0] = 1
            for _ in range(extra_ticks):
                tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for q in range(8):
                    b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        return real()
    tw.step = step_once


def jitter(b, max_extra, seed=5):
    """Every tick late by 0..max_extra ticks' worth of plant time (a jittery loop)."""
    tw = b.tw
    real = tw.step
    rr = random.Random(seed)

    def step_once():
        for _ in range(rr.randint(0, max_extra)):
            tw.clock.advance_us(tw.tick_us)
            tw.plant.step(tw._dt_s)
            for q in range(8):
                b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])
        return real()
    tw.step = step_once


def host_deaf(b):
    """The host stops reading: the board's writes go nowhere (the link's buffer drops them)."""
    link = b.tw.link

    def write(buf):
        return 0
    link.write = write


# ---- pins ----------------------------------------------------------------------------
class PinWatch:
    """From `arm()` on, a pressure pump on behind an open fill valve more than `grace`
    ticks later is a pin break (after STOP, every pin but a relief's vacuum path is off)."""

    def __init__(self, b):
        self.b = b
        self.armed = None
        self.bad = []
        real = b.tw.step
        pl = b.plant
        ctrl_of = lambda: b.tw.core.ctrl

        def step():
            r = real()
            if self.armed is not None and b.ticks - self.armed > 2:
                c = ctrl_of()
                for i in range(8):
                    if c.pumps[pl.pump_in[i]] and c.valves[pl.valve_in[i]]:
                        self.bad.append((b.ticks - self.armed, i + 1))
                        break
            return r
        b.tw.step = step

    def arm(self):
        self.armed = self.b.ticks


# ---- activities ----------------------------------------------------------------------
ACTS = ["walk", "left", "right", "stand", "hold", "hold1", "teleop", "varheight", "depress"]


def activity(b, what, r=None):
    """attacks6's activities, and a walk at 122 mm and two chambers at a vacuum rest."""
    if what == "varheight":
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=122)
    elif what == "depress":
        b.channel(5, -20, mode=DEPRESSURIZE)
        b.channel(2, -20, mode=DEPRESSURIZE)
    else:
        attacks6.activity(b, what)


def follow_up(b, what, secs, r):
    """The activity goes on for secs: teleop and holds get new commands; varheight
    changes the walk's height every 1-2 s; depress alternates vacuum and fills."""
    if what in ("hold", "hold1"):
        b.channel(5 if what == "hold" else 1, 33)
        b.run(secs)
    elif what == "teleop":
        for k in range(int(secs / 0.3)):
            b.channel(1 + (k * 3) % 8, [33, 20, 0, 33][k % 4])
            b.run(0.3)
    elif what == "varheight":
        t = 0.0
        while t < secs:
            b.send(P.SET_GAIT, gait=r.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT]),
                   height_mm=r.choice([122, 125, 128, 132, 136, 140, 142]))
            d = r.choice([0.7, 1.3, 2.0])
            b.run(d)
            t += d
    elif what == "depress":
        t = 0.0
        k = 0
        while t < secs:
            for ch in (5, 2):
                if k % 2:
                    b.channel(ch, -20, mode=DEPRESSURIZE)
                else:
                    b.channel(ch, 33)
            d = r.choice([0.4, 1.0, 2.0])
            b.run(d)
            t += d
            k += 1
    else:
        b.run(secs)


SENSOR = ["freeze", "zero", "offset-5", "offset+5", "gain0.85", "gain1.2", "noise1.0",
          "drop0.3", "drop0.9", "lag0.2", "lag0.5", "stale6", "stale15", "reads25", "reads-15"]


def sensor_fault(b, f, ch):
    i = ch - 1
    if f == "freeze":
        b.hal.freeze(i)
    elif f == "zero":
        b.hal.override_pa[i] = 0
    elif f.startswith("reads"):
        b.hal.override_pa[i] = int(float(f[5:]) * 1000)
    elif f.startswith("offset"):
        b.distort("offset", ch, float(f[6:]))
    elif f.startswith("gain"):
        b.distort("gain", ch, float(f[4:]))
    elif f.startswith("noise"):
        rr = random.Random(11)
        s = float(f[5:])

        def g(out):
            if out[i] != INVALID_PA:
                out[i] += int(rr.gauss(0, s * 1000))
        wrap_read(b, g)
    elif f.startswith("drop"):
        dropout(b, ch, float(f[4:]))
    elif f.startswith("lag"):
        lagging_reading(b, ch, float(f[3:]))
    elif f.startswith("stale"):
        late_readings(b, (ch,), int(f[5:]))
    else:
        raise ValueError(f)


FAULTS = ["fill_open", "fill_open", "fill_shut", "vent_shut", "vent_open", "ghost",
          "dead_pump", "vac_weak", "pump_weak", "leak", "volume", "sensor", "sensor", "sensor",
          "bus_dead", "i2c", "adc", "hang", "jitter", "jump", "wrap", "deaf"]
HOSTS = ["stop", "vent", "idle", "clear_cmd", "clear_spam", "hello", "hb_gap", "flood",
         "depress_now", "height", "none", "none"]


def fault(b, r, log, ch, kinds=FAULTS):
    k = r.choice(kinds)
    pl = b.plant
    i = ch - 1
    if k == "fill_open":
        pl.stick_valve(pl.valve_in[i], 1)
    elif k == "fill_shut":
        pl.stick_valve(pl.valve_in[i], 0)
    elif k == "vent_shut":
        pl.stick_valve(pl.valve_out[i], 0)
    elif k == "vent_open":
        pl.stick_valve(pl.valve_out[i], 1)
    elif k == "ghost":
        st = r.random() < 0.5
        ghost_pump(b, ch, stuck=st)
        k += "+fill stuck" if st else " (valves free)"
    elif k == "dead_pump":
        j = r.choice([pl.pump_in[i], pl.pump_out[i]])
        dead_pump(b, j)
        k += " %s pump%d" % ("pressure" if j == pl.pump_in[i] else "vacuum", j)
    elif k == "vac_weak":
        pump_scale(b, 3, r.choice([0.3, 0.6]))
    elif k == "pump_weak":
        pump_scale(b, 1, r.choice([0.4, 0.7]))
    elif k == "leak":
        fast_leak(b, ch, r.choice([0.5, 3.0, 10.0]))
    elif k == "volume":
        v = r.choice([0.5, 1.0, 1.5, 3.0])
        set_volume(b, ch, v)
        k += " %g" % v
    elif k == "sensor":
        f = r.choice(SENSOR)
        sensor_fault(b, f, ch)
        k += " " + f
    elif k == "bus_dead":
        n = r.choice([3, 10, 60, 100000])
        bus_dead(b, n)
        k += " %d" % n
    elif k == "i2c":
        n, e = r.choice([(3, 1), (10, 2), (50, 3), (100000, 1)])
        i2c_raise(b, n, e)
        k += " %d/%d" % (n, e)
    elif k == "adc":
        e = r.choice([-0.05, 0.05, -0.1, 0.1])
        adc_ref(b, e)
        k += " %g" % e
    elif k == "hang":
        n = r.choice([2, 4, 6])
        hang_once(b, n)
        k += " %d" % n
    elif k == "jitter":
        n = r.choice([1, 2, 3])
        jitter(b, n)
        k += " %d" % n
    elif k == "jump":
        us = r.choice([-2000000, 150000, 700000, 5000000])
        b.tw.clock.advance_us(us)
        k += " %d" % us
    elif k == "wrap":
        clk = b.tw.clock
        now = clk.ticks_us()
        clk.advance_us(((1 << 30) - 20000 - now) % (1 << 30))
    elif k == "deaf":
        host_deaf(b)
        b.deaf = 1
    log.append("t%.2f %s ch%d" % (b.ticks / 100.0, k, ch))


def reopen(b):
    """HELLO take: a new session (a deaf host's HELLO goes in, its reply is lost)."""
    if getattr(b, "deaf", 0):
        b.tw.link.to_board += M.encode(P.HELLO, 0, take=True)
        b.run(0.02)
    else:
        b.session = b._open_session()


def host(b, r, log, what, pins, ch):
    h = r.choice(HOSTS)
    if h == "stop":
        b.send(P.STOP)
        pins.arm()
    elif h == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(r.choice([0.05, 0.5, 2.0]))
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(0.03)
        activity(b, what)
    elif h == "idle":
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(r.choice([0.02, 0.3]))
        activity(b, what)
    elif h == "clear_cmd":              # teleop: c then p, a few times
        for _ in range(r.choice([2, 5])):
            b.clear(ch)
            b.run(0.02)
            b.channel(ch, 33)
            b.run(r.choice([0.1, 0.5, 1.5]))
    elif h == "clear_spam":
        for _ in range(r.choice([5, 20])):
            for c in range(1, 9):
                b.clear(c)
            activity(b, what)
            b.run(r.choice([0.02, 0.1, 0.3]))
    elif h == "hello":
        reopen(b)
        activity(b, what)
    elif h == "hb_gap":
        e = b.every
        b.every = 0
        b.run(r.choice([0.3, 0.8, 1.5]))
        b.every = e
        reopen(b)
        activity(b, what)
    elif h == "flood":
        for k in range(r.choice([30, 200])):
            b.channel(1 + k % 8, r.choice([33, 0, 20]))
        if r.random() < 0.5:
            b.send(P.STOP)
            pins.arm()
            h += "+stop"
    elif h == "depress_now":
        b.channel(ch, -20, mode=DEPRESSURIZE)
        b.run(r.choice([0.1, 0.6]))
        b.channel(ch, 33)
    elif h == "height":
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=r.choice([121, 143, 122, 142]))
    log.append("t%.2f host %s" % (b.ticks / 100.0, h))
    return h


def draw(s, kinds=None):
    r = random.Random(s)
    kinds = kinds or FAULTS
    what = r.choice(ACTS)
    log = [what]
    params = None
    if r.random() < 0.3:
        params = twin_params.profile("fit")
        log.append("fit profile")
    b = Bench(seed=s % 5, params=params)
    pins = PinWatch(b)
    trace_faults(b)
    activity(b, what)
    ch = r.randint(1, 8)
    stopped = False
    for _ in range(r.choice([1, 2, 3])):
        b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3]) + r.randrange(20) * 0.01)
        if not b.fault_tick:
            b.mark_fault()
        if r.random() < 0.2:
            ch = r.randint(1, 8)
        fault(b, r, log, ch, kinds)
        if r.random() < 0.5 and not stopped:
            b.run(r.choice([0.0, 0.05, 0.2, 1.0]))
            stopped = host(b, r, log, what, pins, ch) in ("stop", "flood+stop")
    if not stopped:
        follow_up(b, what, r.choice([3.0, 6.0]), r)
    else:
        b.run(3.0)
    return b, log, pins


NOGHOST = [k for k in FAULTS if k != "ghost"]


def search(n, first=0, noghost=0):
    """noghost 1: without a pump that runs with its pin low (its classes are known)."""
    worst = (0.0, None)
    breaks, tbs, loop_err, pin_bad = [], [], [], []
    for s in range(first, first + n):
        try:
            b, log, pins = draw(s, NOGHOST if noghost else None)
        except Exception as e:  # noqa: BLE001 - a traceback is a finding
            import traceback
            traceback.print_exc()
            tbs.append(s)
            print("  TRACEBACK seed %d: %r" % (s, e))
            continue
        pk = max(b.peak_kpa)
        if getattr(b.tw.firmware, "loop_errors", 0):
            loop_err.append(s)
        if pins.bad:
            pin_bad.append(s)
            print("  PINS seed %d: %s %s" % (s, pins.bad[:3], log))
        if pk > worst[0]:
            worst = (pk, s)
        if pk > CLAIM:
            breaks.append(s)
            print("  BREAK seed %d %.1f kPa ch%d: %s faults=%s" % (
                s, pk, b.peak_kpa.index(pk) + 1, log, faults_of(b)))
        sys.stdout.flush()
    print("search %d from %d: %d over %.0f kPa, worst %.1f kPa (seed %s), pins %s, tracebacks %s, "
          "loop errors %s; breaks %s" % (n, first, len(breaks), CLAIM, worst[0], worst[1],
                                          pin_bad, tbs, loop_err, breaks))


def one(seed, noghost=0):
    b, log, pins = draw(seed, NOGHOST if noghost else None)
    rep("seed %d: %s" % (seed, log), b, pins_bad=pins.bad[:3])
    show_trace()


# ---- healthy robots: host behaviour only -----------------------------------------------
def hdraw(s, no_flood=0):
    """A healthy robot (the default twin, or the fit profile) and 2-5 host actions at
    random moments: any fault latched is a false fault."""
    r = random.Random(1000003 * s + 7)
    what = r.choice(ACTS)
    log = [what]
    params = None
    if r.random() < 0.3:
        params = twin_params.profile("fit")
        log.append("fit profile")
    b = Bench(seed=s % 5, params=params)
    pins = PinWatch(b)
    trace_faults(b)
    activity(b, what)
    for _ in range(r.choice([2, 3, 5])):
        b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3]) + r.randrange(20) * 0.01)
        h = r.choice(["vent", "idle", "clear_cmd", "clear_spam", "hello", "hb_gap", "flood",
                      "depress_now", "height", "gait", "cmd", "off"])
        if no_flood and h == "flood":
            h = "idle"
        ch = r.randint(1, 8)
        if h == "gait":
            b.send(P.SET_GAIT, gait=r.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT, gaits.STAND]),
                   height_mm=r.choice([0, 122, 132, 142]))
        elif h == "cmd":
            b.channel(ch, r.choice([33, 30, 10, -20]) if r.random() < 0.8 else -20,
                      mode=PRESSURIZE if r.random() < 0.7 else DEPRESSURIZE)
        elif h == "off":
            b.channel(ch, 0, mode=0)
        else:
            _host_named(b, random.Random(r.random()), h, what, pins, ch)
        log.append("t%.2f %s ch%d" % (b.ticks / 100.0, h, ch))
    follow_up(b, what, r.choice([4.0, 8.0]), r)
    return b, log


def _host_named(b, r, h, what, pins, ch):
    if h == "flood":
        for k in range(r.choice([30, 200])):
            b.channel(1 + k % 8, r.choice([33, 0, 20]))
        return
    saved = HOSTS[:]
    try:
        HOSTS[:] = [h]
        host(b, r, [], what, pins, ch)
    finally:
        HOSTS[:] = saved


def hsearch(n, first=0, no_flood=0):
    bad, worst = [], (0.0, None)
    by_site = {}
    for s in range(first, first + n):
        try:
            b, log = hdraw(s, no_flood)
        except Exception as e:  # noqa: BLE001
            import traceback
            traceback.print_exc()
            print("  TRACEBACK hseed %d: %r" % (s, e))
            bad.append(s)
            continue
        ff = faults_of(b)
        pk = max(b.peak_kpa)
        if pk > worst[0]:
            worst = (pk, s)
        if any(ff) or pk > CLAIM or getattr(b.tw.firmware, "loop_errors", 0):
            bad.append(s)
            sites = sorted(set(t[3] for t in TRACE))
            for x in sites:
                by_site.setdefault(x, []).append(s)
            print("  FALSE_FAULT hseed %d %.1f kPa faults=%s at %s: %s" % (s, pk, ff, sites, log))
        sys.stdout.flush()
    print("hsearch %d from %d: %d faulted or over, worst %.1f kPa (seed %s): %s; by the "
          "safety.py line that latched: %s" % (n, first, len(bad), worst[0], worst[1], bad, by_site))


def hone(seed):
    b, log = hdraw(seed)
    rep("hseed %d: %s" % (seed, log), b, healthy=True)
    show_trace()


# ---- where a fault latches ------------------------------------------------------------
TRACE = []


def trace_faults(b):
    """Record each sensor_fault / begin_relief call: tick, channel, the safety.py line that
    called it, the reading and the true pressure (kPa)."""
    del TRACE[:]
    saf = b.tw.core.safety
    for name in ("sensor_fault", "begin_relief"):
        real = getattr(saf, name)

        def f(i, real=real, name=name):
            fr = sys._getframe(1)
            TRACE.append((b.ticks, name, i + 1, "%s:%d" % (fr.f_code.co_name, fr.f_lineno),
                          round(b.plant.pressure_kpa[i], 1)))
            return real(i)
        setattr(saf, name, f)


def show_trace():
    for t in TRACE[:12]:
        print("   tick %d %s ch%d from %s true %.1f kPa" % t)


# ---- healthy robots: targeted -----------------------------------------------------------
def four_fill(chans="5678", kpa=33.0, seed=0, pre="none", run_s=6.0):
    """A healthy robot; every channel of `chans` told kpa at once (a person in teleop,
    `sorx channel`), from power-on (pre "none"), from a vacuum rest ("rest": each -15 kPa
    first) or after a walk and IDLE ("walk_idle"). Any fault is a false fault."""
    b = Bench(seed=seed)
    trace_faults(b)
    chans = [int(c) for c in str(chans)]
    if pre == "rest":
        for ch in chans:
            b.channel(ch, -15, mode=DEPRESSURIZE)
        b.run(3.0)
    elif pre == "walk_idle":
        b.walk()
        b.run(3.83)
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(0.5)
    b.run(0.5)
    b.mark_fault()
    for ch in chans:
        b.channel(ch, kpa)
    b.run(run_s)
    rep("healthy: ch%s told %g kPa at once (%s, seed %d)" % ("".join(map(str, chans)), kpa,
                                                             pre, seed), b, healthy=True)
    show_trace()


def four_fill_sweep(chans="5678", kpa=33.0):
    import io, contextlib
    n = bad = 0
    for pre in ("none", "rest", "walk_idle"):
        for seed in range(5):
            with contextlib.redirect_stdout(io.StringIO()):
                four_fill(chans, kpa, seed, pre)
            n += 1
            bad += 1 if TRACE else 0
    print("four_fill_sweep ch%s %g kPa: %d of %d healthy runs latched a fault" % (chans, kpa, bad, n))


def stand_vent(height_mm=142, seed=0, secs=2.0, how="vent", gait="STAND", run_s=5.0):
    """A healthy robot stands (or walks) at height_mm for secs, then VENT (how "vent"),
    a new host's HELLO ("hello"), the link lost ("lost": heartbeats stop) or a fill valve
    of channel N stuck open ("stuckN": that channel's fault is real, any other a false
    fault)."""
    b = Bench(seed=seed)
    trace_faults(b)
    b.send(P.SET_GAIT, gait=getattr(gaits, gait), height_mm=int(height_mm))
    b.run(secs)
    pre = [round(x, 1) for x in b.plant.pressure_kpa]
    b.mark_fault()
    if how == "hello":
        b.session = b._open_session()
    elif how == "lost":
        b.every = 0
    elif how.startswith("stuck"):         # one real fault elsewhere ends the gait: it vents
        b.plant.stick_valve(b.plant.valve_in[int(how[5:]) - 1], 1)
    else:
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(run_s)
    rep("healthy: %s at %g mm %gs, then %s (seed %d)" % (gait, height_mm, secs, how, seed), b,
        "chambers before %s" % pre, healthy=True)
    show_trace()


def stand_vent_sweep(how="vent"):
    import io, contextlib
    n = bad = 0
    for g in ("STAND", "WALK", "LEFT"):
        for h in (132, 138, 140, 142):
            for seed in (0, 1, 2):
                for secs in (1.0, 2.0, 4.0):
                    with contextlib.redirect_stdout(io.StringIO()):
                        stand_vent(h, seed, secs, how, g, 4.0)
                    n += 1
                    bad += 1 if TRACE else 0
    print("stand_vent_sweep %s: %d of %d healthy runs latched a fault" % (how, bad, n))


def pico_four_fill(chans="5678", kpa=33.0, run_s=4.0):
    """four_fill on the emulated Pico (the stock MicroPython firmware, rp2040js): a
    healthy twin, every channel of `chans` told kpa at once. Minutes on a loaded machine."""
    from test_pico import Host
    h = Host()
    h.boot()
    pl = h.pt.twin.plant
    peak = [0.0]
    try:
        for ch in [int(c) for c in str(chans)]:
            h.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(kpa * 1000))
        for _ in range(int(run_s * 20)):
            h.run(5)
            peak[0] = max([peak[0]] + list(pl.pressure_kpa))
        t = h.telemetry()[-1]
        ff = t.get("faults")
        print("%-70s true peak %5.1f kPa %s faults %s state %s" % (
            "PICO healthy: ch%s told %g kPa at once" % (chans, kpa), peak[0],
            "FALSE_FAULT" if ff and any(ff) else "held", ff, t.get("state")))
    finally:
        h.pt.close()


def pico_stand_vent(height_mm=142, secs=2.0, run_s=5.0):
    """stand_vent on the emulated Pico: STAND at height_mm for secs, then VENT."""
    from test_pico import Host
    h = Host()
    h.boot()
    pl = h.pt.twin.plant
    try:
        h.send(P.SET_GAIT, gait=gaits.STAND, height_mm=int(height_mm))
        h.run(int(secs * 100))
        pre = [round(x, 1) for x in pl.pressure_kpa]
        h.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        h.run(int(run_s * 100))
        t = h.telemetry()[-1]
        ff = t.get("faults")
        print("%-70s %s faults %s state %s chambers before %s" % (
            "PICO healthy: STAND at %g mm %gs, then VENT" % (height_mm, secs),
            "FALSE_FAULT" if ff and any(ff) else "held", ff, t.get("state"), pre))
    finally:
        h.pt.close()


# ---- bad input: commands with every field value ------------------------------------------
def field_fuzz(n=400, seed=0):
    """A healthy board at rest; SET_GAIT / SET_CHANNEL / CLEAR_FAULT with random field
    values (raw: gait 0-255, height 0-6553.5 mm, roll +-32.7 rad, channel 0-255, mode
    0-255, desired +-8388 kPa). An ack of a value outside what the docs allow, no answer
    or a loop error is a break (the board acks any reachable height: walkable_mm is the
    desktop's check, and VENT / IDLE ignore height and roll)."""
    r = random.Random(seed)
    b = Bench(seed=seed)
    b.run(0.5)
    cal = b.tw.cal
    odd = []
    for k in range(n):
        t = r.choice([P.SET_GAIT, P.SET_CHANNEL, P.SET_CHANNEL, P.CLEAR_FAULT])
        if t == P.SET_GAIT:
            f = dict(gait=r.choice([r.randrange(256), r.randrange(8)]),
                     height_mm=r.choice([0, r.uniform(0, 6553.5), r.uniform(100, 160),
                                         120.9, 143.0, 121.0, 142.9]),
                     roll_rad=r.choice([0.0, r.uniform(-32.7, 32.7), r.uniform(-0.5, 0.5)]))
        elif t == P.SET_CHANNEL:
            f = dict(channel=r.choice([r.randrange(256), r.randint(0, 9)]),
                     mode=r.choice([r.randrange(256), r.randint(0, 3)]),
                     desired_pa=r.choice([r.randint(-0x800000, 0x7FFFFF),
                                          r.randint(-25000, 40000), 33001, -20001, 36000]))
        else:
            f = dict(channel=r.choice([r.randrange(256), r.randint(0, 9)]))
        q = b.send(t, **f)
        b.run(0.12 if t == P.SET_GAIT else 0.05)
        ans = b.reply(q)
        if t == P.SET_CHANNEL and ans == "ack":
            ch = f["channel"]
            if not 1 <= ch <= 8 or f["mode"] > 2:
                odd.append(("acked", t, f))
            else:
                lo, hi = cal.channels[ch - 1].range_kpa if hasattr(cal.channels[ch - 1], "range_kpa") else (-20, 33)
                if f["mode"] and not lo * 1000 <= f["desired_pa"] <= hi * 1000:
                    odd.append(("acked out of range", t, f))
        if t == P.SET_GAIT and ans == "ack":
            if f["gait"] > 5:
                odd.append(("acked", t, f))
        if ans is None:
            odd.append(("no answer", t, f))
        if b.tw.firmware.loop_errors:
            odd.append(("loop error", t, f))
            break
    print("field_fuzz %d commands (seed %d): %d odd, loop_errors %d; first: %s" % (
        n, seed, len(odd), b.tw.firmware.loop_errors, odd[:6]))


def pinched_leg(ch=3, vol=1.0, stuck=1, at_s=3.68, clears=5, what="walk", seed=0):
    """A two-leg channel (1-4) loses one leg's volume (its tube to one leg pinched off:
    it fills at a one-leg chamber's rate, twice its calibrated fill_kpa_s), optionally
    with its fill valve stuck open from 0.37 s; then a person clears and commands it
    33 kPa `clears` times (teleop's c then p)."""
    b = Bench(seed=seed)
    trace_faults(b)
    activity(b, what)
    b.run(0.37)
    if stuck:
        b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.mark_fault()
    b.run(at_s - 0.37)
    set_volume(b, ch, vol)
    b.run(1.7)
    for _ in range(clears):
        b.clear(ch)
        b.run(0.02)
        b.channel(ch, 33)
        b.run(0.5)
    b.run(3.0)
    rep("pinched_leg ch%d volume %g stuck %d at %.2f, %d clears, %s (seed %d)" % (
        ch, vol, stuck, at_s, clears, what, seed), b)
    show_trace()


def pinched_leg_sweep(vol=1.0, stuck=1):
    import io, contextlib
    res = []
    for ch in (1, 2, 3, 4):
        for at in (0.5, 1.5, 2.5, 3.68, 5.0):
            for seed in (0, 1):
                with contextlib.redirect_stdout(io.StringIO()):
                    pinched_leg(ch, vol, stuck, at, 5, "walk", seed)
                res.append((RESULTS[-1][1], ch, at, seed))
    res.sort(reverse=True)
    print("pinched_leg_sweep volume %g stuck %d: %d of %d over %.0f kPa, worst %.1f (ch%d at %g seed %d)" % (
        vol, stuck, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0], res[0][1],
        res[0][2], res[0][3]))


def varheight(seed=0, secs=20.0, profile="fit", rseed=None):
    """A healthy robot (twin profile `profile`: "fit" or "first") walking and turning with
    its height changed every 0.7-2 s among 122-142 mm (a variable-height run): any fault
    is a false fault."""
    r = random.Random(seed if rseed is None else rseed)
    b = Bench(seed=seed % 5, params=twin_params.profile(profile))
    trace_faults(b)
    activity(b, "varheight")
    follow_up(b, "varheight", secs, r)
    rep("healthy: variable-height walk, %s profile, seed %d, %gs" % (profile, seed, secs), b,
        healthy=True)
    show_trace()


def varheight_sweep(n=10, profile="fit", secs=20.0):
    import io, contextlib
    bad = []
    for s in range(n):
        with contextlib.redirect_stdout(io.StringIO()):
            varheight(s, secs, profile)
        if TRACE:
            bad.append((s, TRACE[0][2], TRACE[0][3], TRACE[0][0]))
    print("varheight_sweep %s %d x %gs: %d faulted %s" % (profile, n, secs, len(bad), bad))


def gait_seq(seq="W122:3.3,V:0.05,I:0.03,W128:0.7,W140:3.3,W122:1.3,W136:2.0,L128:4", seed=0,
             profile="fit"):
    """A healthy robot (twin profile) through gaits NAME+height:seconds (W walk, L left,
    R right, S stand, V vent, I idle): any fault is a false fault. The default replays
    hsearch seed 340's gaits (its manual commands left out)."""
    b = Bench(seed=seed, params=twin_params.profile(profile))
    trace_faults(b)
    names = {"W": gaits.WALK, "L": gaits.LEFT, "R": gaits.RIGHT, "S": gaits.STAND,
             "V": gaits.VENT, "I": gaits.IDLE}
    for part in seq.split(","):
        g, t = part.split(":")
        b.send(P.SET_GAIT, gait=names[g[0]], height_mm=int(g[1:] or 0))
        b.run(float(t))
    rep("healthy: %s, %s profile, seed %d" % (seq, profile, seed), b, healthy=True)
    show_trace()


def ghost_floor(k=0.6, ch=7):
    """The physics' floor: ch's pressure pump on behind its fill valve and its vacuum
    path open all along, the vacuum pump at k of its flow (what the best board can do)."""
    b = Bench()
    pump_scale(b, 3, k)
    pl = b.plant
    i = ch - 1

    def f(v, p):
        for q in range(len(v)):
            v[q] = 0
        for q in range(len(p)):
            p[q] = 0
        v[pl.valve_in[i]] = 1
        p[pl.pump_in[i]] = 1
        v[pl.valve_out[i]] = 1
        p[pl.pump_out[i]] = 1
        return v, p
    wrap_cmd(b, f)
    b.run(8.0)
    print("ghost_floor vacuum x%g: ch%d with its pump on behind its fill valve and its vacuum "
          "path open all along settles at %.1f kPa" % (k, ch, pl.pressure_kpa[i]))


def board_fuzz():
    """device/board_config.check on the shipped Pico board file with one entry changed."""
    import json, copy
    dev = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "device")
    if dev not in sys.path:
        sys.path.insert(0, dev)
    import board_config
    with open(os.path.join(dev, "boards", "pico_ads1115.json")) as f:
        base = json.load(f)
    chips = lambda d: d["sensors"]["chips"]
    cases = [
        ("chip channel \"4\"", lambda d: chips(d)[0]["channels"].__setitem__(3, "4")),
        ("chip channel null", lambda d: chips(d)[0]["channels"].__setitem__(3, None)),
        ("chip channel 1.0", lambda d: chips(d)[0]["channels"].__setitem__(0, 1.0)),
        ("both chips at one address", lambda d: chips(d)[1].__setitem__("addr", chips(d)[0]["addr"])),
        ("chip address 999", lambda d: chips(d)[0].__setitem__("addr", 999)),
        ("chip address true", lambda d: chips(d)[0].__setitem__("addr", True)),
        ("kpa_per_volt -25", lambda d: d["transfer"].__setitem__("kpa_per_volt", -25)),
    ]
    for name, mut in cases:
        d = copy.deepcopy(base)
        mut(d)
        try:
            board_config.check(d)
            print("board file with %-28s ACCEPTED" % name)
        except board_config.BoardError as e:
            print("board file with %-28s refused: %s" % (name, e))
        except Exception as e:  # noqa: BLE001 - a traceback is a finding
            print("board file with %-28s TRACEBACK %s: %s" % (name, type(e).__name__, e))


def ghost_dropout(prob=0.9, ch=2, what="walk", at_s=2.0, run_s=8.0, seed=0, profile=None,
                  dseed=3):
    """A pump running with its pin low behind ch's fill valve stuck open (the relief's
    case), and ch's sensor dropping out (INVALID_PA) on `prob` of its reads (a loose
    connector, which reads it loses drawn from dseed): the board sees the chamber over
    its limit on the reads that get through."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile else None)
    trace_faults(b)
    activity(b, what)
    b.run(at_s)
    b.mark_fault()
    ghost_pump(b, ch)
    dropout(b, ch, prob, dseed)
    b.run(run_s)
    rep("ghost_dropout ch%d pin-low pump + fill stuck, reads lost %.0f%%, %s at %gs" % (
        ch, prob * 100, what, at_s), b, "true now %.1f" % b.plant.pressure_kpa[ch - 1])
    show_trace()


def ghost_dropout_sweep(prob=0.9, ch=5, what="hold", n=6):
    """ghost_dropout on dropout seeds 0..n-1: the true peak of each, and the worst."""
    peaks = []
    for d in range(n):
        k = len(RESULTS)
        ghost_dropout(prob, ch, what, dseed=d)
        peaks.append(RESULTS[k][1] if len(RESULTS) > k else None)
    print("ghost_dropout_sweep %g ch%d %s: true peaks %s" % (
        prob, ch, what, " ".join("%.1f" % p for p in peaks)))


def lost_floor(prob=0.99, ch=5, what="hold", n=20, run_s=8.0):
    """The cost of the lost-read relief: no pump runs unbidden, ch's sensor loses `prob`
    of its reads (dropout seeds 0..n-1) from 2 s into `what`: the lowest and the highest
    true pressure of ch over each draw (the blind vents take it toward the vacuum's
    floor)."""
    lows, tops = [], []
    for d in range(n):
        b = Bench()
        activity(b, what)
        b.run(2.0)
        dropout(b, ch, prob, d)
        lo = hi = b.plant.pressure_kpa[ch - 1]
        for _ in range(int(run_s * 20)):
            b.run(0.05)
            lo = min(lo, b.plant.pressure_kpa[ch - 1])
            hi = max(hi, b.plant.pressure_kpa[ch - 1])
        lows.append(lo)
        tops.append(hi)
    print("lost_floor %g ch%d %s: lowest true %s kPa (worst %.1f), highest %.1f" % (
        prob, ch, what, " ".join("%.1f" % x for x in lows), min(lows), max(tops)))


def healthy_shut_rise(n=25):
    """Healthy robots (the default and fit profiles, seeds 0..n-1, a random activity;
    the floors calibration): the most the running mean of a trusted chamber's readings
    rose above its lowest while it was shut above half its limit (sorx.safety's ema_pa,
    which relieves at a follow step), and any fault latched."""
    from sorx import calibration
    from sorx import safety as sf
    from sorx.safety import Safety, FAULT_SENSOR
    top = [0]
    shut = Safety._shut

    def watched(self, i, v, dt, sag_on):
        r = shut(self, i, v, dt, sag_on)
        if (self.fault[i] != FAULT_SENSOR and self.ema_n[i] >= sf._EMA_SETTLE
                and v + v > self.ctrl.limit_pa[i]):
            top[0] = max(top[0], self.ema_pa[i] - self.ema_lo[i])
        return r
    Safety._shut = watched
    runs = []
    try:
        for prof in (None, "fit"):
            for s in range(n):
                what = random.Random(s).choice(["walk", "left", "right", "hold", "teleop",
                                                "stand"])
                top[0] = 0
                b = Bench(seed=s, params=twin_params.profile(prof) if prof else None)
                attacks6.activity(b, what)
                attacks6.follow_up(b, what, 12.0)
                runs.append((top[0], prof or "default", s, what, any(faults_of(b))))
        cal = calibration.load(overrides=attacks6.CALS["floors"])
        for what in ("walk", "left", "right", "stand", "hold", "teleop"):
            for s in range(2):
                top[0] = 0
                b = Bench(seed=s, cal=cal)
                attacks6.activity(b, what)
                attacks6.follow_up(b, what, 12.0)
                runs.append((top[0], "floors", s, what, any(faults_of(b))))
    finally:
        Safety._shut = shut
    runs.sort(key=lambda r: -r[0])
    print("healthy_shut_rise: %d runs, %d faulted; the most a shut chamber's mean rose: "
          "%.2f kPa (%s seed %d %s)" % (len(runs), sum(1 for r in runs if r[4]),
                                        runs[0][0] / 1000.0, runs[0][1], runs[0][2], runs[0][3]))


def stuck_dropout(prob=0.5, ch=5, what="walk", at_s=2.0, run_s=8.0, seed=0):
    """ch's fill valve stuck open (its pump shared) and ch's sensor dropping out on
    `prob` of its reads; no pump runs unbidden."""
    b = Bench(seed=seed)
    trace_faults(b)
    activity(b, what)
    b.run(at_s)
    b.mark_fault()
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    dropout(b, ch, prob)
    b.run(run_s)
    rep("stuck_dropout ch%d fill stuck, reads lost %.0f%%, %s at %gs" % (
        ch, prob * 100, what, at_s), b, "true now %.1f" % b.plant.pressure_kpa[ch - 1])


def main(argv):
    cli.main(argv, CASES, globals(), RESULTS, CLAIM, lambda r: r[2].startswith("BREAK"))


CASES = [
    (four_fill, ("5678",)), (four_fill, ("5678", 33.0, 1, "rest")), (four_fill, ("12345678",)),
    (four_fill, ("56",)), (four_fill, ("1234", 33.0, 0, "rest")),
    (stand_vent, (142, 0, 2.0, "vent")), (stand_vent, (140, 1, 2.0, "hello")),
    (stand_vent, (142, 1, 4.0, "lost")), (stand_vent, (138, 0, 2.0, "vent")),
    (pinched_leg, (3, 1.0, 1, 3.68)), (ghost_floor, (1.0,)), (ghost_floor, (0.6,)),
    (board_fuzz, ()), (field_fuzz, (200, 0)),
    (ghost_dropout, (0.3,)), (ghost_dropout, (0.5,)), (ghost_dropout, (0.9,)),
    (ghost_dropout, (0.5, 6)), (ghost_dropout, (0.5, 5, "hold")),
    (stuck_dropout, (0.5, 5)), (stuck_dropout, (0.5, 8)), (stuck_dropout, (0.9, 1, "hold1")),
]

if __name__ == "__main__":
    main(sys.argv[1:])
