"""Deployment plans, the host link over pyserial's sim:// (the twin running the board's
own firmware), the `sorx board` commands, and the MicroPython HAL's conversions."""
import json
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from sorx import protocol as P
from sorx.desktop import deploy
from sorx.desktop.cli import cli
from sorx.desktop.link import Link, LinkError
from sorx.safety import INVALID_PA

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("form", [[], ["--source"]])
def test_dry_run_lists_every_board_file_and_touches_nothing(form):
    """MicroPython's libraries go as .mpy unless --source; the entry points, the
    package's __init__ and the data files go as they are."""
    r = CliRunner().invoke(cli, ["deploy", "--dry-run"] + form)
    assert r.exit_code == 0, r.output
    ext = ".py" if form else ".mpy"
    assert ("compiled with mpy-cross" in r.output) == (not form)
    for name in ("core", "firmware", "protocol"):
        assert "/lib/sorx/%s%s " % (name, ext) in r.output
    for name in ("/lib/sorx/calibration.json", "/lib/sorx/__init__.py", "/main.py",
                 "/boot.py", "/board.json", "/hal_machine" + ext, "/ads1115" + ext,
                 "/maintenance" + ext, "/fast_codec" + ext):
        assert name + " " in r.output, name
    assert "code.py" not in r.output and "hal_circuitpython" not in r.output
    # the core's host-side modules, which no entry point imports, stay off the board
    for name in ("paths", "trackers", "tracking", "scenarios"):
        assert "/lib/sorx/%s." % name not in r.output


def test_the_plan_is_what_the_entry_points_import(tmp_path):
    """Every module the plan ships is imported from main.py or boot.py (through
    others); every shared module the firmware imports is shipped."""
    files = deploy.plan("pico_ads1115")
    mods = {deploy.module_of(d): s for s, d in files if deploy.module_of(d)}
    reached = set()
    for m, src in mods.items():
        reached |= deploy.imports(src, m, src.endswith("__init__.py"))
    assert set(mods) - {"main", "boot"} <= reached
    for m in ("sorx", "sorx.core", "sorx.firmware", "sorx.messages", "sorx.safety",
              "board_config", "usb_stream", "fast_codec"):
        assert m in mods
    # relative imports resolve inside the package, an __init__ against itself
    (tmp_path / "m.py").write_text("from . import a\nfrom .b import c\n"
                                   "def f():\n    import x.y\n")
    assert deploy.imports(str(tmp_path / "m.py"), "p.q.m") == \
        {"p", "p.q", "p.q.a", "p.q.b", "p.q.b.c", "x", "x.y"}
    assert deploy.imports(str(tmp_path / "m.py"), "p", package=True) >= {"p.a", "p.b.c"}


def test_stage_writes_exactly_the_planned_tree(tmp_path):
    r = CliRunner().invoke(cli, ["deploy", "--dry-run", "--stage", str(tmp_path / "t")])
    assert r.exit_code == 0, r.output
    written = sorted(str(p.relative_to(tmp_path / "t")).replace("\\", "/")
                     for p in (tmp_path / "t").rglob("*") if p.is_file())
    assert written == sorted(d for _, d in deploy.plan("pico_ads1115", compile_=True))
    r = CliRunner().invoke(cli, ["deploy", "--stage", str(tmp_path / "u"), "--port", "x"])
    assert r.exit_code == 2 and "--dry-run" in r.output


def test_compile_and_circuitpython_plans():
    files = deploy.plan("esp32s3", compile_=True)
    dsts = [d for _, d in files]
    assert "lib/sorx/core.mpy" in dsts and "main.py" in dsts and "boot.py" in dsts
    cp = [d for _, d in deploy.plan("feather_rp2040_cp", runtime="circuitpython")]
    assert "code.py" in cp and "main.py" not in cp and "hal_circuitpython.py" in cp
    with pytest.raises(ValueError, match="no board"):
        deploy.plan("toaster")
    r = CliRunner().invoke(cli, ["deploy"])
    assert r.exit_code == 2 and "--port" in r.output


def test_compiled_files_are_real_mpy(tmp_path):
    src = str(REPO / "shared" / "core.py")
    out = deploy.compile_to(src, str(tmp_path))
    assert Path(out).read_bytes()[:1] == b"M"          # the .mpy magic


def test_a_deploy_removes_the_other_form_of_each_module():
    # MicroPython imports x.py before x.mpy: a source deploy's leftovers would shadow
    # a compiled deploy's modules, and the other way round
    compiled = deploy.plan("pico_ads1115", compile_=True)
    gone = deploy.stale(compiled)
    assert "lib/sorx/core.py" in gone and "hal_machine.py" in gone
    assert not {d for _, d in compiled} & set(gone)
    assert "lib/sorx/core.mpy" in deploy.stale(deploy.plan("pico_ads1115"))


@pytest.mark.parametrize("deflate", [True, False])
def test_board_file_writes_rebuild_each_file_in_few_execs(deflate):
    """The writes a deploy sends, run by the board's own writer (PREPARE's _w, here in
    CPython with zlib standing in for MicroPython's deflate): every file exact, in
    exec blocks of at most EXEC_TEXT."""
    import io
    import random
    import types
    import zlib
    from sorx.desktop import board_files as BF
    rnd = random.Random(3)
    files = {"/a.mpy": bytes(rnd.randrange(256) for _ in range(2 * BF.RAW_CHUNK + 5)),
             "/lib/b.json": b'{"k": 1}' * 2000, "/e.py": b"",
             "/c.py": b"x" * BF.RAW_CHUNK}
    calls = []
    for p, d in files.items():
        calls += BF.write_calls(p, d, deflate)
    texts = BF.blocks(calls)
    assert all(len(t) <= BF.EXEC_TEXT for t in texts) and len(texts) < len(calls)
    written = {}

    class F(io.BytesIO):
        def __init__(self, p, m):
            super().__init__()
            self.p = p
            if m == "wb":
                written[p] = b""

        def close(self):
            if not self.closed:
                written[self.p] += self.getvalue()
            super().close()

    def inflate(stream, _fmt, wbits):
        return io.BytesIO(zlib.decompress(stream.read(), -wbits))
    helper = BF.PREPARE.split("for _p in")[0] % BF.WBITS
    g = {"open": F, "__name__": "board"}
    fake = types.ModuleType("deflate")
    fake.DeflateIO, fake.RAW = inflate, 0
    sys.modules["deflate"] = fake
    try:
        exec(helper, g)
        for t in texts:
            exec(t, g)
    finally:
        del sys.modules["deflate"]
    assert written == files


def test_link_over_sim_url_speaks_the_boards_protocol():
    link = Link("sim://?seed=2&lockstep=1")      # the board's time is not the wall's
    try:
        v = link.hello()
        assert v["tick_hz"] == 100 and v["n_channels"] == 8
        link.set_channel(3, 1, 20.0)
        with pytest.raises(LinkError, match="out_of_range"):
            link.set_channel(3, 1, 40.0)
        for _ in range(30):
            link.heartbeat()
            link.poll()
        t = link.telemetry
        assert t["state"] == 1 and t["modes"][2] == 1 and t["pressure_pa"][2] > 0
    finally:
        link.close()
    with pytest.raises(LinkError):
        Link("sim://?speed=-1")


def test_board_commands_on_the_twin():
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "hello"])
    assert r.exit_code == 0 and "protocol %d" % P.VERSION in r.output
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "gait", "walk",
                                 "--duration", "0.5"])
    assert r.exit_code == 0 and "walk" in r.output, r.output
    r = CliRunner().invoke(cli, ["board", "channel", "3", "pressurize", "40"])
    assert r.exit_code == 1 and "out_of_range" in r.output
    r = CliRunner().invoke(cli, ["board", "--port", "nosuch://x", "hello"])
    assert r.exit_code == 1 and "cannot open" in r.output


@pytest.fixture
def fake_machine(monkeypatch):
    monkeypatch.syspath_prepend(str(REPO / "tests" / "mpfakes"))
    monkeypatch.syspath_prepend(str(REPO / "device"))
    for m in ("machine", "hal_machine", "board_config", "ads1115", "pressure_sensors"):
        sys.modules.pop(m, None)
    import machine
    yield machine
    for m in ("machine", "hal_machine", "board_config", "ads1115", "pressure_sensors"):
        sys.modules.pop(m, None)


def test_machine_hal_converts_counts_to_pascals_and_flags_rails(fake_machine):
    import board_config
    import hal_machine
    cfg = board_config.load(str(REPO / "device" / "boards" / "esp32s3.json"))
    hal = hal_machine.MachineHAL(cfg)
    assert all(fake_machine.PINS[p].level == 0 for p in cfg["valves"] + cfg["pumps"])
    mid = 24824                                            # 1.25 V: the file's zero_v
    for pin in cfg["sensors"]["pins"]:
        fake_machine.ADC.COUNTS[pin] = mid
    hal.zero(4, lambda ms: None)
    out = [0] * 8
    hal.read_pressures_pa(out)
    assert out == [0] * 8                                  # zeroed at atmosphere
    pin0 = cfg["sensors"]["pins"][0]
    fake_machine.ADC.COUNTS[pin0] = mid + 1000             # 1000 counts of 3.3 V / 65535
    hal.read_pressures_pa(out)
    expect = 1000 * 3.3 / 65535 * 50.0 * 1000              # at 50 kPa/V
    assert out[0] == pytest.approx(expect, rel=0.01)
    fake_machine.ADC.COUNTS[pin0] = 10                     # at the rail
    hal.read_pressures_pa(out)
    assert out[0] == INVALID_PA
    hal.write_actuators(bytearray([1] + [0] * 15), bytearray(6))
    assert fake_machine.PINS[cfg["valves"][0]].level == 1


def test_board_files_are_checked(tmp_path, fake_machine):
    import board_config
    bad = json.loads((REPO / "device" / "boards" / "esp32s3.json").read_text())
    bad["pumps"] = bad["pumps"][:5]
    f = tmp_path / "b.json"
    f.write_text(json.dumps(bad))
    with pytest.raises(board_config.BoardError, match="6 pumps"):
        board_config.load(str(f))
    bad["pumps"] = [bad["valves"][0]] + bad["pumps"][1:] + [99]
    f.write_text(json.dumps(bad))
    with pytest.raises(board_config.BoardError, match="used twice"):
        board_config.load(str(f))
    # a pump on a sensor's analog pin, a valve on the sensors' I2C bus: refused
    bad = json.loads((REPO / "device" / "boards" / "esp32s3.json").read_text())
    bad["pumps"][5] = bad["sensors"]["pins"][7]
    f.write_text(json.dumps(bad))
    with pytest.raises(board_config.BoardError,
                       match=r"pin %d is used twice \(pumps and sensors.pins\)"
                       % bad["pumps"][5]):
        board_config.load(str(f))
    bad = json.loads((REPO / "device" / "boards" / "pico_ads1115.json").read_text())
    bad["sensors"]["i2c"]["scl"] = bad["valves"][3]
    f.write_text(json.dumps(bad))
    with pytest.raises(board_config.BoardError, match=r"\(valves and sensors.i2c.scl\)"):
        board_config.load(str(f))
    del bad["sensors"]["i2c"]["sda"], bad["sensors"]["i2c"]["scl"]
    bad["valves"][0] = 0                       # machine.I2C's default SDA
    f.write_text(json.dumps(bad))
    with pytest.raises(board_config.BoardError, match=r"pin 0 is used twice"):
        board_config.load(str(f))
    text = (REPO / "device" / "boards" / "pico_ads1115.json").read_text()
    f.write_text(text.replace("{", '{"pumps": [], ', 1))    # "pumps" twice: refused
    with pytest.raises(board_config.BoardError, match="key 'pumps' appears twice"):
        board_config.load(str(f))
    for name in ("pico_ads1115", "esp32s3", "feather_rp2040_cp"):
        board_config.load(str(REPO / "device" / "boards" / (name + ".json")))


CHIP0 = ("sensors", "chips", 0)


@pytest.mark.parametrize("where, value, says", [
    (CHIP0 + ("channels", 3), "4", "channels must be integers 1-8, got '4'"),
    (CHIP0 + ("channels", 3), None, "channels must be integers 1-8, got None"),
    (CHIP0 + ("channels", 3), 1.0, "channels must be integers 1-8, got 1.0"),
    (CHIP0 + ("channels", 3), True, "channels must be integers 1-8, got True"),
    (CHIP0 + ("addr",), 999, "addr must be a distinct 7-bit I2C address in [8, 119]"),
    (CHIP0 + ("addr",), True, "addr must be a distinct 7-bit I2C address in [8, 119]"),
    (CHIP0 + ("addr",), 73, "got 73"),                      # both chips at one address
    (("transfer", "kpa_per_volt"), -25.0, "kpa_per_volt must be a number in (0, 1000] kPa/V"),
    (("pumps_in",), [0, 0, 1, 1, 2, 2, 2, 2], "unknown key pumps_in (known here: valves,"),
    (("sensors", "i2c", "frq"), 100000, "unknown key sensors.i2c.frq"),
    (CHIP0 + ("adr",), 72, "unknown key sensors.chips.adr"),
    (("transfer", "zero", ), 2.0, "unknown key transfer.zero "),
    (("valves", 0), -1, "valves holds -1, not a pin number or name"),
    (("rails_v",), [4.05, 0.05], "rails_v must be [low, high] V with 0 <= low"),
    (("rails_v",), [0.05, 9.0], "<= sensors.full_scale_v (4.096 V), got [0.05, 9.0]"),
    (("sensors", "i2c", "freq"), 1, "sensors.i2c.freq must be an integer in [50000, 1000000]"),
    (("sensors", "i2c", "timeout_us"), 10 ** 6, "timeout_us must be an integer in [100, 70000]"),
])
def test_a_bad_board_entry_is_one_line_and_deploys_nothing(tmp_path, where, value, says):
    """A misspelt key (its default would be used without a word), a chip channel that
    is not 1-8, two chips at one I2C address, a falling transfer, rails outside the
    ADC or an I2C clock no tick can wait for would misread or stop the board: refused,
    naming the key, before any copy."""
    bad = json.loads((REPO / "device" / "boards" / "pico_ads1115.json").read_text())
    node = bad
    for k in where[:-1]:
        node = node[k]
    node[where[-1]] = value
    f = tmp_path / "b.json"
    f.write_text(json.dumps(bad))
    r = CliRunner().invoke(cli, ["deploy", "--dry-run", "--board", str(f)])
    assert r.exit_code != 0 and r.exception is None or isinstance(r.exception, SystemExit)
    assert says in r.output and "Traceback" not in r.output, r.output
    assert len(r.output.strip().splitlines()) == 1, r.output
    assert "/main.py" not in r.output


def test_telemetry_reports_a_failed_sensor_as_no_reading():
    from sorx import messages as M
    from sorx.core import Core
    from sorx.firmware import Firmware
    from sorx.ticks import ManualClock
    from fake_hal import FakeHAL
    hal = FakeHAL()
    hal.readings_pa[4] = INVALID_PA
    clock = ManualClock()
    core = Core(hal, clock, command_timeout_ms=0)
    core.tick()
    enc = P.Encoder()
    n = M.fill_telemetry(enc, core, Firmware(core, None, clock))
    f = M.parse(P.TELEMETRY, 0, bytes(enc.body[P.HEADER:P.HEADER + n]))
    assert f["pressure_pa"][4] == M.NO_READING and f["faults"][4] == 2 and f["fault"]


def test_the_twin_runs_the_boards_firmware_and_vents_on_link_loss():
    """The twin as the firmware's plant: commands over the in-memory link, then silence."""
    from sorx import messages as M
    from sorx.sim2d.twin import Twin
    tw = Twin(seed=0, firmware=True)
    tw.link.to_board += M.encode(P.HELLO, 1, take=True)    # the twin's first session: 1
    tw.link.to_board += M.encode(P.SET_CHANNEL, 2, 1, channel=7, mode=1, desired_pa=25000)
    for k in range(150):                                 # 1.5 s with heartbeats
        if k % 10 == 0:
            tw.link.to_board += M.encode(P.HEARTBEAT, 3 + k, 1)
        tw.step()
    assert tw.plant.pressure_kpa[6] > 20.0
    tw.run(1.5)                                          # the host goes quiet
    assert tw.core.timed_out and tw.plant.pressure_kpa[6] < 3.0
    frames, _ = M.decode_all(bytes(tw.link.to_host))
    assert any(f["type"] == "telemetry" and f["link_lost"] for f in frames)


def test_deploy_ships_the_merged_checked_calibration_and_checks_the_board(tmp_path):
    part = tmp_path / "part.json"
    part.write_text(json.dumps({"gait": {"height_mm": 130.0}}))
    r = CliRunner().invoke(cli, ["--calibration", str(part), "deploy", "--dry-run", "--stage",
                                 str(tmp_path / "t")])
    assert r.exit_code == 0, r.output
    shipped = json.loads((tmp_path / "t" / "lib" / "sorx" / "calibration.json").read_text())
    assert shipped["gait"]["height_mm"] == 130.0 and "models" in shipped and "parts" in shipped
    from sorx import calibration
    assert calibration.Calibration(shipped).gait_height_mm == 130.0     # complete on its own
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"gait": {"heigth_mm": 130}}))
    r = CliRunner().invoke(cli, ["deploy", "--dry-run", "--calibration", str(bad)])
    assert r.exit_code == 1 and "gait.heigth_mm" in r.output
    cfg = json.loads((REPO / "device" / "boards" / "pico_ads1115.json").read_text())
    for change, words in ((lambda c: c.update(valves=c["valves"][:15]), "16 valves"),
                          (lambda c: c.update(pumps=[2] + c["pumps"][1:]), "used twice"),
                          (lambda c: c.pop("sensors"), "sensors is missing"),
                          (lambda c: c.update(tick_hz=0), "tick_hz"),
                          (lambda c: c.update(valves="2,3,4"), "valves must be a list"),
                          (lambda c: c.update(runtime="circuitpython"), "not micropython")):
        c = json.loads(json.dumps(cfg))
        change(c)
        f = tmp_path / "board.json"
        f.write_text(json.dumps(c))
        r = CliRunner().invoke(cli, ["deploy", "--dry-run", "--board", str(f)])
        assert r.exit_code == 1 and words in r.output, (words, r.output)
        assert "Traceback" not in r.output


class _Board:
    """A pyserial-like port whose 'board' acks what the test says, when it says."""

    def __init__(self):
        self.out = bytearray()
        self.sent = []
        self.in_waiting = 0
        self.auto = False          # answer every request at once

    def write(self, data):
        from sorx import messages as M
        frames = M.decode_all(bytes(data))[0]
        self.sent += frames
        if self.auto:
            for f in frames:
                self.ack(f["seq"], P.CLEAR_FAULT)

    def read(self, n):
        data, self.out = bytes(self.out), bytearray()
        return data

    def ack(self, seq, msg_type):
        from sorx import messages as M
        self.out += M.encode(P.ACK, 1, acked_seq=seq, acked_type=msg_type)

    def close(self):
        pass


def test_a_stale_reply_never_answers_a_later_request():
    link = Link.__new__(Link)                # the real Link on a scripted port
    link.port, link.decoder, link.seq = _Board(), P.Decoder(), 0
    link.telemetry, link.replies, link.pending, link.late, link.version = None, {}, {}, 0, None
    link.session = 5                         # a session already open
    from sorx.desktop.board_clock import BoardClock
    link.clock = BoardClock(timeout_s=0.05, ceiling_s=0.05)   # no telemetry: the ceiling
    with pytest.raises(LinkError, match="no answer"):
        link.request(P.CLEAR_FAULT, timeout_s=0.05, channel=1)      # seq 1: no reply
    link.port.ack(1, P.CLEAR_FAULT)                                   # ... it comes late
    link.seq = 0xFFFF                                                 # the next is seq 0,
    link.port.ack(0, P.SET_CHANNEL)                                   # a wrong-type ack
    with pytest.raises(LinkError, match="no answer"):
        link.request(P.CLEAR_FAULT, timeout_s=0.05, channel=2)
    assert link.late == 2 and link.replies == {} and link.pending == {}
    link.seq = 0                                                      # seq 1 again:
    link.port.auto = True                                             # answered fresh
    assert link.request(P.CLEAR_FAULT, timeout_s=0.2, channel=3)["type"] == "ack"


def test_the_named_calibration_reaches_the_twin_and_numbers_read_as_typed(tmp_path, monkeypatch):
    monkeypatch.delenv("SORX_CALIBRATION", raising=False)
    narrow = tmp_path / "narrow.json"
    narrow.write_text(json.dumps({"parts": {"extension": {"range_kpa": [-20, 15]}}}))
    r = CliRunner().invoke(cli, ["--calibration", str(narrow), "board", "--port", "sim://",
                                 "channel", "3", "pressurize", "20", "--duration", "0"])
    assert r.exit_code == 1 and "out_of_range" in r.output          # narrow's range, not 33
    monkeypatch.delenv("SORX_CALIBRATION", raising=False)
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "channel", "3",
                                 "depressurize", "-15", "--duration", "0.3"])
    assert r.exit_code == 0, r.output                                 # a negative target
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?sped=3", "hello"])
    assert r.exit_code == 1 and "no option sped" in r.output


def test_sim_at_speed_keeps_the_link_on_one_clock():
    # heartbeats at 10 Hz of the board's time, 50 ms of wall at 2x: the board, which
    # vents after 250 ms of wall without one, loses the link only if this process
    # stalls for 200 ms (at 5x, 80 ms did on a loaded machine)
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?speed=2", "gait", "walk",
                                 "--duration", "2"])
    assert r.exit_code == 0 and "walk" in r.output and "LINK-LOST" not in r.output, r.output


def test_ctrl_c_during_a_gait_vents_then_exits_130(monkeypatch):
    from sorx.desktop.commands import cmd_board
    sent = []
    real = Link.set_gait

    def record(self, name, *a, **k):
        sent.append(name)
        return real(self, name, *a, **k)
    monkeypatch.setattr(Link, "set_gait", record)
    calls = []

    def sleep(s):
        calls.append(s)
        if len(calls) == 5:
            raise KeyboardInterrupt
    monkeypatch.setattr(cmd_board.time, "sleep", sleep)
    r = CliRunner().invoke(cli, ["board", "--port", "sim://", "gait", "walk", "--duration", "60"])
    assert r.exit_code == 130 and sent == ["walk", "vent"]
    assert "Traceback" not in r.output


def test_watch_prints_every_frame_labelled_and_writes_csv_and_json(tmp_path):
    import csv
    out = tmp_path / "t.csv"
    r = CliRunner().invoke(cli, ["board", "--port", "sim://", "watch", "--duration", "2",
                                 "--csv", str(out)])
    assert r.exit_code == 0, r.output
    assert r.output.splitlines()[0].split()[:4] == ["tick", "state", "gait", "seg"]
    rows = list(csv.DictReader(out.open()))
    assert 15 <= len(rows) <= 22                      # the board's 10 Hz, every frame
    assert rows[0]["mode3"] == "off" and rows[0]["fault3"] == "none" and "p8_kpa" in rows[0]
    r = CliRunner().invoke(cli, ["board", "--port", "sim://", "watch", "--duration", "0.5",
                                 "--json"])
    first = json.loads(r.output.splitlines()[0])
    assert first["state"] == "idle" and isinstance(first["p1_kpa"], float)
    assert any(json.loads(l)["tick_us"] > 0 for l in r.output.splitlines())  # real timing


def test_sim_serve_twin_is_a_serial_device_on_tcp(tmp_path):
    """`sorx sim serve --board twin` in its own process; `sorx board` over socket://,
    twice in a row (a reconnect is a new session of the same robot)."""
    import re
    import subprocess
    import time
    import tree_import
    err = open(tmp_path / "serve.err", "w+")
    proc = subprocess.Popen(tree_import.command("sim", "serve", "--board", "twin",
                                                "--listen", "127.0.0.1:0"),
                            stdout=subprocess.DEVNULL, stderr=err)
    try:
        url = None
        for _ in range(200):
            err.seek(0)
            m = re.search(r"listening on (socket://127\.0\.0\.1:\d+)", err.read())
            if m:
                url = m.group(1)
                break
            time.sleep(0.05)
        assert url, open(tmp_path / "serve.err").read()
        for _ in range(2):
            r = subprocess.run(tree_import.command("board", "--port", url, "hello"),
                               capture_output=True, text=True, timeout=60)
            assert r.returncode == 0 and "protocol %d" % P.VERSION in r.stdout, r.stderr
        r = subprocess.run(tree_import.command("board", "--port", url, "channel", "7",
                                               "pressurize", "20", "--duration", "2"),
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        kpa = [float(line.split("kPa [")[1].split()[6]) for line in r.stdout.splitlines()
               if "kPa [" in line]
        assert kpa and max(kpa) > 15.0
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_board_clear_says_when_there_was_no_fault_to_clear(monkeypatch):
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "clear", "0"])
    assert r.exit_code == 0 and r.output.strip() == "no loop fault to clear", r.output
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "clear", "3"])
    assert r.exit_code == 0 and r.output.strip() == "channel 3 has no fault to clear"
    # a channel whose fault latched and whose cause is gone is cleared
    from sorx.desktop.commands import cmd_board
    from sorx.safety import FAULT_OVER_LIMIT

    class Faulted(Link):
        def __init__(self, url):
            Link.__init__(self, url)
            self.port.twin.core.safety.fault[2] = FAULT_OVER_LIMIT
    monkeypatch.setattr(cmd_board, "Link", Faulted)
    r = CliRunner().invoke(cli, ["board", "--port", "sim://?lockstep=1", "clear", "3"])
    assert r.exit_code == 0 and r.output.strip() == "channel 3 cleared", r.output


@pytest.mark.parametrize("url, message", [
    ("sim://?seed=1&seed=2", "option seed given 2 times"),
    ("sim://?lockstep=1&lockstep=0", "option lockstep given 2 times"),
    ("sim://?seed=", "seed (int)"),
    ("sim://?seed=1&&speed=2", "cannot read the options"),
    ("sim://?colour=red", "has no option colour"),
])
def test_a_sim_port_refuses_a_repeated_blank_or_unknown_option_in_one_line(url, message):
    """A twin is not opened on an option it cannot honour (the last of two, a blank)."""
    import serial
    from serial.serialutil import SerialException
    import re
    with pytest.raises(SerialException, match=re.escape(message)) as e:
        serial.serial_for_url(url)
    assert "\n" not in str(e.value)
