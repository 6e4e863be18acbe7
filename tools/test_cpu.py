"""The CPU seconds the tests take, per test, per module and per worker: what CI's
budget is made of, whatever else the machine runs (pytest's --durations are wall
seconds, which a loaded machine stretches). Each test's time is that of its worker's
whole process tree across its setup, call and teardown: the worker, the children it
waited for, and every descendant still running or not yet reaped (the emulated Pico's
Node, `sorx` subprocesses, the Node of a `sorx sim serve` it terminated). On Linux the
worker is made a child subreaper, so that a descendant whose parent died stays in the
tree (a zombie of the worker, counted from /proc) rather than passing to init.

    python tools/test_cpu.py [--top N] [--keep FILE] [PYTEST ARGS]   # e.g. tests/test_twin.py

runs `python -m pytest` (with the README's workers) and prints the total, the modules,
the workers (CPU and wall: a worker's wall is its critical path), the xdist groups and
the N dearest tests (25); --keep FILE keeps the per-test lines (node id, CPU s, wall s,
worker, group; tab-separated) for a later comparison. As a pytest plugin (`-p test_cpu`,
with tools/ on PYTHONPATH) it appends one line per test to the file $SORX_TEST_CPU
names."""
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

TICK_S = 1.0 / os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 0.01


def _proc_stats():
    """{pid: (ppid, user + system s of it and of its reaped children)} from /proc."""
    out = {}
    try:
        pids = [p for p in os.listdir("/proc") if p.isdigit()]
    except OSError:
        return out
    for p in pids:
        try:
            with open("/proc/%s/stat" % p) as f:
                s = f.read()
        except OSError:
            continue
        f = s[s.rindex(")") + 2:].split()    # from field 3 (state) on
        out[int(p)] = (int(f[1]), (int(f[11]) + int(f[12]) + int(f[13]) + int(f[14])) * TICK_S)
    return out


_SCANS_S = [0.0]     # this process's CPU in reading /proc here: the tool's, not a test's


def _tree_cpu_s():
    """User + system s of this process (less its reading of /proc here: 3 ms a test
    with 150 processes), its reaped children and its live (or zombie) descendants
    with theirs."""
    t0 = time.process_time()
    stats = _proc_stats()
    children = {}
    for pid, (ppid, _) in stats.items():
        children.setdefault(ppid, []).append(pid)
    total = 0.0
    todo = list(children.get(os.getpid(), ()))
    while todo:
        pid = todo.pop()
        total += stats[pid][1]
        todo.extend(children.get(pid, ()))
    _SCANS_S[0] += time.process_time() - t0
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return total + own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime - _SCANS_S[0]


def _subreaper():
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)    # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def pytest_configure(config):
    if os.environ.get("SORX_TEST_CPU") and sys.platform.startswith("linux"):
        _subreaper()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    out = os.environ.get("SORX_TEST_CPU")
    cpu0, wall0 = _tree_cpu_s(), time.monotonic()
    yield
    if out:
        group = item.get_closest_marker("xdist_group")
        group = (group.args[0] if group.args else group.kwargs.get("name")) if group else ""
        with open(out, "a") as f:
            f.write("%s\t%.3f\t%.3f\t%s\t%s\n" % (item.nodeid, _tree_cpu_s() - cpu0,
                                                  time.monotonic() - wall0,
                                                  os.environ.get("PYTEST_XDIST_WORKER", "-"),
                                                  group))


def report(path, top=25):
    rows = []
    with open(path) as f:
        for line in f:
            node, cpu, wall, worker, group = line.rstrip("\n").split("\t")
            rows.append((node, float(cpu), float(wall), worker, group))
    modules, workers, groups = {}, {}, {}
    for node, cpu, wall, worker, group in rows:
        if group:
            g = groups.setdefault(group, [0.0, 0.0, 0])
            g[0] += cpu
            g[1] += wall
            g[2] += 1
        m = modules.setdefault(node.split("::")[0], [0.0, 0])
        m[0] += cpu
        m[1] += 1
        w = workers.setdefault(worker, [0.0, 0.0, 0])
        w[0] += cpu
        w[1] += wall
        w[2] += 1
    print("%d tests: %.1f s of CPU" % (len(rows), sum(r[1] for r in rows)))
    print("\nper module (CPU s, tests):")
    for name, (cpu, n) in sorted(modules.items(), key=lambda kv: -kv[1][0]):
        print("  %7.1f %4d  %s" % (cpu, n, name))
    print("\nper worker (CPU s, wall s, tests):")
    for name, (cpu, wall, n) in sorted(workers.items()):
        print("  %7.1f %7.1f %4d  %s" % (cpu, wall, n, name))
    print("\nper xdist_group, each on one worker (CPU s, wall s, tests):")
    for name, (cpu, wall, n) in sorted(groups.items(), key=lambda kv: -kv[1][0]):
        print("  %7.1f %7.1f %4d  %s" % (cpu, wall, n, name))
    print("\nthe %d dearest tests (CPU s, wall s):" % top)
    for node, cpu, wall, _, _ in sorted(rows, key=lambda r: -r[1])[:top]:
        print("  %7.1f %7.1f  %s" % (cpu, wall, node))


def main(argv):
    top, keep = 25, None
    while argv[:1] in (["--top"], ["--keep"]):
        if argv[0] == "--top":
            top = int(argv[1])
        else:
            keep = os.path.abspath(argv[1])
        argv = argv[2:]
    tools = os.path.dirname(os.path.abspath(__file__))
    fd, path = tempfile.mkstemp(prefix="sorx-test-cpu-", suffix=".tsv")
    os.close(fd)
    env = dict(os.environ, SORX_TEST_CPU=path,
               PYTHONPATH=os.pathsep.join([tools] + [p for p in [
                   os.environ.get("PYTHONPATH")] if p]))
    rc = subprocess.call([sys.executable, "-m", "pytest", "-p", "test_cpu", "-q"] + argv,
                         env=env, cwd=os.path.dirname(tools))
    try:
        report(path, top)
        if keep:
            shutil.copyfile(path, keep)
    finally:
        os.remove(path)
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
