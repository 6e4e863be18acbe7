"""The exact firmware a lab flashes -- the stock MicroPython build for the Pico booting
what `sorx deploy --stage` writes -- on an emulated RP2040 (rp2040js, Node) with the
twin as its plant: GPIO drive the twin's valves and pumps, two emulated ADS1115s
answer with the twin's chambers, USB CDC is the serial link. Skipped only where Node
is absent."""
import shutil

import pytest

from sorx import gaits, messages as M, protocol as P
from sorx.pressure_control import PRESSURIZE
from sorx.safety import FAULT_SENSOR

pytestmark = [pytest.mark.pico,
              pytest.mark.skipif(shutil.which("node") is None,
                                 reason="the emulated Pico needs Node.js (not on PATH)")]

BOOT_VENT_S = 0.3


class Host:
    """A scripted host on the emulated Pico's USB CDC, in twin ticks (10 ms)."""

    def __init__(self, seed=0):
        from sorx.desktop.deploy import staged_tree
        from sorx.sim2d.pico.twin_board import PicoTwin
        tree, _ = staged_tree(overrides={"boot_vent_s": BOOT_VENT_S})
        self.pt = PicoTwin(tree, seed=seed)
        self.dec = P.Decoder()
        self.frames = []
        self.text = bytearray()
        self.levels = []          # per tick: the board's pin levels (valves, pumps)
        self.seq = 0

    def send(self, msg_type, **fields):
        self.seq += 1
        self.pt.write(M.encode(msg_type, self.seq, **fields))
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
                    self.frames.append(M.parse(self.dec.msg_type, self.dec.seq,
                                               bytes(self.dec.payload[:self.dec.n_payload])))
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
        """Until the firmware's first telemetry (it imports the core from source)."""
        n = self.run(800, heartbeat=False, until=lambda h: h.telemetry())
        assert self.telemetry(), "no telemetry within 8 s of emulated time"
        return n


@pytest.fixture
def host():
    h = Host()
    yield h
    h.pt.close()


def walk_from(h):
    walk = [t for t in h.telemetry() if t["state"] == 2]
    return walk[0]["ticks"] if walk else 1 << 30


def test_boot_hello_channel_link_loss_and_a_locked_walk(host):
    host.boot()
    # boot vented every chamber: each depressurize valve pin was high, no pressurize one
    dep = [any(lv[2 * ch + 1] for lv in host.levels) for ch in range(8)]
    pre = [any(lv[2 * ch] for lv in host.levels) for ch in range(8)]
    assert all(dep) and not any(pre)
    v = host.send(P.HELLO)
    ok = host.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    host.run(150)
    version = [f for f in host.frames if f["type"] == "version"]
    assert version and version[0]["version"] == P.VERSION and version[0]["n_channels"] == 8
    assert host.reply(ok)["type"] == "ack" and v
    plant = host.pt.twin.plant.pressure_kpa
    assert 15.0 < plant[2] < 25.0                       # the twin's chamber followed
    last = host.telemetry()[-1]
    assert abs(last["pressure_pa"][2] / 1000.0 - plant[2]) < 2.0   # read over I2C
    # link loss: no host frame for 500 ms -> the board vents, in emulated time
    seen = len(host.telemetry())
    host.run(150, heartbeat=False)
    lost = [t for t in host.telemetry()[seen:] if t["link_lost"]]
    assert lost and lost[0]["ticks"] - host.telemetry()[seen]["ticks"] <= 62
    assert abs(host.pt.twin.plant.pressure_kpa[2]) < 2.0 and not any(host.levels[-1])
    # a walking gait, 1000 board ticks under heap_lock: no loop error, the heap never
    # moves (the emulated Pico overruns some ticks, so it takes more twin ticks)
    g = host.send(P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    host.run(1600, until=lambda h: h.telemetry()[-1]["ticks"] - walk_from(h) >= 1000)
    assert host.reply(g)["type"] == "ack"
    walk = [t for t in host.telemetry() if t["state"] == 2]
    assert walk[-1]["ticks"] - walk[0]["ticks"] >= 1000 and walk[-1]["cycles"] >= 1
    assert all(t["loop_errors"] == 0 for t in walk)
    assert len({t["heap_free"] for t in walk[2:]}) == 1
    assert max(t["pressure_pa"][2] for t in walk) > 15000        # tripod A extended


def test_stop_leaves_every_pin_low_and_the_repl_reachable(host):
    host.boot()
    host.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    host.run(80)
    stop = host.send(P.STOP)
    late = host.send(P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=20000)
    host.run(600, heartbeat=False, until=lambda h: b"REPL is free" in h.text)
    assert host.reply(stop)["type"] == "ack"
    assert host.reply(late)["reason"] == 12                     # stopping
    assert host.pt.board.resets == 1                             # it reset itself ...
    assert b"stopped for maintenance" in host.text               # ... into maintenance
    host.pt.write(b"\r\nprint(6 * 7)\r\n")
    host.run(100, heartbeat=False, until=lambda h: b"42" in h.text)
    assert b"42" in host.text                                    # the REPL answers
    assert not any(host.levels[-1])


def test_a_sensor_bus_that_stops_answering_leaves_every_pin_low(host):
    # first: a host already talking while main.py imports (its frames hold 0x03, which
    # interrupted the boot before main.py turned Ctrl-C off from its first line)
    host.run(80, heartbeat=False)
    frame = M.encode(P.HELLO, 3)
    assert 3 in frame
    host.pt.write(frame * 4)
    host.boot()
    assert b"KeyboardInterrupt" not in host.text
    host.send(P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    host.run(60)
    assert any(lv[4] for lv in host.levels[-50:])                # pressurizing
    host.pt.board.i2c_alive(False)
    host.run(40)
    assert not any(any(lv) for lv in host.levels[-25:])          # within 150 ms
    last = host.telemetry()[-1]
    assert last["faults"] == [FAULT_SENSOR] * 8 and last["loop_errors"] == 0
    assert last["ticks"] - host.telemetry()[-3]["ticks"] == 20   # still ticking at 100 Hz


def _serve(board, tmp_path, *extra):
    """`sorx sim serve` as its own process on a free loopback port: (proc, url)."""
    import re
    import subprocess
    import time
    err = open(tmp_path / "serve.err", "w+")
    import tree_import
    proc = subprocess.Popen(tree_import.command("sim", "serve", "--board", board,
                                                "--listen", "127.0.0.1:0", *extra),
                            stdout=subprocess.DEVNULL, stderr=err)
    end = time.monotonic() + 120
    while time.monotonic() < end:
        err.seek(0)
        m = re.search(r"listening on (socket://127\.0\.0\.1:\d+)", err.read())
        if m:
            return proc, m.group(1)
        assert proc.poll() is None, open(tmp_path / "serve.err").read()
        time.sleep(0.2)
    proc.kill()
    raise AssertionError("sorx sim serve did not listen")


def _sorx(*args):
    import subprocess
    import tree_import
    return subprocess.run(tree_import.command(*args), capture_output=True, text=True,
                          timeout=120)


def test_sorx_board_drives_the_emulated_pico_over_tcp(tmp_path):
    proc, url = _serve("pico", tmp_path)
    try:
        r = _sorx("board", "--port", url, "hello")
        assert r.returncode == 0 and "protocol %d" % P.VERSION in r.stdout, r.stderr
        r = _sorx("board", "--port", url, "channel", "3", "pressurize", "20", "--duration", "4")
        assert r.returncode == 0, r.stderr
        kpa = [float(line.split("kPa [")[1].split()[2]) for line in r.stdout.splitlines()
               if "kPa [" in line]
        assert kpa and max(kpa) > 15.0                    # the twin's chamber, over I2C
        r = _sorx("board", "--port", url, "channel", "3", "pressurize", "40")
        assert r.returncode == 1 and "out_of_range" in r.stdout + r.stderr
    finally:
        proc.terminate()
        proc.wait(timeout=10)
