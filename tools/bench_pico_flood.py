"""STOP and VENT after a flood on the emulated Pico, timed from the moment the key
frame's last byte reaches the board: its USB OUT transfer into the device (the
bridge logs each, sim2d/pico/emulator.mjs; USB CDC has flow control, so bytes the
board has not taken are still the host's), to the pins (logged as they move). In
emulated ms and in the board's ticks (its sensor bus's address phases: a fixed number
a tick). Floods of 1, 3 and 10 kB: garbage and the decoder's error cases with the
owner's heartbeats while the robot walks, or with the owner's commands among them (a
command backlog: the board's queue full, valves and pumps moving as they run); STOP
with nothing after it, VENT with 1 kB of garbage after.

    python tools/bench_pico_flood.py [--sizes 1000,3000,10000] [--before COMMIT]

--before COMMIT: the board's usb_stream.py and fast_codec.py as of COMMIT (git show),
the rest of this tree, for a before/after comparison.
"""
import argparse
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import tree_import  # noqa: E402
tree_import.install()    # import sorx from this tree

import test_pico_io as TP  # noqa: E402  (the tests' rig and floods)
from sorx import gaits, messages as M, protocol as P  # noqa: E402
from sorx.pressure_control import PRESSURIZE  # noqa: E402


VERBOSE = False


def device_files(commit):
    if commit is None:
        return {}
    root = os.path.join(HERE, "..")
    return {name: subprocess.run(["git", "show", "%s:device/%s" % (commit, name)], cwd=root,
                                 check=True, capture_output=True, text=True).stdout
            for name in ("usb_stream.py", "fast_codec.py")}


class Rig(TP.PicoRig):
    def __init__(self, files):
        TP.Host.__init__(self, files=dict(TP.hang_files(), **files), compile_=True)
        self.kpa = []
        self.peak_kpa = [0.0] * 8


def starts_per_tick(h):
    """The sensor bus's address phases per board tick, over 1 s of quiet ticks
    (counted at the steps in which telemetry arrives)."""
    def at_telemetry():
        k = len(h.telemetry())
        h.run(50, until=lambda h: len(h.telemetry()) > k)
        return h.telemetry()[-1]["ticks"], h.pt.board.i2c["starts"]
    a, s0 = at_telemetry()
    h.run(100)
    b, s1 = at_telemetry()
    return (s1 - s0) / float(b - a)


def garbage_flood(rng, h, n_bytes):
    """The decoder's error cases and garbage, with the owner's heartbeat every 256
    bytes or so (acted on at once, never queued: the walk goes on)."""
    head = bytearray(TP.errors_flood(rng, h))
    beat = len(head)
    while len(head) < n_bytes:
        head += bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 30)))
        if len(head) - beat >= 256:
            h.seq += 1
            head += b"\x00" + M.encode(P.HEARTBEAT, h.seq, h.session)
            beat = len(head)
    return head


WALK = gaits.GAIT_NAMES.index("walk")


def busy(h, backlog):
    """Pins moving: channel 6 filling (backlog: the flood's own commands keep valves
    and pumps moving), or a walk (garbage: its heartbeats keep it going)."""
    if backlog:
        h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=30000)
        h.run(15)
    else:
        h.send(P.SET_GAIT, gait=WALK, height_mm=0)
        h.run(60)


def flood(h, rng, vent, n_bytes, backlog):
    """The flood, the key frame, (VENT) 1 kB of garbage; the key's last byte's
    arrival and the pins: (ms, board ticks) from it to safe, or None (never safe, or
    nothing was on to make safe)."""
    board = h.pt.board
    head = TP.flood_bytes(rng, h, n_bytes) if backlog else garbage_flood(rng, h, n_bytes)
    head += b"\x00"
    h.seq += 1
    key = M.encode(P.SET_GAIT, h.seq, h.session, gait=gaits.VENT, height_mm=0) if vent \
        else M.encode(P.STOP, h.seq, h.session)
    tail = bytes(rng.randrange(1, 256) for _ in range(1000)) + b"\x00" if vent else b""
    end = board.written + len(head) + len(key)
    h.pt.write(bytes(head) + key + tail)
    at = None
    for k in range(3000):
        h.run(1, heartbeat=False)
        if at is None:
            at = board.handed_at(end)
            left = 30
        elif left == 0:
            break
        else:
            left -= 1
    t_at, s_at = at
    pins = [e for e in board.pin_log]
    if VERBOSE:
        for e in board.usb_in_log:
            if t_at - 40000 < e[1] < t_at + 80000:
                print("  usb in  %9.0f us  starts %d  total %d%s"
                      % (e[1], e[2], e[0], " <- key" if e[1] == t_at else ""))
        for e in pins:
            if t_at - 40000 < e[0] < t_at + 80000:
                print("  pins    %9.0f us  starts %d  %s"
                      % (e[0], e[1], "".join("1" if x else "0" for x in e[2])))
    # the pins as they were when it arrived, and each change after it
    now = [e for e in pins if e[0] <= t_at]
    state = now[-1][2] if now else list(h.levels[0])
    if vent:
        was = [i for i in range(8) if state[2 * i] and state[16 + TP.PUMP_IN[i]]]
        if not was:     # what was filling in the 100 ms before it
            was = [i for i in range(8) if any(e[2][2 * i] and e[2][16 + TP.PUMP_IN[i]]
                                              for e in now if e[0] > t_at - 100000)]

        def safe(lv):
            return not any(lv[2 * i] and lv[16 + TP.PUMP_IN[i]] for i in was)
        busy = bool(was)
    else:
        def safe(lv):
            return not any(lv)
        busy = any(state)
    if not busy:
        return None, "nothing was on"
    r = TP.ticks_to_safe(board, end, safe, not vent)
    return (r[1], r[0]) if r else None, "never safe"


def vent_runs(sizes, files, rng):
    h = Rig(files)
    h.boot()
    per_tick = starts_per_tick(h)
    print("board: %.1f sensor-bus address phases a tick (the board ticks below count "
          "%d), %d us a tick idle"
          % (per_tick, TP.STARTS_PER_TICK, h.telemetry()[-1]["tick_us"]))
    for n in sizes:
        for backlog in (False, True):
            h.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            h.run(300, until=lambda h: max(h.kpa[-1]) < 3.0)
            busy(h, backlog)
            seen = len(h.telemetry())
            r, why = flood(h, rng, True, n, backlog)
            report("VENT", n, backlog, r, why, h, seen)
            h.run(20)
    h.pt.close()


def stop_runs(sizes, files, rng):
    for n in sizes:
        for backlog in (False, True):
            h = Rig(files)
            h.boot()
            busy(h, backlog)
            seen = len(h.telemetry())
            r, why = flood(h, rng, False, n, backlog)
            report("STOP", n, backlog, r, why, h, seen)
            h.pt.close()


def report(key, n, backlog, r, why, h, seen):
    during = h.telemetry()[seen:] or h.telemetry()[-1:]
    what = "nothing fills" if key == "VENT" else "every pin low"
    if r is None:
        res = why.upper()
    else:
        res = "%s %.1f ms = %d board ticks after its last byte reached the board" \
            % (what, r[0], r[1])
    print("%s after %5d B of %s: %s; the board read up to %d B a tick, ticks of up to "
          "%d us, resets %d; true peak %.1f kPa"
          % (key, n, "garbage + the owner's commands" if backlog else "garbage (walking)",
             res, max(t["rx_max"] for t in during), max(t["tick_max_us"] for t in during),
             h.pt.board.resets, max(h.peak_kpa)))
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,3000,10000")
    ap.add_argument("--before", default=None, metavar="COMMIT")
    ap.add_argument("--only", choices=("vent", "stop"), default=None)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args()
    global VERBOSE
    VERBOSE = a.verbose
    sizes = [int(s) for s in a.sizes.split(",")]
    files = device_files(a.before)
    print("board's usb_stream.py and fast_codec.py: %s"
          % ("as of " + a.before if a.before else "this tree"))
    rng = random.Random(a.seed)
    if a.only != "stop":
        vent_runs(sizes, files, rng)
    if a.only != "vent":
        stop_runs(sizes, files, rng)


if __name__ == "__main__":
    main()
