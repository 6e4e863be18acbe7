"""A MicroPython board's files over one mpremote session: the sha256 of the files it
holds, stale files removed, folders made, files written, the board reset.

mpremote (its SerialTransport: raw REPL, raw-paste flow control) carries every
command. One session serves the whole deploy, and a file's bytes go in few large
blocks, base64 and (where the board has `deflate`) deflated chunk by chunk: each
exec costs a few round trips on the board's USB, and `mpremote fs cp` sends one exec
per 256 bytes of `repr` text (about 2.1 bytes on the wire for each byte of a .mpy)
plus two per file, which on a slow board (the emulated Pico) is most of a deploy."""
import binascii
import zlib

RAW_CHUNK = 3072          # file bytes per write call (4 KB of base64, before deflate)
EXEC_TEXT = 8192          # the most command text per exec (compiled in the board's RAM)
WBITS = 10                # deflate window: 1 KiB of RAM on the board to inflate
PATIENCE_S = 120          # mpremote's wait between two bytes of a reply (a slow board)

# run on the board first: helpers, the stale files removed, the folders made, the
# sha256 of each planned file ('-': missing, or a port without hashlib.sha256)
PREPARE = """import os, io
from binascii import a2b_base64 as _a
try:
    import deflate as _df
except ImportError:
    _df = None
print('sorx-deflate', int(_df is not None))
def _w(p, m, b, z=0):
    b = _a(b)
    if z:
        b = _df.DeflateIO(io.BytesIO(b), _df.RAW, %d).read()
    f = open(p, m)
    try:
        f.write(b)
    finally:
        f.close()
for _p in %r:
    try:
        os.remove(_p)
        print('sorx-removed', _p)
    except OSError:
        pass
for _p in %r:
    try:
        os.mkdir(_p)
    except OSError:
        pass
def _h(p):
    try:
        f = open(p, 'rb')
    except OSError:
        return '-'
    try:
        import hashlib, binascii
        d = hashlib.sha256()
        b = bytearray(512)
        m = memoryview(b)
        while True:
            n = f.readinto(b)
            if not n:
                break
            d.update(m[:n])
        return binascii.hexlify(d.digest()).decode()
    except Exception:
        return '-'
    finally:
        f.close()
for _p in %r:
    print('sorx-hash', _p, _h(_p))
"""

RESET = "import time, machine; time.sleep_ms(100); machine.reset()"   # mpremote's `reset`


def folders(paths):
    """Every folder the board paths need, parents first ('/lib', '/lib/sorx')."""
    out = []
    for p in paths:
        parts = p.split("/")[:-1]
        for i in range(1, len(parts) + 1):
            d = "/" + "/".join(parts[:i])
            if d not in out:
                out.append(d)
    return out


def write_calls(path, data, deflate):
    """The board-side calls that write `data` to `path` (absolute): one per RAW_CHUNK,
    the first truncating; a chunk deflated only where that makes it smaller."""
    out = []
    for i in range(0, max(len(data), 1), RAW_CHUNK):
        chunk = data[i:i + RAW_CHUNK]
        z = 0
        if deflate and chunk:
            c = zlib.compressobj(9, zlib.DEFLATED, -WBITS)
            packed = c.compress(chunk) + c.flush()
            if len(packed) < len(chunk):
                chunk, z = packed, 1
        out.append("_w(%r,%r,%r,%d)" % (path, "wb" if i == 0 else "ab",
                                        binascii.b2a_base64(chunk, newline=False), z))
    return out


def blocks(calls):
    """The calls grouped into exec texts of at most EXEC_TEXT (a longer call alone)."""
    out = []
    cur = ""
    for c in calls:
        if cur and len(cur) + 1 + len(c) > EXEC_TEXT:
            out.append(cur)
            cur = ""
        cur = cur + "\n" + c if cur else c
    if cur:
        out.append(cur)
    return out


class BoardFiles:
    """One mpremote session with a MicroPython board at `port` (a serial port or any
    pyserial URL, socket:// included), in its raw REPL after a soft reset."""

    def __init__(self, port):
        from mpremote.transport import TransportError
        from mpremote.transport_serial import SerialTransport
        self.deflate = False
        self.t = None
        try:
            self.t = SerialTransport(port, baudrate=115200)
        except TransportError as e:
            raise RuntimeError("mpremote could not open %s: %s" % (port, e))
        try:
            self.t.enter_raw_repl(soft_reset=True)
        except TransportError as e:
            self.t.close()
            raise RuntimeError("mpremote could not enter the board's raw REPL: %s" % e)

    def _exec(self, text, what):
        from mpremote.transport import TransportError
        try:
            out, err = self.t.exec_raw(text, timeout=PATIENCE_S)
        except TransportError as e:
            raise RuntimeError("mpremote failed to %s: %s" % (what, e))
        if err:
            raise RuntimeError("the board failed to %s: %s"
                               % (what, err.decode(errors="replace").strip().splitlines()[-1]))
        return out.decode(errors="replace")

    def prepare(self, paths, remove=(), make=()):
        """Remove the board paths `remove` (those present), make the folders `make`,
        define the writer; returns ({path: sha256 hex or '-'} of `paths`, [the paths
        removed]). Paths are relative to the board's root."""
        out = self._exec(PREPARE % (WBITS, ["/" + p for p in remove], list(make),
                                    ["/" + p for p in paths]),
                         "read its files")
        hashes = {}
        removed = []
        for line in out.splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[0] == "sorx-hash":
                hashes[parts[1][1:]] = parts[2]
            elif len(parts) == 2 and parts[0] == "sorx-removed":
                removed.append(parts[1][1:])
            elif len(parts) == 2 and parts[0] == "sorx-deflate":
                self.deflate = parts[1] == "1"
        return hashes, removed

    def write(self, files):
        """Write [(board path, bytes)] (after prepare, whose folders they go in)."""
        calls = []
        for path, data in files:
            calls += write_calls("/" + path, data, self.deflate)
        for text in blocks(calls):
            self._exec(text, "write its files")

    def reset(self):
        """Hard-reset the board (into its firmware) and end the session."""
        from mpremote.transport import TransportError
        try:
            self.t.exec_raw_no_follow(RESET)
        except TransportError as e:
            raise RuntimeError("mpremote could not reset the board: %s" % e)
        finally:
            self.close()

    def close(self):
        if self.t is not None:
            try:
                self.t.close()
            except OSError:
                pass
            self.t = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
