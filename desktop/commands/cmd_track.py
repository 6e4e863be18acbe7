"""`sorx track`: the paper's closed loop on a robot (or on `sorx sim serve`), from
motion capture to the board over the link."""
import math
import sys

import click

from sorx.trackers import CORRIDOR_M

from .. import foxglove_live
from ..number_types import FINITE, FiniteRange
from .cmd_mocap import MOCAP_HELP
from ..options import (check_link_options, check_path_end, link_options, tracker_kw,
                       tracker_options)
from ..progress import progressbar


@click.command("track")
@click.argument("scenario", required=False, type=click.Choice(["line", "arc", "varheight"]))
@click.option("--path", "path_file", type=click.Path(exists=True, dir_okay=False),
              help="Follow the waypoints of a CSV (x_m,y_m,z_m) instead of a scenario.")
@click.option("--port", envvar="SORX_PORT", required=True,
              help="The board: a serial port, socket://HOST:PORT (sorx sim serve) or sim://.")
@click.option("--mocap", "mocap_url", required=True, help=MOCAP_HELP)
@tracker_options
@click.option("--corridor", "corridor_m", type=FINITE, default=CORRIDOR_M, show_default=True,
              help="Half-width of the corridor, m.")
@click.option("--origin", type=click.Choice(["start", "world"]), default="start",
              show_default=True,
              help="start: the path begins where the robot stands, along its heading; "
                   "world: the path's coordinates are the mocap's world frame.")
@link_options
@click.option("--max-time", "max_time_s", type=FiniteRange(1, 1e5), default=None,
              help="Stop after this long on the run's clock, s (default: from the path).")
@click.option("--clock-bound", "clock_bound_s", type=FiniteRange(0.01, 5), default=0.2,
              show_default=True,
              help="Refuse a pose whose timestamp is off this computer's receive clock by "
                   "more than this, s; refused for the mocap timeout, the run stops.")
@click.option("--log", "log_path", type=click.Path(dir_okay=False, writable=True),
              help="CSV with one row per tracker decision, and why the run stopped.")
@click.option("--record", "record_path", type=click.Path(dir_okay=False, writable=True),
              help="MCAP of telemetry, commands, decisions and poses (Foxglove, PlotJuggler).")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, writable=True),
              help="PNG of the path, the corridor and the tracked centre.")
@foxglove_live.option
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.pass_obj
def track_cmd(obj, scenario, path_file, port, mocap_url, tracker, end_rule, end_tolerance_m,
              corridor_m, origin,
              link_timeout_s, link_ceiling_s, max_time_s, clock_bound_s, log_path,
              record_path, plot_path, foxglove_addr, as_json, keep_height=False):
    """Track SCENARIO (the paper's line, arc or varheight) or --path FILE with a robot
    on --port, seen by --mocap. The robot is vented whenever the run ends, and the
    reason is printed; exit 0 only when the end was reached.

    \b
    Example (the paper's line experiment):
      sorx track line --port /dev/ttyACM0 \\
          --mocap 'natnet://192.168.1.10?body=1&multicast=239.255.42.99' --log line.csv
    Against the twin:
      sorx sim serve --natnet 127.0.0.1:1510 --speed 5 &
      sorx track line --port socket://127.0.0.1:5760 \\
          --mocap 'natnet://127.0.0.1:1510?body=1&rate=5'
    Against the emulated Pico (its mocap at the emulator's pace):
      sorx sim serve --board pico --natnet 127.0.0.1:1510 &
      sorx track line --port socket://127.0.0.1:5760 \\
          --mocap 'natnet://127.0.0.1:1510?body=1&rate=auto'
    """
    from ..options import check_out_file, path_to_track
    check_link_options(link_timeout_s, link_ceiling_s)
    if (scenario is None) == (path_file is None):
        raise click.UsageError("give a SCENARIO or --path FILE (one of them)")
    if not (math.isfinite(corridor_m) and corridor_m > 0):
        raise click.BadParameter("must be a positive number of metres", param_hint="--corridor")
    for p, opt in ((log_path, "--log"), (record_path, "--record"), (plot_path, "--plot")):
        check_out_file(p, opt)
    live = foxglove_live.parse_addr(foxglove_addr) if foxglove_addr else None
    path = path_to_track(obj, scenario, path_file)
    check_path_end(path, end_rule, end_tolerance_m)
    from ..signals import echo, exit_code, on_signals
    with on_signals() as sig:
        try:
            report, t = _run(obj, port, mocap_url, path, scenario, path_file, tracker,
                             end_rule, end_tolerance_m, corridor_m, origin, log_path,
                             record_path, max_time_s, (link_timeout_s, link_ceiling_s),
                             clock_bound_s, live, keep_height)
        except KeyboardInterrupt as e:        # before the run began: nothing commanded
            echo("interrupted (%s) before the run began: nothing was commanded" % (
                sig.name or "Ctrl-C"), err=True)
            raise SystemExit(exit_code(e))
        _finish(obj, report, t, port, mocap_url, tracker, plot_path, as_json, sig)


def _run(obj, port, mocap_url, path, scenario, path_file, tracker, end_rule, end_tolerance_m,
         corridor_m, origin, log_path, record_path, max_time_s, link_limits,
         clock_bound_s, live, keep_height=False):
    """The run, however it ends (a signal included): the robot vented, the stop row
    written, the log and the recording closed; returns (report, tracker)."""
    from ..link import Link, LinkError
    from ..mocap import MocapError, MocapLost, open_source
    from ..provenance import log_columns
    from ..run_log import RunLog
    from ..track import LOG_FIELDS, RobotRun
    try:
        link = Link(port)
    except LinkError as e:
        raise click.ClickException(str(e))
    log = rec = src = None
    bar = _Bar(int(path.length * 1000))
    try:
        try:
            src = open_source(mocap_url, port=link.port)
        except (MocapError, MocapLost) as e:
            raise click.ClickException("mocap: %s" % e)
        if log_path:
            log = RunLog(log_path, LOG_FIELDS, log_columns(obj.cal, obj.calibration_path))
        if record_path or live:
            from ..recorder import Recorder
            rec = Recorder(record_path, {"port": port, "mocap": mocap_url,
                                         "path": path_file or scenario, "tracker": tracker},
                           cal=obj.cal, live=live)
            if rec.server is not None:
                foxglove_live.announce(live[0], rec.server)
        t = RobotRun(link, src, path, tracker, corridor_m, origin, log, rec, max_time_s,
                    link_limits[0], link_ceiling_s=link_limits[1], progress=bar.update,
                    status=_board_note, name=scenario or path.name,
                    tracker_options=dict(tracker_kw(tracker, end_rule, end_tolerance_m,
                                                    keep_height), cal=obj.cal),
                    clock_bound_s=clock_bound_s)
        if rec is not None:
            rec.path_source = lambda: t.path      # placed where the robot stands
        report = t.run()
    finally:
        bar.close()
        if src is not None:
            src.close()
        link.close()
        if log is not None:
            log.close()
        if rec is not None:
            rec.close()
    return report, t


def _board_note(text):
    """The run's one status line worth printing as it happens: a board slower than
    real time (the rest is in the report)."""
    if text.startswith("board runs at"):
        from ..signals import echo
        echo(text, err=True)


class _Bar:
    """click's progress bar on stderr (on a terminal only: desktop/progress.py), which
    a closed terminal (SIGHUP) cannot stop the run with."""

    def __init__(self, length):
        self.bar = progressbar(length=length, label="tracking (mm of path)",
                               file=sys.stderr)
        try:
            self.bar.__enter__()
        except OSError:
            self.bar = None

    def update(self, ds_m):
        if self.bar is not None:
            try:
                self.bar.update(int(ds_m * 1000))
            except OSError:
                self.bar = None

    def close(self):
        if self.bar is not None:
            try:
                self.bar.__exit__(None, None, None)
            except OSError:
                pass
            self.bar = None


def _finish(obj, report, t, port, mocap_url, tracker, plot_path, as_json, sig):
    from ..options import print_report as _out
    from ..signals import echo
    trace = report.pop("_trace")
    peaks = report.pop("_peaks", None)
    report.update(port=port, mocap=mocap_url)
    echo("stopped: %s (%s); %s" % (report["stop_reason"], report["stop_detail"],
         "robot vented" if report["vented"] else
         "the vent was NOT acknowledged: the board vents itself after its link timeout"),
         err=True)
    if plot_path and t.run_ is not None:
        from .. import plots
        from ..provenance import provenance as _prov
        plots.run(plot_path, t.path, report, trace, peaks,
                  plots.provenance_note(_prov(obj.cal, obj.calibration_path), tracker=tracker,
                                        port=port, mocap=mocap_url))
    c = report["cross_track_m"]
    lines = ["%s with the %s tracker: %s after %.1f s of the run's clock (stop: %s)" % (
                 report["scenario"], tracker, "reached the end" if report["reached_end"]
                 else "did NOT reach the end", report["sim_time_s"], report["stop_reason"]),
             "cross-track |e|: mean %.4f m, std %.4f, max %.4f; %d gait switches" % (
                 c["mean_abs"] or 0, c["std"] or 0, c["max_abs"] or 0,
                 report["gait_switches"]),
             "mocap: %d poses, %d invalid, %d jumps, %d off the clock, %d stale refused; "
             "%d bad packets, %d from other addresses dropped" % (
                 report["mocap_poses"], report["mocap_invalid"], report["mocap_jumps"],
                 report["mocap_clock_faults"], report["mocap_stale"],
                 report["mocap_bad_packets"], report["mocap_foreign_packets"])]
    if report.get("height_peak_error_mm"):
        h = report["height_peak_error_mm"]
        lines.append("peak height error %.2f +/- %.2f mm" % (h["mean"] or 0, h["std"] or 0))
    try:
        _out(report, as_json, lines, obj)
    except OSError:          # the terminal closed (SIGHUP): the log and MCAP have it all
        pass
    if report["stop_reason"] == "interrupted":
        raise SystemExit(sig.exit_code())
    if not report["reached_end"]:
        raise SystemExit(1)
