"""The emulated Pico's ADS1115s take real time (sim2d/pico/ads1115.mjs): each I2C
transfer takes its bits at the bus clock the firmware programmed, and a conversion
ends 1/DR (at the chip's rate error) after the config write that started it; a read
before then returns the previous conversion and the config register's OS bit reads 0
(converting). Lockstep on rp2040js's own I2C peripheral, no firmware: one Node run
of tests/ads1115_bus.mjs per case. Skipped only where Node is absent."""
import json
import os
import shutil
import subprocess

import pytest

pytestmark = pytest.mark.skipif(shutil.which("node") is None,
                                reason="the emulated Pico needs Node.js (not on PATH)")

HERE = os.path.dirname(os.path.abspath(__file__))
SPS = [8, 16, 32, 64, 128, 250, 475, 860]
CLK_HZ = 125e6


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from sorx.sim2d.pico import board
    rp = os.path.join(board.node_dir(), "node_modules", "rp2040js", "dist", "esm", "index.js")
    ads = os.path.join(os.path.dirname(board.__file__), "ads1115.mjs")
    folder = tmp_path_factory.mktemp("bus")

    def run(ops, freq=400000, rate_error=0.0, chips=(72,)):
        path = folder / "script.json"
        path.write_text(json.dumps({"freq": freq, "rate_error": rate_error,
                                    "chips": list(chips), "ops": ops}))
        r = subprocess.run(["node", os.path.join(HERE, "ads1115_bus.mjs"), rp, ads, str(path)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)
    return run


def bit_ns(freq):
    """pico-sdk's i2c_set_baudrate: SCL high + low counts of clk_sys a bit."""
    return int((CLK_HZ + freq // 2) // freq) / CLK_HZ * 1e9


def config(mux, dr=7):
    """A single-shot config write of AINmux at data rate code dr (OS=1, 4.096 V)."""
    return [1, 0x80 | ((4 + mux) << 4) | (1 << 1) | 1, (dr << 5) | 0x03]


def conv(r):
    return (r["bytes"][0] << 8) | r["bytes"][1]


@pytest.mark.parametrize("freq", [400000, 100000])
def test_a_transfer_takes_its_bits_at_the_bus_clock(run, freq):
    ops = [{"op": "write", "addr": 72, "bytes": config(0)},
           {"op": "read", "addr": 72, "reg": 0, "n": 2},
           {"op": "read", "addr": 73, "reg": 0, "n": 2}]      # nobody at 0x49: NACK
    w, r, nack = run(ops, freq=freq)
    t = bit_ns(freq)
    # START, address + 3 bytes (9 bits each), STOP; the clock moves in 100 ns steps
    assert abs((w["t1_ns"] - w["t0_ns"]) - 38 * t) <= 100
    # pointer write, repeated START, address, 2 bytes read
    assert abs((r["t1_ns"] - r["t0_ns"]) - 48 * t) <= 100
    assert nack["abort"] == 1 and abs((nack["t1_ns"] - nack["t0_ns"]) - 11 * t) <= 100


@pytest.mark.parametrize("rate_error,dr", [(-0.1, 7), (0.0, 7), (0.1, 7), (0.0, 4)])
def test_a_read_before_1_over_dr_returns_the_previous_conversion(run, rate_error, dr):
    conv_ns = 1e9 / (SPS[dr] * (1 + rate_error))
    ops = [{"op": "counts", "addr": 72, "counts": [1111, 2222, 3333, 4444]},
           {"op": "write", "addr": 72, "bytes": config(0, dr)},
           {"op": "wait_us", "us": conv_ns / 1000 + 50},
           {"op": "read", "addr": 72, "reg": 0, "n": 2},           # AIN0's conversion
           {"op": "write", "addr": 72, "bytes": config(2, dr)},    # AIN2 starts
           {"op": "wait_us", "us": 0.5 * conv_ns / 1000, "from": 4},
           {"op": "read", "addr": 72, "reg": 0, "n": 2},           # halfway
           {"op": "read", "addr": 72, "reg": 1, "n": 2},
           {"op": "wait_us", "us": conv_ns / 1000 + 10, "from": 4},
           {"op": "read", "addr": 72, "reg": 0, "n": 2},           # once it ended
           {"op": "read", "addr": 72, "reg": 1, "n": 2}]
    out = run(ops, rate_error=rate_error)
    assert conv(out[3]) == 1111
    start_ns = out[4]["t1_ns"] - bit_ns(400000)          # at the last byte's ACK
    before_c, before_cfg = out[6], out[7]
    assert before_cfg["t1_ns"] < start_ns + conv_ns
    assert conv(before_c) == 1111                 # the conversion register still holds AIN0's
    assert not conv(before_cfg) & 0x8000          # OS = 0: converting
    after_c, after_cfg = out[9], out[10]
    assert after_c["t0_ns"] > start_ns + conv_ns
    assert conv(after_c) == 3333
    assert conv(after_cfg) & 0x8000               # OS = 1: idle
    assert (conv(after_cfg) >> 12) & 7 == 6       # MUX: AIN2


def test_a_start_during_a_conversion_starts_none(run):
    ops = [{"op": "counts", "addr": 72, "counts": [1111, 2222, 3333, 4444]},
           {"op": "write", "addr": 72, "bytes": config(1)},
           {"op": "write", "addr": 72, "bytes": config(3)},      # 95 us later: still busy
           {"op": "wait_us", "us": 2000},
           {"op": "read", "addr": 72, "reg": 0, "n": 2}]
    assert conv(run(ops)[4]) == 2222
