"""Progress bars for a person at a terminal: click's bar when its stream is a TTY;
on a pipe or a file (CI, a log, `2> err.txt`) nothing at all (click's bar prints its
label there once, a stray line in the output)."""
import contextlib
import sys

import click


class _Silent:
    def update(self, n_steps, current_item=None):
        pass


def progressbar(**kw):
    """click.progressbar(**kw) on a terminal, else a bar that prints nothing; use it in
    a with statement and call update() on what it gives, as click's."""
    stream = kw.get("file") or sys.stderr
    if getattr(stream, "isatty", lambda: False)():
        return click.progressbar(**kw)
    return contextlib.nullcontext(_Silent())
