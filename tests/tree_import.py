"""Import `sorx` from this working tree, whatever is installed: the tests test the
tree (a non-editable `pip install .` would otherwise be what CPython imports, while
the MicroPython tiers stage the tree's files). conftest.py installs the finder for
the test process; a test's subprocess runs `python tests/tree_import.py -m MODULE`."""
import importlib.abc
import importlib.util
import runpy
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PACKAGES = {
    "sorx": REPO / "shared",
    "sorx.desktop": REPO / "desktop",
    "sorx.desktop.commands": REPO / "desktop" / "commands",
    "sorx.desktop.urlhandler": REPO / "desktop" / "urlhandler",
    "sorx.sim2d": REPO / "sim2d",
    "sorx.sim2d.pico": REPO / "sim2d" / "pico",
    "sorx.device": REPO / "device",
}


class TreeFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        d = PACKAGES.get(name)
        if d is None:
            return None
        return importlib.util.spec_from_file_location(
            name, d / "__init__.py", submodule_search_locations=[str(d)])


def install():
    if not any(isinstance(f, TreeFinder) for f in sys.meta_path):
        for name in [m for m in sys.modules if m == "sorx" or m.startswith("sorx.")]:
            del sys.modules[name]
        sys.meta_path.insert(0, TreeFinder())


def command(*args):
    """argv that runs `python -m sorx.desktop.cli ARGS` on the tree's sorx."""
    return [sys.executable, str(Path(__file__).resolve()), "-m", "sorx.desktop.cli"] + list(args)


class WasmHook(importlib.abc.MetaPathFinder):
    """A test's subprocess: wasmtime, once something imports it, with the run's compiled
    MicroPython (wasm_cache; a process that runs none never imports wasmtime)."""

    def find_spec(self, name, path=None, target=None):
        if name != "wasmtime":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None:
            return spec
        real = spec.loader

        class Loader(importlib.abc.Loader):
            def create_module(self, spec):
                return real.create_module(spec)

            def exec_module(self, module):
                real.exec_module(module)
                import wasm_cache
                wasm_cache.install()
        spec.loader = Loader()
        return spec


if __name__ == "__main__":
    install()
    import os
    if os.environ.get("SORX_WASM_CACHE"):
        sys.meta_path.insert(0, WasmHook())
    if len(sys.argv) >= 3 and sys.argv[1] == "-m":
        mod = sys.argv[2]
        sys.argv = [mod] + sys.argv[3:]
        runpy.run_module(mod, run_name="__main__", alter_sys=True)
