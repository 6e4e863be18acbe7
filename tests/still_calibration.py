"""The calibration for a plant that does not move (a FakeHAL whose readings the test
sets): the fill bound at its slowest (1 kPa/s) and the sensor check waiting 30 s, so
that sequencing tests are not cut short by either. A file may not say 30 s (the
loader's ceiling is 1 s: beyond it the check is not effective), so it is set on the
loaded object: a test-only calibration for a plant that cannot follow.

conftest.py's `still_cal` should return `load()` (its follow_s 30 is beyond the
calibration's ceiling); until then the modules that need it override that fixture.
"""
from sorx import calibration

SLOW = {"fill_kpa_s": 1}
OVERRIDES = {"sensor_check": {"follow_s": 1.0},
             "parts": {"extension": SLOW, "bending": SLOW},
             "channels": dict((str(c), SLOW) for c in range(1, 9))}


def load():
    cal = calibration.load(overrides=OVERRIDES)
    cal.follow_s = 30.0
    return cal
