"""Each property of controller_props fails on a controller broken in the way it guards
against: the properties can fail, so their passing means something."""
import pytest
from hypothesis import Phase

from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE, PressureController

from controller_props import PROPERTIES


class BothPaths(PressureController):
    """Depressurizing also opens the pressurize path (a wiring-table bug)."""

    def update(self, real_pa):
        super().update(real_pa)
        for i in range(self.n):
            if self.mode[i] == DEPRESSURIZE and self.open_out[i]:
                self.open_in[i] = 1
        self._outputs()


class NoHysteresis(PressureController):
    """Opens as soon as the reading is below desired: no threshold, chatters."""

    def update(self, real_pa):
        super().update(real_pa)
        for i in range(self.n):
            if self.mode[i] == PRESSURIZE and real_pa[i] < self.desired_pa[i] \
                    and real_pa[i] <= self.limit_pa[i]:
                self.open_in[i] = 1
        self._outputs()


class EarlyStop(PressureController):
    """Stops pressurizing at desired - eps instead of at desired."""

    def update(self, real_pa):
        super().update(real_pa)
        for i in range(self.n):
            if self.mode[i] == PRESSURIZE and real_pa[i] < self.desired_pa[i] - self.eps_pa[i]:
                self.open_in[i] = 0
        self._outputs()


class IgnoresLimit(PressureController):
    def update(self, real_pa):
        saved = [self.limit_pa[i] for i in range(self.n)]
        for i in range(self.n):
            self.limit_pa[i] = 1 << 30
        super().update(real_pa)
        for i in range(self.n):
            self.limit_pa[i] = saved[i]


class SticksOnModeChange(PressureController):
    def command(self, i, mode, desired_pa):
        self.mode[i] = mode
        self.desired_pa[i] = desired_pa
        self.venting[i] = 0


class LastChannelWinsPump(PressureController):
    """A shared pump follows the last channel that uses it, not any of them."""

    def _outputs(self):
        super()._outputs()
        for i in range(self.n):
            self.pumps[self.pump_in[i]] = self.open_in[i]
            self.pumps[self.pump_out[i]] = self.open_out[i]


MUTANTS = {
    "never_both_paths": BothPaths,
    "other_mode_off": BothPaths,
    "no_chatter": NoHysteresis,
    "thresholds": EarlyStop,
    "over_limit": IgnoresLimit,
    "mode_change": SticksOnModeChange,
    "shared_pumps": LastChannelWinsPump,
}


def test_every_property_has_a_mutant():
    assert set(MUTANTS) == set(PROPERTIES)


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_property_fails_on_its_mutant(name):
    # derandomized: the same examples every run, so this cannot pass by luck; no
    # shrinking: finding the failure is the point, not its smallest form
    test = PROPERTIES[name](MUTANTS[name], derandomize=True, database=None,
                            phases=[Phase.generate])
    with pytest.raises(AssertionError):
        test()
