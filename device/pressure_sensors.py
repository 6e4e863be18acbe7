"""Eight pressure sensors as the HALs see them: raw counts from ADS1115s (round robin)
or from analog pins, converted to gauge pascals, zeroed at boot while vented. The same
for MicroPython and CircuitPython; only the ADC objects differ."""
from array import array

from board_config import CountsToPa
from sorx.safety import INVALID_PA


class PressureSensors:
    def __init__(self, sensors_cfg, transfer_cfg, rails_v, bus=None, analog_reads=None,
                 convert=None):
        s = sensors_cfg
        self.chips = []
        self._where = [None] * 8              # channel index -> (chip, input)
        self._analog = analog_reads           # one counts() callable per channel
        if s["kind"] == "ads1115":
            from ads1115 import ADS1115
            # every chip's inputs in flat buffers (chip j's input k at 4 j + k), each
            # chip handed views of its four: the tick's conversion reads them by a
            # channel's position, and a board's machine-code conversion (convert) reads
            # them as the plain one does
            n = 4 * len(s["chips"])
            self._cnt = array("i", [0] * n)
            self._okb = bytearray(n)
            self._ageb = bytearray(n)
            self._pos = bytearray(8)          # channel index -> its input's position
            cv, ov, av = (memoryview(self._cnt), memoryview(self._okb),
                          memoryview(self._ageb))
            for j, c in enumerate(s["chips"]):
                chip = ADS1115(bus, c["addr"], s["full_scale_v"],
                               (cv[4 * j:4 * j + 4], ov[4 * j:4 * j + 4], av[4 * j:4 * j + 4]))
                self.chips.append(chip)
                for k, ch in enumerate(c["channels"]):
                    self._where[ch - 1] = (chip, k)
                    self._pos[ch - 1] = 4 * j + k
            if None in self._where:
                raise ValueError("the ADS1115 chips must cover channels 1..8")
            counts = 32767
        elif s["kind"] == "adc":
            if not analog_reads or len(analog_reads) != 8:
                raise ValueError("need 8 analog pins")
            counts = 65535
        else:
            raise ValueError("unknown sensor kind %r (ads1115 or adc)" % s["kind"])
        self.conv = CountsToPa(s["full_scale_v"], counts, transfer_cfg["kpa_per_volt"],
                               rails_v, INVALID_PA, transfer_cfg.get("zero_v"),
                               transfer_cfg.get("zero_tol_kpa", 2.5))
        self.zero_faults = []     # channels whose boot zero was out of tolerance
        # per channel, how many ticks ago its reading was sampled (the core reads it):
        # an ADS1115 input is converted from one poll to the next, so 1 tick when
        # read, then as many more as polls since; an analog pin is read at its tick
        self.age_ticks = bytearray(8)
        # each ADS1115 input's pascals as last converted (from its fresh reading; an
        # input's counts change only when it is read): a tick converts the two inputs
        # just read, and hands the others' over as they were. _convert_all: every input
        # at the next read (after a zero, which polls without converting)
        self._pa = array("i", [0] * 8)
        self._convert_all = 1
        # a board's machine-code conversion of the tick's readings and ageing of the
        # chips' inputs (convert: fast_sensors' (convert, age), viper), the same as
        # convert_ref and ADS1115.age (tests/test_pico.py holds them equal on random
        # inputs), with the conversion's constants in one buffer
        self._convert = None
        if convert is not None and s["kind"] == "ads1115":
            from ads1115 import STALE_POLLS
            self._convert, self._age = convert
            self._stale = STALE_POLLS
        c = self.conv
        self._consts = array("i", [c.lo, c.hi, c.num, c.shift, c.invalid])

    def _counts(self, i):
        if self._analog is not None:
            return self._analog[i]()
        chip, k = self._where[i]
        return chip.value[k] if chip.ok[k] else -1

    def _poll(self):
        for c in self.chips:
            c.poll()

    def zero(self, samples, sleep_ms):
        """Atmospheric offset of each sensor, measured at boot while vented, from its
        valid samples only. A sensor that gave none stays invalid until the next boot
        (a zero it never measured would make its readings wrong, not missing). A zero
        farther from the board file's nominal output at atmosphere than the datasheet's
        tolerance is not taken (a chamber still pressurized, or a broken sensor): the
        channel keeps the nominal zero and is listed in ``zero_faults``
        (zero_out_of_range until the next boot)."""
        acc = [0] * 8
        n = [0] * 8
        for _ in range(samples + 4):          # + one round, so every input has been read
            self._poll()
            sleep_ms(5)
            for i in range(8):
                c = self._counts(i)
                if c >= 0 and c > self.conv.lo and c < self.conv.hi:
                    acc[i] += c
                    n[i] += 1
        conv = self.conv
        self._convert_all = 1
        del self.zero_faults[:]
        for i in range(8):
            if n[i]:
                z = acc[i] // n[i]
                if abs(z - conv.nominal) > conv.tol_counts:
                    conv.zero[i] = conv.nominal
                    self.zero_faults.append(i)
                else:
                    conv.zero[i] = z
                conv.zeroed[i] = 1
            else:
                conv.zeroed[i] = 0

    def over_rail(self, i):
        """1 if channel i's last reading was at or past its high rail (the chamber may be
        past its limit: the boot vent keeps venting it), else 0 (the low rail, a bus
        error, a reading in range). Not for the tick: the boot vent's."""
        c = self._counts(i)
        return 1 if c >= self.conv.hi else 0

    def read_pressures_pa(self, out):
        if self._analog is not None:
            conv = self.conv
            for i in range(len(out)):
                out[i] = conv.pa(i, self._counts(i))
            return
        again = self._convert_all
        self._convert_all = 0
        if self._convert is not None:
            # every chip's inputs aged at once (ADS1115.age, each chip's own, in one
            # machine-code call), then each chip's conversion collected
            self._age(self._okb, self._ageb, len(self._ageb), self._stale)
            for c in self.chips:
                c.collect()
            conv = self.conv
            self._convert(out, self._cnt, self._okb, self._ageb, self._pos, self.age_ticks,
                          self._pa, conv.zero, conv.zeroed, self._consts, again)
            return
        for c in self.chips:
            c.poll()
        self.convert_ref(out, again)

    def convert_ref(self, out, again):
        """The tick's readings from the chips' last polls into out (fast_sensors.convert
        is its machine code): one pass over the channels, CountsToPa.pa inlined, each
        input's age a tick more; an input not read this poll hands over its pascals as
        last converted (its counts change only when it is read), unless `again`."""
        conv = self.conv
        lo = conv.lo
        hi = conv.hi
        zero = conv.zero
        zeroed = conv.zeroed
        num = conv.num
        shift = conv.shift
        bad = conv.invalid
        cnt = self._cnt
        oks = self._okb
        chip_ages = self._ageb
        pos = self._pos
        ages = self.age_ticks
        pa = self._pa
        for i in range(8):
            k = pos[i]
            a = chip_ages[k]
            ages[i] = a + 1
            if not oks[k]:
                out[i] = bad
            elif a and not again:
                out[i] = pa[i]                # not read this poll: as converted
            else:
                c = cnt[k]
                c = ((c - zero[i]) * num) >> shift if lo < c < hi and zeroed[i] else bad
                pa[i] = c
                out[i] = c
