"""The calibration's tube_drop_kpa and spinup_s (docs/robot-calibrate.md, "The tube's
drop and the pump's spin-up"): a healthy robot whose tubes drop or whose pumps spin up
walks clean on them, the loader refuses values past their ceilings in one line, an
offset that walks in as a fill closes stays within the limit + 2 kPa behind the
allowance, and the per-tick paths allocate nothing. Judged by the twin's true pressure
and the faults the board latches."""
import pytest
from hypothesis import given, settings, strategies as st

import mpy
from sorx import calibration, gaits, protocol as P
from sorx.desktop import rate_calibration as RC
from sorx.sim2d.faults import Bench


def _cal(**per_channel):
    return calibration.load(None, {"channels": dict(
        (str(c), dict(per_channel)) for c in range(1, 9))})


def _walk(params, cal, run_s=12.0, seed=0):
    b = Bench(seed=seed, cal=cal, params=params)
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)
    b.run(run_s)
    return list(b.core.safety.fault), max(b.peak_kpa)


@pytest.mark.parametrize("over, says", [
    ({"tube_drop_kpa": 6.3}, "channel 1.tube_drop_kpa (6.3) is above 4 kPa: an offset"),
    ({"tube_drop_kpa": -1}, "channel 1.tube_drop_kpa (-1) must be at least 0 kPa"),
    ({"spinup_s": 0.5}, "channel 1.spinup_s (0.5) is above 0.3 s: a reading that lags"),
    ({"spinup_s": float("inf")}, "channel 1.spinup_s must be a finite number"),
    ({"tube_drop_kpa": "2"}, "channel 1.tube_drop_kpa must be a finite number"),
])
def test_the_loader_refuses_a_drop_or_spin_up_past_its_ceiling_in_one_line(over, says):
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(None, {"channels": {"1": over}})
    assert str(e.value).startswith(says) and "\n" not in str(e.value)


def test_tubes_dropping_4_kpa_walk_clean_on_their_drop():
    """The twin's tubes dropping 4 kPa at the pump's free flow: the shipped checks
    latch a false sensor fault (the reading steps up by the drop as a fill opens,
    down as it closes); with tube_drop_kpa 4 the walk goes on."""
    params = {"tube_drop_kpa": 4.0}
    faults, _ = _walk(params, None)
    assert any(faults)
    faults, peak = _walk(params, _cal(tube_drop_kpa=4.0))
    assert not any(faults) and peak > 25.0


def test_pumps_that_spin_up_walk_clean_on_their_spin_up(tau=0.3):
    """Pumps reaching their flow with a time constant of 0.3 s: the slowest
    fill's check latches a false sensor fault as a gait's fill opens on its pump at
    rest; with spinup_s at the pumps' it asks the share the pump has reached."""
    params = {"pump_spinup_s": tau}
    faults, _ = _walk(params, None)
    assert any(faults)
    faults, peak = _walk(params, _cal(spinup_s=tau))
    assert not any(faults) and peak > 25.0


@settings(max_examples=6, deadline=None, derandomize=True)
@given(ch=st.sampled_from([1, 3, 5, 7]), off_kpa=st.floats(0.5, 6.0),
       drop_kpa=st.floats(0.0, 4.0))
def test_an_offset_that_walks_in_as_a_fill_closes_stays_within_the_limit(ch, off_kpa,
                                                                         drop_kpa):
    """Tubes dropping drop_kpa, calibrated so: ch told 20 kPa, its sensor gains an
    offset of -off_kpa as the fill closes (it passes for the tube's drop), then told
    33 kPa: the true peak stays at or below the limit + 2 kPa."""
    b = Bench(seed=0, cal=_cal(tube_drop_kpa=round(drop_kpa, 2)),
              params={"tube_drop_kpa": drop_kpa})
    vin = b.core.ctrl.valve_in[ch - 1]
    b.channel(ch, 20.0)
    was = 0
    for _ in range(400):
        b.run(0.01)
        if was and not b.core.ctrl.valves[vin]:
            break
        was = b.core.ctrl.valves[vin]
    b.distort("offset", ch, -off_kpa)
    b.run(0.3)
    b.channel(ch, 33.0)
    b.run(3.0)
    assert max(b.peak_kpa) <= 38.0


def _frame(t, p_pa, fill_open, want_pa=12000):
    valves = [0] * 16
    pumps = [0] * 6
    if fill_open:
        valves[8] = 1               # ch5's fill valve, on pump 2
        pumps[2] = 1
    return {"ticks": t, "pressure_pa": [0, 0, 0, 0, p_pa, 0, 0, 0], "valves": valves,
            "pumps": pumps, "faults": [0] * 8, "modes": [0, 0, 0, 0, 1, 0, 0, 0],
            "desired_pa": [0, 0, 0, 0, want_pa, 0, 0, 0]}


def test_calibrate_rates_reads_the_drop_off_a_fills_close():
    """Each fill alone: its last open frame less the chamber at rest, scaled to
    atmosphere (the drop falls with the flow to nothing at the stall); the second
    largest figure (one reading's noise is no drop)."""
    frames, t = [], 0
    for last, rest in ((9000, 6000), (9500, 6000), (14000, 6000), (8000, 6000)):
        for p, on in ((-5000, 1), (last, 1), (rest, 0), (rest, 0), (rest, 0), (rest, 0)):
            frames.append(_frame(t, p, on))
            t += 10
    d = RC.tube_drops(frames, calibration.load())
    stall = calibration.load().channel(5).fill_stall_kpa
    assert set(d) == {5}
    assert d[5] == pytest.approx(3.5 * stall / (stall - 6.0))



@pytest.mark.micropython
def test_the_drop_and_spin_up_ticks_allocate_nothing_under_heap_lock():
    """A walk on a calibration with every channel's tube_drop_kpa and spinup_s set:
    its ticks (the pumps' spin-up, the drop in a fill's bounds) under heap_lock."""
    import test_micropython as TM
    code = TM.TICK_LOOP.replace(
        "core = Core(hal, clock, command_timeout_ms=500)",
        "from sorx import calibration\n"
        "cal = calibration.load(None, {'channels': dict((str(c), {'tube_drop_kpa': 3.0, "
        "'spinup_s': 0.2}) for c in range(1, 9))})\n"
        "core = Core(hal, clock, cal=cal, command_timeout_ms=500)\n"
        "assert core.safety.any_spin and core.safety.any_drop")
    out, _ = mpy.run(code.replace("N_TICKS", "300").replace("STEP_US", "10000"),
                     fuel=3_000_000_000)
    ticks = int(out.split()[0])
    assert ticks == 310
