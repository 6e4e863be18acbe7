"""The board file's wdt_ms ceiling (device/board_config.WDT_MAX_MS), derived and checked.

A tick that hangs with a fill path open keeps filling until the watchdog resets the
board (every pin off), and then for the valves' delay. The worst chamber is the one
that fills fastest (the calibration's largest fill_kpa_s, falling linearly to nothing
at fill_stall_kpa), with its bound just under its limit's shut point (the fill bound
closes the path from there: sorx.safety's shut_pa). This prints, per distinct channel
rate, the time that chamber needs from its shut point to pass limit + 2 kPa, less the
valves' delay (40 ms: the part of sensor_check.lead_s that is not the reading's age)
and a tick, which the ceiling must not exceed; then the twin's worst true peak for a
hang of the ceiling (attacks5.py hang_at, every start over a fill's last 0.6 s).

  python tools/wdt_ceiling.py
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()
from sorx import calibration  # noqa: E402
from sorx.core import Core  # noqa: E402
from sorx.device import board_config  # noqa: E402

VALVE_DELAY_S = 0.04
TICK_S = 0.01


def budget_s(rate_kpa_s, stall_kpa, from_kpa, to_kpa):
    """Time a chamber filling at rate * (stall - p) / stall takes from from_kpa to to_kpa."""
    return stall_kpa / rate_kpa_s * math.log((stall_kpa - from_kpa) / (stall_kpa - to_kpa))


def main():
    cal = calibration.load()

    class Hal:
        def read_pressures_pa(self, out):
            pass

        def write_actuators(self, v, p):
            pass

    class Clock:
        def ticks_us(self):
            return 0
    core = Core(Hal(), Clock(), cal)
    s = core.safety
    worst = None
    seen = set()
    for i, c in enumerate(cal.channels):
        key = (s.fill_pa_ms[i], s.stall_pa[i], core.ctrl.limit_pa[i])
        if key in seen:
            continue
        seen.add(key)
        rate, stall, lim = key[0], key[1] / 1000.0, key[2] / 1000.0
        shut = s.shut_pa[i] / 1000.0
        t = budget_s(rate, stall, shut, lim + 2.0)
        room = t - VALVE_DELAY_S - TICK_S
        print("ch%d: fill %d kPa/s, stall %.0f kPa, limit %.0f: shut point %.2f kPa, "
              "%.0f ms to pass %.0f kPa; less the valves' delay and a tick: %.0f ms"
              % (i + 1, rate, stall, lim, shut, t * 1000, lim + 2, room * 1000))
        worst = room if worst is None else min(worst, room)
    print("ceiling: %d ms (device/board_config.WDT_MAX_MS; the derivation allows %.0f ms)"
          % (board_config.WDT_MAX_MS, worst * 1000))
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "redteam"))
    import attacks5
    attacks5.hang_at(board_config.WDT_MAX_MS / 1000.0)
    attacks5.hang_at(board_config.WDT_MAX_MS / 1000.0 + TICK_S)


if __name__ == "__main__":
    main()
