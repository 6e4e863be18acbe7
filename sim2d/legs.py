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

    def _static_length(self, leg, p_kpa):
        """The fit at p, held at the ends of its valid range (the chamber saturates)."""
        m = self.ext_model[leg]
        if p_kpa < m.p_min_kpa:
            p_kpa = m.p_min_kpa
        elif p_kpa > m.p_max_kpa:
            p_kpa = m.p_max_kpa
        return m(p_kpa)

    def _static_theta(self, p_kpa):
        m = self.theta_model
        if p_kpa < m.p_min_kpa:
            p_kpa = m.p_min_kpa
        elif p_kpa > m.p_max_kpa:
            p_kpa = m.p_max_kpa
        t = m(p_kpa)
        return t if t > 0.0 else 0.0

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
        lagged = {}
        for leg in range(1, 7):
            target_l = self._static_length(leg, pressure_kpa[self.ext_ch[leg]])
            self.length_mm[leg] += a_e * (target_l - self.length_mm[leg])
            target_t = self._static_theta(pressure_kpa[self.bend_ch[leg]])
            lagged[leg] = self.theta_rad[leg] + a_b * (target_t - self.theta_rad[leg])
        loaded = [l for l in range(1, 7) if self.stance[l]]
        mates = max([lagged[l] for l in loaded] or [0.0])
        k = self.p["passive_bend"]
        for leg in range(1, 7):
            if self.stance[leg]:
                self.theta_rad[leg] = max(self.theta_rad[leg], lagged[leg], k * mates)
            else:
                self.theta_rad[leg] = lagged[leg]
        extent = {leg: self.cal.l0_mm + self.length_mm[leg] * math.cos(self.theta_rad[leg])
                  for leg in range(1, 7)}
        # the body rests on at least three feet: all within the band of the third highest
        third = sorted(extent.values())[-3]
        band = self.p["contact_band_mm"]
        for leg in range(1, 7):
            self.stance[leg] = extent[leg] >= third - band
        return extent
