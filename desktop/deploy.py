"""What goes on a board, and how it gets there (mpremote for MicroPython, a plain copy
to the CIRCUITPY drive for CircuitPython)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
from importlib import resources

# entry points stay source: the runtimes look for these names
ENTRY = {"micropython": ("main.py", "boot.py"),
         "circuitpython": ("code.py", "boot.py")}
SKIP = {"micropython": ("code.py", "hal_circuitpython.py", "__init__.py"),
        "circuitpython": ("main.py", "hal_machine.py", "usb_stream.py", "maintenance.py",
                          "fast_codec.py", "__init__.py")}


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


def compile_to(src, workdir):
    out = os.path.join(workdir, os.path.basename(src)[:-3] + ".mpy")
    r = subprocess.run([sys.executable, "-m", "mpy_cross", "-o", out, src],
                       capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError("mpy-cross failed on %s: %s" % (src, r.stderr.strip()))
    return out


def mpremote_args(port, files, staged):
    """One mpremote invocation: make the folders, copy the files (-f: deploy has
    compared hashes already), reset the board."""
    args = [sys.executable, "-m", "mpremote", "connect", port]
    dirs = sorted({os.path.dirname(d) for _, d in files if os.path.dirname(d)})
    made = []
    for d in dirs:
        parts = d.split("/")
        for i in range(1, len(parts) + 1):
            p = "/" + "/".join(parts[:i])
            if p not in made:
                made.append(p)
    if made:
        args += ["+", "exec", "import os\nfor d in %r:\n try:\n  os.mkdir(d)\n"
                 " except OSError:\n  pass" % (made,)]
    for (_, dst), src in zip(files, staged):
        args += ["+", "fs", "cp", "-f", src, ":/" + dst]
    args += ["+", "reset"]
    return args


# ---- what the board holds already ------------------------------------------------
# run on the board: remove the stale files, then the sha256 of each file (a missing
# file, or a port without hashlib.sha256, prints "-": copied)
HASH_SCRIPT = """import hashlib, binascii, os
for _p in %r:
    try:
        os.remove(_p)
        print('sorx-removed', _p)
    except OSError:
        pass
def _h(p):
    try:
        f = open(p, 'rb')
    except OSError:
        return '-'
    d = hashlib.sha256()
    b = bytearray(512)
    m = memoryview(b)
    while True:
        n = f.readinto(b)
        if not n:
            break
        d.update(m[:n])
    f.close()
    return binascii.hexlify(d.digest()).decode()
for _p in %r:
    try:
        print('sorx-hash', _p, _h(_p))
    except Exception:
        print('sorx-hash', _p, '-')
"""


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


def board_hashes(port, board_paths, remove=()):
    """({board path: sha256 hex} of the files the board holds ('-': missing), [the
    paths in `remove` that the board held and no longer does])."""
    r = subprocess.run([sys.executable, "-m", "mpremote", "connect", port, "exec",
                        HASH_SCRIPT % (["/" + p for p in remove],
                                       ["/" + p for p in board_paths])],
                       capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError("mpremote could not read the board's files: %s"
                           % (r.stderr.strip() or r.stdout.strip())[-300:])
    out = {}
    removed = []
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == "sorx-hash":
            out[parts[1][1:]] = parts[2]
        elif len(parts) == 2 and parts[0] == "sorx-removed":
            removed.append(parts[1][1:])
    return out, removed


def changed(files, staged, on_board):
    """The (file, staged) pairs whose content the board does not hold."""
    import hashlib
    out = []
    for f, src in zip(files, staged):
        with open(src, "rb") as fh:
            if hashlib.sha256(fh.read()).hexdigest() != on_board.get(f[1]):
                out.append((f, src))
    return out
# ---- end of what the board holds --------------------------------------------------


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
        on_board, removed = board_hashes(port, [] if force else [d for _, d in files],
                                         stale(files))
        todo = list(zip(files, staged))
        if not force:
            todo = changed(files, staged, on_board)
        r = subprocess.run(mpremote_args(port, [f for f, _ in todo], [s for _, s in todo]))
        if r.returncode:
            raise RuntimeError("mpremote exited with %d" % r.returncode)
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
