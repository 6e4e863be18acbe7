"""The plane a rigid body rests on over six feet of different lengths: the facet of the
feet's lower hull under the body's centre (three feet whose triangle holds the centre,
every other foot on or above their plane). Three feet on one side hold no body up: a
body on them tips onto the other side's feet, and so tilts (roll) as a robot does."""
import itertools

from sorx import pose as _pose

_TRIPLES = tuple(itertools.combinations(range(6), 3))
_TOL_MM = 1e-6


def _holds_centre(a, b, c):
    """Whether the triangle a, b, c (x, y, ...) holds the body's centre (0, 0)."""
    d1 = a[0] * b[1] - a[1] * b[0]
    d2 = b[0] * c[1] - b[1] * c[0]
    d3 = c[0] * a[1] - c[1] * a[0]
    return (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0)


def _supports(feet, i, j, k):
    """Whether no foot lies below the plane through feet i, j, k (body frame, z up)."""
    a, b, c = feet[i], feet[j], feet[k]
    ux, uy, uz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    vx, vy, vz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    if nz == 0.0:
        return False                    # a vertical plane (feet in a line seen from above)
    if nz < 0:
        nx, ny, nz = -nx, -ny, -nz
    tol = _TOL_MM * nz
    for f in feet:
        if nx * (f[0] - a[0]) + ny * (f[1] - a[1]) + nz * (f[2] - a[2]) < -tol:
            return False
    return True


def support_feet(feet, first=None):
    """The indices (0-5) of the three feet the body rests on; `first`: a triple to try
    before the others (the legs' own stance tripod). None when no facet holds the
    centre (the centre outside the feet's polygon)."""
    if first is not None and _holds_centre(feet[first[0]], feet[first[1]], feet[first[2]]) \
            and _supports(feet, *first):
        return first
    for t in _TRIPLES:
        i, j, k = t
        if _holds_centre(feet[i], feet[j], feet[k]) and _supports(feet, i, j, k):
            return t
    return None


def support_pose(cal, lengths_mm, thetas_rad, first_legs=None):
    """(height_mm, roll_rad, pitch_rad, legs) of the body resting on its lowest feet;
    lengths and angles indexed by leg number (1-6). None when no facet holds it."""
    feet = [_pose.foot_mm(cal, leg, lengths_mm[leg], thetas_rad[leg]) for leg in range(1, 7)]
    first = tuple(l - 1 for l in first_legs) if first_legs is not None else None
    t = support_feet(feet, first)
    if t is None:
        return None
    h, roll, pitch = _pose.plane_pose([feet[i] for i in t])
    return h, roll, pitch, tuple(i + 1 for i in t)
