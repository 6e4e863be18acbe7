"""`sorx sim serve`: the twin as a serial device on TCP, for any host program."""
import click


def _listen_addr(value):
    host, sep, port = value.rpartition(":")
    if not sep or not host:
        raise click.BadParameter("give HOST:PORT, e.g. 127.0.0.1:5760", param_hint="--listen")
    try:
        port = int(port)
    except ValueError:
        raise click.BadParameter("port %r is not a number" % port, param_hint="--listen")
    if not 0 <= port <= 65535:
        raise click.BadParameter("port %d is outside 0-65535" % port, param_hint="--listen")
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
@click.pass_obj
def serve_cmd(obj, board_kind, board_file, listen, seed, speed):
    """Serve the twin as a serial device: `sorx board --port socket://HOST:PORT ...`
    (or any pyserial program) then talks to it as to a board on a USB port.

    \b
    Example:
      sorx sim serve --board pico --listen 127.0.0.1:5760 &
      sorx board --port socket://127.0.0.1:5760 hello
    """
    from sorx.sim2d import serve as S
    host, port = _listen_addr(listen)
    if board_kind == "pico":
        from sorx.sim2d.pico.board import EmulatorError
        try:
            from sorx.sim2d.pico.twin_board import PicoTwin
            device = PicoTwin(board_file, seed, obj.calibration_path)
        except (EmulatorError, ValueError, OSError) as e:
            raise click.ClickException("emulated Pico: %s" % e)
        click.echo("booting the emulated Pico (%s) ..." % board_file, err=True)
        if not S.wait_until_up(device):
            device.close()
            raise click.ClickException("the emulated Pico's firmware did not start")
    else:
        device = S.FirmwareTwin(seed, obj.cal)
    try:
        S.serve(device, host, port, speed, realtime=board_kind == "twin",
                on_listen=lambda h, p: click.echo("listening on socket://%s:%d" % (h, p),
                                                  err=True))
    except OSError as e:
        raise click.ClickException("cannot listen on %s: %s" % (listen, e))
    except KeyboardInterrupt:
        raise SystemExit(130)
    finally:
        device.close()
