"""Recordings and the live view: every channel of a recorded run read back with the mcap
library (JSON ones validated against the schema written in the file, well-known ones
decoded from their protobuf schemas), the same channels over the Foxglove WebSocket
protocol from the live server, the log clock, `sorx recording summary/repair`, and a
run killed with SIGKILL whose file the default reader opens."""
import base64
import json
import os
import signal
import struct
import subprocess
import threading
import time

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.records import Schema as McapSchema
from mcap_protobuf.decoder import DecoderFactory

from sorx import calibration, scenarios
from sorx.desktop import recorder as R
from sorx.desktop.recording_file import repair, scan
from tree_import import command

ALL_TOPICS = set(R.SCHEMAS) | set(R.WELL_KNOWN)


def sorx(*args):
    """The CLI in this process: (exit code, stdout, stderr)."""
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    try:
        runner = CliRunner(mix_stderr=False)          # click 8.1
    except TypeError:
        runner = CliRunner()                          # click 8.2+: stderr apart
    r = runner.invoke(cli, list(args))
    return r.exit_code, r.stdout, r.stderr


def _validator(schema):
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


class LiveClient:
    """A Foxglove WebSocket client in a thread: subscribes to every advertised channel
    and keeps what arrives. It offers both names of the protocol: the SDK's server
    speaks foxglove.websocket.v1 under the name foxglove.sdk.v1 (and only that)."""

    def __init__(self, port):
        self.url = "ws://127.0.0.1:%d" % port
        self.ws = self.subprotocol = None
        self.channels = {}                 # id -> advertised channel
        self.messages = {}                 # topic -> [payload bytes]
        self.subscribed = threading.Event()
        self._subs = {}
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        from websockets.sync.client import connect
        with connect(self.url, subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"],
                     open_timeout=30) as ws:
            self.ws, self.subprotocol = ws, ws.subprotocol
            try:
                for msg in ws:
                    self._on(ws, msg)
            except Exception:              # closed by close()
                pass

    def _on(self, ws, msg):
        if isinstance(msg, str):
            m = json.loads(msg)
            if m["op"] == "advertise":
                subs = []
                for c in m["channels"]:
                    self.channels[c["id"]] = c
                    sid = len(self._subs) + 1
                    self._subs[sid] = c["topic"]
                    subs.append({"id": sid, "channelId": c["id"]})
                ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                if {c["topic"] for c in self.channels.values()} >= ALL_TOPICS:
                    self.subscribed.set()
        elif msg[0] == 0x01:               # message data: op, subscription, time, payload
            sid, = struct.unpack_from("<I", msg, 1)
            self.messages.setdefault(self._subs[sid], []).append(bytes(msg[13:]))

    def close(self):
        if self.ws is not None:
            self.ws.close()
        self.thread.join(10)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One tracked run (sorx track's loop on the lockstep twin over its link, 6 s of
    the poses' clock), recorded to a file and streamed live to a client."""
    from sorx.desktop.link import Link
    from sorx.desktop.mocap import open_source
    from sorx.desktop.track import RobotRun
    f = str(tmp_path_factory.mktemp("rec") / "run.mcap")
    rec = R.Recorder(f, {"test": "run"}, cal=calibration.load(), live=("127.0.0.1", 0))
    client = LiveClient(rec.server.port)
    assert client.subscribed.wait(30), "the live server advertised no channels"
    # the subscription is in force once a message arrives (bounded polling)
    end = time.monotonic() + 30
    while "/sorx/log" not in client.messages and time.monotonic() < end:
        rec.log("waiting for the viewer")
        time.sleep(0.01)
    assert "/sorx/log" in client.messages, "the live client never got a message"
    link = Link("sim://?lockstep=1")
    src = open_source("sim", port=link.port)
    t = RobotRun(link, src, scenarios.line(), recorder=rec, max_time_s=6)
    rec.path_source = lambda: t.path
    try:
        report = t.run()
    finally:
        src.close()
        link.close()
    # bounded polling for the last messages to reach the client (no fixed wait)
    end = time.monotonic() + 30
    while set(client.messages) < ALL_TOPICS and time.monotonic() < end:
        time.sleep(0.01)
    rec.close()
    client.close()
    return {"file": f, "report": report, "client": client, "path": t.path}


def _messages(f, **kw):
    with open(f, "rb") as fh:
        return [(s, c, m) for s, c, m in make_reader(fh).iter_messages(**kw)]


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_every_channel_is_recorded(run):
    topics = {c.topic for _, c, _ in _messages(run["file"])}
    assert topics == ALL_TOPICS
    assert run["report"]["stop_reason"] == "max_time" and run["report"]["vented"]


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_every_json_message_matches_the_schema_in_the_file(run):
    n, validators = {}, {}
    for schema, channel, message in _messages(run["file"]):
        if channel.message_encoding != "json":
            continue
        assert schema.encoding == "jsonschema"
        if schema.id not in validators:
            validators[schema.id] = _validator(json.loads(schema.data))
        validators[schema.id].validate(json.loads(message.data))
        n[channel.topic] = n.get(channel.topic, 0) + 1
    assert set(n) == set(R.SCHEMAS) and n["/sorx/telemetry"] > 50


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_the_telemetry_schema_declares_exactly_what_the_board_sends(run):
    """Each field the desktop decodes from a telemetry frame, no more, no fewer."""
    from sorx.desktop.recording_file import scan as _scan
    tel = _scan(run["file"]).json_messages("/sorx/telemetry")
    schema = R.SCHEMAS["/sorx/telemetry"]
    assert {k for m in tel for k in m} == set(schema["properties"]) == set(schema["required"])
    assert isinstance(tel[0]["fault"], bool) and len(tel[0]["modes"]) == 8
    # and the schemas are strict: the old telemetry message shape fails them
    bad = dict(tel[0], mode=tel[0]["modes"])
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_log_times_are_monotonic_from_the_start_of_the_run(run):
    times = [m.log_time for _, _, m in _messages(run["file"], log_time_order=False)]
    assert 0 <= times[0] < 5e9                      # ns from the recorder's start
    assert all(a <= b for a, b in zip(times, times[1:]))


def _decoded(f, topic):
    with open(f, "rb") as fh:
        r = make_reader(fh, decoder_factories=[DecoderFactory()])
        return [d for _, _, _, d in r.iter_decoded_messages(topics=[topic])]


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_the_well_known_channels_decode_and_say_what_the_run_did(run):
    f = run["file"]
    poses = [p for p in scan(f).json_messages("/sorx/mocap") if p["valid"]]
    tf = _decoded(f, "/tf")
    assert len(tf) == len(poses)
    assert (tf[-1].parent_frame_id, tf[-1].child_frame_id) == ("world", "base_link")
    assert tf[-1].translation.x == pytest.approx(poses[-1]["x_m"])
    assert tf[-1].translation.z == pytest.approx(poses[-1]["z_m"])
    pose = _decoded(f, "/robot/pose")[-1]
    assert pose.frame_id == "world" and pose.pose.position.y == pytest.approx(poses[-1]["y_m"])
    robot = _decoded(f, "/robot/model")[-1].entities[0]
    assert robot.frame_id == "base_link" and robot.frame_locked
    outline, legs = robot.lines[0], robot.lines[1]
    assert len(outline.points) == 4 and len(legs.points) == 12      # six legs
    assert legs.points[1].z == pytest.approx(-poses[-1]["z_m"], abs=0.01)
    path = _decoded(f, "/robot/path")[-1].entities[0].lines[0].points
    end = run["path"].at(run["path"].length)
    assert (path[-1].x, path[-1].y) == (pytest.approx(end[0]), pytest.approx(end[1]))
    trail = _decoded(f, "/robot/trail")[-1].entities[0].lines[0].points
    assert len(trail) > 3
    log = [m.message for m in _decoded(f, "/sorx/log")]
    assert any("gait walk" in t for t in log), log
    assert any(t.startswith("command vent") for t in log)
    assert log[-1].startswith("max_time")


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_pressures_are_plain_numbers_from_telemetry(run):
    s = scan(run["file"])
    tel, pr = s.json_messages("/sorx/telemetry"), s.json_messages("/sorx/pressure")
    assert len(pr) == len(tel)
    for t, p in zip(tel, pr):
        for i in range(8):
            assert p["ch%d_kpa" % (i + 1)] == pytest.approx(t["pressure_pa"][i] / 1000.0)
            assert p["ch%d_desired_kpa" % (i + 1)] == \
                pytest.approx(t["desired_pa"][i] / 1000.0)
    assert max(p["ch1_kpa"] for p in pr) > 5          # the run pressurized its legs


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_the_live_server_advertises_and_streams_the_same_channels(run):
    c = run["client"]
    assert c.subprotocol == "foxglove.sdk.v1"
    assert {ch["topic"] for ch in c.channels.values()} == ALL_TOPICS
    assert set(c.messages) == ALL_TOPICS
    by_topic = {ch["topic"]: ch for ch in c.channels.values()}
    factory = DecoderFactory()
    for topic, payloads in c.messages.items():
        ch = by_topic[topic]
        if ch["encoding"] == "json":
            v = _validator(json.loads(ch["schema"]))
            for p in payloads:
                v.validate(json.loads(p))
        else:
            assert ch["encoding"] == "protobuf" and ch["schemaName"] == R.WELL_KNOWN[topic]
            dec = factory.decoder_for("protobuf", McapSchema(
                id=ch["id"], name=ch["schemaName"], encoding="protobuf",
                data=base64.b64decode(ch["schema"])))
            dec(payloads[-1])
    tf = run["client"].messages["/tf"]
    assert len(tf) > 10


@pytest.mark.xdist_group("recording_run")   # shares the module's run
def test_summary_prints_channels_counts_duration_and_verdict(run):
    rc, out, err = sorx("recording", "summary", run["file"])
    assert rc == 0, err
    assert "complete" in out.splitlines()[0]
    assert "verdict: max_time: not at the end" in out
    n = len([1 for _, c, _ in _messages(run["file"]) if c.topic == "/sorx/telemetry"])
    assert any(line.split()[:2] == ["/sorx/telemetry", str(n)] for line in out.splitlines())
    rc, js, err = sorx("recording", "summary", "--json", run["file"])
    d = json.loads(js)
    assert d["status"] == "complete" and 0 < d["duration_s"] < 60
    assert {c["topic"] for c in d["channels"]} == ALL_TOPICS


@settings(max_examples=12, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@pytest.mark.xdist_group("recording_run")   # shares the module's run
@given(cut=st.floats(0.0, 1.0))
def test_repair_keeps_every_whole_record_before_a_cut(run, tmp_path, cut):
    """A file torn anywhere: the repaired file opens with the default reader and holds
    the original's messages up to the cut, in order."""
    data = open(run["file"], "rb").read()
    n = int(len(data) * cut)
    torn = str(tmp_path / "torn.mcap")
    with open(torn, "wb") as f:
        f.write(data[:n])
    s = scan(torn)
    if s.header is None:                            # cut inside the magic or header
        assert n < 100
        return
    out = str(tmp_path / "fixed.mcap")
    repair(s, out)
    fixed = [(c.topic, m.log_time, m.data) for _, c, m in _messages(out, log_time_order=False)]
    orig = [(c.topic, m.log_time, m.data) for _, c, m in _messages(run["file"],
                                                                   log_time_order=False)]
    assert fixed == orig[:len(fixed)]
    assert s.good_bytes <= n


def test_a_recording_survives_sigkill(tmp_path):
    """`sorx sim run --record` killed with SIGKILL mid-run, once its file has been
    flushed: the mcap library's default reader opens what it wrote; repair indexes it."""
    f = str(tmp_path / "killed.mcap")
    p = subprocess.Popen(command("sim", "run", "line", "--record", f, "--speed", "1"),
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        end = time.monotonic() + 120
        seen = 0
        while time.monotonic() < end and p.poll() is None:
            try:
                seen = len(_messages(f, topics=["/sorx/mocap"]))
            except Exception:          # not there yet (no flush, or mid-write)
                seen = 0
            if seen > 50:
                break
            time.sleep(0.05)
        assert p.poll() is None, "the run ended before it was killed"
        assert seen > 50, "nothing flushed"
        os.kill(p.pid, signal.SIGKILL)
        p.wait(30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(30)
    msgs = _messages(f)                              # the default reader, as it is
    topics = {c.topic for _, c, _ in msgs}
    assert {"/sorx/mocap", "/tf", "/sorx/pressure"} <= topics
    assert "/sorx/event" not in topics              # no verdict: the run did not end
    assert len([1 for _, c, _ in msgs if c.topic == "/sorx/mocap"]) >= seen
    rc, out, err = sorx("recording", "summary", f)
    assert "not closed" in out and "verdict: none recorded" in out
    rc, out, err = sorx("recording", "repair", f)
    assert rc == 0, err
    with open(f, "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None and summary.chunk_indexes      # indexed now
    after = _messages(f)
    assert len(after) == len(msgs)
    # the twin's channels (sim run's TwinFeed) match their schemas too
    validators = {}
    for schema, channel, message in after:
        if channel.message_encoding == "json":
            v = validators.setdefault(schema.id, _validator(json.loads(schema.data)))
            v.validate(json.loads(message.data))
    assert len(validators) >= 3                 # mocap, pressure, decision


def test_pacer_holds_a_simulated_clock_to_real_time():
    from sorx.desktop.foxglove_live import Pacer
    now = [100.0]
    slept = []

    def sleep(s):
        slept.append(s)
        now[0] += s
    p = Pacer(2.0, clock=lambda: now[0], sleep=sleep)
    p.wait(0.0)
    p.wait(1.0)                         # 1 s of the twin at 2x: half a second of wall
    assert slept == [pytest.approx(0.5)]
    now[0] += 3.0                       # the twin fell behind: no sleep
    p.wait(2.0)
    assert len(slept) == 1


@pytest.mark.parametrize("value, says", [("nope", "is not HOST:PORT"),
                                         ("127.0.0.1:70000", "outside 0-65535")])
def test_a_bad_foxglove_address_is_one_line_before_anything_runs(value, says):
    rc, out, err = sorx("sim", "run", "line", "--foxglove", value)
    assert rc == 2 and says in err and len(err.strip().splitlines()[-1]) < 120
    assert "Traceback" not in err and out == ""


def test_the_shipped_layout_draws_only_channels_and_fields_a_run_has():
    """docs/foxglove-layout.json: a 3D panel on the robot's channels, eight pressure
    plots (measured and desired), the state log; every topic and field it names is one
    the recorder writes."""
    here = os.path.dirname(os.path.abspath(__file__))
    layout = json.load(open(os.path.join(here, "..", "docs", "foxglove-layout.json")))
    cfg = layout["configById"]

    def leaves(node):
        if isinstance(node, str):
            return [node]
        return leaves(node["first"]) + leaves(node["second"])
    panels = leaves(layout["layout"])
    assert sorted(panels) == sorted(cfg)
    plots = [p for p in panels if p.startswith("Plot!")]
    assert len(plots) == 8
    fields = R.SCHEMAS["/sorx/pressure"]["properties"]
    for i, p in enumerate(sorted(plots)):
        values = [s["value"] for s in cfg[p]["paths"]]
        assert values == ["/sorx/pressure.ch%d_kpa" % (i + 1),
                          "/sorx/pressure.ch%d_desired_kpa" % (i + 1)]
        assert all(v.split(".", 1)[1] in fields for v in values)
    three = [cfg[p] for p in panels if p.startswith("3D!")]
    assert len(three) == 1 and set(three[0]["topics"]) <= set(R.WELL_KNOWN)
    assert three[0]["followTf"] == R.BASE
    logs = [cfg[p] for p in panels if p.startswith("RosOut!")]
    assert [c["topicToRender"] for c in logs] == ["/sorx/log"]


def test_teleop_commands_match_their_schema_and_a_busy_port_is_one_line(tmp_path):
    """The command kinds a track run does not send (teleop's set_channel, a refusal);
    and a live port already taken: a one-line error, before any file is made."""
    import click
    f = str(tmp_path / "cmd.mcap")
    with R.Recorder(f) as rec:
        rec.command(result="ack", kind="set_channel", channel=3, mode="pressurize",
                    desired_kpa=25.0)
        rec.command(result="refused: unreachable", kind="set_gait", gait="walk",
                    height_mm=200.0)
        rec.command(result="ack", kind="set_gait", gait="vent")
    v = _validator(R.SCHEMAS["/sorx/command"])
    cmds = scan(f).json_messages("/sorx/command")
    assert len(cmds) == 3
    for c in cmds:
        v.validate(c)
    with pytest.raises(jsonschema.ValidationError):
        v.validate(dict(cmds[0], desired_pa=25000))
    log = [m.message for m in _decoded(f, "/sorx/log")]
    assert log == ["command channel 3 pressurize 25.0 kPa: ack",
                   "command walk at 200.0 mm: refused: unreachable", "command vent: ack"]
    with R.Recorder(None, live=("127.0.0.1", 0)) as first:
        busy = str(tmp_path / "busy.mcap")
        with pytest.raises(click.ClickException) as e:
            R.Recorder(busy, live=("127.0.0.1", first.server.port))
        assert "cannot serve Foxglove on 127.0.0.1:%d" % first.server.port in str(e.value)
        assert "\n" not in str(e.value) and not os.path.exists(busy)
