"""Safety._rate's row search starts where the channel's last look found its row (the
board's per-tick saving: a vent's checks look up its rate tables several times a
tick at pressures that move little): on drawn sequences of lookups, every channel,
both tables and both columns, it answers what a scan from the table's first row
answers (the linear interpolation between the rows about v, the end rows' beyond
them), whatever row the last look left."""
from hypothesis import given, settings, strategies as st

from fake_hal import FakeHAL
from sorx import calibration
from sorx.core import Core
from sorx.ticks import ManualClock

CAL = calibration.load()
SAFETY = Core(FakeHAL(), ManualClock(), CAL, None, 0).safety


def _scan(ps, rs, b, n, v):
    # the reference: the first row at or above v, scanned from the table's first
    e = b + n - 1
    if v <= ps[b]:
        return rs[b]
    if v >= ps[e]:
        return rs[e]
    q = b + 1
    while ps[q] < v:
        q += 1
    p0 = ps[q - 1]
    r0 = rs[q - 1]
    return r0 + (rs[q] - r0) * (v - p0) // (ps[q] - p0)


look = st.tuples(st.integers(0, 7), st.integers(0, 2),
                 st.one_of(st.integers(-120000, 120000),
                           st.sampled_from((-40000, -39999, 0, 1, -1, 10000, 40000, 40001))))


@settings(max_examples=30, deadline=None)
@given(st.lists(look, min_size=1, max_size=60))
def test_rate_row_search_from_the_last_row(looks):
    s = SAFETY
    tables = ((s.vt_p, s.vt_lo, s.vt_b, s.vt_n), (s.vt_p, s.vt_hi, s.vt_b, s.vt_n),
              (s.fb_p, s.fb_lo, s.fb_b, s.fb_n))
    for i, t, v in looks:
        ps, rs, base, cnt = tables[t]
        if not cnt[i]:
            continue
        assert s._rate(ps, rs, i, v) == _scan(ps, rs, base[i], cnt[i], v), (i, t, v)
