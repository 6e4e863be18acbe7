"""The board's firmware on the twin, against what a host or a HAL can do to its tick:
a tick that hangs inside a HAL call, a host that stops reading, a flood with STOP or
VENT somewhere in it, a second host. Judged by the twin's TRUE chamber pressure
(<= limit + 2 kPa) and by the pins the HAL was told to write, never by the
firmware's own flags. The same faults on the emulated Pico: tests/test_pico_io.py.
"""
import json
import random

from hypothesis import HealthCheck, given, settings, strategies as st

import mpy
from sorx import gaits, messages as M, protocol as P
from sorx.pressure_control import PRESSURIZE
from sorx.safety import REASONS

SMALL = settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
BOARD = json.loads((mpy.DEVICE / "boards" / "pico_ads1115.json").read_text())
TICK_US = 10000
BOARD_BUF = 832          # a Pico's stdin ring (512) + TinyUSB's CDC FIFO (256) + a packet


class WatchdogReset(BaseException):
    """The twin's watchdog fired: the board resets (not an Exception: nothing in the
    firmware may catch it, as nothing on a board survives a reset)."""


class Rig:
    """The twin running the board's Firmware, with the pins it writes recorded, a
    watchdog of the board file's timeout, and a host on its in-memory line."""

    def __init__(self, wdt_ms=BOARD["wdt_ms"]):
        from sorx.sim2d.twin import Twin
        self.tw = Twin(seed=0, firmware=True)
        self.fw = self.tw.firmware
        self.limit_kpa = max(c.limit_kpa for c in self.tw.cal.channels)
        self.peak_kpa = [0.0] * 8
        self.pins = []                   # per tick: (valves, pumps) the HAL last wrote
        self.kpa = []                    # per tick: the true chamber pressures
        self._last = (bytes(16), bytes(6))
        hal = self.tw.hal
        write = hal.write_actuators

        def recorded(valves, pumps):
            self._last = (bytes(valves), bytes(pumps))
            write(valves, pumps)
        hal.write_actuators = recorded
        self.wdt_us = wdt_ms * 1000
        self.fed_us = 0
        self.now_us = 0
        self.fw.wdt_feed = self._feed
        self.seq = 0
        self.session = 0
        self.dec = P.Decoder()
        self.frames = []
        self.resets = 0

    def _feed(self):
        self.fed_us = self.now_us

    def plant_us(self, us):
        """Time passing inside a tick (a HAL call that blocks): the chambers move with
        the pins as they are, and the watchdog fires once its timeout is spent."""
        tw = self.tw
        for _ in range(us // 1000):
            tw.clock.advance_us(1000)
            self.now_us += 1000
            tw.plant.step(0.001)
            self._peak()
            if self.now_us - self.fed_us > self.wdt_us:
                self.reset()
                raise WatchdogReset()

    def reset(self):
        """A watchdog reset: every pin drops to its reset state (off)."""
        self.resets += 1
        self._last = (bytes(16), bytes(6))
        self.tw.plant.command(*self._last)

    def _peak(self):
        p = self.tw.plant.pressure_kpa
        for i in range(8):
            if p[i] > self.peak_kpa[i]:
                self.peak_kpa[i] = p[i]

    def send(self, msg_type, session=None, **fields):
        self.seq += 1
        self.tw.link.to_board += self.frame(msg_type, session, **fields)
        return self.seq

    def frame(self, msg_type, session=None, **fields):
        return M.encode(msg_type, self.seq, self.session if session is None else session,
                        **fields)

    def step(self, n=1, heartbeat=False):
        for k in range(n):
            if heartbeat and self.tw.ticks % 10 == 0:
                self.send(P.HEARTBEAT)
            self.now_us += TICK_US
            self.tw.step()
            self._peak()
            self.pins.append(self._last)
            self.kpa.append(list(self.tw.plant.pressure_kpa))
            for b in bytes(self.tw.link.to_host):
                if self.dec.feed(b) == P.FRAME:
                    self.frames.append(M.parse(self.dec.msg_type, self.dec.seq,
                                               bytes(self.dec.payload[:self.dec.n_payload]),
                                               self.dec.session))
            self.tw.link.to_host.clear()

    def open_session(self):
        self.send(P.HELLO, take=True)
        self.step()
        v = [f for f in self.frames if f["type"] == "version"][-1]
        self.session = v["session"]
        return v

    def reply(self, seq):
        for f in self.frames:
            if f["type"] in ("ack", "nack") and f["acked_seq"] == seq:
                return f
        return None

    def telemetry(self):
        return [f for f in self.frames if f["type"] == "telemetry"]


def all_off(pins):
    return not any(pins[0]) and not any(pins[1])


PUMP_IN = BOARD["pump_in"]


def inflating(pins, kpa):
    """A chamber at or above atmosphere open to its running pressure pump (a vent
    pressurizes a chamber in vacuum, up to 0: that is not inflating)."""
    v, pumps = pins
    return any(v[2 * i] and pumps[PUMP_IN[i]] and kpa[i] > -0.5 for i in range(8))


def filling(pins):
    """Any pressurize valve (even index) or pressure pump (0-2) on."""
    return any(pins[0][0::2]) or any(pins[1][:3])


# ---- point 4: a hung tick costs at most a few ticks --------------------------------

@SMALL
@given(where=st.sampled_from(["read_pressures_pa", "write_actuators"]),
       after=st.integers(3, 80), channels=st.sampled_from([(5,), (5, 6), (1, 5, 6, 7)]))
def test_a_tick_hung_in_a_hal_call_ends_with_every_pin_off_within_the_watchdog(
        where, after, channels):
    """Channels fill (5-8 share pump 2); `after` ticks in, a HAL call blocks forever.
    The board file's watchdog resets the board: every pin off within wdt_ms of the
    last feed, and no chamber past its limit + 2 kPa."""
    r = Rig()
    r.open_session()
    for ch in channels:
        r.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=33000)
    r.step(len(channels) + after, heartbeat=True)       # filling, or holding 33 kPa
    hal = r.tw.hal
    real = getattr(hal, where)

    def hang(*args):
        if where == "write_actuators":
            real(*args)                  # the pins are written, then the call hangs
        r.plant_us(10 ** 7)
    setattr(hal, where, hang)
    hung_at = r.now_us
    try:
        r.step()
        raise AssertionError("the tick returned")
    except WatchdogReset:
        pass
    assert r.resets == 1 and all_off(r._last)
    assert r.now_us - hung_at <= r.wdt_us + TICK_US          # a few ticks, not 2 s
    assert max(r.peak_kpa) <= r.limit_kpa + 2.0, r.peak_kpa


# ---- point 6: output never blocks the tick -----------------------------------------

class StalledCdc:
    """A USB CDC whose host keeps the port open but has stopped reading: a 256-byte
    buffer that nobody empties. A write that does not fit blocks 500 ms (the rp2 port's
    CDC timeout) while the chambers go on with the pins as they are, then is cut."""

    def __init__(self, rig, capacity=256):
        self.rig = rig
        self.link = rig.tw.link
        self.capacity = capacity
        self.held = 0
        self.blocked_ms = 0

    def readinto(self, buf):
        return self.link.readinto(buf)

    def room(self):
        return self.capacity - self.held

    def write(self, buf):
        free = self.capacity - self.held
        if len(buf) > free:
            self.blocked_ms += 500
            self.held = self.capacity
            self.rig.plant_us(500000)
            return free
        self.held += len(buf)
        return len(buf)


def test_a_host_that_stops_reading_never_blocks_the_tick():
    r = Rig(wdt_ms=10 ** 6)              # the output path alone: no watchdog in the way
    r.open_session()
    cdc = StalledCdc(r)
    r.fw.stream = cdc
    r.fw._room = cdc.room                # the stream the board was started with
    r.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    r.step(300, heartbeat=True)
    assert cdc.blocked_ms == 0
    assert max(r.peak_kpa) <= r.limit_kpa + 2.0, r.peak_kpa
    # (filled and held: the fitted twin's chamber sits under its reading by the tube's
    # drop, then leaks inside Algorithm 1's band: 30.8 kPa true at the end)
    assert 30.0 < r.tw.plant.pressure_kpa[4] < 35.0 and not filling(r.pins[-1])
    # the host reads again: the frames it missed are counted in the next that goes out
    r.fw.stream = r.tw.link
    r.fw._room = None
    r.step(20, heartbeat=True)
    tel = r.telemetry()[-1]
    # 30 telemetry frames went nowhere but the 2 that filled the buffer (with the ack)
    assert tel["tx_dropped"] == 28 and cdc.held >= 240


# ---- point 7: STOP and VENT first, bounded queues ----------------------------------

def flood(rng, r, n_bytes, owner_share):
    """Garbage, the owner's commands (fills that would drive chambers up) and another
    session's, mixed."""
    out = bytearray()
    while len(out) < n_bytes:
        u = rng.random()
        if u < owner_share:
            ch = rng.choice((1, 5, 6))
            out += r.frame(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=33000)
        elif u < owner_share + 0.1:
            out += r.frame(P.HEARTBEAT, session=r.session ^ 0x5A5A)
        else:
            out += bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 40)))
    return bytes(out)


@settings(SMALL, max_examples=8)
@given(seed=st.integers(0, 2 ** 16), before=st.integers(0, 12000), after=st.integers(0, 4000),
       rate=st.integers(300, 4096), owner=st.floats(0.0, 0.9), vent=st.booleans())
def test_stop_or_vent_in_a_flood_acts_within_two_ticks_of_its_last_byte(
        seed, before, after, rate, owner, vent):
    """`before` bytes of flood, STOP (or VENT) from the owner, `after` bytes more, all
    sent at `rate` bytes a tick (the board takes at most BOARD_BUF ahead of what it
    has read): within 2 ticks of the STOP's last byte every pin
    is off (VENT: nothing fills; what follows it holds no fill of the owner's, which
    would be a later command, run in its turn), however deep the flood."""
    rng = random.Random(seed)
    r = Rig()
    r.open_session()
    r.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=25000)
    r.step(30, heartbeat=True)
    r.seq += 1
    key = (r.frame(P.SET_GAIT, gait=gaits.VENT, height_mm=0) if vent
           else r.frame(P.STOP))
    key_seq = r.seq
    head = flood(rng, r, before, owner) + b"\x00"
    data = head + key + flood(rng, r, after, 0.0 if vent else owner)
    end = len(head) + len(key)
    sent = 0
    arrived = None
    for k in range(len(data) // min(rate, BOARD_BUF) + 40):
        # the board's input holds what a Pico's USB buffers hold; past that the host
        # waits (USB flow control), or a server's bounded queue drops (sim2d/serve.py)
        room = max(0, BOARD_BUF - len(r.tw.link.to_board))
        chunk = data[sent:sent + min(rate, room)]
        r.tw.link.to_board += chunk
        sent += len(chunk)
        if arrived is None and sent >= end:
            arrived = len(r.pins)        # the STOP's last byte is in the board's input
        r.step()
        if arrived is not None and len(r.pins) >= arrived + 2:
            break
    settled = r.pins[arrived + 1:arrived + 2]
    assert settled, "the flood ran out before two ticks after the STOP"
    if vent:
        assert not filling(settled[0]), settled
    else:
        assert all_off(settled[0]), settled
    assert max(r.peak_kpa) <= r.limit_kpa + 2.0
    rep = r.reply(key_seq)
    assert rep is not None and rep["type"] == "ack"
    # the queue stayed bounded: what the flood's commands did not get to run is counted
    r.step(12)
    tel = r.telemetry()[-1]
    assert tel["rx_max"] <= 1024


def test_the_twin_servers_input_queue_is_bounded_and_drops_the_oldest():
    from sorx.sim2d.serve import IN_LIMIT, InputQueue
    q = InputQueue()
    q.put(b"a" * (IN_LIMIT - 1))
    q.put(b"bc")
    assert len(q) == IN_LIMIT and q.dropped == 1 and q.buf[:1] == b"a"
    q.put(b"z" * (3 * IN_LIMIT))
    assert len(q) == IN_LIMIT and q.dropped == 1 + 3 * IN_LIMIT
    assert q.take(10) == b"z" * 10 and len(q) == IN_LIMIT - 10


def test_the_twin_server_passes_a_stop_after_a_flood_within_a_few_ticks():
    """`sorx sim serve`'s loop with a client that floods 200 kB and then sends STOP:
    the server's queue keeps the newest 4 kB, so the board has every pin off a few
    ticks after the STOP was sent (unbounded, it waited behind the whole flood: 3000
    ticks of the board's reading). Counted from the first tick after the client's
    sendall of the STOP returned (its bytes were on the socket by then), so that a
    loaded machine holding the client's thread back adds nothing; a board off before
    that tick passes."""
    import socket
    import threading
    from sorx.sim2d import serve as S
    dev = S.FirmwareTwin()
    S.wait_until_up(dev)
    addr = {}
    ready = threading.Event()
    state = {"k": 0, "off_at": None, "done_at": None}
    hal = dev.twin.hal
    write = hal.write_actuators
    last = {"pins": (bytes(16), bytes(6))}

    def recorded(valves, pumps):
        last["pins"] = (bytes(valves), bytes(pumps))
        write(valves, pumps)
    hal.write_actuators = recorded

    def each_step(device):
        state["k"] += 1
        if device.twin.firmware.stopped and all_off(last["pins"]) and state["off_at"] is None:
            state["off_at"] = state["k"]
        if state.get("done") and state["done_at"] is None:
            state["done_at"] = state["k"]

    def on_listen(host, port):
        addr["a"] = (host, port)
        ready.set()

    def client():
        ready.wait(30)
        c = socket.create_connection(addr["a"])
        c.sendall(M.encode(P.HELLO, 1, take=True))
        c.sendall(M.encode(P.SET_CHANNEL, 2, 1, channel=5, mode=PRESSURIZE, desired_pa=20000))
        rng = random.Random(1)
        c.sendall(bytes(rng.getrandbits(8) | 1 for _ in range(200000)) + b"\x00")
        c.sendall(M.encode(P.STOP, 3, 1))
        state["done"] = True      # the STOP is on the socket
        finished.wait(60)         # open until the end: a close would reset unread bytes
        c.close()

    finished = threading.Event()
    t = threading.Thread(target=client, daemon=True)
    t.start()
    try:
        S.serve(dev, realtime=False, on_listen=on_listen, each_step=each_step,
                stop=lambda: state["off_at"] is not None or (
                    state["done_at"] is not None and state["k"] > state["done_at"] + 2000))
    finally:
        finished.set()
        t.join(30)
    assert state["off_at"] is not None, ("STOP never reached the board", state)
    assert state["done_at"] is None or state["off_at"] - state["done_at"] <= 8, state


# ---- issue 22 point 6: a session owns the board ------------------------------------

def test_a_watcher_after_a_dead_host_cannot_keep_its_walk_going():
    """Host A walks and dies; 200 ms later a watcher asks who the board is (HELLO
    without take) and heartbeats as an old one did: the board still ends A's walk at
    A's link timeout, and vents."""
    r = Rig()
    r.open_session()
    walk = r.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    r.step(100, heartbeat=True)
    assert r.reply(walk)["type"] == "ack" and r.telemetry()[-1]["state"] == 2
    last_a = len(r.pins) - (r.tw.ticks % 10)               # A's last heartbeat
    r.step(20)                                             # A is dead
    r.send(P.HELLO, session=0, take=False)
    for _ in range(40):
        r.send(P.HEARTBEAT, session=0)                     # a watcher's, not A's
        r.send(P.HEARTBEAT, session=r.session + 1)         # a guessed session
        r.step(10)
    tel = {t["ticks"]: t for t in r.telemetry()}
    lost = [t for t in r.telemetry() if t["link_lost"]]
    assert lost and lost[0]["state"] != 2
    assert lost[0]["ticks"] <= tel[max(tel)]["ticks"] - (len(r.pins) - last_a) + 62
    assert all(t["state"] != 2 and t["link_lost"] for t in r.telemetry()
               if t["ticks"] >= lost[0]["ticks"])         # never walks again
    assert r.telemetry()[-1]["foreign"] >= 80
    assert max(abs(p) for p in r.tw.plant.pressure_kpa) < 3.0   # vented


def test_a_new_session_vents_and_drops_the_old_ones_walk_first():
    r = Rig()
    r.open_session()
    a = r.session
    r.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    # 105 ticks: at most other phases of the walk, the vent that follows from vacuum
    # opens a fill path with its pump on above -0.5 kPa (the chamber reaches +2.5 kPa),
    # which `inflating` counts: sorx.pressure_control's vent, not the session's logic
    r.step(105, heartbeat=True)
    assert filling(r.pins[-1]) or r.telemetry()[-1]["state"] == 2
    v = r.open_session()                                  # host B, 10 ms later
    assert v["session"] != a and r.session == v["session"]
    r.step(2)
    assert not inflating(r.pins[-1], r.kpa[-1])           # A's walk is over: venting
    assert r.telemetry()[-1]["state"] in (2, 3)
    late = r.send(P.SET_GAIT, session=a, gait=gaits.WALK, height_mm=132)
    for _ in range(60):
        r.send(P.HEARTBEAT, session=a)                    # A's heartbeats keep nothing
        r.step(1)
    assert REASONS[r.reply(late)["reason"]] == "not_owner"
    assert not any(inflating(p, k) for p, k in zip(r.pins[-62:], r.kpa[-62:]))
    assert all(t["state"] != 2 for t in r.telemetry()[-6:])
    mine = r.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=10000)
    r.step(5, heartbeat=True)
    assert r.reply(mine)["type"] == "ack"                 # B commands


def test_board_watch_sends_nothing_that_keeps_a_gait_alive(monkeypatch):
    """`sorx board watch` opens no session and sends no heartbeat."""
    from click.testing import CliRunner
    from sorx.desktop import link as L
    from sorx.desktop.cli import cli
    sent = []
    real = L.Link.send

    def record(self, msg_type, **fields):
        sent.append((msg_type, self.session, fields))
        return real(self, msg_type, **fields)
    monkeypatch.setattr(L.Link, "send", record)
    res = CliRunner().invoke(cli, ["board", "--port", "sim://?speed=20", "watch",
                                    "--duration", "0.3"])
    assert res.exit_code == 0, res.output
    assert all(t != P.HEARTBEAT and not f.get("take") for t, s, f in sent), sent
