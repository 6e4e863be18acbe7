"""`sorx calibrate ...`: the paper's identification tests on a real robot."""
import sys

import click

from .cmd_mocap import MOCAP_HELP


@click.group()
def calibrate():
    """Identify a robot's own models (then: sorx model fit)."""


def _ask(text, lo, hi):
    while True:
        v = click.prompt(text, type=float)
        if v == v and lo <= v <= hi:
            return v
        click.echo("give a value within [%g, %g]" % (lo, hi), err=True)


@calibrate.command("extension")
@click.option("--port", envvar="SORX_PORT", required=True,
              help="The board: a serial port, socket://HOST:PORT or sim://.")
@click.option("--mocap", "mocap_url", default=None,
              help="Measure leg lengths with a rigid body on the robot (its pivot at the "
                   "body's centre, at the legs' attachment height; the floor at z = 0): "
                   + MOCAP_HELP)
@click.option("--manual", is_flag=True, help="Ask for each measurement (a ruler, a "
                                             "protractor) at the prompt.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True,
              help="CSV, one row per measurement; an existing one is resumed.")
@click.option("--tripod", type=click.Choice(["A", "B"]), default="A", show_default=True,
              help="The tripod whose legs are measured (A: legs 1, 3, 5).")
@click.option("--settle", "settle_s", type=click.FloatRange(0.5, 60), default=3.0,
              show_default=True,
              help="Seconds to wait after each step before measuring (inside the range; at "
                   "its ends a measurement follows the chamber's arrival).")
@click.pass_obj
def extension_cmd(obj, port, mocap_url, manual, out_path, tripod, settle_s):
    """The paper's extension test on a robot: the four cases of Table I and the
    bending angle, from the channels' commandable minimum every 4 kPa to their
    maximum, four measurements per step under Algorithm 1; at both ends each one
    where the chamber really gets. Resumable: run the same command
    again after a stop. The robot is vented at the end and on any stop.

    \b
    Example: sorx calibrate extension --port /dev/ttyACM0 --manual --out ext.csv
    """
    from ..options import check_out_file
    from ..extension_test import MocapRuler, Procedure, PromptRuler, TestAborted
    from ..link import Link, LinkError
    from ..mocap import MocapError, MocapLost, open_source
    if bool(mocap_url) == bool(manual):
        raise click.UsageError("give --mocap SRC or --manual (one of them)")
    check_out_file(out_path, "--out")
    try:
        link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    src = None
    try:
        if mocap_url:
            try:
                src = open_source(mocap_url, port=link.port)
            except (MocapError, MocapLost) as e:
                raise click.ClickException("mocap: %s" % e)
            ruler = MocapRuler(src, obj.cal, _ask)
        else:
            ruler = PromptRuler(_ask)
        proc = Procedure(link, obj.cal, ruler, out_path, tripod, settle_s,
                         say=lambda t: click.echo(t, err=True))
        click.echo("%d steps, 4 measurements each" % len(proc.steps), err=True)
        from ..signals import echo, on_signals
        with on_signals() as sig:       # click.prompt turns a signal into click.Abort
            try:
                n = proc.run()
            except (TestAborted, LinkError, MocapLost, ValueError) as e:
                raise click.ClickException("%s (the robot was vented; run again to resume)"
                                           % e)
            except (KeyboardInterrupt, click.Abort):
                echo("interrupted (%s): the robot was vented; run again to resume" % (
                    sig.name or "Ctrl-C"), err=True)
                raise SystemExit(sig.exit_code())
        click.echo("%d measurements written to %s; next: sorx model fit %s"
                   % (n, out_path, out_path))
    finally:
        if src is not None:
            src.close()
        link.close()
        sys.stderr.flush()


@calibrate.command("gait")
@click.option("--port", envvar="SORX_PORT", required=True,
              help="The board: a serial port, socket://HOST:PORT or sim://.")
@click.option("--mocap", "mocap_url", required=True,
              help="The body's pose, from a rigid body on the robot: " + MOCAP_HELP)
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True,
              help="CSV, one row per height and gait; an existing one is resumed.")
@click.option("--heights", "heights_text", default=None, metavar="MM,MM,...",
              help="Body heights to measure at, mm (default: 122 to 142).")
@click.option("--cycles", type=click.IntRange(1, 50), default=3, show_default=True,
              help="Measured cycles per gait and height (after one to settle).")
@click.pass_obj
def gait_cmd(obj, port, mocap_url, out_path, heights_text, cycles):
    """Measure what a cycle of walk, left and right does at each body height on a
    robot: forward mm, turn deg and drift, read off motion capture. The robot walks
    about (cycles + 1) x 0.17 m per height and turns on the spot otherwise: give it
    room. Resumable: run the same command again after a stop. The robot is vented at
    the end and on any stop. Then: sorx model fit DATA.csv --gait-rates OUT.csv.

    \b
    Example: sorx calibrate gait --port /dev/ttyACM0 --mocap natnet://10.0.0.5?body=1 --out gait.csv
    """
    from ..options import check_height, check_out_file, parse_heights
    from ..extension_test import TestAborted
    from ..gait_calibration import GaitProcedure
    from ..link import Link, LinkError
    from ..mocap import MocapError, MocapLost, open_source
    check_out_file(out_path, "--out")
    heights = parse_heights(heights_text)
    for h in heights:
        check_height(obj.cal, h)
    try:
        link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    src = None
    try:
        try:
            src = open_source(mocap_url, port=link.port)
        except (MocapError, MocapLost) as e:
            raise click.ClickException("mocap: %s" % e)
        proc = GaitProcedure(link, obj.cal, src, out_path, heights, cycles,
                             say=lambda t: click.echo(t, err=True))
        try:
            n = proc.run()
        except (TestAborted, LinkError, MocapLost, ValueError) as e:
            raise click.ClickException("%s (the robot was vented; run again to resume)" % e)
        except (KeyboardInterrupt, click.Abort):
            click.echo("interrupted: the robot was vented; run again to resume", err=True)
            raise SystemExit(130)
        click.echo("%d gait runs written to %s; next: sorx model fit DATA.csv --gait-rates "
                   "%s --out CAL.json" % (n, out_path, out_path))
    finally:
        if src is not None:
            src.close()
        link.close()
        sys.stderr.flush()
