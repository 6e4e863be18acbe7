"""`sorx model ...`: the static models, evaluated on the desktop with the core's own code."""
import json
import math

import click

from sorx import pose
from sorx.polynomial import UnreachableError


@click.group()
def model():
    """The static geometric and pressure models (no robot needed)."""


@model.command("pose")
@click.option("--height", "height_mm", type=float, required=True, help="Body height, mm.")
@click.option("--roll", "roll_rad", type=float, default=0.0, show_default=True,
              help="Body roll, rad (REP-103: + when the left side is higher).")
@click.option("--tripod", type=click.Choice(["A", "B"]), default="A", show_default=True,
              help="Stance tripod: A = legs 1,3,5; B = legs 2,4,6.")
@click.option("--roll-model", type=click.Choice(list(pose.ROLL_MODELS)), default=pose.PUBLISHED,
              show_default=True, help="published: the paper's eq. 2; exact: the plane through the feet.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
@click.pass_obj
def pose_cmd(obj, height_mm, roll_rad, tripod, roll_model, as_json):
    """Leg lengths and the eight channels' setpoints for a body pose.

    The stance tripod's extension channels get the inverse of their side's fit; the
    others rest depressurized. An unreachable pose is refused (exit code 1).

    \b
    Example: sorx model pose --height 125 --roll 0.05 --tripod B
    """
    for name, v in (("--height", height_mm), ("--roll", roll_rad)):
        if not math.isfinite(v):
            raise click.BadParameter("must be a finite number", param_hint=name)
    try:
        ff = pose.feedforward(obj.cal, height_mm, roll_rad, tripod, roll_model)
    except UnreachableError as e:
        raise click.ClickException(str(e))
    out = {
        "tripod": tripod,
        "height_mm": height_mm,
        "roll_rad": roll_rad,
        "roll_model": roll_model,
        "leg_lengths_mm": {str(k): round(v, 3) for k, v in sorted(ff["leg_lengths_mm"].items())},
        "channels": {str(ch): {"mode": m, "desired_kpa": round(kpa, 3)}
                     for ch, (m, kpa) in sorted(ff["channels"].items())},
    }
    if as_json:
        click.echo(json.dumps(out, indent=2))
        return
    click.echo("tripod %s  height %.1f mm  roll %.3f rad (%s)" % (tripod, height_mm, roll_rad, roll_model))
    click.echo("leg lengths L_i (mm): " + "  ".join(
        "%s: %.2f" % (k, v) for k, v in out["leg_lengths_mm"].items()))
    click.echo("ch  mode          desired kPa")
    for ch, c in out["channels"].items():
        click.echo("%-3s %-13s %8.2f" % (ch, c["mode"], c["desired_kpa"]))
