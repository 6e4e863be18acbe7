"""The static and pressure models against the paper's own numbers."""
import json
import math

import pytest
from hypothesis import given, settings, strategies as st
from strength import examples

from sorx import calibration, pose
from sorx.polynomial import PressureModel, UnreachableError


def test_table_ii_is_the_shipped_default(cal):
    assert cal.models["one_w"].coeffs == [0.017, 0.492, 53.801]
    assert cal.models["two_w"].coeffs == [0.010, 0.309, 56.821]
    assert cal.models["theta"].coeffs == [0.010, 0.0153]
    assert [c.eps_kpa for c in cal.channels] == [5, 10, 5, 10, 5, 10, 5, 10]


def test_single_leg_side_pressures_match_the_paper(cal):
    # Section V-A: 16.93 and 2.26 kPa on the single-leg side for 132 and 120 mm
    one = cal.models["one_w"]
    assert one.inverse(132 - 65) == pytest.approx(16.93, abs=0.01)
    assert one.inverse(120 - 65) == pytest.approx(2.26, abs=0.01)


def test_double_leg_side_pressures_are_near_the_paper(cal):
    # The paper prints 19.75 and -8.11 kPa; Table II's rounded coefficients give
    # 20.00 and -7.93 (the paper presumably used unrounded ones). Within 0.3 kPa.
    two = cal.models["two_w"]
    assert two.inverse(67) == pytest.approx(19.999, abs=0.01)
    assert two.inverse(55) == pytest.approx(-7.927, abs=0.01)
    assert abs(two.inverse(67) - 19.75) < 0.3
    assert abs(two.inverse(55) - -8.11) < 0.3


def test_published_roll_example(cal):
    # 12 mm difference between sides -> 0.17 rad by eq. 2 as published
    h, phi = pose.published_pose(cal, {1: 55.0, 3: 55.0, 5: 67.0}, "A")
    assert h == pytest.approx(65 + 61)
    assert phi == pytest.approx(0.17, abs=0.005)
    # the plane through the feet has about half that roll: atan(12 / 140)
    _, roll, pitch = pose.exact_pose(cal, {1: 55.0, 3: 55.0, 5: 67.0}, "A")
    assert roll == pytest.approx(math.atan(12 / 140.0), abs=1e-9)
    assert pitch == pytest.approx(0.0, abs=1e-12)


def test_exact_pose_signs_follow_rep103(cal):
    # left side higher -> roll > 0; front higher (longer front leg) -> pitch < 0
    feet = [(115.0, -70.0, -130.0), (-115.0, -70.0, -120.0), (0.0, 70.0, -125.0)]
    h, roll, pitch = pose.plane_pose(feet)
    assert pitch < 0
    feet = [(115.0, -70.0, -120.0), (-115.0, -70.0, -120.0), (0.0, 70.0, -130.0)]
    assert pose.plane_pose(feet)[1] > 0


@given(h=st.floats(121, 144), roll=st.floats(-0.05, 0.05), tripod=st.sampled_from("AB"),
       model=st.sampled_from(pose.ROLL_MODELS))
def test_inverse_then_forward_is_identity(cal, h, roll, tripod, model):
    lengths = pose.leg_lengths_for(cal, h, roll, tripod, model)
    if model == pose.PUBLISHED:
        h2, roll2 = pose.published_pose(cal, lengths, tripod)
    else:
        h2, roll2, pitch = pose.exact_pose(cal, lengths, tripod)
        assert pitch == pytest.approx(0, abs=1e-9)
    assert h2 == pytest.approx(h, abs=1e-9)
    assert roll2 == pytest.approx(roll, abs=1e-9)


@given(p=st.floats(-15.4, 36))
def test_pressure_inverse_roundtrip(cal, p):
    two = cal.models["two_w"]  # rising above its vertex at -15.45 kPa
    assert two.inverse(two(p)) == pytest.approx(p, abs=1e-6)


def test_inverse_picks_the_rising_branch_where_the_fit_folds(cal):
    one = cal.models["one_w"]   # minimum at p = -14.47 kPa inside [-20, 36]
    y = one(-18.0)
    assert one.inverse(y) == pytest.approx(-2 * 0.492 / (2 * 0.017) + 18.0, abs=1e-6)


@settings(max_examples=examples(1000), database=None)
@given(coeffs=st.lists(st.floats(-2, 2), min_size=2, max_size=6), t=st.floats(0, 1))
def test_any_degree_inverse_hits_its_target(coeffs, t):
    m = PressureModel("poly", coeffs, "mm", -20, 36)
    y = m.y_min + t * (m.y_max - m.y_min)
    p = m.inverse(y)
    assert -20 <= p <= 36
    assert m(p) == pytest.approx(y, abs=1e-6 * max(1.0, abs(y)))


@settings(max_examples=examples(500), database=None)
@given(coeffs=st.lists(st.floats(-2, 2), min_size=2, max_size=4),
       end=st.sampled_from(["min", "max"]), nudge=st.floats(-1e-9, 1e-9))
def test_a_target_at_the_end_of_the_reachable_interval_is_that_end(coeffs, end, nudge):
    """A target a rounding past a monotone piece's end is never bisected as if the
    piece bracketed it (that walked to the far end of the range)."""
    m = PressureModel("poly", coeffs, "mm", -20, 36)
    y = (m.y_min if end == "min" else m.y_max) + nudge
    p = m.inverse(y)
    assert m(p) == pytest.approx(y, abs=1e-6 * max(1.0, abs(y)))


def test_the_lowest_height_gets_the_lowest_pressure_not_the_highest(cal):
    # 119.4339749999 mm is a hair below the minimum height: channel 3 (two_w) must sit
    # at the fit's vertex (-15.45 kPa), not at the top of its range (33 kPa)
    ch = pose.feedforward(cal, 119.4339749999)["channels"]
    assert ch[3][0] == "depressurize" and ch[3][1] == pytest.approx(-15.45, abs=0.01)


def test_out_of_range_targets_are_refused_with_the_interval(cal):
    with pytest.raises(UnreachableError) as e:
        cal.models["two_w"].inverse(100.0)
    msg = str(e.value)
    assert "two_w" in msg and "100.000" in msg and "54.434" in msg and "80.905" in msg
    with pytest.raises(UnreachableError):
        cal.models["theta"].forward(60.0)
    with pytest.raises(UnreachableError):
        cal.models["theta"].inverse(float("nan"))


def test_feedforward_setpoints(cal):
    ff = pose.feedforward(cal, 132.0, 0.0, "A")
    ch = ff["channels"]
    assert ch[3] == ("pressurize", pytest.approx(19.999, abs=0.01))   # E1+E3, two_w
    assert ch[7] == ("pressurize", pytest.approx(16.927, abs=0.01))   # E5, one_w
    for c in (1, 2, 4, 5, 6, 8):
        assert ch[c] == ("depressurize", cal.rest_kpa)
    ffb = pose.feedforward(cal, 132.0, 0.0, "B")["channels"]
    assert ffb[1][1] == pytest.approx(19.999, abs=0.01)   # E4+E6, double side
    assert ffb[5][1] == pytest.approx(16.927, abs=0.01)   # E2, single side
    low = pose.feedforward(cal, 120.0)["channels"]
    assert low[3] == ("depressurize", pytest.approx(-7.927, abs=0.01))


def test_feedforward_refuses_unreachable_height_naming_the_range(cal):
    with pytest.raises(UnreachableError) as e:
        pose.feedforward(cal, 200.0)
    assert "[119.4, 142.9] mm" in str(e.value)


def test_calibration_file_overrides_and_validation(tmp_path):
    f = tmp_path / "cal.json"
    f.write_text(json.dumps({"channels": {"3": {"eps_kpa": 2}},
                             "models": {"one_w": {"coeffs": [0.5, 50.0]}}}))
    cal = calibration.load(str(f))
    assert cal.channel(3).eps_pa == 2000 and cal.channel(1).eps_pa == 5000
    assert cal.models["one_w"].coeffs == [0.5, 50.0]
    for bad, key in (({"channels": {"9": {}}}, "unknown key channels.9"),
                     ({"parts": {"extension": {"eps_kpa": "x"}}}, "eps_kpa"),
                     ({"models": {"theta": {"range_kpa": [5, 1]}}}, "range_kpa"),
                     ({"gait": {"bend_kpa": 80}}, "bend_kpa"),
                     ({"plausible_kpa": [-600000, 150]}, "plausible_kpa")):
        f.write_text(json.dumps(bad))
        with pytest.raises(calibration.CalibrationError, match=key):
            calibration.load(str(f))
    f.write_text("{not json")
    with pytest.raises(calibration.CalibrationError, match="not valid JSON"):
        calibration.load(str(f))
