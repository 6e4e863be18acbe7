"""What `sorx teleop` does, without its screen: one link session to a board, the
commands behind each key (refusals explained with the range that applies), the
heartbeats, ten seconds of history per channel, link health, the optional mocap
trail, and the recording. The terminal UI (teleop_app) only draws this and forwards
keys; tests drive it directly or through the UI.
"""
import collections
import csv
import math
import time

from sorx import gaits
from sorx.core import STATE_NAMES
from sorx.firmware import LOOP_FAULT_NAMES
from sorx.pressure_control import MODE_NAMES
from sorx.safety import FAULT_NAMES

from .link import LinkError

HISTORY_S = 10.0
TABLE_GAITS = ("walk", "left", "right", "stand")


class Teleop:
    """One session. Call tick() often (it polls, heartbeats, records); the command
    methods return a one-line message and never raise for a refusal."""

    def __init__(self, link, cal, mocap=None, recorder=None, csv_path=None,
                 link_timeout_s=1.0, recorder_factory=None, link_ceiling_s=10.0):
        self.link, self.cal, self.mocap = link, cal, mocap
        self.recorder = recorder
        self.recorder_factory = recorder_factory   # () -> Recorder, for `r` without --record
        self.recording = recorder is not None
        # the board's silence, judged on its clock (sorx.desktop.board_clock)
        link.clock.set_limits(link_timeout_s, link_ceiling_s)
        self.speed = getattr(link.port, "speed", 1.0)
        self.height_mm = cal.gait_height_mm
        self.roll_rad = 0.0
        self.gait = None             # the table gait last commanded (re-sent on +/-, [/])
        self.channel = None          # selected channel 1-8
        self.history = [collections.deque(maxlen=int(HISTORY_S * 10)) for _ in range(8)]
        self.trail = collections.deque(maxlen=600)
        self.pose = None
        self.mocap_status = "waiting"
        self.message = "ready: w walk, a/d turn, s stand, space vent, q quit"
        self.refused = False
        self.telemetry = None
        self.frames = 0
        self.fps = 0.0
        self._fps_window = collections.deque(maxlen=50)
        self._prev_telemetry = None
        self._last_hb = float("-inf")   # the board's time of the last heartbeat
        self._last_hb_wall = float("-inf")
        self.lost = None             # why the link is gone, once it is
        self.commanded = False       # the board's link-lost flag counts after a command
        self._csv = None
        if csv_path:
            from .telemetry_columns import WATCH_FIELDS
            self._csv_file = open(csv_path, "w", newline="")
            self._csv = csv.DictWriter(self._csv_file, WATCH_FIELDS)
            self._csv.writeheader()
            self._csv_file.flush()

    # ---- the loop ------------------------------------------------------------------
    def tick(self):
        """Poll the link and the mocap, heartbeat at 10 Hz of the board's clock."""
        if self.lost:
            return
        try:
            # 10 Hz of the board's time, and at least of the wall's (divided by the
            # board's rate above real time): the host's estimate can lag the board
            board_s, clock = self.link.board_time_s(), self.link.clock
            wall = clock.wall()
            if board_s - self._last_hb >= 0.1 or \
                    wall - self._last_hb_wall >= 0.1 / max(1.0, clock.rate() or 1.0):
                self.link.heartbeat()
                self._last_hb, self._last_hb_wall = board_s, wall
            frames = self.link.poll()
        except (OSError, LinkError) as e:
            self.lost = "the link failed: %s" % e
            return
        now = time.monotonic()
        for f in frames:
            if f["type"] == "telemetry":
                self._on_telemetry(f, now)
        # lost: silent for the timeout of the board's clock *while polling*; a stall
        # of this process is not the board's silence (a board's telemetry waits in
        # the port for the next poll; a sim:// twin in lockstep only runs when polled)
        self.lost = self.link.clock.silence()
        if self.mocap is not None:
            self._poll_mocap()

    def _on_telemetry(self, t, now):
        self._prev_telemetry, self.telemetry = self.telemetry, t
        self.frames += 1
        self._fps_window.append(now)
        w = self._fps_window
        if len(w) > 1 and w[-1] > w[0]:
            self.fps = (len(w) - 1) / (w[-1] - w[0])
        for i in range(8):
            p = t["pressure_pa"][i]
            self.history[i].append(float("nan") if p == -0x800000 else p / 1000.0)
        if self.recording and self.recorder is not None:
            self.recorder.telemetry({k: v for k, v in t.items() if k != "_raw"})
        if self._csv is not None:
            from .telemetry_columns import watch_row
            self._csv.writerow(watch_row(t))
            self._csv_file.flush()

    def _poll_mocap(self):
        from .mocap import MocapLost
        for _ in range(50):
            try:
                p = self.mocap.get(0)
            except MocapLost as e:
                self.pose = None
                self.mocap_status = str(e)
                return
            if p is None:
                return
            self.mocap_status = "ok"
            if self.recording and self.recorder is not None:
                self.recorder.mocap(p)
            if p.valid:
                self.pose = p
                self.trail.append((p.x_m, p.y_m))

    # ---- commands ------------------------------------------------------------------
    def _say(self, text, refused=False):
        self.message, self.refused = text, refused
        return text

    def _record_cmd(self, result, **fields):
        if result == "ack":
            self.commanded = True
        if self.recording and self.recorder is not None:
            self.recorder.command(result=result, **fields)

    def _height_hint(self):
        from sorx.pose import height_range_mm
        lo, hi = height_range_mm(self.cal)
        return "reachable at roll 0 in this computer's calibration: [%.1f, %.1f] mm" % (lo, hi)

    def _walk_hint(self):
        from sorx.pose import walkable_range_mm
        lo, hi = walkable_range_mm(self.cal)
        return ("walkable at roll 0 in this computer's calibration: [%.1f, %.1f] mm"
                % (lo, hi))

    def set_gait(self, name):
        h = self.height_mm if name in TABLE_GAITS else None
        r = self.roll_rad if name in TABLE_GAITS else 0.0
        try:
            self.link.set_gait(name, h, r)
        except LinkError as e:
            self._record_cmd(str(e), kind="set_gait", gait=name, height_mm=h)
            hint = ""
            if "unreachable" in str(e) or "out_of_range" in str(e):
                hint = " (%.1f mm, roll %.3f rad; %s)" % (self.height_mm, self.roll_rad,
                                                         self._height_hint())
            elif "unwalkable" in str(e):
                hint = " (%.1f mm; %s; the old pose goes on)" % (self.height_mm,
                                                                 self._walk_hint())
            return self._say("%s%s" % (e, hint), True)
        self._record_cmd("ack", kind="set_gait", gait=name, height_mm=h)
        self.gait = name if name in TABLE_GAITS else None
        if name in TABLE_GAITS:
            return self._say("%s at %.1f mm, roll %+.3f rad" % (name, self.height_mm,
                                                                self.roll_rad))
        return self._say(name)

    def nudge(self, d_height_mm=0.0, d_roll_rad=0.0):
        """+/- and [/]: change the target; a running table gait takes it at once."""
        old = (self.height_mm, self.roll_rad)
        self.height_mm = round(self.height_mm + d_height_mm, 1)
        self.roll_rad = round(self.roll_rad + d_roll_rad, 3)
        if self.gait is None:
            return self._say("height %.1f mm, roll %+.3f rad (for the next walk/turn/stand)"
                             % (self.height_mm, self.roll_rad))
        msg = self.set_gait(self.gait)
        if self.refused:                  # the board keeps the old pose; so does the UI
            self.height_mm, self.roll_rad = old
        return msg

    def select(self, channel):
        self.channel = channel
        c = self.cal.channel(channel)
        return self._say("channel %d selected: p pressurize / v depressurize + kPa, o off, "
                         "c clear (range [%g, %g] kPa)" % (channel, c.min_kpa, c.max_kpa))

    def manual(self, mode, kpa=0.0):
        if self.channel is None:
            return self._say("select a channel first (1-8)", True)
        ch = self.channel
        c = self.cal.channel(ch)
        if not isinstance(kpa, (int, float)) or not math.isfinite(kpa):
            return self._say("channel %d: %r is not a pressure in kPa" % (ch, kpa), True)
        try:
            self.link.set_channel(ch, MODE_NAMES.index(mode), kpa)
        except (LinkError, ValueError) as e:
            self._record_cmd(str(e), kind="set_channel", channel=ch, mode=mode,
                             desired_kpa=kpa)
            return self._say("channel %d %s %g kPa: %s (channel %d takes [%g, %g] kPa in "
                             "this computer's calibration)" % (ch, mode, kpa, e, ch,
                                                               c.min_kpa, c.max_kpa), True)
        self._record_cmd("ack", kind="set_channel", channel=ch, mode=mode, desired_kpa=kpa)
        self.gait = None
        return self._say("channel %d %s %g kPa" % (ch, mode, kpa))

    def clear(self):
        if self.channel is None:
            return self._say("select a channel first (1-8)", True)
        from sorx import protocol as P
        try:
            self.link.request(P.CLEAR_FAULT, channel=self.channel)
        except LinkError as e:
            return self._say("clear channel %d: %s" % (self.channel, e), True)
        self.commanded = True
        return self._say("channel %d fault cleared" % self.channel)

    def toggle_recording(self):
        if self.recorder is None:
            if self.recorder_factory is None:
                return self._say("no recording: start with --record F.mcap", True)
            self.recorder = self.recorder_factory()
        if self.recorder.path is None:         # a live view only: it keeps streaming
            return self._say("no recording file: start with --record F.mcap (the live "
                             "view streams on)", True)
        self.recording = not self.recording
        return self._say("recording %s (%s)" % ("on" if self.recording else "paused",
                                               self.recorder.path))

    def vent(self):
        """The emergency stop: True if the board acknowledged it."""
        try:
            self.link.set_gait("vent")
        except (LinkError, OSError):
            self._say("VENT NOT ACKNOWLEDGED: the board vents itself after its link "
                      "timeout", True)
            return False
        self.gait = None
        self._record_cmd("ack", kind="set_gait", gait="vent")
        self._say("venting")
        return True

    def close(self, why="quit"):
        """Vent, then close the recording and the CSV; returns whether the vent was
        acknowledged. A second call only says what the first did."""
        if getattr(self, "_closed", None) is not None:
            return self._closed
        ok = self.vent()
        self._closed = ok
        if self.recorder is not None:
            self.recorder.event("teleop closed (%s); vent %s" % (
                why, "acknowledged" if ok else "not acknowledged"))
            self.recorder.close()
        if self._csv is not None:
            self._csv_file.close()
        return ok

    # ---- what the screen shows -----------------------------------------------------
    def channel_rows(self):
        """Per channel: (ch, mode, desired kPa, measured kPa, valve in, valve out, pump,
        fault name) from the last telemetry, or None before the first."""
        t = self.telemetry
        if t is None:
            return None
        from sorx.pressure_control import default_actuator_map
        vin, pin, vout, pout = default_actuator_map()[:4]
        rows = []
        for i in range(8):
            p = t["pressure_pa"][i]
            mode = t["modes"][i]
            rows.append((i + 1, MODE_NAMES[mode] if mode < len(MODE_NAMES) else "?",
                         t["desired_pa"][i] / 1000.0,
                         None if p == -0x800000 else p / 1000.0,
                         t["valves"][vin[i]], t["valves"][vout[i]],
                         t["pumps"][pin[i]] if mode == 1 else
                         t["pumps"][pout[i]] if mode == 2 else 0,
                         FAULT_NAMES[t["faults"][i]] if t["faults"][i] < len(FAULT_NAMES) else "?"))
        return rows

    def status(self):
        t = self.telemetry
        if t is None:
            return {"state": "-", "gait": "-", "segment": "-", "height_mm": None,
                    "roll_rad": None, "fault": None}
        fault = None
        if t["loop_fault"]:
            fault = "LOOP FAULT in %s" % (LOOP_FAULT_NAMES[t["loop_fault"]]
                                          if t["loop_fault"] < len(LOOP_FAULT_NAMES)
                                          else t["loop_fault"])
        elif t["fault"]:
            fault = "FAULT " + ", ".join(
                "ch%d %s" % (i + 1, FAULT_NAMES[f] if f < len(FAULT_NAMES) else f)
                for i, f in enumerate(t["faults"]) if f)
        elif t["link_lost"] and self.commanded:
            fault = "board: link lost (vented; a command resumes)"
        return {"state": STATE_NAMES[t["state"]] if t["state"] < len(STATE_NAMES)
                else t["state"],
                "gait": gaits.GAIT_NAMES[t["gait"]] if t["gait"] < len(gaits.GAIT_NAMES)
                else t["gait"],
                "segment": "-" if t["segment"] is None else t["segment"],
                "height_mm": t["height_mm"], "roll_rad": t["roll_rad"], "fault": fault}

    def health(self):
        """The link's and the board's timing: frames, drops, the tick's headroom
        (telemetry_columns.tick_headroom) and, for a board slower than real time, its
        rate."""
        from .telemetry_columns import tick_headroom
        t = self.telemetry or {}
        v = self.link.version
        headroom = tick_headroom(t, v["tick_hz"], self._prev_telemetry)[0] \
            if t and v and v["tick_hz"] else None
        return {"fps": self.fps, "frames": self.frames, "bad_crc": t.get("bad_crc", 0),
                "dropped": t.get("dropped", 0), "tick_us": t.get("tick_us", 0),
                "tick_max_us": t.get("tick_max_us", 0), "overruns": t.get("overruns", 0),
                "host_dropped": self.link.decoder.dropped(), "headroom": headroom,
                "board_rate": self.link.clock.note()}


def trail_canvas(points, width=30, height=10, pose=None):
    """A top-down text plot of the mocap trail (x right, y up), the pose as '@'."""
    grid = [[" "] * width for _ in range(height)]
    pts = list(points)
    if not pts:
        return ["(no poses)".ljust(width)] + [" " * width] * (height - 1)
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    span = max(x1 - x0, y1 - y0, 0.2)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2

    def cell(x, y):
        c = int((x - cx) / span * (width - 1) + (width - 1) / 2 + 0.5)
        r = int((cy - y) / span * (height - 1) + (height - 1) / 2 + 0.5)
        return min(max(r, 0), height - 1), min(max(c, 0), width - 1)
    for x, y in pts:
        r, c = cell(x, y)
        grid[r][c] = "."
    if pose is not None:
        r, c = cell(pose[0], pose[1])
        grid[r][c] = "@"
    return ["".join(row) for row in grid]
