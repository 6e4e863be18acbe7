"""A pump stronger than the calibration says (the twin's pump_flow above the shipped 80)
and a sensor gain of 0.75: what the fill bound and the fill window see, with the shipped
calibration and with a fill rate conservative for the stronger pump. Judged by the
twin's TRUE pressure (limit 36 kPa, claim <= 38), and by false faults on healthy robots.

  python tools/redteam/strong_pump.py [pump_flow] [fill_kpa_s per leg] [healthy N]"""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import calibration
from sorx.sim2d.faults import Bench
import attacks4 as A


def cal_for(fill, fill_min=None):
    """The shipped calibration with fill_kpa_s `fill` a leg (half on the two-leg ch1-4)
    and fill_min_kpa_s `fill_min` a leg (None: the shipped)."""
    over = {"parts": {"extension": {"fill_kpa_s": fill}, "bending": {"fill_kpa_s": fill}},
            "channels": {str(c): {"fill_kpa_s": fill / 2.0} for c in range(1, 5)}}
    if fill_min is not None:
        for p in ("extension", "bending"):
            over["parts"][p]["fill_min_kpa_s"] = fill_min
        for c in range(1, 5):
            over["channels"][str(c)]["fill_min_kpa_s"] = fill_min / 2.0
    return calibration.load(overrides=over)


def gain_case(cal, flow, gain=0.75, ch=5, kpa=33):
    b = Bench(cal=cal, params={"pump_flow": flow})
    b.distort("gain", ch, gain)
    b.channel(ch, kpa)
    b.run(5)
    return b.peak_kpa[ch - 1], b.core.safety.fault[ch - 1]


def healthy_walks(cal, n, flow=None):
    """Healthy robots (attacks4's narrow draws) walking on `cal`: how many latch a fault."""
    import io, contextlib
    trips = 0
    real = A.Bench

    def bench(seed=0, params=None, **kw):
        p = dict(params or {})
        if flow:
            p["pump_flow"] = flow
        return real(seed=seed, cal=cal, params=p, **kw)
    A.Bench = bench
    try:
        for s in range(n):
            with contextlib.redirect_stdout(io.StringIO()):
                fl, pk = A.healthy_one(s, mode="narrow")
            trips += bool(fl)
    finally:
        A.Bench = real
    return trips


if __name__ == "__main__":
    flow = float(sys.argv[1]) if len(sys.argv) > 1 else 120.0
    fill = float(sys.argv[2]) if len(sys.argv) > 2 else 140.0
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    shipped = calibration.load()
    pk, f = gain_case(shipped, flow)
    print("shipped calibration, pump_flow %g, ch5 gain 0.75, 33 kPa: true peak %.1f kPa, "
          "fault %d" % (flow, pk, f))
    ratio = calibration.MIN_FILL_RATIO
    for fmin, r in ((None, ratio), (round(fill * ratio, 1), ratio), (None, 0.5)):
        calibration.MIN_FILL_RATIO = r
        try:
            cal = cal_for(fill, fmin)
        except calibration.CalibrationError as e:
            print("fill_kpa_s %g, fill_min_kpa_s %s: refused: %s" % (fill, fmin, e))
            continue
        finally:
            calibration.MIN_FILL_RATIO = ratio
        if r != ratio:
            print("(the loader's MIN_FILL_RATIO lowered to %g for this row only: the "
                  "shipped loader refuses it)" % r)
        pk, f = gain_case(cal, flow)
        print("fill_kpa_s %g a leg, fill_min_kpa_s %s: pump_flow %g, gain 0.75: true peak "
              "%.1f kPa, fault %d; healthy robots latching a fault: %d of %d at pump_flow "
              "80, %d of %d at %g" % (fill, fmin or "shipped", flow, pk, f,
                                       healthy_walks(cal, n), n, healthy_walks(cal, n, flow),
                                       n, flow))
