"""Check the import contracts in .importlinter (import-linter) against this tree.

The tree maps `sorx` to shared/ and its subpackages to sibling folders (setup.cfg's
package_dir), while import-linter reads a package from one folder: so the tree is
laid out as installed -- sorx/ holding desktop/, sim2d/, device/ -- in a temporary
folder, and lint-imports runs there. Exit status 0 when every contract is kept.

    python tools/check_layers.py
"""
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests"))
from tree_import import PACKAGES  # noqa: E402  (the package -> folder map)


def lay_out(root):
    """The tree's packages under `root` as an installed `sorx` is laid out."""
    for name, folder in sorted(PACKAGES.items()):
        target = Path(root, *name.split("."))
        target.mkdir(parents=True, exist_ok=True)
        for p in folder.iterdir():
            if p.suffix == ".py":
                shutil.copyfile(p, target / p.name)


def check(edit=None):
    """(returncode, output) of lint-imports on this tree's layout; `edit(root)`, if
    given, changes the laid-out copy first (a test's injected break)."""
    with tempfile.TemporaryDirectory(prefix="sorx-layers-") as root:
        lay_out(root)
        if edit is not None:
            edit(root)
        env = dict(os.environ, PYTHONPATH=root)
        r = subprocess.run([sys.executable, "-c",
                            "from importlinter.cli import lint_imports_command as c; c()",
                            "--no-cache", "--no-logo", str(REPO / ".importlinter")],
                           cwd=root, env=env, capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


if __name__ == "__main__":
    code, out = check()
    print(out, end="")
    sys.exit(code)
