"""Where the core's tick goes on the emulated Pico: each part of Core.tick timed on
its own (time.ticks_us), with the real HAL (pins, two emulated ADS1115s over I2C),
the board file's calibration, mean and worst over N ticks, and the estimate of a real
125 MHz RP2040's time (tools/pico_calibration.json's factors, as tools/bench_pico.py
gives them; the sensor read's estimate adds the bus's real time). The parts run in
the order Core.tick runs them (this script repeats its body with timestamps between
the calls: keep the two alike). Two runs: walking (a set-gait before the first
tick), and manual (a SET_CHANNEL before the first).

The emulated sensors read the twin's pneumatics as the board's pins drive them
(bench_pico.drive): the safety's probes, fills and vents meet the pressures a robot
answers with. With --atmosphere every chamber reads atmosphere instead, so every
channel's sensor fails its proving probe and is distrusted.

With --firmware: the firmware's worst ticks instead (tools/bench_pico.py's board,
imports and streams: a SET_CHANNEL arriving every tick, then its fuzzed host stream),
each in parts: the input (the decoder's feed_from, the frames that act at once, the
queued command's run, the frames sent) and the core's tick (the read, check_readings,
Algorithm 1, after_update, the write). Each part is timed by a wrapper around its call
(the wrappers' own cost, about 0.1 ms a call, is in the figures: they show where a
tick goes, not its length, which bench_pico.py gives).

    python tools/bench_tick_parts.py [--ticks N] [--firmware] [--top K] [--atmosphere]
"""
import argparse
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
sys.path.insert(0, str(REPO / "tests"))
import tree_import  # noqa: E402
tree_import.install()    # import sorx from this tree
import bench_pico  # noqa: E402

NAMES = ("read", "check_readings", "gaits", "ctrl_update", "after_update", "write", "whole")
LABELS = {"read": "HAL read (ADS1115 polls, counts to Pa)",
          "check_readings": "safety.check_readings (and a trip's vent)",
          "gaits": "gait scheduler", "ctrl_update": "Algorithm 1 (ctrl.update)",
          "after_update": "safety.after_update", "write": "HAL write (pins)",
          "whole": "the whole tick"}

PROF = r"""
import gc, time, micropython
micropython.kbd_intr(-1)
try:
    import boot_guard               # boot.py's power-on guard: its timer stops, as main.py
    boot_guard.stop()               # stops it (its interrupts would land in the figures)
except ImportError:
    pass
import board_config, hal_machine
from sorx import calibration
from sorx.core import Core, S_GAIT, S_VENT, S_IDLE
from sorx.gaits import WALK
from sorx.pressure_control import OFF
from sorx.ticks import MonotonicClock
cfg = board_config.load()
hal = hal_machine.MachineHAL(cfg)
clock = MonotonicClock()
core = Core(hal, clock, calibration.load(), board_config.actuator_map(cfg), 0)
gc.collect()
us = time.ticks_us
d = time.ticks_diff
tot = [0] * 7
mx = [0] * 7
ts = [0] * 7
def tick():
    # Core.tick's body (the link timeout is off), a timestamp between its parts
    ts[0] = us()
    now = clock.ticks_us()
    p = core.pressure_pa
    core.hal.read_pressures_pa(p)
    ts[1] = us()
    safety = core.safety
    safety.check_readings(p, now)
    if safety.trip:
        safety.trip = 0
        if core.state == S_GAIT:
            core._vent_all()
    ts[2] = us()
    state = core.state
    if state == S_GAIT:
        core.gaits.update(now, core.ctrl, p, safety.fault)
    elif state == S_VENT:
        mode = core.ctrl.mode
        done = 1
        for i in range(core.n):
            if mode[i] != OFF:
                done = 0
                break
        if done:
            core.state = S_IDLE
    ts[3] = us()
    ctrl = core.ctrl
    ctrl.update(p, now)
    ts[4] = us()
    safety.after_update(p, now)
    ts[5] = us()
    core.hal.write_actuators(ctrl.valves, ctrl.pumps)
    ts[6] = us()
    core.tick_count += 1
def prof(n, label):
    for k in range(7):
        tot[k] = 0
        mx[k] = 0
    for _ in range(n):
        micropython.heap_lock()
        tick()
        micropython.heap_unlock()
        for k in range(7):
            x = d(ts[k + 1], ts[k]) if k < 6 else d(ts[6], ts[0])
            tot[k] += x
            if x > mx[k]:
                mx[k] = x
        time.sleep_ms(2)
    for k in range(7):
        print('PART', label, k, tot[k] // n, mx[k])
core.set_gait(WALK, 132.0)
prof(N_TICKS, 'walking')
core.set_channel(7, 1, 10000)
prof(N_TICKS, 'manual')
print('BENCH-DONE')
"""


# the firmware's worst ticks: bench_pico's script up to its figures, then its two
# streams again with a wrapper timing each part's calls (WORST: the parts' names)
WORST = ("feed", "act_now", "queued_run", "sent", "command_or_part", "core", "read",
         "check_readings", "ctrl_update", "after_update", "write", "begin_gait", "solve_gait")
FIRMWARE = r"""
us = time.ticks_us
dd = time.ticks_diff
T = [0] * 13
def wrap(obj, name, k, nargs):
    f = getattr(obj, name)
    def w0():
        t = us(); r = f(); T[k] += dd(us(), t); return r
    def w1(a):
        t = us(); r = f(a); T[k] += dd(us(), t); return r
    def w2(a, b):
        t = us(); r = f(a, b); T[k] += dd(us(), t); return r
    def w3(a, b, c=None):
        t = us(); r = f(a, b, c); T[k] += dd(us(), t); return r
    setattr(obj, name, (w0, w1, w2, w3)[nargs])
def instrument(fw):
    wrap(fw.decoder, 'feed_from', 0, 3)
    wrap(fw, '_frame', 1, 0)
    wrap(fw, '_run_queued', 2, 0)
    wrap(fw, '_send', 3, 3)
    wrap(fw, '_guarded', 4, 1)
wrap(core, 'tick', 5, 0)
wrap(core.hal, 'read_pressures_pa', 6, 1)
wrap(core.safety, 'check_readings', 7, 2)
wrap(core.ctrl, 'update', 8, 2)
wrap(core.safety, 'after_update', 9, 2)
wrap(core.hal, 'write_actuators', 10, 2)
wrap(core, 'begin_gait', 11, 3)
wrap(core, 'solve_gait', 12, 0)
def run(fw, n, label):
    worst = []
    for _ in range(n):
        for j in range(13):
            T[j] = 0
        solving = core.gaits.solving
        frames = fw.decoder.frames
        state = core.state
        fw._cur_type = 0
        t0 = us()
        fw.step()
        dt = dd(us(), t0)
        if len(worst) < TOP or dt > worst[-1][0]:
            worst.append((dt, (fw.decoder.frames - frames) & 0xFFFF, solving, fw._cur_type,
                          state * 10 + core.state) + tuple(T))
            worst.sort(key=lambda x: -x[0])
            del worst[TOP:]
        if fw._garbage >= COLLECT_EVERY:
            fw.collect_garbage()
    for w in worst:
        print('WORST', label, ' '.join(str(x) for x in w))
fw = firmware(Stream(None))
instrument(fw)
for _ in range(20):
    fw.step()
fw.session = 7
fw.stream = Stream(M.encode(P.SET_CHANNEL, 7, 7, channel=7, mode=1, desired_pa=10000))
run(fw, N_CMD, 'command')
core.set_gait(WALK, 132.0)
gc.collect()
fw = firmware(FuzzStream(fuzz))
instrument(fw)
fw.session = 7
run(fw, N_TICKS, 'fuzz')
print('BENCH-DONE')
"""


def firmware_main(n, top, atmosphere=False):
    """The firmware's worst ticks in parts (--firmware)."""
    from sorx.sim2d.pico.board import PicoBoard
    from sorx.desktop.deploy import staged_tree
    head = bench_pico.BENCH.split("core.set_gait(WALK, 132.0)\nstats('core_tick'")[0]
    # (the bench's streams and its firmware(), then the wrapped runs)
    mid = bench_pico.BENCH.split("# the fake streams hand over")[1].split("fw = firmware(Stream(None))")[0]
    script = (head + "# the fake streams" + mid + FIRMWARE).replace(
        "N_TICKS", "%d" % n).replace("N_CMD", "%d" % min(n, 60)).replace("TOP", "%d" % top)
    # (compiled, as bench_pico's: from source the heap holds no block for the bench)
    tree, cfg = staged_tree("pico_ads1115", overrides={"boot_vent_s": 0.1}, compile_=True)
    with open(os.path.join(tree, "main.py"), "w") as f:
        f.write(script)
    with open(os.path.join(tree, "fuzz.bin"), "wb") as f:
        f.write(bench_pico.fuzz_stream(n))
    with PicoBoard(tree, cfg) as b:
        out = bench_pico.drive(b, not atmosphere)
    text = out.decode("latin1")
    rows = [line.split()[1:] for line in text.splitlines() if line.startswith("WORST ")]
    if not any(r[0] == "fuzz" for r in rows):
        raise SystemExit("the profile did not finish on the emulated Pico:\n" + text[-2000:])
    print("emulated Pico: the firmware's %d worst ticks of %d (a command each tick: of %d), "
          "emulated us, each part timed by a wrapper (its cost included)" % (top, n, min(n, 60)))
    print("  (type: the last command's or frame's that acted, 0 none; states: the core's"
          " before and after, 0 idle 1 manual 2 gait 3 vent)")
    print("  %-8s %6s %6s %4s %4s %6s  %s" % ("stream", "us", "frames", "part", "type",
                                            "states", "  ".join(WORST)))
    for r in rows:
        print("  %-8s %6s %6s %4s %4s %6s  %s" % (
            r[0], r[1], r[2], r[3], r[4], "%s>%s" % divmod(int(r[5]), 10), "  ".join(
                "%*s" % (len(k), v) for k, v in zip(WORST, r[6:]))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=None,
                    help="ticks a run (default 200; --firmware: 300, bench_pico's)")
    ap.add_argument("--firmware", action="store_true",
                    help="the firmware's worst ticks (bench_pico's streams), in parts")
    ap.add_argument("--top", type=int, default=6, help="--firmware: how many worst ticks")
    ap.add_argument("--atmosphere", action="store_true",
                    help="every sensor reads atmosphere (no plant: each probe fails)")
    a = ap.parse_args()
    atmosphere = a.atmosphere
    if a.firmware:
        return firmware_main(a.ticks or 300, a.top, a.atmosphere)
    n = a.ticks or 200
    from sorx.sim2d.pico.board import PicoBoard
    from sorx.desktop.deploy import staged_tree
    tree, cfg = staged_tree("pico_ads1115", overrides={"boot_vent_s": 0.1}, compile_=True)
    with open(os.path.join(tree, "main.py"), "w") as f:
        f.write(PROF.replace("N_TICKS", "%d" % n))
    with PicoBoard(tree, cfg) as b:
        out = bench_pico.drive(b, not atmosphere)
        bus_emulated = hasattr(b, "i2c")
    text = out.decode("latin1")
    res = {}
    for line in text.splitlines():
        if line.startswith("PART "):
            _, label, k, mean, mx = line.split()
            res.setdefault(label, {})[NAMES[int(k)]] = (int(mean), int(mx))
    if "manual" not in res:
        raise SystemExit("the profile did not finish on the emulated Pico:\n" + text[-2000:])
    f = bench_pico.load_factors()
    lo, hi = f["per_emulated"]
    bus = bench_pico.bus_us_per_tick(cfg)
    print("emulated Pico, %d ticks each; real RP2040 = emulated CPU time x %.3f-%.3f, "
          "plus the sensor bus's %.0f us in the read" % (n, lo, hi, bus))
    for label in ("walking", "manual"):
        print("%s:  %-42s %8s %8s   %s" % (label, "", "mean us", "max us",
                                          "real ms, worst"))
        for k in NAMES:
            mean, mx = res[label][k]
            b = bus if k in ("read", "whole") else 0.0
            r = [bench_pico.estimate_ms(mx, x, b, bus_emulated) for x in (lo, hi)]
            print("  %-50s %8d %8d   %.2f-%.2f" % (LABELS[k], mean, mx, r[0], r[1]))


if __name__ == "__main__":
    main()
