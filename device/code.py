"""CircuitPython entry point (same firmware, CircuitPython's HAL, clock and USB data
port). CircuitPython also runs boot.py, which here enables usb_cdc's data port."""
import time

import board_config
from sorx import calibration
from sorx.core import Core
from sorx.firmware import Firmware


def start(board_path="board.json"):
    from hal_circuitpython import CdcStream, CircuitPythonClock, CircuitPythonHAL
    cfg = board_config.load(board_path)
    hal = CircuitPythonHAL(cfg)
    clock = CircuitPythonClock()
    sleep_ms = lambda ms: time.sleep(ms / 1000)  # noqa: E731
    board_config.boot_vent(hal, cfg, sleep_ms)
    hal.zero(cfg["zero_samples"], sleep_ms)
    core = Core(hal, clock, calibration.load(), board_config.actuator_map(cfg),
                cfg["link_timeout_ms"])
    feed = None
    try:
        import microcontroller
        import watchdog
        microcontroller.watchdog.timeout = cfg["wdt_ms"] / 1000
        microcontroller.watchdog.mode = watchdog.WatchDogMode.RESET
        feed = microcontroller.watchdog.feed
    except (ImportError, AttributeError, NotImplementedError):
        pass
    fw = Firmware(core, CdcStream(), clock, cfg["tick_hz"], cfg["telemetry_hz"], feed)
    fw.run(lambda us: time.sleep(us / 1e6))


start()
