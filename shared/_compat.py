"""What MicroPython has and CPython lacks (and back), in one place.

The core imports `const` and its buffer types from here so that every other module is
identical on both runtimes: on the board, compact arrays (no heap object per entry);
on CPython, lists, which index faster (a bytearray entry read and written: 48 ns, a
list's: 19 ns, CPython 3.11). Buffers handed to a HAL (the valves and pumps) stay
bytearrays on both.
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
    def byte_array(init):
        """A preallocated buffer of small unsigned ints: a bytearray (of length n,
        or of an iterable's values)."""
        return bytearray(init)

    def int_array(n, value=0):
        """A preallocated signed 32-bit integer buffer of length n: 4 bytes an
        entry and no heap object per value."""
        return array("i", [value] * n)
else:
    def byte_array(init):
        """A preallocated buffer of small unsigned ints (a list on CPython)."""
        return [0] * init if isinstance(init, int) else [int(v) for v in init]

    # CPython: ints are objects anyway, and a list indexes about twice as fast as
    # an array (the core's tick, tools/bench_tick.py)
    def int_array(n, value=0):
        """A preallocated integer buffer of length n."""
        return [value] * n


def _unique_pairs(pairs):
    d = {}
    for k, v in pairs:
        if k in d:
            raise ValueError("key %r appears twice in one object" % k)
        d[k] = v
    return d


def load_json(f):
    """json.load that refuses a key given twice in one object (plain json keeps the
    last, silently) where the runtime can tell; MicroPython's json takes no hook and
    keeps the last (the desktop checks a file before deploy stages it)."""
    import json
    try:
        return json.load(f, object_pairs_hook=_unique_pairs)
    except TypeError:                 # MicroPython: no object_pairs_hook
        f.seek(0)
        return json.load(f)
