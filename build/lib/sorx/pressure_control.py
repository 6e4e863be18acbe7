"""Algorithm 1 of the paper on N channels, in integer pascals, allocation-free.

Per channel a command is (mode, desired_pa). Each channel has a pressurize path
(valve 1 + pump 1) and a depressurize path (valve 2 + pump 2). Valves and pumps are
indices into the board's actuator buffers; several channels may name the same pump,
which then runs while any of them asks for it.

Beyond the paper: mode OFF (everything of the channel closed), a vent flag that drives
a channel to atmosphere and then turns it OFF, and the over-limit cut: a reading above
the channel's limit closes the pressurize path at once, whatever the mode.
"""
from ._compat import const, int_array

OFF = const(0)
PRESSURIZE = const(1)
DEPRESSURIZE = const(2)
MODE_NAMES = ("off", "pressurize", "depressurize")


def default_actuator_map(n_channels=8):
    """A board like the paper's: 16 valves (2 per channel) and 6 pumps, three pressure
    and three vacuum pumps. Each pump serves channels that the walking gait never
    drives in the same direction at once (E4+E6 with E1+E3, B4+B6 with B1+B3, and the
    middle legs' four channels), so sharing seldom splits a pump's flow.

    Returns (valve_in, pump_in, valve_out, pump_out, n_valves, n_pumps), one entry per
    channel in each list.
    """
    valve_in = [2 * i for i in range(n_channels)]
    valve_out = [2 * i + 1 for i in range(n_channels)]
    groups = (0, 1, 0, 1, 2, 2, 2, 2)
    pump_in = [groups[i] if i < len(groups) else 2 for i in range(n_channels)]
    pump_out = [3 + g for g in pump_in]
    return valve_in, pump_in, valve_out, pump_out, 2 * n_channels, 6


class PressureController:
    def __init__(self, eps_pa, limit_pa, actuator_map=None):
        n = len(eps_pa)
        if len(limit_pa) != n:
            raise ValueError("eps_pa and limit_pa must have one entry per channel")
        amap = actuator_map or default_actuator_map(n)
        valve_in, pump_in, valve_out, pump_out, n_valves, n_pumps = amap
        for name, idx, top in (("valve_in", valve_in, n_valves), ("valve_out", valve_out, n_valves),
                               ("pump_in", pump_in, n_pumps), ("pump_out", pump_out, n_pumps)):
            if len(idx) != n:
                raise ValueError("%s must have one entry per channel" % name)
            for i in idx:
                if not 0 <= i < top:
                    raise ValueError("%s index %r out of range 0..%d" % (name, i, top - 1))
        valves = list(valve_in) + list(valve_out)
        if len(set(valves)) != len(valves):
            raise ValueError("each channel needs its own two valves; a valve is named twice")
        for ch in range(n):
            if pump_in[ch] == pump_out[ch]:
                raise ValueError("channel %d uses one pump for both paths" % (ch + 1))
            if pump_in[ch] in pump_out or pump_out[ch] in pump_in:
                raise ValueError("a pump cannot both pressurize and depressurize")
        self.n = n
        self.eps_pa = int_array(n)
        self.limit_pa = int_array(n)
        for i in range(n):
            self.eps_pa[i] = int(eps_pa[i])
            self.limit_pa[i] = int(limit_pa[i])
        self.mode = bytearray(n)
        self.desired_pa = int_array(n)
        self.venting = bytearray(n)
        self.open_in = bytearray(n)   # valve 1 and pump 1 demanded
        self.open_out = bytearray(n)  # valve 2 and pump 2 demanded
        self.valve_in = bytearray(valve_in)
        self.valve_out = bytearray(valve_out)
        self.pump_in = bytearray(pump_in)
        self.pump_out = bytearray(pump_out)
        self.valves = bytearray(n_valves)
        self.pumps = bytearray(n_pumps)

    def command(self, i, mode, desired_pa):
        """Set channel index i (0-based). Validation is the caller's (see safety)."""
        if mode != self.mode[i]:
            # a mode change closes what the old mode opened before anything else
            self.open_in[i] = 0
            self.open_out[i] = 0
            self._outputs()
        self.mode[i] = mode
        self.desired_pa[i] = desired_pa
        self.venting[i] = 0

    def vent(self, i, real_pa):
        """Drive channel i to atmosphere, then close everything (mode OFF)."""
        self.command(i, DEPRESSURIZE if real_pa > 0 else PRESSURIZE, 0)
        self.venting[i] = 1

    def off(self, i):
        self.command(i, OFF, 0)

    def update(self, real_pa):
        """One pass of Algorithm 1 over every channel, then the actuator outputs."""
        mode = self.mode
        desired = self.desired_pa
        eps = self.eps_pa
        limit = self.limit_pa
        o_in = self.open_in
        o_out = self.open_out
        venting = self.venting
        for i in range(self.n):
            p = real_pa[i]
            m = mode[i]
            d = desired[i]
            if m == PRESSURIZE:
                o_out[i] = 0
                if p < d - eps[i] and not o_in[i]:
                    o_in[i] = 1
                if p >= d and o_in[i]:
                    o_in[i] = 0
            elif m == DEPRESSURIZE:
                o_in[i] = 0
                if p > d + eps[i] and not o_out[i]:
                    o_out[i] = 1
                if p <= d and o_out[i]:
                    o_out[i] = 0
            else:
                o_in[i] = 0
                o_out[i] = 0
            if p > limit[i]:
                o_in[i] = 0
            if venting[i] and not o_in[i] and not o_out[i]:
                venting[i] = 0
                mode[i] = OFF
        self._outputs()

    def _outputs(self):
        valves = self.valves
        pumps = self.pumps
        for j in range(len(pumps)):
            pumps[j] = 0
        o_in = self.open_in
        o_out = self.open_out
        for i in range(self.n):
            a = o_in[i]
            b = o_out[i]
            valves[self.valve_in[i]] = a
            valves[self.valve_out[i]] = b
            if a:
                pumps[self.pump_in[i]] = 1
            if b:
                pumps[self.pump_out[i]] = 1

    def all_off(self):
        for i in range(self.n):
            self.off(i)
        self._outputs()

