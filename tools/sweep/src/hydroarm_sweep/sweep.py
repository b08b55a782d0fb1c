"""The sweep: samples x methods as tasks on Dask distributed (or serially in this process),
results written incrementally as Parquet parts, resumed from what exists.

Layout of the output folder:
  sweep.json          the sweep's identity (seed, stop time): a resume must match it
  parts/part-*.parquet one file per finished task (written atomically by the client)
  runs.parquet        the whole table (one row per run), rewritten at the end of every sweep

A task is a few samples x the methods still missing for them: runs a `hydroarm batch` engine
on the worker. The FMUs travel with the worker plugin (the workers need only the `hydroarm`
binary and this package); each worker unpacks them once and keeps its engine for all tasks.
"""
from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
import uuid
from pathlib import Path
from typing import Callable, Iterable

import pandas as pd

from . import space
from .engine import Engine, find_hydroarm

PLUGIN_NAME = "hydroarm-sweep"
FMU_NAMES = ("hydroarm_plant.fmu", "hydroarm_controller.fmu")
log = logging.getLogger("hydroarm_sweep")


# ------------------------------------------------------------------------------ worker side
try:
    from distributed import WorkerPlugin, get_worker
except ImportError:  # serial use without distributed installed
    WorkerPlugin = object  # type: ignore[assignment,misc]


class SweepPlugin(WorkerPlugin):  # type: ignore[misc,valid-type]
    """Unpacks the FMUs on each worker (also on a worker the nanny restarts) and keeps its engine."""
    name = PLUGIN_NAME

    def __init__(self, fmus: dict[str, bytes], hydroarm: str, timeout_s: float):
        self.fmus, self.hydroarm, self.timeout_s = fmus, hydroarm, timeout_s
        self.engine: Engine | None = None
        self.dir: str | None = None

    def setup(self, worker=None):
        # In the worker's local directory, which Dask purges even after the worker was killed.
        self.dir = tempfile.mkdtemp(prefix="hydroarm_sweep_", dir=getattr(worker, "local_directory", None))
        for name, data in self.fmus.items():
            Path(self.dir, name).write_bytes(data)
        self.engine = Engine(Path(find_hydroarm(self.hydroarm)), Path(self.dir), self.timeout_s)

    def teardown(self, worker=None):
        if self.engine:
            self.engine.close()
        if self.dir:
            shutil.rmtree(self.dir, ignore_errors=True)


def run_task(specs: list[dict]) -> list[dict]:
    """A Dask task: the runs `specs` on this worker's engine."""
    engine = get_worker().plugins[PLUGIN_NAME].engine
    return engine.run(specs)


# ------------------------------------------------------------------------------ results
def read_parts(out: Path) -> pd.DataFrame:
    """Every run recorded under `out`/parts, once (a resume only schedules missing runs; a
    duplicate could only come from parts copied in by hand), sorted by sample and method."""
    files = sorted((out / "parts").glob("part-*.parquet"))
    if not files:
        return pd.DataFrame()
    df = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    return df.drop_duplicates(["sample", "method"], keep="last").sort_values(["sample", "method"],
                                                                             ignore_index=True)


def write_part(out: Path, rows: list[dict]) -> Path:
    """One part file, atomically (a sweep killed while writing leaves no half file)."""
    parts = out / "parts"
    parts.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame(rows)
    name = f"part-{int(df['sample'].min()):07d}-{uuid.uuid4().hex[:8]}.parquet"
    tmp = parts / f".{name}.tmp"
    df.to_parquet(tmp, index=False)
    os.replace(tmp, parts / name)
    return parts / name


def _identity(out: Path, seed: int, stop_time: float | None) -> None:
    """Record (or check on resume) what makes the samples: the seed and the stop time."""
    ident = {"seed": seed, "stop_time": stop_time, "space": space.parameter_names(), "steps": list(space.STEPS)}
    f = out / "sweep.json"
    if f.exists():
        old = json.loads(f.read_text())
        if old != ident:
            raise SystemExit(f"{out} holds another sweep ({old}); use another --out or the same seed/stop time")
    else:
        out.mkdir(parents=True, exist_ok=True)
        f.write_text(json.dumps(ident, indent=1) + "\n")


def _rows(task: list[tuple[dict, str]], results: list[dict]) -> list[dict]:
    rows = []
    for (sample, method), res in zip(task, results):
        row = dict(sample)
        row["method"] = method
        row.update({k: v for k, v in res.items() if k != "id"})
        rows.append(row)
    return rows


def _failed(task: list[tuple[dict, str]], error: str) -> list[dict]:
    return [{"status": "failed", "error": error, "attempts": 2, "wall_s": float("nan")} for _ in task]


# ------------------------------------------------------------------------------ driver
def plan(n_samples: int, seed: int, methods: Iterable[str], done: set, per_task: int) -> list[list[tuple[dict, str]]]:
    """Tasks of (sample, method) pairs not in `done`, `per_task` samples each."""
    todo = [(s, m) for s in space.samples(n_samples, seed) for m in methods if (s["sample"], m) not in done]
    tasks: list[list[tuple[dict, str]]] = []
    for s, m in todo:
        if tasks and tasks[-1][0][0]["sample"] // per_task == s["sample"] // per_task:
            tasks[-1].append((s, m))
        else:
            tasks.append([(s, m)])
    return tasks


def run_sweep(out: Path, n_samples: int, methods: Iterable[str] = space.METHODS, seed: int = 0,
              dist: Path = Path("dist"), hydroarm: str | None = None, client=None, per_task: int = 2,
              stop_time: float | None = None, timeout_s: float = 120.0, progress: bool = True,
              on_part: Callable[[int], None] | None = None) -> pd.DataFrame:
    """Run (or resume) the sweep; returns the whole table, also written to `out`/runs.parquet.

    `client`: a dask.distributed Client, or None to run serially in this process (the
    reference the distributed run must equal bit for bit). `on_part(k)` is called after the
    k-th part file of this call is written (tests interrupt or kill workers there)."""
    from tqdm import tqdm

    out, dist = Path(out), Path(dist)
    methods = list(methods)
    for m in methods:
        if m not in space.METHODS:
            raise SystemExit(f"unknown method {m!r}: expected {', '.join(space.METHODS)}")
    _identity(out, seed, stop_time)
    nominal = space.Nominal.from_dist(dist)
    done_df = read_parts(out)
    done = set(zip(done_df["sample"], done_df["method"])) if len(done_df) else set()
    tasks = plan(n_samples, seed, methods, done, per_task)
    specs = [[space.run_spec(s, m, nominal, stop_time) for s, m in t] for t in tasks]
    exe = str(find_hydroarm(hydroarm))
    bar = tqdm(total=sum(map(len, tasks)), desc="co-simulations", unit="run", disable=not progress,
               initial=0, dynamic_ncols=True)
    written = 0

    def finished(task, results):
        nonlocal written
        write_part(out, _rows(task, results))
        written += 1
        bar.update(len(task))
        if on_part:
            on_part(written)

    try:
        if client is None:
            engine = Engine(Path(exe), dist, timeout_s)
            try:
                for t, sp in zip(tasks, specs):
                    finished(t, engine.run(sp))
            finally:
                engine.close()
        else:
            _run_distributed(client, tasks, specs, dist, exe, timeout_s, finished)
    finally:
        bar.close()
    df = read_parts(out)
    df.to_parquet(out / "runs.parquet", index=False)
    return df


def _run_distributed(client, tasks, specs, dist: Path, exe: str, timeout_s: float, finished) -> None:
    from distributed import as_completed

    fmus = {n: (dist / n).read_bytes() for n in FMU_NAMES}
    client.register_plugin(SweepPlugin(fmus, exe, timeout_s), name=PLUGIN_NAME)
    keys = [f"hydroarm-sweep-{uuid.uuid4().hex[:12]}" for _ in tasks]
    futures = client.map(run_task, specs, key=keys, pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    retried: set[int] = set()
    ac = as_completed(futures)
    for fut in ac:
        i = index[fut.key]
        try:
            results = fut.result()
        except Exception as e:  # a task Dask gave up on (e.g. its workers kept dying): once more
            if i not in retried:
                retried.add(i)
                log.warning("task %d failed (%s): retrying once", i, e)
                again = client.submit(run_task, specs[i], key=f"{keys[i]}-retry", pure=False)
                index[again.key] = i
                ac.add(again)
                continue
            results = _failed(tasks[i], f"task failed twice: {e!r}")
        finished(tasks[i], results)
