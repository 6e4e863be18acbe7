"""The per-decision CSV log of a tracking run: a header, then one flushed row per
tracker decision, so a run stopped with Ctrl-C still leaves a complete file. Constant
columns (what produced the run: the sorx version, the calibration) end every row, so
the file stays plain CSV."""
import csv
import math


class RunLog:
    def __init__(self, path, fields, constants=None):
        self.path = path
        self.constants = dict(constants or {})
        self._f = open(path, "w", newline="")
        self._w = csv.DictWriter(self._f, fieldnames=list(fields) + list(self.constants))
        self._w.writeheader()
        self._f.flush()
        self.rows = 0

    def __call__(self, row):
        out = dict(self.constants)
        for k, v in row.items():
            if isinstance(v, float):
                out[k] = "" if math.isnan(v) else "%.6g" % v
            else:
                out[k] = v
        self._w.writerow(out)
        self._f.flush()
        self.rows += 1

    def close(self):
        if not self._f.closed:
            self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
