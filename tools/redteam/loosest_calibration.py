"""The loosest calibration sorx.calibration accepts, behind a sensor gain (issue 21).

Every sensor_check key at its loosest (follow_kpa, follow_s and onset_s at their
ceilings, lead_s at 0 and at the shipped 0.08 s), the fill keys at their floors
(fill_kpa_s, fill_stall_kpa, fill_min_kpa_s), leak_tau_s at its ceiling; one channel's
sensor reads `gain` of its chamber from atmosphere and is told 33 kPa. Prints the
twin's true peak per channel and gain (claim: limit 36 + 2 kPa).

  python tools/redteam/loosest_calibration.py [gain ...]
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()
from sorx import calibration as C  # noqa: E402
from sorx.sim2d.faults import Bench  # noqa: E402

CLAIM_KPA = 38.0


def loosest(lead_s=C.CEILINGS["lead_s"][0]):
    """Overrides that make every accepted number as loose as the loader allows."""
    fill = C.FILL_FLOOR_KPA_S
    fmin = max(C.MIN_FILL_FLOOR_KPA_S, C.MIN_FILL_RATIO * fill)
    part = {"fill_kpa_s": fill, "fill_stall_kpa": C.STALL_FLOOR_KPA, "fill_min_kpa_s": fmin,
            "leak_tau_s": C.CEILINGS["leak_tau_s"][1]}
    return {"sensor_check": {"follow_kpa": C.CEILINGS["follow_kpa"][1],
                             "follow_s": C.CEILINGS["follow_s"][1], "lead_s": lead_s,
                             "onset_s": C.CEILINGS["onset_s"][1]},
            "parts": {"extension": dict(part), "bending": dict(part)},
            "channels": dict((str(c), {"fill_kpa_s": fill / 2, "fill_min_kpa_s": fmin / 2})
                             for c in range(1, 5))}


def peak(cal, ch, gain, kpa=33.0, run_s=5.0):
    b = Bench(cal=cal)
    b.distort("gain", ch, gain)
    b.channel(ch, kpa)
    b.run(run_s)
    return b.peak_kpa[ch - 1]


def main(argv):
    gains = [float(g) for g in argv] or [0.7, 0.75, 0.8, 0.82, 0.85]
    for lead_s in (C.CEILINGS["lead_s"][0], 0.08):
        over = loosest(lead_s)
        cal = C.load(overrides=over)
        print("loosest accepted, lead_s %g: %s" % (lead_s, over["sensor_check"]))
        for ch in (5, 8, 1):
            row = ["gain %.2f: %5.1f" % (g, peak(cal, ch, g)) for g in gains]
            print("  ch%d  %s" % (ch, " | ".join(row)))
            sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])
