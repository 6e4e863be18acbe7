import pytest

from sorx import calibration
from sorx.core import Core
from sorx.ticks import ManualClock

from fake_hal import FakeHAL


@pytest.fixture(scope="session")
def cal():
    return calibration.load()


@pytest.fixture
def rig(cal):
    """A core on a fake HAL and a manual clock: (core, hal, clock)."""
    hal = FakeHAL()
    clock = ManualClock()
    core = Core(hal, clock, cal, command_timeout_ms=0)
    return core, hal, clock
