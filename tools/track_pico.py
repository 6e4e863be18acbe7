"""`sorx track` and a teleop session against the emulated Pico, with their default
options: `sorx sim serve --board pico` (the exact firmware on rp2040js, at a fraction
of real time) in a subprocess, then

1. a teleop session (sorx.desktop.teleop, without its screen): walk for --teleop-s of
   the board's clock, heartbeating on that clock, then vent; it prints the board's
   rate, the tick's headroom line and whether the link held;
2. `sorx track line --port socket://... --mocap 'natnet://...?body=1&rate=auto'` (the
   URL the server prints), no --link-timeout: it prints the stop reason, the run's
   clock against the wall's, the board's rate and the mocap's refusals.

A Pico boot costs about 20 s of a quiet machine, a line run 50-60 s of the board's
clock (minutes of wall at 0.1-0.3x): a check run by hand, not in CI.

    python tools/track_pico.py [--teleop-s 5] [--max-time S] [--skip-track]
"""
import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests"))
import tree_import  # noqa: E402
tree_import.install()    # import sorx from this tree


def serve():
    proc = subprocess.Popen(tree_import.command(
        "sim", "serve", "--board", "pico", "--listen", "127.0.0.1:0", "--natnet",
        "127.0.0.1:0"), stderr=subprocess.PIPE, text=True)
    port = mocap = None
    t0 = time.monotonic()
    while port is None:
        line = proc.stderr.readline()
        if not line:
            raise SystemExit("sorx sim serve --board pico did not start")
        m = re.search(r"--mocap '(natnet://[^']+)'", line)
        if m:
            mocap = m.group(1)
        m = re.search(r"listening on (socket://[\d.]+:\d+)", line)
        if m:
            port = m.group(1)
    print("emulated Pico up in %.0f s of wall: %s, mocap %s" % (time.monotonic() - t0,
                                                                  port, mocap))
    return proc, port, mocap


def teleop(port, board_s):
    from sorx import calibration
    from sorx.desktop.link import Link
    from sorx.desktop.teleop import Teleop
    link = Link(port)
    try:
        link.hello(2.0)
        s = Teleop(link, calibration.load())
        t0 = time.monotonic()
        print("teleop: %s" % s.set_gait("walk"))
        b0 = link.board_time_s()
        while s.lost is None and link.board_time_s() - b0 < board_s:
            s.tick()
            time.sleep(0.01)
        h = s.health()
        print("teleop: %.1f s of the board's clock in %.1f s of wall; %s; link %s" % (
            link.board_time_s() - b0, time.monotonic() - t0, h["board_rate"] or
            "board at real time", "LOST: " + s.lost if s.lost else "held"))
        print("teleop: %s" % h["headroom"])
        print("teleop: vent %s" % ("acknowledged" if s.close() else "NOT acknowledged"))
        return s.lost is None
    finally:
        link.close()


def track(port, mocap, max_time_s):
    argv = ["track", "line", "--port", port, "--mocap", mocap, "--json"]
    if max_time_s:
        argv += ["--max-time", str(max_time_s)]
    t0 = time.monotonic()
    r = subprocess.run(tree_import.command(*argv), capture_output=True, text=True)
    wall_s = time.monotonic() - t0
    for line in r.stderr.splitlines():
        if line.startswith(("board runs at", "stopped:")):
            print("track: " + line)
    rep = json.loads(r.stdout)
    c = rep["cross_track_m"]
    print("track: %s after %.1f s of the run's clock, %.0f s of wall (exit %d); board "
          "rate %s; cross-track mean %.4f m, max %.4f m; mocap %d poses, %d jumps, "
          "%d off the clock refused" % (
              rep["stop_reason"], rep["sim_time_s"], wall_s, r.returncode,
              rep["board_rate"], c["mean_abs"] or 0, c["max_abs"] or 0,
              rep["mocap_poses"], rep["mocap_jumps"], rep["mocap_clock_faults"]))
    return rep["stop_reason"] in ("end_reached", "max_time")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--teleop-s", type=float, default=5.0,
                    help="s of the board's clock to walk in teleop (0: skip)")
    ap.add_argument("--max-time", type=float, default=None,
                    help="track's --max-time, s (default: the path's)")
    ap.add_argument("--skip-track", action="store_true")
    a = ap.parse_args()
    proc, port, mocap = serve()
    ok = True
    try:
        if a.teleop_s:
            ok &= teleop(port, a.teleop_s)
        if not a.skip_track:
            ok &= track(port, mocap, a.max_time)
    finally:
        proc.terminate()
        proc.wait(30)
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()
