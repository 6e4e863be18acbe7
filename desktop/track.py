"""The paper's closed loop on any board: mocap poses in (about 100 Hz), a tracker
decision at 10 Hz of the run's clock, gait commands over the link, heartbeats in
between. The run's clock is this computer's monotonic receive clock, read as the
server's time (the poses' offset anchored at the first pose, `rate` times as fast
for a twin at speed X; with rate=auto, as the poses' own pace predicts it:
sorx.desktop.paced_mocap), so decisions, mocap loss and max_time go on whatever the
poses say; heartbeats go on the board's clock (its telemetry ticks). The
bookkeeping and the report are sorx.tracking's, the same as on the twin's
`sorx sim run`.

Every way a run ends stops the robot (a vent) and says why: the end of the path,
mocap loss (no believed pose for the source's timeout: invalid, jumping in position
or heading, stale),
a mocap clock fault (poses whose timestamps are off the receive clock), a mocap
fault (poses moving faster, or going forward less, than the commanded gaits make the
robot go; the end of the path is believed only on a run whose poses went as far as
its walks), link loss (the board
silent for `link_timeout_s` of its own clock -- its telemetry ticks, so an emulated
Pico at 0.25x real time gets four times as long on the wall -- and at most
`link_ceiling_s` of the wall, its tick counter standing still, a closed socket, or
the board saying it lost us), a board
fault (a channel's fault, a loop fault, a STOP), a signal (SIGINT, SIGTERM,
SIGHUP), any error.
"""
import math
import time

from sorx import paths, trackers, tracking
from sorx.core import STATE_NAMES
from sorx.firmware import LOOP_FAULT_NAMES
from sorx.pressure_control import MODE_NAMES
from sorx.safety import FAULT_NAMES

from .link import LinkError
from .mocap import MocapLost
from .pose_guard import PoseGuard

LOG_FIELDS = (["t_s", "x_m", "y_m", "z_m", "yaw_rad", "progress_m", "proj_x_m", "proj_y_m",
               "cross_track_m", "path_heading_rad", "desired_z_m", "decision", "reason",
               "board_ticks", "board_state", "board_gait", "height_mm"] +
              ["ch%d_%s" % (c, k) for c in range(1, 9) for k in ("mode", "kpa")])

class Stop(Exception):
    def __init__(self, reason, detail):
        Exception.__init__(self, detail)
        self.reason, self.detail = reason, detail


def board_trouble(t, commanded=True):
    """Why a telemetry frame says the run must stop (reason, text), or None. The
    board's link-lost flag counts only once this host has commanded it (a board that
    waited for a host reports its link lost until the first command)."""
    if t["link_lost"] and commanded:
        return "link_lost", "the board reports the host link lost (its timeout ran out)"
    if t["loop_fault"]:
        name = LOOP_FAULT_NAMES[t["loop_fault"]] if t["loop_fault"] < len(LOOP_FAULT_NAMES) \
            else str(t["loop_fault"])
        return "board_fault", "the board's loop faulted in %s (%d errors)" % (
            name, t["loop_errors"])
    if t["fault"]:
        chans = ", ".join("ch%d %s" % (i + 1, FAULT_NAMES[f] if f < len(FAULT_NAMES) else f)
                          for i, f in enumerate(t["faults"]) if f)
        return "board_fault", "a channel fault on the board: %s" % (chans or "unnamed")
    if t["stopping"]:
        return "board_fault", "the board is stopping (a STOP from another host?)"
    return None


class RobotRun:
    """One closed-loop run. run() returns the report; the robot is vented however
    it ends. Decisions, heartbeats, mocap loss and max_time run on the source's
    receive clock (monotonic; the twin's own time for --mocap sim), so no pose can
    stop them; which poses are believed is sorx.desktop.pose_guard's."""

    def __init__(self, link, source, path, tracker=trackers.DEFAULT, corridor_m=trackers.CORRIDOR_M,
                 origin="start", log=None, recorder=None, max_time_s=None,
                 link_timeout_s=1.0, progress=None, name=None,
                 heartbeat_s=0.05, status=None, tracker_options=None, clock_bound_s=0.2,
                 guard_options=None, link_ceiling_s=10.0):
        link.clock.set_limits(link_timeout_s, link_ceiling_s)
        self.guard_options = dict(guard_options or {})
        if getattr(source, "paced", False):              # rate=auto
            from .paced_mocap import PacedSource
            source = PacedSource(source, clock_bound_s, link_ceiling_s)
        self.link, self.source = link, source
        self.path0 = path
        self.tracker_name, self.corridor_m, self.origin = tracker, corridor_m, origin
        self.tracker_options = dict(tracker_options or {})
        self.log, self.recorder = log, recorder
        self.max_time_s = max_time_s if max_time_s is not None \
            else tracking.default_max_time_s(path)
        self.link_timeout_s = link_timeout_s
        self.board_rate = None      # the board's rate, once it ran measurably slow
        self.clock_bound_s = clock_bound_s
        self.progress = progress
        self.name = name or path.name
        self.heartbeat_s = heartbeat_s
        self.status = status or (lambda text: None)
        self.poses = 0
        self.run_ = None
        self.path = path
        self.start_heading_deg = None
        self.guard = None

    # ---- the link -------------------------------------------------------------------
    def _poll(self):
        try:
            frames = self.link.poll()
        except Exception as e:     # pyserial's SerialException (an IOError), or OSError
            raise Stop("link_lost", "the link failed: %s" % e)
        for f in frames:
            if f["type"] == "telemetry":
                if self.recorder is not None:
                    self.recorder.telemetry({k: v for k, v in f.items() if k != "_raw"})
                trouble = board_trouble(f, self._commanded)
                if trouble is not None:
                    raise Stop(*trouble)
        clock = self.link.clock
        why = clock.silence()
        if why is not None:
            raise Stop("link_lost", why)
        if self.board_rate is None:
            note = clock.note()
            if note is not None:
                self.board_rate = round(clock.rate(), 3)
                self.status(note)
                if self.recorder is not None:
                    self.recorder.event(note)

    def _board_clock(self):
        """The board's time, s: a sim:// twin's own; else the link's, from the board's
        telemetry ticks."""
        return self.link.board_time_s()

    def _heartbeat(self):
        """Every heartbeat_s of the board's time, and at least every heartbeat_s of
        the wall's (divided by the board's rate above real time): the board's time is
        the host's estimate from the frames it has read, which lags a board that
        runs ahead in a burst (a served twin catching up after a stall)."""
        rx = self._board_clock()
        clock = self.link.clock
        wall = clock.wall()
        if rx - self._last_hb_rx < self.heartbeat_s and wall - self._last_hb_wall < \
                self.heartbeat_s / max(1.0, clock.rate() or 1.0):
            return
        try:
            self.link.heartbeat()
        except Exception as e:
            raise Stop("link_lost", "the link failed: %s" % e)
        self._last_hb_rx, self._last_hb_wall = rx, wall

    def _command(self, cmd):
        gait, height = cmd
        name = trackers.GAIT_OF[gait]
        from sorx import gaits
        try:
            self.link.set_gait(gaits.GAIT_NAMES[name], height,
                               stroke_pct=trackers.stroke_of(gait))
        except LinkError as e:
            if "refused" in str(e):
                raise Stop("board_fault", "the board refused %s at %s mm: %s" % (
                    gait, height, str(e).split(": ")[-1]))
            raise Stop("link_lost", str(e))
        except OSError as e:
            raise Stop("link_lost", "the link failed: %s" % e)
        self._last_hb_rx, self._last_hb_wall = self._board_clock(), self.link.clock.wall()
        self._commanded = True
        self.guard.commanded(self.source.clock(), gait, height)
        if self.recorder is not None:
            self.recorder.command(kind="set_gait", gait=gait, height_mm=height, result="ack")

    # ---- poses ----------------------------------------------------------------------
    def _next_pose(self, block_s=0.005):
        """The next believed pose, or None; raises Stop when poses have not been
        believed for the source's timeout (of the receive clock)."""
        p = self.source.get(block_s)
        if p is not None:
            self.poses += 1
            if self.recorder is not None:
                self.recorder.mocap(p)
            why = self.guard.check(p)
            if why is None:
                self._last_accept_rx = p.rx_s
                self._refusal = None
                return p
            self._refusal = why
        self._check_loss()
        return None

    def _check_loss(self):
        gap = self.source.clock() - self._last_accept_rx
        if gap <= self.source.timeout_s:
            return
        c = self.guard.counts
        if self._refusal == PoseGuard.CLOCK:
            g = self.guard
            hint = ""
            if g.refused_rate is not None and abs(g.refused_rate / g.rate - 1.0) > 0.5 \
                    and abs(g.first_error_s) < 2 * g.clock_bound_s * g.rate:
                hint = ("; its clock runs %.2fx this computer's (a twin served at --speed X "
                        "needs &rate=X on the natnet:// URL)" % g.refused_rate)
            raise Stop("mocap_clock", "the mocap's timestamps are %+.2f s off this "
                       "computer's receive clock (bound %.2f s) for %.2f s: a Motive "
                       "restart, a clock step or a spoofed stream%s (%d clock faults)" % (
                           g.last_error_s, g.clock_bound_s * g.rate, gap, hint, c["clock"]))
        absent = getattr(self.source, "absent", lambda: None)()
        turned = ""
        if self._refusal == PoseGuard.YAW:
            turned = ("; the heading stepped %+.0f deg, more than the gait turns (at most "
                      "%.1f deg/s): a flipped or mislabelled marker set?" % (
                          self.guard.yaw_step_deg, math.degrees(self.guard.turn_rad_s)))
        raise Stop("mocap_lost", "no usable pose for %.2f s (%d jumped, %d turned, %d invalid, "
                   "%d off the clock, %d stale)%s%s" % (
                       gap, c["jump"], c["yaw"], c["invalid"], c["clock"], c["stale"], turned,
                       "; " + absent if absent else ""))

    # ---- the run --------------------------------------------------------------------
    def run(self):
        t_wall0 = time.perf_counter()
        self._last_hb_rx = self._last_hb_wall = float("-inf")
        self._commanded = False
        self._refusal = None
        self.rate = getattr(self.source, "rate", 1.0)
        model = getattr(trackers.make(self.tracker_name, self.path0, corridor_m=self.corridor_m,
                                      **self.tracker_options), "model", None)
        self.guard = PoseGuard(self.rate, self.clock_bound_s, model, **self.guard_options)
        self._last_accept_rx = self.source.clock()
        stop_reason, detail = "error", ""
        try:
            try:
                self._run()
                stop_reason, detail = "end_reached", "reached the end of the path"
            except Stop as s:
                stop_reason, detail = s.reason, s.detail
            except MocapLost as e:
                stop_reason, detail = "mocap_lost", str(e)
            except KeyboardInterrupt as e:
                name = getattr(e, "signal_name", None)
                stop_reason, detail = "interrupted", ("interrupted (%s)" % name if name
                                                      else "interrupted (Ctrl-C)")
            except Exception as e:       # whatever it was, the robot is vented first
                stop_reason, detail = "error", "%s: %s" % (type(e).__name__, e)
        finally:
            vented = self._vent()
            self._event(stop_reason, detail, vented)
        return self._report(stop_reason, detail, vented, time.perf_counter() - t_wall0)

    def _event(self, reason, detail, vented):
        text = "%s: %s; %s" % (reason, detail, "robot vented" if vented else
                               "vent not acknowledged: the board vents itself after "
                               "its link timeout")
        self.status(text)
        if self.recorder is not None:
            self.recorder.event(text)
        if self.log is not None:
            row = {k: "" for k in LOG_FIELDS}
            row.update(t_s=round(self.run_.t_s, 3) if self.run_ else "", decision="stop",
                       reason=text)
            self.log(row)

    def _vent(self):
        for _ in range(2):
            try:
                self.link.set_gait("vent")
                if self.recorder is not None:
                    self.recorder.command(kind="set_gait", gait="vent", result="ack")
                return True
            except KeyboardInterrupt:     # a signal cut this vent short: send it again
                continue
            except BaseException:
                return False
        return False

    def _first_pose(self):
        """The robot's starting pose, heartbeating while waiting for it."""
        while True:
            self._poll()
            self._heartbeat()
            p = self._next_pose()
            if p is not None:
                return p

    def _run(self):
        self.link.hello(2.0)
        self._poll()
        self._last_accept_rx = self.source.clock()
        p = self._first_pose()
        self.status("first pose: %r" % (p,))
        if self.origin == "start":
            self.path = paths.placed(self.path0, p.x_m, p.y_m, p.yaw_rad)
            self.start_heading_deg = 0.0
        else:
            h = self.path.at(0.0)[2]
            d = (p.yaw_rad - h + math.pi) % (2 * math.pi) - math.pi
            self.start_heading_deg = round(math.degrees(d), 2)
        trk = trackers.make(self.tracker_name, self.path, corridor_m=self.corridor_m,
                            **self.tracker_options)
        run = self.run_ = tracking.Run(self.path, trk)
        last_progress = 0.0
        run.on_pose(p.t_s, p.x_m, p.y_m, p.z_m, p.yaw_rad)
        guard = self.guard
        while True:
            self._poll()
            self._heartbeat()
            block_s = 0.005
            for _ in range(100):      # every pose waiting (a twin steps in bursts)
                p = self._next_pose(block_s)
                if p is None:
                    break
                block_s = 0
                self._heartbeat()
                fault = guard.model_fault(p)
                if fault is not None:
                    raise Stop("mocap_fault", fault)
                run.on_pose(p.t_s, p.x_m, p.y_m, p.z_m, p.yaw_rad)
                self._last_pose = p
            now = guard.server_time(self.source.clock())
            if now - run.t0_s > self.max_time_s:
                raise Stop("max_time", "not at the end after %.0f s of the run's clock"
                           % (now - run.t0_s))
            if not run.due(now):
                continue
            d, cmd = run.decide(now)
            if cmd is not None:
                self._command(cmd)
                run.sent(cmd)
            self._record(d)
            if self.progress is not None and d.projection is not None:
                self.progress(d.projection.progress - last_progress)
                last_progress = d.projection.progress
            if d.reason == "end_reached":
                # the end is believed only on poses whose whole run went as far as
                # the commanded walks make the robot go (pose_guard's progress bound)
                fault = guard.end_fault()
                if fault is not None:
                    raise Stop("mocap_fault", "at the end of the path: " + fault)
                return
            if d.reason == "missed_end":
                raise Stop("missed_end", "passed the end line %.2f m from the end (more than "
                           "%.2f m)" % (d.projection.to_end, self.run_.trk.end_tolerance_m))
            if d.reason == "stalled":
                raise Stop("stalled", "no progress for %.0f s (at %.2f m of %.2f m)" % (
                    self.run_.trk.stall_s, d.projection.progress, self.path.length))

    def _record(self, d):
        pr = d.projection
        t, x, y, yaw = d.pose if d.pose else (d.t_s, float("nan"), float("nan"),
                                                float("nan"))
        last = getattr(self, "_last_pose", None)
        if self.recorder is not None:
            self.recorder.decision(t_s=d.t_s, gait=d.gait, reason=d.reason,
                                   height_mm=d.height_mm, x_m=x, y_m=y, yaw_rad=yaw,
                                   cross_track_m=pr.cross_track if pr else None,
                                   progress_m=pr.progress if pr else None)
        if self.log is None:
            return
        tel = self.link.telemetry or {}
        row = {"t_s": round(d.t_s, 3), "x_m": x, "y_m": y,
               "z_m": last.z_m if last is not None else "", "yaw_rad": yaw,
               "progress_m": pr.progress if pr else "", "proj_x_m": pr.x if pr else "",
               "proj_y_m": pr.y if pr else "", "cross_track_m": pr.cross_track if pr else "",
               "path_heading_rad": pr.heading if pr else "",
               "desired_z_m": pr.z if pr else "", "decision": d.gait, "reason": d.reason,
               "board_ticks": tel.get("ticks", ""),
               "board_state": STATE_NAMES[tel["state"]] if tel.get("state", 99) <
               len(STATE_NAMES) else tel.get("state", ""),
               "board_gait": _gait_name(tel.get("gait")),
               "height_mm": "" if d.height_mm is None else round(d.height_mm, 2)}
        for i in range(8):
            modes = tel.get("modes")
            row["ch%d_mode" % (i + 1)] = MODE_NAMES[modes[i]] if modes else ""
            row["ch%d_kpa" % (i + 1)] = tel["pressure_pa"][i] / 1000.0 if tel else ""
        self.log(row)

    def _report(self, reason, detail, vented, wall_s):
        run = self.run_
        if run is None:          # stopped before the first pose: an empty run
            trk = trackers.make(self.tracker_name, self.path0, corridor_m=self.corridor_m,
                                **self.tracker_options)
            run = tracking.Run(self.path0, trk)
        report = run.report(self.name, wall_s, None, self.start_heading_deg,
                            self.corridor_m, stop_reason=reason)
        c = self.guard.counts if self.guard is not None else {}
        report.update(stop_detail=detail, vented=vented, origin=self.origin,
                      mocap_poses=self.poses, mocap_invalid=c.get("invalid", 0),
                      mocap_jumps=c.get("jump", 0), mocap_yaw_jumps=c.get("yaw", 0),
                      mocap_clock_faults=c.get("clock", 0),
                      mocap_stale=c.get("stale", 0),
                      mocap_bad_packets=getattr(self.source, "bad", 0),
                      mocap_foreign_packets=getattr(self.source, "foreign", 0),
                      board_rate=self.board_rate)
        return report


def _gait_name(g):
    from sorx import gaits
    if g is None:
        return ""
    return gaits.GAIT_NAMES[g] if g < len(gaits.GAIT_NAMES) else g
