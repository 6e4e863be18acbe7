"""A fake CircuitPython `microcontroller`: nvm, reset(), and a watchdog that cannot be
stopped (set HAS_WATCHDOG[0] = False for a board without one)."""
nvm = bytearray(16)
RESETS = [0]
FEEDS = [0]
HAS_WATCHDOG = [True]


class _Watchdog:
    timeout = None
    mode = None

    def feed(self):
        FEEDS[0] += 1


def reset():
    RESETS[0] += 1


def reset_state(has_watchdog=True):
    nvm[:] = bytes(16)
    RESETS[0] = 0
    FEEDS[0] = 0
    HAS_WATCHDOG[0] = has_watchdog


def __getattr__(name):
    if name == "watchdog" and HAS_WATCHDOG[0]:
        return _WD
    raise AttributeError(name)


_WD = _Watchdog()
