"""The STOP flag that outlives a reset.

A started machine.WDT cannot be stopped (RP2040, ESP32), so after STOP the firmware
cannot simply return to the REPL: the watchdog would reset the board within
``wdt_ms`` and main.py would start the loop again under the feet of `sorx deploy`.
Instead main.py sets this flag and resets the board itself; on the next boot main.py
takes the flag (clearing it), leaves every actuator off, starts no watchdog and gives
the REPL to the deploy for as long as it needs. The reset at the end of a deploy
boots into the firmware again.

On an RP2040 the flag is a watchdog scratch register: it survives a watchdog or
software reset (not a power cycle, after which the firmware should run anyway) and
wears no flash. Elsewhere it is a small file.
"""
import os
import sys

PATH = "/sorx_stopped"
_SCRATCH0 = 0x4005800C      # RP2040 WATCHDOG_BASE + SCRATCH0 (the bootrom uses 4-7)
_MAGIC = 0x0570F5A1


def default_flag():
    return ScratchFlag() if sys.platform == "rp2" else FileFlag()


class ScratchFlag:
    """The flag in the RP2040's watchdog scratch register 0."""

    def __init__(self, mem32=None, addr=_SCRATCH0):
        if mem32 is None:
            import machine
            mem32 = machine.mem32
        self.mem32 = mem32
        self.addr = addr

    def set(self):
        self.mem32[self.addr] = _MAGIC

    def take(self):
        if self.mem32[self.addr] != _MAGIC:
            return False
        self.mem32[self.addr] = 0
        return True


class FileFlag:
    """The flag as a small file on the board's flash."""

    def __init__(self, path=PATH):
        self.path = path

    def set(self):
        with open(self.path, "w") as f:
            f.write("STOP\n")

    def take(self):
        """True (and the flag cleared) if it was set."""
        try:
            os.stat(self.path)
        except OSError:
            return False
        os.remove(self.path)
        return True
