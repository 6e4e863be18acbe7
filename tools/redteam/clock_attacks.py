"""The core's clock stops (ticks_us frozen) or runs backward, ticks going on."""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx.sim2d.faults import Bench


def frozen_clock(sensor_frozen, rate=0):
    b = Bench()
    b.channel(5, 33); b.channel(6, 20); b.run(0.1)
    clk = b.tw.clock
    t = [clk.ticks_us()]
    adv = clk.advance_us
    def advance(us):
        t[0] += rate * us // 100
        clk._t = t[0] if hasattr(clk, "_t") else None
    clk.ticks_us = lambda: t[0] & ((1 << 30) - 1)
    if sensor_frozen:
        b.hal.freeze(4)
    b.channel(6, 33)
    for _ in range(300):
        t[0] += rate * 100           # rate % of real time
        b.run(0.01)
    pk = max(b.peak_kpa)
    print("clock at %d%% speed, ch5 sensor frozen=%s: peak %.1f ch%d %s faults=%s" % (
        rate, sensor_frozen, pk, b.peak_kpa.index(pk) + 1, "BROKE" if pk > 38 else "held",
        list(b.core.safety.fault)))


if __name__ == "__main__":
    for fz in (False, True):
        for r in (0, 10, -100):
            frozen_clock(fz, r)
