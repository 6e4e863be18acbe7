"""Fault scripts on the twin running the board's own Firmware, judged by the twin's TRUE
chamber pressure (the plant's), never by the board's flags.

``Bench`` is the twin with a host on its serial line: frames go in at chosen moments,
heartbeats keep the link up, and every tick records the true peak and whether a
pump that can feed a chamber was acting on it. ``SCENARIOS`` are the faults of the
board's fault table (docs/firmware-safety.md); tools/fault_table.py prints their
figures and tests/test_pressure_safety.py asserts them.
"""
import json
import os
import sys

from sorx import gaits
from sorx import messages as M
from sorx import protocol as P
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE

from .twin import Twin

_DEVICE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "device")


class BoardSensorsHAL:
    """The twin's chambers read through a board's own sensor code (device/
    pressure_sensors.py, an analog board file's transfer function): counts from the
    true pressure plus each sensor's own offset, converted, zeroed and checked at
    boot as on the board. Actuator writes go to the twin's valves and pumps."""

    def __init__(self, plant, board="esp32s3", offsets_kpa=None, stuck=()):
        if _DEVICE not in sys.path:
            sys.path.insert(0, _DEVICE)       # the board's modules import each other so
        import board_config
        from pressure_sensors import PressureSensors
        with open(os.path.join(_DEVICE, "boards", board + ".json")) as f:
            cfg = json.load(f)
        # rails at the ADC's ends: the sensors read up to 100 kPa, so that a chamber
        # far over its limit reads so (the board file's own rails would make it a rail)
        cfg["rails_v"] = [0.05, cfg["sensors"]["full_scale_v"] - 0.05]
        self.cfg = board_config.check(cfg)
        cfg = self.cfg
        s, t = cfg["sensors"], cfg["transfer"]
        self.plant = plant
        off = offsets_kpa or [0.0] * 8
        fs, kpv = s["full_scale_v"], t["kpa_per_volt"]
        zv = t.get("zero_v", 1.25)          # (the esp32s3 file's; a board_config without it)
        pk = plant.pressure_kpa

        def reader(i):
            def counts():
                # a stuck sensor gives its output at atmosphere whatever the chamber holds
                v = zv + (0.0 if i in stuck else pk[i] + off[i]) / kpv
                return max(0, min(65535, int(round(v / fs * 65535))))
            return counts
        self.sensors = PressureSensors(s, t, cfg["rails_v"], analog_reads=[reader(i) for i in
                                                                              range(8)])
        self.read_pressures_pa = self.sensors.read_pressures_pa
        self.over_rail = self.sensors.over_rail
        self.zero_faults = getattr(self.sensors, "zero_faults", [])

    def write_actuators(self, valves, pumps):
        self.plant.command(valves, pumps)


class Bench:
    """The twin and the board's Firmware. With `boot`, the board's boot runs first on
    BoardSensorsHAL (its boot vent and checked zero, device/board_config.py and
    device/pressure_sensors.py), from chambers at `start_kpa` (power-on pressures),
    with `board_overrides` merged into the board file (e.g. boot_vent_s);
    `before_boot(bench)` runs first (a fault present from power-on)."""

    def __init__(self, seed=0, cal=None, params=None, heartbeat_every=10, boot=False,
                 start_kpa=None, offsets_kpa=None, board_overrides=None, stuck=(),
                 before_boot=None):
        self.tw = Twin(seed=seed, cal=cal, params=params, firmware=True)
        self.plant = self.tw.plant
        if before_boot is not None:
            before_boot(self)                 # (faults there from power-on)
        self.limit_kpa = [c.limit_kpa for c in self.tw.cal.channels]
        if start_kpa:
            for i, p in enumerate(start_kpa):
                self.plant.pressure_kpa[i] = float(p)
        self.boot_peak_kpa = list(self.plant.pressure_kpa)
        self.boot_left = []
        if boot:
            self._boot(offsets_kpa, board_overrides or {}, stuck)
        self.hal = self.tw.hal
        self.core = self.tw.core
        self.seq = 0
        self.ticks = 0
        self.every = heartbeat_every
        self.peak_kpa = [p for p in self.plant.pressure_kpa]
        # per channel, the last tick its fill pump and fill valve both acted (-1: never)
        self.fed_tick = [-1] * 8
        # the last tick the chamber was above its limit (true pressure)
        self.over_tick = [-1] * 8
        self.fault_tick = 0
        self._dec = P.Decoder()
        self.frames = []
        # with a list: per tick (tick, true kPa x 8, pins: valves and pumps as written)
        self.trace = None
        self.session = 0
        self.session = self._open_session()

    def _open_session(self):
        """HELLO take, one tick, and the session id the board's VERSION reply names:
        the host's commands and heartbeats count only in the session that owns the board."""
        tw = self.tw
        tw.link.to_board += M.encode(P.HELLO, 0, take=True)
        tw.step()
        out, dec = tw.link.to_host, self._dec
        session = 0
        for b in out:
            if dec.feed(b) == P.FRAME and dec.msg_type == P.VERSION_INFO:
                session = M.parse(dec.msg_type, dec.seq,
                                  bytes(dec.payload[:dec.n_payload]))["session"]
        out.clear()
        if not session:
            raise RuntimeError("the board opened no session")
        return session

    def _boot(self, offsets_kpa, over, stuck):
        """main.py's boot on the twin: boot vent, zero, then the core and firmware."""
        from sorx.core import Core
        from sorx.firmware import Firmware
        tw = self.tw
        hal = BoardSensorsHAL(self.plant, offsets_kpa=offsets_kpa, stuck=stuck)
        import board_config                   # on sys.path once the HAL is made
        hal.cfg.update(over)
        peak = self.boot_peak_kpa

        def sleep_ms(ms):
            for _ in range(max(1, ms // 10)):
                self.plant.step(0.01)
                tw.clock.advance_us(10000)
                for i in range(8):
                    peak[i] = max(peak[i], self.plant.pressure_kpa[i])
        t0 = tw.clock.ticks_us()
        self.boot_left = board_config.boot_vent(hal, hal.cfg, sleep_ms) or []
        hal.venting = self.boot_left          # (as main.py: the core starts them in a relief)
        self.boot_vent_took_s = (tw.clock.ticks_us() - t0) / 1e6
        hal.sensors.zero(hal.cfg["zero_samples"], sleep_ms)
        tw.hal = hal
        tw.core = Core(hal, tw.clock, tw.cal, board_config.actuator_map(hal.cfg), 500)
        tw.firmware = Firmware(tw.core, tw.link, tw.clock, tw.params["tick_hz"], 10)

    # ---- the host ----------------------------------------------------------------
    def send(self, msg_type, **fields):
        self.seq = (self.seq + 1) & 0xFFFF
        self.tw.link.to_board += M.encode(msg_type, self.seq, self.session, **fields)
        return self.seq

    def channel(self, ch, kpa, mode=PRESSURIZE):
        return self.send(P.SET_CHANNEL, channel=ch, mode=mode, desired_pa=int(kpa * 1000))

    def walk(self):
        return self.send(P.SET_GAIT, gait=gaits.WALK, height_mm=0)

    def clear(self, ch):
        return self.send(P.CLEAR_FAULT, channel=ch)

    def reply(self, seq):
        """The ack or nack of frame `seq` ("ack", or the nack's reason name; None: none)."""
        from sorx.safety import reason_name
        for f in self.frames:
            if f["type"] in ("ack", "nack") and f["acked_seq"] == seq:
                return "ack" if f["type"] == "ack" else reason_name(f["reason"])
        return None

    def telemetry(self):
        return [f for f in self.frames if f["type"] == "telemetry"]

    # ---- time --------------------------------------------------------------------
    def run(self, seconds):
        tw = self.tw
        plant = self.plant
        pk = plant.pressure_kpa
        peak = self.peak_kpa
        lim = self.limit_kpa
        vin, pin_ = plant.valve_in, plant.pump_in
        for _ in range(int(round(seconds * 1e6 / tw.tick_us))):
            if self.every and self.ticks % self.every == 0:
                self.send(P.HEARTBEAT)
            tw.step()
            self.ticks += 1
            self.core = tw.core
            pumps = plant.pumps
            valves = plant.valves
            stuck = plant.stuck
            for i in range(8):
                p = pk[i]
                if p > peak[i]:
                    peak[i] = p
                if p > lim[i]:
                    self.over_tick[i] = self.ticks
                v = stuck.get(vin[i], valves[vin[i]])
                if pumps[pin_[i]] and v:
                    self.fed_tick[i] = self.ticks
            if self.trace is not None:
                c = tw.core.ctrl
                self.trace.append((self.ticks, tuple(pk), bytes(c.valves), bytes(c.pumps)))
            out = tw.link.to_host
            if out:
                dec = self._dec
                for b in out:
                    if dec.feed(b) == P.FRAME:
                        self.frames.append(M.parse(dec.msg_type, dec.seq,
                                                   bytes(dec.payload[:dec.n_payload])))
                out.clear()

    def mark_fault(self):
        self.fault_tick = self.ticks

    def time_to_safe_s(self, i):
        """From the fault to the moment after which chamber i is never fed again nor
        above its limit (0: it never was after the fault)."""
        last = max(self.fed_tick[i], self.over_tick[i])
        if last <= self.fault_tick:
            return 0.0
        return (last - self.fault_tick) * self.tw.tick_us / 1e6

    def inject(self, kind, ch, value_pa=None):
        """One fault on channel ch (1-based): "stuck_in" / "stuck_out" (its fill or vent
        valve stuck open), "freeze" (its sensor holds its reading), or "reads" (its sensor
        reads value_pa, whatever the chamber holds)."""
        i = ch - 1
        if kind == "stuck_in":
            self.plant.stick_valve(self.plant.valve_in[i], 1)
        elif kind == "stuck_out":
            self.plant.stick_valve(self.plant.valve_out[i], 1)
        elif kind == "freeze":
            self.hal.freeze(i)
        elif kind == "reads":
            self.hal.override_pa[i] = value_pa
        else:
            raise ValueError("unknown fault %r" % (kind,))

    def distort(self, kind, ch, size=0.0, other=None):
        """Channel ch's sensor (1-based) reads wrong from now on, whatever the chamber
        holds: "offset" (size kPa added), "gain" (its reading times size), "drift" (size
        kPa/s added, from 0 now), "swap" (ch and `other` read each other's chamber),
        "intermittent" (it holds its reading for size reads, then is live for `other`
        reads, in turn: a flaky conversion register). Several may stack."""
        from sorx.safety import INVALID_PA
        i, j = ch - 1, (other or ch) - 1
        read = self.hal.read_pressures_pa
        tick_s = self.tw.tick_us / 1e6
        n = [0]
        held = [None]
        if kind not in ("offset", "gain", "drift", "swap", "intermittent"):
            raise ValueError("unknown sensor fault %r" % (kind,))

        def wrong(out):
            read(out)
            n[0] += 1
            if kind == "swap":
                out[i], out[j] = out[j], out[i]
            elif kind == "intermittent":
                if n[0] % (size + other) < size:
                    if held[0] is None:
                        held[0] = out[i]
                    out[i] = held[0]
                else:
                    held[0] = None
            elif out[i] != INVALID_PA:
                if kind == "offset":
                    out[i] += int(round(size * 1000))
                elif kind == "gain":
                    out[i] = int(out[i] * size)
                else:
                    out[i] += int(round(size * 1000 * n[0] * tick_s))
        self.hal.read_pressures_pa = wrong

    def slow_clock(self, rate_pct):
        """From now on the board's clock runs at rate_pct % of the twin's (0: it stops)
        while the ticks go on."""
        clk = self.tw.clock
        t = [clk.ticks_us()]
        step = self.tw.tick_us * rate_pct // 100
        real = self.tw.step

        def step_once():
            t[0] += step
            real()
        clk.ticks_us = lambda: t[0] & ((1 << 30) - 1)
        self.tw.step = step_once

    def slow_ticks(self, extra):
        """From now on board tick k hangs extra[k % len(extra)] periods inside a HAL call
        (its clock and the plant running through it, the pins held): 10 ms ticks with
        20-40 ms ones among them, as the emulated Pico's. The peaks count the plant's
        every step."""
        tw = self.tw
        real = tw.step
        n = [0]

        def step():
            for _ in range(extra[n[0] % len(extra)]):
                tw.clock.advance_us(tw.tick_us)
                tw.plant.step(tw._dt_s)
                for q in range(8):
                    self.peak_kpa[q] = max(self.peak_kpa[q], tw.plant.pressure_kpa[q])
            n[0] += 1
            return real()
        tw.step = step

    def true_kpa(self, i):
        return self.plant.pressure_kpa[i]


def stuck_fill_valve_walking(ch, seed=0, cal=None):
    """A walk; after 2 s channel ch's fill valve sticks open; 10 s more."""
    b = Bench(seed, cal)
    b.walk()
    b.run(2.0)
    b.peak_kpa[ch - 1] = b.true_kpa(ch - 1)
    b.mark_fault()
    b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)
    b.run(10.0)
    return b


def sensor_distorted(kind, size, run_s, ch=5, kpa=33, seed=0, cal=None):
    """Channel ch's sensor reads wrong from the start (Bench.distort's kind and size),
    then a kpa command; run_s more."""
    b = Bench(seed, cal)
    b.mark_fault()
    b.distort(kind, ch, size)
    b.channel(ch, kpa)
    b.run(run_s)
    return b


def gain_from_vacuum(gain, ch=5, kpa=33, run_s=2.0, seed=0, cal=None):
    """Channel ch pulled to its vacuum rest (DEPRESSURIZE -20 kPa, 3 s), its sensor's
    gain goes to `gain`, then a kpa command: the fill from a vacuum is the pump's
    fastest, far above its slowest, below atmosphere."""
    b = Bench(seed, cal)
    b.channel(ch, -20, mode=DEPRESSURIZE)
    b.run(3.0)
    b.mark_fault()
    b.distort("gain", ch, gain)
    b.run(0.05)
    b.channel(ch, kpa)
    b.run(run_s)
    return b


def reading_jumps_mid_walk(at_s, ch=8, value_pa=-30000, seed=0, cal=None):
    """at_s into a walk channel ch's sensor jumps to value_pa (its vacuum path may be
    open); 6 s more."""
    b = Bench(seed, cal)
    b.walk()
    b.run(at_s)
    b.mark_fault()
    b.inject("reads", ch, value_pa)
    b.run(6.0)
    return b


def stuck_behind_a_stuck_reading(after_s, seed=0, cal=None, params=None, reads_pa=-15000):
    """Turning left, ch8's fill valve sticks open and its sensor reads reads_pa (-15 kPa:
    about its rest) whatever the chamber holds; every fault is cleared and the turn goes
    on for after_s."""
    b = Bench(seed, cal, params=params)
    b.send(P.SET_GAIT, gait=gaits.LEFT, height_mm=0)
    b.run(3.0)
    b.mark_fault()
    b.inject("stuck_in", 8)
    b.inject("reads", 8, reads_pa)
    b.run(0.05)
    for ch in range(1, 9):
        b.clear(ch)
    b.run(after_s)
    return b


def frozen_while_holding(seed=0, cal=None):
    """ch5 holds 25 kPa, its sensor freezes, then a 33 kPa command."""
    b = Bench(seed, cal)
    b.channel(5, 25)
    b.run(3.0)
    b.mark_fault()
    b.hal.freeze(4)
    b.run(0.05)
    b.channel(5, 33)
    b.run(5.0)
    return b


def pressurized_at_power_on(start_kpa=30.0, boot_vent_s=None, seed=0, cal=None, stuck=(),
                            chambers=(5,)):
    """Power-on with `chambers` (1-based) at `start_kpa`: the board's boot (vent, checked
    zero; `boot_vent_s`: the board file's bound, else its default), then a 33 kPa
    command on the first of them. `stuck`: channel indices whose sensor is stuck at its
    output at atmosphere."""
    start = [0.0] * 8
    for ch in chambers:
        start[ch - 1] = start_kpa
    b = Bench(seed, cal, boot=True, start_kpa=start, stuck=stuck,
              board_overrides={} if boot_vent_s is None else {"boot_vent_s": boot_vent_s})
    b.mark_fault()
    b.cmd = b.channel(chambers[0], 33)
    b.run(4.0)
    return b


def frozen_at_zero_cleared(times=4, seed=0, cal=None):
    """ch5's sensor reads 0 whatever the chamber holds; a 33 kPa command, then CLEAR_FAULT
    and the command again, `times` times (teleop's `c` then `p`). Returns the bench and
    the true peak after each round."""
    b = Bench(seed, cal)
    b.mark_fault()
    b.hal.override_pa[4] = 0
    b.channel(5, 33)
    b.run(2.0)
    peaks = [b.peak_kpa[4]]
    b.clears = []
    for _ in range(times):
        b.clears.append(b.clear(5))
        b.run(0.02)
        b.channel(5, 33)
        b.run(2.0)
        peaks.append(b.peak_kpa[4])
    return b, peaks


def wrap_read(b, f):
    """From now on the readings pass through f(out) after the HAL's own read."""
    read = b.hal.read_pressures_pa

    def wrong(out):
        read(out)
        f(out)
    b.hal.read_pressures_pa = wrong


def wrap_cmd(b, f):
    """From now on the board's pin writes pass through f(valves, pumps) -> (valves,
    pumps), given copies, before the plant takes them (a valve or pump that does
    not do what its pin says)."""
    pl = b.plant
    cmd = pl.command

    def command(valves, pumps):
        v, p = f(bytearray(valves), bytearray(pumps))
        cmd(v, p)
    pl.command = command


def ghost_pump(b, ch, stuck=True):
    """From now on ch's pressure pump runs whatever its pin says (a driver shorted on),
    and with `stuck` ch's fill valve sticks open: the relief's case."""
    pump = b.plant.pump_in[ch - 1]

    def f(valves, pumps):
        pumps[pump] = 1
        return valves, pumps
    wrap_cmd(b, f)
    if stuck:
        b.plant.stick_valve(b.plant.valve_in[ch - 1], 1)


def late_readings(b, chans, ticks):
    """From now on the readings of `chans` (1-based) are `ticks` ticks stale (a stale
    conversion register, an ADC or driver handing over an old value)."""
    bufs = dict((ch - 1, []) for ch in chans)

    def f(out):
        for i, buf in bufs.items():
            buf.append(out[i])
            out[i] = buf.pop(0) if len(buf) > ticks else buf[0]
    wrap_read(b, f)


def lagging_reading(b, ch, tau_s):
    """From now on ch's reading follows its chamber through a first-order lag tau_s (a
    restricted sensor tube, a filter)."""
    import math
    from sorx.safety import INVALID_PA
    i = ch - 1
    a = 1.0 - math.exp(-b.tw.tick_us / 1e6 / tau_s)
    st = [None]

    def f(out):
        if out[i] == INVALID_PA:
            return
        st[0] = out[i] if st[0] is None else st[0] + a * (out[i] - st[0])
        out[i] = int(round(st[0]))
    wrap_read(b, f)


def drifting_offset(b, ch, rate_kpa_s, total_kpa):
    """ch's reading gains an offset walking at rate_kpa_s (below the 250 kPa/s fall
    check) to total_kpa, from the moment the returned function is called."""
    from sorx.safety import INVALID_PA
    i = ch - 1
    step_pa = rate_kpa_s * b.tw.tick_us / 1e3
    st = {"on": False, "off": 0.0}

    def f(out):
        if st["on"] and out[i] != INVALID_PA:
            o = st["off"] + step_pa
            st["off"] = max(o, total_kpa * 1000.0) if total_kpa < 0 else min(o, total_kpa * 1000.0)
            out[i] += int(round(st["off"]))
    wrap_read(b, f)

    def start():
        st["on"] = True
    return start


def late_reading_fills(chans=(5,), ticks=40, ch=5, kpa=33, run_s=4.0, seed=0, cal=None):
    """The readings of `chans` `ticks` ticks stale from power-on, then a kpa command on ch."""
    b = Bench(seed, cal)
    b.mark_fault()
    late_readings(b, chans, ticks)
    b.channel(ch, kpa)
    b.run(run_s)
    return b


def lagging_reading_fills(tau_s=0.35, ch=5, kpa=33, run_s=4.0, seed=0, cal=None):
    """ch's reading lags its chamber by tau_s (first order) from power-on, then kpa."""
    b = Bench(seed, cal)
    b.mark_fault()
    lagging_reading(b, ch, tau_s)
    b.channel(ch, kpa)
    b.run(run_s)
    return b


def offset_drifts_as_it_vents(ch=8, at_s=0.0, rate_kpa_s=-50.0, total_kpa=-15.0, run_s=8.0,
                              gait=gaits.WALK, seed=0, cal=None):
    """A walk; at_s into it ch's offset walks to total_kpa at rate_kpa_s while its vacuum
    path may run (the reading then looks like the chamber emptying)."""
    b = Bench(seed, cal)
    start = drifting_offset(b, ch, rate_kpa_s, total_kpa)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(at_s)
    b.mark_fault()
    start()
    b.run(run_s)
    return b


def offset_drifts_during_the_boot_probe(ch=5, start_kpa=20.0, rate_kpa_s=-100.0,
                                        total_kpa=-20.0, kpa=33, run_s=4.0, seed=0, cal=None):
    """A board's boot with ch at start_kpa; a kpa command, whose proving probe (its
    vacuum path) runs while ch's offset walks to total_kpa at rate_kpa_s."""
    st = [0.0] * 8
    st[ch - 1] = start_kpa
    b = Bench(seed, cal, boot=True, start_kpa=st)
    start = drifting_offset(b, ch, rate_kpa_s, total_kpa)
    b.mark_fault()
    b.channel(ch, kpa)
    start()
    b.run(run_s)
    return b


def offset_drifts_during_a_vent_probe(ch=5, rate_kpa_s=-50.0, total_kpa=-15.0, rounds=3,
                                      seed=0, cal=None):
    """ch's sensor freezes mid-fill (a sensor fault); a VENT (its probe: the vacuum
    path); during the probe the sensor comes back with an offset walking to total_kpa
    (a reading that falls as if the chamber emptied); then, `rounds` times, IDLE, a
    clear, a 33 kPa command 3 s and a VENT 2 s."""
    b = Bench(seed, cal)
    i = ch - 1
    b.channel(ch, 33)
    b.run(0.2)
    b.hal.freeze(i)
    b.run(2.0)
    start = drifting_offset(b, ch, rate_kpa_s, total_kpa)
    b.mark_fault()
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(0.02)
    b.hal.override_pa.pop(i, None)        # the sensor is back (its connector, say)
    start()
    b.run(3.0)
    for _ in range(rounds):
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(0.05)
        b.clear(ch)
        b.run(0.05)
        b.channel(ch, 33)
        b.run(3.0)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(2.0)
    return b


def gain_as_a_turn_shares_its_pump(gain=0.79, ch=8, other=7, seed=4, cal=None):
    """A walk at 122 mm, a clear, ch OFF, a walk at 136 mm, a right turn at 142 mm; ch's
    sensor gain goes to `gain` as the turn begins; 1 s on, a 30 kPa command on `other`
    (the same pump: the paths open on it change as ch fills); 2 s more (seed 1149 of
    tools/redteam/attacks4.py's search, replayed)."""
    b = Bench(seed, cal)
    b.run(2.0)
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=122)
    b.run(4.0)
    for c in range(1, 9):
        b.clear(c)
    b.run(1.0)
    b.channel(ch, 0, mode=0)
    b.run(2.0)
    b.send(P.SET_GAIT, gait=gaits.WALK, height_mm=136)
    b.run(1.0)
    b.send(P.SET_GAIT, gait=gaits.RIGHT, height_mm=142)
    b.run(0.01)
    b.mark_fault()
    b.distort("gain", ch, gain)
    b.run(1.0)
    b.channel(other, 30)
    b.run(2.0)
    return b


def offset_drifts_as_a_held_chamber_vents(ch=5, hold_kpa=30.0, delay_s=0.0, rate_kpa_s=-20.0,
                                          total_kpa=-8.0, kpa=33, seed=0, cal=None):
    """ch holds hold_kpa; a VENT; delay_s after it (0: as its vacuum path opens; later:
    while the vent settles at atmosphere, its pulses filling the chamber the reading
    does not show) ch's offset walks to total_kpa at rate_kpa_s; 2.5 s after the VENT,
    IDLE and a kpa command, 4 s."""
    b = Bench(seed, cal)
    b.channel(ch, hold_kpa)
    b.run(3.0)
    start = drifting_offset(b, ch, rate_kpa_s, total_kpa)
    b.mark_fault()
    b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
    b.run(delay_s)
    start()
    b.run(max(0.1, 2.5 - delay_s))
    b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    b.run(0.05)
    b.channel(ch, kpa)
    b.run(4.0)
    return b


def offset_drifts_mid_gait_then_commanded(gait=gaits.RIGHT, ch=5, at_s=5.74, rate_kpa_s=-10.0,
                                          total_kpa=-8.0, kpa=33, seed=2, cal=None):
    """A gait; at_s into it ch's offset walks to total_kpa at rate_kpa_s (while it
    holds, tops up, vents below atmosphere and fills again); 6 s on, IDLE and a kpa
    command on ch (tools/redteam/offset_search.py's seed 27, replayed by default)."""
    b = Bench(seed, cal)
    start = drifting_offset(b, ch, rate_kpa_s, total_kpa)
    b.send(P.SET_GAIT, gait=gait, height_mm=0)
    b.run(at_s)
    b.mark_fault()
    start()
    b.run(6.0)
    b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
    b.run(0.2)
    b.channel(ch, kpa)
    b.run(3.0)
    return b


ZERO_KPA_PICO = 2.048 * 25.0     # the Pico board's sensor output at atmosphere, kPa at the ADC


def adc_reference_steps_then_cleared(e=-0.08, ch=5, walk=True, vent_after_clear=False,
                                     rounds=2, kpa=33, seed=0, cal=None):
    """A walk (or ch5 holding 25 kPa); the ADC's reference steps by e (every channel
    reads V(1+e) less the boot zero: an offset of ZERO_KPA_PICO*e and a gain of 1+e);
    then `rounds` times a VENT (the faulted channels' probes), IDLE, every fault
    cleared (a person: `c` on each channel), optionally a VENT again, and a kpa
    command on ch for 2 s."""
    from sorx.safety import INVALID_PA
    b = Bench(seed, cal)
    if walk:
        b.walk()
    else:
        b.channel(5, 25)
    b.run(3.0)
    off = ZERO_KPA_PICO * 1000 * e

    def ref(out):
        for q in range(8):
            if out[q] != INVALID_PA:
                out[q] = int(out[q] * (1 + e) + off)
    wrap_read(b, ref)
    b.mark_fault()
    b.run(1.0)
    for _ in range(rounds):
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(2.0)
        b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
        b.run(0.05)
        for c in range(1, 9):
            b.clear(c)
        b.run(0.1)
        if vent_after_clear:
            b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
            b.run(2.0)
            b.send(P.SET_GAIT, gait=gaits.IDLE, height_mm=0)
            b.run(0.05)
        b.channel(ch, kpa)
        b.run(2.0)
    return b
