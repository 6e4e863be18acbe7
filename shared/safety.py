"""Safety: command checks with reason codes, and the per-tick pressure safety.

Bad commands are refused with a reason and change nothing. Each tick, before the
controller runs, for every chamber (whatever its fault state):

* over the limit: a plausible reading above the channel's limit latches OVER_LIMIT,
  vents the chamber through its vacuum path (a distrusted reading: a relief, below),
  and every pressure pump with a path to it stays off while it reads above the limit
  or its fault is latched;
* a relief: a chamber whose reading rises above atmosphere with no fill path and no
  fill pump of the board's on it (shut for lead_s: a pump that runs with its pin low
  behind a fill valve stuck open), or rises past its bound shut, or reads over its
  limit distrusted, may really be pressurized: SENSOR latches, the gait ends, and its
  vacuum path stays open, its fill pump off and the other vents on its vacuum pump
  shut until its reading is back at atmosphere (venting only lowers pressure);
* the fill bound: the board cannot see a chamber whose sensor does not follow, so
  it bounds the pressure the chamber can have reached since its last trusted reading
  (a reading that moved with an open path, or one above the bound): while its fill
  path is open (and once its sensor is distrusted, whenever its pump runs, whatever
  its valve is told: a valve can stick open), the bound rises at the calibrated
  worst-case fill rate, falling linearly with the
  bound to nothing at the pump's stall. When the bound, carried ``lead_s`` ahead,
  reaches the limit, the channel's fill path stays shut; a reading that lags the
  bound, and rose short of the bound's rise in this fill, by more than three follow
  steps is then distrusted (SENSOR), and a
  distrusted chamber's pump stays off (``trip``). A closed chamber's bound follows a
  reading below it down no faster than a closed chamber leaks; a path's follow steps
  lower it to the reading plus what it stood above the reading as the path opened
  (``fc_pa``, ``vc_pa``: an offset that walked in unseen keeps the fill's budget);
* an implausible reading (the HAL's INVALID_PA, a rail, or beyond the physical range)
  latches SENSOR and closes the channel;
* readings that break the pneumatics latch SENSOR (and end a gait): a closed chamber
  whose reading rises past its bound (sensors swapped, or a valve stuck open); a
  filling one that rises faster than its bound can (a faster chamber's reading); a
  fill that rises slower than its share of its pump fills a chamber
  (``fill_min_kpa_s``: a gain too low, or the air going to a closed chamber whose
  valve sticks open behind a sensor that does not show it: every closed chamber on
  that pump then may be at its limit); a reading below the chamber's lower bound (a
  closed or filling chamber loses air no faster than it leaks: an offset); a closed
  chamber whose mean reading falls, window on window, faster than any chamber leaks
  (a drift), or, summed hold on hold, by more than 3 % of the reading (a gain that
  drifts slowly: the hold ledger, dq_q); a fill that opens on a shut chamber read well below its floor (the
  reading stepped down with no vacuum path open: a gain that dropped, sag_pa).

Each tick counts at least the firmware's period (``tick_us``) and a closed chamber's
leak at most a few periods a tick, whatever the clock says (it may stop, run slow or
jump). The leak time constant is the calibration's ``leak_tau_s``.

``trip`` is set while a chamber is, or may be, at its limit (the core ends a gait).
A SENSOR fault clears only on evidence: the reading has been seen to move with an open path since
the fault (a VENT runs a faulted channel's vacuum path as a probe), never on request;
a clear does not reset the bound. A zero that was out of the sensor's tolerance at
boot (ZERO_OUT_OF_RANGE) clears only with the next boot's good zero.
"""
from ._compat import byte_array, const, int_array
from .ticks import ticks_diff

# The HAL returns this for a reading it could not make (bus error, rail, NaN).
INVALID_PA = const(-(1 << 29))

OK = const(0)
BAD_CHANNEL = const(1)
BAD_MODE = const(2)
OUT_OF_RANGE = const(3)
FAULTED = const(4)
BAD_GAIT = const(5)
UNREACHABLE = const(6)
NOT_A_NUMBER = const(7)
FAULT_PERSISTS = const(8)
BAD_MESSAGE = const(9)
BAD_VERSION = const(10)
INTERNAL = const(11)
STOPPING = const(12)
LOOP_FAULT = const(13)
NOT_OWNER = const(14)    # the command's session does not own the board (sorx.firmware)
UNPROVEN = const(15)     # a sensor fault's clear before its reading moved again
MEASURING = const(16)    # a gait in measure mode (sorx.core.Core.measure)
UNWALKABLE = const(17)   # a walk or turn at a height outside the walkable range (sorx.core)
REASONS = ("ok", "bad_channel", "bad_mode", "out_of_range", "faulted", "bad_gait",
           "unreachable", "not_a_number", "fault_persists", "bad_message", "bad_version",
           "internal_error", "stopping", "loop_fault", "not_owner", "sensor_unproven",
           "measuring", "unwalkable")

FAULT_NONE = const(0)
FAULT_OVER_LIMIT = const(1)
FAULT_SENSOR = const(2)
FAULT_ZERO = const(3)         # the boot zero was out of the sensor's tolerance
FAULT_NAMES = ("none", "over_limit", "sensor", "zero_out_of_range")
_TICKS_HALF = const(0x20000000)  # (sorx.ticks': the wrap, inlined)
_LONG_US = const(1000000)     # a tick gap this long with a pump on exhausts the bound
_DTS_LAST = const(7)          # the last 8 ticks' lengths (dts): a ring's index, not a counter
# A closed chamber loses its gauge pressure no faster than exp(-t / leak_tau_s) (the
# calibration's, at least the twin's 60 s): the bound may fall only as the tightest
# chamber would. A bound that falls faster than the chamber (it fell 1 kPa/s, the
# twin's chamber at 30 kPa 0.5) is no bound: a sensor dropped to 0 beside a closed
# chamber handed the next fill the budget of an empty one (39-41 kPa true,
# tools/redteam/attacks.py drop)
_LEAK_MAX_MS = const(1000000)  # (el_ms * 1000 stays a small int)
# a tick counts for at most this many periods of leak: a clock that jumps forward
# (30 s between two ticks) gives a closed chamber's bound no leak it did not have
_LEAK_TICKS = const(4)
_COUNT_MASK = const(0xFFFFFFF)


_NO_LOW = const(-(1 << 28))    # no lower bound known
# a relief's reading over the limit must move two follow steps within this long of
# its vacuum path (a chamber there empties through it at tens of kPa/s, or a pump the
# board does not run fills it): one that does not is not the chamber's (a sensor
# stuck high), and the relief pauses, the channel closed and its fill pump still blocked
# (the vacuum pump would otherwise run on, emptying the chamber to its floor: -59
# kPa on the twin)
_RELIEF_PROOF_US = const(300000)
# ... and a reading that stands still within this over that window is frozen (a
# chamber's reading moves with its noise, 0.1-0.6 kPa one sigma on the twin, and with
# its air); one that moves more, short of two follow steps, keeps its path open
_RELIEF_STILL_PA = const(100)
# a reading that stands still bit for bit (a sensor frozen, or an input stuck at a
# constant) does not watch its chamber, as a lost one does not: a closed chamber's
# reading that has not changed for as long as its pump's worst fill (fill_kpa_s) would
# take the chamber from it to two follow steps under the limit, lead_s counted (the
# valves' delay, the reading's age), and at least _STILL_TICKS ticks (5 fresh readings
# on the Pico's schedule: a healthy one with 0.1 kPa of noise on a 12-bit ADC stood
# up to 19 ticks, in 15 s of holds and walks; at 12 the probes of a healthy ch7 held
# at 33 kPa for 60 s left it at 26.9 kPa true), is probed: its vacuum path opens (no
# fault, the gait goes on) until the reading changes (a live sensor: the channel
# resumes what it did), for onset_s and lead_s at most; one that still stands is not
# the chamber's, and the chamber is relieved blind (see still)
_STILL_TICKS = const(20)
# ... once its sensor has been seen to move with its noise, shut, this many times since
# power-on (nz_n: a twin's sensor at rest within 0.1 s; at 8, 0.35 s, a sensor frozen
# 0.2 s after power-on behind a pump running with its pin low went unprobed: 69.0 kPa
# true, attacks12.py person_sweep 60 0 seed 7), or distrusted with a reading that has
# not changed since the board's first _STILL_BOOT ticks (a constant from power-on read
# below its chamber's lower bound: seeds 16, 39 and 45, 67.8-69.0 kPa true); one that
# has not may have none (a test's fake, a bench's constant: probing every distrusted
# constant probed the MicroPython leak-bound test's ch5 too, past its fuel budget)
_STILL_NZ = const(2)
_STILL_BOOT = const(64)
_SENT_RAN = const(255)         # (sent: its pump ran with its pin low)
_RELIEF_PROVEN = const(1 << 28)    # (relief_us: the reading fell with the path)
_RELIEF_DISPROVED = const(1 << 29)  # (relief_us: it did not; paused)
# a closed chamber above atmosphere: the mean reading of one window of _HOLD_W ticks
# may fall below the window before it no more than the fastest leak and _HOLD_PA
# (the means' noise: 0.4 kPa a reading is 0.05 kPa on the difference), times the
# square root of _HOLD_W over the fresh readings in the window (a board that samples
# a channel every 4th tick, its age_ticks: 500 Pa); a sensor that drifts down while
# the chamber holds shows there
_HOLD_SKIP = const(5)          # ticks after the paths close (the valves' delay)
_HOLD_W = const(128)
_HOLD_PA = const(250)
_HOLD_MIN_PA = const(5000)     # below it the leak's share is too small to matter
_HOLD_LOW_PA = const(1000)     # a window's mean, less this, bounds the chamber below
# the windows' time as their ticks took it (hold_ta, hold_tb: the leak counts over the
# time the window spanned, not its ticks at the last one's length: a 10 ms tick judging
# windows with 40 ms ticks among them allowed a healthy chamber 57 % of its leak,
# tools/redteam/attacks6.py healthy 20 0 3 4: 5 of 20 robots faulted); a window
# longer than this (ticks of 39 ms on average, or a gap) is not judged
_HOLD_MAX_MS = const(5000)
_SINK_TICKS = const(8)         # lead_s at 100 Hz (see sink_n)
_LOW_WAIT = const(5)           # ticks after a vacuum path closes (its valves' delay),
                               # then a fresh reading (age_ticks), not one taken before
# No chamber's air leaves faster than _FALL_PA_MS (250 kPa/s: the twin's fastest vent,
# a one-leg chamber from 33 kPa on its vacuum pump alone, is 152 kPa/s) plus the
# readings' noise (_FALL_NOISE_PA): a reading that falls faster, from its last
# change, is not the chamber's (a step: it would hand the bound, followed by a vent,
# a chamber's emptiness while the chamber still holds air: 43.6 kPa true on ch8
# after its reading jumped to -30 kPa mid-walk, tests/test_redteam.py)
_FALL_PA_MS = const(250)
_FALL_NOISE_PA = const(3000)
_FALL_MAX_MS = const(200)      # (beyond it any fall is possible: no judgement)
_ROWS = const(16)              # a rate table's rows at most (sorx.calibration's)
# a shut chamber's rest (Safety.rest_pa) moves at most this much a tick: faster than
# any chamber leaks (36 kPa over 60 s: 6 Pa a 10 ms tick), slower than the noise and
# far slower than a pump fills (one that runs with its pin low: hundreds a tick)
_REST_FALL_PA = const(20)
_NO_MIN = const(1 << 28)
_CARRY_FAULT_PA = const(9000)   # (a fill's carry this large at its shut: SENSOR)
_TAIL_TICKS = const(16)         # a vent's reading lags its chamber this long after (vq_pa)
_VL_DT_US = const(100000)      # a longer tick loses a vent's bound from below (see vl_pa)
_SAG_TICKS = const(16)         # (see sag_pa: 4 fresh readings on the Pico's schedule)
_NOISE_STEP_PA = const(1500)   # (see step_pa)
_VL_CK_TICKS = const(8)        # (see vl_ck)
_EMA_SETTLE = const(4)         # (see ema_pa)
_EMA_NOISE = const(4)          # (see nz_pa)
_NZ_CHANGES = const(32)
_EMA_MIN_PA = const(1000)      # (see _ema_step)
_NZ_QUIET_PA = const(300)       # (see win_c: nz_pa of 0.27 kPa of noise, one sigma)
_SPIN_ONE = const(1024)        # a pump at its full flow (see sp_q)
_VALVE_S = 0.04                # a calibration's sensor_check.valve_s if it has none
_FL_LEAD_PA = const(500)       # the fill ledger's lead (see fl_l)
_DQ_ONE = const(16384)          # the hold ledger's unit: the whole reading (see dq_q)
_DQ_CLAMP_PA = const(16000)     # (a window's excess counted at most: a small int)
_DQ_BIAS = const(3)             # (see dq_q)
_DQ_FAULT = const(491)          # 3 % of the reading: SENSOR (see dl_q)
_DQ_FLOOR_PA = const(25000)     # (see _hold's ledger term)


def _share_pa(v, q):
    # q (of _DQ_ONE, the hold ledger's unit) of reading v (Pa, above atmosphere).
    return (v >> 4) * q >> 10


def _columns(tabs, cols):
    # The rows of every table in tabs, one table after another, as `cols` int arrays
    # (a column each).
    k = 0
    for t in tabs:
        k += len(t)
    out = [int_array(k or 1) for _ in range(cols)]
    k = 0
    for t in tabs:
        for r in t:
            for c in range(cols):
                out[c][k] = r[c]
            k += 1
    return out


def reason_name(code):
    return REASONS[code] if 0 <= code < len(REASONS) else "reason_%d" % code


class Safety:
    def __init__(self, cal, ctrl):
        n = ctrl.n
        self.ctrl = ctrl
        self.min_pa = int_array(n)
        self.max_pa = int_array(n)
        self.fill_pa_ms = int_array(n)
        self.stall_pa = int_array(n)
        self.leak_ms = int_array(n)
        self.min_pa_ms = int_array(n)       # the slowest fill alone on its pump, Pa/ms
        for i in range(n):
            c = cal.channels[i]
            self.min_pa[i] = c.min_pa
            self.max_pa[i] = c.max_pa
            self.fill_pa_ms[i] = c.fill_pa_ms
            self.stall_pa[i] = c.stall_pa
            self.leak_ms[i] = getattr(c, "leak_tau_ms", 60000)
            self.min_pa_ms[i] = getattr(c, "fill_min_pa_ms", 0)
        # the slowest fill that times a sentinel's watch (see still_t): the
        # calibration's, kept in measure mode too (which zeroes min_pa_ms: a measure
        # session's frozen reading had no sentinel, its blind relief's vacuum path open
        # to the vacuum's floor, -59.7 kPa true, attacks13.py case13 3096 0 any any any
        # 0 0 0 1); a slower pump than it shows later to a sentinel that watches on
        self.sw_pa_ms = int_array(n)
        for i in range(n):
            self.sw_pa_ms[i] = self.min_pa_ms[i]
        # the tube's drop (sorx.calibration's tube_drop_kpa): a reading stands up to
        # this above its chamber while its pump fills it alone from atmosphere, less
        # as the flow falls with the pressure and by the pump's share (drop_at)
        self.drop_pa = int_array(n)
        self.any_drop = 0
        for i in range(n):
            self.drop_pa[i] = getattr(cal.channels[i], "drop_pa", 0)
            if self.drop_pa[i]:
                self.any_drop = 1
        # each fill pump's spin-up (sorx.calibration's spinup_s, the least of its
        # channels'): while it spins up from rest the slowest fill's check asks the
        # share of its rate the pump has reached (sp_q, of _SPIN_ONE), which grows
        # 1 - exp(-t / spinup_s) from the tick its pin went on
        np_ = len(ctrl.blocked)
        self.sp_tau = int_array(np_)
        self.sp_q = int_array(np_)
        self.any_spin = 0
        for i in range(n):
            t = getattr(cal.channels[i], "spinup_us", 0)
            j = ctrl.pump_in[i]
            if t and (not self.sp_tau[j] or t < self.sp_tau[j]):
                self.sp_tau[j] = t
                self.any_spin = 1
        for j in range(np_):
            self.sp_q[j] = _SPIN_ONE
        # the calibration's rate tables (sorx.calibration: vent_kpa_s, fill_below_kpa_s):
        # the vacuum path's slowest and fastest, the fill's slowest below atmosphere,
        # Pa per ms at each row's pressure (Pa), linear between
        # (each distinct table once: the channels of a part share theirs)
        self.vt_n = byte_array(n)
        self.vt_b = byte_array(n)           # where channel i's rows start
        self.fb_n = byte_array(n)
        self.fb_b = byte_array(n)
        self.vt_q = byte_array(n)           # (_rate: the row its last look found)
        self.fb_q = byte_array(n)
        vt = []
        fb = []
        for i in range(n):
            c = cal.channels[i]
            for rows, tabs, cnt, base in (
                    (getattr(c, "vent_rows", None), vt, self.vt_n, self.vt_b),
                    (getattr(c, "fill_below_rows", None), fb, self.fb_n, self.fb_b)):
                if not rows:
                    continue
                if len(rows) > _ROWS:
                    raise ValueError("channel %d: a rate table has more than %d rows"
                                     % (i + 1, _ROWS))
                b = 0
                for t in tabs:
                    if t is rows:
                        break
                    b += len(t)
                else:
                    tabs.append(rows)
                cnt[i] = len(rows)
                base[i] = b
        self._cal = cal
        self._vt_n0 = bytes(self.vt_n)      # (the tables' rows, measure mode off)
        self._fb_n0 = bytes(self.fb_n)
        self.measuring = 0                  # measure mode (set_measure)
        self.time_bound = 0                 # ... its bound from time alone (set_measure)
        self.vt_p, self.vt_lo, self.vt_hi = _columns(vt, 3)
        self.fb_p, self.fb_lo = _columns(fb, 2)
        self.plausible_lo_pa = int(round(cal.plausible_kpa[0] * 1000))
        self.plausible_hi_pa = int(round(cal.plausible_kpa[1] * 1000))
        # the floor bound (see _floor_step): a distrusted chamber's bound from below,
        # its range's floor, the vacuum path closed at it (fl_shut) and the reading
        # then (fl_at: a pump the board does not run shows as its rise)
        self.fl_pa = int_array(n)
        self.fl_min = int_array(n)
        self.fl_shut = byte_array(n)
        self.fl_at = int_array(n)
        self.any_fl = 0                     # (a floor bound on some channel)
        for i in range(n):
            self.fl_pa[i] = _NO_LOW
            self.fl_min[i] = int(round(getattr(cal.channels[i], "min_kpa", -20.0) * 1000))
        # the tick's one range test also catches INVALID_PA: the calibration keeps
        # the plausible range above -102 kPa, far above it
        # (and below it Algorithm 1 sees no reading: a fill closes, a vacuum path holds)
        ctrl.lost_pa = self.plausible_lo_pa
        self.fault = byte_array(n)
        self.lead_us = int(round(cal.lead_s * 1e6))
        # how long after a path opens its reading may wait before it moves at the
        # slowest rate: the valves' delay, the pump's spin-up, the reading's worst age
        self.onset_us = int(round(getattr(cal, "onset_s", cal.lead_s) * 1e6))
        self.ramp_ms = (self.onset_us - self.lead_us) // 1000
        if self.ramp_ms < 1:
            self.ramp_ms = 1                    # (the slowest rate at once, from lead_s)
        self.follow_pa = int(round(cal.follow_kpa * 1000))
        # a reading this far below the bound when the bound runs out did not follow
        # (an old one: as much more as the bound rises while it ages)
        # the checks that judge a reading against its own noise (the lag below, a shut
        # chamber's rise and floor, _shut) count in follow steps of at least
        # _NOISE_STEP_PA: a reading's noise and its lag on the board's schedule do not
        # shrink with follow_kpa (at its floor of 1.0 kPa, with lead_s and
        # fill_stall_kpa at theirs, 5 of 40 healthy twins latched a false fault:
        # tools/redteam/attacks6.py cal_healthy floors)
        self.step_pa = self.follow_pa if self.follow_pa > _NOISE_STEP_PA else _NOISE_STEP_PA
        self.lag_pa = 3 * self.step_pa
        # a closed chamber cannot rise: a reading this far above its bound, its fill
        # path shut, is some other chamber's (sensors swapped) or a valve stuck open;
        # the margin holds the valves' delay (a closed path still fills lead_s) and noise
        self.rise_pa = int_array(n)
        # the bound but for a closed chamber's reading pulling it up: what that
        # reading may not pass by rise_pa
        self.closed_pa = int_array(n)
        # a fill alone on its pump rises at least at min_pa_ms, falling linearly to
        # nothing at the stall (below atmosphere: fill_below_kpa_s): from where its
        # reading stood when the path opened (win_pa), lead_s on (the valves' and
        # pump's delay and the reading's worst age, win_us counts it), it must have
        # risen win_min_pa (a reading that rises too slowly reads low, a wrong gain;
        # one that starts late, or lags, is older than lead_s allows the bound)
        self.win_on = byte_array(n)
        self.win_n = byte_array(n)          # the open paths on its pump when it began
        self.win_pa = int_array(n)
        self.win_min_pa = int_array(n)
        self.win_us = int_array(n)
        # the open paths on its pump changed while its window ran: the window goes on
        # (a fresh one each time would hand the reading two follow steps and lead_s
        # unchecked as often as a gait opens and closes its pump's other paths: a
        # gain of 0.79 on ch8 walking, 38.7 kPa true), at the slower of the two
        # shares for lead_s (the valves' delay)
        self.win_sh = byte_array(n)
        self.win_sh_us = int_array(n)
        # the fill ledger: fills told up in short steps, judged whole. From the reading
        # as a fill opens (fl_v0) to the reading as the next opens, a chamber closed
        # between but for its leak (leak_tau_s, the fastest) rose at least its slowest
        # fill over the time its path was open less the valves' delay (fl_req,
        # valve_s: the window's lead_s also holds the reading's worst age, which two
        # readings of a held chamber do not need); as the reading shows it while the
        # fill runs. Fills closer than fl_gap_us are one; a fill from below atmosphere,
        # within fl_gap_us of a vacuum path, or whose pump's share changes is not
        # judged (the window judges those). The lead left (fl_l, from _FL_LEAD_PA,
        # never above it) goes from fill to fill, the readings telescoping: below
        # twice the readings' noise under 0 (nz_pa: two readings) the reading
        # rose slower than the chamber can, a gain too low. A 3-5 kPa fill on 30-40 ms ticks lasts 3-4
        # ticks, of which the window judges one or none: a gain of 0.75-0.8 told up in
        # such steps reached 41.6 kPa true with no fault without it
        # (tools/redteam/stairs_ticks.py 1357 0.8,0.75 3,5; docs/firmware-safety.md)
        self.valve_us = int(round(getattr(cal, "valve_s", _VALVE_S) * 1e6))
        if self.valve_us > self.lead_us:
            self.valve_us = self.lead_us
        self.fl_gap_us = 4 * self.lead_us
        self.fl_l0 = _FL_LEAD_PA
        self.fl_on = byte_array(n)          # 1 open and judged, 2 closed since
        self.fl_n = byte_array(n)           # the open paths on its pump
        self.fl_v0 = int_array(n)
        self.fl_req = int_array(n)
        self.fl_us = int_array(n)           # open this long (closed: the close's time)
        self.fl_l = int_array(n)
        self.fl_vt = int_array(n)           # its vacuum path's last tick open
        for i in range(n):
            self.fl_l[i] = self.fl_l0
        # the reading's lead over the slowest fill where the last window stood (at most
        # its two follow steps, in 16 Pa units): the next fill's window starts from it,
        # not from a fresh two steps, until a vacuum path takes the reading back to
        # atmosphere. A gain of 0.7 told 33 kPa in 5 kPa steps lagged the slowest fill
        # by 1-3 kPa a fill, each short fill judged afresh: 46.4 kPa true with no fault
        # (tools/redteam/attacks10.py staircase 1 0.7 5; the extension test's 4 kPa
        # grid, STAND height steps). It is one reading's lead, clipped at the two steps
        # above and kept wherever the noise took it below, so a noisy sensor's short
        # top-ups (three window ticks, too short to show the lead they gain) walked it
        # down fill by fill: the noise beyond a quiet sensor's (nz_pa above
        # _NZ_QUIET_PA, twice) is added to it. At 0.4 kPa of noise (the twin's profile
        # `first`) healthy extension tests latched SENSOR (red team 11: 2 of 16, 0 of 16
        # with it); a quiet sensor's carry is as it was (tools/redteam/attacks10.py
        # check10: the same 13 figures)
        self.win_c0 = (2 * self.follow_pa) >> 4 if self.follow_pa < 2040 else 255
        self.win_c = byte_array(n)
        for i in range(n):
            self.win_c[i] = self.win_c0
        # the last window's reading as it shows the chamber (the reading plus the
        # slowest fill over its age), kept past the fill's close (win_us then holds
        # the close's time): the next fill's opening reading stands below it by at
        # most the chamber's fastest leak since, else the reading fell while the
        # chamber was closed (a gain that drifts between steps) and that fall is
        # taken from the lead carried (win_c); a vacuum path forgets it (_NO_LOW)
        self.win_e = int_array(n)
        for i in range(n):
            self.win_e[i] = _NO_LOW
        # the most its reading fell short of the window's slowest rise (win_min_pa
        # less the rise, from -2 follow steps): a reading that lags its chamber
        # (a half-blocked port) falls short as the fill starts, by less than the
        # check allows, and then trails the chamber by as much and more; the bound
        # stands that far, less a follow step (the noise), above the reading while
        # the window runs (lag 0.2 s on a fill at half pump 2: 38.7 kPa true at the
        # shut on the reading, tools/redteam/attacks8.py lag_stuck_shared_sweep)
        self.win_lag_pa = int_array(n)
        # the same for a vacuum path (vent_kpa_s): from vw_pa, the reading must have
        # fallen at least vw_min_pa (from lead_s on) and at most vw_max_pa: faster,
        # it drifts down while the chamber vents (the vent would hand the bound an
        # empty chamber that still holds air); slower, it reads low or lags
        self.vw_on = byte_array(n)
        self.vw_n = byte_array(n)
        self.vw_pa = int_array(n)
        self.vw_min_pa = int_array(n)
        self.vw_max_pa = int_array(n)
        self.vw_max2_pa = int_array(n)      # (the fastest again, from onset_s on)
        self.vw_us = int_array(n)
        # the slowest vent's fall since the reading last changed (from lead_s on): a
        # reading that stands bit for bit while the chamber must have fallen a noise
        # step is not the chamber's (frozen mid-vent: the vent ran on to -21.8 kPa true
        # before the slowest-fall check, attacks14.py one freeze 7 0 walk 4.25)
        self.vs_pa = int_array(n)
        self.vgrow = byte_array(n)          # its vacuum path was open last tick
        # a lower bound on a vented chamber's true pressure: a vacuum path takes a
        # chamber down no faster than its fastest rate (vent_kpa_s at the bound's
        # pressure, by its share of the pump), from the tick the path opened, no lead
        # (the valves' delay only makes the chamber later) and on for _LOW_WAIT ticks
        # after it closes, from where the chamber stood before it opened (low_pa, or
        # the reading, less its noise). A reading more than two follow steps below it
        # is not the chamber's: an offset that comes in as the path opens hid inside
        # vw_max's lead (lead_s at the fastest, 8-12 kPa) and the vent's follow steps
        # handed the next fill a chamber 10 kPa below its air (41.1 kPa true,
        # tests/test_redteam.py). _NO_LOW: not known.
        self.vl_pa = int_array(n)
        self.vl_n = byte_array(n)           # the share it falls by (0: from the next tick)
        self.vl_sh = byte_array(n)          # ticks left before a smaller share counts
        # how far the reading ended below that bound (at most the check's two follow
        # steps): the next fills' bound carries it over the reading (see after_update)
        self.vl_up = int_array(n)
        # the bound from below counts from the path's opening, at the fastest vent rate,
        # which lies above a chamber's own (1.2-1.3 times the twin's): over a long vent
        # it falls kPa below the chamber, room for an offset that walks in late in the
        # vent at a rate of its own (ch2 held at 30 kPa, VENT, -8 kPa at 30 kPa/s from
        # 0.72 s: 40.4 kPa true at the next 33 kPa command, tools/redteam/offset_search.py
        # 100 0 vent, seed 29). So it also counts from each fresh reading past lead_s,
        # every _VL_CK_TICKS ticks (vl_ck: the ticks since the last): a reading that falls
        # faster than the fastest vent over any such stretch is not the chamber's
        self.vl_ck = byte_array(n)
        # the ticks the path has been open (at most 255): a reading older than that shows
        # the chamber before the path opened, where it stood at the bound's start, not a
        # vent's fall higher (a reading 4 ticks old behind a 40 ms tick as a vent opened:
        # the bound rose 6 ticks' fall above its start, past a healthy reading:
        # tools/redteam/attacks6.py healthy 20 0 3 4, seed 8)
        self.vl_k = byte_array(n)
        # a fill's readings lag its chamber (up to age_ticks and the valves' delay:
        # 3 kPa at the end of a fill to 30 kPa), so the lower bound they raise ends
        # that far below it; the first fresh reading _LOW_WAIT ticks after the fill
        # closes, less a follow step, raises it (where a vent's bound starts)
        self.fl_wait = byte_array(n)
        for i in range(n):
            self.vl_pa[i] = _NO_LOW
        self.pump_fills = byte_array(len(ctrl.blocked))   # open fill paths per pump
        self.pump_vents = byte_array(len(ctrl.blocked))   # open vacuum paths per pump
        # a closed chamber on the pump reads rising: its valve may be stuck open and
        # share the pump (the fill is not alone)
        self.pump_rising = byte_array(len(ctrl.blocked))
        # a lower bound on each chamber's true pressure: a closed or filling chamber
        # cannot fall faster than it leaks, so a reading far below it is not the
        # chamber's (an offset or a step). Unknown (NO_LOW) while a vacuum path may
        # be acting; _LOW_WAIT ticks after it closes, the reading (less a follow
        # step) is the bound; a reading that follows a fill raises it
        self.low_pa = int_array(n)
        self.low_wait = byte_array(n)
        # the reading and the bound where the fill began (or its last follow step):
        # "the reading did not follow" is the reading's rise short of the bound's rise
        # in this fill by three follow steps, not its lag behind a bound that rose in
        # fills before. A chamber held near its limit tops up in fills too short to
        # move its reading a follow step (the bound rises at the pump's worst rate
        # alone, the chamber slower near its limit and on a shared pump, and a closed
        # chamber's bound falls only as fast as it leaks): top-up on top-up the bound
        # reached its shut point 5 kPa above a healthy reading and each one-tick fill
        # there latched a false fault (ch7 told 33 kPa and held: FAULT_SENSOR within
        # 60 s, tests/test_redteam.py). The bound itself still shuts the fill.
        self.fo_pa = int_array(n)
        self.fo_hi = int_array(n)
        # A chamber filling beside others on its pump gets its share of it (the bound's
        # rise over the fills open on the pump, as the slowest fill's window counts),
        # so the verdict weighs its reading against that: fo_hi rises by the rest, and
        # fx_pa sums the rest since the last follow step (the bound's slack above the
        # reading, which a top-up's carry does not count as a gap). Four channels on
        # pump 2 told 33 kPa at once: a healthy reading lagged the bound's unshared
        # rise by 5 kPa and latched SENSOR (tools/redteam/attacks7.py four_fill_sweep:
        # 15 of 15). The shut keeps the unshared bound. So too for a pump that spins up
        # from rest (spinup_s): the rest beyond the share of its flow it has reached
        # (sp_q). STAND raised 2 mm a step on pumps spinning up 0.25-0.3 s, spinup_s at
        # theirs: short top-ups' carry passed _CARRY_FAULT_PA and latched SENSOR on a
        # healthy chamber (tools/redteam/attacks11.py healthy_cal 0.25,0.3 0 0-5 default
        # stand_steps: 6 of 12, 0 with it); with spinup_s 0 nothing changes.
        self.fx_pa = int_array(n)
        # how far the bound stood above the reading as the fill opened, grown past where
        # the last follow step left it (cq_pa) only by a new gap: the fill's follow
        # steps lower the bound to the reading plus this, never to the reading alone
        self.fc_pa = int_array(n)
        # the same for a vent (vc_pa), its follow steps lowering the bound to the
        # reading plus this; but no lower than where the slowest vent takes the bound
        # from where it stood as the path opened (vp_pa, from lead_s on: vp_us), the
        # chamber's own air leaving: what a vent proves whatever its reading shows
        self.vc_pa = int_array(n)
        self.vp_pa = int_array(n)
        self.vp_us = int_array(n)
        # where the chamber's own vent takes it from the reading as the path opened
        # (vn_pa: the middle of vent_kpa_s's band, the rate its rows stand for, from the
        # opening, no lead): a follow step's reading above atmosphere more than a noise
        # step below it fell faster than the chamber empties, and the bound carries
        # the rest (or its carry, if more: a chamber that vents faster than the middle,
        # a smaller one, would otherwise ratchet its carry up vent by vent). An
        # offset walking in slower than the fastest vent's excess over the chamber's
        # own (5-6 kPa/s on the two-leg channels) looked like the chamber emptying,
        # and the next fill, its chamber 6 kPa above its reading, rose within the
        # fill's band (ch3 held at 33 kPa, VENT, -6 kPa at 5 kPa/s from 0.42 s: 39.2
        # kPa true at the next 33 kPa command, tools/redteam/offset_search.py 100 0
        # vent, seed 79)
        self.vn_pa = int_array(n)
        for i in range(n):
            self.vn_pa[i] = _NO_LOW         # (a fill opening uses it once: _NO_LOW after)
        # below atmosphere the bound stays at atmosphere, so what a vent carried past it
        # is kept beside the reading (vr_pa: the vent's carry where its last follow
        # step left it), and a fill that opens below atmosphere carries it on beside
        # its reading (fr_pa) as the reading rises through atmosphere
        self.vr_pa = int_array(n)
        self.fr_pa = int_array(n)
        # how far a reading was seen below what its chamber could hold (its lower bound)
        # as it latched SENSOR: the sensor reads at least that low, and every fill after
        # a clear carries it (fc_pa, fr_pa) until the next boot. A reference that
        # stepped read every chamber 4 kPa low; the VENT's probes moved the readings
        # (evidence), a person cleared them, and a 33 kPa command filled ch6 to 38.4
        # kPa true (tools/redteam/offset_search.py 40 0 adc, seed 35). Below its floor
        # (sag_pa) the whole step counts: the step less a follow step, seen at a vacuum
        # rest where a reference's gain cancels part of its offset, let ch1 reach 38.5
        # kPa true at a 33 kPa command (offset_search.py 100 0 adc, seed 56)
        self.gap_pa = int_array(n)
        # the reading at a vent's last follow step and that tick (vq_pa, vq_tick): the
        # reading that goes on falling just after the path shuts lags the chamber
        self.vq_pa = int_array(n)
        self.vq_tick = int_array(n)
        # how far the bound stood above the reading at the last follow step (cq_pa): a
        # fill's carry grows past it only by a gap beyond two follow steps (see fc_pa)
        self.cq_pa = int_array(n)
        # the SENSOR fault latched on a reading the HAL could not make or beyond the
        # physical range (a glitch, not a reading that moved wrong): cleared, the next
        # path's follow steps take its reading again, with no carry (glitch; carry_off)
        self.glitch = byte_array(n)
        self.carry_off = byte_array(n)
        # a fill that opens as a vacuum path closes (a gait's or a person's mode change)
        # starts its follow check from a reading taken before the vacuum's last pull
        # (the valves' delay) and up to 4 ticks old: 2.4 kPa above the chamber, which
        # then had to rise that much more before its reading moved a follow step, and
        # the bound ran out first (FAULT_SENSOR on a healthy ch7, `sorx calibrate
        # extension` driving it away from 33 kPa and back). For its first _SINK_TICKS
        # the check counts from the lowest reading since the fill opened.
        self.sink_n = byte_array(n)
        self.hold_n = int_array(n)          # ticks closed (see _HOLD_W)
        self.hold_a = int_array(n)          # the sums of the two windows' readings
        self.hold_b = int_array(n)
        self.hold_f = int_array(n)          # the fresh readings in the second window
        self.hold_ta = int_array(n)         # the two windows' time, ms (see _HOLD_MAX_MS)
        self.hold_tb = int_array(n)
        # the hold ledger (see _hold): dq_q sums, window on window since the last fill
        # opened, how much faster than the fastest leak the means fell (a fraction of
        # the mean, in 1/_DQ_ONE), less _DQ_BIAS a window; dl_q keeps those sums, fill
        # on fill, never below 0
        self.dq_q = int_array(n)
        self.dl_q = int_array(n)
        self.dq_n = byte_array(n)           # (0: the hold's first pair, not counted)
        for i in range(n):
            self.low_pa[i] = 0     # the twin's chambers start at atmosphere (a board: unproven)
        for i in range(n):
            self.rise_pa[i] = 2 * self.follow_pa + self.fill_pa_ms[i] * self.lead_us // 1000
        self.hi_pa = int_array(n)           # the bound on each chamber's true pressure
        # the bound rises this tick: its fill path was open in the last tick (or, its
        # sensor distrusted, its pump ran)
        self.grow = byte_array(n)
        self.watch = byte_array(n)          # grow, or a fault: never the tick's short path
        # per channel, the bound from which the fill path stays shut: the least h
        # with h + (its rise within lead_s) >= the limit (the rise falls with h)
        self.shut_pa = int_array(n)
        for i in range(n):
            self.shut_pa[i] = self._shut_at(i, ctrl.limit_pa[i])
        # a reading that rose this far with no fill path open is above atmosphere:
        # the chamber may be pressurized (the vent band: below it, nothing to relieve)
        self.relief_pa = ctrl.vent_band_pa
        self.quiet_hi_pa = int_array(n)     # plausible and not over the limit
        for i in range(n):
            self.quiet_hi_pa[i] = min(self.plausible_hi_pa, ctrl.limit_pa[i])
        self.seen_us = int_array(n)         # when each channel's bound was last updated
        self.prev_pa = int_array(n)         # each reading's last different value ...
        self.prev_us = int_array(n)         # ... when it changed to it ...
        self.prev_tick = int_array(n)       # ... at which tick (count)
        self.prev_on = byte_array(n)        # (a valid reading seen since power-on)
        self.pprev_pa = int_array(n)        # (the value before it: see _relieve_lost)
        self.seen_tick = int_array(n)       # ... and at which tick (count)
        self.ticks = 0                      # check_readings calls, wrapped
        # the tick's period (the firmware's): each tick counts at least this long, so
        # that a clock that stops or runs slow does not stop the fill bound (0: none)
        self.tick_us = 0
        self.dt_us = 0
        # the last 8 ticks' lengths (us, newest at dts_k - 1): a reading age_ticks old
        # shows the chamber that long ago in time, a slow tick among them too (_aged)
        self.dts = int_array(8)
        self.dts_k = 0
        self.last_pa = self.hi_pa          # the tick's readings (check_readings')
        self.last_us = 0
        self.any_blocked = 0                # some ctrl.blocked[j] is set
        self.evidence = byte_array(n)       # the reading moved since its sensor fault
        self.probing = byte_array(n)        # a VENT's probe of a faulted sensor runs
        self.over = byte_array(n)           # it read above its limit last tick
        # seen to follow since power-on (a board's HAL that zeroes at boot cannot tell
        # what a chamber holds: until its reading moves with a path, it is unproven)
        self.proven = byte_array(n)
        for i in range(n):
            self.proven[i] = 1
        self.resume_mode = byte_array(n)    # what a proving probe interrupted:
        self.resume_pa = int_array(n)       # mode (3: a vent) and setpoint
        self.trip = 0                       # a fault was latched (the core ends a gait)
        # relief: a chamber that may really be pressurized with no pump of the board's
        # reaching it (see _relieve): its vacuum path held open, its fill pump blocked
        self.relief = byte_array(n)
        self.any_relief = 0
        self.reliefs = 0                    # reliefs begun (a count, wrapped)
        self.relief_us = int_array(n)       # how long it ran, or _RELIEF_PROVEN/DISPROVED
        self.relief_top = int_array(n)      # its highest reading
        self.relief_low = int_array(n)      # and its lowest
        self.blind_us = int_array(n)        # how long its reads have been lost
        # begun on a lost read, no evidence since (2: a reading came since it began,
        # its sensor lives and its reads are rare, a loose connector; or the chamber
        # was closed, not venting, as its reads were lost: its pause is bounded, see
        # _relieve and _relieve_lost)
        self.relief_lost = byte_array(n)
        self.relief_from = int_array(n)     # (its last reading then, and when)
        self.relief_t0 = int_array(n)
        self.blind_max_us = 2 * ctrl.follow_us
        self.shut_by_relief = byte_array(n)  # a vent a relief closed (to go on after)
        # a reading that stands still (see _STILL_TICKS): 1, its probe runs (still_us
        # long, still_mode and still_set what it interrupted); 2, it stood through the
        # probe or through a relief's proof: while it stands at still_pa it is no
        # reading (a relief holds the vacuum path open blind, as for lost reads)
        self.still = byte_array(n)
        self.any_still = 0
        self.still_pa = int_array(n)
        self.still_us = int_array(n)
        self.still_mode = byte_array(n)
        self.still_set = int_array(n)
        # such a relief (still 2) is bounded by the calibrated rates: its vacuum path
        # opens for as long as the slowest vent takes the chamber's own air (the
        # reading before it stood) to where the pump's worst fill over a sentinel's
        # watch leaves it two follow steps under the limit (still_t, us; see _unseen),
        # and then closes once a
        # sentinel has ruled its fill pump out: a trusted, closed chamber on that pump
        # (sent: its index + 1; _SENT_RAN: the pump ran) has its fill valve held open
        # with the pump's pin low, and a pump that runs with its pin low fills it too
        # (its reading two follow steps above its lowest since, sent_lo). The path
        # stays open while no sentinel has watched for sent_t (see _relieve_unseen)
        self.still_t = int_array(n)
        self.sent = byte_array(n)
        self.any_sent = 0
        self.sent_lo = int_array(n)
        self.sent_us = int_array(n)
        # a chamber shut (its paths closed, its fill pump off) for
        # lead_s (the valves' delay and the reading's worst age: no air of the board's
        # can still be reaching it) rests at rest_pa or below; a reading that rises
        # two follow steps above it is a chamber filling from no pump of the board's
        # (one that runs with its pin low behind a valve stuck open) or a reading that
        # lies: either way, above atmosphere, a relief (a probe's vacuum path open, its
        # fill shut, rest_pa is its lowest reading since the probe began: a rise two
        # follow steps above it is a relief too)
        self.shut_us = int_array(n)
        self.rest_pa = int_array(n)
        # the same while its fill pump runs for another channel (ps_us, ps_pa: its paths
        # closed for lead_s, or shut with the pump off before, _shut's rest): a reading
        # 1.5 follow steps above that rest is the pump's air through its fill valve
        # stuck open, or a reading that lags its chamber. A rise of up to rise_pa passed
        # (10.6 kPa on ch5-8) while its reading lagged 0.3 s behind the chamber: a fill
        # then opened 7 kPa above its reading and shut at 41.5 kPa true, or the pump ran
        # on after its shut (tools/redteam/attacks8.py lag_stuck_shared 5 7 0.3 fit 0 0.3,
        # lag_stuck_search 1 3); a healthy one's rose 1.75 kPa at most (walks, turns,
        # teleop, holds: tools/redteam/healthy_pump_rise.py)
        self.ps_us = int_array(n)
        self.ps_pa = int_array(n)
        # its reading's floor (sag_pa: the lowest reading while the valves close, then
        # following the reading both ways, at most _REST_FALL_PA a tick): no vacuum path
        # is open and a closed chamber leaks far slower than that, so a reading that
        # stays 1.5 follow steps below it for _SAG_TICKS ticks, or on which a fill
        # opens, is not the chamber's (a
        # gain that drops while it holds: 25 kPa read as 20.5, and the next fill's
        # bound started there: 40.5 kPa true, tools/redteam/attacks6.py gain_on_hold)
        self.sag_pa = int_array(n)
        self.sag_n = byte_array(n)
        # a trusted chamber shut above half its limit: the mean of its readings (an
        # 8-tick running mean, ema_pa, from the readings' top while the valves close)
        # may not rise _EMA_MIN_PA above its lowest since _EMA_SETTLE ticks after
        # lead_s (ema_lo; a healthy one's rose 0.49 kPa at most, the load of the other
        # legs and the noise: tools/redteam/attacks7.py healthy_shut_rise; a follow
        # step and a settle of 16 ticks let a pump at a fifth of its flow take the
        # chamber to 38.5 kPa true behind a gain of 0.9, attacks6.py weak_ghost 0.2 5
        # hold 1 10 3.0 gain0.9: 37.8 with these). A pump the board does not run, at
        # a tenth of its flow behind a fill valve stuck open, raised a chamber held at
        # 33 kPa 3.3 kPa true before one reading stood two follow steps above its rest,
        # which follows the reading up at 2 kPa/s (39.7 kPa true behind a sensor gain
        # of 0.9, attacks6.py weak_ghost 0.1 5 hold 1 10 3.0 gain0.9): a relief
        self.ema_pa = int_array(n)
        self.ema_lo = int_array(n)
        self.ema_n = byte_array(n)
        # ... _EMA_MIN_PA, or more where the sensor is noisier: _EMA_NOISE times the
        # readings' noise (nz_pa: the running mean, over 32 changes, of how far a shut
        # chamber's reading moves from one change to the next, 1.13 sigma of white
        # noise, which a slow rise hardly moves), at most two follow steps. On a board
        # that reads a channel every 4th tick the running mean holds 2 fresh readings,
        # 0.5 sigma: at 0.6 kPa of noise a healthy hold's mean rose 1.51 kPa above its
        # lowest (python tools/noise_hold.py: seed 4's step response refused)
        self.nz_pa = int_array(n)
        self.nz_last = int_array(n)
        self.nz_n = byte_array(n)           # the changes nz_pa holds (_NZ_CHANGES at most)
        # check_readings' and after_update's short paths for a distrusted channel (0:
        # the full checks for it too, the reference the short paths are held equal to)
        self.shut_glance = 1
        # (the buffers check_readings reads: none is ever rebound)
        self._check_bufs = (
            self.fault, self.hi_pa, self.seen_us, ctrl.no_fill, self.grow, self.proven,
            self.low_pa, self.closed_pa, self.seen_tick, self.over, self.probing,
            self.shut_pa, ctrl.limit_pa, ctrl.mode, ctrl.pump_in, ctrl.blocked)
        self._grow_bufs = (        # (and those of a channel whose bound grows)
            self.stall_pa, self.fill_pa_ms, self.min_pa_ms, self.pump_fills,
            self.pump_rising, self.win_on, self.win_n, self.win_pa, self.win_min_pa,
            self.win_us, ctrl.pumps, ctrl.valves, ctrl.valve_in)
        self._after_bufs = (       # (after_update's)
            ctrl.open_in, ctrl.open_out, ctrl.mode, self.grow, self.watch, ctrl.pumps,
            ctrl.pump_in, self.proven, self.pump_fills, self.pump_rising, self.closed_pa,
            self.win_on, self.low_pa, self.low_wait, self.hold_n, self.hold_a, self.hold_b,
            self.leak_ms, self.fo_pa, self.fo_hi, self.sink_n, ctrl.follow_on, ctrl.follow_up,
            ctrl.follow_ref_pa, self.win_e)

    def drop_at(self, i, v, nf):
        """The most channel i's reading can stand above its chamber as it fills at v
        (Pa), nf fill paths open on its pump: the tube's drop falls with the flow, as
        the fill's rate does (to nothing at the stall), and shares it."""
        d = self.drop_pa[i]
        if not d:
            return 0
        st = self.stall_pa[i]
        if v > 0:
            d = d * ((st - v) // 100 if v < st else 0) // (st // 100)
        return d // nf if nf > 1 else d

    def _rise_pa_ms(self, i, h):
        # The worst-case fill rate at bound h, Pa per ms (0 at and above the stall).
        stall = self.stall_pa[i]
        if h >= stall:
            return 0
        return self.fill_pa_ms[i] * (stall - (h if h > 0 else 0)) // stall

    def _shut_at(self, i, limit):
        lo, hi = -limit - 1, limit            # h + rise(h) * lead is increasing in h
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if mid + self._rise_pa_ms(i, mid) * self.lead_us // 1000 >= limit:
                hi = mid
            else:
                lo = mid
        return hi

    def set_measure(self, on, fill_pa_ms=None, limit_pa=None, max_pa=None, time_bound=0):
        """Measurement mode (``sorx calibrate rates`` through a HELLO with
        HELLO_MEASURE, sorx.core.Core.measure): the path-rate checks whose tables are
        what is being measured (the fill's slowest rise, the vacuum path's rates and
        its bound from below) are off, the fill bound rises at fill_pa_ms[i] (the
        measurement's ceiling, at least the calibration's), and the limit and the
        commandable maximum are limit_pa[i] and max_pa[i] (lowered); off: the
        calibration's own. A command's handler (it allocates nothing per tick); a
        rate window running as it switches is dropped, never judged on the other
        tables. With time_bound, a reading above atmosphere lowers no fill bound (see
        sorx.calibration's MEASURE_TIME_BOUND)."""
        ctrl = self.ctrl
        cal = self._cal
        for i in range(ctrl.n):
            c = cal.channels[i]
            self.win_on[i] = 0
            self.win_c[i] = self.win_c0
            self.win_e[i] = _NO_LOW
            self.fl_on[i] = 0
            self.fl_l[i] = self.fl_l0
            self.vw_on[i] = 0
            # the vent's model of its chamber (vn_pa) steps down at the vacuum path's
            # rates, which measure mode does not use: across the switch it is unknown,
            # never a stale start that a chamber emptied below unseen (a measure
            # session's depressurize left it at atmosphere over a -25 kPa chamber, and
            # the next session's first fill carried 24 kPa and latched SENSOR:
            # tools/redteam/attacks12.py walk_measure_sweep)
            self.vn_pa[i] = _NO_LOW
            if on:
                # a vent running as it switches on carries no gap, as one opened in
                # measure mode (_vent_from): the carry's fall (vp_pa) is at the vacuum
                # path's rates, off here, so a walk's vent left its 16 kPa carry standing
                # over atmosphere for the next session's fill
                self.vc_pa[i] = 0
                self.vr_pa[i] = 0
                self.fill_pa_ms[i] = max(c.fill_pa_ms, fill_pa_ms[i])
                self.min_pa_ms[i] = 0
                self.vt_n[i] = 0
                self.fb_n[i] = 0
                self.vl_pa[i] = _NO_LOW
                ctrl.limit_pa[i] = min(c.limit_pa, limit_pa[i])
                self.max_pa[i] = min(c.max_pa, max_pa[i])
            else:
                self.fill_pa_ms[i] = c.fill_pa_ms
                self.min_pa_ms[i] = getattr(c, "fill_min_pa_ms", 0)
                self.vt_n[i] = self._vt_n0[i]
                self.fb_n[i] = self._fb_n0[i]
                ctrl.limit_pa[i] = c.limit_pa
                self.max_pa[i] = c.max_pa
            self.rise_pa[i] = 2 * self.follow_pa + self.fill_pa_ms[i] * self.lead_us // 1000
            self.shut_pa[i] = self._shut_at(i, ctrl.limit_pa[i])
            self.quiet_hi_pa[i] = min(self.plausible_hi_pa, ctrl.limit_pa[i])
        self.measuring = 1 if on else 0
        self.time_bound = 1 if on and time_bound else 0

    def unproven(self):
        """At power-on on a board: every chamber may hold up to its limit whatever its
        sensor reads (one frozen at atmosphere would hide it), so each channel's first
        fill is preceded by a probe of its vacuum path, which proves the sensor."""
        for i in range(self.ctrl.n):
            self.proven[i] = 0
            self.low_pa[i] = _NO_LOW
            self.hi_pa[i] = self.ctrl.limit_pa[i]
            self.closed_pa[i] = self.ctrl.limit_pa[i]
            self.ctrl.no_fill[i] = 1
            self.watch[i] = 1

    def start(self, now_us):
        """The bound's clock starts now (at boot, every pump off)."""
        self.last_us = now_us
        for i in range(self.ctrl.n):
            self.seen_us[i] = now_us
            self.seen_tick[i] = self.ticks

    def check_command(self, ch, mode, desired_pa):
        """Reason code for a channel command (ch 1-based); OK changes nothing by itself."""
        if not isinstance(ch, int) or not 1 <= ch <= self.ctrl.n:
            return BAD_CHANNEL
        if not isinstance(mode, int) or not 0 <= mode <= 2:
            return BAD_MODE
        if desired_pa != desired_pa:
            return NOT_A_NUMBER
        i = ch - 1
        if not self.min_pa[i] <= desired_pa <= self.max_pa[i]:
            return OUT_OF_RANGE
        if self.fault[i]:
            return FAULTED
        return OK

    def implausible(self, v):
        return v == INVALID_PA or v < self.plausible_lo_pa or v > self.plausible_hi_pa

    def sensor_fault(self, i):
        """Channel i's reading is not the chamber's: latch SENSOR, close the channel
        (but for a vent down to atmosphere on a lost read: it goes on, as it only
        lowers pressure, Algorithm 1 holding its vacuum path through lost reads)."""
        self.glitch[i] = 0
        if self.fault[i] != FAULT_ZERO:         # that one stays until the next boot
            self.fault[i] = FAULT_SENSOR
        self.evidence[i] = 0
        self.probing[i] = 0
        self.resume_mode[i] = 0
        self.watch[i] = 1
        # a distrusted channel's fill path never opens (until a clear): nothing it may
        # do fills, and a vent up to atmosphere from its reading below it took a
        # chamber whose reading lagged from -58 to 44 kPa true (attacks8.py lag_vent_up)
        self.ctrl.no_fill[i] = 1
        self.low_pa[i] = _NO_LOW
        self.low_wait[i] = 0
        self._floor_from(i)
        self.vl_pa[i] = _NO_LOW
        v = self.last_pa[i]
        if v < self.rest_pa[i] and self.plausible_lo_pa <= v:
            # a reading that stepped down (an offset) rests where it stepped to: its
            # rest is taken afresh (a rest left above it, falling 20 Pa a tick, let a
            # pump the board does not run fill the chamber 13 kPa before the reading
            # rose past it: 38.5 kPa true, tools/redteam/attacks6.py one 17)
            self.shut_us[i] = 0
        if not self.relief[i] and not (self.ctrl.venting[i] and self.ctrl.mode[i] == 2
                                       and v < self.plausible_lo_pa):
            self.ctrl.off(i)

    def _floor_from(self, i):
        # Channel i's reading is distrusted from here (SENSOR): its chamber's floor
        # bound starts at the least of its last plausible readings (prev_pa, pprev_pa)
        # less two noise steps (less the
        # fastest fall over lead_s with its vacuum path open: the reading's age), or
        # at a vent's bound from below (vl_pa) where that is lower (a reading stuck
        # high while the chamber vented on). It stands until a clear.
        if self.fl_pa[i] != _NO_LOW:
            return
        v = self.last_pa[i]
        if not self.plausible_lo_pa <= v <= self.plausible_hi_pa:
            v = self.prev_pa[i] if self.prev_on[i] else 0
        self.fl_at[i] = v       # (a rise from the reading now, not from before a step)
        if self.prev_on[i]:
            # (the readings before it: a sensor that stuck high stepped up from them)
            if self.prev_pa[i] < v:
                v = self.prev_pa[i]
            if self.pprev_pa[i] < v:
                v = self.pprev_pa[i]
        b = v - self.step_pa - self.step_pa
        if self.ctrl.open_out[i]:
            b -= self._fl_rate(i, b) * (self.lead_us // 1000)
        k = self.vl_pa[i]
        if k != _NO_LOW and k < b:
            b = k
        self.fl_pa[i] = b
        self.any_fl = 1
        self.fl_shut[i] = 1 if b <= self.fl_min[i] else 0     # (at its floor already)

    def _floor_step(self, i, v, dt):
        # A tick of distrusted channel i's floor bound (fl_pa), v its reading: while
        # its vacuum path ran (dt) the bound falls at the path's fastest (vent_kpa_s,
        # its pump's share of it: pump_vents), whatever the reading says (a probe, a relief, a blind
        # vent: a reading that lags, a swapped or a stuck one let the path run to the
        # vacuum's floor). Where the bound, less the fastest fall over the valves'
        # delay (lead_s), reaches the range's floor (range_kpa, fl_min), the path
        # closes (fl_shut 1: a relief paused, a probe ended) until the reading rises
        # a noise step (step_pa) from its lowest since (a pump the board does not run
        # fills the chamber), or the fill bound (the worst fill over lead_s and a noise
        # step) takes it to the limit: the relief's path opens again with no floor
        # bound (fl_shut 2, until a clear: the pump against the vacuum path).
        s = self.fl_shut[i]
        if s == 2:
            return
        ctrl = self.ctrl
        b = self.fl_pa[i]
        r = 0
        if ctrl.open_out[i]:
            r = self._fl_rate(i, b)
        if r:
            n = self.pump_vents[ctrl.pump_out[i]]
            if n > 1:
                r //= n                         # (its pump's share, as vl_pa's)
            b -= (r * (dt if 0 <= dt <= _LONG_US else _LONG_US) + 999) // 1000
            if b < -_LEAK_MAX_MS:
                b = -_LEAK_MAX_MS
            self.fl_pa[i] = b
        if not self.plausible_lo_pa <= v <= self.plausible_hi_pa:
            return          # (a lost read closes nothing: see _relieve)
        if self.still[i] == 2 and v != self.still_pa[i]:
            # a standing reading moves again: the sensor catching up (a freeze that
            # comes and goes), not a rise with the path open; the bound starts afresh
            # from it as at a distrust (the catch-up dropped the bound, fl_shut 2, and
            # each later freeze's probe and blind relief took the chamber 20 kPa
            # lower: -59.4 kPa true, attacks14.py one intermittent 5 0.5 walk)
            k = v - self.step_pa - self.step_pa - r * (self.lead_us // 1000)
            if k > b:
                self.fl_pa[i] = b = k
            self.fl_at[i] = v
            self.fl_shut[i] = 1 if b - r * (self.lead_us // 1000) <= self.fl_min[i] else 0
            return
        if self.relief[i] and v - self.relief_low[i] > self.step_pa + self.step_pa:
            # it rose two noise steps with the vacuum path open: a pump the board
            # does not run fills it
            self.fl_shut[i] = 2
            return
        if s:
            k = self.fl_at[i]
            if k < 0 and not r:
                # (a closed chamber below atmosphere leaks up, at most as leak_tau_s
                # lets it: ch6 closed at -22.4 kPa rose 1.5 kPa in 3.5 s, taken for a
                # pump, and its next probes went to -47.9 kPa true, attacks14.py one
                # intermittent 6 0.3 walk 3.0)
                m = self.leak_ms[i]
                d = dt if 0 <= dt <= _LONG_US else _LONG_US
                k += (-k * (d // 1000) + m - 1) // m if m > 0 else -k
                self.fl_at[i] = k if k < 0 else 0
            if v < self.fl_at[i]:
                self.fl_at[i] = v
            elif v > self.fl_at[i] and (v - self.fl_at[i] > self.step_pa or v + self.step_pa
                    + self._rise_pa_ms(i, v) * (self.lead_us // 1000) >= ctrl.limit_pa[i]):
                # (it moved up: a reading stuck near the limit stands, bit for bit)
                self.fl_shut[i] = 2             # (the pump runs: no floor from here)
            return
        if not r:
            return                              # (its path closed: the bound stands)
        if self.relief[i] and self.relief_us[i] == _RELIEF_PROVEN and (
                self.relief_lost[i] or not self._slow_relief(
                    i, ticks_diff(self.last_us, self.relief_t0[i]) + self.onset_us,
                    self.relief_from[i], v)):
            # a relief whose reading fell with its path (proven: the chamber's), and
            # falls on at least at the slowest vent, bounds it from that reading (less
            # two noise steps and lead_s at the fastest)
            k = v - self.step_pa - self.step_pa - r * (self.lead_us // 1000)
            if k > b:
                self.fl_pa[i] = b = k
        if b - r * (self.lead_us // 1000) > self.fl_min[i]:
            return
        if self.still[i] != 2 and v + self.step_pa + self._rise_pa_ms(i, v) * (
                self.lead_us // 1000) >= ctrl.limit_pa[i]:
            return          # (a live reading the fill bound takes to the limit: open)
        self.fl_shut[i] = 1
        self.fl_at[i] = v
        if self.probing[i] and ctrl.mode[i] == 2:
            ctrl.off(i)                         # (a probe's: it ends)
            self.probing[i] = 0

    def begin_relief(self, i):
        """Channel i's reading rose with no fill path of the board's open, or is over
        its limit while distrusted: the chamber may really be pressurized (a pump that
        runs with its pin low, a fill valve stuck open on it), so it is treated as if
        it were: SENSOR latched (nothing trusts the reading), the gait ends, and from
        the next controller pass its vacuum path stays open and its fill pump off
        until the reading is back at atmosphere (_relieve)."""
        if not self.relief[i]:
            self.sensor_fault(i)
            self.relief[i] = 1
            self.any_relief = 1
            self.reliefs = (self.reliefs + 1) & _COUNT_MASK
            self.relief_us[i] = 0
            self.relief_top[i] = self.last_pa[i]
            self.relief_low[i] = self.last_pa[i]
            self.blind_us[i] = 0
        self.trip = 1
        self._relieve(i, self.last_pa[i], 0)

    def _end_relief(self, i):
        self.relief[i] = 0
        self.ctrl.off(i)
        k = 0
        for j in range(self.ctrl.n):
            k |= self.relief[j]
        self.any_relief = k

    def _block_fill(self, i):
        # A relief's hold on channel i's fill: its fill path shut, its fill pump
        # blocked (every fill path on that pump stays shut), no gait beside it.
        ctrl = self.ctrl
        ctrl.no_fill[i] = 1
        ctrl.blocked[ctrl.pump_in[i]] = 1
        self.any_blocked = 1
        self.probing[i] = 0
        self.trip = 1

    def _pause(self, i):
        # A paused relief's tick: the channel closed, its fill still held.
        if self.ctrl.mode[i]:
            self.ctrl.off(i)
        self._block_fill(i)

    def _relieve(self, i, v, dt):
        # A tick of channel i's relief: its vacuum path open (a depressurize to the
        # plausible floor, its sensor check re-armed each tick so that a reading that
        # does not fall cannot close it), its fill path shut and its fill pump blocked
        # (so every fill path on that pump stays shut). It ends when a plausible reading
        # is at atmosphere (within the vent band): the channel closes, its reading has
        # fallen with its vacuum path, the evidence a clear needs. A reading over the limit
        # that has not moved two follow steps within _RELIEF_PROOF_US is not the chamber's: the
        # relief pauses (the channel closed, its fill pump still blocked) until the
        # reading moves a follow step from where it stood.
        ctrl = self.ctrl
        if self.still[i] == 2:
            if v == self.still_pa[i]:
                self._relieve_unseen(i, dt)     # it stands: no reading (see still)
                return
            self._still_end(i)
            if self.plausible_lo_pa <= v <= self.plausible_hi_pa:
                # (its proof and its rise count from the reading as it moved again:
                # a catch-up is no rise with the path open, see _floor_step)
                self.relief_us[i] = 0
                self.relief_top[i] = self.relief_low[i] = v
        if self.plausible_lo_pa <= v <= ctrl.vent_band_pa:
            self.evidence[i] = 1
            self.relief_us[i] = 0
            self._end_relief(i)
            return
        ru = self.relief_us[i]
        if not self.plausible_lo_pa <= v <= self.plausible_hi_pa:
            # no reading (lost, a rail): it proves nothing either way, and the relief
            # stands as it is (paused: closed; running: its vacuum path open, which
            # Algorithm 1 holds through a lost reading); one begun on a lost read
            # alone (relief_lost), with no reading since that shows a pump the board
            # does not run, pauses after follow_s of lost reads until a reading comes
            # (a bus that died mid-vent: not the vacuum's floor blind, -59 kPa on the
            # twin; 90 % of reads lost: its path open all but 0.5 % of ticks)
            b = self.blind_us[i]
            m = self.blind_max_us
            r = self.relief_lost[i]
            if r > 1 and b >= m:
                # paused blind, but its sensor has read since the relief began (or it
                # began on a closed chamber: relief_lost 2 from _relieve_lost): reads
                # that come rarely (99 % lost: one a second), and a pump the board does
                # not run may be filling the closed chamber unseen (57.7 kPa true before
                # the next read, attacks7.py ghost_dropout_sweep 0.99 5 hold 20, draw
                # 19). The pause lasts as long as the pump's worst fill (fill_kpa_s)
                # takes its highest reading to two follow steps under the limit; then
                # the vacuum path opens blind again for blind_max_us (a bus that died,
                # no read since, pauses as before: not the vacuum's floor)
                k = self._rise_pa_ms(i, self.relief_top[i])
                x = ctrl.limit_pa[i] - self.relief_top[i] - self.step_pa - self.step_pa
                if k <= 0 or x <= 0 or b - m >= x // k * 1000:
                    b = 0
            if r and b < m or r > 1:
                self.blind_us[i] = b + (dt if 0 <= dt <= _LONG_US else _LONG_US)
            if ru == _RELIEF_DISPROVED or b >= m:
                self._pause(i)
            else:
                self._hold_open(i, 0)           # (no reading: no floor bound)
            return
        self.blind_us[i] = 0
        if self.relief_lost[i]:
            self.relief_lost[i] = 2             # (a reading since it began)
        if self.relief_lost[i] and (
                v > ctrl.limit_pa[i] or v - self.relief_low[i] > self.step_pa + self.step_pa
                or (v + self.step_pa + self.step_pa > self.relief_from[i]
                    and ticks_diff(self.last_us, self.relief_t0[i]) >= ctrl.follow_us)
                or self._fell_short(i, v)):
            # it rose with the vacuum path open, or stood for follow_s where it was as
            # the relief began (a chamber of its own air empties: 5 kPa and more in
            # that time on the slowest vent from 20 kPa), or fell short of the slowest
            # vent: a pump the board does not run may be filling it, and the relief
            # holds its path open blind
            self.relief_lost[i] = 0
        if ru == _RELIEF_DISPROVED:
            # paused: its reading stood still with the vacuum path open. The path
            # closes (the vacuum pump would run on, emptying the chamber to its
            # floor), the fill pump stays blocked, and the path opens again as soon
            # as the reading moves a follow step from where it stood
            k = v - self.relief_top[i]
            if -self.follow_pa < k < self.follow_pa:
                self._pause(i)
                return
            ru = self.relief_us[i] = 0
            self.relief_top[i] = self.relief_low[i] = v
        if v > self.relief_top[i]:
            self.relief_top[i] = v
        if v < self.relief_low[i]:
            self.relief_low[i] = v
        if (ru < _RELIEF_PROVEN and self.relief_top[i] == self.relief_low[i]
                and v <= ctrl.limit_pa[i] and ru >= self.onset_us + self.lead_us):
            # its reading stood bit for bit with the vacuum path open, under the limit
            # (a sensor stuck high: no chamber's reading stands so, its noise and its
            # air move it): no reading while it stands, its chamber unseen (still)
            b = self.rest_pa[i]
            self._unseen(i, v, b if b < v else v)
            self._relieve_unseen(i, dt)
            return
        if ru < _RELIEF_PROVEN:
            if (self.relief_top[i] - self.relief_low[i] >= self.follow_pa + self.follow_pa
                    and not self._slow_relief(i, ru, self.relief_top[i], self.relief_low[i])):
                self.relief_us[i] = _RELIEF_PROVEN
                if not self.relief_lost[i]:
                    self.relief_from[i] = v         # (from here it falls on: _floor_step)
                    self.relief_t0[i] = self.last_us
            elif (ru >= _RELIEF_PROOF_US and v > ctrl.limit_pa[i]
                    and self.relief_top[i] - self.relief_low[i] > _RELIEF_STILL_PA):
                # its reading moved, short of two follow steps (a weaker vacuum pump, a
                # stronger pump the board does not run: the chamber falls slower, or
                # sits over its limit with the path open, 37.5 kPa on the twin's ch8
                # at 25 l/min): the path stays open, the proof starts again from here
                # (a pause there closed it and the chamber ratcheted up, 37.3 to 43.2)
                self.relief_us[i] = 0
                self.relief_top[i] = self.relief_low[i] = v
            elif ru >= _RELIEF_PROOF_US and v > ctrl.limit_pa[i]:
                # its reading stood still (within _RELIEF_STILL_PA: no chamber's
                # reading does, its noise alone moves it) over the limit, with the
                # vacuum path open: not the chamber's, a pause; the vents its vacuum
                # pump was kept for go on
                self.relief_us[i] = _RELIEF_DISPROVED
                self.relief_top[i] = v       # (where it stood)
                self._pause(i)
                j = ctrl.pump_out[i]
                p_out = ctrl.pump_out
                last = self.last_pa
                for k in range(ctrl.n):
                    if k != i and p_out[k] == j and self.shut_by_relief[k]:
                        self.shut_by_relief[k] = 0
                        if (not ctrl.mode[k] and not self.relief[k] and not self.fault[k]
                                and last[k] > ctrl.vent_band_pa):
                            ctrl.vent(k, last[k], self.last_us)
                return
            elif ru < _RELIEF_PROOF_US:
                self.relief_us[i] = ru + (dt if 0 <= dt <= _LONG_US else _RELIEF_PROOF_US)
        self._hold_open(i)

    def _slow_relief(self, i, ru, a, b):
        # Channel i's relief, its path open ru us (at most _RELIEF_PROOF_US counted),
        # its reading fell two follow steps: a chamber of its own air falls so at least
        # at the slowest vent (its pump's share) from lead_s on; a fall slower by two
        # follow steps proves no relief (ch7 reading ch3's chamber, the two crossed, a
        # leak's 0.3 kPa/s taken for proof: the bound followed ch3's reading and ch7
        # went to -59.7 kPa true, attacks14.py one swap_far 3 0.5 walk)
        if not self.vt_n[i]:
            return 0
        t = ru - self.onset_us - self.lead_us
        if t <= 0:
            return 0
        if t > _LONG_US:
            t = _LONG_US
        r = self._rate(self.vt_p, self.vt_lo, i, a)
        k = self._rate(self.vt_p, self.vt_lo, i, b)
        if k < r:
            r = k
        k = self.pump_vents[self.ctrl.pump_out[i]]
        return a - b < r * (t // 1000) // (k if k > 1 else 1) - self.follow_pa - self.follow_pa

    def _fell_short(self, i, v):
        # A relief begun on a lost read, v a reading since: a chamber of its own air
        # falls at least at the slowest vent (vent_kpa_s, its vacuum pump's share) from
        # onset_s after its vacuum path opened; one whose reading fell two follow steps
        # short of that is fed by a pump the board does not run. One read in 0.4 s
        # (99 % lost), standing where the relief began, was taken for no evidence: the
        # relief paused after 1 s of lost reads and the pump filled the chamber to 68.9
        # kPa true before the next read (tools/redteam/attacks7.py ghost_dropout_sweep
        # 0.99 5 hold, draw 1).
        if not self.vt_n[i]:
            return 0
        t = ticks_diff(self.last_us, self.relief_t0[i]) - self.onset_us - self.tick_us
        if t <= 0:
            return 0
        if t > _LONG_US:
            t = _LONG_US
        p = self.relief_from[i]
        r = self._rate(self.vt_p, self.vt_lo, i, v)
        k = self._rate(self.vt_p, self.vt_lo, i, p)
        if k < r:
            r = k
        k = self.pump_vents[self.ctrl.pump_out[i]]
        return p - v < r * (t // 1000) // (k if k > 1 else 1) - self.step_pa - self.step_pa

    def _hold_open(self, i, floor=1):
        # A running relief's tick: channel i's vacuum path open, its fill held (but
        # closed at its floor bound: fl_shut).
        if floor and self.fl_shut[i] == 1:
            self._pause(i)
            return
        ctrl = self.ctrl
        if ctrl.mode[i] != 2:
            ctrl.command(i, 2, self.plausible_lo_pa)    # DEPRESSURIZE, always open
        ctrl.venting[i] = 0
        ctrl.follow_on[i] = 0
        self._block_fill(i)
        self.watch[i] = 1
        self._take_vacuum(i)

    def _take_vacuum(self, i):
        # Channel i's vacuum pump is its alone (a relief, an over-limit vent): a vent
        # of another chamber on it (at or below its limit: closed, it is safe) would take
        # a share of its flow (the twin, a walk's end: 42 kPa true behind two vents that
        # took two thirds; 39.2 kPa behind an over-limit vent that shared it with the
        # gait's end for the 0.2 s before its relief). A standing reading's probe
        # (still 1) is not shut: it may be a chamber filling unseen (ch6 relieved
        # blind shut ch5's probe every tick, ch5 frozen behind a pump the board does
        # not run and its stuck fill valve: 69.0 kPa true)
        ctrl = self.ctrl
        j = ctrl.pump_out[i]
        p_out = ctrl.pump_out
        mode = ctrl.mode
        for k in range(ctrl.n):
            if (k != i and p_out[k] == j and mode[k] == 2 and not self.relief[k]
                    and self.still[k] != 1 and self.last_pa[k] <= ctrl.limit_pa[k]):
                ctrl.off(k)
                self.shut_by_relief[k] = 1

    def hold(self, real_pa, now_us):
        """The safe state's tick (STOP, a loop fault): every fill pump is off, so a
        reading that rises shut (_shut) or over its limit is a pump the board does not
        run or a reading that lies: a relief (its proof tells which); each relief runs
        as in a tick and ends at atmosphere. relief_vents() then says which vacuum
        paths stay open."""
        dt = ticks_diff(now_us, self.last_us)
        if self.tick_us and dt < self.tick_us:
            dt = self.tick_us                   # (see check_readings)
        self.last_us = now_us
        self.last_pa = real_pa
        lim = self.ctrl.limit_pa
        rel = self.relief
        if self.any_fl:
            fl = self.fl_pa
            for i in range(self.ctrl.n):
                if fl[i] != _NO_LOW:
                    self._floor_step(i, real_pa[i], dt)
        for i in range(self.ctrl.n):
            v = real_pa[i]
            if rel[i]:
                self._relieve(i, v, dt)
            elif self.plausible_lo_pa <= v <= self.plausible_hi_pa:
                if v > lim[i]:
                    self.begin_relief(i)
                else:
                    self._shut(i, v, dt, 0)     # (every path is shut here)

    def relief_vents(self):
        """The safe state's pins (STOP, a loop fault, boot) in the controller's buffers,
        every path closed: open each running relief's vacuum path (not a paused one),
        what releases a chamber that a pump the board does not run may be filling.
        Returns how many are open."""
        ctrl = self.ctrl
        k = 0
        for i in range(ctrl.n):
            if (self.relief[i] and self.relief_us[i] != _RELIEF_DISPROVED
                    and self.blind_us[i] < self.blind_max_us
                    and (self.fl_shut[i] != 1 or self.sent[i] == _SENT_RAN)):
                ctrl.command(i, 2, self.plausible_lo_pa)    # DEPRESSURIZE, always open
                ctrl.venting[i] = 0
                ctrl.follow_on[i] = 0
                ctrl.open_out[i] = 1
                ctrl.valves[ctrl.valve_out[i]] = 1
                ctrl.pumps[ctrl.pump_out[i]] = 1
                k += 1
        return k

    def check_readings(self, real_pa, now_us=0):
        """Per tick, before the controller: the bound, the over-limit vent, the
        blocked pumps, sensor faults."""
        ctrl = self.ctrl
        self.last_pa = real_pa
        last = self.last_us
        self.last_us = now_us
        tk = self.ticks                     # wraps at COUNT_PERIOD, as core's count
        ticks = tk + 1 if tk < _COUNT_MASK else 0
        self.ticks = ticks
        # the buffers the loop reads, each loaded once (in MicroPython an attribute
        # load costs many local ones, and this runs per channel, every tick)
        (fault, hi, seen, no_fill, grow, proven, low_pa, closed_pa, seen_tick, over,
         probing, shut_pa, limit_pa, mode, pump_in, blocked) = self._check_bufs
        (stall_pa, fill_pa_ms, min_pa_ms, pump_fills, pump_rising, win_on, win_n,
         win_pa, win_min_pa, win_us, pumps, valves, valve_in) = self._grow_bufs
        if self.any_blocked:
            blocked[:] = ctrl.no_pumps
            self.any_blocked = 0
        lo = self.plausible_lo_pa
        quiet = self.quiet_hi_pa
        watch = self.watch
        follow = self.follow_pa
        dt = ticks_diff(now_us, last)       # the last tick's pumps ran this long
        if self.tick_us and dt < self.tick_us:
            # a clock stopped, slow or stepped back: a tick's worth (the firmware's
            # wait for its next deadline lasts at most a period, sorx.firmware, so a
            # tick is never longer for a clock that steps back); a clock that steps
            # back 20 ms or more left dt negative, a gap that exhausts the fill bound,
            # and a healthy fill's reading "did not follow" (23 of 36 healthy runs:
            # tools/redteam/attacks8.py clock_back_sweep -20000)
            dt = self.tick_us
        self.dt_us = dt
        dt_lag = dt if 0 <= dt <= _LONG_US else self.tick_us    # (the lag's, below)
        k = self.dts_k
        self.dts[k] = dt_lag
        self.dts_k = (k + 1) & _DTS_LAST
        low = self.low_pa
        low_by = self.follow_pa + self.follow_pa
        prev = self.prev_pa
        prev_on = self.prev_on
        pprev = self.pprev_pa
        prev_us = self.prev_us
        prev_tick = self.prev_tick
        top = self.plausible_hi_pa
        vg = self.vgrow
        vw_on = self.vw_on
        vl_pa = self.vl_pa
        # a reading that stands still (see _STILL_TICKS): one channel a tick is
        # looked at, and each probe's tick runs, before the per-channel pass
        i = tk & 7
        if i < ctrl.n and prev_on[i] and (self.nz_n[i] >= _STILL_NZ or (
                fault[i] == FAULT_SENSOR and prev_tick[i] < _STILL_BOOT)):
            k = (tk - prev_tick[i]) & _COUNT_MASK
            if k >= _STILL_TICKS and real_pa[i] == prev[i]:
                self._still(i, prev[i], k)
        if self.any_still:
            self._probes(real_pa, dt)
        rel = self.relief if self.any_relief else None
        bl_us = self.blind_us
        glance = self.shut_glance
        shut_any = 0
        lost_hi = 0
        if self.any_spin:
            self._spin(pumps, dt)
        if self.any_fl:
            fl = self.fl_pa
            fs = self.fl_shut
            oo = ctrl.open_out
            rl = self.relief
            st = self.still
            for i in range(ctrl.n):
                if fl[i] != _NO_LOW:
                    # (_floor_step does nothing for a floor that runs out (2), nor for
                    # an open floor (0) with its path closed, no relief, and its
                    # reading not standing (still 2: a catch-up restarts the bound):
                    # not called for those, the board's distrusted channels at rest;
                    # tests/test_safety_floor_skip.py)
                    k = fs[i]
                    if k == 2:
                        continue
                    if not k and not oo[i] and not rl[i] and st[i] != 2:
                        continue
                    self._floor_step(i, real_pa[i], dt)
        for i in range(ctrl.n):
            v = real_pa[i]
            if vg[i]:
                if v <= follow:
                    self.win_c[i] = self.win_c0     # vented to atmosphere (see win_c)
                    self.win_e[i] = _NO_LOW
                if fault[i] == FAULT_SENSOR and vl_pa[i] == _NO_LOW and glance:
                    vw_on[i] = 0                # (what _vent does for it: no judgement)
                else:
                    self._vent(i, v, dt)
            ok = lo <= v <= top             # INVALID_PA is far below
            up = 0                          # (a fresh reading's rise from the last)
            upt = 0
            near = 0
            if ok:
                if bl_us[i]:
                    bl_us[i] = 0                # (see _relieve_lost)
                pv = prev[i]
                if v != pv or not prev_on[i]:
                    if prev_on[i]:
                        up = v - pv
                        upt = (tk - prev_tick[i]) & _COUNT_MASK   # (its ticks)
                    if v < pv and prev_on[i] and fault[i] != FAULT_SENSOR:
                        self._fall(i, pv - v, now_us, tk)
                    elif (v > pv + _FALL_NOISE_PA and prev_on[i] and fault[i] != FAULT_SENSOR
                            and mode[i] == 2 and not ctrl.open_in[i]):
                        self._fall(i, v - pv, now_us, tk, 1)    # (a vent's: see _fall)
                    pprev[i] = pv if prev_on[i] else v
                    prev[i] = v
                    prev_us[i] = now_us
                    prev_tick[i] = tk
                    prev_on[i] = 1
            if rel is not None and rel[i]:
                self._relieve(i, v, dt)
                continue
            # the common case: a trusted chamber, closed, its reading plausible and
            # under the limit, and either not about to fill (not pressurizing: its
            # bound waits, it matters once the fill path may open) or read near its
            # bound (nothing would change)
            if not watch[i] and ok and v <= quiet[i] and v + low_by >= low[i]:
                h = hi[i]
                if mode[i] != 1:
                    if v <= h + follow:
                        continue
                elif h - follow <= v <= h + follow:
                    continue
            # more than a glance: the bound, the over-limit vent, the blocked pumps
            # and the sensor checks (inline: a call and its loads cost as much as the
            # glance, and this runs per channel, every tick)
            g = grow[i]
            f = fault[i]
            h = hi[i]
            if (f == FAULT_SENSOR and not g and ok and v - follow <= h
                    and v <= limit_pa[i] and mode[i] != 1 and glance):
                # distrusted and shut (no relief), its reading under the bound and the
                # limit, no fill asked: what the checks below do for it, in short (the
                # most a board's tick runs: a chamber distrusted on each channel;
                # tests/test_safety_glance.py holds the two paths equal); with its
                # bound at the shut, no fill and its pump blocked
                seen[i] = now_us
                seen_tick[i] = ticks
                closed_pa[i] = h
                over[i] = 0
                if h >= shut_pa[i]:
                    no_fill[i] = 1
                    blocked[pump_in[i]] = 1
                    shut_any = 1
                continue
            if (not f and not g and ok and not proven[i] and mode[i] != 1
                    and v <= limit_pa[i]):
                continue                     # unproven, closed and quiet: it waits
            blind = f == FAULT_SENSOR
            if (ok and not blind and f != FAULT_ZERO
                    and v + follow + follow < low_pa[i] and not self.measuring):
                # (measure mode: a tube's drop steps the reading down as a fill closes)
                # it reads lower than its chamber can be (a closed or filling chamber
                # loses air no faster than it leaks): an offset, not the chamber
                k = low_pa[i] - v
                if k > self.gap_pa[i]:
                    self.gap_pa[i] = k          # (see gap_pa)
                self.sensor_fault(i)
                blind = 1
                self.trip = 1
            pulled = 0
            if ok and v - follow > h:
                pulled = not g
                if f == FAULT_ZERO or v > limit_pa[i]:
                    pass                       # (over the limit: that fault, below)
                elif blind:
                    if not g and v - closed_pa[i] > self.rise_pa[i]:
                        # a distrusted reading that rises, its chamber shut: it shows some
                        # other chamber filling (sensors swapped), or this one filling
                        # from a pump the board does not run: a gait ends
                        self.trip = 1
                        if v > self.relief_pa:
                            self.begin_relief(i)
                            continue
                elif not g:
                    k = v - closed_pa[i]
                    if (k > self.step_pa + self.step_pa // 2 and up > 0
                            and v + up > limit_pa[i]
                            and self.shut_us[i] >= self.lead_us
                            and v + self._rise_pa_ms(i, v) * (upt if upt < 8 else 8)
                            * dt_lag // 1000 > limit_pa[i]):
                        # shut lead_s ago (its readings show the chamber since), 1.5
                        # steps above the bound it shut at (a healthy extension test's
                        # top-up read 2.0 kPa above it 80 ms after its shut, at 34.1
                        # kPa; the stuck valve's 2.9-7.5), rising so that its next
                        # reading (at the last one's rise, at most the fastest fill's
                        # over as long) passes the limit: over it now, below (a chamber
                        # filled at 0.4 kPa a tick behind a stuck valve, read every 4
                        # ticks, was over its limit for the 4 ticks before the reading
                        # showed it, and its vacuum path turned it 2 ticks later: 38.3
                        # kPa true, tools/twin_gaps.py --default-check)
                        near = 1
                    if k > self.rise_pa[i]:
                        # its path shut, its reading rose: not this chamber's reading
                        # (sensors swapped) or its valve stuck open: no pump on it until
                        # the evidence clears it
                        self.sensor_fault(i)
                        blind = 1
                        self.trip = 1
                        if v > self.relief_pa:
                            self.begin_relief(i)
                            continue
                elif 0 <= dt <= _LONG_US and h < self.stall_pa[i] and not self.measuring:
                    # (measure mode: the pump's rate is what is measured; the bound takes
                    # the reading, below)
                    # filling, the reading rose faster than the chamber can (the bound's
                    # rise this tick): some faster chamber's reading (swapped), or a
                    # calibration below the pump's true rate
                    stall = self.stall_pa[i]
                    r = self.fill_pa_ms[i] * (stall - (h if h > 0 else 0)) // stall
                    # (the two follow steps hold a reading's lag of a few periods; a
                    # slow tick among the last 8 adds its excess: a fresh reading after
                    # it shows that much more fill at once)
                    # (and its tube's drop: the reading stands above the chamber as
                    # the flow starts)
                    if (v - h - (r * self._slow_us(dt) + 999) // 1000 > follow + follow
                            + self.drop_pa[i]):
                        self.sensor_fault(i)
                        blind = 1
                        self.trip = 1
                h = v - follow                 # what is read, less its noise
            if g:
                stall = stall_pa[i]
                j = pump_in[i]
                # (the last tick's pins: its pump ran behind its open valve)
                nf = pump_fills[j] if pumps[j] and valves[valve_in[i]] else 0
                if dt > _LONG_US or dt < 0:
                    h = stall                      # a pump on that long: the bound runs out
                elif h < stall:
                    r = fill_pa_ms[i] * (stall - (h if h > 0 else 0)) // stall
                    r = (r * dt + 999) // 1000
                    if nf > 1 and self.time_bound:
                        # (measure mode's time bound: a chamber beside nf - 1 other open
                        # fills gets its share of the pump, what the bound counts)
                        h += (r + nf - 1) // nf
                    else:
                        h += r
                        q = self.sp_q[j] if nf else _SPIN_ONE
                        if nf > 1 or q < _SPIN_ONE:
                            # beyond its share, and beyond the share of its flow the
                            # pump has reached as it spins up (see fx_pa, sp_q)
                            k = r // nf if nf > 1 else r
                            if q < _SPIN_ONE:
                                k = k * q // _SPIN_ONE
                            r -= k
                            self.fx_pa[i] += r
                            self.fo_hi[i] += r
                if h < 0:
                    h = 0                      # the fill bound starts at atmosphere
                seen[i] = now_us
                seen_tick[i] = ticks
                m = min_pa_ms[i]
                if (m and ok and not f and v < stall and 0 <= dt <= _LONG_US and nf
                        and proven[i] and not pump_rising[j]):
                    if win_on[i] == 1 and win_n[i] != nf:
                        self.win_sh[i] = nf if nf > win_n[i] else win_n[i]
                        self.win_sh_us[i] = self.lead_us
                        win_n[i] = nf
                    if not win_on[i] or win_n[i] != nf:
                        win_on[i] = 2             # armed: lead_s on, from there
                        win_n[i] = nf
                        win_us[i] = 0
                        self.win_sh_us[i] = 0
                    elif win_on[i] == 2:
                        t = win_us[i] + dt
                        win_us[i] = t
                        if t >= self.lead_us:
                            # past the valves' delay and the reading's worst age: from
                            # here it rises at least at the slowest fill (as the pump
                            # spins up, a share of it growing to all of it at onset_s)
                            self._win_begin(i, v, dt, nf, j)
                    else:
                        t = self._win_step(i, v, dt, nf, j, up, upt)
                        k = self.win_lag_pa[i] + follow
                        if k > 0 and v + k > h:
                            h = v + k
                        if t < 0:
                            # it rose slower than its share of the pump fills a chamber:
                            # its reading is not the chamber's pressure (a gain too low),
                            # or the air went to a chamber whose valve sticks open and
                            # whose sensor does not show it: each closed chamber on the
                            # pump may be at its limit (no fill until its reading moves)
                            self.sensor_fault(i)
                            blind = 1
                            self.trip = 1
                            self._suspect_pump(i, j, self.last_pa)
                    if (self.fl_on[i] == 1 and self._fl_tick(i, v, dt, nf, j) < 0
                            and not blind):
                        # (the fill ledger, see fl_l: as the window's fault; after a
                        # clear half the evidence)
                        self.fl_l[i] = self.fl_l0 >> 1
                        self.sensor_fault(i)
                        blind = 1
                        self.trip = 1
                        self._suspect_pump(i, j, self.last_pa)
                else:
                    win_on[i] = 0
                    self.fl_on[i] = 0
            elif ok and not blind and v + follow < h:
                # closed, the reading well below the bound: a closed chamber loses air
                # only slowly, so the bound follows it down at most that fast since it
                # was last lowered (a sensor that drops at once gains no budget)
                el = now_us - seen[i]
                if el < -_TICKS_HALF:
                    el = el + _TICKS_HALF + _TICKS_HALF
                elif el >= _TICKS_HALF:
                    el = el - _TICKS_HALF - _TICKS_HALF
                el = el // 1000 if el > 0 else 0
                if self.tick_us:
                    # no more than a few periods a tick, whatever the clock says
                    k = (ticks - seen_tick[i]) & _COUNT_MASK
                    m = k * _LEAK_TICKS * self.tick_us // 1000 if k < 100000 else _LEAK_MAX_MS
                    if el > m:
                        el = m
                if el > _LEAK_MAX_MS:
                    el = _LEAK_MAX_MS
                # h * el / (tau + el) is at most h * (1 - exp(-el / tau)), the leak's own
                # loss; h's kPa rounded toward -inf (below atmosphere the bound rises)
                d = h // 1000 * (el * 1000 // (self.leak_ms[i] + el))
                if h - d > v + follow:
                    if d:
                        h = h - d
                        seen[i] = now_us           # else the time adds up to a step
                        seen_tick[i] = ticks
                else:
                    h = v + follow
                    seen[i] = now_us
                    seen_tick[i] = ticks
            else:
                seen[i] = now_us
                seen_tick[i] = ticks
            hi[i] = h
            if not pulled:
                closed_pa[i] = h
            j = pump_in[i]
            if ok and (v > limit_pa[i] or near):
                blocked[j] = 1
                self.any_blocked = 1
                self.trip = 1
                if f == FAULT_NONE:
                    fault[i] = FAULT_OVER_LIMIT
                if not blind:
                    if not ctrl.venting[i]:
                        ctrl.vent(i, v, now_us)    # the vacuum path
                    self._take_vacuum(i)           # ... its vacuum pump's alone
                else:
                    # a distrusted reading over the limit may be true (a pump that runs
                    # with its pin low and a valve stuck open): the vacuum path is held
                    # open while it reads above atmosphere (_relieve)
                    self.begin_relief(i)
                over[i] = 1
                continue
            if f:
                over[i] = 0
                if f == FAULT_OVER_LIMIT:
                    blocked[j] = 1
                    self.any_blocked = 1
            if not proven[i] and mode[i] == 1 and not probing[i] and ok:
                # about to fill an unproven chamber: prove its sensor first (the vacuum
                # path until the reading falls), then resume what was asked
                self.resume_mode[i] = 3 if ctrl.venting[i] else 1
                self.resume_pa[i] = ctrl.desired_pa[i]
                self.probe(i, v, now_us)
            if h >= shut_pa[i]:
                # it may be at its limit: no more air, whatever the sensor says
                no_fill[i] = 1
                # (an old reading, age_ticks, lags the chamber by as far as the bound
                # rises while it ages)
                if not blind and g:
                    x = self.lag_pa + self._aged(
                        self._rise_pa_ms(i, v) * dt_lag // 1000, ctrl.age_ticks[i])
                    # (the bound rises at the pump's rate alone on this chamber, the
                    # chamber at its share of the pump's open fill paths: the reading's
                    # rise is held to that share of the bound's, fo_hi rising by the
                    # rest tick by tick: see fx_pa)
                    if not ok or (v + x < h and (v - self.fo_pa[i] + x < h - self.fo_hi[i]
                                                 or self.fc_pa[i] > _CARRY_FAULT_PA)):
                        # it filled and the reading did not follow, or it reads that far
                        # below where the bound stood above it as the fill opened
                        self.sensor_fault(i)
                        self.glitch[i] = 0 if ok else 1
                        blind = 1
                if blind:
                    blocked[j] = 1        # its pump may be filling it unseen
                    self.any_blocked = 1
                    self.trip = 1
            elif no_fill[i] and not blind:
                no_fill[i] = 0
            if not ok:
                if prev_on[i]:
                    lost_hi = 1                 # (see _relieve_lost)
                if not blind:
                    # (a lost read: a vent down to atmosphere goes on, see sensor_fault)
                    self.sensor_fault(i)
                    self.glitch[i] = 1          # (see glitch)
        if lost_hi:
            self._relieve_lost(real_pa, now_us)
        if shut_any:
            self.any_blocked = 1
            self.trip = 1

    def _still(self, i, v, n):
        # Channel i's reading v has not changed for n ticks: once as long as its pump's
        # worst fill takes the chamber from it to two follow steps under the limit (less
        # lead_s), a closed chamber's is probed (see _STILL_TICKS).
        ctrl = self.ctrl
        if self.still[i] or self.relief[i] or ctrl.open_in[i] or ctrl.open_out[i]:
            return                              # (a path open: its checks watch it)
        if v < self.fl_min[i]:
            return          # (below the range's floor: no vacuum path opens on it)
        h = v if v > 0 else 0
        k = self._rise_pa_ms(i, h)
        x = ctrl.limit_pa[i] - h - self.step_pa - self.step_pa
        t = n * (self.tick_us if self.tick_us else 10000) + self.lead_us
        if k > 0 and x > 0 and t < x // k * 1000:
            return
        self.still[i] = 1
        self.any_still = 1
        self.still_pa[i] = v
        self.still_us[i] = 0
        self.still_mode[i] = 3 if ctrl.venting[i] else ctrl.mode[i]
        self.still_set[i] = ctrl.desired_pa[i]
        ctrl.command(i, 2, self.plausible_lo_pa)   # DEPRESSURIZE, always open
        ctrl.follow_on[i] = 0

    def _unseen(self, i, v, b):
        # Channel i's reading v stands: no reading while it does (still 2); its
        # chamber's own air was at most b (the reading before it stood).
        self.still[i] = 2
        self.any_still = 1
        self.still_pa[i] = v
        self.sent[i] = 0
        self.relief_us[i] = 0
        # down to where a pump that starts as the sentinel watches cannot take it to
        # two follow steps under the limit before the sentinel shows it (b_ok: its
        # worst fill, fill_kpa_s, over the sentinel's watch)
        m = self.sw_pa_ms[i]
        w = self.onset_us + (4000 * self.step_pa // m if m > 0 else _LONG_US)
        lim = self.ctrl.limit_pa[i] - self.step_pa - self.step_pa
        lo, hi = -1, b if b > 0 else 0              # (the least h that is too high)
        while hi - lo > 1:
            h = (lo + hi) // 2
            k = self._rise_pa_ms(i, h)
            if k > 0 and (lim - h) * 1000 // k < w:
                hi = h
            else:
                lo = h
        t = 0
        if b > lo and self.vt_n[i]:
            r = self._rate(self.vt_p, self.vt_lo, i, 0)    # (the slowest, at atmosphere)
            t = (b - lo) * 1000 // r if r > 0 else _LONG_US
            if t > _LONG_US:
                t = _LONG_US
        elif b > lo:
            t = _LONG_US
        self.still_t[i] = t

    def _sentinel(self, i, k):
        # Channel k may watch channel i's fill pump (see still_t): k on that pump,
        # trusted, its reading plausible, no path of its own open, no relief. A
        # distrusted one (SENSOR) whose reading lives (it changed within _STILL_TICKS,
        # no probe of its own) watches too: a pump that runs raises its chamber and a
        # live reading shows it; with none a blind relief holds its vacuum path open to
        # the vacuum's floor (a frozen ch3 beside ch1, the two sensors crossed: -59.5 kPa
        # true, attacks13.py case13 3086 0 any any any 0)
        ctrl = self.ctrl
        v = self.last_pa[k]
        f = self.fault[k]
        return (k != i and ctrl.pump_in[k] == ctrl.pump_in[i]
                and (not f or (f == FAULT_SENSOR and not self.still[k] and (
                    (self.ticks - self.prev_tick[k]) & _COUNT_MASK) < _STILL_TICKS))
                and not self.relief[k] and not ctrl.open_out[k] and not ctrl.open_in[k]
                and self.shut_us[k] >= self.lead_us and self.sw_pa_ms[k] > 0
                and self.plausible_lo_pa <= v <= ctrl.limit_pa[k])

    def _relieve_unseen(self, i, dt):
        # A tick of the relief of channel i, whose reading stands (see still_t): its
        # vacuum path open while the slowest vent may not yet have taken the chamber's
        # own air to atmosphere, or while no sentinel has watched its fill pump for as
        # long as a pump running with its pin low takes to raise the sentinel's reading
        # two follow steps (onset_s, and the slowest fill's half share);
        # then closed, its fill pump blocked, the sentinel's fill valve held open
        # (after_update). A sentinel whose reading rose: the pump runs, and the path
        # stays open from then on (the pump against the vacuum path: 25.8 kPa true on
        # the twin's ch5); one that is lost (a path of its own opens): the path opens
        # until another has watched as long.
        d = dt if 0 <= dt <= _LONG_US else _LONG_US
        ru = self.relief_us[i]
        if ru < _RELIEF_PROVEN - _LONG_US:
            self.relief_us[i] = ru + d
        s = self.sent[i]
        if s == _SENT_RAN:
            self._hold_open(i, 0)               # (the pump runs: no floor bound)
            return
        if s and not self._sentinel(i, s - 1):
            s = 0
        if not s:
            for k in range(self.ctrl.n):
                if self._sentinel(i, k):
                    s = k + 1
                    self.sent_lo[i] = self.last_pa[k]
                    self.sent_us[i] = 0
                    self.any_sent = 1
                    break
            self.sent[i] = s
            if not s:
                # no sentinel: open, but closed at its floor bound as with one (open
                # to the floor, a frozen ch7 whose pump-mates all vented: -59.7 kPa true
                # for 10 s, attacks14.py one freeze 7 0 walk 4.25); a sentinel found
                # later watches its pump from there
                self._hold_open(i)
                return
        k = s - 1
        v = self.last_pa[k]
        lo = self.sent_lo[i]
        if lo < 0:
            # (a closed chamber below atmosphere leaks up, at most as leak_tau_s lets
            # it: ch1 at its -16 kPa rest rose 3 kPa in 11 s, taken for the pump, and
            # ch3's blind relief went to -55.1 kPa true, attacks14.py one freeze 3 0
            # walk 2.0)
            m = self.leak_ms[k]
            lo += (-lo * (d // 1000) + m - 1) // m if m > 0 else -lo
            if lo > 0:
                lo = 0
        if v < lo:
            lo = v
        self.sent_lo[i] = lo
        if v - lo > self.step_pa + self.step_pa:
            self.sent[i] = _SENT_RAN            # it rose: the pump runs
            self._hold_open(i)
            return
        t = self.sent_us[i]
        if t < _LONG_US:
            self.sent_us[i] = t = t + d
        if t < self.onset_us + 4000 * self.step_pa // self.sw_pa_ms[k] or ru < self.still_t[i]:
            self._hold_open(i)
        else:
            self._pause(i)

    def _still_end(self, i):
        self.still[i] = 0
        k = 0
        for j in range(self.ctrl.n):
            k |= self.still[j]
        self.any_still = k

    def _probes(self, real_pa, dt):
        # Each running probe's tick (see _STILL_TICKS).
        still = self.still
        for i in range(self.ctrl.n):
            if still[i] == 1:
                self._probe_still(i, real_pa[i], dt)

    def _probe_still(self, i, v, dt):
        # A tick of channel i's probe (see _STILL_TICKS): its vacuum path open until
        # the reading changes (1: this tick is the probe's) or the proof's time runs
        # out with the reading where it stood (not the chamber's: a relief, blind).
        ctrl = self.ctrl
        ours = ctrl.mode[i] == 2 and ctrl.desired_pa[i] == self.plausible_lo_pa
        if not ours or self.fault[i] == FAULT_OVER_LIMIT:
            # a command took the channel (a person's, a gait's: its own checks watch
            # what it opens), or its reading is over the limit (that vent)
            self._still_end(i)
            return 0
        if v != self.still_pa[i]:
            # it moved: a live sensor, and the channel does what it did
            self._still_end(i)
            m = self.still_mode[i]
            if m == 3:
                ctrl.vent(i, v, self.last_us)
            elif m:
                ctrl.command(i, m, self.still_set[i])
            else:
                ctrl.off(i)
            return 0
        t = self.still_us[i] + (dt if 0 <= dt <= _LONG_US else _LONG_US)
        if t < self.onset_us + self.lead_us and self.fl_shut[i] != 1:
            # (a distrusted chamber's floor bound at the range's floor ends it: the
            # chamber is relieved blind, closed while its sentinel watches)
            self.still_us[i] = t
            ctrl.venting[i] = 0
            ctrl.follow_on[i] = 0
            return 1
        # it stood with the vacuum path open: no reading while it stands, and the
        # chamber a pump the board does not run may be filling is relieved blind
        self.relief_lost[i] = 0
        self._unseen(i, v, v)
        self.begin_relief(i)
        self.relief_top[i] = v
        self.relief_low[i] = v
        self.relief_from[i] = v
        self.relief_t0[i] = self.last_us
        return 1

    def _relieve_lost(self, real_pa, now_us):
        # A chamber last read above atmosphere lost its read this tick: nothing watches
        # it, and a pump the board does not run may be filling it (ch5 held at 25 kPa, 90 %
        # of its reads lost behind a pin-low pump: 38.3 kPa true before a read got through
        # over its limit, tools/redteam/attacks7.py ghost_dropout 0.9 5 hold). If another
        # channel's read came (not the whole bus: a dead bus closes every channel), each
        # such chamber is relieved, its vacuum path open through lost reads (_relieve).
        # One whose last reading rose two follow steps above the one before with no fill
        # path of its own open has shown a pump feeding it already (relief_lost 0: no
        # pause): ch6 read -12 kPa at its vacuum rest, then 16 kPa 0.4 s later, its reads
        # 99 % lost behind a pin-low pump, and the relief paused after 1 s and the pump
        # filled it to 68.9 kPa true (attacks7.py ghost_dropout_sweep 0.99 6 walk, draw 1).
        # One whose vacuum path was not open (held, filling) pauses as one whose sensor
        # has read since (relief_lost 2: bounded by the pump's worst fill, then blind
        # again): held at 24.4 kPa, read again 1-4 s later, a pause until that read let
        # a pin-low pump fill it to 39.5-65.6 kPa true (ghost_dropout_sweep 0.99 5 hold
        # 40: 5 of 40 draws); one venting as its reads went pauses until a reading comes
        # (a dead sensor mid-vent: near atmosphere, not the vacuum's floor).
        n = self.ctrl.n
        for i in range(n):
            if not self.implausible(real_pa[i]):
                break
        else:
            return
        prev = self.prev_pa
        for i in range(n):
            if (self.implausible(real_pa[i]) and self.prev_on[i]
                    and not self.relief[i]):
                if prev[i] <= self.relief_pa:
                    # last read at or below atmosphere (a vacuum rest, a vent's end):
                    # no relief while the pump's worst fill cannot take that reading to
                    # two follow steps under the limit (a read in that time is a
                    # glitch's end: no vacuum pulled blind, the gait goes on), then one
                    # with its vacuum path held open blind until a reading comes (ch6
                    # at its -12.7 kPa rest, walking, 99 % of its reads lost behind a
                    # pin-low pump: filled unseen to 41-67 kPa true, 18 of 40 draws
                    # over 38, attacks7.py ghost_dropout_sweep 0.99 6 walk 40)
                    b = self.blind_us[i]
                    d = self.dt_us
                    b += d if 0 <= d <= _LONG_US else _LONG_US
                    h = prev[i] if prev[i] > 0 else 0   # (from atmosphere at least)
                    k = self._rise_pa_ms(i, h)
                    x = self.ctrl.limit_pa[i] - h - self.step_pa - self.step_pa
                    if k > 0 and x > 0 and b < x // k * 1000:
                        self.blind_us[i] = b
                        continue
                    self.relief_lost[i] = 0
                elif (not self.ctrl.open_in[i]
                        and prev[i] - self.pprev_pa[i] > self.step_pa + self.step_pa):
                    self.relief_lost[i] = 0
                else:
                    self.relief_lost[i] = 1 if self.ctrl.open_out[i] else 2
                self.begin_relief(i)
                self.glitch[i] = 1
                self.relief_top[i] = prev[i]    # (its last reading, and when)
                self.relief_low[i] = prev[i]
                self.relief_from[i] = prev[i]
                self.relief_t0[i] = now_us

    def _spin(self, pumps, dt):
        # Each fill pump's share of its flow (sp_q), its pin (pumps) on over the last
        # tick (dt_us): 1 - exp(-t / spinup_s) from rest, in steps (see sp_q).
        sq = self.sp_q
        st = self.sp_tau
        d = dt if 0 <= dt <= _LONG_US else _LONG_US
        for j in range(len(sq)):
            if not st[j]:
                continue
            if pumps[j]:
                q = sq[j]
                k = (_SPIN_ONE - q) * d // (st[j] + d)
                sq[j] = q + k if k else _SPIN_ONE   # (the last steps round to none)
            else:
                sq[j] = 0

    def _win_begin(self, i, v, dt, nf, j):
        # Channel i's slowest-rise window begins (lead_s after its fill path opened,
        # its pump j shared by nf open paths), from its reading v and the lead carried
        # (win_c).
        self.win_on[i] = 1
        self.win_pa[i] = v
        k = -(self.win_c[i] << 4)       # (see win_c)
        a = self.ctrl.age_ticks[i]
        if a and self.onset_us <= self.lead_us:
            # a reading `a` ticks old shows the chamber then, lead_s less its age:
            # rising at the slowest fill already. Its age counted in the board's own
            # ticks: lead_s covers that many, and on slow ticks the reading may predate
            # the fill (tests/test_slow_ticks.py: 20/40 ms ticks faulted a healthy walk
            # asking their time's rise)
            t = self.tick_us
            r = self._win_rate(i, v, t if 0 < t < dt else dt, nf)
            q = self.sp_q[j]
            if q < _SPIN_ONE:
                r = r * q // _SPIN_ONE
            k += r * a
        self.win_min_pa[i] = k
        # (the reading as it shows the chamber: see win_e; a fill of a 3 kPa step may
        # close as its window starts)
        self.win_e[i] = v + k + (self.win_c[i] << 4)
        self.win_lag_pa[i] = -2 * self.follow_pa

    def _win_step(self, i, v, dt, nf, j, up=0, upt=1):
        # A tick (dt_us) of channel i's running slowest-rise window, reading v, its
        # pump j shared by nf open paths: the reading's lead over the slowest rise, its
        # age's allowance added (below 0: it rose slower: not the chamber's). The one
        # model of the check (sorx.desktop.rate_calibration.spinups replays fills
        # through it).
        follow = self.follow_pa
        age = self.ctrl.age_ticks[i]
        # (a pump shared by nf open paths gives each its share)
        sh = self.win_sh_us[i] > 0
        if sh:
            self.win_sh_us[i] -= dt
            nf = self.win_sh[i]
        r = self._win_rate(i, v, dt, nf)
        t = self.win_us[i]
        q = self.sp_q[j]
        # (as the pump spins up: the share of its rate it reached, or onset_s's,
        # whichever is less; see sp_q)
        if t < self.onset_us:
            self.win_us[i] = t + dt
            k = (t - self.lead_us) // 1000
            if q * self.ramp_ms < k * _SPIN_ONE:
                r = r * q // _SPIN_ONE
            else:
                r = r * k // self.ramp_ms
        elif q < _SPIN_ONE:
            r = r * q // _SPIN_ONE
        p = self.win_pa[i]
        w = self.win_min_pa[i] + r
        # the reading's lead over the slowest fill is held to the two follow steps it
        # starts with: a lead banked where the fill is fastest (from a vacuum, below
        # atmosphere) would otherwise excuse a reading that then rises too slowly (a
        # gain of 0.8 from -21 kPa: 39.8 kPa true before it tripped)
        k = v - p - (follow + follow)
        if w < k:
            w = k
        if upt > 8:
            upt = 8
        k = self.win_min_pa[i] + up - r * (upt - 1)
        if sh and up and w < k and p > 0:
            # (while the share changes the window asks the slower one, the chamber's
            # own rate already the new: the reading's lead (up this tick, upt ticks
            # since its last change) does not grow then, see win_sh; two fills stepped
            # up together, ch1's gain 0.8: 40.0 kPa true where alone it latched at
            # 34.4, attacks11.py shared_stairs_sweep)
            # (from above atmosphere: a vent up from vacuum on 30 ms ticks banks no
            # lead here, and held to it latched SENSOR on 2 of 3 healthy vents,
            # tests/test_slow_ticks.py vented_on_20_to_30_ms)
            w = k
        self.win_min_pa[i] = w
        k = w - v + p                   # (short of the slowest: win_lag_pa)
        # (less what the reading's age spans beyond its ticks' periods: a reading 4
        # ticks old behind 40 ms ticks is short of the slowest fill by 160 ms of it,
        # not a lag; the bound stood that far above a healthy reading and its shut
        # latched SENSOR, tests/test_slow_ticks.py hold5 [3])
        k -= self._aged_slow(r, age)
        if k > self.win_lag_pa[i]:
            self.win_lag_pa[i] = k
        k = v - p - w
        # (a reading `age` ticks old shows the chamber that long ago)
        a = self._aged(r, age)
        t = k + a                       # its lead left then (see win_c)
        self.win_e[i] = v + a           # (see win_e)
        # (the lead carried is one reading's, its noise no deficit: see win_c)
        c = self.nz_pa[i] - _NZ_QUIET_PA
        c = t + c + c if c > 0 else t
        if c > follow + follow:
            c = follow + follow
        self.win_c[i] = c >> 4 if c > 0 else 0
        return t

    def _slow_us(self, dt):
        # dt, or the last 8 ticks' time beyond 7 periods if more (a slow tick).
        t = 0
        for k in range(8):
            t += self.dts[k]
        t -= 7 * self.tick_us
        return t if t > dt else dt

    def _win_rate(self, i, v, dt, nf):
        # The rise the fill's slowest-rise window asks of channel i's reading v this
        # tick (dt_us), its pump shared by nf open paths.
        stall = self.stall_pa[i]
        if v >= 0:
            r = self.min_pa_ms[i] * (stall - v) // stall
        elif self.fb_n[i]:
            r = self._rate(self.fb_p, self.fb_lo, i, v)
        else:
            r = self.min_pa_ms[i]              # below atmosphere it fills no slower
        return r * dt // 1000 // nf

    def _aged(self, x, a):
        # x, an amount over this tick (dt_us), over the last `a` ticks' time instead
        # (a reading `a` ticks old: a slow tick among them shows that much more).
        dt = self.dt_us
        if a <= 0 or dt <= 0 or dt > _LONG_US:
            return x * a
        dts = self.dts
        k = self.dts_k
        t = 0
        n = a if a < 8 else 8
        while n:
            k = (k - 1) & _DTS_LAST
            t += dts[k]
            n -= 1
        if a > 8:
            t = t * a // 8
        return x * ((t << 4) // dt) >> 4

    def _aged_slow(self, x, a):
        # What _aged(x, a) counts beyond the `a` ticks' periods (0 on ticks of a
        # period): a reading that old on slow ticks shows the chamber that much longer ago
        # than a fill's allowances, counted in periods, provide for.
        dt = self.dt_us
        t = self.tick_us
        if a <= 0 or t <= 0 or dt <= 0 or dt > _LONG_US:
            return 0
        k = self._aged(x, a) - (x * a * ((t << 4) // dt) >> 4)
        return k if k > 0 else 0

    def _rate(self, ps, rs, i, v):
        # Rate table rs of channel i at pressure v (Pa), Pa per ms: linear between
        # its rows, the end rows' beyond them.
        if ps is self.vt_p:
            b = self.vt_b[i]
            e = b + self.vt_n[i] - 1
            hint = self.vt_q
        else:
            b = self.fb_b[i]
            e = b + self.fb_n[i] - 1
            hint = self.fb_q
        return self._rows_at(ps, rs, b, e, v, hint, i)

    def _fl_rate(self, i, v):
        # The vacuum path's fastest (vent_kpa_s) at v for channel i's floor bound, Pa
        # per ms: the calibration's table in measure mode too (which measures it: the
        # bound that no vent takes a chamber down faster holds while it is measured);
        # 0 with no table.
        n = self.vt_n[i] or self._vt_n0[i]
        if not n:
            return 0
        b = self.vt_b[i]
        return self._rows_at(self.vt_p, self.vt_hi, b, b + n - 1, v, self.vt_q, i)

    @staticmethod
    def _rows_at(ps, rs, b, e, v, hint, i):
        # Rows b..e of table rs at pressure v: linear between, the end rows' beyond;
        # hint[i] is the row channel i's last look found.
        if v <= ps[b]:
            return rs[b]
        if v >= ps[e]:
            return rs[e]
        # the first row at or above v (the rows increase), looked for from the row
        # the channel's last look found (its pressures move little between looks)
        q = b + hint[i]
        if q <= b or q > e:
            q = b + 1
        while ps[q] < v:
            q += 1
        while ps[q - 1] >= v:
            q -= 1
        hint[i] = q - b
        p0 = ps[q - 1]
        r0 = rs[q - 1]
        return r0 + (rs[q] - r0) * (v - p0) // (ps[q] - p0)

    def _vent(self, i, v, dt):
        # Channel i's vacuum path ran last tick: its reading falls no faster and no
        # slower than the path lets a chamber at that pressure empty (vent_kpa_s, its
        # pump shared by the open paths on it), else the reading is not the chamber's.
        ctrl = self.ctrl
        j = ctrl.pump_out[i]
        n = self.pump_vents[j]
        if (n and self.vt_n[i] and 0 <= dt <= _LONG_US and ctrl.pumps[j]
                and ctrl.valves[ctrl.valve_out[i]] and self.fault[i] != FAULT_SENSOR):
            self._vent_proves(i, dt, n)         # (a distrusted reading lowers no bound)
        b = self.vl_pa[i]
        if b != _NO_LOW:
            s = b
            b = self._vent_down(i, dt, n)       # (see vl_pa)
            a = ctrl.age_ticks[i]
            k = self.vl_k[i]
            if k < 255:
                k += 1
                self.vl_k[i] = k
            if a > k:
                a = k                           # (see vl_k)
            if a and b != _NO_LOW:
                # a reading `a` ticks old shows the chamber then, when the bound stood
                # a ticks' fall higher (the smaller of the fastest's there and here)
                s = s - b - 1                   # (this tick's fall, rounded down)
                up = b + self._aged(s, a)
                s2 = (self._rate(self.vt_p, self.vt_hi, i, up) * dt // self.vl_n[i]) // 1000
                b = up if s2 >= s else b + self._aged(s2, a)
            if b != _NO_LOW and self._vent_low(i, v, b):
                self.vw_on[i] = 0
                return
            if b != _NO_LOW and self.vw_on[i] == 1:
                # every _VL_CK_TICKS, past lead_s, a fresh reading less a noise step
                # (and the tick's fastest fall it is old) bounds the chamber below
                # from here on too (see vl_ck)
                k = self.vl_ck[i] + 1
                a = ctrl.age_ticks[i]
                if k >= _VL_CK_TICKS and a <= 1 and self.plausible_lo_pa <= v:
                    k = 0
                    c = v - self.step_pa - self._aged(
                        (self._rate(self.vt_p, self.vt_hi, i, v) * dt // self.vl_n[i] + 999)
                        // 1000, a)
                    if c > self.vl_pa[i]:
                        self.vl_pa[i] = c
                self.vl_ck[i] = k
        if (not n or not self.vt_n[i] or not ctrl.pumps[j] or not ctrl.valves[ctrl.valve_out[i]]
                or dt < 0 or dt > _LONG_US or self.fault[i] == FAULT_SENSOR
                or not self.plausible_lo_pa <= v <= self.plausible_hi_pa):
            self.vw_on[i] = 0
            return
        hi_r = self._rate(self.vt_p, self.vt_hi, i, v)
        if not self.vw_on[i] or self.vw_n[i] != n:
            # from here, lead_s at the fastest (the valves' delay at the old share, the
            # step the reading takes as the flow starts in its tube)
            self.vw_max_pa[i] = 2 * self.follow_pa + hi_r * self.lead_us // 1000 // n
            # (a reading older than lead_s, slow ticks among its age's, showed the chamber
            # before that: the rest of its age at the fastest too; ticks of 30, 30 and 40
            # ms, a reading 4 ticks old: attacks6.py pico_walks' 30,30,40 seed 1)
            t = self._aged(dt, ctrl.age_ticks[i]) - self.lead_us
            if t > 0:
                self.vw_max_pa[i] += hi_r * (t // 1000) // n
            self.vw_on[i] = 2
            self.vs_pa[i] = 0
            self.vw_n[i] = n
            self.vw_pa[i] = v
            self.vw_us[i] = 0
            self.vw_min_pa[i] = -_NO_MIN          # (none before lead_s)
            return
        h = hi_r * dt // 1000 // n
        self.vw_max_pa[i] += h
        fell = self.vw_pa[i] - v
        r = 0
        if self.vw_on[i] == 2:
            t = self.vw_us[i] + dt
            self.vw_us[i] = t
            if t >= self.lead_us:
                # past the delays and the reading's worst age: from here it falls at
                # least at the slowest vent (as the pump spins up, a share of it
                # growing to all of it at onset_s) and at most at the fastest
                # (vw_min_pa, vw_max2_pa count from the reading here, with its noise)
                # (a reading age_ticks old here shows the chamber that much earlier:
                # the next fresh one shows those ticks' fall at once, at most the
                # fastest's; vl_pa bounds where the chamber can be meanwhile)
                self.vw_on[i] = 1
                self.vs_pa[i] = 0
                self.vw_min_pa[i] = fell - 2 * self.follow_pa
                self.vw_max2_pa[i] = fell + 2 * self.follow_pa + self._aged(h, ctrl.age_ticks[i])
        else:
            r = self._rate(self.vt_p, self.vt_lo, i, v) * dt // 1000 // n
            t = self.vw_us[i]
            if t < self.onset_us:
                self.vw_us[i] = t + dt
                r = r * ((t - self.lead_us) // 1000) // self.ramp_ms
            self.vw_min_pa[i] += r
            self.vw_max2_pa[i] += h
            if v == self.prev_pa[i]:
                self.vs_pa[i] += r
            else:
                self.vs_pa[i] = 0
        slow = fell < self.vw_min_pa[i] - self._aged(r, ctrl.age_ticks[i]) or (
            r and self.vs_pa[i] > self.step_pa + self._aged(r, ctrl.age_ticks[i]))
        if (slow or fell > self.vw_max_pa[i]
                or (self.vw_on[i] == 1 and fell > self.vw_max2_pa[i])):
            if slow and self.fault[i] == FAULT_OVER_LIMIT and v > self.relief_pa:
                # an over-limit vent whose reading falls slower than its path empties
                # a chamber: air comes in as it goes out (a pump the board does not
                # run, a fill valve stuck open on it), so the path stays open, a
                # relief (closing it there let the chamber climb back from 34 to
                # 38.3 kPa true before the reading passed the limit again)
                self.begin_relief(i)
            else:
                self.sensor_fault(i)
            self.trip = 1
            self.vw_on[i] = 0

    def _vent_proves(self, i, dt, n):
        # Channel i's vacuum path ran dt more, n open paths on its pump: from lead_s
        # on the chamber falls at least at the slowest vent at the bound's pressure
        # (a share growing to all of it at onset_s), so vp_pa, where it stood below.
        t = self.vp_us[i]
        if t < self.onset_us:
            self.vp_us[i] = t + dt
        b = self.vn_pa[i]
        lo = self._rate(self.vt_p, self.vt_lo, i, b)
        hi = self._rate(self.vt_p, self.vt_hi, i, b)
        # (the rows hold 0.7 of the slowest and 1.15 of the fastest own rate over the
        # bands beside them, sorx.desktop.path_rates: their middle is the chamber's)
        r = (lo * 10 // 7 + hi * 20 // 23) // 2 if lo else hi * 20 // 23
        b -= r * dt // 1000 // n
        self.vn_pa[i] = b if b > self.plausible_lo_pa else self.plausible_lo_pa
        if t < self.lead_us:
            return
        b = self.vp_pa[i]
        r = self._rate(self.vt_p, self.vt_lo, i, b) * dt // 1000 // n
        if t < self.onset_us:
            r = r * ((t - self.lead_us) // 1000) // self.ramp_ms
        b -= r
        self.vp_pa[i] = b if b > self.plausible_lo_pa else self.plausible_lo_pa

    def _vent_from(self, i, lw, v):
        # A vacuum path opens on channel i, settled (closed or filling) since its
        # last: the bound from below starts at its lower bound or its reading, less a
        # follow step (unknown for an unproven or faulted chamber).
        self.vl_up[i] = 0
        self.vl_ck[i] = 0
        self.vl_k[i] = 0
        self.vl_n[i] = 0
        self.vl_sh[i] = 0
        if not self.fault[i] and self.proven[i] and self.plausible_lo_pa <= v:
            self._leak_closed(i, v)
        h = self.hi_pa[i]
        k = h - (v if v > 0 else 0)
        if not self.proven[i]:
            k = 0               # (a probe: until its reading moves, the bound knows nothing)
        elif (self.carry_off[i] or self.measuring) and not self.fault[i]:
            k = 0                               # (see glitch; measure mode: set_measure)
            self.carry_off[i] = 0
        self.vc_pa[i] = k if k > 0 else 0   # (see vc_pa)
        self.vr_pa[i] = self.vc_pa[i]
        self.vp_pa[i] = h
        self.vp_us[i] = 0
        self.vn_pa[i] = _NO_LOW if self.measuring else v   # (measure mode: set_measure)
        if (lw == _NO_LOW or self.fault[i] or not self.proven[i] or not self.vt_n[i]
                or not self.plausible_lo_pa <= v <= self.plausible_hi_pa):
            self.vl_pa[i] = _NO_LOW
            return
        v -= self.follow_pa
        self.vl_pa[i] = v if v > lw else lw

    def _leak_closed(self, i, v):
        # Channel i trusted, closed since its bound was last lowered (seen_us): the
        # bound falls now as the closed chamber's leak lets it (check_readings' rule,
        # in steps of a quarter of leak_tau_s, each tick counting at most _LEAK_TICKS
        # periods), to no less than the reading and a follow step (or the carry its
        # last follow step or a vent's end left above the reading). A closed chamber
        # not about to fill keeps its bound waiting (the tick's glance), and a vent
        # that opened on it took the bound's unleaked height for air it could not see
        # (vc_pa): ch4 held at 30 kPa, IDLE for 25 s (the chamber leaked to 19 kPa, its
        # bound stood at 29.6), a walk: that carry, 10.8 kPa, went on into the next
        # fill and latched SENSOR at its shut on a healthy robot (tools/redteam/
        # attacks9.py leak_then 4 30 25 walk; leak_then_sweep walk idle: 11 of 48);
        # a fill that opens in the tick its command comes (a walk's first tripod) took
        # it as the fill's carry the same way (leak_then 3 30 60 walk: 19.4 kPa).
        h = self.hi_pa[i]
        f = self.follow_pa
        # (no lower than what the last follow step or a vent's end left above the
        # reading: a carry, air the reading does not show, is not leak)
        if self.cq_pa[i] > f:
            f = self.cq_pa[i]
        if self.vl_up[i] > f:
            f = self.vl_up[i]
        if h <= v + f:
            return
        el = ticks_diff(self.last_us, self.seen_us[i])
        el = el // 1000 if el > 0 else 0
        if self.tick_us:
            k = (self.ticks - self.seen_tick[i]) & _COUNT_MASK
            m = k * _LEAK_TICKS * self.tick_us // 1000 if k < 100000 else _LEAK_MAX_MS
            if el > m:
                el = m
        if el > _LEAK_MAX_MS:
            el = _LEAK_MAX_MS
        tau = self.leak_ms[i]
        q = tau >> 2
        n = 16                                  # (at most 4 time constants)
        while el > 0 and n and h > v + f:
            c = el if el < q else q
            el -= c
            n -= 1
            h -= h // 1000 * (c * 1000 // (tau + c))
        if h < v + f:
            h = v + f
        self.hi_pa[i] = h
        self.closed_pa[i] = h
        self.seen_us[i] = self.last_us
        self.seen_tick[i] = self.ticks

    def _vent_down(self, i, dt, n):
        # The bound from below after dt us more of channel i's vacuum path, n open
        # paths on its pump (a smaller share counts _LOW_WAIT ticks late: its valve's
        # delay); _NO_LOW once the time is too long to step.
        if dt < 0 or dt > _VL_DT_US:
            self.vl_pa[i] = _NO_LOW
            return _NO_LOW
        k = self.vl_n[i]
        if not k or n < k:
            k = n if n > 0 else 1
            self.vl_sh[i] = 0
        elif n > k:
            s = self.vl_sh[i]
            if not s:
                self.vl_sh[i] = _LOW_WAIT
            elif s == 1:
                k += 1                          # (a share at a time)
                self.vl_sh[i] = 0
            else:
                self.vl_sh[i] = s - 1
        self.vl_n[i] = k
        b = self.vl_pa[i]
        b -= (self._rate(self.vt_p, self.vt_hi, i, b) * dt // k + 999) // 1000
        if b < self.plausible_lo_pa:
            b = self.plausible_lo_pa
        self.vl_pa[i] = b
        return b

    def _vent_low(self, i, v, b):
        # Channel i's reading v more than two follow steps below b, its bound from
        # below in a vent: not the chamber's (its noise's steps: see step_pa).
        if (v + self.step_pa + self.step_pa < b and not self.fault[i]
                and self.plausible_lo_pa <= v <= self.plausible_hi_pa):
            self.sensor_fault(i)
            self.trip = 1
            return 1
        return 0

    def _vent_tail(self, i, v, dt):
        # Channel i's vacuum path has closed: its bound from below falls on for the
        # valves' delay (dt 0 after it), and the reading stays within its reach.
        b = self.vl_pa[i]
        if dt:
            b = self._vent_down(i, dt, self.vl_n[i])
        if b != _NO_LOW:
            self._vent_low(i, v, b)

    def _vent_end(self, i, v):
        # The vent's fresh reading v after the valves' delay: the chamber holds at
        # least the bound from below (the lower bound's start); a reading that ended
        # below it (within two follow steps) hands the next fills' bound the rest.
        b = self.vl_pa[i]
        self.vl_pa[i] = _NO_LOW
        if self._vent_low(i, v, b):
            return
        if b > self.low_pa[i]:
            self.low_pa[i] = b
        if b > v:
            self.vl_up[i] = b - v
            if b > self.hi_pa[i]:
                self.hi_pa[i] = b
                self.closed_pa[i] = b
                self.ctrl.no_fill[i] = 1 if (b >= self.shut_pa[i]
                                           or self.fault[i] == FAULT_SENSOR) else 0
                self.watch[i] = 1

    def _vent_band(self, i, v):
        """Measure mode's time bound: channel i's vacuum path closed with its fresh
        reading v within the vent's band of atmosphere, where a gain reads true: the
        bound falls to it (a walk's vent to atmosphere otherwise left its 19 kPa
        bound, which the next session's first fill carried and latched SENSOR on: 72 of
        80 runs of tools/redteam/attacks12.py walk_measure_sweep)."""
        h = v if v > 0 else 0
        if h < self.hi_pa[i]:
            self.hi_pa[i] = h
            self.closed_pa[i] = h
            self.cq_pa[i] = h - v
            self.ctrl.no_fill[i] = 1 if h >= self.shut_pa[i] else 0

    def _fall(self, i, by_pa, now_us, t, up=0):
        # Channel i's reading fell by_pa since it last changed: faster than any
        # chamber's air leaves, its sensor is distrusted (a tick counts at least its
        # period, whatever the clock says).
        el = ticks_diff(now_us, self.prev_us[i]) // 1000
        k = (t - self.prev_tick[i]) & _COUNT_MASK
        if k > _FALL_MAX_MS:
            k = _FALL_MAX_MS
        by_ticks = k * (self.tick_us // 1000)
        if el < by_ticks:
            el = by_ticks
        if el >= _FALL_MAX_MS:
            return
        if up:
            # (a rise in a vent, its fill path shut: faster than the worst fill,
            # fill_kpa_s, and lead_s's worth of it and two follow steps (a fill below
            # atmosphere is faster: not judged): a tube come off mid-vent read atmosphere, 16 kPa
            # up in a tick, and the trusted vent ran on to -48.4 kPa true, attacks14.py
            # one tube_off 5 0 walk 8.0)
            if by_pa - self.fill_pa_ms[i] * el - self.rise_pa[i] - _FALL_NOISE_PA > 0:
                self.sensor_fault(i)
                self.trip = 1
            return
        k = by_pa - _FALL_PA_MS * el - _FALL_NOISE_PA
        if k > 0:
            if k > self.gap_pa[i]:
                self.gap_pa[i] = k              # (see gap_pa)
            self.sensor_fault(i)
            self.trip = 1

    def after_update(self, real_pa, now_us=0):
        """Per tick, after the controller: trusted readings lower the bound, failed
        checks latch sensor faults, and whose bound rises next tick is noted."""
        ctrl = self.ctrl
        if ctrl.any_failed:
            ctrl.any_failed = 0
            failed = ctrl.failed
            for i in range(ctrl.n):
                if failed[i]:
                    failed[i] = 0
                    self.sensor_fault(i)
        fault = self.fault
        if ctrl.any_followed:
            ctrl.any_followed = 0
            followed = ctrl.followed
            for i in range(ctrl.n):
                if followed[i]:
                    followed[i] = 0
                    v = real_pa[i]
                    # it moved with the pump: trusted (and what a vent left it below
                    # its chamber, vl_up)
                    h = v + self.vl_up[i]
                    # (the bound's carry above the reading, see fc_pa and vc_pa: the
                    # bound counts from atmosphere, so from the reading's part above it)
                    k = v if v > 0 else 0
                    q = 0
                    if ctrl.follow_up[i]:
                        k += self.fc_pa[i]
                        if v + self.fr_pa[i] > k:
                            k = v + self.fr_pa[i]
                        if v > 0:
                            # (what the hold ledger saw the reading fall past the leak,
                            # as a share of it: see dl_q)
                            q = _share_pa(v, self.dl_q[i])
                            k += q
                        if self.any_drop:
                            # (a fill's reading stands its tube's drop above the
                            # chamber: the bound is the chamber's, not the reading's)
                            d = self.drop_at(i, v, self.pump_fills[ctrl.pump_in[i]])
                            h -= d
                            k -= d
                    else:
                        c = self.vc_pa[i]
                        x = self.vn_pa[i] - v - self.step_pa
                        if x > c and v >= 0 and not self.measuring:
                            c = x               # (it fell faster than its chamber: vn_pa)
                        k += c
                        if self.vp_pa[i] < k:
                            k = self.vp_pa[i]
                        # (beside the reading: see vr_pa)
                        if self.vp_pa[i] - v < c:
                            c = self.vp_pa[i] - v
                        self.vr_pa[i] = c if c > 0 else 0
                        self.vq_pa[i] = v
                        self.vq_tick[i] = self.ticks
                    if k > h:
                        h = k
                    if h < 0:
                        h = 0
                    if fault[i] == FAULT_SENSOR and h < self.hi_pa[i]:
                        # evidence, but a distrusted reading lowers no bound (two
                        # swapped sensors probed at once move with each other's paths)
                        h = self.hi_pa[i]
                    elif self.time_bound and v > 0 and h < self.hi_pa[i]:
                        # measure mode's time bound: nothing tells a reading that reads
                        # low (a gain) from a weak pump, so a reading above atmosphere
                        # lowers no bound (a gain keeps atmosphere: a vent to it does,
                        # see _vent_band)
                        h = self.hi_pa[i]
                    self.hi_pa[i] = h
                    self.closed_pa[i] = h
                    self.cq_pa[i] = h - v - q   # (see cq_pa; the ledger's apart)
                    self.fo_pa[i] = v           # (see fo_pa)
                    self.fo_hi[i] = h
                    self.fx_pa[i] = 0
                    # (no_fill always says hi >= shut or distrusted: the tick's glance
                    # keeps both)
                    ctrl.no_fill[i] = 1 if h >= self.shut_pa[i] or fault[i] == FAULT_SENSOR else 0
                    if fault[i] == FAULT_SENSOR:
                        self.evidence[i] = 1
                    if self.probing[i]:
                        self.probing[i] = 0
                        r = self.resume_mode[i]
                        self.resume_mode[i] = 0
                        if r == 1:
                            ctrl.command(i, 1, self.resume_pa[i])   # what was asked
                        elif fault[i] == FAULT_SENSOR and v < -ctrl.vent_band_pa:
                            # below atmosphere, distrusted: closed, no fill path opened
                            # on its reading (a lagging one read -52 kPa as its fill
                            # took a pinched chamber from -58 to 44 kPa true,
                            # tools/redteam/attacks8.py lag_vent_up); below is safe
                            ctrl.off(i)
                        else:
                            ctrl.vent(i, v, now_us)     # proven: the vent to atmosphere
                    self.proven[i] = 1
        (o_in, o_out, mode, grow, watch, pumps, p_in, proven, fills, rising, closed, win_on,
         low, low_wait, hold_n, hold_a, hold_b, leak, fo_pa, fo_hi, sink_n, f_on, f_up,
         f_ref, win_e) = self._after_bufs
        follow = self.follow_pa
        follow2 = follow + follow
        fl_on = self.fl_on
        fl_vt = self.fl_vt
        follow3 = 3 * follow
        step2 = self.step_pa + self.step_pa     # (see step_pa)
        dt = self.dt_us
        dt_ms = dt // 1000 if 0 <= dt <= _LONG_US else -1
        hold_f = self.hold_f
        age = ctrl.age_ticks
        plo = self.plausible_lo_pa
        every = self.ticks & 7                  # one channel's lower bound leaks a tick
        vents = self.pump_vents
        p_out = ctrl.pump_out
        vg = self.vgrow
        vw_on = self.vw_on
        shut_us = self.shut_us
        rest = self.rest_pa
        lead = self.lead_us
        top = self.plausible_hi_pa
        glance = self.shut_glance
        probing = self.probing
        fills[:] = ctrl.no_pumps
        rising[:] = ctrl.no_pumps
        vents[:] = ctrl.no_pumps
        for i in range(ctrl.n):
            v = real_pa[i]
            # a trusted sensor would show a valve stuck open: its chamber fills only
            # while its path is open; a distrusted one may be filling whenever its
            # pump runs
            g = o_in[i]
            f = fault[i]
            lw = low[i]
            if (f == FAULT_SENSOR and not g and lw == _NO_LOW and glance
                    and not pumps[p_in[i]] and low_wait[i] and not probing[i]):
                # distrusted, no pump on its fill path, its vacuum path's wait running,
                # and either that path open (a relief's) or shut and at its rest: what
                # the steps below do for it, in short (the board's worst ticks:
                # tests/test_safety_glance.py holds the two equal; a probe's reading
                # is watched below: one that rises is a relief)
                if o_out[i]:
                    vents[p_out[i]] += 1
                    vg[i] = 1
                    win_e[i] = _NO_LOW          # (see win_e)
                    fl_on[i] = 0                # (see fl_l)
                    fl_vt[i] = now_us
                    if v <= follow:
                        self.fl_l[i] = self.fl_l0
                    shut_us[i] = 0
                    k = 1
                elif (shut_us[i] >= lead and plo <= v <= top and (
                        v - rest[i] <= step2 or v <= self.relief_pa or self.relief[i])):
                    # (what _shut does for it, distrusted and rested: its rest follows
                    # the reading, at most _REST_FALL_PA a tick)
                    k = v - rest[i]
                    if k:
                        rest[i] += k if -_REST_FALL_PA <= k <= _REST_FALL_PA else (
                            _REST_FALL_PA if k > 0 else -_REST_FALL_PA)
                    vg[i] = 0
                    vw_on[i] = 0
                    k = 1
                else:
                    k = 0
                if k:
                    if v - closed[i] > follow2:
                        rising[p_in[i]] = 1
                    watch[i] = 1
                    grow[i] = 0
                    win_on[i] = 0
                    low_wait[i] = _LOW_WAIT
                    hold_n[i] = 0
                    continue
            if o_out[i]:
                vents[p_out[i]] += 1
                vg[i] = 1
                win_e[i] = _NO_LOW              # (see win_e)
                fl_on[i] = 0                    # (see fl_l)
                fl_vt[i] = now_us
                if v <= follow:
                    self.fl_l[i] = self.fl_l0   # (vented to atmosphere)
                if self.probing[i] and plo <= v <= top:
                    # a probe's reading rises from its lowest with the vacuum path
                    # open and the fill shut: a pump the board does not run fills it
                    # (a link loss's vents beside it on the vacuum pump: 38.4 kPa true)
                    if v < self.rest_pa[i]:
                        self.rest_pa[i] = v
                    elif v - self.rest_pa[i] > step2 and v > self.relief_pa:
                        self.begin_relief(i)
            else:
                vg[i] = 0
                vw_on[i] = 0
            if g:
                fills[p_in[i]] += 1
            elif v - closed[i] > follow2:
                rising[p_in[i]] = 1             # above its bound
            elif mode[i] != 1 and lw != _NO_LOW and v - lw > follow3:
                # risen 2 follow steps since its vacuum closed, or since it last rose:
                # its lower bound follows the reading up, so only a reading that goes
                # on rising stays rising (one stuck above where its chamber rests
                # would otherwise excuse every slow fill on the pump)
                rising[p_in[i]] = 1
                low[i] = v - follow
                lw = v - follow
            if f:
                if not g and f == FAULT_SENSOR and pumps[p_in[i]]:
                    g = 1
                watch[i] = 1
            elif g or not proven[i]:
                watch[i] = 1
            else:
                watch[i] = 0
            if g and not grow[i]:
                if not f and proven[i] and plo <= v:
                    self._leak_closed(i, v)     # (its bound waited: see _leak_closed)
                    if win_e[i] != _NO_LOW:
                        self._win_fell(i, v, now_us)
                    if self._ledger(i, v) or self._fl_open(i, v, now_us):
                        f = fault[i]
                        lw = _NO_LOW
                else:
                    self.fl_on[i] = 0
                fo_pa[i] = v                    # a fill opens (see fo_pa)
                fo_hi[i] = self.hi_pa[i]
                k = self.hi_pa[i] - (v if v > 0 else 0)
                b = self.hi_pa[i] - v
                if v > 0:
                    # (the hold ledger's share stands apart: each follow step adds it)
                    c = _share_pa(v, self.dl_q[i])
                    k -= c
                    b -= c
                c = self.vq_pa[i] - v
                x = self.vn_pa[i] - v - self.step_pa
                if c > 0 and ((self.ticks - self.vq_tick[i]) & _COUNT_MASK) <= _TAIL_TICKS:
                    # just after a vent: its reading's fall since its last follow
                    # step is the sensor's lag behind the emptied chamber (up to lag_pa)
                    c = c if c < self.lag_pa else self.lag_pa
                    k -= c
                    b -= c
                    x -= c
                c = self.cq_pa[i]
                # (less what the last fills' bound rose beyond their share of the pump
                # since that step, fx_pa: the bound's slack, not a gap)
                if b - c - self.fx_pa[i] <= follow2 and k > c:
                    # a bound within two follow steps of where the last follow step
                    # left it above the reading stands where a healthy held chamber's
                    # does (its leak waits a follow step, the top-up opens on the
                    # reading's noise): no new gap, so the carry does not grow, and
                    # top-ups do not ratchet it up (see fc_pa)
                    k = c
                if self.vn_pa[i] >= 0:
                    # closed since a vent that left it above atmosphere: its reading
                    # stands below where the chamber's own vent left it (vn_pa), within
                    # the bound (an offset walking on after the vent: ch1 held at 30
                    # kPa, VENT, -6 kPa at 2 kPa/s from 0.71 s: 38.4 kPa true,
                    # offset_search.py vent seed 57)
                    self.vn_pa[i] = _NO_LOW
                    if x > b:
                        x = b
                    if x > k:
                        k = x
                if self.carry_off[i] or self.measuring:
                    # (see glitch; measure mode: the bound's gap is the measurement's
                    # ceiling over the chamber's fill, no air unseen, see set_measure)
                    k = 0
                    self.carry_off[i] = 0
                    self.vr_pa[i] = 0
                self.fc_pa[i] = k if k > 0 else 0   # (see fc_pa)
                k = self.vr_pa[i] if v < 0 else 0
                self.fr_pa[i] = k if k > 0 else 0   # (see vr_pa)
                self.vr_pa[i] = 0
                k = self.gap_pa[i]
                if not f and lw != _NO_LOW and lw - v > k:
                    # it opens on a reading below its chamber's lower bound, by less
                    # than the offset check's two follow steps: the bound counts from
                    # the lower bound (a gain of 0.9 and an offset of -2.2 kPa at
                    # rest, then 33 kPa: 38.2 kPa true, attacks10.py gain_offset)
                    k = lw - v
                if k:
                    # (the offset its reading was seen to have: see gap_pa)
                    if self.fc_pa[i] < k:
                        self.fc_pa[i] = k
                    if self.fr_pa[i] < k:
                        self.fr_pa[i] = k
                if low_wait[i]:
                    sink_n[i] = _SINK_TICKS     # as a vacuum closed (see sink_n)
            elif grow[i] and not g and not f:
                self.fl_wait[i] = _LOW_WAIT     # a fill closes (see fl_wait)
                self.win_us[i] = now_us         # (see win_e)
                if self.fl_on[i] == 1:
                    self.fl_on[i] = 2           # (see fl_l)
                    self.fl_us[i] = now_us
            grow[i] = g
            if not g:
                win_on[i] = 0
            if g or o_out[i] or pumps[p_in[i]]:
                if not f:
                    if g and self.ps_us[i] >= lead and plo <= v <= top:
                        k = self._pump_rise(i, v, dt)    # a fill opens (see ps_pa)
                        self.ps_us[i] = 0
                        if k:
                            f = fault[i]
                            lw = _NO_LOW
                    elif g or o_out[i] or not plo <= v <= top:
                        self.ps_us[i] = 0
                    elif self._pump_rise(i, v, dt):
                        f = fault[i]            # (see ps_pa)
                        lw = _NO_LOW
                if (g and not f and shut_us[i] >= lead and proven[i] and plo <= v <= top
                        and self.sag_pa[i] - v > step2 - (step2 >> 2)):
                    # a fill opens on a shut chamber read 1.5 follow steps below its
                    # floor (see sag_pa; a healthy walk's top-ups: 1.1 kPa at most,
                    # tools/redteam/attacks4.py healthy): the reading stepped down
                    # (a gain that dropped), not the chamber
                    k = self.sag_pa[i] - v      # (the whole step: see gap_pa)
                    if k > self.gap_pa[i]:
                        self.gap_pa[i] = k      # (see gap_pa)
                    self.sensor_fault(i)
                    self.trip = 1
                    f = fault[i]
                    lw = _NO_LOW
                shut_us[i] = 0
            elif plo <= v <= top:
                if not f:
                    self.ps_us[i] = 0           # (_shut's rest: see ps_pa)
                if self._shut(i, v, dt, 1):
                    self.trip = 1               # its reading stepped down (see sag_pa)
                    f = fault[i]
                    lw = _NO_LOW
            if o_out[i] or f == FAULT_SENSOR:
                if not low_wait[i]:
                    # a vacuum path opens on a settled chamber: its bound from below
                    # starts where the chamber stood (see vl_pa)
                    self._vent_from(i, lw, v)
                low[i] = _NO_LOW                # a vacuum path may be pulling it down
                low_wait[i] = _LOW_WAIT
                hold_n[i] = 0
                if o_out[i] and not f_up[i] and f_on[i]:
                    if self.fl_wait[i]:
                        # a vacuum path opens as a fill closes (a vent up to
                        # atmosphere, then the gait's depressurize): its follow
                        # check starts from a reading taken before the fill's last
                        # push, up to 4 ticks old, as a fill's after a vacuum does
                        # (sink_n): it counts from the highest reading of its first
                        # _SINK_TICKS (tools/redteam/attacks7.py hsearch 200 500 1,
                        # seeds 566 and 589: a false SENSOR)
                        self.fl_wait[i] = 0
                        sink_n[i] = _SINK_TICKS
                    if sink_n[i]:
                        sink_n[i] -= 1
                        if v > f_ref[i]:
                            f_ref[i] = v
            elif g:
                if sink_n[i]:
                    sink_n[i] -= 1
                    if f_up[i] and v < f_ref[i] and f_on[i]:
                        f_ref[i] = v            # (see sink_n)
                if not f and not low_wait[i] and proven[i]:
                    # a fill only raises it (to the reading less its tube's drop)
                    k = v - follow
                    if self.any_drop:
                        k -= self.drop_at(i, v, fills[p_in[i]] or 1)
                    if lw < k:
                        low[i] = k
                hold_n[i] = 0
            else:
                if low_wait[i]:
                    if self.vl_pa[i] != _NO_LOW:
                        # (the valves' delay: see vl_pa; not in the wait for a fresh reading)
                        self._vent_tail(i, v, dt if low_wait[i] > 1 else 0)
                    if low_wait[i] > 1 or age[i] <= 1:
                        low_wait[i] -= 1    # (its last wait: for a fresh reading)
                    if not low_wait[i] and proven[i] and plo <= v:
                        low[i] = v - follow     # closed since: it can only leak
                        if (self.time_bound and not f
                                and v <= ctrl.vent_band_pa + (self.step_pa >> 1)):
                            # (within the band, and its noise: ch7 vented to 0.9 kPa
                            # true read 1.05 at the vent's end, its 27.9 kPa bound from a
                            # hold stood into the next session, whose first fill latched
                            # SENSOR on a healthy robot: attacks14.py after_measure 1 0.5
                            # 5 5)
                            self._vent_band(i, v)
                        if self.vl_pa[i] != _NO_LOW:
                            self._vent_end(i, v)
                elif lw > 0 and (i & 7) == every:
                    # a closed chamber above atmosphere loses at most lw * dt / tau
                    # (eight ticks of it, once in eight)
                    tau = leak[i]
                    low[i] = lw - (lw * 8 * dt_ms + tau - 1) // tau if dt_ms >= 0 else _NO_LOW
                k = self.fl_wait[i]
                if k and (k > 1 or age[i] <= 1):
                    self.fl_wait[i] = k - 1
                    if (k == 1 and lw != _NO_LOW and not f and plo <= v
                            and v - follow > low[i]):
                        low[i] = v - follow     # (see fl_wait)
                if f or v < _HOLD_MIN_PA or not proven[i]:
                    hold_n[i] = 0
                else:
                    # its window means (see _HOLD_W)
                    k = hold_n[i]
                    t = dt_ms if 0 <= dt_ms <= _HOLD_MAX_MS else _HOLD_MAX_MS + 1
                    if k < _HOLD_SKIP:
                        self.dq_n[i] = 0
                        hold_a[i] = 0
                        hold_b[i] = 0
                        self.hold_ta[i] = 0
                        self.hold_tb[i] = 0
                        hold_n[i] = k + 1
                    elif k < _HOLD_SKIP + _HOLD_W:
                        hold_a[i] += v
                        hold_n[i] = k + 1
                        hold_f[i] = 0
                        t += self.hold_ta[i]
                        self.hold_ta[i] = t if t <= _HOLD_MAX_MS else _HOLD_MAX_MS + 1
                    else:
                        hold_b[i] += v
                        if age[i] <= 1:
                            hold_f[i] += 1
                        t += self.hold_tb[i]
                        self.hold_tb[i] = t if t <= _HOLD_MAX_MS else _HOLD_MAX_MS + 1
                        if k < _HOLD_SKIP + _HOLD_W + _HOLD_W - 1:
                            hold_n[i] = k + 1
                        else:
                            self._hold(i)
        if self.any_sent:
            self._sentinels()

    def _sentinels(self):
        # The sentinels' fill valves held open, their pump's pin low (see still_t):
        # after the controller, so the tick's pins carry them.
        ctrl = self.ctrl
        sent = self.sent
        k = 0
        for i in range(ctrl.n):
            s = sent[i]
            if s and s != _SENT_RAN:
                if self.relief[i] and self.still[i] == 2:
                    ctrl.valves[ctrl.valve_in[s - 1]] = 1
                    k = 1
                else:
                    sent[i] = 0
        self.any_sent = k

    def _fl_tick(self, i, v, dt, nf, j):
        # A tick (dt_us) of channel i's fill in the fill ledger (see fl_l), reading v,
        # its pump j shared by nf open paths: the slowest fill's rise past the valves'
        # delay (a change of the pump's share, for which the valves' delay would hold
        # the slower share, leaves the fill unjudged).
        # Its lead as the reading shows the chamber (the rise asked less the slowest
        # fill over the reading's age), or fl_l0 if unjudged.
        if nf != self.fl_n[i]:
            if self.fl_n[i]:
                self.fl_on[i] = 0
                return self.fl_l0
            self.fl_n[i] = nf
        t = self.fl_us[i]
        self.fl_us[i] = t + dt
        d = self.valve_us - t
        if d >= dt:
            return self.fl_l0
        r = self._win_rate(i, v, dt, nf)
        k = self._win_rate(i, v, dt - d, nf) if d > 0 else r
        q = self.sp_q[j]
        if q < _SPIN_ONE:
            r = r * q // _SPIN_ONE
            k = k * q // _SPIN_ONE
        k += self.fl_req[i]
        self.fl_req[i] = k
        a = self.ctrl.age_ticks[i]
        if a:
            k -= self._aged(r, a)
            if k < 0:
                k = 0
        return self.fl_l[i] + 2 * self.nz_pa[i] + v - self.fl_v0[i] - k

    def _fl_open(self, i, v, now_us):
        # Channel i's fill opens, trusted, at v: the fill ledger judges the fills since
        # its last opening (see fl_l); 1 if that latched SENSOR.
        on = self.fl_on[i]
        el = ticks_diff(now_us, self.fl_us[i]) if on == 2 else 0
        self.fl_on[i] = 1
        self.fl_us[i] = 0
        if v < -self.follow_pa or 0 <= ticks_diff(now_us, self.fl_vt[i]) < self.fl_gap_us:
            # (from below atmosphere, or a chamber that may still vent: unjudged)
            self.fl_on[i] = 0
            return 0
        if on == 2 and 0 <= el < self.fl_gap_us:
            return 0                    # (one fill with the last)
        k = self.fl_req[i]
        self.fl_req[i] = 0
        p = self.fl_v0[i]
        self.fl_v0[i] = v
        t = self.fl_n[i]
        self.fl_n[i] = 0
        if on != 2 or el < 0:
            return 0
        if t and k > 0 and not self.sp_tau[self.ctrl.pump_in[i]]:
            # the fill's first valve_s, which its reading as it ran was not asked for
            # (it lags the valves' opening): from one opening's reading to the next the
            # shut's own delay gives that time back (a valve acts its delay after each
            # command, to open or to shut), so here half of it is asked of a fill that
            # outlasted it (the other half: a slow tick's share at either end; a pump
            # that spins up is asked none; a healthy teleop's top-ups shorter than
            # valve_s, asked it, latched SENSOR: attacks6.py healthy 40 0, 2 of 40). A
            # gain of 0.85 told up in 3 kPa steps on slow ticks fell short of the
            # slowest fill by less than a whole valve_s a fill: 39.9 kPa true
            # (tools/redteam/stairs_ticks.py 13 0.85 3: 7 of 10 over 38)
            k += self._win_rate(i, p, self.valve_us >> 1, t)
        el //= 1000
        t = self.leak_ms[i]
        if el > t:
            return 0                    # (closed longer than its leak's time constant)
        # (less the fastest leak over the time closed: from v now, v (e^x - 1) for x =
        # el / leak_ms, below v (x + 0.75 x^2) for x up to 1)
        t = el * 1000 // t
        e = (v if v > 0 else 0) // 10
        k = self.fl_l[i] + v - p - k + e * (t + 3 * t * t // 4000) // 100
        if k > self.fl_l0:
            k = self.fl_l0
        self.fl_l[i] = k
        if k + 2 * self.nz_pa[i] >= 0:
            return 0
        self.fl_l[i] = self.fl_l0 >> 1
        self.sensor_fault(i)
        self.trip = 1
        return 1

    def _win_fell(self, i, v, now_us):
        # channel i's fill opens at v, trusted: what its reading fell since the last
        # window's end beyond the chamber's fastest leak comes off the lead that window
        # carries (see win_e; a comment, not a docstring: the module compiles from
        # source on a Pico's heap, which holds a docstring's text while it parses)
        e = self.win_e[i]
        self.win_e[i] = _NO_LOW
        el = ticks_diff(now_us, self.win_us[i]) // 1000
        if el < 0:
            return
        if el > _LEAK_MAX_MS:
            el = _LEAK_MAX_MS
        # (less its fastest leak over the time closed, and twice the readings' noise:
        # two readings, see nz_pa)
        k = e - v - (e // 1000 * (el * 1000 // (self.leak_ms[i] + el)) if e > 0 else 0)
        k -= self.nz_pa[i] << 1
        if k > 0:
            k = self.win_c[i] - (k >> 4)
            self.win_c[i] = k if k > 0 else 0

    def _ledger(self, i, v):
        # Channel i's fill opens, trusted, v plausible: the hold ledger takes the holds'
        # sum since the last fill (dq_q into dl_q, never below 0); 1 if that latched
        # SENSOR.
        k = self.dl_q[i] + self.dq_q[i]
        self.dq_q[i] = 0
        if k < 0:
            k = 0
        if k < _DQ_FAULT:
            self.dl_q[i] = k
            return 0
        # (a drift that comes back after a clear needs half the evidence)
        self.dl_q[i] = _DQ_FAULT >> 1
        # hold on hold its reading fell that much faster than any chamber leaks: a
        # gain or an offset that drifts, the chamber above the reading by three times
        # that (the windows see a third to a half of a hold's fall: not its first
        # window, nor its last partial one, and _DQ_BIAS a window); every fill after
        # a clear carries it (see gap_pa)
        if v > 0:
            k = 3 * _share_pa(v, k if k < _DQ_ONE else _DQ_ONE)
            if k > _DQ_CLAMP_PA:
                k = _DQ_CLAMP_PA
            k += self.gap_pa[i]
            self.gap_pa[i] = k if k < self.plausible_hi_pa else self.plausible_hi_pa
        self.sensor_fault(i)
        self.trip = 1
        return 1

    def _lead_step(self, dt):
        # A tick's share of a lead_s wait: at most its period. The readings' age is in
        # ticks (a board's schedule), so a slow tick (60 ms) shows a reading from before
        # it and the wait lasts lead_s in ticks too (a healthy chamber relieved as its
        # fill's lagging reading came in).
        k = dt if 0 <= dt <= _LONG_US else self.lead_us
        if 0 < self.tick_us < k:
            k = self.tick_us
        return k

    def _shut(self, i, v, dt, sag_on):
        # Channel i shut (its paths closed, its fill pump off), its reading v
        # plausible: after lead_s it rests at rest_pa, and a rise two follow steps above
        # it, above atmosphere, is a relief (an uncommanded rise). With sag_on, a reading
        # that stays 1.5 follow steps below its floor (sag_pa) is a sensor fault: 1 if
        # that latched here.
        t = self.shut_us[i]
        rest = self.rest_pa
        lead = self.lead_us
        follow = self.step_pa                   # (see step_pa)
        f = self.fault[i]
        judge = sag_on and not f
        if t < lead:
            # the highest reading while the valves close (the noise's top)
            self.shut_us[i] = t + self._lead_step(dt)
            if not t or v > rest[i]:
                rest[i] = v
            self.nz_last[i] = v         # (the fill's step is not noise: see nz_pa)
            if judge:
                sag = self.sag_pa
                if not t or v < sag[i]:
                    sag[i] = v          # (the lowest: see sag_pa)
                self.sag_n[i] = 0
            if f != FAULT_SENSOR:
                self.ema_pa[i] = rest[i]    # (from the noise's top: see ema_pa)
                self.ema_n[i] = 0
            return 0
        if v - rest[i] > follow + follow and v > self.relief_pa and not self.relief[i]:
            self.begin_relief(i)        # it rose, shut: an uncommanded rise
            return 0
        if f != FAULT_SENSOR:
            k = self.nz_last[i]
            if v != k:
                # (the readings' noise: see nz_pa; one step counts at most a follow
                # step; a distrusted channel's is not used, nor measured: the tick's
                # glance skips it)
                self.nz_last[i] = v
                k = v - k if v > k else k - v
                if k > follow:
                    k = follow
                n = self.nz_n[i]
                if n < _NZ_CHANGES:
                    n += 1
                    self.nz_n[i] = n
                self.nz_pa[i] += (k - self.nz_pa[i]) // n
            # the readings' mean (8 ticks) above its lowest since the valves closed: a
            # slow rise shows there long before one reading stands two follow steps
            # above a rest that follows it (see ema_pa)
            e = self.ema_pa
            m = e[i] + ((v - e[i]) >> 3)
            e[i] = m
            k = self.ema_n[i]
            if k < _EMA_SETTLE:
                self.ema_n[i] = k + 1
                self.ema_lo[i] = m
            elif m < self.ema_lo[i]:
                self.ema_lo[i] = m
            elif (v + v > self.ctrl.limit_pa[i] and not self.relief[i]
                    and m - self.ema_lo[i] > self._ema_step(i)):
                self.begin_relief(i)    # it rose, shut: an uncommanded rise
                return 0
        latched = 0
        if judge:
            sag = self.sag_pa
            k = sag[i] - v
            if k > follow + (follow >> 1) and self.proven[i]:
                # below its floor (see sag_pa): the floor waits
                k = self.sag_n[i] + 1
                self.sag_n[i] = k
                if k >= _SAG_TICKS:
                    k = sag[i] - v              # (the whole step: see gap_pa)
                    if k > self.gap_pa[i]:
                        self.gap_pa[i] = k      # (see gap_pa)
                    self.sensor_fault(i)
                    latched = 1
            else:
                self.sag_n[i] = 0
                sag[i] -= k if -_REST_FALL_PA <= k <= _REST_FALL_PA else (
                    _REST_FALL_PA if k > 0 else -_REST_FALL_PA)
        # it follows the chamber (a leak, a drift) both ways, at most _REST_FALL_PA a
        # tick: it settles at the noise's middle (a rest that only fell sank to the
        # noise's lowest, and at 0.6 kPa of noise a reading's top then lay two follow
        # steps above it)
        k = v - rest[i]
        rest[i] += k if -_REST_FALL_PA <= k <= _REST_FALL_PA else (
            _REST_FALL_PA if k > 0 else -_REST_FALL_PA)
        return latched

    def _ema_step(self, i):
        # How far a shut chamber's running mean may rise above its lowest (see
        # nz_pa): _EMA_MIN_PA, _EMA_NOISE times the readings' noise, two follow steps
        # at most.
        k = self.nz_pa[i] * _EMA_NOISE
        f = self.step_pa
        if k < _EMA_MIN_PA:
            return _EMA_MIN_PA
        return k if k < f + f else f + f

    def _pump_rise(self, i, v, dt):
        # Channel i closed, trusted, its fill pump running for another channel (or its
        # fill opening now), v plausible: after lead_s (or at once if it rested shut,
        # _shut's rest) its reading rests at ps_pa, and a rise 1.5 follow steps above it
        # is the pump's air through a fill valve stuck open (or a reading that lags its
        # chamber): SENSOR, and above atmosphere a relief (its fill pump blocked). 1 if
        # that latched.
        t = self.ps_us[i]
        lead = self.lead_us
        rest = self.ps_pa
        if not t and self.shut_us[i] >= lead:
            rest[i] = self.rest_pa[i]
            t = self.ps_us[i] = lead
        if t < lead:
            self.ps_us[i] = t + self._lead_step(dt)
            if not t or v > rest[i]:
                rest[i] = v
            return 0
        k = v - rest[i]
        if k > self.step_pa + (self.step_pa >> 1) and not self.relief[i]:
            self.sensor_fault(i)
            self.trip = 1
            if v > self.relief_pa:
                self.begin_relief(i)
            return 1
        rest[i] += k if -_REST_FALL_PA <= k <= _REST_FALL_PA else (
            _REST_FALL_PA if k > 0 else -_REST_FALL_PA)
        return 0

    def _hold(self, i):
        # Two windows of a closed chamber's readings are in: compare their means.
        a = self.hold_a[i] // _HOLD_W
        b = self.hold_b[i] // _HOLD_W
        # the fastest leak over one window (the longer of the two, as their ticks took it)
        el = self.hold_ta[i]
        if self.hold_tb[i] > el:
            el = self.hold_tb[i]
        if el > _HOLD_MAX_MS:
            self.hold_n[i] = 0                  # (not judged: see _HOLD_MAX_MS)
            return
        # the means' noise grows as the square root of how few readings were fresh
        q = (_HOLD_W << 8) // (self.hold_f[i] or 1)
        r = 16
        while r * r < q:
            r += 1
        # (el / 4: a * el stays a small int up to plausible_kpa's 200 kPa)
        leak = a * (el >> 2) // (self.leak_ms[i] >> 2)
        if a - b > leak + _HOLD_PA * r // 16:
            # closed, it read falling faster than any chamber leaks: its reading
            # drifts (the chamber may be above what it reads)
            self.sensor_fault(i)
            self.trip = 1
            self.hold_n[i] = 0
            return
        # (the ledger: see dq_q; a's difference to b, window on window, telescopes, so
        # its sum's noise is the first window's and the last's, not each pair's)
        k = a - b - leak
        if not self.dq_n[i]:
            # the first window after the paths close holds the chamber's settling
            # (a leg that catches up with its pressure: -30..+50 a pair on the twin)
            self.dq_n[i] = 1
            k = 0
        elif k > _DQ_CLAMP_PA:
            k = _DQ_CLAMP_PA
        elif k < -_DQ_CLAMP_PA:
            k = -_DQ_CLAMP_PA
        # (a share of the mean, or of _DQ_FLOOR_PA below it: a low hold's noise in Pa
        # is a larger share of a small mean, and summed hold on hold at 0.4 kPa of noise
        # a 7 kPa hold, a staircase's low steps, passed 3 % on healthy sensors; a drift
        # there leaves the chamber far under its limit, and at the holds that matter the
        # share is the mean's)
        k = self.dq_q[i] + k * _DQ_ONE // (a if a > _DQ_FLOOR_PA else _DQ_FLOOR_PA) - _DQ_BIAS
        self.dq_q[i] = k if -_DQ_ONE <= k <= _DQ_ONE else (_DQ_ONE if k > 0 else -_DQ_ONE)
        # the window's mean is a close lower bound (its noise and half a window's
        # leak below it)
        # (and a longer window's longer half of a leak than 100 Hz ticks' window)
        b -= _HOLD_LOW_PA
        k = el - _HOLD_W * (self.tick_us // 1000)
        if k > 0:
            b -= leak * k // (el + el)
        if b > self.low_pa[i]:
            self.low_pa[i] = b
        self.hold_a[i] = self.hold_b[i]
        self.hold_b[i] = 0
        self.hold_f[i] = 0
        self.hold_ta[i] = self.hold_tb[i]
        self.hold_tb[i] = 0
        self.hold_n[i] = _HOLD_SKIP + _HOLD_W

    def _suspect_pump(self, i, j, real_pa):
        # Channel i's fill on pump j was slow: every other closed chamber on j may
        # have taken the air; one whose reading rose since it closed likely did (its
        # valve sticks open): it is distrusted too.
        ctrl = self.ctrl
        follow = self.follow_pa
        for k in range(ctrl.n):
            if k != i and ctrl.pump_in[k] == j and not ctrl.open_in[k]:
                v = real_pa[k]
                if not self.fault[k] and (v - self.closed_pa[k] > follow or (
                        self.low_pa[k] != _NO_LOW and v - self.low_pa[k] > 2 * follow)):
                    self.sensor_fault(k)
                if self.hi_pa[k] < self.shut_pa[k]:
                    self.hi_pa[k] = self.shut_pa[k]
                    self.carry_off[k] = 1   # (a precaution, not a gap: see glitch)
                self.closed_pa[k] = self.hi_pa[k]
                ctrl.no_fill[k] = 1
                self.watch[k] = 1

    def probe(self, i, real_pa, now_us):
        """A VENT of a channel whose sensor is faulted: its vacuum path, until the
        reading falls two follow steps (evidence: then the vent to atmosphere) or the
        sensor check gives up (the channel closes)."""
        v = real_pa
        if self.relief[i]:
            return                          # its vacuum path is held open already
        if self.implausible(v) or self.fl_shut[i] == 1:
            self.ctrl.off(i)                # (fl_shut: at its floor bound)
            return
        # below the hysteresis band, so that the path opens
        self.ctrl.command(i, 2, v - 2 * self.follow_pa - self.ctrl.eps_pa[i])  # DEPRESSURIZE
        self.ctrl.follow_on[i] = 0          # followed from this reading
        self.probing[i] = 1
        self.rest_pa[i] = v                 # (its lowest reading since: after_update)

    def clear(self, ch, real_pa):
        """Clear channel ch's fault if its cause is gone; the channel is left OFF."""
        if not isinstance(ch, int) or not 1 <= ch <= self.ctrl.n:
            return BAD_CHANNEL
        i = ch - 1
        v = real_pa[i]
        if self.implausible(v) or v > self.ctrl.limit_pa[i]:
            return FAULT_PERSISTS
        f = self.fault[i]
        if f == FAULT_ZERO or self.relief[i]:
            return FAULT_PERSISTS
        if f == FAULT_SENSOR and not self.evidence[i]:
            return UNPROVEN
        if f == FAULT_SENSOR and self.glitch[i]:
            self.carry_off[i] = 1               # (see glitch)
        if f:
            self.fault[i] = FAULT_NONE
            self.fl_pa[i] = _NO_LOW             # (trusted: no floor bound)
            self.fl_shut[i] = 0
            k = 0
            for j in range(self.ctrl.n):
                if self.fl_pa[j] != _NO_LOW:
                    k = 1
            self.any_fl = k
            self.over[i] = 0
            self.shut_us[i] = 0             # (its rest, floor and base start afresh)
            self.ps_us[i] = 0
            self.ctrl.off(i)
            self.ctrl.no_fill[i] = 1 if self.hi_pa[i] >= self.shut_pa[i] else 0
        return OK
