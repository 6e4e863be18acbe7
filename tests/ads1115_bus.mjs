// Lockstep harness for sim2d/pico/ads1115.mjs on rp2040js's own I2C peripheral: its
// registers written as pico-sdk writes them, the clock ticked 100 ns at a time, no
// firmware (tests/test_ads1115_bus.py).
//
// argv: rp2040js's esm index.js, ads1115.mjs, a JSON script
//   {"freq": Hz, "rate_error": e, "chips": [72],
//    "ops": [{"op": "counts", "addr", "counts": [4]}, {"op": "wait_us", "us", "from"?},
//            {"op": "write", "addr", "bytes": [..]}, {"op": "read", "addr", "reg", "n"},
//            {"op": "alive", "value": false}]}
// stdout: one JSON list, per op {"t0_ns", "t1_ns", "bytes"?, "abort"?}.
import fs from 'fs';
import { pathToFileURL } from 'url';

const [rpPath, adsPath, scriptPath] = process.argv.slice(2);
const { RP2040 } = await import(pathToFileURL(rpPath).href);
const { ADS1115, attachBus } = await import(pathToFileURL(adsPath).href);
const script = JSON.parse(fs.readFileSync(scriptPath, 'utf8'));

const IC_CON = 0x00, IC_TAR = 0x04, IC_DATA_CMD = 0x10, IC_FS_SCL_HCNT = 0x1c;
const IC_FS_SCL_LCNT = 0x20, IC_RAW_INTR_STAT = 0x34, IC_CLR_STOP_DET = 0x60;
const IC_ENABLE = 0x6c, IC_RXFLR = 0x78, IC_TX_ABRT_SOURCE = 0x80;
const STOP_DET = 1 << 9, RESTART = 1 << 10, STOP = 1 << 9, CMD = 1 << 8;

const mcu = new RP2040();
const i2c = mcu.i2c[0];
let alive = true;
const chips = {};
for (const a of script.chips) chips[a] = new ADS1115(() => mcu.clock.nanos, script.rate_error);
attachBus(i2c, mcu.clock, chips, () => alive, () => mcu.clkSys);

// pico-sdk's i2c_set_baudrate at clk_sys
const period = Math.floor((mcu.clkSys + script.freq / 2) / script.freq);
const lcnt = Math.floor((period * 3) / 5);
i2c.writeUint32(IC_ENABLE, 0);
i2c.writeUint32(IC_CON, (1 << 8) | (1 << 6) | (1 << 5) | (2 << 1) | 1);  // TX_EMPTY_CTRL, fast, master
i2c.writeUint32(IC_FS_SCL_HCNT, period - lcnt);
i2c.writeUint32(IC_FS_SCL_LCNT, lcnt);

function until(done) {
  for (let k = 0; k < 1e6 && !done(); k++) mcu.clock.tick(100);
}

function transfer(addr, cmds) {
  i2c.writeUint32(IC_ENABLE, 0);
  i2c.writeUint32(IC_TAR, addr);
  i2c.writeUint32(IC_ENABLE, 1);
  for (const c of cmds) i2c.writeUint32(IC_DATA_CMD, c);
  until(() => i2c.readUint32(IC_RAW_INTR_STAT) & STOP_DET);
  i2c.readUint32(IC_CLR_STOP_DET);
  const abort = i2c.readUint32(IC_TX_ABRT_SOURCE) & 0x1ffff;
  const bytes = [];
  while (i2c.readUint32(IC_RXFLR)) bytes.push(i2c.readUint32(IC_DATA_CMD) & 0xff);
  return { abort, bytes };
}

const out = [];
for (const op of script.ops) {
  const t0 = mcu.clock.nanos;
  let r = {};
  if (op.op === 'counts') chips[op.addr].counts = op.counts;
  else if (op.op === 'alive') alive = op.value;
  else if (op.op === 'wait_us') {          // from now, or from the end of op `from`
    const end = (op.from === undefined ? t0 : out[op.from].t1_ns) + op.us * 1000;
    if (end > t0) mcu.clock.tick(end - t0);
  }
  else if (op.op === 'write') {
    r = transfer(op.addr, op.bytes.map((b, k) => b | (k === op.bytes.length - 1 ? STOP : 0)));
  } else if (op.op === 'read') {            // register pointer, then a repeated START read
    const cmds = [op.reg];
    for (let k = 0; k < op.n; k++) cmds.push(CMD | (k === 0 ? RESTART : 0) | (k === op.n - 1 ? STOP : 0));
    r = transfer(op.addr, cmds);
  }
  out.push({ t0_ns: t0, t1_ns: mcu.clock.nanos, ...r });
}
process.stdout.write(JSON.stringify(out) + '\n');
