"""The CPU seconds the tests take, per test and per module: what CI's budget is made
of, whatever else the machine runs (pytest's --durations are wall seconds, which a
loaded machine stretches). Each test's time is its worker's user + system time across
its setup, call and teardown, with that of the child processes it waited for (the
emulated Pico's Node, `sorx` subprocesses); a process a child left running is not
counted.

    python tools/test_cpu.py [PYTEST ARGS]       # e.g. tests/test_twin.py, or none: all

runs `python -m pytest` (with the README's workers) and prints the total, the modules
and the 25 dearest tests. As a pytest plugin (`-p test_cpu`, with tools/ on
PYTHONPATH) it appends one line per test to the file $SORX_TEST_CPU names."""
import os
import resource
import subprocess
import sys
import tempfile
import time

import pytest


def _cpu_s():
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    out = os.environ.get("SORX_TEST_CPU")
    cpu0, wall0 = _cpu_s(), time.monotonic()
    yield
    if out:
        with open(out, "a") as f:
            f.write("%s\t%.3f\t%.3f\n" % (item.nodeid, _cpu_s() - cpu0,
                                          time.monotonic() - wall0))


def report(path, top=25):
    rows = []
    with open(path) as f:
        for line in f:
            node, cpu, wall = line.rstrip("\n").split("\t")
            rows.append((node, float(cpu), float(wall)))
    modules = {}
    for node, cpu, _ in rows:
        m = modules.setdefault(node.split("::")[0], [0.0, 0])
        m[0] += cpu
        m[1] += 1
    print("%d tests: %.1f s of CPU" % (len(rows), sum(r[1] for r in rows)))
    print("\nper module (CPU s, tests):")
    for name, (cpu, n) in sorted(modules.items(), key=lambda kv: -kv[1][0]):
        print("  %7.1f %4d  %s" % (cpu, n, name))
    print("\nthe %d dearest tests (CPU s, wall s):" % top)
    for node, cpu, wall in sorted(rows, key=lambda r: -r[1])[:top]:
        print("  %7.1f %7.1f  %s" % (cpu, wall, node))


def main(argv):
    tools = os.path.dirname(os.path.abspath(__file__))
    fd, path = tempfile.mkstemp(prefix="sorx-test-cpu-", suffix=".tsv")
    os.close(fd)
    env = dict(os.environ, SORX_TEST_CPU=path,
               PYTHONPATH=os.pathsep.join([tools] + [p for p in [
                   os.environ.get("PYTHONPATH")] if p]))
    rc = subprocess.call([sys.executable, "-m", "pytest", "-p", "test_cpu", "-q"] + argv,
                         env=env, cwd=os.path.dirname(tools))
    try:
        report(path)
    finally:
        os.remove(path)
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
