"""The `sorx teleop` screen (Textual): draws a Teleop session at 20 Hz and turns keys
into its commands. Whatever ends the app (q, Ctrl-C, a closed terminal, a lost link,
an exception) ends in Teleop.close(), which vents the robot first."""
import math

from rich.text import Text
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Input, Sparkline, Static

from .teleop import HISTORY_S, trail_canvas

HELP = ("w walk  a/d turn  s stand  x idle  SPACE VENT  +/- height  [/] roll  "
        "1-8 channel, then p/v kPa, o off, c clear  r record  q quit")
BAR_KPA = (-25.0, 40.0)


def _bar(kpa, width=16):
    lo, hi = BAR_KPA
    if kpa is None or kpa != kpa:
        return "?".ljust(width)
    zero = int((0 - lo) / (hi - lo) * width)
    pos = int((min(max(kpa, lo), hi) - lo) / (hi - lo) * width)
    cells = [" "] * width
    a, b = sorted((zero, pos))
    for i in range(a, min(b + 1, width)):
        cells[i] = "#"
    cells[min(zero, width - 1)] = "|"
    return "".join(cells)


class KpaEntry(Input):
    """The kPa entry: it never takes SPACE, the stop key (an Input would type it and
    hide the app's binding from it)."""

    def check_consume_key(self, key, character):
        return key != "space" and super().check_consume_key(key, character)


class TeleopApp(App):
    AUTO_FOCUS = None           # keys are commands; the kPa entry takes focus only when asked
    # the fault banner and the link line are one row each, docked (top, bottom) and
    # never wrapped: a narrow terminal cuts the end of a line, never the line
    CSS = """
    #top { dock: top; height: 2; }
    #banner { height: 1; text-wrap: nowrap; text-overflow: ellipsis; }
    #status { height: 1; text-wrap: nowrap; text-overflow: ellipsis; }
    #table { height: auto; }
    .row { height: 1; }
    .row Static { width: 78; }
    .row Sparkline { width: 30; }
    #side { height: auto; }
    #message { height: 1; text-wrap: nowrap; text-overflow: ellipsis; }
    #foot { dock: bottom; height: 3; }
    #link { height: 2; text-wrap: nowrap; text-overflow: ellipsis; }
    #help { height: 1; background: $boost; text-wrap: nowrap; text-overflow: ellipsis; }
    #entry { display: none; }
    """
    BINDINGS = [
        Binding("w", "gait('walk')", "walk"), Binding("a", "gait('left')", "left"),
        Binding("d", "gait('right')", "right"), Binding("s", "gait('stand')", "stand"),
        Binding("x", "gait('idle')", "idle"),
        # the stop key wins over every widget, the kPa entry included (no kPa has a space)
        Binding("space", "vent", "VENT", priority=True),
        Binding("plus,equals_sign", "nudge(1.0, 0.0)", "+1 mm"),
        Binding("minus", "nudge(-1.0, 0.0)", "-1 mm"),
        Binding("left_square_bracket", "nudge(0.0, -0.01)", "roll -"),
        Binding("right_square_bracket", "nudge(0.0, 0.01)", "roll +"),
        Binding("p", "manual('pressurize')", "pressurize"),
        Binding("v", "manual('depressurize')", "depressurize"),
        Binding("o", "manual('off')", "off"), Binding("c", "clear", "clear fault"),
        Binding("r", "record", "record"), Binding("q", "quit_teleop('quit')", "quit"),
        Binding("ctrl+c", "quit_teleop('Ctrl-C')", "quit", priority=True),
        Binding("escape", "cancel", "cancel", show=False),
    ] + [Binding(str(i), "select(%d)" % i, show=False) for i in range(1, 9)]

    def __init__(self, session, title="sorx teleop"):
        super().__init__()
        self.session = session
        self.title_text = title
        self.why = "quit"
        self.signum = None
        self.exit_timer = None      # after a signal: the exit if Textual cannot leave
        self.error = None
        self._pending_mode = None

    def compose(self) -> ComposeResult:
        with Vertical(id="top"):
            yield Static(id="banner")
            yield Static(id="status")
        with Vertical(id="table"):
            yield Static(" ch mode          desired  measured  %-16s  in out pump fault"
                         % ("%g..%g kPa" % BAR_KPA), classes="head", markup=False)
            for i in range(8):
                with Horizontal(classes="row"):
                    yield Static(id="ch%d" % (i + 1))
                    yield Sparkline([0.0], id="spark%d" % (i + 1))
        yield Static(id="side")
        yield Static(id="message")
        yield KpaEntry(placeholder="target kPa, Enter to send, Esc to cancel", id="entry")
        with Vertical(id="foot"):
            yield Static(id="link")
            yield Static(HELP, id="help", markup=False)

    def on_mount(self):
        # the link at twice the heartbeat rate of the board's clock (a sim:// twin at
        # speed X runs X times the wall's; one in lockstep, speed inf, runs only when
        # polled: a poll every 20 ms runs it at about real time), the screen at 20 Hz
        speed = self.session.speed
        poll_s = 0.02 if speed == float("inf") else max(0.005, min(0.05, 0.05 / speed))
        self.set_interval(poll_s, self._tick)
        self.set_interval(0.05, self._refresh)
        self._refresh()

    def on_signal(self, signum):
        """SIGTERM, SIGHUP (the terminal closed) or SIGINT, from sorx.desktop.signals as
        a plain signal handler: it runs even while Textual's shutdown is blocked
        writing to a vanished terminal (seen under load, for ever). Vent first, then
        leave; the process exits 128 + N by itself 2 s later if Textual cannot."""
        import os
        import signal
        import threading
        name = signal.Signals(signum).name
        self.why = "the terminal closed" if name == "SIGHUP" else name
        self.signum = signum
        self.session.close(self.why)
        t = self.exit_timer = threading.Timer(2.0, os._exit, args=(128 + signum,))
        t.daemon = True
        t.start()
        try:
            self.exit()
        except Exception:
            pass

    # ---- drawing ---------------------------------------------------------------------
    def _tick(self):
        try:
            self.session.tick()
        except Exception as e:
            self.error = "%s: %s" % (type(e).__name__, e)
            self.action_quit_teleop("error")

    def _refresh(self):
        s = self.session
        try:
            s.tick()
            if s.lost:
                self.action_quit_teleop("link lost: %s" % s.lost)
                return
            self._draw()
        except Exception as e:          # never a traceback over the robot's screen
            self.error = "%s: %s" % (type(e).__name__, e)
            self.action_quit_teleop("error")

    def _draw(self):
        s = self.session
        st = s.status()
        banner = Text(no_wrap=True, overflow="ellipsis")
        if st["fault"]:
            banner.append(" %s " % st["fault"], style="bold white on red")
        elif s.refused:
            banner.append(" last command refused ", style="bold black on yellow")
        else:
            banner.append(" ok ", style="bold black on green")
        self.query_one("#banner", Static).update(banner)
        head = Text(no_wrap=True, overflow="ellipsis")
        head.append(" %s " % self.title_text, style="bold reverse")
        head.append("  %s  gait %s  seg %s  %s  %s  (target %.1f mm %+.3f rad)" % (
                    st["state"], st["gait"], st["segment"],
                                   "-" if st["height_mm"] is None else
                                   "%.1f mm" % st["height_mm"],
                                   "-" if st["roll_rad"] is None else
                                   "%+.3f rad" % st["roll_rad"], s.height_mm, s.roll_rad))
        self.query_one("#status", Static).update(head)
        rows = s.channel_rows()
        for i in range(8):
            w = self.query_one("#ch%d" % (i + 1), Static)
            if rows is None:
                w.update(" %d  (no telemetry yet)" % (i + 1))
                continue
            ch, mode, des, meas, vin, vout, pump, fault = rows[i]
            line = Text(" %d%s %-13s %7.1f  %8s  %s  %2d %3d %4d  " % (
                ch, "*" if s.channel == ch else " ", mode, des,
                "-" if meas is None else "%.1f" % meas, _bar(meas), vin, vout, pump))
            line.append(fault, style="bold white on red" if fault != "none" else "dim")
            w.update(line)
            data = [v for v in s.history[i] if v == v] or [0.0]
            self.query_one("#spark%d" % (i + 1), Sparkline).data = data
        h = s.health()
        # two rows: the link, then the board's tick (a narrow terminal cuts each row's end)
        link = "link: %.1f frames/s (%d), board: bad CRC %d, dropped %d, this " \
               "computer: dropped %d; history %.0f s\ntick: %s%s" % (
                   h["fps"], h["frames"], h["bad_crc"], h["dropped"], h["host_dropped"],
                   HISTORY_S,
                   h["headroom"] or "%d us, max %d us, overruns %d" % (
                       h["tick_us"], h["tick_max_us"], h["overruns"]),
                   "; " + h["board_rate"] if h["board_rate"] else "")
        self.query_one("#link", Static).update(Text(link, no_wrap=True, overflow="ellipsis"))
        side = ""
        if s.mocap is not None:
            p = s.pose
            side += "mocap: " + ("no pose (%s)" % s.mocap_status
                                   if p is None else
                                   "x %.3f  y %.3f  z %.3f m  yaw %+.1f deg" % (
                                       p.x_m, p.y_m, p.z_m, math.degrees(p.yaw_rad)))
            side += "\n" + "\n".join(trail_canvas(s.trail, 40, 8,
                                                  (p.x_m, p.y_m) if p else None))
        self.query_one("#side", Static).update(side)
        msg = Text(" " + s.message, no_wrap=True, overflow="ellipsis")
        if s.refused:
            msg.stylize("bold red")
        self.query_one("#message", Static).update(msg)

    # ---- keys ------------------------------------------------------------------------
    def _do(self, fn, *args):
        try:
            fn(*args)
        except Exception as e:
            self.error = "%s: %s" % (type(e).__name__, e)
            self.action_quit_teleop("error")
            return
        self._draw()

    def action_gait(self, name):
        self._do(self.session.set_gait, name)

    def action_vent(self):
        if self._pending_mode is not None:          # SPACE in the kPa entry: it vents
            self.action_cancel()
        self._do(self.session.vent)

    def action_nudge(self, dh, dr):
        self._do(self.session.nudge, dh, dr)

    def action_select(self, ch):
        self._do(self.session.select, ch)

    def action_manual(self, mode):
        if mode == "off":
            self._do(self.session.manual, "off", 0.0)
            return
        if self.session.channel is None:
            self._do(self.session.manual, mode, 0.0)     # says: select a channel first
            return
        self._pending_mode = mode
        entry = self.query_one("#entry", Input)
        entry.display = True
        entry.value = ""
        entry.placeholder = "channel %d %s: target kPa, Enter to send, Esc to cancel" % (
            self.session.channel, mode)
        entry.focus()

    def on_input_submitted(self, event):
        entry = self.query_one("#entry", Input)
        entry.display = False
        mode, self._pending_mode = self._pending_mode, None
        self.set_focus(None)
        try:
            kpa = float(event.value)
        except ValueError:
            self.session._say("%r is not a pressure in kPa" % event.value, True)
            self._draw()
            return
        if mode is not None:
            self._do(self.session.manual, mode, kpa)

    def action_cancel(self):
        entry = self.query_one("#entry", Input)
        entry.display = False
        self._pending_mode = None
        self.set_focus(None)

    def action_clear(self):
        self._do(self.session.clear)

    def action_record(self):
        self._do(self.session.toggle_recording)

    def action_quit_teleop(self, why):
        self.why = why
        self.exit()
