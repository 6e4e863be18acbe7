"""Click types for numbers a command takes: finite, so a bound check means what it says."""
import math

import click


class Finite(click.ParamType):
    """A float that is a number: click's FLOAT takes "nan" and "inf", and every bound
    check with a NaN is false, so it would pass any range and turn a check off."""
    name = "float"

    def convert(self, value, param, ctx):
        v = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(v):
            self.fail("%s is not a finite number" % (value,), param, ctx)
        return v


class FiniteRange(click.FloatRange):
    """click.FloatRange that refuses NaN and infinities first (a NaN passes its bounds)."""

    def convert(self, value, param, ctx):
        return super().convert(Finite().convert(value, param, ctx), param, ctx)


FINITE = Finite()
