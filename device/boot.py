"""Runs first at power-up, on either runtime. MicroPython: drive every actuator pin of
the board file to off, so nothing pumps while main.py (or a REPL) starts.
CircuitPython: also enable usb_cdc's data port, the firmware's link to the host.
Errors here must not stop the boot."""
try:
    import usb_cdc  # CircuitPython only
    usb_cdc.enable(console=True, data=True)
except ImportError:
    pass
try:
    import json
    import machine
    with open("board.json") as f:
        _cfg = json.load(f)
    _off = 0 if _cfg.get("active_high", True) else 1
    for _p in list(_cfg["valves"]) + list(_cfg["pumps"]):
        machine.Pin(_p, machine.Pin.OUT, value=_off)
except Exception as e:  # noqa: BLE001 - a missing board file leaves pins as they are
    print("sorx boot: pins not set:", e)
