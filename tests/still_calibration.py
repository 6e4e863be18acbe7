"""The calibration for a plant that does not move (a FakeHAL whose readings the test
sets): the fill bound at 1 kPa/s and the sensor check waiting 30 s, so
that sequencing tests are not cut short by either. A file may say neither (the
loader's ceiling is 1 s, beyond it the check is not effective; its floor for the
fill is the pneumatics' own rate), so both are set on the loaded object: a
test-only calibration for a plant that cannot follow.

conftest.py's `still_cal` should return `load()` (its follow_s 30 is beyond the
calibration's ceiling); until then the modules that need it override that fixture.
"""
from sorx import calibration

OVERRIDES = {"sensor_check": {"follow_s": 1.0}}


def load():
    cal = calibration.load(overrides=OVERRIDES)
    cal.follow_s = 30.0
    for c in cal.channels:          # below the loader's floor: set on the object
        c.fill_kpa_s = 1.0
        c.fill_pa_ms = 1
        c.fill_min_pa_ms = 0
        c.vent_rows = None
        c.fill_below_rows = None
    return cal
