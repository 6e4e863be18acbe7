"""A fake CircuitPython `supervisor`: ticks_ms from a clock the test advances, with
the real one's 2**29 ms period."""
NOW_MS = [0]


def ticks_ms():
    return NOW_MS[0] & ((1 << 29) - 1)
