"""`sorx sweep`: many twin runs from one spec, on a laptop or a Ray cluster."""
import os
import sys
import time

import click

from ..progress import progressbar


@click.command("sweep")
@click.argument("spec", type=click.Path(dir_okay=False))
@click.option("--engine", type=click.Choice(["local", "ray"]), default="local",
              show_default=True, help="local: a process pool here; ray: a Ray cluster "
                                      "(pip install 'sorx[cluster]').")
@click.option("--address", default=None,
              help="With --engine ray: Ray's address (auto, ray://HOST:10001); none: a "
                   "local Ray started for the sweep.")
@click.option("--jobs", type=click.IntRange(1, 512), default=os.cpu_count() or 1,
              show_default=True, help="Processes (local) or CPUs of the local Ray.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), required=True,
              help="results.csv, summary.txt and the plots go here; a rerun resumes.")
@click.pass_obj
def sweep_cmd(obj, spec, engine, address, jobs, out_dir):
    """Run `sorx sim run` over every combination in SPEC (TOML).

    \b
    Example spec:
      scenario = ["line", "arc"]
      tracker = ["corridor", "horizon"]
      seed = [0, 1, 2]
      [twin]
      mocap_latency_s = [0.01, 0.1, 0.3]
    Then: sorx sweep spec.toml --out results/ --jobs 8
    """
    import csv
    from .. import sweep as S
    from ..options import check_out_dir
    if address and engine != "ray":
        raise click.UsageError("--address is for --engine ray")
    try:
        names, runs = S.load_spec(spec)
    except S.SpecError as e:
        raise click.ClickException(str(e))
    check_out_dir(out_dir, "--out")
    results = os.path.join(out_dir, "results.csv")
    try:
        done = S.done_ids(results, names)
    except S.SpecError as e:
        raise click.ClickException(str(e))
    todo = [r for r in runs if S.run_id(r) not in done]
    if done:
        click.echo("resuming: %d of %d runs already done" % (len(runs) - len(todo), len(runs)),
                   err=True)
    fresh = not os.path.exists(results)
    if not fresh:             # drop failed rows: they run again
        keep = [r for r in S.read_rows(results) if not r["error"]]
        with open(results, "w", newline="") as f:
            w = csv.DictWriter(f, S.columns(names))
            w.writeheader()
            w.writerows(keep)
    f = open(results, "a", newline="")
    w = csv.DictWriter(f, S.columns(names))
    if fresh:
        w.writeheader()
        f.flush()
    state = {"done": 0, "failed": 0, "t0": time.monotonic()}

    def show(_):
        n, t = state["done"], time.monotonic() - state["t0"]
        eta = t / n * (len(todo) - n) if n else 0
        return "%d done, %d failed, ETA %.0f s" % (n, state["failed"], eta)
    interrupted = False
    try:
        gen = S.engine_ray(todo, jobs, address) if engine == "ray" else \
            S.engine_local(todo, jobs)
        with progressbar(length=len(todo), label="%d runs (%s)" % (len(todo), engine),
                         item_show_func=show, file=sys.stderr) as bar:
            for row in gen:
                w.writerow({k: row.get(k, "") for k in S.columns(names)})
                f.flush()
                state["done"] += 1
                state["failed"] += bool(row["error"])
                bar.update(1, row)
    except S.SpecError as e:
        raise click.ClickException(str(e))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        f.close()
    rows = S.read_rows(results)
    summary = S.summarize(rows, names)
    with open(os.path.join(out_dir, "summary.txt"), "w") as fh:
        fh.write(summary + "\n")
    plots = S.plot(rows, names, out_dir) if rows else []
    if interrupted:
        click.echo("interrupted: %d of %d runs in %s; run the same command to resume"
                   % (len(rows), len(runs), results), err=True)
        raise SystemExit(130)
    click.echo(summary)
    click.echo("results: %s%s" % (results, "; plots: " + ", ".join(plots) if plots else ""))
