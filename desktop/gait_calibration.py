"""What a cycle of each gait does at each body height, measured on a robot with
motion capture (`sorx calibrate gait`): at every height, walk, left and right, each
held one clock phase to settle and then `cycles` phases, the body's pose read at the
same point of the phase before and after (the yaw's wobble within a cycle cancels).
One CSV row per (height, gait), appended and flushed, so an interrupted run resumes
where it stopped; the robot is vented at the end and on any stop. rates() turns the
rows into a calibration's gait_rates section (`sorx model fit --gait-rates`)."""
import csv
import math
import os

from .extension_test import Procedure, TestAborted, _Lapse, append_csv

FIELDS = ("height_mm", "gait", "cycles", "forward_mm", "left_mm", "turn_deg",
          "board_time_s")
GAITS = ("walk", "left", "right")


def done_rows(path):
    """{(height, gait): row} already measured in an existing CSV (to resume)."""
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return {}
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if tuple(r.fieldnames or ()) != FIELDS:
            raise ValueError("%s has other columns than a gait calibration's; give a new "
                             "--out or the file of the run to resume" % path)
        return {(float(row["height_mm"]), row["gait"]): row for row in r}


def rates(rows, phase_s):
    """The gait_rates section of measured rows ({(height, gait): row}); every height
    needs all three gaits."""
    heights = sorted({h for h, _ in rows})
    missing = [(h, g) for h in heights for g in GAITS if (h, g) not in rows]
    if not heights or missing:
        raise ValueError("incomplete: no %s" % ", ".join("%s at %g mm" % (g, h)
                                                         for h, g in missing[:4]))

    def v(h, g, k):
        return float(rows[(h, g)][k])
    return {
        "phase_s": phase_s, "height_mm": heights,
        "walk_mm_per_cycle": [round(v(h, "walk", "forward_mm"), 2) for h in heights],
        "left_deg_per_cycle": [round(v(h, "left", "turn_deg"), 2) for h in heights],
        "right_deg_per_cycle": [round(-v(h, "right", "turn_deg"), 2) for h in heights],
        "turn_mm_per_cycle": [round((v(h, "left", "forward_mm") + v(h, "right", "forward_mm"))
                                    / 2, 2) for h in heights],
        "inward_mm_per_cycle": [round((v(h, "left", "left_mm") - v(h, "right", "left_mm"))
                                      / 2, 2) for h in heights],
    }


def load_rows(path):
    rows = done_rows(path)
    if not rows:
        raise ValueError("%s holds no gait measurements" % path)
    return rows


class GaitProcedure(Procedure):
    """Drive the gaits over the link and read the body's pose off `source` (a mocap
    source: get(block_s) -> a Pose or None)."""

    def __init__(self, link, cal, source, out_path, heights_mm, cycles=3, progress=None,
                 say=None):
        self.link, self.cal, self.source = link, cal, source
        self.out_path = out_path
        self.steps = [(h, g) for h in heights_mm for g in GAITS]
        self.cycles = cycles
        self.progress = progress or (lambda n: None)
        self.say = say or (lambda text: None)
        self.speed = getattr(link.port, "speed", 1.0)
        self.tick_hz = 100
        self.rows = 0
        self.lapses = 0
        self._commanded = False

    def _pose(self):
        """The latest valid pose (those before it are dropped)."""
        last = None
        while True:
            p = self.source.get(0.0)
            if p is None:
                break
            if p.valid:
                last = p
        if last is None:
            p = self.source.get(0.5)
            last = p if p is not None and p.valid else None
        if last is None:
            raise TestAborted("no valid mocap pose to measure with")
        return last

    def run(self):
        """Measure every (height, gait) not in the CSV yet; returns the rows written.
        The robot is vented however it ends."""
        have = done_rows(self.out_path)
        todo = [s for s in self.steps if s not in have]
        if have:
            self.say("resuming: %d of %d gait runs already measured" % (
                len(self.steps) - len(todo), len(self.steps)))
        f, w = append_csv(self.out_path, FIELDS)
        try:
            self.tick_hz = self.link.hello(2.0)["tick_hz"] or 100
            for step in todo:
                for attempt in range(4):
                    try:
                        self._measure(step, w, f)
                        break
                    except _Lapse:
                        self.lapses += 1
                        self.say("the board lost the link and vented: %s at %g mm again"
                                 % (step[1], step[0]))
                else:
                    raise TestAborted("the board kept losing the link (4 times in one "
                                      "step): is the host too slow for its link timeout?")
                self.progress(1)
        finally:
            f.close()
            try:
                self._commanded = False
                self.link.set_gait("vent")
                self._wait(1.0)
            except Exception:
                pass          # the board vents itself after its link timeout
        return self.rows

    def _measure(self, step, w, f):
        height, gait = step
        self.link.set_gait(gait, height)       # a refusal raises LinkError
        self._commanded = True
        phase_s = self.cal.phase_s
        self._wait(phase_s)                           # one cycle to settle
        p0 = self._pose()
        self._wait(self.cycles * phase_s)
        p1 = self._pose()
        mid = (p0.yaw_rad + p1.yaw_rad) / 2
        dx, dy = p1.x_m - p0.x_m, p1.y_m - p0.y_m
        dyaw = math.atan2(math.sin(p1.yaw_rad - p0.yaw_rad), math.cos(p1.yaw_rad - p0.yaw_rad))
        t = self.link.telemetry
        n = self.cycles
        w.writerow({"height_mm": height, "gait": gait, "cycles": n,
                    "forward_mm": round((dx * math.cos(mid) + dy * math.sin(mid)) * 1000 / n,
                                        3),
                    "left_mm": round((dy * math.cos(mid) - dx * math.sin(mid)) * 1000 / n, 3),
                    "turn_deg": round(math.degrees(dyaw) / n, 4),
                    "board_time_s": "" if t is None else t["ticks"] / float(self.tick_hz)})
        f.flush()
        self.rows += 1
