"""Corners at the robot's limit (issue 24, point 3): the path a planner steers on
(turning.rounded) keeps the least peak distance a robot of turning radius R can keep,
and on the twin the default tracker's peak on generated sharp corners and U-turns
comes near that bound. tools/bench_trackers.py --goals prints the figures."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from sorx import calibration, paths, trackers, turning
from sorx.sim2d import closed_loop, path_shapes as S


def _corner(angle_rad, leg_m, heading, z=0.132):
    """One corner at the origin's leg end, the first leg heading `heading`."""
    x1, y1 = leg_m * math.cos(heading), leg_m * math.sin(heading)
    h2 = heading + angle_rad
    return paths.polyline([(0.0, 0.0, z), (x1, y1, z),
                           (x1 + leg_m * math.cos(h2), y1 + leg_m * math.sin(h2), z)])


def _peak(ref, path, n=1500):
    return max(paths.nearest(path, *ref.at(ref.length * k / n)[:2])[0] for k in range(n + 1))


def _joined(ref):
    for a, b in zip(ref.segments, ref.segments[1:]):
        ax, ay, _, _ = a.at(a.length)
        bx, by, _, _ = b.at(0.0)
        assert math.hypot(ax - bx, ay - by) < 1e-9


@settings(max_examples=40, deadline=None)
@given(st.floats(25, 150), st.sampled_from([-1, 1]), st.floats(0.1, 0.6),
       st.floats(-math.pi, math.pi))
def test_a_rounded_corner_keeps_exactly_the_turning_bound(angle_deg, side, r_turn, heading):
    a = side * math.radians(angle_deg)
    leg = 2.5 * r_turn + 0.5            # room to set the corner up
    path = _corner(a, leg, heading)
    ref = turning.rounded(path, lambda z, s: r_turn)
    assert ref is not path
    _joined(ref)
    bound = turning.corner_bound_m(r_turn, a)
    assert _peak(ref, path) == pytest.approx(bound, rel=0.02, abs=2e-4)
    # nothing tighter than the robot turns, and the same start and end
    assert all(seg.r >= r_turn - 1e-9 for seg in ref.segments if isinstance(seg, paths.Arc))
    assert ref.at(0.0)[:2] == pytest.approx(path.at(0.0)[:2], abs=1e-9)
    assert ref.end()[:2] == pytest.approx(path.end()[:2], abs=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.15, 0.3), st.floats(0.32, 0.6))
def test_a_u_turn_tighter_than_the_robot_is_rounded_to_r_minus_r(r_path, r_turn):
    path = S.hairpin(leg_m=1.5, radius_m=r_path)
    ref = turning.rounded(path, lambda z, s: r_turn)
    _joined(ref)
    assert _peak(ref, path) == pytest.approx(turning.uturn_bound_m(r_turn, r_path),
                                             rel=0.02)


def test_legs_too_short_to_set_up_get_the_widest_tangent_arc():
    """0.5 m legs less the 0.2 m kept at each end leave 0.3 m: the arc tangent to both
    legs 0.3 m from the vertex (radius 0.3 m at 90 deg), though the robot needs 0.6."""
    path = _corner(math.radians(90), 0.5, math.pi / 2)
    ref = turning.rounded(path, lambda z, s: 0.6)
    _joined(ref)
    arcs = [seg for seg in ref.segments if isinstance(seg, paths.Arc)]
    assert len(arcs) == 1 and arcs[0].r == pytest.approx(0.3, rel=1e-9)
    assert arcs[0].at(0.0)[:2] == pytest.approx((0.0, 0.2), abs=1e-9)
    assert _peak(ref, path) == pytest.approx(0.3 * (1 - math.cos(math.pi / 4)), rel=0.01)


def test_gentle_turns_and_wide_arcs_are_left_as_they_are():
    for path in (S.spiral(), S.random_smooth(1), scenarios_line()):
        assert turning.rounded(path, lambda z, s: 0.35) is path


def scenarios_line():
    return paths.line(0.0, 0.0, 0.0, 1.5, 0.132)


@settings(max_examples=15, deadline=None)
@given(st.floats(122, 142), st.floats(30, 150), st.sampled_from([-1, 1]))
def test_at_any_walkable_height_the_tracker_steers_on_the_bound_at_its_turning_radius(
        height_mm, angle_deg, side):
    """The horizon tracker's steered path on the shipped calibration: the bound at
    1.1x the turning radius of the gait rates at that height and side; at a height
    where the robot does not turn (142 mm), the corner as it is."""
    cal = calibration.load()
    model = trackers.model_for(cal)
    r_turn = turning.turning_radius_m(model, height_mm, side)
    a = side * math.radians(angle_deg)
    leg = 4.0 * r_turn + 0.5 if r_turn < float("inf") else 2.0
    path = _corner(a, leg, math.pi / 2, z=height_mm / 1000)
    t = trackers.make("horizon", path, cal=cal)
    if r_turn == float("inf"):
        assert t.reference is t.path
        return
    assert _peak(t.reference, path) == pytest.approx(
        turning.corner_bound_m(1.1 * r_turn, a), rel=0.02, abs=2e-4)


def test_the_reference_follows_what_the_robot_learns():
    """A robot that turns less than its calibration: once the learned factor moves
    the turning radius by 10 %, the corners are rounded wider."""
    t = trackers.make("horizon", S.corner(90.0, leg_m=1.5), cal=calibration.load())
    first = [seg.r for seg in t.reference.segments if isinstance(seg, paths.Arc)]
    t.model.scale(1.0, 0.8, 0.8)
    x, y, _, _ = t.reference.at(0.3)
    proj = t.projector.project(x, y)
    assert t._relearned(x, y, proj)
    again = [seg.r for seg in t.reference.segments if isinstance(seg, paths.Arc)]
    assert again[0] == pytest.approx(first[0] / 0.8, rel=1e-6)
    assert t._ref_progress == pytest.approx(0.3, abs=0.02)
    assert not t._relearned(x, y, proj)          # no change since: no rebuild


# ---- on the twin -----------------------------------------------------------------------

def _bound(path, kind, v):
    model = trackers.model_for(calibration.load()).at_height(path.at(0.0)[3] * 1000.0)
    return S.turning_bound_m(model, kind, angle_deg=v, radius_m=v)


@settings(max_examples=3, deadline=None, derandomize=True)
@given(st.sampled_from(["corner", "uturn"]), st.floats(0, 1), st.sampled_from([-1, 1]),
       st.integers(0, 2))
def test_sharp_corners_and_u_turns_come_near_the_turning_bound(kind, u, side, seed):
    """Generated corners of 90-150 deg (either way) and U-turns of r 0.15-0.3 m at
    132 mm: every end reached, the peak within 2.2x the bound (the trackers before
    corners were planned at the robot's limit: 2.3-7x, a 150 deg corner not ended)."""
    if kind == "corner":
        v = 90.0 + 60.0 * u
        path = _corner(side * math.radians(v), 1.5, math.pi / 2)
    else:
        v = 0.15 + 0.15 * u
        path = S.hairpin(leg_m=1.0, radius_m=v)
    r = closed_loop.run(path=path, seed=seed)
    b = _bound(path, kind, v)
    assert r["reached_end"], r["stop_reason"]
    assert r["distance_m"]["max"] <= 2.2 * b, (r["distance_m"]["max"], b)
