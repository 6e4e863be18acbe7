"""The wire format's CRC, COBS and delimiter scan, and telemetry's packers (i24 fields,
bits, bit pairs), as viper (machine code on the board), for the board's own Encoder and
Decoder, and the USB stream's reads (usb_stream's _poll_read and
_ring_read are their references): the same functions as sorx.protocol's reference ones (the
core's are the definition; tests/test_pico_timing.py holds these equal to them on
random inputs, on the emulated Pico). In plain Python a telemetry frame's CRC and
COBS cost about a 10 ms tick's worth on an RP2040 (tools/bench_pico.py).

Viper needs a port with the native emitter (the rp2 port has it) and code for its
architecture: the viper source is a string here, compiled by the board's own
MicroPython when this module imports (once, never in a tick), so that the file itself
is plain Python that mpy-cross compiles for any target. Where the source does not
compile (no emitter) the import fails with ImportError, and main.py and usb_stream.py
fall back to the core's reference functions.
"""
import micropython

from sorx.protocol import _CRC

_SOURCE = """
@micropython.viper
def crc16(buf, n: int, crc: int) -> int:
    '''CRC-16/CCITT-FALSE of buf[0:n], from crc (0xFFFF to start).'''
    t = ptr16(_CRC)
    b = ptr8(buf)
    c = crc
    for i in range(n):
        c = ((c << 8) & 0xFFFF) ^ t[((c >> 8) ^ b[i]) & 0xFF]
    return c


@micropython.viper
def cobs_encode(src, n: int, out, at: int) -> int:
    '''COBS of src[0:n] into out[at:], then the 0x00 delimiter; returns the end.'''
    s = ptr8(src)
    o = ptr8(out)
    code_at = at
    code = 1
    j = at + 1
    for i in range(n):
        c = s[i]
        if c == 0:
            o[code_at] = code
            code_at = j
            j += 1
            code = 1
        else:
            o[j] = c
            j += 1
            code += 1
            if code == 0xFF:
                o[code_at] = code
                code_at = j
                j += 1
                code = 1
    o[code_at] = code
    o[j] = 0
    return j + 1


@micropython.viper
def scan(buf, i: int, n: int, raw, k: int, cap: int) -> int:
    '''Copy buf[i:] into raw[k:] (never past raw[cap - 1]) up to the first 0x00 or n:
    returns that 0x00's index, or n.'''
    b = ptr8(buf)
    r = ptr8(raw)
    while i < n:
        c = b[i]
        if c == 0:
            return i
        if k < cap:
            r[k] = c
            k += 1
        i += 1
    return n


@micropython.viper
def put_i24s(buf, i: int, src, n: int, bad: int):
    '''src[0:n] (32-bit ints) as i24 fields from buf[i] on; beyond 24 bits: bad.'''
    b = ptr8(buf)
    s = ptr32(src)
    for k in range(n):
        v = s[k]
        if v < -0x7FFFFF or v > 0x7FFFFF:
            v = bad
        b[i] = v & 0xFF
        b[i + 1] = (v >> 8) & 0xFF
        b[i + 2] = (v >> 16) & 0xFF
        i += 3


@micropython.viper
def bits(src, n: int) -> int:
    '''The bits of src[0:n] (bytes): bit k set where src[k] is not 0.'''
    s = ptr8(src)
    r = 0
    for k in range(n):
        if s[k]:
            r |= 1 << k
    return r


@micropython.viper
def bits2(src, n: int) -> int:
    '''Two bits of each of src[0:n] (bytes, n <= 15): src[k] & 3 at bits 2k, 2k + 1.'''
    s = ptr8(src)
    r = 0
    for k in range(n):
        r |= (s[k] & 3) << (k + k)
    return r


@micropython.viper
def poll_read(poll, inp, one, buf, n: int, limit: int) -> int:
    '''usb_stream._poll_read (the reference): one byte at a time while stdin polls
    readable, into buf[n:limit]; the index reached.'''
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
def ring_read(ring: int, buf, n: int, limit: int) -> int:
    '''usb_stream._ring_read (the reference): the bytes MicroPython's stdin ring (a
    ringbuf_t at address ring: u8 *buf, u16 size, iget, iput) holds, into
    buf[n:limit], taken as its ringbuf_get takes them; the index reached.'''
    h = ptr16(ring + 4)
    size = h[0]
    g = h[1]
    p = h[2]
    src = ptr8(ptr32(ring)[0])
    b = ptr8(buf)
    while g != p and n < limit:
        b[n] = src[g]
        n += 1
        g += 1
        if g >= size:
            g = 0
    h[1] = g
    return n

@micropython.viper
def unframe(raw, n: int, out, cap: int) -> int:
    '''sorx.protocol.unframe (the reference): COBS of raw[0:n] into out (at most cap
    bytes) and the body's length and CRC checked, in one call: the body's length, or
    -1 to -4 (BAD_COBS, TOO_LONG, TOO_SHORT, BAD_CRC).'''
    r = ptr8(raw)
    o = ptr8(out)
    i = 0
    j = 0
    while i < n:
        code = r[i]
        i += 1
        end = i + code - 1
        if end > n:
            return -1
        while i < end:
            if j >= cap:
                return -2
            o[j] = r[i]
            j += 1
            i += 1
        if code != 0xFF and i < n:
            if j >= cap:
                return -2
            o[j] = 0
            j += 1
    if j < 8:
        return -3
    t = ptr16(_CRC)
    c = 0xFFFF
    m = j - 2
    for k in range(m):
        c = ((c << 8) & 0xFFFF) ^ t[((c >> 8) ^ o[k]) & 0xFF]
    if c != (o[m] | (o[m + 1] << 8)):
        return -4
    return j
"""

_g = {"micropython": micropython, "_CRC": _CRC}
try:
    exec(_SOURCE, _g)
except Exception as e:  # noqa: BLE001 - no native emitter on this port
    raise ImportError("no viper here: %s" % (e,))
crc16 = _g["crc16"]
cobs_encode = _g["cobs_encode"]
scan = _g["scan"]
put_i24s = _g["put_i24s"]
bits = _g["bits"]
bits2 = _g["bits2"]
unframe = _g["unframe"]
poll_read = _g["poll_read"]
ring_read = _g["ring_read"]
del _g, _SOURCE
