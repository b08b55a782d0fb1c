"""The misuse matrix through the real C ABI (tests/fmi_driver/fmi_driver.c), natively and under
valgrind memcheck, and eight concurrent instances against one alone."""
from __future__ import annotations

import pathlib
import re
import shutil
import subprocess

import pytest

DRIVER_SRC = pathlib.Path(__file__).resolve().parents[1] / "fmi_driver" / "fmi_driver.c"
# the case table of the driver, read from its source so that collection needs no compiler
_TABLE = DRIVER_SRC.read_text().split("static const Case CASES[] = {")[1].split("};")[0]
CASES = [c for c in re.findall(r"\bC\((\w+)\)", _TABLE.split("#define C(n)")[1].split("\n", 1)[1])]

_results: dict = {}


def _run_matrix(driver, fmu, prefix=(), extra=()):
    cmd = [*prefix, str(driver), "matrix", *extra, *fmu.driver_args()]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=1200)


def _parse(out: str) -> dict:
    res = {}
    for line in out.splitlines():
        m = re.match(r"CASE (\w+) (PASS|FAIL|SKIP) ?(.*)$", line)
        if m:
            res[m.group(1)] = (m.group(2), m.group(3))
    return res


def matrix(driver, fmu) -> dict:
    if fmu.path not in _results:
        r = _run_matrix(driver, fmu)
        assert r.returncode in (0, 1), f"driver crashed (rc {r.returncode}):\n{r.stdout}\n{r.stderr}"
        _results[fmu.path] = _parse(r.stdout)
    return _results[fmu.path]


def test_matrix_has_enough_cases():
    assert len(CASES) >= 30 and len(set(CASES)) == len(CASES)


@pytest.mark.parametrize("case", CASES)
def test_misuse(driver, fmu, case):
    res = matrix(driver, fmu)
    assert case in res, f"case {case} did not report (driver output incomplete)"
    status, detail = res[case]
    if status == "SKIP":
        pytest.skip(detail)
    assert status == "PASS", detail


def test_matrix_runs_at_least_30_cases(driver, fmu):
    res = matrix(driver, fmu)
    ran = [c for c, (s, _) in res.items() if s != "SKIP"]
    assert set(res) == set(CASES)
    assert len(ran) >= 30, f"only {len(ran)} cases applicable to {fmu.path.name}"


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed (tests/run.sh installs it)")
def test_misuse_matrix_under_valgrind(driver, fmu):
    vg = ["valgrind", "--tool=memcheck", "--error-exitcode=99", "--leak-check=full",
          "--errors-for-leak-kinds=definite", "-q"]
    r = _run_matrix(driver, fmu, vg, ["case_timeout=300"])  # driver runs each case in a forked child: all are checked
    assert r.returncode == 0, f"rc {r.returncode}\n{r.stdout[-4000:]}\n{r.stderr[-8000:]}"
    res = _parse(r.stdout)
    assert set(res) == set(CASES) and all(s != "FAIL" for s, _ in res.values()), r.stdout


def test_eight_threads_match_one_instance(driver, fmu):
    r = subprocess.run([str(driver), "concurrency", "threads=8", "steps=200", *fmu.driver_args()],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "CONCURRENCY PASS" in r.stdout, r.stdout + r.stderr
