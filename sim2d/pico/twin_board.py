"""The twin with an emulated Pico as its board: what `sorx deploy` would put on a
Pico (board file, calibration, firmware, core), staged in a folder by the desktop
(`sorx.desktop.deploy.staged_tree`), boots in rp2040js and drives the twin's
pneumatics; the twin's chambers answer on the Pico's I2C."""
import json
import os
import shutil

from .board import PicoBoard


class PicoTwin:
    """A Twin whose board is the emulated Pico: `write(bytes)` to its USB CDC,
    `step()` one 10 ms twin tick (the Pico runs 10 ms of emulated time), `read()`
    what the Pico sent."""

    def __init__(self, tree, seed=0, twin_params=None, robot=None, start=(0.0, 0.0, 0.0)):
        """`tree`: a folder holding the board's files (it is removed on close)."""
        from sorx.sim2d.twin import Twin
        self.tree = tree
        with open(os.path.join(tree, "board.json")) as f:
            self.cfg = json.load(f)
        self.board = PicoBoard(self.tree, self.cfg)
        self.twin = Twin(seed=seed, params=twin_params, board=self.board, robot=robot,
                         start=start)
        self.tick_s = self.twin.tick_us / 1e6
        self.frames = []          # the twin's mocap frames of the last step

    def write(self, data):
        self.board.write(data)

    def input_pending(self):
        return self.board.input_pending()

    def step(self):
        self.frames = self.twin.step()
        return self.frames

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
