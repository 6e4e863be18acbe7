"""`sorx board ...`: teleoperation of a board -- or of the twin, through `sim://` --
over the serial protocol."""
import math
import time

import click

from sorx import gaits
from sorx.core import STATE_NAMES
from sorx.pressure_control import MODE_NAMES

from ..number_types import FINITE, FiniteRange
from ..link import Link, LinkError
from ..telemetry_columns import WATCH_FIELDS, tick_headroom, watch_row


def _parts(t):
    """(ticks, state, gait, segment, kPa text, flags) of a telemetry frame."""
    from sorx.firmware import LOOP_FAULT_NAMES
    kpa = " ".join("%6.1f" % (p / 1000.0) for p in t["pressure_pa"])
    flags = (("LINK-LOST " if t["link_lost"] else "") + ("FAULT " if t["fault"] else "")
             + ("LOOP-FAULT(%s) " % LOOP_FAULT_NAMES[t["loop_fault"]]
                if 0 < t["loop_fault"] < len(LOOP_FAULT_NAMES) else "")
             + ("STOPPING " if t["stopping"] else ""))
    return (t["ticks"],
            STATE_NAMES[t["state"]] if t["state"] < len(STATE_NAMES) else t["state"],
            gaits.GAIT_NAMES[t["gait"]] if t["gait"] < len(gaits.GAIT_NAMES) else t["gait"],
            "-" if t["segment"] is None else t["segment"], kpa, flags)


def _line(t):
    return "tick %8d  %-6s %-5s seg %s  kPa [%s]  %s" % _parts(t)


WATCH_HEADER = ("%8s %-6s %-5s %3s " % ("tick", "state", "gait", "seg") +
                " ".join("%6s" % ("p%d" % c) for c in range(1, 9)) + "  kPa  flags")


def _columns(t):
    """A telemetry frame under WATCH_HEADER."""
    return "%8d %-6s %-5s %3s %s       %s" % _parts(t)


def _vent_and_exit(link, e=None):
    """Ctrl-C, SIGTERM, SIGHUP: vent the robot before leaving, then exit 128 + N."""
    from ..signals import echo, exit_code
    name = getattr(e, "signal_name", None) or "Ctrl-C"
    try:
        link.set_gait("vent")
        echo("interrupted (%s): the robot is venting" % name, err=True)
    except (LinkError, OSError, KeyboardInterrupt) as v:
        echo("interrupted (%s); the vent was not acknowledged (%s): the board vents by "
             "itself after its link timeout" % (name, v), err=True)
    raise SystemExit(exit_code(e))


def _held(link, fn):
    """fn() with SIGINT, SIGTERM and SIGHUP all venting the robot on the way out."""
    from ..signals import on_signals
    with on_signals():
        try:
            fn()
        except KeyboardInterrupt as e:
            _vent_and_exit(link, e)


def _heartbeat_period(link):
    """10 Hz of the board's time: a sim:// twin at speed X runs X times the wall clock."""
    return 0.1 / getattr(link.port, "speed", 1.0)


def _keepalive(link, seconds, every_s=1.0):
    """Heartbeat at 10 Hz of the board's time for `seconds`, printing telemetry every
    `every_s`: the board's link timeout and the host's heartbeats keep one clock."""
    period = _heartbeat_period(link)
    end = time.monotonic() + seconds
    next_print = 0.0
    while time.monotonic() < end:
        link.heartbeat()
        link.poll()
        now = time.monotonic()
        if link.telemetry and now >= next_print:
            from ..signals import echo
            echo(_line(link.telemetry))
            next_print = now + every_s
        time.sleep(period)


@click.group()
@click.option("--port", envvar="SORX_PORT", default="sim://", show_default=True,
              help="Serial port or pyserial URL of the board; sim:// is the twin "
                   "(sim://?seed=S&speed=X).")
@click.option("--link-ceiling", "link_ceiling_s", type=FiniteRange(0.05, 600),
              default=10.0, show_default=True,
              help="The wall clock's bound, s, on a wait for the board's answer while "
                   "its clock is unknown (no telemetry yet: a board still booting, an "
                   "emulated Pico slower than real time); once its telemetry shows its "
                   "rate, answers are waited for on its own clock, within this bound.")
@click.pass_context
def board(ctx, port, link_ceiling_s):
    """Talk to a board running the sorx firmware (or to the twin)."""
    cal = ctx.obj.calibration_path
    if cal and port.startswith("sim://") and "calibration=" not in port:
        # the twin's controller believes the calibration this command was given
        from urllib.parse import quote
        port += ("&" if "?" in port else "?") + "calibration=" + quote(cal)
    try:
        ctx.obj.link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    ctx.obj.link.clock.set_limits(min(1.0, link_ceiling_s), link_ceiling_s)
    ctx.call_on_close(ctx.obj.link.close)


def _do(fn, hint=None, walk_hint=None):
    try:
        return fn()
    except LinkError as e:
        msg = str(e)
        if hint and (msg.endswith("out_of_range") or msg.endswith("unreachable")):
            msg += " (%s)" % hint
        elif walk_hint and msg.endswith("unwalkable"):
            msg += " (%s)" % walk_hint
        raise click.ClickException(msg)
    except ValueError as e:                 # a value the protocol cannot carry
        raise click.ClickException(str(e))


@board.command()
@click.pass_obj
def hello(obj):
    """Ask the firmware who it is (protocol, channels, rates, link timeout, watchdog,
    the session that owns it); changes nothing.

    \b
    Example: sorx board --port socket://127.0.0.1:5760 hello
    """
    v = _do(obj.link.hello)
    click.echo("sorx firmware, protocol %d: %d channels, tick %d Hz, telemetry %d Hz, "
               "link timeout %d ms, watchdog %s, session %s" % (
                   v["version"], v["n_channels"], v["tick_hz"], v["telemetry_hz"],
                   v["link_timeout_ms"], "%d ms" % v["wdt_ms"] if v["wdt_ms"] else "none",
                   v["session"] or "none (no host commands it)"))


@board.command()
@click.argument("name", type=click.Choice(["walk", "left", "right", "stand", "vent", "idle"]))
@click.option("--height", "height_mm", type=FINITE, help="Body height, mm (default: calibration).")
@click.option("--roll", "roll_rad", type=FINITE, default=0.0, show_default=True,
              help="Body roll, rad (REP-103: + when the left side is higher).")
@click.option("--duration", type=FiniteRange(0, 3600), default=10.0, show_default=True,
              help="Keep the link alive this long, printing telemetry, then vent.")
@click.pass_obj
def gait(obj, name, height_mm, roll_rad, duration):
    """Run a gait: NAME at --height for --duration seconds, then vent.

    \b
    Example: sorx board --port /dev/ttyACM0 gait walk --height 132 --duration 30
    """
    for v, n in ((height_mm, "--height"), (roll_rad, "--roll")):
        if v is not None and not math.isfinite(v):
            raise click.BadParameter("must be finite", param_hint=n)
    if not -0.5 < roll_rad < 0.5:
        raise click.BadParameter("%g rad is outside (-0.5, 0.5) rad" % roll_rad,
                                 param_hint="--roll")
    from sorx.pose import walkable_range_mm
    from ..options import check_height
    lo, hi = check_height(obj.cal, height_mm)
    w_lo, w_hi = walkable_range_mm(obj.cal)
    h = obj.cal.gait_height_mm if height_mm is None else height_mm
    def run():
        # (the board's own calibration decides what it walks at: it refuses the rest)
        _do(lambda: obj.link.set_gait(name, height_mm, roll_rad),
            hint="reachable height at roll 0 is [%.1f, %.1f] mm in this calibration" % (lo, hi),
            walk_hint="%.1f mm; the robot walks and turns at [%.1f, %.1f] mm in this "
                      "calibration (gait.walkable_mm): stand takes any reachable height"
                      % (h, w_lo, w_hi))
        _keepalive(obj.link, duration)
        if name not in ("vent", "idle"):
            _do(lambda: obj.link.set_gait("vent"))
    _held(obj.link, run)


@board.command(context_settings={"ignore_unknown_options": True})
@click.argument("channel", type=click.IntRange(1, 8))
@click.argument("mode", type=click.Choice(["pressurize", "depressurize", "off"]))
@click.argument("kpa", type=FINITE)
@click.option("--duration", type=FiniteRange(0, 3600), default=5.0, show_default=True,
              help="Seconds to hold it (heartbeats), then the board keeps its command "
                   "until its link timeout vents it.")
@click.pass_obj
def channel(obj, channel, mode, kpa, duration):
    """Set one channel: CHANNEL (1-8) MODE KPA (gauge kPa; negative is vacuum, the
    normal rest), held for --duration seconds.

    \b
    Example: sorx board --port sim:// channel 3 depressurize -15
    """
    if not math.isfinite(kpa):
        raise click.BadParameter("must be finite", param_hint="KPA")
    c = obj.cal.channel(channel)
    def run():
        _do(lambda: obj.link.set_channel(channel, MODE_NAMES.index(mode), kpa),
            hint="channel %d takes [%g, %g] kPa in this calibration; %g kPa asked"
                 % (channel, c.min_kpa, c.max_kpa, kpa))
        _keepalive(obj.link, duration)
    _held(obj.link, run)


@board.command()
@click.argument("channel", type=click.IntRange(0, 8))
@click.pass_obj
def clear(obj, channel):
    """Clear CHANNEL's latched fault (1-8), or with 0 the loop fault (the safe state
    after an exception on the board); refused while its cause persists.

    \b
    Example: sorx board --port /dev/ttyACM0 clear 3
    """
    from sorx import protocol as P
    t = _telemetry(obj.link)
    if t is not None and not (t["faults"][channel - 1] if channel else t["loop_fault"]):
        click.echo("no loop fault to clear" if channel == 0 else
                   "channel %d has no fault to clear" % channel)
        return
    _do(lambda: obj.link.request(P.CLEAR_FAULT, channel=channel))
    click.echo("loop fault cleared" if channel == 0 else "channel %d cleared" % channel)


def _telemetry(link, timeout_s=1.0):
    """The board's next telemetry frame (None if none comes within timeout_s)."""
    link.telemetry = None
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        link.heartbeat()
        link.poll()
        if link.telemetry is not None:
            return link.telemetry
        time.sleep(0.01)
    return None


@board.command()
@click.option("--duration", type=FiniteRange(0, 3600), default=5.0, show_default=True,
              help="Seconds to watch.")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False),
              help="Also write every frame to this CSV (one row per frame, labelled).")
@click.option("--json", "as_json", is_flag=True, help="One JSON object per frame instead.")
@click.pass_obj
def watch(obj, duration, csv_path, as_json):
    """Print every telemetry frame (10 Hz), in labelled columns, and once a second of
    the board's frames the tick's headroom: the tick period less the worst tick (ms,
    %) and the overruns, and the board's rate when it runs slower than real time.
    Commands nothing and keeps nothing alive: it opens no session and sends no
    heartbeat (HELLO without take only asks the tick rate), so a gait left by a host
    that died still ends at the board's link timeout.

    \b
    Example: sorx board --port sim:// watch --duration 3 --csv telemetry.csv
    """
    import csv
    import json
    from ..options import check_out_file
    check_out_file(csv_path, "--csv")
    f = open(csv_path, "w", newline="") if csv_path else None
    w = csv.DictWriter(f, WATCH_FIELDS) if f else None
    if w:
        w.writeheader()
    if not as_json:
        click.echo(WATCH_HEADER)
    link = obj.link
    period = _heartbeat_period(link)
    end = time.monotonic() + duration
    try:
        tick_hz = link.hello(min(1.0, max(duration, 0.1)),
                             ceiling_s=min(link.clock.ceiling_s, max(duration, 0.1)))["tick_hz"]
    except LinkError:
        tick_hz = None
    if not tick_hz and not as_json:
        click.echo("(the board did not answer hello: its tick period, and so the "
                   "headroom, unknown)", err=True)
    prev = None          # the frame of the last headroom line
    n = 0
    try:
        while time.monotonic() < end:
            for fr in link.poll():
                if fr["type"] != "telemetry":
                    continue
                row = watch_row(fr)
                if w:
                    w.writerow(row)
                    f.flush()
                text, fig = tick_headroom(fr, tick_hz, prev) if tick_hz else (None, None)
                if as_json:
                    if fig is not None:
                        row = dict(row, headroom=fig)
                    click.echo(json.dumps(row))
                else:
                    click.echo(_columns(fr))
                    if text and n % 10 == 0:
                        note = link.clock.note()
                        click.echo("  %s%s" % (text, "; " + note if note else ""))
                        prev = fr
                n += 1
            time.sleep(period / 4)
    except KeyboardInterrupt:
        raise SystemExit(130)             # watch commands nothing: nothing to vent
    finally:
        if f:
            f.close()
