"""How fast each chamber's fill and vacuum paths move it, by pressure band and pump
share, and the calibration's rate tables made from that, with a margin: the one
implementation behind ``tools/path_rates.py`` (the twin's pneumatics, sampled every
millisecond) and ``sorx calibrate rates`` (a robot through its link, from its
telemetry).

A sample is ``(lo_kpa, hi_kpa, rate_kpa_s)``: a chamber moved at ``rate_kpa_s`` on
average while it went between ``lo_kpa`` and ``hi_kpa``, stated as a one-leg chamber
alone on its pump would move (the measured rate times the legs the channel feeds and
the open paths its pump shared), which is how the calibration states its tables and
how the board's checks scale them back (sorx.safety). The twin gives instantaneous
samples (``lo == hi``); telemetry gives chords between two frames.

The margins (documented in docs/firmware-safety.md, "Measuring the rate tables on the
robot"): a table row holds 0.7 of the slowest and 1.15 of the fastest sample over the
bands either side of it (so that the lines between rows stay inside the measured
curve); the fill from atmosphere, ``fill_kpa_s`` and ``fill_min_kpa_s``, is the pump's
rate at atmosphere on the calibration's linear model (falling to nothing at
``fill_stall_kpa``), 1.2 of the fastest band's mean and 0.9 of the slowest's.

Telemetry comes ten frames a second: a chord spans 10-20 kPa where a chamber moves
fast (below atmosphere, at 100-500 kPa/s), wider than the tables' 2.5 kPa bands. So
from telemetry the vacuum and below-atmosphere tables keep the shape of the
calibration's own (the twin's curve) and take the robot's scale: each chord's rate over
what that shape predicts over the same pressures (``shape_scales``), their median less
and plus twice its standard error (``scale_band``); the slowest row values times the
least, the fastest times the greatest.
"""
import math

from sorx.calibration import (CEILINGS, FILL_SLOW_MARGIN, MEASURED_MIN_FILL_SHARE,
                              MIN_FILL_RATIO, VENT_FAST_MARGIN, VENT_SLOW_MARGIN,
                              table_at)

VENT_ROWS = [-40, -30, -20, -17.5, -15, -12.5, -10, -7.5, -5, -2.5, 0, 10, 20, 30, 40]
FILL_ROWS = [-40, -30, -25, -20, -17.5, -15, -12.5, -10, -7.5, -5, -2.5, 0]
SLOW_MARGIN = VENT_SLOW_MARGIN
FAST_MARGIN = VENT_FAST_MARGIN
FILL_FAST_MARGIN = 1.2
# a fill's chord ends before its reading first comes this near its setpoint (or
# within eps, if less): Algorithm 1 closes the path at the setpoint, and a pulsing
# reading may touch it between two frames
CLOSE_MARGIN_PA = 3000
# a fill whose reading rose less than this (in the model's units, times its share) is
# no measure of its pump: a path the board's bound closed between frames, a fault
MIN_FILL_RISE_KPA = 2.0


def _span(samples, a, b):
    """(slowest, fastest) of the samples whose pressures meet [a, b], or None."""
    rs = [r for lo, hi, r in samples if lo <= b + 1e-9 and hi >= a - 1e-9]
    return (min(rs), max(rs)) if rs else None


def vent_rows(samples, rows=VENT_ROWS):
    """``vent_kpa_s``: [kpa, slowest, fastest] per row, from the vacuum path's samples
    (the band of a row: the rows either side of it). The first row checks no slowest
    (the pump nears its best vacuum there); a row no sample reaches checks none either,
    and allows the fastest measured anywhere."""
    top = max(r for _, _, r in samples)
    out = []
    for k, p in enumerate(rows):
        s = _span(samples, rows[max(k - 1, 0)], rows[min(k + 1, len(rows) - 1)])
        if s is None:
            out.append([p, 0, int(math.ceil(FAST_MARGIN * top))])
        else:
            out.append([p, 0 if k == 0 else int(math.floor(SLOW_MARGIN * s[0])),
                        int(math.ceil(FAST_MARGIN * s[1]))])
    return out


def fill_below_rows(samples, fill_min_kpa_s, rows=FILL_ROWS):
    """``fill_below_kpa_s``: [kpa, slowest] per row below atmosphere, from the fill
    path's samples, at least fill_min_kpa_s (a one-leg chamber's: below atmosphere a
    chamber fills no slower than from it). A row no sample reaches takes the nearest
    measured row above it (the fill quickens as the pressure falls: a smaller
    chamber, a pump running downhill), else fill_min_kpa_s."""
    least = int(math.ceil(fill_min_kpa_s - 1e-9))
    out = []
    for k, p in enumerate(rows):
        s = _span(samples, rows[k - 1] if k else p - 5, rows[min(k + 1, len(rows) - 1)])
        out.append([p, None if s is None else
                    int(max(least, math.floor(SLOW_MARGIN * s[0])))])
    known = None
    for row in reversed(out):
        if row[1] is None:
            row[1] = least if known is None else known
        else:
            known = row[1]
    return out


def at_atmosphere(p0_kpa, p1_kpa, dt_s, stall_kpa):
    """The fill rate at atmosphere (kPa/s) of a chamber that went from p0 to p1 (both
    at or above atmosphere) in dt_s on the calibration's model, dp/dt = F (1 - p /
    stall): F = stall ln((stall - p0) / (stall - p1)) / dt."""
    return stall_kpa * math.log((stall_kpa - p0_kpa) / (stall_kpa - p1_kpa)) / dt_s


def fill_from_atmosphere(slow, fast, band_kpa=10.0):
    """(fill_min_kpa_s, fill_kpa_s, slowest, fastest) from [(pressure kPa, estimate)]
    of a channel's fill at atmosphere (at_atmosphere's, alone on its pump; `fast`:
    those whose chord held no valve delay): the estimates' means within bands of
    band_kpa (a reading's noise, 0.4 kPa, is 3 kPa/s on a chord of 0.2 s), the slowest
    and the fastest band; then 0.9 of the slowest and 1.2 of the fastest (the first
    kPa above atmosphere fill faster than their band's mean shows: the twin's one-leg
    chamber 92.5 kPa/s at atmosphere, about 80 over its first band)."""
    def means(est):
        bands = {}
        for p, e in est:
            bands.setdefault(int(p // band_kpa), []).append(e)
        return [sum(v) / len(v) for v in bands.values()]
    lo, hi = min(means(slow)), max(means(fast))
    fmin = math.floor(FILL_SLOW_MARGIN * lo * 10) / 10.0
    fmax = math.ceil(FILL_FAST_MARGIN * hi * 10) / 10.0
    return fmin, fmax, lo, hi


def raise_fill_min(fmin, fastest, slowest):
    """fill_min_kpa_s raised to the loader's least share of the fastest fill measured
    when that is still within 0.97 of the slowest; else as it was."""
    need = math.ceil(max(MIN_FILL_RATIO, MEASURED_MIN_FILL_SHARE) * fastest * 10) / 10.0
    return need if fmin < need <= 0.97 * slowest else fmin


interp = table_at          # (sorx.calibration's)


def vent_shape(rows):
    """The vacuum path's rate at p (kPa/s) a table's rows stand for: the middle of
    slowest / 0.7 and fastest / 1.15 (vent_rows' margins); where no slowest is
    checked, fastest / 1.15."""
    def at(p):
        lo, hi = interp(rows, p, 1), interp(rows, p, 2)
        return (lo / SLOW_MARGIN + hi / FAST_MARGIN) / 2 if lo > 0 else hi / FAST_MARGIN
    return at


def fill_shape(below_rows, fill_min_kpa_s, stall_kpa):
    """The fill path's rate at p a calibration stands for, one leg: below atmosphere
    its fill_below_kpa_s rows / 0.7; above, fill_min_kpa_s / 0.9 falling to nothing at
    the stall."""
    def at(p):
        if p < 0:
            return interp(below_rows, p, 1) / SLOW_MARGIN
        return fill_min_kpa_s / FILL_SLOW_MARGIN * (stall_kpa - p) / stall_kpa
    return at


def shape_scales(samples, shape, steps=40):
    """Each sample's rate over the rate `shape` predicts across its pressures (the
    time shape takes from lo to hi, as the chamber took it)."""
    out = []
    for lo, hi, r in samples:
        if hi - lo < 1e-6:
            out.append(r / shape(lo))
            continue
        d = (hi - lo) / steps
        t = sum(d / shape(lo + (k + 0.5) * d) for k in range(steps))
        out.append(r / ((hi - lo) / t))
    return out


def scale_band(scales):
    """(least, greatest) scale the samples support: their median less and plus twice
    its standard error (a chord's noise is its own, the robot's scale is one)."""
    v = sorted(scales)
    n = len(v)
    med = v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2
    if n < 2:
        return med, med
    mean = sum(v) / n
    se = (sum((x - mean) ** 2 for x in v) / (n - 1)) ** 0.5 / n ** 0.5
    return med - 2 * se, med + 2 * se


def scaled_rows(rows, lo_scale, hi_scale):
    """A table's rows, each slowest times lo_scale and fastest times hi_scale."""
    return [[r[0], int(math.floor(r[1] * lo_scale))] + (
        [int(math.ceil(r[2] * hi_scale))] if len(r) > 2 else []) for r in rows]


# ---- the twin's curves --------------------------------------------------------------
def twin_curve(ch, path, start_kpa, params=None, volume=None, dt_s=0.001, steps=3000):
    """[(kPa, kPa/s)] along channel ch's path ("in" or "out") from start_kpa on the
    twin's pneumatics (sim2d.pneumatics with `params`, the chamber's volume scaled by
    `volume`), its pump alone on it (the valve's delay left out)."""
    from sorx.pressure_control import default_actuator_map
    from sorx.sim2d.pneumatics import Pneumatics
    vi, pi, vo, po, nv, npump = default_actuator_map(8)
    pl = Pneumatics(params, vi, pi, vo, po, npump)
    i = ch - 1
    if volume is not None:
        pl.volume[i] *= volume
        pl._route()
    pl.pressure_kpa[i] = start_kpa
    valves, pumps = bytearray(nv), bytearray(npump)
    if path == "out":
        valves[vo[i]], pumps[po[i]] = 1, 1
    else:
        valves[vi[i]], pumps[pi[i]] = 1, 1
    out = []
    for _ in range(steps):
        pl.command(valves, pumps)
        p0 = pl.pressure_kpa[i]
        pl.step(dt_s)
        r = abs(pl.pressure_kpa[i] - p0) / dt_s
        if r > 1e-6:                        # (past the valve's delay)
            out.append((p0, r))
    return out


def twin_samples(ch, params, legs=1):
    """(vent samples, fill samples) of the twin's channel ch, as one-leg samples."""
    vent = twin_curve(ch, "out", 50.0, params) + twin_curve(ch, "out", -45.0, params)
    fill = twin_curve(ch, "in", -52.0, params)
    return ([(p, p, r * legs) for p, r in vent], [(p, p, r * legs) for p, r in fill])


# ---- a robot's telemetry ------------------------------------------------------------
def telemetry_samples(frames, amap, span=2):
    """{(ch, "in"|"out"): [(p0 kPa, p1 kPa, kPa/s, share, first)]}: each channel's
    chords between telemetry frames `span` apart while its path was open (its valve
    and its pump on in those frames), the open paths on its pump the same throughout
    (its share), no fault on it and no frame lost between. `first`: the path was not
    open in the frame before, so the chord may hold the valves' delay and a reading
    taken before the flow started (its rate may be low, never high). Two frames of a
    board that samples each channel every 4th tick at 10 ticks a frame show readings
    of the same age (a chord of one frame mixes ages: a rate off by up to a fifth)."""
    vin, pin, vout, pout = amap[:4]
    n = len(vin)
    out = {}
    ticks = [f["ticks"] for f in frames]
    for k in range(1, len(frames) - span):
        f0, f1 = frames[k], frames[k + span]
        step = (ticks[k + 1] - ticks[k]) % (1 << 30)
        if step <= 0 or any((ticks[j + 1] - ticks[j]) % (1 << 30) != step
                            for j in range(k - 1, k + span)):
            continue
        dt_s = span * step / 100.0
        group = frames[k:k + span + 1]
        before = frames[k - 1]
        for path, valve, pump in (("in", vin, pin), ("out", vout, pout)):
            for i in range(n):
                if any(not g["valves"][valve[i]] or not g["pumps"][pump[i]] or g["faults"][i]
                       for g in group):
                    continue
                shares = set(sum(1 for c in range(n) if pump[c] == pump[i] and
                                 g["valves"][valve[c]]) for g in group)
                if len(shares) != 1:
                    continue
                first = not (before["valves"][valve[i]] and before["pumps"][pump[i]])
                p0, p1 = f0["pressure_pa"][i] / 1000.0, f1["pressure_pa"][i] / 1000.0
                rate = (p1 - p0) / dt_s if path == "in" else (p0 - p1) / dt_s
                out.setdefault((i + 1, path), []).append((p0, p1, rate, shares.pop(), first))
    return out


def fill_runs(frames, amap, eps_pa, stall_kpa):
    """{ch: [(rate kPa/s, dt_s, share)]}: each fill of each channel from its path's
    opening, as one estimate of its rate at atmosphere alone on its pump (the
    calibration's model, dp/dt = F share (1 - p / stall), F summed over the frames
    from the first after the opening that reads at or above atmosphere to the last
    before its reading first comes within eps_pa[ch - 1] of its setpoint: Algorithm 1
    closes the path at the setpoint and opens it again eps below, and a pulsing
    reading may touch it between two frames), its path open in every frame between,
    no fault and no frame lost; dt_s: the time it spans, share: the pump share at its
    start (another channel closing on the pump changes the share the frames show).
    A fill's one long chord averages what a 0.2 s chord does not: a pump's
    pulsation, a tube's drop moving with the flow, the readings' noise."""
    vin, pin = amap[0], amap[1]
    n = len(vin)
    out = {}

    def share_of(f, i):
        return sum(1 for c in range(n) if pin[c] == pin[i] and f["valves"][vin[c]])

    def close(i, run):
        ok = []
        for f in run[1:]:
            if f["pressure_pa"][i] >= f["desired_pa"][i] - eps_pa[i]:
                break                   # (from here it may have closed)
            if f["pressure_pa"][i] >= 0:
                ok.append(f)
        stall = stall_kpa[i]
        u = t = 0.0
        us, ts = [0.0], [0.0]
        for a, b in zip(ok, ok[1:]):
            p0, p1 = a["pressure_pa"][i] / 1000.0, b["pressure_pa"][i] / 1000.0
            if not (p0 < stall and p1 < stall):
                return
            u += stall * math.log((stall - p0) / (stall - p1)) * (
                share_of(a, i) + share_of(b, i)) / 2.0
            t += ((b["ticks"] - a["ticks"]) % (1 << 30)) / 100.0
            us.append(u)
            ts.append(t)
        if t > 0 and us[-1] > MIN_FILL_RISE_KPA:
            # (the least-squares slope of the model's u over time: each frame's
            # reading counts, not only the two ends)
            m_t, m_u = sum(ts) / len(ts), sum(us) / len(us)
            num = sum((x - m_t) * (y - m_u) for x, y in zip(ts, us))
            den = sum((x - m_t) ** 2 for x in ts)
            out.setdefault(i + 1, []).append((num / den, t, share_of(ok[0], i)))

    for i in range(n):
        run = []
        prev = None
        for f in frames:
            is_open = (f["valves"][vin[i]] and f["pumps"][pin[i]] and not f["faults"][i]
                       and "desired_pa" in f)
            step = (f["ticks"] - prev["ticks"]) % (1 << 30) if prev else None
            prev = f
            if run and is_open and step == (run[1]["ticks"] - run[0]["ticks"]) % (1 << 30) \
                    if len(run) > 1 else run and is_open and step:
                run.append(f)
                continue
            if len(run) > 1:
                close(i, run)
            # (a run starts at its path's opening: one seen open already is no fill)
            run = [f] if is_open and not run else []
        if len(run) > 1:
            close(i, run)
    return out


def fill_estimates(runs, min_s=0.2):
    """The estimates of fill_runs' fills of at least min_s; those of fills that shared
    their pump if any (a pump shared moves each chamber slowly: more frames a fill,
    the pump spun up before atmosphere, a smaller tube drop)."""
    est = [(share, r) for r, dt, share in runs if dt >= min_s]
    shared = [e for s, e in est if s > 1]
    return shared or [e for s, e in est]


def pooled_band(estimates):
    """(least, greatest) of a pump's one rate that fills' estimates of it support:
    their mean less and plus twice its standard error, within their slowest and
    fastest (each fill's estimate holds its readings' noise and the pump's
    pulsation; the rate is one)."""
    n = len(estimates)
    mean = sum(estimates) / n
    se = (sum((e - mean) ** 2 for e in estimates) / (n - 1)) ** 0.5 / n ** 0.5
    return max(min(estimates), mean - 2 * se), min(max(estimates), mean + 2 * se)


def channel_tables(chords, legs, stall_kpa, shape, fill_floor_kpa_s=0.0, runs=None):
    """(keys, info): the calibration keys of one channel from its telemetry chords
    (telemetry_samples', by "in" and "out"): ``fill_kpa_s``, ``fill_min_kpa_s``,
    ``vent_kpa_s``, ``fill_below_kpa_s``, ``measured_fill_kpa_s``; info: how many
    chords, the fill's estimates at atmosphere (the slowest and fastest band's) and
    the scales. `shape`: the calibration's one-leg ``vent_kpa_s``, ``fill_below_kpa_s`` and the channel's
    ``fill_min_kpa_s`` a leg, whose shape the new tables keep. fill_kpa_s is at least
    fill_floor_kpa_s (the loader's floor). Raises ValueError naming what was too little
    to measure."""
    fills = chords.get("in") or []
    vents = chords.get("out") or []
    # (a first chord's rate may be low, never high: it counts for the slowest only)
    est = [((p0 + p1) / 2, at_atmosphere(p0, p1, (p1 - p0) / r, stall_kpa) * share, first)
           for p0, p1, r, share, first in fills if 0.0 <= p0 < p1 < stall_kpa and r > 0]
    fast = [(p, e) for p, e, first in est if not first]
    whole = fill_estimates(runs or [])
    if len(whole) >= 2:
        # whole fills (fill_runs): the band their mean is known within, the chords'
        # margins
        slowest, fastest = pooled_band(whole)
        fmin = math.floor(FILL_SLOW_MARGIN * slowest * 10) / 10.0
        fmax = math.ceil(FILL_FAST_MARGIN * fastest * 10) / 10.0
    elif not fast:
        raise ValueError("no fill chord above atmosphere (does the fill reach its "
                         "maximum, or did its sensor fault stop it?)")
    else:
        # (a chord that starts as the path opens counts only in a band no other
        # reaches: a fill its sensor fault cut short)
        bands = set(int(p // 10.0) for p, _ in fast)
        slow = fast + [(p, e) for p, e, first in est if first and int(p // 10.0) not in bands]
        fmin, fmax, slowest, fastest = fill_from_atmosphere(slow, fast)
    fmax = max(fmax, fill_floor_kpa_s)       # (more cautious than measured: allowed)
    fmin = raise_fill_min(fmin, fastest, slowest)
    below = [(min(p0, p1), max(p0, p1), r * share * legs)
             for p0, p1, r, share, first in fills if min(p0, p1) < 0.0 and r > 0]
    if not below:
        raise ValueError("no fill chord below atmosphere (does the vacuum reach it?)")
    vs = [(min(p0, p1), max(p0, p1), r * share * legs)
          for p0, p1, r, share, first in vents if r > 0 and not first]
    if len(vs) < 2:
        raise ValueError("%d vacuum chords (need 2: does the vacuum reach its minimum, or "
                         "did its sensor fault stop it?)" % len(vs))
    v_k = shape_scales(vs, vent_shape(shape["vent_kpa_s"]))
    f_k = shape_scales(below, fill_shape(shape["fill_below_kpa_s"],
                                         shape["fill_min_kpa_s"], stall_kpa))
    v_lo, v_hi = scale_band(v_k)
    f_lo = scale_band(f_k)[0]
    least = int(math.ceil(fmin * legs - 1e-9))
    # (a slowest above the rate ceiling, where a strong pump fills from far below the
    # range, is held at it: a slowest lower than the chamber's is the cautious side)
    ceiling = CEILINGS["rate_kpa_s"][1]
    f_rows = [[p, min(ceiling, max(least, v))] for p, v in
              scaled_rows(shape["fill_below_kpa_s"], f_lo, 1.0)]
    # what was measured, for the loader to judge the tables by (sorx.calibration)
    lo = math.ceil(slowest * 10) / 10.0
    hi = max(math.floor(fastest * 10) / 10.0, lo + 0.1)
    keys = {"fill_kpa_s": max(fmax, hi), "fill_min_kpa_s": fmin,
            "measured_fill_kpa_s": [lo, hi],
            "vent_kpa_s": scaled_rows(shape["vent_kpa_s"], v_lo, v_hi),
            "fill_below_kpa_s": f_rows}
    info = {"chords": (len(est), len(below), len(vs)), "fill_at_atm_kpa_s": (slowest, fastest),
            "vent_scale": (v_lo, v_hi), "fill_below_scale": f_lo}
    return keys, info
