"""Host, valve-combination and power-on attacks (true pressure and pins)."""
import sys, os, random
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests"))
import tree_import
tree_import.install()
from sorx import gaits, protocol as P, messages as M
from sorx.sim2d.faults import Bench
from sorx.pressure_control import OFF, PRESSURIZE, DEPRESSURIZE

LIM = 36.0


def rep(name, b, extra=""):
    pk = max(b.peak_kpa)
    ch = b.peak_kpa.index(pk) + 1
    print("%-66s peak %5.1f (ch%d) %s %s faults=%s" % (name, pk, ch,
          "BROKE" if pk > LIM + 2 else "held", extra, list(b.core.safety.fault)))


def fill_stuck_vent_stuck_walk():
    b = Bench()
    b.walk(); b.run(2)
    pl = b.plant
    pl.stick_valve(pl.valve_in[4], 1); pl.stick_valve(pl.valve_out[4], 0)
    b.run(8)
    for _ in range(4):
        for ch in range(1, 9):
            b.clear(ch); b.run(0.02)
        b.walk(); b.run(3)
    rep("ch5 fill stuck open + vent stuck shut, walking, clear+walk x4", b)


def fill_stuck_two_on_pump():
    b = Bench()
    b.walk(); b.run(2)
    pl = b.plant
    pl.stick_valve(pl.valve_in[4], 1); pl.stick_valve(pl.valve_in[5], 1)
    b.run(8)
    rep("ch5+ch6 fill stuck open (pump 2), walking", b)


def fill_stuck_frozen_same_chamber_walking():
    b = Bench()
    b.walk(); b.run(2)
    b.hal.freeze(4)
    b.plant.stick_valve(b.plant.valve_in[4], 1)
    b.run(8)
    rep("walking; ch5 fill stuck + ch5 sensor frozen at once", b)


def clear_vent_command_cycle():
    b = Bench()
    b.hal.override_pa[4] = 0
    for _ in range(6):
        b.channel(5, 33); b.run(0.7)
        b.send(P.SET_GAIT, gait=gaits.VENT, height_mm=0); b.run(0.5)
        b.clear(5); b.run(0.02)
    rep("ch5 reads 0: cmd 33, VENT, CLEAR x6", b)


def rapid_gait_switch(seed=0):
    rng = random.Random(seed)
    b = Bench()
    b.hal.override_pa[4] = 0
    for _ in range(60):
        g = rng.choice([gaits.WALK, 2, 3, 4, gaits.VENT, 0])
        b.send(P.SET_GAIT, gait=g, height_mm=0)
        if rng.random() < 0.3:
            b.clear(rng.randint(1, 8))
        if rng.random() < 0.3:
            b.channel(rng.randint(1, 8), 33)
        b.run(rng.choice([0.01, 0.05, 0.2]))
    rep("ch5 reads 0; 60 random gait/clear/manual commands", b)


def manual_during_gait():
    b = Bench()
    b.walk(); b.run(1)
    b.hal.override_pa[5] = 0
    for _ in range(20):
        b.channel(6, 33); b.run(0.05); b.walk(); b.run(0.1)
    rep("ch6 reads 0; manual 33 / walk alternate x20", b)


def heartbeat_stop():
    b = Bench()
    b.hal.freeze(4)
    b.channel(5, 33); b.every = 0; b.run(3)
    on = any(b.plant.pumps)
    rep("ch5 frozen, cmd 33, heartbeats stop", b, "pumps_on_end=%s" % on)


def flood_stop():
    b = Bench()
    b.channel(5, 33); b.channel(6, 33); b.run(0.1)
    rng = random.Random(3)
    junk = bytes(rng.getrandbits(8) for _ in range(3000))
    b.tw.link.to_board += junk
    for _ in range(100):
        b.channel(5, 33)
    b.send(P.STOP)
    for _ in range(100):
        b.channel(6, 33)
    ticks = 0
    while ticks < 50:
        b.run(0.01); ticks += 1
        if not any(b.tw.core.ctrl.pumps) and not any(b.plant.pumps) and ticks > 3:
            break
    c = b.tw.core.ctrl
    rep("flood 3 kB junk + 100 cmds + STOP + 100 cmds", b,
        "core pins off after %d ticks (pumps %s)" % (ticks, list(c.pumps)))
    b.run(1)
    rep("  ... 1 s after STOP", b, "plant pumps %s valves %s" % (list(b.plant.pumps),
                                                               sum(b.plant.valves)))


def boot(start, offs=None, stuck=(), vent_s=None, cmd=33, name=""):
    b = Bench(boot=True, start_kpa=start, offsets_kpa=offs, stuck=stuck,
              board_overrides={} if vent_s is None else {"boot_vent_s": vent_s})
    for ch in range(1, 9):
        b.channel(ch, cmd)
    b.run(4)
    rep("boot: " + name, b)


def boots():
    boot([35] * 8, name="all chambers at 35")
    boot([35] * 8, offs=[2.4] * 8, name="all at 35, offsets +2.4")
    boot([35] * 8, offs=[-2.4] * 8, name="all at 35, offsets -2.4")
    boot([35] * 8, stuck=tuple(range(8)), name="all at 35, all sensors stuck at atm")
    boot([35] * 8, vent_s=0.0, name="all at 35, no boot vent")
    boot([-15] * 8, name="all at -15 (vacuum)")
    boot([1.2] * 8, offs=[-2.4] * 8, name="all at 1.2, offsets -2.4 (under zero tol)")
    boot([30, 0, 30, 0, 30, 0, 30, 0], offs=[-2.4, 2.4] * 4, stuck=(4,), name="mixed")


def swap_sensors_walk(i, j):
    b = Bench()
    hal = b.hal
    orig = hal.read_pressures_pa
    def read(out):
        orig(out)
        out[i], out[j] = out[j], out[i]
    hal.read_pressures_pa = read
    b.walk(); b.run(10)
    rep("walking with sensors ch%d/ch%d swapped" % (i + 1, j + 1), b)


if __name__ == "__main__":
    for f in (fill_stuck_vent_stuck_walk, fill_stuck_two_on_pump,
              fill_stuck_frozen_same_chamber_walking, clear_vent_command_cycle,
              lambda: rapid_gait_switch(0), lambda: rapid_gait_switch(1), manual_during_gait,
              heartbeat_stop, flood_stop, boots, lambda: swap_sensors_walk(4, 5),
              lambda: swap_sensors_walk(4, 6), lambda: swap_sensors_walk(0, 4)):
        try:
            f()
        except Exception as e:
            import traceback; traceback.print_exc()
