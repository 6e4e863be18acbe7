"""Run a tools/ script with overrides merged into every calibration it loads, e.g. the
red team's attacks on the sensor_check.onset_s that `sorx calibrate rates` measures on a
pump that spins up (at most the loader's 0.2 s):

  python tools/with_calibration.py '{"sensor_check": {"onset_s": 0.1}}' \
      tools/redteam/attacks8.py lag_stuck_shared_sweep

`--ceiling KEY=LO,HI` (repeatable) widens one of sorx.calibration's CEILINGS first, to
measure what a value the loader refuses would cost (`--ceiling onset_s=0,0.2`)."""
import json
import os
import runpy
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()
from sorx import calibration  # noqa: E402


def merged(a, b):
    out = dict(a)
    for k, v in b.items():
        out[k] = merged(out.get(k) or {}, v) if isinstance(v, dict) else v
    return out


def main(argv):
    while argv and argv[0] == "--ceiling":
        key, span = argv[1].split("=")
        lo, hi = span.split(",")
        calibration.CEILINGS[key] = (float(lo), float(hi))
        argv = argv[2:]
    extra = json.loads(argv[0])
    load = calibration.load

    def load_with(path=None, overrides=None, *a, **k):
        return load(path, merged(overrides or {}, extra), *a, **k)
    calibration.load = load_with
    sys.argv = argv[1:]
    sys.path.insert(0, os.path.dirname(os.path.abspath(argv[1])))
    runpy.run_path(argv[1], run_name="__main__")


if __name__ == "__main__":
    main(sys.argv[1:])
