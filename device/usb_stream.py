"""The host link on MicroPython: USB (or UART REPL) stdin/stdout as a byte stream that
never blocks. select.poll's ipoll() neither blocks nor, after its first call, allocates.
Ctrl-C (COBS frames may hold 0x03) is main.py's to turn off and on again.

Reading takes one byte at a time while stdin polls readable (MicroPython has no
non-blocking bulk read of stdin), at most RX_PER_TICK bytes a call. Writing never waits
for the host: MicroPython's stdout write blocks (up to 500 ms on the rp2 port) once the
USB CDC's buffer is full, and POLLOUT only promises room for one byte. So frames go
into a TX_LEN-byte ring, whole or not at all (`room()` says how much fits, and the
firmware drops and counts a frame that does not), and the ring drains one byte per
POLLOUT, at most TX_PER_TICK bytes on each read (each tick reads once). On the
emulated Pico a polled byte costs about 50 us in and 120 us out (tools/
bench_firmware_io.py), hence the budgets: 64 in and 24 out a tick, 6.4 and 2.4 kB/s.
"""
import select
import sys

TX_LEN = 512
RX_PER_TICK = 64
TX_PER_TICK = 24


class StdioStream:
    def __init__(self):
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
        self.drain()
        n = 0
        limit = len(buf)
        if limit > RX_PER_TICK:
            limit = RX_PER_TICK
        one = self._one
        while n < limit:
            ready = False
            for _ in self._poll.ipoll(0):
                ready = True
            if not ready:
                break
            if not self._in.readinto(one):
                break
            buf[n] = one[0]
            n += 1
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
