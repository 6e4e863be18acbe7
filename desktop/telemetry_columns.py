"""A telemetry frame as named columns in user units: `sorx board watch`'s lines and
CSV, and teleop's CSV (one set of columns for both)."""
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
