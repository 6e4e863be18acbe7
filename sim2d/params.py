"""Every parameter of the twin, in one place, each with where its value comes from.

Values marked *paper* are the paper's; *fitted* ones (the ``fit_lift`` profile, PROFILES) were
identified by staged sweeps against part of the paper's figures on the board's
sensing schedule (``tools/fit_twin.py``, each within its PRIORS range; docs/twin.md
lists which figures were fitted and which are predicted); *calibrated* were tuned so
that the twin reproduces a figure the paper measured (the target is named); *assumed*
are plausible values for hardware of this kind that the paper does not give, chosen
once and left alone. ``tools/calibrate_twin.py`` prints the figures the calibrated
ones aim at (``--profile first``: the twin's before its fit), and how far the twin is
from each.
"""

DEFAULTS = {
    # ---- timing
    "tick_hz": 100,              # the board's tick rate (firmware default)
    "physics_hz": 50,            # assumed: walking is quasi-static at a 6.6 s phase
    # ---- pneumatics (units: kPa, s; flow in units of the single chamber's stiff
    #      capacity per second, so flow / capacity is a pressure rate in kPa/s)
    "pump_flow": 80.0,           # calibrated: a tripod extends within a quarter phase
                                 # (E1+E3, two legs, from atmosphere to 20 kPa: 0.6 s of
                                 # the 1.65 s; a single chamber rises ~57 kPa/s at 20 kPa)
    "pump_stall_kpa": 70.0,      # assumed: small diaphragm pump's dead-head pressure
    "vacuum_flow": 35.0,         # calibrated: fast negative pressures (paper, Fig. 9)
    "vacuum_stall_kpa": 60.0,    # assumed: diaphragm pump's best vacuum
    "pump_boost_max": 1.5,       # assumed: flow gain when the pump runs 'downhill'
    "capacity_stiff": 1.0,       # capacity of an inflated chamber (by definition)
    "capacity_min": 0.15,        # calibrated: near its minimum volume the chamber is
                                 # ~7x stiffer, so negative pressures move fast (paper)
    "capacity_knee_kpa": -5.0,   # assumed: where the chamber reaches its minimum volume
    "capacity_width_kpa": 3.0,   # assumed: how sharp that knee is
    "leak_tau_s": 60.0,          # assumed: slow leak to atmosphere through closed valves
    "valve_delay_s": 0.02,       # fitted (PRIORS: 10-30 ms solenoid switching)
    # the physics below is fitted (profile "first": the twin without it)
    "tube_drop_kpa": 0.5,        # fitted: the tubing's pressure drop at the pump's free
                                 # flow; the board's sensor reads the chamber plus the
                                 # drop of the flow in the tube, and the pump works
                                 # against it (the board stands beside the robot)
    "pump_ripple": 0.2,          # fitted: a diaphragm pump's pulsation, the fraction its
                                 # flow swings about its mean ...
    "pump_pulse_kpa": 0.0,       # off: the pump's beat as the board's sensor sees it
                                 # (amplitude at free flow, in proportion to the flow):
                                 # the manifold at the board pulses, the chamber's
                                 # volume behind the tube smooths it (its fill does not)
    "pump_ripple_hz": 7.0,       # ... at this rate (as the 100 Hz sensor samples it)
    "pump_spinup_s": 0.0,        # off (the fit's too: 0.2 s fails the board's sensor
                                 # check on its schedule): a pump switched on reaches
                                 # its flow with this time constant (a small DC
                                 # diaphragm pump: 0.1-0.5 s)
    "sensor_noise_kpa": 0.2,     # fitted: gauge sensor + op-amp noise, 1 sigma
    "adc_bits": 12,              # assumed: 12-bit ADC ...
    "adc_span_kpa": (-100.0, 100.0),  # ... over the sensor's span
    "sensor_board": "pico_ads1115",  # the board (device/boards) whose sampling schedule
                                 # the twin reads its chambers through: the Pico's
                                 # (2 ADS1115s: each channel every 4th tick, a tick
                                 # late); None (profile "every_tick_sensing"): every
                                 # channel every tick
    # ---- legs
    "extension_tau_s": 0.25,     # assumed: lag of the leg length behind its pressure
    "extension_lift_tau_s": 0.52,  # fitted on the position test's h1 (profile
                                 # "fit": extension_tau_s's 0.25): the lag of a stance
                                 # leg extending, which lifts the body's weight (the
                                 # legs are >80 % of the robot's weight, paper;
                                 # falling, the weight helps)
    "bending_tau_s": 0.20,       # assumed: lag of the bending angle behind its pressure
    "extension_hysteresis_mm": 0.0,  # off (the fit's too): the soft
                                 # chamber's play: its length moves only once the fit's
                                 # length has moved this far (rising and falling
                                 # branches this far apart)
    "contact_band_mm": 1.5,      # assumed: feet this close to the third lowest share the load
    "support_pose": True,        # the body's measured height and roll: the plane of the
                                 # three feet it rests on (the feet's lower hull under
                                 # its centre, sim2d.support); False (profile "first"):
                                 # the stance tripod's plane, else the stance legs' mean
                                 # extent with no roll (three feet on one side "hold" it)
    "stride_gain": 4.2,          # calibrated: 24.5 mm/s at the 6.6 s phase (paper);
                                 # the rigid-link model underestimates the soft leg's stride
    "leg_stride_spread": 0.03,   # assumed: hand-made soft legs differ by a few percent
                                 # (1 sigma, drawn per robot from the seed); the paper's
                                 # robot drifted off a straight line after 1.2 m
    "leg_length_spread_mm": 0.0,  # off: hand-made legs differ in length, each leg's
                                 # offset from the calibration's fit (1 sigma, drawn per
                                 # robot from the seed); the feedforward does not know it
    "side_stride_bias": 0.0,     # off (the fit's too): the robot's asymmetry,
                                 # the right legs' stroke this fraction longer and the
                                 # left legs' shorter
                                 # (the paper's robot drifted left and turned right
                                 # after 1.2 m of its straight line)
    "passive_bend": 0.0,         # off (fitted: profile "fit_bend"). An unactuated
                                 # stance leg bends passively under the body's weight
                                 # (paper, turning section: leg 5) by this fraction of
                                 # its actuated tripod mates' angle; the turn's ~10 deg
                                 # per cycle comes from leg_lateral_stiffness_n_m
    # ---- body (pymunk, SI units)
    "body_mass_kg": 0.15,        # assumed: the frame; the legs are >80 % of the weight (paper)
    "foot_mass_kg": 0.08,        # assumed: one soft leg (six of them: 0.48 kg)
    "friction": 0.8,             # assumed: silicone foot on a lab floor; a stance foot
                                 # slips when its springs pull harder (foot slip)
    "swing_drag_n": 0.01,        # assumed: a lifted foot barely touches the ground
    "leg_stiffness_n_m": 200.0,  # assumed: fore-aft stiffness of a pressurized soft leg
    "leg_damping_n_s_m": 4.0,    # assumed: well damped with the leg's mass
    "leg_lateral_stiffness_n_m": 42.0,  # calibrated: sideways stiffness; sets how much
                                        # of a turn's stroke difference becomes yaw (10 deg)
                                        # (profile "fit", the leg's lift lag at 0.25 s: 39)
    "leg_lateral_damping_n_s_m": 1.0,
    "solver_iterations": 10,
    # ---- motion capture
    "mocap_hz": 100.0,           # paper: OptiTrack at 100 Hz
    "mocap_noise_mm": 0.3,       # assumed: 12-camera OptiTrack marker noise
    "mocap_yaw_noise_rad": 0.002,
    "mocap_latency_s": 0.01,     # assumed
    "mocap_dropout": 0.0,        # probability a frame is lost
}


# The physics the paper's text names that a first twin leaves out, each with the range a
# fit may search (its prior: what hardware of this kind can plausibly have). The paper
# names: tubing and valves (the board stands beside the robot; "significant delays
# when transitioning between actuation modes"), gauge sensors on an op-amp and the
# Nano's ADC, diaphragm pumps, feet on a lab floor (slip), soft chambers (play between
# the rising and falling branches) and "asymmetries" of the legs (Sec. III).
PRIORS = {
    "tube_drop_kpa": (0.0, 10.0),           # tubing: drop at the pump's free flow
    "valve_delay_s": (0.01, 0.03),          # valves: solenoid switching (at most the
                                            # calibration's lead_s less a tick)
    "pump_spinup_s": (0.0, 0.3),            # pumps: the delay of a mode change (slower
                                            # fails the board's sensor check in a gait)
    "sensor_noise_kpa": (0.1, 0.6),         # sensor noise, 1 sigma (the board's sensor
                                            # check, follow_kpa, refuses more)
    "adc_bits": (10, 12),                   # sensor resolution: 10-bit Nano ADC .. 12-bit
    "pump_ripple": (0.0, 0.5),              # pump pulsation, fraction of the flow
    "pump_ripple_hz": (5.0, 50.0),
    "pump_pulse_kpa": (0.0, 3.0),           # pump pulsation at the board's sensor
    "pump_flow": (30.0, 120.0),             # pump: free flow (a quarter-phase fill at most)
    "friction": (0.3, 1.0),                 # foot slip: the grip a stance foot has
    "extension_hysteresis_mm": (0.0, 4.0),  # leg hysteresis
    "extension_tau_s": (0.1, 0.6),          # the leg's lag behind its pressure (the
                                            # paper's "delays" in position control; no
                                            # fitted row moves with it: not fitted)
    "side_stride_bias": (-0.03, 0.03),      # asymmetry: right vs left stroke
    "leg_stride_spread": (0.0, 0.05),       # asymmetry: leg to leg, per robot (seed)
    "passive_bend": (0.0, 0.5),             # leg 5 bends passively in turns (paper)
    "extension_lift_tau_s": (0.1, 1.0),     # a stance leg extending lifts the body's
                                            # weight (the legs are >80 % of it, paper)
    "leg_length_spread_mm": (0.0, 4.0),     # hand-made legs' lengths, 1 sigma (a few
                                            # percent of a 120-130 mm leg)
}

# Named robots: each is DEFAULTS with these values. "fit_lift" (the DEFAULTS): "fit"
# with a stance leg's lag extending (extension_lift_tau_s) fitted on h1, below. "fit":
# the pneumatics fitted to part of the paper's figures on the board's schedule by
# tools/fit_twin.py (docs/twin.md: which were fitted, which predicted;
# examples/fit_twin/fit.json), its tube drop and pulsation held to what lets the board
# walk the paper's runs without a false sensor fault (tools/twin_gaps.py
# --default-check; the sweeps' 2 kPa and 0.4 latch one on most line runs); its legs
# and feet are first's (the fitted passive bend and grip moved no fitted row beyond a
# seed's noise and turn the gait the planners' rates describe: profile "fit_bend").
# "first": the twin before the fit, kept by name (tests of a mechanism whose bound
# leaves out a tube or a pulsing pump name it).
_FIRST_PHYSICS = {"valve_delay_s": 0.025, "tube_drop_kpa": 0.0, "pump_ripple": 0.0,
                  "pump_spinup_s": 0.0, "sensor_noise_kpa": 0.4, "adc_bits": 12,
                  "side_stride_bias": 0.0, "friction": 0.8, "passive_bend": 0.0,
                  "extension_hysteresis_mm": 0.0, "leg_stride_spread": 0.03,
                  "pump_pulse_kpa": 0.0, "support_pose": False}
PROFILES = {
    # the fitted pneumatics, sensing on the board's schedule (docs/twin.md), the legs
    # first's (a stance leg extending as fast as it falls): the default before fit_lift
    "fit": {"tube_drop_kpa": 0.5, "pump_spinup_s": 0.0, "valve_delay_s": 0.02,
            "pump_ripple": 0.2, "sensor_noise_kpa": 0.2, "adc_bits": 12, "friction": 0.8,
            "passive_bend": 0.0, "side_stride_bias": 0.0, "extension_hysteresis_mm": 0.0,
            "leg_stride_spread": 0.03, "pump_pulse_kpa": 0.0, "stride_gain": 4.2,
            "extension_lift_tau_s": 0.25, "leg_lateral_stiffness_n_m": 39.0,
            "sensor_board": "pico_ads1115"},
    # the fit with the legs' fitted passive bend, grip and spread, its gains calibrated
    # again (a gait the shipped gait_rates do not describe: docs/twin.md)
    "fit_bend": {"tube_drop_kpa": 0.5, "pump_spinup_s": 0.0, "valve_delay_s": 0.02,
                 "pump_ripple": 0.2, "sensor_noise_kpa": 0.2, "adc_bits": 12,
                 "friction": 1.0, "passive_bend": 0.3, "side_stride_bias": 0.0,
                 "extension_hysteresis_mm": 0.0, "leg_stride_spread": 0.02,
                 "pump_pulse_kpa": 0.0, "stride_gain": 4.22, "extension_lift_tau_s": 0.25,
                 "leg_lateral_stiffness_n_m": 44.0, "sensor_board": "pico_ads1115"},
    # the fit with the leg's lag fitted on the var-height run's peaks h2 (at its
    # prior's edge) and the lateral stiffness fitted again to the turn beside it; h1,
    # phi, d1, d2 and d3 predicted (docs/twin.md; the shipped gait_rates are not
    # measured on its legs)
    "fit_lag": {"tube_drop_kpa": 0.5, "pump_spinup_s": 0.0, "valve_delay_s": 0.02,
                "pump_ripple": 0.2, "sensor_noise_kpa": 0.2, "adc_bits": 12,
                "friction": 0.8, "passive_bend": 0.0, "side_stride_bias": 0.0,
                "extension_hysteresis_mm": 0.0, "leg_stride_spread": 0.03,
                "pump_pulse_kpa": 0.0, "stride_gain": 4.2, "extension_tau_s": 0.6,
                "extension_lift_tau_s": 0.6, "leg_lateral_stiffness_n_m": 47.0,
                "sensor_board": "pico_ads1115"},
    # the fit with two mechanisms of the legs fitted on the var-height run's peaks h2
    # (mean and spread) and the line's d1 (tools/fit_twin.py --legs,
    # examples/fit_twin/fit_legs.json): a stance leg extending lags lifting the body's weight
    # (extension_lift_tau_s) and hand-made legs differ in length (leg_length_spread_mm),
    # the lateral stiffness fitted again to the turn beside them; h1, phi, d1, d2 and
    # d3 predicted (docs/twin.md; the shipped gait_rates are not measured on its legs)
    "fit_legs": {"tube_drop_kpa": 0.5, "pump_spinup_s": 0.0, "valve_delay_s": 0.02,
                 "pump_ripple": 0.2, "sensor_noise_kpa": 0.2, "adc_bits": 12,
                 "friction": 0.8, "passive_bend": 0.0, "side_stride_bias": 0.0,
                 "extension_hysteresis_mm": 0.0, "leg_stride_spread": 0.03,
                 "pump_pulse_kpa": 0.0, "stride_gain": 4.237, "extension_lift_tau_s": 0.6,
                 "leg_length_spread_mm": 2.0, "leg_lateral_stiffness_n_m": 47.6,
                 "sensor_board": "pico_ads1115"},
    # the fit with a stance leg extending lagging the body's weight
    # (extension_lift_tau_s), fitted on the position test's height h1 (its mean's sign
    # and size: 0.25 s errs high, +0.50 mm; 0.5 s -0.20; 0.6 s -0.46; sorx sweep,
    # seeds 0-4), the lateral stiffness fitted again to the turn beside it; phi, d2, d3
    # and h2 predicted (docs/twin.md): the DEFAULTS, the shipped gait_rates measured on it
    "fit_lift": {"tube_drop_kpa": 0.5, "pump_spinup_s": 0.0, "valve_delay_s": 0.02,
                 "pump_ripple": 0.2, "sensor_noise_kpa": 0.2, "adc_bits": 12,
                 "friction": 0.8, "passive_bend": 0.0, "side_stride_bias": 0.0,
                 "extension_hysteresis_mm": 0.0, "leg_stride_spread": 0.03,
                 "pump_pulse_kpa": 0.0, "stride_gain": 4.2, "extension_lift_tau_s": 0.52,
                 "leg_lateral_stiffness_n_m": 42.0, "sensor_board": "pico_ads1115"},
    # the twin before the fit (issue 3's physics) on the board's schedule, its gains
    # calibrated there to the paper's speed and turn (the same as the fit's)
    "first": dict(_FIRST_PHYSICS, stride_gain=4.2, leg_lateral_stiffness_n_m=39.0,
                  extension_lift_tau_s=0.25, sensor_board="pico_ads1115"),
    # the same twin without the board's sensor pipeline: every channel fresh every
    # tick, its calibrated gains as they reach the paper's figures so
    # (tools/calibrate_twin.py; tools/sensor_pipeline.py prints what the board's
    # schedule changes)
    "every_tick_sensing": dict(_FIRST_PHYSICS, stride_gain=4.05,
                               leg_lateral_stiffness_n_m=42.0, extension_lift_tau_s=0.25,
                               sensor_board=None),
    # an earlier fit of the same physics with every channel read every tick
    # (examples/fit_twin/fit_every_tick.json)
    "fit_every_tick": {"valve_delay_s": 0.02, "tube_drop_kpa": 2.0, "pump_ripple": 0.4,
                       "pump_spinup_s": 0.2, "sensor_noise_kpa": 0.4, "adc_bits": 12,
                       "stride_gain": 4.286, "leg_lateral_stiffness_n_m": 38.8,
                       "side_stride_bias": -0.01, "friction": 0.8, "passive_bend": 0.1,
                       "extension_hysteresis_mm": 1.0, "leg_stride_spread": 0.03,
                       "extension_lift_tau_s": 0.25, "sensor_board": None},
}

# the Table IV rows a profile was fitted on, where they are not the default's
# (desktop/reproduce.py's FITTED: the step response, the line's d1 and h1, fit_lift's)
_FIT_ROWS = ("step_response_kpa", "line_d1_m")
FITTED_ROWS = {"fit": _FIT_ROWS, "fit_bend": _FIT_ROWS, "first": _FIT_ROWS,
               "every_tick_sensing": _FIT_ROWS, "fit_every_tick": _FIT_ROWS,
               "fit_lift": ("step_response_kpa", "line_d1_m", "position_height_mm"),
               "fit_lag": ("step_response_kpa", "line_d1_m", "varheight_h2_mm"),
               "fit_legs": ("step_response_kpa", "line_d1_m", "varheight_h2_mm")}


def profile(name):
    """The overrides of a named robot profile (a copy), or a one-line KeyError."""
    try:
        return dict(PROFILES[name])
    except KeyError:
        raise KeyError("unknown twin profile %r; one of %s" % (name, ", ".join(sorted(PROFILES))))


def make(overrides=None, profile_name=None):
    p = dict(DEFAULTS)
    if profile_name is not None:
        p.update(profile(profile_name))
    for k, v in (overrides or {}).items():
        if k not in DEFAULTS:
            raise KeyError("unknown twin parameter %r" % k)
        p[k] = v
    return p
