"""`sorx`: the companion computer's command line. Each command group lives in its own module."""
import click

from sorx import __version__
from sorx import calibration as _calibration


class Context:
    """What every command shares: the calibration file chosen with --calibration."""

    def __init__(self, calibration_path):
        self.calibration_path = calibration_path
        self._cal = None
        self.link = None

    @property
    def cal(self):
        if self._cal is None:
            try:
                self._cal = _calibration.load(self.calibration_path)
            except (OSError, _calibration.CalibrationError) as e:
                raise click.ClickException("calibration: %s" % e)
        return self._cal


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="sorx")
@click.option("--calibration", "calibration_path", type=click.Path(dir_okay=False),
              envvar="SORX_CALIBRATION", default=None,
              help="Calibration JSON (default: the paper's Table II, shipped with sorx).")
@click.pass_context
def cli(ctx, calibration_path):
    """Control software for the SoRX soft pneumatic hexapod, and its desktop twin."""
    ctx.obj = Context(calibration_path)


def _register():
    from .commands import cmd_model
    cli.add_command(cmd_model.model)
    from .commands import cmd_serve, cmd_sim
    cmd_sim.sim.add_command(cmd_serve.serve_cmd)
    cli.add_command(cmd_sim.sim)
    cli.add_command(cmd_sim.reproduce)
    from .commands import cmd_mocap, cmd_track
    cli.add_command(cmd_mocap.mocap)
    cli.add_command(cmd_track.track_cmd)
    from .commands import cmd_teleop
    cli.add_command(cmd_teleop.teleop_cmd)
    from .commands import cmd_calibrate
    cli.add_command(cmd_calibrate.calibrate)
    from .commands import cmd_sweep
    cli.add_command(cmd_sweep.sweep_cmd)
    from .commands import cmd_board, cmd_deploy
    cli.add_command(cmd_deploy.deploy)
    cli.add_command(cmd_board.board)
    from .commands import cmd_recording
    cli.add_command(cmd_recording.recording)


_register()


def main():
    """`sorx`: Ctrl-C anywhere exits 130 without a traceback (the commands that drive a
    robot vent it first, each in its own handler); click's own errors as usual."""
    import sys
    try:
        rc = cli.main(prog_name="sorx", standalone_mode=False)
    except click.exceptions.Abort:            # what click makes of a KeyboardInterrupt
        click.echo("interrupted", err=True)
        sys.exit(130)
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except click.ClickException as e:
        e.show()
        sys.exit(e.exit_code)
    sys.exit(rc if isinstance(rc, int) else 0)


if __name__ == "__main__":
    main()
