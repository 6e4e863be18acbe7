"""Algorithm 1 of the paper on N channels, in integer pascals, allocation-free.

Per channel a command is (mode, desired_pa). Each channel has a pressurize path
(valve 1 + pump 1) and a depressurize path (valve 2 + pump 2). Valves and pumps are
indices into the board's actuator buffers; several channels may name the same pump,
which then runs while any of them asks for it.

Beyond the paper: mode OFF (everything of the channel closed), a vent that drives a
channel to atmosphere (it ends within ``vent_band_pa`` of it, or after
``vent_timeout_us`` whatever the reading says, then turns the channel OFF and flags
``failed``), and the over-limit cut: a reading above the channel's limit closes
the pressurize path at once, whatever the mode. A channel the caller marks in
``no_fill`` never opens its fill path; a pump the caller marks in ``blocked``
(sorx.safety: a chamber it can reach is, or may be, at its limit) is never turned
on, and a vent up to atmosphere that needs it ends there (below atmosphere is safe). ``followed[i]`` is set when channel i's reading moved with its open path (the
caller reads and clears it: a reading that can be trusted).
"""
from ._compat import byte_array, const, int_array
from .ticks import ticks_diff

OFF = const(0)
PRESSURIZE = const(1)
DEPRESSURIZE = const(2)
MODE_NAMES = ("off", "pressurize", "depressurize")

# a vent: moving toward atmosphere, or closed and settling before the band is checked
_MOVING = const(1)
_SETTLING = const(2)
_SETTLE_TICKS = const(11)         # closed for 110 ms at 100 Hz: the first 3 ticks ...
_SETTLE_SKIP = const(3)           # ... are the valves' delay, the other 8 are averaged
_AIM_WINDOW_PA = const(3000)      # aim ahead only this close to atmosphere


def default_actuator_map(n_channels=8):
    """A board like the paper's: 16 valves (2 per channel) and 6 pumps, three pressure
    and three vacuum pumps: E4+E6 with E1+E3, B4+B6 with B1+B3, and the middle legs'
    four channels on one pump each way. The pressure pumps are never shared while
    walking (each tripod's two extension channels are on different pumps), but four
    channels depressurize together at each half-phase and three vacuum pumps serve
    them: tools/pump_sharing.py measures, walking 3 cycles on the twin, vacuum pump 5
    serving two or more open channels on 36 % of ticks and pump 4 on 4.5 %.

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
    def __init__(self, eps_pa, limit_pa, actuator_map=None, vent_band_pa=1000,
                 vent_timeout_us=3000000, vent_lead_ticks=3, follow_pa=1500,
                 follow_us=500000):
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
        for e in eps_pa:
            if e < 0:
                raise ValueError("eps_pa must be >= 0 (a hysteresis band), got %r" % (e,))
        self.n = n
        self.eps_pa = int_array(n)
        self.limit_pa = int_array(n)
        for i in range(n):
            self.eps_pa[i] = int(eps_pa[i])
            self.limit_pa[i] = int(limit_pa[i])
        self.mode = byte_array(n)
        self.desired_pa = int_array(n)
        self.venting = byte_array(n)
        self.vent_start_us = int_array(n)
        # set (and the channel closed) when a vent ran out of time or an open path did
        # not move its reading; the caller reads and clears it (a sensor fault)
        self.failed = byte_array(n)
        self.any_failed = 0           # some failed[i] is set
        self.vent_band_pa = int(vent_band_pa)
        # a vent closes where the reading, moving as it did last tick, would cross
        # atmosphere this many ticks later: the valve's delay and the sensor's lag
        self.vent_lead_ticks = int(vent_lead_ticks)
        self.prev_pa = int_array(n)
        # an open path must move its reading follow_pa toward its target every
        # follow_us, or the reading is not the chamber's (a stuck or unplugged sensor)
        self.follow_pa = int(follow_pa)
        self.follow_us = int(follow_us)
        self.follow_on = byte_array(n)
        self.follow_up = byte_array(n)
        self.follow_ref_pa = int_array(n)
        self.follow_start_us = int_array(n)
        self.rate_pa = int_array(n)
        self.settle_n = byte_array(n)
        self.settle_sum_pa = int_array(n)
        self.vent_timeout_us = int(vent_timeout_us)
        self.open_in = byte_array(n)   # valve 1 and pump 1 demanded
        self.open_out = byte_array(n)  # valve 2 and pump 2 demanded
        self.valve_in = byte_array(valve_in)
        self.valve_out = byte_array(valve_out)
        self.pump_in = byte_array(pump_in)
        self.pump_out = byte_array(pump_out)
        self.valves = bytearray(n_valves)
        self.pumps = bytearray(n_pumps)
        self.blocked = bytearray(n_pumps)   # pumps that may not run (the caller's)
        self.no_fill = byte_array(n)        # channels whose fill path may not open
        self.followed = byte_array(n)
        self.any_followed = 0               # some followed[i] is set

    def command(self, i, mode, desired_pa):
        """Set channel index i (0-based). Validation is the caller's (see safety)."""
        if mode != self.mode[i]:
            # a mode change closes what the old mode opened before anything else
            self.open_in[i] = 0
            self.open_out[i] = 0
            self.follow_on[i] = 0
            self._outputs()
        self.mode[i] = mode
        self.desired_pa[i] = desired_pa
        self.venting[i] = 0

    def vent(self, i, real_pa, now_us=0):
        """Drive channel i to atmosphere, then close everything (mode OFF). A reading
        already within the vent band closes the channel at once."""
        band = self.vent_band_pa
        if real_pa > band:
            self.command(i, DEPRESSURIZE, 0)
        elif real_pa < -band:
            self.command(i, PRESSURIZE, 0)
        else:
            self.off(i)
            return
        self.venting[i] = _MOVING
        self.follow_on[i] = 0         # the sensor check starts afresh from this reading
        self.vent_start_us[i] = now_us
        self.prev_pa[i] = real_pa
        self.rate_pa[i] = 0

    def off(self, i):
        self.command(i, OFF, 0)

    def update(self, real_pa, now_us=-1):
        """One pass of Algorithm 1 over every channel, then the actuator outputs.
        With the time (now_us >= 0), vents that ran out of time are ended.

        The common case (a channel holding or filling, no vent) is the short path:
        this runs 100 times a second on the board and in every twin tick."""
        mode = self.mode
        desired = self.desired_pa
        eps = self.eps_pa
        limit = self.limit_pa
        o_in = self.open_in
        o_out = self.open_out
        venting = self.venting
        follow_on = self.follow_on
        follow_up = self.follow_up
        f_ref = self.follow_ref_pa
        f_start = self.follow_start_us
        follow_pa = self.follow_pa
        follow_us = self.follow_us
        valves = self.valves
        pumps = self.pumps
        blocked = self.blocked
        v_in = self.valve_in
        v_out = self.valve_out
        p_in = self.pump_in
        p_out = self.pump_out
        for j in range(len(pumps)):
            pumps[j] = 0
        for i in range(self.n):
            v = venting[i]
            if not v and not o_in[i] and not o_out[i]:
                # closed and staying closed: nothing to write (its valves are closed,
                # and every closing clears follow_on)
                m = mode[i]
                if m == PRESSURIZE:
                    if real_pa[i] >= desired[i] - eps[i]:
                        continue
                elif m == DEPRESSURIZE:
                    if real_pa[i] <= desired[i] + eps[i]:
                        continue
                else:
                    continue
            p = real_pa[i]
            m = mode[i]
            e = eps[i]
            if v:
                if now_us >= 0 and \
                        ticks_diff(now_us, self.vent_start_us[i]) >= self.vent_timeout_us:
                    self.failed[i] = 1
                    self.any_failed = 1
                    venting[i] = 0
                    mode[i] = OFF
                    m = OFF
                elif v == _SETTLING:
                    self._settle(i, p)          # closes both paths
                    valves[v_in[i]] = 0
                    valves[v_out[i]] = 0
                    continue
                elif m == PRESSURIZE and blocked[p_in[i]]:
                    venting[i] = 0              # up to atmosphere on a blocked pump:
                    mode[i] = OFF               # below atmosphere is safe, stop there
                    m = OFF
                    v = 0
                else:
                    p = self._aim(i, p)
                    e = 0
            # Algorithm 1: open below d - eps, close at d (eps >= 0, so the two
            # thresholds never cross); the mirror image to depressurize
            a = o_in[i]
            b = o_out[i]
            if m == PRESSURIZE:
                b = 0
                if a:
                    if p >= desired[i]:
                        a = 0
                elif p < desired[i] - e:
                    a = 1
            elif m == DEPRESSURIZE:
                a = 0
                if b:
                    if p <= desired[i]:
                        b = 0
                elif p > desired[i] + e:
                    b = 1
            else:
                a = 0
                b = 0
            if a and (real_pa[i] > limit[i] or blocked[p_in[i]] or self.no_fill[i]):
                a = 0                           # over the limit: never fill
            if now_us >= 0:
                # does the reading follow the open path? If not (a stuck or unplugged
                # sensor), close the channel and flag it
                if a or b:
                    r = real_pa[i]
                    if not follow_on[i] or follow_up[i] != a:
                        follow_on[i] = 1
                        follow_up[i] = a
                        f_ref[i] = r
                        f_start[i] = now_us
                    else:
                        moved = r - f_ref[i] if a else f_ref[i] - r
                        if moved >= follow_pa:
                            f_ref[i] = r
                            f_start[i] = now_us
                            self.followed[i] = 1
                            self.any_followed = 1
                        elif ticks_diff(now_us, f_start[i]) >= follow_us:
                            self.failed[i] = 1
                            self.any_failed = 1
                            follow_on[i] = 0
                            venting[i] = 0
                            mode[i] = OFF
                            a = 0
                            b = 0
                else:
                    if follow_on[i]:
                        # closing: the last move counts too (a path closes where
                        # its reading arrived)
                        r = real_pa[i]
                        moved = r - f_ref[i] if follow_up[i] else f_ref[i] - r
                        if moved >= follow_pa:
                            self.followed[i] = 1
                            self.any_followed = 1
                    follow_on[i] = 0            # closed: nothing to follow
            o_in[i] = a
            o_out[i] = b
            if v and venting[i] and not a and not b:
                venting[i] = _SETTLING          # closed: let it settle, then check the band
                self.settle_n[i] = 0
                self.settle_sum_pa[i] = 0
            valves[v_in[i]] = a
            valves[v_out[i]] = b
            if a:
                pumps[p_in[i]] = 1
            if b:
                pumps[p_out[i]] = 1

    def _aim(self, i, p):
        """Where a moving vent's reading will be when its valve has closed: near
        atmosphere, its rate (smoothed over about 4 ticks) carried
        `vent_lead_ticks` ahead."""
        r = self.rate_pa[i]
        r += (p - self.prev_pa[i] - r) // 4
        self.rate_pa[i] = r
        self.prev_pa[i] = p
        if -_AIM_WINDOW_PA <= p <= _AIM_WINDOW_PA:
            return p + self.vent_lead_ticks * r
        return p

    def _settle(self, i, p):
        """A vent with its valves closed: average a few readings, then end it inside
        the band or aim again (the time limit still runs from the vent's start)."""
        self.open_in[i] = 0
        self.open_out[i] = 0
        n = self.settle_n[i] + 1
        self.settle_n[i] = n
        if n <= _SETTLE_SKIP:                  # the valves are still closing
            return
        self.settle_sum_pa[i] += p
        if n < _SETTLE_TICKS:
            return
        mean = self.settle_sum_pa[i] // (n - _SETTLE_SKIP)
        band = self.vent_band_pa
        if -band <= mean <= band:
            self.venting[i] = 0
            self.mode[i] = OFF
            return
        self.mode[i] = DEPRESSURIZE if mean > 0 else PRESSURIZE
        self.desired_pa[i] = 0
        self.venting[i] = _MOVING
        self.prev_pa[i] = p
        self.rate_pa[i] = 0

    def _outputs(self):
        """The actuator buffers from the open paths, between ticks (a command, all
        off); update() writes them the same way as it goes."""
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

