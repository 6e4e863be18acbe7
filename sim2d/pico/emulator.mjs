// The emulated Raspberry Pi Pico (rp2040js), driven in lockstep by sim2d/pico/board.py.
//
// argv: bootrom.bin firmware.uf2 fs.img config.json
// config: {"pins": [gpio, ...] (watched outputs, in the order reported),
//          "i2c": {"bus": 0, "chips": [72, 73], "rate_error": -0.1}, "fs_offset": 655360}
// stdin, one JSON object a line:
//   {"op": "step", "us": N, "counts": {"72": [c0, c1, c2, c3], ...}, "tx": "hex"}
//      queue tx for USB CDC (fed to the device paced, it drops past 512 B), set the
//      ADS1115s' input counts, run N us of emulated time;
//   {"op": "i2c", "alive": false}  the ADS1115s stop answering (NACK), or again;
//   {"op": "gpio", "pin": N, "value": true}  drive an input pin (a test's fault trigger);
//   {"op": "host_reads", "value": false}  the USB host stops reading the CDC (its IN
//      transfers wait, so the device's CDC buffer fills), or reads again;
//   {"op": "quit"}
// stdout, one JSON object per step: {"t_us", "cycles", "pins": "0101...", "rx": "hex",
//   "tx_queued", "resets", "connected", "i2c": {"bus_us", "starts", "conversions"},
//   "usb_in": [[bytes, ns, starts], ...], "pin_log": [[ns, starts, "0101..."], ...]}
//   (usb_in: each USB OUT transfer into the device's endpoint buffer, as the host's
//   bytes handed to the board since start, the emulated ns into this step it landed,
//   and the bus's address phases then; pin_log: each change of the watched pins)
//   (the bus's totals since start: emulated us the bus was busy, address phases (a
//   register read has two: pointer, then a repeated START), conversions ended).
import fs from 'fs';
import readline from 'readline';
import { fileURLToPath } from 'url';
import { RP2040, USBCDC, GPIOPinState, ConsoleLogger, LogLevel } from 'rp2040js';
import { decodeBlock } from 'uf2';
import { ADS1115, attachBus } from './ads1115.mjs';

const [bootromPath, uf2Path, fsPath, configPath] = process.argv.slice(2);
const config = JSON.parse(fs.readFileSync(configPath, 'utf8'));
const bootrom = fs.readFileSync(bootromPath);
const uf2 = fs.readFileSync(uf2Path);
const fsImage = fs.readFileSync(fsPath);
const CYCLE_NS = 8;            // 125 MHz
const PACE_BYTES = 48;         // CDC bytes fed to the device per emulated millisecond

let mcu = null;
let cdc = null;
let connected = false;
let resets = 0;
let rx = [];
const txQueue = [];
// the ADS1115s (sim2d/pico/ads1115.mjs): bus time per transfer, 1/DR per conversion
// at each chip's rate error (config.i2c.rate_error, e.g. -0.1: 10 % slow)
const chips = {};              // addr -> ADS1115
let i2cAlive = true;
const busStats = { busNs: 0, starts: 0 };
const rateError = config.i2c.rate_error || 0;
for (const a of config.i2c.chips) chips[a] = new ADS1115(() => mcu.clock.nanos, rateError);

// ---- flash that writes ---------------------------------------------------------
// rp2040js (1.4.x) keeps the SSI registers but models no flash chip, so the bootrom's
// flash_range_erase ("RE") and flash_range_program ("RP") return without writing
// (upstream: wokwi/rp2040js#156/#157, SSI flash emulation). Each is replaced by
// `BKPT #n; BX LR`, found through the bootrom's ROM table; the breakpoint erases 4 KiB
// sectors to 0xFF or ANDs bytes from SRAM into `flashImage`, which outlives resets
// (a reset boots from it). {"op": "save", "path", "offset", "length"} writes a region
// of it to a file (answer: {"saved", "flash_writes"}). Drop this block when a release
// emulates the flash chip behind the SSI.
const FLASH_BYTES = 2 * 1024 * 1024;
const SECTOR = 4096;
const BKPT_ERASE = 0x52, BKPT_PROGRAM = 0x50;
const flashImage = new Uint8Array(FLASH_BYTES).fill(0xff);
for (let off = 0; off + 512 <= uf2.length; off += 512) {
  const b = decodeBlock(new Uint8Array(uf2.buffer, uf2.byteOffset + off, 512));
  flashImage.set(b.payload, b.flashAddress - 0x10000000);
}
flashImage.set(fsImage, config.fs_offset);       // an empty fs.img: a blank file system
let flashWrites = 0;

function romFunc(m, code) {
  // the ROM table: a 16-bit pointer at 0x14 to (code, address) halfword pairs
  const rd16 = (a) => (m.bootrom[a >> 2] >>> ((a & 2) * 8)) & 0xffff;
  for (let p = rd16(0x14); rd16(p); p += 4) if (rd16(p) === code) return rd16(p + 2) & ~1;
  throw new Error('no ROM function ' + code);
}

function patch16(m, addr, v) {
  const i = addr >> 2, sh = (addr & 2) * 8;
  m.bootrom[i] = (m.bootrom[i] & ~(0xffff << sh)) | (v << sh);
}

function loadFlash(m) {
  m.flash.set(flashImage);
  const re = romFunc(m, 0x52 | (0x45 << 8)), rp = romFunc(m, 0x52 | (0x50 << 8));
  patch16(m, re, 0xbe00 | BKPT_ERASE); patch16(m, re + 2, 0x4770);
  patch16(m, rp, 0xbe00 | BKPT_PROGRAM); patch16(m, rp + 2, 0x4770);
  m.onBreak = (code) => {
    const r = m.core.registers;
    if (code === BKPT_ERASE) {             // (offset, count, block size, block command)
      const start = r[0] & ~(SECTOR - 1);
      const end = Math.min(FLASH_BYTES, (r[0] + r[1] + SECTOR - 1) & ~(SECTOR - 1));
      if (start < end) { flashImage.fill(0xff, start, end); m.flash.fill(0xff, start, end); }
    } else if (code === BKPT_PROGRAM) {    // (offset, data in RAM, count)
      for (let k = 0; k < r[2] && r[0] + k < FLASH_BYTES; k++) {
        const v = flashImage[r[0] + k] & m.readUint8(r[1] + k);
        flashImage[r[0] + k] = v;
        m.flash[r[0] + k] = v;
      }
    } else {
      return;
    }
    flashWrites += 1;
  };
}

function saveFlash(path, offset, length) {
  fs.writeFileSync(path + '.tmp', flashImage.subarray(offset, offset + length));
  fs.renameSync(path + '.tmp', path);
}
// ---- end of flash that writes --------------------------------------------------

// ---- the instruction decoder as one table lookup -----------------------------------
// rp2040js (1.4.x) decodes each Thumb instruction by testing its opcode against some 80
// patterns in turn (alphabetical: a store tests about 60 first), the commonest cost of
// the emulation. The same function, rebuilt from rp2040js's own source once at start:
// its branches kept verbatim, and for each of the 65536 first halfwords a table says
// which branch the chain of tests would take (where a test reads the second halfword of
// a 32-bit instruction, its tests stay, in their order, before the branch). The same
// branch for every opcode, so the same emulation, cycle for cycle.
function scanTo(s, k, close) {
  // from s[k] (an opening bracket) to the index of its closing one, skipping strings,
  // template literals (and their ${...}) and comments
  const open = s[k];
  let depth = 0;
  for (let i = k; i < s.length; i++) {
    const c = s[i];
    if (c === '/' && s[i + 1] === '/') { i = s.indexOf('\n', i); if (i < 0) break; continue; }
    if (c === '/' && s[i + 1] === '*') { i = s.indexOf('*/', i + 2) + 1; continue; }
    if (c === "'" || c === '"') {
      for (i++; s[i] !== c; i++) if (s[i] === '\\') i++;
      continue;
    }
    if (c === '`') {
      for (i++; s[i] !== '`'; i++) {
        if (s[i] === '\\') i++;
        else if (s[i] === '$' && s[i + 1] === '{') i = scanTo(s, i + 1, '}');
      }
      continue;
    }
    if (c === open) depth++;
    else if (c === close && --depth === 0) return i;
  }
  throw new Error('unbalanced ' + open);
}

function skipBlank(s, i) {
  for (;;) {
    while (/\s/.test(s[i])) i++;
    if (s.startsWith('//', i)) i = s.indexOf('\n', i) + 1;
    else if (s.startsWith('/*', i)) i = s.indexOf('*/', i) + 2;
    else return i;
  }
}

function topLevel(cond, op) {
  // cond split at op ('&&' or '||') outside parentheses
  const parts = [];
  let depth = 0, from = 0;
  for (let i = 0; i < cond.length; i++) {
    const c = cond[i];
    if (c === '(') depth++;
    else if (c === ')') depth--;
    else if (depth === 0 && cond.startsWith(op, i)) { parts.push(cond.slice(from, i)); from = i + 2; i++; }
  }
  parts.push(cond.slice(from));
  return parts;
}

function tableDecoder(proto, coreFile) {
  const src = proto.executeInstruction.toString();
  const body = src.slice(src.indexOf('{') + 1, src.lastIndexOf('}'));
  let i = body.indexOf('if (opcode', body.indexOf('let deltaCycles = 1;'));
  const head = body.slice(0, i);
  const branches = [];
  let last = '';                                 // the final else: an unknown instruction
  for (;;) {
    const c0 = body.indexOf('(', i), c1 = scanTo(body, c0, ')');
    const b0 = skipBlank(body, c1 + 1);
    if (body[b0] !== '{') throw new Error('a branch without a block');
    const b1 = scanTo(body, b0, '}');
    branches.push({ cond: body.slice(c0 + 1, c1), body: body.slice(b0 + 1, b1) });
    const j = skipBlank(body, b1 + 1);
    i = b1 + 1;
    if (!body.startsWith('else', j)) break;
    const k = skipBlank(body, j + 4);
    if (body.startsWith('if', k) && !/\w/.test(body[k + 2])) { i = k; continue; }
    if (body[k] !== '{') throw new Error('an else without a block');
    const e1 = scanTo(body, k, '}');
    last = body.slice(k + 1, e1);
    i = e1 + 1;
    break;
  }
  const tail = body.slice(i);
  // the module's names the function uses, from rp2040js's own file
  const file = fs.readFileSync(coreFile, 'utf8');
  const names = ['LOG_NAME', 'spRegister', 'pcRegister', 'signExtend8', 'signExtend16'];
  const declared = [...file.matchAll(/^(?:export )?(?:const|let|var|function|class) (\w+)/gm)]
    .map((m) => m[1]).concat([...file.matchAll(/^import \{([^}]*)\}/gm)]
      .flatMap((m) => m[1].split(',').map((x) => x.trim())));
  for (const n of declared) {
    if (n !== 'CortexM0Core' && !names.includes(n) && new RegExp('\\b' + n + '\\b').test(body)) {
      throw new Error('the decoder uses ' + n);
    }
  }
  const prelude = names.map((n) => {
    const m = file.match(new RegExp('^(?:const ' + n + ' = [^\\n]*|function ' + n +
                                    '\\([^)]*\\) \\{[^}]*\\})', 'm'));
    if (!m) throw new Error('no ' + n + ' in ' + coreFile);
    return m[0];
  }).join('\n');
  // per branch: a test of the first halfword alone (true, false per opcode) or one
  // that reads the second halfword too (kept as a test)
  const tests = branches.map((b) => {
    if (!/\bopcode2\b/.test(b.cond)) return { always: new Function('opcode', 'return !!(' + b.cond + ');') };
    if (topLevel(b.cond, '||').length > 1) return { maybe: () => true };
    const first = topLevel(b.cond, '&&').filter((p) => !/\bopcode2\b/.test(p));
    return { maybe: first.length ? new Function('opcode', 'return !!(' + first.join('&&') + ');') : () => true };
  });
  const table = new Uint16Array(65536);
  const cases = new Map();
  const texts = [];
  for (let op = 0; op < 65536; op++) {
    const seq = [];
    let end = -1;
    for (let b = 0; b < branches.length; b++) {
      const t = tests[b];
      if (t.always) { if (t.always(op)) { end = b; break; } }
      else if (t.maybe(op)) seq.push(b);
    }
    const key = seq.join(',') + ':' + end;
    let id = cases.get(key);
    if (id === undefined) {
      id = texts.length;
      cases.set(key, id);
      let text = '';
      for (const b of seq) text += 'if (' + branches[b].cond + ') {' + branches[b].body + '}\nelse ';
      text += '{' + (end >= 0 ? branches[end].body : last) + '}';
      texts.push('case ' + id + ': {\n' + text + '\n} break;');
    }
    table[op] = id;
  }
  const fn = new Function('DECODE', prelude + '\nreturn function executeInstruction() {' + head +
                          'switch (DECODE[opcode]) {\n' + texts.join('\n') + '\n}\n' + tail + '};');
  proto.executeInstruction = fn(table);
}
tableDecoder(Object.getPrototypeOf(new RP2040().core),
             fileURLToPath(new URL('cortex-m0-core.js', import.meta.resolve('rp2040js'))));
// ---- end of the decoder as a table ---------------------------------------------------

// ---- the peripheral lookup, as an array ------------------------------------------
// rp2040js (1.4.x) finds a peripheral by indexing an object keyed by (address >>> 14) << 2
// (0x18000-0x50300: a dictionary, not an array, for V8), and writeUint32 asks it on
// every 32-bit write, to RAM too: 7 % of the emulator's CPU. The same peripherals in a
// dense array over that range: the same answers, as fast as an array reads.
function fastPeripheralLookup(m) {
  const keys = Object.keys(m.peripherals).map(Number);
  const lo = Math.min(...keys) >> 2, n = (Math.max(...keys) >> 2) - lo + 1;
  const table = new Array(n).fill(undefined);
  for (const k of keys) table[(k >> 2) - lo] = m.peripherals[k];
  m.findPeripheral = (address) => {
    const i = (address >>> 14) - lo;
    return i >= 0 && i < n ? table[i] : undefined;
  };
}

// rp2040js's 32-bit read tests the bootrom's and the flash's ranges before SRAM's, its
// write asks for a peripheral first (none lies in SRAM): an aligned SRAM word, the
// commonest access, read or written straight; every other access as rp2040js does it.
function fastSramWords(m) {
  const read = m.readUint32.bind(m), write = m.writeUint32.bind(m);
  const view = m.sramView, lo = 0x20000000, hi = lo + m.sram.length - 3;
  m.readUint32 = (address) => {
    const a = address >>> 0;
    return a >= lo && a < hi && !(a & 3) ? view.getUint32(a - lo, true) : read(a);
  };
  m.writeUint32 = (address, value) => {
    const a = address >>> 0;
    if (a >= lo && a < hi) view.setUint32(a - lo, value, true);
    else write(a, value);
  };
}

function boot(scratch) {
  mcu = new RP2040();
  mcu.logger = new ConsoleLogger(LogLevel.Error);
  fastPeripheralLookup(mcu);
  fastSramWords(mcu);
  mcu.loadBootrom(new Uint32Array(bootrom.buffer, bootrom.byteOffset, bootrom.length / 4));
  loadFlash(mcu);
  const wd = mcu.peripherals[0x40058];
  if (scratch) wd.scratchData.set(scratch);          // scratch registers survive a reset
  watchdogResets(wd);
  mcu.core.PC = 0x10000000;
  connected = false;
  cdc = new USBCDC(mcu.usbCtrl);
  cdc.onDeviceConnected = () => { connected = true; };
  cdc.onSerialData = (buf) => { for (const b of buf) rx.push(b); };
  hostMayStopReading(mcu.usbCtrl, cdc);
  timeUsbIn(mcu, cdc);
  const m = mcu;
  for (const a in chips) chips[a].finish();
  attachBus(mcu.i2c[config.i2c.bus], mcu.clock, chips, () => i2cAlive,
            () => m.clkSys || 125e6, busStats);
}

let pendingReset = false;

// ---- the watchdog: a timeout resets the board -------------------------------------
// Stock rp2040js (1.4.1) re-arms the watchdog's decrement-mode alarm after it fires: at
// a counter of 0 that is an alarm 0 ns away, forever, and the emulation hangs inside
// clock.tick(). Here the trigger disarms the timer and its alarm (as the real reset
// does) and asks runFor() for a reset, which boots a fresh RP2040 (scratch kept).
function watchdogResets(wd) {
  wd.onWatchdogTrigger = () => {
    wd.alarm.enable = false;
    wd.timer.enable = false;
    wd.enable = false;
    pendingReset = true;
  };
}

// ---- a USB host that stops reading --------------------------------------------------
// While hostReads is false, the device's IN transfers on the CDC data endpoint are held
// (the host NAKs them), so MicroPython's CDC buffer fills as on a host that keeps the
// port open but stops reading; they complete when reading resumes.
let hostReads = true;
let heldIn = [];
function hostMayStopReading(usb, cdc) {
  const dpramUpdated = usb.DPRAMUpdated.bind(usb);
  heldIn = [];
  usb.DPRAMUpdated = (offset, value) => {
    const ep = (offset - 0x80) >> 3;                 // 0x80: EP0_IN_BUFFER_CONTROL
    if (!hostReads && cdc.inEndpoint > 0 && ep === cdc.inEndpoint && !(offset & 4) &&
        offset >= 0x80 && offset < 0x100 && (value & (1 << 10))) {
      heldIn.push(offset);
      return;
    }
    dpramUpdated(offset, value);
  };
  usb.releaseHeldIn = () => {
    const held = heldIn;
    heldIn = [];
    for (const o of held) dpramUpdated(o, usb.rp2040.usbDPRAMView.getUint32(o, true));
  };
}

// ---- when the host's bytes reach the board, and when its pins move -----------------
// USB CDC has flow control: a byte is the board's once an OUT transfer has put it into
// the device's endpoint buffer (finishRead), not when the host queued it. Each such
// transfer and each change of the watched pins is logged with its emulated time in the
// step and the sensor bus's address phases then (a fixed number each board tick), so
// a host can count how long, in the board's ticks, a byte takes to act.
let usbIn = 0;                 // host bytes handed to the board since start
let usbLog = [];
let pinLog = [];
let stepT0 = 0;                // emulated ns since start at this step's start
let bootT0 = 0;                // the same at the board's last boot
function stepNs() { return bootT0 + mcu.clock.nanos - stepT0; }
function timeUsbIn(m, cdc) {
  const finishRead = m.usbCtrl.finishRead.bind(m.usbCtrl);
  m.usbCtrl.finishRead = (endpoint, buffer) => {
    finishRead(endpoint, buffer);
    if (endpoint === cdc.outEndpoint && buffer.length) {
      usbIn += buffer.length;
      usbLog.push([usbIn, stepNs(), busStats.starts]);
    }
  };
  let last = null;
  const pinsNow = () => {
    let levels = '';
    for (const p of config.pins) levels += m.gpio[p].value === GPIOPinState.High ? '1' : '0';
    if (levels !== last) { last = levels; pinLog.push([stepNs(), busStats.starts, levels]); }
  };
  for (const p of config.pins) m.gpio[p].addListener(pinsNow);
}
// ---- end of the timed USB input -----------------------------------------------------

// One instruction at a time, the clock advanced by its cycles: rp2040js's clock.tick()
// inlined for an instruction that reaches no alarm (most of them), which only moves
// the counter; one that reaches an alarm goes through tick(), which fires it.
function runFor(ns) {
  const clock = mcu.clock, core = mcu.core;
  const end = clock.nanos + ns;
  while (clock.nanosCounter < end) {
    if (pendingReset) {
      pendingReset = false;
      resets += 1;
      const scratch = Uint32Array.from(mcu.peripherals[0x40058].scratchData);
      const t = clock.nanos;
      bootT0 += t;
      boot(scratch);
      // the new clock starts at 0: carry on for what is left of this step
      return runFor(end - t);
    }
    if (core.waiting) {
      const dt = Math.min(clock.nanosToNextAlarm, end - clock.nanos);
      clock.tick(dt > 0 ? dt : CYCLE_NS);
    } else {
      const d = core.executeInstruction() * CYCLE_NS;
      const alarm = clock.nextAlarm;
      if (alarm && alarm.nanos <= clock.nanosCounter + d) clock.tick(d);
      else clock.nanosCounter += d;
    }
  }
}

function step(us) {
  let left = us * 1000;
  while (left > 0) {
    const slice = Math.min(left, 1e6);
    if (connected) {
      for (let k = 0; k < PACE_BYTES && txQueue.length && cdc.txFIFO.itemCount < 64; k++) {
        cdc.sendSerialByte(txQueue.shift());
      }
    }
    runFor(slice);
    left -= slice;
  }
}

boot(null);
const pins = config.pins;
const rl = readline.createInterface({ input: process.stdin });
rl.on('line', (line) => {
  const cmd = JSON.parse(line);
  if (cmd.op === 'save') {                           // the flash's bytes, written back
    saveFlash(cmd.path, cmd.offset, cmd.length);
    process.stdout.write(JSON.stringify({ saved: cmd.path, flash_writes: flashWrites }) + '\n');
    return;
  }
  if (cmd.op === 'quit') { process.exit(0); }
  if (cmd.op === 'i2c') { i2cAlive = !!cmd.alive; return; }
  if (cmd.op === 'gpio') { mcu.gpio[cmd.pin].setInputValue(!!cmd.value); return; }
  if (cmd.op === 'host_reads') {
    hostReads = !!cmd.value;
    if (hostReads) mcu.usbCtrl.releaseHeldIn();
    return;
  }
  if (cmd.op !== 'step') { process.stdout.write(JSON.stringify({ error: 'unknown op ' + cmd.op }) + '\n'); return; }
  if (cmd.tx) for (let i = 0; i < cmd.tx.length; i += 2) txQueue.push(parseInt(cmd.tx.substr(i, 2), 16));
  if (cmd.counts) for (const a in cmd.counts) if (chips[a]) chips[a].counts = cmd.counts[a];
  stepT0 = bootT0 + mcu.clock.nanos;
  usbLog = [];
  pinLog = [];
  step(cmd.us);
  let levels = '';
  for (const p of pins) levels += mcu.gpio[p].value === GPIOPinState.High ? '1' : '0';
  const out = Buffer.from(rx).toString('hex');
  rx = [];
  process.stdout.write(JSON.stringify({
    t_us: Math.round(mcu.clock.nanos / 1000), cycles: mcu.core.cycles, pins: levels, rx: out,
    tx_queued: txQueue.length + cdc.txFIFO.itemCount, resets, connected,
    i2c: { bus_us: Math.round(busStats.busNs / 1000), starts: busStats.starts,
           conversions: Object.values(chips).reduce((a, c) => a + c.conversions, 0) },
    usb_in: usbLog, pin_log: pinLog,
  }) + '\n');
});
