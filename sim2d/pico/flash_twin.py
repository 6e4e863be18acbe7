"""The twin with an emulated Pico whose file system lives in a littlefs image file:
blank until `sorx deploy` fills it (MicroPython formats a blank flash on its first
boot), written back on request, kept across resets. For `sorx sim serve --board pico
--flash FILE`."""
import json
import os

from .board import PicoBoard
from .twin_board import PicoTwin

FINE_AFTER_US = 50000         # fine steps go on this long after the host's last bytes
FRAMES_QUIET_US = 500000      # ... once the firmware has sent no frame for this long


class FlashPicoTwin(PicoTwin):
    """A PicoTwin booted from the image file `flash` (blank if it does not exist yet)
    instead of the staged tree; the staged tree's board file still gives the twin its
    pins (`tree`: a folder `sorx.desktop.deploy.staged_tree` wrote, removed on close).

    fine_us: while host bytes are in flight to a board whose firmware is not running
    (its REPL: mpremote), step the Pico this many us at a time (the twin's plant
    still ticks every 10 ms), so that a reply leaves as soon as the board wrote it."""

    def __init__(self, flash, tree, seed=0, twin_params=None, robot=None,
                 start=(0.0, 0.0, 0.0), fine_us=None):
        from sorx.sim2d.twin import Twin
        self.tree = tree
        with open(os.path.join(tree, "board.json")) as f:
            self.cfg = json.load(f)
        self.flash = flash
        self.board = PicoBoard(None, self.cfg, fs_image=flash)
        self.twin = Twin(seed=seed, params=twin_params, board=_Catchup(self), robot=robot,
                         start=start)
        self.tick_s = self.twin.tick_us / 1e6
        self.frames = []
        self.fine_us = fine_us
        self._ahead_us = 0        # emulated time the Pico ran past the twin's last tick
        self._fine_left_us = 0
        self._since_frame_us = FRAMES_QUIET_US

    def write(self, data):
        self.board.write(data)
        self._fine_left_us = FINE_AFTER_US

    def step(self):
        """One 10 ms twin tick, or (fine_us, host bytes in flight, no frames) one fine
        step of the Pico; returns the twin's mocap frames of a tick, else []."""
        if self.fine_us and self._since_frame_us >= FRAMES_QUIET_US and (
                self._fine_left_us > 0 or self.board.tx_queued):
            self._fine_left_us -= self.fine_us
            rx = self.board.step(self.fine_us, self.twin.plant.pressure_kpa)
            self._saw(rx, self.fine_us)
            self.twin.board_rx += rx
            self.twin.plant.command(*self.board.actuators())
            self._ahead_us += self.fine_us
            if self._ahead_us < self.twin.tick_us:
                self.frames = []
                return self.frames
        n = len(self.twin.board_rx)
        us = self.twin.tick_us - self._ahead_us
        self.frames = self.twin.step()
        self._saw(self.twin.board_rx[n:], us)
        return self.frames

    def _saw(self, rx, us):
        # the firmware's frames end in 0x00, which REPL text never holds: while they
        # flow, the firmware answers on its own 10 ms tick and fine steps only cost
        self._since_frame_us = 0 if b"\x00" in rx else self._since_frame_us + us

    def save_flash(self, path=None):
        """Write the Pico's file system back to `path` (default: the flash file)."""
        return self.board.save_fs(path or self.flash)


class _Catchup:
    """The twin's view of the Pico: a tick runs it only for the part of the 10 ms
    that fine steps have not run yet."""

    def __init__(self, pt):
        self.pt = pt

    def step(self, us, pressures_kpa):
        pt = self.pt
        left = us - pt._ahead_us
        pt._ahead_us = 0
        return pt.board.step(left, pressures_kpa) if left > 0 else b""

    def actuators(self):
        return self.pt.board.actuators()
