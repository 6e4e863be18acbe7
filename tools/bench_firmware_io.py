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
from sorx import gaits, messages as M, protocol as P  # noqa: E402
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
    r = pico_flood(h, random.Random(3), vent=True)
    print("pico  VENT after a 3 kB flood: nothing fills %s tick(s) after the tick its last "
          "byte reached the board's USB buffers (%d bytes sent up to it); the board "
          "read up to %d bytes a tick, ticks of up to %d us; commands dropped %d, frames "
          "dropped by the decoder %d; true peak %.1f kPa" % r)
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
    h.run(300, until=lambda h: h.telemetry()[-1]["state"] == 0)
    h.send(P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=33000)
    h.run(5)
    r = pico_flood(h, random.Random(4), vent=False)
    print("pico  STOP after a 3 kB flood: every pin low %s tick(s) after the tick its last "
          "byte reached the board's USB buffers (%d bytes sent up to it); the board "
          "read up to %d bytes a tick, ticks of up to %d us; commands dropped %d, frames "
          "dropped by the decoder %d; true peak %.1f kPa" % r)
    h.pt.close()


def pico_flood(h, rng, vent, n_bytes=3000):
    """3 kB of garbage and the owner's fills (channels 1, 5, 7 to 33 kPa), then VENT or
    STOP, then (VENT) 1 kB more garbage; the whole lot written at once, which the
    emulator's USB host feeds as the board's buffers take it. Returns the figures the
    prints name; the first: ticks from the one in which the key frame's last byte
    reached the board's buffers to the first from which the pins stay safe, both
    counted (the twin's tests' "within 2 ticks")."""
    import test_pico_io as TP
    head = bytearray()
    while len(head) < n_bytes:
        if rng.random() < 0.3:
            h.seq += 1
            head += M.encode(P.SET_CHANNEL, h.seq, h.session, channel=rng.choice((1, 5, 7)),
                             mode=PRESSURIZE, desired_pa=33000)
        else:
            head += bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 30)))
    head += b"\x00"
    h.seq += 1
    key = M.encode(P.SET_GAIT, h.seq, h.session, gait=gaits.VENT, height_mm=0) if vent \
        else M.encode(P.STOP, h.seq, h.session)
    tail = bytes(rng.randrange(1, 256) for _ in range(1000)) if vent else b""
    data = bytes(head) + key + tail
    end = len(head) + len(key)
    safe = (lambda k: not TP.inflating(h.levels[k], h.kpa[k])) if vent else \
        (lambda k: not any(h.levels[k]))
    h.pt.write(data)
    arrived = None
    seen = len(h.telemetry())
    for _ in range(600):
        h.run(1, heartbeat=False)
        delivered = len(data) - h.pt.board.input_pending()
        if arrived is None and delivered >= end:
            arrived = len(h.levels) - 1
        if arrived is not None and len(h.levels) - arrived > 30:
            break
    acted = None
    if arrived is not None:
        acted = next((k for k in range(arrived, len(h.levels))
                      if all(safe(q) for q in range(k, len(h.levels)))), None)
    during = h.telemetry()[seen:]
    tel = during[-1]
    took = "never" if acted is None else "%d" % (acted - arrived + 1)
    return (took, end, tel["rx_max"], max(t["tick_us"] for t in during), tel["cmd_dropped"],
            tel["dropped"], max(h.peak_kpa))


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
        pico_figures()


if __name__ == "__main__":
    main()
