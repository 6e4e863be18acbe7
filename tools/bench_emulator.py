"""The emulated Pico's own cost: Node's CPU seconds for one recorded session of the
emulator (sim2d/pico/emulator.mjs: a boot of the compiled tree and some ticks), replayed
line for line, and whether another tree's emulator answers it byte for byte the same.

    python tools/bench_emulator.py [--ticks N] [--rounds N] [--against TREE]

records the session once on this tree's emulator (the stdin lines the board sends it,
its flash image and its config), then replays it `--rounds` times on this tree's
emulator and, with --against (e.g. a worktree of main), on TREE's, alternating the two
so that both see the same load; prints each replay's Node CPU s, the medians, and
whether every answer was the same (the emulation itself, not only its speed)."""
import argparse
import hashlib
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx.sim2d.pico import board as B  # noqa: E402


def record(work, ticks):
    """Run a boot of the compiled tree and `ticks` twin ticks; keep what the emulator
    was given in `work` (in.jsonl, fs.img, config.json)."""
    from sorx.desktop.deploy import staged_tree
    from sorx.sim2d.pico.twin_board import PicoTwin
    lines = []
    init, send = B.PicoBoard.__init__, B.PicoBoard._send

    def init_(self, *a, **k):
        init(self, *a, **k)
        for name in ("fs.img", "config.json"):
            shutil.copy(os.path.join(self.work, name), os.path.join(work, name))

    def send_(self, cmd):
        lines.append(json.dumps(cmd))
        return send(self, cmd)
    B.PicoBoard.__init__, B.PicoBoard._send = init_, send_
    try:
        tree, _ = staged_tree(overrides={"boot_vent_s": 0.3}, compile_=True)
        with PicoTwin(tree) as pt:
            for _ in range(ticks):
                pt.step()
                pt.read()
    finally:
        B.PicoBoard.__init__, B.PicoBoard._send = init, send
    with open(os.path.join(work, "in.jsonl"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return len(lines)


def install(tree):
    """TREE's emulator.mjs and ads1115.mjs beside the cached rp2040js, in a folder
    named by their content; the path of its emulator.mjs."""
    src = os.path.join(tree, "sim2d", "pico")
    texts = [open(os.path.join(src, n), "rb").read() for n in B.SCRIPTS]
    folder = os.path.join(B.node_dir(), "bench-%s" % hashlib.sha256(b"\0".join(texts)).hexdigest()[:12])
    os.makedirs(folder, exist_ok=True)
    for name, text in zip(B.SCRIPTS, texts):
        with open(os.path.join(folder, name), "wb") as f:
            f.write(text)
    return os.path.join(folder, B.SCRIPTS[0])


def replay(script, work):
    """(Node's CPU s, its stdout) for the recorded session on `script`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(os.path.join(work, "in.jsonl"), "rb") as stdin:
        r = subprocess.run(["node", script, B.BOOTROM, B.FIRMWARE, os.path.join(work, "fs.img"),
                            os.path.join(work, "config.json")], stdin=stdin,
                           capture_output=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime), r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=400, help="twin ticks recorded (10 ms each)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--against", help="another tree (its sim2d/pico/emulator.mjs)")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sorx-bench-emu-")
    try:
        n = record(work, a.ticks)
        print("recorded: %d lines (a boot of the compiled tree, %d twin ticks)" % (n, a.ticks))
        trees = [("this tree", os.path.dirname(HERE))]
        if a.against:
            trees.append(("against", os.path.abspath(a.against)))
        scripts = [(name, install(t)) for name, t in trees]
        cpu = {name: [] for name, _ in scripts}
        outs = set()
        for k in range(a.rounds):
            for name, script in (scripts if k % 2 == 0 else scripts[::-1]):
                s, out = replay(script, work)
                cpu[name].append(s)
                outs.add(hashlib.sha256(out).hexdigest())
                print("round %d, %s: %.2f s of Node CPU" % (k + 1, name, s))
        for name, xs in cpu.items():
            print("%s: median %.2f s (%s)" % (name, statistics.median(xs),
                                           ", ".join("%.2f" % x for x in xs)))
        if a.against:
            m0, m1 = (statistics.median(cpu[n]) for n, _ in scripts)
            print("this tree / against: %.3f" % (m0 / m1))
        print("answers: %s" % ("the same in every replay" if len(outs) == 1
                               else "DIFFER (%d distinct)" % len(outs)))
        return 0 if len(outs) == 1 else 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
