"""hydroarm-sweep (tools/sweep) on a 2-worker Dask LocalCluster: the distributed sweep gives run
by run the serial metrics bit for bit; killing a worker in the middle loses no run; an
interrupted sweep resumes with only the missing runs; a failing or timed-out run is retried
once and recorded; the console script drives an existing scheduler.

Needs target/release/hydroarm (or $HYDROARM_BIN) and the FMUs in $HYDROARM_DIST or dist/.
"""
from __future__ import annotations

import logging
import os
import pathlib
import signal
import subprocess
import sys

import distributed
import pandas as pd
import pytest
from hydroarm_sweep import space
from hydroarm_sweep.engine import Engine, find_hydroarm
from hydroarm_sweep.sweep import read_parts, run_sweep

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = pathlib.Path(os.environ.get("HYDROARM_DIST", ROOT / "dist"))
N_SAMPLES = 32
# Everything a run records except its wall times.
TIMES = ("wall_s", "loop_wall_s")


def same_runs(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Row for row and column for column equal (floats compared exactly), wall times aside."""
    cols = [c for c in a.columns if c not in TIMES]
    assert list(a["method"]) == list(b["method"]) and list(a["sample"]) == list(b["sample"])
    pd.testing.assert_frame_equal(a[cols].reset_index(drop=True), b[cols].reset_index(drop=True),
                                  check_exact=True)


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.ERROR) as c, distributed.Client(c) as client:
        yield c, client


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> pd.DataFrame:
    """The reference: 32 paper-length samples x 4 methods in this process."""
    df = run_sweep(tmp_path_factory.mktemp("serial"), N_SAMPLES, dist=DIST, progress=False)
    assert len(df) == N_SAMPLES * len(space.METHODS)
    assert (df["status"] == "ok").all(), df[df["status"] != "ok"][["sample", "method", "error"]]
    return df


def test_distributed_sweep_equals_the_serial_one_bit_for_bit(serial, cluster, tmp_path):
    _, client = cluster
    df = run_sweep(tmp_path, N_SAMPLES, dist=DIST, client=client, progress=False)
    same_runs(df, serial)
    assert pd.read_parquet(tmp_path / "runs.parquet").shape == df.shape
    # the sweep is not degenerate: the samples differ, and so do the methods' CE
    assert df["mass_scale"].nunique() == N_SAMPLES and set(df["h"]) <= set(space.STEPS)
    assert df.groupby("sample")["ce"].nunique().min() == len(space.METHODS)


def test_killing_a_worker_mid_sweep_loses_no_run(cluster, tmp_path):
    """32 samples x 4 methods over the first 3 s (a quarter of the paper run: the test stays lean)."""
    _, client = cluster
    serial = run_sweep(tmp_path / "serial", N_SAMPLES, dist=DIST, stop_time=3.0, progress=False)
    killed: list[int] = []

    def kill_one(parts_written: int) -> None:
        if parts_written == 2 and not killed:
            pids = client.run(os.getpid)
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    df = run_sweep(tmp_path / "killed", N_SAMPLES, dist=DIST, client=client, stop_time=3.0, progress=False,
                   on_part=kill_one)
    assert killed, "no worker was killed"
    assert len(list((tmp_path / "killed" / "parts").glob("part-*.parquet"))) == N_SAMPLES // 2
    same_runs(df, serial)
    client.wait_for_workers(2, timeout=60)
    assert killed[0] not in client.run(os.getpid).values()


class Interrupted(Exception):
    pass


def test_an_interrupted_sweep_resumes_with_the_missing_runs(tmp_path):
    whole = run_sweep(tmp_path / "whole", 8, dist=DIST, stop_time=1.0, progress=False)

    def stop_after_two(k: int) -> None:
        if k == 2:
            raise Interrupted

    with pytest.raises(Interrupted):
        run_sweep(tmp_path / "cut", 8, dist=DIST, stop_time=1.0, progress=False, on_part=stop_after_two)
    assert len(read_parts(tmp_path / "cut")) == 2 * 2 * len(space.METHODS)
    resumed_parts: list[int] = []
    df = run_sweep(tmp_path / "cut", 8, dist=DIST, stop_time=1.0, progress=False, on_part=resumed_parts.append)
    assert resumed_parts == [1, 2], "the resumed sweep reran finished runs"
    same_runs(df, whole)
    # a resume with another seed would mix two sweeps: refused
    with pytest.raises(SystemExit):
        run_sweep(tmp_path / "cut", 8, seed=1, dist=DIST, stop_time=1.0, progress=False)


def test_a_failing_or_timed_out_run_is_retried_once_and_recorded():
    engine = Engine(find_hydroarm(), DIST, timeout_s=2.0)
    try:
        bad = {"id": "bad", "method": "afsmc", "set": {"plant.no_such": 1.0}}
        slow = {"id": "slow", "method": "afsmc", "h": 1e-5}  # 1.4 million steps: ~8 s at best
        quick = {"id": "quick", "method": "afsmc", "stop_time": 0.01}
        res = engine.run([bad, slow, quick])
    finally:
        engine.close()
    assert [r["id"] for r in res] == ["bad", "slow", "quick"]
    assert res[0]["status"] == "failed" and res[0]["attempts"] == 2 and "plant.no_such" in res[0]["error"]
    assert res[1]["status"] == "timeout" and res[1]["attempts"] == 2
    assert res[2]["status"] == "ok" and res[2]["attempts"] == 1 and res[2]["ce"] >= 0


def test_console_script_on_an_existing_scheduler_writes_table_and_report(cluster, tmp_path):
    c, _ = cluster
    exe = pathlib.Path(sys.executable).parent / "hydroarm-sweep"
    out = tmp_path / "sweep"
    r = subprocess.run([str(exe), "--samples", "4", "--methods", "afsmc,smc_exp", "--scheduler", c.scheduler_address,
                        "--stop-time", "1", "--dist", str(DIST), "--out", str(out), "--no-progress"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    df = pd.read_parquet(out / "runs.parquet")
    assert len(df) == 8 and set(df["method"]) == {"afsmc", "smc_exp"} and (df["status"] == "ok").all()
    report = (out / "report.md").read_text()
    assert "Pairwise win probability" in report and "Spearman" in report
    for png in ("ce_by_method.png", "win_probability.png", "sensitivity.png"):
        assert (out / png).stat().st_size > 1000
