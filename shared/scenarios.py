"""The paper's experiments (SPEC section 6) as named scenarios: a path, a start pose."""
import math

from . import paths

GAIT_HEIGHT_M = 0.132


def line():
    """Straight line from the origin to (0, 1.5) m; stop on reaching y = 1.5 m."""
    return paths.line(0.0, 0.0, 0.0, 1.5, GAIT_HEIGHT_M, name="line")


def arc():
    """Quarter circle (x + 1)^2 + y^2 = 1 from the origin to (-1, 1); stop at x = -1 m."""
    return paths.arc(-1.0, 0.0, 1.0, 0.0, math.pi / 2, GAIT_HEIGHT_M, name="arc")


def varheight():
    """Straight line to (0, 1) m; maximal height 0.135 m, then 0.140 m after y = 0.5 m."""
    return paths.polyline([(0.0, 0.0, 0.135), (0.0, 0.5, 0.135), (0.0, 0.5, 0.140),
                           (0.0, 1.0, 0.140)], name="varheight")


SCENARIOS = {"line": line, "arc": arc, "varheight": varheight}


def start_pose(path, start_heading_deg=0.0):
    """(x, y, yaw) at the path's start, turned start_heading_deg (CCW +) off its direction."""
    x, y, heading, _ = path.at(0.0)
    return x, y, heading + math.radians(start_heading_deg)
