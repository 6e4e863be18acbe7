"""A sensor that reads low (a gain fault) in measure mode (`sorx calibrate rates`,
sorx.core.Core.measure), judged by the twin's TRUE pressure (limit 36 kPa): the
strongest pump of the twin's priors (flow 120) into a chamber 15 % small, the sensor's
reading times `gain` from the start, a command at measure mode's maximum
(sorx.calibration.MEASURE_MAX_KPA), 3 s. Prints per channel and gain the true peak,
the fault the board latched (none, sensor, ...) and the reading where it stopped.

`vacuum` prints the other side of the question: how long a vacuum pull from
atmosphere takes the reading to -1, -2 and -4 kPa on healthy robots drawn over the
priors and on the gained sensor at the priors' corners (spin-up 0 / 0.3 s, tube drop
0 / 10 kPa), to show whether a pull tells a low gain from a healthy robot.

`refill` prints fill after fill: a gain on ch1, ch2, ch5 or ch7, a 15 or 20 kPa command
held 1.5 s, then twice a DEPRESSURIZE to -5 kPa for 1 s (the second one takes the
chamber below atmosphere) and the command again: the worst true peak, and the
single fill's (from atmosphere) beside it.

With --no-time-bound, measure mode's time bound is off (sorx.calibration's
MEASURE_TIME_BOUND: a reading above atmosphere lowers no fill bound).

  python tools/redteam/measure_gain.py [gains,...] [channels,...] [--no-time-bound]
  python tools/redteam/measure_gain.py vacuum [robots]
  python tools/redteam/measure_gain.py refill"""
import os
import random
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import calibration, messages as M, protocol as P
from sorx.pressure_control import DEPRESSURIZE
from sorx.safety import FAULT_NAMES
from sorx.sim2d.faults import Bench

# the twin's priors as tools/redteam/attacks4.py's `healthy ... priors` draws them
PRIORS = {"valve_delay_s": (0.01, 0.03), "pump_spinup_s": (0.0, 0.3),
          "sensor_noise_kpa": (0.1, 0.6), "pump_ripple": (0.0, 0.5),
          "pump_ripple_hz": (5.0, 50.0), "pump_flow": (30.0, 120.0),
          "tube_drop_kpa": (0.0, 10.0)}


def measure_session(b):
    """HELLO take + measure on a Bench's board: its session from then on."""
    tw = b.tw
    tw.link.to_board += M.encode(P.HELLO, 0, take=True, measure=True)
    tw.step()
    dec = P.Decoder()
    for x in tw.link.to_host:
        if dec.feed(x) == P.FRAME and dec.msg_type == P.VERSION_INFO:
            b.session = M.parse(dec.msg_type, dec.seq,
                                bytes(dec.payload[:dec.n_payload]))["session"]
    tw.link.to_host.clear()
    assert b.core.safety.measuring


def gained_fill(ch, gain, kpa=None, run_s=3.0):
    """(true peak kPa, fault name, reading kPa at the end)."""
    b = Bench(params={"pump_flow": 120.0})
    b.plant.volume[ch - 1] *= 0.85
    b.plant._route()
    measure_session(b)
    if gain != 1.0:
        b.distort("gain", ch, gain)
    b.channel(ch, calibration.MEASURE_MAX_KPA if kpa is None else kpa)
    b.run(run_s)
    return (max(b.peak_kpa), FAULT_NAMES[b.core.safety.fault[ch - 1]],
            b.core.ctrl.prev_pa[ch - 1] / 1000.0)


def refill(ch, gain, kpa, rounds=2, vent_kpa=-5.0):
    """(true peak of the first fill, of all of them) over `rounds` vents to vent_kpa."""
    b = Bench(params={"pump_flow": 120.0})
    b.plant.volume[ch - 1] *= 0.85
    b.plant._route()
    measure_session(b)
    b.distort("gain", ch, gain)
    b.channel(ch, kpa)
    b.run(1.5)
    first = max(b.peak_kpa)
    for _ in range(rounds):
        b.channel(ch, vent_kpa, mode=DEPRESSURIZE)
        b.run(1.0)
        b.channel(ch, kpa)
        b.run(1.5)
    return first, max(b.peak_kpa)


def vacuum_pull(params, vol, ch, gain, target_kpa=-8.0, run_s=0.6):
    """ms from the vacuum path's command until the reading reaches -1, -2, -4 kPa."""
    b = Bench(params=params)
    b.plant.volume[:] = vol
    b.plant._route()
    measure_session(b)
    if gain != 1.0:
        b.distort("gain", ch, gain)
    b.run(0.2)
    b.channel(ch, target_kpa, mode=DEPRESSURIZE)
    trace = []
    for _ in range(int(run_s * 100)):
        b.run(0.01)
        trace.append(b.core.ctrl.prev_pa[ch - 1])
    out = []
    for x in (-1000, -2000, -4000):
        t = None
        for k, r in enumerate(trace):
            if r <= x:
                t = (k + 1) * 10
                break
        out.append(t)
    return out


def main(a):
    if "--no-time-bound" in a:
        calibration.MEASURE_TIME_BOUND = 0
        a = [x for x in a if x != "--no-time-bound"]
    if a and a[0] == "refill":
        worst = (0.0, None)
        single = 0.0
        for ch in (1, 2, 5, 7):
            for g in (0.2, 0.3, 0.4, 0.5, 0.6):
                for kpa in (15.0, 20.0):
                    first, peak = refill(ch, g, kpa)
                    single = max(single, first)
                    if peak > worst[0]:
                        worst = (peak, "ch%d gain %.1f %g kPa" % (ch, g, kpa))
        print("fill after fill, vents to -5 kPa between: worst %.1f kPa true (%s); "
              "the first fills' worst %.1f" % (worst[0], worst[1], single))
        return
    if a and a[0] == "vacuum":
        n = int(a[1]) if len(a) > 1 else 20
        rng = random.Random(2)
        worst = [0, 0, 0]
        for _ in range(n):
            params = dict((k, rng.uniform(*v)) for k, v in PRIORS.items())
            params["adc_bits"] = rng.choice([10, 11, 12])
            vol = [v * rng.uniform(0.85, 1.15) for v in (2, 2, 2, 2, 1, 1, 1, 1)]
            for ch in (1, 5):
                t = vacuum_pull(params, vol, ch, 1.0)
                worst = [max(w, x if x is not None else 10 ** 6) for w, x in zip(worst, t)]
        print("healthy (%d robots, ch1 and ch5): slowest ms to -1/-2/-4 kPa: %s" % (n, worst))
        for g in (0.6, 0.5, 0.4, 0.3):
            best = [10 ** 6] * 3
            for spin in (0.0, 0.3):
                for drop in (0.0, 10.0):
                    params = {"pump_spinup_s": spin, "tube_drop_kpa": drop,
                              "pump_flow": 30.0, "sensor_noise_kpa": 0.6}
                    for ch in (1, 5):
                        vol = [v * 0.85 for v in (2, 2, 2, 2, 1, 1, 1, 1)]
                        t = vacuum_pull(params, vol, ch, g)
                        best = [min(w, x if x is not None else 10 ** 6)
                                for w, x in zip(best, t)]
            print("gain %.2f (chamber 15 %% small, the priors' corners): fastest ms to "
                  "-1/-2/-4 kPa: %s" % (g, best))
        return
    gains = ([float(x) for x in a[0].split(",")] if a else
             [round(0.05 * k, 2) for k in range(21)])
    chans = [int(x) for x in a[1].split(",")] if len(a) > 1 else [1, 5, 7]
    print("measure mode, maximum %.0f kPa, limit %.0f kPa; strongest prior pump "
          "(flow 120), chamber 15 %% small; time bound %s" % (
              calibration.MEASURE_MAX_KPA, calibration.MEASURE_LIMIT_KPA,
              "on" if calibration.MEASURE_TIME_BOUND else "off"))
    print("gain  " + "  ".join("ch%d true kPa / fault / reads" % c for c in chans))
    for g in gains:
        row = []
        for ch in chans:
            peak, f, r = gained_fill(ch, g)
            row.append("%5.1f %-6s %5.1f%s" % (peak, f, r, " OVER" if peak > 36.0 else "     "))
        print("%.2f  %s" % (g, "   ".join(row)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
