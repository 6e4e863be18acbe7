"""Open-loop experiments on the twin: a gait for N cycles, and the paper's pressure
step-response test. Each returns plain data (for JSON) plus what a plot needs."""
import math
import time

from sorx import gaits
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE

from .twin import Twin

# desired pressures (kPa) of the step-response test, one step every STEP_S seconds:
# positive steps both ways, and steps near and below zero as in the paper's Fig. 9
STEPS_KPA = (20.0, 10.0, 30.0, 15.0, 0.0, 25.0, -10.0, 5.0, -5.0, 20.0)
STEP_S = 3.0


def gait_run(gait_name, cycles=5, seed=0, height_mm=None, progress=None, twin=None,
             snapshot_every_s=None, params=None):
    """Run a gait open loop for `cycles` clock phases; report distance, speed, heading."""
    gait = gaits.gait_id(gait_name)
    if gait not in (gaits.WALK, gaits.LEFT, gaits.RIGHT):
        raise ValueError("gait must be walk, left or right, got %r" % gait_name)
    if not isinstance(cycles, int) or cycles < 1:
        raise ValueError("cycles must be a whole number >= 1")
    tw = twin or Twin(seed=seed, params=params)
    r = tw.core.set_gait(gait, height_mm)
    if r != 0:
        raise ValueError("the core refused the gait: reason %d" % r)
    x0, y0, yaw0 = tw.body.pose()
    path = [(0.0, x0, y0, yaw0)]
    snaps = [_snapshot(tw)]
    phase_s = tw.cal.phase_s
    snap_every = snapshot_every_s or phase_s
    next_snap = [snap_every]
    t0 = time.perf_counter()

    def each(twin, frames):
        if twin.ticks % 10 == 0:
            x, y, yaw = twin.body.pose()
            path.append((twin.t_s, x, y, yaw))
        if twin.t_s + 1e-9 >= next_snap[0]:
            snaps.append(_snapshot(twin))
            next_snap[0] += snap_every
        if progress is not None and twin.ticks % 50 == 0:
            progress(50 * twin.tick_us / 1e6)

    tw.run(cycles * phase_s, each)
    wall = time.perf_counter() - t0
    x, y, yaw = tw.body.pose()
    dist = math.hypot(x - x0, y - y0)
    sim_s = cycles * phase_s
    report = {
        "gait": gait_name, "cycles": cycles, "seed": seed,
        "sim_time_s": round(sim_s, 6), "wall_time_s": round(wall, 3),
        "distance_m": round(dist, 6), "speed_mm_s": round(dist / sim_s * 1000.0, 4),
        "heading_change_deg": round(math.degrees(yaw - yaw0), 4),
        "heading_change_per_cycle_deg": round(math.degrees(yaw - yaw0) / cycles, 4),
        "final_pose": {"x_m": round(x, 6), "y_m": round(y, 6), "yaw_rad": round(yaw, 6)},
    }
    return report, {"path": path, "snapshots": snaps}


def _snapshot(tw):
    x, y, yaw = tw.body.pose()
    return {"t_s": tw.t_s, "pose": (x, y, yaw), "feet": tw.body.feet_xy(),
            "stance": {leg: tw.legs.stance[leg] for leg in range(1, 7)}}


def step_response(channel=7, seed=0, steps_kpa=STEPS_KPA, step_s=STEP_S, progress=None,
                  cal=None, robot=None, params=None):
    """The paper's step-response test on one extension channel, under Algorithm 1.

    Each step's mode is pressurize when it is above the previous one, else
    depressurize (the paper's grey/white boxes). Errors are measured - desired, over
    every tick (as the paper's Table IV) and over each step's second half (steady).
    """
    tw = Twin(seed=seed, cal=cal, robot=robot, params=params)
    if tw.cal.channel(channel).part != 0:
        raise ValueError("channel %d is a bending channel; the test is on an extension part"
                         % channel)
    t, desired, measured, modes = [], [], [], []
    prev = 0.0
    t0 = time.perf_counter()
    for k, d in enumerate(steps_kpa):
        mode = PRESSURIZE if d > prev else DEPRESSURIZE
        r = tw.core.set_channel(channel, mode, int(round(d * 1000)))
        if r != 0:
            raise ValueError("step %g kPa refused by the core (reason %d)" % (d, r))
        prev = d
        for _ in range(int(round(step_s * 1e6 / tw.tick_us))):
            tw.step()
            t.append(tw.t_s)
            desired.append(d)
            measured.append(tw.core.pressure_pa[channel - 1] / 1000.0)
            modes.append(mode)
        if progress is not None:
            progress(step_s)
    wall = time.perf_counter() - t0
    err = [m - d for m, d in zip(measured, desired)]
    per_step = int(round(step_s * 1e6 / tw.tick_us))
    steady = [e for i, e in enumerate(err) if i % per_step >= per_step // 2]
    report = {
        "channel": channel, "seed": seed, "steps_kpa": list(steps_kpa), "step_s": step_s,
        "sim_time_s": round(len(t) * tw.tick_us / 1e6, 6), "wall_time_s": round(wall, 3),
        "error_kpa": _stats(err), "steady_error_kpa": _stats(steady),
        "paper_error_kpa": {"mean": -0.737, "std": 11.198},
        "max_pressure_kpa": round(max(measured), 3),
    }
    return report, {"t": t, "desired": desired, "measured": measured, "modes": modes}


def _stats(xs):
    n = len(xs)
    mean = sum(xs) / n
    var = sum((x - mean) ** 2 for x in xs) / n
    return {"mean": round(mean, 4), "std": round(math.sqrt(var), 4),
            "max_abs": round(max(abs(x) for x in xs), 4)}


PAPER_HEIGHTS_MM = (132.0, 120.0)      # the position-control test's heights ...
PAPER_ROLL = (126.0, 0.17)             # ... and its roll (mm, rad)


def position_targets(cal, margin_mm=1.0):
    """The position-control test's targets for this calibration: ((high, low) mm,
    (roll height mm, roll rad), None) the paper's where tripod A reaches them; where it
    does not, heights inside its reachable range (`margin_mm` within each end) and the
    roll at the reachable height nearest the paper's, with a one-line note saying so.
    Raises ValueError when the range cannot hold the test."""
    from sorx import pose as _pose
    from sorx.polynomial import UnreachableError
    lo, hi = _pose.height_range_mm(cal, "A")

    def rolls_reach(h):
        try:
            for r in (PAPER_ROLL[1], -PAPER_ROLL[1]):
                _pose.stance_pressures_kpa(cal, h, r, "A")
        except UnreachableError:
            return False
        return True
    p_hi, p_lo = PAPER_HEIGHTS_MM
    high = p_hi if p_hi <= hi else round(hi - margin_mm, 1)
    low = p_lo if p_lo >= lo else round(lo + margin_mm, 1)
    if not low < high:
        raise ValueError("tripod A reaches only [%.1f, %.1f] mm: too little for a "
                         "position-control test" % (lo, hi))
    roll_h = PAPER_ROLL[0]
    if not rolls_reach(roll_h):
        # the reachable height nearest the paper's, in 0.1 mm
        n = int((hi - lo) * 10)
        near = sorted((round(lo + k / 10.0, 1) for k in range(1, n)),
                      key=lambda h: abs(h - PAPER_ROLL[0]))
        roll_h = next((h for h in near if rolls_reach(h)), None)
        if roll_h is None:
            raise ValueError("tripod A reaches [%.1f, %.1f] mm but a roll of +/-%.2f rad "
                             "at none of them" % (lo, hi, PAPER_ROLL[1]))
    note = None
    if (high, low, roll_h) != (p_hi, p_lo, PAPER_ROLL[0]):
        note = ("tripod A reaches [%.1f, %.1f] mm, not all of the paper's heights: tested "
                "at %.1f / %.1f mm, roll +/-%.2f rad at %.1f mm (the paper: %g / %g mm, "
                "roll at %g mm)" % (lo, hi, high, low, PAPER_ROLL[1], roll_h, p_hi, p_lo,
                                    PAPER_ROLL[0]))
    return (high, low), (roll_h, PAPER_ROLL[1]), note


def position_control(seed=0, hold_s=2.0, repeats=5, progress=None, cal=None, robot=None,
                     params=None):
    """The paper's position-control tests: tripod A's extension channels get the
    feedforward pressures for alternating targets every `hold_s` seconds, and the
    twin's measured body height (and roll) is compared with the target.

    Heights alternate 132 / 120 mm (all extension parts pressurized / the tripod
    depressurized). Rolls alternate +/-0.17 rad by the published eq. 2 at 126 mm
    (L5 - L1 = +/-12 mm); the plane through the feet has half that roll, so roll
    errors are given against both models. A calibration that cannot reach these
    targets is tested at its own (position_targets; the report's `targets` says
    which).
    """
    from sorx import calibration as _calibration
    from sorx import pose as _pose
    (high, low), (roll_h, roll), note = position_targets(cal or _calibration.load())
    def run(targets, key):
        tw = Twin(seed=seed, cal=cal, robot=robot, params=params)
        t, want, got = [], [], []
        for target in targets:
            h, roll = target
            ff = _pose.feedforward(tw.cal, h, roll, "A")
            for ch in (3, 7):
                _, kpa = ff["channels"][ch]
                now = tw.core.pressure_pa[ch - 1]
                mode = PRESSURIZE if kpa * 1000 > now else DEPRESSURIZE
                r = tw.core.set_channel(ch, mode, int(round(kpa * 1000)))
                if r != 0:
                    raise ValueError("channel %d refused %.2f kPa (reason %d)" % (ch, kpa, r))
            for _ in range(int(round(hold_s * 1e6 / tw.tick_us))):
                tw.step()
                hh, rr = tw.height_roll()
                t.append(tw.t_s)
                want.append(target)
                got.append(hh if key == "height" else rr)
            if progress is not None:
                progress(hold_s)
        return t, want, got

    heights = [(high, 0.0), (low, 0.0)] * repeats
    t0 = time.perf_counter()
    th, wh, gh = run(heights, "height")
    rolls = [(roll_h, roll), (roll_h, -roll)] * repeats
    tr, wr, gr = run(rolls, "roll")
    # eq. 2 takes (L5 - L1) over W_B / 2; the plane through the feet, over W_B
    exact = [math.atan(0.5 * math.tan(r)) for _, r in wr]
    n_hold = max(1, len(gh) // len(heights))
    steady = [g - w[0] for k, (g, w) in enumerate(zip(gh, wh)) if k % n_hold >= n_hold // 2]
    report = {
        "seed": seed, "hold_s": hold_s,
        "sim_time_s": round(th[-1] + tr[-1], 6),
        "wall_time_s": round(time.perf_counter() - t0, 3),
        "targets": {"heights_mm": [high, low], "roll_height_mm": roll_h, "roll_rad": roll,
                    "paper": note is None, "note": note},
        "height_error_mm": _stats([g - w[0] for g, w in zip(gh, wh)]),
        "steady_height_error_mm": _stats(steady),
        "roll_error_rad": _stats([g - e for g, e in zip(gr, exact)]),
        "roll_error_rad_vs_exact": _stats([g - e for g, e in zip(gr, exact)]),
        "roll_error_rad_vs_published": _stats([g - w[1] for g, w in zip(gr, wr)]),
        "paper": {"height_error_mm": {"mean": -0.263, "std": 4.910},
                  "roll_error_rad": {"mean": 0.006, "std": 0.073}},
    }
    data = {"height": (th, [w[0] for w in wh], gh), "roll": (tr, [w[1] for w in wr], exact, gr)}
    return report, data


GAIT_RATE_HEIGHTS_MM = (122.0, 125.0, 128.0, 132.0, 134.0, 136.0, 138.0, 140.0, 142.0)


def gait_rates(heights_mm=GAIT_RATE_HEIGHTS_MM, cycles=3, seed=0, cal=None, robot=None,
               progress=None, params=None, stroke_pct=100):
    """What one clock phase of each gait does at each body height, on the twin: walk,
    left and right, each from a fresh twin, one cycle to settle then `cycles` measured
    between the same points of the clock phase (the yaw's wobble within a cycle
    cancels). Per height: forward mm a walking cycle, the turn of a left and of a right
    cycle (deg, in the commanded direction), the forward mm of a turning cycle along
    its mean heading and its drift toward the turn's side (mm). A
    `gait_rates` section for a calibration (sorx model fit --gait-rates). stroke_pct:
    every gait at that stroke (sorx.gaits: the bend at that share of its pressure)."""
    rows = []
    for h in heights_mm:
        row = {"height_mm": h}
        for g in ("walk", "left", "right"):
            tw = Twin(seed=seed, cal=cal, robot=robot, params=params)
            if tw.core.set_gait(gaits.gait_id(g), h, 0.0, stroke_pct) != 0:
                raise ValueError("the core refused %s at %.1f mm" % (g, h))
            tw.run(tw.cal.phase_s)
            x0, y0, yaw0 = tw.body.pose()
            start_yaw = yaw0
            fwd = left = 0.0
            for _ in range(cycles):
                tw.run(tw.cal.phase_s)
                x, y, yaw = tw.body.pose()
                # each cycle forward along its mean heading, and the drift to its left
                # (one cycle at a time: over many, a turn's chord is shorter than its arc)
                mid = (yaw + yaw0) / 2
                dx, dy = x - x0, y - y0
                fwd += dx * math.cos(mid) + dy * math.sin(mid)
                left += dy * math.cos(mid) - dx * math.sin(mid)
                x0, y0, yaw1 = x, y, yaw
                yaw0 = yaw1
            row[g] = (fwd * 1000.0 / cycles, math.degrees(yaw - start_yaw) / cycles,
                      left * 1000.0 / cycles)
            if progress is not None:
                progress(1)
        rows.append(row)
        cal_phase = tw.cal.phase_s
    return {
        "phase_s": cal_phase,
        "height_mm": [r["height_mm"] for r in rows],
        "walk_mm_per_cycle": [round(r["walk"][0], 2) for r in rows],
        # the turn in the commanded direction (negative: the robot turns the other way)
        "left_deg_per_cycle": [round(r["left"][1], 2) for r in rows],
        "right_deg_per_cycle": [round(-r["right"][1], 2) for r in rows],
        "turn_mm_per_cycle": [round((r["left"][0] + r["right"][0]) / 2, 2) for r in rows],
        # a turning cycle's drift toward the side it turns to
        "inward_mm_per_cycle": [round((r["left"][2] - r["right"][2]) / 2, 2) for r in rows],
    }
