"""`distance_m` is the distance to the nearest point of the WHOLE path (the point the
tracker projects on is searched near its progress: `window_distance_m`), and the
segment index finds exactly what a scan of every segment finds."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from sorx import paths, trackers, tracking
from sorx.sim2d import path_shapes as S


def _scan(path, x, y, lo, hi):
    """Every segment, one by one: the first of the lowest distance."""
    best = None
    for i, seg in enumerate(path.segments):
        s0 = path.starts[i]
        if path.ends[i] < lo or s0 > hi:
            continue
        d2, s_loc, px, py, _ = seg.near(x, y, max(lo - s0, 0.0), min(hi - s0, seg.length))
        if best is None or d2 < best[0]:
            best = (d2, s0 + s_loc, i, px, py)
    return best


_PATHS = {"spiral": S.spiral(turns=1.5, step_m=0.01), "zigzag": S.zigzag(legs=6),
          "figure_eight": S.figure_eight(), "smooth": S.random_smooth(4, n=9, length_m=5.0),
          "square": S.square()}


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(_PATHS)), st.floats(-2.5, 2.5), st.floats(-2.0, 5.0),
       st.floats(0.0, 1.0), st.sampled_from([0.05, 0.5, 0.6, 100.0]))
def test_the_index_finds_what_a_scan_of_every_segment_finds(name, x, y, frac, window_m):
    path = _PATHS[name]
    lo = frac * path.length
    assert path.index().nearest(x, y, lo, lo + window_m) == _scan(path, x, y, lo,
                                                                  lo + window_m)


def test_the_index_asks_few_segments_of_a_dense_path():
    path = S.spiral(turns=2, step_m=0.001)
    idx = path.index()
    n = 0
    for k in range(50):
        x, y = 0.02 * k - 0.5, 0.03 * k - 0.7
        before = idx.visits
        idx.nearest(x, y, 0.0, path.length)
        n = max(n, idx.visits - before)
    assert len(path.segments) > 5000 and n < 0.02 * len(path.segments), n


def test_distance_m_is_to_the_nearest_point_where_the_path_comes_back():
    """On a spiral the tracker's point is the one along its progress; the next turn
    out is nearer to a centre that drifted outward: distance_m says so."""
    path = S.spiral(turns=2, pitch_m=0.3, step_m=0.02)
    trk = trackers.make("corridor", path)
    run = tracking.Run(path, trk)
    # the centre drifts outward from the first turn toward the second as it goes
    t = 0.0
    for k in range(1, 200):
        s = path.length * 0.3 * k / 200       # within the first turn
        x, y, h, z = path.at(s)
        off = 0.25 * k / 200                      # to the right: outward
        px, py = x + off * math.sin(h), y - off * math.cos(h)
        t += 0.1
        run.on_pose(t, px, py, z, h)
        run.decide(t)
    rep = run.report("spiral", 0.0)
    pairs = list(zip(rep["_trace"]["e"], rep["_trace"]["xy"]))
    for (t_, cross, s, z, dist), (_, x, y, _) in pairs[::10]:
        assert dist == pytest.approx(paths.nearest(path, x, y)[0], abs=1e-12)
        brute = min(math.hypot(x - seg.at(k * seg.length / 20)[0],
                               y - seg.at(k * seg.length / 20)[1])
                    for seg in path.segments for k in range(21))
        assert dist <= brute + 1e-12
    assert rep["window_distance_m"]["max"] > rep["distance_m"]["max"] + 0.03, rep
    assert rep["window_distance_m"]["max"] >= 0.24, rep
