"""Measuring a robot's path-rate tables through its link (`sorx calibrate rates`).

Each chamber is driven, with the board's own commands under Algorithm 1, from its
commandable minimum to its maximum and back (fill and vacuum paths, alone on their
pumps), `repeats` times; then the channels whose vacuum paths a gait opens together on
one pump (a half-phase vents ch5 with ch6 and ch7 with ch8) are vented together, so
that the tables hold at a pump share of two. Nothing is commanded beyond the calibration's
commandable range (below its limits). The rates come from the board's telemetry only
(sorx.desktop.path_rates.telemetry_samples), and the tables from them with the
margins of sorx.desktop.path_rates. The robot is vented at the end and on any way out.

A sensor fault the board latches while a step runs (the board's current tables may
not fit this robot: that is why it is measured) ends that step; the step's telemetry
up to the fault still counts, the channel is vented (which proves its sensor) and its
fault cleared before the next step.
"""
import json
import os
import tempfile
import time

from sorx import calibration, protocol as P
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE, default_actuator_map
from sorx.robot import CHANNELS

from . import path_rates as R

# channels on one pump whose vacuum paths a gait opens together (a tripod's half-phase:
# ch5 with ch6, ch7 with ch8 on vacuum pump 5); a gait fills no two channels of a pump
# at once
PAIRS = ((5, 6), (7, 8))
RATE_KEYS = ("fill_kpa_s", "fill_min_kpa_s", "measured_fill_kpa_s", "vent_kpa_s",
             "fill_below_kpa_s", "tube_drop_kpa", "spinup_s")
# after each fill closes, its chamber rests this long (its readings there: tube_drops)
REST_S = 0.4
# measure mode's fill bound (sorx.calibration.MEASURE_FILL_KPA_S a leg from the fill's
# opening) shuts a one-leg fill no sooner than about 0.3 s after its path opened: a
# fill that closed well before it (this long a leg, counted to the frame after its
# close) was closed by Algorithm 1 at its setpoint
MEASURE_SHUT_S = 0.2


class RatesAborted(RuntimeError):
    pass


class RateProcedure:
    def __init__(self, link, cal, channels=tuple(range(1, 9)), repeats=2, pairs=True,
                 say=None, step_timeout_s=8.0, groups=True):
        self.link, self.cal = link, cal
        self.groups = groups
        self.channels = tuple(channels)
        self.repeats = repeats
        self.pairs = [p for p in PAIRS if p[0] in self.channels and p[1] in self.channels] \
            if pairs else []
        self.say = say or (lambda text: None)
        self.step_timeout_s = step_timeout_s
        self.amap = default_actuator_map(8)
        self.frames = []             # every telemetry frame seen
        self.faults_seen = []        # (channel, step) of a fault latched while measuring
        self._filled = set()         # channels filled once (top_kpa)
        self._high = set()           # ... and to measure mode's maximum (_together)
        self.speed = getattr(link.port, "speed", 1.0)
        self.tick_hz = 100

    def top_kpa(self, c):
        """Where channel c's next fill step goes: MEASURE_LOW_KPA at first, then (its
        fill too quick there for two chords above atmosphere) up to measure mode's
        commandable maximum (sorx.calibration.MEASURE_MAX_KPA), within the channel's.
        Measure mode's fill bound rises at its ceiling, far above a weak pump's fill:
        the lower top keeps the bound short of its shut point, where a reading that
        lags it is distrusted."""
        top = calibration.MEASURE_LOW_KPA
        if self._fill_chords(c.ch) < 2:
            top = calibration.MEASURE_MAX_KPA
        return min(c.max_kpa, top)

    def _together(self, ch):
        """(ch, another channel on its pump) when ch's fills to measure mode's maximum
        gave too few chords above atmosphere (a pump too strong for the telemetry's
        ten frames a second: their chords hold the pump share of two), else None."""
        if ch not in self._high or self._fill_chords(ch) >= 2:
            return None
        pump = self.amap[1]
        for other in range(1, len(pump) + 1):
            if other != ch and pump[other - 1] == pump[ch - 1]:
                return (ch, other)
        return None

    def _fill_chords(self, ch):
        if not self.frames or ch not in self._filled:
            return 2                           # (the first fill: the low top)
        chords = R.telemetry_samples(self.frames, self.amap).get((ch, "in"), [])
        return sum(1 for p0, p1, r, share, first in chords if p0 >= 0.0 and not first)

    # ---- the board ------------------------------------------------------------------
    def _poll(self):
        self.link.heartbeat()
        self.link.poll()

    def _frames_of(self, frames):
        for f in frames:
            if f["type"] == "telemetry":
                self.frames.append(f)
        return frames

    def _record(self):
        """Every frame the link reads counts, also those a request's wait for its ack
        reads (a frame missed would cost the chords across it)."""
        poll = type(self.link).poll
        self.link.poll = lambda: self._frames_of(poll(self.link))

    def _wait(self, board_s):
        """board_s of the board's own time, counted in its telemetry's ticks."""
        start = None
        hb = 0.1 / self.speed                 # 0 for a lockstep twin: no waiting
        deadline = time.monotonic() + board_s / self.speed * 20 + 5.0
        while True:
            self._poll()
            t = self.link.telemetry
            if t is not None:
                if t["loop_fault"]:
                    raise RatesAborted("the board reports a loop fault (%d): stopped"
                                       % t["loop_fault"])
                if start is None:
                    start = t["ticks"]
                elif ((t["ticks"] - start) % (1 << 30)) >= board_s * self.tick_hz:
                    return t
            if time.monotonic() > deadline:
                raise RatesAborted("the board's clock did not advance %.1f s (no "
                                   "telemetry?)" % board_s)
            time.sleep(hb / 2)

    def _drive(self, chs, up, what, top_kpa=None):
        """Command every channel of chs to its range's end (up: its maximum, by the fill
        path; else its minimum, by the vacuum path) and wait until their paths have
        closed there; a fault latched meanwhile ends the step (its channels vented and
        cleared)."""
        from .link import LinkError
        vin, _, vout = self.amap[:3]
        for ch in chs:
            c = self.cal.channel(ch)
            for attempt in (0, 1):
                try:
                    self.link.set_channel(ch, PRESSURIZE if up else DEPRESSURIZE,
                                          (min(c.max_kpa, top_kpa) if top_kpa else
                                           self.top_kpa(c)) if up else c.min_kpa)
                    break
                except LinkError as e:
                    if attempt or "faulted" not in str(e):
                        raise
                    self._recover([ch], what)     # (latched since the last frame)
        t = self._wait(0.1)
        for _ in range(int(self.step_timeout_s / 0.05)):
            bad = [ch for ch in chs if t["faults"][ch - 1]]
            if bad:
                return self._recover(bad, what)
            if all(not t["valves"][vin[ch - 1]] and not t["valves"][vout[ch - 1]]
                   for ch in chs):
                if up:
                    # (the chamber rests, its paths closed: the reading's step as the
                    # fill closed is its tube's drop, tube_drops)
                    self._wait(REST_S)
                return
            t = self._wait(0.05)
        raise RatesAborted("%s: the paths of channel(s) %s did not close within %g s (the "
                           "chamber does not reach its range's end?)"
                           % (what, ",".join(str(c) for c in chs), self.step_timeout_s))

    def _recover(self, bad, what):
        self.faults_seen += [(ch, what) for ch in bad]
        self.say("  %s: channel(s) %s latched a sensor fault (the board's current tables "
                 "do not fit this robot); its telemetry so far counts" % (
                     what, ",".join(str(c) for c in bad)))
        from .link import LinkError
        for ch in bad:
            for attempt in range(3):   # a vent probes the sensor: its evidence clears it
                self._vent()
                try:
                    self.link.request(P.CLEAR_FAULT, channel=ch)
                    break
                except LinkError as e:
                    why = e
            else:
                raise RatesAborted("channel %d's sensor fault did not clear after 3 vents "
                                   "(%s)" % (ch, why))

    def _vent(self):
        self.link.set_gait("vent")
        for _ in range(100):
            t = self._wait(0.1)
            if t["state"] == 0:
                return
        self.say("  the board did not finish venting within 10 s (faults %s)" % t["faults"])

    # ---- the measurement ------------------------------------------------------------
    def steps(self):
        out = []
        for ch in self.channels:
            for k in range(self.repeats):
                out.append(((ch,), "ch%d alone, %d of %d" % (ch, k + 1, self.repeats), 0))
        for a, b in self.pairs:
            out.append(((a, b), "ch%d and ch%d, their vacuum together" % (a, b), 0))
        for k in range(self.repeats if self.groups else 0):
            for chs in self.pump_groups():
                out.append((chs, "ch%s filled together, %d of %d" % (
                    ",".join(str(c) for c in chs), k + 1, self.repeats), 1))
        return out

    def pump_groups(self):
        """Every channel of each measured channel's fill pump, by pump (those with two
        or more): filled together, each moves at its share of the pump, slowly
        enough for the telemetry's ten frames a second to follow a fill (whose
        pulsation and tube drop shrink with the flow, its pump spun up before it
        reaches atmosphere); the fills at atmosphere come from these."""
        pump = self.amap[1]
        out = []
        for j in sorted(set(pump[ch - 1] for ch in self.channels)):
            chs = tuple(c for c in range(1, len(pump) + 1) if pump[c - 1] == j)
            if len(chs) > 1:
                out.append(chs)
        return out

    def run(self):
        """Drive every step; returns the telemetry frames. Vented however it ends."""
        self._record()
        try:
            # (a session in measure mode: the tables being measured go unchecked, the
            # board's measurement ceilings hold instead, sorx.core.Core.measure)
            self.tick_hz = self.link.hello(2.0, take=True, measure=True)["tick_hz"] or 100
            self._vent()
            if not self.link.telemetry.get("measuring"):
                raise RatesAborted("the board did not enter measure mode")
            steps = self.steps()
            for n, (chs, what, together) in enumerate(steps):
                self.say("[%d/%d] %s: vacuum, fill, vacuum" % (n + 1, len(steps), what))
                self._drive(chs, False, what + " (to its minimum)")
                if together:         # (a pump's channels filled at once, to the top)
                    self._drive(chs, True, what + " (fill)", calibration.MEASURE_MAX_KPA)
                    self._drive(chs, False, what + " (vacuum)")
                    continue
                for ch in chs:                 # (one fill at a time, as a gait fills)
                    high = self.top_kpa(self.cal.channel(ch)) >= calibration.MEASURE_MAX_KPA
                    both = self._together(ch)
                    if both:
                        # (too quick alone even to measure mode's maximum: filled with
                        # another channel on its pump, at half its flow each)
                        self._drive(both, False, what + " (ch%d to its minimum too)"
                                    % both[1])
                        self._drive(both, True, what + " (fill with ch%d)" % both[1],
                                    calibration.MEASURE_MAX_KPA)
                    else:
                        self._drive((ch,), True, what + " (fill)")
                    self._filled.add(ch)
                    if high:
                        self._high.add(ch)
                self._drive(chs, False, what + " (vacuum)")
            self._vent()
        finally:
            try:
                self._vent()                        # (until the board says it is done)
                self.link.hello(2.0, take=True)     # (out of measure mode: it vents too)
            except Exception:      # noqa: BLE001 (the board vents itself on its link timeout)
                pass
            del self.link.poll
        return self.frames


def tables(frames, cal, channels=tuple(range(1, 9)), amap=None, partial=False):
    """({channel: calibration keys}, {channel: info}) from the frames; ValueError names
    the channel with too little to go on (partial: that channel is left out, its
    reason in info)."""
    amap = amap or default_actuator_map(8)
    chords = R.telemetry_samples(frames, amap)
    runs = R.fill_runs(frames, amap, [min(cal.channel(ch).eps_pa, R.CLOSE_MARGIN_PA) for ch in range(1, 9)],
                       [cal.channel(ch).fill_stall_kpa for ch in range(1, 9)])
    out, info = {}, {}
    for ch in channels:
        c = cal.channel(ch)
        legs = len(CHANNELS[ch][1])
        by = {"in": chords.get((ch, "in"), []), "out": chords.get((ch, "out"), [])}
        # (the channel's tables as the file states them: one-leg rows, in kPa)
        shape = {"vent_kpa_s": [[p / 1000.0, lo * legs, hi * legs] for p, lo, hi in c.vent_rows],
                 "fill_below_kpa_s": [[p / 1000.0, lo * legs] for p, lo in c.fill_below_rows],
                 "fill_min_kpa_s": c.fill_min_kpa_s * legs}
        try:
            keys, inf = R.channel_tables(by, legs, c.fill_stall_kpa, shape,
                                         calibration.MEASURED_FILL_FLOOR_KPA_S / legs,
                                         runs.get(ch))
        except ValueError as e:
            if not partial:
                raise ValueError("channel %d: %s" % (ch, e))
            info[ch] = {"error": str(e)}
            continue
        out[ch], info[ch] = keys, inf
    # (the tube's drop and the pump's spin-up, from the same fills: tube_drops, spinups)
    drops = tube_drops(frames, cal, amap)
    spins = spinups(frames, cal, out, amap)
    for ch in out:
        out[ch]["tube_drop_kpa"] = round(drops.get(ch, 0.0), 2)
        out[ch]["spinup_s"] = spins.get(ch, 0.0)
        info[ch]["tube_drop_kpa"] = drops.get(ch)
        info[ch]["spinup_s"] = spins.get(ch)
    return out, info


def calibration_with(base_path, per_channel, measured_with):
    """The calibration file's JSON (base_path's own overrides, or none) with each
    channel's measured rate keys in its `channels` entry."""
    data = {}
    if base_path:
        with open(base_path) as f:
            data = json.load(f)
    chans = data.setdefault("channels", {})
    for ch, keys in sorted(per_channel.items()):
        entry = chans.setdefault(str(ch), {})
        entry.update(keys)
    chans["doc"] = (chans.get("doc", "") + " " if chans.get("doc") else "") + (
        "fill_kpa_s, fill_min_kpa_s, measured_fill_kpa_s, vent_kpa_s, fill_below_kpa_s, "
        "tube_drop_kpa, spinup_s of "
        "channels %s measured "
        "on the robot: %s" % (",".join(str(c) for c in sorted(per_channel)), measured_with))
    return data


def write_checked(data, out_path):
    """Write data to out_path only if the calibration loader accepts it (a file beside
    it first, renamed into place); CalibrationError names what it refused."""
    d = os.path.dirname(os.path.abspath(out_path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".rates-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
            f.write("\n")
        cal = calibration.load(tmp)
        os.replace(tmp, out_path)
        return cal
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def check(data):
    """The calibration loader's verdict on data (raises CalibrationError), no file kept."""
    fd, tmp = tempfile.mkstemp(suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f)
        return calibration.load(tmp)
    finally:
        os.unlink(tmp)


def tube_drops(frames, cal, amap=None):
    """{ch: kPa}: how far each channel's reading stood above its chamber as a fill
    closed, scaled to its pump alone on it at atmosphere (the calibration's
    tube_drop_kpa: the drop falls with the flow, linearly to nothing at the stall, and
    shares the pump): the largest over its fills. The last frame of a fill, less the
    chamber where it rests once its valves have closed (REST_S), is at most the drop
    (the chamber fills on until the path closes and for the valves' delay), so the
    largest over a channel's fills is its drop, less the fill of a frame's fraction: a
    figure no larger than the drop. A fill with a fault, another path of the channel
    opening, or a frame lost before the rest is no figure."""
    amap = amap or default_actuator_map(8)
    vin, pin, vout = amap[:3]
    n = len(vin)
    out, figs = {}, {}
    ticks = [f["ticks"] for f in frames]
    for k in range(1, len(frames) - 3):
        f0 = frames[k]
        step = (ticks[k + 1] - ticks[k]) % (1 << 30)
        for i in range(n):
            if (not (f0["valves"][vin[i]] and f0["pumps"][pin[i]])
                    or frames[k + 1]["valves"][vin[i]]):
                continue
            after = frames[k + 1:k + 4]
            if (f0["faults"][i] or any(f["faults"][i] or f["valves"][vin[i]]
                                       or f["valves"][vout[i]] for f in after)
                    or any((ticks[j + 1] - ticks[j]) % (1 << 30) != step
                           for j in range(k, k + 3))):
                continue
            rest = (after[1]["pressure_pa"][i] + after[2]["pressure_pa"][i]) / 2000.0
            r0 = f0["pressure_pa"][i]
            drop = r0 / 1000.0 - rest
            want = f0.get("desired_pa", [None] * n)[i]
            m = k
            while m > 0 and frames[m - 1]["valves"][vin[i]]:
                m -= 1                  # (its first frame open)
            t_open = ((ticks[k] - ticks[m]) % (1 << 30) + step) / 100.0
            rise = r0 - frames[k - 1]["pressure_pa"][i]
            if (want is not None and r0 < want <= r0 + rise and m < k
                    and t_open < MEASURE_SHUT_S * len(CHANNELS[i + 1][1])):
                # (its setpoint a frame's rise away, and closed well before measure
                # mode's bound could shut it: Algorithm 1 closed it with its reading
                # at the setpoint)
                drop = want / 1000.0 - rest
            share = sum(1 for c in range(n) if pin[c] == pin[i] and f0["valves"][vin[c]])
            stall = cal.channel(i + 1).fill_stall_kpa
            p = rest if rest > 0 else 0.0
            if share != 1 or p >= stall:
                continue                # (alone: the whole drop, the noise not scaled up)
            figs.setdefault(i + 1, []).append(max(drop, 0.0) * stall / (stall - p))
    # (the second largest of three or more: one reading's noise is no drop)
    for ch, fs in figs.items():
        fs.sort()
        out[ch] = fs[-2] if len(fs) > 2 else fs[0]
    return out


def _board_safety(cal, keys, amap):
    """The board's pressure safety (sorx.safety.Safety) on cal with every channel's
    measured tables (keys, as tables() gives them) in place: the check it will run.
    None if the loader refuses them (the calibration cannot be written either)."""
    from sorx.pressure_control import PressureController
    from sorx.safety import Safety
    data = json.loads(json.dumps(cal.data))
    chans = data.setdefault("channels", {})
    for ch, k in keys.items():
        entry = chans.setdefault(str(ch), {})
        entry.update((key, v) for key, v in k.items()
                     if key not in ("tube_drop_kpa", "spinup_s"))
    try:
        measured = calibration.load(None, data)
    except calibration.CalibrationError:
        return None
    chs = measured.channels
    ctrl = PressureController([c.eps_pa for c in chs], [c.limit_pa for c in chs], amap,
                              follow_pa=int(round(measured.follow_kpa * 1000)),
                              follow_us=int(round(measured.follow_s * 1e6)))
    return Safety(measured, ctrl)


def spinups(frames, cal, keys, amap=None, step_s=0.01):
    """{ch: s}: each channel's fill pump's spin-up (the calibration's spinup_s): the
    least time constant tau (in steps of step_s, up to its ceiling) with which the
    board's own check of a fill's slowest rise (sorx.safety's slowest-rise window, its
    pump's share of its flow growing 1 - exp(-t / tau) from rest, replayed a tick of
    step_s at a time on the channel's measured tables, keys as tables() gives them)
    passes every fill of it that opens alone on its pump at rest, a follow step short
    of the check's margin at each frame (between frames the readings are linear). The
    opening lies between two frames: each fill counts from the first frame that shows
    its path open (the least the check asks; the fill that opened just after the frame
    before asks the most), so tau is what its fills show, no more. No such fill, or
    tables the loader refuses: none."""
    amap = amap or default_actuator_map(8)
    vin, pin = amap[:2]
    n = len(vin)
    ticks = [f["ticks"] for f in frames]
    top = calibration.CEILINGS["spinup_s"][1]
    board = _board_safety(cal, keys, amap) if keys else None
    if board is None:
        return {}
    follow = board.follow_pa
    dt = int(round(step_s * 1e6))
    board.dt_us = dt
    pumps = bytearray(len(board.sp_q))
    full = board.sp_q[0]                    # (a pump at its full flow: no spin-up)
    out = {}
    for ch in keys:
        i = ch - 1
        j = pin[i]
        fills = []
        for m0 in range(4, len(frames)):
            f0, f1 = frames[m0 - 1], frames[m0]
            if not (f1["valves"][vin[i]] and f1["pumps"][pin[i]]) or f0["valves"][vin[i]]:
                continue
            if any(frames[m]["pumps"][pin[i]] for m in range(m0 - 4, m0)):
                continue                       # (its pump ran: not from rest)
            run = []
            for m in range(m0, len(frames)):
                f = frames[m]
                if (not f["valves"][vin[i]] or f["faults"][i] or "desired_pa" not in f
                        or sum(1 for c in range(n) if pin[c] == pin[i]
                               and f["valves"][vin[c]]) != 1):
                    break
                run.append(((ticks[m] - ticks[m0]) % (1 << 30), f["pressure_pa"][i]))
                if f["pressure_pa"][i] >= f["desired_pa"][i] - cal.channel(ch).eps_pa:
                    break
            if len(run) > 1 and run[-1][0] * 10000 > board.lead_us:
                fills.append(run)
        if not fills:
            continue

        def passes(tau_us, fills=fills, i=i, j=j):
            board.sp_tau[j] = tau_us
            pumps[j] = 1
            for run in fills:
                board.sp_q[j] = 0 if tau_us else full
                board.win_c[i] = board.win_c0
                board.win_us[i] = 0
                board.win_sh_us[i] = 0
                on = 0
                t_us = 0
                for (ta, pa), (tb, pb) in zip(run, run[1:]):
                    step = max(int(round((tb - ta) * 0.01 / step_s)), 1)
                    for s_ in range(1, step + 1):
                        v = pa + (pb - pa) * s_ // step
                        t_us += dt
                        if tau_us:
                            board._spin(pumps, dt)
                        if not on:
                            if t_us >= board.lead_us:
                                board.win_us[i] = t_us      # (the window's clock)
                                board._win_begin(i, v, dt, 1, j)
                                on = 1
                            continue
                        lead = board._win_step(i, v, dt, 1, j)
                        if s_ == step and lead < -follow:
                            return False
            return True
        tau = 0.0
        while tau < top and not passes(int(round(tau * 1e6))):
            tau = round(tau + step_s, 6)
        out[ch] = tau
    return out
