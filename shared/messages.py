"""Building and reading the protocol's messages: the fields of docs/protocol.md.

The `fill_*` functions write a payload into an Encoder without allocating (the board
uses them); `encode` and `parse` are the desktop's dict-based convenience over the
same layout (they allocate).
"""
from . import protocol as P
from ._compat import const
from .protocol import (N_CH, TELEMETRY_LEN, get_i16, get_i24, get_u16, get_u30, put_i16,
                       put_i24, put_u16)

# telemetry layout (byte offsets in the payload; const: the board's compiler inlines them
# in the slices' field writes, where a global's lookup a field costs)
T_TICKS = const(0)
T_STATE = const(4)
T_GAIT = const(5)
T_FLAGS = const(6)
T_SEGMENT = const(7)
T_PRESSURE = const(8)           # 8 x i24
T_VALVES = const(32)
T_PUMPS = const(34)
T_MODES = const(35)
T_FAULTS = const(37)
T_TICK_US = const(39)
T_TICK_MAX_US = const(41)
T_OVERRUNS = const(43)
T_RX_FRAMES = const(45)
T_DROPPED = const(47)
T_BAD_CRC = const(49)
T_NACKS = const(51)
T_LINK_LOSSES = const(53)
T_CYCLES = const(55)
T_LOOP_FAULT = const(57)        # where the loop raised (firmware.LOOP_FAULT_NAMES), 0: none
T_LOOP_ERRORS = const(58)
T_ECHOES = const(60)
T_HEAP_FREE = const(62)         # the board's free heap, 16-byte blocks (0xFFFF: not known)
T_DESIRED = const(64)           # 8 x i24: each channel's setpoint, Pa
T_HEIGHT = const(88)            # u16: the gait's body height, 0.1 mm (0: no gait)
T_ROLL = const(90)              # i16: the gait's roll, mrad
T_SESSION = const(92)           # u16: the session that owns the board (0: none)
T_TX_DROPPED = const(94)        # u16: frames the board did not send (the host was not taking them)
T_CMD_DROPPED = const(96)       # u16: commands dropped unrun (queue full, a STOP/VENT after them)
T_FOREIGN = const(98)           # u16: host frames of another session (refused, or ignored)
T_RX_MAX = const(100)           # u16: most host bytes read in one tick
NO_READING = const(-0x800000)   # a pressure field's value when the sensor gave no valid reading
FLAG_LINK_LOST = const(1)
FLAG_FAULT = const(2)
FLAG_LOOP_FAULT = const(4)
FLAG_STOPPING = const(8)
FLAG_MEASURE = const(16)          # the session runs in measure mode (sorx.core.Core.measure)


def fill_telemetry(enc, core, fw):
    """The whole telemetry payload into enc.body; returns its length."""
    fill_telemetry_counters(enc, fw)
    return fill_telemetry_state(enc, core, fw)


def fill_telemetry_state(enc, core, fw):
    """The robot's state at this tick: tick count, state, flags, pressures, actuators,
    modes, faults, setpoints, gait; returns the payload's length. With
    fill_telemetry_counters (which the board runs a tick earlier, so that no one tick
    pays for the whole frame) it fills every field."""
    b = enc.body
    o = enc.payload_at
    v = core.tick_count & 0x3FFFFFFF
    b[o] = v & 0xFF
    b[o + 1] = (v >> 8) & 0xFF
    b[o + 2] = (v >> 16) & 0xFF
    b[o + 3] = v >> 24
    b[o + T_STATE] = core.state
    g = core.gaits
    b[o + T_GAIT] = g.gait
    fault = core.safety.fault
    ctrl = core.ctrl
    m = enc.bits2(ctrl.mode, N_CH)
    f = enc.bits2(fault, N_CH)
    any_fault = enc.bits(fault, N_CH)
    # (INVALID_PA and anything else beyond 24 bits: NO_READING)
    enc.put_i24s(b, o + T_PRESSURE, core.pressure_pa, N_CH, NO_READING)
    enc.put_i24s(b, o + T_DESIRED, ctrl.desired_pa, N_CH, NO_READING)
    b[o + T_FLAGS] = ((FLAG_LINK_LOST if core.timed_out else 0)
                      | (FLAG_FAULT if any_fault else 0)
                      | (FLAG_LOOP_FAULT if fw.loop_fault else 0)
                      | (FLAG_STOPPING if fw.stopped else 0)
                      | (FLAG_MEASURE if core.safety.measuring else 0))
    seg = g.segment
    b[o + T_SEGMENT] = seg if seg >= 0 else 0xFF
    valves = ctrl.valves
    bits = enc.bits(valves, len(valves))
    b[o + T_VALVES] = bits & 0xFF
    b[o + T_VALVES + 1] = (bits >> 8) & 0xFF
    pumps = ctrl.pumps
    b[o + T_PUMPS] = enc.bits(pumps, len(pumps)) & 0xFF
    v = m
    b[o + T_MODES] = v & 0xFF
    b[o + T_MODES + 1] = (v >> 8) & 0xFF
    v = f
    b[o + T_FAULTS] = v & 0xFF
    b[o + T_FAULTS + 1] = (v >> 8) & 0xFF
    v = g.cycles
    b[o + T_CYCLES] = v & 0xFF
    b[o + T_CYCLES + 1] = (v >> 8) & 0xFF
    b[o + T_LOOP_FAULT] = fw.loop_fault
    h = g.height_dmm
    v = h if 0 <= h <= 0xFFFF else 0
    b[o + T_HEIGHT] = v & 0xFF
    b[o + T_HEIGHT + 1] = (v >> 8) & 0xFF
    r = g.roll_mrad
    v = r if -0x8000 <= r <= 0x7FFF else 0
    b[o + T_ROLL] = v & 0xFF
    b[o + T_ROLL + 1] = (v >> 8) & 0xFF
    v = fw.session
    b[o + T_SESSION] = v & 0xFF
    b[o + T_SESSION + 1] = (v >> 8) & 0xFF
    return TELEMETRY_LEN


def fill_telemetry_counters(enc, fw):
    """The loop's and the link's counters (tick times, overruns, frames, drops,
    nacks, errors, free heap) into enc.body, each u16 written in place (a call
    per field costs more than the field, on the tick)."""
    b = enc.body
    o = enc.payload_at
    v = min(fw.tick_us, 0xFFFF)
    b[o + T_TICK_US] = v & 0xFF
    b[o + T_TICK_US + 1] = (v >> 8) & 0xFF
    v = min(fw.tick_max_period_us, 0xFFFF)
    b[o + T_TICK_MAX_US] = v & 0xFF
    b[o + T_TICK_MAX_US + 1] = (v >> 8) & 0xFF
    v = fw.overruns
    b[o + T_OVERRUNS] = v & 0xFF
    b[o + T_OVERRUNS + 1] = (v >> 8) & 0xFF
    dec = fw.decoder
    v = dec.frames
    b[o + T_RX_FRAMES] = v & 0xFF
    b[o + T_RX_FRAMES + 1] = (v >> 8) & 0xFF
    v = dec.dropped()
    b[o + T_DROPPED] = v & 0xFF
    b[o + T_DROPPED + 1] = (v >> 8) & 0xFF
    v = dec.bad_crc
    b[o + T_BAD_CRC] = v & 0xFF
    b[o + T_BAD_CRC + 1] = (v >> 8) & 0xFF
    v = fw.nacks
    b[o + T_NACKS] = v & 0xFF
    b[o + T_NACKS + 1] = (v >> 8) & 0xFF
    v = fw.link_losses
    b[o + T_LINK_LOSSES] = v & 0xFF
    b[o + T_LINK_LOSSES + 1] = (v >> 8) & 0xFF
    v = fw.loop_errors
    b[o + T_LOOP_ERRORS] = v & 0xFF
    b[o + T_LOOP_ERRORS + 1] = (v >> 8) & 0xFF
    v = fw.echoes
    b[o + T_ECHOES] = v & 0xFF
    b[o + T_ECHOES + 1] = (v >> 8) & 0xFF
    free = fw.heap_free_blocks()
    v = free if 0 <= free < 0xFFFF else 0xFFFF
    b[o + T_HEAP_FREE] = v & 0xFF
    b[o + T_HEAP_FREE + 1] = (v >> 8) & 0xFF
    v = fw.tx_dropped
    b[o + T_TX_DROPPED] = v & 0xFF
    b[o + T_TX_DROPPED + 1] = (v >> 8) & 0xFF
    v = fw.cmd_dropped
    b[o + T_CMD_DROPPED] = v & 0xFF
    b[o + T_CMD_DROPPED + 1] = (v >> 8) & 0xFF
    v = fw.foreign
    b[o + T_FOREIGN] = v & 0xFF
    b[o + T_FOREIGN + 1] = (v >> 8) & 0xFF
    v = min(fw.rx_max, 0xFFFF)
    b[o + T_RX_MAX] = v & 0xFF
    b[o + T_RX_MAX + 1] = (v >> 8) & 0xFF


def fill_ack(enc, seq, msg_type):
    b = enc.body
    o = enc.payload_at
    b[o] = seq & 0xFF
    b[o + 1] = (seq >> 8) & 0xFF
    b[o + 2] = msg_type
    return 3


def fill_nack(enc, seq, msg_type, reason):
    b = enc.body
    o = enc.payload_at
    b[o] = seq & 0xFF
    b[o + 1] = (seq >> 8) & 0xFF
    b[o + 2] = msg_type
    b[o + 3] = reason
    return 4


def fill_version(enc, n_channels, tick_hz, telemetry_hz, link_timeout_ms, session=0,
                 wdt_ms=0):
    b, o = enc.body, enc.payload_at
    b[o] = P.VERSION
    b[o + 1] = n_channels
    put_u16(b, o + 2, tick_hz)
    put_u16(b, o + 4, telemetry_hz)
    put_u16(b, o + 6, link_timeout_ms)
    put_u16(b, o + 8, session)
    put_u16(b, o + 10, wdt_ms)
    return 12


# ---- the desktop's side: dicts in, bytes out, and back ---------------------------

def encode(msg_type, seq=0, session=0, **f):
    """The wire bytes of one message; fields as in docs/protocol.md. A value that is
    not of its field's kind or does not fit it raises ValueError naming the field:
    nothing is truncated, wrapped or rounded into an integer field."""
    enc = P.Encoder()
    b, o = enc.body, enc.payload_at
    seq = _int(seq, 0, 0xFFFF, "seq")
    session = _int(session, 0, 0xFFFF, "session")
    if msg_type == P.HELLO:
        b[o] = (P.HELLO_TAKE if _bool(f.get("take", False), "take") else 0) | (
            P.HELLO_MEASURE if _bool(f.get("measure", False), "measure") else 0)
    elif msg_type == P.SET_GAIT:
        b[o] = _int(f.get("gait"), 0, 255, "gait")
        put_u16(b, o + 1, _scaled(f.get("height_mm", 0), 10, 0, 0xFFFF, "height_mm"))
        put_i16(b, o + 3, _scaled(f.get("roll_rad", 0.0), 1000, -32768, 32767, "roll_rad"))
        b[o + 5] = _int(f.get("stroke_pct", 100), 1, 100, "stroke_pct")
    elif msg_type == P.SET_CHANNEL:
        b[o] = _int(f.get("channel"), 0, 255, "channel")
        b[o + 1] = _int(f.get("mode"), 0, 255, "mode")
        put_i24(b, o + 2, _int(f.get("desired_pa"), -0x800000, 0x7FFFFF, "desired_pa"))
    elif msg_type == P.CLEAR_FAULT:
        b[o] = _int(f.get("channel"), 0, 255, "channel")
    elif msg_type in (P.ACK, P.NACK):
        q = _int(f.get("acked_seq"), 0, 0xFFFF, "acked_seq")
        t = _int(f.get("acked_type"), 0, 255, "acked_type")
        if msg_type == P.ACK:
            fill_ack(enc, q, t)
        else:
            fill_nack(enc, q, t, _int(f.get("reason"), 0, 255, "reason"))
    elif msg_type == P.VERSION_INFO:
        fill_version(enc, _int(f.get("n_channels"), 0, 255, "n_channels"),
                     _int(f.get("tick_hz"), 0, 0xFFFF, "tick_hz"),
                     _int(f.get("telemetry_hz"), 0, 0xFFFF, "telemetry_hz"),
                     _int(f.get("link_timeout_ms"), 0, 0xFFFF, "link_timeout_ms"),
                     session,
                     _int(f.get("wdt_ms", 0), 0, 0xFFFF, "wdt_ms"))
    elif msg_type == P.TELEMETRY:
        raw = f.get("raw")
        if not isinstance(raw, (bytes, bytearray)) or len(raw) != P.TELEMETRY_LEN:
            raise ValueError("raw must be %d bytes of telemetry" % P.TELEMETRY_LEN)
        b[o:o + P.TELEMETRY_LEN] = bytes(raw)
    elif msg_type not in (P.HEARTBEAT, P.STOP):
        raise ValueError("unknown message type %r" % (msg_type,))
    n = enc.finish(msg_type, seq, P.PAYLOAD_LEN[msg_type], session)
    return bytes(enc.wire[:n])


def _bool(v, name):
    if not isinstance(v, bool):
        raise ValueError("%s must be true or false, got %r" % (name, v))
    return v


def _int(v, lo, hi, name):
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError("%s must be an integer, got %r" % (name, v))
    if not lo <= v <= hi:
        raise ValueError("%s %r does not fit the protocol's [%d, %d]" % (name, v, lo, hi))
    return v


def _scaled(v, scale, lo, hi, name):
    """A number sent as round(v * scale) in [lo, hi]."""
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v:
        raise ValueError("%s must be a number, got %r" % (name, v))
    if not lo / scale <= v <= hi / scale:
        raise ValueError("%s %r does not fit the protocol's [%g, %g]"
                         % (name, v, lo / scale, hi / scale))
    return int(round(v * scale))


def parse(msg_type, seq, payload, session=0):
    """A decoded frame as a dict."""
    p = payload
    out = {"type": P.TYPE_NAMES.get(msg_type, msg_type), "seq": seq, "session": session}
    if msg_type == P.HELLO:
        out.update(take=bool(p[0] & P.HELLO_TAKE), measure=bool(p[0] & P.HELLO_MEASURE))
    elif msg_type == P.SET_GAIT:
        out.update(gait=p[0], height_mm=get_u16(p, 1) / 10.0, roll_rad=get_i16(p, 3) / 1000.0,
                   stroke_pct=p[5])
    elif msg_type == P.SET_CHANNEL:
        out.update(channel=p[0], mode=p[1], desired_pa=get_i24(p, 2))
    elif msg_type == P.CLEAR_FAULT:
        out.update(channel=p[0])
    elif msg_type in (P.ACK, P.NACK):
        out.update(acked_seq=get_u16(p, 0), acked_type=p[2])
        if msg_type == P.NACK:
            out["reason"] = p[3]
    elif msg_type == P.VERSION_INFO:
        out.update(version=p[0], n_channels=p[1], tick_hz=get_u16(p, 2),
                   telemetry_hz=get_u16(p, 4), link_timeout_ms=get_u16(p, 6),
                   session=get_u16(p, 8), wdt_ms=get_u16(p, 10))
    elif msg_type == P.TELEMETRY:
        modes, faults = get_u16(p, T_MODES), get_u16(p, T_FAULTS)
        out.update(
            ticks=get_u30(p, T_TICKS), state=p[T_STATE], gait=p[T_GAIT],
            link_lost=bool(p[T_FLAGS] & FLAG_LINK_LOST), fault=bool(p[T_FLAGS] & FLAG_FAULT),
            segment=None if p[T_SEGMENT] == 0xFF else p[T_SEGMENT],
            pressure_pa=[get_i24(p, T_PRESSURE + 3 * i) for i in range(P.N_CH)],
            valves=[(get_u16(p, T_VALVES) >> i) & 1 for i in range(16)],
            pumps=[(p[T_PUMPS] >> i) & 1 for i in range(6)],
            modes=[(modes >> (2 * i)) & 3 for i in range(P.N_CH)],
            faults=[(faults >> (2 * i)) & 3 for i in range(P.N_CH)],
            tick_us=get_u16(p, T_TICK_US), tick_max_us=get_u16(p, T_TICK_MAX_US),
            overruns=get_u16(p, T_OVERRUNS), rx_frames=get_u16(p, T_RX_FRAMES),
            dropped=get_u16(p, T_DROPPED), bad_crc=get_u16(p, T_BAD_CRC),
            nacks=get_u16(p, T_NACKS), link_losses=get_u16(p, T_LINK_LOSSES),
            cycles=get_u16(p, T_CYCLES), loop_fault=p[T_LOOP_FAULT],
            loop_errors=get_u16(p, T_LOOP_ERRORS), echoes=get_u16(p, T_ECHOES),
            heap_free=None if get_u16(p, T_HEAP_FREE) == 0xFFFF else get_u16(p, T_HEAP_FREE) * 16,
            stopping=bool(p[T_FLAGS] & FLAG_STOPPING),
            measuring=bool(p[T_FLAGS] & FLAG_MEASURE),
            desired_pa=[get_i24(p, T_DESIRED + 3 * i) for i in range(P.N_CH)],
            height_mm=get_u16(p, T_HEIGHT) / 10.0, roll_rad=get_i16(p, T_ROLL) / 1000.0,
            session=get_u16(p, T_SESSION), tx_dropped=get_u16(p, T_TX_DROPPED),
            cmd_dropped=get_u16(p, T_CMD_DROPPED), foreign=get_u16(p, T_FOREIGN),
            rx_max=get_u16(p, T_RX_MAX),
            _raw=bytes(p[:P.TELEMETRY_LEN]))
    return out


def decode_all(data):
    """Every frame in a byte string, as dicts (the desktop's reader)."""
    d = P.Decoder()
    out = []
    for b in data:
        if d.feed(b) == P.FRAME:
            out.append(parse(d.msg_type, d.seq, bytes(d.payload[:d.n_payload]), d.session))
    return out, d
