"""Runs first at power-up (and after every reset, a watchdog's included), on either
runtime. MicroPython: drive every actuator pin of the board file to off, so nothing
pumps while main.py (or a REPL) starts. CircuitPython: also enable usb_cdc's data
port, the firmware's link to the host. Errors here must not stop the boot."""
try:
    import usb_cdc  # CircuitPython only
    usb_cdc.enable(console=True, data=True)
except ImportError:
    pass
try:
    import machine  # noqa: F401  (MicroPython only; CircuitPython's code.py does this)
    import board_config
    board_config.pins_off(board_config.load())
except Exception as e:  # noqa: BLE001 - a missing board file leaves pins as they are
    print("sorx boot: pins not set:", e)
