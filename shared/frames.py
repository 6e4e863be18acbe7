"""Rigid-body poses between a motion-capture system's axes and REP-103's world frame
(x forward, y left, z up). Motive streams y-up by default: its (x, y, z) is the
world's (x, -z, y), and a quaternion's vector part maps the same way (the rotation
is conjugated, so the body's own axes follow: a rigid body created facing Motive's +x
reads yaw 0 facing the world's +x). Quaternions are (qx, qy, qz, qw)."""
import math


def to_world(pos, quat, up):
    """A pose in a source's axes (`up`: "y" or "z") to REP-103."""
    x, y, z = pos
    qx, qy, qz, qw = quat
    if up == "y":
        return (x, -z, y), (qx, -qz, qy, qw)
    return (x, y, z), (qx, qy, qz, qw)


def from_world(xyz, quat, up):
    """The inverse of to_world: what a `up`-axis server streams for a world pose."""
    x, y, z = xyz
    qx, qy, qz, qw = quat
    if up == "y":
        return (x, z, -y), (qx, qz, -qy, qw)
    return (x, y, z), (qx, qy, qz, qw)


def euler_zyx(q):
    """(roll, pitch, yaw) in rad of a unit quaternion: REP-103's fixed-axis XYZ,
    i.e. yaw about z, then pitch about the new y, then roll about the new x."""
    x, y, z, w = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    s = 2 * (w * y - z * x)
    pitch = math.asin(max(-1.0, min(1.0, s))) if s == s else s
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def quat_from_rpy(roll, pitch, yaw):
    """The unit quaternion of (roll, pitch, yaw) in rad; euler_zyx's inverse."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
