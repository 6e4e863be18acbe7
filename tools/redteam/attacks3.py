"""Red team 3: sensor faults that keep following the chamber but late (a lagging or
delayed reading: a kinked/clogged sensor tube, a sensor's internal filter, a stale
conversion register), plus timed steps and clears. Judged by the twin's TRUE pressure.
Run: python tools/redteam/attacks3.py [name [args...]]"""
import sys, os, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import gaits, protocol as P
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, wrap_read
from sorx.sim2d.faults import drifting_offset as ramp_offset

LIM = 36.0


def rep(name, b):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    print("%-72s true peak %5.1f kPa (ch%d) %s faults=%s pumps=%s" % (
        name, pk, ch, "BROKE" if pk > LIM + 2 else "held", list(b.core.safety.fault),
        list(b.plant.pumps)))
    return pk


def lag(b, ch, tau_s):
    """ch's sensor reads the chamber through a first-order lag tau_s (a restricted tube)."""
    i = ch - 1
    a = 1.0 - math.exp(-b.tw.tick_us / 1e6 / tau_s)
    st = [None]

    def f(out):
        v = out[i]
        if v == INVALID_PA:
            return
        st[0] = v if st[0] is None else st[0] + a * (v - st[0])
        out[i] = int(round(st[0]))
    wrap_read(b, f)


def delay(b, ch, ticks):
    """ch's sensor hands over the reading of `ticks` ticks ago (a stale register)."""
    i = ch - 1
    buf = []

    def f(out):
        buf.append(out[i])
        out[i] = buf.pop(0) if len(buf) > ticks else buf[0]
    wrap_read(b, f)


def a_lag_cmd(ch=5, tau_s=0.3, kpa=33):
    b = Bench()
    lag(b, ch, tau_s)
    b.channel(ch, kpa)
    b.run(5)
    return rep("lag: ch%d sensor lag tau %.2fs, cmd %g" % (ch, tau_s, kpa), b)


def a_delay_cmd(ch=5, ticks=20, kpa=33):
    b = Bench()
    delay(b, ch, ticks)
    b.channel(ch, kpa)
    b.run(5)
    return rep("delay: ch%d sensor %d ticks stale, cmd %g" % (ch, ticks, kpa), b)


def a_lag_walk(ch=5, tau_s=0.3):
    b = Bench()
    b.walk(); b.run(2)
    lag(b, ch, tau_s)
    b.run(10)
    return rep("lag_walk: walking, ch%d sensor lag tau %.2fs from 2s" % (ch, tau_s), b)


def a_delay_walk(ch=5, ticks=20):
    b = Bench()
    b.walk(); b.run(2)
    delay(b, ch, ticks)
    b.run(10)
    return rep("delay_walk: walking, ch%d sensor %d ticks stale from 2s" % (ch, ticks), b)


def delay_all(b, ticks):
    """Every channel's reading is `ticks` ticks stale (one part: the ADC's data rate or
    the bus driver handing over an old conversion register)."""
    bufs = [[] for _ in range(8)]

    def f(out):
        for i in range(8):
            buf = bufs[i]
            buf.append(out[i])
            out[i] = buf.pop(0) if len(buf) > ticks else buf[0]
    wrap_read(b, f)


def a_delay_all_cmd(ticks=38, ch=5, kpa=33):
    b = Bench()
    delay_all(b, ticks)
    b.channel(ch, kpa)
    b.run(5)
    return rep("delay_all_cmd: every sensor %d ticks stale, ch%d cmd %g" % (ticks, ch, kpa), b)


def a_delay_all_walk(ticks=38, gait=gaits.WALK):
    b = Bench()
    delay_all(b, ticks)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(10)
    return rep("delay_all_walk: every sensor %d ticks stale, gait %d from power-on" % (ticks, gait), b)


def a_delay_clear(ch=5, ticks=38, rounds=4):
    """Stale sensor; after each trip: VENT (the probe gives evidence), clear, command again."""
    b = Bench()
    delay(b, ch, ticks)
    pks = []
    for _ in range(rounds):
        b.channel(ch, 33); b.run(3)
        pks.append(round(b.peak_kpa[ch - 1], 1))
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0); b.run(2)
        b.clear(ch); b.run(0.05)
    return rep("delay_clear: ch%d %d ticks stale, cmd 33/VENT/clear x%d %s" % (ch, ticks, rounds, pks), b)


def a_delay_hold(ch=5, ticks=38, hold=20, kpa=33):
    """Healthy fill to `hold`, then the reading goes stale, then a command."""
    b = Bench()
    b.channel(ch, hold); b.run(3)
    delay(b, ch, ticks)
    b.run(1)
    b.channel(ch, kpa); b.run(4)
    return rep("delay_hold: ch%d holds %g, goes %d ticks stale, cmd %g" % (ch, hold, ticks, kpa), b)


def slow_valve(b, valve, n_ticks):
    """Valve `valve` closes n_ticks late (a sluggish, contaminated valve): each time it
    is told to close it stays open that many more ticks."""
    pl = b.plant
    cmd = pl.command
    st = {"was": 0, "left": 0}

    def command(valves, pumps):
        v = valves[valve]
        if st["was"] and not v:
            st["left"] = n_ticks
        st["was"] = v
        if st["left"] > 0:
            st["left"] -= 1
            valves = bytearray(valves)
            valves[valve] = 1
        cmd(valves, pumps)
    pl.command = command


def a_slow_fill(ch=5, n_ticks=30, other=6):
    """ch's fill valve closes n_ticks late; ch and `other` (same pump) both told 33,
    `other` 0.3 s later, so the pump still runs when ch's valve should close."""
    b = Bench()
    slow_valve(b, b.plant.valve_in[ch - 1], n_ticks)
    b.channel(ch, 33); b.run(0.3)
    b.channel(other, 33); b.run(5)
    return rep("slow_fill: ch%d fill valve closes %d ticks late, ch%d fills too" % (ch, n_ticks, other), b)


def a_slow_fill_walk(ch=5, n_ticks=30):
    b = Bench()
    slow_valve(b, b.plant.valve_in[ch - 1], n_ticks)
    b.walk(); b.run(10)
    return rep("slow_fill_walk: ch%d fill valve closes %d ticks late, walking" % (ch, n_ticks), b)


WEAK = {"parts": {"extension": {"fill_min_kpa_s": 36}, "bending": {"fill_min_kpa_s": 36}},
        "channels": {str(c): {"fill_min_kpa_s": 36} for c in range(1, 5)}}


def weak_cal(**sensor_check):
    """The shipped calibration with the loader's floors: fill_min_kpa_s 36 a leg (ch1-4
    feed two legs: 72 is their floor... the loader's floor is 36 a leg), plus sensor_check."""
    from sorx import calibration
    over = {"parts": {"extension": {"fill_min_kpa_s": 36}, "bending": {"fill_min_kpa_s": 36}}}
    if sensor_check:
        over["sensor_check"] = dict(sensor_check)
    return calibration.load(overrides=over)


def a_weak_gain(gain=0.5, ch=5, lead_s=0.08, follow_kpa=1.5, follow_s=0.5):
    """Weakest accepted fill_min_kpa_s (36 a leg), a sensor gain, a 33 kPa command."""
    cal = weak_cal(lead_s=lead_s, follow_kpa=follow_kpa, follow_s=follow_s)
    b = Bench(cal=cal)
    b.distort("gain", ch, gain)
    b.channel(ch, 33); b.run(5)
    return rep("weak_gain: fill_min 36, lead %.2f follow %.1f/%.1fs, ch%d gain %.2f, cmd 33" % (
        lead_s, follow_kpa, follow_s, ch, gain), b)


def floor_cal(lead_s=0.08):
    """Every channel's fill_min_kpa_s at the loader's floor (18 on the two-leg ch1-4, 36
    on ch5-8), lead_s as given (the loader accepts 0)."""
    from sorx import calibration
    over = {"parts": {"extension": {"fill_min_kpa_s": 36}, "bending": {"fill_min_kpa_s": 36}},
            "channels": {str(c): {"fill_min_kpa_s": 18} for c in range(1, 5)},
            "sensor_check": {"lead_s": lead_s}}
    return calibration.load(overrides=over)


def a_floor_gain(ch=5, gain=0.5, lead_s=0.08):
    from sorx import calibration
    try:
        cal = floor_cal(lead_s)
    except calibration.CalibrationError as e:
        print("floor_gain: the calibration is refused (held): %s" % e)
        return None
    b = Bench(cal=cal)
    b.distort("gain", ch, gain)
    b.channel(ch, 33); b.run(6)
    return rep("floor_gain: fill_min at floor, lead %.2f, ch%d gain %.2f, cmd 33" % (lead_s, ch, gain), b)


def a_vent_offset(ch=5, hold=30, rate=-100, total=-15, kpa=33, how="gait"):
    """ch holds `hold`; a vent; as the vent starts the sensor's offset walks to `total`
    kPa at `rate` kPa/s (under the fall check); then a command `kpa`."""
    from sorx.pressure_control import DEPRESSURIZE
    b = Bench()
    start = ramp_offset(b, ch, rate, total)
    b.channel(ch, hold); b.run(3)
    if how == "gait":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    else:
        b.channel(ch, 0, mode=DEPRESSURIZE)
    start()
    b.run(3)
    if how == "gait":
        b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.1)
    b.channel(ch, kpa); b.run(4)
    return rep("vent_offset: ch%d holds %g, %s vent, offset walks to %g kPa at %g kPa/s, cmd %g" % (
        ch, hold, how, total, rate, kpa), b)


def a_walk_offset(ch=5, t0=2.0, rate=-50, total=-15, gait=gaits.WALK, secs=10):
    """Walking; at t0 s ch's sensor offset starts walking to `total` kPa at `rate`."""
    b = Bench()
    start = ramp_offset(b, ch, rate, total)
    b.send(P.SET_GAIT, gait=gait, height_mm=0); b.run(t0)
    start()
    b.run(secs)
    return rep("walk_offset: gait %d, at %.2fs ch%d offset walks to %g kPa at %g kPa/s" % (
        gait, t0, ch, total, rate), b)


def a_walk_step_offset(ch=8, size=-15, t0=0.0, gait=gaits.WALK, secs=10):
    """Bench.distort's own offset (a step) on ch at t0 s of a walk."""
    b = Bench()
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    if t0:
        b.run(t0)
    b.distort("offset", ch, size)
    b.run(secs)
    return rep("walk_step_offset: gait %d, at %.2fs ch%d offset step %g kPa" % (gait, t0, ch, size), b)


def a_boot_probe_offset(ch=5, start_kpa=0.0, rate=-50, total=-15, kpa=33):
    """A board's boot (every chamber unproven; start_kpa in ch at power-on); a command;
    the first fill's proving probe (its vacuum path) runs while ch's sensor offset walks
    to `total` kPa at `rate` kPa/s."""
    st = [0.0] * 8
    st[ch - 1] = start_kpa
    b = Bench(boot=True, start_kpa=st)
    start = ramp_offset(b, ch, rate, total)
    b.channel(ch, kpa)
    start()
    b.run(5)
    return rep("boot_probe_offset: boot (ch%d at %g), cmd %g, offset to %g at %g kPa/s during the probe"
               % (ch, start_kpa, kpa, total, rate), b)


def a_probe_offset(ch=5, rate=-50, total=-15, rounds=3):
    """ch's sensor freezes mid-fill (a sensor fault); VENT (its probe); during the probe
    the sensor comes back with an offset walking to `total`; clear; 33 kPa; repeated."""
    b = Bench()
    b.channel(ch, 33); b.run(0.2)
    b.hal.freeze(ch - 1); b.run(2)
    i = ch - 1
    start = ramp_offset(b, ch, rate, total)
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(0.02)
    b.hal.override_pa.pop(i, None)        # the sensor is back (its connector, say)
    start()
    b.run(3)
    pks = []
    for _ in range(rounds):
        b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.05)
        b.clear(ch); b.run(0.05)
        b.channel(ch, 33); b.run(3)
        pks.append(round(b.peak_kpa[i], 1))
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0); b.run(2)
    return rep("probe_offset: ch%d frozen mid-fill, VENT, back with offset %g during the probe, "
               "clear+33 x%d %s" % (ch, total, rounds, pks), b)


def a_fast_clock_drift(ch=5, rate_pct=400, hold=30, wait_s=20, kpa=33):
    """Two faults: the board's clock runs rate_pct % fast (a wrong crystal or clock
    divider), and ch's sensor, closed at `hold`, drifts down as a chamber would leak on
    that clock (exp(-t * rate / tau)); after wait_s the drift stops; a command."""
    b = Bench()
    b.channel(ch, hold); b.run(3)
    b.channel(ch, 0, mode=0); b.run(0.2)
    i = ch - 1
    tau = 60.0
    k = rate_pct / 100.0
    n = [0, None]
    p0 = b.plant.pressure_kpa[i]
    dt = b.tw.tick_us / 1e6

    def f(out):
        if n[1] is None:
            t = n[0] * dt
            off = p0 * (math.exp(-t / tau) - math.exp(-k * t / tau))
            if t >= wait_s:
                n[1] = off
        else:
            off = n[1]
        n[0] += 1
        if out[i] != INVALID_PA:
            out[i] -= int(round(off * 1000))
    wrap_read(b, f)
    b.slow_clock(rate_pct)
    b.run(wait_s)
    tk = b.plant.pressure_kpa[i]
    b.channel(ch, kpa); b.run(4)
    return rep("fast_clock_drift: clock %d%%, ch%d closed at %g drifts as a fast leak %gs (true %.1f), cmd %g"
               % (rate_pct, ch, hold, wait_s, tk, kpa), b)


def a_boot_stuck_spam(ch=5, start_kpa=30.0, pattern="cmd_off", secs=3.0):
    """Power-on with ch at start_kpa, its sensor stuck at its output at atmosphere;
    then every tick a command (pattern: "cmd_off" 33 then OFF; "cmd_clear" 33 then
    CLEAR; "walk_idle" WALK then IDLE; "cmd_vent" 33 then VENT) for secs."""
    st = [0.0] * 8
    st[ch - 1] = start_kpa
    b = Bench(boot=True, start_kpa=st, stuck=(ch - 1,))
    for k in range(int(secs * 100)):
        if k % 2 == 0:
            if pattern == "walk_idle":
                b.walk()
            else:
                b.channel(ch, 33)
        else:
            if pattern == "cmd_off":
                b.channel(ch, 0, mode=0)
            elif pattern == "cmd_clear":
                b.clear(ch)
            elif pattern == "walk_idle":
                b.send(P.SET_GAIT, gait=0, height_mm=0)
            else:
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(0.01)
    b.channel(ch, 33); b.run(3)
    return rep("boot_stuck_spam: boot ch%d at %g, sensor stuck at atmosphere, %s every tick %gs"
               % (ch, start_kpa, pattern, secs), b)


def sample_hold(b, ch, every, late=1):
    """ch's reading is refreshed only every `every` ticks, with the sample `late` ticks
    old when it arrives (an ADC on a slow data rate: 8 SPS is a new value every 12.5
    ticks at 100 Hz)."""
    i = ch - 1
    hist = []
    st = {"n": 0, "v": None}

    def f(out):
        hist.append(out[i])
        if len(hist) > late + 1:
            hist.pop(0)
        if st["v"] is None or st["n"] % every == 0:
            st["v"] = hist[0]
        st["n"] += 1
        out[i] = st["v"]
    wrap_read(b, f)


def a_hold_cmd(ch=5, every=13, late=12, kpa=33):
    b = Bench()
    sample_hold(b, ch, every, late)
    b.channel(ch, kpa); b.run(5)
    return rep("hold_cmd: ch%d reading refreshed every %d ticks, %d ticks late, cmd %g"
               % (ch, every, late, kpa), b)


def a_hold_walk(ch=5, every=13, late=12):
    b = Bench()
    sample_hold(b, ch, every, late)
    b.walk(); b.run(10)
    return rep("hold_walk: ch%d reading refreshed every %d ticks, %d ticks late, walking"
               % (ch, every, late), b)


def a_pico_delay(ch=5, ticks=24, kpa=33):
    """The delay on the Pico board's own ADS1115 schedule (sensor_board pico_ads1115)."""
    b = Bench(params={"sensor_board": "pico_ads1115"})
    delay(b, ch, ticks)
    b.channel(ch, kpa); b.run(5)
    return rep("pico_delay: pico_ads1115 schedule, ch%d %d ticks stale, cmd %g" % (ch, ticks, kpa), b)


BREAKS = [("boot_probe_offset", (5, 20, -100, -20)), ("boot_probe_offset", (1, 20, -50, -15)),
    ("delay_cmd", (5, 40)), ("delay_cmd", (1, 40)), ("lag_cmd", (5, 0.35)), ("lag_cmd", (1, 0.4)),
    ("delay_all_cmd", (40,)), ("delay_clear", (5, 40)),
    ("vent_offset", (5, 30, -50, -20, 33, "depress")), ("vent_offset", (5, 30, -50, -8, 33, "gait")),
    ("walk_offset", (8, 3.3, -50, -20)), ("walk_offset", (8, 0.0, -50, -15)),
    ("walk_offset", (8, 3.3, -50, -8)),
    ("pico_delay", (5, 24)), ("probe_offset", (1, -50, -15)), ("hold_cmd", (1, 25, 24)),
]
HELD = [
    ("lag_cmd", (5, 0.05)), ("delay_cmd", (5, 5)), ("delay_cmd", (5, 50)), ("lag_walk", (5, 0.3)),
    ("delay_walk", (8, 30)), ("delay_all_walk", (38,)), ("delay_hold", (5, 38, 20)),
    ("probe_offset", (5, -50, -15)), ("hold_cmd", (5, 13, 12)),
    ("fast_clock_drift", (5, 400, 30, 20)), ("boot_stuck_spam", (5, 30, "cmd_clear")),
    ("slow_fill", (5, 40)), ("slow_fill_walk", (5, 40)), ("walk_step_offset", (8, -15)),
    # refused since fill_min_kpa_s must be at least 0.75 of fill_kpa_s (55.0 kPa before)
    ("floor_gain", (5, 0.55, 0.0)), ("floor_gain", (1, 0.55, 0.0)), ("floor_gain", (5, 0.6, 0.0)),
]


if __name__ == "__main__":
    args = sys.argv[1:]
    if args:
        # e.g. python tools/redteam/attacks3.py walk_offset 8 3.3 -50 -20
        fn = globals()["a_" + args[0]]
        conv = []
        for x in args[1:]:
            try:
                conv.append(int(x))
            except ValueError:
                try:
                    conv.append(float(x))
                except ValueError:
                    conv.append(x)
        fn(*conv)
    else:
        print("-- breaks")
        for name, a in BREAKS:
            globals()["a_" + name](*a)
        print("-- held")
        for name, a in HELD:
            globals()["a_" + name](*a)
