"""A number that is no number (NaN, an infinity), a file that nests past the parser's
depth, a path in the wrong unit: one line naming the option or file, before anything
runs. A NaN passes every range check (each comparison with it is false), so click's own
FloatRange would let it through and turn the check it sets off."""
import pytest
from click.testing import CliRunner

from sorx.desktop.cli import cli


def _refused(args, words, code):
    r = CliRunner().invoke(cli, args)
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    assert r.exit_code == code, r.output
    lines = [ln for ln in r.output.strip().splitlines() if ln.startswith("Error")]
    assert len(lines) == 1 and all(w in lines[0] for w in words), r.output
    return lines[0]


@pytest.mark.parametrize("args, option", [
    (["board", "--port", "sim://", "--link-ceiling", "nan", "hello"], "--link-ceiling"),
    (["track", "line", "--port", "sim://", "--mocap", "sim", "--link-timeout", "nan"],
     "--link-timeout"),
    (["track", "line", "--port", "sim://", "--mocap", "sim", "--end-tolerance", "nan"],
     "--end-tolerance"),
    (["track", "line", "--port", "sim://", "--mocap", "sim", "--clock-bound", "nan"],
     "--clock-bound"),
    (["track", "line", "--port", "sim://", "--mocap", "sim", "--max-time", "nan"],
     "--max-time"),
    (["track", "line", "--port", "sim://", "--mocap", "sim", "--corridor", "inf"],
     "--corridor"),
    (["board", "--port", "sim://", "channel", "3", "pressurize", "10", "--duration", "nan"],
     "--duration"),
    (["board", "--port", "sim://", "channel", "3", "pressurize", "nan", "--duration", "0"],
     "KPA"),
    (["sim", "run", "line", "--speed", "nan"], "--speed"),
    (["sim", "run", "line", "--start-heading", "-inf"], "--start-heading"),
    (["sim", "gait", "walk", "--height", "nan"], "--height"),
    (["model", "pose", "--height", "130", "--roll", "nan"], "--roll"),
])
def test_nan_and_infinity_are_refused_naming_the_option(args, option):
    _refused(args, [option, "is not a finite number"], 2)


@pytest.mark.parametrize("start", ["1e300,0,0", "0,-2000,0", "0,0,1e9"])
def test_a_start_off_the_arena_is_refused(start):
    _refused(["sim", "run", "line", "--start", start], ["--start", "within 1000 m"], 2)


def test_a_json_file_nested_past_the_parsers_depth_is_refused_naming_it(tmp_path):
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 5000 + "]" * 5000)
    _refused(["--calibration", str(deep), "model", "pose", "--height", "125"],
             [str(deep), "nests too deep"], 1)
    for cmd in (["deploy", "--dry-run", "--board", str(deep)],
                ["sim", "serve", "--board", "pico", "--board-file", str(deep), "--listen",
                 "127.0.0.1:0"]):
        r = CliRunner().invoke(cli, cmd)
        assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
        assert r.exit_code != 0 and "nests too deep" in r.output, r.output


@pytest.mark.parametrize("rows, words", [
    ("0,0,0.13\n0,1e6,0.13\n", ["1000 m from the origin", "in metres"]),       # a hang before
    ("0,0,0.13\n0,1e300,0.13\n", ["1000 m from the origin"]),
    ("".join("%d,%d,0.13\n" % (0 if k % 2 else 999, k % 7) for k in range(12)),
     ["long, over 10000 m"]),
])
def test_a_path_in_the_wrong_unit_is_refused_before_any_planning(tmp_path, rows, words):
    p = tmp_path / "p.csv"
    p.write_text("x_m,y_m,z_m\n" + rows)
    for cmd in (["sim", "run", "--path", str(p)],
                ["track", "--path", str(p), "--port", "sim://", "--mocap", "sim",
                 "--max-time", "1"]):
        r = CliRunner().invoke(cli, cmd)
        assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
        assert r.exit_code != 0 and all(w in r.output for w in words), r.output
