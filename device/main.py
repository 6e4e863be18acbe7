"""MicroPython entry point: vent, zero the sensors, then tick the core at a fixed rate
and serve the host over USB until told to STOP.

Files on the board: /main.py, /boot.py, /board.json, the device modules beside them
and the core in /lib/sorx (see `sorx deploy --dry-run`).

Whatever ends this function (an error while starting, STOP, Ctrl-C, a bug), every
valve and pump pin is driven off on the way out. The tick runs with the heap locked
(commands unlocked), so an allocation in the tick is a fault, not a GC pause. After
STOP with a watchdog running (it cannot be stopped), the board sets the maintenance
flag and resets itself; the next boot leaves everything off, starts no watchdog and
gives the REPL to `sorx deploy`.
"""
import time

import board_config
import maintenance
from sorx import calibration
from sorx.core import Core
from sorx.firmware import Firmware
from sorx.ticks import MonotonicClock


def start(board_path="board.json", stream=None, clock=None, sleep_us=None, max_ticks=0,
          wdt=True, calibration_path=None, flag=None, heap_lock=True):
    import machine
    cfg = board_config.load(board_path)
    flag = flag or maintenance.FileFlag()
    sleep_ms = getattr(time, "sleep_ms", lambda ms: None)
    if flag.take():
        board_config.pins_off(cfg)
        print("sorx: stopped for maintenance (STOP before the last reset): every actuator "
              "is off and the REPL is free; machine.reset() starts the firmware again")
        return None
    fw = None
    feed = None
    own_stream = stream is None
    try:
        from hal_machine import MachineHAL
        hal = MachineHAL(cfg)                      # every actuator off before anything else
        clock = clock or MonotonicClock()
        board_config.boot_vent(hal, cfg, sleep_ms)  # to atmosphere, so that zero means zero
        hal.zero(cfg["zero_samples"], sleep_ms)
        cal = calibration.load(calibration_path)
        core = Core(hal, clock, cal, board_config.actuator_map(cfg), cfg["link_timeout_ms"])
        if wdt:
            feed = machine.WDT(timeout=cfg["wdt_ms"]).feed
        if own_stream:
            from usb_stream import StdioStream
            stream = StdioStream()
        lock = unlock = None
        if heap_lock:
            import micropython           # CircuitPython-like builds may lack the lock
            lock = getattr(micropython, "heap_lock", None)
            unlock = getattr(micropython, "heap_unlock", None)
        fw = Firmware(core, stream, clock, cfg["tick_hz"], cfg["telemetry_hz"], feed,
                      lock, unlock)
        fw.run(sleep_us or time.sleep_us, max_ticks)
    finally:
        board_config.pins_off(cfg)
        if own_stream and stream is not None:
            stream.close()
    if fw.stopped and feed is not None:
        flag.set()
        sleep_ms(100)                              # let STOP's ack leave before the reset
        machine.reset()
    return fw


if __name__ == "__main__":
    start()
