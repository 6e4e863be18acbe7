"""What the board's sensor pipeline costs: its timing, and the twin's figures sensed on
the board's schedule (the twin before the fit, profile first; the default twin senses
so too) beside the same twin reading every channel fresh every tick (profile
every_tick_sensing, its gains calibrated on those readings).

The timing is the board file's (I2C clock, ADS1115 layout) through the driver's
schedule (device/ads1115.py: each tick every chip hands over the conversion it started
on the last tick and starts its next input) and the ADS1115 datasheet (1/DR at 860
SPS, +-10 %). The twin's figures are `sorx reproduce`'s (Table IV: step response,
position, gaits, tracking), the step response and vent checks of tests/test_twin.py
and the spread of a turning cycle, run twice: profile every_tick_sensing, and profile
first on the board's schedule.

    python tools/sensor_pipeline.py [--board pico_ads1115] [--trials 3] [--jobs 2]
                                    [--out DIR]   # the paper's figures, both ways
                                    [--pico]      # the bus on the emulated Pico too
"""
import argparse
import json
import os
import sys
import time
from multiprocessing import get_context

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

SPS_860 = 860
RATE_TOL = 0.10
CLK_HZ = 125_000_000
BITS_CONFIG_WRITE = 38        # START, address, register + 2 bytes, STOP (9 bits a byte)
BITS_REGISTER_READ = 48       # START, address, register, repeated START, address, 2 bytes, STOP


def timing(board):
    from sorx.device.ads1115 import ADS1115  # noqa: F401  (the schedule this describes)
    with open(os.path.join(tree_import.REPO, "device", "boards", board + ".json")) as f:
        cfg = json.load(f)
    s = cfg["sensors"]
    tick_ms = 1000.0 / cfg["tick_hz"]
    if s["kind"] != "ads1115":
        print("%s: %s sensors, every channel read every tick (%.0f Hz)"
              % (board, s["kind"], cfg["tick_hz"]))
        return
    freq = s.get("i2c", {}).get("freq", 400000)
    bit_us = (CLK_HZ + freq // 2) // freq / (CLK_HZ / 1e6)       # pico-sdk's SCL period
    per_chip_us = (BITS_CONFIG_WRITE + BITS_REGISTER_READ) * bit_us
    inputs = max(len(c["channels"]) for c in s["chips"])
    conv_lo, conv_hi = 1e3 / (SPS_860 * (1 + RATE_TOL)), 1e3 / (SPS_860 * (1 - RATE_TOL))
    print("board %s: %d ADS1115s, %d inputs each, I2C %d Hz (bit %.3f us), tick %.0f ms"
          % (board, len(s["chips"]), inputs, freq, bit_us, tick_ms))
    print("  bus per tick: %d chips x (config write %.1f us + conversion read %.1f us) = "
          "%.0f us, blocking" % (len(s["chips"]), BITS_CONFIG_WRITE * bit_us,
                                 BITS_REGISTER_READ * bit_us, len(s["chips"]) * per_chip_us))
    print("  conversion 1/DR at 860 SPS: %.2f-%.2f ms (+-10 %%), inside one tick"
          % (conv_lo, conv_hi))
    # a conversion starts at the end of its chip's poll (the bus time of the chips
    # before it and its own, from the tick's read), samples until it ends, and reaches
    # the core when the next tick's polls are done
    start_ms = [(k + 1) * per_chip_us / 1000.0 for k in range(len(s["chips"]))]
    mid = [(st + (conv_lo + conv_hi) / 4) for st in start_ms]       # the sample's middle
    done_ms = tick_ms + len(s["chips"]) * per_chip_us / 1000.0     # the next tick's polls
    first = [done_ms - m for m in mid]
    print("  per channel: fresh every %d ticks = %.0f Hz; a reading is %.1f-%.1f ms old "
          "when it arrives (the sample's middle), held %d ticks: %.1f-%.1f ms at its "
          "last use, %.1f ms on average"
          % (inputs, cfg["tick_hz"] / inputs, min(first), max(first), inputs - 1,
             min(first) + (inputs - 1) * tick_ms, max(first) + (inputs - 1) * tick_ms,
             sum(first) / len(first) + (inputs - 1) * tick_ms / 2))


def pico(ticks=150):
    """The emulated Pico's bus per board tick (the firmware, booted, idle)."""
    from sorx import messages as M, protocol as P
    from sorx.desktop.deploy import staged_tree
    from sorx.sim2d.pico.twin_board import PicoTwin
    tree, _ = staged_tree(overrides={"boot_vent_s": 0.1})
    with PicoTwin(tree) as pt:
        dec, ticks_seen = P.Decoder(), []

        def run(n):
            for _ in range(n):
                pt.step()
                for b in pt.read():
                    if dec.feed(b) == P.FRAME and dec.msg_type == P.TELEMETRY:
                        f = M.parse(dec.msg_type, dec.seq,
                                    bytes(dec.payload[:dec.n_payload]), dec.session)
                        ticks_seen.append(f["ticks"])
        for _ in range(100):                      # until its first telemetry (boot)
            run(10)
            if ticks_seen:
                break
        bus0, tick0, us0 = dict(pt.board.i2c), ticks_seen[-1], pt.board.t_us
        run(ticks)
        d = {k: pt.board.i2c[k] - bus0[k] for k in bus0}
        n = ticks_seen[-1] - tick0
        print("emulated Pico, idle, %d twin ticks (%.2f s emulated): %d board ticks; per "
              "board tick %.0f us of bus, %.2f conversions; each channel read at %.1f Hz"
              % (ticks, (pt.board.t_us - us0) / 1e6, n, d["bus_us"] / n,
                 d["conversions"] / n, d["conversions"] / 8 / ((pt.board.t_us - us0) / 1e6)))


_DEFAULTS = None


def _use(board, profile):
    """The twin's DEFAULTS as shipped, sensing on `board`, with `profile` over them."""
    global _DEFAULTS
    from sorx.sim2d import params
    if _DEFAULTS is None:
        _DEFAULTS = dict(params.DEFAULTS)
    params.DEFAULTS.clear()
    params.DEFAULTS.update(_DEFAULTS)
    if profile:
        params.DEFAULTS.update(params.profile(profile))
    params.DEFAULTS["sensor_board"] = board


def _job(args):
    board, profile, job = args
    _use(board, profile)
    from sorx.desktop import reproduce
    return reproduce.run_job(job)


def turn_spread(seeds=4, cycles=6, height_mm=132.0):
    """A left and a right turning cycle at height_mm, one by one: mean and spread (deg)."""
    import math
    import statistics
    from sorx import gaits
    from sorx.sim2d.twin import Twin
    out = []
    for g in ("left", "right"):
        xs = []
        for s in range(seeds):
            tw = Twin(seed=s)
            tw.core.set_gait(gaits.gait_id(g), height_mm)
            tw.run(tw.cal.phase_s)                   # one cycle to settle
            yaw = tw.body.pose()[2]
            for _ in range(cycles):
                tw.run(tw.cal.phase_s)
                y = tw.body.pose()[2]
                xs.append(abs(math.degrees(y - yaw)))
                yaw = y
        out.append("%s %.2f +/- %.2f (%.2f-%.2f)" % (g, statistics.mean(xs),
                                                     statistics.stdev(xs), min(xs), max(xs)))
    print("  one turning cycle at %.0f mm, seeds 0-%d, %d cycles each after one to settle "
          "(deg, mean +/- std, range): %s" % (height_mm, seeds - 1, cycles, "; ".join(out)))


def own_rates(profile, out_dir):
    """A calibration whose gait_rates (the planners' gait model) are the profile's twin's,
    measured as the shipped ones are (sorx sim gait-rates --seed 0 --cycles 10)."""
    from sorx.sim2d import experiments, params
    rates = experiments.gait_rates(cycles=10, params=params.profile(profile))
    rates["measured_with"] = "tools/sensor_pipeline.py (profile %s, seed 0, 10 cycles)" % profile
    path = os.path.join(out_dir, "rates_%s.json" % profile)
    with open(path, "w") as f:
        json.dump({"gait_rates": rates}, f)
    return path


def checks(board, profile):
    """tests/test_twin.py's step response and vent figures, and the fill bound's."""
    _use(board, profile)
    from sorx.pressure_control import DEPRESSURIZE, OFF, PRESSURIZE
    from sorx.sim2d import experiments
    from sorx.sim2d.twin import Twin
    report, data = experiments.step_response(channel=7, seed=0)
    per = int(experiments.STEP_S * 100)
    errs = {}
    for k, d in enumerate(experiments.STEPS_KPA):
        seg = data["measured"][k * per + per // 2:(k + 1) * per]
        errs[d] = max(abs(m - d) for m in seg)
    pos = max(v for d, v in errs.items() if d >= 15)
    print("  step response ch7 seed 0: worst |error| in each step's second half, "
          "setpoints >= 15 kPa %.2f kPa, <= 0 kPa %.2f kPa; peak %.2f kPa"
          % (pos, max(v for d, v in errs.items() if d <= 0), report["max_pressure_kpa"]))
    tw = Twin(seed=2)
    tw.core.set_channel(7, PRESSURIZE, 1000)
    tw.core.ctrl.command(6, PRESSURIZE, 60000)     # a bypassed command, as the test's
    peak = under = 0.0
    for _ in range(600):
        tw.step()
        p = tw.plant.pressure_kpa[6]
        peak = max(peak, p)
        under = max(under, p - tw.core.safety.hi_pa[6] / 1000.0)
    print("  fill bound (ch7 bypassed to 60 kPa, limit %.0f): true peak %.2f kPa, the "
          "bound under the true pressure by up to %.2f kPa, fault %s"
          % (tw.cal.channel(7).limit_kpa, peak, max(under, 0.0), tw.core.safety.fault[6]))
    worst, faults = 0.0, 0
    for ch in range(1, 9):
        for start in (33, 20, 5, 2, -2, -5, -15, -20):
            tw = Twin(seed=0)
            tw.core.set_channel(ch, PRESSURIZE if start > 0 else DEPRESSURIZE, start * 1000)
            tw.run(6.0)
            tw.core.vent()
            n = 0
            while tw.core.ctrl.mode[ch - 1] != OFF and n < 300:
                tw.step()
                n += 1
            tw.run(0.3)
            faults += any(tw.core.safety.fault)
            worst = max(worst, abs(tw.plant.pressure_kpa[ch - 1]))
    print("  vent from 8 pressures on each channel, seed 0: ends within %.2f kPa of "
          "atmosphere (true), %d runs with a fault" % (worst, faults))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--board", default="pico_ads1115")
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="write the paper's figures under OUT/every-tick, OUT/BOARD")
    ap.add_argument("--pico", action="store_true",
                    help="also boot the emulated Pico (pico_ads1115) and count its bus")
    a = ap.parse_args()
    timing(a.board)
    if a.pico:
        pico()
    import tempfile
    from sorx.desktop import reproduce
    tmp = tempfile.mkdtemp(prefix="sensor_pipeline_")
    # the twin before the fit both ways (profiles every_tick_sensing and first): the
    # sensing alone differs
    for board, profile in ((None, "every_tick_sensing"), (a.board, "first")):
        name = board or "every-tick"
        print("\ntwin sensing %s:" % ("every channel every tick (profile %s)" % profile
                                      if board is None else "on %s's schedule (profile %s)"
                                      % (board, profile)))
        checks(board, profile)
        turn_spread()
        # each twin's planners with the gait model measured on that twin
        todo = reproduce.jobs(a.trials, calibration_path=own_rates(profile, tmp)
                              if board is None else None)
        t0 = time.time()
        with get_context("spawn").Pool(a.jobs) as pool:
            results = pool.map(_job, [(board, profile, j) for j in todo])
        results.sort(key=lambda r: (r["kind"], r["report"].get("scenario", ""),
                                    r["report"].get("tracker", ""),
                                    r["report"].get("start_heading_deg", 0), r["seed"]))
        print("  Table IV, %d seeds (%.0f s):" % (a.trials, time.time() - t0))
        print("\n".join("    " + line for line in
                        reproduce.table(reproduce.summarize(results)).splitlines()))
        if a.out:
            for path in reproduce.figures(results, os.path.join(a.out, name)):
                if path.endswith(".png"):
                    print("  wrote", path)


if __name__ == "__main__":
    main()
