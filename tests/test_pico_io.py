"""What a host or a HAL can do to the tick, on the emulated Pico running the exact
firmware a lab flashes (one board booted for the module; the tests run in order: a
hung tick resets it, and STOP after a flood ends its firmware): a host that stops
reading, VENT and STOP after a flood, a tick hung inside a HAL call.
Judged by the twin's TRUE chamber pressure (<= limit + 2 kPa) and by the Pico's pin
levels. The same faults, and STOP/VENT in a flood, on the twin: test_firmware_io.py.
VENT and STOP in a flood are timed from the USB OUT transfer that hands their last
byte to the board (the bridge logs it in emulated time) to the pins, in board ticks
(docs/firmware-timing-and-io.md; the figures: tools/bench_pico_flood.py).

The board boots the tree `sorx deploy --compile` stages (a third of the source tree's
boot, which the STOP test pays again after the hung tick's reset). The hung HAL call is
injected as a test's files over the staged tree (a .py imports before a .mpy): hal_machine.py
becomes the board's own MachineHAL (as hal_real.py) whose actuator write hangs forever,
after writing its pins, while GPIO 28 is high (and whose sensor read hangs while GPIO 27
is), so the watchdog, started just before the first tick, is all that ends it."""
import random
import shutil

import pytest

import mpy
from sorx import gaits, messages as M, protocol as P
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import FAULT_ZERO

from test_pico import Host

pytestmark = [pytest.mark.pico,
              pytest.mark.skipif(shutil.which("node") is None,
                                 reason="the emulated Pico needs Node.js (not on PATH)")]

HANG_READ_PIN = 27
HANG_WRITE_PIN = 28
HANG_HAL = '''"""A test's fault injection: the board's own HAL, whose calls hang forever while
GPIO %(r)d (the sensor read, before reading) or GPIO %(w)d (the actuator write, after
writing) is high."""
import machine

from hal_real import MachineHAL as _Real


class MachineHAL(_Real):
    def __init__(self, cfg):
        _Real.__init__(self, cfg)
        hang_read = machine.Pin(%(r)d, machine.Pin.IN, machine.Pin.PULL_DOWN)
        self._hang_write = machine.Pin(%(w)d, machine.Pin.IN, machine.Pin.PULL_DOWN)
        read = self.read_pressures_pa

        def hanging_read(out):
            while hang_read.value():
                pass
            return read(out)
        self.read_pressures_pa = hanging_read

    def write_actuators(self, valves, pumps):
        _Real.write_actuators(self, valves, pumps)
        while self._hang_write.value():
            pass
''' % {"r": HANG_READ_PIN, "w": HANG_WRITE_PIN}
LIMIT_KPA = 36.0
PUMP_IN = (0, 1, 0, 1, 2, 2, 2, 2)


def hang_files():
    return {"hal_real.py": (mpy.DEVICE / "hal_machine.py").read_text(),
            "hal_machine.py": HANG_HAL}


class PicoRig(Host):
    """The scripted host, and the twin's true pressures tick by tick."""

    def __init__(self):
        Host.__init__(self, files=hang_files(), compile_=True)
        self.kpa = []
        self.peak_kpa = [0.0] * 8

    def run(self, n, heartbeat=True, until=None):
        def track(h):
            p = list(h.pt.twin.plant.pressure_kpa)
            h.kpa.append(p)
            h.peak_kpa = [max(a, b) for a, b in zip(h.peak_kpa, p)]
            return until is not None and until(h)
        return Host.run(self, n, heartbeat, track)


def inflating(lv, kpa):
    """A chamber at or above atmosphere open to its running pressure pump."""
    return any(inflating_ch(lv, kpa, i) for i in range(8))


def inflating_ch(lv, kpa, i):
    return lv[2 * i] and lv[16 + PUMP_IN[i]] and kpa[i] > -0.5


def errors_flood(rng, h):
    """One of each thing the decoder drops, each framed by delimiters: a bad CRC, too
    short, too long, a bad COBS code, another protocol version, an unknown type."""
    good = bytearray(M.encode(P.HEARTBEAT, 1, h.session ^ 0x5A5A))
    bad_crc = bytearray(good)
    bad_crc[3] ^= 0x10
    enc = P.Encoder()
    n = enc.finish(0x7E, 1, 0, h.session)             # a type no one knows
    unknown = bytes(enc.wire[:n])
    enc.body[0] = P.VERSION + 1                        # right CRC, another version
    P.put_u16(enc.body, P.HEADER, P.crc16(enc.body, P.HEADER))
    other = bytearray(n)
    other = bytes(other[:P.cobs_encode(enc.body, P.HEADER + 2, other, 1)])
    parts = [bytes(bad_crc), b"\x00\x02\x05\x00", b"\x00" + bytes([7] * 200) + b"\x00",
             b"\x00\x09\x01\x02\x00", unknown, other]
    rng.shuffle(parts)
    return b"".join(parts)


FLOOD_CHANNELS = (1, 2, 3)   # on pumps 0 and 1: none shares channel 6's pumps (pump 2),
                             # so the flood's commands never close or pause ch6's fill


def flood_bytes(rng, h, n_bytes):
    """The decoder's error cases, then garbage and the owner's commands (channels 1, 2,
    3 to 33 kPa or to -15 kPa, in turn: valves and pumps keep moving while they run;
    numbered from h.seq on), to n_bytes or a little more."""
    head = bytearray(errors_flood(rng, h))
    up = True
    while len(head) < n_bytes:
        if rng.random() < 0.3:
            h.seq += 1
            up = not up
            head += M.encode(P.SET_CHANNEL, h.seq, h.session, channel=rng.choice(FLOOD_CHANNELS),
                             mode=PRESSURIZE if up else DEPRESSURIZE,
                             desired_pa=33000 if up else -15000)
        else:
            head += bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 30)))
    return head


STARTS_PER_TICK = 6   # the sensor bus's address phases a tick: 2 chips x (pointer,
                      # read, config write), after the tick's input (test_pico.py)


def ticks_to_safe(board, end, safe, stop):
    """From the moment the end-th byte written reached the board (its USB OUT
    transfer, logged by the bridge) to the pins' last move into `safe` (a predicate on
    the levels): (board ticks, emulated ms), or None if they never got there. Board
    ticks: the ticks whose sensor read came between (each tick reads its sensors once,
    after its input), plus STOP's own, which reads none; so 1 is the next tick's input."""
    at = board.handed_at(end)
    if at is None:
        return None
    t_at, s_at = at
    log = list(board.pin_log)
    after = [e for e in log if e[0] > t_at]
    unsafe = [i for i, e in enumerate(after) if not safe(e[2])]
    if unsafe and unsafe[-1] == len(after) - 1:
        return None
    t, starts = (after[unsafe[-1] + 1][:2]) if unsafe else (t_at, s_at)
    before = [e for e in log if e[0] <= t_at]
    if not unsafe and before and safe(before[-1][2]):
        return 0, 0.0                         # safe already when it arrived
    ticks = -(-(starts - s_at) // STARTS_PER_TICK) + (1 if stop else 0)
    return ticks, (t - t_at) / 1000.0


def flood_then(h, rng, vent, n_bytes=3000):
    """n_bytes of garbage, the decoder's error cases and the owner's commands
    (flood_bytes), then VENT or STOP from the owner, then (VENT) 1 kB more garbage;
    the lot written at once, which the emulated USB host feeds as the board's buffers
    take it. Returns {"arrived", "safe_from" (tick indices: the tick in which the key
    frame's last byte reached the board's USB buffers, and the first from which the pins
    stay safe to the end: STOP, every pin low; VENT, no chamber the commands were filling
    when it arrived fills), "busy" (not safe in the 10 ticks before), "safe_ticks"
    ((board ticks, emulated ms) from that byte's USB transfer to the pins' move:
    ticks_to_safe), "data" (every byte sent), "seq" (the key frame's), "before" (the
    last telemetry before it)}."""
    before = h.telemetry()[-1]
    head = flood_bytes(rng, h, n_bytes)
    head += b"\x00"
    h.seq += 1
    key = M.encode(P.SET_GAIT, h.seq, h.session, gait=gaits.VENT, height_mm=0) if vent \
        else M.encode(P.STOP, h.seq, h.session)
    tail = bytes(rng.randrange(1, 256) for _ in range(1000)) + b"\x00" if vent else b""
    data = bytes(head) + key + tail
    end = len(head) + len(key)
    end_abs = h.pt.board.written + end
    h.pt.write(data)
    arrived = None
    for _ in range(600):
        h.run(1, heartbeat=False)
        if arrived is None and len(data) - h.pt.board.input_pending() >= end:
            arrived = len(h.levels) - 1
        if arrived is not None and len(h.levels) - arrived > 12:
            break
    # VENT: the chambers the owner's commands were filling stop filling (the vent may
    # bring a chamber below atmosphere back up: that is the vent, not a command)
    was = [i for i in range(8) if any(inflating_ch(h.levels[k], h.kpa[k], i)
                                      for k in range(max(0, arrived - 10), arrived + 1))]
    safe = (lambda k: not any(inflating_ch(h.levels[k], h.kpa[k], i) for i in was)) \
        if vent else (lambda k: not any(h.levels[k]))
    safe_from = next((k for k in range(arrived, len(h.levels))
                      if all(safe(q) for q in range(k, len(h.levels)))), None)
    busy = any(not safe(k) for k in range(max(0, arrived - 10), arrived))
    pins_safe = (lambda lv: not any(lv[2 * i] and lv[16 + PUMP_IN[i]] for i in was)) \
        if vent else (lambda lv: not any(lv))
    return {"arrived": arrived, "safe_from": safe_from, "data": data, "seq": h.seq,
            "before": before, "busy": busy,
            "safe_ticks": ticks_to_safe(h.pt.board, end_abs, pins_safe, not vent)}


GHOST_CH = 7      # single-leg (ch5-8 fill fastest), on pump 2; the tests below use ch5, ch6


def ghost_until_healed(h, ch):
    """From power-on, ch's pressure pump runs whatever its pin says and ch's fill
    valve is stuck open (sim2d.faults.ghost_pump's fault); the returned heal() ends
    both (the board's later tests need the pump)."""
    pl = h.pt.twin.plant
    cmd, pump, valve = pl.command, pl.pump_in[ch - 1], pl.valve_in[ch - 1]
    on = [True]

    def command(valves, pumps):
        p = bytearray(pumps)
        if on[0]:
            p[pump] = 1
        cmd(valves, p)
    pl.command = command
    pl.stick_valve(valve, 1)

    def heal():
        on[0] = False
        pl.stick_valve(valve, None)
    return heal


@pytest.fixture(scope="module")
def pico():
    """Powered on behind a ghost pump (GHOST_CH, healed once the firmware runs and its
    relief is done: what the first test judges), then the module's tests in order."""
    h = PicoRig()
    heal = ghost_until_healed(h, GHOST_CH)
    n = h.boot()
    h.ghost = {"boot_ticks": n, "boot_levels": h.levels[:n], "at_boot": h.telemetry()[-1],
               "levels": h.levels[-1], "kpa": h.kpa[-1][GHOST_CH - 1]}
    heal()
    # the relief ends when the reading is back at atmosphere (its vacuum path shuts)
    v = 2 * GHOST_CH - 1
    h.ghost["relieved"] = h.run(300, until=lambda h: not h.levels[-1][v]) < 300
    # (a tick writes its valves, then its pumps: on the emulated Pico 0.5 ms apart, and
    # the sample that sees the valve shut may fall between; the next tick's sample
    # holds the whole write)
    h.run(1)
    h.ghost["peak"] = h.peak_kpa[GHOST_CH - 1]
    yield h
    h.pt.close()


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_power_on_behind_a_ghost_pump_vents_the_chamber_while_main_py_imports(pico):
    """Power-on with pump 2 running whatever its pin says and ch7's fill valve stuck
    open: boot.py's guard (device/boot_guard.py) runs ch7's vacuum path from its first
    readings on, through main.py's imports, and the boot vent hands it to a relief.
    Judged by the twin's true pressure (<= limit + 2 kPa; without the guard, 45 kPa
    and more before main.py's vent) and the pins: until the firmware's first
    telemetry only ch7's vacuum valve and its vacuum pump are ever on (no pressure
    pump, no fill valve), and the core holds ch7 on its vacuum path, pump 2 off."""
    g = pico.ghost
    v, vac = 2 * GHOST_CH - 1, 16 + 5
    assert g["peak"] <= LIMIT_KPA + 2.0, g["peak"]
    on = set(j for lv in g["boot_levels"] for j, x in enumerate(lv) if x)
    assert on == {v, vac}, on
    # from boot.py on (first 10% of the boot), long before main.py's boot vent
    first = next(k for k, lv in enumerate(g["boot_levels"]) if any(lv))
    assert first < g["boot_ticks"] // 10, (first, g["boot_ticks"])
    t = g["at_boot"]
    # its zero was taken above atmosphere: zero_out_of_range, and a relief from boot
    assert t["faults"][GHOST_CH - 1] == FAULT_ZERO, t["faults"]
    assert t["modes"][GHOST_CH - 1] == DEPRESSURIZE, t["modes"]
    assert g["levels"][v] and g["levels"][vac] and not any(g["levels"][16:19])
    assert g["relieved"] and not any(pico.levels[-1])


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_a_host_that_stops_reading_never_blocks_the_picos_tick(pico):
    h = pico
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.pt.board.host_reads(False)
    start = len(h.levels)
    h.run(120)
    h.pt.board.host_reads(True)
    assert max(h.peak_kpa) <= LIMIT_KPA + 2.0, h.peak_kpa
    assert 31.0 < h.kpa[-1][4] <= LIMIT_KPA              # filled to 33 kPa meanwhile
    assert not inflating(h.levels[-1], h.kpa[-1])
    assert any(lv[8] for lv in h.levels[start:])         # it did fill, in time
    seen = len(h.telemetry())
    # what the board's buffers held comes first, then the frames written since
    h.run(60, until=lambda h: h.telemetry()[-1]["tx_dropped"])
    tel = h.telemetry()[-1]
    # the frames the host did not take were dropped and counted, never waited for
    assert tel["tx_dropped"] >= 2 and tel["loop_errors"] == 0
    ticks = [t["ticks"] for t in h.telemetry()[seen - 1:]]
    assert max(b - a for a, b in zip(ticks, ticks[1:])) >= 10 * (tel["tx_dropped"] + 1) - 5


# after a flood, pins safe within this many board ticks (ticks_to_safe, a conservative
# count) of the key's last byte reaching the board; measured by tools/bench_pico_flood.py:
# STOP 1, VENT 1-3 (2 after 3 kB)
STOP_TICKS = 2
VENT_TICKS = 3


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_vent_after_a_flood_stops_every_fill_within_three_ticks_of_reaching_the_pico(pico):
    """3 kB of garbage, error frames and the owner's fills, then VENT, then more
    garbage: within VENT_TICKS board ticks of VENT's last byte reaching the board (its
    USB OUT transfer) nothing fills, judged by the pins, and no chamber passes its
    limit. The board's decoder with its compiled kernels (device/fast_codec.py, under
    the heap lock) counts what the core's reference decoder counts for the same
    bytes."""
    h = pico
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=30000)
    # (ch6 is unproven since power-on: its first fill waits for a vacuum probe, and
    # starts below atmosphere, where it does not count as inflating: the flood begins
    # once the fill has passed atmosphere, whatever the board's tick takes)
    h.run(100, until=lambda h: h.levels[-1][10] and h.levels[-1][18] and h.kpa[-1][5] > 0)
    f = flood_then(h, random.Random(3), vent=True)
    assert f["busy"], "nothing was filling when VENT arrived"
    assert f["safe_from"] is not None, "still filling at the end"
    # the premise: ch6's fill (30 kPa from below atmosphere: some 40 ticks, the flood
    # drains in about 11) was open when VENT's last byte reached the board
    assert f["safe_ticks"] != (0, 0.0), "every fill had stopped before VENT reached the board"
    assert f["safe_ticks"] is not None and 1 <= f["safe_ticks"][0] <= VENT_TICKS, f["safe_ticks"]
    assert max(h.peak_kpa) <= LIMIT_KPA + 2.0, h.peak_kpa
    h.run(20)
    rep = h.reply(f["seq"])
    assert rep is not None and rep["type"] == "ack"
    ref = P.Decoder()
    for b in f["data"]:
        ref.feed(b)
    # the counts once the board has taken every byte: a frame after the host's last
    # byte went in (the tail's last garbage is counted as its 0x00 is decoded, which
    # on a slower build came after the telemetry 20 ticks on)
    h.run(300, until=lambda h: not h.pt.board.input_pending())
    n = len(h.telemetry())
    h.run(40, until=lambda h: len(h.telemetry()) > n + 1)
    tel, was = h.telemetry()[-1], f["before"]
    assert tel["loop_errors"] == was["loop_errors"] == 0
    assert (tel["dropped"] - was["dropped"]) & 0xFFFF == ref.dropped() > 6
    assert (tel["bad_crc"] - was["bad_crc"]) & 0xFFFF == ref.bad_crc > 0


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_a_tick_hung_in_the_actuator_write_resets_the_pico_with_every_pin_off(pico):
    """Channels 5 and 6 fill on their shared pump; the actuator write hangs after
    driving the pins. The watchdog (the board file's wdt_ms, started just before the
    first tick) resets the board: every pin low within wdt_ms + 2 ticks."""
    h = pico
    wdt_ms = h.pt.cfg["wdt_ms"]
    assert wdt_ms <= 100
    h.send(P.CLEAR_FAULT, channel=5)
    h.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)       # both empty, so both fill
    h.run(400, until=lambda h: h.kpa[-1][4] < 3.0 and h.kpa[-1][5] < 3.0)
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.run(2)
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=33000)
    # (ch6 is unproven since power-on: its first fill waits for a vacuum probe)
    h.run(100, until=lambda h: h.levels[-1][8] and h.levels[-1][10] and h.levels[-1][18])
    assert h.levels[-1][18], "pump 2 fills channels 5 and 6"
    resets = h.pt.board.resets
    h.pt.board.gpio_in(HANG_WRITE_PIN, True)
    k0 = len(h.levels)
    h.run(wdt_ms // 10 + 20, heartbeat=False, until=lambda h: h.pt.board.resets > resets
          and not any(h.levels[-1]))
    assert h.pt.board.resets == resets + 1                # a starved watchdog resets it
    off = next(k for k in range(k0, len(h.levels)) if not any(h.levels[k]))
    assert off - k0 <= wdt_ms // 10 + 2, (off - k0)
    assert all(not any(lv) for lv in h.levels[off:])
    assert max(h.peak_kpa) <= LIMIT_KPA + 2.0, h.peak_kpa


@pytest.mark.xdist_group("pico_io")   # the module's one booted board, in order
def test_stop_after_a_flood_has_every_pin_low_within_two_ticks_of_reaching_the_pico(pico):
    """Last: the firmware the watchdog's reset above restarted; channel 6 filling, 3 kB
    of garbage, error frames and the owner's commands (a backlog), then STOP: every
    pin low within STOP_TICKS board ticks of STOP's last byte reaching the board, and
    STOP acknowledged."""
    h = pico
    h.pt.board.gpio_in(HANG_WRITE_PIN, False)
    seen, old = len(h.telemetry()), h.session
    h.run(1000, heartbeat=False, until=lambda h: len(h.telemetry()) > seen)
    h.send(P.HELLO, take=True)
    h.run(20, heartbeat=False, until=lambda h: h.session != old)
    assert h.session != old, "the firmware did not come back after the reset"
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=30000)
    h.run(60, until=lambda h: h.levels[-1][10] and h.levels[-1][18])
    f = flood_then(h, random.Random(4), vent=False)
    assert f["busy"], "no pin was on when STOP arrived"
    assert f["safe_ticks"] is not None and 1 <= f["safe_ticks"][0] <= STOP_TICKS, f["safe_ticks"]
    h.run(30, heartbeat=False, until=lambda h: h.reply(f["seq"]))
    assert h.reply(f["seq"])["type"] == "ack"
    assert not any(h.levels[-1])
