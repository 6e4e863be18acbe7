"""`sorx deploy` on the emulated Pico, timed (wall seconds, and the board's own
emulated seconds): the full tree to a blank flash (which MicroPython formats), with
--compile and from source, the firmware's first HELLO after it, a redeploy with
nothing changed and one with one file changed; and 20 KB of random bytes written by
`mpremote fs cp` (one exec per 256 bytes) and by deploy's own mpremote session
(sorx.desktop.board_files: base64 in 8 KB execs).

    python tools/bench_pico_deploy.py [--source] [--no-cp]

Each board is `sorx.sim2d.serve.serve` of a PicoTwin with a flash image, in this
process; deploy and mpremote run as the user runs them. The emulator's speed
depends on the host's load: run it on a quiet machine, and read the figures as
that machine's."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx.sim2d import serve as S  # noqa: E402
from sorx.desktop.board_files import BoardFiles  # noqa: E402
from sorx.desktop.deploy import staged_tree  # noqa: E402
from sorx.sim2d.pico.flash_twin import FlashPicoTwin  # noqa: E402

BOARD = os.path.join(tree_import.REPO, "device", "boards", "pico_ads1115.json")


class Served:
    """A FlashPicoTwin, served on a free loopback port (a thread)."""

    def __init__(self, img, board, fine_us):
        self.pt = FlashPicoTwin(img, staged_tree(board)[0], fine_us=fine_us)
        assert S.wait_until_connected(self.pt)
        self.done = False
        got = []
        self.th = threading.Thread(target=S.serve, args=(self.pt, "127.0.0.1", 0), kwargs=dict(
            realtime=False, on_listen=lambda h, p: got.append("socket://%s:%d" % (h, p)),
            stop=lambda: self.done, each_step=S.flash_writeback(self.pt)), daemon=True)
        self.th.start()
        while not got:
            time.sleep(0.05)
        self.url = got[0]

    def emulated_s(self):
        return self.pt.board.t_us / 1e6

    def close(self):
        self.done = True
        self.th.join()
        self.pt.close()


def timed(label, served, fn):
    t0, e0 = time.monotonic(), served.emulated_s()
    out = fn()
    print("%-52s %7.1f s wall %7.1f s emulated" % (label, time.monotonic() - t0,
                                                   served.emulated_s() - e0), flush=True)
    return out


def sorx(*args):
    r = subprocess.run(tree_import.command(*args), capture_output=True, text=True)
    if r.returncode:
        raise SystemExit("sorx %s failed: %s" % (" ".join(args), r.stdout + r.stderr))
    return r.stdout


def hello(url):
    """Until `sorx board hello` answers (the firmware is up)."""
    while True:
        r = subprocess.run(tree_import.command("board", "--port", url, "hello"),
                           capture_output=True, text=True)
        if r.returncode == 0:
            return r.stdout


def deploy_round(board, compile_, tmp):
    img = os.path.join(tmp, "blank-%s.img" % ("mpy" if compile_ else "py"))
    s = Served(img, board, S.FINE_US)
    flag = ["--compile"] if compile_ else ["--source"]
    try:
        what = "compiled" if compile_ else "source"
        out = timed("deploy, full tree (%s), blank flash" % what, s,
                    lambda: sorx("deploy", "--port", s.url, "--board", board, *flag))
        print("   ", out.strip().splitlines()[-1])
        timed("  then the firmware's first HELLO", s, lambda: hello(s.url))
        out = timed("  redeploy, nothing changed (STOP first)", s,
                    lambda: sorx("deploy", "--port", s.url, "--board", board, *flag))
        print("   ", out.strip().splitlines()[-1])
        timed("  then HELLO", s, lambda: hello(s.url))
        cal = os.path.join(tmp, "cal.json")
        with open(cal, "w") as f:
            json.dump({"gait": {"height_mm": 131.0}}, f)
        out = timed("  redeploy, one file changed (STOP first)", s,
                    lambda: sorx("--calibration", cal, "deploy", "--port", s.url,
                                 "--board", board, *flag))
        print("   ", out.strip().splitlines()[-1])
    finally:
        s.close()


def cp_round(board, tmp):
    data = os.urandom(20000)
    path = os.path.join(tmp, "20k.bin")
    with open(path, "wb") as f:
        f.write(data)
    s = Served(os.path.join(tmp, "cp.img"), board, S.FINE_US)
    try:
        timed("mpremote fs cp 20 KB (random bytes)", s, lambda: subprocess.run(
            [sys.executable, "-m", "mpremote", "connect", s.url, "fs", "cp", path, ":x.bin"],
            check=True, capture_output=True))

        def session():
            with BoardFiles(s.url) as b:
                b.prepare([])
                b.write([("y.bin", data)])
        timed("the same, deploy's session (board_files)", s, session)
    finally:
        s.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--source", action="store_true", help="also the tree from source")
    ap.add_argument("--no-cp", action="store_true", help="skip the 20 KB copy comparison")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="sorx-bench-deploy-")
    with open(BOARD) as f:
        cfg = json.load(f)
    cfg["boot_vent_s"] = 0.3
    board = os.path.join(tmp, "board.json")
    with open(board, "w") as f:
        json.dump(cfg, f)
    print("host load average: %.1f (2-core figures are the host's)" % os.getloadavg()[0])
    deploy_round(board, True, tmp)
    if a.source:
        deploy_round(board, False, tmp)
    if not a.no_cp:
        cp_round(board, tmp)
    staged = os.path.join(tmp, "staged")
    sorx("deploy", "--dry-run", "--compile", "--board", board, "--stage", staged)
    sizes = [os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(staged) for f in fs]
    print("(the full tree, compiled: %d files, %.0f KB)" % (len(sizes), sum(sizes) / 1000))


if __name__ == "__main__":
    main()
