"""The twin with an emulated Pico as its board: what `sorx deploy` would put on a
Pico (board file, calibration, firmware, core) boots in rp2040js and drives the
twin's pneumatics; the twin's chambers answer on the Pico's I2C."""
import json
import os
import shutil
import tempfile

from .board import PicoBoard


def staged_tree(board_file, calibration=None, overrides=None):
    """A folder holding exactly the tree `sorx deploy --dry-run --stage` writes, with
    `overrides` merged into its board.json (e.g. a shorter boot_vent_s)."""
    from sorx.desktop import deploy
    tree = tempfile.mkdtemp(prefix="sorx-pico-tree-")
    deploy.stage_tree(tree, board_file, "micropython", False, calibration)
    path = os.path.join(tree, "board.json")
    with open(path) as f:
        cfg = json.load(f)
    cfg.update(overrides or {})
    with open(path, "w") as f:
        json.dump(cfg, f)
    return tree, cfg


class PicoTwin:
    """A Twin whose board is the emulated Pico: `write(bytes)` to its USB CDC,
    `step()` one 10 ms twin tick (the Pico runs 10 ms of emulated time), `read()`
    what the Pico sent."""

    def __init__(self, board_file="pico_ads1115", seed=0, calibration=None,
                 board_overrides=None, twin_params=None, robot=None, start=(0.0, 0.0, 0.0),
                 flash=None, fine_us=None):
        """flash: boot from this littlefs image file instead of the staged tree (a
        blank flash if it does not exist yet; `save_flash()` writes it back).
        fine_us: while host bytes are in flight to a board whose firmware is not
        running (its REPL: mpremote), step the Pico this many us at a time (the
        twin's plant still ticks every 10 ms), so that a reply leaves as soon as
        the board wrote it."""
        from sorx.sim2d.twin import Twin
        self.tree, self.cfg = staged_tree(board_file, calibration, board_overrides)
        self.flash = flash
        self.board = PicoBoard(None if flash else self.tree, self.cfg, fs_image=flash)
        self.twin = Twin(seed=seed, params=twin_params, board=_Catchup(self), robot=robot,
                         start=start)
        self.tick_s = self.twin.tick_us / 1e6
        self.frames = []          # the twin's mocap frames of the last step
        self.fine_us = fine_us
        self._ahead_us = 0        # emulated time the Pico ran past the twin's last tick
        self._fine_left_us = 0
        self._since_frame_us = FRAMES_QUIET_US

    def write(self, data):
        self.board.write(data)
        self._fine_left_us = FINE_AFTER_US

    def step(self):
        """One 10 ms twin tick, or (fine_us, host bytes in flight) one fine step of
        the Pico; returns the twin's mocap frames of a tick, else []."""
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

    def read(self):
        out = bytes(self.twin.board_rx)
        self.twin.board_rx.clear()
        return out

    def close(self):
        self.board.close()
        shutil.rmtree(self.tree, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


FINE_AFTER_US = 50000         # fine steps go on this long after the host's last bytes
FRAMES_QUIET_US = 500000      # ... once the firmware has sent no frame for this long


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
