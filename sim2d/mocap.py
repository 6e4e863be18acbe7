"""Simulated motion capture: the body centre's pose at a fixed rate, with noise,
latency and dropouts, as an OptiTrack rigid body would report it."""
import collections
import random

_NONE = ()     # no frame delivered this tick


class Frame:
    __slots__ = ("t_s", "x_m", "y_m", "z_m", "yaw_rad", "roll_rad")

    def __init__(self, t_s, x_m, y_m, z_m, yaw_rad, roll_rad=0.0):
        self.t_s, self.x_m, self.y_m, self.z_m = t_s, x_m, y_m, z_m
        self.yaw_rad, self.roll_rad = yaw_rad, roll_rad

    def as_dict(self):
        return {k: getattr(self, k) for k in self.__slots__}


class Mocap:
    def __init__(self, params, seed=0):
        self.period_s = 1.0 / params["mocap_hz"]
        self.noise_m = params["mocap_noise_mm"] / 1000.0
        self.yaw_noise = params["mocap_yaw_noise_rad"]
        self.latency_s = params["mocap_latency_s"]
        self.dropout = params["mocap_dropout"]
        self.rng = random.Random(seed * 7919 + 17)
        self._noise = [self.rng.gauss(0.0, 1.0) for _ in range(4099)]   # prime length
        self._k = 0
        self._next_s = 0.0
        self._pending = collections.deque()     # frames captured, not yet delivered
        self.dropped = 0

    def sample(self, t_s, true_pose):
        """Capture at the mocap rate; deliver after the latency. Returns new frames."""
        pending = self._pending
        now = t_s + 1e-9
        while now >= self._next_s:
            x, y, z, yaw, roll = true_pose
            if self.dropout and self.rng.random() < self.dropout:
                self.dropped += 1
            else:
                n, w, k = self.noise_m, self._noise, self._k
                self._k = (k + 4) % 4095
                pending.append(Frame(self._next_s, x + n * w[k], y + n * w[k + 1],
                                     z + n * w[k + 2], yaw + self.yaw_noise * w[k + 3],
                                     roll))
            self._next_s += self.period_s
        latency = self.latency_s
        if not pending or pending[0].t_s + latency > now:
            return _NONE
        out = [pending.popleft()]
        while pending and pending[0].t_s + latency <= now:
            out.append(pending.popleft())
        return out
