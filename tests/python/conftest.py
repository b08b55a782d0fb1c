"""Shared fixtures: the packaged FMUs found in dist/ and the compiled C driver."""
from __future__ import annotations

import pathlib
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fmu_info  # noqa: E402

TESTS = pathlib.Path(__file__).resolve().parents[1]
DRIVER_SRC = TESTS / "fmi_driver" / "fmi_driver.c"
FMUS = fmu_info.packaged_fmus()


def pytest_generate_tests(metafunc):
    if "fmu_path" in metafunc.fixturenames:
        metafunc.parametrize("fmu_path", FMUS, ids=[p.stem for p in FMUS])


@pytest.fixture(scope="session")
def unzip_root(tmp_path_factory):
    return tmp_path_factory.mktemp("fmus")


_infos: dict = {}


@pytest.fixture
def fmu(fmu_path, unzip_root) -> fmu_info.FmuInfo:
    if fmu_path not in _infos:
        _infos[fmu_path] = fmu_info.load(fmu_path, unzip_root)
    return _infos[fmu_path]


@pytest.fixture(scope="session")
def driver(tmp_path_factory) -> pathlib.Path:
    """tests/fmi_driver/fmi_driver.c compiled with gcc (debug info for valgrind)."""
    gcc = shutil.which("gcc") or shutil.which("cc")
    assert gcc, "no C compiler (tests/run.sh installs gcc)"
    out = tmp_path_factory.mktemp("driver") / "fmi_driver"
    subprocess.run([gcc, "-std=gnu11", "-O1", "-g", "-Wall", "-Wextra", "-pthread", "-o", str(out),
                    str(DRIVER_SRC), "-ldl", "-lm"], check=True)
    return out
