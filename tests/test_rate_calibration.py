"""`sorx calibrate rates` on the lockstep twin: it writes a calibration the loader
accepts whose rate tables bracket the twin's true path rates; it vents on Ctrl-C and
on errors; bad arguments get one line; and a robot away from the shipped tables (a
stronger pump) is protected by its own measured tables where the shipped ones let a
low sensor gain past the limit, and walks on them without a fault."""
import json
import os
import signal

import pytest
from click.testing import CliRunner

from sorx import calibration, protocol as P
from sorx.desktop import link as L, path_rates as R, rate_calibration as RC
from sorx.desktop.cli import cli
from sorx.pressure_control import default_actuator_map
from sorx.safety import FAULT_SENSOR
from sorx.sim2d import params as _params
from sorx.sim2d.faults import Bench
from sorx.sim2d.twin import Twin

PORT = "sim://?lockstep=1"
# the bracket is judged on twin_curve's instantaneous rate: on the default twin's
# pulsing pump (pump_ripple) its trough lies below what chords of the board's
# readings measure, so the tables are measured on the unpulsed profile "first"
BRACKET_PORT = PORT + "&profile=first"


def _links(monkeypatch):
    """The Links the command opens (to read the twin behind them)."""
    links = []
    init = L.Link.__init__

    def link_init(self, *a, **k):
        init(self, *a, **k)
        links.append(self)
    monkeypatch.setattr(L.Link, "__init__", link_init)
    return links


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    out = tmp_path_factory.mktemp("rates") / "rates.json"
    r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", BRACKET_PORT, "--repeats", "2",
                                 "--out", str(out)])
    return r, out


def _at(rows, p_pa, col):
    """A table's rate (Pa/ms = kPa/s) at p_pa, linear between rows, as the board reads it."""
    if p_pa <= rows[0][0]:
        return rows[0][col]
    for a, b in zip(rows, rows[1:]):
        if p_pa <= b[0]:
            return a[col] + (b[col] - a[col]) * (p_pa - a[0]) / (b[0] - a[0])
    return rows[-1][col]


def test_the_measured_calibration_loads_and_brackets_the_twins_true_rates(measured):
    r, out = measured
    assert r.exit_code == 0, r.output
    assert "written to" in r.output
    data = json.loads(out.read_text())
    cal = calibration.load(str(out))
    p = _params.make(profile_name="first")
    for ch in range(1, 9):
        assert set(RC.RATE_KEYS) <= set(data["channels"][str(ch)])
        c = cal.channel(ch)
        fill = R.twin_curve(ch, "in", -20.0, p)
        vent = R.twin_curve(ch, "out", 33.0, p)
        # the fill from atmosphere, on the bound's model (falling to nothing at the stall)
        s = c.fill_stall_kpa
        norm = [q * s / (s - x) for x, q in fill if 0.0 <= x <= 33.0]
        assert c.fill_min_kpa_s <= min(norm) and max(norm) <= c.fill_kpa_s, (ch, min(norm),
                                                                             max(norm))
        for x, q in vent:
            if -20.0 <= x <= 33.0 and q > 2.0:     # (not the leak before the flow starts)
                lo = _at(c.vent_rows, x * 1000, 1)
                hi = _at(c.vent_rows, x * 1000, 2)
                assert lo <= q <= hi, (ch, x, q, lo, hi)
        for x, q in fill:
            if -20.0 <= x < 0.0 and q > 2.0:
                assert _at(c.fill_below_rows, x * 1000, 1) <= q, (ch, x, q)


def test_the_command_prints_the_calibration_without_out(monkeypatch):
    # (the tables from the module's run, not a second one: the procedure is stubbed)
    monkeypatch.setattr(RC.RateProcedure, "run", lambda self: [])
    monkeypatch.setattr(RC, "tables", lambda frames, cal, chans: (
        {ch: {"fill_kpa_s": 95.0, "fill_min_kpa_s": 72.0, "tube_drop_kpa": 0.0, "spinup_s": 0.0}
         for ch in chans}, {ch: {
            "fill_at_atm_kpa_s": (80.0, 82.0), "chords": (1, 1, 1)} for ch in chans}))
    r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", PORT, "--channels", "5"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout[r.stdout.index("{"):])["channels"]["5"]["fill_kpa_s"] == 95.0


def _pins_safe(link):
    """Judged by the twin's pins: every pressure pump off, every fill valve shut."""
    vin, pin = default_actuator_map(8)[:2]
    pl = link.port.twin.plant
    return not any(pl.pumps[j] for j in set(pin)) and not any(pl.valves[v] for v in vin)


def test_ctrl_c_vents_and_writes_nothing(tmp_path, monkeypatch):
    links = _links(monkeypatch)
    out = tmp_path / "r.json"
    orig = L.Link.set_channel
    calls = [0]

    def hooked(self, *a, **k):
        r = orig(self, *a, **k)
        calls[0] += 1
        if calls[0] == 4:                       # mid-fill of ch1
            os.kill(os.getpid(), signal.SIGINT)
        return r
    monkeypatch.setattr(L.Link, "set_channel", hooked)
    r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", PORT, "--out", str(out)])
    assert r.exit_code == 130, r.output
    assert "interrupted (SIGINT): the robot was vented" in r.output
    assert not out.exists()
    assert _pins_safe(links[0])
    assert max(abs(p) for p in links[0].port.twin.plant.pressure_kpa) < 2.0   # vented


def test_an_error_mid_run_vents_with_one_line(tmp_path, monkeypatch):
    links = _links(monkeypatch)
    orig = RC.RateProcedure._drive
    calls = [0]

    def drive(self, chs, up, what):
        calls[0] += 1
        if calls[0] == 3:
            self._wait(0.2)                      # (a fill under way)
            raise L.LinkError("no answer to set_channel within 1.0 s")
        return orig(self, chs, up, what)
    monkeypatch.setattr(RC.RateProcedure, "_drive", drive)
    r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", PORT,
                                 "--out", str(tmp_path / "r.json")])
    assert r.exit_code == 1
    assert r.output.strip().splitlines()[-1] == (
        "Error: no answer to set_channel within 1.0 s (the robot was vented)")
    assert "Traceback" not in r.output and _pins_safe(links[0])


@pytest.mark.parametrize("args, says", [
    (["--channels", "0,9"], "channels are 1-8"),
    (["--channels", "five"], "give channel numbers 1-8"),
    (["--repeats", "0"], "--repeats"),
    (["--out", "/no/such/dir/r.json"], "does not exist"),
    (["--port", "sim://?speed=fast"], "cannot open"),
])
def test_bad_arguments_get_one_line(args, says):
    base = {"--port": PORT}
    for k in range(0, len(args), 2):
        base[args[k]] = args[k + 1]
    argv = ["calibrate", "rates"] + [x for kv in base.items() for x in kv]
    r = CliRunner().invoke(cli, argv)
    assert r.exit_code != 0 and "Traceback" not in r.output
    assert says in r.output and "Error" in r.output.strip().splitlines()[-1]


def test_tables_the_loader_refuses_are_not_written(tmp_path, monkeypatch):
    monkeypatch.setattr(RC.RateProcedure, "run", lambda self: [])
    monkeypatch.setattr(RC, "tables", lambda frames, cal, chans: (
        {ch: {"fill_kpa_s": 95.0, "fill_min_kpa_s": 40.0,
              "measured_fill_kpa_s": [80.0, 82.0], "tube_drop_kpa": 0.0, "spinup_s": 0.0}
         for ch in chans},
        {ch: {"fill_at_atm_kpa_s": (80.0, 82.0), "chords": (1, 1, 1)} for ch in chans}))
    out = tmp_path / "r.json"
    r = CliRunner().invoke(cli, ["calibrate", "rates", "--port", PORT, "--channels", "5",
                                 "--out", str(out)])
    assert r.exit_code == 1 and not out.exists() and "Traceback" not in r.output
    assert r.output.strip().splitlines()[-1] == (
        "Error: the measured tables are refused by the calibration loader: channel "
        "5.fill_min_kpa_s (40) is below 64.2 kPa/s (0.783 of the fastest measured): the "
        "check of a reading that rises too slowly would not be effective; nothing written")
    assert not [f for f in os.listdir(tmp_path)]        # (no file beside it either)


def test_a_stronger_pump_is_bounded_by_its_measured_tables():
    """A robot whose pump moves 1.25 times the twin's air (pump flow 100): on the
    shipped tables its chamber fills faster than the bound, and a sensor reading 0.75
    of it passes for healthy (the chamber far past its limit, unnoticed); on the tables
    measured on this robot the bound rises as fast as its chamber, the sensor is
    distrusted and the chamber stays within the limit + 2 kPa. The robot walks on its
    own tables without a fault."""
    params = {"pump_flow": 100.0}
    tw = Twin(seed=0, params=params, firmware=True)
    link = L.Link(PORT)
    link.port.twin = tw                       # (this robot behind the link)
    cal = calibration.load()
    proc = RC.RateProcedure(link, cal, repeats=2)
    keys, _ = RC.tables(proc.run(), cal)
    assert not proc.faults_seen
    own = RC.check(RC.calibration_with(None, keys, "test"))
    assert own.channel(5).fill_kpa_s > cal.channel(5).fill_kpa_s
    peaks = {}
    for name, c in (("shipped", None), ("measured", own)):
        b = Bench(seed=0, cal=c, params=params)
        b.distort("gain", 5, 0.75)
        b.channel(5, 33)
        b.run(5)
        peaks[name] = b.peak_kpa[4], b.core.safety.fault[4]
    assert peaks["shipped"][0] > 38.0 and not peaks["shipped"][1]
    assert peaks["measured"][0] <= 38.0 and peaks["measured"][1] == FAULT_SENSOR
    b = Bench(seed=0, cal=own, params=params)
    b.send(P.SET_GAIT, gait=1, height_mm=132)
    b.run(15)
    assert not any(b.core.safety.fault) and max(b.peak_kpa) <= 36.0


MEASURED_OK = {"fill_kpa_s": 70.0, "fill_min_kpa_s": 55.0, "measured_fill_kpa_s": [60.0, 66.0]}


def _measured(lo, hi, fmin):
    """ch5's rate keys as `sorx calibrate rates` writes them for a pump measured at
    [lo, hi] kPa/s from atmosphere (the shipped vacuum tables)."""
    below = calibration.load().channel(5).fill_below_rows
    return {"5": {"fill_kpa_s": round(1.2 * hi), "fill_min_kpa_s": fmin,
                  "measured_fill_kpa_s": [lo, hi],
                  "fill_below_kpa_s": [[p / 1000.0, max(r, fmin)] for p, r in below]}}


def test_the_loader_refuses_a_pump_its_vacuum_path_cannot_hold_under_the_limit():
    """The relief's balance (sorx.calibration): a pump running with its pin low behind a
    fill valve stuck open, against the relief's vacuum path, holds its chamber where
    the two meet: on the twin 25.8 kPa at pump_flow 80 (the shipped tables: accepted),
    32.9 at 100, 39.0 at 120 (tools/redteam/attacks13.py ghost_prior_sweep)."""
    calibration.load()
    calibration.load(overrides={"channels": _measured(96.0, 104.0, 86.0)})
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(overrides={"channels": _measured(114.0, 126.0, 102.0)})
    assert str(e.value).startswith("channel 5: at its limit (36 kPa) its pump (120.0 kPa/s"), \
        str(e.value)
    assert "stuck open would be held above the limit" in str(e.value)


@pytest.mark.parametrize("change, says", [
    ({"fill_kpa_s": 64.0}, "below the fill measured on the robot (66"),
    ({"fill_kpa_s": 90.0}, "more than 1.25 times the fastest fill measured"),
    ({"fill_min_kpa_s": 61.0}, "above the slowest fill measured on the robot (60"),
    ({"fill_min_kpa_s": 49.0}, "below 51.7 kPa/s (0.783 of the fastest measured)"),
    ({"fill_kpa_s": 40.0, "fill_min_kpa_s": 36.0, "measured_fill_kpa_s": [36.0, 40.0]},
     "below what its chamber can fill (48"),
    ({"measured_fill_kpa_s": [66.0, 60.0]}, "min must be below max"),
])
def test_the_loader_judges_a_measured_channel_by_its_measurement(change, says):
    calibration.load(overrides={"channels": {"5": MEASURED_OK}})      # below the twin's 92
    with pytest.raises(calibration.CalibrationError) as e:
        calibration.load(overrides={"channels": {"5": dict(MEASURED_OK, **change)}})
    assert says in str(e.value) and "channel 5" in str(e.value)
    with pytest.raises(calibration.CalibrationError):     # (no measurement: the twin's floor)
        calibration.load(overrides={"channels": {"5": {"fill_kpa_s": 70.0,
                                                       "fill_min_kpa_s": 55.0}}})


def _fills(rate_kpa_s, share, rng, n=3, noise_pa=400, top_kpa=20.0, stall_kpa=70.0):
    """Telemetry frames (ten a second) of n fills of ch5 from -20 kPa to top_kpa with
    share - 1 other channels of its pump (ch6-8) open beside it: above atmosphere
    dp/dt = rate / share (1 - p / stall), below it three times as fast; within 3 kPa
    of its setpoint Algorithm 1 closes and opens the path between frames (half the
    rate); each reading off by the sensor's noise."""
    vin, pin = default_actuator_map(8)[:2]
    frames, ticks = [], 0

    def frame(p_kpa, open_):
        v, pumps = [0] * 16, [0] * 6
        for i in range(4, 4 + share):
            v[vin[i]] = open_
        pumps[pin[4]] = open_
        pa = [0] * 8
        pa[4] = int(p_kpa * 1000 + rng.gauss(0, noise_pa))
        frames.append({"ticks": ticks, "valves": v, "pumps": pumps, "faults": [0] * 8,
                       "pressure_pa": pa, "desired_pa": [int(top_kpa * 1000)] * 8})
    for _ in range(n):
        p = -20.0
        frame(p, 0)
        ticks += 10
        while p < top_kpa:
            frame(p, 1)
            for _ in range(100):              # 1 ms steps
                r = rate_kpa_s / share * (1 - p / stall_kpa) * (3 if p < 0 else 1)
                p += r * (0.5 if p > top_kpa - 3 else 1.0) * 0.001
            ticks += 10
        frame(p, 0)
        ticks += 10
    return frames


@pytest.mark.parametrize("share", [2, 4])
def test_whole_fills_measure_the_pump_where_chords_spread(share):
    """A fill's one chord from atmosphere to short of its setpoint, fitted over every
    frame, gives the pump's rate within a few per cent; the 0.2 s chords spread
    beyond what the loader takes (their slowest across Algorithm 1's closures)."""
    import random
    rng = random.Random(share)
    frames = _fills(90.0, share, rng, n=4, noise_pa=800)
    amap = default_actuator_map(8)
    runs = R.fill_runs(frames, amap, [3000] * 8, [70.0] * 8)[5]
    est = R.fill_estimates(runs, min_s=0.0)
    lo, hi = R.pooled_band(est)
    assert 0.9 * 90 <= lo <= hi <= 1.1 * 90, (est, lo, hi)
    assert lo / hi > 0.87                         # (what fill_min's 0.783 share needs)
    chords = R.telemetry_samples(frames, amap)[(5, "in")]
    rates = [R.at_atmosphere(p0, p1, (p1 - p0) / r, 70.0) * s
             for p0, p1, r, s, first in chords if 0 <= p0 < p1 and not first]
    assert min(rates) / max(rates) < 0.8, rates


def _slow_fill(ch, cal, tau_s, share=1.0):
    """Telemetry of one fill of channel ch from rest alone on its pump, frames ten a
    second, its chamber rising at `share` of the calibration's slowest fill times the
    pump's share of its flow, 1 - exp(-t / tau_s)."""
    import math
    vin, pin = default_actuator_map(8)[:2]
    i = ch - 1
    c = cal.channel(ch)
    rate = c.fill_min_kpa_s * share
    stall = c.fill_stall_kpa

    def frame(tick, p_kpa, on):
        v, pu = bytearray(16), bytearray(6)
        if on:
            v[vin[i]], pu[pin[i]] = 1, 1
        pr, de = [0] * 8, [0] * 8
        pr[i], de[i] = int(p_kpa * 1000), 30000
        return {"type": "telemetry", "ticks": tick, "valves": bytes(v), "pumps": bytes(pu),
                "pressure_pa": pr, "desired_pa": de, "faults": bytes(8)}
    frames = [frame(k * 10, 0.0, 0) for k in range(6)]
    p, t = 0.0, 0.0
    for k in range(6, 18):
        while t < (k * 10 - 60) / 100.0:
            p += rate * (1 - p / stall) * (1 - math.exp(-t / tau_s)) * 0.001
            t += 0.001
        frames.append(frame(k * 10, p, 1))
    return frames + [frame(180, p, 0)]


def test_the_spin_up_is_what_the_boards_own_check_passes(monkeypatch):
    """spinups replays each fill through the board's slowest-rise window (sorx.safety,
    the one implementation): a pump spinning up 0.3 s from rest behind a fill at the
    slowest rate needs a spin-up, one at its full flow none, and what the core's window
    judges is what decides."""
    from sorx.safety import Safety
    cal = calibration.load()
    keys = {5: {"fill_min_kpa_s": cal.channel(5).fill_min_kpa_s}}
    assert RC.spinups(_slow_fill(5, cal, 0.001), cal, keys) == {5: 0.0}
    slow = _slow_fill(5, cal, 0.3)
    tau = RC.spinups(slow, cal, keys)[5]
    assert 0.0 < tau <= 0.3
    calls = []
    step = Safety._win_step

    def lenient(self, i, v, dt, nf, j):
        calls.append(i)
        step(self, i, v, dt, nf, j)
        return 1 << 20                          # (the window passes whatever it sees)
    monkeypatch.setattr(Safety, "_win_step", lenient)
    assert RC.spinups(slow, cal, keys) == {5: 0.0} and set(calls) == {4}
