"""The wire format: round trips of every message, agreement with independent COBS
and CRC implementations, and a decoder that survives anything."""
import binascii

import pytest
from cobs import cobs
from hypothesis import HealthCheck, given, settings, strategies as st
from strength import examples

from sorx import messages as M
from sorx import protocol as P

FUZZ = settings(max_examples=examples(10000), deadline=None, suppress_health_check=list(HealthCheck))

u8 = st.integers(0, 255)
seq = st.integers(0, 0xFFFF)
messages = st.one_of(
    st.builds(lambda s: (P.HELLO, s, {}), seq),
    st.builds(lambda s: (P.HEARTBEAT, s, {}), seq),
    st.builds(lambda s: (P.STOP, s, {}), seq),
    st.builds(lambda s, g, h, r, k: (P.SET_GAIT, s, {"gait": g, "height_mm": h / 10.0,
                                                      "roll_rad": r / 1000.0, "stroke_pct": k}),
              seq, u8, st.integers(0, 0xFFFF), st.integers(-32768, 32767), st.integers(1, 100)),
    st.builds(lambda s, c, m, d: (P.SET_CHANNEL, s, {"channel": c, "mode": m, "desired_pa": d}),
              seq, u8, u8, st.integers(-0x800000, 0x7FFFFF)),
    st.builds(lambda s, c: (P.CLEAR_FAULT, s, {"channel": c}), seq, u8),
    st.builds(lambda s, q, t: (P.ACK, s, {"acked_seq": q, "acked_type": t}), seq, seq, u8),
    st.builds(lambda s, q, t, r: (P.NACK, s, {"acked_seq": q, "acked_type": t, "reason": r}),
              seq, seq, u8, u8),
    st.builds(lambda s, raw: (P.TELEMETRY, s, {"raw": raw}), seq,
              st.binary(min_size=P.TELEMETRY_LEN, max_size=P.TELEMETRY_LEN)),
)


def test_crc_is_ccitt_false_with_the_published_check_value():
    assert P.crc16(b"123456789", 9) == 0x29B1 == binascii.crc_hqx(b"123456789", 0xFFFF)


@given(st.binary(max_size=200))
def test_crc_agrees_with_binascii(data):
    assert P.crc16(data, len(data)) == binascii.crc_hqx(data, 0xFFFF)


@given(st.binary(max_size=P.MAX_BODY))
def test_cobs_agrees_with_the_cobs_package(data):
    out = bytearray(P.MAX_WIRE + 2)
    n = P.cobs_encode(data, len(data), out)
    assert bytes(out[:n]) == cobs.encode(data) + b"\x00"
    assert 0 not in out[:n - 1]


@given(messages)
def test_every_message_round_trips(m):
    t, s, fields = m
    wire = M.encode(t, s, **fields)
    assert wire[0] == 0 and wire[-1] == 0 and 0 not in wire[1:-1]
    body = cobs.decode(wire[1:-1])                      # the independent decoder
    assert body[0] == P.VERSION and body[3] == t
    assert binascii.crc_hqx(body[:-2], 0xFFFF) == body[-2] | body[-1] << 8
    frames, d = M.decode_all(wire)
    assert len(frames) == 1 and d.dropped() == 0
    f = frames[0]
    assert f["seq"] == s and f["type"] == P.TYPE_NAMES[t]
    if t == P.SET_CHANNEL:
        assert (f["channel"], f["mode"], f["desired_pa"]) == (fields["channel"], fields["mode"],
                                                              fields["desired_pa"])
    if t == P.SET_GAIT:
        assert f["gait"] == fields["gait"]
        assert f["height_mm"] == pytest.approx(fields["height_mm"])
        assert f["roll_rad"] == pytest.approx(fields["roll_rad"])
        assert f["stroke_pct"] == fields["stroke_pct"]


def _sent_bodies(wires):
    return {cobs.decode(w[1:-1]) for w in wires}


@FUZZ
@given(st.binary(max_size=300))
def test_arbitrary_bytes_never_raise_nor_invent_frames(data):
    """Nothing was sent, so nothing may come out (a random body passes the version,
    type, length and CRC checks with odds far below 1e-9), and nothing may raise."""
    d = P.Decoder()
    for b in data:
        assert d.feed(b) in (P.NONE, P.ERROR)
    assert d.frames == 0


@FUZZ
@given(st.lists(messages, min_size=1, max_size=4), st.data())
def test_mutated_frames_are_dropped_and_good_ones_after_garbage_decode(msgs, data):
    wires = [M.encode(t, s, **f) for t, s, f in msgs]
    stream = bytearray(b"".join(wires))
    # flip, insert or delete a few bytes anywhere
    for _ in range(data.draw(st.integers(0, 3))):
        i = data.draw(st.integers(0, len(stream) - 1))
        op = data.draw(st.sampled_from(["flip", "insert", "delete"]))
        if op == "flip":
            stream[i] ^= data.draw(st.integers(1, 255))
        elif op == "insert":
            stream.insert(i, data.draw(u8))
        elif len(stream) > 1:
            del stream[i]
    good = M.encode(P.HEARTBEAT, 4242)
    frames, d = M.decode_all(bytes(stream) + b"\x00" + good)
    sent = _sent_bodies(wires + [good])
    for f in frames:
        t, s, fields = _unparse(f)
        body = M.encode(t, s, **fields)
        assert cobs.decode(body[1:-1]) in sent, "decoded a frame that was never sent"
    assert frames and frames[-1]["seq"] == 4242 and frames[-1]["type"] == "heartbeat"


def _unparse(f):
    t = {v: k for k, v in P.TYPE_NAMES.items()}[f["type"]]
    fields = {}
    if t == P.SET_CHANNEL:
        fields = {"channel": f["channel"], "mode": f["mode"], "desired_pa": f["desired_pa"]}
    elif t == P.SET_GAIT:
        fields = {"gait": f["gait"], "height_mm": f["height_mm"], "roll_rad": f["roll_rad"],
                  "stroke_pct": f["stroke_pct"]}
    elif t == P.CLEAR_FAULT:
        fields = {"channel": f["channel"]}
    elif t in (P.ACK, P.NACK):
        fields = {"acked_seq": f["acked_seq"], "acked_type": f["acked_type"]}
        if t == P.NACK:
            fields["reason"] = f["reason"]
    elif t == P.TELEMETRY:
        fields = {"raw": f["_raw"]}
    return t, f["seq"], fields


def test_each_kind_of_bad_frame_is_counted():
    good = bytearray(M.encode(P.HEARTBEAT, 1))
    bad_crc = bytearray(good)
    bad_crc[2] ^= 0x10
    long = b"\x05" * (P.MAX_WIRE + 10) + b"\x00"
    body = bytes([P.VERSION + 1, 1, 0, P.HEARTBEAT, 0, 0])     # another version
    out = bytearray(20)
    crc = P.crc16(body, 6)
    raw = body + bytes([crc & 0xFF, crc >> 8])
    n = P.cobs_encode(raw, len(raw), out)
    wrong_version = bytes(out[:n])
    unknown = bytearray(8)
    unknown[:6] = bytes([P.VERSION, 1, 0, 0x7E, 0, 0])
    c = P.crc16(unknown, 6)
    unknown[6], unknown[7] = c & 0xFF, c >> 8
    n = P.cobs_encode(unknown, 8, out)
    unknown_t = bytes(out[:n])
    _, d = M.decode_all(bytes(bad_crc) + long + wrong_version + unknown_t + b"\x02\x01\x00" +
                        bytes(good))
    assert (d.bad_crc, d.too_long, d.bad_version, d.unknown, d.too_short) == (1, 1, 1, 1, 1)
    assert d.frames == 1


def test_encoding_refuses_values_that_do_not_fit():
    with pytest.raises(ValueError, match="desired_pa"):
        M.encode(P.SET_CHANNEL, 0, channel=1, mode=1, desired_pa=1 << 24)
    with pytest.raises(ValueError, match="height_mm"):
        M.encode(P.SET_GAIT, 0, gait=1, height_mm=-5)


@pytest.mark.parametrize("msg_type, fields, name", [
    (P.SET_CHANNEL, dict(channel=256, mode=1, desired_pa=0), "channel"),
    (P.SET_CHANNEL, dict(channel=1.0, mode=1, desired_pa=0), "channel"),
    (P.SET_CHANNEL, dict(channel=True, mode=1, desired_pa=0), "channel"),
    (P.SET_CHANNEL, dict(channel="3", mode=1, desired_pa=0), "channel"),
    (P.SET_CHANNEL, dict(channel=3, mode=-1, desired_pa=0), "mode"),
    (P.SET_CHANNEL, dict(channel=3, mode=1, desired_pa=2.5), "desired_pa"),
    (P.SET_CHANNEL, dict(channel=3, mode=1), "desired_pa"),
    (P.SET_GAIT, dict(gait=1, height_mm=float("nan")), "height_mm"),
    (P.SET_GAIT, dict(gait=1, height_mm="132"), "height_mm"),
    (P.SET_GAIT, dict(gait=1, height_mm=132, roll_rad=40.0), "roll_rad"),
    (P.SET_GAIT, dict(gait=300), "gait"),
    (P.SET_GAIT, dict(gait=2, stroke_pct=0), "stroke_pct"),
    (P.CLEAR_FAULT, dict(channel=-1), "channel"),
    (P.ACK, dict(acked_seq=70000, acked_type=3), "acked_seq"),
    (P.NACK, dict(acked_seq=1, acked_type=3, reason=999), "reason"),
    (P.VERSION_INFO, dict(n_channels=8, tick_hz=70000, telemetry_hz=10,
                          link_timeout_ms=500), "tick_hz"),
    (P.TELEMETRY, dict(raw=b"\x00" * 3), "raw"),
])
def test_every_field_refuses_what_it_cannot_carry_by_name(msg_type, fields, name):
    with pytest.raises(ValueError, match=name):
        M.encode(msg_type, 1, **fields)


def test_the_sequence_number_never_wraps_silently():
    with pytest.raises(ValueError, match="seq"):
        M.encode(P.HEARTBEAT, 0x10000)
    with pytest.raises(ValueError, match="seq"):
        M.encode(P.HEARTBEAT, -1)


def test_the_documented_example_and_layout_are_what_the_code_does():
    from pathlib import Path
    doc = (Path(__file__).resolve().parent.parent / "docs" / "protocol.md").read_text()
    wire = [l for l in doc.splitlines() if l.startswith("wire  00")][0].split()[1:]
    assert M.encode(P.SET_CHANNEL, 5, 7, channel=3, mode=1, desired_pa=-12345).hex(" ").split() \
        == wire
    assert "(version %d)" % P.VERSION in doc
    assert "TELEMETRY payload (%d bytes)" % P.TELEMETRY_LEN in doc
    for name, off in (("loop_fault", M.T_LOOP_FAULT), ("loop_errors", M.T_LOOP_ERRORS),
                      ("echoes", M.T_ECHOES), ("cycles", M.T_CYCLES),
                      ("heap_free", M.T_HEAP_FREE), ("session", M.T_SESSION),
                      ("tx_dropped", M.T_TX_DROPPED), ("cmd_dropped", M.T_CMD_DROPPED),
                      ("foreign", M.T_FOREIGN), ("rx_max", M.T_RX_MAX)):
        assert "| %d | %s |" % (off, name) in doc
