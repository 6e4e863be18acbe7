"""The host link on MicroPython: USB (or UART REPL) stdin/stdout as a non-blocking
byte stream. select.poll's ipoll() neither blocks nor, after its first call, allocates.
Ctrl-C (COBS frames may hold 0x03) is main.py's to turn off and on again."""
import select
import sys


class StdioStream:
    def __init__(self):
        self._in = sys.stdin.buffer
        self._out = sys.stdout.buffer
        self._poll = select.poll()
        self._poll.register(sys.stdin, select.POLLIN)
        # the first ipoll() allocates the poll object's result tuple: do it here, not
        # in the first (heap-locked) tick, where it raised MemoryError on the rp2 port
        for _ in self._poll.ipoll(0):
            break
        self._one = bytearray(1)

    def readinto(self, buf):
        n = 0
        limit = len(buf)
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

    def write(self, buf):
        self._out.write(buf)

    def close(self):
        pass
