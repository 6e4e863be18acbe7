"""The twin's path rates by pressure, and the calibration's rate tables made from them.

For a one-leg chamber (ch5) and a two-leg one (ch1), each alone on its pump: how fast
its vacuum path empties it and its fill path fills it below atmosphere, at each
pressure, on the twin's pneumatics (sim2d/pneumatics.py, profile "first"). Then the
one-leg rows the calibration ships in `parts` (``vent_kpa_s``: [kpa, slowest,
fastest], 0.7 of the twin's slowest and 1.15 of its fastest over the rows either
side, so that the lines between rows stay inside the twin's curve;
``fill_below_kpa_s``: [kpa, slowest], at least ``fill_min_kpa_s``; a channel feeding
two legs moves half), and whether the loaded calibration holds the twin's rates on
both channels.

    python tools/path_rates.py [--profile first]
"""
import argparse
import math

from sorx import calibration
from sorx.pressure_control import default_actuator_map
from sorx.sim2d import params as _params
from sorx.sim2d.pneumatics import Pneumatics

VENT_ROWS = [-40, -30, -20, -17.5, -15, -12.5, -10, -7.5, -5, -2.5, 0, 10, 20, 30, 40]
FILL_ROWS = [-40, -30, -25, -20, -17.5, -15, -12.5, -10, -7.5, -5, -2.5, 0]


def curve(ch, path, start_kpa, profile="first", dt_s=0.001, steps=3000):
    """[(kPa, kPa/s)] along channel ch's path ("in" or "out") from start_kpa, its pump
    alone on it (the valve's delay left out)."""
    vi, pi, vo, po, nv, npump = default_actuator_map(8)
    pl = Pneumatics(_params.make(_params.profile(profile)), vi, pi, vo, po, npump)
    i = ch - 1
    pl.pressure_kpa[i] = start_kpa
    valves, pumps = bytearray(nv), bytearray(npump)
    if path == "out":
        valves[vo[i]], pumps[po[i]] = 1, 1
    else:
        valves[vi[i]], pumps[pi[i]] = 1, 1
    out = []
    for _ in range(steps):
        pl.command(valves, pumps)
        p0 = pl.pressure_kpa[i]
        pl.step(dt_s)
        r = abs(pl.pressure_kpa[i] - p0) / dt_s
        if r > 1e-6:                        # (past the valve's delay)
            out.append((p0, r))
    return out


def span(c, lo, hi):
    rs = [r for p, r in c if lo - 1e-9 <= p <= hi + 1e-9]
    return min(rs), max(rs)


def tables(ch, fill_min_kpa_s, profile="first"):
    vent = curve(ch, "out", 50.0, profile) + curve(ch, "out", -45.0, profile)
    v_rows = []
    for k, p in enumerate(VENT_ROWS):
        a = VENT_ROWS[max(k - 1, 0)]
        b = VENT_ROWS[min(k + 1, len(VENT_ROWS) - 1)]
        lo, hi = span(vent, a, b)
        v_rows.append([p, 0 if k == 0 else math.floor(0.7 * lo), math.ceil(1.15 * hi)])
    fill = curve(ch, "in", -52.0, profile)
    f_rows = []
    for k, p in enumerate(FILL_ROWS):
        a = FILL_ROWS[k - 1] if k else p - 5
        b = FILL_ROWS[min(k + 1, len(FILL_ROWS) - 1)]
        lo, _ = span(fill, a, b)
        f_rows.append([p, int(max(fill_min_kpa_s, math.floor(0.7 * lo)))])
    return vent, fill, v_rows, f_rows


def interp(rows, p, col):
    if p <= rows[0][0]:
        return rows[0][col]
    for a, b in zip(rows, rows[1:]):
        if p <= b[0]:
            return a[col] + (b[col] - a[col]) * (p - a[0]) / (b[0] - a[0])
    return rows[-1][col]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="first")
    args = ap.parse_args()
    cal = calibration.load()
    for ch in (5, 1):
        c = cal.channel(ch)
        vent, fill, v_rows, f_rows = tables(ch, c.fill_min_kpa_s, args.profile)
        print("ch%d (%s), alone on its pump, twin profile %s" % (
            ch, "one leg" if ch > 4 else "two legs", args.profile))
        print("  kPa    vent kPa/s   fill kPa/s")
        for p in (-40, -30, -20, -15, -10, -5, 0, 10, 20, 30, 40):
            v = [r for q, r in vent if abs(q - p) < 0.6]
            f = [r for q, r in fill if abs(q - p) < 0.6]
            print("  %4d   %8.1f   %10s" % (p, v[len(v) // 2] if v else float("nan"),
                                           "%.1f" % f[len(f) // 2] if f and p <= 0 else "-"))
        if ch == 5:
            print("  vent_kpa_s       %s" % v_rows)
            print("  fill_below_kpa_s %s" % f_rows)
        # does the shipped calibration hold the twin's own rates?
        vrows = [(q / 1000.0, lo, hi) for q, lo, hi in c.vent_rows]
        frows = [(q / 1000.0, lo) for q, lo in c.fill_below_rows]
        bad = [(p, r) for p, r in vent if -40 <= p <= 45 and not (
            interp(vrows, p, 1) <= r <= interp(vrows, p, 2))]
        bad += [(p, r) for p, r in fill if -40 <= p <= 0 and r < interp(frows, p, 1)]
        print("  the shipped tables hold the twin's rates: %s" % (
            "yes" if not bad else "NO, e.g. %.1f kPa/s at %.1f kPa" % (bad[0][1], bad[0][0])))


if __name__ == "__main__":
    main()
