"""The robot seen from above, in pymunk: a rigid body of the paper's size and six feet.

Each foot hangs on the body by two damped springs whose body-side anchors follow the
leg (attachment point, moved back by the bending stroke): the soft leg's own
compliance, stiff along the body (it pushes) and soft across it (a silicone leg tilts
sideways easily). Each spring is anchored a long lever (1 m) away along its axis, so
at millimetre displacements it acts along that axis alone. On the ground side it is the pattern of pymunk's examples/tank.py: a
stance foot grips through a pivot to the static body with max_bias 0 and max_force =
its share of the friction; a lifted foot barely does. Bending a stance leg therefore
moves the body over its feet to where the legs' springs balance, and a turn's yaw
comes out of legs that disagree, not out of a written rate. Springs rather than hard
joints keep the answer unique (the elastic equilibrium), whatever the solver's order.
"""
import math
import random

import pymunk

from sorx.robot import leg_attachment_mm

G = 9.81
LEVER_M = 1.0
# the properties' setters, called directly: pymunk's __setattr__ hook costs a frame
_SET_ANCHOR_A = pymunk.DampedSpring.anchor_a.fset
_SET_MAX_FORCE = pymunk.Constraint.max_force.fset


def _chipmunk():
    """pymunk's own C functions under the calls made at every physics step: the
    anchor and max-force setters and Space.step are thin Python wrappers around them
    (a twin tick is 4 % cheaper without the wrappers, tools/bench_instructions.py).
    pymunk 6.5-7.x keep them at pymunk.constraints.lib, each object's C handle in
    `_constraint` / `_space`; with a pymunk laid out otherwise this is None and the
    public API makes the same calls (tests/test_twin.py: both give the same run)."""
    try:
        from pymunk.constraints import lib
        space = pymunk.Space()
        spring = pymunk.DampedSpring(space.static_body, pymunk.Body(1, 1), (0, 0), (0, 0),
                                     1, 1, 1)
        spring._constraint, space._space
        lib.cpDampedSpringSetAnchorA, lib.cpConstraintSetMaxForce, lib.cpSpaceStep
        return lib
    except (ImportError, AttributeError):
        return None


_CP = _chipmunk()


class Body:
    def __init__(self, cal, params, x_m=0.0, y_m=0.0, yaw_rad=0.0, seed=0):
        self.cal = cal
        self.p = params
        # hand-made soft legs differ: each leg's stroke by a few percent, per robot (seed)
        rng = random.Random(seed * 104729 + 3)
        # and the robot is not symmetric: its right legs (1-3) stroke longer by
        # side_stride_bias, its left legs (4-6) shorter
        spread = params["leg_stride_spread"]
        bias = params["side_stride_bias"]
        self.leg_gain = {leg: params["stride_gain"] / 1000.0 * (1.0 + spread * rng.gauss(0, 1))
                         * (1.0 + (bias if leg <= 3 else -bias)) for leg in range(1, 7)}
        self.space = pymunk.Space()
        self.space.iterations = int(params["solver_iterations"])
        m = params["body_mass_kg"]
        size = (cal.body_length_mm / 1000.0, cal.body_width_mm / 1000.0)
        self.body = pymunk.Body(m, pymunk.moment_for_box(m, size))
        self.body.position = (x_m, y_m)
        self.body.angle = yaw_rad
        self.space.add(self.body)
        self.attach = {leg: tuple(v / 1000.0 for v in
                                  leg_attachment_mm(leg, cal.body_length_mm, cal.body_width_mm))
                       for leg in range(1, 7)}
        self.feet, self.grip, self.spring = {}, {}, {}
        # what each leg's springs and grip were last set to (inf: never yet)
        self._last_x = [math.inf] * 7
        self._last_g = [None] * 7
        fm = params["foot_mass_kg"]
        for leg in range(1, 7):
            foot = pymunk.Body(fm, pymunk.moment_for_circle(fm, 0, 0.01))
            foot.position = self.body.local_to_world(self.attach[leg])
            ax, ay = self.attach[leg]
            sx = pymunk.DampedSpring(self.body, foot, (ax - LEVER_M, ay), (0, 0), LEVER_M,
                                     params["leg_stiffness_n_m"], params["leg_damping_n_s_m"])
            sy = pymunk.DampedSpring(self.body, foot, (ax, ay - LEVER_M), (0, 0), LEVER_M,
                                     params["leg_lateral_stiffness_n_m"],
                                     params["leg_lateral_damping_n_s_m"])
            g = pymunk.PivotJoint(self.space.static_body, foot, (0, 0), (0, 0))
            g.max_bias = 0
            g.max_force = 0
            self.space.add(foot, sx, sy, g)
            spring = (sx, sy)
            self.feet[leg], self.grip[leg] = foot, g
            self.spring[leg] = spring
        cp = _CP
        if cp is None:
            handle = lambda obj: obj                        # noqa: E731
            self._set_anchor, self._set_force = _SET_ANCHOR_A, _SET_MAX_FORCE
        else:
            handle = lambda obj: obj._constraint            # noqa: E731
            self._set_anchor = cp.cpDampedSpringSetAnchorA
            self._set_force = cp.cpConstraintSetMaxForce
        self._cp_step = None if cp is None else cp.cpSpaceStep
        self._stepped = False       # the first step is pymunk's own (it checks the bodies)
        self._per_leg = tuple((leg,) + self.attach[leg] + (self.leg_gain[leg],) +
                              tuple(handle(s) for s in self.spring[leg]) +
                              (handle(self.grip[leg]),) for leg in range(1, 7))
        weight = (params["body_mass_kg"] + 6 * params["foot_mass_kg"]) * G
        self._friction_n = params["friction"] * weight
        self._drag_n = params["swing_drag_n"]

    def step(self, legs, thetas, dt_s):
        """Move the feet anchors to the legs' strokes, set grips from stance, step."""
        stance = legs.stance
        n = stance[1] + stance[2] + stance[3] + stance[4] + stance[5] + stance[6]
        grip = self._friction_n / max(1, n)
        drag = self._drag_n
        last_x, last_g = self._last_x, self._last_g
        length = legs.length_mm
        set_anchor, set_force, sin = self._set_anchor, self._set_force, math.sin
        for leg, ax, ay, gain, sx, sy, pivot in self._per_leg:
            x = ax - gain * length[leg] * sin(thetas[leg])
            if abs(x - last_x[leg]) > 1e-6:
                set_anchor(sx, (x - LEVER_M, ay))
                set_anchor(sy, (x, ay - LEVER_M))
            last_x[leg] = x
            g = grip if stance[leg] else drag
            if g != last_g[leg]:
                set_force(pivot, g)
                last_g[leg] = g
        if self._stepped and self._cp_step is not None:
            self._cp_step(self.space._space, dt_s)
        else:
            self.space.step(dt_s)
            self._stepped = True

    def pose(self):
        x, y = self.body.position
        return x, y, self.body.angle

    def feet_xy(self):
        return {leg: tuple(self.feet[leg].position) for leg in self.feet}
