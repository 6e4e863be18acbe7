"""What produced a report: the sorx version and the calibration that ran (the file
named, or the shipped default, and a hash of the merged data), so that every JSON
report and log says which robot model its figures belong to."""
import hashlib
import json

from sorx import __version__


def calibration_hash(cal):
    return hashlib.sha256(json.dumps(cal.data, sort_keys=True).encode()).hexdigest()[:16]


def provenance(cal, calibration_path=None):
    return {"sorx_version": __version__,
            "calibration": {"path": calibration_path or "(shipped default: Table II)",
                            "sha256_16": calibration_hash(cal)}}


def log_columns(cal, calibration_path=None):
    """The same, as constant columns of a CSV log."""
    p = provenance(cal, calibration_path)
    return {"sorx_version": p["sorx_version"], "calibration": p["calibration"]["path"],
            "calibration_sha256_16": p["calibration"]["sha256_16"]}
