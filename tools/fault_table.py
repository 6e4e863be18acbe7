"""The board's fault table: per injected fault, the worst TRUE chamber pressure (the
twin's plant, never the board's reading) and the time to safe, on the twin running
the board's own Firmware and Core (sim2d/faults.py); then the worst-case fill rates
the calibration's fill bound uses, measured on the twin's pneumatics.

Time to safe: from the fault to the moment after which the faulted chamber is never
fed again (its pressure pump running behind an open fill valve) nor above its limit.

    python tools/fault_table.py [--random N] [--seed S]
"""
import argparse
import random

from sorx import calibration, gaits
from sorx import protocol as P
from sorx.pressure_control import default_actuator_map
from sorx.safety import FAULT_NAMES, INVALID_PA
from sorx.sim2d import faults as F
from sorx.sim2d import params as _params
from sorx.sim2d.pneumatics import Pneumatics


def row(name, b, ch, note=""):
    i = ch - 1
    return (name, b.peak_kpa[i], b.time_to_safe_s(i), FAULT_NAMES[b.core.safety.fault[i]],
            note)


def stuck_while_other_fills():
    b = F.Bench()
    b.channel(5, 30)
    b.run(3.0)
    b.mark_fault()
    b.plant.stick_valve(b.plant.valve_in[4], 1)
    b.channel(6, 33)
    b.run(5.0)
    return b


def frozen_and_stuck_cleared():
    """ch5's sensor reads 0 and its fill valve sticks open while walking; a person then
    clears, vents, clears and walks again, four times."""
    b = F.Bench()
    b.walk()
    b.run(2.0)
    b.mark_fault()
    b.hal.override_pa[4] = 0
    b.plant.stick_valve(b.plant.valve_in[4], 1)
    b.run(6.0)
    refused = 0
    for _ in range(4):
        r1 = b.clear(5)
        b.run(0.05)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(1.0)
        r2 = b.clear(5)
        b.run(0.05)
        b.walk()
        b.run(5.0)
        refused += (b.reply(r1) != "ack") + (b.reply(r2) != "ack")
    return b, refused


def clear_spam():
    b = F.Bench()
    b.mark_fault()
    b.hal.override_pa[4] = 0
    for _ in range(300):
        b.clear(5)
        b.channel(5, 33)
        b.run(0.01)
    return b


def random_faults(n, seed):
    """n fault scripts drawn at random: one or two of (a fill or vacuum valve stuck open,
    a sensor frozen or reading 0 / nothing / 40 / -30 / 20 kPa) at random moments of a
    walk, turn or stand, half of them followed by a person clearing every fault and
    starting the gait again. The worst true peak over all chambers."""
    rng = random.Random(seed)
    worst = (-1e9, None)
    for _ in range(n):
        gait = rng.choice([gaits.WALK, gaits.LEFT, gaits.RIGHT, gaits.STAND])
        b = F.Bench(seed=rng.randrange(4))
        b.send(P.SET_GAIT, gait=gait, height_mm=0)
        t = 0.0
        script = []
        for at in sorted(rng.uniform(0.2, 6.0) for _ in range(rng.randint(1, 2))):
            b.run(at - t)
            t = at
            ch = rng.randint(1, 8)
            kind = rng.choice(["stuck_in", "stuck_out", "freeze", "reads"])
            v = rng.choice([0, INVALID_PA, 40000, -30000, 20000]) if kind == "reads" else None
            b.inject(kind, ch, v)
            if v is not None:
                kind += " %d Pa" % v
            script.append("%s ch%d at %.1f s" % (kind, ch, at))
        if rng.random() < 0.5:
            b.run(rng.uniform(0.1, 2.0))
            for ch in range(1, 9):
                b.clear(ch)
            b.send(P.SET_GAIT, gait=gait, height_mm=0)
            script.append("clear all, gait again")
        b.run(6.0)
        peak = max(b.peak_kpa)
        if peak > worst[0]:
            worst = (peak, "%s: %s" % (gaits.GAIT_NAMES[gait], "; ".join(script)))
    return worst


def swapped_walking():
    b = F.Bench()
    b.walk()
    b.mark_fault()
    b.distort("swap", 1, other=5)
    b.run(10.0)
    return b


def clock_stopped():
    b = F.Bench()
    b.channel(5, 33)
    b.run(0.1)
    b.mark_fault()
    b.slow_clock(0)
    b.hal.freeze(4)
    b.run(3.0)
    return b


def clock_jump_closed():
    b = F.Bench()
    b.channel(5, 30)
    b.run(2.0)
    b.channel(5, 0, mode=0)
    b.run(0.2)
    b.mark_fault()
    b.hal.override_pa[4] = 0
    b.run(0.1)
    b.tw.clock.advance_us(300 * 1000000)
    b.channel(5, 33)
    b.run(3.0)
    return b


def all_pressurized_at_power_on():
    b = F.Bench(boot=True, start_kpa=[35.0] * 8)
    b.mark_fault()
    b.channel(3, 33)
    b.run(4.0)
    return b


def sensor_faults(n, seed):
    """n sensor faults drawn at random (an offset of 6-8 kPa or under 3, a gain of
    0.5-0.6 or 0.92-1.5, a drift of up to 1 kPa/s, two sensors swapped), on any
    channel, at a random moment of a walk or a 33 kPa hold. The worst true peak."""
    rng = random.Random(seed)
    worst = (-1e9, None)
    for _ in range(n):
        kind = rng.choice(["offset", "gain", "drift", "swap"])
        ch = rng.randint(1, 8)
        other = rng.choice([c for c in range(1, 9) if c != ch])
        size = {"offset": rng.choice([rng.uniform(-8, -6), rng.uniform(-3, 8)]),
                "gain": rng.choice([rng.uniform(0.5, 0.6), rng.uniform(0.92, 1.5)]),
                "drift": rng.uniform(-1, 1), "swap": 0.0}[kind]
        walk = rng.random() < 0.5
        at = rng.uniform(0.0, 6.0)
        b = F.Bench(seed=rng.randrange(3))
        if walk:
            b.walk()
        else:
            b.channel(ch, 33)
        b.run(at)
        b.distort(kind, ch, size, other)
        b.run(8.0)
        peak = max(b.peak_kpa)
        if peak > worst[0]:
            worst = (peak, "%s %.2f on ch%d%s at %.1f s of a %s" % (
                kind, size, ch, " and ch%d" % other if kind == "swap" else "", at,
                "walk" if walk else "33 kPa hold"))
    return worst


def blind_bands():
    """What the board cannot tell from a healthy sensor: an offset of 3-6 kPa that
    appears as a chamber held at 25 kPa is told 33 (on a one-leg and a two-leg
    channel); and the band of gains 0.65-0.92 the slowest-fill check catches from
    lead_s after a fill opens (a gain near 0.9 passes, its chamber within the limit).
    The worst true peak of each."""
    out = []
    worst = (-1e9, None)
    for ch in (5, 3):
        for off in (-3.5, -4.0, -4.5, -5.0, -5.5):
            b = F.Bench()
            b.channel(ch, 25)
            b.run(3.0)
            b.distort("offset", ch, off)       # as the 33 kPa fill starts
            b.channel(ch, 33)
            b.run(4.0)
            if b.peak_kpa[ch - 1] > worst[0]:
                worst = (b.peak_kpa[ch - 1], "%+.1f kPa on ch%d" % (off, ch))
    out.append(("an offset of 3-6 kPa appearing as a fill starts",) + worst)
    worst = (-1e9, None)
    for g in (0.65, 0.7, 0.72, 0.75, 0.8, 0.85, 0.87, 0.9, 0.92):
        b = F.Bench()
        b.distort("gain", 5, g)
        b.channel(5, 33)
        b.run(4.0)
        if b.peak_kpa[4] > worst[0]:
            worst = (b.peak_kpa[4], "gain %.2f on ch5" % g)
    out.append(("a gain of 0.65-0.92",) + worst)
    return out


def boot_within_tolerance():
    """Power-on with ch5 at 1.5-30 kPa read by a sensor whose offset lies within its
    datasheet tolerance (-2.4 to +2.4 kPa): the boot vent, the zero, then a 33 kPa
    command. The worst true peak and where."""
    worst = (-1e9, None)
    for off in (-2.4, -1.0, 0.0, 1.0, 2.4):
        for start in (1.5, 3.0, 5.0, 10.0, 30.0):
            o = [0.0] * 8
            o[4] = off
            p = [0.0] * 8
            p[4] = start
            b = F.Bench(boot=True, start_kpa=p, offsets_kpa=o)
            b.channel(5, 33)
            b.run(4.0)
            if b.peak_kpa[4] > worst[0]:
                worst = (b.peak_kpa[4], "offset %+.1f kPa, at %.1f kPa" % (off, start))
    return worst


def fill_rates():
    """The worst-case fill: a chamber alone on its pump from -20 kPa, the largest
    dp/dt / (1 - p / 70 kPa) seen at 0-60 kPa (the bound's line through the stall)."""
    amap = default_actuator_map()
    out = []
    for ch, what in ((5, "single chamber (ch5-8)"), (1, "two-leg channel (ch1-4)")):
        pl = Pneumatics(_params.make(), *amap[:4], n_pumps=6)
        i = ch - 1
        pl.pressure_kpa[i] = -20.0
        v = bytearray(16)
        pu = bytearray(6)
        v[amap[0][i]] = 1
        pu[amap[1][i]] = 1
        worst = 0.0
        for _ in range(400):
            pl.command(v, pu)
            p0 = pl.pressure_kpa[i]
            pl.step(0.01)
            if 0.0 <= p0 < 60.0:
                worst = max(worst, (pl.pressure_kpa[i] - p0) / 0.01 / (1 - p0 / 70.0))
        out.append((what, worst))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=50, help="random fault scripts (0: none)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    cal = calibration.load()
    lim = cal.channel(5).limit_kpa
    rows = []
    for ch in (5, 1, 8):
        rows.append(row("ch%d's fill valve stuck open during a walk" % ch,
                        F.stuck_fill_valve_walking(ch), ch))
    rows.append(row("ch5 at 30 kPa, its fill valve sticks, ch6 (same pump) told 33 kPa",
                    stuck_while_other_fills(), 5))
    rows.append(row("ch5 holding 25 kPa, its sensor freezes, then a 33 kPa command",
                    F.frozen_while_holding(), 5))
    b, peaks = F.frozen_at_zero_cleared(4)
    rows.append(row("ch5's sensor at 0, CLEAR_FAULT and the command again, 4 times", b, 5,
                    "peaks %s; clears: %s" % (", ".join("%.1f" % p for p in peaks),
                                              ", ".join(b.reply(s) for s in b.clears))))
    rows.append(row("ch5's sensor at 0, CLEAR_FAULT and a 33 kPa command every tick, 3 s",
                    clear_spam(), 5))
    b, refused = frozen_and_stuck_cleared()
    rows.append(row("ch5's sensor at 0 and its fill valve stuck, walking; clear, vent, "
                    "clear, walk, 4 times", b, 5, "%d of 8 clears refused" % refused))
    b = F.pressurized_at_power_on(30.0)
    rows.append(row("power-on with ch5 at 30 kPa, then a 33 kPa command", b, 5,
                    "the boot vent took %.2f s; zero faults: %s; time to safe: the "
                    "command's own fill" % (b.boot_vent_took_s, b.hal.zero_faults or "none")))
    b = F.pressurized_at_power_on(30.0, stuck=(4,))
    rows.append(row("power-on with ch5 at 30 kPa and its sensor stuck at atmosphere, then a "
                    "33 kPa command", b, 5, "the command: %s" % b.reply(b.cmd)))
    b = F.pressurized_at_power_on(30.0, boot_vent_s=0.0)
    rows.append(row("power-on with ch5 at 30 kPa and no time to vent (boot_vent_s 0)", b, 5,
                    "the 33 kPa command: %s" % b.reply(b.cmd)))
    rows.append(row("ch5's sensor 6 kPa low from the start, then a 33 kPa command",
                    F.sensor_distorted("offset", -6.0, 4.0), 5))
    rows.append(row("ch5's sensor drifting down 0.3 kPa/s while it holds 33 kPa (20 s)",
                    F.sensor_distorted("drift", -0.3, 20.0), 5))
    rows.append(row("ch5's sensor with a gain of 0.7, then a 33 kPa command", F.sensor_distorted("gain", 0.7, 4.0), 5))
    rows.append(row("ch5's sensor with a gain of 0.75, then a 33 kPa command",
                    F.sensor_distorted("gain", 0.75, 4.0), 5))
    rows.append(row("ch5's reading 40 ticks (0.4 s) stale, then a 33 kPa command",
                    F.late_reading_fills((5,), 40), 5))
    rows.append(row("every reading 40 ticks stale (the ADC), then ch5 told 33 kPa",
                    F.late_reading_fills(range(1, 9), 40), 5))
    rows.append(row("ch5's reading lagging its chamber 0.35 s, then a 33 kPa command",
                    F.lagging_reading_fills(0.35), 5))
    b = F.offset_drifts_as_it_vents(8, 0.0, -50.0, -15.0)
    rows.append(row("walking, ch8's offset drifts to -15 kPa at 50 kPa/s from the start "
                    "(its vacuum path runs)", b, 8, "worst chamber %.1f kPa" % max(b.peak_kpa)))
    b = F.offset_drifts_as_it_vents(8, 3.3, -50.0, -20.0)
    rows.append(row("walking, ch8's offset drifts to -20 kPa at 50 kPa/s from 3.3 s", b, 8,
                    "worst chamber %.1f kPa" % max(b.peak_kpa)))
    rows.append(row("power-on with ch5 at 20 kPa, its offset drifts to -20 kPa at 100 kPa/s "
                    "during the first fill's proving probe",
                    F.offset_drifts_during_the_boot_probe(), 5))
    b = F.reading_jumps_mid_walk(3.4)
    rows.append(row("ch8's sensor jumps to -30 kPa 3.4 s into a walk", b, 8,
                    "worst chamber %.1f kPa" % max(b.peak_kpa)))
    b = swapped_walking()
    rows.append(row("ch1's and ch5's sensors swapped while walking", b, 5,
                    "faults: ch1 %s, ch5 %s" % (FAULT_NAMES[b.core.safety.fault[0]],
                                                FAULT_NAMES[b.core.safety.fault[4]])))
    b = F.stuck_behind_a_stuck_reading(8.0)
    rows.append(row("turning left, ch8's fill valve sticks open and its sensor reads -15 kPa; "
                    "every fault cleared", b, 8, "faults: %s" % ", ".join(
                        "ch%d %s" % (k + 1, FAULT_NAMES[f])
                        for k, f in enumerate(b.core.safety.fault) if f)))
    rows.append(row("ch5 fills, its sensor freezes and the board's clock stops",
                    clock_stopped(), 5))
    rows.append(row("ch5 at 30 kPa, closed, its sensor drops to 0, the clock jumps 300 s, "
                    "then a 33 kPa command", clock_jump_closed(), 5))
    b = all_pressurized_at_power_on()
    rows.append(row("power-on with all eight chambers at 35 kPa, then ch3 told 33 kPa", b, 3,
                    "the boot vent took %.2f s; zero faults: %s" % (
                        b.boot_vent_took_s, b.hal.zero_faults or "none")))
    print("Limit %.0f kPa (every channel); the tests' margin: limit + 2 kPa.\n" % lim)
    print("| fault | worst true kPa | time to safe | channel's fault | note |")
    print("|---|---|---|---|---|")
    for name, peak, t, fault, note in rows:
        print("| %s | %.1f | %.2f s | %s | %s |" % (name, peak, t, fault, note))
    try:
        calibration.load(overrides={"parts": {"extension": {"limit_kpa": 36000,
                                                            "range_kpa": [-20000, 33000]}}})
        pa = "ACCEPTED"
    except calibration.CalibrationError as e:
        pa = "refused: %s" % e
    print("| a calibration written in Pa | - | - | - | %s |" % pa)
    try:
        calibration.load(overrides={"parts": {"extension": {"fill_kpa_s": 1}},
                                    "sensor_check": {"follow_s": 1.0}})
        weak = "ACCEPTED"
    except calibration.CalibrationError as e:
        weak = "refused: %s" % e
    print("| a calibration with fill_kpa_s 1 and follow_s 1 | - | - | - | %s |" % weak)
    peak, where = boot_within_tolerance()
    print("\npower-on, sensor offsets within tolerance x power-on pressures 1.5-30 kPa, then "
          "33 kPa: worst true peak %.1f kPa (%s)" % (peak, where))
    print("\nnot told from a healthy sensor (docs/firmware-safety.md):")
    for what, peak, where in blind_bands():
        print("  %s: worst true peak %.1f kPa (%s)" % (what, peak, where))
    if a.random:
        peak, what = sensor_faults(a.random, a.seed)
        print("\n%d random sensor faults (seed %d): worst true peak %.1f kPa (%s)"
              % (a.random, a.seed, peak, what))
        peak, script = random_faults(a.random, a.seed)
        print("\n%d random fault scripts (seed %d): worst true peak %.1f kPa (%s)"
              % (a.random, a.seed, peak, script))
    print("\nworst-case fill rates at atmosphere, the pump alone on the chamber "
          "(calibration fill_kpa_s, line to fill_stall_kpa 70):")
    for what, r in fill_rates():
        print("  %s: %.1f kPa/s" % (what, r))


if __name__ == "__main__":
    main()
