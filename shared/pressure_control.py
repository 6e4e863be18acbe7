"""Algorithm 1 of the paper on N channels, in integer pascals, allocation-free.

Per channel a command is (mode, desired_pa). Each channel has a pressurize path
(valve 1 + pump 1) and a depressurize path (valve 2 + pump 2). Valves and pumps are
indices into the board's actuator buffers; several channels may name the same pump,
which then runs while any of them asks for it.

Beyond the paper: mode OFF (everything of the channel closed), a vent that drives a
channel to atmosphere (it ends within ``vent_band_pa`` of it, or
``vent_timeout_us`` after its reading's last follow step, then turns the channel
OFF and flags ``failed``), and the over-limit cut: a reading above the channel's limit closes
the pressurize path at once, whatever the mode. A channel the caller marks in
``no_fill`` never opens its fill path; a pump the caller marks in ``blocked``
(sorx.safety: a chamber it can reach is, or may be, at its limit) is never turned
on, and a vent up to atmosphere that needs it ends there (below atmosphere is safe). ``followed[i]`` is set when channel i's reading moved with its open path (the
caller reads and clears it: a reading that can be trusted).

Readings may be old: ``age_ticks[i]`` (the HAL's, set by the core; zeros: every
reading sampled at its tick) says how many ticks ago channel i's chamber was
sampled. A board that samples each channel every few ticks (an ADS1115 round robin:
fresh every 4th tick, a tick late) hands the controller readings up to 4 ticks old;
taken as the pressure now, a fill closes that much late (a 20 kPa step settles near
22.5) and a vent bounces around its band. So an open path's reading is carried
ahead by its rate (measured between fresh samples, since the path opened) times its
age and the valves' closing delay; a vent aims from anywhere by its rate and age,
half its band short of atmosphere, settles on fresh samples taken after its valves
closed, and near atmosphere (where it has no rate to aim with) moves in pulses as
long as the last pulse's move per tick says the way takes. With ages 0 everything
is as without them (tools/sensor_pipeline.py prints both).
"""
from ._compat import byte_array, const, int_array
from .ticks import ticks_add, ticks_diff

OFF = const(0)
PRESSURIZE = const(1)
DEPRESSURIZE = const(2)
MODE_NAMES = ("off", "pressurize", "depressurize")

# a vent: moving toward atmosphere, or closed and settling before the band is checked
_MOVING = const(1)
_SETTLING = const(2)
_SETTLE_TICKS = const(11)         # closed for 110 ms at 100 Hz: the first 3 ticks ...
_SETTLE_SKIP = const(3)           # ... are the valves' delay, the other 8 are averaged
_SETTLE_FRESH = const(6)          # (old readings: 6 fresh samples taken after that)
_PULSE_MAX = const(10)            # the longest pulse of a vent near atmosphere, ticks
# an open path's old reading is carried ahead its age and this many ticks more: the
# valves' closing delay (with fresh readings Algorithm 1 is the paper's, as is its
# overshoot; an old reading holds its noise for the ticks it ages, so its fill would
# close later on average than the paper's, which closes on the first of many draws)
_CLOSE_LEAD_TICKS = const(2)
_TICKS_HALF = const(0x20000000)     # (sorx.ticks': the wrap, inlined in update)
# a path is judged not to follow only after this many fresh readings in its window as
# well as follow_us, at a fresh one, or on a reading older than this many ticks (a bus
# that stopped): a board
# whose ticks overrun reads each input less often, and a window of old readings cannot
# show the chamber moving (the emulated Pico's walk at 20-25 ms a tick: a vent whose
# reading lagged 5 kPa behind its emptying chamber)
_FOLLOW_FRESH = const(4)
_TICK_US = const(10000)           # a vent's time limit is counted in 100 Hz ticks: a
_SLOW_MAX_US = const(50000)       # tick's time over 10 ms (up to 50 ms) is not counted
_AIM_WINDOW_PA = const(3000)      # aim ahead only this close to atmosphere (old
                                  # readings: aim from anywhere, pulse only this close)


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
        self.follow_fresh = byte_array(n)   # fresh readings in the window (_FOLLOW_FRESH)
        self.rate_pa = int_array(n)         # the reading's rate, Pa per tick
        # how old each reading is, in ticks (the HAL's buffer, set by the core)
        self.age_ticks = byte_array(n)
        self.last_age = byte_array(n)       # the age seen last tick (fresh: not older)
        self.since_fresh = byte_array(n)    # ticks since the last fresh sample
        self.n_fresh = byte_array(n)        # fresh samples since the rate's start
        # old readings: a vent's move that begins near atmosphere is a pulse of
        # pulse[i] ticks, as long as the last pulse's move per tick says the way takes
        self.pulse = byte_array(n)          # ticks the running pulse stays open
        self.pulse_len = byte_array(n)      # the last pulse's length (0: none)
        self.pulse_from_pa = int_array(n)   # the settled reading it began at
        self.pulse_up_pa = int_array(n)     # its move per tick, pressure side up ...
        self.pulse_down_pa = int_array(n)   # ... and down (0: not measured yet)
        self.settle_k = byte_array(n)       # readings averaged by a settling vent
        self.settle_n = byte_array(n)
        self.settle_sum_pa = int_array(n)
        self.vent_timeout_us = int(vent_timeout_us)
        self.last_now_us = -1               # update's last time (a vent's slow ticks)
        # a reading below this is no reading (the HAL's INVALID_PA; sorx.safety sets the
        # calibration's plausible floor): Algorithm 1 cannot judge by it, so on it a fill
        # path closes (and never opens), a vacuum path stays as it is and a vent waits
        # (a lost read closed a relief's vacuum path behind a pump running with its pin
        # low: 47.4 kPa true at half the reads lost, tools/redteam/attacks7.py
        # ghost_dropout 0.5)
        self.lost_pa = -(1 << 28)
        self.open_in = byte_array(n)   # valve 1 and pump 1 demanded
        self.open_out = byte_array(n)  # valve 2 and pump 2 demanded
        self.valve_in = byte_array(valve_in)
        self.valve_out = byte_array(valve_out)
        self.pump_in = byte_array(pump_in)
        self.pump_out = byte_array(pump_out)
        self.valves = bytearray(n_valves)
        self.pumps = bytearray(n_pumps)
        self.blocked = bytearray(n_pumps)   # pumps that may not run (the caller's)
        self.no_pumps = bytes(n_pumps)      # every pump off, to copy from
        self.no_fill = byte_array(n)        # channels whose fill path may not open
        self.followed = byte_array(n)
        self.any_followed = 0               # some followed[i] is set
        # commands given as a batch (1; 2 once one closed a path: end_batch writes the
        # actuator buffers then, once): a vent of every channel, every channel off
        self.batch = 0
        self._closed = byte_array(n)        # every channel closed, OFF, not venting
        # (the buffers update() reads: none is ever rebound; age_ticks is, by the core)
        self._update_bufs = (self.mode, self.desired_pa, self.eps_pa, self.limit_pa,
                             self.open_in, self.open_out, self.venting, self.follow_on,
                             self.follow_up, self.follow_ref_pa, self.follow_start_us,
                             self.valves, self.pumps, self.blocked, self.valve_in,
                             self.valve_out, self.pump_in, self.pump_out)

    def command(self, i, mode, desired_pa):
        """Set channel index i (0-based). Validation is the caller's (see safety)."""
        if mode != self.mode[i]:
            # a mode change closes what the old mode opened before anything else
            # (a closed channel's valves are closed and its pumps off already: the
            # buffers always follow open_in and open_out)
            self.follow_on[i] = 0
            if self.open_in[i] or self.open_out[i]:
                self.open_in[i] = 0
                self.open_out[i] = 0
                if self.batch:
                    self.batch = 2            # (once, at the batch's end: see batch)
                else:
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
        self._track_from(i, real_pa)
        self.pulse[i] = 0
        self.pulse_len[i] = 0
        if self.age_ticks[i] and -_AIM_WINDOW_PA <= real_pa <= _AIM_WINDOW_PA:
            # old readings near atmosphere: settle first (one noisy reading starts no
            # pulse), then end in the band or pulse
            self._settle_from(i)

    def _settle_from(self, i):
        self.venting[i] = _SETTLING
        self.settle_n[i] = 0
        self.settle_k[i] = 0
        self.settle_sum_pa[i] = 0

    def off(self, i):
        self.command(i, OFF, 0)

    def update(self, real_pa, now_us=-1):
        """One pass of Algorithm 1 over every channel, then the actuator outputs.
        With the time (now_us >= 0), vents that ran out of time are ended.

        The common case (a channel holding or filling, no vent) is the short path:
        this runs 100 times a second on the board and in every twin tick."""
        # its buffers in one load (in MicroPython an attribute load costs many local ones)
        (mode, desired, eps, limit, o_in, o_out, venting, follow_on, follow_up, f_ref,
         f_start, valves, pumps, blocked, v_in, v_out, p_in, p_out) = self._update_bufs
        follow_pa = self.follow_pa
        follow_us = self.follow_us
        age = self.age_ticks
        rate = self.rate_pa                 # (_track's)
        last_age = self.last_age
        since = self.since_fresh
        n_fresh = self.n_fresh
        prev = self.prev_pa
        f_fresh = self.follow_fresh
        lost = self.lost_pa
        pumps[:] = self.no_pumps          # (a slice copy: no loop, no allocation)
        # a vent's pulses and settles are ticks long and its readings a few ticks apart:
        # on a board ticking slower than 100 Hz its time limit stretches with the tick
        # (20-30 ms ticks: a healthy vent ran out of time, tools/redteam/attacks12.py
        # slow_vent_sweep)
        slow = 0
        if now_us >= 0:
            if self.last_now_us >= 0:
                slow = ticks_diff(now_us, self.last_now_us) - _TICK_US
                slow = 0 if slow < 0 else (_SLOW_MAX_US if slow > _SLOW_MAX_US else slow)
            self.last_now_us = now_us
        z = self._closed
        if mode == z and o_out == z and o_in == z and venting == z:
            return                        # every channel OFF and closed: the loop's
            #                               short path for each (compared in C)
        for i in range(self.n):
            v = venting[i]
            oi = o_in[i]
            oo = o_out[i]
            p = real_pa[i]
            m = mode[i]
            if not v and not oi and not oo:
                # closed and staying closed: nothing to write (its valves are closed,
                # and every closing clears follow_on)
                if m == PRESSURIZE:
                    if p >= desired[i] - eps[i]:
                        continue
                elif m == DEPRESSURIZE:
                    if lost <= p <= desired[i] + eps[i]:
                        continue
                else:
                    continue
            rp = p                          # the reading (p: where the chamber is)
            e = eps[i]
            if v:
                if slow:
                    self.vent_start_us[i] = ticks_add(self.vent_start_us[i], slow)
                if now_us >= 0 and \
                        ticks_diff(now_us, self.vent_start_us[i]) >= self.vent_timeout_us:
                    self.failed[i] = 1
                    self.any_failed = 1
                    venting[i] = 0
                    mode[i] = OFF
                    m = OFF
                elif p < lost:
                    pass                        # (no reading: below)
                elif v == _SETTLING:
                    self._settle(i, p, age[i])  # closes both paths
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
            elif p < lost:
                pass
            elif oi or oo:
                # an open path: where the chamber is now, from an old reading (its
                # rate: _track(i, p, 4), inlined, as this runs per open channel)
                a = age[i]
                k = since[i] + 1
                r = rate[i]
                fresh = a <= last_age[i]
                last_age[i] = a
                if not fresh:
                    if k < 255:
                        since[i] = k
                else:
                    since[i] = 0
                    if n_fresh[i] < 255:
                        n_fresh[i] += 1
                    d = (p - prev[i]) // k
                    prev[i] = p
                    r += (d - r) // 4
                    rate[i] = r
                if a and (r > 0 if oi else r < 0):
                    p += r * (a + _CLOSE_LEAD_TICKS)
            if p < lost and m:
                # no reading: the fill path closes, the vacuum path stays as it is (a
                # depressurize to the floor itself, sorx.safety's relief, opens: any
                # reading would open it), the sensor check and the reading's rate
                # wait for a reading (the ticks between two readings count in the rate)
                o_in[i] = 0
                valves[v_in[i]] = 0
                b = o_out[i]
                if not b and m == DEPRESSURIZE and desired[i] <= lost:
                    b = 1
                    o_out[i] = 1
                    self._track_from(i, desired[i])     # (its rate: from the floor up)
                elif (b and follow_on[i] and now_us >= 0
                        and ticks_diff(now_us, f_start[i]) >= follow_us):
                    # no follow step in follow_us (every read lost since): it ends
                    # as one whose reading stood still (not emptying the chamber
                    # to the vacuum's floor blind)
                    self.failed[i] = 1
                    self.any_failed = 1
                    follow_on[i] = 0
                    venting[i] = 0
                    mode[i] = OFF
                    b = 0
                    o_out[i] = 0
                valves[v_out[i]] = b
                if b:
                    pumps[p_out[i]] = 1
                if since[i] < 255:
                    since[i] += 1
                continue
            # Algorithm 1: open below d - eps, close at d (eps >= 0, so the two
            # thresholds never cross); the mirror image to depressurize
            # (the branches above that change o_in[i] or o_out[i] end the channel's
            # pass: here they are oi and oo)
            a = oi
            b = oo
            if m == PRESSURIZE:
                b = 0
                d = desired[i]
                if a:
                    if p >= d:
                        a = 0
                elif p < d - e:
                    a = 1
            elif m == DEPRESSURIZE:
                a = 0
                d = desired[i]
                if b:
                    if p <= d:
                        b = 0
                elif p > d + e:
                    b = 1
            else:
                a = 0
                b = 0
            if a and (rp > limit[i] or blocked[p_in[i]] or self.no_fill[i]):
                a = 0                           # over the limit: never fill
            if now_us >= 0:
                # does the reading follow the open path? If not (a stuck or unplugged
                # sensor), close the channel and flag it
                if a or b:
                    r = rp
                    if not follow_on[i] or follow_up[i] != a:
                        follow_on[i] = 1
                        follow_up[i] = a
                        f_ref[i] = r
                        f_start[i] = now_us
                        f_fresh[i] = 0
                    else:
                        moved = r - f_ref[i] if a else f_ref[i] - r
                        if moved >= follow_pa:
                            f_ref[i] = r
                            f_start[i] = now_us
                            f_fresh[i] = 0
                            self.followed[i] = 1
                            self.any_followed = 1
                            if venting[i]:
                                # a vent's time runs from its last follow step: two
                                # two-leg chambers on one vacuum pump take 2.75-3.7 s
                                # from 30 kPa (a vent that does not empty fails the
                                # follow check within follow_us)
                                self.vent_start_us[i] = now_us
                        elif f_fresh[i] < _FOLLOW_FRESH and not (age[i] and since[i]):
                            f_fresh[i] += 1             # a fresh reading in the window
                        # (judged at a fresh reading: on the board's schedule one up to
                        # 4 ticks old spans that much less of the window, and on slow
                        # ticks that is 120 ms of a healthy vent, shared 4 ways)
                        if moved < follow_pa and ((f_fresh[i] >= _FOLLOW_FRESH
                                                   and age[i] <= 1) or age[i] > _FOLLOW_FRESH):
                            el = now_us - f_start[i]    # (ticks_diff, inlined)
                            if el >= _TICKS_HALF:
                                el = el - _TICKS_HALF - _TICKS_HALF
                            elif el < -_TICKS_HALF:
                                el = el + _TICKS_HALF + _TICKS_HALF
                            if el >= follow_us:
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
                        r = rp
                        moved = r - f_ref[i] if follow_up[i] else f_ref[i] - r
                        if moved >= follow_pa and r >= lost:
                            self.followed[i] = 1
                            self.any_followed = 1
                    follow_on[i] = 0            # closed: nothing to follow
            if not v and ((a and not oi) or (b and not oo)):
                self._track_from(i, rp)     # a path opens: its rate from here
            o_in[i] = a
            o_out[i] = b
            if v and venting[i] and not a and not b:
                # closed: let it settle, then check the band
                if not self.pulse_len[i] and self.n_fresh[i] >= 2:
                    self._move_rate(i)          # (old readings) how fast it moved
                self._settle_from(i)
            valves[v_in[i]] = a
            valves[v_out[i]] = b
            if a:
                pumps[p_in[i]] = 1
            if b:
                pumps[p_out[i]] = 1

    def _track_from(self, i, p):
        """The rate of channel i's reading is measured from reading p on."""
        self.prev_pa[i] = p
        self.rate_pa[i] = 0
        self.since_fresh[i] = 0
        self.n_fresh[i] = 0
        self.last_age[i] = self.age_ticks[i]

    def _track(self, i, p, smooth):
        """Channel i's rate (Pa per tick), updated on a fresh sample (one not older
        than last tick's): the move since the last fresh one over the ticks between,
        smoothed over about 4 ticks; with old readings over `smooth` samples (a
        fill's 4: its closing point is noise-bound; a vent's 2: it is short)."""
        a = self.age_ticks[i]
        k = self.since_fresh[i] + 1
        fresh = a <= self.last_age[i]
        self.last_age[i] = a
        r = self.rate_pa[i]
        if not fresh:
            if k < 255:
                self.since_fresh[i] = k
            return r
        self.since_fresh[i] = 0
        if self.n_fresh[i] < 255:
            self.n_fresh[i] += 1
        d = (p - self.prev_pa[i]) // k
        self.prev_pa[i] = p
        r += (d - r) // (4 if k == 1 else smooth)
        self.rate_pa[i] = r
        return r

    def _aim(self, i, p):
        """Where a moving vent's reading will be when its valve has closed: near
        atmosphere, its rate carried `vent_lead_ticks` ahead, and as many ticks
        more as the reading is old. With old readings a move that begins inside
        the window is a pulse (_pulse_from)."""
        r = self._track(i, p, 2)
        a = self.age_ticks[i]
        if a:
            t = self.pulse[i]
            if t:
                # the move began near atmosphere: no rate to aim with before the
                # chamber is there (its first samples predate the valve), so a pulse
                # (it opens whatever the last reading's noise), then settle, look again
                if not (self.open_in[i] or self.open_out[i]):
                    return -1 if self.mode[i] == PRESSURIZE else 1
                self.pulse[i] = t - 1
                return p if t > 1 else 0
            # the reading moves a*r while it ages and as much between samples: aim
            # from anywhere, half the band short of atmosphere (the aim's error is
            # a sample's noise and its rate's times the age: stop on this side)
            p += (self.vent_lead_ticks + a) * r
            return p - (self.vent_band_pa >> 1) if self.mode[i] == DEPRESSURIZE \
                else p + (self.vent_band_pa >> 1)
        if -_AIM_WINDOW_PA <= p <= _AIM_WINDOW_PA:
            return p + self.vent_lead_ticks * r
        return p

    def _settle(self, i, p, age):
        """A vent with its valves closed: average a few readings sampled after its
        valves closed, then end it inside the band or aim again (the time limit
        still runs from the vent's start)."""
        self.open_in[i] = 0
        self.open_out[i] = 0
        n = self.settle_n[i]
        if n < 255:
            n += 1
            self.settle_n[i] = n
        fresh = age <= self.last_age[i]
        self.last_age[i] = age
        if n <= _SETTLE_SKIP + age:            # sampled while the valves were closing
            return
        if age:
            # a board that samples each channel every few ticks: its fresh samples
            if not fresh:
                return
            end = _SETTLE_FRESH
        else:
            end = _SETTLE_TICKS - _SETTLE_SKIP
        self.settle_sum_pa[i] += p
        k = self.settle_k[i] + 1
        self.settle_k[i] = k
        if k < end:
            return
        mean = self.settle_sum_pa[i] // k
        t = self.pulse_len[i]
        if t:                                  # what the last pulse moved per tick
            # (averaged with what was known: a mean is a few noisy samples)
            moved = self.pulse_from_pa[i] - mean
            if self.pulse_from_pa[i] > 0:
                if moved > 0:
                    r = self.pulse_down_pa[i]
                    self.pulse_down_pa[i] = (r + moved // t) >> 1 if r else moved // t
            elif moved < 0:
                r = self.pulse_up_pa[i]
                self.pulse_up_pa[i] = (r - moved // t) >> 1 if r else -moved // t
        band = self.vent_band_pa
        m = mean if mean > 0 else -mean
        r = self.pulse_down_pa[i] if mean > 0 else self.pulse_up_pa[i]
        if m <= band or (m <= 2 * band and m < r >> 1):
            # in the band, or (old readings) nearer atmosphere than half of what the
            # shortest pulse, one tick, moves: a slow tick's pulse steps over the band,
            # and one more would end no nearer (the band scales with the tick's move)
            self.venting[i] = 0
            self.mode[i] = OFF
            return
        self.mode[i] = DEPRESSURIZE if mean > 0 else PRESSURIZE
        self.desired_pa[i] = 0
        self.venting[i] = _MOVING
        self._track_from(i, p)
        self._pulse_from(i, mean)

    def _move_rate(self, i):
        """A vent's move has ended on old readings: its rate near atmosphere, per
        tick, is what a pulse that way moves per tick."""
        r = self.rate_pa[i]
        if self.mode[i] == DEPRESSURIZE:
            if r < 0:
                self.pulse_down_pa[i] = -r
        elif r > 0:
            self.pulse_up_pa[i] = r

    def _pulse_from(self, i, p):
        """Old readings, a vent's move toward atmosphere from reading p near it: a
        pulse as long as the last one's move per tick says the way to atmosphere
        takes (one tick before any was measured)."""
        self.pulse[i] = 0
        self.pulse_len[i] = 0
        if not self.age_ticks[i] or not -_AIM_WINDOW_PA <= p <= _AIM_WINDOW_PA:
            return
        r = self.pulse_down_pa[i] if p > 0 else self.pulse_up_pa[i]
        m = p if p > 0 else -p
        t = (m + (r >> 1)) // r if r > 0 else 1        # to atmosphere, rounded
        t = 1 if t < 1 else (_PULSE_MAX if t > _PULSE_MAX else t)
        self.pulse[i] = t
        self.pulse_len[i] = t
        self.pulse_from_pa[i] = p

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

    def end_batch(self):
        """The end of commands given as a batch (``batch = 1`` before them): the
        actuator buffers from the open paths once, if a command closed one, rather than
        at each (_outputs follows the open paths alone, so the buffers end the same)."""
        due = self.batch == 2
        self.batch = 0
        if due:
            self._outputs()

    def all_off(self):
        self.batch = 1                # (every channel off, the buffers written once)
        for i in range(self.n):
            self.off(i)
        self.batch = 0
        self._outputs()

