"""A healthy robot's step response (ch7, sorx.sim2d.experiments) at a noisier sensor:
per seed, whether a step was refused and which of the safety's checks latched the
fault (the caller of Safety.sensor_fault / begin_relief), and for the shut chamber's
slow-rise check (sorx.safety's ema_pa) the highest rise of its running mean above its
lowest, the readings' noise it measured then (nz_pa) and the rise it allowed (kPa).

    python tools/noise_hold.py [--noise 0.6] [--seeds 0-4] [--profile fit]
"""
import argparse
import os
import sys
import traceback

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
import tree_import  # noqa: E402

tree_import.install()

from sorx import safety  # noqa: E402
from sorx.sim2d import experiments, params  # noqa: E402


def _seeds(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--noise", type=float, default=0.6, help="sensor_noise_kpa, 1 sigma")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--profile", default="fit", help="a twin profile (sim2d/params.py)")
    a = ap.parse_args(argv)
    seen = {"why": [], "worst": (0, 0, 0)}
    S = safety.Safety
    shut, fault, relief = S._shut, S.sensor_fault, S.begin_relief
    allowed = getattr(S, "_ema_step", lambda self, i: self.step_pa)

    def where(self, i, what):
        if not self.relief[i] and self.fault[i] != safety.FAULT_SENSOR:
            f = traceback.extract_stack(limit=3)[0]
            seen["why"].append("ch%d %s in %s (line %d), reading %.2f kPa" % (
                i + 1, what, f.name, f.lineno, self.last_pa[i] / 1000.0))

    def on_shut(self, i, v, dt, sag_on):
        r = shut(self, i, v, dt, sag_on)
        if (self.shut_us[i] >= self.lead_us and self.ema_n[i] >= safety._EMA_SETTLE
                and v + v > self.ctrl.limit_pa[i]):
            rise = self.ema_pa[i] - self.ema_lo[i]
            if rise > seen["worst"][0]:
                seen["worst"] = (rise, getattr(self, "nz_pa", [0] * 8)[i], allowed(self, i))
        return r

    def on_fault(self, i):
        where(self, i, "SENSOR")
        return fault(self, i)

    def on_relief(self, i):
        where(self, i, "relief")
        return relief(self, i)

    S._shut, S.sensor_fault, S.begin_relief = on_shut, on_fault, on_relief
    print("step response, ch7, sensor noise %g kPa, profile %s" % (a.noise, a.profile))
    for seed in _seeds(a.seeds):
        seen["why"], seen["worst"] = [], (0, 0, 0)
        q = params.make({"sensor_noise_kpa": a.noise}, a.profile)
        try:
            r, _ = experiments.step_response(seed=seed, params=q)
            got = "ran, error %+.3f +/- %.3f kPa" % (r["error_kpa"]["mean"], r["error_kpa"]["std"])
        except ValueError as e:
            got = "refused (%s)" % e
        rise, nz, ok = seen["worst"]
        noise = "%.2f" % (nz / 1000.0) if hasattr(S, "_ema_step") else "unmeasured"
        print("  seed %d: %s; slow-rise check: mean rose %.2f above its lowest, noise %s, "
              "allowed %.2f" % (seed, got, rise / 1000.0, noise, ok / 1000.0))
        for w in seen["why"][:2]:
            print("    latched: %s" % w)


if __name__ == "__main__":
    main()
