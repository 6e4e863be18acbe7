"""The `micropython` module for running device/ on CPython: const, and a heap lock
that cannot lock CPython's heap but counts, so a test can see that the firmware
locks each tick and unlocks it again."""
DEPTH = [0]
LOCKS = [0]


def const(x):
    return x


def heap_lock():
    DEPTH[0] += 1
    LOCKS[0] += 1


def heap_unlock():
    DEPTH[0] -= 1
    return DEPTH[0]


def kbd_intr(c):
    pass
