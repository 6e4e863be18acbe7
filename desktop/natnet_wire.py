"""OptiTrack NatNet's wire format, read: the server info, the rigid-body model
definitions and the rigid bodies, timestamp and validity of a frame of data, for
NatNet 3.0, 3.1, 4.0, 4.1 and 4.2 (the server's version comes from its server-info
reply). Written from the layout NaturalPoint publishes in the NatNet SDK's
PacketClient and NatNetClient.py:

- 3.0 / 3.1 / 4.0: each data set is a count then its items; the frame suffix is
  timecode, sub-timecode, timestamp (double), three high-resolution stamps (u64),
  parameters (i16), an end-of-data tag (i32; every frame of the real capture in
  tests/fixtures/natnet ends so, and is read to its last byte).
- 4.1 / 4.2: each data set is a count, its size in bytes, its items; assets follow the
  skeletons; the suffix adds a precision timestamp (u32 s, u32 fraction). Model
  descriptions carry a size after their type; 4.2 rigid-body descriptions add an
  orientation quaternion.

Every length is checked against what is left of the packet before it is read, so a
truncated, oversized or foreign packet raises WireError (one line) and never reads
past its end or loops on a hostile count.
"""
import struct

NAT_CONNECT, NAT_SERVERINFO, NAT_REQUEST, NAT_RESPONSE = 0, 1, 2, 3
NAT_REQUEST_MODELDEF, NAT_MODELDEF, NAT_FRAMEOFDATA, NAT_KEEPALIVE = 4, 5, 7, 10
MAX_PACKET = 65507           # the largest UDP payload over IPv4
VERSIONS = ((3, 0), (3, 1), (4, 0), (4, 1), (4, 2))

_RB = struct.Struct("<I3f4ffh")          # id, position, quaternion, error, params
_SUFFIX = struct.Struct("<IIdQQQ")


class WireError(ValueError):
    """A packet that is not what its header or the protocol says."""


class _Reader:
    __slots__ = ("b", "i", "n")

    def __init__(self, data, start=0):
        self.b, self.i, self.n = data, start, len(data)

    def take(self, k):
        if k < 0 or self.i + k > self.n:
            raise WireError("truncated at byte %d of %d (wanted %d more)" % (
                self.i, self.n, k))
        j = self.i
        self.i += k
        return j

    def unpack(self, st):
        return st.unpack_from(self.b, self.take(st.size))

    def u32(self):
        return struct.unpack_from("<I", self.b, self.take(4))[0]

    def count(self, item_min):
        """A count of items of at least item_min bytes each that fit in the rest."""
        c = self.u32()
        if c * item_min > self.n - self.i:
            raise WireError("a count of %d at byte %d does not fit the packet's %d bytes"
                            % (c, self.i - 4, self.n))
        return c

    def cstring(self, limit=256):
        end = self.b.find(b"\0", self.i, min(self.n, self.i + limit))
        if end < 0:
            raise WireError("an unterminated name at byte %d" % self.i)
        s = bytes(self.b[self.i:end]).decode("utf-8", "replace")
        self.i = end + 1
        return s


def split(payload):
    """(message id, reader at the body) of one UDP payload; the header's size must
    be the payload's."""
    n = len(payload)
    if n > MAX_PACKET:
        raise WireError("oversized: %d bytes" % n)
    if n < 4:
        raise WireError("a %d-byte packet has no NatNet header" % n)
    msg, size = struct.unpack_from("<HH", payload)
    if size != n - 4:
        raise WireError("header says %d bytes, the packet has %d" % (size, n - 4))
    return msg, _Reader(payload, 4)


def server_info(r):
    """{app, server_version (4 ints), version (major, minor)} of a NAT_SERVERINFO."""
    j = r.take(256 + 8)
    name = bytes(r.b[j:j + 256]).split(b"\0", 1)[0].decode("utf-8", "replace")
    sv = tuple(r.b[j + 256:j + 260])
    nv = (r.b[j + 260], r.b[j + 261])
    return {"app": name, "server_version": sv, "version": nv}


def _v41(version):
    return version >= (4, 1)


def _skip_set(r, version, item_min, read_item):
    """A data set: count, [size], items (read_item(r) each, or skipped by size)."""
    c = r.count(item_min)
    if _v41(version):
        size = r.u32()
        end = r.i + size
        if end > r.n:
            raise WireError("a data set of %d bytes at byte %d overruns the packet" % (
                size, r.i - 8))
        out = [read_item(r) for _ in range(c)] if read_item is not None else None
        if read_item is not None and r.i != end:
            raise WireError("a data set's size (%d bytes) disagrees with its %d items" % (
                size, c))
        r.i = end
        return out
    return [read_item(r) for _ in range(c)] if read_item is not None else None


def _marker_set(r):
    r.cstring()
    r.take(12 * r.count(12))


def _vec3(r):
    r.take(12)


def _rigid_body(r):
    i, x, y, z, qx, qy, qz, qw, _err, params = r.unpack(_RB)
    return (i, (x, y, z), (qx, qy, qz, qw), bool(params & 1))


def _skeleton(r):
    r.take(4)
    for _ in range(r.count(_RB.size)):
        r.take(_RB.size)


def _asset(r):
    r.take(4)
    r.take(_RB.size * r.count(_RB.size))
    r.take(26 * r.count(26))           # marker: id, position, size, params, residual


def _labeled_marker(r):
    r.take(26)                          # id, position, size, params (i16), residual


def _channels(r):
    r.take(4)
    for _ in range(r.count(4)):
        r.take(4 * r.count(4))


def frame(r, version):
    """(frame number, timestamp s, [(id, (x, y, z), (qx, qy, qz, qw), valid)]) of a
    NAT_FRAMEOFDATA's body, read with the server's `version` (major, minor)."""
    if not (3, 0) <= tuple(version) < (5, 0):
        raise WireError("NatNet %d.%d frames are not read (3.0 to 4.2 are)" % tuple(version))
    frame_no = r.u32()
    _skip_set(r, version, 5, _marker_set)
    _skip_set(r, version, 12, _vec3)
    bodies = _skip_set(r, version, _RB.size, _rigid_body)
    _skip_set(r, version, 8, _skeleton)
    if _v41(version):
        _skip_set(r, version, 12, _asset)
    _skip_set(r, version, 26, _labeled_marker)
    _skip_set(r, version, 8, _channels)      # force plates
    _skip_set(r, version, 8, _channels)      # devices
    _tc, _sub, timestamp, _mid, _rx, _tx = r.unpack(_SUFFIX)
    if _v41(version):
        r.take(8)                           # precision timestamp: s, fraction
    r.take(2)                               # parameters
    if r.n - r.i >= 4:
        r.take(4)                           # the end-of-data tag
    return frame_no, timestamp, bodies


def _rb_description(r, version):
    name = r.cstring()
    body_id = r.u32()
    r.take(4 + 12)                          # parent id, offset
    if version >= (4, 2):
        r.take(16)                          # orientation
    n = r.count(16)
    r.take(16 * n)                          # marker positions, active labels
    if version >= (4, 0):
        for _ in range(n):
            r.cstring()
    return body_id, name


def model_defs(r, version):
    """[(rigid body id, name)] of a NAT_MODELDEF: rigid bodies and skeletons' bones.
    Before 4.1 a description has no size, so reading stops at the first kind other
    than marker sets, rigid bodies and skeletons (what was read so far is kept)."""
    out = []
    for _ in range(r.count(4)):
        kind = r.u32()
        end = None
        if _v41(version):
            size = r.u32()
            end = r.i + size
            if end > r.n:
                raise WireError("a description of %d bytes overruns the packet" % size)
        if kind == 0:                       # marker set: name, marker names
            r.cstring()
            for _ in range(r.count(1)):
                r.cstring()
        elif kind == 1:
            out.append(_rb_description(r, version))
        elif kind == 2:                     # skeleton: name, id, its rigid bodies
            r.cstring()
            r.take(4)
            for _ in range(r.count(21)):
                out.append(_rb_description(r, version))
        elif end is None:
            break
        if end is not None:
            r.i = end
    return out


# ---- the server side, for the twin and the tests ----------------------------------

def message(msg_id, body):
    return struct.pack("<HH", msg_id, len(body)) + body
