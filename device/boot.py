"""Runs first at power-up (and after every reset, a watchdog's included), on either
runtime. MicroPython: drive every actuator pin of the board file to off, so nothing
pumps while main.py (or a REPL) starts, then start the power-on guard
(boot_guard.py): until main.py's boot vent, the vacuum path of any chamber that reads
above atmosphere runs (a pump the board does not run may be filling it while main.py
imports). CircuitPython: also enable usb_cdc's data port, the firmware's link to the
host. Errors here must not stop the boot."""
try:
    import usb_cdc  # CircuitPython only
    usb_cdc.enable(console=True, data=True)
except ImportError:
    pass
try:
    import machine  # noqa: F401  (MicroPython only; CircuitPython's code.py does this)
    import board_config
    cfg = board_config.load()
    board_config.pins_off(cfg)
    try:
        import boot_guard
        boot_guard.start(cfg)
    except Exception as e:  # noqa: BLE001 - the pins stay off; main.py's vent follows
        print("sorx boot: no power-on guard:", e)
except Exception as e:  # noqa: BLE001 - a missing board file leaves pins as they are
    print("sorx boot: pins not set:", e)
