"""pyserial's `sim://` URL: a serial port whose other end is the twin running the
board's own firmware loop (sorx.firmware), so a host talks to the twin exactly as to
a board. Simulated time follows the wall clock, times `speed`; the controller's
calibration is `calibration=FILE` (`sorx --calibration F board --port sim://` adds
it), else SORX_CALIBRATION, else the shipped one; the twin's true legs are
`robot=FILE` (a calibration file, partial ones merged over the shipped one; default:
the controller's). The twin's simulated mocap frames collect in `mocap_frames`
(the last 10 s), which `--mocap sim` reads. `lockstep=1` detaches the twin from the
wall clock: each read advances it one tick (10 ms), as fast as host and twin go, and a
stalled host stalls the board with it (for offline procedures such as the extension
test, and for tests that must not depend on this machine's load; `speed` is then
ignored). `profile=NAME` runs a named twin (sim2d/params.py's PROFILES, e.g. `first`,
the twin before its fit) instead of the default one:

    sim://?seed=3&speed=10&calibration=my_fit.json&robot=my_legs.json&profile=first
"""
import collections
import os
import time
from urllib.parse import parse_qs, urlparse

from serial.serialutil import PortNotOpenError, SerialBase, SerialException


class Serial(SerialBase):
    def open(self):
        if self._port is None:
            raise SerialException("port must be configured first")
        if self.is_open:
            raise SerialException("port already open")
        query = urlparse(self._port).query
        try:
            opts = parse_qs(query, strict_parsing=bool(query), keep_blank_values=True)
        except ValueError:
            raise SerialException("sim:// cannot read the options %r" % query)
        unknown = sorted(set(opts) - {"seed", "speed", "calibration", "robot", "lockstep",
                                      "profile"})
        if unknown:
            raise SerialException("sim:// has no option %s (options: seed, speed, "
                                  "calibration, robot, lockstep, profile)" % ", ".join(unknown))
        for k, v in sorted(opts.items()):
            if len(v) > 1:
                raise SerialException("sim:// option %s given %d times" % (k, len(v)))
        self.lockstep = opts.get("lockstep", ["0"])[0]
        if self.lockstep not in ("0", "1"):
            raise SerialException("sim:// lockstep is 0 or 1")
        self.lockstep = self.lockstep == "1"
        try:
            seed = int(opts.get("seed", ["0"])[0])
            self.speed = float(opts.get("speed", ["1"])[0])
        except ValueError:
            raise SerialException("sim:// options: seed (int), speed (number)")
        if not 0 < self.speed <= 1000:
            raise SerialException("sim:// speed must be in (0, 1000]")
        if opts.get("lockstep", ["0"])[0] == "1":
            self.speed = float("inf")        # the board's time is not the wall's
        from sorx import calibration
        path = opts.get("calibration", [os.environ.get("SORX_CALIBRATION")])[0]
        try:
            cal = calibration.load(path or None)
        except (OSError, calibration.CalibrationError) as e:
            raise SerialException("sim:// calibration: %s" % e)
        robot = None
        if "robot" in opts:
            try:
                robot = calibration.load(opts["robot"][0])
            except (OSError, calibration.CalibrationError) as e:
                raise SerialException("sim:// robot: %s" % e)
        from sorx.sim2d import params as _params
        params = None
        if "profile" in opts:
            try:
                params = _params.profile(opts["profile"][0])
            except KeyError as e:
                raise SerialException("sim:// profile: %s" % e.args[0])
        from sorx.sim2d.twin import Twin
        self.twin = Twin(seed=seed, cal=cal, firmware=True, real_timing=True, robot=robot,
                         params=params)
        self.mocap_frames = collections.deque(maxlen=1000)
        self._last = time.monotonic()
        self.is_open = True

    def close(self):
        self.is_open = False

    def _reconfigure_port(self):
        pass

    def _advance(self):
        if self.lockstep:
            self.mocap_frames.extend(self.twin.step())
            return
        now = time.monotonic()
        ticks = int((now - self._last) * self.speed * self.twin.params["tick_hz"])
        if ticks:
            self._last = now
            frames = self.mocap_frames
            for _ in range(min(ticks, 10000)):
                frames.extend(self.twin.step())

    @property
    def in_waiting(self):
        if not self.is_open:
            raise PortNotOpenError()
        self._advance()
        return len(self.twin.link.to_host)

    def read(self, size=1):
        if not self.is_open:
            raise PortNotOpenError()
        end = None if self._timeout is None else time.monotonic() + self._timeout
        out = bytearray()
        while len(out) < size:
            self._advance()
            buf = self.twin.link.to_host
            take = min(size - len(out), len(buf))
            out += buf[:take]
            del buf[:take]
            if len(out) >= size or (end is not None and time.monotonic() >= end):
                break
            time.sleep(0.001)
        return bytes(out)

    def write(self, data):
        if not self.is_open:
            raise PortNotOpenError()
        self.twin.link.to_board += bytes(data)
        return len(data)

    def reset_input_buffer(self):
        self.twin.link.to_host.clear()

    def reset_output_buffer(self):
        pass
