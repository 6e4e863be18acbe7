"""Protocol and firmware costs.

CPython: frames encoded and decoded per second (a SET_CHANNEL and a TELEMETRY frame).
MicroPython 1.27 (wasm, deterministic fuel): fuel per frame decoded and encoded, and
the firmware tick's fuel with a SET_CHANNEL arriving every tick versus none.

    python tools/bench_protocol.py
"""
import sys
import timeit
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests"))

import mpy  # noqa: E402
from sorx import messages as M, protocol as P  # noqa: E402

FW_SETUP = """
from sorx import protocol as P, messages as M
from sorx.core import Core
from sorx.firmware import Firmware
from sorx.ticks import ManualClock
from fake_hal import FakeHAL

class Stream:
    def __init__(self, frame):
        self.frame = frame
        self.on = 0
    def readinto(self, buf):
        if not self.on:
            return 0
        f = self.frame
        for i in range(len(f)):
            buf[i] = f[i]
        return len(f)
    def write(self, buf):
        pass

FRAME = bytes(%(frame)r)
TEL = bytes(%(tel)r)
clock = ManualClock()
stream = Stream(FRAME)
core = Core(FakeHAL(), clock, command_timeout_ms=0)
fw = Firmware(core, stream, clock)
dec = P.Decoder()
enc = P.Encoder()

def ticks(n):
    for _ in range(n):
        clock.advance_us(10000)
        fw.step()

def decode(n):
    for _ in range(n):
        for b in TEL:
            dec.feed(b)

def encode(n):
    for _ in range(n):
        M.fill_telemetry(enc, core, fw)
        enc.finish(P.TELEMETRY, 1, P.TELEMETRY_LEN)
"""


def fuel(call, n, **fmt):
    return mpy.fuel_per_iteration(FW_SETUP % fmt, call, n)


def main():
    cmd = M.encode(P.SET_CHANNEL, 7, channel=3, mode=1, desired_pa=12000)
    tel = M.encode(P.TELEMETRY, 9, raw=bytes(range(P.TELEMETRY_LEN)))
    d = P.Decoder()

    def dec(frame):
        for b in frame:
            d.feed(b)
    n = 20000
    for name, frame in (("SET_CHANNEL (%d B)" % len(cmd), cmd), ("TELEMETRY (%d B)" % len(tel), tel)):
        t_dec = min(timeit.repeat(lambda: dec(frame), number=n, repeat=3)) / n
        t_enc = min(timeit.repeat(lambda: M.encode(P.TELEMETRY, 1, raw=bytes(P.TELEMETRY_LEN))
                                  if frame is tel else M.encode(P.SET_CHANNEL, 1, channel=3,
                                                                mode=1, desired_pa=1),
                                  number=n // 4, repeat=3)) / (n // 4)
        print("CPython  %-20s decode %8.0f frames/s   encode %8.0f frames/s"
              % (name, 1 / t_dec, 1 / t_enc))
    fmt = {"frame": cmd, "tel": tel}
    f_dec = fuel("decode(%d)", 200, **fmt)
    f_enc = fuel("encode(%d)", 200, **fmt)
    print("MicroPython fuel per TELEMETRY frame: decode %.0f, encode (fill + COBS + CRC) %.0f"
          % (f_dec, f_enc))
    idle = fuel("ticks(%d)", 300, **fmt)
    busy = fuel("stream.on = 1\nticks(%d)", 300, **fmt)
    print("MicroPython fuel per firmware tick: no command %.0f, a SET_CHANNEL every tick %.0f"
          " (x%.2f)" % (idle, busy, busy / idle))


if __name__ == "__main__":
    main()
