"""Motion capture: real Motive traffic (tests/fixtures/natnet, BSD-3), a fake Motive
server on 127.0.0.1 that streams that traffic, the axis conventions, the twin's own
NatNet server, and sorx's NatNet reader on packets of every version from 3.0 to 4.2."""
import json
import math
import socket
import threading
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, strategies as st

from sorx import frames, paths
from sorx.desktop import mocap as M
from sorx.desktop.cli import cli
from sorx.sim2d import natnet_server as NS

FIX = Path(__file__).parent / "fixtures" / "natnet"
PCAP = FIX / "raw" / "traffic.pcapng"


def _decoder(body=2, up="z"):
    return M.NatNetDecoder(M._BodyPicker(body, None, up))


def test_single_packets_decode_to_the_known_values():
    d = _decoder(up="z")
    assert d.feed((FIX / "serverinfo_packet_v3.bin").read_bytes()) is None
    assert d.version == (3, 0)
    p = d.feed((FIX / "mocapframe_packet_v3.bin").read_bytes())
    assert p.frame == 162734 and p.body == 2 and p.valid
    assert (p.x_m, p.y_m, p.z_m) == pytest.approx((0.1744466, 1.4471314, -0.7343040), abs=1e-6)
    assert p.q == pytest.approx((-0.05459423, 0.5099482, 0.04370357, -0.8573577), abs=1e-6)
    assert p.t_s == pytest.approx(1356.117, abs=1e-3)
    # Motive's y-up to REP-103: (x, y, z) -> (x, -z, y)
    y = _decoder(up="y")
    y.feed((FIX / "serverinfo_packet_v3.bin").read_bytes())
    q = y.feed((FIX / "mocapframe_packet_v3.bin").read_bytes())
    assert (q.x_m, q.y_m, q.z_m) == pytest.approx((0.1744466, 0.7343040, 1.4471314), abs=1e-6)
    # the other frame has rigid body 7 only: body 2 is absent there, so invalid
    p2 = d.feed((FIX / "mocapframe_packet_occluded_v3.bin").read_bytes())
    assert p2.frame == 269007 and not p2.valid and math.isnan(p2.x_m)
    d7 = _decoder(body=7)
    d7.feed((FIX / "serverinfo_packet_v3.bin").read_bytes())
    p7 = d7.feed((FIX / "mocapframe_packet_occluded_v3.bin").read_bytes())
    assert p7.valid and p7.x_m == pytest.approx(-0.15413156, abs=1e-6)


def test_frames_before_the_server_info_and_garbage_are_skipped():
    d = _decoder()
    assert d.feed((FIX / "mocapframe_packet_v3.bin").read_bytes()) is None   # no version yet
    d.feed((FIX / "serverinfo_packet_v3.bin").read_bytes())
    frame = (FIX / "mocapframe_packet_v3.bin").read_bytes()
    for bad in (frame[:40], frame[:2] + b"\xff\xff" + frame[4:], b"\x07\x00\x00", b""):
        assert d.feed(bad) is None
    assert d.bad == 4
    assert d.feed(frame).valid                       # and the next good frame decodes


def test_body_by_name_from_the_model_definitions():
    picker = M._BodyPicker(None, "RaceQuad", "z")
    d = M.NatNetDecoder(picker)
    d.feed((FIX / "serverinfo_packet_v3.bin").read_bytes())
    assert d.feed((FIX / "mocapframe_packet_v3.bin").read_bytes()) is None   # no id yet
    d.feed((FIX / "modeldef_packet_v3.bin").read_bytes())
    assert picker.body_id == 2
    assert d.feed((FIX / "mocapframe_packet_v3.bin").read_bytes()).valid


def _sample_client():
    """{frame id: (timestamp, (x, y, z, qx, qy, qz, qw))} as SampleClient printed them."""
    out = {}
    fid = ts = None
    lines = PCAP.with_name("SampleClient_output.txt").read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("FrameID :"):
            fid = int(line.split(":")[1])
        elif line.startswith("Timestamp :"):
            ts = float(line.split(":")[1])
        elif line.startswith("Rigid Body [ID=2"):
            assert "Valid=1" in line
            vals = tuple(float(v) for v in lines[i + 2].split())
            out[fid] = (ts, vals)
    return out


def test_replay_matches_what_naturalpoints_sample_client_printed():
    expected = _sample_client()
    assert len(expected) == 251
    src = M.open_source("replay://%s?body=2&speed=0&up=z" % PCAP)
    got = {}
    with pytest.raises(M.MocapLost, match="replay ended"):
        while True:
            p = src.get()
            got[p.frame] = p
    assert len(got) == 518 and src.frames == 518
    for fid, (ts, (x, y, z, qx, qy, qz, qw)) in expected.items():
        p = got[fid]
        assert p.valid
        assert p.t_s == pytest.approx(ts, abs=0.0051)
        assert (p.x_m, p.y_m, p.z_m) == pytest.approx((x, y, z), abs=0.0051)
        assert p.q == pytest.approx((qx, qy, qz, qw), abs=0.0051)


def test_replay_is_paced_by_the_capture_timestamps():
    src = M.open_source("replay://%s?body=2&speed=20" % PCAP)
    t0 = time.monotonic()
    first = src.get(1.0)
    n = 1
    while n < 100:
        p = src.get(0.5)
        if p is not None:
            n += 1
    wall = time.monotonic() - t0
    span = p.t_s - first.t_s            # Motive's clock: 99 frames at 120 Hz
    assert span == pytest.approx(99 / 120, abs=0.01)
    assert wall >= span / 20 * 0.9     # not faster than asked


@pytest.mark.parametrize("url, message", [
    ("replay:///nonexistent.pcapng?body=2", "No such file"),
    ("replay://%s?body=2" % (FIX / "LICENSE"), "not a pcap"),
    ("replay://%s" % PCAP, "which rigid body"),
    ("replay://%s?body=x" % PCAP, "integer"),
    ("replay://%s?body=2&up=x" % PCAP, "up=y"),
    ("replay://%s?body=2&speed=-1" % PCAP, "outside"),
    ("replay://%s?body=2&color=red" % PCAP, "no option color"),
    ("natnet://?body=1", "no server address"),
    ("natnet://127.0.0.1:x?body=1", "not a number"),
    ("optitrack://1.2.3.4", "unknown mocap source"),
    ("mock://?rigid_bodies=a(0,0,0,1,0,0,0)", "by name"),
    ("", "give a mocap source"),
])
def test_bad_source_urls_are_refused_in_one_line(url, message):
    with pytest.raises(M.MocapError, match=message) as e:
        M.open_source(url)
    assert "\n" not in str(e.value)


def test_mocap_echo_cli_json_lines_and_errors(tmp_path):
    r = CliRunner().invoke(cli, ["mocap", "echo", "--mocap",
                                 "replay://%s?body=2&speed=0" % PCAP, "--count", "5", "--json"])
    assert r.exit_code == 0, r.output
    rows = [json.loads(line) for line in r.output.splitlines()]
    assert len(rows) == 5 and all(tuple(row) == M.JSON_KEYS for row in rows)
    assert [row["frame"] for row in rows] == list(range(162734, 162739))
    assert rows[0]["z_m"] == pytest.approx(1.4471314, abs=1e-6)      # y-up mapped by default
    # a body id that is not in the stream: one line naming the bodies that are, exit 1
    r = CliRunner().invoke(cli, ["mocap", "echo", "--mocap", "replay://%s?body=9&speed=0" % PCAP,
                                 "--count", "5"])
    assert r.exit_code == 1 and "Traceback" not in r.output and "INVALID" not in r.output
    assert r.output == "Error: body=9 is not in the stream; its rigid bodies: 2 (RaceQuad)\n"
    r = CliRunner().invoke(cli, ["mocap", "echo", "--mocap", "bogus://x"])
    assert r.exit_code == 1 and r.output.startswith("Error: unknown mocap source")


# ---- a fake Motive server on 127.0.0.1 -------------------------------------------------

def _captured():
    """The capture's server-info packet and its frames of data, in order."""
    pk = M.natnet_packets(str(PCAP))
    info = next(p for _, p in pk if p[:2] == b"\x01\x00")
    frames_ = [(t, p) for t, p in pk if p[:2] == b"\x07\x00"]
    return info, frames_


class FakeMotive:
    """Answers NAT_CONNECT with the captured server info and streams the captured
    frames at their own pace (times `speed`), unicast to the client or multicast."""

    def __init__(self, multicast=None, data_port=None, speed=4.0):
        self.info, self.frames = _captured()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.port = self.sock.getsockname()[1]
        self.multicast, self.data_port, self.speed = multicast, data_port, speed
        if multicast:
            self.sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF,
                                 socket.inet_aton("127.0.0.1"))
        self.client = None
        self.streaming = True
        self.sent = 0
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        i = 0
        t0 = None
        while not self.stop:
            try:
                data, addr = self.sock.recvfrom(1024)
                if data[:2] == b"\x00\x00":          # NAT_CONNECT
                    self.client = addr
                    self.sock.sendto(self.info, addr)
            except (socket.timeout, BlockingIOError):
                pass
            if self.client is None or not self.streaming:
                continue
            now = time.monotonic()
            if t0 is None:
                t0 = (now, self.frames[0][0])
            while i < len(self.frames) and \
                    t0[0] + (self.frames[i][0] - t0[1]) / self.speed <= now:
                dest = (self.multicast, self.data_port) if self.multicast else self.client
                self.sock.sendto(self.frames[i][1], dest)
                self.sent += 1
                i += 1

    def close(self):
        self.stop = True
        self.thread.join()
        self.sock.close()


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.mark.parametrize("mode", ["unicast", "multicast"])
def test_natnet_source_against_a_fake_motive_server(mode):
    data_port = _free_udp_port()
    server = FakeMotive(multicast="239.255.42.99" if mode == "multicast" else None,
                        data_port=data_port)
    url = "natnet://127.0.0.1:%d?body=2&up=z&timeout=0.3" % server.port
    if mode == "multicast":
        url += "&multicast=239.255.42.99&data=%d" % data_port
    try:
        src = M.open_source(url)
        assert "Motive 2.1" in src.describe() and "NatNet 3.0" in src.describe()
        expected = _sample_client()
        got = []
        while len(got) < 60:
            p = src.get(0.5)
            if p is not None:
                got.append(p)
        frames_ = [p.frame for p in got]
        assert frames_ == sorted(frames_) and frames_[0] >= 162734
        for p in got:
            if p.frame in expected:
                assert (p.x_m, p.y_m, p.z_m) == pytest.approx(expected[p.frame][1][:3],
                                                              abs=0.0051)
        # the server stops streaming: loss is reported within the timeout, and get()
        # never blocks longer than it was asked to
        server.streaming = False
        t0 = time.monotonic()
        longest = 0.0
        with pytest.raises(M.MocapLost, match="no valid pose"):
            while True:
                t = time.monotonic()
                src.get(0.05)
                longest = max(longest, time.monotonic() - t)
        lost_after = time.monotonic() - t0
        # (the upper bounds are 10x what a quiet machine takes: they catch a hang, and a
        # loaded machine's scheduling does not fail them)
        assert 0.2 < lost_after < 20.0 and longest < 5.0
    finally:
        src.close()
        server.close()


def test_natnet_source_with_no_server_says_so():
    port = _free_udp_port()
    t0 = time.monotonic()
    with pytest.raises(M.MocapLost, match="no NatNet server answered"):
        M.NatNetSource("natnet://127.0.0.1:%d?body=1" % port, connect_timeout_s=0.3)
    assert time.monotonic() - t0 < 30.0          # gives up, not a hang (10x, see above)


# ---- the twin's NatNet server -----------------------------------------------------------

@pytest.mark.parametrize("version", [(3, 0), (3, 1), (4, 0), (4, 1), (4, 2)])
def test_twin_natnet_packets_decode(version):
    picker = M._BodyPicker(None, "sorx", "y")
    d = M.NatNetDecoder(picker)
    d.feed(NS.server_info_packet(1511, version, multicast="239.255.42.99"))
    assert d.version == version
    d.feed(NS.model_def_packet([(1, "sorx")], version))
    assert picker.body_id == 1
    world = (0.3, -1.2, 0.132)
    q = frames.quat_from_rpy(0.02, 0.0, 1.1)
    pos, qy = frames.from_world(world, q, "y")
    p = d.feed(NS.frame_packet(7, 12.345, [(1, pos, qy, True)], version))
    assert p.valid and p.frame == 7 and p.t_s == pytest.approx(12.345)
    assert (p.x_m, p.y_m, p.z_m) == pytest.approx(world, abs=1e-6)
    assert (p.roll_rad, p.yaw_rad) == pytest.approx((0.02, 1.1), abs=1e-5)
    p = d.feed(NS.frame_packet(8, 12.355, [(1, pos, qy, False)], version))
    assert not p.valid


def test_twin_natnet_server_streams_to_a_natnet_client():
    server = NS.NatNetServer("127.0.0.1", 0)
    stop = threading.Event()

    def pump():
        k = 0
        while not stop.is_set():
            server.poll()
            pos, q = frames.from_world((0.001 * k, 0.0, 0.12), (0, 0, 0, 1), "y")
            server.send_pose(0.01 * k, pos, q)
            k += 1
            time.sleep(0.002)
    th = threading.Thread(target=pump, daemon=True)
    th.start()
    try:
        src = M.open_source("natnet://127.0.0.1:%d?name=sorx&timeout=30" % server.command_port)
        got = []
        while len(got) < 20:
            p = src.get(0.5)
            if p is not None:
                got.append(p)
        assert all(p.valid and p.body == 1 for p in got)
        assert all(b.t_s > a.t_s and b.x_m > a.x_m for a, b in zip(got, got[1:]))
        assert got[0].z_m == pytest.approx(0.12, abs=1e-6)
        src.close()
    finally:
        stop.set()
        th.join()
        server.close()


# ---- motioncapture (Vicon, Qualisys, VRPN): its mock backend -----------------------------

def test_motioncapture_source_in_a_thread_with_its_own_staleness():
    pytest.importorskip("motioncapture")
    # a loaded machine may starve the backend's thread for longer than 0.3 s: the first
    # part asks only for a pose, so its timeout is long (the wall clock is not the test)
    src = M.open_source("mock://?body=robot&rate=100&timeout=30&"
                        "rigid_bodies=robot(1.0,2.0,0.13,1,0,0,0)")
    p = None
    while p is None:
        p = src.get(0.5)
    assert p.valid and (p.x_m, p.y_m, p.z_m) == pytest.approx((1.0, 2.0, 0.13), abs=1e-6)
    assert p.yaw_rad == pytest.approx(0.0)
    src.close()
    # a body the system does not track: invalid poses, then loss within the timeout
    src = M.open_source("mock://?body=other&rate=100&timeout=0.3&"
                        "rigid_bodies=robot(1.0,2.0,0.13,1,0,0,0)")
    t0 = time.monotonic()
    with pytest.raises(M.MocapLost):
        while True:
            p = src.get(0.05)
            assert p is None or not p.valid
    assert time.monotonic() - t0 < 20.0          # not a hang (10x, see above)
    src.close()


# ---- axes -----------------------------------------------------------------------------------

def _rotate(q, v):
    x, y, z, w = q
    # v' = q v q*, expanded
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz,
            v[2] + w * tz + x * ty - y * tx)


angles = st.floats(-3.1, 3.1)


@given(angles, st.floats(-1.5, 1.5), angles, st.tuples(*[st.floats(-5, 5)] * 3))
def test_y_up_mapping_is_a_rotation_that_commutes_with_the_pose(roll, pitch, yaw, v):
    q = frames.quat_from_rpy(roll, pitch, yaw)
    assert frames.euler_zyx(q) == pytest.approx((roll, pitch, yaw), abs=1e-6)
    # a pose seen in Motive's axes, mapped to the world: rotating a body vector and
    # then mapping it equals mapping the vector and rotating it by the mapped quaternion
    pm, qm = frames.from_world((0.0, 0.0, 0.0), q, "y")
    vm, _ = frames.from_world(v, (0, 0, 0, 1), "y")
    lhs, _ = frames.to_world(_rotate(qm, vm), (0, 0, 0, 1), "y")
    assert lhs == pytest.approx(_rotate(q, v), abs=1e-6)
    back = frames.to_world(*frames.from_world(v, q, "y"), "y")
    assert back[0] == pytest.approx(v) and back[1] == pytest.approx(q)


def test_motives_up_axis_is_the_worlds_z():
    assert frames.to_world((0.0, 1.0, 0.0), (0, 0, 0, 1), "y")[0] == (0.0, 0.0, 1.0)
    assert frames.to_world((0.0, 0.0, 1.0), (0, 0, 0, 1), "y")[0] == (0.0, -1.0, 0.0)
    # a yaw of 90 deg in Motive is a rotation about its y (up) axis
    s = math.sqrt(0.5)
    _, q = frames.to_world((0, 0, 0), (0.0, s, 0.0, s), "y")
    assert frames.euler_zyx(q)[2] == pytest.approx(math.pi / 2)


@given(st.floats(-3, 3), st.floats(-3, 3), angles,
       st.sampled_from(["line", "arc", "varheight"]))
def test_a_placed_path_starts_at_the_pose_and_keeps_its_shape(x, y, yaw, name):
    from sorx import scenarios
    p0 = scenarios.SCENARIOS[name]()
    p1 = paths.placed(p0, x, y, yaw)
    sx, sy, h, _ = p1.at(0.0)
    assert (sx, sy) == pytest.approx((x, y), abs=1e-9)
    assert math.cos(h - yaw) == pytest.approx(1.0)
    assert p1.length == pytest.approx(p0.length)
    for s1 in (0.3, 0.9, p0.length):
        a0, a1 = p0.at(0.0), p0.at(s1)
        b0, b1 = p1.at(0.0), p1.at(s1)
        assert math.hypot(a1[0] - a0[0], a1[1] - a0[1]) == \
            pytest.approx(math.hypot(b1[0] - b0[0], b1[1] - b0[1]))
        assert a1[3] == b1[3]


def test_recorder_writes_an_mcap_that_reads_back(tmp_path):
    from sorx.desktop.recorder import Recorder, read
    f = tmp_path / "r.mcap"
    with Recorder(str(f), {"port": "sim://"}) as rec:
        src = M.open_source("replay://%s?body=2&speed=0" % PCAP)
        for _ in range(3):
            rec.mocap(src.get())
        rec.command(kind="set_gait", gait="walk", height_mm=132.0, result="ack")
        rec.decision(t_s=1.0, gait="walk", reason="in_corridor", cross_track_m=float("nan"))
        rec.event("end")
    d = read(str(f))
    assert len(d["/sorx/mocap"]) == 3 and d["/sorx/mocap"][0]["frame"] == 162734
    assert d["/sorx/decision"][0]["cross_track_m"] is None          # NaN -> null
    assert d["/sorx/command"][0]["gait"] == "walk" and d["/sorx/event"] == [{"text": "end"}]
    from mcap.reader import make_reader
    with open(f, "rb") as fh:
        summary = make_reader(fh).get_summary()
    sorx = [c for c in summary.channels.values() if c.topic.startswith("/sorx/")
            and c.topic != "/sorx/log"]
    assert {summary.schemas[c.schema_id].encoding for c in sorx} == {"jsonschema"}
    assert {c.message_encoding for c in sorx} == {"json"}


# ---- NatNet 3.0 to 4.2: packets built here from the published layout ---------------------

import struct as _st

from hypothesis import settings

from sorx.desktop import natnet_wire as W


def _set(v, items):
    """A data set: count, [size in bytes from 4.1], the items."""
    data = b"".join(items)
    return _st.pack("<I", len(items)) + (_st.pack("<I", len(data)) if v >= (4, 1) else b"") \
        + data


def _published_frame(v, frame_no, t_s, bodies):
    """A frame of data with something in every data set, as NatNetClient.py reads it."""
    rb = lambda i, p, q, ok: _st.pack("<I3f4ffh", i, *p, *q, 0.0003, 1 if ok else 0)  # noqa
    p = _st.pack("<I", frame_no)
    p += _set(v, [b"all\0" + _st.pack("<I6f", 2, 1, 2, 3, 4, 5, 6)])          # marker sets
    p += _set(v, [_st.pack("<3f", 7, 8, 9)])                                  # unlabeled
    p += _set(v, [rb(*b) for b in bodies])                                    # rigid bodies
    p += _set(v, [_st.pack("<II", 40, 1) + rb(41, (1, 1, 1), (0, 0, 0, 1), True)])  # skeleton
    if v >= (4, 1):                                                           # assets
        p += _set(v, [_st.pack("<II", 50, 1) + rb(51, (2, 2, 2), (0, 0, 0, 1), True) +
                      _st.pack("<I", 1) + _st.pack("<I3ffhf", 52, 1, 1, 1, 0.01, 0, 0.0)])
    p += _set(v, [_st.pack("<I3ffhf", 60, 1, 2, 3, 0.014, 0, 0.0001)])       # labeled
    p += _set(v, [_st.pack("<III2f", 70, 1, 2, 0.5, 0.6)])                    # force plates
    p += _set(v, [_st.pack("<III1f", 80, 1, 1, 0.7)])                         # devices
    p += _st.pack("<IIdQQQ", 0, 0, t_s, 1, 2, 3)
    if v >= (4, 1):
        p += _st.pack("<II", int(t_s), 0)                                     # precision
    p += _st.pack("<hi", 0, 0)                                               # params, eod
    return _st.pack("<HH", 7, len(p)) + p


@pytest.mark.parametrize("version", W.VERSIONS)
def test_every_natnet_version_decodes_rigid_bodies_timestamp_and_validity(version):
    d = _decoder(body=3, up="z")
    d.feed(NS.server_info_packet(1511, version))
    assert d.version == version
    pkt = _published_frame(version, 99, 123.456, [(2, (9, 9, 9), (0, 0, 0, 1), True),
                                                  (3, (0.5, -0.25, 0.125), (0, 0, 0.6, 0.8),
                                                   True)])
    p = d.feed(pkt, rx_s=7.0)
    assert p.valid and p.frame == 99 and p.body == 3 and p.rx_s == 7.0
    assert p.t_s == pytest.approx(123.456)
    assert (p.x_m, p.y_m, p.z_m) == pytest.approx((0.5, -0.25, 0.125), abs=1e-6)
    assert p.q == pytest.approx((0, 0, 0.6, 0.8), abs=1e-6)
    off = _published_frame(version, 100, 123.466, [(3, (0.5, -0.25, 0.125), (0, 0, 0, 1),
                                                    False)])
    assert not d.feed(off).valid                       # Motive's tracking-valid bit
    # the same frame read as the other versions does not decode as a valid pose of
    # body 3 at that place: the layouts differ where they are said to
    for other in W.VERSIONS:
        if (other >= (4, 1)) != (version >= (4, 1)):
            e = _decoder(body=3, up="z")
            e.feed(NS.server_info_packet(1511, other))
            q = e.feed(pkt)
            assert q is None or not q.valid or (q.x_m, q.t_s) != pytest.approx((0.5, 123.456))


def test_the_real_capture_is_read_to_the_last_byte_of_every_frame():
    """The 3.0 layout cross-checked against Motive 2.1's own packets."""
    n = 0
    for _, payload in M.natnet_packets(str(PCAP)):
        if payload[:2] == b"\x07\x00":
            msg, r = W.split(payload)
            W.frame(r, (3, 0))
            assert r.i == r.n
            n += 1
    assert n == 518
    # and a frame built here in the 3.0 layout with the capture's values reads the same
    d = _decoder(body=2, up="z")
    d.feed((FIX / "serverinfo_packet_v3.bin").read_bytes())
    real = d.feed((FIX / "mocapframe_packet_v3.bin").read_bytes())
    built = d.feed(_published_frame((3, 0), real.frame, real.t_s, [
        (2, frames.from_world((real.x_m, real.y_m, real.z_m), real.q, "z")[0],
         frames.from_world((real.x_m, real.y_m, real.z_m), real.q, "z")[1], True)]))
    assert (built.frame, built.t_s, built.x_m, built.y_m, built.z_m) == pytest.approx(
        (real.frame, real.t_s, real.x_m, real.y_m, real.z_m), abs=1e-6)


@settings(max_examples=25, deadline=None)
@given(st.sampled_from(W.VERSIONS), st.integers(0, 400), st.binary(max_size=16))
def test_a_cut_or_corrupted_packet_is_counted_and_dropped_never_raised(version, cut, junk):
    d = _decoder(body=3, up="z")
    d.feed(NS.server_info_packet(1511, version))
    pkt = _published_frame(version, 1, 1.0, [(3, (0.1, 0.2, 0.3), (0, 0, 0, 1), True)])
    bad = pkt[:min(cut, len(pkt) - 1)] + junk
    before = d.bad
    p = d.feed(bad)
    assert p is None or isinstance(p, M.Pose)
    if p is None:
        assert d.bad == before + 1 and d.last_error and "\n" not in d.last_error
    assert d.feed(pkt).valid                               # and the next good one decodes
    d.feed(b"\x07\x00\xff\xff" + b"\xff" * 70000)          # oversized: counted
    assert d.bad >= before + 1


def test_the_receiver_keeps_running_after_bad_packets_and_counts_other_senders():
    server = NS.NatNetServer("127.0.0.1", 0, version=(4, 2))
    stop = threading.Event()

    def pump():
        k = 0
        while not stop.is_set() and k < 3000:
            server.poll()
            pos, q = frames.from_world((0.001 * k, 0.0, 0.12), (0, 0, 0, 1), "y")
            server.send_pose(0.01 * k, pos, q)
            k += 1
            time.sleep(0.002)
    th = threading.Thread(target=pump, daemon=True)
    th.start()
    src = M.open_source("natnet://127.0.0.1:%d?body=1" % server.command_port)
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    other.bind(("127.0.0.2", 0))
    try:
        assert "NatNet 4.2" in src.describe()
        while src.get(0.5) is None:
            pass
        client = next(iter(server.clients))
        good = NS.frame_packet(1, 1.0, [(1, (0, 0, 0), (0, 0, 0, 1), True)], (4, 2))
        for bad in (good[:40], b"\x07\x00\x00", good[:4] + b"\xff" * (len(good) - 4)):
            server.sock.sendto(bad, client)              # from the server's address
        other.sendto(good, client)                       # from another host
        end = time.monotonic() + 10
        while (src.bad < 3 or src.foreign < 1) and time.monotonic() < end:
            src.get(0.05)
        assert src.bad == 3 and src.foreign == 1
        got = [p for p in (src.get(0.5) for _ in range(10)) if p is not None]
        assert got and all(p.valid for p in got)         # the receiver still runs
    finally:
        other.close()
        src.close()
        stop.set()
        th.join()
        server.close()


def test_a_cut_capture_is_one_line_with_the_byte_offset(tmp_path):
    cut = tmp_path / "cut.pcapng"
    cut.write_bytes(PCAP.read_bytes()[:100000])
    r = CliRunner().invoke(cli, ["mocap", "echo", "--mocap", "replay://%s?body=2&speed=0" % cut,
                                 "--count", "5"])
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert r.output.count("\n") == 1 and r.output.startswith("Error: replay: ")
    assert "cut short or damaged at byte 99808 of 100000" in r.output


def test_a_lockstep_twins_mocap_is_lost_on_its_own_clock_not_on_a_stalled_reader(monkeypatch):
    """A lockstep twin runs only as it is read: a reader that this machine stalls for
    a second of the wall (a loaded CI runner) has lost no pose; a twin whose frames
    stop is lost after the timeout of its own time."""
    from sorx.desktop.link import Link
    link = Link("sim://?lockstep=1&seed=0")
    try:
        src = M.open_source("sim", port=link.port)
        assert src.get(0.05) is not None
        wall = time.monotonic() + 1.0
        monkeypatch.setattr(M.time, "monotonic", lambda: wall)
        assert src.get(0.05) is not None      # a second of the wall later: a pose
        frames = link.port.mocap_frames
        t0 = link.port.twin.t_s
        with pytest.raises(M.MocapLost, match="no pose from the twin"):
            for _ in range(200):
                frames.clear()
                src.get(0)
                link.port.in_waiting
        assert 0.4 < link.port.twin.t_s - t0 < 0.7
    finally:
        link.close()
