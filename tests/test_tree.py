"""The tests test this working tree, not an installed copy."""
from pathlib import Path

import sorx
import sorx.desktop
import sorx.device
import sorx.sim2d

REPO = Path(__file__).resolve().parent.parent


def test_the_tests_import_the_working_tree():
    for mod, folder in ((sorx, "shared"), (sorx.desktop, "desktop"), (sorx.sim2d, "sim2d"),
                        (sorx.device, "device")):
        assert Path(mod.__file__).resolve().parent == REPO / folder, mod.__file__
