"""Legs: chamber pressure -> extension length and bending angle, through the
calibration's own models, with a first-order lag; stance from the extension state."""
import math

from sorx.robot import BENDING, EXTENSION, channel_for, tripod_of, tripod_sides


class Legs:
    def __init__(self, cal, params):
        self.cal = cal
        self.p = params
        self.ext_ch = {}
        self.bend_ch = {}
        self.ext_model = {}
        for leg in range(1, 7):
            self.ext_ch[leg] = channel_for(leg, EXTENSION) - 1
            self.bend_ch[leg] = channel_for(leg, BENDING) - 1
            double, _ = tripod_sides(tripod_of(leg))
            self.ext_model[leg] = cal.models["two_w" if leg in double else "one_w"]
        self.theta_model = cal.models["theta"]
        self.length_mm = {leg: self._static_length(leg, 0.0) for leg in range(1, 7)}
        self.theta_rad = {leg: 0.0 for leg in range(1, 7)}
        self.stance = {leg: True for leg in range(1, 7)}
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
        self._fits = tuple(fits)
        self._target = [0.0] * len(fits)
        self._lagged = [0.0] * 7
        self._extent = {}

    def _static_length(self, leg, p_kpa):
        """The fit at p, held at the ends of its valid range (the chamber saturates)."""
        m = self.ext_model[leg]
        if p_kpa < m.p_min_kpa:
            p_kpa = m.p_min_kpa
        elif p_kpa > m.p_max_kpa:
            p_kpa = m.p_max_kpa
        return m(p_kpa)

    def step(self, pressure_kpa, dt_s):
        """Advance the legs by dt; returns each leg's vertical extent (mm).

        A loaded (stance) leg cannot straighten: its foot is pinned by the body's weight,
        so it keeps its bend until it is lifted, and it bends passively by a fraction
        of its stance mates' bending (the paper saw leg 5 do so in turns). A lifted
        leg follows its chamber. Stroke in stance, recovery in swing: that is the gait.
        """
        if dt_s != self._dt:
            self._dt = dt_s
            self._a_e = 1.0 - math.exp(-dt_s / self.p["extension_tau_s"])
            self._a_b = 1.0 - math.exp(-dt_s / self.p["bending_tau_s"])
        a_e, a_b = self._a_e, self._a_b
        length, theta, stance = self.length_mm, self.theta_rad, self.stance
        target = self._target
        # the fits, held at the ends of their valid range (the chamber saturates); a
        # bending angle is never negative
        for j, (ch, coeffs, lo, hi, is_angle) in enumerate(self._fits):
            p = pressure_kpa[ch]
            if p < lo:
                p = lo
            elif p > hi:
                p = hi
            if len(coeffs) == 3:            # the paper's quadratics, Horner unrolled
                c0, c1, c2 = coeffs
                y = (c0 * p + c1) * p + c2
            else:
                y = 0.0
                for c in coeffs:
                    y = y * p + c
            if is_angle and not y > 0.0:
                y = 0.0
            target[j] = y
        k = self.p["passive_bend"]
        extent = self._extent
        l0 = self.cal.l0_mm
        cos = math.cos
        lagged = self._lagged
        mates = 0.0
        loaded = 0
        for leg, e, b in self._per_leg:
            length[leg] += a_e * (target[e] - length[leg])
            t = theta[leg]
            t = t + a_b * (target[b] - t)
            lagged[leg] = t
            if stance[leg]:
                if not loaded or t > mates:
                    mates = t
                loaded = 1
        for leg in range(1, 7):
            t = lagged[leg]
            if stance[leg]:
                t = max(theta[leg], t, k * mates)
            theta[leg] = t
            extent[leg] = l0 + length[leg] * cos(t)
        # the body rests on at least three feet: all within the band of the third highest
        third = sorted(extent.values())[-3]
        band = self.p["contact_band_mm"]
        for leg in range(1, 7):
            stance[leg] = extent[leg] >= third - band
        return extent
