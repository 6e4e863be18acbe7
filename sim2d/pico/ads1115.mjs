// ADS1115s on an rp2040js I2C bus, in emulated time: a transfer takes bus time and a
// conversion takes 1/DR.
//
// rp2040js (1.4.x) runs an I2C transfer in zero emulated time unless the device model
// delays it: each callback (onStart, onConnect, onWriteByte, onReadByte, onStop) may
// call its complete*() later, and until then the peripheral stays busy and the firmware
// waits on it (pico-sdk polls TX_EMPTY, the RX level, then STOP_DET). Here every phase
// completes after its bits at the bus's clock, as the firmware programmed it
// (IC_FS_SCL_HCNT + LCNT cycles of clk_sys a bit, from the board file's `freq`):
// START or repeated START 1 bit, address + ACK 9, each byte + ACK 9, STOP 1. A byte
// written is taken at its ACK (a config write starts its conversion then); a register
// read goes out as it was at its first byte.
//
// An ADS1115 in single-shot mode (datasheet SBAS444, 9.4.2, 9.6.3): writing the config
// register with OS=1 while idle starts one conversion of the selected input; it ends
// 1/DR later at the chip's own oscillator (the data rate varies by +-10 %); the
// conversion register holds the previous result until then, and the config register
// reads OS=0 while converting, 1 when idle. OS=1 written during a conversion starts
// none. The input is sampled when the conversion ends.
export const DATA_RATES_SPS = [8, 16, 32, 64, 128, 250, 475, 860];
const BITS = { start: 1, address: 9, byte: 9, stop: 1 };

export class ADS1115 {
  /** `now()`: emulated ns; `rateError`: this chip's data rate off nominal (-0.1: 10 % slow). */
  constructor(now, rateError = 0) {
    this.now = now;
    this.rateError = rateError;
    this.counts = [0, 0, 0, 0];     // what each single-ended input reads now
    this.config = 0x8583;          // the power-on default: idle, AIN0-AIN1, 128 SPS
    this.conversion = 0;
    this.doneAt = -1;              // ns when the running conversion ends (-1: idle)
    this.mux = 0;
    this.ptr = 0;
    this.w = [];
    this.n = 0;                    // bytes of this transfer (for a read's hi/lo)
    this.out = 0;                  // the register being read out
    this.conversions = 0;
  }

  conversionNs(config) {
    const sps = DATA_RATES_SPS[(config >> 5) & 7];
    return Math.round(1e9 / (sps * (1 + this.rateError)));
  }

  settle() {
    if (this.doneAt >= 0 && this.now() >= this.doneAt) {
      this.conversion = this.counts[this.mux & 3] & 0xffff;
      this.doneAt = -1;
      this.conversions += 1;
    }
  }

  /** The board's clock restarts (a reset): the running conversion ends now. */
  finish() {
    if (this.doneAt >= 0) this.doneAt = 0;
    this.settle();
  }

  writeConfig(value) {
    this.settle();
    const start = (value & 0x8000) && this.doneAt < 0;
    this.config = value & 0x7fff;
    if (start) {
      this.mux = ((value >> 12) & 7) - 4;      // single-ended AINx (MUX 1xx)
      this.doneAt = this.now() + this.conversionNs(value);
    }
  }

  register(ptr) {
    this.settle();
    if (ptr === 0) return this.conversion;
    if (ptr === 1) return this.config | (this.doneAt < 0 ? 0x8000 : 0);
    return 0;
  }

  begin() { this.n = 0; this.w = []; }

  writeByte(v) {
    if (this.n === 0) this.ptr = v & 3; else this.w.push(v);
    this.n += 1;
    if (this.ptr === 1 && this.w.length === 2) {
      this.writeConfig((this.w[0] << 8) | this.w[1]);
      this.w = [];
    }
  }

  readByte() {
    // a register is latched whole at its first byte, as the chip shifts it out
    if (this.n++ % 2 === 0) { this.out = this.register(this.ptr); return (this.out >> 8) & 0xff; }
    return this.out & 0xff;
  }
}

/** Answer on `i2c` (an rp2040js RPI2C) with `chips` ({addr: ADS1115}), each phase after
 * its bus time on `clock` (rp2040js SimulationClock); `alive()` false: nobody ACKs.
 * `clkHz()`: the clock the I2C block counts (clk_sys). Returns the bus's statistics
 * (`stats`, added to: emulated ns the bus was busy, address phases). */
export function attachBus(i2c, clock, chips, alive, clkHz, stats = { busNs: 0, starts: 0 }) {
  let cur = null;
  const bitNs = () => ((i2c.sclHighPeriod + i2c.sclLowPeriod) * 1e9) / clkHz();
  const later = (bits, fn) => {
    const ns = Math.round(bits * bitNs());
    stats.busNs += ns;
    clock.createAlarm(fn).schedule(ns);
  };
  i2c.onStart = () => later(BITS.start, () => i2c.completeStart());
  i2c.onConnect = (addr) => {
    cur = alive() ? chips[addr] : undefined;
    if (cur) cur.begin();
    stats.starts += 1;
    later(BITS.address, () => i2c.completeConnect(!!cur));
  };
  i2c.onWriteByte = (v) => {
    const chip = cur;        // the chip takes the byte at its ACK
    later(BITS.byte, () => { chip.writeByte(v); i2c.completeWrite(true); });
  };
  i2c.onReadByte = () => {
    const v = cur.readByte();
    later(BITS.byte, () => i2c.completeRead(v));
  };
  i2c.onStop = () => {
    if (cur) cur.w = [];
    later(BITS.stop, () => i2c.completeStop());
  };
  return stats;
}
