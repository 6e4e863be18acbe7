"""A healthy robot whose sensor is as noisy as the twin's prior allows (0.6 kPa, one
sigma) runs the paper's step response without a fault: the shut chamber's slow-rise
check (sorx.safety's ema_pa) allows a rise that grows with the readings' own noise
(nz_pa). With a follow step alone, on the board's schedule (a fresh reading every 4th
tick), seed 4's 30 kPa hold read its mean 1.51 kPa above its lowest and latched SENSOR
(python tools/noise_hold.py prints the figures)."""
import pytest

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
