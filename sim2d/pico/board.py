"""The emulated Pico as a board: the stock MicroPython build booting the littlefs
image of exactly what `sorx deploy --stage` puts on a board, its GPIO driving the
twin's valves and pumps, two ADS1115s on its I2C bus answering with the twin's
chamber pressures through the board file's sensor transfer, its USB CDC the board's
serial port. Node runs rp2040js (sim2d/pico/emulator.mjs); Python steps it in
lockstep, `step_us` of emulated time at a time.
"""
import collections
import hashlib
import json
import os
import shutil
import subprocess
import tempfile

from . import image

HERE = os.path.dirname(os.path.abspath(__file__))
FIRMWARE = os.path.join(HERE, "firmware", "firmware-RPI_PICO.uf2")
BOOTROM = os.path.join(HERE, "firmware", "bootrom-B1.bin")


# an ADS1115's data rate is within +-10 % of nominal (datasheet SBAS444, 7.5); the
# emulated chips run at the slow end
ADC_RATE_ERROR = -0.10


USB_LOG = 8192


class EmulatorError(RuntimeError):
    pass


def node_dir():
    """A folder with rp2040js installed (npm ci of sim2d/pico's pinned package, once
    per version, under the user's cache). Raises EmulatorError without Node/npm."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        raise EmulatorError("the emulated Pico needs Node.js and npm on PATH")
    with open(os.path.join(HERE, "package-lock.json"), "rb") as f:
        tag = hashlib.sha256(f.read()).hexdigest()[:12]
    root = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                        "sorx", "pico-emu-" + tag)
    os.makedirs(root, exist_ok=True)
    try:
        import fcntl
    except ImportError:           # Windows: no lock
        fcntl = None
    with open(os.path.join(root, ".lock"), "w") as lock:
        # one installer at a time: several processes (test workers, `sorx sim serve`)
        # boot Picos at once, and two npm ci in one folder break each other
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        if not os.path.isdir(os.path.join(root, "node_modules", "rp2040js")):
            for name in ("package.json", "package-lock.json"):
                shutil.copy(os.path.join(HERE, name), os.path.join(root, name))
            r = subprocess.run(["npm", "ci", "--no-audit", "--no-fund", "--loglevel=error"],
                               cwd=root, capture_output=True, text=True)
            if r.returncode:
                raise EmulatorError("npm ci of rp2040js failed: %s" % r.stderr.strip()[-400:])
    return root


SCRIPTS = ("emulator.mjs", "ads1115.mjs")


def emulator_script(root):
    """This tree's emulator.mjs (and the ADS1115 model it imports) beside the cache's
    node_modules, in a folder named by their content: trees sharing the cache never
    run each other's emulator."""
    texts = []
    for name in SCRIPTS:
        with open(os.path.join(HERE, name), "rb") as f:
            texts.append(f.read())
    folder = os.path.join(root, "emulator-%s" % hashlib.sha256(b"\0".join(texts)).hexdigest()[:12])
    if not os.path.exists(os.path.join(folder, SCRIPTS[0])):
        os.makedirs(folder, exist_ok=True)
        for name, text in reversed(list(zip(SCRIPTS, texts))):   # emulator.mjs last
            tmp = os.path.join(folder, name + ".%d.tmp" % os.getpid())
            with open(tmp, "wb") as f:
                f.write(text)
            os.replace(tmp, os.path.join(folder, name))
    return os.path.join(folder, SCRIPTS[0])


def sensor_counts(cfg, pressures_kpa):
    """{addr: [4 counts]} that the board file's ADS1115s read for these pressures."""
    s = cfg["sensors"]
    t = cfg["transfer"]
    zero_v = t.get("zero_v", s["full_scale_v"] / 2)
    out = {}
    for chip in s["chips"]:
        counts = []
        for ch in chip["channels"]:
            v = zero_v + pressures_kpa[ch - 1] / t["kpa_per_volt"]
            counts.append(max(0, min(32767, int(round(v / s["full_scale_v"] * 32767)))))
        out[str(chip["addr"])] = counts + [0] * (4 - len(counts))
    return out


def _fs_bytes(tree, fs_image):
    """What the flash's file-system region starts as: the littlefs image of the folder
    `tree`, else the bytes or file `fs_image`, else nothing (a blank flash, which
    MicroPython formats on its first boot)."""
    if tree is not None:
        return image.build(tree)
    if isinstance(fs_image, (bytes, bytearray)):
        return bytes(fs_image)
    if fs_image is not None and os.path.isfile(fs_image):
        with open(fs_image, "rb") as f:
            data = f.read()
        if len(data) > image.FS_BYTES:
            raise EmulatorError("%s holds %d bytes; the file system has %d"
                                % (fs_image, len(data), image.FS_BYTES))
        return data
    return b""


class PicoBoard:
    """One emulated Pico booted from a staged board tree (a folder), a file-system
    image, or a blank flash. Its flash writes (erase and program through the
    bootrom) and outlives resets."""

    def __init__(self, tree, cfg, fs_image=None, adc_rate_error=ADC_RATE_ERROR):
        """`adc_rate_error`: the ADS1115s' data rate off nominal (the datasheet's
        +-10 %; the default, -10 %, is the slowest chip: 1.29 ms at 860 SPS)."""
        if cfg["sensors"].get("kind") != "ads1115":
            raise EmulatorError("the emulated Pico models ADS1115 sensors only")
        self.cfg = cfg
        self.pins = list(cfg["valves"]) + list(cfg["pumps"])
        self.work = tempfile.mkdtemp(prefix="sorx-pico-")
        fs_img = os.path.join(self.work, "fs.img")
        with open(fs_img, "wb") as f:
            f.write(_fs_bytes(tree, fs_image))
        conf = os.path.join(self.work, "config.json")
        with open(conf, "w") as f:
            json.dump({"pins": self.pins, "fs_offset": image.FS_OFFSET,
                       "i2c": {"bus": cfg["sensors"].get("i2c", {}).get("id", 0),
                               "chips": [c["addr"] for c in cfg["sensors"]["chips"]],
                               "rate_error": float(adc_rate_error)}}, f)
        root = node_dir()
        self.proc = subprocess.Popen(
            ["node", emulator_script(root), BOOTROM, FIRMWARE, fs_img, conf],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True, bufsize=1)
        self.t_us = 0            # emulated time, across resets
        self.cycles = 0
        self.resets = 0
        self.connected = False
        self.tx_queued = 0
        self.levels = [0] * len(self.pins)
        self.i2c = {"bus_us": 0, "starts": 0, "conversions": 0}   # the bus's totals
        self._tx = bytearray()
        self._cycles_base = 0
        self.written = 0          # bytes written for the USB CDC since start
        # the host's bytes as they reach the board, and its pins as they move (the
        # latest USB_LOG of each): (bytes handed to the board since start, emulated
        # us, sensor-bus address phases), (emulated us, address phases, levels)
        self.usb_in_log = collections.deque(maxlen=USB_LOG)
        self.pin_log = collections.deque(maxlen=USB_LOG)

    def write(self, data):
        """Bytes for the board's USB CDC (fed to it paced)."""
        self._tx += data
        self.written += len(data)

    def step(self, us, pressures_kpa):
        """Run `us` of emulated time with the sensors reading `pressures_kpa` (8
        channels); returns what the board wrote on its USB CDC meanwhile."""
        cmd = {"op": "step", "us": int(us),
               "counts": sensor_counts(self.cfg, pressures_kpa)}
        if self._tx:
            cmd["tx"] = self._tx.hex()
            self._tx = bytearray()
        r = self._ask(cmd)
        for n, ns, starts in r.get("usb_in", ()):
            self.usb_in_log.append((n, self.t_us + ns / 1000.0, starts))
        for ns, starts, lv in r.get("pin_log", ()):
            self.pin_log.append((self.t_us + ns / 1000.0, starts, [c == "1" for c in lv]))
        if r["resets"] != self.resets:            # a reset: the core's counter restarts
            self._cycles_base = self.cycles
            self.resets = r["resets"]
        self.cycles = self._cycles_base + r["cycles"]
        self.t_us += int(us)
        self.connected = r["connected"]
        self.tx_queued = r["tx_queued"]
        self.levels = [c == "1" for c in r["pins"]]
        self.i2c = r["i2c"]
        return bytes.fromhex(r["rx"])

    # ---- the flash's file system, written back ---------------------------------
    def save_fs(self, path):
        """Write the board's file-system region of flash (a littlefs image, as
        MicroPython left it) to `path`, atomically."""
        r = self._ask({"op": "save", "path": os.path.abspath(path),
                       "offset": image.FS_OFFSET, "length": image.FS_BYTES})
        return r["flash_writes"]

    def read_fs(self):
        """The board's file-system region of flash, as bytes."""
        path = os.path.join(self.work, "saved.img")
        self.save_fs(path)
        with open(path, "rb") as f:
            return f.read()
    # ---- end of the flash's file system -----------------------------------------

    def actuators(self):
        """(valves[16], pumps[6]) as 0/1, from the pin levels (active high or low)."""
        on = bool(self.cfg.get("active_high", True))
        lv = [1 if (l == on) else 0 for l in self.levels]
        return lv[:16], lv[16:22]

    def i2c_alive(self, alive):
        """Make the ADS1115s stop answering (NACK every transfer), or answer again."""
        self._send({"op": "i2c", "alive": bool(alive)})

    def gpio_in(self, pin, value):
        """Drive an input pin high or low (a test's trigger for an injected fault)."""
        self._send({"op": "gpio", "pin": int(pin), "value": bool(value)})

    def host_reads(self, reads):
        """The USB host stops reading the CDC (the port stays open), or reads again."""
        self._send({"op": "host_reads", "value": bool(reads)})

    def input_pending(self):
        """Bytes written for the USB CDC that the board has not taken yet."""
        return len(self._tx) + self.tx_queued

    def handed_at(self, n):
        """(emulated us, sensor-bus address phases) when the n-th byte written since
        start reached the board (its USB OUT transfer), or None (not yet, or older
        than the log)."""
        for total, t_us, starts in self.usb_in_log:
            if total >= n:
                return t_us, starts
        return None

    def _send(self, cmd):
        if self.proc.poll() is not None:
            raise EmulatorError("the emulator exited: %s" % self.proc.stderr.read()[-400:])
        self.proc.stdin.write(json.dumps(cmd) + "\n")
        self.proc.stdin.flush()

    def _ask(self, cmd):
        self._send(cmd)
        line = self.proc.stdout.readline()
        if not line:
            raise EmulatorError("the emulator exited: %s" % self.proc.stderr.read()[-400:])
        r = json.loads(line)
        if "error" in r:
            raise EmulatorError(r["error"])
        return r

    def close(self):
        if self.proc.poll() is None:
            try:
                self._send({"op": "quit"})
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired, EmulatorError):
                self.proc.kill()
        shutil.rmtree(self.work, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
