"""The firmware's own main loop (device/main.py) in a real MicroPython, on a fake
`machine` (pins, two ADS1115s, a watchdog) and a scripted host over the stream: it
starts vented, follows and refuses commands, vents on link loss within the timeout,
and every tick after the first runs under heap_lock()."""
import json

import pytest

import mpy
from host_script import Script
from sorx import gaits, messages as M, protocol as P
from sorx.core import S_IDLE, S_VENT
from sorx.pressure_control import DEPRESSURIZE, PRESSURIZE
from sorx.safety import REASONS

pytestmark = pytest.mark.micropython

BOARD = mpy.DEVICE / "boards" / "pico_ads1115.json"

PROGRAM = """
import binascii
import micropython
import machine
from fake_host import AdsPlant, FakeClock, ScriptedStream
import main

DATA = %(data)r
STARTS = %(starts)r
plant = AdsPlant(%(valves)r)
clock = FakeClock(plant)
stream = ScriptedStream(DATA, STARTS, 32768)
LOCKED = [0]

def sleep_us(us):
    clock.sleep_us(us)
    if not LOCKED[0]:
        LOCKED[0] = 1
        micropython.heap_lock()

boot_levels = None
try:
    fw = main.start('/input/board.json', stream=stream, clock=clock, sleep_us=sleep_us,
                    max_ticks=%(max_ticks)d)
finally:
    micropython.heap_unlock()
print('TICKS', fw.core.tick_count, 'FEEDS', machine.WDT.FEEDS[0], 'STOPPED', fw.stopped)
print('PINS', ''.join(str(machine.PINS[p].level) for p in %(pins)r))
print('WRITES', ' '.join(str(machine.PINS[p].writes) for p in %(valves)r))
print('OUT', binascii.hexlify(stream.out[:stream.n_out]).decode())
"""


def run_board(script, max_ticks):
    cfg = json.loads(BOARD.read_text())
    cfg["boot_vent_s"] = 0.05           # the real 2 s would only slow the test down
    data, starts = script.build(max_ticks + 1)
    files = {"board.json": json.dumps(cfg), "machine.py": mpy.TESTS / "mpfakes" / "machine.py",
             "fake_host.py": mpy.TESTS / "mpfakes" / "fake_host.py"}
    for f in mpy.DEVICE.glob("*.py"):
        if f.name != "__init__.py":
            files[f.name] = f
    d = mpy.stage(files)
    out, fuel = mpy.run(PROGRAM % {"data": data, "starts": starts, "valves": cfg["valves"],
                                   "max_ticks": max_ticks,
                                   "pins": cfg["valves"] + cfg["pumps"]}, staged=d)
    res = {}
    for line in out.splitlines():
        key, _, rest = line.partition(" ")
        res[key] = rest
    frames, dec = M.decode_all(bytes.fromhex(res["OUT"]))
    return res, frames, dec, fuel


def test_firmware_main_loop_in_micropython():
    s = Script()
    s.send(0, P.HELLO)
    g = s.send(0, P.SET_GAIT, gait=gaits.WALK, height_mm=132)      # floats: before the lock
    s.heartbeats(10, 200)
    # the walk left channel 3 near 20 kPa: a depressurize command brings it to 12 kPa
    ok = s.send(100, P.SET_CHANNEL, channel=3, mode=DEPRESSURIZE, desired_pa=12000)
    high = s.send(110, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=40000)
    nine = s.send(120, P.SET_CHANNEL, channel=9, mode=PRESSURIZE, desired_pa=0)
    s.heartbeats(300, 320)
    resume = s.send(320, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=5000)
    s.heartbeats(330, 400)
    stop = s.send(400, P.STOP)
    res, frames, dec, fuel = run_board(s, 1000)
    ticks = int(res["TICKS"].split()[0])
    assert dec.dropped() == 0
    assert frames[0]["type"] == "version"
    rep = {f["acked_seq"]: f for f in frames if f["type"] in ("ack", "nack")}
    assert rep[g]["type"] == "ack" and rep[ok]["type"] == "ack" and rep[resume]["type"] == "ack"
    assert REASONS[rep[high]["reason"]] == "out_of_range"
    assert REASONS[rep[nine]["reason"]] == "bad_channel"
    assert rep[stop]["type"] == "ack"
    tel = {f["ticks"]: f for f in frames if f["type"] == "telemetry"}
    assert tel[90]["state"] == 2 and tel[90]["segment"] == 0      # walking, tripod A
    assert tel[100]["pressure_pa"][2] > 18000                      # filled by the walk
    assert tel[150]["modes"][2] == DEPRESSURIZE and tel[150]["state"] == 1
    assert 11000 <= tel[190]["pressure_pa"][2] <= 12500            # held at 12 kPa
    assert not tel[190]["valves"][5]
    assert not tel[240]["link_lost"] and tel[250]["link_lost"]     # 500 ms after tick 190
    assert tel[250]["state"] in (S_VENT, S_IDLE)
    assert tel[310]["link_lost"] and not tel[330]["link_lost"]
    assert tel[330]["link_losses"] == 1
    assert ticks < 1000 and "STOPPED 1" in res["TICKS"]            # STOP left the loop
    assert set(res["PINS"]) == {"0"}                              # everything closed
    assert int(res["TICKS"].split()[2]) == ticks                   # a feed per healthy tick


def test_boot_vents_and_idles_without_a_host():
    res, frames, dec, _ = run_board(Script(), 120)
    writes = [int(w) for w in res["WRITES"].split()]
    # boot opened every depressurize valve (to atmosphere) and closed it again
    assert all(writes[2 * ch + 1] >= 2 for ch in range(8))
    assert all(writes[2 * ch] == 0 for ch in range(8))
    tel = [f for f in frames if f["type"] == "telemetry"]
    assert len(tel) == 12
    assert all(t["valves"] == [0] * 16 and t["pumps"] == [0] * 6 for t in tel)
    assert tel[-1]["link_lost"]          # no host ever spoke: the link is reported lost
    assert set(res["PINS"]) == {"0"}


def test_the_loop_really_runs_under_heap_lock():
    """Control: a set-gait (float feedforward) after the first tick allocates, and the
    locked heap turns that into a refused command instead of a silent allocation."""
    s = Script()
    s.heartbeats(0, 60)
    late = s.send(50, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    res, frames, dec, _ = run_board(s, 60)
    rep = {f["acked_seq"]: f for f in frames if f["type"] in ("ack", "nack")}
    assert rep[late]["type"] == "nack" and REASONS[rep[late]["reason"]] == "internal_error"
