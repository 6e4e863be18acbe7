"""A twin served as a serial device on TCP (pyserial's socket://HOST:PORT reaches it):
the host talks to it exactly as to a board on a USB port.

Two boards: "twin", the board's own Firmware running in this process on the twin's
HAL, in real time (or `speed` times it); and "pico", the emulated Pico of
sorx.sim2d.pico running the exact firmware a lab flashes, as fast as the emulator
goes (about a third of real time: its clock, not the wall's, is the board's time).
A device has write(bytes), step() (one 10 ms tick), read() -> bytes, close() and
tick_s: FirmwareTwin here, or sorx.sim2d.pico.twin_board.PicoTwin. One client at a
time; a reconnect is a new session of the same robot, which the
board's link timeout has vented meanwhile. The socket listens once the board's
firmware is up (its first telemetry), on loopback unless told otherwise.

Neither direction queues without bound. What the client sends waits in an InputQueue
(IN_LIMIT bytes, the oldest dropped and counted) and reaches the board only as fast as
the board takes it, so a STOP sent after a flood is at most IN_LIMIT bytes behind.
What the board sends goes out without blocking; a client that stops reading loses the
oldest (OUT_LIMIT bytes kept), and the twin keeps its time.
"""
import socket
import time

from sorx import protocol as P


IN_LIMIT = 4096          # client bytes waiting for the board
DEVICE_IN = 1024         # bytes handed to the board ahead of what it has read
OUT_LIMIT = 65536        # board bytes waiting for a client that does not read


class InputQueue:
    """Bytes waiting in order, at most `limit`: past it the oldest are dropped (a frame
    cut that way fails its CRC on the board and is counted there too)."""

    def __init__(self, limit=IN_LIMIT):
        self.limit = limit
        self.buf = bytearray()
        self.dropped = 0          # bytes dropped, since the start

    def put(self, data):
        self.buf += data
        over = len(self.buf) - self.limit
        if over > 0:
            del self.buf[:over]
            self.dropped += over

    def take(self, n):
        out = bytes(self.buf[:max(0, n)])
        del self.buf[:len(out)]
        return out

    def __len__(self):
        return len(self.buf)


class FirmwareTwin:
    """The twin running sorx.firmware.Firmware over an in-memory line."""

    def __init__(self, seed=0, cal=None, params=None, robot=None, start=(0.0, 0.0, 0.0)):
        from .twin import Twin
        self.twin = Twin(seed=seed, cal=cal, params=params, firmware=True, robot=robot,
                         start=start)
        self.tick_s = self.twin.tick_us / 1e6
        self.frames = []          # the twin's mocap frames of the last step

    def write(self, data):
        self.twin.link.to_board += data

    def input_pending(self):
        """Bytes written that the board has not read yet."""
        return len(self.twin.link.to_board)

    def step(self):
        self.frames = self.twin.step()

    def read(self):
        out = bytes(self.twin.link.to_host)
        self.twin.link.to_host.clear()
        return out

    def close(self):
        pass


def wait_until_up(device, max_ticks=2000):
    """Step until the board sends its first frame (its firmware runs); returns the
    bytes it sent, which a client connecting later would not have seen anyway."""
    dec = P.Decoder()
    for _ in range(max_ticks):
        device.step()
        for b in device.read():
            if dec.feed(b) == P.FRAME:
                return True
    return False


def natnet_publisher(server):
    """Each step's mocap frames of a FirmwareTwin, as Motive streams them (y-up)."""
    from sorx.frames import from_world, quat_from_rpy

    def publish(device):
        server.poll()
        for f in getattr(device, "frames", ()):
            pos, q = from_world((f.x_m, f.y_m, f.z_m), quat_from_rpy(f.roll_rad, 0.0,
                                                                      f.yaw_rad), "y")
            server.send_pose(f.t_s, pos, q)
    return publish


class Faults:
    """Injected from outside (a test, or a lab rehearsing its procedures): SIGUSR1
    pauses/resumes the mocap stream, SIGUSR2 drops the serial client's socket."""

    def __init__(self):
        self.drop_client = False
        self.natnet = None

    def install(self):
        import signal
        if hasattr(signal, "SIGUSR1"):
            signal.signal(signal.SIGUSR1, self._mocap)
            signal.signal(signal.SIGUSR2, self._client)

    def _mocap(self, *_):
        if self.natnet is not None:
            self.natnet.streaming = not self.natnet.streaming

    def _client(self, *_):
        self.drop_client = True


def _receive(client, pending):
    """Everything the client has sent, into the bounded queue; None once it is gone."""
    for _ in range(64):                       # at most 256 kB a tick
        try:
            data = client.recv(4096)
        except BlockingIOError:
            return client
        except OSError:
            data = b""
        if not data:
            client.close()
            return None
        pending.put(data)
    return client


def _send(client, out_q):
    """As much as the client takes now, never waiting for it."""
    while len(out_q):
        try:
            k = client.send(bytes(out_q.buf[:65536]))
        except BlockingIOError:
            return client
        except OSError:
            client.close()
            return None
        out_q.take(k)
    return client


def serve(device, host="127.0.0.1", port=0, speed=1.0, realtime=True, on_listen=None,
          stop=None, each_step=None, faults=None):
    """Serve `device` on TCP until stop() is true (or forever). on_listen(host, port)
    is called once the socket listens; each_step(device) after every tick."""
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind((host, port))
    srv.listen(1)
    srv.setblocking(False)
    if on_listen is not None:
        on_listen(*srv.getsockname()[:2])
    client = None
    pending = InputQueue()
    out_q = InputQueue(OUT_LIMIT)
    t0 = time.monotonic()
    n = 0
    try:
        while stop is None or not stop():
            if client is None:
                try:
                    client, _ = srv.accept()
                    client.setblocking(False)
                    device.read()                 # a new session starts with fresh bytes
                    out_q.take(OUT_LIMIT)
                except BlockingIOError:
                    pass
            if faults is not None and faults.drop_client:
                faults.drop_client = False
                if client is not None:
                    client.close()
                    client = None
            if client is not None:
                client = _receive(client, pending)
            pending_in = getattr(device, "input_pending", None)
            room = DEVICE_IN - (pending_in() if pending_in else 0)
            if room > 0 and len(pending):
                device.write(pending.take(room))
            device.step()
            if each_step is not None:
                each_step(device)
            out = device.read()
            if client is not None:
                out_q.put(out)
                client = _send(client, out_q)
            n += 1
            if realtime:
                ahead = t0 + n * device.tick_s / speed - time.monotonic()
                if ahead > 0:
                    time.sleep(ahead)
    finally:
        if client is not None:
            client.close()
        srv.close()


# ---- the emulated Pico with a flash of its own (sorx deploy over TCP) --------------
FINE_US = 1000     # the Pico's step while host bytes are in flight (a reply leaves sooner)


def wait_until_connected(device, max_ticks=2000):
    """Step until the Pico's USB CDC is up (a blank or stopped board sends no frame)."""
    for _ in range(max_ticks):
        device.step()
        device.read()
        if device.board.connected:
            return True
    return False


def flash_writeback(device):
    """An each_step that writes the Pico's file system back after every reset (a
    deploy ends with one), so the file holds what the board wrote."""
    seen = [device.board.resets]

    def each(dev):
        if dev.board.resets != seen[0]:
            seen[0] = dev.board.resets
            dev.save_flash()
    return each
