"""What several commands take and check the same way: output files and folders,
heights, paths, the tracker's options, the twin's true legs, a report's printing.
Every refusal is click's one-line error, before anything runs or moves."""
import json

import click

from sorx.sim2d import experiments

from .number_types import FiniteRange



def check_out_file(path, option):
    """Refuse, before any simulation, an output file that cannot be written."""
    if path is None:
        return
    import os
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise click.BadParameter("%s: the folder %s does not exist" % (path, d),
                                 param_hint=option)
    if not os.access(d, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise click.BadParameter("%s cannot be written" % path, param_hint=option)


def check_out_dir(path, option):
    """Make the output folder now, or refuse before any simulation."""
    import os
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise click.BadParameter("%s: %s" % (path, e.strerror or e), param_hint=option)
    if not os.access(path, os.W_OK):
        raise click.BadParameter("%s cannot be written" % path, param_hint=option)


def check_height(cal, height_mm, walking=False, option="--height"):
    """Refuse a --height the robot cannot reach (at roll 0), and with `walking` one it
    does not walk at (sorx.pose.walkable_range_mm: the board refuses those too);
    returns (lo, hi) mm reachable."""
    from sorx.pose import height_range_mm, walkable_range_mm
    lo, hi = height_range_mm(cal)
    if height_mm is not None and not lo <= height_mm <= hi:
        raise click.BadParameter("%g mm is outside the reachable [%.1f, %.1f] mm (omit it "
                                 "for the calibration's gait height)" % (height_mm, lo, hi),
                                 param_hint=option)
    h = cal.gait_height_mm if height_mm is None else height_mm
    w_lo, w_hi = walkable_range_mm(cal)
    if walking and not w_lo <= h <= w_hi:
        raise click.BadParameter("%g mm is outside the walkable [%.1f, %.1f] mm (the robot "
                                 "reaches it but barely walks there: gait.walkable_mm)"
                                 % (h, w_lo, w_hi), param_hint=option)
    return lo, hi


def height_ranges_mm(cal):
    """((lo, hi) reachable, (lo, hi) walkable) mm: the body heights (roll 0) both
    tripods reach, and of those the ones the robot walks at (gait.walkable_mm)."""
    from sorx.pose import reachable_range_mm, walkable_range_mm
    return reachable_range_mm(cal), walkable_range_mm(cal)


def check_path_heights(path, cal, where):
    """Every waypoint's height must be one the robot can reach (either tripod) and
    walk at (the calibration's gait.walkable_mm)."""
    (lo, hi), (w_lo, w_hi) = height_ranges_mm(cal)
    for seg in path.segments:
        for s_ in (0.0, seg.length):
            x, y, _h, z = seg.at(s_)
            h = z * 1000.0
            if not lo <= h <= hi:
                raise click.ClickException(
                    "%s: the waypoint at (%.3f, %.3f) m asks for a %.1f mm body height; "
                    "reachable: [%.1f, %.1f] mm" % (where, x, y, h, lo, hi))
            if not w_lo <= h <= w_hi:
                raise click.ClickException(
                    "%s: the waypoint at (%.3f, %.3f) m asks for %.1f mm, which the robot "
                    "reaches but barely walks at; walkable: [%.1f, %.1f] mm (gait.walkable_mm)"
                    % (where, x, y, h, w_lo, w_hi))


def print_report(report, as_json, lines, obj=None):
    """A command's report: JSON, or its lines; with `obj`, the provenance first."""
    if obj is not None:
        from .provenance import provenance
        report.update(provenance(obj.cal, obj.calibration_path))
    if as_json:
        click.echo(json.dumps(report, indent=2))
    else:
        for line in lines:
            click.echo(line)


def tracker_options(f):
    """--tracker, --end-rule, --end-tolerance and --keep-height, as `sim run` and
    `track` take them."""
    from sorx import trackers
    f = click.option("--keep-height", is_flag=True,
                     help="Hold the path's height through its corners too (horizon and "
                          "pursuit otherwise lower the body where the path turns sharper "
                          "than the robot can at its height: docs/trackers.md).")(f)
    f = click.option("--end-tolerance", "end_tolerance_m", type=FiniteRange(0.01, 10),
                     default=0.15, show_default=True,
                     help="m, for --end-rule tolerance.")(f)
    f = click.option("--end-rule", type=click.Choice(list(trackers.END_RULES)),
                     default=trackers.END_RULES[0], show_default=True,
                     help="tolerance: the end is reached within --end-tolerance of the last "
                          "waypoint, in order; paper: on crossing the line through the "
                          "end.")(f)
    return click.option("--tracker", type=click.Choice(sorted(trackers.TRACKERS)),
                        default=trackers.DEFAULT, show_default=True,
                        help="horizon+corner (the default): horizon, with each sharp "
                             "corner and U-turn planned for the least peak distance by a "
                             "search over half phases; horizon: plans turn/walk over the "
                             "next cycles on a gait model; corridor: the paper's (walk "
                             "inside a corridor, turn back at its edge); pursuit: steers at "
                             "a point ahead on the path (docs/trackers.md).")(f)


def tracker_kw(tracker, end_rule, end_tolerance_m, keep_height):
    """The tracker options those flags give (corridor never lowers the body)."""
    kw = {"end_rule": end_rule, "end_tolerance_m": end_tolerance_m}
    if keep_height and tracker != "corridor":
        kw["turn_heights"] = False
    return kw


def link_options(f):
    """--link-timeout (the board's clock) and --link-ceiling (the wall's), as `track`
    and `teleop` take them: sorx.desktop.board_clock judges the board's silence."""
    f = click.option("--link-ceiling", "link_ceiling_s", type=FiniteRange(0.05, 600),
                     default=10.0, show_default=True,
                     help="The wall clock's bound on that, s: a board that has sent no "
                          "telemetry, or whose tick counter stands still, is lost after "
                          "this long at most.")(f)
    return click.option("--link-timeout", "link_timeout_s", type=FiniteRange(0.05, 10),
                        default=1.0, show_default=True,
                        help="Stop when the board is silent this long on its own clock, s "
                             "(its telemetry ticks: a board at 0.25x real time gets 4x as "
                             "long of the wall clock, within --link-ceiling).")(f)


def check_link_options(link_timeout_s, link_ceiling_s):
    if link_ceiling_s < link_timeout_s:
        raise click.BadParameter("%g s is shorter than --link-timeout %g s" % (
            link_ceiling_s, link_timeout_s), param_hint="--link-ceiling")


def parse_start(text, start_heading_deg=0.0):
    """--start X,Y,HEADING_DEG -> (x_m, y_m, yaw_rad), or None when not given."""
    import math
    if text is None:
        return None
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise click.BadParameter("%r: give X,Y,HEADING_DEG, three numbers (m, m, deg), "
                                 "e.g. 1,0,180" % text, param_hint="--start")
    from sorx.paths import MAX_EXTENT_M
    if not (abs(vals[0]) <= MAX_EXTENT_M and abs(vals[1]) <= MAX_EXTENT_M and
            abs(vals[2]) <= 360):
        raise click.BadParameter("%r: X and Y within %g m of the origin, the heading within "
                                 "+/-360 deg" % (text, MAX_EXTENT_M), param_hint="--start")
    if start_heading_deg:
        raise click.BadParameter("give --start or --start-heading, not both",
                                 param_hint="--start")
    return vals[0], vals[1], math.radians(vals[2])


def check_path_end(path, end_rule, end_tolerance_m):
    """Refuse a path the end rule would call reached before the robot moves."""
    from sorx import trackers
    try:
        trackers.check_end(path, end_rule, end_tolerance_m)
    except ValueError as e:
        raise click.ClickException(str(e))


def path_to_track(obj, scenario, path_file):
    """SCENARIO or --path FILE (exactly one), loaded and its heights checked."""
    from sorx import paths
    from sorx.sim2d import closed_loop
    if (scenario is None) == (path_file is None):
        raise click.UsageError("give a SCENARIO or --path FILE (one of them)")
    if scenario is not None:
        return closed_loop.resolve(scenario)
    try:
        path = paths.load_csv(path_file)
    except (paths.PathError, OSError) as e:
        raise click.ClickException(str(e))
    check_path_heights(path, obj.cal, path_file)
    return path


def robot_option(f):
    return click.option(
        "--robot", "robot_path", type=click.Path(dir_okay=False), default=None,
        help="The twin's true legs: a calibration file (a partial one merges over the "
             "shipped calibration). --calibration stays what the controller believes. "
             "Default: the same as --calibration.")(f)


def load_robot(path):
    if path is None:
        return None
    from sorx import calibration
    try:
        return calibration.load(path)
    except (OSError, calibration.CalibrationError) as e:
        raise click.BadParameter(str(e), param_hint="--robot")


def parse_heights(text):
    """--heights MM,MM,... (increasing), or the default heights when not given."""
    import math
    if text is None:
        return list(experiments.GAIT_RATE_HEIGHTS_MM)
    try:
        heights = [float(v) for v in text.split(",")]
    except ValueError:
        heights = []
    if not heights or not all(math.isfinite(h) for h in heights) or \
            any(b <= a for a, b in zip(heights, heights[1:])):
        raise click.BadParameter("%r: give increasing heights in mm, e.g. 125,132,140"
                                 % text, param_hint="--heights")
    return heights
