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
"""
import socket
import time

from sorx import protocol as P


class FirmwareTwin:
    """The twin running sorx.firmware.Firmware over an in-memory line."""

    def __init__(self, seed=0, cal=None, params=None):
        from .twin import Twin
        self.twin = Twin(seed=seed, cal=cal, params=params, firmware=True)
        self.tick_s = self.twin.tick_us / 1e6

    def write(self, data):
        self.twin.link.to_board += data

    def step(self):
        self.twin.step()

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


def serve(device, host="127.0.0.1", port=0, speed=1.0, realtime=True, on_listen=None,
          stop=None):
    """Serve `device` on TCP until stop() is true (or forever). on_listen(host, port)
    is called once the socket listens."""
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind((host, port))
    srv.listen(1)
    srv.setblocking(False)
    if on_listen is not None:
        on_listen(*srv.getsockname()[:2])
    client = None
    t0 = time.monotonic()
    n = 0
    try:
        while stop is None or not stop():
            if client is None:
                try:
                    client, _ = srv.accept()
                    client.setblocking(False)
                    device.read()                 # a new session starts with fresh bytes
                except BlockingIOError:
                    pass
            if client is not None:
                try:
                    data = client.recv(4096)
                    if not data:
                        client.close()
                        client = None
                    else:
                        device.write(data)
                except BlockingIOError:
                    pass
                except OSError:
                    client.close()
                    client = None
            device.step()
            out = device.read()
            if client is not None and out:
                try:
                    client.sendall(out)
                except OSError:
                    client.close()
                    client = None
            n += 1
            if realtime:
                ahead = t0 + n * device.tick_s / speed - time.monotonic()
                if ahead > 0:
                    time.sleep(ahead)
    finally:
        if client is not None:
            client.close()
        srv.close()
