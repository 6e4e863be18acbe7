"""Pressure polynomials with a valid range, and their inverse inside that range.

Coefficients are highest degree first (as numpy.polyval). Float math: command time
only. Fits of degree 1 and 2 (the paper's) are inverted in closed form, so that a
set-gait command stays small on a board; higher degrees are bisected on each
monotone piece of the range.
"""
import math


class UnreachableError(ValueError):
    """A target outside what a model (or pose) can reach; the message names the interval.
    It is formatted from `values` when read (str), not when raised: a board's set-gait
    turns it into a reason code and never reads it, and formatting its floats is most of
    an unreachable set-gait's cost there."""

    def __init__(self, fmt, values=None):
        super().__init__(fmt, values)    # (both: a copy made from args formats the same)
        self.fmt = fmt
        self.values = values

    def __str__(self):
        return self.fmt if self.values is None else self.fmt % self.values


def _polyval(coeffs, x):
    y = 0.0
    for c in coeffs:
        y = y * x + c
    return y


def _deriv(coeffs):
    n = len(coeffs) - 1
    return [c * (n - i) for i, c in enumerate(coeffs[:-1])]


def _bisect(f, lo, hi, target, iters=80):
    """A root of f = target in [lo, hi], which must bracket it."""
    flo = f(lo) - target
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        fm = f(mid) - target
        if (fm <= 0.0) == (flo <= 0.0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _critical_points(coeffs, lo, hi):
    """Points in (lo, hi) where the polynomial's slope changes sign."""
    d = _deriv(coeffs)
    if len(d) <= 1:
        return []
    if len(d) == 2:                     # a quadratic: its vertex
        if d[0] == 0.0:
            return []
        v = -d[1] / d[0]
        return [v] if lo < v < hi else []
    knots = [lo] + _critical_points(d, lo, hi) + [hi]
    out = []
    for a, b in zip(knots, knots[1:]):
        fa, fb = _polyval(d, a), _polyval(d, b)
        if fa == 0.0 and lo < a < hi and a not in out:
            out.append(a)
        if (fa < 0.0) != (fb < 0.0) and fa != 0.0 and fb != 0.0:
            out.append(_bisect(lambda x: _polyval(d, x), a, b, 0.0))
    return sorted(out)


def _quadratic_roots(a, b, c):
    """Real roots of a p^2 + b p + c = 0 (a != 0), the numerically stable way; a
    slightly negative discriminant (a target at the vertex, rounded) counts as 0."""
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        if disc < -1e-9 * (b * b + abs(4.0 * a * c)):
            return ()
        disc = 0.0
    s = math.sqrt(disc)
    q = -0.5 * (b + s) if b >= 0.0 else -0.5 * (b - s)
    if q == 0.0:
        return (0.0,)
    return (q / a, c / q)


class PressureModel:
    """y = poly(p) for p (kPa) in [p_min, p_max]; y in `unit` (mm or rad)."""

    def __init__(self, name, coeffs, unit, p_min_kpa, p_max_kpa):
        if not coeffs:
            raise ValueError("model %s: no coefficients" % name)
        if not p_min_kpa < p_max_kpa:
            raise ValueError("model %s: empty range [%r, %r] kPa" % (name, p_min_kpa, p_max_kpa))
        self.name = name
        self.coeffs = [float(c) for c in coeffs]
        self.unit = unit
        self.p_min_kpa = float(p_min_kpa)
        self.p_max_kpa = float(p_max_kpa)
        knots = [self.p_min_kpa] + _critical_points(self.coeffs, self.p_min_kpa,
                                                     self.p_max_kpa) + [self.p_max_kpa]
        self._knots = knots
        self._values = [self(p) for p in knots]
        self.y_min = min(self._values)
        self.y_max = max(self._values)
        self._tol = 1e-9 * max(1.0, abs(self.y_min), abs(self.y_max))

    def __call__(self, p_kpa):
        return _polyval(self.coeffs, p_kpa)

    def forward(self, p_kpa):
        """Output at pressure p; p outside the valid range is refused."""
        if not self.p_min_kpa <= p_kpa <= self.p_max_kpa:
            raise UnreachableError(
                "model %s: pressure %.3f kPa is outside its valid range [%g, %g] kPa",
                (self.name, p_kpa, self.p_min_kpa, self.p_max_kpa))
        return self(p_kpa)

    def reachable(self):
        """(min, max) of the output over the valid pressure range."""
        return (self.y_min, self.y_max)

    def refuse(self, y):
        return UnreachableError(
            "model %s: target %s %s is outside the reachable interval [%.3f, %.3f] %s "
            "(pressure range [%g, %g] kPa)",
            (self.name, "%.3f" % y if y == y else "NaN", self.unit, self.y_min,
             self.y_max, self.unit, self.p_min_kpa, self.p_max_kpa))

    def inverse(self, y):
        """The pressure (kPa) in the valid range that gives y.

        Where the fit folds back inside its range (one_w dips near -20 kPa), several
        pressures give the same y; the highest one is returned, on the rising branch
        that the fit's data follow. A target within a rounding (1e-9 of the output's
        scale) of the reachable interval's end is taken as that end.
        """
        tol = self._tol
        if y != y or not self.y_min - tol <= y <= self.y_max + tol:
            raise self.refuse(y)
        # the highest root: the monotone pieces from the top of the range down, first
        # those that bracket y, then (a rounding past an end) the nearest end
        r = self._scan(y, 0.0)
        if r is None:
            r = self._scan(y, tol)
        if r is None:
            raise self.refuse(y)              # not reached: y is inside [y_min, y_max]
        return r

    def _scan(self, y, tol):
        k = self._knots
        v = self._values
        for j in range(len(k) - 2, -1, -1):
            a, b = k[j], k[j + 1]
            fa, fb = v[j], v[j + 1]
            lo_v, hi_v = (fa, fb) if fa <= fb else (fb, fa)
            if not lo_v - tol <= y <= hi_v + tol:
                continue
            # a target at (or a rounding past) a piece's end is that end, never a
            # bisection of an interval that does not bracket it
            if y >= hi_v:
                return b if fb >= fa else a
            if y <= lo_v:
                return a if fb >= fa else b
            return self._root_in(a, b, y)
        return None

    def _root_in(self, a, b, y):
        """The root of poly = y inside the monotone piece [a, b], which brackets it."""
        cs = self.coeffs
        if len(cs) == 2 and cs[0] != 0.0:
            return min(max((y - cs[1]) / cs[0], a), b)
        if len(cs) == 3 and cs[0] != 0.0:
            best = None
            for r in _quadratic_roots(cs[0], cs[1], cs[2] - y):
                if a - 1e-9 <= r <= b + 1e-9:
                    r = min(max(r, a), b)
                    if best is None or r > best:
                        best = r
            if best is not None and abs(self(best) - y) <= self._tol:
                return best
        return _bisect(self, a, b, y)

    def within(self, p_min_kpa, p_max_kpa):
        """The same fit on the part of its range inside [p_min, p_max] (a channel's
        commandable range)."""
        lo, hi = max(self.p_min_kpa, p_min_kpa), min(self.p_max_kpa, p_max_kpa)
        if lo == self.p_min_kpa and hi == self.p_max_kpa:
            return self
        return PressureModel(self.name, self.coeffs, self.unit, lo, hi)


def falls_near(model, p_from_kpa):
    """Where in [p_from, p_max] the model's output stops rising with pressure (its
    slope changes sign, or it is flat there), or None where it rises throughout."""
    lo, hi = max(p_from_kpa, model.p_min_kpa), model.p_max_kpa
    if not lo < hi:
        return None
    turns = _critical_points(model.coeffs, lo, hi)
    if turns:
        return turns[0]
    d = _deriv(model.coeffs)
    return None if d and _polyval(d, 0.5 * (lo + hi)) > 0.0 else lo


# A SoRX leg's models: (name, lowest, highest output over the model's range). A leg
# lengthens (one_w, two_w: the extension chambers, mm) and bends (theta, rad) by
# pressurizing; a fit outside these is no leg's (a 2 m leg, a leg of length 0).
LEG_MODELS = (("one_w", 0.0, 1000.0), ("two_w", 0.0, 1000.0), ("theta", -1.5708, 1.5708))


def check_leg_models(models):
    """Refuse (ValueError, one line) models that are not a leg's: each must rise with
    pressure over the positive part of its range -- where the controller inverts it,
    so a dip there would make two pressures one length (the paper's quadratics dip
    below -14 kPa, where a chamber is flat anyway; the inverse handles that part) --
    and stay within LEG_MODELS' bounds over its whole range."""
    for name, y_lo, y_hi in LEG_MODELS:
        m = models[name]
        at = falls_near(m, 0.0)
        if at is not None:
            raise ValueError("model %s falls or is flat near %.1f kPa, within [%g, %g] kPa "
                             "where pressure must lengthen (or bend) the leg"
                             % (name, at, max(m.p_min_kpa, 0.0), m.p_max_kpa))
        if m.y_min < y_lo or m.y_max > y_hi:
            raise ValueError("model %s gives %.4g to %.4g %s over [%g, %g] kPa: no leg's "
                             "(a leg's is within [%g, %g] %s)"
                             % (name, m.y_min, m.y_max, m.unit, m.p_min_kpa, m.p_max_kpa,
                                y_lo, y_hi, m.unit))
