"""`sorx sim ...` and `sorx reproduce`: the twin, with no hardware."""
import json
import sys

import click

from sorx.sim2d import experiments


def _out(report, as_json, lines):
    if as_json:
        click.echo(json.dumps(report, indent=2))
    else:
        for line in lines:
            click.echo(line)


@click.group()
def sim():
    """Run the desktop twin (pymunk + pneumatics, driven by the core's own tick)."""


@sim.command("gait")
@click.argument("gait", type=click.Choice(["walk", "left", "right"]))
@click.option("--cycles", type=click.IntRange(1, 10000), default=5, show_default=True,
              help="Clock phases to run (6.6 s each by default).")
@click.option("--seed", type=int, default=0, show_default=True, help="Noise seed.")
@click.option("--height", "height_mm", type=float, default=None,
              help="Walking height, mm (default: the calibration's gait height).")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="Write the path and robot snapshots as a PNG.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.pass_obj
def gait_cmd(obj, gait, cycles, seed, height_mm, plot_path, as_json):
    """Run GAIT open loop on the twin and report distance, speed and heading change."""
    from sorx.sim2d.twin import Twin
    if height_mm is not None:
        from sorx.pose import height_range_mm
        lo, hi = height_range_mm(obj.cal)
        if not lo <= height_mm <= hi:
            raise click.BadParameter("%.1f mm is outside the reachable [%.1f, %.1f] mm"
                                     % (height_mm, lo, hi), param_hint="--height")
    twin = Twin(seed=seed, cal=obj.cal)
    total = cycles * obj.cal.phase_s
    with click.progressbar(length=int(total * 100), label="simulating %.0f s" % total,
                           file=sys.stderr) as bar:
        report, data = experiments.gait_run(gait, cycles, seed, height_mm,
                                            progress=lambda s: bar.update(int(s * 100)),
                                            twin=twin)
    if plot_path:
        from . import plots
        plots.gait(plot_path, report, data, obj.cal)
    _out(report, as_json, [
        "%s x%d cycles (%.1f s simulated in %.2f s)" % (gait, cycles, report["sim_time_s"],
                                                        report["wall_time_s"]),
        "distance %.3f m, speed %.2f mm/s (paper, walking: 24.5 mm/s)" % (
            report["distance_m"], report["speed_mm_s"]),
        "heading change %+.2f deg (%+.2f deg per cycle; paper, turning: ~10 deg per cycle)" % (
            report["heading_change_deg"], report["heading_change_per_cycle_deg"]),
    ] + (["plot: %s" % plot_path] if plot_path else []))


@sim.command("step-response")
@click.option("--channel", type=click.IntRange(1, 8), default=7, show_default=True,
              help="An extension channel (1, 3, 5 or 7).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="Write desired vs measured pressure, mode shaded, as a PNG.")
@click.option("--json", "as_json", is_flag=True)
def step_response_cmd(channel, seed, plot_path, as_json):
    """The paper's pressure step-response test on one channel of the twin."""
    if channel % 2 == 0:
        raise click.BadParameter("channel %d is a bending channel; use 1, 3, 5 or 7" % channel,
                                 param_hint="--channel")
    report, data = experiments.step_response(channel, seed)
    if plot_path:
        from . import plots
        plots.step_response(plot_path, report, data)
    e, s = report["error_kpa"], report["steady_error_kpa"]
    _out(report, as_json, [
        "channel %d, %d steps of %.0f s" % (channel, len(report["steps_kpa"]), report["step_s"]),
        "error (measured - desired), every tick: %.3f +/- %.3f kPa" % (e["mean"], e["std"]),
        "error, second half of each step:     %.3f +/- %.3f kPa" % (s["mean"], s["std"]),
        "paper (real robot):                  -0.737 +/- 11.198 kPa",
    ] + (["plot: %s" % plot_path] if plot_path else []))


@click.command()
def reproduce():
    """Every paper experiment on the twin (see `sorx reproduce --help`)."""
    raise click.ClickException("not built yet")
