"""A fill valve stuck open on a shared pressure pump behind a sensor that lags its
chamber (a half-blocked sensor port): the pump running for another channel fills the
closed chamber unseen while its reading creeps up, and a later fill of its own would
start its bound from that reading. Judged on the twin running the board's own Firmware
by the TRUE pressure and the pins (tools/redteam/attacks8.py lag_stuck_shared and
lag_stuck_shared_sweep print the figures)."""
import pytest

from sorx.pressure_control import DEPRESSURIZE
from sorx.safety import FAULT_SENSOR
from sorx.sim2d import faults as F
from sorx.sim2d import params as twin_params

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


@pytest.mark.parametrize("ch, other, profile", [(5, 7, "fit"), (8, 5, None)])
def test_a_closed_chamber_rising_on_a_pump_run_for_another_is_relieved(ch, other, profile):
    """ch's fill valve stuck open, its reading lagging 0.3 s; `other` (same pump 2)
    told 33 kPa from -20 and held there, ch told 33 kPa 0.3 s later: ch's reading rose
    3 kPa with its paths closed (a rise of up to 10.6 kPa passed), its fill's bound
    started from that reading 7 kPa under the chamber and shut at 41.5 kPa true (ch5,
    fit profile) / 41.1 (ch8, default). The rise now latches SENSOR, relieves ch and
    blocks pump 2 before ch's fill opens."""
    b = F.Bench(params=twin_params.profile(profile) if profile else None)
    b.run(0.3)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    F.lagging_reading(b, ch, 0.3)
    b.channel(other, -20, mode=DEPRESSURIZE)
    b.run(1.5)
    b.channel(other, 33)
    b.run(0.3)
    b.channel(ch, 33)
    pl, safety = b.plant, b.tw.core.safety
    pump, fill = pl.pump_in[ch - 1], pl.valve_in[ch - 1]
    latched, pins = None, []
    for k in range(150):
        if k % 50 == 0:
            b.channel(other, 33)                # (teleop holds it)
        b.run(0.01)
        if latched is None and safety.fault[ch - 1]:
            latched = k
        if latched is not None:
            pins.append((pl.pumps[pump], pl.valves[fill]))
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    assert safety.fault[ch - 1] == FAULT_SENSOR
    # from the tick after the fault: pump 2 off (blocked) for the relief, ch's own fill
    # valve never opened again
    assert not any(p for p, _ in pins[1:20]), pins[:20]
    assert not any(v for _, v in pins), pins
