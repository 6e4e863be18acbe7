"""CircuitPython entry point: the same firmware as main.py on CircuitPython's HAL,
clock and USB data port (boot.py enables usb_cdc's data port).

As in main.py, whatever ends start() leaves every valve and pump pin off, and after
STOP with a watchdog running the board sets the STOP flag (microcontroller.nvm) and
resets itself into an idle boot. Many CircuitPython boards have no watchdog: then
nothing resets a hung board, but every exception in the loop still writes every
actuator off in the same tick (sorx.firmware), and this function's exit does too.
"""
import time

import board_config
from sorx import calibration
from sorx.core import Core
from sorx.firmware import Firmware


def _watchdog(timeout_s):
    """microcontroller.watchdog's feed, or None where the board has none."""
    try:
        import microcontroller
        import watchdog
        wd = microcontroller.watchdog
        wd.timeout = timeout_s
        wd.mode = watchdog.WatchDogMode.RESET
        return wd.feed
    except (ImportError, AttributeError, NotImplementedError, ValueError, RuntimeError):
        return None


def _session_base():
    """A random start for this boot's session ids (0 where there is no urandom)."""
    try:
        import os
        b = os.urandom(2)
        return b[0] | (b[1] << 8)
    except (ImportError, AttributeError, OSError, NotImplementedError):
        return 0


def start(board_path="board.json", stream=None, clock=None, sleep_us=None, max_ticks=0,
          wdt=True, flag=None, calibration_path=None, session_base=None):
    from hal_circuitpython import (CdcStream, CircuitPythonClock, CircuitPythonHAL,
                                   NvmFlag)
    cfg = board_config.load(board_path)
    hal = CircuitPythonHAL(cfg)                    # every actuator off before anything else
    flag = flag or NvmFlag()
    if flag.take():
        print("sorx: stopped (STOP before the last reset): every actuator is off")
        return None
    fw = None
    feed = None
    try:
        clock = clock or CircuitPythonClock()
        sleep_ms = lambda ms: time.sleep(ms / 1000)  # noqa: E731
        hal.venting = board_config.boot_vent(hal, cfg, sleep_ms)   # (a relief: main.py)
        hal.zero(cfg["zero_samples"], sleep_ms)
        core = Core(hal, clock, calibration.load(calibration_path),
                    board_config.actuator_map(cfg), cfg["link_timeout_ms"])
        stream = stream or CdcStream()
        fw = Firmware(core, stream, clock, cfg["tick_hz"], cfg["telemetry_hz"], None,
                      session_base=_session_base() if session_base is None else session_base,
                      wdt_ms=cfg["wdt_ms"] if wdt else 0)
        if wdt:
            # last, just before the first tick: a timeout of a few ticks (wdt_ms)
            feed = _watchdog(cfg["wdt_ms"] / 1000)
            fw.wdt_feed = feed
        fw.run(sleep_us or (lambda us: time.sleep(us / 1e6)), max_ticks)
    finally:
        try:
            hal.all_off()
        except Exception as e:  # noqa: BLE001
            print("sorx: could not write every pin off:", e)
    if fw.stopped and feed is not None:
        import microcontroller
        flag.set()
        time.sleep(0.1)                            # let STOP's ack leave before the reset
        microcontroller.reset()
    return fw


if __name__ == "__main__":
    start()
