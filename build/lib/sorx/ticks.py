"""Wrap-safe tick arithmetic and the injectable clocks.

Tick counts wrap at ``TICKS_PERIOD`` (2**30, as on MicroPython ports), so every value
stays a small int: comparing two ticks with ``ticks_diff`` never allocates and stays
right across a wrap as long as the interval is shorter than half the period
(2**29 us, about 9 minutes).
"""
from ._compat import const

TICKS_PERIOD = const(1 << 30)
_TICKS_MAX = const((1 << 30) - 1)
_TICKS_HALF = const(1 << 29)


def ticks_add(ticks, delta):
    """ticks + delta, wrapped into [0, TICKS_PERIOD)."""
    return (ticks + delta) & _TICKS_MAX


def ticks_diff(end, start):
    """Signed end - start, correct across one wrap of the counter."""
    return ((end - start + _TICKS_HALF) & _TICKS_MAX) - _TICKS_HALF


def ticks_less(a, b):
    return ticks_diff(b, a) > 0


class MonotonicClock:
    """The host's clock: time.ticks_us on MicroPython, perf_counter_ns on CPython."""

    def __init__(self):
        import time
        fn = getattr(time, "ticks_us", None)
        if fn is None:
            pc = time.perf_counter_ns

            def fn():
                return (pc() // 1000) & _TICKS_MAX
        self.ticks_us = fn


class ManualClock:
    """A clock that only moves when told to: for the twin and for tests."""

    def __init__(self, start_us=0):
        self.now_us = start_us & _TICKS_MAX

    def ticks_us(self):
        return self.now_us

    def advance_us(self, delta_us):
        self.now_us = (self.now_us + delta_us) & _TICKS_MAX
