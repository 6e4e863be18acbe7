"""A fill valve stuck open on a shared pressure pump behind a sensor that lags its
chamber (a half-blocked sensor port): the pump running for another channel fills the
closed chamber unseen while its reading creeps up, and a later fill of its own would
start its bound from that reading. Judged on the twin running the board's own Firmware
by the TRUE pressure and the pins (tools/redteam/attacks8.py lag_stuck_shared and
lag_stuck_shared_sweep print the figures)."""
import pytest
from hypothesis import example, given, settings, strategies as st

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


def _shared_fill_peak(ch, other, lag_s, profile, delay_s):
    """attacks8.py lag_stuck_shared: ch's fill valve stuck open, its reading lagging
    lag_s; `other` (same pump) told 33 kPa from -20 and held, ch told 33 delay_s later.
    The worst true pressure of ch and other."""
    b = F.Bench(params=twin_params.profile(profile) if profile else None)
    b.run(0.3)
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    F.lagging_reading(b, ch, lag_s)
    b.channel(other, -20, mode=DEPRESSURIZE)
    b.run(1.5)
    b.channel(other, 33)
    b.run(delay_s)
    b.channel(ch, 33)
    for _ in range(3):
        b.channel(other, 33)
        b.run(0.8)
    return max(b.peak_kpa[ch - 1], b.peak_kpa[other - 1])


@settings(max_examples=2, deadline=None, derandomize=True)
@given(st.sampled_from([(5, 7), (7, 6), (8, 5), (6, 8)]), st.sampled_from([0.15, 0.2]),
       st.sampled_from([None, "fit"]))
@example((5, 7), 0.2, None)     # 38.4-38.7 kPa true before win_lag_pa (the sweep's worst)
@example((5, 7), 0.2, "fit")    # 38.4
def test_a_lagging_reading_on_a_shared_fill_shuts_before_its_chamber_passes(pair, lag_s, profile):
    """Both fills open at once on pump 2, ch's reading lagging 0.15-0.2 s: the lag
    passes the fill's slowest-rise window by less than it allows, and the bound,
    counted from the reading at each follow step, shut 6-7 kPa under the chamber.
    The bound stands the reading's shortfall at the window above it."""
    ch, other = pair
    assert _shared_fill_peak(ch, other, lag_s, profile, 0.0) <= LIMIT_KPA + MARGIN_KPA


def test_an_onset_longer_than_a_lag_can_hide_behind_is_refused():
    """sensor_check.onset_s 0.12-0.2 s let a reading lagging 0.2 s pass as a pump
    spinning up (38.1-40.2 kPa true, tools/spinup_lag_attack.py): refused, one line,
    in seconds; the ceiling itself is accepted."""
    from sorx import calibration as C
    for bad in (0.12, 0.2):
        with pytest.raises(C.CalibrationError) as e:
            C.load(overrides={"sensor_check": {"onset_s": bad}})
        msg = str(e.value)
        assert "\n" not in msg and "onset_s" in msg and " s" in msg, msg
    assert C.load(overrides={"sensor_check": {"onset_s": C.CEILINGS["onset_s"][1]}}).onset_s == 0.1
