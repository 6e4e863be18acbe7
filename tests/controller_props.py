"""SPEC section 4's invariants of Algorithm 1, written once against any controller
class, so that test_pressure_control.py checks the real one and test_mutants.py shows
that every property fails on a deliberately broken one."""
from hypothesis import HealthCheck, given, settings, strategies as st

from sorx.pressure_control import DEPRESSURIZE, OFF, PRESSURIZE

N = 8
EPS = [5000, 10000] * 4
LIMIT = [36000, 50000] * 4
modes = st.sampled_from([OFF, PRESSURIZE, DEPRESSURIZE])
pressures = st.integers(-40000, 60000)
# beyond the limits too: the controller must cut at its limit even for a command
# that validation would have refused
desireds = st.integers(-20000, 60000)

SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def _prepare(cls, data):
    """A controller with random commands, taken through a random history of readings."""
    c = cls(EPS, LIMIT)
    for i in range(N):
        c.command(i, data.draw(modes), data.draw(desireds))
    for _ in range(data.draw(st.integers(0, 4))):
        c.update([data.draw(pressures) for _ in range(N)])
    return c


def prop_never_both_paths(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        c.update([data.draw(pressures) for _ in range(N)])
        for i in range(N):
            assert not (c.open_in[i] and c.open_out[i]), "channel %d opens both paths" % i
            assert not (c.valves[c.valve_in[i]] and c.valves[c.valve_out[i]])
    return check


def prop_other_mode_off(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        c.update([data.draw(pressures) for _ in range(N)])
        for i in range(N):
            m = c.mode[i]
            if m == PRESSURIZE:
                assert not c.open_out[i] and not c.valves[c.valve_out[i]]
            elif m == DEPRESSURIZE:
                assert not c.open_in[i] and not c.valves[c.valve_in[i]]
            elif not c.venting[i]:
                assert not c.open_in[i] and not c.open_out[i]
    return check


def prop_no_chatter_between_thresholds(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        readings = []
        for i in range(N):
            d, e = c.desired_pa[i], c.eps_pa[i]
            if c.mode[i] == PRESSURIZE:
                readings.append(data.draw(st.integers(d - e, d - 1)))
            elif c.mode[i] == DEPRESSURIZE:
                readings.append(data.draw(st.integers(d + 1, d + e)))
            else:
                readings.append(0)
        before = bytes(c.open_in) + bytes(c.open_out)
        c.update(readings)
        for i in range(N):
            if c.mode[i] != OFF and readings[i] <= c.limit_pa[i]:
                assert c.open_in[i] == before[i] and c.open_out[i] == before[N + i], \
                    "channel %d changed state between thresholds" % i
    return check


def prop_opens_and_closes_at_the_thresholds(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        readings = [data.draw(pressures) for _ in range(N)]
        c.update(readings)
        for i in range(N):
            p, d, e = readings[i], c.desired_pa[i], c.eps_pa[i]
            if c.mode[i] == PRESSURIZE:
                if p < d - e and p <= c.limit_pa[i]:
                    assert c.open_in[i], "below desired-eps but not pressurizing"
                if p >= d:
                    assert not c.open_in[i], "at/above desired but still pressurizing"
            elif c.mode[i] == DEPRESSURIZE:
                if p > d + e:
                    assert c.open_out[i], "above desired+eps but not depressurizing"
                if p <= d:
                    assert not c.open_out[i], "at/below desired but still depressurizing"
    return check


def prop_over_limit_cuts_pressurization(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        # one channel where Algorithm 1 alone would pressurize: commanded above its
        # limit (as a command that slipped past validation), reading over the limit
        j = data.draw(st.integers(0, N - 1))
        d = data.draw(st.integers(LIMIT[j] + EPS[j] + 2, LIMIT[j] + 30000))
        c.command(j, PRESSURIZE, d)
        readings = [data.draw(st.integers(LIMIT[i] + 1, 200000)) if data.draw(st.booleans())
                    else data.draw(pressures) for i in range(N)]
        readings[j] = data.draw(st.integers(LIMIT[j] + 1, d - EPS[j] - 1))
        c.update(readings)
        for i in range(N):
            if readings[i] > c.limit_pa[i]:
                assert not c.open_in[i] and not c.valves[c.valve_in[i]]
                assert not c.pumps[c.pump_in[i]] or any(
                    c.open_in[k] for k in range(N) if c.pump_in[k] == c.pump_in[i])
    return check


def prop_mode_change_closes_old_paths(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        c.update([data.draw(pressures) for _ in range(N)])
        i = data.draw(st.integers(0, N - 1))
        old = c.mode[i]
        new = data.draw(modes.filter(lambda m: m != old))
        c.command(i, new, data.draw(desireds))
        if old == PRESSURIZE:
            assert not c.open_in[i], "pressurize path left open by a mode change"
        if old == DEPRESSURIZE:
            assert not c.open_out[i], "depressurize path left open by a mode change"
    return check


def prop_shared_pumps_run_iff_needed(cls, **overrides):
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = _prepare(cls, data)
        c.update([data.draw(pressures) for _ in range(N)])
        for j in range(len(c.pumps)):
            need = any((c.pump_in[i] == j and c.open_in[i]) or
                       (c.pump_out[i] == j and c.open_out[i]) for i in range(N))
            assert bool(c.pumps[j]) == need, "pump %d on=%d but needed=%s" % (j, c.pumps[j], need)
    return check


def prop_reopened_path_gets_a_fresh_follow_window(cls, **overrides):
    """A path closed between ticks (a command) and opened again is watched from when
    it reopened: a reading that has not moved yet is not a stuck sensor until the
    full follow time has passed since then (the controller's fast path for closed
    channels relies on every closing clearing the old window)."""
    @settings(SETTINGS, **overrides)
    @given(st.data())
    def check(data):
        c = cls(EPS, LIMIT)
        i = data.draw(st.integers(0, N - 1))
        mode = data.draw(st.sampled_from([PRESSURIZE, DEPRESSURIZE]))
        d, stuck = (20000, -10000) if mode == PRESSURIZE else (-10000, 20000)
        readings = [0] * N
        readings[i] = stuck                 # far from d: the path opens; never moves
        step = data.draw(st.integers(1000, 50000))
        held = data.draw(st.integers(0, c.follow_us - step))
        c.command(i, mode, d)
        t = 0
        while True:
            c.update(readings, t)
            assert (c.open_in[i] or c.open_out[i]) and not c.failed[i]
            if t + step > held:
                break
            t += step
        via = data.draw(st.sampled_from([OFF, PRESSURIZE, DEPRESSURIZE]).filter(
            lambda m: m != mode))
        c.command(i, via, 0)                # closed between two ticks ...
        c.command(i, mode, d)               # ... and opened again
        first = t = t + step
        while t - first < c.follow_us:
            c.update(readings, t)
            assert not c.failed[i], "stuck-sensor fault %d us after the path reopened" % (
                t - first)
            t += step
    return check


PROPERTIES = {
    "never_both_paths": prop_never_both_paths,
    "other_mode_off": prop_other_mode_off,
    "no_chatter": prop_no_chatter_between_thresholds,
    "thresholds": prop_opens_and_closes_at_the_thresholds,
    "over_limit": prop_over_limit_cuts_pressurization,
    "mode_change": prop_mode_change_closes_old_paths,
    "shared_pumps": prop_shared_pumps_run_iff_needed,
    "fresh_follow": prop_reopened_path_gets_a_fresh_follow_window,
}
