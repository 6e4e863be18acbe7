"""What MicroPython has and CPython lacks (and back), in one place.

The core imports `const` and the array type from here so that every other module is
identical on both runtimes.
"""
try:
    from micropython import const  # noqa: F401
except ImportError:  # CPython
    def const(x):
        return x

from array import array  # noqa: F401  (both runtimes)


def int_array(n, value=0):
    """A preallocated signed 32-bit integer buffer of length n."""
    return array("i", [value] * n)
