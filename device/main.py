"""MicroPython entry point: vent, zero the sensors, then tick the core at a fixed rate
and serve the host over USB until told to STOP.

Files on the board: /main.py, /boot.py, /board.json, the device modules beside them
and the core in /lib/sorx (see `sorx deploy --dry-run`).

Whatever ends this function (an error while starting, STOP, Ctrl-C, a bug), every
valve and pump pin is driven off on the way out. The tick runs with the heap locked
(commands unlocked), so an allocation in the tick is a fault, not a GC pause; what the
commands leave is collected between two ticks, where the wait for the next deadline has
room. After STOP with a watchdog running (started just before the first tick, with a
timeout of a few ticks: a tick that hangs anywhere resets the board and boot.py drives
every pin off; it cannot be stopped), the board sets the maintenance flag and resets
itself; the next boot leaves everything off, starts no watchdog and
gives the REPL to `sorx deploy`.
"""
import micropython

# Ctrl-C off from the first line: a host's COBS frames may hold 0x03, and one arriving
# while the modules below import would interrupt the boot (seen on the emulated Pico).
# start() gives it back whenever it returns (after STOP, or an error).
micropython.kbd_intr(-1)

_STOPPED = ("sorx: stopped for maintenance (STOP before the last reset): every actuator is "
            "off and the REPL is free; machine.reset() starts the firmware again")


def _stopped_for_maintenance():
    """Run as the board's main.py: take the STOP flag before anything else is imported,
    so that a board stopped for maintenance gives the REPL at once (the core's imports
    from source take seconds; boot.py's guard meanwhile holds only vacuum paths)."""
    try:
        import maintenance
        return maintenance.default_flag().take()
    except Exception:  # noqa: BLE001 - no flag to read: the firmware runs
        return False


_MAINTENANCE = __name__ == "__main__" and _stopped_for_maintenance()
if not _MAINTENANCE:
    try:
        import time

        try:
            # first: its machine code needs a contiguous block, which the core's import
            # (its parse trees freed around what stays) may not leave (a MemoryError at boot)
            import fast_codec  # noqa: F401
        except (ImportError, SyntaxError, AttributeError, ValueError, NotImplementedError):
            pass
        try:
            import fast_sensors  # noqa: F401  (the same: machine code, a block of its own)
        except (ImportError, SyntaxError, AttributeError, ValueError, NotImplementedError):
            pass
        # second: the core's largest module, whose compiled loops (from source) need the
        # largest blocks, while the heap is still in few pieces
        # each import's parse tree collected before the next: from source, the heap
        # left in pieces failed the boot's last import (a 1280-byte block). Not on the
        # unix port the tests run this in: its collection mid-import faults under WASI.
        import gc
        import sys
        _collect = gc.collect if sys.platform != "linux" else (lambda: None)
        _collect()
        from sorx import safety  # noqa: F401
        _collect()
        import board_config
        import maintenance
        from sorx import calibration
        _collect()
        from sorx.core import Core
        _collect()
        from sorx.firmware import Firmware
        from sorx.ticks import MonotonicClock
        import hal_machine  # noqa: F401  (the HAL and the host's stream too, before the
        import usb_stream  # noqa: F401   boot's buffers take the heap)
        _collect()
    except BaseException:
        micropython.kbd_intr(3)                   # a broken install: the REPL as usual
        raise


def start(board_path="board.json", stream=None, clock=None, sleep_us=None, max_ticks=0,
          wdt=True, calibration_path=None, flag=None, heap_lock=True, collect=True,
          session_base=None):
    try:
        return _start(board_path, stream, clock, sleep_us, max_ticks, wdt, calibration_path,
                      flag, heap_lock, collect, session_base)
    finally:
        micropython.kbd_intr(3)                    # Ctrl-C again, for the REPL


def _codec():
    """The board's machine-code CRC and COBS (fast_codec.py, viper), or None (the core's
    reference functions) on a port without the native emitter."""
    try:
        import fast_codec
        return fast_codec
    except (ImportError, SyntaxError, AttributeError, ValueError, NotImplementedError):
        return None                  # no viper here (SyntaxError on MicroPython, a
                                     # micropython module without it elsewhere)


def _guard_stop():
    """Stop boot.py's power-on guard (boot_guard.py), if it runs: its vacuum paths
    stay open until the HAL's pins-off, and the boot vent right after reopens those
    still above atmosphere."""
    try:
        import boot_guard
    except ImportError:
        return
    boot_guard.stop()


def _session_base():
    """Where this boot's session ids start: random where the port has os.urandom,
    so that a host left over from before a reset cannot hold a new boot's session."""
    try:
        import os
        b = os.urandom(2)
        return b[0] | (b[1] << 8)
    except (ImportError, AttributeError, OSError, NotImplementedError):
        return 0


def _start(board_path, stream, clock, sleep_us, max_ticks, wdt, calibration_path, flag,
           heap_lock, collect, session_base):
    import machine
    cfg = board_config.load(board_path)
    flag = flag or maintenance.default_flag()
    sleep_ms = getattr(time, "sleep_ms", lambda ms: None)
    if flag.take():
        _guard_stop()
        board_config.pins_off(cfg)
        print(_STOPPED)
        return None
    fw = None
    feed = None
    own_stream = stream is None
    try:
        from hal_machine import MachineHAL
        _guard_stop()                              # boot.py's guard hands over the pins
        hal = MachineHAL(cfg)                      # every actuator off before anything else
        clock = clock or MonotonicClock()
        # to atmosphere, so that zero means zero; a chamber still venting when the time
        # runs out keeps its vacuum path open, and the core starts it in a relief
        hal.venting = board_config.boot_vent(hal, cfg, sleep_ms)
        hal.zero(cfg["zero_samples"], sleep_ms)
        cal = calibration.load(calibration_path)
        core = Core(hal, clock, cal, board_config.actuator_map(cfg), cfg["link_timeout_ms"])
        if own_stream:
            from usb_stream import StdioStream
            stream = StdioStream(clock)
        lock = unlock = None
        if heap_lock:                    # CircuitPython-like builds may lack the lock
            lock = getattr(micropython, "heap_lock", None)
            unlock = getattr(micropython, "heap_unlock", None)
        import gc
        fw = Firmware(core, stream, clock, cfg["tick_hz"], cfg["telemetry_hz"], None,
                      lock, unlock, getattr(gc, "mem_free", None),
                      session_base=_session_base() if session_base is None else session_base,
                      wdt_ms=cfg["wdt_ms"] if wdt else 0, codec=_codec(),
                      collect=gc.collect if collect else None)
        if collect:
            gc.collect()      # what compiling the modules left behind, before the loop
        if wdt:
            # started last, just before the first tick: its timeout is a few ticks
            # (board file's wdt_ms), which the boot's vent and zero would outlast
            feed = machine.WDT(timeout=cfg["wdt_ms"]).feed
            fw.wdt_feed = feed
        fw.run(sleep_us or time.sleep_us, max_ticks)
    finally:
        board_config.pins_off(cfg)
        if own_stream and stream is not None:
            stream.close()
    if fw.stopped and feed is not None:
        try:
            flag.set()
        except OSError as e:                       # then the watchdog's reset runs the
            print("sorx: STOP flag not set:", e)    # firmware again: say so, do not hide it
            return fw
        sleep_ms(100)                              # let STOP's ack leave before the reset
        machine.reset()
    return fw


def _maintenance_boot():
    """The boot after STOP: every pin off, the REPL free, none of the core imported."""
    try:
        _guard_stop()
        import board_config
        board_config.pins_off(board_config.load())
    except Exception as e:  # noqa: BLE001 - boot.py drove the pins off already
        print("sorx: pins not set:", e)
    print(_STOPPED)
    micropython.kbd_intr(3)


if __name__ == "__main__":
    if _MAINTENANCE:
        _maintenance_boot()
    else:
        start()
