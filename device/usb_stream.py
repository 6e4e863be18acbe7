"""The host link on MicroPython: USB (or UART REPL) stdin/stdout as a byte stream that
never blocks. select.poll's ipoll() neither blocks nor, after its first call, allocates.
Ctrl-C (COBS frames may hold 0x03) is main.py's to turn off and on again.

Reading takes one byte at a time while stdin polls readable (MicroPython has no
non-blocking bulk read of stdin: a readinto of n bytes waits for all n), in viper
(device/native_io.py) where the port has it, for as long as the tick's I/O budget
lasts (IO_BUDGET_US on the injected clock, from the start of the read, checked every
RX_CHUNK bytes) or until the bytes stop. Writing never waits
for the host: MicroPython's stdout write blocks (up to 500 ms on the rp2 port) once the
USB CDC's buffer is full, and POLLOUT only promises room for one byte. So frames go
into a TX_LEN-byte ring, whole or not at all (`room()` says how much fits, and the
firmware drops and counts a frame that does not), and the ring drains one byte per
POLLOUT, at most TX_PER_TICK bytes on each read (each tick reads once). On the
emulated Pico a polled byte costs about 50 us in and 120 us out (tools/
bench_firmware_io.py), hence the budgets: 24 bytes out a tick, and reading while the
budget lasts.
"""
import select
import sys

import native_io
from sorx.ticks import ticks_diff

TX_LEN = 512
TX_PER_TICK = 24
IO_BUDGET_US = 5000
RX_CHUNK = 32


class StdioStream:
    def __init__(self, clock=None, budget_us=IO_BUDGET_US):
        if clock is None:
            from sorx.ticks import MonotonicClock
            clock = MonotonicClock()
        self._clock = clock
        self._budget_us = budget_us
        self._poll_read = native_io.poll_read or _poll_read
        self._in = sys.stdin.buffer
        self._out = sys.stdout.buffer
        self._poll = select.poll()
        self._poll.register(sys.stdin, select.POLLIN)
        self._poll_out = select.poll()
        self._poll_out.register(sys.stdout, select.POLLOUT)
        # the first ipoll() allocates the poll object's result tuple: do it here, not
        # in the first (heap-locked) tick, where it raised MemoryError on the rp2 port
        for _ in self._poll.ipoll(0):
            break
        for _ in self._poll_out.ipoll(0):
            break
        self._one = bytearray(1)
        self._tx = bytearray(TX_LEN)
        self._head = 0            # the next byte to send
        self._n = 0               # bytes waiting in the ring

    def readinto(self, buf):
        """What the host has sent, into buf, until the bytes stop, buf is full or the
        tick's I/O budget is spent (whichever first); never waits."""
        clock = self._clock
        t0 = clock.ticks_us()
        self.drain()
        n = 0
        limit = len(buf)
        while n < limit:
            end = n + RX_CHUNK
            if end > limit:
                end = limit
            k = self._poll_read(self._poll, self._in, self._one, buf, n, end)
            if k < end:
                return k                  # no more bytes now
            n = k
            if ticks_diff(clock.ticks_us(), t0) >= self._budget_us:
                break
        return n

    def room(self):
        """Bytes a write takes now, without waiting."""
        return TX_LEN - self._n

    def write(self, buf):
        """All of buf into the ring (sent on the next reads), or nothing
        (returns 0) if it does not fit."""
        n = len(buf)
        if n > TX_LEN - self._n:
            return 0
        tx = self._tx
        k = self._head + self._n
        for i in range(n):
            if k >= TX_LEN:
                k -= TX_LEN
            tx[k] = buf[i]
            k += 1
        self._n += n
        return n

    def drain(self):
        """Send up to TX_PER_TICK ring bytes while the USB CDC has room for one more
        (never waits)."""
        one = self._one
        tx = self._tx
        k = 0
        while self._n and k < TX_PER_TICK:
            k += 1
            ready = False
            for _ in self._poll_out.ipoll(0):
                ready = True
            if not ready:
                return
            one[0] = tx[self._head]
            self._out.write(one)
            self._head += 1
            if self._head >= TX_LEN:
                self._head = 0
            self._n -= 1

    def close(self):
        pass


def _poll_read(poll, inp, one, buf, n, limit):
    """native_io.poll_read's reference: bytes into buf[n:limit] while stdin polls
    readable; the index reached."""
    while n < limit:
        ready = False
        for _ in poll.ipoll(0):
            ready = True
        if not ready:
            break
        if not inp.readinto(one):
            break
        buf[n] = one[0]
        n += 1
    return n
