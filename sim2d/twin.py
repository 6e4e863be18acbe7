"""The twin: the core's own Core.tick drives simulated valves and pumps; the chambers
move the legs, the legs move a pymunk body, and a simulated mocap reports its pose.

Time is integer microseconds on a ManualClock; one `step()` is one board tick. The
same seed gives the same run, bit for bit.
"""

from sorx import calibration as _calibration
from sorx import pose as _pose
from sorx.core import Core
from sorx.pressure_control import default_actuator_map
from sorx.robot import TRIPODS
from sorx.ticks import ManualClock

from . import params as _params
from .body import Body
from .hal import SimHAL
from .legs import Legs
from .mocap import Mocap
from .pneumatics import Pneumatics
from . import support as _support


class MemoryLink:
    """The twin's end of an in-memory serial line, as the firmware sees a stream."""

    def __init__(self):
        self.to_board = bytearray()
        self.to_host = bytearray()

    def readinto(self, buf):
        n = min(len(buf), len(self.to_board))
        buf[:n] = self.to_board[:n]
        del self.to_board[:n]
        return n

    def write(self, buf):
        self.to_host += buf


class Twin:
    def __init__(self, seed=0, cal=None, params=None, start=(0.0, 0.0, 0.0),
                 command_timeout_ms=500, keepalive=True, firmware=False, board=None,
                 real_timing=False, robot=None):
        # cal: what the controller believes; robot: the twin's true legs (default: the
        # same calibration), so a fit can be tried on legs that differ from the belief
        self.cal = cal if cal is not None else _calibration.load()
        self.robot = robot if robot is not None else self.cal
        self.params = _params.make(params)
        p = self.params
        self.tick_us = int(round(1e6 / p["tick_hz"]))
        self._dt_s = self.tick_us / 1e6
        self.physics_every = max(1, int(round(p["tick_hz"] / p["physics_hz"])))
        amap = default_actuator_map()
        self.plant = Pneumatics(p, *amap[:4], n_pumps=amap[5])
        self.hal = SimHAL(self.plant, p, seed)
        self.clock = ManualClock()
        self.core = Core(self.hal, self.clock, self.cal, amap, command_timeout_ms)
        self.legs = Legs(self.robot, p, seed)
        self._support = p["support_pose"]
        self.body = Body(self.robot, p, *start, seed=seed)
        self.mocap = Mocap(p, seed)
        # with a board (sim2d.pico: an emulated Pico), the board's own firmware drives
        # the valves and pumps and reads the chambers; the twin's core stays idle
        self.board = board
        self.board_rx = bytearray()
        self.keepalive = keepalive and not firmware and board is None
        # with firmware=True the board's own loop runs the core, fed over `link`
        self.link = None
        self.firmware = None
        if firmware:
            from sorx.firmware import Firmware
            self.link = MemoryLink()
            # real_timing: telemetry's tick_us is this machine's time for the board's
            # loop (the twin's clock does not move during a tick)
            timer = None
            if real_timing:
                from sorx.ticks import MonotonicClock
                timer = MonotonicClock()
            self.firmware = Firmware(self.core, self.link, self.clock, p["tick_hz"], 10,
                                     timer=timer)
        # what drives the valves and pumps each tick: one of three, chosen once
        self._drive = (self._drive_board if board is not None else
                       self._drive_firmware if firmware else self._drive_core)
        self.ticks = 0
        self.t_s = 0.0
        self.thetas = self.legs.theta_rad
        self.extent = self.legs.step(self.plant.pressure_kpa, 0.0)
        self._height_roll = self.height_roll()
        self._seen = self._measured()

    # ---- time ----------------------------------------------------------------
    def step(self):
        """One board tick: plant, the core's tick, then legs/physics at their rate."""
        dt = self._dt_s
        self.clock.advance_us(self.tick_us)
        ticks = self.ticks = self.ticks + 1
        self.t_s = ticks * dt
        plant = self.plant
        plant.step(dt)
        self._drive(ticks)
        if ticks % self.physics_every == 0:
            pdt = dt * self.physics_every
            self.extent = self.legs.step(plant.pressure_kpa, pdt)
            self.thetas = self.legs.theta_rad
            self.body.step(self.legs, self.thetas, pdt)
            self._height_roll = self.height_roll()
            self._seen = self._measured()
        return self.mocap.sample(self.t_s, self._seen)

    def _drive_board(self, ticks):
        """An emulated board reads the chambers and drives the pins (sim2d.pico)."""
        plant = self.plant
        self.board_rx += self.board.step(self.tick_us, plant.pressure_kpa)
        plant.command(*self.board.actuators())

    def _drive_firmware(self, ticks):
        """The board's own loop: host frames from `link`, the core's tick, telemetry."""
        self.firmware.step()

    def _drive_core(self, ticks):
        """The core alone, kept alive as a connected host's link would keep it."""
        if self.keepalive and ticks % 10 == 0:
            self.core.heartbeat()
        self.core.tick()

    def _measured(self):
        """What the mocap sees: (x, y, z m, yaw, roll); it moves only at physics steps."""
        x, y, yaw = self.body.pose()
        h, roll = self._height_roll
        return (x, y, h / 1000.0, yaw, roll)

    def run(self, seconds, each_tick=None):
        for _ in range(int(round(seconds * 1e6 / self.tick_us))):
            frames = self.step()
            if each_tick is not None and each_tick(self, frames) is False:
                return False
        return True

    # ---- what is measured ------------------------------------------------------
    def height_roll(self):
        """Body height (mm) and roll (rad): the plane of the three feet the body rests on
        (`support_pose`: the feet's lower hull under its centre, sim2d.support); without
        it, the exact plane through the stance tripod's feet when one tripod carries the
        body, else the mean of the stance legs with no roll."""
        s = self.legs.stance
        tripod = None
        if s[1] and s[3] and s[5]:
            if not (s[2] or s[4] or s[6]):
                tripod = "A"
        elif s[2] and s[4] and s[6] and not (s[1] or s[3] or s[5]):
            tripod = "B"
        if self._support:
            rest = _support.support_pose(self.robot, self.legs.length_mm, self.thetas,
                                         TRIPODS[tripod] if tripod is not None else None)
            if rest is not None:
                return rest[0], rest[1]
        if tripod is not None:
            h, roll, _ = _pose.exact_pose(self.robot, self.legs.length_mm, tripod, self.thetas)
            return h, roll
        stance = [l for l in range(1, 7) if s[l]]
        return sum(self.extent[l] for l in stance) / len(stance), 0.0

    def true_pose(self):
        x, y, yaw = self.body.pose()
        h, roll = self.height_roll()
        return x, y, h / 1000.0, yaw, roll
