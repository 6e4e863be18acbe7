import json

from click.testing import CliRunner

from sorx.desktop.cli import cli


def test_pose_json_132_and_120():
    r = CliRunner().invoke(cli, ["model", "pose", "--height", "132", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert out["tripod"] == "A" and out["height_mm"] == 132.0
    assert set(out["channels"]) == {str(i) for i in range(1, 9)}
    assert out["channels"]["7"] == {"mode": "pressurize", "desired_kpa": 16.927}
    assert out["leg_lengths_mm"]["1"] == 67.0
    r = CliRunner().invoke(cli, ["model", "pose", "--height", "120"])
    assert r.exit_code == 0 and "2.26" in r.output and "-7.93" in r.output


def test_pose_unreachable_is_refused_with_the_range():
    r = CliRunner().invoke(cli, ["model", "pose", "--height", "200"])
    assert r.exit_code == 1
    assert "unreachable" in r.output and "[119.4, 142.9] mm" in r.output


def test_pose_rejects_nan_and_bad_calibration(tmp_path):
    r = CliRunner().invoke(cli, ["model", "pose", "--height", "nan"])
    assert r.exit_code == 2 and "finite" in r.output
    bad = tmp_path / "c.json"
    bad.write_text('{"gait": {"phase_s": -1}}')
    r = CliRunner().invoke(cli, ["--calibration", str(bad), "model", "pose", "--height", "130"])
    assert r.exit_code == 1 and "phase_s" in r.output
