"""A sensor that reads a constant from power-on (never seen to move) behind a pump that
runs with its pin low and the chamber's fill valve stuck open: the other channels'
sensors moving with their noise show the board's ADC live, and the standing reading is
probed (sorx.safety's _STILL_NZ). Judged on the twin by the TRUE pressure
(tools/redteam/attacks14.py one const 5 0.25 idle 0 15 0 1 ghost_stuck 5 0 prints it)."""
from sorx.sim2d import faults as F

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def test_a_constant_from_power_on_behind_a_ghost_pump_is_probed():
    """ch5 reads 0 kPa from power-on, the pump and valve from power-on, the robot idle
    (before: 69.0 kPa true, no fault; 66.8 within these 3 s)."""
    b = F.Bench()
    b.hal.override_pa[4] = 0
    F.ghost_pump(b, 5, stuck=True)
    b.mark_fault()
    b.run(3.0)
    assert max(b.peak_kpa) <= LIMIT_KPA + MARGIN_KPA, (b.peak_kpa, b.core.safety.fault[4])
