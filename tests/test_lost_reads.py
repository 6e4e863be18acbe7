"""A sensor that loses reads (the HAL's INVALID_PA: a loose connector, a bus error):
Algorithm 1 cannot judge by a lost read, so on one a fill path closes and never
opens, a vacuum path stays as it is (a relief's opens), and a vent waits for a
reading; judged on the twin running the board's own Firmware by the TRUE pressure
(tools/redteam/attacks7.py ghost_dropout prints the figures)."""
import pytest
from hypothesis import example, given, settings, strategies as st

from sorx.pressure_control import DEPRESSURIZE, OFF, PRESSURIZE, PressureController
from sorx.safety import INVALID_PA
from sorx.sim2d import faults as F
from sorx import gaits, protocol as P

LIMIT_KPA = 36.0
MARGIN_KPA = 2.0


def _dropout(b, ch, share, seed=3):
    """ch's reading is INVALID_PA on `share` of its reads (seeded)."""
    import random
    r = random.Random(seed)

    def f(out):
        if r.random() < share:
            out[ch - 1] = INVALID_PA
    F.wrap_read(b, f)


@settings(max_examples=3, deadline=None, derandomize=True)
@given(case=st.sampled_from([(2, 0.5, "walk"), (6, 0.5, "walk"), (2, 0.9, "walk"),
                             (5, 0.5, "hold")]))
def test_a_relief_keeps_its_vacuum_path_through_lost_reads(case):
    """A pump running with its pin low behind ch's stuck fill valve, ch's sensor losing
    a share of its reads: each lost read closed the relief's vacuum path (a
    depressurize to the plausible floor, and INVALID_PA lies below it): 47.4, 51.2,
    64.2 and 51.2 kPa true."""
    ch, share, what = case
    b = F.Bench()
    if what == "walk":
        b.walk()
    else:
        b.channel(ch, 25.0)
    b.run(2.0)
    F.ghost_pump(b, ch)
    _dropout(b, ch, share)
    b.run(6.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    assert b.tw.core.safety.fault[ch - 1], "the lost reads latch a sensor fault"


@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=st.sampled_from([3, 1, 5]))
def test_a_held_chamber_whose_reads_are_mostly_lost_is_relieved(seed):
    """ch5 held at 25 kPa, a pump running with its pin low behind its stuck fill
    valve, 90 % of its reads lost: the first lost read of a chamber above atmosphere
    begins a relief (its vacuum path open through the lost reads). Before: the lost
    read latched SENSOR and closed the channel, the pump filled it unseen until a read
    got through over the limit (38.3 kPa true at seed 3; 33.2 at 1; 34.1 at 5)."""
    b = F.Bench()
    b.channel(5, 25.0)
    b.run(2.0)
    F.ghost_pump(b, 5)
    _dropout(b, 5, 0.9, seed)
    vac = []
    for _ in range(20):
        b.run(0.1)
        vac.append(b.plant.valves[b.plant.valve_out[4]])
    b.run(1.0)
    assert b.peak_kpa[4] <= LIMIT_KPA, b.peak_kpa[4]
    assert b.tw.core.safety.fault[4] == 2
    assert sum(vac) >= 18, vac       # its vacuum path open through the lost reads


def test_a_read_that_fell_short_of_the_slowest_vent_keeps_a_lost_relief_open():
    """ch5 held at 25 kPa, a pump running with its pin low behind its stuck fill valve,
    99 % of its reads lost (draw 1: one read 0.4 s into the relief, standing where the
    relief began, then none for 6 s): that read fell short of what the slowest vent
    takes a chamber of its own air down, so a pump feeds it and the relief holds its
    vacuum path through the lost reads. Before: no evidence short of follow_s, the
    relief paused after 1 s of lost reads and the pump filled the closed chamber to
    68.9 kPa true (tools/redteam/attacks7.py ghost_dropout_sweep 0.99 5 hold)."""
    b = F.Bench()
    b.channel(5, 25.0)
    b.run(2.0)
    F.ghost_pump(b, 5)
    _dropout(b, 5, 0.99, 1)
    vac = []
    for _ in range(30):
        b.run(0.1)
        vac.append(b.plant.valves[b.plant.valve_out[4]])
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
    assert b.tw.core.safety.fault[4] == 2
    assert sum(vac) >= 28, vac       # its vacuum path open through the lost reads


@settings(max_examples=3, deadline=None, derandomize=True)
@given(read_at=st.integers(1, 60), gap=st.integers(110, 250))
@example(5, 216)    # attacks7.py ghost_dropout_sweep 0.99 5 hold 20's draw 19: 57.7 kPa
def test_a_paused_lost_relief_whose_sensor_has_read_opens_again(read_at, gap):
    """ch5 held at 25 kPa, a pump running with its pin low behind its stuck fill valve;
    its reads lost but one, `read_at` ticks after the first lost read, then none for
    `gap` ticks (99 % lost: one a second, and gaps of 1-2.5 s): the relief begun on the
    lost read paused after 1 s blind, and the pump filled the closed chamber unseen
    until the next read (draw 19: 57.7 kPa true). Its sensor read since the relief
    began (it lives, its reads are rare): the pause lasts as long as the pump's worst
    fill takes its highest reading to two follow steps under the limit, then its
    vacuum path opens blind again."""
    b = F.Bench()
    b.channel(5, 25.0)
    b.run(2.0)
    F.ghost_pump(b, 5)
    n = [0]

    def f(out):
        n[0] += 1
        if n[0] != read_at + 1 and n[0] <= read_at + 1 + gap:
            out[4] = INVALID_PA
    F.wrap_read(b, f)
    b.run((read_at + gap) / 100.0 + 0.3)
    assert b.peak_kpa[4] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[4]
    assert b.tw.core.safety.fault[4] == 2


@settings(max_examples=4, deadline=None, derandomize=True)
@given(hold_kpa=st.sampled_from([20.0, 25.0, 30.0]), gap=st.integers(110, 400),
       ch=st.sampled_from([1, 5, 7]))
@example(25.0, 300, 5)    # attacks7.py ghost_dropout_sweep 0.99 5 hold 40's draw 23: 65.6 kPa
def test_a_lost_relief_that_has_not_read_since_it_began_opens_again(hold_kpa, gap, ch):
    """ch held at hold_kpa (closed), a pump running with its pin low behind its stuck
    fill valve, every read of ch lost for `gap` ticks, then its reads back (99 % lost:
    gaps of 1-4 s; draws 23, 25, 28, 32 and 39 of 40 read nothing for the relief's
    first second): the relief begun on the lost read of a CLOSED chamber paused after
    1 s blind until a reading came, and the pump filled it unseen (39.5-65.6 kPa true).
    Its pause is bounded as a relief's whose sensor has read (the pump's worst fill
    from its last reading), then its vacuum path opens blind again."""
    b = F.Bench()
    b.channel(ch, hold_kpa)
    b.run(2.0)
    F.ghost_pump(b, ch)
    n = [0]

    def f(out):
        n[0] += 1
        if n[0] <= gap:
            out[ch - 1] = INVALID_PA
    F.wrap_read(b, f)
    b.run(gap / 100.0 + 0.5)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa[ch - 1]
    assert b.tw.core.safety.fault[ch - 1] == 2


@settings(max_examples=2, deadline=None, derandomize=True)
@given(ch=st.sampled_from([2, 6, 8]), seed=st.integers(0, 39))
@example(6, 0)      # attacks7.py ghost_dropout_sweep 0.99 6 walk 40's draw 0: 41.5 kPa
@example(2, 1)
def test_a_chamber_unread_at_its_vacuum_rest_is_relieved(ch, seed):
    """Walking, a pump running with its pin low behind ch's stuck fill valve, 99 % of
    ch's reads lost: a chamber last read at its vacuum rest began no relief on a lost
    read, and the pump filled it unseen until a read came over its limit (ch6: 18 of 40
    draws over 38 kPa, up to 67.1; ch2: 6 of 40, up to 56.0). Unread for as long as the
    pump's worst fill takes its last reading (from atmosphere at least) to two follow
    steps under the limit, it is relieved, its vacuum path open blind."""
    b = F.Bench()
    b.walk()
    b.run(2.0)
    F.ghost_pump(b, ch)
    _dropout(b, ch, 0.99, seed)
    b.run(3.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, (ch, seed, b.peak_kpa[ch - 1])
    assert b.tw.core.safety.fault[ch - 1] == 2


def test_a_loose_connector_at_atmosphere_pulls_no_vacuum():
    """The other side: ch5 idle at atmosphere, one read in two lost (a loose connector):
    each gap is shorter than the pump's worst fill takes a chamber from atmosphere to
    two follow steps under the limit, so no relief begins and no vacuum is pulled
    blind (the chamber stays at atmosphere, not at the vacuum's floor)."""
    b = F.Bench()
    b.run(1.0)
    _dropout(b, 5, 0.5, 0)
    lo = 0.0
    vac = 0
    for _ in range(30):
        b.run(0.1)
        lo = min(lo, b.true_kpa(4))
        vac += b.plant.valves[b.plant.valve_out[4]]
    assert b.tw.core.safety.fault[4] == 2
    assert not b.tw.core.safety.relief[4] and not vac
    assert lo > -1.0, lo


@pytest.mark.parametrize("ch", [2, 6])
def test_a_lost_read_after_a_closed_chambers_rise_keeps_its_relief_open(ch):
    """Walking, a pump running with its pin low behind ch's stuck fill valve, 99 % of
    ch's reads lost (draw 1): ch read at its vacuum rest (-13, -12 kPa), then 4.7 / 16.1
    kPa 0.4 s later with no fill path open, then lost again: that rise shows a pump
    feeding it, and the relief begun on the lost read holds its vacuum path with no
    pause. Before: it paused after 1 s of lost reads and the pump filled the closed
    chamber to 65.6 / 68.9 kPa true (attacks7.py ghost_dropout_sweep 0.99 CH walk)."""
    b = F.Bench()
    b.walk()
    b.run(2.0)
    F.ghost_pump(b, ch)
    _dropout(b, ch, 0.99, 1)
    b.run(3.0)
    assert b.peak_kpa[ch - 1] <= LIMIT_KPA + MARGIN_KPA, b.peak_kpa
    assert b.tw.core.safety.relief[ch - 1]
    assert b.plant.valves[b.plant.valve_out[ch - 1]]   # its vacuum path still open


def test_a_vent_goes_on_through_lost_reads_and_ends_when_every_read_is_lost():
    """VENT after a stand, ch1 (two legs, 26 kPa) losing half its reads: it reaches
    atmosphere (a lost read closed it, 20.6 kPa true left in the chamber); every read
    lost: its vacuum path closes within follow_s of its last follow step, not at the
    vacuum's floor."""
    ends = []
    for share in (0.5, 1.0):
        b = F.Bench()
        b.send(P.SET_GAIT, gait=gaits.STAND, height_mm=136)
        b.run(2.0)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0)
        b.run(0.3)
        _dropout(b, 1, share)
        b.run(4.0)
        ends.append(b.true_kpa(0))
        assert b.tw.core.safety.fault[0] == 2          # (SENSOR: the lost reads)
        assert not b.plant.pumps[b.plant.pump_out[0]]  # the vacuum path ended
    assert -2.0 <= ends[0] <= 2.0, ends
    assert ends[1] > -10.0, ends


def _ctrl():
    c = PressureController([500] * 2, [36000] * 2,
                           ([0, 2], [0, 1], [1, 3], [2, 3], 4, 4))
    c.lost_pa = -95000
    return c


def test_algorithm_1_on_a_lost_read():
    """A lost read opens no fill, closes an open one, keeps an open vacuum path and a
    moving vent's (no settling on it), and opens a depressurize to the floor."""
    c = _ctrl()
    lost = [INVALID_PA, INVALID_PA]
    c.command(0, PRESSURIZE, 20000)
    c.update(lost, 0)
    assert not c.open_in[0] and not c.valves[0] and not any(c.pumps)
    c.update([0, 0], 10000)
    assert c.open_in[0] and c.valves[0] and c.pumps[0]
    c.update(lost, 20000)
    assert not c.open_in[0] and not c.valves[0] and not c.pumps[0]
    assert not c.failed[0]
    c.vent(1, 20000, 30000)
    c.update([0, 20000], 40000)
    assert c.open_out[1] and c.valves[3] and c.pumps[3]
    for t in range(5):
        c.update(lost, 50000 + 10000 * t)
        assert c.open_out[1] and c.valves[3] and c.pumps[3] and c.venting[1] == 1
    assert not c.failed[1] and not c.followed[1]
    c.command(0, DEPRESSURIZE, -95000)               # (sorx.safety's relief)
    c.update(lost, 100000)
    assert c.open_out[0] and c.valves[1] and c.pumps[2]
    c.update([20000, 20000], 110000)
    assert c.open_out[0]
    c.off(0)
    assert c.mode[0] == OFF and not c.open_out[0]
