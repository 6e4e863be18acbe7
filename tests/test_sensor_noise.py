"""A healthy robot whose sensor is as noisy as the twin's prior allows (0.6 kPa, one
sigma) runs the paper's step response without a fault: the shut chamber's slow-rise
check (sorx.safety's ema_pa) allows a rise that grows with the readings' own noise
(nz_pa). With a follow step alone, on the board's schedule (a fresh reading every 4th
tick), seed 4's 30 kPa hold read its mean 1.51 kPa above its lowest and latched SENSOR
(python tools/noise_hold.py prints the figures)."""
import pytest
from hypothesis import given, settings, strategies as st

from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.sim2d import experiments
from sorx.sim2d import params as twin_params
from sorx.sim2d.twin import Twin

NOISE_KPA = 0.6          # the prior's edge (sim2d/params.py PRIORS)
LIMIT_KPA = 38.0         # issue #21's bound, true pressure


def _step_response(seed, profile=None):
    """The step response's schedule (sorx.sim2d.experiments) on ch7: the reasons of
    the steps, the twin's highest true pressure on any chamber (kPa), the twin."""
    tw = Twin(seed=seed, params=twin_params.make({"sensor_noise_kpa": NOISE_KPA}, profile))
    ticks = int(round(experiments.STEP_S * 1e6 / tw.tick_us))
    reasons, top, prev = [], 0.0, 0.0
    for d in experiments.STEPS_KPA:
        reasons.append(tw.core.set_channel(7, PRESSURIZE if d > prev else DEPRESSURIZE,
                                           int(round(d * 1000))))
        prev = d
        for _ in range(ticks):
            tw.step()
            p = max(tw.plant.pressure_kpa)
            if p > top:
                top = p
    return reasons, top, tw


@pytest.mark.parametrize("seed,profile", [(0, None), (1, None), (2, None), (3, None),
                                          (4, None), (4, "first")])
def test_a_healthy_robot_at_the_noise_priors_edge_runs_its_step_response(seed, profile):
    reasons, top, tw = _step_response(seed, profile)
    assert reasons == [0] * len(experiments.STEPS_KPA)     # no step refused
    assert list(tw.core.safety.fault) == [0] * 8            # no fault latched
    assert tw.core.safety.reliefs == 0 and tw.core.trips == 0
    assert top <= LIMIT_KPA
    assert top > 25.0                                       # (it did fill: 30 kPa told)


def _top_ups(nz_pa, gain, noise_pa, seed, fills=60, p_kpa=28.0, rise=1.2):
    """Channel 7's slowest-rise window (sorx.safety) over `fills` short top-ups in a
    row near p_kpa (three window ticks each, the lead carried from one to the next:
    win_c), its chamber rising at `rise` times the slowest fill, its reading gain x the
    chamber plus gaussian noise (noise_pa, one sigma), its shut chamber's measured
    noise nz_pa: the first fill whose window judged the reading short (or None)."""
    import random
    from sorx import calibration
    from sorx.pressure_control import PressureController
    from sorx.safety import Safety
    cal = calibration.load()
    chs = cal.channels
    s = Safety(cal, PressureController([c.eps_pa for c in chs], [c.limit_pa for c in chs],
                                       follow_pa=int(round(cal.follow_kpa * 1000))))
    i, j, dt = 6, s.ctrl.pump_in[6], 10000
    s.dt_us = dt
    s.nz_pa[i] = nz_pa
    rng = random.Random(seed)
    p = p_kpa * 1000.0
    for n in range(fills):
        s.win_us[i] = s.onset_us
        s.win_sh_us[i] = 0
        s._win_begin(i, int(gain * p + rng.gauss(0, noise_pa)), dt, 1, j)
        for _ in range(3):
            p += rise * s._win_rate(i, int(p), dt, 1)
            if s._win_step(i, int(gain * p + rng.gauss(0, noise_pa)), dt, 1, j) < 0:
                return n
        p -= 3 * rise * s._win_rate(i, int(p), dt, 1)     # (its leak until the next)
    return None


def test_a_noisy_sensor_s_short_top_ups_keep_their_carried_lead():
    """The lead a window carries to the next fill (win_c) is one reading's, and a top-up
    three ticks long cannot show the lead it gained: at 0.4 kPa of noise (the twin's
    profile `first`) the carried lead, clipped at two follow steps above and kept where
    the noise took it below, walked down top-up by top-up and latched SENSOR on a
    healthy chamber (red team 11's extension test on `first`, 2 of 16; here 16 of 100
    draws without the allowance). The noise beyond a quiet sensor's (nz_pa) is
    allowed for in the lead carried."""
    assert sum(_top_ups(450, 1.0, 400, seed, 40) is not None for seed in range(40)) <= 1


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10 ** 6))
def test_a_low_gain_is_caught_through_the_noise_s_allowance(seed):
    """A reading 0.7 of its chamber is caught on its short top-ups, on a quiet sensor
    (whose carried lead has no allowance) and on one at 0.4 kPa of noise."""
    assert _top_ups(230, 0.7, 200, seed) is not None
    assert _top_ups(450, 0.7, 400, seed) is not None
