"""Motion-capture sources, chosen by URL as pyserial chooses ports.

Every source gives `Pose`s in the REP-103 world frame (x forward/east, y left/north,
z up; m and rad) with Motive's own timestamp where there is one, and reports loss
(`MocapLost`: no valid pose for `timeout_s` of wall time) instead of blocking:

    natnet://HOST[:CMDPORT]?body=ID|name=NAME[&local=IP][&multicast=ADDR][&data=PORT]
             [&up=y|z][&timeout=S][&rate=X|auto]   OptiTrack Motive, NatNet 3.0 to 4.2
    replay://FILE.pcapng?body=ID[&speed=X][&up=y|z]
                                              a recorded NatNet session (speed 0: flat out)
    vicon://HOST?body=NAME, qualisys://HOST?body=NAME, vrpn://HOST?body=NAME
                                              through the optional `motioncapture` package
    sim                                       the twin's own mocap (with a sim:// port)

NatNet without `multicast=` is unicast (the client pings the command port and the
server streams to it); `multicast=239.255.42.99` is Motive's default multicast, its
data port the command port + 1 unless `data=` says otherwise. Motive is y-up by
default: `up=y` (the default for natnet and replay) maps (x, y, z)_Motive ->
(x, -z, y) and the quaternion's vector part the same way, so a rigid body created
with the robot's front along Motive's +x reads yaw 0 facing world +x. `rate=X` says
the server's clock runs X times this computer's (the twin served at `--speed X`): the
tracker checks every pose's timestamp against its receive time at that rate;
`rate=auto` says it keeps no steady rate (the twin of `sorx sim serve --board pico`,
on the emulator's clock): the tracker checks each against what the poses before it
predict (sorx.desktop.paced_mocap).
"""
import os
import queue
import struct
import threading
import time
from urllib.parse import parse_qs, urlparse

from sorx.frames import euler_zyx, quat_from_rpy, to_world

from . import natnet_wire as W

JSON_KEYS = ("t_s", "frame", "body", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad",
             "yaw_rad", "valid")
DEFAULT_TIMEOUT_S = 0.5


class MocapError(ValueError):
    """A source URL or its data that cannot be used (one line, for the user)."""


class MocapLost(RuntimeError):
    """No valid pose for the source's timeout (or the replay has ended)."""


class Pose:
    """A rigid body's pose: position (m), quaternion (qx, qy, qz, qw) and ZYX Euler
    angles (rad), all in the REP-103 world frame; t_s on the server's own clock,
    rx_s this computer's receive time on the source's clock() (monotonic)."""
    __slots__ = ("t_s", "frame", "body", "x_m", "y_m", "z_m", "q", "roll_rad",
                 "pitch_rad", "yaw_rad", "valid", "rx_s")

    def __init__(self, t_s, frame, body, xyz, q, valid, rx_s=None):
        self.t_s, self.frame, self.body = t_s, frame, body
        self.rx_s = time.monotonic() if rx_s is None else rx_s
        self.x_m, self.y_m, self.z_m = xyz
        self.q = q
        self.roll_rad, self.pitch_rad, self.yaw_rad = euler_zyx(q)
        finite = all(v == v and abs(v) != float("inf") for v in tuple(xyz) + tuple(q))
        self.valid = bool(valid) and finite and abs(sum(c * c for c in q) - 1.0) < 0.05

    def as_json(self):
        out = {k: getattr(self, k) for k in JSON_KEYS}
        for k in JSON_KEYS[3:9]:
            v = out[k]
            out[k] = None if v != v else v
        return out

    def __repr__(self):
        return ("Pose(t=%.3f s, frame %s, body %s, xyz=(%.4f, %.4f, %.4f) m, rpy=(%.4f, "
                "%.4f, %.4f) rad%s)" % (self.t_s, self.frame, self.body, self.x_m, self.y_m,
                                        self.z_m, self.roll_rad, self.pitch_rad,
                                        self.yaw_rad, "" if self.valid else ", INVALID"))


# ---- URL options -------------------------------------------------------------------

def _options(url, allowed):
    u = urlparse(url)
    try:
        opts = parse_qs(u.query, strict_parsing=bool(u.query), keep_blank_values=True)
    except ValueError:
        raise MocapError("%s: cannot read the options %r" % (url, u.query))
    unknown = sorted(set(opts) - set(allowed))
    if unknown:
        raise MocapError("%s: no option %s (options: %s)" % (
            u.scheme, ", ".join(unknown), ", ".join(sorted(allowed))))
    for k, v in opts.items():
        if len(v) > 1:
            raise MocapError("%s: option %s given %d times" % (u.scheme, k, len(v)))
    return u, {k: v[0] for k, v in opts.items()}


def _number(opts, key, default, lo, hi, kind=float, unit=""):
    if key not in opts:
        return default
    try:
        v = kind(opts[key])
    except ValueError:
        raise MocapError("%s=%r is not a number" % (key, opts[key]))
    if not (lo <= v <= hi):
        raise MocapError("%s=%s%s is outside [%s, %s]%s" % (key, opts[key], unit, lo, hi, unit))
    return v


def _up(opts, default="y"):
    up = opts.get("up", default)
    if up not in ("y", "z"):
        raise MocapError("up=%r: give up=y (Motive's default) or up=z" % up)
    return up


def _body(opts, name_ok=True):
    if "body" in opts and "name" in opts:
        raise MocapError("give body=ID or name=NAME, not both")
    if "body" in opts:
        try:
            b = int(opts["body"])
        except ValueError:
            raise MocapError("body=%r: a rigid body id is an integer (or use name=)"
                             % opts["body"])
        if b < 0:
            raise MocapError("body=%d: a rigid body id is >= 0" % b)
        return b, None
    if "name" in opts and name_ok:
        if not opts["name"]:
            raise MocapError("name= is empty")
        return None, opts["name"]
    raise MocapError("say which rigid body: body=ID" + (" or name=NAME" if name_ok else ""))


# ---- sources -----------------------------------------------------------------------

class _Source:
    """Poses from a producer thread through a bounded queue; get() never blocks
    longer than asked and raises MocapLost after timeout_s without a valid pose."""

    rate = 1.0        # the server's clock runs `rate` times clock()'s (the twin at --speed)

    def __init__(self, timeout_s):
        self.timeout_s = timeout_s
        self._q = queue.Queue(maxsize=2000)
        self.overflow = 0
        self.frames = 0
        self.invalid = 0
        self._last_valid = time.monotonic()
        self._error = None

    def _put(self, pose):
        try:
            self._q.put_nowait(pose)
        except queue.Full:                 # a consumer that stalls loses the oldest
            try:
                self._q.get_nowait()
                self.overflow += 1
            except queue.Empty:
                pass
            self._q.put_nowait(pose)

    def get(self, block_s=0.05):
        """The next pose (valid or not), or None if none arrived within block_s."""
        if self._error is not None:
            raise self._error
        try:
            p = self._q.get(timeout=max(0.0, block_s)) if block_s else self._q.get_nowait()
        except queue.Empty:
            p = None
        now = time.monotonic()
        if p is not None:
            self.frames += 1
            if p.valid:
                self._last_valid = now
            else:
                self.invalid += 1
        if now - self._last_valid > self.timeout_s:
            raise MocapLost("no valid pose for %.2f s (%s)%s" % (
                now - self._last_valid, self.describe(),
                "; " + self.absent() if self.absent() else ""))
        return p

    def reset_timeout(self):
        self._last_valid = time.monotonic()

    def clock(self):
        """This computer's receive clock, s: monotonic (poses' rx_s are on it)."""
        return time.monotonic()

    def describe(self):
        return self.url

    def absent(self):
        """One line naming the bodies the stream has, when the asked one has never
        been among them; else None."""
        dec = getattr(self, "decoder", None)
        return None if dec is None else dec.picker.absent()

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class _BodyPicker:
    """NatNet frames to one rigid body's Pose (by id, or by name once the model
    definitions have named it); remembers which bodies the stream has."""

    def __init__(self, body_id, body_name, up):
        self.body_id, self.body_name, self.up = body_id, body_name, up
        self.seen = set()          # rigid body ids in the frames so far
        self.names = {}            # id -> name, from the model definitions

    def on_models(self, bodies):
        for body_id, name in bodies:
            self.names[body_id] = name
            if self.body_name is not None and name == self.body_name:
                self.body_id = body_id

    def pose(self, frame_no, t_s, bodies, rx_s):
        for body_id, pos, rot, valid in bodies:
            self.seen.add(body_id)
        for body_id, pos, rot, valid in bodies:
            if body_id == self.body_id:
                xyz, q = to_world(pos, rot, self.up)
                return Pose(t_s, frame_no, body_id, xyz, q, valid, rx_s)
        nan = float("nan")
        return Pose(t_s, frame_no, self.body_id, (nan, nan, nan), (0.0, 0.0, 0.0, 1.0),
                    False, rx_s)

    def absent(self):
        """One line naming the bodies the stream has, if the asked one is not among
        them (None while it is, or while no frame has been read)."""
        if not self.seen or self.body_id in self.seen:
            return None
        asked = ("body=%s" % self.body_id) if self.body_name is None else \
            ("name=%s" % self.body_name)
        have = ", ".join("%d%s" % (i, " (%s)" % self.names[i] if i in self.names else "")
                         for i in sorted(self.seen))
        return "%s is not in the stream; its rigid bodies: %s" % (asked, have)


class NatNetDecoder:
    """One NatNet UDP payload at a time (sorx.desktop.natnet_wire); the server-info
    packet sets the protocol version the frames are read with. A packet that cannot
    be read is counted (`bad`, and `last_error` says why) and never raises."""

    def __init__(self, picker):
        self.picker = picker
        self.version = None        # (major, minor), from the server info
        self.server_info = None
        self.bad = 0
        self.last_error = None

    def feed(self, payload, rx_s=None):
        """A Pose for a frame of data, else None."""
        try:
            msg, r = W.split(payload)
            if msg == W.NAT_SERVERINFO:
                self.server_info = W.server_info(r)
                self.version = self.server_info["version"]
            elif msg == W.NAT_MODELDEF and self.version is not None:
                self.picker.on_models(W.model_defs(r, self.version))
            elif msg == W.NAT_FRAMEOFDATA and self.version is not None:
                frame_no, t_s, bodies = W.frame(r, self.version)
                if self.picker.body_id is not None:
                    return self.picker.pose(frame_no, t_s, bodies, rx_s)
        except W.WireError as e:
            self.bad += 1
            self.last_error = str(e)
        except Exception as e:     # whatever else a hostile packet provokes: counted
            self.bad += 1
            self.last_error = "%s: %s" % (type(e).__name__, e)
        return None

    def describe_version(self):
        return "NatNet %d.%d" % self.version if self.version else "no server info yet"


class NatNetSource(_Source):
    """OptiTrack Motive over UDP, read by sorx's own receiver thread: packets only
    from the server's address (others are counted in `foreign` and dropped), each
    decoded by NatNetDecoder (a bad one is counted and dropped); the thread ends only
    when the source is closed."""

    def __init__(self, url, connect_timeout_s=3.0):
        import socket
        u, o = _options(url, ("body", "name", "local", "multicast", "data", "up", "timeout",
                              "rate"))
        if not u.hostname:
            raise MocapError("natnet://HOST[:CMDPORT]?body=ID: no server address")
        try:
            cmd_port = u.port or 1510
        except ValueError:
            raise MocapError("natnet: the command port in %r is not a number" % u.netloc)
        super().__init__(_number(o, "timeout", DEFAULT_TIMEOUT_S, 0.01, 60.0, unit=" s"))
        # rate=auto: a server at no steady rate (sorx.desktop.paced_mocap)
        self.paced = o.get("rate") == "auto"
        try:
            self.rate = 1.0 if self.paced else _number(o, "rate", 1.0, 0.01, 1000.0)
        except MocapError as e:
            raise MocapError("%s (or rate=auto: a server at no steady rate)" % e)
        self.url = url
        body_id, name = _body(o)
        self.picker = _BodyPicker(body_id, name, _up(o))
        self.decoder = NatNetDecoder(self.picker)
        self.foreign = 0
        multicast = o.get("multicast")
        data_port = _number(o, "data", cmd_port + 1, 1, 65535, int)
        try:
            self.server_ip = socket.gethostbyname(u.hostname)
        except OSError:
            raise MocapError("natnet: cannot resolve %r" % u.hostname)
        local = o.get("local") or ("127.0.0.1" if self.server_ip.startswith("127.")
                                   else _local_ip_towards(self.server_ip))
        self._server = (self.server_ip, cmd_port)
        self._unicast = multicast is None
        try:
            self._cmd = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            self._cmd.bind((local if self._unicast else "", 0))
            self._socks = [self._cmd]
            if multicast is not None:
                d = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                d.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                d.bind((multicast, data_port))
                d.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                             socket.inet_aton(multicast) + socket.inet_aton(local))
                self._socks.append(d)
        except OSError as e:
            self.close()
            raise MocapError("natnet: cannot open a socket: %s" % e)
        for s in self._socks:
            s.setblocking(False)
        self._stop = False
        self._connect(connect_timeout_s)
        info = self.decoder.server_info
        self.server = "%s %s, %s" % (info["app"], ".".join(map(str, info["server_version"])),
                                     self.decoder.describe_version())
        if self.decoder.version not in W.VERSIONS:
            v = self.decoder.version
            self.close()
            raise MocapError("natnet: %s streams NatNet %d.%d; sorx reads 3.0 to 4.2 (set "
                             "the streaming version in Motive's Data Streaming pane)"
                             % (info["app"], v[0], v[1]))
        self._thread = threading.Thread(target=self._run, name="natnet-rx", daemon=True)
        self._thread.start()
        self._send(W.NAT_REQUEST_MODELDEF, b"")      # names the bodies (and name=)
        self.reset_timeout()

    def _send(self, msg, body):
        try:
            self._cmd.sendto(W.message(msg, body), self._server)
        except OSError:
            pass

    def _connect(self, timeout_s):
        import select
        end = time.monotonic() + timeout_s
        next_ping = 0.0
        while self.decoder.server_info is None:
            now = time.monotonic()
            if now >= end:
                self.close()
                raise MocapLost("no NatNet server answered at %s:%d within %.1f s (is Motive "
                                "streaming, unicast/multicast as asked?)"
                                % (self._server[0], self._server[1], timeout_s))
            if now >= next_ping:
                self._send(W.NAT_CONNECT, b"Ping\0")
                next_ping = now + 0.5
            ready, _, _ = select.select([self._cmd], [], [], min(0.1, end - now))
            if ready:
                self._receive(self._cmd)

    def _receive(self, sock):
        try:
            data, addr = sock.recvfrom(W.MAX_PACKET + 1)
        except (BlockingIOError, InterruptedError):
            return False
        except OSError:            # e.g. ICMP port unreachable: the server is gone
            return False
        rx = self.clock()
        if addr[0] != self.server_ip:
            self.foreign += 1
            return True
        p = self.decoder.feed(data, rx)
        if p is not None:
            self._put(p)
        return True

    def _run(self):
        import select
        last_keepalive = 0.0
        while not self._stop:
            try:
                ready, _, _ = select.select(self._socks, [], [], 0.1)
                for s in ready:
                    while self._receive(s):
                        pass
                now = time.monotonic()
                if self._unicast and now - last_keepalive > 1.0:
                    self._send(W.NAT_KEEPALIVE, b"")
                    last_keepalive = now
            except (OSError, ValueError):
                if self._stop:       # closed under us
                    return
                time.sleep(0.01)
            except Exception as e:   # never silently: the next get() says so
                self._error = MocapLost("natnet receiver: %s: %s" % (type(e).__name__, e))
                return

    @property
    def bad(self):
        return self.decoder.bad

    def describe(self):
        extra = ""
        if self.foreign:
            extra += "; %d packets from other addresses dropped (only %s's are read)" % (
                self.foreign, self.server_ip)
        if self.bad:
            extra += "; %d bad packets dropped (%s)" % (self.bad, self.decoder.last_error)
        return "%s (%s%s)" % (self.url, self.server, extra)

    def close(self):
        self._stop = True
        th = getattr(self, "_thread", None)
        if th is not None and th is not threading.current_thread():
            th.join(1.0)
        for s in getattr(self, "_socks", ()):
            try:
                s.close()
            except OSError:
                pass


def _local_ip_towards(host):
    """The address of this machine's interface that routes to host (no packet sent)."""
    import socket
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.connect((host, 1510))
        return s.getsockname()[0]
    except OSError:
        return "0.0.0.0"
    finally:
        s.close()


def natnet_packets(path):
    """(time_s, UDP payload) of every NatNet packet in a pcap/pcapng capture."""
    import dpkt
    try:
        f = open(path, "rb")
    except OSError as e:
        raise MocapError("replay: %s: %s" % (path, e.strerror))
    with f:
        try:
            head = f.read(4)
            f.seek(0)
            reader = dpkt.pcapng.Reader(f) if head == b"\x0a\x0d\x0d\x0a" else dpkt.pcap.Reader(f)
        except (ValueError, dpkt.dpkt.Error) as e:
            raise MocapError("replay: %s is not a pcap/pcapng capture (%s)" % (path, e))
        link = reader.datalink()
        out = []
        size = os.fstat(f.fileno()).st_size
        it = iter(reader)
        while True:
            at = f.tell()
            try:
                ts, buf = next(it)
            except StopIteration:
                break
            except (dpkt.dpkt.Error, struct.error, ValueError) as e:
                raise MocapError("replay: %s is cut short or damaged at byte %d of %d (%s); "
                                 "%d packets before it" % (
                                     path, at, size, ": ".join(
                                         x for x in (type(e).__name__, str(e)) if x),
                                     len(out)))
            try:
                if link == dpkt.pcap.DLT_EN10MB:
                    ip = dpkt.ethernet.Ethernet(buf).data
                elif link in (dpkt.pcap.DLT_RAW, 101):
                    ip = dpkt.ip.IP(buf)
                elif link == dpkt.pcap.DLT_LINUX_SLL:
                    ip = dpkt.sll.SLL(buf).data
                elif link == dpkt.pcap.DLT_NULL:
                    ip = dpkt.loopback.Loopback(buf).data
                else:
                    raise MocapError("replay: %s: link type %d is not supported" % (path, link))
            except (dpkt.dpkt.Error, ValueError):
                continue
            udp = getattr(ip, "data", None)
            if isinstance(udp, dpkt.udp.UDP) and len(udp.data) >= 4:
                out.append((float(ts), bytes(udp.data)))
    return out


class ReplaySource(_Source):
    """A recorded NatNet session (pcap/pcapng), through the same decoder as live
    traffic, paced by its capture timestamps times `speed` (0: as fast as read)."""

    def __init__(self, url):
        u, o = _options(url, ("body", "name", "speed", "up", "timeout"))
        path = (u.netloc + u.path) if u.netloc else u.path
        if not path:
            raise MocapError("replay://FILE.pcapng?body=ID: no file")
        super().__init__(_number(o, "timeout", DEFAULT_TIMEOUT_S, 0.01, 60.0, unit=" s"))
        self.url = url
        self.speed = _number(o, "speed", 1.0, 0.0, 1000.0)
        body_id, name = _body(o)
        self.decoder = NatNetDecoder(_BodyPicker(body_id, name, _up(o)))
        self.packets = natnet_packets(path)
        if not any(p[1][:2] == b"\x01\x00" for p in self.packets):
            raise MocapError("replay: %s has no NatNet server-info packet (the version its "
                             "frames need): capture from before the client connects" % path)
        self._i = 0
        self._valid_ts = None
        self._t0_wall = None
        self._t0_cap = None
        self._ts = self.packets[0][0] if self.packets else 0.0

    def clock(self):
        """The capture's clock, paced: the capture time of the packet due now."""
        if self.speed > 0 and self._t0_wall is not None:
            return self._t0_cap + (time.monotonic() - self._t0_wall) * self.speed
        return self._ts

    def get(self, block_s=0.05):
        """Paced: a pose is returned once its capture time (scaled) has come."""
        end = time.monotonic() + (block_s or 0.0)
        while self._i < len(self.packets):
            ts, payload = self.packets[self._i]
            if self.speed > 0:
                now = time.monotonic()
                if self._t0_wall is None:
                    self._t0_wall, self._t0_cap = now, ts
                due = self._t0_wall + (ts - self._t0_cap) / self.speed
                if due > now:
                    if due > end:
                        time.sleep(max(0.0, end - now))
                        return None
                    time.sleep(due - now)
            self._i += 1
            self._ts = ts
            p = self.decoder.feed(payload, ts)
            if p is not None:
                # loss on the capture's own clock: a recorded dropout reads as it did live
                if self._valid_ts is None:
                    self._valid_ts = ts
                self.frames += 1
                if p.valid:
                    self._valid_ts = ts
                else:
                    self.invalid += 1
                    if ts - self._valid_ts > self.timeout_s:
                        raise MocapLost("no valid pose for %.2f s of the capture (%s)%s"
                                        % (ts - self._valid_ts, self.url,
                                           "; " + self.absent() if self.absent() else ""))
                return p
        raise MocapLost("replay ended: %s has no more frames (%d read)" % (
            self.url, self.frames))


class MotionCaptureSource(_Source):
    """Vicon, Qualisys, VRPN (and libmotioncapture's mock) through `motioncapture`.
    Its waitForNextFrame() blocks without a timeout, so it runs in a daemon thread;
    poses are stamped with this machine's monotonic clock on arrival."""

    def __init__(self, url):
        u, o = _options(url, ("body", "timeout", "rate", "rigid_bodies"))
        super().__init__(_number(o, "timeout", DEFAULT_TIMEOUT_S, 0.01, 60.0, unit=" s"))
        self.url = url
        if "body" not in o or not o["body"]:
            raise MocapError("%s://HOST?body=NAME: say which rigid body (by name)" % u.scheme)
        self.body = o["body"]
        try:
            import motioncapture
        except ImportError:
            raise MocapError("%s:// needs the motioncapture package: pip install "
                             "'sorx[mocap]'" % u.scheme)
        cfg = {}
        if u.scheme != "mock":
            if not u.hostname:
                raise MocapError("%s://HOST?body=NAME: no server address" % u.scheme)
            cfg["hostname"] = u.netloc
        for k in ("rate", "rigid_bodies"):
            if k in o:
                if u.scheme != "mock":
                    raise MocapError("%s: option %s is only for mock://" % (u.scheme, k))
                cfg[k] = o[k]
        try:
            self._mc = motioncapture.connect(u.scheme, cfg)
        except Exception as e:     # the C++ library raises RuntimeError with its text
            raise MocapError("%s: cannot connect: %s" % (u.scheme, e))
        self._stop = False
        self._n = 0
        self._thread = threading.Thread(target=self._run, name="mocap-" + u.scheme,
                                        daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop:
            try:
                self._mc.waitForNextFrame()
                bodies = self._mc.rigidBodies
            except Exception as e:
                self._error = MocapLost("%s: %s" % (self.url, e))
                return
            t = time.monotonic()
            self._n += 1
            rb = bodies.get(self.body)
            if rb is None:
                nan = float("nan")
                self._put(Pose(t, self._n, self.body, (nan, nan, nan), (0.0, 0.0, 0.0, 1.0),
                               False))
                continue
            r = rb.rotation
            xyz, q = to_world(tuple(map(float, rb.position)),
                              (float(r.x), float(r.y), float(r.z), float(r.w)), "z")
            self._put(Pose(t, self._n, self.body, xyz, q, True))

    def close(self):
        self._stop = True       # the thread ends at its next frame (daemon otherwise)


class SimSource(_Source):
    """The twin's own simulated mocap, read off a sim:// port's twin."""

    def __init__(self, url, port=None):
        query = url.split("?", 1)[1] if "?" in url else ""
        u, o = _options("sim://?" + query, ("timeout",))
        super().__init__(_number(o, "timeout", DEFAULT_TIMEOUT_S, 0.01, 60.0, unit=" s"))
        self.url = url
        twin = getattr(port, "twin", None)
        if twin is None or not hasattr(port, "mocap_frames"):
            raise MocapError("--mocap sim is the twin's own mocap: use it with a sim:// "
                             "port (against sorx sim serve, use its natnet:// stream)")
        self.port = port
        self._n = 0
        self._last_valid = self._now()

    def _now(self):
        """The clock a loss is judged on: a lockstep twin's own time (it runs only as
        it is read, so a reader this machine stalls has lost no pose), else this
        computer's."""
        return self.port.twin.t_s if getattr(self.port, "lockstep", False) else time.monotonic()

    def reset_timeout(self):
        self._last_valid = self._now()

    def clock(self):
        """The twin's own time (the board's; a lockstep twin has no other) as this
        reader has caught up with it: the next waiting frame's time, or the twin's
        now once every frame is read (the twin steps in bursts)."""
        frames = self.port.mocap_frames
        return frames[0].t_s if frames else self.port.twin.t_s

    def get(self, block_s=0.05):
        end = time.monotonic() + (block_s or 0.0)
        while True:
            frames = self.port.mocap_frames
            if frames:
                f = frames.popleft()
                self._n += 1
                p = Pose(f.t_s, self._n, 1, (f.x_m, f.y_m, f.z_m),
                         quat_from_rpy(f.roll_rad, 0.0, f.yaw_rad), True, self.clock())
                self.frames += 1
                self._last_valid = self._now()
                return p
            gap = self._now() - self._last_valid
            if gap > self.timeout_s:
                raise MocapLost("no pose from the twin for %.2f s" % gap)
            if time.monotonic() >= end:
                return None
            self.port.in_waiting        # lets the twin advance (a lockstep one: a tick)
            if not getattr(self.port, "lockstep", False):
                time.sleep(0.001)


SCHEMES = ("natnet", "replay", "vicon", "qualisys", "vrpn", "mock", "sim")


def open_source(url, port=None):
    """A source for `url` (see the module's docstring); port: the link's serial port,
    for `sim`."""
    if not isinstance(url, str) or not url:
        raise MocapError("give a mocap source, e.g. natnet://192.168.1.10?body=1")
    scheme = url.split(":", 1)[0] if ":" in url else url
    if scheme == "natnet":
        return NatNetSource(url)
    if scheme == "replay":
        return ReplaySource(url)
    if scheme in ("vicon", "qualisys", "vrpn", "mock"):
        return MotionCaptureSource(url)
    if scheme == "sim" or url.startswith("sim?"):
        return SimSource(url, port)
    raise MocapError("unknown mocap source %r; one of %s" % (
        url, ", ".join(s + "://" if s != "sim" else s for s in SCHEMES)))
