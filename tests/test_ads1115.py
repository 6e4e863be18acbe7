"""The ADS1115 driver files every reading under the input whose conversion produced
it, whatever the bus does (device/ads1115.py on a fake bus, CPython)."""
import sys

import pytest
from hypothesis import given, settings, strategies as st
from strength import examples

import mpy


@pytest.fixture(scope="module")
def ADS1115():
    sys.path.insert(0, str(mpy.TESTS / "mpfakes"))     # micropython.const
    sys.path.insert(0, str(mpy.DEVICE))
    import ads1115
    return ads1115.ADS1115


class Bus:
    """One ADS1115: input k converts to 1000 * (k + 1); fail[i] makes the i-th call
    raise OSError ("w" config writes, "r" conversion reads)."""

    def __init__(self, fails):
        self.fails = fails
        self.calls = 0
        self.mux = None

    def _maybe(self):
        i = self.calls
        self.calls += 1
        if i in self.fails:
            raise OSError(5)

    def writeto(self, addr, buf):
        self._maybe()
        assert buf[0] == 1
        self.mux = ((buf[1] >> 4) & 7) - 4

    def readfrom_mem_into(self, addr, reg, buf):
        self._maybe()
        v = 1000 * (self.mux + 1)
        buf[0], buf[1] = v >> 8, v & 0xFF


@settings(max_examples=examples(300), database=None)
@given(fails=st.sets(st.integers(0, 80), max_size=30))
def test_a_reading_is_never_filed_under_the_wrong_input(ADS1115, fails):
    bus = Bus(fails)
    chip = ADS1115(bus, 0x48)
    for _ in range(40):
        chip.poll()
        for k in range(4):
            if chip.ok[k]:
                assert chip.value[k] == 1000 * (k + 1), (k, chip.value)


def test_a_failed_config_write_costs_that_input_a_stale_reading_not_its_validity(ADS1115):
    bus = Bus(set())
    chip = ADS1115(bus, 0x48)
    for _ in range(8):
        chip.poll()
    assert chip.ok == [True] * 4
    # the next start is of input (mux + 1): make exactly that config write fail
    nxt = (chip._mux + 1) & 3
    bus.fails = {bus.calls + 1}                 # the read succeeds, the write fails
    chip.poll()
    assert chip.ok == [True] * 4 and chip.value[nxt] == 1000 * (nxt + 1)
    assert not chip._started                     # nothing is converting: no read next
    calls = bus.calls
    chip.poll()                                  # starts the input after it
    assert bus.calls == calls + 1
    for _ in range(8):
        chip.poll()
    assert chip.ok == [True] * 4 and max(chip._age) < 4    # read again next round


def test_one_failed_read_ages_that_input_and_two_rounds_without_one_invalidate_it(ADS1115):
    """A single EIO leaves the input's last value with its age growing (the core's
    safety bounds an old reading); an input unread for _STALE polls is invalid."""
    bus = Bus(set())
    chip = ADS1115(bus, 0x48)
    for _ in range(8):
        chip.poll()
    m = chip._mux                                # converting: read by the next poll
    bus.fails = {bus.calls}                      # that read fails
    chip.poll()
    assert chip.ok[m] and chip.value[m] == 1000 * (m + 1) and chip._age[m] >= 4
    for _ in range(4):
        chip.poll()
    assert chip.ok == [True] * 4 and chip._age[m] < 4
    # every read of that input fails: invalid once it has gone _STALE polls unread
    for _ in range(12):
        if chip._mux == m and chip._started:
            bus.fails = {bus.calls}
        chip.poll()
    assert not chip.ok[m] and all(chip.ok[k] for k in range(4) if k != m)


def test_a_chip_that_drops_off_the_bus_invalidates_all_its_inputs_in_two_polls(ADS1115):
    """Two polls without one transfer succeeding: every input invalid at once (the
    core closes their channels: a fill must not run on readings that age unseen);
    a poll whose read and write both fail once (a glitch) invalidates none."""
    bus = Bus(set())
    chip = ADS1115(bus, 0x48)
    for _ in range(8):
        chip.poll()
    bus.fails = {bus.calls, bus.calls + 1}
    chip.poll()
    chip.poll()
    assert chip.ok == [True] * 4
    for _ in range(8):
        chip.poll()
    bus.fails = set(range(bus.calls, bus.calls + 1000))
    chip.poll()
    assert chip.ok == [True] * 4
    chip.poll()
    assert chip.ok == [False] * 4
    for _ in range(6):
        chip.poll()
    assert chip.ok == [False] * 4
    bus.fails = set()                            # back: each input valid once read
    for _ in range(5):
        chip.poll()
    assert chip.ok == [True] * 4 and [chip.value[k] for k in range(4)] == [
        1000 * (k + 1) for k in range(4)]
