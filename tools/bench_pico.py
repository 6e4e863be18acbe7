"""The firmware's costs on the emulated Pico (the stock MicroPython build for the RP2040 in
rp2040js), beside the WebAssembly fuel of the same code (tools/bench_tick.py).

On the emulated Pico, with the real HAL (pins, machine.I2C to two emulated ADS1115s)
and the board file's calibration, each figure in emulated microseconds
(time.ticks_us): the core's tick while walking (mean, max), the firmware's tick
(Firmware.step: input, tick, telemetry every 10th) idle and with a SET_CHANNEL
arriving every tick, one set-gait command, one telemetry frame, and the lowest
gc.mem_free() over the run. The emulator's clock is not a Pico's (flash is 1-cycle
memory, and a plain loop runs about 4x slower in emulated time than on hardware):
compare versions of the code with it, not against the 10 ms budget as if exact.

    python tools/bench_pico.py [--ticks N]
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))

BENCH = r"""
import gc, time, micropython
micropython.kbd_intr(-1)
# the firmware's imports, as main.py makes them
import board_config, hal_machine
from sorx import calibration, messages as M, protocol as P
from sorx.core import Core
from sorx.firmware import Firmware
from sorx.gaits import LEFT, WALK
from sorx.ticks import MonotonicClock, ticks_diff
cfg = board_config.load()
hal = hal_machine.MachineHAL(cfg)
clock = MonotonicClock()
core = Core(hal, clock, calibration.load(), board_config.actuator_map(cfg), 0)
gc.collect()
print('RESULT mem_free_start', gc.mem_free())
low = [gc.mem_free()]
def note_low():
    f = gc.mem_free()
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
def locked_tick():
    micropython.heap_lock()
    core.tick()
    micropython.heap_unlock()
core.set_gait(WALK, 132.0)
stats('core_tick_walking', locked_tick, N)
class Stream:
    def __init__(self, frame):
        self.frame = frame
    def readinto(self, buf):
        f = self.frame
        if f is None:
            return 0
        for i in range(len(f)):
            buf[i] = f[i]
        return len(f)
    def write(self, buf):
        pass
idle = Stream(None)
fw = Firmware(core, idle, clock, 100, 10, None, micropython.heap_lock, micropython.heap_unlock,
              gc.mem_free)
stats('firmware_step_idle', fw.step, N)
fw.session = 7                   # the session that owns the board: its commands run
fw.stream = Stream(M.encode(P.SET_CHANNEL, 7, 7, channel=7, mode=1, desired_pa=10000))
stats('firmware_step_command_each_tick', fw.step, N)
core.set_gait(WALK, 132.0)
heights = [125.0, 128.0, 131.0, 132.0]
k = [0]
def gait():
    k[0] += 1
    core.set_gait(LEFT if k[0] & 1 else WALK, heights[k[0] & 3], 0.01)
stats('set_gait', gait, 20)
def telemetry():
    fw._send(P.TELEMETRY, M.fill_telemetry(fw.encoder, core, fw))
stats('telemetry_frame', telemetry, 50)
print('RESULT mem_free_low', low[0], gc.mem_free())
print('BENCH-DONE')
"""


def run_on_pico(n):
    from sorx.sim2d.pico.board import PicoBoard
    from sorx.desktop.deploy import staged_tree
    tree, cfg = staged_tree("pico_ads1115", overrides={"boot_vent_s": 0.1})
    with open(os.path.join(tree, "main.py"), "w") as f:
        f.write(BENCH.replace("N)", "%d)" % n))
    out = bytearray()
    t0 = time.monotonic()
    with PicoBoard(tree, cfg) as b:
        for _ in range(200000):
            out += b.step(10000, [0.0] * 8)
            if b"BENCH-DONE" in out or b"Traceback" in out and b">>>" in out[-8:]:
                break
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
    return res, wall, emulated


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=300)
    n = ap.parse_args().ticks
    res, wall, emulated = run_on_pico(n)
    import bench_tick
    import mpy
    tick_f = mpy.fuel_per_iteration(bench_tick.SETUP, "tick_loop(%d)", 500)
    gait_f = mpy.fuel_per_iteration(bench_tick.SETUP, "gait_loop(%d)", 20)
    print("emulated Pico (rp2040js 1.4.1, MicroPython 1.29 RPI_PICO), %d ticks; "
          "%.1f s emulated in %.1f s wall" % (n, emulated, wall))
    print("  %-36s %10s %10s" % ("", "mean us", "max us"))
    for key, label in (("core_tick_walking", "core tick, walking"),
                       ("firmware_step_idle", "firmware tick, idle (telemetry 1 in 10)"),
                       ("firmware_step_command_each_tick", "firmware tick, a command each tick"),
                       ("set_gait", "set-gait command"),
                       ("telemetry_frame", "one telemetry frame")):
        mean, mx = res[key]
        print("  %-36s %10d %10d" % (label, mean, mx))
    low, end = res["mem_free_low"]
    print("  gc.mem_free() after the imports and a collection: %d bytes; lowest over the "
          "run %d, at the end %d" % (res["mem_free_start"][0], low, end))
    print("WebAssembly MicroPython 1.27, the same code (fuel, deterministic):")
    print("  core tick, walking %.0f fuel; set-gait %.0f fuel" % (tick_f, gait_f))
    print(json.dumps({k: v for k, v in res.items()}))


if __name__ == "__main__":
    main()
