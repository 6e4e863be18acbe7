"""The firmware's own main loop (device/main.py) on the fake `machine` against a scripted
host, in a real MicroPython and in CPython: it starts vented, follows and refuses
commands, vents on link loss within the timeout (an echo of its own frames does not
keep the link alive), STOP means stop across the watchdog's reset, and ten thousand
heap-locked ticks cross both counter wraps."""
import pytest

import mpy

from board_harness import RUNTIMES, run_board
from host_script import Script
from sorx import gaits, protocol as P
from sorx.core import S_IDLE, S_VENT
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import REASONS

pytestmark = pytest.mark.micropython


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_firmware_main_loop(runtime, tmp_path):
    s = Script()
    s.send(0, P.HELLO)
    g = s.send(0, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    s.heartbeats(10, 200)
    # the walk left channel 3 near 15 kPa: a depressurize command brings it to 8 kPa
    ok = s.send(100, P.SET_CHANNEL, channel=3, mode=DEPRESSURIZE, desired_pa=8000)
    high = s.send(110, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=40000)
    nine = s.send(120, P.SET_CHANNEL, channel=9, mode=PRESSURIZE, desired_pa=0)
    s.heartbeats(300, 320)
    resume = s.send(320, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=5000)
    s.heartbeats(330, 400)
    # (fuel: 2.04e9 used, the collection between ticks marking the core's heap)
    r = run_board(s, 400, runtime, tmp_path=tmp_path, fuel=2_500_000_000)
    assert r.decoder.dropped() == 0 and r.error == ""
    assert r.frames[0]["type"] == "version" and r.frames[0]["version"] == P.VERSION
    rep = r.replies()
    assert rep[g]["type"] == "ack" and rep[ok]["type"] == "ack" and rep[resume]["type"] == "ack"
    assert REASONS[rep[high]["reason"]] == "out_of_range"
    assert REASONS[rep[nine]["reason"]] == "bad_channel"
    tel = {f["ticks"]: f for f in r.telemetry}
    assert tel[90]["state"] == 2 and tel[90]["segment"] == 0      # walking, tripod A
    # filled by the walk (its first fill after power-on waits for a vacuum probe to
    # prove ch3's sensor: the fake plant's 190 Pa a tick costs it ~15 ticks)
    assert tel[100]["pressure_pa"][2] > 12000
    assert tel[150]["modes"][2] == DEPRESSURIZE and tel[150]["state"] == 1
    assert 7000 <= tel[190]["pressure_pa"][2] <= 8500              # held at 8 kPa
    assert not tel[190]["valves"][5]
    assert not tel[240]["link_lost"] and tel[250]["link_lost"]     # 500 ms after tick 190
    assert tel[250]["state"] in (S_VENT, S_IDLE)
    assert tel[310]["link_lost"] and not tel[330]["link_lost"]     # heartbeats do not resume
    assert tel[330]["link_losses"] == 1
    assert r.feeds == 400 and r.loop_errors == 0                   # a feed per healthy tick


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_boot_at_atmosphere_opens_nothing_and_idles_without_a_host(runtime, tmp_path):
    r = run_board(Script(), 120, runtime, tmp_path=tmp_path,
                  after="W = ' '.join([str(machine.PINS[p].writes) for p in PINS])\n"
                        "print('WRITES', W)")
    writes = [int(w) for w in r.extra["WRITES"].split()]
    # every chamber read atmosphere within the sensors' tolerance: the boot vent ran
    # nothing; the one write every pin had is main.py's pins-off on the way out
    assert writes == [1] * 22
    tel = r.telemetry
    assert len(tel) == 12
    assert all(t["pressure_pa"] == [0] * 8 for t in tel)            # zeroed while vented
    assert all(t["valves"] == [0] * 16 and t["pumps"] == [0] * 6 for t in tel)
    assert tel[-1]["link_lost"]          # no host ever spoke: the link is reported lost
    assert r.all_low()


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_an_echoing_line_does_not_keep_the_link_alive(runtime, tmp_path):
    """The board hears every frame it sends (a tty that echoes, half-duplex RS-485):
    only host-to-board frames count, so the link times out 500 ms after the host's
    last frame and the pressurizing channel is vented."""
    s = Script()
    s.send(0, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=15000)
    s.heartbeats(10, 40)                                           # the host's last: tick 30
    r = run_board(s, 250, runtime, tmp_path=tmp_path, echo=True)
    tel = {t["ticks"]: t for t in r.telemetry}
    assert r.echoes > 10 and tel[250]["echoes"] == r.echoes
    assert not tel[80]["link_lost"] and tel[90]["link_lost"]       # 500 ms + one tick
    assert tel[90]["valves"][4] == 0 and tel[90]["valves"][5] == 1  # venting
    assert any(r.high[5:80]) and not any(r.high[200:])             # ... to the end
    assert tel[250]["nacks"] == 0                                  # echoes get no reply


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_stop_means_stop_across_the_watchdogs_reset(runtime, tmp_path):
    s = Script()
    s.send(0, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=30000)
    s.heartbeats(10, 60)
    stop = s.send(60, P.STOP)
    late = s.send(61, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=20000)
    gait = s.send(62, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    # after main.start returns, 10 s pass: a started watchdog cannot be stopped
    wait = "for _ in range(1000):\n    clock.sleep_us(10000)"
    r = run_board(s, 1000, runtime, tmp_path=tmp_path, after=wait)
    rep = r.replies()
    assert rep[stop]["type"] == "ack"
    assert REASONS[rep[late]["reason"]] == "stopping"
    assert REASONS[rep[gait]["reason"]] == "stopping"
    assert r.steps < 1000 and r.all_low()
    after = [t for t in r.telemetry if t["ticks"] > 61]
    assert after and all(t["stopping"] for t in after)
    # nothing pressurizes after STOP: every pressurize valve and pressure pump stays shut
    assert all(not any(t["valves"][0::2]) and not any(t["pumps"][:3]) for t in after)
    assert r.fired >= 1                     # the watchdog would have reset the board ...
    assert r.flag == 1 and r.resets == 1    # ... so main.py set the flag and reset it itself
    # the next boot: the flag is taken, nothing runs, no watchdog, pins off, REPL free
    s2 = Script()
    s2.send(0, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=30000)
    r2 = run_board(s2, 100, runtime, tmp_path=tmp_path, flag=1, after=wait)
    assert r2.ret == "none" and r2.flag == 0 and r2.wdt_started == 0 and r2.fired == 0
    assert r2.all_low() and r2.frames == []
    # and the boot after that (a deploy ends with a reset) runs the firmware again
    r3 = run_board(s2, 100, runtime, tmp_path=tmp_path, flag=0)
    assert r3.ret == "fw" and r3.wdt_started == 1 and any(r3.high)


def test_ten_thousand_heap_locked_ticks_across_both_counter_wraps():
    """The real main.py loop, walking: the microsecond clock wraps at tick 300 and the
    30-bit tick counter at tick 500; every tick runs under heap_lock (an allocation
    would be a loop fault), the watchdog is fed every tick."""
    n = 10000
    s = Script()
    s.send(0, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    s.heartbeats(10, n)
    s.send(5000, P.SET_GAIT, gait=gaits.LEFT, height_mm=128)
    r = run_board(s, n, "micropython", fuel=40_000_000_000, start_us=(1 << 30) - 3_000_000,
                  tick0=(1 << 30) - 500)
    assert r.error == "" and r.loop_errors == 0 and r.fault_step == -1
    assert r.steps == n and r.feeds == n
    assert r.tick_count == n - 500                 # wrapped once, no big int
    tel = [t["ticks"] for t in r.telemetry]
    assert (1 << 30) - 10 in tel and 0 in tel      # the wrap, as the host sees it
    assert r.cycles == 15                          # 100 s of gait at 6.6 s per cycle
    assert all(not t["link_lost"] for t in r.telemetry)
    # the heap does not move between commands: nothing in the loop allocates
    steady = {t["heap_free"] for t in r.telemetry[10:490]}
    assert len(steady) == 1 and steady.pop() > 100000


def test_the_stop_flags_survive_what_they_must(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(mpy.DEVICE))
    import importlib
    maintenance = importlib.import_module("maintenance")
    f = maintenance.FileFlag(str(tmp_path / "stopped"))
    assert not f.take()
    f.set()
    assert f.take() and not f.take()              # taken once, then gone
    mem = {}
    regs = type("Mem32", (), {"__getitem__": lambda s, a: mem.get(a, 0),
                              "__setitem__": lambda s, a, v: mem.__setitem__(a, v)})()
    s = maintenance.ScratchFlag(regs)
    assert not s.take()
    s.set()
    assert mem[0x4005800C] != 0 and s.take() and not s.take()


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_a_flood_with_stop_in_it_runs_heap_locked_and_stops_in_its_tick(runtime, tmp_path):
    """Garbage, twenty queued fills and a STOP arrive in one tick: the heap-locked loop
    decodes all of it without an exception, STOP writes every pin off in that tick
    (ahead of the queued fills, which are dropped), and STOP is acked."""
    import random
    s = Script()
    s.send(0, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=30000)
    s.heartbeats(10, 40)
    rng = random.Random(5)
    s.at.setdefault(40, []).append(bytes(rng.getrandbits(8) | 1 for _ in range(500)))
    for _ in range(20):
        s.send(40, P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=20000)
    stop = s.send(40, P.STOP)
    r = run_board(s, 120, runtime, tmp_path=tmp_path)
    assert r.error == "" and r.loop_errors == 0
    assert any(r.high[10:40]) and not any(r.high[40:])
    assert r.replies()[stop]["type"] == "ack"
    assert r.telemetry[-1]["cmd_dropped"] >= 8 and r.telemetry[-1]["rx_max"] > 500
