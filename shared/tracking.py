"""One tracking run's bookkeeping, the same on the twin (`sorx sim run`) and on a
robot (`sorx track`): poses in, a decision every tracker period of the poses' own
clock, the gait command to send when the decision changes it, and the run's report
(cross-track statistics, switches, height peaks) in one schema.

``distance_m`` is the distance from the centre to the nearest point of the whole
path; ``window_distance_m`` the distance to the point the tracker projects on,
searched near its progress (higher where a path comes back near itself)."""
import math

from . import trackers
from .paths import nearest

# the gaits a run moves by: a change from one of them to another is a gait switch
MOVING = ("walk", "left", "right", "trim_left", "trim_right")


class Run:
    """Feed on_pose() every pose; call due(t_s) to learn whether a decision is due,
    then decide(t_s) -> (Decision, command); command is None or (gait name, height
    mm or None) for the board or the core, and must be acknowledged by the caller
    with sent(command) once it was accepted."""

    def __init__(self, path, tracker):
        self.path = path
        self.trk = tracker
        # (t, cross_track, s, desired z, distance to the nearest point of the whole
        # path) per decision with a projection that is not a stop; and the distance to
        # the point the tracker projects on (searched near its progress), per decision alike
        self.e = []
        self.window_d = []
        self.switches = 0
        self.z = []            # (t, z) of every pose
        self.xy = []           # (t, x, y, gait) per decision with a pose
        self.gait = None       # what was last sent
        self.height = None
        self.reason = "max_time"
        self.t0_s = None
        self.t_s = 0.0
        self._next_s = None
        self.last_projection = None
        self.joined_s = None   # when the tracker's own rule took over (after joining)
        self.rates = []        # (t, walk, left, right factor) whenever a learned one moved

    def on_pose(self, t_s, x_m, y_m, z_m, yaw_rad):
        self.trk.on_pose(t_s, x_m, y_m, yaw_rad)
        self.z.append((t_s, z_m))
        if self.t0_s is None:
            self.t0_s = t_s

    def due(self, t_s):
        """True once per decision period of the poses' clock."""
        if self._next_s is None:
            self._next_s = t_s
        if t_s + 1e-9 >= self._next_s:
            self._next_s += self.trk.decision_period_s
            if self._next_s < t_s:          # a gap in the poses: no burst of decisions
                self._next_s = t_s + self.trk.decision_period_s
            return True
        return False

    def decide(self, t_s):
        d = self.trk.decide(t_s)
        self.t_s = t_s
        pr = d.projection
        if pr is not None:
            self.last_projection = pr
            if d.gait != trackers.STOP:
                # the tracker's path is within simplify_m of this one (paths.simplified)
                true_m = nearest(self.path, d.pose[1], d.pose[2],
                                 pr.distance + getattr(self.trk, "simplify_m", 0.0))[0]
                self.e.append((d.t_s, pr.cross_track, pr.s, pr.z, true_m))
                self.window_d.append(pr.distance)
        if d.gait != self.gait and self.gait in MOVING and d.gait in MOVING:
            self.switches += 1
        if d.pose is not None:
            self.xy.append((d.t_s, d.pose[1], d.pose[2], d.gait))
        height = None if d.height_mm is None else round(d.height_mm, 1)
        cmd = None
        if d.gait != self.gait or (height != self.height and d.gait != trackers.STOP):
            cmd = (d.gait, height)
        if self.joined_s is None and d.projection is not None and \
                d.gait != trackers.STOP and d.reason != trackers.JOINING:
            self.joined_s = d.t_s
        learner = getattr(self.trk, "learner", None)
        if learner is not None:
            f = learner.factors
            now = (f["walk"], f["left"], f["right"])
            if not self.rates or self.rates[-1][1:] != now:
                self.rates.append((d.t_s,) + now)
        if d.reason in trackers.TERMINAL:
            self.reason = d.reason
        return d, cmd

    def sent(self, cmd):
        self.gait, self.height = cmd

    def elapsed_s(self):
        return 0.0 if self.t0_s is None else self.t_s - self.t0_s

    def report(self, name, wall_s, seed=None, start_heading_deg=None, corridor_m=None,
               phase_s=None, stop_reason=None):
        """The run's figures, in `sorx sim run --json`'s schema; `_trace` and `_peaks`
        are for plots and are not part of the printed report."""
        reason = stop_reason or self.reason
        if phase_s is None:
            phase_s = self.trk.phase_s
        e = [abs(v[1]) for v in self.e]
        n = len(e)
        progress = self.trk.projector.progress
        cross = summary(e, "_abs")
        dist = summary([v[4] for v in self.e], "")
        window = summary(self.window_d, "")
        last = self.last_projection
        corridor = self.trk.corridor_m if corridor_m is None else corridor_m
        report = {
            "scenario": name, "tracker": self.trk.name, "seed": seed,
            "start_heading_deg": start_heading_deg, "corridor_m": corridor,
            "reached_end": reason == "end_reached",
            "sim_time_s": round(self.elapsed_s(), 3), "wall_time_s": round(wall_s, 3),
            "path_length_m": round(self.path.length, 4), "progress_m": round(progress, 4),
            "cross_track_m": {k: (None if v is None else round(v, 5))
                              for k, v in cross.items()},
            "in_corridor_fraction": round(sum(1 for v in e if v <= corridor) / n, 4)
            if n else None,
            "distance_m": {k: (None if v is None else round(v, 5)) for k, v in dist.items()},
            "window_distance_m": {k: (None if v is None else round(v, 5))
                                  for k, v in window.items()},
            "final_cross_track_m": round(self.e[-1][1], 5) if self.e else None,
            "final_distance_m": round(last.to_end, 4) if last is not None else None,
            "gait_switches": self.switches,
            "switches_per_m": round(self.switches / max(progress, 1e-9), 3),
            "stop_reason": reason,
            "joined_path_s": None if self.joined_s is None or self.t0_s is None
            else round(self.joined_s - self.t0_s, 3),
        }
        if has_height_steps(self.path):
            peaks = height_peaks(self.z, self.e, phase_s)
            st = stats([(z - d) * 1000.0 for _, z, d in peaks])
            report["height_peak_error_mm"] = {k: (None if v is None else round(v, 3))
                                              for k, v in st.items()}
            report["_peaks"] = peaks
        learner = getattr(self.trk, "learner", None)
        report["rate_estimates"] = None if learner is None else learner.report()
        # where the tracker lowered the body to turn (sorx.turn_heights): the path's
        # stretch, m of progress, and the height there
        report["lowered_to_turn"] = [
            {"from_m": round(lo, 3), "to_m": round(hi, 3), "height_mm": round(h, 1)}
            for lo, hi, h in getattr(self.trk, "turn_windows", None) or ()]
        report["_trace"] = {"e": self.e, "xy": self.xy, "z": self.z[::10],
                            "rates": self.rates}
        return report


def has_height_steps(path):
    zs = set()
    for seg in path.segments:
        zs.add(round(seg.z0, 6))
        zs.add(round(seg.z1, 6))
    return len(zs) > 1


def summary(xs, suffix):
    """mean, std, rms, max, p95 of non-negative samples (keys with `suffix`)."""
    keys = ("mean", "std", "rms", "max", "p95")
    n = len(xs)
    if not n:
        return {k + suffix if k != "std" and k != "rms" else k: None for k in keys}
    st = stats(xs)
    srt = sorted(xs)
    out = {"mean": st["mean"], "std": st["std"], "rms": math.sqrt(sum(v * v for v in xs) / n),
           "max": srt[-1], "p95": srt[min(n - 1, int(math.ceil(0.95 * n)) - 1)]}
    return {(k + suffix if k in ("mean", "max", "p95") else k): v for k, v in out.items()}


def stats(xs):
    n = len(xs)
    if not n:
        return {"mean": None, "std": None}
    m = sum(xs) / n
    return {"mean": m, "std": math.sqrt(sum((x - m) ** 2 for x in xs) / n)}


def height_peaks(z_samples, e_samples, phase_s, t_start_s=None):
    """Local maxima of the measured height, one per half phase, against the desired
    height where the robot was then: (t, measured_m, desired_m) each."""
    if not z_samples or not e_samples:
        return []
    half = phase_s / 2
    t0 = z_samples[0][0] if t_start_s is None else t_start_s
    windows = {}
    for t, z in z_samples:
        k = int((t - t0) // half)
        if k >= 1 and (k not in windows or z > windows[k][1]):
            windows[k] = (t, z)
    out = []
    j = 0
    for k in sorted(windows)[:-1]:             # the last window may be cut short
        t, z = windows[k]
        while j + 1 < len(e_samples) and e_samples[j + 1][0] <= t:
            j += 1
        out.append((t, z, e_samples[j][3]))
    return out


def default_max_time_s(path, start_off_m=0.0):
    """How long a run may take before it is called stalled for good: slow turning the
    whole way, and then some; a start `start_off_m` off the path adds a turn about and
    the walk to it."""
    t = 60.0 + 3.0 * path.length / 0.0095
    if start_off_m:
        t += 400.0 + 3.0 * start_off_m / 0.0095
    return t
