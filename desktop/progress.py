"""Progress bars for a person at a terminal: click's bar when its stream is a TTY;
on a pipe or a file (CI, a log, `2> err.txt`) nothing at all (click's bar prints its
label there once, a stray line in the output)."""
import sys

import click


class _Silent:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def update(self, n_steps, current_item=None):
        pass


def progressbar(**kw):
    """click.progressbar(**kw) on a terminal, else a bar that prints nothing: a context
    manager whose update() takes what click's does."""
    stream = kw.get("file") or sys.stderr
    if getattr(stream, "isatty", lambda: False)():
        return click.progressbar(**kw)
    return _Silent()
