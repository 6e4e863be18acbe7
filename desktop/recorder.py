"""A run recorded as MCAP (JSON messages with JSON-schema channels), which Foxglove
Studio and PlotJuggler open: telemetry, commands, tracker decisions and mocap poses,
one topic each. Shared by `sorx track` and `sorx teleop`.

log_time is this computer's wall clock (ns since the Unix epoch); every message also
carries its own clock (the board's ticks, the poses' t_s). The file is flushed every
second, so a run that ends in a crash keeps all but its last second.
"""
import json
import time

_NUM = {"type": "number"}
_INT = {"type": "integer"}
_STR = {"type": "string"}


def _obj(title, props):
    return {"title": title, "type": "object", "properties": props,
            "additionalProperties": True}


TOPICS = {
    "/sorx/telemetry": _obj("sorx.Telemetry", {
        "seq": _INT, "ticks": _INT, "state": _INT, "gait": _INT, "segment": _INT,
        "height_mm": _NUM, "fault": _INT, "link_lost": {"type": "boolean"},
        "loop_fault": _INT,
        "pressure_pa": {"type": "array", "items": _INT},
        "desired_pa": {"type": "array", "items": _INT},
        "mode": {"type": "array", "items": _INT}}),
    "/sorx/command": _obj("sorx.Command", {
        "kind": _STR, "gait": _STR, "height_mm": _NUM, "channel": _INT, "mode": _STR,
        "desired_kpa": _NUM, "result": _STR}),
    "/sorx/decision": _obj("sorx.Decision", {
        "t_s": _NUM, "gait": _STR, "reason": _STR, "height_mm": _NUM,
        "cross_track_m": _NUM, "progress_m": _NUM, "x_m": _NUM, "y_m": _NUM,
        "yaw_rad": _NUM}),
    "/sorx/mocap": _obj("sorx.Pose", {
        "t_s": _NUM, "frame": _INT, "body": {}, "x_m": _NUM, "y_m": _NUM, "z_m": _NUM,
        "roll_rad": _NUM, "pitch_rad": _NUM, "yaw_rad": _NUM,
        "valid": {"type": "boolean"}}),
    "/sorx/event": _obj("sorx.Event", {"text": _STR}),
}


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


class Recorder:
    def __init__(self, path, metadata=None):
        from mcap.writer import Writer
        self.path = path
        self._f = open(path, "wb")
        self._w = Writer(self._f, chunk_size=256 * 1024)
        self._w.start(profile="", library="sorx")
        self._ch = {}
        for topic, schema in TOPICS.items():
            sid = self._w.register_schema(schema["title"], "jsonschema",
                                          json.dumps(schema).encode())
            self._ch[topic] = self._w.register_channel(topic, "json", sid)
        if metadata:
            self._w.add_metadata("sorx", {k: str(v) for k, v in metadata.items()})
        self.counts = {t: 0 for t in TOPICS}
        self._last_flush = time.monotonic()
        self.closed = False

    def write(self, topic, message, log_time_ns=None):
        if self.closed:
            return
        t = time.time_ns() if log_time_ns is None else log_time_ns
        data = json.dumps(_clean(message), allow_nan=False).encode()
        self._w.add_message(self._ch[topic], log_time=t, data=data, publish_time=t,
                            sequence=self.counts[topic])
        self.counts[topic] += 1
        now = time.monotonic()
        if now - self._last_flush >= 1.0:
            self._w.flush()
            self._last_flush = now

    def telemetry(self, frame):
        self.write("/sorx/telemetry", frame)

    def command(self, **fields):
        self.write("/sorx/command", fields)

    def decision(self, **fields):
        self.write("/sorx/decision", fields)

    def mocap(self, pose):
        self.write("/sorx/mocap", pose.as_json())

    def event(self, text):
        self.write("/sorx/event", {"text": text})

    def close(self):
        if not self.closed:
            self.closed = True
            self._w.finish()
            self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read(path):
    """{topic: [message dict, ...]} of an MCAP file (for tests and quick looks)."""
    from mcap.reader import make_reader
    out = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            out.setdefault(channel.topic, []).append(json.loads(message.data))
    return out
