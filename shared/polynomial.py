"""Pressure polynomials with a valid range, and their inverse inside that range.

Coefficients are highest degree first (as numpy.polyval). Used at command time only:
this is float math and allocates.
"""


class UnreachableError(ValueError):
    """A target outside what a model (or pose) can reach; the message names the interval."""


def _polyval(coeffs, x):
    y = 0.0
    for c in coeffs:
        y = y * x + c
    return y


def _deriv(coeffs):
    n = len(coeffs) - 1
    return [c * (n - i) for i, c in enumerate(coeffs[:-1])]


def _bisect(f, lo, hi, target, iters=80):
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
    knots = [lo] + _critical_points(d, lo, hi) + [hi]
    out = []
    for a, b in zip(knots, knots[1:]):
        fa, fb = _polyval(d, a), _polyval(d, b)
        if fa == 0.0 and lo < a < hi and a not in out:
            out.append(a)
        if (fa < 0.0) != (fb < 0.0) and fa != 0.0 and fb != 0.0:
            out.append(_bisect(lambda x: _polyval(d, x), a, b, 0.0))
    return sorted(out)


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
        ys = [self(p) for p in knots]
        self.y_min = min(ys)
        self.y_max = max(ys)

    def __call__(self, p_kpa):
        return _polyval(self.coeffs, p_kpa)

    def forward(self, p_kpa):
        """Output at pressure p; p outside the valid range is refused."""
        if not self.p_min_kpa <= p_kpa <= self.p_max_kpa:
            raise UnreachableError(
                "model %s: pressure %.3f kPa is outside its valid range [%g, %g] kPa"
                % (self.name, p_kpa, self.p_min_kpa, self.p_max_kpa))
        return self(p_kpa)

    def reachable(self):
        """(min, max) of the output over the valid pressure range."""
        return (self.y_min, self.y_max)

    def inverse(self, y):
        """The pressure (kPa) in the valid range that gives y.

        Where the fit folds back inside its range (one_w dips near -20 kPa), several
        pressures give the same y; the highest one is returned, on the rising branch
        that the fit's data follow.
        """
        if y != y or not self.y_min - 1e-9 <= y <= self.y_max + 1e-9:
            raise UnreachableError(
                "model %s: target %s %s is outside the reachable interval [%.3f, %.3f] %s "
                "(pressure range [%g, %g] kPa)"
                % (self.name, "%.3f" % y if y == y else "NaN", self.unit, self.y_min,
                   self.y_max, self.unit, self.p_min_kpa, self.p_max_kpa))
        best = None
        k = self._knots
        for a, b in zip(k, k[1:]):
            fa, fb = self(a), self(b)
            if min(fa, fb) - 1e-9 <= y <= max(fa, fb) + 1e-9:
                if abs(fa - y) <= 1e-12:
                    root = a
                elif abs(fb - y) <= 1e-12:
                    root = b
                else:
                    root = _bisect(self, a, b, y)
                if best is None or root > best:
                    best = root
        return best

    def within(self, p_min_kpa, p_max_kpa):
        """The same fit on the part of its range inside [p_min, p_max] (a channel's
        commandable range)."""
        lo, hi = max(self.p_min_kpa, p_min_kpa), min(self.p_max_kpa, p_max_kpa)
        if lo == self.p_min_kpa and hi == self.p_max_kpa:
            return self
        return PressureModel(self.name, self.coeffs, self.unit, lo, hi)
