"""Wrap-safe tick arithmetic and the injectable clocks.

Ticks are microseconds modulo ``TICKS_PERIOD`` (2**30, the period of ``ticks_us`` on
32-bit MicroPython ports). Every intermediate value stays inside a 31-bit small int,
so these functions never allocate on any port, and ``ticks_diff`` is right across a
wrap for intervals shorter than half the period (2**29 us, about 9 minutes).

The core counts two kinds of thing. The tick count (``Core.tick_count``) is a time:
it wraps at ``TICKS_PERIOD`` as ticks do, by comparing before it adds. Every event
counter (frames, errors, overruns, gait cycles) wraps at ``COUNT_PERIOD`` (2**28) by
masking after it adds: the sum before the mask, at most 2**28, is still a small int.
tests/test_counters.py checks that every core module keeps to these two periods.
"""
from ._compat import const

TICKS_PERIOD = 1 << 30
COUNT_PERIOD = 1 << 28
_TICKS_MAX = const(0x3FFFFFFF)
_TICKS_HALF = const(0x20000000)


def ticks_add(ticks, delta):
    """ticks + delta, wrapped into [0, TICKS_PERIOD); |delta| < TICKS_PERIOD / 2."""
    if delta >= 0:
        if ticks > _TICKS_MAX - delta:
            return ticks - (_TICKS_MAX - delta) - 1
        return ticks + delta
    if ticks < -delta:
        return ticks + delta + _TICKS_MAX + 1
    return ticks + delta


def ticks_diff(end, start):
    """Signed end - start, correct across one wrap of the counter."""
    d = end - start
    if d >= _TICKS_HALF:
        return d - _TICKS_HALF - _TICKS_HALF
    if d < -_TICKS_HALF:
        return d + _TICKS_HALF + _TICKS_HALF
    return d


# MicroPython's own ticks_diff (C; a call of the one above costs a tick several
# bytecode calls' worth, and the tick makes several) where its ticks period is this
# module's (2**30: 32-bit ports), on which the two agree for every pair of ticks
try:
    import time as _time
    if _time.ticks_add(0, -1) == _TICKS_MAX and _time.ticks_diff(0, _TICKS_MAX) == 1:
        ticks_diff = _time.ticks_diff  # noqa: F811
except (ImportError, AttributeError):      # CPython: no ticks_add
    pass


class MonotonicClock:
    """The host's clock: time.ticks_us on MicroPython, perf_counter_ns on CPython."""

    def __init__(self):
        import time
        us = getattr(time, "ticks_us", None)
        if us is None:
            pc = time.perf_counter_ns

            def us():
                return pc() // 1000
        elif time.ticks_add(0, -1) == _TICKS_MAX:
            # MicroPython's own wraps at 2**30 already: called as it is (the tick reads
            # the clock several times; a method and its mask cost more than the read)
            self.ticks_us = us
        self._us = us

    def ticks_us(self):
        return self._us() & _TICKS_MAX


class ManualClock:
    """A clock that only moves when told to: for the twin and for tests."""

    def __init__(self, start_us=0):
        self.now_us = start_us & _TICKS_MAX

    def ticks_us(self):
        return self.now_us

    def advance_us(self, delta_us):
        self.now_us = ticks_add(self.now_us, delta_us)
