"""The layering is a checked rule: the import contracts of .importlinter (the core
imports nothing of the desktop, the twin or the firmware files; the twin nothing of
the desktop; the firmware files only the core; the desktop's libraries none of its
commands), run by import-linter on this tree."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
import check_layers  # noqa: E402


def test_every_import_contract_is_kept():
    code, out = check_layers.check()
    assert code == 0 and "4 kept, 0 broken" in out, out


@pytest.mark.parametrize("module, line, contract", [
    ("sorx/tracking.py", "from sorx.desktop import cli", "The core"),
    ("sorx/ticks.py", "import sorx.device.board_config", "The core"),
    ("sorx/sim2d/serve.py", "from sorx.desktop import deploy", "The twin"),
    ("sorx/device/main.py", "from sorx.sim2d import twin", "The firmware files"),
    ("sorx/desktop/teleop.py", "from sorx.desktop.commands import cmd_board",
     "The desktop's libraries"),
])
def test_an_import_across_a_layer_breaks_its_contract(module, line, contract):
    def edit(root):
        with open(Path(root, module), "a") as f:
            f.write("\n%s\n" % line)
    code, out = check_layers.check(edit)
    assert code == 1 and contract in out.split("Broken contracts")[1], out
