"""The STOP flag that outlives a reset.

A started machine.WDT cannot be stopped (RP2040, ESP32), so after STOP the firmware
cannot simply return to the REPL: the watchdog would reset the board within
``wdt_ms`` and main.py would start the loop again under the feet of `sorx deploy`.
Instead main.py sets this flag and resets the board itself; on the next boot main.py
takes the flag (clearing it), leaves every actuator off, starts no watchdog and gives
the REPL to the deploy for as long as it needs. The reset at the end of a deploy
boots into the firmware again.
"""
import os

PATH = "/sorx_stopped"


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
