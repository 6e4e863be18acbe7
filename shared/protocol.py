"""The serial protocol between a host and the board: one implementation, both ends.

A frame on the wire is 0x00, COBS(body), 0x00; COBS never puts a 0x00 inside, and the
leading delimiter keeps a half-received frame from swallowing the next one.
body = version u8 | seq u16 | type u8 | session u16 | payload | crc u16, little-endian,
CRC-16/
CCITT-FALSE (poly 0x1021, init 0xFFFF, the one binascii.crc_hqx(data, 0xFFFF) gives)
over everything before it. `session` is the host's session (HELLO opens one, the board
returns its id) on host frames and the board's current session on the board's. Every byte is documented in docs/protocol.md.

The decoder takes bytes one at a time into preallocated buffers, allocates nothing,
and never raises: a bad CRC, a frame too short or too long, a bad COBS code, another
protocol version or an unknown type is counted and dropped, and decoding carries on
with the next delimiter. Encoders write into a caller's preallocated buffer and
return the length. `crc16`, `cobs_encode`, `unframe` (COBS and CRC of a frame in) and
`scan` here are the reference implementations; an Encoder or Decoder given a `codec` (an
object with the same functions, e.g. a board's machine-code ones, device/fast_codec.py)
calls its instead
(and an Encoder its `put_i24s` and `bits`, a payload's packers, where it has them). Integers are assembled from bytes so that no value leaves a small
int (signed values are 24-bit: +/-8.3 MPa is plenty for pressures in Pa).
"""
from ._compat import array, const

VERSION = const(7)

# host -> board
HELLO = const(0x01)
SET_GAIT = const(0x02)
SET_CHANNEL = const(0x03)
CLEAR_FAULT = const(0x04)
HEARTBEAT = const(0x05)
STOP = const(0x06)           # every actuator off at once, leave the loop (for deployment)
HELLO_TAKE = const(1)        # HELLO's flags: open a session (a host that commands)
HELLO_MEASURE = const(2)     # ... in measure mode (with take: sorx calibrate rates)
# board -> host
VERSION_INFO = const(0x81)
TELEMETRY = const(0x82)
ACK = const(0x83)
NACK = const(0x84)
TYPE_NAMES = {HELLO: "hello", SET_GAIT: "set_gait", SET_CHANNEL: "set_channel",
              CLEAR_FAULT: "clear_fault", HEARTBEAT: "heartbeat", STOP: "stop",
              VERSION_INFO: "version", TELEMETRY: "telemetry", ACK: "ack", NACK: "nack"}
# payload length of each type (telemetry: TELEMETRY_LEN)
PAYLOAD_LEN = {HELLO: 1, SET_GAIT: 6, SET_CHANNEL: 5, CLEAR_FAULT: 1, HEARTBEAT: 0,
               STOP: 0, VERSION_INFO: 12, ACK: 3, NACK: 4}
N_CH = const(8)
TELEMETRY_LEN = const(102)
PAYLOAD_LEN[TELEMETRY] = TELEMETRY_LEN

HEADER = const(6)            # version, seq (2), type, session (2)
MAX_PAYLOAD = const(102)
MAX_BODY = const(110)        # HEADER + MAX_PAYLOAD + CRC
MAX_WIRE = const(113)        # COBS adds one byte per 254, plus the two delimiters

_WRAP = const(0xFFFFFFF)     # counters wrap at 2**28: always a small int

# decoder results
NONE = const(0)
FRAME = const(1)
ERROR = const(2)


def _crc_table():
    t = array("H", [0] * 256)
    for i in range(256):
        c = i << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021) if c & 0x8000 else (c << 1)
        t[i] = c & 0xFFFF
    return t


_CRC = _crc_table()


def crc16(buf, n, crc=0xFFFF):
    """CRC-16/CCITT-FALSE of buf[0:n]."""
    t = _CRC
    for i in range(n):
        crc = ((crc << 8) & 0xFFFF) ^ t[((crc >> 8) ^ buf[i]) & 0xFF]
    return crc


def put_u16(buf, i, v):
    buf[i] = v & 0xFF
    buf[i + 1] = (v >> 8) & 0xFF


def get_u16(buf, i):
    return buf[i] | (buf[i + 1] << 8)


def put_i16(buf, i, v):
    put_u16(buf, i, v & 0xFFFF)


def get_i16(buf, i):
    v = buf[i] | (buf[i + 1] << 8)
    return v - 0x10000 if v & 0x8000 else v


def put_i24(buf, i, v):
    v &= 0xFFFFFF
    buf[i] = v & 0xFF
    buf[i + 1] = (v >> 8) & 0xFF
    buf[i + 2] = (v >> 16) & 0xFF


def get_i24(buf, i):
    v = buf[i] | (buf[i + 1] << 8) | (buf[i + 2] << 16)
    return v - 0x1000000 if v & 0x800000 else v


def put_i24s(buf, i, src, n, bad):
    """src[0:n] as i24 fields from buf[i] on, one after another; a value beyond 24
    bits is written as `bad` (telemetry's pressures and setpoints)."""
    for k in range(n):
        v = src[k]
        if not -0x7FFFFF <= v <= 0x7FFFFF:
            v = bad
        buf[i] = v & 0xFF
        buf[i + 1] = (v >> 8) & 0xFF
        buf[i + 2] = (v >> 16) & 0xFF
        i += 3


def bits(src, n):
    """The bits of src[0:n], bit k set where src[k] is not 0 (telemetry's valves)."""
    r = 0
    bit = 1
    for k in range(n):
        if src[k]:
            r |= bit
        bit <<= 1
    return r


def bits2(src, n):
    """Two bits of each of src[0:n], src[k] & 3 at bits 2k and 2k + 1 (telemetry's
    modes and faults)."""
    r = 0
    s = 0
    for k in range(n):
        r |= (src[k] & 3) << s
        s += 2
    return r


def put_u30(buf, i, v):
    """An unsigned 30-bit count (tick counters) in 4 bytes."""
    v &= 0x3FFFFFFF
    buf[i] = v & 0xFF
    buf[i + 1] = (v >> 8) & 0xFF
    buf[i + 2] = (v >> 16) & 0xFF
    buf[i + 3] = (v >> 24) & 0xFF


def get_u30(buf, i):
    return buf[i] | (buf[i + 1] << 8) | (buf[i + 2] << 16) | ((buf[i + 3] & 0x3F) << 24)


class Encoder:
    """Frames into one preallocated wire buffer: `payload` is filled by the caller,
    then `finish(type, seq, n)` returns how many bytes of `wire` to send."""

    def __init__(self, codec=None, wire=None):
        self.body = bytearray(MAX_BODY)
        self.wire = bytearray(MAX_WIRE) if wire is None else wire   # one may be shared
        self.payload_at = HEADER
        self._crc = crc16 if codec is None else codec.crc16
        self._cobs = cobs_encode if codec is None else codec.cobs_encode
        # (a payload's packers, the codec's where it has them)
        self.put_i24s = getattr(codec, "put_i24s", put_i24s)
        self.bits = getattr(codec, "bits", bits)
        self.bits2 = getattr(codec, "bits2", bits2)

    def finish(self, msg_type, seq, n_payload, session=0):
        b = self.body
        b[0] = VERSION
        b[1] = seq & 0xFF                    # (the u16s in place: a tick sends frames)
        b[2] = (seq >> 8) & 0xFF
        b[3] = msg_type
        b[4] = session & 0xFF
        b[5] = (session >> 8) & 0xFF
        n = HEADER + n_payload
        c = self._crc(b, n, 0xFFFF)
        b[n] = c & 0xFF
        b[n + 1] = (c >> 8) & 0xFF
        # a leading delimiter too: whatever half-frame came before cannot swallow this one
        self.wire[0] = 0
        return self._cobs(b, n + 2, self.wire, 1)


def cobs_encode(src, n, out, at=0):
    """COBS of src[0:n] into out[at:], then the 0x00 delimiter; returns the end."""
    code_at = at
    code = 1
    j = at + 1
    for i in range(n):
        c = src[i]
        if c == 0:
            out[code_at] = code
            code_at = j
            j += 1
            code = 1
        else:
            out[j] = c
            j += 1
            code += 1
            if code == 0xFF:
                out[code_at] = code
                code_at = j
                j += 1
                code = 1
    out[code_at] = code
    out[j] = 0
    return j + 1


def cobs_decode(raw, n, out, cap):
    """COBS of raw[0:n] (no 0x00 in it) decoded into out, at most cap bytes: the
    length, -1 for a code that runs past the end, -2 for more than cap bytes."""
    i = 0
    j = 0
    while i < n:
        code = raw[i]
        i += 1
        end = i + code - 1
        if end > n:
            return -1
        while i < end:
            if j >= cap:
                return -2
            out[j] = raw[i]
            j += 1
            i += 1
        if code != 0xFF and i < n:
            if j >= cap:
                return -2
            out[j] = 0
            j += 1
    return j


# a type's payload length (PAYLOAD_LEN) by type byte, 0xFF for no such type
LENS = bytearray(b"\xff" * 256)
for _t, _n in PAYLOAD_LEN.items():
    LENS[_t] = _n
del _t, _n

# unframe's refusals
BAD_COBS = const(-1)
TOO_LONG = const(-2)
TOO_SHORT = const(-3)
BAD_CRC = const(-4)


def unframe(raw, n, out, cap):
    """A frame's body from its COBS raw[0:n] (no 0x00 in it) into out (at most cap
    bytes), its length and CRC checked: its length, or why it is refused (BAD_COBS,
    TOO_LONG, TOO_SHORT, BAD_CRC)."""
    j = cobs_decode(raw, n, out, cap)
    if j == -1:
        return BAD_COBS
    if j < 0:
        return TOO_LONG
    if j < HEADER + 2:
        return TOO_SHORT
    if crc16(out, j - 2, 0xFFFF) != out[j - 2] | (out[j - 1] << 8):
        return BAD_CRC
    return j


def scan(buf, i, n, raw, k, cap):
    """Copy buf[i:] into raw[k:] (never past raw[cap - 1]) up to the first 0x00 or n:
    returns that 0x00's index, or n. Every byte before it is copied or, past cap, not."""
    while i < n:
        c = buf[i]
        if c == 0:
            return i
        if k < cap:
            raw[k] = c
            k += 1
        i += 1
    return n


class Decoder:
    """Bytes in, frames out. After feed() returns FRAME: `msg_type`, `seq`,
    `session`, and the payload at payload[0:n_payload] (a view of the decoded body,
    valid until the next feed)."""

    def __init__(self, codec=None):
        self._unframe = unframe if codec is None else codec.unframe
        self._scan = scan if codec is None else codec.scan
        self.raw = bytearray(MAX_WIRE)
        self.body = bytearray(MAX_BODY)       # a frame's body, decoded in place ...
        self.payload = memoryview(self.body)[HEADER:]   # ... and its payload in it
        self.n_raw = 0
        self.overflow = 0
        self.msg_type = 0
        self.seq = 0
        self.session = 0
        self.n_payload = 0
        self.result = NONE            # feed_from's: FRAME when it stopped at one
        self.frames = 0
        self.bad_crc = 0
        self.too_long = 0
        self.too_short = 0
        self.bad_cobs = 0
        self.bad_version = 0
        self.unknown = 0

    def dropped(self):
        t = (self.bad_crc + self.too_long + self.too_short) & _WRAP
        return (t + ((self.bad_cobs + self.bad_version + self.unknown) & _WRAP)) & _WRAP

    def feed(self, byte):
        if byte != 0:
            if self.n_raw < MAX_WIRE:
                self.raw[self.n_raw] = byte
                self.n_raw += 1
            else:
                self.overflow = 1
            return NONE
        n = self.n_raw
        self.n_raw = 0
        if self.overflow:
            self.overflow = 0
            self.too_long = (self.too_long + 1) & _WRAP
            return ERROR
        if n == 0:
            return NONE                       # idle delimiters are fine
        return self._decode(n)

    def feed_from(self, buf, i, n):
        """Bytes buf[i:n], as feed() takes them one at a time, in one call (a call a
        byte is most of the cost on a board): stops after a frame's delimiter with
        `result` FRAME (the frame is valid until the next call) and returns the index
        of the next byte to feed; else takes everything, returns n, `result` NONE."""
        raw = self.raw
        k = self.n_raw
        while i < n:
            if not k and buf[i] == 0:
                i += 1                        # an idle delimiter (a frame's leading one)
                continue
            j = self._scan(buf, i, n, raw, k, MAX_WIRE)
            k += j - i
            if k > MAX_WIRE:
                k = MAX_WIRE
                self.overflow = 1
            if j >= n:
                break
            i = j + 1                         # past the delimiter: feed(0), inlined
            if self.overflow:
                self.overflow = 0
                self.too_long = (self.too_long + 1) & _WRAP
            elif k:
                out = self.body               # (_decode, inlined)
                j = self._unframe(raw, k, out, MAX_BODY)
                if j > 0 and out[0] == VERSION and LENS[out[3]] == j - HEADER - 2:
                    self.msg_type = out[3]
                    self.seq = out[1] | (out[2] << 8)
                    self.session = out[4] | (out[5] << 8)
                    self.n_payload = j - HEADER - 2
                    self.frames = (self.frames + 1) & _WRAP
                    self.n_raw = 0
                    self.result = FRAME
                    return i
                self._refused(j, out)
            k = 0
        self.n_raw = k
        self.result = NONE
        return n

    def _decode(self, n):
        out = self.body
        j = self._unframe(self.raw, n, out, MAX_BODY)
        if j < 0 or out[0] != VERSION or LENS[out[3]] != j - HEADER - 2:
            self._refused(j, out)
            return ERROR
        self.msg_type = out[3]
        self.seq = out[1] | (out[2] << 8)
        self.session = out[4] | (out[5] << 8)
        self.n_payload = j - HEADER - 2
        self.frames = (self.frames + 1) & _WRAP
        return FRAME

    def _refused(self, j, out):
        """A refused frame counted: unframe's refusal j, else its body's version or
        its type (unknown, or with another payload length)."""
        if j == BAD_COBS:
            self.bad_cobs = (self.bad_cobs + 1) & _WRAP
        elif j == TOO_LONG:
            self.too_long = (self.too_long + 1) & _WRAP
        elif j == TOO_SHORT:
            self.too_short = (self.too_short + 1) & _WRAP
        elif j == BAD_CRC:
            self.bad_crc = (self.bad_crc + 1) & _WRAP
        elif out[0] != VERSION:
            self.bad_version = (self.bad_version + 1) & _WRAP
        else:
            self.unknown = (self.unknown + 1) & _WRAP
