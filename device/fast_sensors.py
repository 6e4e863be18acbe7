"""The tick's sensor conversion and the ADS1115 inputs' ageing as viper (machine code on
the board), for the board's PressureSensors: the same as its plain `convert_ref` and
`ADS1115.age` (the references: tests/test_pico.py holds them equal on random inputs, on
the emulated Pico). In plain Python the conversion's pass over eight channels costs
about 0.6 emulated ms a tick (tools/bench_pico.py).

As in fast_codec.py, the viper source is a string compiled by the board's own
MicroPython when this module imports (once, never in a tick); where it does not
compile (no native emitter) the import fails with ImportError and the HAL keeps the
plain conversion.
"""
import micropython

_SOURCE = """
@micropython.viper
def convert(out, cnt, okb, ageb, pos, ages, pa, zero, zeroed, consts, again: int):
    '''Eight channels' pascals into out (32-bit ints) from their inputs' counts (cnt,
    32-bit), validity and age (okb, ageb: bytes, by position; pos: each channel's),
    as PressureSensors.convert_ref: consts holds lo, hi, num, shift, invalid.'''
    o = ptr32(out)
    c = ptr32(cnt)
    ok = ptr8(okb)
    ag = ptr8(ageb)
    ps = ptr8(pos)
    at = ptr8(ages)
    p = ptr32(pa)
    z = ptr32(zero)
    zd = ptr8(zeroed)
    q = ptr32(consts)
    lo = q[0]
    hi = q[1]
    num = q[2]
    shift = q[3]
    bad = q[4]
    for i in range(8):
        k = ps[i]
        a = ag[k]
        at[i] = a + 1
        if not ok[k]:
            o[i] = bad
        elif a and not again:
            o[i] = p[i]
        else:
            v = c[k]
            if lo < v and v < hi and zd[i]:
                v = ((v - z[i]) * num) >> shift
            else:
                v = bad
            p[i] = v
            o[i] = v


@micropython.viper
def age(okb, ageb, n: int, stale: int):
    '''Every input of every chip a poll older (ageb, okb: bytes, n of them), one
    `stale` polls old invalid: ADS1115.age of each chip, in one call.'''
    ok = ptr8(okb)
    ag = ptr8(ageb)
    for k in range(n):
        a = ag[k]
        if a < stale:
            ag[k] = a + 1
        else:
            ok[k] = 0
"""

_g = {"micropython": micropython}
try:
    exec(_SOURCE, _g)
except Exception as e:  # noqa: BLE001 - no native emitter on this port
    raise ImportError("no viper here: %s" % (e,))
convert = _g["convert"]
age = _g["age"]
del _g, _SOURCE
