"""`sorx calibrate ...`: the paper's identification tests on a real robot."""
import sys

import click

from ..number_types import FINITE, FiniteRange
from .cmd_mocap import MOCAP_HELP


@click.group()
def calibrate():
    """Identify a robot's own models (then: sorx model fit)."""


def _ask(text, lo, hi):
    while True:
        v = click.prompt(text, type=FINITE)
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
@click.option("--settle", "settle_s", type=FiniteRange(0.5, 60), default=3.0,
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
        check_height(obj.cal, h, walking=True, option="--heights")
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


@calibrate.command("rates")
@click.option("--port", envvar="SORX_PORT", required=True,
              help="The board: a serial port, socket://HOST:PORT or sim://.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="The calibration to write (the --calibration file's own keys, or none, "
                   "with each channel's measured rate tables); default: print it.")
@click.option("--repeats", type=click.IntRange(1, 10), default=3, show_default=True,
              help="Fill and vacuum steps per channel alone on its pump.")
@click.option("--channels", "channels_text", default="1,2,3,4,5,6,7,8", show_default=True,
              metavar="N,N,...", help="The channels to measure (the others keep theirs).")
@click.pass_obj
def rates_cmd(obj, port, out_path, repeats, channels_text):
    """Measure the path-rate tables the board's pressure safety checks readings
    against, on this robot: each chamber from its commandable minimum to its maximum
    and back (never beyond the calibration's range), alone on its pump, and ch5 with
    ch6, ch7 with ch8 venting together (as a gait's half-phase vents them); the rates
    by pressure band and pump share from the board's telemetry, with the margins of
    docs/firmware-safety.md. The new calibration is checked by the calibration
    loader before it is written. The robot is vented at the end and on any stop
    (about 10 s a channel; load the result with sorx deploy).

    \b
    Example: sorx calibrate rates --port /dev/ttyACM0 --out robot_rates.json
    """
    import json
    from sorx import calibration
    from ..options import check_out_file
    from ..link import Link, LinkError
    from ..rate_calibration import RateProcedure, RatesAborted, calibration_with, tables, \
        write_checked, check
    from ..signals import echo, on_signals
    try:
        chans = sorted(set(int(x) for x in channels_text.split(",")))
    except ValueError:
        raise click.BadParameter("%r: give channel numbers 1-8, comma separated"
                                 % channels_text, param_hint="--channels")
    if not chans or not all(1 <= c <= 8 for c in chans):
        raise click.BadParameter("%r: channels are 1-8" % channels_text,
                                 param_hint="--channels")
    check_out_file(out_path, "--out")
    cal = obj.cal
    try:
        link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    say = lambda t: echo(t, err=True)            # noqa: E731
    try:
        proc = RateProcedure(link, cal, chans, repeats, say=say)
        say("%d steps on channels %s" % (len(proc.steps()), ",".join(str(c) for c in chans)))
        with on_signals() as sig:
            try:
                frames = proc.run()
            except (RatesAborted, LinkError, ValueError) as e:
                raise click.ClickException("%s (the robot was vented)" % e)
            except (KeyboardInterrupt, click.Abort):
                echo("interrupted (%s): the robot was vented; nothing written" % (
                    sig.name or "Ctrl-C"), err=True)
                raise SystemExit(sig.exit_code())
    finally:
        link.close()
    try:
        keys, info = tables(frames, cal, chans)
    except ValueError as e:
        raise click.ClickException("too little to measure: %s" % e)
    for ch in chans:
        k, i = keys[ch], info[ch]
        say("ch%d: fill at atmosphere %.1f-%.1f kPa/s (fill_min_kpa_s %g, fill_kpa_s %g); "
            "chords %d fill, %d below atmosphere, %d vacuum; tube_drop_kpa %g, spinup_s %g" % (
                ch, i["fill_at_atm_kpa_s"][0], i["fill_at_atm_kpa_s"][1], k["fill_min_kpa_s"],
                k["fill_kpa_s"], i["chords"][0], i["chords"][1], i["chords"][2],
                k["tube_drop_kpa"], k["spinup_s"]))
    if proc.faults_seen:
        say("sensor faults latched while measuring (the old tables): %s" % ", ".join(
            "ch%d" % ch for ch, _ in proc.faults_seen))
    data = calibration_with(obj.calibration_path, keys,
                            "sorx calibrate rates, %d repeats" % repeats)
    try:
        if out_path:
            write_checked(data, out_path)
        else:
            check(data)
    except (calibration.CalibrationError, OSError) as e:
        msg = str(e)
        msg = msg.split(".json: ", 1)[-1] if ".json: " in msg else msg
        raise click.ClickException("the measured tables are refused by the calibration "
                                   "loader: %s; nothing written" % msg)
    if out_path:
        click.echo("calibration with the measured rate tables written to %s; next: sorx "
                   "deploy --calibration %s" % (out_path, out_path))
    else:
        click.echo(json.dumps(data, indent=1))
