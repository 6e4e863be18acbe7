"""MicroPython entry point: vent, zero the sensors, then tick the core at a fixed rate
and serve the host over USB until told to STOP (then the REPL is back for deploys).

Files on the board: /main.py, /boot.py, /board.json, the device modules beside them
and the core in /lib/sorx (see `sorx deploy --dry-run`).
"""
import time

import board_config
from sorx import calibration
from sorx.core import Core
from sorx.firmware import Firmware
from sorx.ticks import MonotonicClock


def start(board_path="board.json", stream=None, clock=None, sleep_us=None, max_ticks=0,
          wdt=True, calibration_path=None):
    cfg = board_config.load(board_path)
    from hal_machine import MachineHAL
    hal = MachineHAL(cfg)                      # every actuator off before anything else
    clock = clock or MonotonicClock()
    sleep_ms = getattr(time, "sleep_ms", lambda ms: None)
    board_config.boot_vent(hal, cfg, sleep_ms)  # to atmosphere, so that zero means zero
    hal.zero(cfg["zero_samples"], sleep_ms)
    cal = calibration.load(calibration_path)
    core = Core(hal, clock, cal, board_config.actuator_map(cfg), cfg["link_timeout_ms"])
    feed = None
    if wdt:
        import machine
        feed = machine.WDT(timeout=cfg["wdt_ms"]).feed
    own_stream = stream is None
    if own_stream:
        from usb_stream import StdioStream
        stream = StdioStream()
    fw = Firmware(core, stream, clock, cfg["tick_hz"], cfg["telemetry_hz"], feed)
    try:
        fw.run(sleep_us or time.sleep_us, max_ticks)
    finally:
        if own_stream:
            stream.close()
    return fw


if __name__ == "__main__":
    start()
