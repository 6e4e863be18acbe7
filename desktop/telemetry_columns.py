"""A telemetry frame as named columns in user units: `sorx board watch`'s lines and
CSV, and teleop's CSV (one set of columns for both), and the tick budget's headroom."""
from pathlib import Path

from sorx import gaits
from sorx.core import STATE_NAMES
from sorx.pressure_control import MODE_NAMES

WATCH_FIELDS = (["ticks", "state", "gait", "segment"] +
                ["p%d_kpa" % c for c in range(1, 9)] +
                ["mode%d" % c for c in range(1, 9)] + ["fault%d" % c for c in range(1, 9)] +
                ["valves", "pumps", "link_lost", "loop_fault", "tick_us", "tick_max_us",
                 "overruns", "dropped", "nacks"])


def watch_row(t):
    """One telemetry frame as named fields in user units (kPa, names, bit strings)."""
    from sorx.firmware import LOOP_FAULT_NAMES
    from sorx.safety import FAULT_NAMES
    row = {"ticks": t["ticks"],
           "state": STATE_NAMES[t["state"]] if t["state"] < len(STATE_NAMES) else t["state"],
           "gait": gaits.GAIT_NAMES[t["gait"]] if t["gait"] < len(gaits.GAIT_NAMES) else t["gait"],
           "segment": "" if t["segment"] is None else t["segment"]}
    for c in range(8):
        p = t["pressure_pa"][c]
        row["p%d_kpa" % (c + 1)] = "" if p == -0x800000 else round(p / 1000.0, 3)
        row["mode%d" % (c + 1)] = MODE_NAMES[t["modes"][c]] if t["modes"][c] < 3 else "?"
        row["fault%d" % (c + 1)] = FAULT_NAMES[t["faults"][c]] if t["faults"][c] < len(FAULT_NAMES) else "?"
    row.update(valves="".join(str(v) for v in t["valves"]),
               pumps="".join(str(v) for v in t["pumps"]), link_lost=int(t["link_lost"]),
               loop_fault=LOOP_FAULT_NAMES[t["loop_fault"]]
               if t["loop_fault"] < len(LOOP_FAULT_NAMES) else t["loop_fault"],
               tick_us=t["tick_us"], tick_max_us=t["tick_max_us"], overruns=t["overruns"],
               dropped=t["dropped"], nacks=t["nacks"])
    return row


# the emulated-to-real-Pico factor (tools/pico_calibration.py --write): a repository's
# file, absent from an installed package, where the headroom is the board's own figure
CALIBRATION = Path(__file__).resolve().parent.parent / "tools" / "pico_calibration.json"
_factors = {}


def tick_headroom(t, tick_hz, prev=None, calibration=CALIBRATION):
    """The tick budget's headroom in a telemetry frame: (text, figures). The worst
    tick is the frame's tick_max_us (the longest of its telemetry period, on the board's own
    timer); `prev`, the frame before, gives the overruns since then. With the
    real-Pico factor file (real ms per emulated ms, its low and high), figures also
    hold what an emulated Pico's worst tick means on a real one: `real_worst_ms` and
    `real_headroom_pct` as [low, high], for the emulated board only (a real board's
    figure is already real)."""
    budget_ms = 1000.0 / tick_hz
    worst_ms = t["tick_max_us"] / 1000.0
    room_ms = budget_ms - worst_ms
    fig = {"budget_ms": budget_ms, "worst_ms": worst_ms, "headroom_ms": room_ms,
           "headroom_pct": 100.0 * room_ms / budget_ms, "overruns": t["overruns"],
           "new_overruns": None if prev is None else (t["overruns"] - prev["overruns"]) & 0xFFFF}
    text = "headroom %.1f ms (%.0f %%) of the %g ms tick (board-measured worst %.1f ms), " \
           "%d overruns" % (room_ms, fig["headroom_pct"], budget_ms, worst_ms, t["overruns"])
    if fig["new_overruns"]:
        text += " (+%d)" % fig["new_overruns"]
    f = _real_factor(calibration)
    if f is not None:
        lo, hi = worst_ms * f[0], worst_ms * f[1]
        fig.update(real_factor=list(f), real_worst_ms=[lo, hi],
                   real_headroom_pct=[100.0 * (budget_ms - hi) / budget_ms,
                                      100.0 * (budget_ms - lo) / budget_ms])
        text += "; if emulated, on a real Pico %.1f-%.1f ms: headroom %.0f-%.0f %%" % (
            lo, hi, fig["real_headroom_pct"][0], fig["real_headroom_pct"][1])
    return text, fig


def _real_factor(path):
    """(low, high) real RP2040 ms per emulated ms from the file, or None (no file, or
    not one tools/pico_calibration.py wrote)."""
    path = str(path)
    if path not in _factors:
        import json
        try:
            with open(path) as fh:
                d = json.load(fh)
            s = d["real_per_emulated"][d["estimate_group"]]   # e.g. "interpreter"
            f = (float(s["low"]), float(s["high"]))
            _factors[path] = f if 0 < f[0] <= f[1] else None
        except (OSError, ValueError, KeyError, TypeError, RecursionError):
            _factors[path] = None
    return _factors[path]
