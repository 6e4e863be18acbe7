"""The firmware loop on CPython against a fake HAL and a scripted host: commands are
followed or refused with a reason, link loss vents within the timeout, STOP leaves."""
import sys
from pathlib import Path

import pytest

import still_calibration
from sorx import gaits, messages as M, protocol as P
from sorx.core import Core, S_IDLE, S_VENT
from sorx.firmware import Firmware
from sorx.pressure_control import PRESSURIZE
from sorx.safety import BAD_CHANNEL, BAD_MESSAGE, REASONS

from fake_hal import FakeHAL
from host_script import Script

sys.path.insert(0, str(Path(__file__).parent / "mpfakes"))
from fake_host import FakeClock, ScriptedStream  # noqa: E402


def run(script, n_ticks, timeout_ms=500, cal=None):
    hal = FakeHAL()
    clock = FakeClock()
    cal = cal or still_calibration.load()
    core = Core(hal, clock, cal, command_timeout_ms=timeout_ms)
    data, sched = script.build(n_ticks)
    stream = ScriptedStream(data, sched, out_size=1 << 20)
    feeds = []
    fw = Firmware(core, stream, clock, tick_hz=100, telemetry_hz=10,
                  wdt_feed=lambda: feeds.append(1))
    n = fw.run(clock.sleep_us, max_ticks=n_ticks)
    frames, dec = M.decode_all(bytes(stream.out[:stream.n_out]))
    return core, hal, fw, frames, feeds, n


def replies(frames, _script=None):
    out = {}
    for f in frames:
        if f["type"] in ("ack", "nack"):
            out[f["acked_seq"]] = f
    return out


def test_boot_closed_and_commands_followed_or_refused():
    s = Script()
    s.send(0, P.HELLO)
    ok = s.send(15, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    high = s.send(16, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=33001)
    nine = s.send(17, P.SET_CHANNEL, channel=9, mode=PRESSURIZE, desired_pa=0)
    gait = s.send(18, P.SET_GAIT, gait=99, height_mm=132)
    s.heartbeats(20, 100)
    core, hal, fw, frames, feeds, n = run(s, 100)
    assert frames[0]["type"] == "version" and frames[0]["tick_hz"] == 100
    r = replies(frames, s)
    assert r[ok]["type"] == "ack"
    assert r[high]["type"] == "nack" and REASONS[r[high]["reason"]] == "out_of_range"
    assert r[nine]["type"] == "nack" and r[nine]["reason"] == BAD_CHANNEL
    assert r[gait]["type"] == "nack" and r[gait]["reason"] == BAD_MESSAGE
    assert core.ctrl.desired_pa[2] == 20000 and hal.valves[4] == 1   # the refused ones changed nothing
    tel = [f for f in frames if f["type"] == "telemetry"]
    assert len(tel) == 10 and tel[0]["valves"] == [0] * 16       # nothing open before tick 15
    assert tel[-1]["valves"][4] == 1 and tel[-1]["nacks"] == 3
    assert len(feeds) == n == 100


def test_link_loss_vents_within_the_timeout_and_only_a_command_resumes():
    s = Script()
    s.send(0, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    s.heartbeats(10, 200)
    s.heartbeats(300, 320)
    resume = s.send(320, P.SET_CHANNEL, channel=7, mode=PRESSURIZE, desired_pa=5000)
    s.heartbeats(330, 400)
    core, hal, fw, frames, feeds, n = run(s, 400)
    tel = [f for f in frames if f["type"] == "telemetry"]
    by_tick = {t["ticks"]: t for t in tel}
    # last frame at tick 190; 500 ms later (tick 241) the core vents
    assert not by_tick[240]["link_lost"]
    assert by_tick[250]["link_lost"] and by_tick[250]["state"] in (S_VENT, S_IDLE)
    assert by_tick[310]["link_lost"]                             # heartbeats do not resume
    assert not by_tick[330]["link_lost"] and by_tick[330]["link_losses"] == 1
    assert replies(frames, s)[resume]["type"] == "ack"


def test_stop_vents_closes_and_leaves_the_loop():
    s = Script()
    s.send(0, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    s.heartbeats(1, 50)
    s.send(50, P.STOP)
    core, hal, fw, frames, feeds, n = run(s, 1000)
    assert n < 1000 and fw.stopped
    assert not any(hal.valves) and not any(hal.pumps)


def test_garbage_between_frames_is_counted_not_fatal():
    s = Script()
    s.at[3] = [b"\x11\x22\x00\xff" * 10]
    ok = s.send(5, P.SET_CHANNEL, channel=1, mode=PRESSURIZE, desired_pa=1000)
    s.heartbeats(10, 30)
    core, hal, fw, frames, feeds, n = run(s, 30)
    assert replies(frames, s)[ok]["type"] == "ack"
    tel = [f for f in frames if f["type"] == "telemetry"]
    assert tel[-1]["dropped"] >= 1 and fw.decoder.frames == 4      # hello, command, 2 beats


def test_firmware_rejects_bad_rates():
    with pytest.raises(ValueError):
        Firmware(None, None, FakeClock(), tick_hz=0)



def test_a_telemetry_frame_that_cannot_be_filled_is_an_output_fault(monkeypatch):
    from sorx.firmware import LOOP_FAULT_NAMES
    real, calls = M.fill_telemetry_state, []

    def fill(*a):
        calls.append(1)
        if len(calls) >= 3:
            raise ValueError("a telemetry field out of range")
        return real(*a)
    monkeypatch.setattr(M, "fill_telemetry_state", fill)
    s = Script()
    s.send(0, P.HELLO)
    s.send(5, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    s.heartbeats(10, 60)
    core, hal, fw, frames, feeds, n = run(s, 60)
    assert LOOP_FAULT_NAMES[fw.loop_fault] == "output"
    assert not any(hal.valves) and not any(hal.pumps)


def test_telemetry_reports_the_longest_tick_of_its_own_period():
    """One tick of 25 ms (a sensor read that blocks): the frames whose period holds it
    say so, the ones after say their own ticks; the board keeps its since-boot worst."""
    class SlowOnce(FakeHAL):
        reads = 0

        def read_pressures_pa(self, out):
            SlowOnce.reads += 1
            if SlowOnce.reads == 35:
                clock.now += 25000              # the tick's own clock: 25 ms pass
            FakeHAL.read_pressures_pa(self, out)
    s = Script()
    s.send(0, P.HELLO)
    s.heartbeats(1, 100)
    clock = FakeClock()
    core = Core(SlowOnce(), clock, still_calibration.load(), command_timeout_ms=500)
    data, sched = s.build(100)
    stream = ScriptedStream(data, sched, out_size=1 << 20)
    fw = Firmware(core, stream, clock, tick_hz=100, telemetry_hz=10)
    fw.run(clock.sleep_us, max_ticks=100)
    frames, _ = M.decode_all(bytes(stream.out[:stream.n_out]))
    worst = [f["tick_max_us"] for f in frames if f["type"] == "telemetry"]
    assert len(worst) >= 8
    slow = [k for k, w in enumerate(worst) if w >= 25000]
    assert len(slow) == 1, worst                       # one period holds the slow tick
    assert all(w < 25000 for w in worst[slow[0] + 1:]) and slow[0] + 1 < len(worst)
    assert fw.tick_max_us >= 25000


def test_no_tick_runs_a_command_and_sends_a_telemetry_frame():
    # a frame goes out every 10th tick (steps 9, 19, ...), its counters filled the tick
    # before (8, 18, ...): a command read in either runs in the tick after the frame;
    # one read in another tick runs in it
    s = Script()
    s.send(0, P.HELLO, take=True)
    on_frame = s.send(9, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    off_frame = s.send(15, P.SET_CHANNEL, channel=4, mode=PRESSURIZE, desired_pa=15000)
    on_counters = s.send(28, P.SET_CHANNEL, channel=5, mode=PRESSURIZE, desired_pa=12000)
    s.heartbeats(20, 40)
    core, hal, fw, frames, feeds, n = run(s, 40)
    kinds = [(f["type"], f.get("acked_seq", f.get("ticks"))) for f in frames]
    at = kinds.index(("ack", on_frame))
    assert kinds[at - 1] == ("telemetry", 10)          # after the frame of its tick
    tel = {f["ticks"]: f for f in frames if f["type"] == "telemetry"}
    assert tel[10]["desired_pa"][2] == 0 and tel[20]["desired_pa"][2] == 20000
    at = kinds.index(("ack", off_frame))
    assert kinds[at + 1] == ("telemetry", 20)          # ran in its own tick
    at = kinds.index(("ack", on_counters))
    assert kinds[at - 1] == ("telemetry", 30)          # after the frame it came before


def _stepper(script, n_ticks, monkeypatch):
    """The firmware ticked by hand, each tick's model inverses counted (a set-gait's
    pose solving is four of them)."""
    from sorx import polynomial
    inverses = [0]
    real = polynomial.PressureModel.inverse

    def counted(self, y):
        inverses[0] += 1
        return real(self, y)
    monkeypatch.setattr(polynomial.PressureModel, "inverse", counted)
    hal = FakeHAL()
    clock = FakeClock()
    core = Core(hal, clock, still_calibration.load(), command_timeout_ms=500)
    data, sched = script.build(n_ticks)
    stream = ScriptedStream(data, sched, out_size=1 << 20)
    fw = Firmware(core, stream, clock, tick_hz=100, telemetry_hz=10)
    per_tick = []
    states = []
    for _ in range(n_ticks):
        inverses[0] = 0
        fw.step()
        per_tick.append(inverses[0])
        states.append(core.state)
        clock.sleep_us(fw.period_us)
    frames, _ = M.decode_all(bytes(stream.out[:stream.n_out]))
    return core, fw, frames, per_tick, states


def test_a_set_gait_is_solved_a_tripod_a_tick_and_acked_once_solved(monkeypatch):
    """No tick solves more than one of a set-gait's four inverses: the first in the tick
    the command runs, one a tick after, then the tick of the ack, where the gait starts;
    the commands behind it wait, and one that fails to solve is refused (unreachable)."""
    from sorx.core import S_GAIT
    s = Script()
    s.send(0, P.HELLO, take=True)
    walk = s.send(2, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    after = s.send(2, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    high = s.send(12, P.SET_GAIT, gait=gaits.LEFT, height_mm=300)     # unreachable
    s.heartbeats(3, 20)
    core, fw, frames, per_tick, states = _stepper(s, 20, monkeypatch)
    assert max(per_tick) == 1 and per_tick[2:7] == [1, 1, 1, 1, 0] and per_tick[12] == 1
    assert states[5] != S_GAIT and states[6] == S_GAIT      # it starts once solved
    kinds = [(f["type"], f.get("acked_seq")) for f in frames]
    assert kinds.index(("ack", walk)) < kinds.index(("ack", after))
    r = replies(frames)
    assert REASONS[r[high]["reason"]] == "unreachable"
    assert core.state == 1 and core.ctrl.desired_pa[2] == 20000   # the channel command ran


@pytest.mark.parametrize("how", ["stop", "vent", "hello"])
def test_a_set_gait_being_solved_is_dropped_by_stop_vent_or_a_new_session(how, monkeypatch):
    """STOP, VENT or a new session in the tick after a set-gait began: its gait never
    starts and it gets no reply (counted in cmd_dropped, as an overtaken command)."""
    from sorx.core import S_GAIT
    s = Script()
    s.send(0, P.HELLO, take=True)
    walk = s.send(2, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    if how == "stop":
        s.send(3, P.STOP)
    elif how == "vent":
        s.send(3, P.SET_GAIT, gait=gaits.VENT)
    else:
        s.send(3, P.HELLO, take=True)
    s.heartbeats(4, 15)
    core, fw, frames, per_tick, states = _stepper(s, 15, monkeypatch)
    assert S_GAIT not in states and not core.gaits.solving
    assert walk not in replies(frames) and fw.cmd_dropped >= 1
    assert sum(per_tick) < 4                                  # its poses never solved


def test_run_collects_between_ticks_after_a_command_and_never_in_one():
    """The collection (gc.collect on a board) runs in the wait after a tick in which a
    queued command's handler ran (unlocked: it may allocate), outside the tick, and not
    after the ticks without one (HELLO and heartbeats allocate nothing)."""
    s = Script()
    s.send(0, P.HELLO, take=True)
    s.send(5, P.SET_CHANNEL, channel=3, mode=PRESSURIZE, desired_pa=20000)
    s.send(12, P.SET_GAIT, gait=gaits.WALK, height_mm=132)
    hal = FakeHAL()
    clock = FakeClock()
    core = Core(hal, clock, still_calibration.load(), command_timeout_ms=0)
    data, sched = s.build(30)
    stream = ScriptedStream(data, sched, out_size=1 << 20)
    in_tick = [0]
    after = []
    fw = Firmware(core, stream, clock, tick_hz=100, telemetry_hz=10,
                  collect=lambda: after.append((fw.steps, in_tick[0])))
    step = fw.step

    def marked():
        in_tick[0] = 1
        step()
        in_tick[0] = 0
    fw.step = marked
    fw.run(clock.sleep_us, max_ticks=30)
    # after the ticks of the channel command and the set-gait's five parts (steps 5,
    # 12-16: fw.steps counts the tick just run)
    assert after == [(6, 0), (13, 0), (14, 0), (15, 0), (16, 0), (17, 0)]
