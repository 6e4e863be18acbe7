"""Calibration as data: models, thresholds and limits, loaded from JSON on any runtime.

The shipped default (``calibration.json`` beside this file) is the paper's Table II
(polynomials) and Table III (thresholds). A file may override any part; a channel may
override its part's ``eps_kpa``, ``range_kpa`` and ``limit_kpa`` under
``"channels": {"3": {...}}``. Everything is checked when loaded, and a bad file raises
``CalibrationError`` naming the key (and the file), so a board never starts on a
half-read file.

Every number must be finite, and every one lies within a physical ceiling
(``CEILINGS``: e.g. no pressure beyond 100 kPa, so a file written in Pa is refused
rather than read as 36 MPa limits), and the sensor check within bounds that keep it
effective (docs/firmware-safety.md).
"""
import json

from ._compat import load_json
from .polynomial import PressureModel, check_leg_models
from .robot import BENDING, CHANNELS, N_CHANNELS, PART_NAMES


class CalibrationError(ValueError):
    pass


# gait_rates (optional): what one clock phase of each gait does, by body height
GAIT_RATE_KEYS = ("phase_s", "height_mm", "walk_mm_per_cycle", "left_deg_per_cycle",
                  "right_deg_per_cycle", "turn_mm_per_cycle", "inward_mm_per_cycle",
                  "measured_with")


# Every key a calibration may hold ("doc" is allowed in every object): a misspelt key
# is refused by name instead of silently leaving the default in force.
_CHANNEL_KEYS = ("eps_kpa", "range_kpa", "limit_kpa", "fill_kpa_s", "fill_stall_kpa",
                 "leak_tau_s", "fill_min_kpa_s", "vent_kpa_s", "fill_below_kpa_s",
                 "measured_fill_kpa_s", "tube_drop_kpa", "spinup_s")
_MODEL_KEYS = ("coeffs", "unit", "range_kpa", "r2", "rmse", "n", "fitted_from")
_SCHEMA = {
    "version": None, "source": None, "doc": None, "plausible_kpa": None,
    "geometry": ("body_length_mm", "body_width_mm", "l0_mm"),
    "models": {"one_w": _MODEL_KEYS, "two_w": _MODEL_KEYS, "theta": _MODEL_KEYS},
    "parts": {"extension": _CHANNEL_KEYS, "bending": _CHANNEL_KEYS},
    "channels": dict((str(c), _CHANNEL_KEYS) for c in range(1, 9)),
    "gait": ("phase_s", "height_mm", "bend_kpa", "rest_kpa", "walkable_mm"),
    "vent": ("timeout_s", "band_kpa"),
    "sensor_check": ("follow_kpa", "follow_s", "lead_s", "onset_s", "valve_s"),
    "gait_rates": GAIT_RATE_KEYS,
}

# Physical ceilings: a value outside is a mistake (a unit, a typo), never a robot.
# name -> (lo, hi); pressures in kPa, gauge (a gauge reads no lower than -101.3 kPa).
CEILINGS = {
    "pressure_kpa": (-100.0, 100.0),      # ranges, limits, setpoints, model ranges
    "eps_kpa": (0.0, 50.0),
    "plausible_kpa": (-101.3, 200.0),
    "fill_kpa_s": (1.0, 1000.0),          # worst-case fill rate from atmosphere
    # where that worst-case fill would stop (at least STALL_FLOOR_KPA); above 80 the
    # bound near the limit rises far faster than any chamber there and a healthy
    # chamber's reading "did not follow" it (the twin: 80 clean, 90-500 faulted a
    # healthy walk or teleop's chambers, tools/redteam/attacks6.py cal_edge stall500)
    "fill_stall_kpa": (1.0, 80.0),
    "length_mm": (1.0, 10000.0),
    # above the sensor's noise; at most 1.5 (with onset_s and fill_min_kpa_s at their
    # ceiling and floor: 2 kPa let a gain of 0.8 through, 39.4-41.1 kPa true;
    # tools/redteam/loosest_calibration.py)
    # and at least 1.0: a follow step is the readings' noise's reach (the twin's 0.4
    # kPa sigma: at 0.8 a healthy teleop faulted, at 0.2-0.6 every channel; 1.0 clean,
    # tools/redteam/attacks6.py cal_edge follow02)
    "follow_kpa": (1.0, 1.5),
    "follow_s": (0.05, 1.0),              # the stuck-sensor check must act within 1 s
    # the valves' and pumps' delay, a tick, the sensor's age: at least 0.06 (the twin's
    # 25 ms valves, a 10 ms tick and the reading's age; at 0-0.04 a healthy hold, walk
    # or turn faulted, 0.06 clean: tools/redteam/attacks6.py cal_edge lead0only)
    "lead_s": (0.06, 0.5),
    # from lead_s after a path opens, its reading moves at a share of its path's
    # slowest rate that grows to all of it at onset_s (a pump spinning up): longer, a
    # reading that lags or reads low passes (at 0.5 s a gain of 0.75 reached 39.1 kPa;
    # at 0.3 s a gain of 0.82, 38.4; at 0.25 s 38.7), and a reading that lags its
    # chamber 0.2 s behind a fill valve stuck open on a shared pump passes as a pump
    # spinning up (at 0.12-0.2 s: 38.1-40.2 kPa true; 0.1 s holds: 36.7,
    # tools/spinup_lag_attack.py and tools/redteam/attacks8.py lag_stuck_shared_sweep)
    "onset_s": (0.0, 0.1),
    # the valves' delay (and a tick) alone, of lead_s: the fill ledger asks a fill's
    # slowest rise of the time its path was open less this (docs/firmware-safety.md,
    # "Stepped fills on slow ticks"); shorter than the valves' delay, a healthy fill
    # falls short of it
    "valve_s": (0.02, 0.1),
    "coeff": (-1e6, 1e6),
    "rate_kpa_s": (0.0, 1000.0),          # a row of vent_kpa_s or fill_below_kpa_s
    # a closed chamber's gauge pressure falls no faster than exp(-t / leak_tau_s): the
    # twin's chambers leak so (60 s); a shorter one lets the board's bound fall faster
    # than a chamber can, so that a sensor dropping to 0 hands the next fill budget
    "leak_tau_s": (60.0, 3600.0),
    # measured by `sorx calibrate rates` (docs/robot-calibrate.md, "The tube's drop and
    # the pump's spin-up"): what a reading stands above its chamber while its pump fills
    # it through its tube (at atmosphere, alone on the pump; it falls with the flow),
    # the checks of a reading's step as a path opens or closes allowing that much: an
    # offset that walks in as a fill closes hides within it, so the ceiling keeps the
    # chamber within the limit + 2 kPa behind one (tools/priors_faults.py --hide)
    "tube_drop_kpa": (0.0, 4.0),
    # the time constant with which the channel's fill pump reaches its flow from rest:
    # the slowest fill's check asks a share of its rate growing as the pump does (the
    # twin's priors: up to 0.3 s); a lagging sensor hides in no more than it
    "spinup_s": (0.0, 0.3),
}

# Floors of the numbers the pressure safety's bound rests on: a calibration may make
# the bound more cautious, never weaker than the pneumatics can do (tools/fault_table.py
# measures them on the twin: a chamber alone on its pump fills from atmosphere at up to
# 91.5 kPa/s per leg it feeds, and the pump stalls at 70 kPa). Below them the bound rose
# too slowly and only the follow check stopped a pump (47.7-51.1 kPa true behind a
# sensor stuck at 0 or frozen, tools/redteam/cal_attacks.py).
FILL_FLOOR_KPA_S = 92.0      # per leg: a channel feeding two legs, half of it
STALL_FLOOR_KPA = 70.0
# the slowest fill alone on its pump (fill_min_kpa_s) may not be set below this per leg
# (79 % of the twin's pump, the shipped value): lower, a reading at 0.8-0.82 of the
# pressure passed for healthy (69, 0.75 of the fill's floor: 38.7 kPa true at a gain of
# 0.82 on ch8; 71.5: 35.8; 72: 34.2, with follow_kpa and onset_s at their ceilings;
# 36 let a reading at 0.7 pass)
MIN_FILL_FLOOR_KPA_S = 72.0
# ... nor below this share of its worst-case fill (fill_kpa_s): the healthy fills lie
# in [fill_min_kpa_s, fill_kpa_s], and a wider band let a reading at 0.55 of the
# pressure pass for healthy (55 kPa true with fill_min_kpa_s at 36 a leg,
# tools/redteam/attacks3.py floor_gain)
MIN_FILL_RATIO = 0.75
# measured_fill_kpa_s: [slowest, fastest], the fill at atmosphere measured on the robot
# itself, its pump alone on it (`sorx calibrate rates`). A robot is not the twin (its
# chambers larger, its pump weaker): with it, the bound rests on the robot's own
# fastest instead of the twin's floor (fill_kpa_s at least the fastest measured, and
# at least MEASURED_FILL_FLOOR_KPA_S a leg), fill_min_kpa_s at most the slowest
# measured, and the healthy band [fill_min_kpa_s, fill_kpa_s] is judged against the
# measured fastest (a fill_kpa_s raised above it, more cautious, widens no band; at
# most MEASURED_FILL_SPAN of it, or the floor)
MEASURED_FILL_FLOOR_KPA_S = 48.0   # per leg: half the twin's fill floor
MEASURED_FILL_SPAN = 1.25          # fill_kpa_s at most this times the fastest measured
# with measured_fill_kpa_s, fill_min_kpa_s at least this share of the fastest measured:
# the floor's share of the twin's fill floor (72 / 92), the same guard against a low gain
MEASURED_MIN_FILL_SHARE = MIN_FILL_FLOOR_KPA_S / FILL_FLOOR_KPA_S
# vent_kpa_s: how fast a one-leg chamber's air leaves through its vacuum path, its pump
# alone on it, at each pressure ([kpa, slowest, fastest] rows, linear between them; a
# channel feeding n legs moves 1/n of it, as fill_below_kpa_s's rows): no row's
# fastest above the fall check's 250 kPa/s (a faster one would let a reading that
# drifts down while the chamber vents pass for the chamber emptying)
VENT_MAX_KPA_S = 250.0
# Measure mode (`sorx calibrate rates`, sorx.core.Core.measure): the tables being
# measured are not checked, so the board falls back on figures that hold for any
# robot within the twin's priors (docs/robot-calibrate.md, "Measure mode"): the fill
# bound rises at MEASURE_FILL_KPA_S a leg (or the calibration's, if more) and takes a
# reading that rises faster; readings above MEASURE_LIMIT_KPA cut the fill, and
# nothing above MEASURE_MAX_KPA may be commanded. The strongest prior pump (flow 120
# into a chamber 15 % small: 163 kPa/s a leg from atmosphere) behind a sensor frozen
# at atmosphere is shut by that bound at 31.5 kPa true (a bound at 170 kPa/s shuts a
# weak pump's healthy fill as "did not follow" before it is measured).
# `sorx calibrate rates` fills to MEASURE_LOW_KPA first and higher only where that
# fill was too quick to measure (a bound at the ceiling runs far ahead of a weak
# pump's chamber, and one that reaches its shut point far above the reading is
# distrusted), and each pump's channels together to MEASURE_MAX_KPA. No check of
# measure mode tells a reading that reads low from a weak pump: MEASURE_TIME_BOUND
# holds a low gain (without it, MEASURE_MAX_KPA alone: a reading at it is its chamber
# at MEASURE_MAX_KPA / gain, a gain of 0.6 at 33.2-34.5 kPa true on the strongest
# prior pump, 0.5 at 39.8-40.1)
MEASURE_FILL_KPA_S = 120.0
MEASURE_LIMIT_KPA = 33.0
MEASURE_MAX_KPA = 20.0
MEASURE_LOW_KPA = 12.0
# With MEASURE_TIME_BOUND, a reading above atmosphere lowers no fill bound in measure
# mode: the bound counts the fill's time at MEASURE_FILL_KPA_S (a fill beside others
# on its pump at its share) from the last vent to atmosphere (a gain keeps
# atmosphere), so a fill ends where the strongest prior pump could reach the limit,
# whatever the reading: every gain from 0 to 1 is held at 34.7 kPa true or less on
# the strongest prior pump, 36.0 in fill after fill with vents below atmosphere
# between (MEASURE_LIMIT_KPA 33; at 34, 35.9 and 36.5); without it 0.10-0.55 pass
# 36, up to 62.0. Of the 60
# prior robots (tools/redteam/attacks4.py healthy 60 0 priors --only) 47 give tables
# the loader takes and 15 walk clean on them (50 and 15 without it;
# docs/robot-calibrate.md, "A sensor that reads low")
MEASURE_TIME_BOUND = 1
MAX_RATE_ROWS = 16            # (the board keeps each table in a fixed buffer)
# The rate tables' margins (sorx.desktop.path_rates makes the tables with them): a
# vent_kpa_s row holds VENT_SLOW_MARGIN of the slowest rate measured about it and
# VENT_FAST_MARGIN of the fastest, fill_min_kpa_s FILL_SLOW_MARGIN of the slowest fill
# at atmosphere.
VENT_SLOW_MARGIN = 0.7
VENT_FAST_MARGIN = 1.15
FILL_SLOW_MARGIN = 0.9
# The relief's balance (Safety's relief: a pump running with its pin low behind a fill
# valve stuck open, the chamber's vacuum path held open, its vacuum pump alone on it):
# at the limit the chamber's pump, at its rate measured (the middle of
# measured_fill_kpa_s: the balance holds for seconds, over the pump's pulsing; else
# fill_min_kpa_s / FILL_SLOW_MARGIN) falling linearly to the stall, may fill it no
# faster than its vacuum path empties it at the fastest its rows stand for (vent_kpa_s's
# fastest / VENT_FAST_MARGIN), else the relief holds it above the limit and no check
# of the board's can mend that (on the twin, ch5: 25.8 kPa true at pump_flow /
# vacuum_flow 80/35, 32.9 at 100/35, 36.2 at 110/35, 39.0 at 120/35;
# tools/redteam/attacks13.py ghost_prior_sweep). (The middle of the rows' two columns,
# or the fastest fill measured, refused the tables measured on a twin at 105/35, whose
# relief holds about 34.5 kPa.)


def check_keys(data, schema=_SCHEMA, where=""):
    """Refuse any key the schema does not name, with its dotted path."""
    if not isinstance(data, dict):
        raise CalibrationError("%s must be a JSON object" % (where or "calibration"))
    for k in data:
        path = where + "." + k if where else k
        if k == "doc":
            continue
        if isinstance(schema, dict):
            if k not in schema:
                raise CalibrationError("unknown key %s (known here: %s)"
                                       % (path, ", ".join(sorted(schema))))
            sub = schema[k]
        else:
            if k not in schema:
                raise CalibrationError("unknown key %s (known here: %s)"
                                       % (path, ", ".join(schema)))
            sub = None
        if sub is not None:
            check_keys(data[k], sub, path)


def _default_path():
    try:
        here = __file__
    except NameError:  # frozen module
        return "calibration.json"
    i = max(here.rfind("/"), here.rfind("\\"))
    return here[: i + 1] + "calibration.json"


DEFAULT_PATH = _default_path()


def _num(d, key, where, ceiling=None):
    v = d.get(key) if isinstance(d, dict) else None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v or v - v != 0:
        # v - v is NaN for an infinity (JSON's Infinity, or 1e400 read as one)
        raise CalibrationError("%s.%s must be a finite number, got %r" % (where, key, v))
    v = float(v)
    if ceiling is not None:
        lo, hi = CEILINGS[ceiling]
        if not lo <= v <= hi:
            raise CalibrationError("%s.%s = %g is outside its physical ceiling [%g, %g]%s"
                                   % (where, key, v, lo, hi,
                                      " (kPa, not Pa)" if "kpa" in ceiling else ""))
    return v


def _range(d, key, where, ceiling=None):
    v = d.get(key) if isinstance(d, dict) else None
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise CalibrationError("%s.%s must be [min, max], got %r" % (where, key, v))
    lo = _num({"min": v[0]}, "min", where + "." + key, ceiling)
    hi = _num({"max": v[1]}, "max", where + "." + key, ceiling)
    if not lo < hi:
        raise CalibrationError("%s.%s: min must be below max, got %r" % (where, key, v))
    return lo, hi


def _rows(d, key, where, cols):
    """A rate table: a list of [kpa, rate...] rows (cols numbers each), kpa strictly
    increasing, every rate in [0, 1000] kPa/s; None when the key is absent."""
    if key not in d:
        return None
    v = d[key]
    w = "%s.%s" % (where, key)
    if not isinstance(v, list) or not 2 <= len(v) <= MAX_RATE_ROWS:
        raise CalibrationError("%s must be a list of 2 to %d rows [kpa, kPa/s...], got %r"
                               % (w, MAX_RATE_ROWS, v))
    out = []
    for k, row in enumerate(v):
        if not isinstance(row, list) or len(row) != cols:
            raise CalibrationError("%s[%d] must be %d numbers [kpa, kPa/s...], got %r"
                                   % (w, k, cols, row))
        r = [_num({"kpa": row[0]}, "kpa", "%s[%d]" % (w, k), "pressure_kpa")]
        for x in row[1:]:
            r.append(_num({"kpa_s": x}, "kpa_s", "%s[%d]" % (w, k), "rate_kpa_s"))
        if out and not r[0] > out[-1][0]:
            raise CalibrationError("%s: the pressures must increase (%g then %g kPa)"
                                   % (w, out[-1][0], r[0]))
        out.append(r)
    return out


def table_at(rows, p, col):
    """Column col of a table's rows at pressure p: linear between rows, the end rows'
    beyond them."""
    if p <= rows[0][0]:
        return rows[0][col]
    for a, b in zip(rows, rows[1:]):
        if p <= b[0]:
            return a[col] + (b[col] - a[col]) * (p - a[0]) / (b[0] - a[0])
    return rows[-1][col]


def _shared(tables, rows):
    """rows, or the equal table already in `tables` (kept there)."""
    for t in tables:
        if t == rows:
            return t
    tables.append(rows)
    return rows


def _merge(base, over):
    out = dict(base)
    for k in over:
        if isinstance(over[k], dict) and isinstance(base.get(k), dict):
            out[k] = _merge(base[k], over[k])
        else:
            out[k] = over[k]
    return out


class ChannelCal:
    """One channel's numbers, in kPa and in the controller's integer Pa."""

    def __init__(self, ch, part, eps_kpa, range_kpa, limit_kpa, fill_kpa_s=100.0,
                 fill_stall_kpa=70.0, leak_tau_s=60.0, fill_min_kpa_s=0.0, vent_rows=None,
                 fill_below_rows=None, tube_drop_kpa=0.0, spinup_s=0.0):
        self.ch = ch
        self.part = part
        self.eps_kpa = eps_kpa
        self.min_kpa, self.max_kpa = range_kpa
        self.limit_kpa = limit_kpa
        self.eps_pa = int(round(eps_kpa * 1000))
        self.min_pa = int(round(self.min_kpa * 1000))
        self.max_pa = int(round(self.max_kpa * 1000))
        self.limit_pa = int(round(limit_kpa * 1000))
        # the worst-case fill, as the board's bound uses it: Pa per ms (rounded up) at
        # atmosphere, falling linearly to nothing at the stall pressure
        self.fill_kpa_s = fill_kpa_s
        self.fill_stall_kpa = fill_stall_kpa
        self.fill_pa_ms = int(fill_kpa_s) + (1 if fill_kpa_s > int(fill_kpa_s) else 0)
        self.stall_pa = int(round(fill_stall_kpa * 1000))
        self.leak_tau_s = leak_tau_s
        self.leak_tau_ms = int(round(leak_tau_s * 1000))
        # the slowest fill, its pump alone on it, at atmosphere (0: not checked), Pa
        # per ms rounded down, falling linearly to nothing at the stall pressure
        self.fill_min_kpa_s = fill_min_kpa_s
        self.fill_min_pa_ms = int(fill_min_kpa_s)
        # the rate tables in Pa and Pa per ms (slowest rounded down, fastest up), one
        # object for every channel with the same table: the vacuum path's
        # [(pa, slowest, fastest)], the fill's below atmosphere [(pa, slowest)] (None:
        # not checked)
        self.vent_rows = vent_rows
        self.fill_below_rows = fill_below_rows
        # the tube's drop at atmosphere, alone on the pump (Pa), and the fill pump's
        # spin-up time constant (us): measured, 0 when not
        self.tube_drop_kpa = tube_drop_kpa
        self.drop_pa = int(round(tube_drop_kpa * 1000))
        self.spinup_s = spinup_s
        self.spinup_us = int(round(spinup_s * 1e6))


class Calibration:
    def __init__(self, data):
        check_keys(data)
        self.data = data
        g = data.get("geometry", {})
        self.body_length_mm = _num(g, "body_length_mm", "geometry", "length_mm")
        self.body_width_mm = _num(g, "body_width_mm", "geometry", "length_mm")
        self.l0_mm = _num(g, "l0_mm", "geometry", "length_mm")
        self.models = {}
        models = data.get("models", {})
        for name in ("one_w", "two_w", "theta"):
            m = models.get(name)
            where = "models." + name
            if not isinstance(m, dict):
                raise CalibrationError("%s is missing" % where)
            coeffs = m.get("coeffs")
            if not isinstance(coeffs, list) or not coeffs:
                raise CalibrationError("%s.coeffs must be a non-empty list" % where)
            cs = [_num({"c": c}, "c", where + ".coeffs", "coeff") for c in coeffs]
            lo, hi = _range(m, "range_kpa", where, "pressure_kpa")
            self.models[name] = PressureModel(name, cs, str(m.get("unit", "")), lo, hi)
        parts = data.get("parts", {})
        chans = data.get("channels", {}) or {}
        if not isinstance(chans, dict):
            raise CalibrationError("channels must be an object keyed by channel number")
        for key in chans:
            if key != "doc" and key not in ("1", "2", "3", "4", "5", "6", "7", "8"):
                raise CalibrationError("channels: unknown channel %r (1..8)" % key)
        self.channels = []
        tables = []
        for ch in range(1, N_CHANNELS + 1):
            part = CHANNELS[ch][0]
            base = parts.get(PART_NAMES[part])
            if not isinstance(base, dict):
                raise CalibrationError("parts.%s is missing" % PART_NAMES[part])
            c = _merge(base, chans.get(str(ch), {}))
            where = "channel %d" % ch
            eps = _num(c, "eps_kpa", where, "eps_kpa")
            rng = _range(c, "range_kpa", where, "pressure_kpa")
            lim = _num(c, "limit_kpa", where, "pressure_kpa")
            fill = _num(c, "fill_kpa_s", where, "fill_kpa_s")
            stall = _num(c, "fill_stall_kpa", where, "fill_stall_kpa")
            leak = _num(c, "leak_tau_s", where, "leak_tau_s")
            fmin = _num(c, "fill_min_kpa_s", where, "fill_kpa_s") if "fill_min_kpa_s" in c \
                else 0.0
            measured = _range(c, "measured_fill_kpa_s", where, "fill_kpa_s") \
                if "measured_fill_kpa_s" in c else None
            # the floor's share of the fill's floor, of the robot's own fastest if measured
            low = MEASURED_MIN_FILL_SHARE * measured[1] if measured else \
                MIN_FILL_FLOOR_KPA_S / len(CHANNELS[ch][1])
            if fmin and fmin < low:
                raise CalibrationError("%s.fill_min_kpa_s (%g) is below %.1f kPa/s%s: the "
                                       "check of a reading that rises too slowly would not be "
                                       "effective" % (where, fmin, low, (
                                           " (%.3g of the fastest measured)"
                                           % MEASURED_MIN_FILL_SHARE) if measured else ""))
            floor = (MEASURED_FILL_FLOOR_KPA_S if measured else FILL_FLOOR_KPA_S) / \
                len(CHANNELS[ch][1])
            if fill < floor:
                raise CalibrationError("%s.fill_kpa_s (%g) is below what its chamber can fill "
                                       "(%g kPa/s, alone on its pump from atmosphere): the "
                                       "bound would rise slower than the chamber"
                                       % (where, fill, floor))
            if measured and fill < measured[1]:
                raise CalibrationError("%s.fill_kpa_s (%g) is below the fill measured on the "
                                       "robot (%g kPa/s, measured_fill_kpa_s): the bound would "
                                       "rise slower than the chamber" % (where, fill,
                                                                         measured[1]))
            if measured and fill > MEASURED_FILL_SPAN * measured[1] and fill > floor:
                raise CalibrationError("%s.fill_kpa_s (%g) is more than %g times the fastest "
                                       "fill measured (%g kPa/s, measured_fill_kpa_s): the "
                                       "band of healthy fills would be wider than measured"
                                       % (where, fill, MEASURED_FILL_SPAN, measured[1]))
            if measured and fmin > measured[0]:
                raise CalibrationError("%s.fill_min_kpa_s (%g) is above the slowest fill "
                                       "measured on the robot (%g kPa/s, measured_fill_kpa_s): "
                                       "a healthy fill would be distrusted"
                                       % (where, fmin, measured[0]))
            if stall < STALL_FLOOR_KPA:
                raise CalibrationError("%s.fill_stall_kpa (%g) is below the pump's stall (%g "
                                       "kPa): the bound would rise slower than the chamber"
                                       % (where, stall, STALL_FLOOR_KPA))
            if lim < rng[1]:
                raise CalibrationError("%s.limit_kpa must be at least the range maximum" % where)
            if not stall > lim:
                # a bound that stalls below the limit would never stop a pump
                raise CalibrationError("%s.fill_stall_kpa (%g) must be above limit_kpa (%g)"
                                       % (where, stall, lim))
            top = measured[1] if measured else fill
            if fmin and fmin < MIN_FILL_RATIO * top:
                raise CalibrationError("%s.fill_min_kpa_s (%g) is below %g of %s (%g "
                                       "kPa/s): a reading that rises that slowly is too low "
                                       "to be the chamber's" % (
                                           where, fmin, MIN_FILL_RATIO,
                                           "the fastest measured" if measured else
                                           "fill_kpa_s", top))
            if fmin > fill:
                raise CalibrationError("%s.fill_min_kpa_s (%g) must be at most fill_kpa_s (%g)"
                                       % (where, fmin, fill))
            vent = _rows(c, "vent_kpa_s", where, 3)
            legs = len(CHANNELS[ch][1])
            for p, lo, hi in vent or ():
                if lo > hi:
                    raise CalibrationError("%s.vent_kpa_s at %g kPa: the slowest (%g) must be "
                                           "at most the fastest (%g)" % (where, p, lo, hi))
                if hi <= 0:
                    raise CalibrationError("%s.vent_kpa_s at %g kPa: the fastest is 0 kPa/s "
                                           "(a vacuum path that moves no air)" % (where, p))
                if hi > VENT_MAX_KPA_S:
                    raise CalibrationError("%s.vent_kpa_s at %g kPa: the fastest (%g) is above "
                                           "%g kPa/s: a reading drifting down as it vents would "
                                           "pass for the chamber" % (where, p, hi, VENT_MAX_KPA_S))
            pump = (measured[0] + measured[1]) / 2 if measured else fmin / FILL_SLOW_MARGIN
            if vent and pump:
                # (see the relief's balance; the rows are a one-leg chamber's)
                f = pump * legs * (stall - lim) / stall
                v = table_at(vent, lim, 2) / VENT_FAST_MARGIN
                if f > v:
                    raise CalibrationError(
                        "%s: at its limit (%g kPa) its pump (%.1f kPa/s at atmosphere, %s) "
                        "fills the chamber at %.1f kPa/s, faster than its vacuum path "
                        "empties it at its fastest (%.1f, vent_kpa_s / %g): a pump running "
                        "with its pin low behind a fill valve stuck open would be held "
                        "above the limit" % (
                            where, lim, pump, "the middle of measured_fill_kpa_s" if measured
                            else "fill_min_kpa_s / %g" % FILL_SLOW_MARGIN, f / legs, v / legs,
                            VENT_FAST_MARGIN))
            below = _rows(c, "fill_below_kpa_s", where, 2)
            for p, lo in below or ():
                if p > 0:
                    raise CalibrationError("%s.fill_below_kpa_s: %g kPa is above atmosphere "
                                           "(fill_min_kpa_s holds from there)" % (where, p))
                if lo / legs < fmin:
                    raise CalibrationError("%s.fill_below_kpa_s at %g kPa (%g a leg) is below "
                                           "fill_min_kpa_s (%g): below atmosphere a chamber "
                                           "fills no slower" % (where, p, lo / legs, fmin))
            if below and not fmin:
                raise CalibrationError("%s.fill_below_kpa_s needs fill_min_kpa_s" % where)
            # (integers, one object per distinct table: a board's heap is small)
            # (the rows are a one-leg chamber's: a channel feeding n legs moves 1/n)
            vent = None if vent is None else _shared(tables, [
                (int(round(p * 1000)), int(lo / legs), -int(-hi / legs // 1))
                for p, lo, hi in vent])
            below = None if below is None else _shared(tables, [
                (int(round(p * 1000)), int(lo / legs)) for p, lo in below])
            drop = _num(c, "tube_drop_kpa", where) if "tube_drop_kpa" in c else 0.0
            spin = _num(c, "spinup_s", where) if "spinup_s" in c else 0.0
            for key, v, unit, why in (
                    ("tube_drop_kpa", drop, "kPa", "an offset that walks in as a fill closes "
                     "would hide in it (shorten or widen the tube to the chamber)"),
                    ("spinup_s", spin, "s", "a reading that lags its chamber would hide "
                     "in it")):
                lo, hi = CEILINGS[key]
                if v < lo:
                    raise CalibrationError("%s.%s (%g) must be at least %g %s"
                                           % (where, key, v, lo, unit))
                if v > hi:
                    raise CalibrationError("%s.%s (%g) is above %g %s: %s"
                                           % (where, key, v, hi, unit, why))
            self.channels.append(ChannelCal(ch, part, eps, rng, lim, fill, stall, leak,
                                            fmin, vent, below, drop, spin))
        # each extension channel's fits cut to its commandable range, made once here so
        # that a set-gait command builds no model
        self._limited = {}
        for c in self.channels:
            if c.part != BENDING:
                for name in ("one_w", "two_w"):
                    self._limited[(name, c.ch)] = self.models[name].within(c.min_kpa,
                                                                           c.max_kpa)
        gait = data.get("gait", {})
        self.phase_s = _num(gait, "phase_s", "gait")
        if not 0.1 <= self.phase_s <= 300:
            raise CalibrationError("gait.phase_s must be in [0.1, 300] s")
        self.gait_height_mm = _num(gait, "height_mm", "gait", "length_mm")
        self.bend_kpa = _num(gait, "bend_kpa", "gait", "pressure_kpa")
        self.rest_kpa = _num(gait, "rest_kpa", "gait", "pressure_kpa")
        self.walkable_mm = _range(gait, "walkable_mm", "gait", "length_mm")
        self.gait_rates = gait_rates(data.get("gait_rates"))
        # the sensors' no-reading marker lies far below the ceiling: the tick's one
        # range test catches it
        self.plausible_kpa = _range(data, "plausible_kpa", "calibration", "plausible_kpa")
        for c in self.channels:
            if not c.limit_kpa < self.plausible_kpa[1]:
                raise CalibrationError("channel %d.limit_kpa (%g) must be below plausible_kpa's "
                                       "max (%g): a reading above the limit must be believed"
                                       % (c.ch, c.limit_kpa, self.plausible_kpa[1]))
        vent = data.get("vent", {})
        self.vent_timeout_s = _num(vent, "timeout_s", "vent")
        self.vent_band_kpa = _num(vent, "band_kpa", "vent")
        if not 0.1 <= self.vent_timeout_s <= 30:
            raise CalibrationError("vent.timeout_s must be in [0.1, 30] s")
        if not 0 < self.vent_band_kpa <= 10:
            raise CalibrationError("vent.band_kpa must be in (0, 10] kPa")
        check = data.get("sensor_check", {})
        self.follow_kpa = _num(check, "follow_kpa", "sensor_check", "follow_kpa")
        self.follow_s = _num(check, "follow_s", "sensor_check", "follow_s")
        self.lead_s = _num(check, "lead_s", "sensor_check", "lead_s")
        self.onset_s = _num(check, "onset_s", "sensor_check")
        lo, hi = CEILINGS["onset_s"]
        if not lo <= self.onset_s <= hi:
            raise CalibrationError("sensor_check.onset_s = %g s is outside [%g, %g] s: a lagging "
                                   "sensor would pass as a pump spinning up" % (self.onset_s, lo, hi))
        # (optional: 0.04 s, or lead_s if less, without it)
        self.valve_s = (_num(check, "valve_s", "sensor_check") if "valve_s" in check
                        else min(0.04, self.lead_s))
        lo, hi = CEILINGS["valve_s"]
        if not lo <= self.valve_s <= min(hi, self.lead_s):
            raise CalibrationError("sensor_check.valve_s = %g s is outside [%g, %g] s (the "
                                   "valves' delay, at most lead_s)"
                                   % (self.valve_s, lo, min(hi, self.lead_s)))
        if self.onset_s < self.lead_s:
            raise CalibrationError("sensor_check.onset_s (%g s) must be at least lead_s (%g s): "
                                   "a path moves its reading no sooner than the valves' delay "
                                   "and the reading's age" % (self.onset_s, self.lead_s))
        for c in self.channels:
            checks = [("gait.rest_kpa", self.rest_kpa)]
            if c.part == BENDING:
                checks.append(("gait.bend_kpa", self.bend_kpa))
            for name, v in checks:
                if not c.min_kpa <= v <= c.max_kpa:
                    raise CalibrationError("%s = %g kPa is outside channel %d's range [%g, %g]"
                                           % (name, v, c.ch, c.min_kpa, c.max_kpa))

    def limited_model(self, name, ch):
        """Model `name` (one_w, two_w) on extension channel ch's commandable range."""
        try:
            return self._limited[(name, ch)]
        except KeyError:
            raise ValueError("no %s fit on channel %r (extension channels: 1, 3, 5, 7)"
                             % (name, ch))

    def channel(self, ch):
        if not 1 <= ch <= N_CHANNELS:
            raise ValueError("channel %r is not 1..8" % (ch,))
        return self.channels[ch - 1]


def gait_rates(d):
    """The optional gait_rates section, checked: None, or a dict of equal-length lists
    (heights strictly increasing, every figure finite; speeds >= 0) and phase_s."""
    if d is None:
        return None
    where = "gait_rates"
    out = {"phase_s": _num(d, "phase_s", where)}
    if not 0.1 <= out["phase_s"] <= 300:
        raise CalibrationError("gait_rates.phase_s must be in [0.1, 300] s")
    n = None
    for k in GAIT_RATE_KEYS[1:7]:
        v = d.get(k)
        if v is None and k == "inward_mm_per_cycle":     # optional: no drift
            continue
        if not isinstance(v, list) or not v:
            raise CalibrationError("gait_rates.%s must be a list of numbers, one per "
                                   "height" % k)
        vals = []
        for x in v:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or x != x or \
                    x in (float("inf"), float("-inf")):
                raise CalibrationError("gait_rates.%s: %r is not a finite number" % (k, x))
            vals.append(float(x))
        if n is None:
            n = len(vals)
        elif len(vals) != n:
            raise CalibrationError("gait_rates.%s has %d values, height_mm %d"
                                   % (k, len(vals), n))
        out[k] = vals
    h = out["height_mm"]
    for a, b in zip(h, h[1:]):
        if not b > a:
            raise CalibrationError("gait_rates.height_mm must increase (%g then %g)" % (a, b))
    for k in ("walk_mm_per_cycle", "turn_mm_per_cycle"):
        if min(out[k]) < 0:
            raise CalibrationError("gait_rates.%s must be >= 0" % k)
    out["measured_with"] = d.get("measured_with")
    return out


def load(path=None, overrides=None):
    """The calibration in `path` (default: the shipped Table II), merged over the default."""
    with open(DEFAULT_PATH) as f:
        data = json.load(f)
    if path is not None:
        try:
            with open(path) as f:
                over = load_json(f)
        except ValueError as e:           # OverflowError is one (a number JSON cannot hold)
            raise CalibrationError("%s is not valid JSON: %s" % (path, e))
        except RuntimeError:              # RecursionError (CPython), MicroPython's own
            raise CalibrationError("%s is not a calibration: its JSON nests too deep" % path)
        if not isinstance(over, dict):
            raise CalibrationError("%s must hold a JSON object" % path)
        try:
            check_keys(over)
        except CalibrationError as e:
            raise CalibrationError("%s: %s" % (path, e))
        data = _merge(data, over)
    if overrides:
        data = _merge(data, overrides)
    try:                              # every error names the file it came from
        cal = Calibration(data)
        check_leg_models(cal.models)
    except (CalibrationError, ValueError) as e:
        raise CalibrationError(str(e) if path is None else "%s: %s" % (path, e))
    return cal
