"""`sorx teleop`: drive a robot (or the twin) from a terminal, all eight channels live."""
import click

from .. import foxglove_live
from ..options import link_options
from .cmd_mocap import MOCAP_HELP


@click.command("teleop")
@click.option("--port", envvar="SORX_PORT", default="sim://", show_default=True,
              help="The board: a serial port, socket://HOST:PORT or sim:// (the twin).")
@click.option("--mocap", "mocap_url", default=None, help="Also show the pose and a trail: "
              + MOCAP_HELP)
@click.option("--record", "record_path", type=click.Path(dir_okay=False), default=None,
              help="Record telemetry, commands and poses to this MCAP (r pauses/resumes).")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None,
              help="Also write every telemetry frame to this CSV (labelled, as board watch).")
@link_options
@foxglove_live.option
@click.pass_obj
def teleop_cmd(obj, port, mocap_url, record_path, csv_path, link_timeout_s, link_ceiling_s,
               foxglove_addr):
    """A full-screen terminal UI over one link session: walk, turn, stand, hold a
    channel, and see every channel's mode, setpoint, pressure, valves, pumps and fault
    at the telemetry rate. The robot is vented on q, Ctrl-C, a closed terminal, a
    lost link and any error. No gamepad support (see the README).

    \b
    Keys: w walk, a/d turn left/right, s stand, x idle, SPACE vent (emergency stop),
          +/- height by 1 mm, [/] roll by 0.01 rad, 1-8 select a channel, then
          p/v and a typed kPa (pressurize/depressurize) or o (off), c clear its fault,
          r recording on/off, q quit.
    Example: sorx teleop --port sim://?speed=1 --record session.mcap
    """
    import time
    from ..options import check_link_options, check_out_file
    from ..link import Link, LinkError
    check_link_options(link_timeout_s, link_ceiling_s)
    from ..mocap import MocapError, MocapLost, open_source
    from ..teleop import Teleop
    check_out_file(record_path, "--record")
    check_out_file(csv_path, "--csv")
    live = foxglove_live.parse_addr(foxglove_addr) if foxglove_addr else None
    cal = obj.cal
    try:
        link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    src = rec = None
    try:
        try:
            link.hello(2.0)
        except LinkError as e:
            raise click.ClickException("%s: %s" % (port, e))
        if mocap_url:
            try:
                src = open_source(mocap_url, port=link.port)
            except (MocapError, MocapLost) as e:
                raise click.ClickException("mocap: %s" % e)
        from ..recorder import Recorder
        meta = {"port": port, "mocap": mocap_url or "", "command": "teleop"}
        if record_path or live:
            rec = Recorder(record_path, meta, cal=cal, live=live)
            if rec.server is not None:
                foxglove_live.announce(live[0], rec.server)
        session = Teleop(link, cal, src, rec, csv_path, link_timeout_s,
                         link_ceiling_s=link_ceiling_s, recorder_factory=lambda: Recorder(
                             time.strftime("teleop-%Y%m%d-%H%M%S.mcap"), meta, cal=cal))
        from ..teleop_app import TeleopApp
        app = TeleopApp(session, "sorx teleop %s" % port)
        from ..signals import echo, on_signals
        why = "error"
        with on_signals(on_signal=app.on_signal) as sig:
            try:
                app.run()
                why = app.why if not app.return_code else "error"
                if app.exit_timer is not None:       # Textual left by itself
                    app.exit_timer.cancel()
            except KeyboardInterrupt:
                why = "Ctrl-C"
            finally:
                vented = session.close(why)
        echo("teleop ended (%s): %s" % (why, "robot vented" if vented else
             "the vent was NOT acknowledged; the board vents itself after its link "
             "timeout"), err=True)
        if sig.signum is not None:
            raise SystemExit(sig.exit_code())
        if app.error:
            raise click.ClickException(app.error)
        if why.startswith("link lost"):
            raise SystemExit(1)
        if why == "Ctrl-C":
            raise SystemExit(130)
    finally:
        if src is not None:
            src.close()
        link.close()
