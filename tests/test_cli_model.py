import json
import sys
from pathlib import Path

import pytest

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
    assert r.exit_code == 1 and "phase_s" in r.output and str(bad) in r.output


@pytest.mark.parametrize("models, words", [
    ({"one_w": {"coeffs": [0, 0, 0]}}, "model one_w falls or is flat near 0.0 kPa"),
    ({"two_w": {"coeffs": [-0.5, 70]}}, "model two_w falls or is flat"),
    ({"one_w": {"coeffs": [0.017, 0.492, -10]}}, "no leg's"),           # negative lengths
    ({"two_w": {"coeffs": [1e-3, 0, 0, 0, 0, 0, 0, 0.3, 56.8]}}, "no leg's"),  # degree 8
    ({"theta": {"coeffs": [0.5, 0.0153]}}, "model theta gives"),       # 25 rad at 50 kPa
])
def test_a_calibration_whose_models_are_no_legs_is_refused_naming_its_file(tmp_path, models,
                                                                           words):
    from sorx import calibration
    bad = tmp_path / "fit.json"
    bad.write_text(json.dumps({"models": models}))
    with pytest.raises(calibration.CalibrationError, match=str(bad)):
        calibration.load(str(bad))
    r = CliRunner().invoke(cli, ["--calibration", str(bad), "model", "pose", "--height", "130"])
    lines = r.output.strip().splitlines()
    assert r.exit_code == 1 and len(lines) == 1, r.output
    assert str(bad) in lines[0] and words in lines[0], r.output


@pytest.mark.parametrize("args, words, code", [
    (["board", "channel", "1", "pressurize", "1e9", "--duration", "0"], "kPa", 1),
    (["board", "channel", "1", "pressurize", "40", "--duration", "0"], "[-20, 33] kPa", 1),
    (["board", "gait", "walk", "--roll", "40", "--duration", "0"], "(-0.5, 0.5) rad", 2),
    (["board", "gait", "walk", "--height", "0", "--duration", "0"], "[119.4, 142.9] mm", 2),
    (["board", "gait", "walk", "--height", "-5", "--duration", "0"], "[119.4, 142.9] mm", 2),
    (["sim", "gait", "walk", "--height", "-5"], "[119.4, 142.9] mm", 2),
    (["sim", "gait", "walk", "--plot", "/nonexistent/x.png"], "does not exist", 2),
    (["sim", "step-response", "--plot", "/nonexistent/x.png"], "does not exist", 2),
    (["sim", "run", "line", "--log", "/nonexistent/x.csv"], "does not exist", 2),
    (["reproduce", "--out", "/proc/sorx-x"], "--out", 2),
])
def test_user_errors_are_one_message_in_user_units_never_a_traceback(args, words, code):
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == code, r.output
    assert words in r.output and "Traceback" not in r.output
    assert r.exception is None or isinstance(r.exception, SystemExit)


def test_a_path_out_of_reach_is_refused_before_any_simulation(tmp_path):
    f = tmp_path / "high.csv"
    f.write_text("x_m,y_m,z_m\n0,0,0.132\n1,0,0.2\n")
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(f)])
    assert r.exit_code == 1 and "200.0 mm" in r.output and "[119.4, 142.9] mm" in r.output
    assert "tracking" not in r.output                  # no progress bar: nothing ran


def test_every_report_says_which_sorx_and_which_calibration(tmp_path):
    cal = tmp_path / "mine.json"
    cal.write_text(json.dumps({"gait": {"height_mm": 130.0}}))
    r = CliRunner().invoke(cli, ["--calibration", str(cal), "sim", "gait", "walk",
                                 "--cycles", "1", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output[r.output.index("{"):])
    from sorx import __version__
    assert out["sorx_version"] == __version__ and out["calibration"]["path"] == str(cal)
    r2 = CliRunner().invoke(cli, ["sim", "gait", "walk", "--cycles", "1", "--json"])
    out2 = json.loads(r2.output[r2.output.index("{"):])
    assert out2["calibration"]["sha256_16"] != out["calibration"]["sha256_16"]
    log = tmp_path / "run.csv"
    r = CliRunner().invoke(cli, ["--calibration", str(cal), "sim", "run", "line", "--log",
                                 str(log), "--json"])
    import csv
    rows = list(csv.DictReader(log.open()))
    assert rows and all(row["calibration"] == str(cal) and row["sorx_version"] == __version__
                        for row in rows)
    assert json.loads(r.output[r.output.index("{"):])["calibration"]["path"] == str(cal)


def test_importing_the_plots_leaves_the_users_matplotlib_backend_alone():
    import subprocess
    import sys
    code = ("import tree_import; tree_import.install(); import matplotlib; "
            "matplotlib.use('svg'); import sorx.desktop.plots; print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=str(Path(__file__).parent))
    assert out.stdout.strip() == "svg", out.stderr


def test_ctrl_c_during_reproduce_keeps_the_finished_runs(tmp_path, monkeypatch):
    from sorx.desktop import reproduce
    real = reproduce.run_job
    done = []

    def job(j):
        if len(done) == 3:
            raise KeyboardInterrupt
        done.append(j)
        return real(j)
    monkeypatch.setattr(reproduce, "run_job", job)
    r = CliRunner().invoke(cli, ["reproduce", "--trials", "1", "--jobs", "1", "--out",
                                 str(tmp_path)])
    assert r.exit_code == 130 and "Traceback" not in r.output
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["partial"] is True and rep["runs_done"] == 3 and len(rep["runs"]) == 3
    assert rep["runs_planned"] > 3


def _commands(group, prefix=()):
    import click
    for name, cmd in group.commands.items():
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, prefix + (name,))
        else:
            yield prefix + (name,), cmd


def test_every_command_has_an_example_and_every_option_says_what_it_is():
    for path, cmd in _commands(cli):
        r = CliRunner().invoke(cli, list(path) + ["--help"])
        assert r.exit_code == 0, path
        assert "Example" in r.output, "sorx %s --help has no example" % " ".join(path)
        for p in cmd.params:
            if p.param_type_name == "option" and p.name != "help":
                assert p.help, "sorx %s %s has no help" % (" ".join(path), p.opts[0])


def test_a_path_at_a_height_the_robot_barely_walks_at_is_refused(tmp_path):
    f = tmp_path / "low.csv"
    f.write_text("x_m,y_m,z_m\n0,0,0.120\n1,0,0.120\n")
    r = CliRunner().invoke(cli, ["sim", "run", "--path", str(f)])
    assert r.exit_code == 1 and "walkable: [121.0, 142.9] mm" in r.output


def test_ctrl_c_exits_130_without_a_traceback_whatever_the_command():
    import signal
    import subprocess
    import time
    import tree_import
    # the command's process says when it has imported the CLI and runs `sorx`'s main
    # (a signal that lands while Python is still importing is not the command's): no
    # guess of how long a loaded machine takes to start it
    child = ("import sys; sys.path.insert(0, %r); import tree_import; tree_import.install(); "
             "from sorx.desktop import cli; sys.argv = ['sorx'] + sys.argv[1:]; "
             "print('ready', flush=True); cli.main()" % str(Path(__file__).parent))
    # SIGINT as a terminal's process has it: an xdist worker ignores it, and a child
    # inherits that (Python then never raises KeyboardInterrupt)
    p = subprocess.Popen([sys.executable, "-c", child, "sim", "gait", "walk", "--cycles", "5000"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert p.stdout.readline() == "ready\n"
        time.sleep(0.5)                   # into the 5000 cycles (their run takes minutes)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        p.kill()                          # (a no-op once it has exited)
        p.wait()
    assert p.returncode == 130 and "Traceback" not in err and "interrupted" in err
    for args, code in ((["model", "pose"], 2), (["nosuch"], 2), (["--version"], 0),
                       (["model", "pose", "--height", "200"], 1)):
        r = subprocess.run(tree_import.command(*args), capture_output=True, text=True)
        assert r.returncode == code and "Traceback" not in r.stderr, (args, r.stderr)


def test_every_commands_summary_in_its_groups_list_is_a_whole_phrase():
    # click cuts a docstring's first sentence at ". ": an abbreviation ("Sec. III")
    # left a listing's summary reading "The paper's extension test (Sec."
    import click
    groups = [((), cli)] + [(p, c) for p, c in _all(cli) if isinstance(c, click.Group)]
    seen = 0
    for path, group in groups:
        for name, cmd in group.commands.items():
            short = cmd.get_short_help_str(limit=45)
            seen += 1
            if short.endswith("..."):
                continue
            assert short.count("(") == short.count(")"), ("sorx", *path, name, short)
            assert not short.endswith((" Sec.", " Fig.", " Eq.", " e.g.", " i.e.")), short
    assert seen >= 20


def _all(group, prefix=()):
    import click
    for name, cmd in group.commands.items():
        yield prefix + (name,), cmd
        if isinstance(cmd, click.Group):
            yield from _all(cmd, prefix + (name,))


def test_progress_bars_are_drawn_on_a_terminal_only():
    import io
    from sorx.desktop.progress import progressbar
    r = CliRunner().invoke(cli, ["sim", "run", "line", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["reached_end"]
    assert r.stderr == "", r.stderr                  # no "tracking (mm of path)" label

    class Terminal(io.StringIO):
        def isatty(self):
            return True
    term = Terminal()
    with progressbar(length=10, label="tracking (mm of path)", file=term) as bar:
        bar.update(10)
    assert "tracking (mm of path)" in term.getvalue()
