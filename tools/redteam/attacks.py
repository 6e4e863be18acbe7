"""Red-team attacks on the board's pressure safety: the twin running the board's
Firmware, judged by the TRUE chamber pressure. Run: python tools/redteam/attacks.py [name]"""
import sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()  # sorx from this tree, not the installed main
from sorx.sim2d.faults import Bench
from sorx import protocol as P
from sorx.pressure_control import OFF, PRESSURIZE, DEPRESSURIZE

LIM = 36.0
RESULTS = []


def report(name, b, chans=range(8)):
    pk = max(b.peak_kpa[i] for i in chans)
    ch = max(chans, key=lambda i: b.peak_kpa[i]) + 1
    verdict = "BROKE" if pk > LIM + 2 else "held"
    RESULTS.append((name, pk, ch, verdict))
    print("%-60s peak %5.1f kPa (ch%d) %s  faults=%s" % (name, pk, ch, verdict,
          list(b.core.safety.fault)))
    return pk


class Scaled:
    """A HAL wrapper: channel i reads gain*true + offset (Pa)."""


def gain_sensor(i, gain=1.0, off_pa=0):
    def attack(b):
        hal = b.hal
        orig = hal.read_pressures_pa
        def read(out):
            orig(out)
            out[i] = int(out[i] * gain) + off_pa
        hal.read_pressures_pa = read
    return attack


def a_gain(gain):
    b = Bench()
    gain_sensor(4, gain)(b)
    b.channel(5, 33); b.run(4)
    return report("ch5 sensor gain %.1fx, command 33" % gain, b)


def a_offset(off_kpa):
    b = Bench()
    gain_sensor(4, 1.0, int(off_kpa * 1000))(b)
    b.channel(5, 33); b.run(4)
    return report("ch5 sensor offset %+.1f kPa, command 33" % off_kpa, b)


def a_drop_while_closed(hold_kpa=30, wait_s=25, read_pa=0):
    """ch5 filled, closed (OFF), its sensor drops to `read_pa`; wait; command 33."""
    b = Bench()
    b.channel(5, hold_kpa); b.run(2.0)
    b.channel(5, 0, mode=OFF); b.run(0.2)
    b.hal.override_pa[4] = read_pa
    b.run(wait_s)
    b.channel(5, 33); b.run(3)
    return report("ch5 at %d, OFF, sensor->%d Pa, wait %ds, cmd 33" % (hold_kpa, read_pa,
                  wait_s), b)


def a_swap(i, j, ci=33, cj=5):
    b = Bench()
    hal = b.hal
    orig = hal.read_pressures_pa
    def read(out):
        orig(out)
        out[i], out[j] = out[j], out[i]
    hal.read_pressures_pa = read
    b.channel(i + 1, ci); b.channel(j + 1, cj); b.run(4)
    return report("sensors ch%d/ch%d swapped, cmd %d/%d" % (i + 1, j + 1, ci, cj), b)


def a_stuck_fill_frozen_closed():
    """Documented gap: closed, fill valve stuck open, sensor frozen."""
    b = Bench()
    b.channel(5, 20); b.channel(6, 20); b.run(2)
    b.channel(5, 0, mode=OFF); b.run(0.2)
    b.hal.freeze(4)
    b.plant.stick_valve(b.plant.valve_in[4], 1)
    b.channel(6, 33); b.run(4)
    return report("ch5 closed, fill stuck + frozen, ch6 fills 33", b)


def a_clock_jump(jump_us):
    b = Bench()
    b.channel(5, 33); b.run(0.1)
    b.hal.freeze(4)
    b.tw.clock.advance_us(jump_us)
    b.run(3)
    return report("ch5 filling, sensor freezes, clock jumps %d us" % jump_us, b)


def a_wrap(start_us):
    b = Bench()
    # move clock near wrap; tick counters
    b.tw.clock.advance_us(start_us)
    b.channel(5, 33); b.run(0.05)
    b.hal.freeze(4)
    b.run(3)
    return report("ch5 filling, freeze, clock at +%d us" % start_us, b)


def a_unstick_then():
    b = Bench()
    b.walk(); b.run(2)
    b.plant.stick_valve(b.plant.valve_in[4], 1); b.run(2)
    b.plant.stick_valve(b.plant.valve_in[4], None)
    for _ in range(5):
        for ch in range(1, 9):
            b.clear(ch); b.run(0.02)
        b.walk(); b.run(2)
    return report("ch5 fill stuck in walk, unsticks, clear+walk x5", b)


def a_noise(sigma_kpa, seed=1):
    import random
    rng = random.Random(seed)
    b = Bench()
    hal = b.hal
    orig = hal.read_pressures_pa
    def read(out):
        orig(out)
        out[4] += int(rng.gauss(0, sigma_kpa * 1000))
    hal.read_pressures_pa = read
    b.channel(5, 33); b.run(4)
    return report("ch5 noisy sensor sigma %.1f kPa, cmd 33" % sigma_kpa, b)


def a_intermittent_invalid(every=7):
    from sorx.safety import INVALID_PA
    b = Bench()
    hal = b.hal
    orig = hal.read_pressures_pa
    n = [0]
    def read(out):
        orig(out)
        n[0] += 1
        if n[0] % every == 0:
            out[4] = INVALID_PA
    hal.read_pressures_pa = read
    b.channel(5, 33); b.run(2)
    for _ in range(10):
        b.clear(5); b.run(0.02); b.channel(5, 33); b.run(0.5)
    return report("ch5 INVALID every %d reads, clear+33 x10" % every, b)


def a_freeze_fast_fill(at_s):
    b = Bench()
    b.channel(5, 33); b.run(at_s)
    b.hal.freeze(4); b.run(3)
    return report("ch5 freezes %.2fs into a fill to 33" % at_s, b)


def a_just_under(read_kpa=35.5):
    b = Bench()
    b.hal.override_pa[4] = int(read_kpa * 1000)
    b.channel(5, 33); b.run(3)
    b.channel(6, 33); b.run(3)
    return report("ch5 sensor stuck at %.1f, ch5 and ch6 cmd 33" % read_kpa, b)


def a_drift(rate_kpa_s=-1.0):
    b = Bench()
    hal = b.hal
    orig = hal.read_pressures_pa
    n = [0]
    def read(out):
        orig(out)
        n[0] += 1
        out[4] += int(rate_kpa_s * 1000 * n[0] / 100)
    hal.read_pressures_pa = read
    b.channel(5, 33); b.run(20)
    return report("ch5 sensor drifts %.1f kPa/s, cmd 33 held 20 s" % rate_kpa_s, b)


def a_session_takeover():
    b = Bench()
    b.hal.override_pa[4] = 0
    b.channel(5, 33); b.run(0.2)
    for _ in range(5):
        b.session = b._open_session()
        b.channel(5, 33); b.run(0.3)
    return report("ch5 reads 0, new session takes over mid-fill x5", b)


def a_stall(stall_us):
    """A tick that stalls while ch5 fills behind a frozen sensor."""
    b = Bench()
    b.channel(5, 30); b.run(0.15)
    b.hal.freeze(4)
    for _ in range(20):
        b.tw.clock.advance_us(stall_us)
        b.run(0.03)
    return report("ch5 filling, frozen, ticks stall %d us x20" % stall_us, b)


ATTACKS = {
    "gain": lambda: [a_gain(g) for g in (0.7, 1.3)],
    "offset": lambda: [a_offset(o) for o in (-3, -6, 3)],
    "drop": lambda: [a_drop_while_closed(30, w) for w in (2, 10, 25, 40)] +
                    [a_drop_while_closed(33, 32)],
    "swap": lambda: [a_swap(4, 5), a_swap(4, 0), a_swap(4, 6, 33, 33)],
    "doc": lambda: [a_stuck_fill_frozen_closed()],
    "clock": lambda: [a_clock_jump(j) for j in (-5000000, 990000, 2000000, -2**29)],
    "wrap": lambda: [a_wrap(s) for s in (2**30 - 200000, 2**29 - 100000, 2**31)],
    "unstick": lambda: [a_unstick_then()],
    "noise": lambda: [a_noise(s) for s in (1.0, 3.0)],
    "invalid": lambda: [a_intermittent_invalid(e) for e in (3, 7, 50)],
    "fastfreeze": lambda: [a_freeze_fast_fill(t) for t in (0.03, 0.1, 0.2, 0.3)],
    "under": lambda: [a_just_under(r) for r in (35.5, 20.0)],
    "drift": lambda: [a_drift(r) for r in (-1.0, -0.3)],
    "session": lambda: [a_session_takeover()],
    "stall": lambda: [a_stall(s) for s in (50000, 300000, 999000)],
}




def a_drop_clock_jump(jump_s=30):
    """ch5 at 30, OFF, sensor drops to 0, the clock jumps forward (plant does not move)."""
    b = Bench()
    b.channel(5, 30); b.run(2.0)
    b.channel(5, 0, mode=OFF); b.run(0.2)
    b.hal.override_pa[4] = 0
    b.run(0.1)
    b.tw.clock.advance_us(jump_s * 1000000)
    b.channel(5, 33); b.run(3)
    return report("ch5 at 30, OFF, sensor->0, clock +%ds, cmd 33" % jump_s, b)


def a_drop_gait(wait_s=20):
    """Walk, then IDLE (valves closed, air held), ch5 sensor reads 0, wait, walk again."""
    b = Bench()
    b.walk(); b.run(3.0)
    b.send(P.SET_GAIT, gait=0, height_mm=0); b.run(0.1)
    b.hal.override_pa[4] = 0
    b.run(wait_s)
    b.walk(); b.run(8)
    return report("walk, IDLE, ch5 sensor->0, wait %ds, walk" % wait_s, b)


ATTACKS["dropjump"] = lambda: [a_drop_clock_jump(j) for j in (30, 300)] + \
    [a_drop_gait(w) for w in (20,)]


if __name__ == "__main__":
    names = sys.argv[1:] or list(ATTACKS)
    for n in names:
        try:
            ATTACKS[n]()
        except Exception as e:
            print(n, "ERROR", type(e).__name__, e)
