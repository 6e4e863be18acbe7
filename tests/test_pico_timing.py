"""The real-Pico estimates of tools/bench_pico.py follow from the calibration's factors
(tools/pico_calibration.json), and its --json object has the shape the docs give. No
emulator and no clock: the emulated figures are made up here, the factors are the
stored ones."""
import json
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))

import bench_pico  # noqa: E402
import pico_calibration  # noqa: E402


@pytest.fixture(scope="module")
def calibration():
    with open(bench_pico.CALIBRATION) as f:
        return json.load(f)


def test_the_stored_factors_follow_from_the_published_and_measured_times(calibration):
    rows = calibration["snippets"]
    assert set(rows) == set(pico_calibration.ORDER)
    for name, (_, rp2040, rp2350) in pico_calibration.PUBLISHED.items():
        r = rows[name]
        assert (r["rp2040_ms"], r["rp2350_ms"]) == (rp2040, rp2350)
        assert r["real_per_emulated"] == pytest.approx(rp2040 / r["emulated_ms"])
        assert r["real_ms_per_mfuel"] == pytest.approx(rp2040 / r["fuel_m"])
    again = pico_calibration.derive(
        {n: (rows[n]["emulated_ms"] * 1000, "") for n in rows},
        {n: (rows[n]["fuel_m"] * 1e6, "") for n in rows})
    for key in ("real_per_emulated", "real_ms_per_mfuel"):
        for group, names in (("interpreter", pico_calibration.INTERPRETER),
                             ("all", pico_calibration.ORDER)):
            s = calibration[key][group]
            assert s == pytest.approx(again[key][group])
            assert s["low"] == pytest.approx(min(rows[n][key] for n in names))
            assert s["high"] == pytest.approx(max(rows[n][key] for n in names))
            assert s["low"] <= s["geomean"] <= s["high"]


@pytest.mark.parametrize("bus_emulated", [False, True])
def test_the_json_maps_every_figure_to_its_estimated_range(calibration, bus_emulated):
    res = {k: [1000 * (i + 1), 3000 * (i + 1)] for i, (k, _) in enumerate(bench_pico.FIGURES)}
    res.update(mem_free_start=[150000], mem_free_low=[90000, 120000],
               fuzz_counts=[40, 30, 12, 0])
    factors = bench_pico.load_factors()
    g = calibration["real_per_emulated"][calibration["estimate_group"]]
    assert factors["per_emulated"] == (g["low"], g["high"])
    cfg = {"sensors": {"chips": [{"addr": 72}, {"addr": 73}], "i2c": {"freq": 400000}}}
    bus_us = bench_pico.bus_us_per_tick(cfg)
    assert bus_us == pytest.approx(2 * 86 * 2.504)       # 313 cycles a bit at 125 MHz
    rep = json.loads(json.dumps(bench_pico.report(
        res, factors, {"core_tick": 276000.0}, {"us_per_tick": bus_us, "emulated": bus_emulated})))
    assert {"firmware_tick_worst", "fuzz_worst"} <= set(rep["real_ms"])
    assert set(rep["real_ms"]) == {k for k, _ in bench_pico.FIGURES} == set(rep["emulated_us"])
    for k, _ in bench_pico.FIGURES:
        mean_us, max_us = res[k]
        b = bus_us if k in bench_pico.SENSOR_FIGURES else 0.0
        cpu = (lambda us: us - b) if bus_emulated else (lambda us: us)
        lo, hi = rep["real_ms"][k]
        assert lo == pytest.approx((cpu(max_us) * g["low"] + b) / 1000, abs=1e-3)
        assert hi == pytest.approx((cpu(max_us) * g["high"] + b) / 1000, abs=1e-3)
        assert rep["real_mean_ms"][k] == pytest.approx(
            [(cpu(mean_us) * g["low"] + b) / 1000, (cpu(mean_us) * g["high"] + b) / 1000],
            abs=1e-3)
        assert lo < hi
    assert "set_gait" not in bench_pico.SENSOR_FIGURES
    assert {"core_tick", "firmware_tick_worst", "fuzz_worst"} <= set(bench_pico.SENSOR_FIGURES)
    f = calibration["real_ms_per_mfuel"][calibration["estimate_group"]]
    assert rep["real_ms_from_fuel"]["core_tick"] == pytest.approx(
        [0.276 * f["low"] + bus_us / 1000, 0.276 * f["high"] + bus_us / 1000], abs=1e-3)
    assert rep["fuzz"] == {"frames": 40, "dropped": 30, "nacks": 12, "loop_errors": 0}


def test_the_fuzzed_stream_is_cut_as_the_picos_stdin_hands_it():
    from sorx import messages as M
    data = bench_pico.fuzz_stream(200)
    assert data == bench_pico.fuzz_stream(200)          # the same stream every run
    at, ticks, stream = 0, 0, bytearray()
    while at < len(data):
        n = data[at]
        assert n <= 64
        stream += data[at + 1:at + 1 + n]
        at += 1 + n
        ticks += 1
    assert ticks == 200
    frames, dec = M.decode_all(bytes(stream))
    kinds = {f["type"] for f in frames}
    assert {"set_channel", "set_gait", "heartbeat"} <= kinds
    assert {f["session"] for f in frames} == {7, 9}
    assert dec.bad_crc > 0 and "stop" not in kinds


def test_the_bench_board_reads_the_chambers_its_pins_fill():
    """bench_pico.drive: the emulated board's sensors read the twin's pneumatics, which
    its pins drive (a fake board here: channel 3's fill path open; --atmosphere: every
    chamber at atmosphere whatever the pins)."""
    from sorx.pressure_control import default_actuator_map
    v_in, p_in = default_actuator_map()[:2]

    class Board:
        def __init__(self):
            self.seen = []

        def step(self, us, pressures_kpa):
            self.seen.append(list(pressures_kpa))
            return b"BENCH-DONE" if len(self.seen) == 50 else b""

        def actuators(self):
            valves, pumps = [0] * 16, [0] * 6
            valves[v_in[2]] = 1
            pumps[p_in[2]] = 1
            return valves, pumps
    b = Board()
    assert bench_pico.drive(b) == bytearray(b"BENCH-DONE")
    assert len(b.seen) == 50 and b.seen[0][2] == 0.0 and b.seen[-1][2] > 5.0
    assert all(p == 0.0 for j, p in enumerate(b.seen[-1]) if j != 2)
    b = Board()
    bench_pico.drive(b, plant=False)
    assert all(p == 0.0 for s in b.seen for p in s)
