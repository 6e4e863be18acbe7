"""`sorx sim serve`: the twin as a serial device on TCP, for any host program."""
import click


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
@click.option("--listen", default="127.0.0.1:5760", show_default=True,
              help="HOST:PORT to listen on (port 0: any free port); loopback by default.")
@click.option("--seed", type=int, default=0, show_default=True, help="Twin seed (the robot).")
@click.option("--speed", type=click.FloatRange(0.1, 100), default=1.0, show_default=True,
              help="With --board twin: times real time.")
@click.option("--natnet", "natnet_addr", default=None,
              help="HOST:CMDPORT: also stream the twin's body as NatNet rigid body 1 "
                   "('sorx') at 100 Hz, y-up as Motive does (port 0: any free port).")
@click.option("--natnet-multicast", default=None,
              help="With --natnet: also multicast every frame to this group (e.g. "
                   "239.255.42.99), on the command port + 1.")
@click.option("--start-heading", "start_heading_deg", type=float, default=0.0,
              show_default=True, help="The twin's initial yaw in the world frame, deg (CCW +).")
@click.option("--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
              help="The twin's true legs: a calibration file (partial files merge over "
                   "the shipped one). Default: what --calibration says.")
@click.pass_obj
def serve_cmd(obj, board_kind, board_file, listen, seed, speed, natnet_addr,
              natnet_multicast, start_heading_deg, robot_path):
    """Serve the twin as a serial device: `sorx board --port socket://HOST:PORT ...`
    (or any pyserial program) then talks to it as to a board on a USB port; with
    --natnet, a motion-capture server streams its pose as Motive would.

    One client at a time; a reconnect is a new session of the same robot (which the
    board's link timeout vented meanwhile). For rehearsing faults: SIGUSR1 pauses or
    resumes the NatNet stream, SIGUSR2 drops the serial client.

    \b
    Example:
      sorx sim serve --listen 127.0.0.1:5760 --natnet 127.0.0.1:1510 --speed 5 &
      sorx track line --port socket://127.0.0.1:5760 --mocap natnet://127.0.0.1:1510?body=1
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
    start = (0.0, 0.0, math.radians(start_heading_deg))
    if board_kind == "pico":
        from sorx.sim2d.pico.board import EmulatorError
        try:
            from sorx.desktop import deploy
            from sorx.sim2d.pico.twin_board import PicoTwin
            tree, _ = deploy.staged_tree(board_file, obj.calibration_path)
            device = PicoTwin(tree, seed, robot=robot, start=start)
        except (EmulatorError, ValueError, OSError) as e:
            raise click.ClickException("emulated Pico: %s" % e)
        click.echo("booting the emulated Pico (%s) ..." % board_file, err=True)
        if not S.wait_until_up(device):
            device.close()
            raise click.ClickException("the emulated Pico's firmware did not start")
    else:
        device = S.FirmwareTwin(seed, obj.cal, robot=robot, start=start)
    faults = S.Faults()
    each = None
    server = None
    try:
        if nn is not None:
            from sorx.sim2d.natnet_server import NatNetServer
            try:
                server = NatNetServer(nn[0], nn[1], multicast=natnet_multicast)
            except OSError as e:
                raise click.ClickException("cannot serve NatNet on %s: %s" % (natnet_addr, e))
            faults.natnet = server
            each = S.natnet_publisher(server)
            click.echo("NatNet on %s:%d (rigid body 1, y-up%s)" % (
                server.host, server.command_port,
                ", multicast %s:%d" % (natnet_multicast, server.data_port)
                if natnet_multicast else ""), err=True)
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
        device.close()
        if server is not None:
            server.close()
