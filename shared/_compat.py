"""What MicroPython has and CPython lacks (and back), in one place.

The core imports `const` and the array type from here so that every other module is
identical on both runtimes.
"""
try:
    from micropython import const  # noqa: F401
    _MICROPYTHON = True
except ImportError:  # CPython
    _MICROPYTHON = False

    def const(x):
        return x

from array import array  # noqa: F401  (both runtimes)

if _MICROPYTHON:
    def int_array(n, value=0):
        """A preallocated signed 32-bit integer buffer of length n: 4 bytes an
        entry and no heap object per value."""
        return array("i", [value] * n)
else:
    # CPython: ints are objects anyway, and a list indexes about twice as fast as
    # an array (the core's tick, tools/bench_tick.py)
    def int_array(n, value=0):
        """A preallocated integer buffer of length n."""
        return [value] * n
