"""`hydroarm-sweep`: the command line."""
from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from . import space
from .report import write_report
from .sweep import run_sweep


def local_cluster(workers: int):
    """A LocalCluster of `workers` processes with one thread each (each runs one engine), without
    the workers' statistical profiler (it samples every thread every 10 ms: measured 10 % of a core
    for an idle 2-worker cluster with it, 7 % without)."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                            silence_logs=logging.ERROR)


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="hydroarm-sweep", description=(
        "Monte-Carlo sweep of the four control methods over sampled uncertainties (mass scale, payload, "
        "friction scale, tau_ext amplitude/frequency per joint, sensor noise, communication step), each "
        "run a co-simulation of the packaged FMUs; on a Dask LocalCluster by default."))
    p.add_argument("--samples", type=int, required=True, help="number of samples (Sobol points)")
    p.add_argument("--methods", default=",".join(space.METHODS), help="comma-separated (default: all four)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help="LocalCluster worker processes, one thread each (default: the CPU count)")
    where.add_argument("--scheduler", default=None, help="address of an existing scheduler, e.g. tcp://host:8786")
    where.add_argument("--serial", action="store_true", help="no Dask: run in this process (the reference)")
    p.add_argument("--out", type=Path, default=Path("out/sweep"), help="output folder (default out/sweep)")
    p.add_argument("--seed", type=int, default=0, help="Sobol scrambling and noise seed (default 0)")
    p.add_argument("--dist", type=Path, default=Path("dist"), help="folder with the packaged FMUs")
    p.add_argument("--hydroarm", default=None, help="the hydroarm binary (default: $HYDROARM_BIN, "
                   "target/release/hydroarm, PATH); on a cluster, its path on the workers")
    p.add_argument("--stop-time", type=float, default=None, help="stop time (s); default the trajectory's end")
    p.add_argument("--per-task", type=int, default=2, help="samples per Dask task (default 2)")
    p.add_argument("--timeout", type=float, default=120.0, help="timeout of one run (s)")
    p.add_argument("--no-progress", action="store_true")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    a = parse(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    methods = [m.strip() for m in a.methods.split(",") if m.strip()]
    client = cluster = None
    if a.scheduler:
        from distributed import Client
        client = Client(a.scheduler)
    elif not a.serial:
        from distributed import Client
        cluster = local_cluster(a.workers or os.cpu_count() or 1)
        client = Client(cluster)
    try:
        df = run_sweep(a.out, a.samples, methods, seed=a.seed, dist=a.dist, hydroarm=a.hydroarm, client=client,
                       per_task=a.per_task, stop_time=a.stop_time, timeout_s=a.timeout,
                       progress=not a.no_progress)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    report = write_report(df, a.out)
    n_bad = int((df["status"] != "ok").sum())
    print(f"{len(df)} runs in {a.out / 'runs.parquet'} ({n_bad} not ok); report: {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
