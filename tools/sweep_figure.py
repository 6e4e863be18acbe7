"""The sweep figure of docs/sweeps.md: each tracker's mean true distance to the path against
mocap latency and dropout, on the line, the arc and the 1 m square, from the
results of the four specs in examples/sweeps (run each with `sorx sweep SPEC --out
DIR/NAME`).

    python tools/sweep_figure.py DIR [--out docs/sweep_latency_dropout.png]
"""
import argparse
import csv
import os

from matplotlib.figure import Figure

COLOURS = {"corridor": "tab:red", "horizon": "tab:purple", "pursuit": "tab:green"}


def rows(d, name):
    with open(os.path.join(d, name, "results.csv"), newline="") as f:
        return list(csv.DictReader(f))


def series(rs, x_key, tracker, where):
    sel = [r for r in rs if r["tracker"] == tracker and where(r) and not r["error"]]
    xs = sorted({float(r[x_key]) for r in sel})
    out = []
    for x in xs:
        v = [float(r["distance_m.mean"]) for r in sel if float(r[x_key]) == x]
        ends = sum(1 for r in sel if float(r[x_key]) == x and r["reached_end"] == "True")
        out.append((x, sum(v) / len(v), ends, len(v)))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--out", default="docs/sweep_latency_dropout.png")
    a = ap.parse_args()
    lat = rows(a.dir, "latency") + rows(a.dir, "latency_square")
    drop = rows(a.dir, "dropout") + rows(a.dir, "dropout_square")
    paths = [("line", lambda r: r.get("scenario") == "line"),
             ("arc", lambda r: r.get("scenario") == "arc"),
             ("square", lambda r: (r.get("path") or "").endswith("square.csv"))]
    fig = Figure(figsize=(13, 7))
    axes = fig.subplots(2, 3)
    for col, (pname, where) in enumerate(paths):
        for row, (rs, key, label) in enumerate(((lat, "twin.mocap_latency_s", "latency (s)"),
                                                (drop, "twin.mocap_dropout",
                                                 "dropout (fraction of frames)"))):
            ax = axes[row][col]
            for trk, c in COLOURS.items():
                s = series(rs, key, trk, where)
                ax.plot([p[0] for p in s], [p[1] for p in s], "o-", color=c, ms=3, label=trk)
                print("%-6s %-8s %-7s " % (pname, trk, key[5:]) + "  ".join(
                    "%g: %.3f m (%d/%d)" % p for p in s))
            ax.set_title("%s" % pname, fontsize=10)
            ax.set_xlabel("mocap " + label)
            ax.set_ylabel("mean distance to the path (m)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle("Seeds 0-4 on the twin: mean true distance from the centre to the path",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("figure:", a.out)


if __name__ == "__main__":
    main()
