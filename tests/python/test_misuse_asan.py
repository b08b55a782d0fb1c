"""The misuse matrix (tests/fmi_driver/fmi_driver.c) and the eight-thread run under
AddressSanitizer: the driver compiled with -fsanitize=address loads the FMU libraries that
tests/fuzz/run.sh builds with ASan (nightly), named by $HYDROARM_ASAN_LIBS (tests/run.sh sets
it after the fuzz stage). Skipped when that directory is not given."""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import pytest

from test_misuse import CASES, DRIVER_SRC, _parse

ASAN_LIBS = os.environ.get("HYDROARM_ASAN_LIBS")
pytestmark = pytest.mark.skipif(not ASAN_LIBS, reason="HYDROARM_ASAN_LIBS not set (tests/fuzz/run.sh builds them)")


@pytest.fixture(scope="session")
def asan_driver(tmp_path_factory) -> pathlib.Path:
    gcc = shutil.which("gcc") or shutil.which("cc")
    assert gcc, "no C compiler (tests/run.sh installs gcc)"
    out = tmp_path_factory.mktemp("asan_driver") / "fmi_driver"
    subprocess.run([gcc, "-std=gnu11", "-O1", "-g", "-fsanitize=address", "-fno-omit-frame-pointer", "-Wall",
                    "-Wextra", "-pthread", "-o", str(out), str(DRIVER_SRC), "-ldl", "-lm"], check=True)
    return out


def _asan_args(fmu) -> list[str]:
    lib = pathlib.Path(ASAN_LIBS) / f"lib{fmu.model_identifier}.so"
    if not lib.exists():
        pytest.skip(f"no ASan build of {fmu.model_identifier} in {ASAN_LIBS}")
    cfg = dict(fmu.cfg, so=str(lib))
    return [f"{k}={v}" for k, v in cfg.items()]


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    # LeakSanitizer on (the default on Linux): a leak at exit fails the run as a report would.
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=98")
    return subprocess.run(cmd, capture_output=True, text=True, timeout=1200, env=env)


def test_misuse_matrix_under_asan(asan_driver, fmu):
    r = _run([str(asan_driver), "matrix", *_asan_args(fmu)])
    assert r.returncode == 0, f"rc {r.returncode}\n{r.stdout[-4000:]}\n{r.stderr[-8000:]}"
    assert "AddressSanitizer" not in r.stderr and "LeakSanitizer" not in r.stderr, r.stderr[-8000:]
    res = _parse(r.stdout)
    assert set(res) == set(CASES) and all(s != "FAIL" for s, _ in res.values()), r.stdout


def test_eight_threads_under_asan(asan_driver, fmu):
    r = _run([str(asan_driver), "concurrency", "threads=8", "steps=200", *_asan_args(fmu)])
    assert r.returncode == 0 and "CONCURRENCY PASS" in r.stdout, r.stdout + r.stderr[-8000:]
