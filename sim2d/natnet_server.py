"""The twin as an OptiTrack Motive server: its body streamed as one NatNet rigid body,
in Motive's y-up axes, so `sorx track --mocap natnet://...` reads the twin exactly as
it reads Motive on a lab network.

NatNet 3.0 by default (3.1, 4.0, 4.1 or 4.2 on request, as Motive 2.x and 3.x
stream them): a client's NAT_CONNECT on the command port is
answered with the server info, NAT_REQUEST_MODELDEF with the rigid body's name, and
from then on every frame of data is sent to each client heard in the last
`client_timeout_s` (unicast: the port the client's requests come from, where its
command socket reads), and also to `multicast` (group, data port) if given.
The encoder here is the server side only; clients decode with
sorx.desktop.natnet_wire. Packets are sent from the command port's socket, the
address a client accepts them from.
"""
import socket
import struct
import time

NAT_CONNECT, NAT_SERVERINFO, NAT_REQUEST, NAT_RESPONSE = 0, 1, 2, 3
NAT_REQUEST_MODELDEF, NAT_MODELDEF, NAT_FRAMEOFDATA, NAT_KEEPALIVE = 4, 5, 7, 10
NAT_UNRECOGNIZED_REQUEST = 100
CLOCK_HZ = 10000000          # the "high resolution" stamps count 0.1 us


def _msg(msg_id, payload):
    return struct.pack("<HH", msg_id, len(payload)) + payload


def server_info_packet(data_port, version=(3, 0), app="sorx twin", multicast=None):
    name = app.encode()[:255].ljust(256, b"\0")
    group = socket.inet_aton(multicast) if multicast else b"\0\0\0\0"
    body = (name + bytes((0, 5, 0, 0)) + bytes((version[0], version[1], 0, 0)) +
            struct.pack("<QHB", CLOCK_HZ, data_port, 1 if multicast else 0) + group)
    return _msg(NAT_SERVERINFO, body)


def _array(v41, count, data):
    return struct.pack("<I", count) + (struct.pack("<I", len(data)) if v41 else b"") + data


def model_def_packet(bodies, version=(3, 0)):
    """bodies: [(id, name)]: rigid body descriptions, no markers."""
    v41 = version >= (4, 1)
    out = struct.pack("<I", len(bodies))
    for body_id, name in bodies:
        desc = name.encode() + b"\0" + struct.pack("<II3f", body_id, 0xFFFFFFFF, 0, 0, 0)
        if version >= (4, 2):
            desc += struct.pack("<4f", 0, 0, 0, 1)
        desc += struct.pack("<I", 0)          # no marker descriptions
        out += struct.pack("<I", 1) + (struct.pack("<I", len(desc)) if v41 else b"") + desc
    return _msg(NAT_MODELDEF, out)


def frame_packet(frame_no, t_s, bodies, version=(3, 0)):
    """bodies: [(id, (x, y, z) m, (qx, qy, qz, qw), valid)] in the server's own axes."""
    v41 = version >= (4, 1)
    rb = b"".join(struct.pack("<I3f4ffH", i, *pos, *q, 0.0002, 1 if valid else 0)
                  for i, pos, q, valid in bodies)
    stamp = max(0, int(t_s * CLOCK_HZ))
    p = (struct.pack("<I", frame_no & 0xFFFFFFFF) + _array(v41, 0, b"") + _array(v41, 0, b"")
         + _array(v41, len(bodies), rb) + _array(v41, 0, b""))
    if v41:
        p += _array(v41, 0, b"")                  # assets
    p += _array(v41, 0, b"") + _array(v41, 0, b"") + _array(v41, 0, b"")
    p += struct.pack("<IIdQQQ", 0, 0, t_s, stamp, stamp, stamp)
    if v41:                                   # precision timestamp: s, fraction of 2^32
        sec = max(0, int(t_s))
        p += struct.pack("<II", sec & 0xFFFFFFFF, int((t_s - sec) * 4294967296.0) & 0xFFFFFFFF)
    p += struct.pack("<Hi", 0, 0)                 # parameters, the end-of-data tag
    return _msg(NAT_FRAMEOFDATA, p)


class NatNetServer:
    """Non-blocking: call poll() often (it answers requests) and send_pose() per frame."""

    def __init__(self, host="127.0.0.1", command_port=1510, version=(3, 0), multicast=None,
                 data_port=None, body_id=1, body_name="sorx", client_timeout_s=5.0):
        self.version = tuple(version)
        self.body_id, self.body_name = body_id, body_name
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((host, command_port))
        self.sock.setblocking(False)
        self.host, self.command_port = self.sock.getsockname()[:2]
        self.data_port = data_port or self.command_port + 1
        self.multicast = multicast
        if multicast:
            self.sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF,
                                 socket.inet_aton(host if host != "0.0.0.0" else "127.0.0.1"))
            self.sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        self.client_timeout_s = client_timeout_s
        self.clients = {}        # addr -> last time heard (monotonic)
        self.frame_no = 0
        self.streaming = True
        self.sent = 0

    def poll(self):
        while True:
            try:
                data, addr = self.sock.recvfrom(2048)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:      # e.g. ICMP port unreachable from a client gone away
                continue
            if len(data) < 4:
                continue
            msg = struct.unpack_from("<H", data)[0]
            now = time.monotonic()
            if msg == NAT_CONNECT:
                self.clients[addr] = now
                self._send(server_info_packet(self.data_port, self.version,
                                              multicast=self.multicast), addr)
            elif msg == NAT_KEEPALIVE:
                if addr in self.clients:
                    self.clients[addr] = now
            elif msg == NAT_REQUEST_MODELDEF:
                self._send(model_def_packet([(self.body_id, self.body_name)], self.version),
                           addr)
            elif msg == NAT_REQUEST:
                self._send(_msg(NAT_RESPONSE, struct.pack("<i", 0)), addr)
            else:
                self._send(_msg(NAT_UNRECOGNIZED_REQUEST, b""), addr)

    def send_pose(self, t_s, pos, q, valid=True):
        """One frame of data with the rigid body at (pos, q), already in y-up axes."""
        self.frame_no += 1
        if not self.streaming:
            return
        pkt = frame_packet(self.frame_no, t_s, [(self.body_id, pos, q, valid)], self.version)
        now = time.monotonic()
        for addr, seen in list(self.clients.items()):
            if now - seen > self.client_timeout_s:
                del self.clients[addr]
            else:
                self._send(pkt, addr)
        if self.multicast:
            self._send(pkt, (self.multicast, self.data_port))

    def _send(self, pkt, addr):
        try:
            self.sock.sendto(pkt, addr)
            self.sent += 1
        except OSError:
            pass

    def close(self):
        self.sock.close()
