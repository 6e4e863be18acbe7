"""`sorx sim serve`: the twin as a serial device on TCP, for any host program."""
import click

from ..number_types import FINITE, FiniteRange

from .. import foxglove_live


def _listen_addr(value, option="--listen", example="127.0.0.1:5760"):
    host, sep, port = value.rpartition(":")
    if not sep or not host:
        raise click.BadParameter("give HOST:PORT, e.g. %s" % example, param_hint=option)
    try:
        port = int(port)
    except ValueError:
        raise click.BadParameter("port %r is not a number" % port, param_hint=option)
    if not 0 <= port <= 65535:
        raise click.BadParameter("port %d is outside 0-65535" % port, param_hint=option)
    return host, port


@click.command("serve")
@click.option("--board", "board_kind", type=click.Choice(["twin", "pico"]), default="twin",
              show_default=True,
              help="twin: the firmware loop in this process, in real time; pico: the exact "
                   "firmware on an emulated Raspberry Pi Pico (needs Node.js; about a third "
                   "of real time).")
@click.option("--board-file", default="pico_ads1115", show_default=True,
              help="With --board pico: a shipped board (pico_ads1115) or a board file.")
@click.option("--compile/--source", "compile_", default=None,
              help="With --board pico: boot the tree `sorx deploy` writes, its modules "
                   "as .mpy (the default, as deploy's) or as .py (--source: the board "
                   "compiles the core at boot, which a Pico's heap does not fit).")
@click.option("--flash", "flash_path", type=click.Path(dir_okay=False), default=None,
              help="With --board pico: the Pico's file system lives in this littlefs image "
                   "(a blank flash, formatted by MicroPython, if the file does not exist), "
                   "not the staged tree; written back at every reset and on exit. For "
                   "`sorx deploy --port socket://...`.")
@click.option("--listen", default="127.0.0.1:5760", show_default=True,
              help="HOST:PORT to listen on (port 0: any free port); loopback by default.")
@click.option("--seed", type=int, default=0, show_default=True, help="Twin seed (the robot).")
@click.option("--speed", type=FiniteRange(0.1, 100), default=1.0, show_default=True,
              help="With --board twin: times real time.")
@click.option("--natnet", "natnet_addr", default=None,
              help="HOST:CMDPORT: also stream the twin's body as NatNet rigid body 1 "
                   "('sorx') at 100 Hz, y-up as Motive does (port 0: any free port).")
@click.option("--natnet-version", default="3.0", show_default=True,
              type=click.Choice(["3.0", "3.1", "4.0", "4.1", "4.2"]),
              help="With --natnet: the NatNet version streamed (Motive 2.x streams 3.0 "
                   "or 3.1, Motive 3.0 4.0, Motive 3.1 and later 4.1 or 4.2).")
@click.option("--natnet-multicast", default=None,
              help="With --natnet: also multicast every frame to this group (e.g. "
                   "239.255.42.99), on the command port + 1.")
@click.option("--start-heading", "start_heading_deg", type=FINITE, default=0.0,
              show_default=True, help="The twin's initial yaw in the world frame, deg (CCW +).")
@click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
              help="The twin's true legs: a calibration file (partial files merge over "
                   "the shipped one). Default: what --calibration says.")
@foxglove_live.option
@click.option("--record", "record_path", type=click.Path(dir_okay=False), default=None,
              help="MCAP of the twin's pose, true chamber pressures and gait.")
@click.pass_obj
def serve_cmd(obj, board_kind, board_file, compile_, flash_path, listen, seed, speed, natnet_addr,
              natnet_version, natnet_multicast, start_heading_deg, robot_path, foxglove_addr,
              record_path):
    """Serve the twin as a serial device: `sorx board --port socket://HOST:PORT ...`
    (or any pyserial program) then talks to it as to a board on a USB port; with
    --natnet, a motion-capture server streams its pose as Motive would.

    One client at a time; a reconnect is a new session of the same robot (which the
    board's link timeout vented meanwhile). For rehearsing faults: SIGUSR1 pauses or
    resumes the NatNet stream, SIGUSR2 drops the serial client.

    \b
    Example:
      sorx sim serve --listen 127.0.0.1:5760 --natnet 127.0.0.1:1510 --speed 5 &
      sorx track line --port socket://127.0.0.1:5760 \\
          --mocap 'natnet://127.0.0.1:1510?body=1&rate=5'
    (rate=5: the twin's clock, and so its NatNet timestamps, run 5 times the wall's;
    with --board pico, rate=auto: they run on the emulated Pico's clock, at this
    machine's pace)
    """
    import math
    from sorx import calibration
    from sorx.sim2d import serve as S
    host, port = _listen_addr(listen)
    nn = _listen_addr(natnet_addr, "--natnet", "127.0.0.1:1510") if natnet_addr else None
    if natnet_multicast is not None:
        import ipaddress
        try:
            ok = nn is not None and ipaddress.ip_address(natnet_multicast).is_multicast
        except ValueError:
            ok = False
        if not ok:
            raise click.BadParameter("give a multicast group (224.0.0.0/4), with --natnet",
                                     param_hint="--natnet-multicast")
    if not (math.isfinite(start_heading_deg) and abs(start_heading_deg) <= 360):
        raise click.BadParameter("must be within +/-360 deg", param_hint="--start-heading")
    robot = None
    if robot_path is not None:
        try:
            robot = calibration.load(robot_path)
        except (OSError, calibration.CalibrationError) as e:
            raise click.BadParameter("%s" % e, param_hint="--robot")
    live = foxglove_live.parse_addr(foxglove_addr) if foxglove_addr else None
    from ..options import check_out_file
    check_out_file(record_path, "--record")
    start = (0.0, 0.0, math.radians(start_heading_deg))
    if flash_path is not None and board_kind != "pico":
        raise click.BadParameter("goes with --board pico", param_hint="--flash")
    if compile_ is not None and board_kind != "pico":
        raise click.BadParameter("goes with --board pico",
                                 param_hint="--compile" if compile_ else "--source")
    compile_ = compile_ is not False
    if board_kind == "pico":
        from sorx.sim2d.pico.board import EmulatorError
        try:
            from sorx.desktop import deploy
            tree, _ = deploy.staged_tree(board_file, obj.calibration_path,
                                         compile_=compile_)
            if flash_path is not None:
                from sorx.sim2d.pico.flash_twin import FlashPicoTwin
                device = FlashPicoTwin(flash_path, tree, seed, robot=robot, start=start,
                                       fine_us=S.FINE_US)
            else:
                from sorx.sim2d.pico.twin_board import PicoTwin
                device = PicoTwin(tree, seed, robot=robot, start=start)
        except (EmulatorError, ValueError, OSError) as e:
            raise click.ClickException("emulated Pico: %s" % e)
        click.echo("booting the emulated Pico (%s%s) ..." % (
            board_file, ", file system in %s" % flash_path if flash_path else ""), err=True)
        up = S.wait_until_connected(device) if flash_path else S.wait_until_up(device)
        if not up:
            device.close()
            raise click.ClickException("the emulated Pico's firmware did not start")
    else:
        device = S.FirmwareTwin(seed, obj.cal, robot=robot, start=start)
    faults = S.Faults()
    each = None
    server = rec = None
    if flash_path is not None:
        each = S.flash_writeback(device)
        _exit_on_sigterm()
    try:
        if live is not None or record_path:
            from ..recorder import Recorder, TwinFeed
            rec = Recorder(record_path, {"command": "sim serve", "board": board_kind,
                                         "seed": seed}, cal=obj.cal, live=live)
            if rec.server is not None:
                foxglove_live.announce(live[0], rec.server)
            each = _both(TwinFeed(rec).device_step, each)
        if nn is not None:
            from sorx.sim2d.natnet_server import NatNetServer
            try:
                server = NatNetServer(nn[0], nn[1], multicast=natnet_multicast,
                                      version=tuple(int(v) for v in natnet_version.split(".")))
            except OSError as e:
                raise click.ClickException("cannot serve NatNet on %s: %s" % (natnet_addr, e))
            faults.natnet = server
            each = _both(S.natnet_publisher(server), each)
            click.echo("NatNet on %s:%d (rigid body 1, y-up, NatNet %s%s): --mocap "
                       "'natnet://%s:%d?body=1%s'" % (
                           server.host, server.command_port, natnet_version,
                           ", multicast %s:%d" % (natnet_multicast, server.data_port)
                           if natnet_multicast else "", server.host, server.command_port,
                           "&rate=auto" if board_kind == "pico" else
                           "&rate=%g" % speed if speed != 1 else ""),
                       err=True)
        faults.install()
        S.serve(device, host, port, speed, realtime=board_kind == "twin",
                on_listen=lambda h, p: click.echo("listening on socket://%s:%d" % (h, p),
                                                  err=True),
                each_step=each, faults=faults)
    except OSError as e:
        raise click.ClickException("cannot listen on %s: %s" % (listen, e))
    except KeyboardInterrupt:
        raise SystemExit(130)
    finally:
        if flash_path is not None:
            device.save_flash()
        device.close()
        if server is not None:
            server.close()
        if rec is not None:
            rec.close()


def _both(first, then):
    if then is None:
        return first

    def each(device):
        first(device)
        then(device)
    return each


def _exit_on_sigterm():
    """SIGTERM ends the server through its `finally` (the flash is written back)."""
    import signal

    def bye(*_):
        raise SystemExit(0)
    signal.signal(signal.SIGTERM, bye)
