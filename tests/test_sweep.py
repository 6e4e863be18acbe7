"""`sorx sweep`: the spec, the rows, both engines (a real local Ray), resume after a
kill, and a failed run as a row."""
import csv
import signal
import subprocess
import time

import pytest
from click.testing import CliRunner

from sorx.desktop import sweep as S
from sorx.desktop.cli import cli

from tree_import import command

SPEC = """
scenario = "line"
tracker = ["corridor", "horizon"]
seed = [0, 1]
max_time = 150
[twin]
mocap_latency_s = [0.01, 0.2]
"""

# both engines on a sweep of a tracker and a twin parameter: 4 runs (SPEC's 8 draw the
# product above; a run costs the same on either engine)
ENGINES_SPEC = """
scenario = "line"
tracker = ["corridor", "horizon"]
seed = 0
max_time = 150
[twin]
mocap_latency_s = [0.01, 0.2]
"""

NONDETERMINISTIC = ("wall_time_s", "speedup")


def _rows(path):
    rows = list(csv.DictReader(open(path)))
    return sorted(({k: v for k, v in r.items() if k not in NONDETERMINISTIC} for r in rows),
                  key=lambda r: r["run_id"])


def test_the_spec_is_a_cartesian_product_in_order(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(SPEC)
    names, runs = S.load_spec(str(f))
    assert names == ["scenario", "tracker", "seed", "max_time", "twin.mocap_latency_s"]
    assert len(runs) == 8 and runs[0] == {"scenario": "line", "tracker": "corridor", "seed": 0,
                                          "max_time": 150, "twin.mocap_latency_s": 0.01}
    assert len({S.run_id(r) for r in runs}) == 8


@pytest.mark.parametrize("text, message", [
    ('scenario = "line"\ncolour = 3', "unknown key colour"),
    ('scenario = "line"\n[twin]\nwarp = 2', "unknown parameter warp"),
    ('tracker = "horizon"', "give scenario or path"),
    ('scenario = "line"\npath = "x.csv"', "give scenario or path"),
    ('scenario = ["line", "moon"]', "scenario 'moon'"),
    ('scenario = "line"\nseed = [0, 1.5]', "seed 1.5"),
    ('scenario = "line"\ntracker = []', "empty list"),
    ('scenario = "line"\nstart_heading = 120', "within +/-90"),
    ('scenario = "line"\n[twin]\nmocap_dropout = 1.5', "probability"),
    ('scenario = "line"\n[twin]\nadc_span_kpa = 3', "a finite number"),
    ('scenario = "line"\npath = "nope.csv"', "give scenario or path"),
    ('path = "nope.csv"', "no such file"),
    ('scenario = "line" = 3', "not valid TOML"),
])
def test_bad_specs_are_refused_in_one_line(tmp_path, text, message):
    f = tmp_path / "s.toml"
    f.write_text(text)
    import re
    with pytest.raises(S.SpecError, match=re.escape(message)):
        S.load_spec(str(f))
    r = CliRunner().invoke(cli, ["sweep", str(f), "--out", str(tmp_path / "o")])
    assert r.exit_code == 1 and message.split("'")[0] in r.output and "Traceback" not in r.output


def test_local_and_ray_give_the_same_rows(tmp_path):
    pytest.importorskip("ray")
    f = tmp_path / "s.toml"
    f.write_text(ENGINES_SPEC)
    r1 = CliRunner().invoke(cli, ["sweep", str(f), "--out", str(tmp_path / "local"),
                                  "--jobs", "2"])
    assert r1.exit_code == 0, r1.output
    r2 = CliRunner().invoke(cli, ["sweep", str(f), "--engine", "ray", "--jobs", "2", "--out",
                                  str(tmp_path / "ray")])
    assert r2.exit_code == 0, r2.output
    a, b = _rows(tmp_path / "local" / "results.csv"), _rows(tmp_path / "ray" / "results.csv")
    assert len(a) == 4 and a == b and len({(r["tracker"], r["twin.mocap_latency_s"])
                                           for r in a}) == 4
    assert all(r["error"] == "" and r["reached_end"] == "True" for r in a)
    header = list(csv.DictReader(open(tmp_path / "local" / "results.csv")).fieldnames)
    assert header[:6] == ["run_id", "scenario", "tracker", "seed", "max_time",
                          "twin.mocap_latency_s"]
    assert "cross_track_m.mean_abs" in header and "distance_m.mean" in header
    summary = (tmp_path / "local" / "summary.txt").read_text()
    assert "twin.mocap_latency_s:" in summary and "4 runs, 0 failed" in summary
    assert (tmp_path / "local" / "distance_m_mean.png").exists()


def test_a_killed_sweep_resumes_without_repeating(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('scenario = "line"\ntracker = "horizon"\nseed = [0, 1, 2, 3, 4, 5]\n')
    out = tmp_path / "o"
    proc = subprocess.Popen(command("sweep", str(f), "--out", str(out), "--jobs", "1"),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    res = out / "results.csv"
    end = time.monotonic() + 120
    while time.monotonic() < end:
        if res.exists() and sum(1 for _ in open(res)) >= 3:     # header + 2 runs
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)                             # a crash, not a goodbye
    proc.wait(10)
    first = _rows(res)
    assert 2 <= len(first) < 6
    r = CliRunner().invoke(cli, ["sweep", str(f), "--out", str(out), "--jobs", "1"])
    assert r.exit_code == 0, r.output
    assert "resuming: %d of 6 runs already done" % len(first) in r.output
    rows = _rows(res)
    assert len(rows) == 6 and len({x["run_id"] for x in rows}) == 6
    assert all(x in rows for x in first)                        # kept, not rerun


def test_a_failed_run_is_a_row_not_a_dead_sweep(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('scenario = "line"\nmax_time = 20\n[twin]\ntick_hz = [100, 0]\n')
    r = CliRunner().invoke(cli, ["sweep", str(f), "--out", str(tmp_path / "o"), "--jobs", "1"])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(open(tmp_path / "o" / "results.csv")))
    ok = [x for x in rows if x["twin.tick_hz"] == "100"][0]
    bad = [x for x in rows if x["twin.tick_hz"] == "0"][0]
    assert ok["error"] == "" and bad["error"].startswith("ZeroDivisionError")
    assert "1 failed" in r.output
