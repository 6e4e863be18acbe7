"""The host link on MicroPython: USB (or UART REPL) stdin/stdout as a byte stream that
never blocks. select.poll's ipoll() neither blocks nor, after its first call, allocates.
Ctrl-C (COBS frames may hold 0x03) is main.py's to turn off and on again.

Each tick reads first: input holds STOP and VENT, which act in the tick their last
byte is read, so each tick reads all its USB buffers hold. MicroPython has no
non-blocking bulk read of stdin (a readinto of n bytes waits for all n). On a build
whose stdin ring buffer is known (STDIN_RINGS: the rp2 port's `stdin_ringbuf`, a
ringbuf_t, at its address in that build, checked when the stream opens), the stream
takes the ring's bytes as MicroPython's own ringbuf_get does, in viper
(device/fast_codec.py), and an ipoll() between takes moves what TinyUSB's CDC FIFO
holds into the ring, until both are empty: 880 bytes (the 720 they hold full, and
what arrives meanwhile) in 3 ms of the emulated Pico's time, 3.4 us a byte.
Elsewhere bytes come one polled byte at a time, for as long as the tick's read budget
lasts (IO_BUDGET_US - DRAIN_US on the injected clock, checked every RX_CHUNK bytes),
until no byte has come for GAP_US (a USB packet on its way), or at once if there is
none: about 25 us a byte in viper.

Writing never waits for the host: MicroPython's stdout write blocks (up to 500 ms on
the rp2 port) once the USB CDC's buffer is full, and POLLOUT only promises room for one
byte. So frames go into a TX_LEN-byte ring, whole or not at all (`room()` says how much
fits, and the firmware drops and counts a frame that does not), and after the read the
ring drains one byte per POLLOUT, at most TX_PER_TICK bytes and, under a flood, only
for what is left of IO_BUDGET_US (at least 4 bytes a tick). Figures (emulated Pico,
tools/bench_firmware_io.py --pico and tools/bench_pico_flood.py): a byte out costs about
170 us.
"""
import select
import sys

from sorx.ticks import ticks_diff

TX_LEN = 512
TX_PER_TICK = 24
IO_BUDGET_US = 8000
RX_CHUNK = 32
GAP_US = 500
DRAIN_US = 2000
RING_SIZE = 512
# (os.uname().version, os.uname().machine, address of the port's stdin ring buffer) for
# the builds whose RAM layout is known: the stock build in sim2d/pico/firmware (found
# by sending bytes to its stdin unread and looking for the ringbuf_t that counts them)
STDIN_RINGS = (("v1.29.0-preview on 2026-12-15 (GNU 12.2.1 MinSizeRel)",
                "Raspberry Pi Pico with RP2040",
                0x20004354),)


def _fast(name):
    """fast_codec's `name` (viper), or None on a port without the native emitter."""
    try:
        import fast_codec
        return getattr(fast_codec, name)
    except (ImportError, SyntaxError, AttributeError, ValueError, NotImplementedError):
        return None


def stdin_ring(poll, rings=STDIN_RINGS):
    """The address of this build's stdin ring buffer (a ringbuf_t), or 0 where it is
    not known or does not look like one: its size RING_SIZE, its buffer in RAM, its
    indices inside it, and empty exactly when stdin does not poll readable."""
    try:
        import os
        import machine
        u = os.uname()
        mem16, mem32 = machine.mem16, machine.mem32
    except (ImportError, AttributeError):
        return 0
    for version, board, ring in rings:
        if u.version != version or u.machine != board:
            continue
        buf = mem32[ring]
        if mem16[ring + 4] != RING_SIZE or not 0x20000000 <= buf <= 0x20042000 - RING_SIZE:
            return 0
        for _ in range(3):       # (a USB packet may land between the poll and the look)
            ready = False
            for _ in poll.ipoll(0):
                ready = True
            g, p = mem16[ring + 6], mem16[ring + 8]
            if g >= RING_SIZE or p >= RING_SIZE:
                return 0
            if ready == (g != p):
                return ring
        return 0
    return 0


class StdioStream:
    def __init__(self, clock=None, budget_us=IO_BUDGET_US):
        if clock is None:
            from sorx.ticks import MonotonicClock
            clock = MonotonicClock()
        self._clock = clock
        self._budget_us = budget_us
        self._poll_read = _fast("poll_read") or _poll_read
        self._ring_read = _fast("ring_read") or _ring_read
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
        self._ring = stdin_ring(self._poll)     # 0: one polled byte at a time
        self._one = bytearray(1)
        self._tx = bytearray(TX_LEN)
        self._head = 0            # the next byte to send
        self._n = 0               # bytes waiting in the ring

    def readinto(self, buf):
        """What the host has sent, into buf, until buf is full, the tick's read budget
        is spent, or no byte came for GAP_US (none at all this tick: at once); then the
        output ring drains for what is left of the I/O budget (at least one byte's
        worth). Never waits longer."""
        clock = self._clock
        t0 = clock.ticks_us()
        n = self._read(buf, t0, self._budget_us - DRAIN_US)
        self.drain(t0)
        return n

    def _read(self, buf, t0, budget_us):
        if self._ring:
            return self._read_ring(buf, t0, budget_us)
        clock = self._clock
        n = 0
        limit = len(buf)
        last = t0
        while n < limit:
            end = n + RX_CHUNK
            if end > limit:
                end = limit
            k = self._poll_read(self._poll, self._in, self._one, buf, n, end)
            now = clock.ticks_us()
            if k == 0 or ticks_diff(now, t0) >= budget_us:
                return k
            if k > n:
                last = now
            elif ticks_diff(now, last) >= GAP_US:
                return k                  # the bytes stopped
            n = k
        return n

    def _read_ring(self, buf, t0, budget_us):
        """Take what the stdin ring holds; then, while stdin polls readable (the
        ipoll has moved what the CDC FIFO held into the ring), again; until buf is full
        or the budget is spent."""
        n = 0
        limit = len(buf)
        while True:
            n = self._ring_read(self._ring, buf, n, limit)
            if n >= limit or ticks_diff(self._clock.ticks_us(), t0) >= budget_us:
                return n
            ready = False
            for _ in self._poll.ipoll(0):
                ready = True
            if not ready:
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

    def drain(self, t0=None):
        """Send up to TX_PER_TICK ring bytes while the USB CDC has room for one more
        (never waits), and (t0 given) until the I/O budget from t0 is spent."""
        one = self._one
        tx = self._tx
        clock = self._clock
        k = 0
        while self._n and k < TX_PER_TICK:
            if k & 3 == 0 and k and t0 is not None and \
                    ticks_diff(clock.ticks_us(), t0) >= self._budget_us:
                return                    # the budget, checked every 4 bytes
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
    """fast_codec.poll_read's reference: bytes into buf[n:limit] while stdin polls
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


def _ring_read(ring, buf, n, limit):
    """fast_codec.ring_read's reference: the bytes the stdin ring at `ring` holds
    into buf[n:limit], taken as MicroPython's ringbuf_get takes them; the index
    reached."""
    import machine
    mem8, mem16 = machine.mem8, machine.mem16
    size, g, p = mem16[ring + 4], mem16[ring + 6], mem16[ring + 8]
    src = machine.mem32[ring]
    while g != p and n < limit:
        buf[n] = mem8[src + g]
        n += 1
        g += 1
        if g >= size:
            g = 0
    mem16[ring + 6] = g
    return n
