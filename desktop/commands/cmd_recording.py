"""`sorx recording summary|repair F.mcap`: what a recorded run holds, and a killed
run's file made whole."""
import json
import os

import click


def _scan(path):
    from ..recording_file import scan
    try:
        return scan(path)
    except OSError as e:
        raise click.ClickException("%s: %s" % (path, e.strerror or e))
    except Exception as e:           # not an MCAP at all (bad magic, ...)
        raise click.ClickException("%s is not an MCAP recording (%s)" % (path, e))


_STATUS = {
    "complete": "complete (closed, indexed)",
    "unclosed": "not closed (the run was killed or is still running): every flushed "
                "message is readable; `sorx recording repair` adds the index",
    "torn": "torn at byte %d of %d (a kill inside a write): `sorx recording repair` "
            "keeps the %d messages before it",
}


@click.group()
def recording():
    """Recorded runs (MCAP, from --record): summarize or repair them."""


@recording.command("summary")
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def summary_cmd(file, as_json):
    """Channels, message counts, duration and the run's verdict (how it ended) of FILE.

    \b
    Example: sorx recording summary run.mcap
    """
    from ..recording_file import summary
    s = _scan(file)
    if s.header is None:
        raise click.ClickException("%s is not an MCAP recording (no header)" % file)
    d = summary(s)
    if as_json:
        click.echo(json.dumps(d, indent=1))
        return
    st = _STATUS[d["status"]]
    if d["status"] == "torn":
        st = st % (s.good_bytes, s.size, d["messages"])
    click.echo("%s: %s" % (file, st))
    click.echo("%d messages over %.2f s%s" % (
        d["messages"], d["duration_s"],
        ", started %s" % d["start_utc"] if d["start_utc"] else ""))
    click.echo("verdict: %s" % (d["verdict"] or "none recorded (the run did not end: "
                                "killed, or still running)"))
    w = max([len(c["topic"]) for c in d["channels"]] + [5])
    click.echo("%-*s  %8s  %s" % (w, "topic", "messages", "schema"))
    for c in d["channels"]:
        click.echo("%-*s  %8d  %s (%s)" % (w, c["topic"], c["messages"], c["schema"],
                                          c["encoding"]))


@recording.command("repair")
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Write the repaired recording here (default: replace FILE).")
def repair_cmd(file, out_path):
    """Make the recording of a killed run whole: every message up to the first
    unreadable byte, in a closed, indexed MCAP that any reader opens.

    \b
    Example: sorx recording repair run.mcap
    """
    from ..options import check_out_file
    from ..recording_file import repair
    check_out_file(out_path, "--out")
    s = _scan(file)
    if s.header is None:
        raise click.ClickException("%s is not an MCAP recording (no header)" % file)
    if s.status == "complete" and out_path is None:
        click.echo("%s is complete (closed, indexed): nothing to repair" % file)
        return
    target = out_path or file
    try:
        repair(s, target)
    except OSError as e:
        raise click.ClickException("cannot write %s: %s" % (target, e.strerror or e))
    lost = s.size - s.good_bytes if s.status == "torn" else 0
    times = [m.log_time for m in s.messages]
    click.echo("%s: %d messages over %.2f s kept%s; written to %s" % (
        file, len(s.messages), (max(times) - min(times)) / 1e9 if times else 0.0,
        ", %d unreadable bytes at the end dropped" % lost if lost else "",
        os.path.abspath(target)))
