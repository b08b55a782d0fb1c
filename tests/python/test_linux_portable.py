"""The linux64 binaries of the packaged FMUs load on glibc 2.17 and newer (the manylinux2014
baseline: `hydroarm package` links them with cargo zigbuild against glibc 2.17's symbol
versions), ship without debug info, and still export every fmi2 function."""
from __future__ import annotations

import pathlib
import re
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fmi2_api  # noqa: E402

GLIBC_BASELINE = (2, 17)


def glibc_versions(so: pathlib.Path) -> set[tuple[int, ...]]:
    """The GLIBC_x.y[.z] symbol versions the library needs (`objdump -T`: its dynamic symbols)."""
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    return {tuple(int(x) for x in v.split(".")) for v in re.findall(r"\bGLIBC_(\d+(?:\.\d+)+)\b", out)}


def test_so_needs_at_most_glibc_2_17(fmu):
    versions = glibc_versions(fmu.so)
    assert versions, f"{fmu.so.name}: no GLIBC version read (not a glibc-linked .so?)"
    newest = max(versions)
    assert newest <= GLIBC_BASELINE, (
        f"{fmu.so.name} needs GLIBC_{'.'.join(map(str, newest))} > 2.17: packaged from the host build? "
        "(`hydroarm package --linux portable` needs cargo-zigbuild and ziglang, tests/requirements.txt)")


def test_so_has_no_debug_info(fmu):
    out = subprocess.run(["readelf", "-S", "-W", str(fmu.so)], capture_output=True, text=True, check=True).stdout
    debug = sorted(set(re.findall(r"\.debug_\w+", out)))
    assert not debug, f"{fmu.so.name} carries {debug} ({fmu.so.stat().st_size / 1e6:.1f} MB)"


def test_so_exports_every_fmi2_function(fmu):
    missing = fmi2_api.required(fmu.md) - fmi2_api.so_exports(fmu.so)
    assert not missing, f"{fmu.so.name} lacks {sorted(missing)}"
