"""The firmware's costs on the emulated Pico (the stock MicroPython build for the RP2040 in
rp2040js), beside the WebAssembly fuel of the same code (tools/bench_tick.py), and the
time each would take on a real 125 MHz RP2040.

On the emulated Pico, with the real HAL (pins, machine.I2C to two emulated ADS1115s,
which read the twin's pneumatics as the board's pins drive them: drive(); with
--atmosphere every chamber reads atmosphere, and every sensor fails its proving probe)
and the board file's calibration, each figure in emulated microseconds
(time.ticks_us), mean and worst: the core's tick while walking, the firmware's tick
(Firmware.step: input, tick, telemetry every 10th) idle without and with its
telemetry, with a SET_CHANNEL arriving every tick, the worst of those (telemetry and a
command read in one tick: the board then runs the command in the next), one set-gait
command (and its parts, a tick each on a board), one telemetry frame, the firmware's
tick under a fuzzed host stream (valid, foreign, corrupt frames and garbage, up to 64
bytes a tick as the Pico's stdin hands them; collected between ticks as Firmware.run
does, the collections timed apart), and the lowest gc.mem_free() over the run.

The estimate of a real Pico's time is emulated CPU time times the factors of
tools/pico_calibration.json (tools/pico_calibration.py: a public benchmark's
snippets, timed on hardware, run on this emulator), plus, in a tick, the sensor bus's
time (real time, as it is): the range is the spread of the factor across the snippets
whose time goes to the bytecode interpreter, as the tick's does. `--json` prints one object: `emulated_us` {figure: [mean, max]}, `real_ms`
{figure: [low, high]} for the worst case, `real_mean_ms` likewise for the mean.

    python tools/bench_pico.py [--ticks N] [--json] [--atmosphere]
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
sys.path.insert(0, str(REPO / "tests"))
import tree_import  # noqa: E402
tree_import.install()    # import sorx from this tree
CALIBRATION = REPO / "tools" / "pico_calibration.json"
# parts of a telemetry frame, each alone (emulated us): its fill and its two slices
# (the counters, a tick early, and the state), the CRC and COBS of its finish, and
# gc.mem_free (its free-heap field); a board's set-gait in its parts (a tick each);
# the collections between the fuzzed stream's ticks; and that stream's ticks in which a
# collection ran (a command's handler allocating) and the others
PARTS = ("telemetry_fill", "telemetry_counters", "telemetry_state", "telemetry_finish",
         "gc_mem_free", "set_gait_first_part", "set_gait_middle_part", "set_gait_last_part",
         "gc_collect_between_ticks", "fuzz_collecting", "fuzz_not_collecting")
FUZZ_SEED = 25
# the figures, in the order printed: (key, label)
FIGURES = (
    ("core_tick", "core tick, walking"),
    ("firmware_tick_idle", "firmware tick, idle, no telemetry"),
    ("firmware_tick_telemetry", "firmware tick, idle, with telemetry"),
    ("firmware_tick_command", "firmware tick, a command, no telemetry"),
    ("firmware_tick_worst", "firmware tick, a command each tick, worst"),
    ("set_gait", "set-gait command"),
    ("telemetry_frame", "one telemetry frame"),
    ("fuzz_worst", "firmware tick, fuzzed host stream"),
)
# the figures whose code reads the sensors (a tick): their estimate adds the bus's time
SENSOR_FIGURES = ("core_tick", "firmware_tick_idle", "firmware_tick_telemetry",
                  "firmware_tick_command", "firmware_tick_worst", "fuzz_worst")

BENCH = r"""
import gc, time, micropython
micropython.kbd_intr(-1)
try:
    import boot_guard               # boot.py's power-on guard: its timer stops, as main.py
    boot_guard.stop()               # stops it (its interrupts would land in the figures)
except ImportError:
    pass
import os
fuzz = bytearray(os.stat('fuzz.bin')[6])   # first, while the heap is in one piece
with open('fuzz.bin', 'rb') as f:
    f.readinto(fuzz)
# the firmware's imports in main.py's order: the machine code first (a contiguous
# block), then the core's largest module, a collection after each large import
try:
    import fast_codec               # the board's fast CRC and COBS, where it has them
except ImportError:
    fast_codec = None
try:
    import fast_sensors             # the same: machine code, a block of its own
except ImportError:
    pass
gc.collect()
from sorx import safety
gc.collect()
import board_config, hal_machine
from sorx import calibration, messages as M, protocol as P
gc.collect()
from sorx.core import Core
gc.collect()
from sorx.firmware import COLLECT_EVERY, Firmware
from sorx.gaits import LEFT, WALK
from sorx.ticks import MonotonicClock, ticks_diff
gc.collect()
cfg = board_config.load()
hal = hal_machine.MachineHAL(cfg)
clock = MonotonicClock()
core = Core(hal, clock, calibration.load(), board_config.actuator_map(cfg), 0)
gc.collect()
print('RESULT mem_free_start', gc.mem_free())
low = [gc.mem_free()]
stages = []       # the free heap at each sample, in the bench's order
def note_low():
    f = gc.mem_free()
    stages.append(f)
    if f < low[0]:
        low[0] = f
def stats(name, f, n):
    t_max = 0
    total = 0
    for _ in range(n):
        t0 = time.ticks_us()
        f()
        dt = time.ticks_diff(time.ticks_us(), t0)
        total += dt
        if dt > t_max:
            t_max = dt
    note_low()
    print('RESULT', name, total // n, t_max)
class Acc:
    # mean and worst of the ticks that sent telemetry and of those that did not
    def __init__(self):
        self.n = [0, 0]
        self.total = [0, 0]
        self.max = [0, 0]
    def add(self, k, dt):
        self.n[k] += 1
        self.total[k] += dt
        if dt > self.max[k]:
            self.max[k] = dt
    def show(self, plain, telemetry, both):
        for k, name in ((0, plain), (1, telemetry)):
            if self.n[k]:
                print('RESULT', name, self.total[k] // self.n[k], self.max[k])
        n = self.n[0] + self.n[1]
        print('RESULT', both, (self.total[0] + self.total[1]) // n, max(self.max))
def fw_ticks(fw, n, acc):
    for _ in range(n):
        t0 = time.ticks_us()
        fw.step()
        dt = time.ticks_diff(time.ticks_us(), t0)
        acc.add(1 if fw.ticks == 0 else 0, dt)
    note_low()
def locked_tick():
    micropython.heap_lock()
    core.tick()
    micropython.heap_unlock()
core.set_gait(WALK, 132.0)
stats('core_tick', locked_tick, N_TICKS)
# the fake streams hand over their bytes with one slice copy (no allocation), so
# that a tick's figure holds the firmware's costs and not a fake's byte loop (the
# USB CDC's own costs are in docs/firmware-timing-and-io.md)
class Stream:
    def __init__(self, frame):
        self.frame = frame
    def readinto(self, buf):
        f = self.frame
        if f is None:
            return 0
        n = len(f)
        buf[0:n] = f
        return n
    def write(self, buf):
        pass
class FuzzStream:
    # chunks of a host stream from fuzz.bin: a length byte, then that many bytes
    def __init__(self, data):
        mv = memoryview(data)
        self.chunks = []
        at = 0
        while at < len(data):
            n = data[at]
            self.chunks.append(mv[at + 1:at + 1 + n])
            at += 1 + n
        self.k = 0
    def readinto(self, buf):
        k = self.k
        if k >= len(self.chunks):
            return 0
        self.k = k + 1
        c = self.chunks[k]
        n = len(c)
        buf[0:n] = c
        return n
    def write(self, buf):
        pass
def firmware(stream):
    return Firmware(core, stream, clock, 100, 10, None, micropython.heap_lock,
                    micropython.heap_unlock, gc.mem_free, codec=fast_codec, collect=gc.collect)
fw = firmware(Stream(None))
acc = Acc()
fw_ticks(fw, N_TICKS, acc)
acc.show('firmware_tick_idle', 'firmware_tick_telemetry', 'firmware_tick_idle_all')
fw.session = 7                   # the session that owns the board: its commands run
fw.stream = Stream(M.encode(P.SET_CHANNEL, 7, 7, channel=7, mode=1, desired_pa=10000))
acc = Acc()
fw_ticks(fw, N_TICKS, acc)
acc.show('firmware_tick_command', 'firmware_tick_command_telemetry', 'firmware_tick_worst')
print('RESULT fw_loop_errors', fw.loop_errors, fw.loop_fault)   # (a figure of a faulted loop is no figure)
core.set_gait(WALK, 132.0)
heights = [125.0, 128.0, 131.0, 132.0]
k = [0]
def gait():
    k[0] += 1
    core.set_gait(LEFT if k[0] & 1 else WALK, heights[k[0] & 3], 0.01)
gc.collect()      # (as a board collects after a command: the 20 calls' garbage after it
stats('set_gait', gait, 20)     # is what the lowest free heap below sees, whatever
#                                 collected before)
def gait_parts():
    # a board's set-gait (Firmware: a part a tick): its checks and the first inverse,
    # then an inverse each, the last with the table
    k[0] += 1
    t0 = time.ticks_us()
    core.begin_gait(LEFT if k[0] & 1 else WALK, heights[k[0] & 3], 0.01)
    core.solve_gait()
    t1 = time.ticks_us()
    parts.add(0, time.ticks_diff(t1, t0))
    for j in range(3):
        t0 = time.ticks_us()
        core.solve_gait()
        t1 = time.ticks_us()
        (last if j == 2 else parts).add(1, time.ticks_diff(t1, t0))
parts = Acc()
last = Acc()
gc.collect()
for _ in range(20):
    gait_parts()
parts.show('set_gait_first_part', 'set_gait_middle_part', 'set_gait_part')
print('RESULT set_gait_last_part', last.total[1] // last.n[1], last.max[1])
def telemetry():
    fw._send(P.TELEMETRY, M.fill_telemetry(fw.encoder, core, fw))
stats('telemetry_frame', telemetry, 50)
enc = fw.encoder
stats('telemetry_fill', lambda: M.fill_telemetry(enc, core, fw), 20)
stats('telemetry_counters', lambda: M.fill_telemetry_counters(enc, fw), 20)
stats('telemetry_state', lambda: M.fill_telemetry_state(enc, core, fw), 20)
stats('telemetry_finish', lambda: enc.finish(P.TELEMETRY, 1, P.TELEMETRY_LEN, 7), 20)
stats('gc_mem_free', gc.mem_free, 20)
core.set_gait(WALK, 132.0)
fw = firmware(FuzzStream(fuzz))
fw.session = 7
acc = Acc()
gcs = Acc()          # the ticks in which a collection ran (a command's handler allocating)
slack = Acc()        # the collections between two ticks (Firmware.run's, in the slack)
worst = [0, 0, 0, 0, 0, 0]   # the worst tick: us, frames decoded, frames sent, solving
fuzz_low = gc.mem_free()     # the lowest free heap before a tick of the fuzzed stream
for _ in range(N_TICKS):
    before = gc.mem_free()
    if before < fuzz_low:
        fuzz_low = before
    frames0 = fw.decoder.frames
    seq0 = fw.seq
    solving0 = core.gaits.solving
    state0 = core.state
    t0 = time.ticks_us()
    fw.step()
    dt = time.ticks_diff(time.ticks_us(), t0)
    acc.add(1 if fw.ticks == 0 else 0, dt)
    if dt > worst[0]:
        worst[0] = dt
        worst[1] = fw.decoder.frames - frames0
        worst[2] = (fw.seq - seq0) & 0xFFFF
        worst[3] = solving0
        worst[4] = state0
        worst[5] = core.state
    if gc.mem_free() > before:
        gcs.add(0, dt)
    else:
        gcs.add(1, dt)
    if fw._garbage >= COLLECT_EVERY:
        # between this tick and the next, as run() does after COLLECT_EVERY commands
        # (or earlier, where the wait has room: not judged on the emulated clock, which
        # runs 2-3x slow)
        fw.collect_garbage()
        slack.add(0, fw._collect_cost_us)
note_low()
# the worst tick: us, frames decoded, sent, the set-gait part it ran (0: none), the
# core's state before and after
print('RESULT fuzz_worst_tick', *worst)
if slack.n[0]:
    print('RESULT gc_collect_between_ticks', slack.total[0] // slack.n[0], slack.max[0])
acc.show('fuzz_plain', 'fuzz_telemetry', 'fuzz_worst')
gcs.show('fuzz_collecting', 'fuzz_not_collecting', 'fuzz_all')
print('RESULT fuzz_counts', fw.decoder.frames, fw.decoder.dropped(), fw.nacks, fw.loop_errors)
print('RESULT mem_free_low', low[0], gc.mem_free())
print('RESULT mem_free_fuzz_low', fuzz_low)
print('RESULT mem_free_stages', *stages)
print('BENCH-DONE')
"""


def fuzz_stream(n_ticks, seed=FUZZ_SEED):
    """What a fuzzing host sends over n_ticks, cut as the Pico's stdin hands it (0-64
    bytes a tick), each tick a length byte then its bytes: the owner's (session 7)
    SET_CHANNEL, SET_GAIT (walk, left, right, stand, idle; heights 110-140 mm, some out
    of range), HEARTBEAT, CLEAR_FAULT and HELLO (not taking), another session's
    commands, frames with a byte flipped, and runs of random bytes."""
    import random
    from sorx import messages as M, protocol as P
    rnd = random.Random(seed)
    data = bytearray()
    seq = 0
    while len(data) < n_ticks * 40:
        seq += 1
        r = rnd.random()
        session = 7 if rnd.random() < 0.8 else 9
        if r < 0.35:
            f = M.encode(P.SET_CHANNEL, seq, session, channel=rnd.randint(0, 9),
                         mode=rnd.randint(0, 3), desired_pa=rnd.randint(-5000, 45000))
        elif r < 0.5:
            f = M.encode(P.SET_GAIT, seq, session, gait=rnd.choice((0, 1, 2, 3, 4)),
                         height_mm=rnd.uniform(110, 140), roll_rad=rnd.uniform(-0.05, 0.05))
        elif r < 0.6:
            f = M.encode(P.HEARTBEAT, seq, session)
        elif r < 0.65:
            f = M.encode(P.CLEAR_FAULT, seq, session, channel=rnd.randint(0, 8))
        elif r < 0.7:
            f = M.encode(P.HELLO, seq, session, take=False)
        elif r < 0.85:
            f = bytearray(M.encode(P.SET_CHANNEL, seq, session, channel=3, mode=1,
                                   desired_pa=20000))
            f[rnd.randrange(1, len(f) - 1)] ^= 1 << rnd.randrange(8)
        else:
            f = bytes(rnd.randrange(256) for _ in range(rnd.randint(1, 80)))
        data += f
    out = bytearray()
    at = 0
    for _ in range(n_ticks):
        n = min(rnd.randint(0, 64), len(data) - at)
        out.append(n)
        out += data[at:at + n]
        at += n
    return bytes(out)


def twin_plant():
    """The twin's pneumatics (sim2d.pneumatics, its default parameters and actuator map,
    which the pico_ads1115 board file's pins follow, as sim2d.pico.twin_board's twin
    does): what the emulated board's sensors read."""
    from sorx.pressure_control import default_actuator_map
    from sorx.sim2d import params as twin_params
    from sorx.sim2d.pneumatics import Pneumatics
    amap = default_actuator_map()
    return Pneumatics(twin_params.make(None), *amap[:4], n_pumps=amap[5])


def drive(b, plant=True, step_us=10000, marker=b"BENCH-DONE"):
    """Run the emulated board until its script prints `marker` (or a traceback ends at
    the REPL); what it printed. With `plant` (the default, or a Pneumatics), its
    sensors read the twin's chambers as its pins drive them, a step of `step_us` at a
    time (sim2d.twin's board drive: the safety's probes, fills and vents then meet
    the pressures a robot answers with); without, every chamber reads atmosphere."""
    if plant is True:
        plant = twin_plant()
    atmosphere = [0.0] * 8
    dt = step_us / 1e6
    out = bytearray()
    for _ in range(200000):
        if plant:
            plant.step(dt)
            out += b.step(step_us, plant.pressure_kpa)
            plant.command(*b.actuators())
        else:
            out += b.step(step_us, atmosphere)
        if marker in out or b"Traceback" in out and b">>>" in out[-8:]:
            break
    return out


def run_on_pico(n, fast=True, compile_=True, plant=True):
    from sorx.sim2d.pico.board import PicoBoard
    from sorx.desktop.deploy import staged_tree
    # (compiled, as `sorx deploy --compile` writes it: the same bytecode as the board's
    # own compile of the source, without the compile's heap beside the bench's fuzzed
    # stream, which from source no longer leaves the core's largest module its blocks)
    tree, cfg = staged_tree("pico_ads1115", overrides={"boot_vent_s": 0.1},
                            compile_=compile_)
    with open(os.path.join(tree, "main.py"), "w") as f:
        f.write(BENCH.replace("N_TICKS", "%d" % n))
    with open(os.path.join(tree, "fuzz.bin"), "wb") as f:
        f.write(fuzz_stream(n))
    if not fast:
        for name in ("fast_codec.py", "fast_codec.mpy"):
            if os.path.exists(os.path.join(tree, name)):
                os.remove(os.path.join(tree, name))
    t0 = time.monotonic()
    with PicoBoard(tree, cfg) as b:
        out = drive(b, plant)
        wall = time.monotonic() - t0
        emulated = b.t_us / 1e6
    text = out.decode("latin1")
    res = {}
    for line in text.splitlines():
        if line.startswith("RESULT "):
            parts = line.split()
            res[parts[1]] = [int(x) for x in parts[2:]]
    if "mem_free_low" not in res:
        raise SystemExit("the bench did not finish on the emulated Pico:\n" + text[-2000:])
    bus = {"us_per_tick": bus_us_per_tick(cfg),
           # a board model that times its I2C (the bus counters of sim2d/pico's ADS1115
           # model): the emulated figures hold the bus's time already
           "emulated": hasattr(b, "i2c")}
    return res, wall, emulated, bus


def bus_us_per_tick(cfg):
    """The sensor bus's time in one tick on hardware (real time, not scaled by the
    calibration): each ADS1115 hands over a conversion and starts the next, a register
    read (48 bits) and a config write (38 bits), at pico-sdk's SCL period for the
    board file's frequency (device/ads1115.py; docs/pico-emulator.md)."""
    s = cfg["sensors"]
    freq = s.get("i2c", {}).get("freq", 400000)
    bit_us = ((125000000 + freq // 2) // freq) / 125.0
    return len(s["chips"]) * 86 * bit_us


def load_factors(path=CALIBRATION):
    """(low, high) real RP2040 ms per emulated ms and per million fuel: the spread of
    the calibration's estimate group (tools/pico_calibration.json)."""
    with open(path) as f:
        d = json.load(f)
    g = d["estimate_group"]
    e, fu = d["real_per_emulated"][g], d["real_ms_per_mfuel"][g]
    return {"per_emulated": (e["low"], e["high"]), "per_mfuel": (fu["low"], fu["high"]),
            "group": g, "source": d["source"]}


def estimate_ms(emulated_us, factor, bus_us=0.0, bus_emulated=False):
    """A real Pico's ms for an emulated figure: its CPU time scaled by the factor, and
    the sensor bus's time (real time) as it is, whether or not the emulator spent it."""
    cpu_us = emulated_us - (bus_us if bus_emulated else 0.0)
    return round((cpu_us * factor + bus_us) / 1000.0, 3)


def report(res, factors, fuel=None, bus=None):
    """The one object --json prints: emulated [mean, max] us of each figure, and the
    estimated real-Pico ms [low, high] of its worst (`real_ms`) and mean (`real_mean_ms`):
    emulated CPU time x the calibration's factors, plus the sensor bus's real time in
    the figures that read the sensors (`bus`: its us a tick, and whether the emulated
    figures hold it)."""
    lo, hi = factors["per_emulated"]
    bus = bus or {"us_per_tick": 0.0, "emulated": False}
    emu = {k: list(res[k]) for k, _ in FIGURES}

    def est(k, v):
        b = bus["us_per_tick"] if k in SENSOR_FIGURES else 0.0
        return [estimate_ms(v, lo, b, bus["emulated"]), estimate_ms(v, hi, b, bus["emulated"])]
    out = {"emulated_us": emu,
           "real_ms": {k: est(k, v[1]) for k, v in emu.items()},
           "real_mean_ms": {k: est(k, v[0]) for k, v in emu.items()},
           "bus_us_per_tick": round(bus["us_per_tick"], 1),
           "bus_emulated": bus["emulated"],
           "factor_real_per_emulated": [lo, hi],
           "factor_group": factors["group"],
           "calibration": factors["source"],
           "mem_free": {"start": res["mem_free_start"][0], "low": res["mem_free_low"][0],
                        "end": res["mem_free_low"][1],
                        # the lowest before a tick of the fuzzed stream (the firmware's
                        # own, collecting between ticks), and at each of the bench's
                        # samples (the whole set-gaits' leave garbage a board never does)
                        "fuzz_low": res.get("mem_free_fuzz_low", [None])[0],
                        "stages": res.get("mem_free_stages")}}
    out["parts_us"] = {k: list(res[k]) for k in PARTS if k in res}
    if "fuzz_worst_tick" in res:
        w = res["fuzz_worst_tick"]
        out["fuzz_worst_tick"] = {"us": w[0], "frames_decoded": w[1], "frames_sent": w[2],
                                  "set_gait_part": w[3], "state_before": w[4],
                                  "state_after": w[5]}
    if "fw_loop_errors" in res:
        out["fw_loop_errors"] = res["fw_loop_errors"]
    if "fuzz_counts" in res:
        c = res["fuzz_counts"]
        out["fuzz"] = {"frames": c[0], "dropped": c[1], "nacks": c[2], "loop_errors": c[3]}
    if fuel is not None:
        flo, fhi = factors["per_mfuel"]
        out["fuel"] = dict(fuel)
        # the wasm tier's fake HAL has no bus: a tick's estimate adds it
        out["real_ms_from_fuel"] = {
            k: [round((v / 1e3 * flo + (bus["us_per_tick"] if k in SENSOR_FIGURES else 0))
                      / 1000.0, 3),
                round((v / 1e3 * fhi + (bus["us_per_tick"] if k in SENSOR_FIGURES else 0))
                      / 1000.0, 3)]
            for k, v in fuel.items()}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=300)
    ap.add_argument("--json", action="store_true", help="print one JSON object only")
    ap.add_argument("--source", action="store_true",
                    help="the tree from source (the board compiles it), not as .mpy")
    ap.add_argument("--reference-codec", action="store_true",
                    help="leave out device/fast_codec (the core's own CRC and COBS)")
    ap.add_argument("--atmosphere", action="store_true",
                    help="every sensor reads atmosphere (no plant: each probe fails)")
    a = ap.parse_args()
    n = a.ticks
    res, wall, emulated, bus = run_on_pico(n, fast=not a.reference_codec, compile_=not a.source,
                                           plant=not a.atmosphere)
    import bench_tick
    import mpy
    fuel = {"core_tick": mpy.fuel_per_iteration(bench_tick.SETUP, "tick_loop(%d)", 500),
            "set_gait": mpy.fuel_per_iteration(bench_tick.SETUP, "gait_loop(%d)", 20)}
    rep = report(res, load_factors(), fuel, bus)
    rep["sensors"] = "atmosphere" if a.atmosphere else "plant"
    if a.json:
        print(json.dumps(rep, sort_keys=True))
        return
    lo, hi = rep["factor_real_per_emulated"]
    print("emulated Pico (rp2040js 1.4.1, MicroPython 1.29 RPI_PICO), %d ticks; "
          "%.1f s emulated in %.1f s wall" % (n, emulated, wall))
    print("real Pico (RP2040, 125 MHz): emulated CPU time x %.3f-%.3f (tools/pico_calibration.json,"
          " %s snippets), plus the sensor bus's %.0f us a tick (real time; %s)"
          % (lo, hi, rep["factor_group"], rep["bus_us_per_tick"],
             "the emulator times it" if rep["bus_emulated"] else "the emulator's bus takes none"))
    print("  %-40s %9s %9s   %s" % ("", "mean us", "max us", "real Pico ms: mean / worst"))
    for key, label in FIGURES:
        mean, mx = rep["emulated_us"][key]
        rm, rw = rep["real_mean_ms"][key], rep["real_ms"][key]
        print("  %-40s %9d %9d   %.1f-%.1f / %.1f-%.1f" % (label, mean, mx, rm[0], rm[1],
                                                        rw[0], rw[1]))
    for key in PARTS:
        if key in rep["parts_us"]:
            mean, mx = rep["parts_us"][key]
            print("  %-40s %9d %9d" % ("  of which " + key.replace("_", " "), mean, mx))
    m = rep["mem_free"]
    print("  gc.mem_free() after the imports and a collection: %d bytes; lowest over the "
          "run %d, at the end %d; before a tick of the fuzzed stream at least %s"
          % (m["start"], m["low"], m["end"], m["fuzz_low"]))
    if "fuzz" in rep:
        z = rep["fuzz"]
        print("  fuzzed stream: %d frames decoded, %d dropped, %d nacks, %d loop errors"
              % (z["frames"], z["dropped"], z["nacks"], z["loop_errors"]))
    print("WebAssembly MicroPython 1.27, the same code (fuel, deterministic):")
    for key in ("core_tick", "set_gait"):
        r = rep["real_ms_from_fuel"][key]
        print("  %-12s %8.0f fuel   real Pico %.1f-%.1f ms" % (key, fuel[key], r[0], r[1]))


if __name__ == "__main__":
    main()
