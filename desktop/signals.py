"""Every way out of a command that drives the robot vents it: SIGINT (Ctrl-C),
SIGTERM (`kill`, `timeout`) and SIGHUP (the terminal closed) all become `Signalled`,
a KeyboardInterrupt, so the one path each command has for Ctrl-C (vent, stop row,
report, recording closed) serves all three; the command then exits 128 + N.

Only the first signal interrupts: one arriving while the command vents and writes
its report is remembered, not raised, so that nothing cuts the way out short. A
terminal that closed (SIGHUP) may no longer take output: `echo` drops what it cannot
write instead of raising.
"""
import signal

import click

HANDLED = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP")
                if hasattr(signal, n))


class Signalled(KeyboardInterrupt):
    """The process was asked to stop by a signal (signum, signal_name)."""

    def __init__(self, signum):
        KeyboardInterrupt.__init__(self, signal.Signals(signum).name)
        self.signum = signum
        self.signal_name = signal.Signals(signum).name


class on_signals:
    """with on_signals() as sig: ... -- SIGINT/SIGTERM/SIGHUP raise Signalled in the
    main thread (or, given on_signal, call it instead: for an event loop that must end
    by itself). sig.signum is the first one received; sig.exit_code() 128 + it (or
    `default` if none came). The previous handlers come back on exit."""

    def __init__(self, on_signal=None):
        self.on_signal = on_signal
        self.signum = None
        self._old = {}

    def __enter__(self):
        for s in HANDLED:
            try:
                self._old[s] = signal.signal(s, self._handle)
            except (ValueError, OSError):      # not the main thread: nothing to install
                pass
        return self

    def _handle(self, signum, frame):
        if self.signum is not None:
            return                      # already on the way out: let it finish
        self.signum = signum
        if self.on_signal is not None:
            self.on_signal(signum)
            return
        raise Signalled(signum)

    def __exit__(self, *exc):
        for s, h in self._old.items():
            try:
                signal.signal(s, h)
            except (ValueError, OSError, TypeError):
                pass
        return False

    @property
    def name(self):
        return None if self.signum is None else signal.Signals(self.signum).name

    def exit_code(self, default=130):
        return default if self.signum is None else 128 + self.signum


def exit_code(exc, default=130):
    """128 + N for a Signalled, else `default` (Ctrl-C is SIGINT: 130)."""
    return 128 + exc.signum if isinstance(exc, Signalled) else default


def echo(text, err=False):
    """click.echo that drops what a closed terminal cannot take."""
    try:
        click.echo(text, err=err)
    except OSError:
        pass
