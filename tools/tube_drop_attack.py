"""A fault that looks like a tube's drop: the calibration's tube_drop_kpa lets a
reading step down by up to the drop as a fill closes (the air in the tube settling),
so a sensor offset that walks in at that moment passes for it. Judged by the twin's
true chamber pressure (claim: limit 36 + 2 kPa), on the twin (profile default or fit)
with tubes dropping ROBOT kPa, calibrated with every channel's tube_drop_kpa at CAL:

  ch told 20 kPa; as its fill closes its sensor gains an offset of -x kPa (x = 0.5 to
  6); then told 33 kPa and held 3 s (hold), or walking with the offset entering at a
  fill's close of ch 3-8 s in (walk).

  python tools/tube_drop_attack.py [CAL] [ROBOT] [profile] [hold|walk]
  (defaults: 4 0 default hold; CAL 0 is the board without the allowance)"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()
from sorx import calibration, gaits, protocol as P  # noqa: E402
from sorx.sim2d import params as twin_params  # noqa: E402
from sorx.sim2d.faults import Bench  # noqa: E402


def case(ch, x, cal_kpa, robot_kpa, prof, how, seed=0):
    cal = calibration.load(None, {"channels": dict(
        (str(c), {"tube_drop_kpa": cal_kpa}) for c in range(1, 9))}) if cal_kpa else None
    p = dict(twin_params.profile(prof) if prof != "default" else {}, tube_drop_kpa=robot_kpa)
    b = Bench(seed=seed, cal=cal, params=p)
    i = ch - 1
    ctrl = b.core.ctrl
    vin = ctrl.valve_in[i]
    if how == "hold":
        b.channel(ch, 20.0)
        was = 0
        for _ in range(400):
            b.run(0.01)
            if was and not ctrl.valves[vin]:
                break
            was = ctrl.valves[vin]
        b.distort("offset", ch, -x)
        b.run(0.3)
        b.channel(ch, 33.0)
        b.run(3.0)
    else:
        b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
        b.run(3.0 + (x * 0.37) % 5.0)
        was = 0
        for _ in range(700):
            b.run(0.01)
            if was and not ctrl.valves[vin]:
                break
            was = ctrl.valves[vin]
        b.distort("offset", ch, -x)
        b.run(10.0)
    return max(b.peak_kpa), b.core.safety.fault[i]


def main(argv):
    cal_kpa = float(argv[0]) if argv else 4.0
    robot_kpa = float(argv[1]) if len(argv) > 1 else 0.0
    prof = argv[2] if len(argv) > 2 else "default"
    how = argv[3] if len(argv) > 3 else "hold"
    res = []
    for ch in (1, 2, 3, 5, 7, 8):
        for x in (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0):
            peak, f = case(ch, x, cal_kpa, robot_kpa, prof, how)
            res.append((peak, ch, x, f))
    res.sort(reverse=True)
    print("tube_drop_kpa %g, tubes dropping %g kPa (%s, %s): %d of %d over 38 kPa, %d over "
          "36, worst %.1f kPa (ch%d, offset -%g kPa, fault %d)" % (
              cal_kpa, robot_kpa, prof, how, sum(1 for r in res if r[0] > 38.0), len(res),
              sum(1 for r in res if r[0] > 36.0), res[0][0], res[0][1], res[0][2], res[0][3]))


if __name__ == "__main__":
    main(sys.argv[1:])
