"""A fake CircuitPython `watchdog`."""


class WatchDogMode:
    RAISE = 1
    RESET = 2
