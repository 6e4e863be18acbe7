"""Calibration edges the loader accepts, against a sensor stuck at 0 / frozen mid-fill."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import calibration
from sorx.sim2d.faults import Bench

LIM = 36.0


def run(name, over, fault):
    try:
        cal = calibration.load(overrides=over)
    except calibration.CalibrationError as e:
        print("%-70s refused: %s" % (name, e))
        return
    b = Bench(cal=cal)
    fault(b)
    pk = max(b.peak_kpa)
    print("%-70s peak %5.1f %s faults=%s" % (name, pk, "BROKE" if pk > LIM + 2 else "held",
                                             list(b.core.safety.fault)))


def stuck0(b):
    b.hal.override_pa[4] = 0
    b.channel(5, 33); b.run(3)


def freeze_mid(b):
    b.channel(5, 33); b.run(0.15); b.hal.freeze(4); b.run(3)


def stuck_valve_ch6(b):
    b.channel(5, 30); b.run(2); b.plant.stick_valve(b.plant.valve_in[4], 1)
    b.channel(6, 33); b.run(4)


def ext(**kw):
    return {"parts": {"extension": dict(kw), "bending": dict(kw)}}


CASES = [
    ("shipped", {}),
    ("fill_kpa_s 1", ext(fill_kpa_s=1)),
    ("fill_kpa_s 1, follow_s 1", dict(ext(fill_kpa_s=1), sensor_check={"follow_s": 1.0})),
    ("follow_s 1", {"sensor_check": {"follow_s": 1.0}}),
    ("follow_kpa 5, follow_s 1, fill 1", dict(ext(fill_kpa_s=1),
                                              sensor_check={"follow_s": 1.0, "follow_kpa": 5})),
    ("lead_s 0", {"sensor_check": {"lead_s": 0.0}}),
    ("fill_stall_kpa 36.01", ext(fill_stall_kpa=36.01)),
    ("fill_stall 36.01 fill 1 follow_s 1", dict(ext(fill_stall_kpa=36.01, fill_kpa_s=1),
                                               sensor_check={"follow_s": 1.0})),
    ("eps 50", ext(eps_kpa=50)),
    ("vent timeout 30", {"vent": {"timeout_s": 30, "band_kpa": 10}}),
    ("plausible [-101.3, 36.01]", {"plausible_kpa": [-101.3, 36.01]}),
]

if __name__ == "__main__":
    for name, over in CASES:
        for fname, f in (("stuck0", stuck0), ("freeze_mid", freeze_mid),
                         ("stuck fill + ch6", stuck_valve_ch6)):
            try:
                run(name + " / " + fname, over, f)
            except Exception as e:
                print(name, fname, "ERROR", type(e).__name__, e)
