"""`sorx deploy` end to end on the emulated Pico, whose flash writes (the bootrom's
erase and program, served by the bridge) and outlives resets: `sorx sim serve --board
pico --flash IMG` serves it over TCP, `sorx deploy --port socket://...` writes to it
through mpremote, and the image it writes back is read on the host with littlefs.

One board for the module (the emulator is slow), in order: its flash starts blank
(IMG absent: all 0xFF), so MicroPython formats it on the first boot; the first
deploy (--compile: what main.py and boot.py import) fills it, every file is on the
image written back at the deploy's closing reset, and the deployed firmware answers
HELLO and `sorx board`'s commands over TCP; the STOP flag's file form is set,
survives a reset and is taken, on the board's own file system (a stale protocol.py is
left beside protocol.mpy meanwhile); a deploy right after (its STOP, then mpremote)
copies only the one changed file and removes the stale one."""
import json
import os
import re
import shutil
import subprocess
import sys
import time

import pytest

pytestmark = [pytest.mark.pico, pytest.mark.xdist_group("pico_deploy"),
              pytest.mark.skipif(shutil.which("node") is None,
                                 reason="the emulated Pico needs Node.js (not on PATH)")]

BOARD = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                     "device", "boards", "pico_ads1115.json")
STALE = "lib/sorx/protocol.py"              # beside protocol.mpy: the redeploy removes it
PATIENCE_S = 600                            # a generous bound, never a pacing


def _until(what, fn, timeout_s=PATIENCE_S, every_s=0.2):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        r = fn()
        if r:
            return r
        time.sleep(every_s)
    raise AssertionError("gave up waiting for %s" % what)


def _sorx(*args):
    import tree_import
    return subprocess.run(tree_import.command(*args), capture_output=True, text=True,
                          timeout=PATIENCE_S)


def _mpremote(url, *args):
    r = subprocess.run([sys.executable, "-m", "mpremote", "connect", url] + list(args),
                       capture_output=True, text=True, timeout=PATIENCE_S)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def _tree(root):
    out = {}
    for dirpath, _dirs, names in os.walk(root):
        for n in names:
            p = os.path.join(dirpath, n)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root).replace(os.sep, "/")] = f.read()
    return out


def _image(path):
    from sorx.sim2d.pico import image
    with open(path, "rb") as f:
        return image.files(f.read())


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(url, image path, board file, staged tree): `sorx sim serve --board pico` with a
    blank flash (the image file absent), and the tree a compiled deploy puts on it."""
    from sorx.desktop import deploy
    tmp = tmp_path_factory.mktemp("pico-deploy")
    with open(BOARD) as f:
        cfg = json.load(f)
    cfg["boot_vent_s"] = 0.3
    board = str(tmp / "board.json")
    with open(board, "w") as f:
        json.dump(cfg, f)
    staged = str(tmp / "staged")
    deploy.stage_tree(staged, board, compile_=True)
    img = str(tmp / "flash.img")
    import tree_import
    err = open(tmp / "serve.err", "w+")
    proc = subprocess.Popen(tree_import.command(
        "sim", "serve", "--board", "pico", "--board-file", board, "--flash", img,
        "--listen", "127.0.0.1:0"), stdout=subprocess.DEVNULL, stderr=err)

    def listening():
        err.seek(0)
        m = re.search(r"listening on (socket://127\.0\.0\.1:\d+)", err.read())
        assert proc.poll() is None, open(tmp / "serve.err").read()
        return m and m.group(1)
    try:
        yield _until("sorx sim serve to listen", listening), img, board, staged
    finally:
        proc.terminate()
        proc.wait(timeout=PATIENCE_S)


def _hello(url):
    from sorx.desktop.link import Link, LinkError
    link = Link(url)
    try:
        return link.hello(timeout_s=2.0)
    except LinkError:
        return None
    finally:
        link.close()


def test_a_deploy_fills_a_blank_board_and_its_firmware_answers(served):
    url, img, board, staged = served
    assert not os.path.exists(img)               # blank: no file system until MicroPython's
    r = _sorx("deploy", "--port", url, "--board", board, "--compile")
    assert r.returncode == 0, r.stdout + r.stderr
    tree = _tree(staged)
    assert sorted(re.findall(r"^copied /(\S+)$", r.stdout, re.M)) == sorted(tree)
    assert "%d copied, 0 already" % len(tree) in r.stdout and "removed" not in r.stdout
    # the deploy ends with a reset, which writes the flash back: every file is there
    _until("the flash written back", lambda: os.path.exists(img))
    assert _image(img) == tree
    v = _until("the deployed firmware's HELLO", lambda: _hello(url))
    assert v["n_channels"] == 8


def test_sorx_board_drives_the_deployed_pico_over_tcp(served):
    """`sorx board` over TCP to the firmware the deploy above left running. The served
    emulator runs as fast as it goes: what a chamber reaches in a second of wall time
    depends on this machine's load, so this checks the commands' path; the chamber
    following over I2C is test_pico.py's."""
    from click.testing import CliRunner
    from sorx import protocol as P
    from sorx.desktop.cli import cli
    url = served[0]
    # each command a fresh link: its answers are waited for on the board's clock, and
    # before that clock is known (no telemetry yet on this link) within the wall's
    # ceiling, here one that only catches a hang
    board_cmd = ["board", "--port", url, "--link-ceiling", "300"]
    r = CliRunner().invoke(cli, board_cmd + ["hello"])
    assert r.exit_code == 0 and "protocol %d" % P.VERSION in r.output, r.output
    r = CliRunner().invoke(cli, board_cmd + ["channel", "3", "pressurize", "20",
                                             "--duration", "0"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(cli, board_cmd + ["channel", "3", "pressurize", "40"])
    assert r.exit_code == 1 and "out_of_range" in r.output


def test_the_stop_flag_as_a_file_survives_a_reset_and_is_taken_once(served):
    """maintenance.FileFlag on the board's own littlefs, beside the scratch flag (which
    main.py uses on an RP2040, and which brings the board back to its REPL here)."""
    from sorx.desktop.link import stop_firmware
    url, img, _board, _staged = served
    # the firmware of the deploy above runs: STOP it, polling for its REPL
    # (given the module's patience: its 60 s of wall by default are some 3 s of the
    # emulated board's time on a loaded machine, and the STOP's reset boots again)
    assert stop_firmware(url, timeout_s=PATIENCE_S) == "stopped"
    _mpremote(url, "exec", "import maintenance as m\nm.FileFlag().set()\nm.ScratchFlag().set()\n"
              "with open(%r, 'w') as f:\n f.write(\"raise ImportError('stale')\")" % ("/" + STALE),
              "+", "reset")
    _until("the flag file on the flash", lambda: _image(img).get("sorx_stopped") == b"STOP\n")
    assert stop_firmware(url, timeout_s=PATIENCE_S) == "repl"      # the scratch flag: main.py left the REPL free
    out = _mpremote(url, "exec", "import maintenance as m\n"
                    "print('flags', m.FileFlag().take(), m.FileFlag().take())", "+", "reset")
    assert "flags True False" in out
    _until("the flag file gone from the flash", lambda: "sorx_stopped" not in _image(img))


def test_a_redeploy_copies_only_the_changed_file_and_removes_the_stale_one(served, tmp_path):
    """Right after the firmware started (its STOP, then mpremote): the calibration
    changed, and a source deploy's protocol.py lies beside protocol.mpy (MicroPython
    would import it first)."""
    from sorx.desktop import deploy
    url, img, board, staged = served
    assert STALE in _image(img)
    cal = tmp_path / "cal.json"
    cal.write_text(json.dumps({"gait": {"height_mm": 131.0}}))
    r = _sorx("--calibration", str(cal), "deploy", "--port", url, "--board", board,
              "--compile")
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.findall(r"^copied /(\S+)$", r.stdout, re.M) == ["lib/sorx/calibration.json"]
    assert re.findall(r"^removed /(\S+) ", r.stdout, re.M) == [STALE]
    want = _tree(staged)
    want["lib/sorx/calibration.json"] = deploy.merged_calibration(str(cal)).encode()
    assert json.loads(want["lib/sorx/calibration.json"])["gait"]["height_mm"] == 131.0
    # written back at the deploy's closing reset (its STOP's reset wrote one before)
    _until("the new calibration on the flash", lambda: _image(img) == want)
