"""A tracker's cost does not grow with the path's point count: it follows the path
simplified to within 1 mm (corners, arcs and height steps kept) and every nearest-
point search goes through a segment index. Counted in segments asked (deterministic);
the CPU figures are tools/bench_trackers.py --density's."""
import math
import random

import pytest
from hypothesis import given, settings, strategies as st

from sorx import paths, scenarios, trackers, tracking
from sorx.sim2d import path_shapes as S


def _work(step_m, name):
    """Segments asked over 150 decisions of a tracker fed poses along an S-curve,
    wobbling about it (no twin)."""
    path = S.s_curve(step_m=step_m)
    trk = trackers.make(name, path)
    run = tracking.Run(path, trk)
    rng = random.Random(0)
    for k in range(150):
        s = path.length * k / 160
        x, y, h, z = path.at(s)
        off = 0.06 * math.sin(k / 7.0)
        t = 0.1 * k
        run.on_pose(t, x - off * math.sin(h), y + off * math.cos(h), z,
                    h + rng.uniform(-0.2, 0.2))
        run.decide(t)
    return path.index().visits + trk.path.index().visits


@pytest.mark.parametrize("name", sorted(trackers.TRACKERS))
def test_a_1mm_polyline_asks_about_as_many_segments_as_a_20mm_one(name):
    sparse, dense = _work(0.02, name), _work(0.001, name)
    # 20 times the points: the index's depth grows by its log (a scan of the window
    # asks 10-20 times as many); the CPU time, within 1.3x (bench_trackers --density)
    assert dense <= 3 * sparse, (dense, sparse)


def _dist_to(path, x, y):
    return paths.nearest(path, x, y)[0]


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 10 ** 6), st.sampled_from([0.001, 0.003, 0.02]))
def test_the_simplified_path_is_within_its_tolerance_both_ways(seed, step_m):
    rng = random.Random(seed)
    if rng.random() < 0.5:
        path = S.s_curve(step_m=step_m, amplitude_m=rng.uniform(0.05, 0.5))
    else:
        path = S.spiral(turns=rng.uniform(0.3, 1.2), step_m=step_m)
    simple = paths.simplified(path, 0.001)
    assert len(simple.segments) < len(path.segments)
    assert simple.at(0.0)[:2] == pytest.approx(path.at(0.0)[:2], abs=1e-12)
    assert simple.end()[:2] == pytest.approx(path.end()[:2], abs=1e-12)
    for k in range(30):
        x, y, _, _ = path.at(path.length * k / 29)
        assert _dist_to(simple, x, y) <= 0.001 + 1e-9
        x, y, _, _ = simple.at(simple.length * k / 29)
        assert _dist_to(path, x, y) <= 0.001 + 1e-9


def test_corners_arcs_and_height_steps_are_kept():
    for path in (scenarios.varheight(), S.zigzag(), S.square(), S.height_steps(),
                 S.hairpin(), S.random_smooth(2), scenarios.arc()):
        assert paths.simplified(path) is path, path.name
    # a height ramp along a straight line is kept as a ramp
    ramp = paths.polyline([(0, 0.01 * k, 0.125 + 0.0005 * k) for k in range(40)])
    simple = paths.simplified(ramp)
    assert len(simple.segments) == 1
    assert simple.at(0.2)[3] == pytest.approx(ramp.at(0.2)[3], abs=1e-9)
    step = paths.polyline([(0, 0, 0.128), (0, 0.5, 0.128), (0, 0.5, 0.136), (0, 1, 0.136)])
    assert [round(s.z0, 3) for s in paths.simplified(step).segments] == [0.128, 0.136]
