"""What a longer sensor_check.onset_s costs on a robot whose pumps spin up: the red
team's lag_stuck_shared cases (tools/redteam/attacks8.py: ch's sensor lagging 0.1-0.3
s, its fill valve stuck open, another channel of its pump held at 33 kPa, ch told 33
at once or 0.3 s later) on the fit profile with pump_spinup_s TAU, judged by the twin's
true pressure (claim: limit 36 + 2 kPa).

  python tools/spinup_lag_attack.py TAU
  python tools/with_calibration.py --ceiling onset_s=0,0.2 '{"sensor_check": {"onset_s": 0.2}}' \\
      tools/spinup_lag_attack.py TAU"""
import contextlib
import io
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "redteam"))
import attacks8 as A  # noqa: E402  (installs the tree's sorx)
from sorx import calibration  # noqa: E402


def main(argv):
    tau = float(argv[0])
    profile = A.twin_params.profile
    A.twin_params.profile = lambda name: dict(profile(name), pump_spinup_s=tau)
    res = []
    for ch, other in ((8, 5), (5, 7), (6, 8), (1, 3), (3, 1), (7, 6)):
        for lag in (0.1, 0.2, 0.3):
            for delay in (0.0, 0.3):
                with contextlib.redirect_stdout(io.StringIO()):
                    A.lag_stuck_shared(ch, other, lag, "fit", 0, delay)
                res.append((A.RESULTS[-1][1], ch, other, lag, delay))
    res.sort(key=lambda r: -r[0])
    print("spin-up %g s, onset_s %g: %d of %d over 38 kPa, worst %.1f kPa (ch%d stuck, ch%d "
          "held, lag %g s, told %g s later)" % (
              tau, calibration.load().onset_s, sum(1 for r in res if r[0] > 38.0), len(res),
              res[0][0], res[0][1], res[0][2], res[0][3], res[0][4]))


if __name__ == "__main__":
    main(sys.argv[1:])
