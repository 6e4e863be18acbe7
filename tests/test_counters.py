"""Every counter of the core wraps at one of two periods (sorx.ticks): the tick count
at TICKS_PERIOD, as ticks do; every event counter at COUNT_PERIOD."""
import re
from pathlib import Path

from sorx import core, firmware, gaits, protocol, safety, ticks

SHARED = Path(__file__).resolve().parent.parent / "shared"
MASKS = {"_WRAP": (protocol, firmware), "_COUNT_MASK": (gaits, core, safety)}


def test_the_masks_are_the_two_periods():
    assert core._MASK == ticks.TICKS_PERIOD - 1
    for name, modules in MASKS.items():
        for m in modules:
            assert getattr(m, name) == ticks.COUNT_PERIOD - 1, (m.__name__, name)


def test_every_counter_in_the_core_wraps_by_one_of_those_masks():
    seen = 0
    for f in sorted(SHARED.glob("*.py")):
        for _name, mask in re.findall(r"([\w.]+) = \([\w.]+ \+ 1\) & (\w+)", f.read_text()):
            if mask == "0xFFFF":
                continue              # an id of 16 bits on the wire (frame seq, session)
            if mask == "_DTS_LAST":
                continue              # a ring buffer's index (safety's last 8 tick lengths)
            seen += 1
            assert mask in MASKS and f.stem in [m.__name__.split(".")[-1]
                                                for m in MASKS[mask]], (f.name, mask)
    assert seen >= 10
