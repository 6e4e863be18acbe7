"""The static geometric model (paper eq. 1-2), the exact rigid-plane pose, and
feedforward: desired body height/roll -> leg lengths -> the eight channels' setpoints.

Two roll conventions, both kept:

* ``published``: phi = atan2(L_left - L_right, W_B / 2), the paper's eq. 2. Its own
  example (12 mm difference -> 0.17 rad) uses it.
* ``exact``: the roll of the plane through the stance feet, which for feet W_B apart is
  atan((L_left - L_right) / W_B): about half the published value for small angles.
  The exact height is also cos(roll) * (L_0 + mean leg length).

Float math, command time only.
"""
import math

from .polynomial import UnreachableError
from .robot import (CHANNELS, EXTENSION, LEFT, LEG_PLACE, RIGHT, TRIPODS, channel_for,
                    leg_attachment_mm, tripod_sides)

PUBLISHED = "published"
EXACT = "exact"
ROLL_MODELS = (PUBLISHED, EXACT)

PRESSURIZE = "pressurize"
DEPRESSURIZE = "depressurize"


def _check_tripod(tripod):
    if tripod not in TRIPODS:
        raise ValueError("tripod must be 'A' or 'B', got %r" % (tripod,))


def _sides(tripod):
    """(right legs, left legs) of the tripod."""
    legs = TRIPODS[tripod]
    return ([l for l in legs if LEG_PLACE[l][0] == RIGHT],
            [l for l in legs if LEG_PLACE[l][0] == LEFT])


def published_pose(cal, lengths_mm, tripod="A"):
    """(height_mm, roll_rad) by eq. 1-2 for the stance tripod's extension lengths L_i."""
    _check_tripod(tripod)
    right, left = _sides(tripod)
    l_r = lengths_mm[right[0]]
    l_l = lengths_mm[left[0]]
    h = cal.l0_mm + (l_r + l_l) / 2.0
    return h, math.atan2(l_l - l_r, cal.body_width_mm / 2.0)


def foot_mm(cal, leg, length_mm, theta_rad=0.0):
    """A foot's position in the body frame: L_0 down to the bending joint, then L_i
    at theta from the body's -z axis, bending toward -x (it pushes the body forward)."""
    ax, ay = leg_attachment_mm(leg, cal.body_length_mm, cal.body_width_mm)
    return (ax - length_mm * math.sin(theta_rad), ay,
            -(cal.l0_mm + length_mm * math.cos(theta_rad)))


def plane_pose(feet):
    """(height, roll_rad, pitch_rad) of the body resting on three feet (body-frame
    points): the world's up axis is the normal of the feet's plane. REP-103 signs:
    roll > 0 when the left side is higher, pitch > 0 when the nose is lower."""
    (x1, y1, z1), (x2, y2, z2), (x3, y3, z3) = feet
    ux, uy, uz = x2 - x1, y2 - y1, z2 - z1
    vx, vy, vz = x3 - x1, y3 - y1, z3 - z1
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if norm == 0.0:
        raise ValueError("the three feet are collinear: no plane")
    if nz < 0:
        nx, ny, nz = -nx, -ny, -nz
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    height = -(nx * x1 + ny * y1 + nz * z1)
    return height, math.atan2(ny, nz), -math.asin(nx)


def exact_pose(cal, lengths_mm, tripod="A", thetas_rad=None):
    """(height_mm, roll_rad, pitch_rad) of the plane through the tripod's feet; lengths
    and (optional) bending angles by leg number (a mapping, or a list indexed by it)."""
    _check_tripod(tripod)
    feet = [foot_mm(cal, leg, lengths_mm[leg], thetas_rad[leg] if thetas_rad else 0.0)
            for leg in TRIPODS[tripod]]
    return plane_pose(feet)


def _mean_diff(cal, height_mm, roll_rad, roll_model):
    """(mean stance extension length, left minus right length) for a pose."""
    if roll_model not in ROLL_MODELS:
        raise ValueError("roll model must be one of %s, got %r" % (ROLL_MODELS, roll_model))
    if not math.isfinite(height_mm):
        raise ValueError("height must be a finite number, got %r" % (height_mm,))
    if not math.isfinite(roll_rad):
        raise ValueError("roll must be a finite number, got %r" % (roll_rad,))
    if not -0.5 < roll_rad < 0.5:
        raise UnreachableError("roll %.3f rad is outside (-0.5, 0.5) rad", (roll_rad,))
    if roll_model == PUBLISHED:
        return height_mm - cal.l0_mm, (cal.body_width_mm / 2.0) * math.tan(roll_rad)
    return height_mm / math.cos(roll_rad) - cal.l0_mm, cal.body_width_mm * math.tan(roll_rad)


def leg_lengths_for(cal, height_mm, roll_rad=0.0, tripod="A", roll_model=PUBLISHED):
    """Inverse of the static model: {leg: L_i} of the stance tripod (L_1 = L_3, L_4 = L_6)."""
    _check_tripod(tripod)
    mean, diff = _mean_diff(cal, height_mm, roll_rad, roll_model)
    right, left = _sides(tripod)
    out = {}
    for leg in right:
        out[leg] = mean - diff / 2.0
    for leg in left:
        out[leg] = mean + diff / 2.0
    return out


def _stance_table():
    """tripod -> ((leg, channel, model) of the right side, the same of the left)."""
    out = {}
    for t in TRIPODS:
        double, _single = tripod_sides(t)
        sides = []
        for legs in _sides(t):
            leg = legs[0]
            sides.append((leg, channel_for(leg, EXTENSION), "two_w" if leg in double else "one_w"))
        out[t] = tuple(sides)
    return out


_STANCE = _stance_table()


def stance_channels(tripod):
    """(right side's extension channel, left side's) of the stance tripod."""
    _check_tripod(tripod)
    right, left = _STANCE[tripod]
    return right[1], left[1]


def _side_model(cal, leg, tripod):
    """The fit for `leg` on its side of `tripod`, limited to its channel's
    commandable range (made once, when the calibration loaded)."""
    double, _single = tripod_sides(tripod)
    return cal.limited_model("two_w" if leg in double else "one_w",
                             channel_for(leg, EXTENSION))


def stance_pressures_kpa(cal, height_mm, roll_rad=0.0, tripod="A", roll_model=PUBLISHED):
    """((channel, kPa) right side, (channel, kPa) left side): the stance tripod's
    extension setpoints for a pose, the inverse of each side's fit (double-leg side
    two_w, single-leg side one_w, as the paper does). The lean path of a set-gait
    command; an unreachable pose raises UnreachableError naming the reachable heights.
    """
    return (stance_side_kpa(cal, height_mm, roll_rad, tripod, 0, roll_model),
            stance_side_kpa(cal, height_mm, roll_rad, tripod, 1, roll_model))


def stance_side_kpa(cal, height_mm, roll_rad, tripod, side, roll_model=PUBLISHED):
    """(channel, kPa) of one side of stance_pressures_kpa (0: right, 1: left): one
    inverse, so that a board can solve a pose a side a tick."""
    _check_tripod(tripod)
    mean, diff = _mean_diff(cal, height_mm, roll_rad, roll_model)
    s = _STANCE[tripod][side]
    length = mean + diff / 2.0 if side else mean - diff / 2.0
    return s[1], _invert(cal, s, length, height_mm, roll_rad, tripod)


def _invert(cal, side, length_mm, height_mm, roll_rad, tripod):
    leg, ch, name = side
    try:
        return cal.limited_model(name, ch).inverse(length_mm)
    except UnreachableError as e:
        lo, hi = height_range_mm(cal, tripod)
        raise UnreachableError(
            "height %.1f mm, roll %.3f rad is unreachable for tripod %s: leg %d needs "
            "%.2f mm (%s). Reachable height at roll 0: [%.1f, %.1f] mm",
            (height_mm, roll_rad, tripod, leg, length_mm, e, lo, hi))


def height_range_mm(cal, tripod="A"):
    """Body heights (roll 0) that both sides of the tripod can reach (worked out once
    per calibration: an unreachable set-gait's message names it, on a board too)."""
    _check_tripod(tripod)
    cache = getattr(cal, "_height_range_mm", None)
    if cache is None:
        cache = cal._height_range_mm = {}
    r = cache.get(tripod)
    if r is None:
        double, single = tripod_sides(tripod)
        models = [_side_model(cal, double[0], tripod), _side_model(cal, single, tripod)]
        lo = max(m.y_min for m in models)
        hi = min(m.y_max for m in models)
        r = cache[tripod] = (cal.l0_mm + lo, cal.l0_mm + hi)
    return r


def reachable_range_mm(cal):
    """Body heights (roll 0) both tripods reach: (lo, hi) mm."""
    a, b = height_range_mm(cal, "A"), height_range_mm(cal, "B")
    return (a[0] if a[0] > b[0] else b[0], a[1] if a[1] < b[1] else b[1])


def walkable_range_mm(cal):
    """Body heights (roll 0) the robot walks and turns at: those both tripods reach,
    within the calibration's gait.walkable_mm, (lo, hi) mm. The board refuses a walk or
    a turn outside it (sorx.core: UNWALKABLE), the desktop a path that leaves it."""
    lo, hi = reachable_range_mm(cal)
    w = cal.walkable_mm
    return (lo if lo > w[0] else w[0], hi if hi < w[1] else w[1])


def mode_for(desired_kpa, from_kpa=0.0):
    """The Algorithm 1 mode that moves a channel from `from_kpa` toward `desired_kpa`."""
    return PRESSURIZE if desired_kpa >= from_kpa else DEPRESSURIZE


def feedforward(cal, height_mm, roll_rad=0.0, tripod="A", roll_model=PUBLISHED,
                from_kpa=0.0):
    """Setpoints that put the body at (height, roll) on `tripod`'s extension parts.

    The stance tripod's extension channels get the inverse of their side's fit
    (double-leg side: two_w, single-leg side: one_w, as the paper does); every other
    channel rests, depressurized to the calibration's ``gait.rest_kpa``. Modes assume
    the channels start at `from_kpa` (atmosphere by default). Raises UnreachableError
    naming the reachable height range.
    """
    lengths = leg_lengths_for(cal, height_mm, roll_rad, tripod, roll_model)
    stance = dict(stance_pressures_kpa(cal, height_mm, roll_rad, tripod, roll_model))
    channels = {}
    for ch in CHANNELS:
        if ch in stance:
            channels[ch] = (mode_for(stance[ch], from_kpa), stance[ch])
        else:
            channels[ch] = (DEPRESSURIZE, cal.rest_kpa)
    all_lengths = {}
    for leg in range(1, 7):
        if leg in lengths:
            all_lengths[leg] = lengths[leg]
        else:  # resting legs: their side's fit at the rest pressure
            other = "B" if tripod == "A" else "A"
            all_lengths[leg] = _side_model(cal, leg, other).forward(cal.rest_kpa)
    return {"tripod": tripod, "height_mm": height_mm, "roll_rad": roll_rad,
            "roll_model": roll_model, "leg_lengths_mm": all_lengths, "channels": channels}

