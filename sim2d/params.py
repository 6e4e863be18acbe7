"""Every parameter of the twin, in one place, each with where its value comes from.

Values marked *paper* are the paper's; *calibrated* were tuned so that the twin
reproduces a figure the paper measured (the target is named); *assumed* are plausible
values for hardware of this kind that the paper does not give, chosen once and left
alone. ``tools/calibrate_twin.py`` prints the figures the calibrated ones aim at, and
how far the twin is from each.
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
    "valve_delay_s": 0.025,      # assumed: solenoid valve switching time (10-30 ms typical)
    "sensor_noise_kpa": 0.4,     # assumed: gauge sensor + op-amp noise, 1 sigma
    "adc_bits": 12,              # assumed: 12-bit ADC ...
    "adc_span_kpa": (-100.0, 100.0),  # ... over the sensor's span
    "sensor_board": None,        # the board (device/boards) whose sampling schedule
                                 # the twin reads its chambers through: "pico_ads1115"
                                 # (2 ADS1115s: each channel every 4th tick, a tick
                                 # late); None: every channel every tick
    # ---- legs
    "extension_tau_s": 0.25,     # assumed: lag of the leg length behind its pressure
    "bending_tau_s": 0.20,       # assumed: lag of the bending angle behind its pressure
    "contact_band_mm": 1.5,      # assumed: feet this close to the third lowest share the load
    "stride_gain": 4.05,         # calibrated: walking 24.5 mm/s at the 6.6 s phase (paper);
                                 # the rigid-link model underestimates the soft leg's stride
    "leg_stride_spread": 0.03,   # assumed: hand-made soft legs differ by a few percent
                                 # (1 sigma, drawn per robot from the seed); the paper's
                                 # robot drifted off a straight line after 1.2 m
    "passive_bend": 0.0,         # assumed: off. An unactuated stance leg could bend
                                 # passively under the body's weight (paper, turning
                                 # section) by this fraction of its actuated tripod
                                 # mates' angle; the turn's ~10 deg per cycle comes from
                                 # leg_lateral_stiffness_n_m instead
    # ---- body (pymunk, SI units)
    "body_mass_kg": 0.15,        # assumed: the frame; the legs are >80 % of the weight (paper)
    "foot_mass_kg": 0.08,        # assumed: one soft leg (six of them: 0.48 kg)
    "friction": 0.8,             # assumed: silicone foot on a lab floor
    "swing_drag_n": 0.01,        # assumed: a lifted foot barely touches the ground
    "leg_stiffness_n_m": 200.0,  # assumed: fore-aft stiffness of a pressurized soft leg
    "leg_damping_n_s_m": 4.0,    # assumed: well damped with the leg's mass
    "leg_lateral_stiffness_n_m": 42.0,  # calibrated: sideways stiffness; sets how much
                                        # of a turn's stroke difference becomes yaw (10 deg)
    "leg_lateral_damping_n_s_m": 1.0,
    "solver_iterations": 10,
    # ---- motion capture
    "mocap_hz": 100.0,           # paper: OptiTrack at 100 Hz
    "mocap_noise_mm": 0.3,       # assumed: 12-camera OptiTrack marker noise
    "mocap_yaw_noise_rad": 0.002,
    "mocap_latency_s": 0.01,     # assumed
    "mocap_dropout": 0.0,        # probability a frame is lost
}


def make(overrides=None):
    p = dict(DEFAULTS)
    for k, v in (overrides or {}).items():
        if k not in DEFAULTS:
            raise KeyError("unknown twin parameter %r" % k)
        p[k] = v
    return p
