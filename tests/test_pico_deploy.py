"""`sorx deploy` end to end on the emulated Pico, whose flash writes (the bootrom's
erase and program, served by the bridge) and outlives resets: `sorx sim serve --board
pico --flash IMG` serves it over TCP, `sorx deploy --port socket://...` writes to it
through mpremote, and the image it writes back is read on the host with littlefs.

One board for the module (the emulator is slow): it starts with the compiled
libraries (and a stale protocol.py beside protocol.mpy) but no main.py or
board.json, so the first deploy copies a small tree and removes the stale file;
its firmware then answers HELLO; a deploy right after (its STOP, then mpremote)
copies only the one changed file; the STOP flag's file form is set, survives a
reset and is taken, on the board's own file system. A blank flash formatted by
MicroPython itself is the first test (in-process, no server)."""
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
SMALL_TREE = ("main.py", "board.json")      # what the first deploy copies
STALE = "lib/sorx/protocol.py"              # beside protocol.mpy: the first deploy removes it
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


def test_a_blank_flash_is_formatted_by_micropython_and_keeps_a_file_across_reset():
    from sorx.sim2d.pico import image
    from sorx.sim2d.pico.board import PicoBoard
    with open(BOARD) as f:
        cfg = json.load(f)
    with PicoBoard(None, cfg) as b:                    # nothing in the fs region
        out = bytearray()

        def until(text, n=3000):
            for _ in range(n):
                out.extend(b.step(10000, [0.0] * 8))
                if text in out:
                    return
            raise AssertionError("no %r in %r" % (text, bytes(out[-300:])))
        b.write(b"\r\n")
        until(b">>> ")
        b.write(b"import os; print(os.listdir('/'))\r\n")
        until(b"[]\r\n")                               # mounted: formatted, empty
        b.write(b"f = open('/t.txt', 'w'); f.write('kept'); f.close(); "
                b"import machine; machine.reset()\r\n")
        for _ in range(500):
            b.step(10000, [0.0] * 8)
            if b.resets:
                break
        assert b.resets == 1
        del out[:]
        b.write(b"\r\nprint(open('/t.txt').read() * 2)\r\n")
        until(b"keptkept\r\n")
        assert image.files(b.read_fs()) == {"t.txt": b"kept"}


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(url, image path, board file, staged tree): `sorx sim serve --board pico` with a
    flash holding the compiled tree minus SMALL_TREE."""
    from sorx.desktop import deploy
    from sorx.sim2d.pico import image
    tmp = tmp_path_factory.mktemp("pico-deploy")
    with open(BOARD) as f:
        cfg = json.load(f)
    cfg["boot_vent_s"] = 0.3
    board = str(tmp / "board.json")
    with open(board, "w") as f:
        json.dump(cfg, f)
    staged = str(tmp / "staged")
    deploy.stage_tree(staged, board, compile_=True)
    seed = str(tmp / "seed")
    shutil.copytree(staged, seed)
    for name in SMALL_TREE:
        os.remove(os.path.join(seed, name))
    with open(os.path.join(seed, STALE), "w") as f:     # a source deploy's leftover,
        f.write("raise ImportError('stale')\n")         # imported before protocol.mpy
    img = str(tmp / "flash.img")
    with open(img, "wb") as f:
        f.write(image.build(seed))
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


def test_deploy_a_small_tree_then_only_the_changed_file(served, tmp_path):
    from sorx.desktop import deploy
    url, img, board, staged = served
    before = os.stat(img).st_mtime_ns
    r = _sorx("deploy", "--port", url, "--board", board, "--compile")
    assert r.returncode == 0, r.stdout + r.stderr
    assert sorted(re.findall(r"^copied /(\S+)$", r.stdout, re.M)) == sorted(SMALL_TREE)
    assert "%d copied" % len(SMALL_TREE) in r.stdout
    assert re.findall(r"^removed /(\S+) ", r.stdout, re.M) == [STALE]
    # the deploy ends with a reset, which writes the flash back: every file is there
    _until("the flash written back", lambda: os.stat(img).st_mtime_ns != before)
    assert _image(img) == _tree(staged)
    v = _until("the deployed firmware's HELLO", lambda: _hello(url))
    assert v["n_channels"] == 8
    # a deploy right after (its STOP to the running firmware, then mpremote) copies
    # only the file that changed: the calibration
    cal = tmp_path / "cal.json"
    cal.write_text(json.dumps({"gait": {"height_mm": 131.0}}))
    r = _sorx("--calibration", str(cal), "deploy", "--port", url, "--board", board,
              "--compile")
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.findall(r"^copied /(\S+)$", r.stdout, re.M) == ["lib/sorx/calibration.json"]
    want = _tree(staged)
    want["lib/sorx/calibration.json"] = deploy.merged_calibration(str(cal)).encode()
    assert json.loads(want["lib/sorx/calibration.json"])["gait"]["height_mm"] == 131.0
    # written back at the deploy's closing reset (its STOP's reset wrote one before)
    _until("the new calibration on the flash", lambda: _image(img) == want)


def test_the_stop_flag_as_a_file_survives_a_reset_and_is_taken_once(served):
    """maintenance.FileFlag on the board's own littlefs, beside the scratch flag (which
    main.py uses on an RP2040, and which brings the board back to its REPL here)."""
    from sorx.desktop.link import stop_firmware
    url, img, _board, _staged = served
    # the firmware of the deploy above runs: STOP it, polling for its REPL
    assert stop_firmware(url) == "stopped"
    _mpremote(url, "exec", "import maintenance as m\nm.FileFlag().set()\nm.ScratchFlag().set()",
              "+", "reset")
    _until("the flag file on the flash", lambda: _image(img).get("sorx_stopped") == b"STOP\n")
    assert stop_firmware(url) == "repl"      # the scratch flag: main.py left the REPL free
    out = _mpremote(url, "exec", "import maintenance as m\n"
                    "print('flags', m.FileFlag().take(), m.FileFlag().take())", "+", "reset")
    assert "flags True False" in out
    _until("the flag file gone from the flash", lambda: "sorx_stopped" not in _image(img))
