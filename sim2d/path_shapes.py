"""Paths the paper never drove, for judging trackers: corners, zig-zags, figure eights,
a path that doubles back, height steps, and random smooth curves (lines and arcs,
tangent-continuous, every radius >= r_min). Each starts at the origin heading +y,
as the paper's line does, at the calibration's gait height unless told otherwise."""
import math
import random

from sorx import paths, turning
from sorx.scenarios import GAIT_HEIGHT_M

Z = GAIT_HEIGHT_M


def square(side_m=1.0, z=Z, name="square"):
    """A closed square, counter-clockwise: four 90 deg left corners."""
    s = side_m
    return paths.polyline([(0, 0, z), (0, s, z), (-s, s, z), (-s, 0, z), (0, 0, z)], name)


def zigzag(leg_m=1.0, angle_deg=45.0, legs=4, z=Z, name="zigzag"):
    """Legs at +/-angle_deg off the +y direction: corners of 2 x angle_deg, alternating."""
    a = math.radians(angle_deg)
    pts = [(0.0, 0.0, z)]
    x = y = 0.0
    for k in range(legs):
        sign = 1 if k % 2 == 0 else -1
        x += sign * leg_m * math.sin(a)
        y += leg_m * math.cos(a)
        pts.append((x, y, z))
    return paths.polyline(pts, name)


def figure_eight(radius_m=0.5, z=Z, name="figure_eight"):
    """Two full circles touching at the origin: left, then right."""
    r = radius_m
    return paths.Path([paths.Arc(-r, 0.0, r, 0.0, 2 * math.pi, z, z),
                       paths.Arc(r, 0.0, r, math.pi, -2 * math.pi, z, z)], name)


def hairpin(leg_m=1.5, radius_m=0.5, z=Z, name="hairpin"):
    """Out along +y, a U-turn to the left, and back beside the way out: the return
    passes 2 * radius_m from the outgoing leg."""
    r = radius_m
    return paths.Path([paths.Line(0, 0, 0, leg_m, z, z),
                       paths.Arc(-r, leg_m, r, 0.0, math.pi, z, z),
                       paths.Line(-2 * r, leg_m, -2 * r, 0.0, z, z)], name)


def height_steps(length_m=1.5, heights_m=(0.128, 0.136, 0.130), name="height_steps"):
    """A straight line whose desired height steps every length_m / len(heights_m)."""
    n = len(heights_m)
    pts = []
    for k, h in enumerate(heights_m):
        pts.append((0.0, length_m * k / n, h))
        pts.append((0.0, length_m * (k + 1) / n, h))
    return paths.polyline(pts, name)


def random_smooth(seed, n=5, r_min=0.5, length_m=3.0, z=Z, name=None):
    """Lines and arcs joined tangentially; every arc's radius >= r_min and its sweep at
    most 90 deg."""
    rng = random.Random(seed)
    x, y, h = 0.0, 0.0, math.pi / 2
    segs = []
    each = length_m / n
    for k in range(n):
        if k % 2 == 0 and rng.random() < 0.5:
            x1, y1 = x + each * math.cos(h), y + each * math.sin(h)
            segs.append(paths.Line(x, y, x1, y1, z, z))
            x, y = x1, y1
            continue
        r = rng.uniform(r_min, 2.5 * r_min)
        sweep = min(each / r, math.pi / 2) * rng.choice((-1, 1))
        d = 1 if sweep > 0 else -1
        cx, cy = x - d * r * math.sin(h), y + d * r * math.cos(h)
        a0 = math.atan2(y - cy, x - cx)
        arc = paths.Arc(cx, cy, r, a0, sweep, z, z)
        segs.append(arc)
        x, y, h, _ = arc.at(arc.length)
    return paths.Path(segs, name or "smooth%d" % seed)


def corner(angle_deg=90.0, leg_m=1.0, z=Z, name=None):
    """One corner: leg_m along +y, then leg_m turned angle_deg to the left."""
    a = math.pi / 2 + math.radians(angle_deg)
    return paths.polyline([(0.0, 0.0, z), (0.0, leg_m, z),
                           (leg_m * math.cos(a), leg_m + leg_m * math.sin(a), z)],
                          name or "corner%g" % angle_deg)


def turning_radius_m(model):
    """R = forward distance / turn of a turning cycle (both sides' mean) of a gait model
    at its height: the circle no tighter than which the robot turns."""
    return model.turn_m / model.turn_rad


def turning_bound_m(model, path_kind, angle_deg=None, radius_m=None):
    """The least peak distance from the path of a robot that turns no tighter than
    its turning circle (turning_radius_m, at the path's height): on a corner of
    angle_deg R (1 - cos(angle / 2)) / 2, on a U-turn of radius r < R R - r (the
    core's turning.corner_bound_m and uturn_bound_m, whose docstring says why)."""
    r_turn = turning_radius_m(model)
    if path_kind == "corner":
        return turning.corner_bound_m(r_turn, math.radians(angle_deg))
    return turning.uturn_bound_m(r_turn, radius_m)


def spiral(turns=2.0, pitch_m=0.3, r0_m=0.3, step_m=0.02, z=Z, name="spiral"):
    """An Archimedean spiral outward, counter-clockwise, waypoints every step_m: each
    turn passes pitch_m outside the last, so the path comes back near itself."""
    pts = [(0.0, 0.0, z)]
    a = 0.0
    end = 2 * math.pi * turns
    while a < end:
        r = r0_m + pitch_m * a / (2 * math.pi)
        a += step_m / r
        r = r0_m + pitch_m * a / (2 * math.pi)
        # the start at the origin heading +y: the centre is r0 to the left (-x)
        pts.append((-r0_m + r * math.cos(a), r * math.sin(a), z))
    return paths.polyline(pts, name)


def s_curve(length_m=3.0, amplitude_m=0.3, step_m=0.02, z=Z, name=None):
    """One period of a sine along +y, waypoints every step_m of y: the same curve at
    any point spacing (for the cost against the point count)."""
    n = max(2, int(round(length_m / step_m)))
    pts = [(amplitude_m * math.sin(2 * math.pi * k / n), length_m * k / n, z)
           for k in range(n + 1)]
    return paths.polyline(pts, name or "s_curve_%gmm" % (step_m * 1000))


SHAPES = {"square": square, "zigzag": zigzag, "figure_eight": figure_eight,
          "hairpin": hairpin, "height_steps": height_steps, "spiral": spiral,
          "s_curve": s_curve, "corner": corner}
