"""How much of a recording a kill loses: a child process records a run-like load
(the robot's pose at 100 Hz, telemetry-like pressures at 50 Hz, a log line a second)
with sorx's Recorder, paced at real time; this script SIGKILLs it at a random moment
and opens the file with the mcap library's default reader (make_reader), falling back
to `sorx recording repair` when that fails. Prints, over N kills: how many files the
default reader opened as they were, how many needed repair, and the seconds lost (the
kill's time minus the last message's, on the shared monotonic clock).

    python tools/bench_recording_kill.py [N]
"""
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import tree_import  # noqa: E402

CHILD = r"""
import sys, time
sys.path.insert(0, %r)
import tree_import; tree_import.install()
from sorx.desktop.recorder import Recorder
rec = Recorder(sys.argv[1], {"bench": "kill"})
print("started", flush=True)
t0 = time.monotonic(); i = 0
while True:
    i += 1
    rec.body(0.001 * i, 0.0, 0.13, (0.0, 0.0, 0.0, 1.0))
    if i %% 2 == 0:
        rec.pressure([10.0 + (i %% 7)] * 8, [12.0] * 8)
    if i %% 100 == 0:
        rec.log("tick %%d" %% i)
    ahead = t0 + i * 0.01 - time.monotonic()
    if ahead > 0:
        time.sleep(ahead)
""" % os.path.join(HERE, "..", "tests")


def one(tmp, k, rng):
    from mcap.reader import make_reader
    f = os.path.join(tmp, "kill%d.mcap" % k)
    p = subprocess.Popen([sys.executable, "-c", CHILD, f], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().startswith("started")
    time.sleep(rng.uniform(1.2, 6.0))
    t_kill = time.monotonic()
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    p.stdout.close()
    opened = True
    try:
        with open(f, "rb") as fh:
            r = make_reader(fh)
            last = max(m.log_time for _, _, m in r.iter_messages(log_time_order=False))
            meta = {}
            for md in make_reader(open(f, "rb")).iter_metadata():
                meta.update(md.metadata)
    except Exception:
        opened = False
        subprocess.run(tree_import.command("recording", "repair", f), check=True,
                       capture_output=True)
        with open(f, "rb") as fh:
            r = make_reader(fh)
            last = max(m.log_time for _, _, m in r.iter_messages(log_time_order=False))
            meta = {}
            for md in r.iter_metadata():
                meta.update(md.metadata)
    origin = float(meta["monotonic_origin_s"])
    return opened, (t_kill - origin) - last / 1e9


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    rng = random.Random(1)
    lost, opened = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(n):
            ok, s = one(tmp, k, rng)
            opened += ok
            lost.append(s)
    print("%d kills: %d opened by make_reader as they were, %d needed `sorx recording "
          "repair`" % (n, opened, n - opened))
    print("seconds lost (kill time - last message on disk): median %.2f, max %.2f, "
          "min %.2f" % (statistics.median(lost), max(lost), min(lost)))


if __name__ == "__main__":
    main()
