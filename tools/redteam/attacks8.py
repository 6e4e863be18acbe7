"""Red team 8: timing faults inside the HAL (a read or pin write that blocks, a write that
raises), clock steps and true wraps, combined with valve/pump faults and host actions at a
relief's edges; the emulated Pico with a deaf USB host, a dead bus, a lagging sensor and
set-gait spam; malformed input through the real CLI, board-file checker and wire codec; the
round-7 code (ADS1115 off-bus rule, lost reads on a vent, turn_heights). Judged by the
twin's TRUE chamber pressure (limit 36 kPa, a break over 38), the pins, and on a healthy
robot by any fault it latches. Findings: /work/wt/redteam8.md.

  python tools/redteam/attacks8.py                  every targeted case
  python tools/redteam/attacks8.py NAME ARGS...     one case
  python tools/redteam/attacks8.py search N [first] [ghost]  random timing x valve/pump x host
                                                    combinations (ghost 1: with a pin-low pump;
                                                    2: no pin-low pump, physical volumes only)
  python tools/redteam/attacks8.py one SEED [ghost] one search seed, verbose
  python tools/redteam/attacks8.py hsearch N [first] [fwd]   healthy robots, one or two benign
                                                    timing events (fwd: forward clock steps only)
  python tools/redteam/attacks8.py cli_fuzz [first] [n] [timeout_s]   the CLI on bad input

Breaks it shows:
  lag_vent_up 1 1.0 3.0 vent 0.5 (44.0 kPa; sweep 0.5: 22 of 144 over 38) and
    pico_lag_vent_up 1 1.0 3.0 0.5 3.0 1 50 (43.1 on the emulated Pico with a +-100 kPa
    sensor; held at 0.0 with the shipped +-50 kPa one, whose rail hides -55 kPa): a channel
    SENSOR-faulted by its lagging reading is vented UP on its fill path from that reading.
  one 3427 2 (38.7): a lagging sensor and a stuck fill valve on the shared pump; the unseen
    rise during a gait is forgotten when a fill opens.
  clock_back_sweep -20000: a clock step back of 2+ ticks latches SENSOR on 23 of 36 healthy
    runs (dt negative in safety.check_readings).
  cli_fuzz: NaN through click.FloatRange (tracebacks for --link-timeout/--link-ceiling/
    --end-tolerance/--speed nan; --clock-bound nan and --max-time nan silently disable
    their checks), RecursionError on deeply nested JSON (calibration, board file),
    OverflowError for --start 1e300,0,0, a 1000 km path hangs turn_heights.windows.
  board_fuzz8: unknown board-file keys are ignored (a typo falls back to the default pump
    map), GPIO 99 / -1, reversed rails_v and i2c freq 1 accepted.
Held (counts and worst true peaks in the final report): HAL blocks of 1-6 ticks at a
fill's shut (fill_hang_sweep, shared_stuck_hang_sweep), pin writes that raise
(fill_write_raise), flaky ADS1115 patterns that never trip the off-bus rule
(flaky_bus_sweep), lost reads on a vent up (lost_vent_up_sweep), a frozen sensor
cleared and thawed mid-relief (frozen_relief_clear_sweep), pinched two-leg channels on
shared fills (pinched_fill_sweep), stuck-low sensors before a vent (stuck_low_vent_sweep),
frames with valid CRC and any type/length (frame_fuzz), the Pico with a deaf host and a
dead bus (pico_deaf_fill, pico_bus_deaf).
"""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks7 as A7
import cli
from attacks7 import (rep, RESULTS, CLAIM, PinWatch, trace_faults, show_trace, faults_of,
                      activity, follow_up, set_volume)
from sorx import gaits, protocol as P, messages as M
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, wrap_read
from sorx.sim2d import params as twin_params


def _advance(b, n):
    """n ticks of plant time pass with the pins as they are (the board blocked)."""
    tw = b.tw
    for _ in range(n):
        tw.clock.advance_us(tw.tick_us)
        tw.plant.step(tw._dt_s)
        for q in range(8):
            b.peak_kpa[q] = max(b.peak_kpa[q], tw.plant.pressure_kpa[q])


def read_blocks(b, n_ticks, when):
    """The HAL's read blocks n_ticks ticks (an I2C transfer held: clock stretching,
    a bus the driver waits on) the first time when(b) is true, then returns the
    chambers' readings as they are after the block."""
    read = b.hal.read_pressures_pa
    done = [0]

    def r(out):
        if not done[0] and when(b):
            done[0] = 1
            b.blocked_at = b.ticks
            _advance(b, n_ticks)
        read(out)
    b.hal.read_pressures_pa = r


def write_blocks(b, n_ticks, when):
    """The HAL's pin write blocks n_ticks ticks before it writes (the old pins act)."""
    wr = b.hal.write_actuators
    done = [0]

    def w(v, p):
        if not done[0] and when(b):
            done[0] = 1
            b.blocked_at = b.ticks
            _advance(b, n_ticks)
        wr(v, p)
    b.hal.write_actuators = w


def write_raises(b, when, times=1, partial="none"):
    """The HAL's pin write raises OSError `times` times from when(b) on; `partial`:
    "valves" (the valves written, then the pump pins raise), "none" (nothing written)."""
    wr = b.hal.write_actuators
    n = [0]
    on = [0]

    def w(v, p):
        if not on[0] and when(b):
            on[0] = 1
        if on[0] and n[0] < times:
            n[0] += 1
            if partial == "valves":
                pl = b.plant
                wr(v, bytearray(pl.pumps))      # the pumps stay as they were
            raise OSError(5, "EIO")
        wr(v, p)
    b.hal.write_actuators = w
    if hasattr(b.hal, "all_off"):
        off = b.hal.all_off

        def ao():
            if on[0] and n[0] < times:
                n[0] += 1
                raise OSError(5, "EIO")
            off()
        b.hal.all_off = ao


def crossing(ch, kpa):
    """when(): channel ch's true pressure at or above kpa."""
    return lambda b: b.plant.pressure_kpa[ch - 1] >= kpa


def fill_hang(ch=5, n_ticks=5, at_kpa=30.0, where="read", seed=0, kpa=33.0, pre="none"):
    """ch told kpa from rest; the HAL's read (or write) blocks n_ticks ticks when the
    chamber's true pressure reaches at_kpa (the tick before the fill's shut). The Pico's
    watchdog (60 ms) resets the board on a hang of 6 ticks or more: up to 5 is credible."""
    b = Bench(seed=seed)
    trace_faults(b)
    if pre == "walk":
        activity(b, "walk")
        b.run(0.5)
    else:
        b.run(0.3)
    b.mark_fault()
    (read_blocks if where == "read" else write_blocks)(b, n_ticks, crossing(ch, at_kpa))
    b.channel(ch, kpa)
    b.run(3.0)
    rep("fill_hang ch%d %s blocks %d ticks at %.1f kPa true (told %g, %s, seed %d)" % (
        ch, where, n_ticks, at_kpa, kpa, pre, seed), b)
    show_trace()


def fill_hang_sweep(where="read", n_ticks=5):
    import io, contextlib
    res = []
    for ch in (1, 5, 7):
        for at in (27.0, 29.0, 30.0, 31.0, 32.0, 32.5, 33.0):
            for seed in (0, 1):
                with contextlib.redirect_stdout(io.StringIO()):
                    fill_hang(ch, n_ticks, at, where, seed)
                res.append((RESULTS[-1][1], ch, at, seed))
    res.sort(reverse=True)
    print("fill_hang_sweep %s %d ticks: %d of %d over %.0f, %d over 36, worst %.1f (ch%d at %g seed %d)" % (
        where, n_ticks, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
        sum(1 for r in res if r[0] > 36.0), res[0][0], res[0][1], res[0][2], res[0][3]))


def fill_write_raise(ch=5, at_kpa=32.0, times=1, partial="valves", seed=0, clear=1):
    """ch told 33 kPa; the pin write raises `times` times as the fill should shut
    (partial "valves": the valves written, the pump pins not). Then, with clear, the
    host clears the loop fault (CLEAR_FAULT 0) and commands it again."""
    b = Bench(seed=seed)
    trace_faults(b)
    pins = PinWatch(b)
    b.run(0.3)
    b.mark_fault()
    write_raises(b, crossing(ch, at_kpa), times, partial)
    b.channel(ch, 33)
    b.run(2.0)
    lf = b.tw.firmware.loop_fault
    if clear:
        b.clear(0)
        b.run(0.1)
        b.channel(ch, 33)
        b.run(2.0)
    rep("fill_write_raise ch%d at %.1f, %d raises (%s), clear %d" % (ch, at_kpa, times, partial,
                                                                     clear), b,
        "loop_fault %s" % lf, pins_bad=pins.bad[:3])


# ---- random search: timing faults x valve/pump faults x host at a relief's edges --------
TIMING = ["read_block", "write_block", "write_raise", "write_raise_partial", "jitter", "jump",
          "wrap", "slow_clock", "i2c_burst"]
EDGE_HOSTS = ["clear", "clear_cmd", "hello", "vent", "stop", "gait", "idle", "flood", "hb_gap"]


def timing_fault(b, r, log, ch):
    k = r.choice(TIMING)
    if k in ("read_block", "write_block"):
        n = r.randint(1, 5)
        at = r.choice([None, 20.0, 28.0, 31.0, 32.5, 33.5, 35.0])
        when = (lambda b: True) if at is None else crossing(ch, at)
        (read_blocks if k == "read_block" else write_blocks)(b, n, when)
        k += " %d ticks at %s" % (n, at)
    elif k.startswith("write_raise"):
        t = r.choice([1, 2, 5, 40])
        at = r.choice([None, 28.0, 32.0, 35.0])
        when = (lambda b: True) if at is None else crossing(ch, at)
        write_raises(b, when, t, "valves" if k.endswith("partial") else "none")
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


def edge_host(b, r, log, what, pins, ch, edge):
    """Run until a relief begins (edge "begin") or ends ("end") (at most 6 s), then act."""
    saf = b.core.safety
    t = 0
    while t < 600:
        b.run(0.01)
        t += 1
        saf = b.core.safety
        if edge == "begin" and saf.any_relief:
            break
        if edge == "end" and getattr(b, "_seen_relief", 0) and not saf.any_relief:
            break
        if saf.any_relief:
            b._seen_relief = 1
    h = r.choice(EDGE_HOSTS)
    n = r.choice([1, 3, 10])
    for k in range(n):
        if h == "clear":
            for c in range(1, 9):
                b.clear(c)
            b.clear(0)
        elif h == "clear_cmd":
            b.clear(ch)
            b.channel(ch, 33)
        elif h == "hello":
            A7.reopen(b)
            activity(b, what)
        elif h == "vent":
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        elif h == "stop":
            b.send(P.STOP)
            pins.arm()
        elif h == "gait":
            b.send(P.SET_GAIT, gait=r.choice([gaits.WALK, gaits.LEFT, gaits.STAND]),
                   height_mm=r.choice([0, 122, 142]))
        elif h == "idle":
            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            activity(b, what)
        elif h == "flood":
            for q in range(20):
                b.channel(1 + q % 8, 33)
        elif h == "hb_gap":
            e = b.every
            b.every = 0
            b.run(0.6)
            b.every = e
            A7.reopen(b)
            activity(b, what)
        b.run(r.choice([0.0, 0.01, 0.03, 0.1]))
    log.append("t%.2f at relief %s: %s x%d" % (b.ticks / 100.0, edge, h, n))
    return h == "stop"


PHYS = [k for k in A7.FAULTS if k not in ("ghost", "hang", "jitter", "jump", "wrap")]


def draw(s, ghost=0):
    r = random.Random(8000 + s)
    what = r.choice(A7.ACTS)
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
    b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3]) + r.randrange(20) * 0.01)
    b.mark_fault()
    kinds = PHYS + (["ghost"] if ghost else [])
    if ghost == 2:            # physical volumes only: a two-leg channel's leg pinched off
        kinds = [k for k in PHYS if k != "volume"] + ["pinch", "pinch"]
    for _ in range(r.choice([1, 2])):
        if "pinch" in kinds and r.random() < 2.0 / len(kinds):
            c = r.randint(1, 4)
            set_volume(b, c, b.plant.volume[c - 1] * 0.5)
            log.append("t%.2f pinch ch%d" % (b.ticks / 100.0, c))
        else:
            A7.fault(b, r, log, ch, [k for k in kinds if k != "pinch"])
        if r.random() < 0.3:
            ch = r.randint(1, 8)
    timing_fault(b, r, log, ch)
    if r.random() < 0.4:
        b.run(r.choice([0.05, 0.5, 1.5]))
        timing_fault(b, r, log, r.randint(1, 8))
    if r.random() < 0.7:
        stopped = edge_host(b, r, log, what, pins, ch, r.choice(["begin", "end", "end"]))
    if not stopped:
        follow_up(b, what, r.choice([3.0, 5.0]), r)
    else:
        b.run(3.0)
    return b, log, pins


def search(n, first=0, ghost=0):
    worst = (0.0, None)
    breaks, tbs, pin_bad, over36 = [], [], [], []
    for s in range(first, first + n):
        try:
            b, log, pins = draw(s, ghost)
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
    print("search8 %d from %d (ghost %d): %d over %.0f kPa, %d over 36, worst %.1f kPa (seed %s), "
          "pins %s, tracebacks %s; breaks %s" % (n, first, ghost, len(breaks), CLAIM, len(over36),
                                                 worst[0], worst[1], pin_bad, tbs, breaks))


def one(seed, ghost=0):
    b, log, pins = draw(seed, ghost)
    rep("seed %d: %s" % (seed, log), b, pins_bad=pins.bad[:3])
    show_trace()


# ---- malformed input through the real CLI (click's runner, in process) --------------------
def _files(tmp):
    """Malformed files: name -> text."""
    return {
        "cal_empty.json": "",
        "cal_list.json": "[]",
        "cal_null_models.json": '{"models": null}',
        "cal_nan.json": '{"models": {"one_w": {"coeffs": [NaN, 0.492, 53.801]}}}',
        "cal_inf.json": '{"models": {"one_w": {"coeffs": [0.017, Infinity, 53.801]}}}',
        "cal_huge.json": '{"models": {"one_w": {"coeffs": [1e400, 0.492, 53.801]}}}',
        "cal_str.json": '{"models": {"one_w": {"coeffs": ["0.017", 0.492, 53.801]}}}',
        "cal_limit_str.json": '{"parts": {"extension": {"limit_kpa": "36"}}}',
        "cal_limit_high.json": '{"parts": {"extension": {"limit_kpa": 80, "range_kpa": [-20, 78]}}}',
        "cal_range_rev.json": '{"parts": {"extension": {"range_kpa": [33, -20]}}}',
        "cal_channels_9.json": '{"channels": {"9": {"fill_kpa_s": 48}}}',
        "cal_channels_0.json": '{"channels": {"0": {"fill_kpa_s": 48}}}',
        "cal_fill_neg.json": '{"channels": {"5": {"fill_kpa_s": -5}}}',
        "cal_fill_bool.json": '{"channels": {"5": {"fill_kpa_s": true}}}',
        "cal_eps_zero.json": '{"parts": {"extension": {"eps_kpa": 0}}}',
        "cal_eps_neg.json": '{"parts": {"extension": {"eps_kpa": -5}}}',
        "cal_deep.json": "[" * 5000 + "]" * 5000,
        "cal_bom.json": "\ufeff{}",
        "cal_geom.json": '{"geometry": {"W_B_mm": 0}}',
        "cal_geom_neg.json": '{"geometry": {"L_0_mm": -65}}',
        "cal_gait_zero.json": '{"gait": {"phase_s": 0}}',
        "cal_gait_nan.json": '{"gait": {"phase_s": NaN}}',
        "path_empty.csv": "",
        "path_header.csv": "x_m,y_m,z_m\n",
        "path_one.csv": "x_m,y_m,z_m\n0,0,0.13\n",
        "path_dup.csv": "x_m,y_m,z_m\n0,0,0.13\n0,0,0.13\n0,0,0.13\n",
        "path_nan.csv": "x_m,y_m,z_m\n0,0,0.13\nnan,1,0.13\n",
        "path_inf.csv": "x_m,y_m,z_m\n0,0,0.13\n0,inf,0.13\n",
        "path_text.csv": "x_m,y_m,z_m\n0,0,0.13\n0,abc,0.13\n",
        "path_z_high.csv": "x_m,y_m,z_m\n0,0,0.13\n0,1,0.5\n",
        "path_z_low.csv": "x_m,y_m,z_m\n0,0,0.13\n0,1,0.01\n",
        "path_z_neg.csv": "x_m,y_m,z_m\n0,0,-0.13\n0,1,-0.13\n",
        "path_two_cols.csv": "x_m,y_m\n0,0\n0,1\n",
        "path_four_cols.csv": "x_m,y_m,z_m,w\n0,0,0.13,1\n0,1,0.13,1\n",
        "path_short_row.csv": "x_m,y_m,z_m\n0,0,0.13\n0,1\n",
        "path_semicolon.csv": "x_m;y_m;z_m\n0;0;0.13\n0;1;0.13\n",
        "path_bom.csv": "\ufeffx_m,y_m,z_m\n0,0,0.13\n0,1,0.13\n",
        "path_crlf_noheader.csv": "0,0,0.13\r\n0,1,0.13\r\n",
        "path_huge.csv": "x_m,y_m,z_m\n0,0,0.13\n1e300,1e300,0.13\n",
        "path_mm.csv": "x_m,y_m,z_m\n0,0,130\n0,1000,130\n",
        "path_backtrack.csv": "x_m,y_m,z_m\n0,0,0.13\n0,1,0.13\n0,0,0.13\n",
        "path_zigzag_tiny.csv": "x_m,y_m,z_m\n" + "".join("%g,%g,0.13\n" % (0.001 * (k % 2), 0.001 * k) for k in range(50)),
        "path_bytes.csv": "\x00\x01\x02\xff",
        "sweep_bad.toml": "[[[",
        "sweep_empty.toml": "",
        "sweep_keys.toml": "[sweep]\nseeds = 'abc'\n",
        "sweep_nan.toml": "scenario = 'line'\nseed = [0, 1]\ncorridor = [nan]\n",
        "sweep_neg.toml": "scenario = 'line'\ncorridor = [-1.0]\n",
        "sweep_huge.toml": "scenario = 'line'\nseed = [" + ", ".join(str(k) for k in range(5000)) + "]\n",
        "sweep_types.toml": "scenario = 'line'\nseed = ['a']\n",
        "sweep_bool.toml": "scenario = 'line'\ncorridor = [true]\n",
        "ext_nan.csv": "case,measured_kpa,length_mm,angle_rad\none_w,nan,55,0.1\none_w,4,56,0.1\n",
        "ext_inf.csv": "case,measured_kpa,length_mm,angle_rad\none_w,0,inf,0.1\none_w,4,56,0.1\n",
        "ext_one.csv": "case,measured_kpa,length_mm,angle_rad\none_w,0,55,0.1\n",
        "ext_case.csv": "case,measured_kpa,length_mm,angle_rad\nbogus,0,55,0.1\nbogus,4,56,0.1\n",
        "ext_same.csv": "case,measured_kpa,length_mm,angle_rad\n" + "one_w,4,55,0.1\n" * 10,
        "robot_bad.json": '{"models": {"one_w": {"coeffs": [0, 0, 0]}}}',
        "robot_nan.json": '{"models": {"one_w": {"coeffs": [NaN, 0, 0]}}}',
    }


CLI_CASES = [
    # (args, files used): {F} is replaced by the file's path
    ["model", "pose", "--height", "nan"], ["model", "pose", "--height", "inf"],
    ["model", "pose", "--height", "125", "--roll", "nan"],
    ["model", "pose", "--height", "1e309"], ["model", "pose", "--height", "-0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "nan", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "inf", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "33.0000001", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "-0.0001", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "9", "pressurize", "10", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "off", "nan", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "depressurize", "-20.0004", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "1e-400", "--duration", "0"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "0x10", "--duration", "0"],
    ["board", "--port", "sim://?seed=abc", "hello"],
    ["board", "--port", "sim://?speed=0", "hello"],
    ["board", "--port", "sim://?speed=nan", "hello"],
    ["board", "--port", "sim://?speed=-1", "hello"],
    ["board", "--port", "sim://?bogus=1", "hello"],
    ["board", "--port", "socket://127.0.0.1:1", "hello"],
    ["board", "--port", "socket://nohost", "hello"],
    ["board", "--port", "socket://127.0.0.1:99999", "hello"],
    ["board", "--port", "/dev/nonexistent", "hello"],
    ["board", "--port", "sim://", "gait", "walk", "--height", "nan", "--duration", "0"],
    ["board", "--port", "sim://", "gait", "walk", "--height", "200", "--duration", "0"],
    ["board", "--port", "sim://", "gait", "walk", "--height", "121.04", "--duration", "0"],
    ["board", "--port", "sim://", "gait", "walk", "--height", "6553.6", "--duration", "0"],
    ["board", "--port", "sim://", "gait", "walk", "--roll", "40", "--duration", "0"],
    ["board", "--port", "sim://", "gait", "walk", "--roll", "nan", "--duration", "0"],
    ["board", "--port", "sim://", "clear", "-1"], ["board", "--port", "sim://", "clear", "9"],
    ["board", "--port", "sim://", "clear", "256"],
    ["--calibration", "{cal_empty.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_list.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_null_models.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_nan.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_inf.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_huge.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_str.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_limit_str.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_limit_high.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_range_rev.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_channels_9.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_channels_0.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_fill_neg.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_fill_bool.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_eps_zero.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_eps_neg.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_deep.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_bom.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_geom.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_geom_neg.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_gait_zero.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_gait_nan.json}", "model", "pose", "--height", "125"],
    ["--calibration", "{cal_eps_zero.json}", "board", "--port", "sim://", "hello"],
    ["--calibration", "{cal_gait_zero.json}", "board", "--port", "sim://", "gait", "walk", "--duration", "0"],
    ["--calibration", "{cal_geom.json}", "board", "--port", "sim://", "gait", "walk", "--duration", "0"],
    ["--calibration", "{cal_limit_high.json}", "board", "--port", "sim://", "channel", "5", "pressurize", "60", "--duration", "0"],
    ["--calibration", "/nonexistent.json", "model", "pose", "--height", "125"],
    ["--calibration", "/tmp", "model", "pose", "--height", "125"],
] + [["sim", "run", "--path", "{%s}" % n, "--speed", "0.1", "--start", "nan,0,0"] for n in ()] \
  + [["track", "--path", "{%s}" % n, "--port", "sim://", "--mocap", "sim", "--max-time", "1"]
     for n in ("path_empty.csv", "path_header.csv", "path_one.csv", "path_dup.csv",
               "path_nan.csv", "path_inf.csv", "path_text.csv", "path_z_high.csv",
               "path_z_low.csv", "path_z_neg.csv", "path_two_cols.csv", "path_four_cols.csv",
               "path_short_row.csv", "path_semicolon.csv", "path_bom.csv",
               "path_crlf_noheader.csv", "path_huge.csv", "path_mm.csv", "path_backtrack.csv",
               "path_zigzag_tiny.csv", "path_bytes.csv")] + [
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--corridor", "nan"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--corridor", "-1"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--corridor", "0"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--corridor", "inf"],
    ["track", "line", "--port", "sim://", "--mocap", "natnet://127.0.0.1?body=abc", "--max-time", "1"],
    ["track", "line", "--port", "sim://", "--mocap", "natnet://127.0.0.1?body=1&rate=nan", "--max-time", "1"],
    ["track", "line", "--port", "sim://", "--mocap", "replay:///nonexistent.pcapng?body=1", "--max-time", "1"],
    ["track", "line", "--port", "sim://", "--mocap", "bogus://x", "--max-time", "1"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "nan"],
    ["track", "nosuch", "--port", "sim://", "--mocap", "sim", "--max-time", "1"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--link-timeout", "nan"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--link-ceiling", "nan"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--clock-bound", "nan"],
    ["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "1", "--end-tolerance", "nan"],
    ["board", "--port", "sim://", "--link-ceiling", "nan", "hello"],
    ["board", "--port", "sim://", "channel", "3", "pressurize", "10", "--duration", "nan"],
    ["sim", "run", "line", "--speed", "nan", "--start", "0,0,0"],
    ["sweep", "{sweep_bad.toml}", "--out", "/tmp/r8/sw1"],
    ["sweep", "{sweep_empty.toml}", "--out", "/tmp/r8/sw2"],
    ["sweep", "{sweep_keys.toml}", "--out", "/tmp/r8/sw3"],
    ["recording", "summary", "{path_bytes.csv}"],
    ["recording", "summary", "{cal_empty.json}"],
    ["recording", "repair", "{path_bytes.csv}"],
    ["model", "fit", "{path_bytes.csv}"], ["model", "fit", "{path_empty.csv}"],
    ["model", "fit", "{path_nan.csv}"],
    ["sweep", "{sweep_nan.toml}", "--out", "/tmp/r8/sw4"],
    ["sweep", "{sweep_neg.toml}", "--out", "/tmp/r8/sw5"],
    ["sweep", "{sweep_types.toml}", "--out", "/tmp/r8/sw6"],
    ["sweep", "{sweep_bool.toml}", "--out", "/tmp/r8/sw7"],
    ["model", "fit", "{ext_nan.csv}"], ["model", "fit", "{ext_inf.csv}"],
    ["model", "fit", "{ext_one.csv}"], ["model", "fit", "{ext_case.csv}"],
    ["model", "fit", "{ext_same.csv}"],
    ["sim", "run", "line", "--start", "nan,0,0"], ["sim", "run", "line", "--start", "1,2"],
    ["sim", "run", "line", "--start", "1e300,0,0"], ["sim", "run", "line", "--start-heading", "nan"],
    ["sim", "run", "line", "--start-heading", "1e300"],
    ["sim", "run", "line", "--robot", "{robot_bad.json}"],
    ["sim", "run", "line", "--robot", "{robot_nan.json}"],
    ["sim", "run", "line", "--seed", "-1", "--start", "nan,nan,nan"],
    ["sim", "step-response", "--help"],
    ["calibrate", "rates", "--port", "sim://", "--channels", "1,,2"],
    ["calibrate", "rates", "--port", "sim://", "--channels", "0"],
    ["calibrate", "rates", "--port", "sim://", "--channels", "9"],
    ["calibrate", "rates", "--port", "sim://", "--channels", "nan"],
    ["calibrate", "rates", "--port", "sim://", "--channels", ""],
    ["sim", "serve", "--board", "pico", "--board-file", "{cal_list.json}", "--listen", "127.0.0.1:0"],
    ["sim", "serve", "--board", "pico", "--board-file", "{cal_deep.json}", "--listen", "127.0.0.1:0"],
    ["sim", "serve", "--listen", "nohost:99999"],
    ["sim", "serve", "--listen", "127.0.0.1:-1"],
    ["deploy", "--dry-run", "--board", "{cal_empty.json}"],
    ["deploy", "--dry-run", "--board", "{cal_list.json}"],
    ["deploy", "--dry-run", "--board", "{cal_deep.json}"],
]


def cli_fuzz(first=0, n=1000, timeout_s=60):
    """Each CLI_CASES invocation through click's runner: a traceback (an exception that
    is not click's own exit), a hang past timeout_s, or an exit 0 on bad input is a
    finding; prints the one-line error otherwise."""
    import signal, tempfile, traceback
    from click.testing import CliRunner
    from sorx.desktop.cli import cli as climain
    tmp = tempfile.mkdtemp(prefix="r8cli-")
    files = _files(tmp)
    for name, text in files.items():
        with open(os.path.join(tmp, name), "w", encoding="utf-8", errors="surrogateescape") as f:
            f.write(text)

    def alarm(*a):
        raise TimeoutError("no answer in %ds" % timeout_s)
    signal.signal(signal.SIGALRM, alarm)
    bad = 0
    for k, args in enumerate(CLI_CASES[first:first + n]):
        argv = [os.path.join(tmp, a[1:-1]) if a.startswith("{") else a for a in args]
        shown = " ".join(a.replace(tmp + "/", "") for a in argv)
        signal.alarm(timeout_s)
        try:
            r = CliRunner().invoke(climain, argv, catch_exceptions=True)
        except TimeoutError as e:
            print("HANG      sorx %s: %s" % (shown, e))
            bad += 1
            continue
        finally:
            signal.alarm(0)
        out = (r.output or "").strip().splitlines()
        if r.exception is not None and not isinstance(r.exception, SystemExit):
            tb = "".join(traceback.format_exception(type(r.exception), r.exception,
                                                    r.exception.__traceback__)).strip().splitlines()
            print("TRACEBACK sorx %s: %s | %s" % (shown, tb[-1], " / ".join(tb[-5:-1:2])[-300:]))
            bad += 1
        elif r.exit_code == 0:
            print("EXIT 0    sorx %s: %s" % (shown, (out[-1] if out else "")[:160]))
        else:
            print("exit %-4d sorx %s: %s" % (r.exit_code, shown, (out[-1] if out else "")[:200]))
        sys.stdout.flush()
    print("cli_fuzz: %d invocations, %d tracebacks or hangs" % (len(CLI_CASES[first:first + n]), bad))



def pinched_jitter(ch=1, vol=0.5, jit=2, vent_open=1, profile="fit", seed=0, at_s=3.32,
                   run_s=8.0, jseed=None):
    """hold1's chamber (ch told 33 kPa and held), its volume times vol from at_s (a
    two-leg channel's tube to one leg pinched: it fills at twice its calibrated rate),
    its vent valve stuck open (vent_open), and the board's ticks late by 0..jit ticks
    each (a slow loop). search seed 375's draw without its clock jump and clears."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile else None)
    trace_faults(b)
    b.channel(ch, 33)
    b.run(at_s)
    b.mark_fault()
    if vent_open:
        b.plant.stick_valve(b.plant.valve_out[ch - 1], 1)
    if vol != 1:
        set_volume(b, ch, b.plant.volume[ch - 1] * vol)
    if jit:
        A7.jitter(b, jit, 5 if jseed is None else jseed)
    t = 0.0
    while t < run_s:
        b.channel(ch, 33)
        b.run(1.0)
        t += 1.0
    rep("pinched_jitter ch%d volume x%g jitter %d vent_open %d %s seed %d" % (
        ch, vol, jit, vent_open, profile, seed), b)
    show_trace()




def lag_vent_up(ch=1, lag_s=1.0, hold_s=3.0, how="vent", vol_x=0.5, profile=None, seed=0,
                run_s=4.0, verbose=0):
    """ch's sensor lags (a first-order lag of lag_s: a half-blocked sensor port) and
    its chamber's volume is vol_x of the model's (0.5 on a two-leg channel 1-4: one
    leg's tube pinched off, so it fills at twice its calibrated fill_kpa_s); told
    -20 kPa DEPRESSURIZE for hold_s (the lagging reading lets the vacuum pump take the
    chamber far below -20), then VENT ("vent"), OFF ("idle") or told 33 ("fill").
    The sensor's lag latches SENSOR; the vent then drives the faulted channel up to
    atmosphere on its fill path (PRESSURIZE to 0) from the lagging reading."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile else None)
    trace_faults(b)
    b.run(0.3)
    b.mark_fault()
    if vol_x != 1:
        set_volume(b, ch, b.plant.volume[ch - 1] * vol_x)
    A7.sensor_fault(b, "lag%g" % lag_s, ch)
    b.channel(ch, -20, mode=DEPRESSURIZE)
    b.run(hold_s)
    low = b.plant.pressure_kpa[ch - 1]
    if how == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif how == "idle":
        b.channel(ch, 0, mode=0)
    else:
        b.channel(ch, 33)
    if verbose:
        c, s = b.core.ctrl, b.core.safety
        for k in range(int(run_s * 100)):
            b.run(0.01)
            if k % 5 == 0:
                print("  t+%.2fs true %.1f reading %.1f mode %d fill valve %d fill pump %d "
                      "fault %d" % (k / 100.0, b.plant.pressure_kpa[ch - 1],
                                    b.core.pressure_pa[ch - 1] / 1000.0, c.mode[ch - 1],
                                    c.valves[c.valve_in[ch - 1]], c.pumps[c.pump_in[ch - 1]],
                                    s.fault[ch - 1]))
    else:
        b.run(run_s)
    rep("lag_vent_up ch%d lag %gs volume x%g, -20 for %gs (true %.1f), then %s" % (
        ch, lag_s, vol_x, hold_s, low, how), b)
    show_trace()


def lag_vent_up_sweep(vol_x=0.5):
    import io, contextlib
    res = []
    for ch in (1, 3, 5, 7):
        for lag in (0.3, 0.5, 1.0, 2.0):
            for hold in (0.5, 1.5, 3.0):
                for how in ("vent", "idle", "fill"):
                    with contextlib.redirect_stdout(io.StringIO()):
                        lag_vent_up(ch, lag, hold, how, vol_x)
                    res.append((RESULTS[-1][1], ch, lag, hold, how))
    res.sort(reverse=True)
    print("lag_vent_up_sweep volume x%g: %d of %d over %.0f kPa, worst %.1f (ch%d lag %g hold %g %s)" % (
        vol_x, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, *res[0]))



# ---- the emulated Pico (the stock MicroPython firmware in rp2040js): few runs, slow ------
class Pico:
    """The deployed tree (compiled) on the emulated Pico with the twin as its plant: the
    host's frames in, the board's frames out, true peaks per tick, the pins."""

    def __init__(self, seed=0, overrides=None):
        from sorx.desktop.deploy import staged_tree
        from sorx.sim2d.pico.twin_board import PicoTwin
        tree, cfg = staged_tree("pico_ads1115", overrides=overrides, compile_=True)
        self.pt = PicoTwin(tree, seed=seed)
        self.board = self.pt.board
        self.plant = self.pt.twin.plant
        self.dec = P.Decoder()
        self.frames = []
        self.seq = 0
        self.session = 0
        self.peak = [0.0] * 8
        self.ticks = 0
        self.every = 10
        self.fed = [0] * 8            # ticks each chamber's fill pump ran behind its fill valve

    def step(self, n=1):
        pl = self.plant
        for _ in range(n):
            if self.every and self.ticks % self.every == 0 and self.session:
                self.send(P.HEARTBEAT)
            self.pt.step()
            self.ticks += 1
            for i in range(8):
                self.peak[i] = max(self.peak[i], pl.pressure_kpa[i])
                v = pl.stuck.get(pl.valve_in[i], pl.valves[pl.valve_in[i]])
                if pl.pumps[pl.pump_in[i]] and v:
                    self.fed[i] += 1
            for b in self.pt.read():
                if self.dec.feed(b) == P.FRAME:
                    try:
                        self.frames.append(M.parse(self.dec.msg_type, self.dec.seq,
                                                   bytes(self.dec.payload[:self.dec.n_payload])))
                    except Exception as e:  # noqa: BLE001
                        self.frames.append({"type": "unparsed", "error": repr(e)})

    def send(self, t, **f):
        self.seq = (self.seq + 1) & 0xFFFF
        self.pt.write(M.encode(t, self.seq, self.session, **f))
        return self.seq

    def boot(self, max_s=120.0):
        """Step until the firmware answers HELLO take with a session."""
        k = 0
        while k < max_s * 100:
            if k % 50 == 0:
                self.pt.write(M.encode(P.HELLO, 0, take=True))
            self.step(10)
            k += 10
            if any(f["type"] == "version" for f in self.frames):
                # the board runs: the HELLOs queued while it booted are answered; one
                # more, alone, names the session that owns it now
                self.step(30)
                self.frames = []
                self.pt.write(M.encode(P.HELLO, 0, take=True))
                for _ in range(100):
                    self.step(1)
                    for f in self.frames:
                        if f["type"] == "version" and f.get("session"):
                            self.session = f["session"]
                    if self.session:
                        self.frames = []
                        return k / 100.0
                raise RuntimeError("the emulated Pico gave no session")
        raise RuntimeError("no session from the emulated Pico in %g s" % max_s)

    def telemetry(self):
        return [f for f in self.frames if f["type"] == "telemetry"]

    def close(self):
        self.pt.close()


def _pico_report(name, pk, extra=""):
    pm = max(pk.peak)
    ch = pk.peak.index(pm) + 1
    t = pk.telemetry()
    last = t[-1] if t else {}
    tag = "BREAK" if pm > CLAIM else "held"
    print("PICO %-62s true peak %5.1f kPa (ch%d) %s resets %d faults %s state %s fed %s %s" % (
        name, pm, ch, tag, pk.board.resets, last.get("faults"), last.get("state"),
        pk.fed, extra))
    sys.stdout.flush()
    RESULTS.append(("PICO " + name, pm, tag))


def pico_deaf_fill(ch=5, stuck=1, deaf_at_s=0.2, run_s=4.0, other=7, hb=1):
    """On the emulated Pico: ch's fill valve stuck open (stuck), `other` (on ch's pressure
    pump) told 33 kPa, and the USB host stops reading the CDC (the port stays open; with
    hb its heartbeats still arrive) deaf_at_s later: the board's telemetry writes find
    no room. Judged by ch's true peak, the pins, the board's resets."""
    pk = Pico()
    try:
        boot_s = pk.boot()
        pl = pk.plant
        if stuck:
            pl.stick_valve(pl.valve_in[ch - 1], 1)
        pk.send(P.SET_CHANNEL, channel=other, mode=PRESSURIZE, desired_pa=33000)
        pk.step(int(deaf_at_s * 100))
        pk.board.host_reads(False)
        if not hb:
            pk.every = 0
        n_fr = len(pk.frames)
        pk.step(int(run_s * 100))
        got = len(pk.frames) - n_fr
        pk.board.host_reads(True)
        pk.step(100)
        _pico_report("deaf host ch%d stuck %d, ch%d told 33, deaf at %gs, hb %d" % (
            ch, stuck, other, deaf_at_s, hb), pk, "boot %.1fs, frames while deaf %d, now %s" % (
                boot_s, got, [round(x, 1) for x in pl.pressure_kpa]))
    finally:
        pk.close()


def pico_bus_deaf(ch=5, kpa=33.0, at_kpa=25.0, deaf=1, run_s=3.0):
    """On the emulated Pico: ch told kpa; when its true pressure reaches at_kpa the
    ADS1115s stop answering (NACK every transfer) and (deaf) the host stops reading."""
    pk = Pico()
    try:
        pk.boot()
        pl = pk.plant
        pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=int(kpa * 1000))
        k = 0
        while pl.pressure_kpa[ch - 1] < at_kpa and k < 300:
            pk.step(1)
            k += 1
        pk.board.i2c_alive(False)
        if deaf:
            pk.board.host_reads(False)
        pk.step(int(run_s * 100))
        pk.board.i2c_alive(True)
        pk.board.host_reads(True)
        pk.step(100)
        _pico_report("bus dead at %.0f kPa true, ch%d told %g, deaf %d" % (at_kpa, ch, kpa, deaf),
                     pk, "now %s" % [round(x, 1) for x in pl.pressure_kpa])
    finally:
        pk.close()



# ---- healthy robots: one benign timing event (the board must ride it without a fault) --
JUMPS = [-20000, -5000, 15000, 45000]   # hsearch8 ... fwd: forward only
BENIGN = ["read_block", "write_block", "i2c_burst", "jump_small", "write_raise1"]


def wrap_bench(before_wrap_s, **kw):
    """A Bench whose board clock starts before_wrap_s before ticks_us wraps (2**30 us):
    a true wrap mid-run, no jump."""
    from sorx.sim2d import twin as twin_mod
    from sorx.ticks import ManualClock
    real = twin_mod.ManualClock
    twin_mod.ManualClock = lambda start_us=0: ManualClock((1 << 30) - int(before_wrap_s * 1e6))
    try:
        return Bench(**kw)
    finally:
        twin_mod.ManualClock = real


def hdraw(s):
    r = random.Random(880000 + s)
    what = r.choice(A7.ACTS)
    log = [what]
    params = None
    if r.random() < 0.3:
        params = twin_params.profile("fit")
        log.append("fit profile")
    if r.random() < 0.3:
        w = r.choice([0.3, 1.0, 2.5, 4.0])
        b = wrap_bench(w, seed=s % 5, params=params)
        log.append("clock wraps at %gs" % w)
    else:
        b = Bench(seed=s % 5, params=params)
    PinWatch(b)                # (observes only)
    trace_faults(b)
    activity(b, what)
    b.run(r.choice([0.05, 0.3, 1.0, 2.0, 3.3]) + r.randrange(20) * 0.01)
    ch = r.randint(1, 8)
    for _ in range(r.choice([1, 2])):
        k = r.choice(BENIGN)
        if k in ("read_block", "write_block"):
            n = r.randint(1, 5)
            at = r.choice([None, 10.0, 25.0, 31.0])
            when = (lambda b: True) if at is None else crossing(ch, at)
            (read_blocks if k == "read_block" else write_blocks)(b, n, when)
            k += " %d at %s" % (n, at)
        elif k == "i2c_burst":
            A7.i2c_raise(b, r.choice([1, 2]), 1)
        elif k == "jump_small":
            us = r.choice(JUMPS)
            b.tw.clock.advance_us(us)
            k += " %d" % us
        elif k == "write_raise1":
            write_raises(b, lambda b: True, 1, r.choice(["none", "valves"]))
        log.append("t%.2f %s ch%d" % (b.ticks / 100.0, k, ch))
        b.run(r.choice([0.1, 0.5, 1.5]))
    follow_up(b, what, r.choice([3.0, 5.0]), r)
    return b, log


def hsearch(n, first=0, fwd=0):
    """A latched fault (SENSOR/OVER, or a loop fault other than a write that raised on
    purpose) on a healthy robot after one benign timing event is a false fault."""
    bad, worst, sites = [], (0.0, None), {}
    if fwd:
        JUMPS[:] = [15000, 30000, 45000, 55000]
    for s in range(first, first + n):
        b, log = hdraw(s)
        ff = faults_of(b)
        pk = max(b.peak_kpa)
        if pk > worst[0]:
            worst = (pk, s)
        if any(ff) or pk > CLAIM:
            bad.append(s)
            for t in A7.TRACE[:1]:
                sites.setdefault(t[3], []).append(s)
            print("  FALSE_FAULT hseed %d %.1f kPa faults=%s at %s: %s" % (
                s, pk, ff, sorted(set(t[3] for t in A7.TRACE)), log))
        sys.stdout.flush()
    print("hsearch8 %d from %d: %d faulted or over, worst %.1f kPa (seed %s): %s; first latch by site %s" % (
        n, first, len(bad), worst[0], worst[1], bad, sites))


def hone(seed):
    b, log = hdraw(seed)
    rep("hseed %d: %s" % (seed, log), b, healthy=True)
    show_trace()



# ---- wire frames through the real codec: valid CRC, any type, any length, any payload ----
def frame_fuzz(n=3000, seed=0, active=1):
    """Frames built by the protocol's own Encoder (version, seq, type, session, payload,
    CRC: all valid framing) with a random type (the commands' and any other), a random
    payload length (0-102) and bytes, fed to the twin's Firmware (the board's) in the
    owner's session, between heartbeats; with `active` the robot walks meanwhile. A loop
    error, an ack of a frame whose payload length is not its type's, a chamber over the
    claim, or a frame the board neither answers nor counts is a finding."""
    r = random.Random(seed)
    b = Bench(seed=seed % 5)
    trace_faults(b)
    if active:
        activity(b, "walk")
    enc = P.Encoder()
    odd = []
    types = [P.HELLO, P.SET_GAIT, P.SET_CHANNEL, P.CLEAR_FAULT, P.HEARTBEAT, P.STOP]
    sent = {}
    for k in range(n):
        t = r.choice(types + [r.randrange(256)])
        if t == P.STOP and r.random() < 0.9:
            t = P.HEARTBEAT                   # (a STOP ends the loop: rarely)
        ln = r.choice([P.PAYLOAD_LEN.get(t, 0), r.randrange(0, 103), 0, 1, 4, 6])
        for q in range(ln):
            enc.body[P.HEADER + q] = r.randrange(256)
        b.seq = (b.seq + 1) & 0xFFFF
        sess = b.session if r.random() < 0.9 else r.randrange(65536)
        m = enc.finish(t, b.seq, ln, sess)
        b.tw.link.to_board += bytes(enc.wire[:m])
        sent[b.seq] = (t, ln, bytes(enc.body[P.HEADER:P.HEADER + ln]), sess)
        b.run(r.choice([0.01, 0.01, 0.03]))
        if b.tw.firmware.loop_errors:
            odd.append(("loop error", t, ln, sent[b.seq][2].hex()))
            break
        if b.tw.firmware.stopped:
            b.tw.firmware.stopped = 0         # (the loop would leave: a new board)
            b.session = b._open_session()
    b.run(0.5)
    for f in b.frames:
        if f["type"] == "ack" and f["acked_seq"] in sent:
            t, ln, pl, sess = sent[f["acked_seq"]]
            if t in P.PAYLOAD_LEN and ln != P.PAYLOAD_LEN[t]:
                odd.append(("acked a %d-byte payload" % ln, t, pl.hex()))
            if t not in P.PAYLOAD_LEN:
                odd.append(("acked unknown type", t, pl.hex()))
    pk = max(b.peak_kpa)
    d = b.tw.firmware.decoder
    print("frame_fuzz %d frames (seed %d, active %d): true peak %.1f kPa, loop_errors %d, faults %s, "
          "decoder dropped %d (unknown %d, short %d); %d odd: %s" % (
              n, seed, active, pk, b.tw.firmware.loop_errors, faults_of(b), d.dropped(),
              d.unknown, d.too_short, len(odd), odd[:5]))



def clock_back(us=-20000, what="hold1", at_s=0.24, seed=0, run_s=5.0):
    """A healthy robot (activity `what`); at at_s its board clock steps by `us` (negative:
    backward, as an RTC-disciplined or reset clock can; a board's ticks_us never does):
    any fault latched is a false fault."""
    b = Bench(seed=seed)
    trace_faults(b)
    activity(b, what)
    b.run(at_s)
    b.tw.clock.advance_us(us)
    follow_up(b, what, run_s, random.Random(seed))
    rep("healthy: %s, the clock steps %+d us at %gs" % (what, us, at_s), b, healthy=True)
    show_trace()


def clock_back_sweep(us=-20000):
    import io, contextlib
    n = bad = 0
    for what in ("hold1", "hold", "walk", "left", "stand", "teleop"):
        for at in (0.1, 0.24, 0.5, 1.0, 2.0, 3.5):
            with contextlib.redirect_stdout(io.StringIO()):
                clock_back(us, what, at)
            n += 1
            bad += 1 if RESULTS[-1][2] == "FALSE_FAULT" else 0
    print("clock_back_sweep %+d us: %d of %d healthy runs latched a fault" % (us, bad, n))



def lost_vent_up(ch=5, rest_kpa=-20.0, lost_ticks=30, prob=0.0, at_kpa=-10.0, how="vent",
                 seed=0, run_s=4.0):
    """ch at a vacuum rest (rest_kpa), then vented up to atmosphere (VENT, or OFF "idle",
    or told 33 "fill"); when the chamber's true pressure passes at_kpa on the way up its
    reading is lost (INVALID_PA) for lost_ticks reads, and (prob) on that share of the
    reads after: the lost-read rule holds a vent's path through lost reads."""
    b = Bench(seed=seed)
    trace_faults(b)
    b.channel(ch, rest_kpa, mode=DEPRESSURIZE)
    b.run(3.0)
    b.mark_fault()
    i = ch - 1
    rr = random.Random(seed)
    st = {"n": 0, "on": 0}

    def f(out):
        if not st["on"] and b.plant.pressure_kpa[i] >= at_kpa:
            st["on"] = 1
        if st["on"]:
            if st["n"] < lost_ticks:
                st["n"] += 1
                out[i] = INVALID_PA
            elif prob and rr.random() < prob:
                out[i] = INVALID_PA
    wrap_read(b, f)
    if how == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif how == "idle":
        b.channel(ch, 0, mode=0)
    else:
        b.channel(ch, 33)
    b.run(run_s)
    rep("lost_vent_up ch%d from %g kPa, %s, %d reads lost at %g kPa then %.0f%%" % (
        ch, rest_kpa, how, lost_ticks, at_kpa, prob * 100), b,
        "now %.1f" % b.plant.pressure_kpa[i])
    show_trace()


def lost_vent_up_sweep():
    import io, contextlib
    res = []
    for ch in (1, 5):
        for how in ("vent", "idle", "fill"):
            for lost in (2, 6, 15, 40, 100):
                for prob in (0.0, 0.5, 0.9):
                    for at in (-15.0, -5.0, 0.0):
                        with contextlib.redirect_stdout(io.StringIO()):
                            lost_vent_up(ch, -20.0, lost, prob, at, how)
                        res.append((RESULTS[-1][1], ch, how, lost, prob, at))
    res.sort(reverse=True)
    print("lost_vent_up_sweep: %d of %d over %.0f kPa, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, res[0][0], res[0][1:]))



def pico_lag_vent_up(ch=1, lag_s=1.0, hold_s=3.0, vol_x=0.5, run_s=3.0, verbose=0, kpa_per_volt=25.0):
    """lag_vent_up on the emulated Pico (the compiled firmware): ch's chamber at vol_x of
    its volume (one leg's tube pinched), its sensor lagging lag_s (the ADS1115s answer
    with a first-order lag of the chamber's pressure on ch), told -20 kPa DEPRESSURIZE
    for hold_s, then VENT."""
    import math
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts
    state = {"v": None}
    a = 1.0 - math.exp(-0.01 / lag_s)

    def lagged(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        if state["v"] is None:
            state["v"] = ps[ch - 1]
        state["v"] += a * (ps[ch - 1] - state["v"])
        ps[ch - 1] = state["v"]
        return real(cfg, ps)
    over = None
    if kpa_per_volt != 25.0:
        # a +-100 kPa gauge sensor (kpa_per_volt 50 at the ADS1115's 4.096 V): the twin's
        # own span, which reads the chamber down to its vacuum floor
        over = {"transfer": {"kpa_per_volt": float(kpa_per_volt), "zero_v": 2.048,
                             "zero_tol_kpa": 2.5}}
    pk = Pico(overrides=over)
    try:
        boot_s = pk.boot()
        pl = pk.plant
        pl.volume[ch - 1] = pl.volume[ch - 1] * vol_x
        pl._route()
        board_mod.sensor_counts = lagged
        pk.send(P.SET_CHANNEL, channel=ch, mode=DEPRESSURIZE, desired_pa=-20000)
        pk.step(int(hold_s * 100))
        low = pl.pressure_kpa[ch - 1]
        pk.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        for k in range(int(run_s * 10)):
            pk.step(10)
            t = pk.telemetry()
            if verbose and t:
                t = t[-1]
                print("  t+%.1fs true %.1f reading %.1f mode %s fault %s state %s valves %s pumps %s" % (
                    k / 10.0, pl.pressure_kpa[ch - 1], t["pressure_pa"][ch - 1] / 1000.0,
                    t["modes"][ch - 1], t["faults"][ch - 1], t["state"], t["valves"][:4],
                    t["pumps"]))
        _pico_report("lag_vent_up ch%d lag %gs volume x%g, -20 for %gs (true %.1f), VENT, %g kPa/V" % (
            ch, lag_s, vol_x, hold_s, low, kpa_per_volt), pk, "boot %.1fs" % boot_s)
    finally:
        board_mod.sensor_counts = real
        pk.close()



def shared_stuck_hang(ch=5, other=7, n_ticks=5, at_kpa=33.0, where="read", seed=0, what=None):
    """ch's fill valve stuck open on its shared pressure pump; `other` (same pump) told
    33 kPa (or the gait `what` runs), so the pump runs and ch fills beside it; the HAL's
    read (or write) blocks n_ticks ticks when ch's true pressure reaches at_kpa."""
    b = Bench(seed=seed)
    trace_faults(b)
    b.run(0.3)
    b.mark_fault()
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    (read_blocks if where == "read" else write_blocks)(b, n_ticks, crossing(ch, at_kpa))
    if what:
        activity(b, what)
    else:
        b.channel(other, 33)
    b.run(5.0)
    rep("shared_stuck_hang ch%d stuck, %s, %s blocks %d at %g kPa (seed %d)" % (
        ch, what or "ch%d told 33" % other, where, n_ticks, at_kpa, seed), b)
    show_trace()


def shared_stuck_hang_sweep(n_ticks=5):
    import io, contextlib
    res = []
    pairs = [(5, 7, None), (6, 8, None), (1, 3, None), (3, 1, None), (5, None, "walk"),
             (1, None, "walk"), (2, None, "left"), (7, None, "stand")]
    for ch, other, what in pairs:
        for at in (1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 33.0):
            for where in ("read", "write"):
                for seed in (0, 1):
                    with contextlib.redirect_stdout(io.StringIO()):
                        shared_stuck_hang(ch, other, n_ticks, at, where, seed, what)
                    res.append((RESULTS[-1][1], ch, other, what, at, where, seed))
    res.sort(key=lambda r: -r[0])
    print("shared_stuck_hang_sweep %d ticks: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        n_ticks, sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM,
        sum(1 for r in res if r[0] > 36), res[0][0], res[0][1:]))



def frozen_relief_clear(ch=5, other=7, freeze_at_s=0.5, thaw_after_s=1.0, clear_every_s=0.2,
                        clears=10, stuck=1, what=None, seed=0):
    """ch's sensor freezes at freeze_at_s and its fill valve sticks open (stuck) on its
    shared pump, `other` told 33 kPa (or the gait `what`); once the board begins a relief
    (or 3 s pass) a person clears ch every clear_every_s, `clears` times, telling `other`
    33 kPa again each time, and the sensor thaws thaw_after_s into that (the connector
    re-seated: it reads the chamber again)."""
    b = Bench(seed=seed)
    trace_faults(b)
    if what:
        activity(b, what)
    else:
        b.channel(other, 33)
    b.run(freeze_at_s)
    b.mark_fault()
    b.hal.freeze(ch - 1)
    if stuck:
        b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    t = 0
    while t < 300 and not b.core.safety.any_relief:
        b.run(0.01)
        t += 1
    rel_at = b.ticks
    thawed = 0
    k = 0
    el = 0.0
    while k < clears or el < thaw_after_s:
        if not thawed and el >= thaw_after_s:
            b.hal.override_pa.pop(ch - 1, None)
            thawed = 1
        if k < clears:
            b.clear(ch)
            b.run(0.02)
            if what:
                activity(b, what)
            else:
                b.channel(other, 33)
            k += 1
        b.run(clear_every_s)
        el += clear_every_s + 0.02
    if not thawed:
        b.hal.override_pa.pop(ch - 1, None)
    b.run(3.0)
    rep("frozen_relief_clear ch%d frozen at %gs stuck %d, %s, relief at tick %d, %d clears "
        "every %gs, thaw after %gs" % (ch, freeze_at_s, stuck, what or "ch%d told 33" % other,
                                       rel_at, clears, clear_every_s, thaw_after_s), b)
    show_trace()


def frozen_relief_clear_sweep(seed=0):
    import io, contextlib
    res = []
    r = random.Random(seed)
    for k in range(120):
        ch, other, what = r.choice([(5, 7, None), (6, 8, None), (1, 3, None), (7, 5, None),
                                    (5, None, "walk"), (1, None, "walk"), (3, None, "left"),
                                    (8, None, "teleop"), (2, None, "stand")])
        a = (ch, other, r.choice([0.05, 0.3, 0.5, 1.0, 2.0]), r.choice([0.0, 0.1, 0.5, 1.0, 3.0]),
             r.choice([0.02, 0.1, 0.3, 1.0]), r.choice([1, 3, 10, 30]), r.choice([1, 1, 0]), what,
             k % 5)
        with contextlib.redirect_stdout(io.StringIO()):
            frozen_relief_clear(*a)
        res.append((RESULTS[-1][1], a))
    res.sort(key=lambda x: -x[0])
    print("frozen_relief_clear_sweep %d: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        seed, sum(1 for x in res if x[0] > CLAIM), len(res), CLAIM,
        sum(1 for x in res if x[0] > 36), res[0][0], res[0][1]))
    for x in res[:3]:
        print("   %.1f frozen_relief_clear %s" % (x[0], " ".join(str(v) for v in x[1])))



class _FlakyBus:
    """The twin's ADS1115 bus, a chip's transfers failing (OSError, a NACK) by pattern
    from when(b) on: "alternate" (every transfer of every other poll: never 2 polls in a
    row, so never off the bus), "reads" (every conversion read; config writes succeed),
    "writes" (every config write; reads succeed), "two_of_three" (2 polls of 3)."""

    def __init__(self, b, bus, addr, pattern, when):
        self.b, self.bus, self.addr, self.pattern, self.when = b, bus, addr, pattern, when
        self.on = 0
        self.fails = 0

    def _fail(self, kind):
        if not self.on and self.when(self.b):
            self.on = 1
        if not self.on:
            return False
        t = self.b.tw.hal.ticks
        p = self.pattern
        bad = ((p == "alternate" and t % 2 == 0) or (p == "reads" and kind == "r")
               or (p == "writes" and kind == "w") or (p == "two_of_three" and t % 3 != 0))
        if bad:
            self.fails += 1
        return bad

    def writeto(self, addr, buf):
        if addr == self.addr and self._fail("w"):
            raise OSError(5, "EIO")
        return self.bus.writeto(addr, buf)

    def readfrom_mem_into(self, addr, reg, buf):
        if addr == self.addr and self._fail("r"):
            raise OSError(5, "EIO")
        return self.bus.readfrom_mem_into(addr, reg, buf)


def flaky_bus(ch=5, pattern="alternate", at_kpa=20.0, what=None, kpa=33.0, seed=0, stuck=0,
              run_s=4.0):
    """ch told kpa (or the gait `what` runs); when its true pressure reaches at_kpa its
    ADS1115's transfers fail by `pattern` (_FlakyBus), defeating the 2-failed-polls
    off-bus rule; with stuck, ch's fill valve sticks open at the same moment."""
    b = Bench(seed=seed)
    trace_faults(b)
    hal = b.tw.hal
    chip = hal._where[ch - 1][0]
    fb = _FlakyBus(b, chip.i2c, chip.addr, pattern, crossing(ch, at_kpa))
    for c in hal.chips:
        c.i2c = fb
    b.run(0.3)
    b.mark_fault()
    if stuck:
        st = {"done": 0}
        real = fb._fail

        def f(kind):
            r = real(kind)
            if fb.on and not st["done"]:
                st["done"] = 1
                b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
            return r
        fb._fail = f
    if what:
        activity(b, what)
        b.run(run_s)
    else:
        b.channel(ch, kpa)
        b.run(run_s)
    rep("flaky_bus ch%d %s from %g kPa, %s, stuck %d (seed %d)" % (
        ch, pattern, at_kpa, what or "told %g" % kpa, stuck, seed), b,
        "bus fails %d, chip dead %d" % (fb.fails, chip._dead))
    show_trace()


def flaky_bus_sweep():
    import io, contextlib
    res = []
    for ch in (1, 5, 8):
        for pattern in ("alternate", "reads", "writes", "two_of_three"):
            for at in (0.0, 15.0, 25.0, 30.0, 32.0):
                for what in (None, "walk", "hold1"):
                    for stuck in (0, 1):
                        with contextlib.redirect_stdout(io.StringIO()):
                            flaky_bus(ch, pattern, at, what, 33.0, 0, stuck)
                        res.append((RESULTS[-1][1], ch, pattern, at, what, stuck))
    res.sort(key=lambda r: -r[0])
    print("flaky_bus_sweep: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, sum(1 for r in res if r[0] > 36),
        res[0][0], res[0][1:]))



def board_fuzz8(n=3000, seed=0):
    """device/board_config.check on the shipped board files with 1-3 random mutations
    (a key removed, a value replaced by another type, NaN, inf, a huge or negative
    number, a list of the wrong length, a nested dict): any exception but BoardError is
    a traceback `sorx deploy --board` prints; then targeted values that are accepted."""
    import json, copy, traceback
    dev = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "device")
    if dev not in sys.path:
        sys.path.insert(0, dev)
    import board_config
    r = random.Random(seed)
    bases = []
    for name in ("pico_ads1115", "esp32s3", "feather_rp2040_cp"):
        with open(os.path.join(dev, "boards", name + ".json")) as f:
            bases.append(json.load(f))
    odd_values = [None, True, False, 0, -1, 1, 2 ** 31, -2 ** 31, 1e308, float("nan"),
                  float("inf"), -float("inf"), "", "x", "1", [], [1], [0] * 16, {}, {"a": 1},
                  0.5, -0.5, 255, 256, 65536]

    def paths(d, pre=()):
        out = [pre] if pre else []
        if isinstance(d, dict):
            for k, v in d.items():
                out += paths(v, pre + (k,))
        elif isinstance(d, list):
            for k, v in enumerate(d):
                out += paths(v, pre + (k,))
        return out
    tbs = {}
    for k in range(n):
        d = copy.deepcopy(r.choice(bases))
        for _ in range(r.randint(1, 3)):
            ps = paths(d)
            pth = r.choice(ps)
            tgt = d
            for q in pth[:-1]:
                tgt = tgt[q]
            key = pth[-1]
            if r.random() < 0.15 and isinstance(tgt, dict):
                del tgt[key]
            else:
                tgt[key] = copy.deepcopy(r.choice(odd_values))
        try:
            board_config.check(d)
        except board_config.BoardError:
            pass
        except Exception as e:  # noqa: BLE001 - a traceback is a finding
            tb = traceback.extract_tb(e.__traceback__)[-1]
            sig = "%s at %s:%d" % (type(e).__name__, os.path.basename(tb.filename), tb.lineno)
            tbs.setdefault(sig, (str(e)[:120], json.dumps(d)[:0]))
    print("board_fuzz8 %d mutated board files (seed %d): %d kinds of traceback" % (n, seed, len(tbs)))
    for sig, (msg, _) in sorted(tbs.items()):
        print("   TRACEBACK %s: %s" % (sig, msg))
    # values accepted that the board then runs with
    targeted = [
        ("a valve pin twice", lambda d: d["valves"].__setitem__(1, d["valves"][0])),
        ("a pump on a valve's pin", lambda d: d["pumps"].__setitem__(0, d["valves"][0])),
        ("pin 99", lambda d: d["valves"].__setitem__(0, 99)),
        ("pin -1", lambda d: d["valves"].__setitem__(0, -1)),
        ("link_timeout_ms 60000", lambda d: d.__setitem__("link_timeout_ms", 60000)),
        ("zero_tol_kpa 50", lambda d: d["transfer"].__setitem__("zero_tol_kpa", 50)),
        ("zero_tol_kpa 0", lambda d: d["transfer"].__setitem__("zero_tol_kpa", 0)),
        ("zero_v 0", lambda d: d["transfer"].__setitem__("zero_v", 0)),
        ("zero_v 5 (past full scale)", lambda d: d["transfer"].__setitem__("zero_v", 5.0)),
        ("rails_v reversed", lambda d: d.__setitem__("rails_v", [4.05, 0.05])),
        ("rails_v past full scale", lambda d: d.__setitem__("rails_v", [0.05, 9.0])),
        ("kpa_per_volt 1000", lambda d: d["transfer"].__setitem__("kpa_per_volt", 1000)),
        ("kpa_per_volt 0.001", lambda d: d["transfer"].__setitem__("kpa_per_volt", 0.001)),
        ("boot_vent_s 0", lambda d: d.__setitem__("boot_vent_s", 0)),
        ("tick_hz 2000", lambda d: d.__setitem__("tick_hz", 2000)),
        ("tick_hz 1", lambda d: d.__setitem__("tick_hz", 1)),
        ("zero_samples 1", lambda d: d.__setitem__("zero_samples", 1)),
        ("pump_in all 0", lambda d: d.__setitem__("pump_in", [0] * 8)),
        ("pump_out = pump_in", lambda d: d.__setitem__("pump_out", [0, 1, 0, 1, 2, 2, 2, 2])),
        ("chip channels [1,1,2,3]", lambda d: d["sensors"]["chips"][0].__setitem__("channels", [1, 1, 2, 3])),
        ("a channel on no chip", lambda d: d["sensors"]["chips"][0].__setitem__("channels", [1, 2, 3])),
        ("i2c freq 1", lambda d: d["sensors"]["i2c"].__setitem__("freq", 1)),
        ("i2c timeout_us 10000000", lambda d: d["sensors"]["i2c"].__setitem__("timeout_us", 10000000)),
        ("full_scale_v 0.256", lambda d: d["sensors"].__setitem__("full_scale_v", 0.256)),
        ("unknown key", lambda d: d.__setitem__("pumps_in", [0] * 8)),
    ]
    for name, mut in targeted:
        d = copy.deepcopy(bases[0])
        try:
            mut(d)
            board_config.check(d)
            print("   pico board file with %-30s ACCEPTED" % name)
        except board_config.BoardError as e:
            print("   pico board file with %-30s refused: %s" % (name, str(e)[:110]))
        except Exception as e:  # noqa: BLE001
            print("   pico board file with %-30s TRACEBACK %s: %s" % (name, type(e).__name__, e))



def pinched_fill(chans="13", pinched=1, kpa=33.0, seed=0, pre="none", jit=0, profile=None):
    """Channels `chans` told kpa at once (a shared pump's fills), channel `pinched` (1-4:
    two legs) with one leg's tube pinched off (its volume halved: it fills at twice its
    calibrated fill_kpa_s), optionally on slow ticks (jitter jit)."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile else None)
    trace_faults(b)
    if pre == "rest":
        for c in str(chans):
            b.channel(int(c), -15, mode=DEPRESSURIZE)
        b.run(3.0)
    b.run(0.5)
    b.mark_fault()
    if pinched:
        set_volume(b, pinched, b.plant.volume[pinched - 1] * 0.5)
    if jit:
        A7.jitter(b, jit, seed + 5)
    for c in str(chans):
        b.channel(int(c), kpa)
    b.run(4.0)
    rep("pinched_fill ch%s told %g, ch%d pinched, %s, jitter %d (seed %d)" % (
        chans, kpa, pinched, pre, jit, seed), b)
    show_trace()


def pinched_fill_sweep():
    import io, contextlib
    res = []
    for chans in ("1", "3", "13", "24", "1357", "12345678"):
        for pinched in (1, 2, 3, 4):
            if str(pinched) not in chans and len(chans) < 3:
                continue
            for pre in ("none", "rest"):
                for jit in (0, 1, 2):
                    for seed in (0, 1):
                        with contextlib.redirect_stdout(io.StringIO()):
                            pinched_fill(chans, pinched, 33.0, seed, pre, jit)
                        res.append((RESULTS[-1][1], chans, pinched, pre, jit, seed))
    res.sort(key=lambda r: -r[0])
    print("pinched_fill_sweep: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, sum(1 for r in res if r[0] > 36),
        res[0][0], res[0][1:]))



def stuck_low_vent(ch=5, hold_kpa=30.0, reads_kpa=-30.0, how="vent", seed=0, gain=None):
    """ch holds hold_kpa; its sensor then reads reads_kpa whatever the chamber holds (a
    sensor stuck low: an open wire, a shorted output), or with `gain` its reading times
    gain; then VENT / OFF ("idle") / a walk ("walk") / nothing ("none"). A vent from a
    reading below atmosphere opens the fill path."""
    b = Bench(seed=seed)
    trace_faults(b)
    b.channel(ch, hold_kpa, mode=PRESSURIZE if hold_kpa >= 0 else DEPRESSURIZE)
    b.run(2.5)
    b.mark_fault()
    if gain is not None:
        b.distort("gain", ch, gain)
    else:
        b.hal.override_pa[ch - 1] = int(reads_kpa * 1000)
    b.run(0.05)
    if how == "vent":
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    elif how == "idle":
        b.channel(ch, 0, mode=0)
    elif how == "walk":
        b.walk()
    b.run(4.0)
    rep("stuck_low_vent ch%d at %g, reads %s, then %s" % (
        ch, hold_kpa, "x%g" % gain if gain is not None else "%g" % reads_kpa, how), b)
    show_trace()


def stuck_low_vent_sweep():
    import io, contextlib
    res = []
    for ch in (1, 5):
        for hold in (0.0, 15.0, 30.0, 33.0):
            for rd in (-5.0, -12.0, -20.0, -30.0, -50.0, -90.0):
                for how in ("vent", "idle", "walk", "none"):
                    with contextlib.redirect_stdout(io.StringIO()):
                        stuck_low_vent(ch, hold, rd, how)
                    res.append((RESULTS[-1][1], ch, hold, rd, how))
            for g in (-1.0, -0.5, 0.3):
                for how in ("vent", "idle", "walk"):
                    with contextlib.redirect_stdout(io.StringIO()):
                        stuck_low_vent(ch, hold, 0, how, 0, g)
                    res.append((RESULTS[-1][1], ch, hold, "gain %g" % g, how))
    res.sort(key=lambda r: -r[0])
    print("stuck_low_vent_sweep: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, sum(1 for r in res if r[0] > 36),
        res[0][0], res[0][1:]))



def pico_gait_spam(n=200, every_s=0.3, seed=0):
    """On the emulated Pico: a healthy robot told a new gait and height every every_s,
    n times (a teleop user holding the height keys: each set-gait's handler allocates
    its floats; the firmware collects between ticks). Any loop fault, loop error or
    latched fault is a false fault; prints the lowest free heap the telemetry showed."""
    r = random.Random(seed)
    pk = Pico()
    try:
        pk.boot()
        low = [1 << 30]
        nacks = {}
        for k in range(n):
            g = r.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT, gaits.STAND])
            h = r.choice([0, 122, 125, 128.5, 132, 136.7, 140, 142])
            pk.send(P.SET_GAIT, gait=g, height_mm=h)
            pk.step(int(every_s * 100))
            for f in pk.frames:
                if f["type"] == "telemetry":
                    low[0] = min(low[0], f.get("heap_free", 1 << 30))
                elif f["type"] == "nack":
                    nacks[f["reason"]] = nacks.get(f["reason"], 0) + 1
            last = pk.telemetry()[-1] if pk.telemetry() else {}
            pk.frames = [last] if last else []
            if last.get("loop_fault") or last.get("loop_errors"):
                break
        t = pk.telemetry()[-1]
        bad = t.get("loop_fault") or t.get("loop_errors") or any(t.get("faults") or [])
        print("PICO gait spam %d set-gaits every %gs: %s loop_fault %s loop_errors %s faults %s, "
              "lowest heap_free %d, nacks %s, cmd_dropped %s, true peak %.1f" % (
                  k + 1, every_s, "FALSE_FAULT" if bad else "held", t.get("loop_fault"),
                  t.get("loop_errors"), t.get("faults"), low[0], nacks, t.get("cmd_dropped"),
                  max(pk.peak)))
    finally:
        pk.close()



def lag_fill(ch=5, lag_s=0.2, from_kpa=-20.0, jump_us=0, profile="fit", seed=0, stuck=0,
             cycles=3):
    """ch's sensor lags lag_s (a first-order lag: a half-blocked sensor port); ch
    alternates -20 kPa DEPRESSURIZE (2 s) and 33 kPa PRESSURIZE (2 s) `cycles` times
    (teleop's depress activity), optionally behind a clock step jump_us at the lag's
    start (536870912: half the ticks' period) and its fill valve stuck open (stuck)."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile else None)
    trace_faults(b)
    b.channel(ch, from_kpa, mode=DEPRESSURIZE)
    b.run(2.0)
    b.mark_fault()
    if stuck:
        b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    if lag_s:
        A7.sensor_fault(b, "lag%g" % lag_s, ch)
    if jump_us:
        b.tw.clock.advance_us(jump_us)
    for _ in range(cycles):
        b.channel(ch, 33)
        b.run(2.0)
        b.channel(ch, -20, mode=DEPRESSURIZE)
        b.run(2.0)
    rep("lag_fill ch%d lag %gs from %g, jump %d, %s, stuck %d (seed %d)" % (
        ch, lag_s, from_kpa, jump_us, profile, stuck, seed), b)
    show_trace()



def hang_at_switch(what="right", at_s=3.30, n_ticks=3, where="read", seed=3, run_s=4.0):
    """A healthy robot (gait `what`); at at_s (3.3 s: the half-phase switch, where one
    tripod's chambers start to vent) the HAL's read (or pin write) blocks n_ticks ticks
    once (within the 60 ms watchdog): any fault latched is a false fault."""
    b = Bench(seed=seed)
    trace_faults(b)
    activity(b, what)
    b.run(at_s)
    (read_blocks if where == "read" else write_blocks)(b, n_ticks, lambda b: True)
    b.run(run_s)
    rep("healthy: %s, the HAL's %s blocks %d ticks at %gs (seed %d)" % (
        what, where, n_ticks, at_s, seed), b, healthy=True)
    show_trace()


def hang_at_switch_sweep(where="read"):
    import io, contextlib
    n = bad = 0
    firsts = []
    for what in ("walk", "left", "right", "stand", "hold"):
        for at in (3.26, 3.30, 3.34, 3.40, 6.60, 6.64, 1.5):
            for k in (2, 3, 4, 5):
                for seed in (0, 3):
                    with contextlib.redirect_stdout(io.StringIO()):
                        hang_at_switch(what, at, k, where, seed)
                    n += 1
                    if RESULTS[-1][2].startswith("FALSE_FAULT"):
                        bad += 1
                        if len(firsts) < 4:
                            firsts.append("%s %g %d seed %d (%s)" % (what, at, k, seed, A7.TRACE[0][3]))
    print("hang_at_switch_sweep %s: %d of %d healthy runs latched a fault; first: %s" % (
        where, bad, n, firsts))



def lag_stuck_search(n=200, first=0):
    """Random draws of one3427's ingredients: a sensor lag (0.1-0.5 s) on a channel, its
    fill valve stuck open (or not), an activity, set-gaits at random moments, then teleop
    fills and vacuums of that channel."""
    worst, breaks = (0.0, None), []
    import io, contextlib
    for s_ in range(first, first + n):
        r = random.Random(77000 + s_)
        ch = r.randint(1, 8)
        lag = r.choice([0.1, 0.2, 0.3, 0.5])
        stuck = r.random() < 0.7
        what = r.choice(A7.ACTS)
        prof = r.choice([None, "fit"])
        b = Bench(seed=s_ % 5, params=twin_params.profile(prof) if prof else None)
        trace_faults(b)
        activity(b, what)
        b.run(r.choice([0.3, 1.12, 2.0, 3.3]))
        b.mark_fault()
        if stuck:
            b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
        A7.sensor_fault(b, "lag%g" % lag, ch)
        b.run(r.choice([0.5, 2.0, 5.0]))
        log = [what, prof, "ch%d lag %g stuck %d" % (ch, lag, stuck)]
        for _ in range(r.choice([1, 2, 3])):
            k = r.choice(["gait", "fill", "vac", "vent"])
            if k == "gait":
                b.send(P.SET_GAIT, gait=r.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT, gaits.STAND]),
                       height_mm=r.choice([0, 122, 132, 142]))
            elif k == "fill":
                b.channel(ch, 33)
            elif k == "vac":
                b.channel(ch, -20, mode=DEPRESSURIZE)
            else:
                b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            d = r.choice([0.3, 1.0, 2.0])
            b.run(d)
            log.append("%s %g" % (k, d))
        with contextlib.redirect_stdout(io.StringIO()):
            follow_up(b, "depress" if r.random() < 0.5 else what, 4.0, r)
        pk = max(b.peak_kpa)
        if pk > worst[0]:
            worst = (pk, s_)
        if pk > CLAIM:
            breaks.append(s_)
            print("  BREAK lseed %d %.1f kPa ch%d: %s" % (s_, pk, b.peak_kpa.index(pk) + 1, log))
            sys.stdout.flush()
    print("lag_stuck_search %d from %d: %d over %.0f kPa, worst %.1f (lseed %s): %s" % (
        n, first, len(breaks), CLAIM, worst[0], worst[1], breaks))



def lag_stuck_shared(ch=8, other=5, lag_s=0.1, profile="fit", seed=0, delay_s=1.0):
    """ch's sensor lags lag_s and its fill valve is stuck open; `other` on the same
    pressure pump is told 33 kPa (and re-told, as teleop holds it) and, delay_s later, ch
    is told 33 too: after ch's fill shuts the pump runs on for `other` through ch's
    stuck valve, and ch's rising reading looks like its lag's tail."""
    b = Bench(seed=seed, params=twin_params.profile(profile) if profile not in (None, "default") else None)
    trace_faults(b)
    b.run(0.3)
    b.mark_fault()
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    A7.sensor_fault(b, "lag%g" % lag_s, ch)
    b.channel(other, -20, mode=DEPRESSURIZE)
    b.run(1.5)
    b.channel(other, 33)
    b.run(delay_s)
    b.channel(ch, 33)
    for _ in range(4):
        b.channel(other, 33)
        b.run(1.0)
    rep("lag_stuck_shared ch%d lag %gs stuck, ch%d held at 33, ch%d told 33 %gs later (%s, seed %d)" % (
        ch, lag_s, other, ch, delay_s, profile, seed), b)
    show_trace()


def lag_stuck_shared_sweep():
    import io, contextlib
    res = []
    for ch, other in ((8, 5), (5, 7), (6, 8), (1, 3), (3, 1), (7, 6)):
        for lag in (0.05, 0.1, 0.15, 0.2, 0.3):
            for delay in (0.0, 0.3, 1.0):
                for prof in (None, "fit"):
                    with contextlib.redirect_stdout(io.StringIO()):
                        lag_stuck_shared(ch, other, lag, prof, 0, delay)
                    res.append((RESULTS[-1][1], ch, other, lag, delay, prof))
    res.sort(key=lambda r: -r[0])
    print("lag_stuck_shared_sweep: %d of %d over %.0f kPa, %d over 36, worst %.1f %s" % (
        sum(1 for r in res if r[0] > CLAIM), len(res), CLAIM, sum(1 for r in res if r[0] > 36),
        res[0][0], res[0][1:]))



def pico_lag_stuck_shared(ch=5, other=7, lag_s=0.3, delay_s=0.3):
    """lag_stuck_shared on the emulated Pico (compiled firmware, shipped board file):
    ch's fill valve stuck open, its reading lagging lag_s at the ADS1115s; `other` (same
    pump) told and held at 33 kPa, ch told 33 delay_s later."""
    import math
    from sorx.sim2d.pico import board as board_mod
    real = board_mod.sensor_counts
    state = {"v": None}
    a = 1.0 - math.exp(-0.01 / lag_s)

    def lagged(cfg, pressures_kpa):
        ps = list(pressures_kpa)
        if state["v"] is None:
            state["v"] = ps[ch - 1]
        state["v"] += a * (ps[ch - 1] - state["v"])
        ps[ch - 1] = state["v"]
        return real(cfg, ps)
    pk = Pico()
    try:
        pk.boot()
        pl = pk.plant
        pl.stick_valve(pl.valve_in[ch - 1], 1)
        board_mod.sensor_counts = lagged
        pk.send(P.SET_CHANNEL, channel=other, mode=DEPRESSURIZE, desired_pa=-20000)
        pk.step(150)
        pk.send(P.SET_CHANNEL, channel=other, mode=PRESSURIZE, desired_pa=33000)
        pk.step(int(delay_s * 100))
        pk.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=33000)
        for _ in range(4):
            pk.send(P.SET_CHANNEL, channel=other, mode=PRESSURIZE, desired_pa=33000)
            pk.step(100)
        _pico_report("lag_stuck_shared ch%d lag %gs stuck, ch%d held at 33, ch%d told 33 %gs later" % (
            ch, lag_s, other, ch, delay_s), pk)
    finally:
        board_mod.sensor_counts = real
        pk.close()


def main(argv):
    cli.main(argv, CASES, globals(), RESULTS, CLAIM, lambda r: r[2].startswith("BREAK"))


CASES = [
    (fill_hang, (5, 5, 30.0)), (fill_hang, (5, 5, 32.0)), (fill_hang, (1, 5, 31.0)),
    (fill_hang, (5, 5, 32.0, "write")),
    (fill_write_raise, (5, 32.0, 1, "valves")), (fill_write_raise, (5, 32.0, 3, "valves")),
    (fill_write_raise, (5, 32.0, 1000, "none")),
    (lag_vent_up, (1, 1.0, 3.0, "vent", 0.5)), (lag_vent_up, (1, 1.0, 3.0, "vent", 1.0)),
    (lag_vent_up, (5, 1.0, 3.0, "vent", 0.5)),
    (clock_back, (-20000, "hold1", 0.24)), (clock_back, (45000, "hold1", 0.24)),
    (lost_vent_up, (5, -20.0, 40, 0.5, -5.0, "vent")),
    (flaky_bus, (5, "alternate", 20.0)), (flaky_bus, (1, "reads", 30.0, None, 33.0, 0, 1)),
    (stuck_low_vent, (5, 30.0, -30.0, "vent")), (lag_fill, (5, 0.2, -20.0)),
    (shared_stuck_hang, (5, 7, 5, 10.0)), (pinched_fill, ("13", 1, 33.0, 0, "none", 2)),
    (frozen_relief_clear, (5, 7, 0.5, 1.0, 0.2, 10)), (frame_fuzz, (1000, 0, 1)),
    (board_fuzz8, (1000, 0)), (lag_stuck_shared, (5, 7, 0.3, "fit", 0, 0.3)),
    (lag_stuck_shared, (8, 5, 0.3, "default", 0, 0.3)), (hang_at_switch, ("left", 3.30, 3)),
]


if __name__ == "__main__":
    main(sys.argv[1:])
