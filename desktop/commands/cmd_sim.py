"""`sorx sim ...` and `sorx reproduce`: the twin, with no hardware."""
import json
import sys

import click

from sorx.trackers import CORRIDOR_M

from sorx.sim2d import experiments

from .. import foxglove_live
from ..number_types import FINITE, FiniteRange
from ..progress import progressbar
from ..options import (check_height, check_out_dir, check_out_file, check_path_end, load_robot,
                      parse_heights, parse_start, path_to_track, print_report, robot_option,
                      tracker_kw, tracker_options)


@click.group()
def sim():
    """Run the desktop twin (pymunk + pneumatics, driven by the core's own tick)."""


@sim.command("gait")
@click.argument("gait", type=click.Choice(["walk", "left", "right"]))
@click.option("--cycles", type=click.IntRange(1, 10000), default=5, show_default=True,
              help="Clock phases to run (6.6 s each by default).")
@click.option("--seed", type=int, default=0, show_default=True, help="Noise seed.")
@click.option("--height", "height_mm", type=FINITE, default=None,
              help="Walking height, mm (default: the calibration's gait height).")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="Write the path and robot snapshots as a PNG.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@robot_option
@click.pass_obj
def gait_cmd(obj, gait, cycles, seed, height_mm, plot_path, as_json, robot_path):
    """Run GAIT open loop on the twin and report distance, speed and heading change.

    \b
    Example: sorx sim gait walk --cycles 5 --height 132 --plot walk.png
    """
    from sorx.sim2d.twin import Twin
    check_out_file(plot_path, "--plot")
    check_height(obj.cal, height_mm, walking=True)
    twin = Twin(seed=seed, cal=obj.cal, robot=load_robot(robot_path))
    total = cycles * obj.cal.phase_s
    with progressbar(length=int(total * 100), label="simulating %.0f s" % total,
                     file=sys.stderr) as bar:
        report, data = experiments.gait_run(gait, cycles, seed, height_mm,
                                            progress=lambda s: bar.update(int(s * 100)),
                                            twin=twin)
    if plot_path:
        from .. import plots
        plots.gait(plot_path, report, data, obj.cal)
    print_report(report, as_json, obj=obj, lines=[
        "%s x%d cycles (%.1f s simulated in %.2f s)" % (gait, cycles, report["sim_time_s"],
                                                        report["wall_time_s"]),
        "distance %.3f m, speed %.2f mm/s (paper, walking: 24.5 mm/s)" % (
            report["distance_m"], report["speed_mm_s"]),
        "heading change %+.2f deg (%+.2f deg per cycle; paper, turning: ~10 deg per cycle)" % (
            report["heading_change_deg"], report["heading_change_per_cycle_deg"]),
    ] + (["plot: %s" % plot_path] if plot_path else []))


@sim.command("gait-rates")
@click.option("--heights", "heights_text", default=None, metavar="MM,MM,...",
              help="Body heights to measure at, mm (default: 122 to 142).")
@click.option("--cycles", type=click.IntRange(1, 50), default=3, show_default=True,
              help="Measured cycles per gait and height (after one to settle).")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Twin seed: the robot's legs and the noise.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Write the gait_rates section as JSON (for sorx model fit --gait-rates).")
@click.option("--json", "as_json", is_flag=True, help="Print the section as JSON.")
@robot_option
@click.pass_obj
def gait_rates_cmd(obj, heights_text, cycles, seed, out_path, as_json, robot_path):
    """Measure what a cycle of walk, left and right does at each body height on the
    twin: forward mm a walking cycle, deg a turning cycle (each way) and its forward mm.

    \b
    Example: sorx sim gait-rates --robot my_legs.json --out rates.json
             sorx model fit ext.csv --gait-rates rates.json --out my_cal.json
    """
    check_out_file(out_path, "--out")
    heights = parse_heights(heights_text)
    for h in heights:
        check_height(obj.cal, h, walking=True, option="--heights")
    robot = load_robot(robot_path)
    with click.progressbar(length=3 * len(heights), label="gait cycles on the twin",
                           file=sys.stderr) as bar:
        try:
            rates = experiments.gait_rates(heights, cycles, seed, cal=obj.cal, robot=robot,
                                           progress=bar.update)
        except ValueError as e:
            raise click.ClickException(str(e))
    rates["measured_with"] = "sorx sim gait-rates --seed %d --cycles %d%s" % (
        seed, cycles, " --robot %s" % robot_path if robot_path else "")
    if out_path:
        with open(out_path, "w") as f:
            json.dump(rates, f, indent=1)
    lines = ["height mm  walk mm/cycle  left deg/cycle  right deg/cycle  turn mm/cycle  "
             "inward mm/cycle"]
    for k, h in enumerate(rates["height_mm"]):
        lines.append("%9.1f  %13.1f  %14.2f  %15.2f  %13.1f  %15.1f" % (
            h, rates["walk_mm_per_cycle"][k], rates["left_deg_per_cycle"][k],
            rates["right_deg_per_cycle"][k], rates["turn_mm_per_cycle"][k],
            rates["inward_mm_per_cycle"][k]))
    if out_path:
        lines.append("written to %s (then: sorx model fit DATA.csv --gait-rates %s --out "
                     "CAL.json)" % (out_path, out_path))
    print_report(rates, as_json, lines)


@sim.command("step-response")
@click.option("--channel", type=click.IntRange(1, 8), default=7, show_default=True,
              help="An extension channel (1, 3, 5 or 7).")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Twin seed: the robot's legs and the noise.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="Write desired vs measured pressure, mode shaded, as a PNG.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@robot_option
@click.pass_obj
def step_response_cmd(obj, channel, seed, plot_path, as_json, robot_path):
    """The paper's pressure step-response test on one channel of the twin.

    \b
    Example: sorx sim step-response --channel 7 --plot step.png
    """
    if channel % 2 == 0:
        raise click.BadParameter("channel %d is a bending channel; use 1, 3, 5 or 7" % channel,
                                 param_hint="--channel")
    check_out_file(plot_path, "--plot")
    report, data = experiments.step_response(channel, seed, cal=obj.cal,
                                             robot=load_robot(robot_path))
    if plot_path:
        from .. import plots
        plots.step_response(plot_path, report, data)
    e, s = report["error_kpa"], report["steady_error_kpa"]
    print_report(report, as_json, obj=obj, lines=[
        "channel %d, %d steps of %.0f s" % (channel, len(report["steps_kpa"]), report["step_s"]),
        "error (measured - desired), every tick: %.3f +/- %.3f kPa" % (e["mean"], e["std"]),
        "error, second half of each step:     %.3f +/- %.3f kPa" % (s["mean"], s["std"]),
        "paper (real robot):                  -0.737 +/- 11.198 kPa",
    ] + (["plot: %s" % plot_path] if plot_path else []))


@sim.command("run")
@click.argument("scenario", required=False, type=click.Choice(["line", "arc", "varheight"]))
@click.option("--path", "path_file", type=click.Path(exists=True, dir_okay=False),
              help="Follow the waypoints of a CSV (x_m,y_m,z_m) instead of a scenario.")
@tracker_options
@click.option("--start-heading", "start_heading_deg", type=FINITE, default=0.0,
              show_default=True, help="Start heading off the path's direction, deg (CCW +).")
@click.option("--start", "start_text", default=None, metavar="X,Y,HEADING_DEG",
              help="Start anywhere: the centre at (X, Y) m in the path's frame, heading "
                   "HEADING_DEG (CCW from +x). Every tracker first walks to the path. "
                   "Default: the path's start, turned --start-heading off its direction.")
@click.option("--corridor", "corridor_m", type=FINITE, default=CORRIDOR_M, show_default=True,
              help="Half-width of the corridor, m.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Twin seed: the robot's legs and the noise.")
@click.option("--log", "log_path", type=click.Path(dir_okay=False, writable=True),
              help="CSV with one row per tracker decision.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="PNG of the path, the corridor and the tracked centre.")
@click.option("--record", "record_path", type=click.Path(dir_okay=False, writable=True),
              help="MCAP of the run (Foxglove channels and sorx's own; see `sorx "
                   "recording summary`).")
@foxglove_live.option
@click.option("--speed", type=FiniteRange(0.1, 1000), default=None,
              help="Hold the twin to this many times real time (default: 1 with "
                   "--foxglove, else as fast as it goes).")
@click.option("--rates-plot", "rates_plot_path",
              type=click.Path(dir_okay=False, writable=True),
              help="PNG of the gait rates the tracker learned during the run (horizon, "
                   "horizon+corner, pursuit).")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@robot_option
@click.pass_obj
def run_cmd(obj, scenario, path_file, tracker, end_rule, end_tolerance_m, start_heading_deg,
            corridor_m, seed, log_path, plot_path, record_path, foxglove_addr, speed, as_json,
            robot_path, start_text=None, rates_plot_path=None, keep_height=False):
    """Track SCENARIO (the paper's line, arc or varheight) or --path FILE on the twin.

    \b
    Example: sorx sim run line --tracker horizon --log run.csv --plot run.png
    """
    import math
    from sorx.sim2d import closed_loop
    from ..run_log import RunLog
    if (scenario is None) == (path_file is None):
        raise click.UsageError("give a SCENARIO or --path FILE (one of them)")
    if not (math.isfinite(corridor_m) and corridor_m > 0):
        raise click.BadParameter("must be a positive number of metres", param_hint="--corridor")
    if not (math.isfinite(start_heading_deg) and abs(start_heading_deg) <= 90):
        raise click.BadParameter("must be within +/-90 deg", param_hint="--start-heading")
    start = parse_start(start_text, start_heading_deg)
    check_out_file(log_path, "--log")
    check_out_file(plot_path, "--plot")
    check_out_file(record_path, "--record")
    check_out_file(rates_plot_path, "--rates-plot")
    live = foxglove_live.parse_addr(foxglove_addr) if foxglove_addr else None
    path = path_to_track(obj, scenario, path_file)
    check_path_end(path, end_rule, end_tolerance_m)
    robot = load_robot(robot_path)
    from ..provenance import log_columns
    log = RunLog(log_path, closed_loop.LOG_FIELDS, log_columns(obj.cal, obj.calibration_path)) \
        if log_path else None
    rec = watch = None
    if speed is None and live is not None:
        speed = 1.0
    if record_path or live or speed:
        from ..recorder import Recorder, TwinFeed
        if record_path or live:
            rec = Recorder(record_path, {"command": "sim run", "path": path_file or scenario,
                                         "tracker": tracker, "seed": seed},
                           cal=obj.cal, live=live, path_source=lambda: path)
            if rec.server is not None:
                foxglove_live.announce(live[0], rec.server)
        watch = TwinFeed(rec, foxglove_live.Pacer(speed) if speed else None) if rec else \
            (lambda tw, frames, d=None, p=foxglove_live.Pacer(speed): p.wait(tw.t_s))
    try:
        with progressbar(length=int(path.length * 1000), label="tracking (mm of path)",
                         file=sys.stderr) as bar:
            report = closed_loop.run(None, path, tracker, seed, start_heading_deg,
                                     corridor_m, log=log, cal=obj.cal,
                                     progress=lambda ds: bar.update(int(ds * 1000)),
                                     tracker_options=tracker_kw(tracker, end_rule,
                                                                end_tolerance_m, keep_height),
                                     robot=robot, watch=watch, start=start)
        if rec is not None:
            rec.event("%s: %s" % (report["stop_reason"], "reached the end of the path"
                                  if report["reached_end"] else "did not reach the end"))
    except KeyboardInterrupt:
        if rec is not None:
            rec.event("interrupted: interrupted (Ctrl-C)")
        if log:
            log.close()
            click.echo("interrupted: %d decisions logged to %s" % (log.rows, log_path), err=True)
        raise SystemExit(130)
    finally:
        if log:
            log.close()
        if rec is not None:
            rec.close()
    trace = report.pop("_trace")
    peaks = report.pop("_peaks", None)
    if plot_path:
        from .. import plots
        from ..provenance import provenance as _prov
        plots.run(plot_path, path, report, trace, peaks,
                  plots.provenance_note(_prov(obj.cal, obj.calibration_path), seed=seed,
                                        tracker=tracker,
                                        start_heading=None if start else "%+g deg"
                                        % start_heading_deg,
                                        start=start and "(%g, %g) m, %g deg" % (
                                            start[0], start[1], math.degrees(start[2]))))
    if rates_plot_path:
        from .. import plots
        from ..provenance import provenance as _prov
        plots.rate_estimates(rates_plot_path, report, trace, plots.provenance_note(
            _prov(obj.cal, obj.calibration_path), seed=seed, tracker=tracker))
    c = report["cross_track_m"]
    lines = ["%s with the %s tracker: %s after %.1f s (stop: %s)" % (
                 report["scenario"], tracker, "reached the end" if report["reached_end"]
                 else "did NOT reach the end", report["sim_time_s"], report["stop_reason"]),
             "distance to the path: mean %.4f m, max %.4f; cross-track |e| (lateral): mean "
             "%.4f m, std %.4f, p95 %.4f" % (
                 report["distance_m"]["mean"] or 0, report["distance_m"]["max"] or 0,
                 c["mean_abs"] or 0, c["std"] or 0, c["p95_abs"] or 0),
             "in corridor %.0f %% of decisions; %d gait switches (%.2f per m); "
             "%.3f m from the end when it stopped" % (
                 100 * (report["in_corridor_fraction"] or 0), report["gait_switches"],
                 report["switches_per_m"], report["final_distance_m"] or 0)]
    est = report.get("rate_estimates")
    if est:
        lines.append("learned gait rates (measured / calibrated): walk %.2f, left %.2f, "
                     "right %.2f (%d cycles used, %d rejected)" % (
                         est["walk_factor"], est["left_factor"], est["right_factor"],
                         sum(est["updates"].values()), est["rejected"]))
    for w in report.get("lowered_to_turn") or ():
        lines.append("lowered the body to %.1f mm to turn from %.2f to %.2f m along the path "
                     "(--keep-height holds the path's height)" % (
                         w["height_mm"], w["from_m"], w["to_m"]))
    if "height_peak_error_mm" in report:
        h = report["height_peak_error_mm"]
        lines.append("peak height error %.2f +/- %.2f mm (paper -1.474 +/- 2.245)" % (
            h["mean"] or 0, h["std"] or 0))
    print_report(report, as_json, lines, obj)
    if not report["reached_end"]:
        raise SystemExit(1)


@sim.command("position-control")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Twin seed: the robot's legs and the noise.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@robot_option
@click.pass_obj
def position_control_cmd(obj, seed, as_json, robot_path):
    """The paper's position-control test on the twin: tripod A's extension channels
    get the feedforward pressures for 132 / 120 mm every 2 s (5 times), then for a
    roll of +/-0.17 rad at 126 mm; the measured height and roll against the target.
    A calibration that does not reach those heights is tested inside its own
    reachable range, and the report says so.

    \b
    Example: sorx --calibration my_fit.json sim position-control --robot my_legs.json
    """
    try:
        report, _ = experiments.position_control(seed=seed, cal=obj.cal,
                                                 robot=load_robot(robot_path))
    except ValueError as e:
        raise click.ClickException(str(e))
    h, hs, r = report["height_error_mm"], report["steady_height_error_mm"], \
        report["roll_error_rad"]
    note = report["targets"]["note"]
    print_report(report, as_json, obj=obj, lines=([note] if note else []) + [
        "height error (measured - target), every tick: %.3f +/- %.3f mm (paper -0.263 +/- "
        "4.910)" % (h["mean"], h["std"]),
        "height error, second half of each hold:      %.3f +/- %.3f mm" % (hs["mean"],
                                                                          hs["std"]),
        "roll error against the plane through the feet: %.4f +/- %.4f rad (paper 0.006 "
        "+/- 0.073)" % (r["mean"], r["std"])])


@sim.command("extension-test")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Twin seed: the noise of the plant and of the ruler.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True,
              help="CSV, one row per measurement (appended: a rerun resumes).")
@robot_option
@click.pass_obj
def extension_test_cmd(obj, seed, out_path, robot_path):
    """The paper's extension test (section III) on the twin, measured as a ruler would
    (0.3 mm, 0.005 rad of noise): the four cases of Table I and the bending angle,
    from the channels' commandable minimum every 4 kPa to their maximum, four samples
    each, at both ends where the chamber really gets. Then: sorx model fit DATA.csv.

    \b
    Example: sorx sim extension-test --robot my_legs.json --out ext.csv
    """
    from ..extension_test import Procedure, TestAborted, TwinRuler
    from ..link import Link, LinkError
    check_out_file(out_path, "--out")
    load_robot(robot_path)               # refused here, before the twin starts
    # the twin in lockstep with this process: as fast as both go, and a busy computer
    # cannot make the board miss its heartbeats
    url = "sim://?seed=%d&lockstep=1" % seed
    if obj.calibration_path:
        url += "&calibration=%s" % obj.calibration_path
    if robot_path:
        url += "&robot=%s" % robot_path
    try:
        link = Link(url)
    except LinkError as e:
        raise click.ClickException(str(e))
    try:
        proc = Procedure(link, obj.cal, TwinRuler(link.port.twin, seed), out_path,
                         say=lambda t: click.echo(t, err=True))
        with progressbar(length=len(proc.steps), label="extension test (steps)",
                         file=sys.stderr) as bar:
            proc.progress = bar.update
            n = proc.run()
    except (TestAborted, LinkError, ValueError) as e:
        raise click.ClickException(str(e))
    except KeyboardInterrupt:
        click.echo("interrupted: rerun the same command to resume", err=True)
        raise SystemExit(130)
    finally:
        link.close()
    click.echo("%d measurements written to %s" % (n, out_path))


@click.command()
@click.option("--trials", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Seeds per experiment and tracker.")
@click.option("--jobs", "n_jobs", type=click.IntRange(1, 64), default=1, show_default=True,
              help="Parallel processes.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="sorx-reproduce",
              show_default=True, help="Where the figures (PNG) and report.json go.")
@click.option("--json", "as_json", is_flag=True, help="Print the full report as JSON.")
@click.option("--profile", default=None, metavar="NAME",
              help="A named twin (sim2d/params.py PROFILES, e.g. first) instead of the "
                   "default one.")
@click.pass_obj
def reproduce(obj, trials, n_jobs, out_dir, as_json, profile):
    """Every experiment of the paper on the twin, both trackers, as Table IV.

    Runs the step response, the position-control tests and the three tracking
    experiments (line at 0 and +/-15 deg, arc, variable height) with the paper's
    corridor tracker and sorx's horizon tracker, TRIALS seeds each; prints the
    paper's Table IV beside the twin's figures and writes the paper's figures.

    \b
    Example: sorx reproduce --trials 3 --jobs 2 --out results/
    """
    import os
    from .. import reproduce as rep
    obj.cal  # a bad --calibration is refused here, before any worker starts
    from sorx.sim2d import params as _params
    if profile is not None and profile not in _params.PROFILES:
        raise click.BadParameter("unknown twin profile %r; one of %s"
                                 % (profile, ", ".join(sorted(_params.PROFILES))),
                                 param_hint="--profile")
    check_out_dir(out_dir, "--out")
    todo = len(rep.jobs(trials))
    results = []
    interrupted = False
    try:
        with progressbar(length=todo, label="%d runs on %d process(es)" % (todo, n_jobs),
                         file=sys.stderr) as bar:
            rep.run_all(trials, n_jobs, progress=bar.update,
                        calibration_path=obj.calibration_path, into=results,
                        profile=profile)
    except KeyboardInterrupt:
        interrupted = True
        click.echo("interrupted: %d of %d runs finished; writing a partial report"
                   % (len(results), todo), err=True)
    summary = rep.summarize(results)
    from ..provenance import provenance as _prov
    fitted = rep.fitted_rows(profile)
    figs = rep.figures(results, out_dir, cal_info=_prov(obj.cal, obj.calibration_path),
                       fitted=fitted) if not interrupted else []
    from ..provenance import provenance
    report = {"paper": rep.PAPER, "trials": trials, "jobs": n_jobs, "profile": profile,
              "fitted": list(fitted),
              **provenance(obj.cal, obj.calibration_path),
              "partial": interrupted, "runs_done": len(results), "runs_planned": todo,
              "summary": summary, "figures": figs,
              "runs": [dict(r["report"], kind=r["kind"]) for r in results]}
    with open(os.path.join(out_dir, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    if interrupted:
        click.echo("partial report (%d of %d runs): %s"
                   % (len(results), todo, os.path.join(out_dir, "report.json")), err=True)
        raise SystemExit(130)
    if as_json:
        click.echo(json.dumps(report, indent=1))
        return
    click.echo(rep.table(summary, fitted=fitted))
    click.echo("")
    for line in rep.comparison(summary):
        click.echo(line)
    click.echo("figures: " + ", ".join(figs))
