"""`sorx deploy`: put the firmware, the core and a board file on a board."""
import click

from .. import deploy as _deploy


@click.command()
@click.option("--port", help="Serial port of a MicroPython board (e.g. /dev/ttyACM0).")
@click.option("--drive", type=click.Path(file_okay=False),
              help="The CIRCUITPY drive, for --runtime circuitpython.")
@click.option("--board", default="pico_ads1115", show_default=True,
              help="A shipped board (%s) or a board file." % ", ".join(_deploy.boards()))
@click.option("--runtime", type=click.Choice(["micropython", "circuitpython"]),
              default="micropython", show_default=True,
              help="The board's runtime (its board file's \"runtime\" must agree).")
@click.option("--calibration", "calibration_path", type=click.Path(exists=True, dir_okay=False),
              help="A calibration JSON to ship (merged over the default and checked); "
                   "default: sorx --calibration / SORX_CALIBRATION, else Table II.")
@click.option("--compile/--source", "compile_", default=None,
              help="The libraries as .mpy compiled by mpy-cross (MicroPython's default: "
                   "from source, the board's own compile of the core does not fit a "
                   "Pico's heap) or as .py (CircuitPython's only form; boards with the "
                   "RAM to compile them).")
@click.option("--force", is_flag=True,
              help="Copy every file, even those the board holds already (by sha256).")
@click.option("--dry-run", is_flag=True, help="List what would be copied; touch no board.")
@click.option("--stage", "stage_dir", type=click.Path(file_okay=False),
              help="With --dry-run: write the board's tree into this folder (e.g. "
                   "DIR/lib/sorx/calibration.json, DIR/board.json) to inspect or copy.")
@click.pass_obj
def deploy(obj, port, drive, board, runtime, calibration_path, compile_, force, dry_run,
           stage_dir):
    """Copy device/ (entry points, HAL, board file) and the core to a board.

    MicroPython goes through mpremote: a running sorx firmware is first told to STOP
    (it vents and gives the REPL back), then every file whose content the board
    lacks (by sha256; all with --force) is copied, a module's other form (.py beside
    a deployed .mpy, or .mpy beside .py) is removed, and the board resets. CircuitPython boards show up as a drive: the files are copied to it.

    \b
    Example: sorx --calibration my_fit.json deploy --port /dev/ttyACM0 --board my_board.json
    """
    calibration_path = calibration_path or obj.calibration_path
    if compile_ is None:
        compile_ = runtime == "micropython"
    try:
        files = _deploy.plan(board, runtime, compile_, calibration_path)
    except ValueError as e:
        raise click.ClickException(str(e))
    if dry_run:
        click.echo("would copy %d files to the board (%s%s):" % (
            len(files), runtime, ", compiled with mpy-cross" if compile_ else ""))
        for src, dst in files:
            click.echo("  /%-28s <- %s" % (dst, src))
        if stage_dir:
            try:
                _deploy.stage_tree(stage_dir, board, runtime, compile_, calibration_path)
            except (OSError, RuntimeError) as e:
                raise click.ClickException("cannot stage into %s: %s" % (stage_dir, e))
            click.echo("staged into %s" % stage_dir)
        return
    if stage_dir:
        raise click.UsageError("--stage goes with --dry-run")
    if runtime == "micropython" and not port:
        raise click.UsageError("--port is required (or use --dry-run)")
    if runtime == "circuitpython" and not drive:
        raise click.UsageError("--drive is required for CircuitPython (or use --dry-run)")
    try:
        copied, removed = _deploy.run(port, drive, board, runtime, compile_,
                                      calibration_path, force=force)
    except (RuntimeError, OSError) as e:
        raise click.ClickException(str(e))
    for path in removed:
        click.echo("removed /%s (the other form of a deployed module)" % path)
    for _, dst in copied:
        click.echo("copied /%s" % dst)
    click.echo("deployed %d files: %d copied, %d already on the board" % (
        len(files), len(copied), len(files) - len(copied)))
