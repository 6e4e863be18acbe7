"""Cost of one eight-channel tick of the core, next to the bare HAL I/O it wraps.

MicroPython figures are wasmtime fuel (deterministic: the same on every run and
machine); CPython figures are microseconds (best of several repeats). The tick walks
(gait clock, Algorithm 1, safety, shared pumps) over the fake HAL of the tests.

    python tools/bench_tick.py [--ticks N]
"""
import argparse
import sys
import timeit
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests"))

import mpy  # noqa: E402

SETUP = """
from sorx.core import Core
from sorx.gaits import WALK
from sorx.ticks import ManualClock
from fake_hal import FakeHAL
hal = FakeHAL()
clock = ManualClock()
core = Core(hal, clock, command_timeout_ms=0)
core.set_gait(WALK, 132.0)
ctrl = core.ctrl
buf = core.pressure_pa
def tick_loop(n):
    for _ in range(n):
        clock.advance_us(10000)
        core.tick()
def hal_loop(n):
    for _ in range(n):
        clock.advance_us(10000)
        hal.read_pressures_pa(buf)
        hal.write_actuators(ctrl.valves, ctrl.pumps)
"""


def cpython_us(loop, n):
    ns = {}
    exec(SETUP, ns)
    best = min(timeit.repeat(lambda: ns[loop](n), number=1, repeat=5))
    return best / n * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=2000)
    n = ap.parse_args().ticks
    sys.path.insert(0, str(REPO))
    tick_f = mpy.fuel_per_iteration(SETUP, "tick_loop(%d)", n)
    hal_f = mpy.fuel_per_iteration(SETUP, "hal_loop(%d)", n)
    tick_us, hal_us = cpython_us("tick_loop", n), cpython_us("hal_loop", n)
    print("one eight-channel tick, walking, %d ticks" % n)
    print("  MicroPython 1.27 (wasm) fuel/tick : %9.0f   bare HAL I/O: %9.0f   ratio %.2f"
          % (tick_f, hal_f, tick_f / hal_f))
    print("  CPython %d.%d         us/tick   : %9.2f   bare HAL I/O: %9.2f   ratio %.2f"
          % (sys.version_info[0], sys.version_info[1], tick_us, hal_us, tick_us / hal_us))


if __name__ == "__main__":
    main()
