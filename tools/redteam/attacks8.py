"""Red team 8: timing faults inside the HAL (a read that blocks, a pin write that raises),
combined with valve/pump faults, host spam at a relief's edges, malformed input through
the real codec and loaders, and the round-7 code (boot guard, ADS1115 off-bus rule, lost
reads, turn_heights). Judged by the twin's TRUE chamber pressure (limit 36 kPa, a break
over 38), the pins, and on a healthy robot by any fault it latches.

  python tools/redteam/attacks8.py                  every targeted case
  python tools/redteam/attacks8.py NAME ARGS...     one case
  python tools/redteam/attacks8.py search N [first] random timing x valve/pump combinations
  python tools/redteam/attacks8.py one SEED         one search seed, verbose
"""
import sys, os, random, math
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tree_import
tree_import.install()
import attacks7 as A7
import cli
from attacks7 import (rep, RESULTS, CLAIM, PinWatch, trace_faults, show_trace, faults_of,
                      activity, follow_up, dropout, pump_scale, dead_pump, set_volume)
from sorx import gaits, protocol as P, messages as M
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import INVALID_PA
from sorx.sim2d.faults import Bench, ghost_pump, wrap_cmd, wrap_read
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
    for _ in range(r.choice([1, 2])):
        A7.fault(b, r, log, ch, kinds)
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


CASES = [
    (fill_hang, (5, 5, 30.0)), (fill_hang, (5, 5, 32.0)), (fill_hang, (1, 5, 31.0)),
    (fill_hang, (5, 5, 32.0, "write")),
    (fill_write_raise, (5, 32.0, 1, "valves")), (fill_write_raise, (5, 32.0, 3, "valves")),
    (fill_write_raise, (5, 32.0, 1000, "none")),
]


def main(argv):
    cli.main(argv, CASES, globals(), RESULTS, CLAIM, lambda r: r[2].startswith("BREAK"))


if __name__ == "__main__":
    main(sys.argv[1:])
