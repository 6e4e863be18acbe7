import math
import re

import pytest
from hypothesis import given, strategies as st

from sorx import paths, scenarios


def test_line_projection_and_signed_cross_track():
    p = scenarios.line()
    pr = paths.Projector(p)
    a = pr.project(0.03, 0.5)          # right of a path heading +y
    assert a.cross_track == pytest.approx(-0.03) and a.s == pytest.approx(0.5)
    assert a.heading == pytest.approx(math.pi / 2) and a.z == pytest.approx(0.132)
    b = pr.project(-0.02, 0.6)
    assert b.cross_track == pytest.approx(0.02)
    assert not b.beyond_end and not pr.project(0.0, 1.51).beyond_end   # beyond the window
    for y in (1.0, 1.4):
        pr.project(0.0, y)
    assert pr.project(0.0, 1.51).beyond_end


def test_arc_projection_matches_the_circle():
    p = scenarios.arc()
    pr = paths.Projector(p, window_m=2.0)
    ang = math.radians(30)
    for r, sign in ((0.95, 1), (1.05, -1)):        # inside the left turn is left
        x, y = -1 + r * math.cos(ang), r * math.sin(ang)
        pr.progress = 0.0
        q = pr.project(x, y)
        assert q.s == pytest.approx(ang, abs=1e-9)
        assert q.cross_track == pytest.approx(sign * 0.05, abs=1e-9)
    assert p.length == pytest.approx(math.pi / 2)
    x, y, h, _ = p.end()
    assert (x, y) == (pytest.approx(-1), pytest.approx(1)) and h == pytest.approx(math.pi)


def test_progress_is_monotone_on_a_path_that_comes_back_near_itself():
    hairpin = paths.polyline([(0, 0, 0.13), (0, 1, 0.13), (0.1, 1, 0.13), (0.1, 0, 0.13)])
    pr = paths.Projector(hairpin)
    for y in [i / 10 for i in range(11)]:
        pr.project(0.0, y)
    q = pr.project(0.1, 0.9)              # now on the way back, 10 cm from the way out
    assert q.s > 1.0 and q.cross_track == pytest.approx(0.0, abs=1e-9)
    q = pr.project(0.05, 0.5)             # midway between both legs: stays on the way back
    assert q.s > 1.4


def test_varheight_steps_its_height_at_half_way():
    p = scenarios.varheight()
    assert p.at(0.49)[3] == pytest.approx(0.135) and p.at(0.51)[3] == pytest.approx(0.140)


def test_csv_paths_load_and_bad_files_name_the_line(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x_m,y_m,z_m\n0,0,0.13\n# a comment\n0,1,0.135\n")
    p = paths.load_csv(str(f))
    assert p.length == pytest.approx(1.0)
    for text, msg in (("0,0,0.13\n0,x,0.13\n", ":2: not a number"),
                      ("0,0,0.13\n0,1\n", ":2: expected"),
                      ("0,0,0.13\n0,1,nan\n", ":2: not a finite"),
                      ("0,0,0.13\n0,1,130\n", "not a body height"),
                      ("0,0,0.13\n", "two waypoints"),
                      ("0,0,0.13\n0,0,0.14\n", "coincide")):
        f.write_text(text)
        with pytest.raises(paths.PathError, match=msg):
            paths.load_csv(str(f))


@given(x=st.floats(-0.3, 0.3), y=st.floats(0.0, 1.5))
def test_cross_track_magnitude_is_the_distance_to_the_path(x, y):
    q = paths.Projector(scenarios.line(), window_m=2.0).project(x, y)
    assert abs(q.cross_track) == pytest.approx(abs(x), abs=1e-9)


def test_path_csv_columns_are_read_by_name_in_any_order_with_a_bom(tmp_path):
    from sorx import paths
    f = tmp_path / "sheet.csv"
    f.write_text("\ufeffz_m,note,y_m,x_m\n0.132,start,0,0\n0.132,end,0,1.5\n", encoding="utf-8")
    p = paths.load_csv(str(f))
    assert p.length == pytest.approx(1.5)
    x, y, _h, z = p.at(1.5)
    assert (x, y, z) == (pytest.approx(1.5), pytest.approx(0.0), pytest.approx(0.132))
    f.write_text("x,y,z\n0,0,0.13\n")
    with pytest.raises(paths.PathError, match="no x_m, y_m, z_m column"):
        paths.load_csv(str(f))
    f.write_text("0,0,0.13\n1,0,0.13\n")                 # no header: x, y, z in order
    assert paths.load_csv(str(f)).length == pytest.approx(1.0)


# ---- the planner's lean query is the projection's own numbers ---------------------------

def _shape(name, seed):
    from sorx.sim2d import path_shapes as S
    if name in scenarios.SCENARIOS:
        return scenarios.SCENARIOS[name]()
    if name == "random":
        return S.random_smooth(seed, n=4, length_m=2.0)
    return S.SHAPES[name]()


@given(st.sampled_from(["line", "arc", "square", "zigzag", "figure_eight", "random"]),
       st.integers(0, 50), st.floats(0, 1), st.floats(-0.4, 0.4), st.floats(-0.4, 0.4),
       st.sampled_from([0.3, 0.6, 2.0]))
def test_plan_point_is_what_peek_says_of_the_same_point(name, seed, frac, dx, dy, window_m):
    """plan_point (one-segment shortcut, the segment search, the end tests) gives
    exactly _peek's progress, distance, end line, end distance and heading, on paths
    of one segment and of many, near their ends and past them."""
    path = _shape(name, seed)
    pr = paths.Projector(path)
    progress = frac * path.length
    x, y, _, _ = path.at(min(path.length, progress + 0.1))
    x, y = x + dx, y + dy
    p = pr._peek(x, y, progress, window_m)
    assert pr.plan_point(x, y, progress, window_m) == (p.progress, p.distance, p.beyond_end,
                                                       p.to_end, p.heading)


def test_plan_point_sees_the_end_line_and_the_end():
    for path in (scenarios.line(), scenarios.arc(), _shape("square", 0)):
        pr = paths.Projector(path)
        ex, ey, h, _ = path.end()
        past = pr.plan_point(ex + 0.05 * math.cos(h), ey + 0.05 * math.sin(h),
                             path.length - 0.2, 0.6)
        short = pr.plan_point(ex - 0.05 * math.cos(h), ey - 0.05 * math.sin(h),
                              path.length - 0.2, 0.6)
        assert past[2] and not short[2]
        assert past[3] == pytest.approx(0.05) and short[3] == pytest.approx(0.05)
        assert past[0] == pytest.approx(path.length) and past[4] == pytest.approx(h)


def test_a_path_file_that_is_not_utf8_text_is_one_line_naming_it(tmp_path):
    from click.testing import CliRunner
    from sorx.desktop.cli import cli
    latin1 = tmp_path / "latin1.csv"
    latin1.write_bytes("# tracé du couloir\nx_m,y_m,z_m\n0,0,0.13\n0,1,0.13\n".encode("latin-1"))
    binary = tmp_path / "photo.csv"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))
    nul = tmp_path / "zeros.csv"
    nul.write_bytes(b"\x00" * 64)
    for f, msg in ((latin1, "is not UTF-8 text (byte 6)"), (binary, "is not UTF-8 text"),
                   (nul, "is not a text file")):
        with pytest.raises(paths.PathError, match=re.escape(msg)):
            paths.load_csv(str(f))
        r = CliRunner().invoke(cli, ["sim", "run", "--path", str(f)])
        assert r.exit_code == 1 and r.exception.__class__ is SystemExit, r.output
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and str(f) in lines[0] and msg in lines[0], r.output
