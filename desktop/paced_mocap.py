"""A mocap source whose server clock keeps no steady rate against this computer's:
`rate=auto` on its URL, for a simulator that runs at this machine's pace (the twin of
`sorx sim serve --board pico`, stamped with the emulated Pico's time, 0.05-0.3x real
time with the load). Each pose's receive time is read on the server's clock as the
poses before it predict it (their rate over the last RATE_WINDOW_S of this
computer's clock), so the pose guard checks each timestamp against that prediction:
a step or a stale pose is refused as with any source, and only poses within the
bound feed the prediction (a stream that steps away is refused until the run stops,
as the guard never re-anchors); a slow drift is followed, not caught."""
import collections

RATE_WINDOW_S = 3.0


class PacedSource:
    rate = 1.0               # receive times are already on the server's clock

    def __init__(self, source, bound_s, ceiling_s=10.0):
        self._src = source
        self.bound_s = bound_s           # server s: a pose further off feeds nothing
        # loss: the source's timeout on the server's clock (RobotRun._check_loss); the
        # source's own, of this computer's clock, only past the link's ceiling
        self.timeout_s = source.timeout_s
        source.timeout_s = max(source.timeout_s, ceiling_s)
        self._hist = collections.deque()   # (rx_s, t_s) of poses within the bound
        self._clock = None

    def _predict(self, rx_s):
        h = self._hist
        if not h:
            return None
        if len(h) < 2 or h[-1][0] <= h[0][0]:
            return h[-1][1]
        r = (h[-1][1] - h[0][1]) / (h[-1][0] - h[0][0])
        return h[-1][1] + r * (rx_s - h[-1][0])

    def clock(self):
        """The server's time now, as the poses predict it (never backwards)."""
        t = self._predict(self._src.clock())
        if t is not None and (self._clock is None or t > self._clock):
            self._clock = t
        return self._clock if self._clock is not None else 0.0

    def get(self, block_s):
        p = self._src.get(block_s)
        if p is None:
            return None
        rx, pred = p.rx_s, self._predict(p.rx_s)
        if pred is None or abs(p.t_s - pred) <= self.bound_s:
            h = self._hist
            h.append((rx, p.t_s))
            while len(h) > 2 and h[1][0] <= rx - RATE_WINDOW_S:
                h.popleft()
        p.rx_s = p.t_s if pred is None else pred
        return p

    def __getattr__(self, name):
        return getattr(self._src, name)
