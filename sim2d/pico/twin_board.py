"""The twin with an emulated Pico as its board: what `sorx deploy` would put on a
Pico (board file, calibration, firmware, core) boots in rp2040js and drives the
twin's pneumatics; the twin's chambers answer on the Pico's I2C."""
import json
import os
import shutil
import tempfile

from .board import PicoBoard


def staged_tree(board_file, calibration=None, overrides=None, files=None):
    """A folder holding exactly the tree `sorx deploy --dry-run --stage` writes, with
    `overrides` merged into its board.json (e.g. a shorter boot_vent_s), and `files`
    ({path: text}, a test's fault injection) written over it."""
    from sorx.desktop import deploy
    tree = tempfile.mkdtemp(prefix="sorx-pico-tree-")
    deploy.stage_tree(tree, board_file, "micropython", False, calibration)
    for name, text in (files or {}).items():
        with open(os.path.join(tree, name), "w") as f:
            f.write(text)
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
                 files=None):
        from sorx.sim2d.twin import Twin
        self.tree, self.cfg = staged_tree(board_file, calibration, board_overrides, files)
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
