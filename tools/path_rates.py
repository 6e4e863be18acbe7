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
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402  (this tree's sorx, not an installed one)
tree_import.install()

from sorx import calibration  # noqa: E402
from sorx.desktop import path_rates as R  # noqa: E402
from sorx.sim2d import params as _params  # noqa: E402


def tables(ch, fill_min_kpa_s, profile="first"):
    """The twin's curves of channel ch, and the one-leg rows made from them."""
    p = _params.make(_params.profile(profile))
    vent = R.twin_curve(ch, "out", 50.0, p) + R.twin_curve(ch, "out", -45.0, p)
    fill = R.twin_curve(ch, "in", -52.0, p)
    v_rows = R.vent_rows([(q, q, r) for q, r in vent])
    f_rows = R.fill_below_rows([(q, q, r) for q, r in fill], fill_min_kpa_s)
    return vent, fill, v_rows, f_rows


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
            R.interp(vrows, p, 1) <= r <= R.interp(vrows, p, 2))]
        bad += [(p, r) for p, r in fill if -40 <= p <= 0 and r < R.interp(frows, p, 1)]
        print("  the shipped tables hold the twin's rates: %s" % (
            "yes" if not bad else "NO, e.g. %.1f kPa/s at %.1f kPa" % (bad[0][1], bad[0][0])))


if __name__ == "__main__":
    main()
