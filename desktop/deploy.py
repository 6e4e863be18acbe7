"""What goes on a board, and how it gets there (mpremote for MicroPython, a plain copy
to the CIRCUITPY drive for CircuitPython)."""
import ast
import json
import os
import shutil
import subprocess
import tempfile
from importlib import resources

# entry points stay source: the runtimes look for these names
ENTRY = {"micropython": ("main.py", "boot.py"),
         "circuitpython": ("code.py", "boot.py")}
SKIP = {"micropython": ("code.py", "hal_circuitpython.py", "__init__.py"),
        "circuitpython": ("main.py", "hal_machine.py", "usb_stream.py", "maintenance.py",
                          "fast_codec.py", "fast_sensors.py", "__init__.py")}


def _dir(package):
    return str(resources.files(package))


def boards():
    d = os.path.join(_dir("sorx.device"), "boards")
    return sorted(f[:-5] for f in os.listdir(d) if f.endswith(".json"))


def board_file(name_or_path):
    if os.path.isfile(name_or_path):
        return name_or_path
    p = os.path.join(_dir("sorx.device"), "boards", name_or_path + ".json")
    if not os.path.isfile(p):
        raise ValueError("no board %r: give a board file or one of %s"
                         % (name_or_path, ", ".join(boards())))
    return p


def check_board(path, runtime):
    """The board file, checked by the very code the board runs at boot."""
    from sorx.device import board_config
    try:
        cfg = board_config.load(path)
    except (OSError, board_config.BoardError) as e:
        raise ValueError(str(e))
    if cfg.get("runtime", runtime) != runtime:
        raise ValueError("board file %s is for %s, not %s (--runtime)"
                         % (path, cfg["runtime"], runtime))
    return cfg


def merged_calibration(path):
    """The complete calibration the board will load: `path` merged over the shipped
    default and validated, as JSON text (a partial file copied as it is would replace
    the default the board merges over)."""
    from sorx import calibration
    try:
        cal = calibration.load(path)
    except (OSError, calibration.CalibrationError) as e:
        raise ValueError("calibration: %s" % e)
    return json.dumps(cal.data, indent=1, sort_keys=True)


def plan(board, runtime="micropython", compile_=False, calibration=None):
    """[(source path, board path)] in copy order; a generated file's source is
    GENERATED + what it is (see stage)."""
    if runtime not in ENTRY:
        raise ValueError("runtime must be micropython or circuitpython")
    check_board(board_file(board), runtime)
    if calibration:
        merged_calibration(calibration)
    if compile_ and runtime != "micropython":
        raise ValueError("--compile makes MicroPython .mpy files; CircuitPython has its own mpy-cross")
    core = _dir("sorx")
    dev = _dir("sorx.device")
    files = []
    for f in sorted(os.listdir(core)):
        if f.endswith(".py") or f == "calibration.json":
            files.append((os.path.join(core, f), "lib/sorx/" + f))
    for f in sorted(os.listdir(dev)):
        if f.endswith(".py") and f not in SKIP[runtime]:
            files.append((os.path.join(dev, f), f))
    files.append((board_file(board), "board.json"))
    files = imported_only(files, runtime)
    if calibration:
        files = [(s, d) for s, d in files if d != "lib/sorx/calibration.json"]
        files.append((GENERATED + calibration, "lib/sorx/calibration.json"))
    if compile_:
        out = []
        for src, dst in files:
            if dst.endswith(".py") and os.path.basename(dst) not in ENTRY[runtime] \
                    and not dst.endswith("__init__.py"):
                out.append((src, dst[:-3] + ".mpy"))
            else:
                out.append((src, dst))
        files = out
    return files


def module_of(dst):
    """The module a board path holds ("sorx.core", "main", "sorx" for
    lib/sorx/__init__.py), or None for a data file."""
    if not dst.endswith(".py"):
        return None
    name = dst[:-3]
    if name.startswith("lib/"):
        name = name[4:]
    name = name.replace("/", ".")
    return name[:-len(".__init__")] if name.endswith(".__init__") else name


def imports(src, module, package=False):
    """Every module the source file `src` (module `module`; `package`: an
    __init__.py) names in an import, wherever it is (functions and try blocks
    included), with the parent packages of each."""
    with open(src) as f:
        tree = ast.parse(f.read(), src)
    here = module.split(".") if package else module.split(".")[:-1]
    out = set()
    for n in ast.walk(tree):
        names = []
        if isinstance(n, ast.Import):
            names = [a.name for a in n.names]
        elif isinstance(n, ast.ImportFrom):
            base = n.module or ""
            if n.level:
                pkg = ".".join(here[:len(here) - (n.level - 1)])
                base = pkg + "." + base if base else pkg
            names = [base] + [base + "." + a.name for a in n.names]   # from pkg import mod
        for name in names:
            parts = name.split(".")
            out.update(".".join(parts[:i]) for i in range(1, len(parts) + 1))
    return out


def imported_only(files, runtime):
    """The plan's modules that the entry points import, directly or through each
    other (the core's host-side modules, such as paths and trackers, stay off the
    board), and every data file."""
    mods = {module_of(d): (s, d) for s, d in files if module_of(d) is not None}
    todo = [m for m, (_, d) in mods.items() if d in ENTRY[runtime]]
    keep = set()
    while todo:
        m = todo.pop()
        if m in keep:
            continue
        keep.add(m)
        src, dst = mods[m]
        todo += [i for i in imports(src, m, dst.endswith("__init__.py"))
                 if i in mods and i not in keep]
    return [(s, d) for s, d in files if module_of(d) is None or module_of(d) in keep]


def compile_to(src, workdir):
    """src compiled by mpy-cross (the binary of the mpy_cross package) into workdir."""
    import mpy_cross
    out = os.path.join(workdir, os.path.basename(src)[:-3] + ".mpy")
    p = mpy_cross.run("-o", out, src, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, err = p.communicate()
    if p.returncode:
        raise RuntimeError("mpy-cross failed on %s: %s" % (src, err.decode(errors="replace").strip()))
    return out


def stale(files):
    """Board paths the plan makes stale: the other form (.py or .mpy) of a planned
    module, which MicroPython would import instead (it looks for .py first)."""
    planned = {d for _, d in files}
    out = set()
    for d in planned:
        other = d[:-4] + ".py" if d.endswith(".mpy") else \
            d[:-3] + ".mpy" if d.endswith(".py") else None
        if other is not None and other not in planned:
            out.add(other)
    return sorted(out)


def changed(files, staged, on_board):
    """The (file, staged) pairs whose content the board does not hold."""
    import hashlib
    out = []
    for f, src in zip(files, staged):
        with open(src, "rb") as fh:
            if hashlib.sha256(fh.read()).hexdigest() != on_board.get(f[1]):
                out.append((f, src))
    return out


GENERATED = "merged calibration of "


def stage(files, workdir):
    """The local files to copy: sources, .mpy compiled into workdir, or generated."""
    out = []
    for src, dst in files:
        if src.startswith(GENERATED):
            path = os.path.join(workdir, "calibration.json")
            with open(path, "w") as f:
                f.write(merged_calibration(src[len(GENERATED):]))
            out.append(path)
        else:
            out.append(compile_to(src, workdir) if dst.endswith(".mpy") else src)
    # the board's own loader, in MicroPython, must read the calibration it will get
    from .board_loader import check_staged
    check_staged(files, out)
    return out


def copy_tree(files, staged, root):
    """The board's tree under `root` (a CIRCUITPY drive, or a folder to inspect)."""
    for (_, dst), src in zip(files, staged):
        target = os.path.join(root, *dst.split("/"))
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(src, target)


def stage_tree(root, board="pico_ads1115", runtime="micropython", compile_=False,
               calibration=None):
    """Write exactly what would go on the board into `root`; returns the plan."""
    files = plan(board, runtime, compile_, calibration)
    with tempfile.TemporaryDirectory() as work:
        copy_tree(files, stage(files, work), root)
    return files


def run(port=None, drive=None, board="pico_ads1115", runtime="micropython",
        compile_=False, calibration=None, stop_first=True, force=False):
    """Put the plan on the board; returns ([(source, board path) copied], [board paths
    removed]): on MicroPython only the files whose content the board lacks (all with
    `force`), and the stale other forms of the modules removed."""
    files = plan(board, runtime, compile_, calibration)
    with tempfile.TemporaryDirectory() as work:
        staged = stage(files, work)
        if runtime == "circuitpython":
            copy_tree(files, staged, drive)
            return files, []
        if stop_first:
            from .link import stop_firmware
            stop_firmware(port)           # a running sorx firmware gives the REPL back
        from .board_files import BoardFiles, folders
        with BoardFiles(port) as board_files:
            on_board, removed = board_files.prepare(
                [] if force else [d for _, d in files], stale(files),
                folders([d for _, d in files]))
            todo = list(zip(files, staged))
            if not force:
                todo = changed(files, staged, on_board)
            out = []
            for (_, dst), src in todo:
                with open(src, "rb") as f:
                    out.append((dst, f.read()))
            board_files.write(out)
            board_files.reset()
    return [f for f, _ in todo], removed


def staged_tree(board="pico_ads1115", calibration=None, overrides=None, files=None,
                compile_=False):
    """A new temporary folder holding exactly the tree `sorx deploy --dry-run --stage`
    (`compile_`: with --compile) writes, with `overrides` merged into its board.json (e.g. a shorter boot_vent_s)
    and `files` ({path: text}, a test's fault injection) written over it: (folder,
    board config). The emulated Pico boots it."""
    tree = tempfile.mkdtemp(prefix="sorx-pico-tree-")
    stage_tree(tree, board, "micropython", compile_, calibration)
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
