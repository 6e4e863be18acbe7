"""Lumped pneumatic plant: eight chambers (channels), their valves, shared pumps.

dp/dt = (pump flow in - vacuum flow out) / C(p) - p / leak_tau. A pump's flow falls
with the pressure it works against and is shared by every open channel on it; the
capacity C(p) stiffens near the chamber's minimum volume, so negative pressures move
fast; a valve acts `valve_delay_s` after it is commanded. Channels that feed two legs
have twice the volume.
"""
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
        self._queue = [(bytes(n_valves), bytes(n_pumps))] * self.delay_ticks
        self.valves = bytes(n_valves)
        self.pumps = bytes(n_pumps)
        c = params
        self._cap = (c["capacity_min"], c["capacity_stiff"] - c["capacity_min"],
                     c["capacity_knee_kpa"], c["capacity_width_kpa"])

    def command(self, valves, pumps):
        """What the HAL wrote this tick; it takes effect after the valve delay."""
        self._queue.append((bytes(valves), bytes(pumps)))

    def capacity(self, p_kpa, i):
        lo, span, knee, width = self._cap
        x = (p_kpa - knee) / width
        if x < -30:
            s = 0.0
        else:
            s = 1.0 / (1.0 + math.exp(-x))
        return self.volume[i] * (lo + span * s)

    def step(self, dt_s):
        if self._queue:
            self.valves, self.pumps = self._queue.pop(0)
        v, pumps = self.valves, self.pumps
        c = self.p
        share = [0] * self.n_pumps
        for i in range(self.n):
            if v[self.valve_in[i]] and pumps[self.pump_in[i]]:
                share[self.pump_in[i]] += 1
            if v[self.valve_out[i]] and pumps[self.pump_out[i]]:
                share[self.pump_out[i]] += 1
        boost = c["pump_boost_max"]
        decay = math.exp(-dt_s / c["leak_tau_s"])
        pk = self.pressure_kpa
        for i in range(self.n):
            p = pk[i]
            j_in, j_out = self.pump_in[i], self.pump_out[i]
            on_in = v[self.valve_in[i]] and pumps[j_in]
            on_out = v[self.valve_out[i]] and pumps[j_out]
            if not (on_in or on_out):
                pk[i] = p * decay           # closed: only the slow leak
                continue
            q = 0.0
            if on_in:
                q += c["pump_flow"] * min(boost, max(0.0, 1.0 - p / c["pump_stall_kpa"])) / share[j_in]
            if on_out:
                q -= c["vacuum_flow"] * min(boost, max(0.0, 1.0 + p / c["vacuum_stall_kpa"])) / share[j_out]
            pk[i] = p * decay + q / self.capacity(p, i) * dt_s
