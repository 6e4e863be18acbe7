"""Legs: chamber pressure -> extension length and bending angle, through the
calibration's own models, with the chamber's play (`extension_hysteresis_mm`) and a
first-order lag (a stance leg extending lifts the body: `extension_lift_tau_s`);
stance from the extension state."""
import math
import random

from sorx.robot import BENDING, EXTENSION, channel_for, tripod_of, tripod_sides


class Legs:
    def __init__(self, cal, params, seed=0):
        self.cal = cal
        self.p = params
        # hand-made legs differ in length: each leg's own offset from the fit, per robot
        # (seed), 1 sigma `leg_length_spread_mm`
        spread = params["leg_length_spread_mm"]
        rng = random.Random(seed * 7919 + 11)
        self.offset_mm = [0.0] + [spread * rng.gauss(0, 1) if spread else 0.0
                                  for _ in range(6)]
        self.ext_ch = {}
        self.bend_ch = {}
        self.ext_model = {}
        for leg in range(1, 7):
            self.ext_ch[leg] = channel_for(leg, EXTENSION) - 1
            self.bend_ch[leg] = channel_for(leg, BENDING) - 1
            double, _ = tripod_sides(tripod_of(leg))
            self.ext_model[leg] = cal.models["two_w" if leg in double else "one_w"]
        self.theta_model = cal.models["theta"]
        # per leg, indexed by the leg's number (1-6; entry 0 is unused): lists, which
        # index faster than dicts in the twin's every physics step
        self.length_mm = [0.0] + [self._static_length(leg, 0.0) + self.offset_mm[leg]
                                  for leg in range(1, 7)]
        self.theta_rad = [0.0] * 7
        self.stance = [False] + [True] * 6
        self._dt = None
        # each fit is evaluated once per chamber (two legs can share one): the
        # chambers' static targets, then each leg lags behind its chambers' targets
        fits, index = [], {}

        def fit(ch, m):
            key = (ch, id(m))
            if key not in index:
                index[key] = len(fits)
                fits.append((ch, tuple(m.coeffs), m.p_min_kpa, m.p_max_kpa,
                             m is self.theta_model))
            return index[key]
        self._per_leg = tuple((leg, fit(self.ext_ch[leg], self.ext_model[leg]),
                               fit(self.bend_ch[leg], self.theta_model))
                              for leg in range(1, 7))
        # each leg's tripod (0 A, 1 B): a leg bends passively with its own tripod's
        self._tripod = [0] + [0 if tripod_of(leg) == "A" else 1 for leg in range(1, 7)]
        self._mates = [0.0, 0.0]
        self._fits = tuple(fits)
        # the paper's fits: quadratic lengths, linear angles (Horner unrolled for
        # those); a loop for any other degree. An angle is never below zero.
        self._quadratic = tuple((j, ch, c[0], c[1], c[2], lo, hi)
                                for j, (ch, c, lo, hi, angle) in enumerate(fits)
                                if len(c) == 3 and not angle)
        self._linear_angle = tuple((j, ch, c[0], c[1], lo, hi)
                                   for j, (ch, c, lo, hi, angle) in enumerate(fits)
                                   if len(c) == 2 and angle)
        done = set(f[0] for f in self._quadratic + self._linear_angle)
        self._general = tuple((j, ch, c, lo, hi, angle)
                              for j, (ch, c, lo, hi, angle) in enumerate(fits) if j not in done)
        self._target = [0.0] * len(fits)
        # the play of each extension fit: its length moves once the fit has moved half
        # the hysteresis away from it (None: the first step starts it where the fit is)
        self._half_play = 0.5 * params["extension_hysteresis_mm"]
        self._play = [None] * len(fits)
        self._extension_fits = tuple(j for j, f in enumerate(fits) if not f[4])
        self._lagged = [0.0] * 7
        self._extent = [0.0] * 7

    def _static_length(self, leg, p_kpa):
        """The fit at p, held at the ends of its valid range (the chamber saturates)."""
        m = self.ext_model[leg]
        if p_kpa < m.p_min_kpa:
            p_kpa = m.p_min_kpa
        elif p_kpa > m.p_max_kpa:
            p_kpa = m.p_max_kpa
        return m(p_kpa)

    def step(self, pressure_kpa, dt_s):
        """Advance the legs by dt; returns each leg's vertical extent (mm), a list
        indexed by leg number as length_mm, theta_rad and stance are.

        A loaded (stance) leg cannot straighten: its foot is pinned by the body's weight,
        so it keeps its bend until it is lifted, and it bends passively by a fraction
        of the bending of its tripod's stance legs (the paper saw leg 5 do so in
        turns, beside its actuated mates 1 and 3). A lifted
        leg follows its chamber. Stroke in stance, recovery in swing: that is the gait.
        """
        if dt_s != self._dt:
            self._dt = dt_s
            self._a_e = 1.0 - math.exp(-dt_s / self.p["extension_tau_s"])
            self._a_b = 1.0 - math.exp(-dt_s / self.p["bending_tau_s"])
            self._a_lift = 1.0 - math.exp(-dt_s / self.p["extension_lift_tau_s"])
        a_e, a_b, a_lift = self._a_e, self._a_b, self._a_lift
        length, theta, stance = self.length_mm, self.theta_rad, self.stance
        target = self._target
        # the fits, held at the ends of their valid range (the chamber saturates)
        for j, ch, c0, c1, c2, lo, hi in self._quadratic:
            p = pressure_kpa[ch]
            if p < lo:
                p = lo
            elif p > hi:
                p = hi
            target[j] = (c0 * p + c1) * p + c2
        for j, ch, c0, c1, lo, hi in self._linear_angle:
            p = pressure_kpa[ch]
            if p < lo:
                p = lo
            elif p > hi:
                p = hi
            y = c0 * p + c1
            target[j] = y if y > 0.0 else 0.0
        for j, ch, coeffs, lo, hi, is_angle in self._general:
            p = pressure_kpa[ch]
            if p < lo:
                p = lo
            elif p > hi:
                p = hi
            y = 0.0
            for c in coeffs:
                y = y * p + c
            if is_angle and not y > 0.0:
                y = 0.0
            target[j] = y
        half = self._half_play
        if half:
            play = self._play
            for j in self._extension_fits:
                y, w = target[j], play[j]
                if w is None or y > w + half:
                    w = y if w is None else y - half
                elif y < w - half:
                    w = y + half
                play[j] = w
                target[j] = w
        k = self.p["passive_bend"]
        extent = self._extent
        l0 = self.cal.l0_mm
        cos = math.cos
        lagged = self._lagged
        mates, tripod = self._mates, self._tripod
        mates[0] = mates[1] = 0.0
        offset = self.offset_mm
        for leg, e, b in self._per_leg:
            v = length[leg]
            y = target[e] + offset[leg]
            # a stance leg extending lifts the body's weight: it lags by its own time
            length[leg] = v + (a_lift if y > v and stance[leg] else a_e) * (y - v)
            t = theta[leg]
            t = t + a_b * (target[b] - t)
            lagged[leg] = t
            if stance[leg] and t > mates[tripod[leg]]:
                mates[tripod[leg]] = t
        for leg in range(1, 7):
            t = lagged[leg]
            if stance[leg]:             # max(its bend, the lagged one, the passive one)
                v = theta[leg]
                if t > v:
                    v = t
                passive = k * mates[tripod[leg]]
                if passive > v:
                    v = passive
                t = v
            theta[leg] = t
            extent[leg] = l0 + length[leg] * cos(t)
        # the body rests on at least three feet: all within the band of the third highest
        cut = sorted(extent[1:])[-3] - self.p["contact_band_mm"]
        for leg in range(1, 7):
            stance[leg] = extent[leg] >= cut
        return extent
