"""The board's time as the host keeps it: the tick counter in its telemetry, read
against this computer's monotonic clock. A board judges its host's silence on its own
clock, and an emulated Pico runs at a fraction of real time (0.2-0.3x), so the host
judges the board's silence the same way: silent for `timeout_s` of the board's clock
(its ticks, at the rate they have been arriving: a board at 0.25x gets four times as
long on the wall), never less than `timeout_s` of the wall (a faster twin; a stall of
this process) and never more than `ceiling_s` of the wall. A board that stops sending,
and one whose telemetry arrives with its tick counter standing still, are lost within
the ceiling either way. Heartbeats go on the same clock (`now_s`).

A wait for an answer (`waited`) is judged the same way: on the board's clock once its
rate is known; until then (a link just opened, a board still booting, one that sends
no telemetry) the board is never judged on the wall's `timeout_s`, only on the
ceiling, so a board slower than real time (an emulated Pico on a loaded computer) is
not called silent while its clock is unknown."""
import collections
import time

TICKS_MOD = 1 << 30          # telemetry's ticks: u30, wrapping
RATE_WINDOW_S = 3.0          # the rate is the board's ticks over about this much wall
SLOW = 0.9                   # below this rate the host says the board runs slow
POLLS = 10                   # polls since the ticks moved before silence counts (a stall
                             # of this process is not the board's silence)


class BoardClock:
    def __init__(self, tick_hz=100, timeout_s=1.0, ceiling_s=10.0, wall=time.monotonic):
        self.tick_hz = tick_hz
        self.set_limits(timeout_s, ceiling_s)
        self.wall = wall
        now = wall()
        self.frames = 0
        self.board_s = 0.0          # the board's time at the last frame, s since the first
        self.frame_wall = None      # wall time of the last telemetry frame
        self.advance_wall = now     # of the last frame whose ticks moved on (or the start)
        self._ticks = None
        self._hist = collections.deque()   # (wall, board_s) of frames that moved on
        self._polls = 0
        self.bytes_in = 0           # bytes the host has read from the board, any kind
        self._now_s = 0.0           # now_s()'s last answer, and when (the wall)
        self._now_wall = now

    def set_limits(self, timeout_s, ceiling_s):
        if not 0 < timeout_s <= ceiling_s:
            raise ValueError("the link timeout %g s must be > 0 and at most the ceiling "
                             "%g s" % (timeout_s, ceiling_s))
        self.timeout_s, self.ceiling_s = timeout_s, ceiling_s

    # ---- what comes in ---------------------------------------------------------------
    def telemetry(self, ticks):
        """A telemetry frame with the board's tick counter `ticks` arrived now."""
        now = self.wall()
        self.frames += 1
        self.frame_wall = now
        if self._ticks is None:
            self._ticks = ticks
            self._polls = 0
            self.advance_wall = now
            self._hist.append((now, 0.0))
            return
        d = (ticks - self._ticks) % TICKS_MOD
        self._ticks = ticks
        if d == 0 or d > TICKS_MOD // 2:      # standing still (or a step back: not time)
            return
        self.board_s += d / float(self.tick_hz)
        self._now_s = max(self._now_s, self.board_s)
        self.advance_wall = now
        self._polls = 0
        h = self._hist
        h.append((now, self.board_s))
        while len(h) > 2 and h[1][0] <= now - RATE_WINDOW_S:
            h.popleft()

    def polled(self, n_bytes=0):
        """The host read the link (`n_bytes` came, of any kind): silence counts only
        while it reads."""
        self._polls += 1
        self.bytes_in += n_bytes

    # ---- what it says ----------------------------------------------------------------
    def rate(self):
        """Board s per wall s over the last few seconds of frames, or None (fewer than
        two frames whose ticks moved on)."""
        h = self._hist
        if len(h) < 2 or h[-1][0] <= h[0][0]:
            return None
        return (h[-1][1] - h[0][1]) / (h[-1][0] - h[0][0])

    def allowed_s(self):
        """How long, s of the wall, the board may stay silent: timeout_s of its clock
        at its rate, within [timeout_s, ceiling_s]. Until its rate is known (two frames)
        the ceiling: a board is never judged on a rate it has not shown (nor on none,
        its counter standing still from the first frame)."""
        r = self.rate()
        if not r:
            return self.ceiling_s
        return min(self.ceiling_s, max(self.timeout_s, self.timeout_s / r))

    def silence(self):
        """None while the board keeps time, else why its link is lost (one line)."""
        now = self.wall()
        gap = now - self.advance_wall
        if gap <= self.allowed_s() or self._polls < POLLS:
            return None
        if self.frame_wall is None:
            return "no telemetry from the board for %.1f s" % gap
        if self.frame_wall > self.advance_wall:
            return ("the board's tick counter has not moved for %.1f s although its "
                    "telemetry arrives (allowed %.1f s)" % (gap, self.allowed_s()))
        r = self.rate()
        return "no telemetry from the board for %.1f s%s" % (
            now - self.frame_wall, "" if r is None or r >= SLOW else
            " (%.2f s of its clock at %.2fx real time)" % (gap * r, r))

    def now_s(self):
        """The board's time now, s since its first frame: its last frame's, moved on at
        its rate once measured (until then it moves only with the frames); for
        heartbeats on the board's clock, and a mocap on it (rate=board)."""
        r = self.rate()
        w = self.wall()
        if r is None or self.frame_wall is None:
            self._now_wall = w
            return self._now_s
        guess = self.board_s + r * (w - self.frame_wall)
        # never backwards, never standing still: a frame behind the guess (the rate
        # fell) slows it to half the rate until the frames catch up
        slow = self._now_s + 0.5 * r * max(0.0, w - self._now_wall)
        self._now_s = max(guess, slow)
        self._now_wall = w
        return self._now_s

    def waited(self, since_wall, since_board_s, timeout_s, ceiling_s=None):
        """Whether a wait begun at (since_wall, since_board_s = board_s then) has had
        timeout_s of the board's clock as its telemetry reports it (its ticks, never
        the estimate: a board that stalls, an emulator starved of CPU, has not had the
        time) and at least of the wall, or the wall's ceiling (`ceiling_s`, else the
        clock's), which alone ends it while the board's rate is unknown (no two
        telemetry frames whose ticks moved) or while it sends nothing."""
        wall_s = self.wall() - since_wall
        if wall_s >= (self.ceiling_s if ceiling_s is None else ceiling_s):
            return True
        if wall_s < timeout_s:
            return False
        if not self.rate():
            return False
        return self.board_s - since_board_s >= timeout_s

    def note(self):
        """'board runs at 0.25x real time' once measured below SLOW, else None."""
        r = self.rate()
        if r is None or r >= SLOW or self._hist[-1][0] - self._hist[0][0] < 1.0:
            return None
        return "board runs at %.2fx real time" % r
