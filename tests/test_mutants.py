"""Each property of controller_props fails on a controller broken in the way it guards
against: the properties can fail, so their passing means something."""
import pytest
from hypothesis import Phase

import still_calibration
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

    def update(self, real_pa, now_us=-1):
        super().update(real_pa, now_us)
        for i in range(self.n):
            self.pumps[self.pump_in[i]] = self.open_in[i]
            self.pumps[self.pump_out[i]] = self.open_out[i]


class StaleFollowWindow(PressureController):
    """A mode change leaves the old follow window running (the fast path for closed
    channels would then judge a reopened path by when it first opened)."""

    def command(self, i, mode, desired_pa):
        on = self.follow_on[i]
        super().command(i, mode, desired_pa)
        self.follow_on[i] = on


MUTANTS = {
    "never_both_paths": BothPaths,
    "other_mode_off": BothPaths,
    "no_chatter": NoHysteresis,
    "thresholds": EarlyStop,
    "over_limit": IgnoresLimit,
    "mode_change": SticksOnModeChange,
    "shared_pumps": LastChannelWinsPump,
    "fresh_follow": StaleFollowWindow,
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


# ---- the core's behaviours of tests/test_core.py, on cores broken the way they guard
# against: each check must fail there

from fake_hal import FakeHAL  # noqa: E402
from sorx import calibration  # noqa: E402
from sorx.core import Core  # noqa: E402
from sorx.gaits import GaitScheduler  # noqa: E402
from sorx.ticks import ManualClock  # noqa: E402

import test_core  # noqa: E402


class GaitIgnoresFaults(GaitScheduler):
    def update(self, now_us, ctrl, real_pa, fault):
        super().update(now_us, ctrl, real_pa, bytearray(len(fault)))


class VentAlwaysDown(PressureController):
    def vent(self, i, real_pa, now_us=0):
        super().vent(i, abs(real_pa), now_us)


class ManualKeepsGait(Core):
    def set_channel(self, ch, mode, desired_pa):
        stop = self.gaits.stop
        self.gaits.stop = lambda: None
        try:
            return super().set_channel(ch, mode, desired_pa)
        finally:
            self.gaits.stop = stop


def _rig(core_cls=Core, gaits_cls=None, ctrl_cls=None):
    cal = still_calibration.load()
    hal, clock = FakeHAL(), ManualClock()
    core = core_cls(hal, clock, cal, command_timeout_ms=0)
    if gaits_cls:
        core.gaits = gaits_cls(cal)
    if ctrl_cls:
        core.ctrl.__class__ = ctrl_cls
    return core, hal, clock


CORE_MUTANTS = {
    "check_sensor_fault_keeps_its_channel_off_for_the_rest_of_the_gait":
        dict(gaits_cls=GaitIgnoresFaults),
    "check_vent_up_from_vacuum_pressurizes_to_atmosphere": dict(ctrl_cls=VentAlwaysDown),
    "check_a_manual_command_after_a_gait_reports_manual": dict(core_cls=ManualKeepsGait),
}


@pytest.mark.parametrize("check", sorted(CORE_MUTANTS))
def test_core_check_passes_on_the_core_and_fails_on_its_mutant(check):
    getattr(test_core, check)(*_rig())
    with pytest.raises(AssertionError):
        getattr(test_core, check)(*_rig(**CORE_MUTANTS[check]))
