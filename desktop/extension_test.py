"""The paper's extension test (Sec. III), on any board: one tripod's extension
chambers stepped in 4 kPa steps under Algorithm 1 for the four cases of Table I, and a
bending chamber likewise, from the channel's commandable minimum (vacuum) to its
maximum, both ends included; after each step settles, four measurements of the leg
length (mm) or bending angle (rad), each with the pressure the board measured then.
At the two ends the chamber is driven until Algorithm 1 closes its path there (from
beyond its band, so that the path opens) and measured as soon as the leg has followed:
the CSV holds the pressures the chamber really reaches, the fit's range is theirs, and
the heights the robot reaches are the ones its commands reach. One CSV row per
measurement, appended and flushed, so an interrupted test resumes where it stopped;
the robot is vented at the end and on any stop.

Measurements come from a `ruler`: the twin's (its true legs, with a ruler's noise),
a person at a prompt, or a motion-capture rigid body (the height of a leg's
attachment above the floor, less the leg's base height).
"""
import contextlib
import csv
import math
import os
import time

from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.robot import BENDING, EXTENSION, channel_for, leg_attachment_mm, tripod_sides

CASES = ("one_wo", "one_w", "two_wo", "two_w")       # Table I; then "theta"
FIELDS = ("case", "legs", "channel", "desired_kpa", "measured_kpa", "sample", "length_mm",
          "angle_rad", "board_time_s", "ruler")
OTHER_SIDE_KPA = 30.0        # "w/": the other side pressurized at 30 kPa (the paper)


class TestAborted(RuntimeError):
    pass


class _Lapse(Exception):
    """The board reported its host link lost (it vented): the step is commanded again."""


def plan(cal, tripod="A", step_kpa=4.0, samples=4):
    """[(case, legs, channel, desired kPa, [(other channel, kPa)])]: each step's
    commands. Pressures run from the channel's commandable minimum every `step_kpa` to
    its maximum, both ends included (the paper went from -20 to 36 kPa; the shipped
    limits stop at 33). For the bending angle the other tripod's extension chambers
    hold 30 kPa, so that the tested leg is lifted (a loaded foot keeps its bend: the
    angle would not follow the pressure)."""
    double, single = tripod_sides(tripod)
    other_tripod = "B" if tripod == "A" else "A"
    o_double, o_single = tripod_sides(other_tripod)
    lift = [(channel_for(o_double[0], EXTENSION), OTHER_SIDE_KPA),
            (channel_for(o_single, EXTENSION), OTHER_SIDE_KPA)]
    ch_single = channel_for(single, EXTENSION)
    ch_double = channel_for(double[0], EXTENSION)
    out = []

    def levels(ch):
        c = cal.channel(ch)
        # both ends, and the grid between them less a level within half a step of the
        # maximum
        lv = [c.min_kpa]
        k = 1
        while c.min_kpa + k * step_kpa < c.max_kpa - step_kpa / 2:
            lv.append(round(c.min_kpa + k * step_kpa, 6))
            k += 1
        return lv + [c.max_kpa]
    for case in CASES:
        one = case.startswith("one")
        ch, other = (ch_single, ch_double) if one else (ch_double, ch_single)
        legs = (single,) if one else tuple(double)
        for p in levels(ch):
            out.append((case, legs, ch, p, [(other, OTHER_SIDE_KPA if case.endswith("_w")
                                              else 0.0)]))
    ch_b = channel_for(single, BENDING)
    for p in levels(ch_b):
        out.append(("theta", (single,), ch_b, p, lift))
    return out


def append_csv(path, fields):
    """(file, DictWriter) appending to a resumable CSV, its header written (and flushed)
    when the file is new or empty."""
    new = not os.path.exists(path) or os.path.getsize(path) == 0
    f = open(path, "a", newline="")
    w = csv.DictWriter(f, fields)
    if new:
        w.writeheader()
        f.flush()
    return f, w


def reached_kpa(path):
    """{channel: (lowest, highest)}: the pressures measured with a sample, per channel,
    in an extension test's CSV: what each chamber really reached."""
    out = {}
    if not os.path.exists(path):
        return out
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            try:
                ch, p = int(row["channel"]), float(row["measured_kpa"])
            except (KeyError, TypeError, ValueError):
                continue
            lo, hi = out.get(ch, (p, p))
            out[ch] = (min(lo, p), max(hi, p))
    return out


def done_rows(path):
    """The (case, desired, sample) already measured in an existing CSV (to resume)."""
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return set()
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if tuple(r.fieldnames or ()) != FIELDS:
            raise ValueError("%s has other columns than an extension test's; give a new "
                             "--out or the file of the test to resume" % path)
        return {(row["case"], float(row["desired_kpa"]), int(row["sample"])) for row in r}


class Procedure:
    def __init__(self, link, cal, ruler, out_path, tripod="A", settle_s=3.0, samples=4,
                 sample_every_s=0.5, progress=None, say=None, follow_s=0.7,
                 reach_timeout_s=10.0):
        self.link, self.cal, self.ruler = link, cal, ruler
        self.out_path = out_path
        self.steps = plan(cal, tripod)
        self.settle_s, self.samples, self.sample_every_s = settle_s, samples, sample_every_s
        # at the ends: how long the leg takes to follow its chamber once the path has
        # closed (the twin's lag is 0.25 s; the chamber leaks meanwhile), and how long
        # the chamber may take to get there
        self.follow_s, self.reach_timeout_s = follow_s, reach_timeout_s
        self.progress = progress or (lambda n: None)
        self.say = say or (lambda text: None)
        self.speed = getattr(link.port, "speed", 1.0)
        self.tick_hz = 100
        self.rows = 0
        self.lapses = 0
        self._commanded = False

    # ---- the board ------------------------------------------------------------------
    def keepalive(self):
        """A context in which another thread heartbeats the board (while a person
        reads a ruler at the prompt, the main thread does not touch the link). A
        lockstep twin runs only when polled, so a person's time is none of its own:
        no thread (which would run it as fast as it can, as long as the prompt
        happens to take)."""
        if getattr(self.link.port, "lockstep", False):
            return contextlib.nullcontext()
        import threading
        proc = self

        @contextlib.contextmanager
        def ctx():
            stop = threading.Event()

            def beat():
                while not stop.is_set():
                    try:
                        proc.link.heartbeat()
                        proc.link.poll()
                    except Exception:
                        return
                    stop.wait(0.1 / proc.speed)
            th = threading.Thread(target=beat, daemon=True)
            th.start()
            try:
                yield
            finally:
                stop.set()
                th.join()
        return ctx()

    def _wait(self, board_s):
        """Keep the link alive for board_s of the board's own time, counted in its
        telemetry's ticks (a sim:// twin at speed X, or a loaded computer, does not
        shorten a settle); raises on a board fault, a lost link or no telemetry."""
        tick_hz = self.tick_hz
        start = None
        hb = 0.1 / self.speed                 # 0 for a lockstep twin: no waiting
        deadline = time.monotonic() + board_s / self.speed * 20 + 5.0
        while True:
            self.link.heartbeat()
            self.link.poll()
            t = self.link.telemetry
            if t is not None:
                if t["fault"] or t["loop_fault"]:
                    raise TestAborted("the board reports a fault (faults %s, loop fault %d): "
                                      "stopped" % (t["faults"], t["loop_fault"]))
                if t["link_lost"] and self._commanded:
                    self._commanded = False
                    raise _Lapse()
                if start is None:
                    start = t["ticks"]
                elif ((t["ticks"] - start) % (1 << 30)) >= board_s * tick_hz:
                    return
            if time.monotonic() > deadline:
                raise TestAborted("the board's clock did not advance %.1f s (no telemetry?)"
                                  % board_s)
            time.sleep(hb / 2)

    def _vent(self):
        """Vent, and wait until the board has finished (it is idle again)."""
        self._commanded = False
        self.link.set_gait("vent")
        for _ in range(100):
            self._wait(0.1)
            t = self.link.telemetry
            if t is not None and t["state"] == 0 and t["ticks"] > 0:
                return
        raise TestAborted("the board did not finish venting within 10 s")

    def _set(self, ch, kpa):
        now = (self.link.telemetry or {}).get("pressure_pa", [0] * 8)[ch - 1] / 1000.0
        mode = PRESSURIZE if kpa > now else DEPRESSURIZE
        self.link.set_channel(ch, mode, kpa)
        self._commanded = True

    def _hold(self, ch, timeout_s=5.0):
        """Wait until the channel's valves are both closed (Algorithm 1 holds its
        pressure), so that no sample is taken while the chamber still fills."""
        from sorx.pressure_control import default_actuator_map
        vin, _, vout = default_actuator_map()[:3]
        for _ in range(int(timeout_s / 0.05)):
            t = self.link.telemetry
            if t is not None and not t["valves"][vin[ch - 1]] and not t["valves"][vout[ch - 1]]:
                self._wait(0.3)             # and the leg's lag (0.25 s on the twin)
                t = self.link.telemetry
                if not t["valves"][vin[ch - 1]] and not t["valves"][vout[ch - 1]]:
                    return
            self._wait(0.05)

    def _reach(self, ch, kpa, timeout_s):
        """Wait until the channel's reading has come within 1 kPa of `kpa` and its
        valves are closed (Algorithm 1 closed the path there); False if it had not
        within timeout_s (the chamber does not get there: the pump cannot)."""
        from sorx.pressure_control import default_actuator_map
        vin, _, vout = default_actuator_map()[:3]
        up = kpa > (self._measured_kpa(ch) or 0.0)
        seen = False
        for _ in range(int(timeout_s / 0.05)):
            self._wait(0.05)
            t = self.link.telemetry
            p = t["pressure_pa"][ch - 1] / 1000.0
            seen = seen or (p >= kpa - 1.0 if up else p <= kpa + 1.0)
            if seen and not t["valves"][vin[ch - 1]] and not t["valves"][vout[ch - 1]]:
                return True
        return False

    def _to_end(self, ch, kpa):
        """Drive channel ch to its commandable end `kpa`: first away from it, beyond
        Algorithm 1's band (within eps_kpa of its setpoint a path does not open, and
        a held chamber leaks back into the band), then to it, until its path closes
        there; then the leg follows."""
        c = self.cal.channel(ch)
        now = self._measured_kpa(ch) or 0.0
        up = kpa >= c.max_kpa - 1e-9
        band = c.eps_kpa + 2.0
        if (now > kpa - band) if up else (now < kpa + band):
            away = min(now, kpa) - band if up else max(now, kpa) + band
            away = max(c.min_kpa, min(c.max_kpa, away))
            self._set(ch, away)
            self._reach(ch, away, self.reach_timeout_s)
        self._set(ch, kpa)
        if not self._reach(ch, kpa, self.reach_timeout_s):
            self.say("channel %d did not reach %g kPa within %g s (it reads %.1f kPa): "
                     "measured where it got" % (ch, kpa, self.reach_timeout_s,
                                                self._measured_kpa(ch)))
        self._wait(self.follow_s)

    def _measured_kpa(self, ch):
        t = self.link.telemetry
        return None if t is None else t["pressure_pa"][ch - 1] / 1000.0

    # ---- the test -------------------------------------------------------------------
    def run(self):
        """Measure every step not in the CSV yet; returns the rows written. The robot
        is vented however it ends."""
        have = done_rows(self.out_path)
        todo = [s for s in self.steps
                if any((s[0], s[3], k) not in have for k in range(self.samples))]
        if have:
            self.say("resuming: %d of %d steps already measured" % (
                len(self.steps) - len(todo), len(self.steps)))
        f, w = append_csv(self.out_path, FIELDS)
        try:
            self.tick_hz = self.link.hello(2.0)["tick_hz"] or 100
            self.say("board: %d Hz ticks" % self.tick_hz)
            case = None
            for step in todo:
                if step[0] != case:          # each case starts from a vented robot
                    case = step[0]
                    self.say("case %s" % case)
                    self._vent()
                self._step(step, have, w, f)
                self.progress(1)
            f.flush()
            for ch, (lo, hi) in sorted(reached_kpa(self.out_path).items()):
                c = self.cal.channel(ch)
                self.say("channel %d reached [%.1f, %.1f] kPa at the chamber (commandable "
                         "[%g, %g])" % (ch, lo, hi, c.min_kpa, c.max_kpa))
        finally:
            f.close()
            try:
                self.link.set_gait("vent")
                self._wait(1.0)
            except Exception:
                pass          # the board vents itself after its link timeout
        return self.rows

    def _step(self, step, have, w, f):
        """Command the step, let it settle, sample it; if the board lapses (its link
        timeout vented it: a stalled host), command the step again from the start."""
        for attempt in range(4):
            try:
                return self._try_step(step, have, w, f)
            except _Lapse:
                self.lapses += 1
                self.say("the board lost the link and vented: commanding step %s %g kPa "
                         "again" % (step[0], step[3]))
        raise TestAborted("the board kept losing the link (4 times in one step): is the "
                          "host too slow for the board's link timeout?")

    def _try_step(self, step, have, w, f):
        case, legs, ch, kpa, others = step
        for other, other_kpa in others:
            self._set(other, other_kpa)
        c = self.cal.channel(ch)
        end = not c.min_kpa + 1e-9 < kpa < c.max_kpa - 1e-9
        if not end:
            self._set(ch, kpa)
            self._wait(self.settle_s)
        elif any(self._measured_kpa(o) is None or abs(self._measured_kpa(o) - k) >
                 self.cal.channel(o).eps_kpa + 1.0 for o, k in others):
            self._wait(self.settle_s)              # the other side first
        first = True
        for k in range(self.samples):
            if (case, kpa, k) in have:
                continue
            if end:         # each sample where the chamber really gets at this end
                self._to_end(ch, kpa)
            elif not first:
                self._wait(self.sample_every_s)
            first = False
            self._hold(ch)
            p = self._measured_kpa(ch)
            # a person takes time: heartbeats meanwhile; the twin's ruler answers at once
            # (and a lockstep twin stays deterministic without a second thread)
            ctx = self.keepalive() if not getattr(self.ruler, "instant", False) \
                else contextlib.nullcontext()
            with ctx:
                if case == "theta":
                    value = self.ruler.angle_rad(legs[0], p)
                else:
                    value = self.ruler.length_mm(legs, p)
            t = self.link.telemetry
            w.writerow({"case": case, "legs": "+".join(str(l) for l in legs),
                        "channel": ch, "desired_kpa": kpa,
                        "measured_kpa": "" if p is None else round(p, 3), "sample": k,
                        "length_mm": "" if case == "theta" else round(value, 3),
                        "angle_rad": round(value, 5) if case == "theta" else "",
                        "board_time_s": "" if t is None else t["ticks"] / 100.0,
                        "ruler": self.ruler.name})
            f.flush()
            have.add((case, kpa, k))       # a repeated step does not measure it again
            self.rows += 1


class TwinRuler:
    """The twin's true legs, read as a ruler (or a protractor) would: with noise."""
    name = "twin"
    instant = True

    def __init__(self, twin, seed=0, noise_mm=0.3, noise_rad=0.005):
        import random
        self.twin = twin
        self.rng = random.Random(seed * 31 + 7)
        self.noise_mm, self.noise_rad = noise_mm, noise_rad

    def length_mm(self, legs, measured_kpa):
        legs_ = self.twin.legs
        return sum(legs_.length_mm[l] for l in legs) / len(legs) + \
            self.rng.gauss(0.0, self.noise_mm)

    def angle_rad(self, leg, measured_kpa):
        return self.twin.legs.theta_rad[leg] + self.rng.gauss(0.0, self.noise_rad)


class PromptRuler:
    """A person with a ruler and a protractor, asked at the terminal."""
    name = "manual"

    def __init__(self, ask):
        self.ask = ask           # ask(text, lo, hi) -> float

    def length_mm(self, legs, measured_kpa):
        vals = [self.ask("leg %d extension length (mm) at %.1f kPa" % (l, measured_kpa or 0),
                         10.0, 200.0) for l in legs]
        return sum(vals) / len(vals)

    def angle_rad(self, leg, measured_kpa):
        deg = self.ask("leg %d bending angle (deg) at %.1f kPa" % (leg, measured_kpa or 0),
                       -30.0, 120.0)
        return math.radians(deg)


class MocapRuler:
    """Leg length from a rigid body on the robot: its pivot at the body's centre, at the
    height where the legs attach; the feet on the floor (z = 0). A leg's length is its
    attachment point's height above the floor less the leg's base (l0), over cos of its
    bend (0 in the extension cases). Bending angles are asked at the prompt."""
    name = "mocap"

    def __init__(self, source, cal, ask, samples=20):
        self.source, self.cal, self.ask, self.samples = source, cal, ask, samples

    def _pose(self):
        got = []
        end = time.monotonic() + 5.0
        while len(got) < self.samples and time.monotonic() < end:
            p = self.source.get(0.1)
            if p is not None and p.valid:
                got.append(p)
        if not got:
            raise TestAborted("no valid mocap pose to measure with")
        return got

    def length_mm(self, legs, measured_kpa):
        poses = self._pose()
        vals = []
        for leg in legs:
            ax, ay = leg_attachment_mm(leg, self.cal.body_length_mm, self.cal.body_width_mm)
            hs = []
            for p in poses:
                # the attachment point's height: z + R[2] . (ax, ay, 0) (REP-103 ZYX)
                sr = math.sin(p.roll_rad)
                cp, sp = math.cos(p.pitch_rad), math.sin(p.pitch_rad)
                hs.append(p.z_m * 1000.0 - sp * ax + cp * sr * ay)
            vals.append(sum(hs) / len(hs) - self.cal.l0_mm)
        return sum(vals) / len(vals)

    def angle_rad(self, leg, measured_kpa):
        return PromptRuler(self.ask).angle_rad(leg, measured_kpa)
