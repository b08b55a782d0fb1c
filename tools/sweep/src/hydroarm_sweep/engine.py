"""The co-simulation engine of a worker: long-lived `hydroarm batch` processes.

A `hydroarm batch` process loads the plant and controller FMUs once and runs one co-simulation
per JSON line on its stdin (fmi2Reset between runs), answering one JSON line of metrics. An
`Engine` keeps a few such processes (one per thread that uses it) and runs a list of run specs
on them with a timeout per run; a run that fails or times out is retried once (on a fresh
process after a timeout or a crash) and then recorded with its error, never dropped.
"""
from __future__ import annotations

import json
import os
import queue
import select
import shutil
import subprocess
import time
from pathlib import Path

# Metrics of a `hydroarm batch` answer that are kept per run (vectors are split per joint).
VECTOR_METRICS = ("rms_e", "max_e", "peak_tau")
SCALAR_METRICS = ("ce", "ec")


def find_hydroarm(explicit: str | os.PathLike | None = None) -> Path:
    """The `hydroarm` binary: `explicit`, else $HYDROARM_BIN, else the repository's release
    build (in $CARGO_TARGET_DIR if set), else `hydroarm` on PATH."""
    candidates = [explicit, os.environ.get("HYDROARM_BIN")]
    root = Path(__file__).resolve().parents[4]
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    candidates.append(target / "release" / "hydroarm")
    candidates.append(shutil.which("hydroarm"))
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    raise FileNotFoundError("no hydroarm binary: build it (cargo build --release --bin hydroarm), "
                            "or give --hydroarm PATH / $HYDROARM_BIN")


class RunTimeout(Exception):
    pass


class BatchProcess:
    """One `hydroarm batch --dist DIST` child process."""

    def __init__(self, hydroarm: Path, dist: Path):
        self.proc = subprocess.Popen([str(hydroarm), "batch", "--dist", str(dist)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0)

    def run(self, spec: dict, timeout_s: float) -> dict:
        """Send one run, wait for its answer line (at most `timeout_s`)."""
        assert self.proc.stdin and self.proc.stdout
        try:
            self.proc.stdin.write((json.dumps(spec) + "\n").encode())
        except BrokenPipeError:
            raise RuntimeError(f"hydroarm batch exited: {self._stderr()}") from None
        line = b""
        deadline = time.monotonic() + timeout_s
        fd = self.proc.stdout.fileno()
        while not line.endswith(b"\n"):
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise RunTimeout(f"no answer within {timeout_s} s")
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                raise RuntimeError(f"hydroarm batch exited (code {self.proc.poll()}): {self._stderr()}")
            line += chunk
        return json.loads(line)

    def _stderr(self) -> str:
        try:
            self.proc.kill()
            _, err = self.proc.communicate(timeout=5)
            return err.decode(errors="replace").strip()[-2000:]
        except Exception as e:  # the process is gone either way
            return f"(stderr unavailable: {e})"

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.close()  # type: ignore[union-attr]
                self.proc.wait(timeout=5)
            except Exception:
                self.proc.kill()
                self.proc.wait()


def metrics_row(answer: dict) -> dict:
    """The kept metrics of an `ok` answer, vectors as `<name>_<joint>` columns."""
    row = {k: answer[k] for k in SCALAR_METRICS}
    for k in VECTOR_METRICS:
        for j, x in enumerate(answer[k]):
            row[f"{k}_{j + 1}"] = x
    row["loop_wall_s"] = answer["loop_wall_s"]
    return row


class Engine:
    """Idle `hydroarm batch` processes, handed to one caller (thread) at a time."""

    def __init__(self, hydroarm: Path, dist: Path, timeout_s: float = 120.0):
        self.hydroarm, self.dist, self.timeout_s = Path(hydroarm), Path(dist), timeout_s
        self.idle: queue.SimpleQueue[BatchProcess] = queue.SimpleQueue()

    def _take(self) -> BatchProcess:
        try:
            return self.idle.get_nowait()
        except queue.Empty:
            return BatchProcess(self.hydroarm, self.dist)

    def run(self, specs: list[dict]) -> list[dict]:
        """Run `specs` in order; one result dict per spec: `id`, `status` (ok, failed,
        timeout), `error`, `attempts`, `wall_s` and the metrics if ok."""
        proc = self._take()
        out = []
        try:
            for spec in specs:
                res: dict = {}
                for attempt in (1, 2):
                    t0 = time.perf_counter()
                    try:
                        ans = proc.run(spec, self.timeout_s)
                        res = {"status": "ok" if ans.get("ok") else "failed", "error": ans.get("error", "")}
                        if ans.get("ok"):
                            res.update(metrics_row(ans))
                    except RunTimeout as e:
                        res = {"status": "timeout", "error": str(e)}
                    except RuntimeError as e:
                        res = {"status": "failed", "error": str(e)}
                    res["wall_s"] = time.perf_counter() - t0
                    res["attempts"] = attempt
                    if res["status"] == "timeout":  # the process may still be stepping: not reusable
                        proc.proc.kill()
                        proc.proc.wait()
                    if proc.proc.poll() is not None:
                        proc = BatchProcess(self.hydroarm, self.dist)
                    if res["status"] == "ok":
                        break
                res["id"] = spec["id"]
                out.append(res)
        finally:
            self.idle.put(proc)
        return out

    def close(self) -> None:
        while True:
            try:
                self.idle.get_nowait().close()
            except queue.Empty:
                return
