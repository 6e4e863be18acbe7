"""The host link's per-byte loops compiled to machine code (viper), for a board whose
Python is too slow to keep up with its USB input: reading polled bytes, and decoding
frames (delimiters, COBS, CRC, header checks). Each is the algorithm of the core's
reference (sorx.protocol.Decoder.feed_many, feed and _decode; usb_stream's
_poll_read), and tests/test_pico_io.py holds the board's decoder to the reference on
the emulated Pico (the same drop and CRC counts for the same flood).

The viper source is compiled by the board itself when this module imports: mpy-cross
would need the board's -march, and a port without viper (CircuitPython; CPython in the
tests) keeps the reference code (`COMPILED` False). Compiling allocates; it runs once,
at import, never in a tick. Nothing here allocates when called.
"""
from sorx import protocol as P

_SOURCE = """
@micropython.viper
def poll_read(poll, inp, one, buf, n: int, limit: int) -> int:
    # one byte at a time while stdin polls readable, into buf[n:limit]; the index reached
    b = ptr8(buf)
    o = ptr8(one)
    while n < limit:
        ready = 0
        for _ in poll.ipoll(0):
            ready = 1
        if not ready:
            break
        if not inp.readinto(one):
            break
        b[n] = o[0]
        n += 1
    return n


@micropython.viper
def feed_many(buf, i: int, n: int, raw, out, table, lens, st) -> int:
    # Decoder.feed() of buf[i:n] up to the byte that completes a frame. st: the
    # decoder's state in and out (see _ST_*), errors as counts to add
    b = ptr8(buf)
    r = ptr8(raw)
    o = ptr8(out)
    t = ptr16(table)
    pl = ptr8(lens)
    s = ptr32(st)
    k = s[0]
    ov = s[1]
    while i < n:
        c = b[i]
        i += 1
        if c != 0:
            if k < MAX_WIRE:
                r[k] = c
                k += 1
            else:
                ov = 1
            continue
        m = k
        k = 0
        if ov:
            ov = 0
            s[8] = s[8] + 1
            continue
        if m == 0:
            continue
        # unstuff raw[0:m] into out
        q = 0
        j = 0
        err = 0
        plen = 0
        while q < m:
            code = r[q]
            q += 1
            end = q + code - 1
            if end > m:
                err = 10
                break
            while q < end:
                if j >= MAX_BODY:
                    err = 8
                    break
                o[j] = r[q]
                j += 1
                q += 1
            if err:
                break
            if code != 0xFF and q < m:
                if j >= MAX_BODY:
                    err = 8
                    break
                o[j] = 0
                j += 1
        if not err and j < HEADER + 2:
            err = 9
        if not err:
            crc = 0xFFFF
            q = 0
            while q < j - 2:
                crc = ((crc << 8) & 0xFFFF) ^ t[((crc >> 8) ^ o[q]) & 0xFF]
                q += 1
            if crc != (o[j - 2] | (o[j - 1] << 8)):
                err = 7
        if not err and o[0] != VERSION:
            err = 11
        if not err:
            plen = pl[o[3]]
            if plen == 255 or plen != j - HEADER - 2:
                err = 12
        if err:
            s[err] = s[err] + 1
            continue
        s[3] = o[3]
        s[4] = o[1] | (o[2] << 8)
        s[5] = o[4] | (o[5] << 8)
        q = 0
        while q < plen:
            o[q] = o[HEADER + q]
            q += 1
        s[6] = plen
        s[13] = s[13] + 1
        s[0] = k
        s[1] = ov
        s[2] = 1
        return i
    s[0] = k
    s[1] = ov
    s[2] = 0
    return i
"""
for _name, _v in (("MAX_WIRE", P.MAX_WIRE), ("MAX_BODY", P.MAX_BODY), ("HEADER", P.HEADER),
                  ("VERSION", P.VERSION)):
    _SOURCE = _SOURCE.replace(_name, str(_v))
# st: n_raw, overflow, result, msg_type, seq, session, n_payload; then counts to add:
# bad_crc, too_long, too_short, bad_cobs, bad_version, unknown, frames
_ST = 14

poll_read = _feed_many = None
COMPILED = False
try:
    import micropython  # noqa: F401  (the viper source's decorator)
    _g = {"micropython": micropython}
    exec(_SOURCE, _g)
    poll_read, _feed_many = _g["poll_read"], _g["feed_many"]
    COMPILED = True
    del _g
except Exception:  # noqa: BLE001 - no viper here (no emitter, a fake module): the
    pass           # reference code runs


class FastDecoder(P.Decoder):
    """sorx.protocol.Decoder whose feed_many() is compiled: the same frames, the same
    counters (and feed() is the reference's, on the same state)."""

    def __init__(self):
        P.Decoder.__init__(self)
        from array import array
        self._st = array("i", [0] * _ST)
        lens = bytearray(b"\xff" * 256)
        for t, n in P.PAYLOAD_LEN.items():
            lens[t] = n
        self._lens = lens
        self._crc = P._CRC

    def feed_many(self, buf, i, n):
        if not COMPILED:
            return P.Decoder.feed_many(self, buf, i, n)
        st = self._st
        st[0] = self.n_raw
        st[1] = self.overflow
        i = _feed_many(buf, i, n, self.raw, self.payload, self._crc, self._lens, st)
        self.n_raw = st[0]
        self.overflow = st[1]
        if st[7] or st[8] or st[9] or st[10] or st[11] or st[12] or st[13]:
            self._count()
        if st[2]:
            self.msg_type = st[3]
            self.seq = st[4]
            self.session = st[5]
            self.n_payload = st[6]
            self.result = P.FRAME
        else:
            self.result = P.NONE
        return i

    def _count(self):
        st = self._st
        w = 0xFFFFFFF
        self.bad_crc = (self.bad_crc + st[7]) & w
        self.too_long = (self.too_long + st[8]) & w
        self.too_short = (self.too_short + st[9]) & w
        self.bad_cobs = (self.bad_cobs + st[10]) & w
        self.bad_version = (self.bad_version + st[11]) & w
        self.unknown = (self.unknown + st[12]) & w
        self.frames = (self.frames + st[13]) & w
        for q in range(7, _ST):
            st[q] = 0
