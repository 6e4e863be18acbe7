"""Figures for docs/firmware-timing-and-io.md: the watchdog's timeout, the time from a
hung tick to every pin off, STOP/VENT latency under a flood, what a host that stops
reading costs, and the drop counters -- on the twin running the board's Firmware and
(--pico) on the emulated Pico running the exact firmware a lab flashes. Judged as the
tests judge: the twin's TRUE chamber pressure and the pins.

    python tools/bench_firmware_io.py [--runs N] [--pico]
"""
import argparse
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import tree_import  # noqa: E402
tree_import.install()    # import sorx from this tree

import test_firmware_io as T  # noqa: E402  (the tests' rig: the same fault models)
from sorx import gaits, protocol as P  # noqa: E402
from sorx.pressure_control import PRESSURIZE  # noqa: E402


def twin_hung_tick(runs, rng):
    out = {}
    for where in ("read_pressures_pa", "write_actuators"):
        worst_ms, worst_kpa = 0.0, 0.0
        for _ in range(runs):
            r = T.Rig()
            r.open_session()
            for ch in (5, 6):
                r.send(P.SET_CHANNEL, channel=ch, mode=PRESSURIZE, desired_pa=33000)
            r.step(rng.randint(3, 80), heartbeat=True)
            hal = r.tw.hal
            real = getattr(hal, where)

            def hang(*a, real=real, r=r, where=where):
                if where == "write_actuators":
                    real(*a)
                r.plant_us(10 ** 7)
            setattr(hal, where, hang)
            t0 = r.now_us
            try:
                r.step()
            except T.WatchdogReset:
                pass
            worst_ms = max(worst_ms, (r.now_us - t0) / 1000.0)
            worst_kpa = max(worst_kpa, max(r.peak_kpa))
        out[where] = (worst_ms, worst_kpa)
    return out


def twin_flood(runs, rng, vent):
    worst, drops = 0, 0
    for _ in range(runs):
        r = T.Rig()
        r.open_session()
        r.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=25000)
        r.step(30, heartbeat=True)
        r.seq += 1
        key = r.frame(P.SET_GAIT, gait=gaits.VENT, height_mm=0) if vent else r.frame(P.STOP)
        frng = random.Random(rng.getrandbits(32))
        data = T.flood(frng, r, rng.randint(0, 30000), 0.5) + b"\x00" + key
        end = len(data)
        data += T.flood(frng, r, rng.randint(0, 4000), 0.0 if vent else 0.5)
        rate = rng.randint(64, 4096)
        sent, arrived, acted = 0, None, None
        while acted is None and len(r.pins) < 5000:
            room = max(0, T.BOARD_BUF - len(r.tw.link.to_board))
            chunk = data[sent:sent + min(rate, room)]
            r.tw.link.to_board += chunk
            sent += len(chunk)
            if arrived is None and sent >= end:
                arrived = len(r.pins)
            r.step()
            if arrived is not None:
                ok = (not T.filling(r.pins[-1])) if vent else T.all_off(r.pins[-1])
                if ok:
                    acted = len(r.pins) - 1
        worst = max(worst, acted - arrived + 1)
        r.step(12)
        drops = max(drops, r.telemetry()[-1]["cmd_dropped"])
    return worst, drops


def twin_stalled_host():
    r = T.Rig(wdt_ms=10 ** 6)
    r.open_session()
    cdc = T.StalledCdc(r)
    r.fw.stream, r.fw._room = cdc, cdc.room
    r.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    r.step(300, heartbeat=True)
    return r.fw.tx_dropped, cdc.blocked_ms, max(r.peak_kpa), r.fw.tick_max_us


def pico_figures():
    import test_pico_io as TP
    h = TP.PicoRig()
    h.boot()
    h.run(20)
    print("pico  a tick with nothing to read (sensors over I2C, control): %d us"
          % h.telemetry()[-1]["tick_us"])
    # a host that stops reading for 1.2 s while channel 5 fills
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.pt.board.host_reads(False)
    h.run(120)
    h.pt.board.host_reads(True)
    h.run(60, until=lambda h: h.telemetry()[-1]["tx_dropped"])
    tel = h.telemetry()[-1]
    print("pico  host stops reading 1.2 s: %d frames dropped and counted, ch5 true peak "
          "%.1f kPa, loop errors %d" % (tel["tx_dropped"], max(h.peak_kpa), tel["loop_errors"]))
    # a 3 kB flood, then VENT
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=30000)
    h.run(10)
    pico_flood(h, TP, vent=True)
    h.run(300, until=lambda h: h.telemetry()[-1]["state"] == 0)
    # a tick hung in the actuator write while 5 and 6 fill on pump 2
    for where, pin in (("actuator write", TP.HANG_WRITE_PIN),):
        h.send(P.CLEAR_FAULT, channel=5)
        h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
        h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=33000)
        h.run(15)
        resets = h.pt.board.resets
        h.pt.board.gpio_in(pin, True)
        k0 = len(h.levels)
        h.run(60, heartbeat=False, until=lambda h: h.pt.board.resets > resets
              and not any(h.levels[-1]))
        off = next((k for k in range(k0, len(h.levels)) if not any(h.levels[k])), None)
        print("pico  tick hung in the %s: watchdog %d ms, board reset %s, every pin low "
              "%s ms after the hang began; true peak %.1f kPa"
              % (where, h.pt.cfg["wdt_ms"], "yes" if h.pt.board.resets > resets else "NO",
                 "never" if off is None else (off - k0 + 1) * 10, max(h.peak_kpa)))
    h.pt.close()
    # a 3 kB flood, then STOP (which ends the firmware), on a board of its own
    h = TP.PicoRig()
    h.boot()
    h.send(P.SET_CHANNEL, channel=6, mode=PRESSURIZE, desired_pa=30000)
    h.run(10)
    pico_flood(h, TP, vent=False)
    h.pt.close()


def pico_flood(h, TP, vent):
    seen = len(h.telemetry())
    f = TP.flood_then(h, random.Random(3 if vent else 4), vent)
    during = h.telemetry()[seen:]
    tel = during[-1]
    print("pico  %s after a 3 kB flood (%s when it arrived): %s %s tick(s) from the one "
          "its last byte reached the board's USB buffers, both counted; the board read "
          "up to %d bytes a tick, ticks of up to %d us; commands dropped %d, frames "
          "dropped by the decoder %d; true peak %.1f kPa"
          % ("VENT" if vent else "STOP", ("filling" if vent else "pins on") if f["busy"]
             else "NOTHING ON", "nothing fills" if vent else "every pin low",
             "never" if f["safe_from"] is None else f["safe_from"] - f["arrived"] + 1,
             tel["rx_max"], max(t["tick_us"] for t in during), tel["cmd_dropped"],
             tel["dropped"], max(h.peak_kpa)))


# what each step of reading the host costs on the emulated Pico (its own clock): a
# main.py of its own, with the board's device modules and core beside it
COSTS_MAIN = """
import micropython, select, sys, time
micropython.kbd_intr(-1)
import usb_stream
try:
    import fast_codec
except Exception:
    fast_codec = None
from sorx import protocol as P, messages as M
out = sys.stdout.buffer
st = usb_stream.StdioStream()
inp, poll, one = sys.stdin.buffer, st._poll, bytearray(1)
buf = bytearray(1024)
mv = memoryview(buf)
us, diff = time.ticks_us, time.ticks_diff


def wait_full():
    time.sleep_ms(60)          # the host refills the board's buffers meanwhile


def timed(name, f, n):
    wait_full()
    t0 = us()
    k = f()
    out.write(b"COST %s %d %d %d\\n" % (name, diff(us(), t0), k if k is not None else n, n))


out.write(b"READY\\n")
time.sleep_ms(300)           # reading nothing: the host fills the board's USB buffers
timed(b"read_python", lambda: usb_stream._poll_read(poll, inp, one, buf, 0, 400), 400)
if fast_codec:
    timed(b"read_viper", lambda: fast_codec.poll_read(poll, inp, one, buf, 0, 400), 400)
timed(b"readinto_bulk", lambda: inp.readinto(mv[:400]), 400)
if st._ring:       # the stream's own read of the stdin ring, the buffers full
    timed(b"read_ring", lambda: st._read_ring(buf, us(), 100000), 1)


def ipolls():
    for _ in range(100):
        for _ in poll.ipoll(0):
            pass
timed(b"ipoll", ipolls, 100)
flood = bytes.fromhex("FLOOD_HEX")
n = len(flood)
buf[:n] = flood
for name, dec in ((b"decode_python", P.Decoder()), (b"decode_viper", P.Decoder(fast_codec))):
    def run(dec=dec):
        i = 0
        while i < n:
            i = dec.feed_from(buf, i, n)
    timed(name, run, n)
out.write(b"DONE\\n")
"""


def pico_costs():
    """Per byte: reading a polled byte (the reference, the board's viper), a blocking
    bulk readinto for comparison, one ipoll, and decoding the tests' 832-byte flood."""
    import json
    import test_pico_io as TP
    from sorx.desktop.deploy import staged_tree
    from sorx.sim2d.pico.board import PicoBoard

    class _H:
        session, seq = 7, 0
    flood = TP.flood_bytes(random.Random(3), _H(), 832)[:832]
    tree, _ = staged_tree(files={"main.py": COSTS_MAIN.replace("FLOOD_HEX", flood.hex())})
    with open(os.path.join(tree, "board.json")) as f:
        cfg = json.load(f)
    board = PicoBoard(tree, cfg)
    text = bytearray()
    rng = random.Random(1)
    ready, holds, written = None, None, 0
    try:
        for k in range(2000):
            if ready is not None and board.input_pending() < 2000:
                # the host keeps the board's buffers full (no 0x03: Ctrl-C at boot)
                board.write(bytes(rng.randrange(4, 256) for _ in range(1000)))
                written += 1000
            text += board.step(10000, [0.0] * 8)
            if ready is None and b"READY" in text:
                ready = k
            if ready is not None and k == ready + 20:      # 200 ms into its 300 ms sleep
                holds = written - board.input_pending()
            if b"DONE" in text or b"Error" in text:
                break
    finally:
        board.close()
    costs = {}
    for line in text.decode(errors="replace").splitlines():
        if line.startswith("COST "):
            _, name, t, k, n = line.split()
            costs[name] = (int(t), int(k))
    if "read_viper" not in costs:
        print("pico  costs: no figures (%r)" % bytes(text[-300:]))
        return
    per = {k: t / max(1, n) for k, (t, n) in costs.items()}
    print("pico  the board's USB buffers (stdin ring, CDC FIFO) hold %s bytes while it "
          "reads nothing" % holds)
    print("pico  per byte read, the board's own clock: %.1f us polled in viper (the "
          "board's), %.1f us polled in Python, of which one ipoll %.1f us; a bulk "
          "readinto %.1f us (it waits for all it asks for: not usable)"
          % (per["read_viper"], per["read_python"], per["ipoll"], per["readinto_bulk"]))
    if "read_ring" in costs:
        t, k = costs["read_ring"]
        print("pico  the stream's read of the stdin ring (usb_stream, viper), the buffers "
              "full: %d bytes in %d us, %.2f us a byte" % (k, t, t / max(1, k)))
    else:
        print("pico  the stream's read of the stdin ring: NOT IN USE (an unknown build)")
    print("pico  decoding an 832-byte flood (the board's USB buffers full): %d us in viper "
          "(the board's), %d us in Python (the core's reference)"
          % (costs["decode_viper"][0], costs["decode_python"][0]))
    return per


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--pico", action="store_true")
    a = ap.parse_args()
    rng = random.Random(0)
    print("board file pico_ads1115: tick %d Hz, watchdog %d ms (started just before the "
          "first tick)" % (T.BOARD["tick_hz"], T.BOARD["wdt_ms"]))
    for where, (ms, kpa) in twin_hung_tick(a.runs, rng).items():
        print("twin  tick hung in %s (ch5+6 filling on pump 2, %d runs): every pin off "
              "within %.0f ms, worst true pressure %.1f kPa" % (where, a.runs, ms, kpa))
    for vent in (False, True):
        worst, drops = twin_flood(a.runs, rng, vent)
        print("twin  %s in a flood of up to 30 kB at 64-4096 B a tick (%d runs): acted "
              "within %d tick(s) of its last byte reaching the board; up to %d queued "
              "commands dropped" % ("VENT" if vent else "STOP", a.runs, worst, drops))
    dropped, blocked, peak, tmax = twin_stalled_host()
    print("twin  host stops reading for 3 s: %d frames dropped and counted, tick blocked "
          "%d ms, ch5 true peak %.1f kPa" % (dropped, blocked, peak))
    if a.pico:
        pico_costs()
        pico_figures()


if __name__ == "__main__":
    main()
