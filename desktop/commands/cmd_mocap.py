"""`sorx mocap ...`: look at what a motion-capture source sends, before a run."""
import json

import click

from ..mocap import MocapError, MocapLost, open_source

MOCAP_HELP = ("natnet://HOST[:CMDPORT]?body=ID (OptiTrack Motive, NatNet 3.0-4.2; "
              "&multicast=ADDR, &up=y|z, &local=IP, &rate=X for the twin served at "
              "--speed X), replay://FILE.pcapng?body=ID, vicon://HOST?body=NAME, "
              "qualisys://..., vrpn://..., or sim (the twin's own, with a sim:// port).")


ABSENT_AFTER = 10      # frames without the asked body at all: it is not in the stream


@click.group()
def mocap():
    """Motion-capture sources (OptiTrack NatNet, recordings, Vicon/Qualisys/VRPN)."""


@mocap.command("echo")
@click.option("--mocap", "url", required=True, help=MOCAP_HELP)
@click.option("--count", type=click.IntRange(1, None), default=None,
              help="Stop after N poses (default: until Ctrl-C, loss or the end of a replay).")
@click.option("--port", default=None,
              help="With --mocap sim: the sim:// port whose twin to read.")
@click.option("--json", "as_json", is_flag=True,
              help="One JSON object per line: t_s, frame, body, x_m, y_m, z_m, roll_rad, "
                   "pitch_rad, yaw_rad, valid.")
def echo_cmd(url, count, port, as_json):
    """Print the poses of one rigid body, in the REP-103 world frame (z up).

    Exit 0 after --count poses or at a replay's end; 1 on loss (no valid pose for
    the source's timeout), or when the body is not in the stream (the message names
    the bodies that are).

    \b
    Example:
      sorx mocap echo --mocap 'natnet://192.168.1.10?body=1&multicast=239.255.42.99'
      sorx mocap echo --mocap 'replay://session.pcapng?body=2&speed=0' --json
    """
    serial_port = None
    if port is not None:
        from ..link import Link, LinkError
        try:
            serial_port = Link(port).port
        except LinkError as e:
            raise click.ClickException(str(e))
    try:
        src = open_source(url, port=serial_port)
    except (MocapError, MocapLost) as e:
        raise click.ClickException(str(e))
    n = absent = 0
    try:
        while count is None or n < count:
            try:
                p = src.get(0.05)
            except MocapLost as e:
                if str(e).startswith("replay ended"):
                    if n and src.absent():
                        raise click.ClickException(src.absent())
                    break
                raise click.ClickException("mocap lost after %d poses: %s" % (n, e))
            if p is None:
                continue
            if not p.valid and src.absent():
                # never once in the frames: a wrong id, not an occlusion
                absent += 1
                if absent >= ABSENT_AFTER:
                    raise click.ClickException(src.absent())
                continue
            n += 1
            click.echo(json.dumps(p.as_json()) if as_json else repr(p))
    except KeyboardInterrupt:
        raise SystemExit(130)
    finally:
        src.close()
        if serial_port is not None:
            serial_port.close()
