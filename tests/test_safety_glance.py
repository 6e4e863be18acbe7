"""check_readings' and after_update's short paths for a distrusted, shut channel
(Safety.shut_glance) do what their full checks do: on drawn states of every channel (faults, bounds, modes,
paths, readings at and around the bound, the shut and the limit, implausible ones,
reliefs running, paused or proven, a vent's bound from below, a fill's follow start),
one tick with the short path and one without leave the safety and the controller
alike in every buffer and flag. The short paths are the board's worst tick's saving
(tools/bench_pico.py: every channel distrusted on the emulated Pico); a change to
the full checks that a short path does not follow fails here."""
import copy

from hypothesis import given, settings, strategies as st

from fake_hal import FakeHAL
from sorx import calibration
from sorx.core import Core
from sorx.safety import (_NO_LOW, _RELIEF_DISPROVED, _RELIEF_PROVEN, FAULT_SENSOR,
                         INVALID_PA)
from sorx.ticks import ManualClock

N = 8
CAL = calibration.load()


def _core():
    hal = FakeHAL()
    hal.age_ticks = bytearray((1, 2, 3, 4, 1, 2, 3, 4))
    hal.zero_faults = []
    clock = ManualClock()
    core = Core(hal, clock, CAL, None, 0)
    return core, clock


def _state(obj):
    """Every int and buffer of obj (on CPython the core's buffers are lists)."""
    return {k: (bytes(v) if isinstance(v, bytearray) else list(v)
                if isinstance(v, list) or hasattr(v, "typecode") else v)
            for k, v in vars(obj).items()
            if (isinstance(v, (int, bytearray, list)) or hasattr(v, "typecode"))
            and k != "shut_glance"}


channel = st.fixed_dictionaries({
    # (weighted toward the short path's state and its edges)
    "fault": st.sampled_from((FAULT_SENSOR,) * 5 + (0, 1, 3)),
    "grow": st.sampled_from((0, 0, 0, 0, 0, 1)),
    "mode": st.sampled_from((0, 0, 2, 2, 1)),
    "proven": st.integers(0, 1),
    "probing": st.integers(0, 1),
    "over": st.integers(0, 1),
    "no_fill": st.integers(0, 1),
    "vgrow": st.integers(0, 1),
    "vw_on": st.integers(0, 2),                               # a vacuum path's check
    "hi": st.sampled_from(("shut", "shut", "shut", "limit", "shut-1", "low", "zero")),
    # a relief: none, running (its proof's time), proven, paused
    "relief": st.sampled_from((None,) * 6 + (0, 200000, _RELIEF_PROVEN, _RELIEF_DISPROVED)),
    "vl": st.sampled_from(("none", "none", "v", "v+3f")),     # a vent's bound from below
    "fo": st.sampled_from(("h", "low")),                      # where a fill's check starts
    "v": st.sampled_from(("h", "h+f", "h+f+1", "limit", "limit+1", "zero", "low",
                          "invalid", "huge")),
})


@settings(max_examples=25, deadline=None)
@given(st.lists(channel, min_size=N, max_size=N), st.integers(0, 3))
def test_the_short_path_leaves_every_buffer_as_the_full_checks_do(chans, warm):
    core, clock = _core()
    for _ in range(warm):                         # some history: prev, seen, bounds
        clock.advance_us(10000)
        core.tick()
    s, c = core.safety, core.ctrl
    follow = s.follow_pa
    readings = []
    for i, ch in enumerate(chans):
        shut, limit = s.shut_pa[i], c.limit_pa[i]
        h = {"shut": shut, "shut-1": shut - 1, "limit": limit, "low": shut // 3,
             "zero": 0}[ch["hi"]]
        s.fault[i] = ch["fault"]
        s.grow[i] = ch["grow"]
        s.watch[i] = 1 if ch["fault"] or ch["grow"] else s.watch[i]
        c.mode[i] = ch["mode"]
        s.proven[i] = ch["proven"]
        s.probing[i] = ch["probing"]
        s.over[i] = ch["over"]
        c.no_fill[i] = ch["no_fill"]
        s.vgrow[i] = ch["vgrow"]
        s.vw_on[i] = ch["vw_on"]
        s.hi_pa[i] = h
        s.fo_pa[i] = h if ch["fo"] == "h" else -20000
        s.fo_hi[i] = h
        r = ch["relief"]
        s.relief[i] = r is not None
        s.relief_us[i] = r or 0
        s.relief_top[i] = h
        s.relief_low[i] = h - follow
        readings.append({"h": h, "h+f": h + follow, "h+f+1": h + follow + 1,
                         "limit": limit, "limit+1": limit + 1, "zero": 0,
                         "low": -20000, "invalid": INVALID_PA, "huge": 10 ** 6}[ch["v"]])
        v = readings[-1] if readings[-1] != INVALID_PA else 0
        s.vl_pa[i] = {"none": _NO_LOW, "v": v, "v+3f": v + 3 * follow}[ch["vl"]]
    s.any_relief = int(any(s.relief))
    other = copy.deepcopy(core)
    other.safety.shut_glance = 0                  # the full checks on every channel
    clock.advance_us(10000)
    now = clock.ticks_us()
    for k in (core, other):
        p = k.pressure_pa
        for i in range(N):
            p[i] = readings[i]
        k.safety.check_readings(p, now)
    assert _state(core.safety) == _state(other.safety)
    assert _state(core.ctrl) == _state(other.ctrl)


def test_the_short_path_runs_and_writes_what_the_full_checks_write():
    """(the test above compares something: the short path runs, and each of its writes
    shows)"""
    core, clock = _core()
    s = core.safety
    for i in range(N):
        s.fault[i] = FAULT_SENSOR
        s.watch[i] = 1
        s.hi_pa[i] = s.shut_pa[i] + 1000 * i
        s.closed_pa[i] = 0
        s.over[i] = 1
        core.ctrl.no_fill[i] = 0
        s.seen_us[i] = 0
        s.seen_tick[i] = 0
    s.hi_pa[7] = core.ctrl.limit_pa[7]        # over the limit: never the short path
    core.pressure_pa[7] = core.ctrl.limit_pa[7] + 1
    other = copy.deepcopy(core)
    other.safety.shut_glance = 0
    clock.advance_us(10000)
    now = clock.ticks_us()
    for k in (core, other):
        k.safety.check_readings(k.pressure_pa, now)
    assert list(s.closed_pa[:7]) == list(s.hi_pa[:7]) and not any(s.over[:7]) and s.over[7]
    assert all(core.ctrl.no_fill[:7]) and all(core.ctrl.blocked[j] for j in core.ctrl.pump_in)
    assert s.trip and s.any_blocked and all(t == now for t in s.seen_us)
    assert _state(s) == _state(other.safety) and _state(core.ctrl) == _state(other.ctrl)


after = st.fixed_dictionaries({
    # (weighted toward the short path's state and its edges)
    "fault": st.sampled_from((FAULT_SENSOR,) * 7 + (0, 1, 3)),
    "open_in": st.sampled_from((0,) * 7 + (1,)),
    "open_out": st.sampled_from((0,) * 5 + (1, 1)),
    "pump": st.sampled_from((0,) * 5 + (1,)),
    "low_wait": st.sampled_from((5, 5, 5, 5, 1, 0)),
    "low": st.sampled_from(("none",) * 5 + ("v",)),
    "rest": st.sampled_from(("v",) * 4 + ("v+1", "v-30", "v+30", "v-5000", "v+5000")),
    "shut_us": st.sampled_from(("lead",) * 4 + ("long", "lead-1", "zero")),
    "v": st.sampled_from((0, 0, 0, 20000, -20000, INVALID_PA, 10 ** 6)),
    "closed": st.sampled_from(("v", "v-3f")),
    "mode": st.sampled_from((0, 0, 2, 1)),
    "grow": st.sampled_from((0, 0, 0, 1)),
    "hold_n": st.sampled_from((0, 0, 7, 200)),
    "flags": st.integers(0, 15),              # watch, win_on, vw_on, vgrow
    "relief": st.sampled_from((0, 0, 0, 1)),
})


@settings(max_examples=25, deadline=None)
@given(st.lists(after, min_size=N, max_size=N), st.integers(0, 3))
def test_after_updates_short_path_leaves_every_buffer_as_its_full_pass_does(chans, warm):
    core, clock = _core()
    for _ in range(warm):
        clock.advance_us(10000)
        core.tick()
    s, c = core.safety, core.ctrl
    follow = s.follow_pa
    p = core.pressure_pa
    for i, ch in enumerate(chans):
        v = ch["v"]
        p[i] = v
        s.fault[i] = ch["fault"]
        c.open_in[i] = ch["open_in"]
        c.open_out[i] = ch["open_out"]
        c.pumps[c.pump_in[i]] = ch["pump"]
        s.low_wait[i] = ch["low_wait"]
        s.low_pa[i] = _NO_LOW if ch["low"] == "none" else v - follow
        s.rest_pa[i] = {"v": v, "v+1": v + 1, "v-30": v - 30, "v+30": v + 30,
                        "v-5000": v - 5000, "v+5000": v + 5000}[ch["rest"]]
        s.shut_us[i] = {"lead": s.lead_us, "long": 10 ** 6, "lead-1": s.lead_us - 1,
                        "zero": 0}[ch["shut_us"]]
        s.closed_pa[i] = v if ch["closed"] == "v" else v - 3 * follow
        c.mode[i] = ch["mode"]
        s.grow[i] = ch["grow"]
        s.hold_n[i] = ch["hold_n"]
        k = ch["flags"]
        s.watch[i] = k & 1
        s.win_on[i] = (k >> 1) & 1
        s.vw_on[i] = (k >> 2) & 1
        s.vgrow[i] = (k >> 3) & 1
        s.relief[i] = ch["relief"]
    s.any_relief = int(any(s.relief))
    other = copy.deepcopy(core)
    other.safety.shut_glance = 0                  # the full pass on every channel
    clock.advance_us(10000)
    now = clock.ticks_us()
    for k in (core, other):
        k.safety.dt_us = 10000
        k.safety.after_update(k.pressure_pa, now)
    assert _state(core.safety) == _state(other.safety)
    assert _state(core.ctrl) == _state(other.ctrl)


def test_after_updates_short_path_runs_and_writes_what_its_full_pass_writes():
    """(the test above compares something: the short path runs, and its writes show)"""
    core, clock = _core()
    s, c = core.safety, core.ctrl
    for i in range(N):
        core.pressure_pa[i] = 0
        s.fault[i] = FAULT_SENSOR
        s.low_pa[i] = _NO_LOW
        s.low_wait[i] = 1
        s.rest_pa[i] = 0
        s.shut_us[i] = s.lead_us
        s.closed_pa[i] = -10 ** 5 if i == 0 else 0     # ch1 reads above its bound
        s.watch[i] = 0
        s.grow[i] = 0
        s.win_on[i] = 1
        s.vw_on[i] = 1
        s.vgrow[i] = 1
        s.hold_n[i] = 7
    c.open_in[7] = 1                             # filling: never the short path
    c.open_out[6] = 1                            # a probe's vacuum path open
    s.shut_us[6] = 7
    other = copy.deepcopy(core)
    other.safety.shut_glance = 0
    for k in (core, other):
        k.safety.after_update(k.pressure_pa, clock.ticks_us())
    assert all(s.watch) and not any(s.vgrow[:6]) and not any(s.win_on[:7])
    assert not any(s.vw_on[:6]) and s.vw_on[6]
    assert all(w == 5 for w in s.low_wait[:7]) and not any(s.hold_n) and s.grow[7]
    assert s.vgrow[6] and not s.shut_us[6] and s.pump_vents[c.pump_out[6]]
    assert s.pump_rising[c.pump_in[0]]
    assert _state(s) == _state(other.safety) and _state(c) == _state(other.ctrl)
