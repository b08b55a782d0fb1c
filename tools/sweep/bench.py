"""Throughput of the sweep's co-simulations (issue 19), on the paper scenario (afsmc, nominal,
13.87 s at h = 1 ms):

  engines     one run through each master: fmpy (tests/python/cosim.py, fresh instances),
              `hydroarm simulate --no-csv` (a process, unzip + load per run) and `hydroarm batch`
              (instances reused, fmi2Reset): wall time per run and co-simulations per minute
  overhead    per batch run, the time outside the stepping loop as the Python engine sees it
              (reset, parameter settings, initialisation, terminate, the JSON round trip), and
              a sweep sample's settings with a loop of one instant (stop_time 0)
  scaling     the same R runs as Dask tasks (--per-task runs each) on a LocalCluster of 1 and of 2
              workers (alternately, best of --repeats), after a warm-up round: runs per minute,
              speed-up, efficiency, the scheduler's overhead per task (wall x workers - the tasks'
              own time, per task) and the CPU the Python side (client, scheduler, workers;
              without the engines) uses meanwhile, in % of a core

    tests/.venv/bin/python tools/sweep/bench.py [--runs 96] [--per-task 8] [--repeats 3] [--dist dist] [--json out.json]

The machine is shared: the script prints `uptime` before and after; repeat when the load is high.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools" / "sweep" / "src"))
from hydroarm_sweep import space  # noqa: E402
from hydroarm_sweep.engine import Engine, find_hydroarm  # noqa: E402

PAPER = {"method": "afsmc"}


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def bench_fmpy(dist: Path) -> float:
    os.environ["HYDROARM_DIST"] = str(dist)
    sys.path.insert(0, str(REPO / "tests" / "python"))
    import cosim  # tests/python/cosim.py

    t0 = time.perf_counter()
    cosim.run("afsmc", "nominal")
    return time.perf_counter() - t0


def bench_simulate(exe: Path, dist: Path, n: int) -> float:
    out = Path(tempfile.mkdtemp(prefix="hydroarm_bench_sim_"))
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run([str(exe), "simulate", "--method", "afsmc", "--no-csv", "--dist", str(dist), "--out", str(out)],
                       check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    return best


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process `pid` (Linux /proc), independent of the machine's load."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_batch(exe: Path, dist: Path, n: int) -> dict:
    engine = Engine(exe, dist)
    try:
        engine.run([{**PAPER, "id": "warm-up"}])
        proc = engine.idle.get()
        engine.idle.put(proc)
        cpu0 = cpu_seconds(proc.proc.pid)
        res = engine.run([{**PAPER, "id": i} for i in range(n)])
        cpu = cpu_seconds(proc.proc.pid) - cpu0
    finally:
        engine.close()
    assert all(r["status"] == "ok" for r in res), res
    # the same settings (a sweep sample: mass, payload, 21 friction amplitudes, tau_ext, noise)
    # with a loop of one instant: what a run costs besides its steps
    nominal = space.Nominal.from_dist(dist)
    bare = [space.run_spec(s, "afsmc", nominal, stop_time=0.0) for s in space.samples(n, 0)]
    engine = Engine(exe, dist)
    try:
        bare_res = engine.run(bare)
    finally:
        engine.close()
    wall = [r["wall_s"] for r in res]
    loop = [r["loop_wall_s"] for r in res]
    return {"wall_s_median": statistics.median(wall), "loop_s_median": statistics.median(loop),
            "overhead_ms_median": 1e3 * statistics.median(w - l for w, l in zip(wall, loop)),
            "overhead_ms_max": 1e3 * max(w - l for w, l in zip(wall, loop)),
            "runs_per_min": 60.0 / statistics.median(wall),
            "cpu_s_per_run": cpu / n, "runs_per_cpu_min": 60.0 * n / cpu,
            "bare_run_ms_median": 1e3 * statistics.median(r["wall_s"] for r in bare_res)}


def bench_scaling(exe: Path, dist: Path, runs: int, workers: int, per_task: int) -> dict:
    from distributed import Client, wait
    from hydroarm_sweep.cli import local_cluster
    from hydroarm_sweep.sweep import FMU_NAMES, PLUGIN_NAME, SweepPlugin, run_task

    fmus = {n: (dist / n).read_bytes() for n in FMU_NAMES}
    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.register_plugin(SweepPlugin(fmus, str(exe), 120.0), name=PLUGIN_NAME)
        warm = client.map(run_task, [[{**PAPER, "id": i}] for i in range(2 * workers)], pure=False)
        wait(warm)
        tasks = [[{**PAPER, "id": i} for i in range(k, min(k + per_task, runs))] for k in range(0, runs, per_task)]
        cpu0 = _python_cpu(client)
        t0 = time.perf_counter()
        futs = client.map(run_task, tasks, pure=False)
        results = [r for f in futs for r in f.result()]
        wall = time.perf_counter() - t0
        python_cpu = _python_cpu(client) - cpu0
    assert all(r["status"] == "ok" for r in results)
    busy = sum(r["wall_s"] for r in results)
    return {"workers": workers, "runs": runs, "tasks": len(tasks), "wall_s": wall, "runs_per_min": 60 * runs / wall,
            "scheduler_overhead_ms_per_task": 1e3 * (wall * workers - busy) / len(tasks),
            "dask_cpu_share": python_cpu / wall}


def _cpu_now() -> float:
    t = os.times()
    return t.user + t.system


def _python_cpu(client) -> float:
    """CPU seconds so far of this process (client and LocalCluster scheduler) and the workers."""
    return _cpu_now() + sum(client.run(_cpu_now).values())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=96, help="runs per measurement (default 96)")
    ap.add_argument("--dist", type=Path, default=Path(os.environ.get("HYDROARM_DIST", REPO / "dist")))
    ap.add_argument("--hydroarm", default=None)
    ap.add_argument("--per-task", type=int, default=8,
                    help="runs per Dask task in the scaling test (default 8: the sweep's 2 samples x 4 methods)")
    ap.add_argument("--repeats", type=int, default=3, help="scaling measurements per worker count (best kept)")
    ap.add_argument("--no-fmpy", action="store_true", help="skip the fmpy run (~0.3 s + imports)")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures as JSON")
    a = ap.parse_args()
    exe = find_hydroarm(a.hydroarm)
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(f"# before: {uptime()}")
    fig: dict = {"cores": os.cpu_count(), "date": time.strftime("%Y-%m-%dT%H:%MZ", time.gmtime())}
    if not a.no_fmpy:
        fig["fmpy_run_s"] = bench_fmpy(a.dist)
    fig["simulate_run_s_best"] = bench_simulate(exe, a.dist, 5)
    fig["batch"] = bench_batch(exe, a.dist, a.runs)
    # 1 and 2 workers alternately, the fastest of --repeats each (the others' load comes and goes)
    tries: dict[int, list[dict]] = {1: [], 2: []}
    for _ in range(a.repeats):
        for w in (1, 2):
            tries[w].append(bench_scaling(exe, a.dist, a.runs, w, a.per_task))
    fig["scaling"] = [min(tries[w], key=lambda s: s["wall_s"]) for w in (1, 2)]
    fig["scaling_walls_s"] = {w: [t["wall_s"] for t in tries[w]] for w in (1, 2)}
    s1, s2 = fig["scaling"]
    fig["speedup_2_workers"] = s1["wall_s"] / s2["wall_s"]
    fig["efficiency_2_workers"] = fig["speedup_2_workers"] / 2
    print(f"# after: {uptime()}")
    b = fig["batch"]
    print("| master (paper run, afsmc nominal, 13.87 s at 1 ms) | wall per run (ms) | runs per minute per core |")
    print("|---|---|---|")
    if "fmpy_run_s" in fig:
        print(f"| fmpy, tests/python/cosim.py (fresh instances) | {1e3 * fig['fmpy_run_s']:.0f} | "
              f"{60 / fig['fmpy_run_s']:.0f} |")
    print(f"| hydroarm simulate --no-csv (process, unzip + load) | {1e3 * fig['simulate_run_s_best']:.0f} | "
          f"{60 / fig['simulate_run_s_best']:.0f} |")
    print(f"| hydroarm batch via the sweep engine (instances reused) | {1e3 * b['wall_s_median']:.1f} | "
          f"{b['runs_per_min']:.0f} |")
    print(f"\nbatch engine CPU time (load-independent): {1e3 * b['cpu_s_per_run']:.1f} ms per run = "
          f"{b['runs_per_cpu_min']:.0f} runs per CPU-minute")
    print(f"per-run overhead outside the loop (batch): median {b['overhead_ms_median']:.2f} ms, "
          f"max {b['overhead_ms_max']:.2f} ms (loop median {1e3 * b['loop_s_median']:.1f} ms); a sweep sample's "
          f"settings with a one-instant loop: median {b['bare_run_ms_median']:.2f} ms per run")
    print("\n| Dask LocalCluster | runs (tasks) | wall (s) | runs per minute | scheduler overhead per task (ms) "
          "| Dask's CPU (client, scheduler, workers; % of a core) |")
    print("|---|---|---|---|---|---|")
    for s in fig["scaling"]:
        print(f"| {s['workers']} worker(s) | {s['runs']} ({s['tasks']}) | {s['wall_s']:.2f} | {s['runs_per_min']:.0f} | "
              f"{s['scheduler_overhead_ms_per_task']:.1f} | {100 * s['dask_cpu_share']:.0f} |")
    print(f"(best of {a.repeats}; all walls: 1 worker {fig['scaling_walls_s'][1]}, 2 workers {fig['scaling_walls_s'][2]})")
    print(f"\n2 workers / 1 worker: speed-up {fig['speedup_2_workers']:.2f}x, "
          f"efficiency {100 * fig['efficiency_2_workers']:.0f} %")
    if a.json:
        a.json.write_text(json.dumps(fig, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
