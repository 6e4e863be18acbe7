"""The exact firmware a lab flashes -- the stock MicroPython build for the Pico booting
what `sorx deploy --stage` writes -- on an emulated RP2040 (rp2040js, Node) with the
twin as its plant: GPIO drive the twin's valves and pumps, two emulated ADS1115s
answer with the twin's chambers, USB CDC is the serial link. Skipped only where Node
is absent."""
import json
import shutil

import pytest

from sorx import gaits, messages as M, protocol as P
from sorx.pressure_control import PRESSURIZE
from sorx.safety import FAULT_SENSOR, INVALID_PA

pytestmark = [pytest.mark.pico,
              pytest.mark.skipif(shutil.which("node") is None,
                                 reason="the emulated Pico needs Node.js (not on PATH)")]

BOOT_VENT_S = 0.3


class Host:
    """A scripted host on the emulated Pico's USB CDC, in twin ticks (10 ms)."""

    def __init__(self, seed=0, calibration=None, files=None, compile_=True):
        """`files` ({path: text}) over the staged tree; `compile_`: the tree as
        `sorx deploy` stages it by default (.mpy; False: the .py sources of
        `deploy --source`, whose compile at boot a Pico's heap does not fit)."""
        from sorx.desktop.deploy import staged_tree
        from sorx.sim2d.pico.twin_board import PicoTwin
        tree, _ = staged_tree(calibration=calibration, overrides={"boot_vent_s": BOOT_VENT_S},
                              files=files, compile_=compile_)
        self.pt = PicoTwin(tree, seed=seed)
        self.dec = P.Decoder()
        self.frames = []
        self.text = bytearray()
        self.levels = []          # per tick: the board's pin levels (valves, pumps)
        self.seq = 0
        self.session = 0          # the board's id for this host's session
        self._taking = False

    def send(self, msg_type, **fields):
        self.seq += 1
        if msg_type == P.HELLO and fields.get("take"):
            self._taking = True
        self.pt.write(M.encode(msg_type, self.seq, self.session, **fields))
        return self.seq

    def run(self, n, heartbeat=True, until=None):
        for k in range(n):
            if heartbeat and k % 10 == 0:
                self.send(P.HEARTBEAT)
            self.pt.step()
            data = self.pt.read()
            self.text += data
            for b in data:
                if self.dec.feed(b) == P.FRAME:
                    f = M.parse(self.dec.msg_type, self.dec.seq,
                                bytes(self.dec.payload[:self.dec.n_payload]), self.dec.session)
                    self.frames.append(f)
                    if f["type"] == "version" and self._taking:
                        self.session, self._taking = f["session"], False
            self.levels.append(list(self.pt.board.levels))
            if until is not None and until(self):
                return k + 1
        return n

    def telemetry(self):
        return [f for f in self.frames if f["type"] == "telemetry"]

    def reply(self, seq):
        for f in self.frames:
            if f["type"] in ("ack", "nack") and f["acked_seq"] == seq:
                return f
        return None

    def boot(self):
        """Until the firmware's first telemetry (it imports the core as staged: .mpy by
        default, as deploy's), then a session of this host's own."""
        n = self.run(1200, heartbeat=False, until=lambda h: h.telemetry())
        assert self.telemetry(), "no telemetry within 12 s of emulated time"
        self.send(P.HELLO, take=True)
        n += self.run(20, heartbeat=False, until=lambda h: h.session)
        assert self.session
        return n


# a 2 s gait cycle (the shipped one is 6.6 s) of the board's own clock; the walk test
# walks a whole cycle (the gait's cycle counter at 1) and WALK_MORE board ticks into the
# next (walking, the emulated board runs some 43 ticks a second: 220 board ticks would
# be two and a half cycles)
PHASE_S = 2.0
WALK_MORE = 20


@pytest.fixture(scope="module")
def pico(tmp_path_factory):
    """One emulated Pico for this module's in-process tests (booting it costs as much
    as a test), which run in file order on it: boot, a channel and link loss, a walk, a
    sensor bus that dies, STOP last. Each test sets up the state it needs itself.

    It boots with a host already talking while main.py imports: its frames hold 0x03,
    which interrupted the boot before main.py turned Ctrl-C off from its first line."""
    cal = tmp_path_factory.mktemp("pico") / "calibration.json"
    cal.write_text(json.dumps({"gait": {"phase_s": PHASE_S}}))
    h = Host(calibration=str(cal))
    h.pt.twin.plant.pressure_kpa[4] = 5.0        # ch5 still pressurized at power-on
    h.run(80, heartbeat=False)
    frame = M.encode(P.HELLO, 3)
    assert 3 in frame
    h.pt.write(frame * 4)
    h.boot()
    yield h
    h.pt.close()


def walked(telemetry):
    """The board ticks walked since the walk's first cycle ended (-1: not yet)."""
    done = [t for t in telemetry if t["state"] == 2 and t["cycles"] >= 1]
    return done[-1]["ticks"] - done[0]["ticks"] if done else -1


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_boot_vents_a_pressurized_chamber_and_a_host_talking_does_not_interrupt_it(pico):
    assert b"KeyboardInterrupt" not in pico.text
    # boot vented ch5 (5 kPa at power-on) through its vacuum path (valve and vacuum
    # pump: what moves air), and only ch5; nothing pressurized; its zero was taken at
    # atmosphere
    dep = [any(lv[2 * ch + 1] for lv in pico.levels) for ch in range(8)]
    pre = [any(lv[2 * ch] for lv in pico.levels) for ch in range(8)]
    assert dep == [ch == 4 for ch in range(8)] and not any(pre)
    assert any(lv[9] and lv[16 + 5] for lv in pico.levels)
    assert abs(pico.pt.twin.plant.pressure_kpa[4]) < 2.5
    assert pico.telemetry()[-1]["faults"] == [0] * 8
    v = pico.send(P.HELLO)
    pico.run(20, until=lambda h: [f for f in h.frames[-3:] if f["type"] == "version"])
    version = [f for f in pico.frames if f["type"] == "version"]
    assert v and version and version[-1]["version"] == P.VERSION
    assert version[-1]["n_channels"] == 8


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_a_channel_follows_over_i2c_and_link_loss_vents_it(pico):
    ok = pico.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    bus0, tick0 = dict(pico.pt.board.i2c), pico.telemetry()[-1]["ticks"]
    pico.run(150)
    assert pico.reply(ok)["type"] == "ack"
    # the sampling schedule on the timed bus: per board tick, each ADS1115 hands over
    # one conversion and starts the next (a config write, 38 bits, and a register read,
    # 48 bits, at the 400 kHz the board file asks: 215 us a chip)
    bus = {k: pico.pt.board.i2c[k] - bus0[k] for k in bus0}
    ticks = pico.telemetry()[-1]["ticks"] - tick0
    # (a few ticks short: over this window the emulated board overruns 87-93 of its
    # ticks, and the count is 234-244 across builds of the same firmware at 120 ticks)
    assert 2 * (ticks - 6) <= bus["conversions"] <= 2 * (ticks + 12)
    # three address phases a conversion (config write; pointer, then a repeated START),
    # give or take the one in flight at either end of the window
    assert abs(bus["starts"] - 3 * bus["conversions"]) <= 2 * 3
    bit_us = (125000000 + 200000) // 400000 / 125.0
    # (the bus time of a conversion in flight at either end of the window too: 86 bits
    # each; a bit more or less a conversion would be 229 x 2.5 us off)
    assert abs(bus["bus_us"] - 86 * bit_us * bus["conversions"]) <= 2 * 86 * bit_us
    plant = pico.pt.twin.plant.pressure_kpa
    assert 15.0 < plant[2] < 25.0                       # the twin's chamber followed
    last = pico.telemetry()[-1]
    assert abs(last["pressure_pa"][2] / 1000.0 - plant[2]) < 2.0   # read over I2C
    # link loss: no host frame for 500 ms -> the board vents, in emulated time
    seen = len(pico.telemetry())
    pico.run(250, heartbeat=False, until=lambda h: h.telemetry()[-1]["link_lost"]
             and h.telemetry()[-1]["state"] == 0 and not any(h.levels[-1]))
    lost = [t for t in pico.telemetry()[seen:] if t["link_lost"]]
    assert lost and lost[0]["ticks"] - pico.telemetry()[seen]["ticks"] <= 62
    assert abs(pico.pt.twin.plant.pressure_kpa[2]) < 2.0 and not any(pico.levels[-1])


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_a_walk_under_heap_lock_never_moves_the_heap(pico):
    # a whole gait cycle under heap_lock: no loop error, the heap never moves (the
    # emulated Pico overruns some ticks, so it takes more twin ticks)
    seen = len(pico.telemetry())
    g = pico.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    pico.run(800, until=lambda h: walked(h.telemetry()[seen:]) >= WALK_MORE)
    assert pico.reply(g)["type"] == "ack"
    walk = [t for t in pico.telemetry()[seen:] if t["state"] == 2]
    assert walk and walk[0]["cycles"] == 0 and walked(walk) >= WALK_MORE, [
        (t["ticks"], t["state"], t["cycles"], t["faults"], t.get("loop_fault")) for t in
        pico.telemetry()[seen:]][-8:]
    assert all(t["loop_errors"] == 0 for t in walk)
    # heap_free is sampled between ticks at least every 10 frames: from the 12th on,
    # every sample comes after the set-gait's allocations, and it never falls (the
    # ticks allocate nothing; a collection between two ticks only frees)
    free = [t["heap_free"] for t in walk[12:]]
    assert all(b >= a for a, b in zip(free, free[1:]))
    assert max(t["pressure_pa"][2] for t in walk) > 15000        # tripod A extended


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_a_sensor_bus_that_stops_answering_mid_fill_leaves_every_pin_low(pico):
    """From rest (the walk before it vented, every channel shut): ch3 filled to 20 kPa
    and held, ch5 filling towards 30 kPa; then every I2C transaction fails. The
    ADS1115 driver calls a chip with no transfer succeeding for 2 polls off the bus:
    every pin low within 8 twin ticks (80 emulated ms; 13-15, and 8 slow board ticks
    of stale readings, before), the twin's true pressure within the limit + 2 kPa."""
    pico.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    pico.run(400, until=lambda h: h.telemetry()[-1]["state"] == 0 and not any(h.levels[-1]))
    assert not any(pico.levels[-1])
    pico.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    pico.run(60)
    assert any(any(lv) for lv in pico.levels[-50:])              # actuating
    pico.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=30000)
    pico.run(100, until=lambda h: h.levels[-1][8] and h.levels[-1][18])
    pico.run(5)
    assert pico.levels[-1][8] and pico.levels[-1][18], "ch5 is not filling"   # fill, pump 2
    plant = pico.pt.twin.plant.pressure_kpa
    assert plant[2] > 15.0                                        # ch3 held
    pico.pt.board.i2c_alive(False)
    k0 = len(pico.levels)
    peak = [0.0] * 8

    def track(h):
        peak[:] = [max(a, b) for a, b in zip(peak, plant)]
    pico.run(40, until=lambda h: track(h))
    off = next((k - k0 for k in range(k0, len(pico.levels)) if not any(pico.levels[k])), None)
    assert off is not None and off <= 8, (off, [
        [j for j, x in enumerate(lv) if x] for lv in pico.levels[k0:k0 + 20]])
    assert not any(any(lv) for lv in pico.levels[k0 + off:])
    assert max(peak) <= 38.0, peak
    last = pico.telemetry()[-1]
    assert last["faults"] == [FAULT_SENSOR] * 8 and last["loop_errors"] == 0
    assert last["ticks"] - pico.telemetry()[-3]["ticks"] == 20   # still ticking at 100 Hz


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_stop_leaves_every_pin_low_and_the_repl_reachable(pico):
    stop = pico.send(P.STOP)
    late = pico.send(P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=20000)
    # (a reboot: main.py's imports, with the sensor bus still dead from the test
    # before; boot.py's guard retries it meanwhile)
    pico.run(900, heartbeat=False, until=lambda h: b"REPL is free" in h.text)
    assert pico.reply(stop)["type"] == "ack"
    assert pico.reply(late)["reason"] == 12                      # stopping
    assert pico.pt.board.resets == 1                             # it reset itself ...
    assert b"stopped for maintenance" in pico.text               # ... into maintenance
    pico.pt.write(b"\r\nprint(6 * 7)\r\n")
    pico.run(100, heartbeat=False, until=lambda h: b"42" in h.text)
    assert b"42" in pico.text                                    # the REPL answers
    assert not any(pico.levels[-1])


# device/fast_codec.py's viper functions against the core's reference ones (and the
# stdin ring's reader against usb_stream's), on random inputs, run at the REPL of the
# board the STOP above freed: 24 draws (0.23 s of CPU each), so that a long input (every
# 4th draw) and a short one each meet an encoded and a random input to decode (every 3rd
# draw) at least twice
CODEC_CHECK = """
import random, struct, uctypes, fast_codec as F, usb_stream as U
from array import array
from sorx import protocol as P
random.seed(25)
src = bytearray(300)
a = bytearray(310)
b = bytearray(310)
da = bytearray(310)
db = bytearray(310)
enc = P.Encoder()
wire = bytearray(P.MAX_WIRE)
seen = {}                     # unframe's results met: a body (0) and each refusal
runs = bad = 0
for t in range(24):
    n = random.randint(0, 300 if t % 4 == 0 else 110)
    zeros = random.randint(0, 3)
    for i in range(n):
        src[i] = 0 if random.randint(0, 15) < zeros else random.randint(1, 255)
    c = random.getrandbits(16)
    bad += F.crc16(src, n, c) != P.crc16(src, n, c)
    ea, eb = F.cobs_encode(src, n, a, 1), P.cobs_encode(src, n, b, 1)
    bad += ea != eb or a[:ea] != b[:eb]
    raw = a[1:ea - 1] if t % 3 else bytes(random.randint(1, 255) for _ in range(n))
    cap = random.choice((110, 300, 310))
    kb = P.cobs_decode(raw, len(raw), db, cap)    # (the board decodes through unframe)
    bad += t % 3 and cap == 310 and db[:kb] != src[:n]
    i, m = random.randint(0, n), random.randint(0, n)
    k, cap = random.randint(0, 20), random.randint(0, 120)
    da[:], db[:] = a, a
    bad += F.scan(src, i, m, da, k, cap) != P.scan(src, i, m, db, k, cap) or da != db
    # telemetry's packers: i24 fields (beyond 24 bits: the stand-in) and bits
    vals = array('i', [random.choice((random.randint(-0x7FFFFF, 0x7FFFFF), 0x7FFFFF,
                                      -0x7FFFFF, 0x800000, -0x800000, -(1 << 29), 1 << 30))
                       for _ in range(8)])
    at = random.randint(0, 40)
    da[:], db[:] = a, a
    F.put_i24s(da, at, vals, 8, -0x800000)
    P.put_i24s(db, at, vals, 8, -0x800000)
    nb = random.randint(0, 16)
    bad += da != db or F.bits(src, nb) != P.bits(src, nb)
    nb = random.randint(0, 8)                       # (telemetry's 8 channels' pairs)
    bad += F.bits2(src, nb) != P.bits2(src, nb)
    # the stdin ring's reader on a ringbuf_t of its own (u8 *buf, u16 size, iget, iput),
    # against usb_stream's reference and against what ringbuf_get would give
    size = random.choice((512, 64, 7))
    g, p = random.randrange(size), random.randrange(size)
    n0 = random.randint(0, 20)
    limit = random.randint(n0, 300)
    want = []
    q = g
    while q != p and n0 + len(want) < limit:
        want.append(src[q % 300])
        q = (q + 1) % size
    got = []
    for read in (F.ring_read, U._ring_read):
        ring = bytearray(12)
        data = bytearray(src[i % 300] for i in range(size))
        struct.pack_into('<IHHH', ring, 0, uctypes.addressof(data), size, g, p)
        da[:] = a
        k = read(uctypes.addressof(ring), da, n0, limit)
        got.append((k, bytes(da[n0:k]), struct.unpack_from('<HH', ring, 6)))
    bad += got[0] != got[1] or got[0] != (n0 + len(want), bytes(want), (q, p))
    # unframe (COBS, length, CRC): a frame, a bit flipped, another version, noise
    ty = random.choice((P.ACK, P.NACK, P.TELEMETRY, P.SET_GAIT, P.HEARTBEAT, 0x7F))
    pl = P.PAYLOAD_LEN.get(ty, 3) if t % 3 else random.randint(0, P.MAX_PAYLOAD)
    for i in range(pl):
        enc.body[P.HEADER + i] = src[i]
    wa = enc.finish(ty, random.getrandbits(16), pl, random.getrandbits(16))
    fb = bytearray(enc.body)
    raw = bytearray(enc.wire[1:wa - 1])
    if t % 5 == 1:
        k = random.randrange(len(raw))
        raw[k] = (raw[k] ^ (1 << random.randrange(8))) or 1
    elif t % 5 == 2:
        fb[0] ^= 0x40
        c = P.crc16(fb, P.HEADER + pl, 0xFFFF)
        fb[P.HEADER + pl], fb[P.HEADER + pl + 1] = c & 0xFF, c >> 8
        raw = bytearray(wire[1:P.cobs_encode(fb, P.HEADER + pl + 2, wire, 1) - 1])
    elif t % 5 == 3:
        raw = bytearray(random.randint(1, 255) for _ in range(random.randint(0, 9 + t)))
    cap = random.choice((P.MAX_BODY, P.MAX_BODY, 9))
    ua = F.unframe(raw, len(raw), da, cap)
    ub = P.unframe(raw, len(raw), db, cap)
    bad += ua != ub or (ua > 0 and da[:ua] != db[:ub])
    seen[ua if ua < 0 else 0] = 1
    runs += 1
for raw in (b'\x02\x05', b'\x09\x01'):       # too short, a code past the end
    ua = F.unframe(raw, len(raw), da, P.MAX_BODY)
    bad += ua != P.unframe(raw, len(raw), db, P.MAX_BODY)
    seen[ua] = 1
print('CODEC-CHECK', runs, bad, ''.join(str(k) for k in sorted(seen)))
"""


def _at_the_repl(pico, script, tag):
    """Run `script` at the REPL of the board the STOP above freed (STOP first if the
    test runs on its own); the words its `tag` line prints after the tag."""
    if b"REPL is free" not in pico.text:
        pico.send(P.STOP)
        pico.run(600, heartbeat=False, until=lambda h: b"REPL is free" in h.text)
    seen = len(pico.text)
    mark = tag.encode() + b" "
    # in a namespace of its own (an earlier script's names would hold its data), after
    # main.py's names and the core's modules are let go (the stopped firmware, its core,
    # buffers and bytecode; a script re-imports what it uses) and a collection: the
    # script's line and its compile need 3 KB in one piece, and a module it imports from
    # source its own blocks (pressure_sensors: 2.3 KB)
    pico.pt.write(b"\r\n[globals().pop(k) for k in list(globals()) if k[0] != '_']\r\n"
                  b"import sys; [sys.modules.pop(k) for k in list(sys.modules) "
                  b"if k.startswith('sorx')]\r\n"
                  b"import gc; gc.collect()\r\nexec(%s, {})\r\n" % repr(script).encode())
    pico.run(3000, heartbeat=False, until=lambda h: mark in h.text[seen:]
             and b"\n" in h.text[h.text.index(mark, seen):])
    out = pico.text[seen:].decode("latin1")
    assert "Traceback" not in out, out[-600:]
    return out[out.index(tag + " "):].split("\n")[0].split()[1:], out


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_the_boards_viper_codec_equals_the_cores_on_random_inputs(pico):
    words, out = _at_the_repl(pico, CODEC_CHECK, "CODEC-CHECK")
    assert words == ["24", "0", "-4-3-2-10"], out[-600:]


# device/fast_sensors.py's viper ageing and conversion against ADS1115.age and
# PressureSensors.convert_ref, through read_pressures_pa (the chips' polls, on a bus
# whose reads return the same random conversions to both), on random inputs' counts,
# validity, ages, zeros and last pascals, at the same REPL. pressure_sensors takes one
# constant from sorx.safety: the REPL's heap, the firmware let go, no longer holds the
# safety's compile from source beside the check's, so the constant comes in its place
SENSOR_CHECK = ("""
import sys
class _Safety:
    INVALID_PA = %d
sys.modules['sorx.safety'] = _Safety
""" % INVALID_PA) + """
import random, board_config
from array import array
from pressure_sensors import PressureSensors
random.seed(34)
class Bus:
    v = 0
    def writeto(self, addr, buf):
        if self.v & 1:
            raise OSError(5)
    def readfrom_mem_into(self, addr, reg, buf):
        if self.v & 6:               # (the read fails in 3 draws of 4, the write in 1 of 2)
            raise OSError(5)
        buf[0] = (self.v >> 8) & 0xFF
        buf[1] = (self.v >> 16) & 0xFF
cfg = board_config.load()
s = cfg['sensors']
bus = Bus()
ps = PressureSensors(s, cfg['transfer'], cfg.get('rails_v', (0.05, s['full_scale_v'] - 0.05)),
                     bus, None, __import__('hal_machine')._convert())
fast = ps._convert
c = ps.conv
runs = bad = 0
for t in range(20):
    n = len(ps._cnt)
    st = (array('i', [random.randint(-40, 32767) for _ in range(n)]),
          bytes(random.randint(0, 1) for _ in range(n)),
          bytes(random.randint(0, 9) for _ in range(n)),
          array('i', [random.randint(-40000, 40000) for _ in range(8)]),
          [(random.randint(0, 1) == 1, random.randint(0, 3), random.randint(0, 3),
            random.randint(0, 2)) for _ in ps.chips])
    for i in range(8):
        c.zero[i] = c.nominal + random.randint(-300, 300)
        c.zeroed[i] = random.randint(0, 3) > 0
    v = random.getrandbits(24)
    again = random.randint(0, 1)
    got = []
    for kernel in (None, fast):
        ps._convert = kernel
        ps._cnt[:] = st[0]
        ps._okb[:] = st[1]
        ps._ageb[:] = st[2]
        ps._pa[:] = st[3]
        for chip, (started, mux, nxt, dead) in zip(ps.chips, st[4]):
            chip._started, chip._mux, chip._next, chip._dead = started, mux, nxt, dead
        ps._convert_all = again
        bus.v = v
        out = array('i', [0] * 8)
        ps.read_pressures_pa(out)
        got.append((bytes(out), bytes(ps._cnt), bytes(ps._okb), bytes(ps._ageb),
                    bytes(ps._pa), bytes(ps.age_ticks),
                    [(x._started, x._mux, x._next, x._dead) for x in ps.chips]))
    bad += got[0] != got[1]
    runs += 1
print('SENSOR-CHECK', runs, bad, fast is not None)
"""


@pytest.mark.xdist_group("pico")   # the module's one booted board, in order
def test_the_boards_viper_sensor_conversion_equals_the_plain_one(pico):
    words, out = _at_the_repl(pico, SENSOR_CHECK, "SENSOR-CHECK")
    assert words == ["20", "0", "True"], out[-600:]
