"""A run seen live in Foxglove: the Foxglove SDK's WebSocket server (protocol
foxglove.websocket.v1) on a recorder's channels, the `--foxglove [HOST:PORT]` option
that starts it, and the pacing that lets a person watch the twin at real time."""
import time

import click

DEFAULT = "127.0.0.1:8765"


def parse_addr(value, option="--foxglove"):
    """HOST:PORT (or a bare PORT, on loopback) -> (host, port); a one-line error else."""
    host, sep, port = value.rpartition(":")
    if not sep:
        host, port = "127.0.0.1", value
    if not host:
        raise click.BadParameter("give HOST:PORT, e.g. %s" % DEFAULT, param_hint=option)
    try:
        port = int(port)
    except ValueError:
        raise click.BadParameter("%r is not HOST:PORT (e.g. %s)" % (value, DEFAULT),
                                 param_hint=option)
    if not 0 <= port <= 65535:
        raise click.BadParameter("port %d is outside 0-65535" % port, param_hint=option)
    return host, port


def option(f):
    """--foxglove [HOST:PORT] (default 127.0.0.1:8765 when given bare)."""
    return click.option(
        "--foxglove", "foxglove_addr", is_flag=False, flag_value=DEFAULT, default=None,
        metavar="[HOST:PORT]",
        help="Stream the run live to Foxglove (open ws://HOST:PORT in Foxglove); "
             "loopback %s when given bare; port 0: any free port." % DEFAULT)(f)


def start(ctx, host, port, name="sorx"):
    """The SDK's WebSocket server on `ctx`'s channels; a one-line error if it cannot
    listen."""
    import foxglove
    try:
        return foxglove.start_server(name=name, host=host, port=port, context=ctx)
    except Exception as e:          # the SDK raises its own error type for a busy port
        raise click.ClickException("cannot serve Foxglove on %s:%d: %s" % (
            host, port, str(e).split(": ")[-1] or type(e).__name__))


def announce(host, server):
    click.echo("Foxglove live on ws://%s:%d (in Foxglove: Open connection, Foxglove "
               "WebSocket)" % (host, server.port), err=True)


class Pacer:
    """Holds a simulated clock to `speed` times real time: wait(t_s) sleeps until the
    wall clock has caught up with t_s. Clock and sleep are injected (tests)."""

    def __init__(self, speed=1.0, clock=time.monotonic, sleep=time.sleep):
        if not speed > 0:
            raise ValueError("speed must be > 0")
        self.speed, self.clock, self.sleep = speed, clock, sleep
        self._t0 = None

    def wait(self, t_s):
        now = self.clock()
        if self._t0 is None:
            self._t0 = now - t_s / self.speed
        ahead = self._t0 + t_s / self.speed - now
        if ahead > 0:
            self.sleep(ahead)
        return ahead
