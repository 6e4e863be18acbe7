"""Lumped pneumatic plant: eight chambers (channels), their valves, shared pumps.

dp/dt = (pump flow in - vacuum flow out) / C(p) - p / leak_tau. A pump's flow falls
with the pressure it works against and is shared by every open channel on it, in
proportion to what each path draws: a path's draw is the pump's curve at that path's
pressure, f_i, and it gets f_i / sum(f) of the pump's flow, the pump delivering the
draw-weighted curve sum(f_i^2) / sum(f) (paths at one pressure: f / n each, the pump's
curve split evenly; a path at the pump's stall, a chamber at the vacuum's floor or at
the pump's dead head, draws nothing and the others get the pump's whole curve); the
capacity C(p) stiffens near the chamber's minimum volume, so negative pressures move
fast; a valve acts `valve_delay_s` after it is commanded. Channels that feed two legs
have twice the volume. The tubing between the board and a chamber drops
`tube_drop_kpa` at the pump's free flow (in proportion to the flow): the pump works
against the chamber plus that drop and the board's sensor, at the board's end, reads
it (``drop_kpa``; None when the tube is ideal); a pump's flow pulsates by
`pump_ripple` at `pump_ripple_hz` (and, with `pump_pulse_kpa`, the board's sensor
sees the pump's beat at that rate while the chamber's volume smooths it away: the
reading swings that far at the pump's free flow, in proportion to the flow), and a
pump switched on reaches its flow with the time constant `pump_spinup_s` (switched
off, it stops within the valve delay, as the calibration's lead_s states) (the paper's "significant delays when transitioning
between actuation modes": each mode has its own pump).

Faults a test injects: ``stick_valve(v, 1)`` holds valve v open whatever is commanded
(0: shut; None: working again); ``pressure_kpa`` may be set before power-on (a chamber
still pressurized).
"""
import collections
import math

from sorx.robot import CHANNELS


class Pneumatics:
    def __init__(self, params, valve_in, pump_in, valve_out, pump_out, n_pumps):
        self.p = params
        self.n = len(valve_in)
        self.pressure_kpa = [0.0] * self.n
        self.volume = [float(len(CHANNELS[ch + 1][1])) for ch in range(self.n)]
        self.valve_in, self.pump_in = list(valve_in), list(pump_in)
        self.valve_out, self.pump_out = list(valve_out), list(pump_out)
        self.n_pumps = n_pumps
        self.delay_ticks = max(0, int(round(params["valve_delay_s"] * params["tick_hz"])))
        n_valves = max(self.valve_in + self.valve_out) + 1
        # commanded states, oldest first: what acts now is queue[0]
        self._queue = collections.deque([(bytes(n_valves), bytes(n_pumps))] * self.delay_ticks)
        self.valves = bytes(n_valves)
        self.pumps = bytes(n_pumps)
        c = params
        self._cap = (c["capacity_min"], c["capacity_stiff"] - c["capacity_min"],
                     c["capacity_knee_kpa"], c["capacity_width_kpa"])
        self._flow = (c["pump_boost_max"], c["pump_flow"], c["pump_stall_kpa"],
                      c["vacuum_flow"], c["vacuum_stall_kpa"])
        self._paths = tuple(zip(range(self.n), self.valve_in, self.pump_in, self.valve_out,
                                self.pump_out))
        self._acting = (self.valves, self.pumps)
        self.stuck = {}             # valve index -> the state it is stuck in
        r = params["tube_drop_kpa"]
        self._tube = r / params["pump_flow"] if r and params["pump_flow"] > 0 else 0.0
        self._ripple = params["pump_ripple"]
        self._ripple_w = 2.0 * math.pi * params["pump_ripple_hz"]
        fl, beat = params["pump_flow"], params.get("pump_pulse_kpa", 0.0)
        self._pulse = beat / fl if beat and fl > 0 else 0.0
        self._t_s = 0.0
        tau = params["pump_spinup_s"]
        self._spinup_s = tau if tau > 0 else 0.0
        self.pump_speed = [0.0] * n_pumps       # each pump's fraction of its full flow
        self._tot_in = [0.0] * n_pumps          # the draw on each pump this step
        self._tot_out = [0.0] * n_pumps
        # what the sensor at the board's end of each tube reads above the chamber
        self.drop_kpa = [0.0] * self.n if (self._tube or self._ripple or self._pulse) else None
        self._route()
        self._dt = None
        self._decay = 1.0

    def command(self, valves, pumps):
        """What the HAL wrote this tick; it takes effect after the valve delay."""
        self._queue.append((bytes(valves), bytes(pumps)))

    def stick_valve(self, valve, state):
        """Valve `valve` stuck open (1) or shut (0) from now on; None frees it."""
        if state is None:
            self.stuck.pop(valve, None)
        else:
            self.stuck[valve] = 1 if state else 0
        self._route()

    def _route(self):
        """Which chambers are open to which pump: this only changes when a valve or pump
        does, so it is worked out then, not every tick."""
        v, pumps = self.valves, self.pumps
        if self.stuck:
            v = bytearray(v)
            for k, state in self.stuck.items():
                v[k] = state
        self._open, self._closed = [], []
        for i, vi, ji, vo, jo in self._paths:
            j_in = ji if v[vi] and pumps[ji] else -1
            j_out = jo if v[vo] and pumps[jo] else -1
            if j_in >= 0 or j_out >= 0:
                self._open.append((i, j_in, j_out, self.volume[i]))
            else:
                self._closed.append(i)
                if self.drop_kpa is not None:
                    self.drop_kpa[i] = 0.0      # no flow, no drop
        self._draw_in = [0.0] * self.n        # each open path's draw (the pump's curve)
        self._draw_out = [0.0] * self.n

    def step(self, dt_s):
        q = self._queue
        if q:
            vp = q.popleft()
            if vp != self._acting:
                self._acting = vp
                self.valves, self.pumps = vp
                self._route()
        if dt_s != self._dt:
            self._dt = dt_s
            self._decay = math.exp(-dt_s / self.p["leak_tau_s"])
        decay = self._decay
        pk = self.pressure_kpa
        self._t_s += dt_s
        for i in self._closed:
            pk[i] *= decay                  # closed: only the slow leak
        if not self._open:
            return
        boost, flow_in, stall_in, flow_out, stall_out = self._flow
        lo, span, knee, width = self._cap
        exp = math.exp
        drop, tube, ripple, pulse = self.drop_kpa, self._tube, self._ripple, self._pulse
        speed = None
        if self._spinup_s:
            speed = self.pump_speed
            a = 1.0 - math.exp(-dt_s / self._spinup_s)
            pumps = self.pumps
            for j in range(self.n_pumps):     # it spins up; switched off, it stops
                speed[j] = speed[j] + a * (1.0 - speed[j]) if pumps[j] else 0.0
        # each path's draw on its pumps: the pump's curve at the pressure it works against
        # there (the board's end of the tube, last step's drop); a pump's flow is split
        # in proportion to them
        draw_in, draw_out, tot_in, tot_out = self._draw_in, self._draw_out, self._tot_in, \
            self._tot_out
        for j in range(self.n_pumps):
            tot_in[j] = tot_out[j] = 0.0
        for i, j_in, j_out, vol in self._open:
            pl = pk[i] if drop is None else pk[i] + drop[i]
            if j_in >= 0:
                f = 1.0 - pl / stall_in
                f = boost if f > boost else f if f > 0.0 else 0.0
                draw_in[i] = f
                tot_in[j_in] += f
            if j_out >= 0:
                f = 1.0 + pl / stall_out
                f = boost if f > boost else f if f > 0.0 else 0.0
                draw_out[i] = f
                tot_out[j_out] += f
        for i, j_in, j_out, vol in self._open:
            p = pk[i]
            q = 0.0
            if j_in >= 0 and draw_in[i] > 0.0:
                f = draw_in[i]
                q += flow_in * f * f / tot_in[j_in] * (1.0 if speed is None else speed[j_in])
            if j_out >= 0 and draw_out[i] > 0.0:
                f = draw_out[i]
                q -= flow_out * f * f / tot_out[j_out] * (1.0 if speed is None else speed[j_out])
            if drop is not None:
                if ripple:                  # each channel's pump beats at its own phase
                    q *= 1.0 + ripple * math.sin(self._ripple_w * self._t_s + 1.7 * i)
                drop[i] = tube * q
                if pulse:                   # the pump's beat at the board's end only
                    drop[i] += pulse * abs(q) * math.sin(self._ripple_w * self._t_s + 1.7 * i)
            x = (p - knee) / width          # the capacity C(p): stiff near the knee
            c = vol * (lo + span * (1.0 / (1.0 + exp(-x)))) if x >= -30 else vol * lo
            pk[i] = p * decay + q / c * dt_s
