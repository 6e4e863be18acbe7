"""A run recorded as MCAP with the Foxglove SDK, and streamed live to Foxglove over its
WebSocket protocol: the same channels go to both. Shared by `sorx track`,
`sorx teleop`, `sorx sim run` and `sorx sim serve`.

Two kinds of channel (docs/recordings.md lists them):
- Foxglove's well-known schemas (protobuf), which any Foxglove panel draws: the
  robot's pose (/tf, /robot/pose), its outline and legs, the path and the trail
  (SceneUpdate), the gait state, faults, commands and events by name (Log);
- sorx's own typed JSON channels (/sorx/...), each with a JSON schema declaring exactly
  the fields its messages carry (additionalProperties false, every field required
  unless a message kind lacks it), and /sorx/pressure: each chamber's measured and
  desired pressure as plain numbers for plots.

Log times are a monotonic clock that starts at 0 with the run (the twin's own clock on
`sim run`); the wall-clock start is in the "sorx" metadata record.

A kill loses at most the last second: bytes reach the file only at a flush (every
second), in one write that also ends the file with an empty DataEnd and a Footer
with no summary, so between flushes the file is a complete MCAP that the mcap
library's default reader opens (it reads an unindexed file front to back). Closing
writes the SDK's own summary and index in place of that provisional end. A kill in
the middle of the one write leaves a torn end, which `sorx recording repair` cuts off.
"""
import io
import json
import math
import os
import time

_NUM = {"type": "number"}
_NUM_NULL = {"type": ["number", "null"]}
_INT = {"type": "integer"}
_INT_NULL = {"type": ["integer", "null"]}
_STR = {"type": "string"}
_BOOL = {"type": "boolean"}


def _ints(n):
    return {"type": "array", "items": _INT, "minItems": n, "maxItems": n}


def _obj(title, props, required=None):
    return {"title": title, "type": "object", "properties": props,
            "required": sorted(props) if required is None else required,
            "additionalProperties": False}


# The board's telemetry frame as sorx.messages.parse decodes it, less its "type"
# (always "telemetry") and "_raw" (the frame's bytes).
TELEMETRY_FIELDS = {
    "seq": _INT, "ticks": _INT, "state": _INT, "gait": _INT, "segment": _INT_NULL,
    "link_lost": _BOOL, "fault": _BOOL, "stopping": _BOOL, "measuring": _BOOL,
    "pressure_pa": _ints(8), "desired_pa": _ints(8), "modes": _ints(8), "faults": _ints(8),
    "valves": _ints(16), "pumps": _ints(6),
    "height_mm": _NUM, "roll_rad": _NUM,
    "tick_us": _INT, "tick_max_us": _INT, "overruns": _INT, "rx_frames": _INT,
    "dropped": _INT, "bad_crc": _INT, "nacks": _INT, "link_losses": _INT, "cycles": _INT,
    "loop_fault": _INT, "loop_errors": _INT, "echoes": _INT, "heap_free": _INT_NULL,
    "session": _INT, "tx_dropped": _INT, "cmd_dropped": _INT, "foreign": _INT,
    "rx_max": _INT,
}

PRESSURE_FIELDS = dict([("t_s", _NUM)] + [("ch%d_%s" % (c, k), _NUM_NULL)
                                          for c in range(1, 9)
                                          for k in ("kpa", "desired_kpa")])

SCHEMAS = {
    "/sorx/telemetry": _obj("sorx.Telemetry", TELEMETRY_FIELDS),
    "/sorx/pressure": _obj("sorx.Pressure", PRESSURE_FIELDS),
    "/sorx/command": _obj("sorx.Command", {
        "kind": {"type": "string", "enum": ["set_gait", "set_channel"]}, "gait": _STR,
        "height_mm": _NUM_NULL, "channel": _INT, "mode": _STR, "desired_kpa": _NUM_NULL,
        "result": _STR}, ["kind", "result"]),
    "/sorx/decision": _obj("sorx.Decision", {
        "t_s": _NUM, "gait": _STR, "reason": _STR, "height_mm": _NUM_NULL,
        "cross_track_m": _NUM_NULL, "progress_m": _NUM_NULL, "x_m": _NUM_NULL,
        "y_m": _NUM_NULL, "yaw_rad": _NUM_NULL}),
    "/sorx/mocap": _obj("sorx.Pose", {
        "t_s": _NUM_NULL, "frame": _INT_NULL, "body": {"type": ["integer", "string", "null"]},
        "x_m": _NUM_NULL, "y_m": _NUM_NULL, "z_m": _NUM_NULL, "roll_rad": _NUM_NULL,
        "pitch_rad": _NUM_NULL, "yaw_rad": _NUM_NULL, "valid": _BOOL}),
    "/sorx/event": _obj("sorx.Event", {"text": _STR}),
}
TOPICS = SCHEMAS          # the typed JSON channels

# Foxglove's well-known channels: topic -> schema name
WELL_KNOWN = {
    "/tf": "foxglove.FrameTransform",
    "/robot/pose": "foxglove.PoseInFrame",
    "/robot/model": "foxglove.SceneUpdate",
    "/robot/path": "foxglove.SceneUpdate",
    "/robot/trail": "foxglove.SceneUpdate",
    "/sorx/log": "foxglove.Log",
}

WORLD, BASE = "world", "base_link"
FLUSH_S = 1.0            # wall clock: what a kill can lose
SCENE_S = 0.2            # run clock: the robot model's refresh
PATH_S = 1.0             # run clock: the path again (a live viewer that joins late)
TRAIL_STEP_M = 0.005
TRAIL_POINTS = 4000
NO_SENSOR_PA = -0x800000  # what the board sends for a channel without a reading


def _clean(v):
    """JSON without NaN (which JSON has no word for): NaN and inf become null."""
    if isinstance(v, float):
        return v if v == v and abs(v) != float("inf") else None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, (bytes, bytearray)):
        return v.hex()
    return v


def _provisional_end():
    """The bytes that end the file between flushes: DataEnd (no CRC), a Footer with no
    summary (summary_start 0), the closing magic; made by the mcap library."""
    from mcap.data_stream import RecordBuilder
    from mcap.records import DataEnd, Footer
    from mcap.writer import MCAP0_MAGIC
    b = RecordBuilder()
    DataEnd(data_section_crc=0).write(b)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(b)
    return b.end() + MCAP0_MAGIC


class KillSafeFile:
    """The file under the SDK's MCAP writer (which writes strictly forward: it is
    opened with disable_seeking). What the writer writes is held until its flush, then
    written at the end of what is on disk in one pwrite together with the provisional
    end, which the next flush overwrites."""

    def __init__(self, path):
        self.path = path
        self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self.on_disk = 0               # bytes of the writer's stream on disk
        self.pending = bytearray()
        self._end = _provisional_end()

    def write(self, data):
        self.pending += data
        return len(data)

    def tell(self):
        return self.on_disk + len(self.pending)

    def seek(self, offset, whence=io.SEEK_SET):
        pos = self.tell()
        if (whence == io.SEEK_CUR and offset == 0) or (whence == io.SEEK_SET and offset == pos):
            return pos
        raise io.UnsupportedOperation("the recording is written strictly forward")

    def flush(self):
        if not self.pending:
            return
        data = memoryview(bytes(self.pending) + self._end)
        at = self.on_disk
        while data:
            n = os.pwrite(self.fd, data, at)
            data, at = data[n:], at + n
        self.on_disk += len(self.pending)
        self.pending.clear()

    def close(self):
        """After the writer closed (its summary and footer are on disk): cut the
        provisional end off."""
        if self.fd is None:
            return
        self.flush()
        os.ftruncate(self.fd, self.on_disk)
        os.close(self.fd)
        self.fd = None


def _gait_name(g):
    from sorx.gaits import GAIT_NAMES
    return GAIT_NAMES[g] if isinstance(g, int) and 0 <= g < len(GAIT_NAMES) else str(g)


def _name(names, i):
    return names[i] if isinstance(i, int) and 0 <= i < len(names) else str(i)


class Recorder:
    """One run's channels: to an MCAP file (`path`), to a live Foxglove WebSocket
    server (`live`: (host, port) or a started foxglove server), or both.

    clock_s: the run's clock (default: time.monotonic from this recorder's start);
    cal: the calibration (the robot's outline and legs); path_source: () -> the path
    being followed (a sorx.paths path, or None), asked again as it may change."""

    def __init__(self, path=None, metadata=None, cal=None, live=None, clock_s=None,
                 path_source=None, name="sorx"):
        import foxglove
        from foxglove import channels as C
        from foxglove.mcap import MCAPWriteOptions
        self.path = path
        self.closed = False
        self._t0 = time.monotonic()
        self.clock_s = clock_s or (lambda: time.monotonic() - self._t0)
        self.cal = cal
        self.path_source = path_source
        self.ctx = foxglove.Context()
        self.file = self.writer = self.server = None
        self._own_server = False
        if live is not None:         # first: a port in use leaves no file behind
            if isinstance(live, tuple):
                from .foxglove_live import start
                self.server = start(self.ctx, live[0], live[1], name)
                self._own_server = True
            else:
                self.server = live
        if path is not None:
            try:
                self.file = KillSafeFile(path)
                self.writer = foxglove.open_mcap(
                    self.file, context=self.ctx,
                    writer_options=MCAPWriteOptions(disable_seeking=True, profile="",
                                                    chunk_size=512 * 1024))
            except BaseException:
                if self._own_server:
                    self.server.stop()
                raise
        self._json = {}
        for topic, schema in SCHEMAS.items():
            self._json[topic] = foxglove.Channel(topic, schema=schema, context=self.ctx)
        self._tf = C.FrameTransformChannel("/tf", context=self.ctx)
        self._pose = C.PoseInFrameChannel("/robot/pose", context=self.ctx)
        self._model = C.SceneUpdateChannel("/robot/model", context=self.ctx)
        self._path = C.SceneUpdateChannel("/robot/path", context=self.ctx)
        self._trail = C.SceneUpdateChannel("/robot/trail", context=self.ctx)
        self._log = C.LogChannel("/sorx/log", context=self.ctx)
        self.counts = dict((t, 0) for t in list(SCHEMAS) + list(WELL_KNOWN))
        meta = {"log_time": "monotonic ns from the start of the run",
                "start_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        if clock_s is None:        # where log time 0 is on this computer's monotonic clock
            meta["monotonic_origin_s"] = "%.6f" % self._t0
        meta.update((k, str(v)) for k, v in (metadata or {}).items())
        if self.writer is not None:
            self.writer.write_metadata("sorx", meta)
        self._last_ns = 0
        self._last_flush = time.monotonic()
        self._state = None           # the board's (state, gait, faults, ...) last logged
        self._decided = None
        self._trail_pts = []
        self._last_model_s = self._last_path_s = -1e9
        self._path_obj = None
        self._body = None            # the last pose (x, y, z, q)

    # ---- time and writing -------------------------------------------------------------
    def now_ns(self):
        """The run's clock in ns, never going back."""
        t = self.clock_s()
        ns = int(t * 1e9) if t == t else self._last_ns
        if ns < self._last_ns:
            ns = self._last_ns
        self._last_ns = ns
        return ns

    def _tick(self):
        now = time.monotonic()
        if self.writer is not None and now - self._last_flush >= FLUSH_S:
            self.writer.flush()
            self._last_flush = now

    def write(self, topic, message, log_time_ns=None):
        """A message on one of the typed JSON channels."""
        if self.closed:
            return
        t = self.now_ns() if log_time_ns is None else log_time_ns
        data = json.dumps(_clean(message), allow_nan=False).encode()
        self._json[topic].log(data, log_time=t)
        self.counts[topic] += 1
        self._scene(t)
        self._tick()

    def _emit(self, channel, topic, message, t):
        channel.log(message, log_time=t)
        self.counts[topic] += 1

    def log(self, text, level="info", t=None):
        """A line on the state log (/sorx/log), by name."""
        from foxglove.messages import Log, LogLevel
        if self.closed:
            return
        t = self.now_ns() if t is None else t
        lv = {"info": LogLevel.Info, "warning": LogLevel.Warning,
              "error": LogLevel.Error}[level]
        self._emit(self._log, "/sorx/log", Log(timestamp=_stamp(t), level=lv, message=text,
                                               name="sorx"), t)

    # ---- what a run sends -------------------------------------------------------------
    def telemetry(self, frame):
        """A board telemetry frame (sorx.messages.parse): /sorx/telemetry, the pressures,
        and a log line whenever the board's state, gait or faults change."""
        if self.closed:
            return
        msg = dict((k, v) for k, v in frame.items() if k not in ("_raw", "type"))
        t = self.now_ns()
        self.write("/sorx/telemetry", msg, t)
        p = msg.get("pressure_pa") or [NO_SENSOR_PA] * 8
        d = msg.get("desired_pa") or [None] * 8
        self.pressure([None if v == NO_SENSOR_PA else v / 1000.0 for v in p],
                      [None if v is None else v / 1000.0 for v in d], t)
        self._board_state(msg, t)

    def _board_state(self, m, t):
        from sorx.core import STATE_NAMES
        from sorx.firmware import LOOP_FAULT_NAMES
        from sorx.safety import FAULT_NAMES
        key = (m.get("state"), m.get("gait"), tuple(m.get("faults") or ()),
               m.get("loop_fault"), m.get("link_lost"), m.get("stopping"))
        if key == self._state:
            return
        was, self._state = self._state, key
        state = _name(STATE_NAMES, m.get("state"))
        text = "board: %s" % state + (", gait %s" % _gait_name(m.get("gait"))
                                      if state == "gait" else "")
        faults = ["ch%d %s" % (i + 1, _name(FAULT_NAMES, f))
                  for i, f in enumerate(m.get("faults") or ()) if f]
        if m.get("loop_fault"):
            faults.append("loop fault %s" % _name(LOOP_FAULT_NAMES, m["loop_fault"]))
        if m.get("link_lost"):
            faults.append("host link lost")
        if m.get("stopping"):
            faults.append("stopping")
        if faults:
            self.log("%s; FAULT %s" % (text, ", ".join(faults)), "error", t)
        elif was is None or key[:2] != was[:2] or any(was[2:]):
            self.log(text, "info", t)

    def pressure(self, measured_kpa, desired_kpa, t=None):
        """Each chamber's measured and desired pressure, kPa (None: no reading)."""
        t = self.now_ns() if t is None else t
        msg = {"t_s": t / 1e9}
        for i in range(8):
            msg["ch%d_kpa" % (i + 1)] = measured_kpa[i]
            msg["ch%d_desired_kpa" % (i + 1)] = desired_kpa[i]
        self.write("/sorx/pressure", msg, t)

    def command(self, **fields):
        self.write("/sorx/command", fields)
        what = fields.get("gait") if fields.get("kind") == "set_gait" else \
            "channel %s %s %s kPa" % (fields.get("channel"), fields.get("mode"),
                                      fields.get("desired_kpa"))
        h = fields.get("height_mm")
        self.log("command %s%s: %s" % (what, "" if h is None else " at %s mm" % h,
                                       fields.get("result")),
                 "info" if fields.get("result") == "ack" else "warning")

    def decision(self, **fields):
        self.write("/sorx/decision", fields)
        g = fields.get("gait")
        if g != self._decided:
            self._decided = g
            self.log("tracker: %s (%s)" % (g, fields.get("reason")))

    def mocap(self, pose):
        """A sorx.desktop.mocap.Pose: /sorx/mocap, and when valid the robot's pose."""
        self.write("/sorx/mocap", pose.as_json())
        if pose.valid:
            self.body(pose.x_m, pose.y_m, pose.z_m, tuple(pose.q))

    def body(self, x_m, y_m, z_m, q):
        """The robot's pose in the world frame (REP-103; q = (x, y, z, w)): /tf,
        /robot/pose and the trail."""
        from foxglove.messages import (FrameTransform, Pose, PoseInFrame, Quaternion,
                                       Vector3)
        if self.closed or not all(v == v and abs(v) != float("inf")
                                  for v in (x_m, y_m, z_m) + tuple(q)):
            return
        t = self.now_ns()
        rot = Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])
        self._emit(self._tf, "/tf", FrameTransform(
            timestamp=_stamp(t), parent_frame_id=WORLD, child_frame_id=BASE,
            translation=Vector3(x=x_m, y=y_m, z=z_m), rotation=rot), t)
        self._emit(self._pose, "/robot/pose", PoseInFrame(
            timestamp=_stamp(t), frame_id=WORLD,
            pose=Pose(position=Vector3(x=x_m, y=y_m, z=z_m), orientation=rot)), t)
        self._body = (x_m, y_m, z_m, q)
        pts = self._trail_pts
        if not pts or math.hypot(x_m - pts[-1][0], y_m - pts[-1][1]) >= TRAIL_STEP_M:
            pts.append((x_m, y_m))
            if len(pts) > TRAIL_POINTS:
                del pts[::2]             # thin the old trail rather than drop its start
        self._scene(t)
        self._tick()

    def event(self, text):
        """What happened to the run (its end and why: the run's verdict)."""
        self.write("/sorx/event", {"text": text})
        self.log(text, "warning")

    # ---- the 3D scene -----------------------------------------------------------------
    def _scene(self, t, now=False):
        """The robot, the trail and the path: at the first pose, then SCENE_S and PATH_S
        apart on the run clock, and at the end (now=True)."""
        s = t / 1e9
        if self._body is not None and (now or s - self._last_model_s >= SCENE_S):
            self._last_model_s = s
            self._emit(self._model, "/robot/model", self._robot_entity(t), t)
            self._emit(self._trail, "/robot/trail", _lines_update(
                t, "trail", [(x, y, 0.0) for x, y in self._trail_pts],
                (0.1, 0.5, 1.0, 1.0), 0.004), t)
        p = self.path_source() if self.path_source is not None else None
        if p is not None and (now or p is not self._path_obj or
                              s - self._last_path_s >= PATH_S):
            self._path_obj, self._last_path_s = p, s
            self._emit(self._path, "/robot/path", _lines_update(
                t, "path", _path_points(p), (1.0, 0.6, 0.0, 1.0), 0.006), t)

    def _robot_entity(self, t):
        """The body's outline at its height and six legs down to the floor, in
        base_link (the entity follows /tf)."""
        from foxglove.messages import (Color, LinePrimitive, LinePrimitiveLineType,
                                       Point3, SceneEntity, SceneUpdate)
        from sorx.robot import leg_attachment_mm
        from sorx import calibration
        cal = self.cal if self.cal is not None else calibration.load()
        hl, hw = cal.body_length_mm / 2000.0, cal.body_width_mm / 2000.0
        z = self._body[2]
        outline = [Point3(x=u, y=v, z=0.0) for u, v in
                   ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]
        legs = []
        for leg in range(1, 7):
            ax, ay = leg_attachment_mm(leg, cal.body_length_mm, cal.body_width_mm)
            legs += [Point3(x=ax / 1000.0, y=ay / 1000.0, z=0.0),
                     Point3(x=ax / 1000.0, y=ay / 1000.0, z=-z)]
        heading = [Point3(x=0.0, y=0.0, z=0.0), Point3(x=hl * 1.4, y=0.0, z=0.0)]
        white = Color(r=0.9, g=0.9, b=0.9, a=1.0)
        return SceneUpdate(entities=[SceneEntity(
            timestamp=_stamp(t), frame_id=BASE, id="robot", frame_locked=True,
            lines=[LinePrimitive(type=LinePrimitiveLineType.LineLoop, points=outline,
                                 thickness=0.005, color=white),
                   LinePrimitive(type=LinePrimitiveLineType.LineList, points=legs,
                                 thickness=0.008, color=Color(r=0.2, g=0.8, b=0.3, a=1.0)),
                   LinePrimitive(type=LinePrimitiveLineType.LineStrip, points=heading,
                                 thickness=0.004, color=Color(r=1.0, g=0.2, b=0.2, a=1.0))])])

    # ---- the end ----------------------------------------------------------------------
    def close(self):
        if self.closed:
            return
        self._scene(self.now_ns(), now=True)       # the scene as the run ended
        self.closed = True
        if self.writer is not None:
            self.writer.close()
            self.file.close()
        if self.server is not None and self._own_server:
            self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _stamp(t_ns):
    from foxglove.messages import Timestamp
    return Timestamp(t_ns // 1000000000, t_ns % 1000000000)


def _path_points(path, step_m=0.01):
    n = max(2, int(path.length / step_m) + 1)
    out = []
    for i in range(n):
        x, y = path.at(path.length * i / (n - 1))[:2]
        out.append((x, y, 0.0))
    return out


def _lines_update(t, ident, pts, rgba, thickness):
    from foxglove.messages import (Color, LinePrimitive, LinePrimitiveLineType, Point3,
                                   SceneEntity, SceneUpdate)
    r, g, b, a = rgba
    return SceneUpdate(entities=[SceneEntity(
        timestamp=_stamp(t), frame_id=WORLD, id=ident,
        lines=[LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=thickness,
                             color=Color(r=r, g=g, b=b, a=a),
                             points=[Point3(x=x, y=y, z=z) for x, y, z in pts])])])


class TwinFeed:
    """The twin's state into a recorder, once a board tick (`sim run`, `sim serve`):
    its mocap frames (/sorx/mocap, and the pose), the TRUE chamber pressures beside the
    core's desired ones, the core's gait by name, the tracker's decisions; the run
    clock is the twin's own. pacer: a foxglove_live.Pacer holding it to real time."""

    def __init__(self, rec, pacer=None):
        self.rec, self.pacer = rec, pacer
        self.twin = None
        self._gait = None
        self._frames = 0

    def __call__(self, twin, frames, decision=None):
        from sorx.frames import quat_from_rpy
        rec = self.rec
        if self.twin is not twin:
            self.twin = twin
            rec.clock_s = lambda: twin.t_s
        for f in frames:
            self._frames += 1
            rec.write("/sorx/mocap", {
                "t_s": f.t_s, "frame": self._frames, "body": "twin", "x_m": f.x_m,
                "y_m": f.y_m, "z_m": f.z_m, "roll_rad": f.roll_rad, "pitch_rad": 0.0,
                "yaw_rad": f.yaw_rad, "valid": True})
            rec.body(f.x_m, f.y_m, f.z_m, quat_from_rpy(f.roll_rad, 0.0, f.yaw_rad))
        core = twin.core
        idle = twin.board is not None          # an emulated Pico runs its own core
        rec.pressure(list(twin.plant.pressure_kpa)[:8],
                     [None] * 8 if idle else [v / 1000.0 for v in core.ctrl.desired_pa][:8])
        if not idle:
            g = core.gait_name()
            if g != self._gait:
                self._gait = g
                rec.log("twin core: %s" % g)
        if decision is not None:
            d = decision
            pr = d.projection
            x, y, yaw = (d.pose[1], d.pose[2], d.pose[3]) if d.pose else (None,) * 3
            rec.decision(t_s=d.t_s, gait=d.gait, reason=d.reason, height_mm=d.height_mm,
                         x_m=x, y_m=y, yaw_rad=yaw,
                         cross_track_m=pr.cross_track if pr else None,
                         progress_m=pr.progress if pr else None)
        if self.pacer is not None:
            self.pacer.wait(twin.t_s)

    def device_step(self, device):
        """sim2d.serve's each_step hook."""
        self(device.twin, getattr(device, "frames", ()))


# ---- reading back ----------------------------------------------------------------------

def read(path):
    """{topic: [message dict, ...]} of the JSON channels of an MCAP file (the typed
    /sorx/ channels), with the mcap library's default reader."""
    from mcap.reader import make_reader
    out = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.message_encoding == "json":
                out.setdefault(channel.topic, []).append(json.loads(message.data))
    return out
