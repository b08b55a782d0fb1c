"""The win64 DLLs of the packaged FMUs (binaries/win64/<id>.dll), on this Linux machine:
their imports (system DLLs only, no MinGW runtime) and exports (every fmi2 function, as the
Linux .so), then tests/fmi_driver/fmi_driver.c cross-compiled with mingw-w64 and run under
wine: the misuse matrix, eight threads, and a plant + controller co-simulation that must equal
the native Linux run of the same driver on the .so files.

Under Debian 12's wine 8.0 the DLLs load only with a stand-in for bcryptprimitives.dll
(tests/fmi_driver/bcryptprimitives_shim.c, built here, placed beside the driver, never in an
FMU). Wine runs in a private WINEPREFIX in the test's temporary folder, WINEDEBUG=-all, without
the Mono/Gecko installers. tests/run.sh installs mingw-w64 and wine64 and sets
HYDROARM_REQUIRE_PLATFORMS=1, which turns a missing tool or DLL into a failure instead of a skip.
"""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys
import time
import zipfile

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fmi2_api  # noqa: E402
import fmu_info  # noqa: E402
import test_misuse  # noqa: E402

FMI_DRIVER = pathlib.Path(__file__).resolve().parents[1] / "fmi_driver"
REQUIRED = os.environ.get("HYDROARM_REQUIRE_PLATFORMS") == "1"
MINGW_GCC = shutil.which("x86_64-w64-mingw32-gcc")
WINE = shutil.which("wine64") or next(
    (p for p in ("/usr/lib/wine/wine64", "/usr/lib/wine/wine") if os.access(p, os.X_OK)), None) or shutil.which("wine")
# Windows' own DLLs (and the API sets that resolve to them): what a Windows 10+ machine has.
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "bcryptprimitives.dll",
               "advapi32.dll", "ucrtbase.dll", "bcrypt.dll", "user32.dll", "shell32.dll", "ole32.dll"}
MINGW_RUNTIME = {"libgcc_s_seh-1.dll", "libwinpthread-1.dll", "libstdc++-6.dll", "libgcc_s_dw2-1.dll"}
COSIM_STEPS = 1000  # 1 s of the paper scenario at h = 1 ms
TOLERANCE = 1e-12


def _missing(why: str):
    if REQUIRED:
        pytest.fail(f"{why} (HYDROARM_REQUIRE_PLATFORMS=1)")
    pytest.skip(why)


def dll_of(fmu: fmu_info.FmuInfo) -> pathlib.Path:
    dll = fmu.unzip_dir / "binaries" / "win64" / f"{fmu.model_identifier}.dll"
    if not dll.exists():
        _missing(f"{fmu.path.name} has no binaries/win64/{dll.name} (hydroarm package --win64 yes)")
    return dll


def windows_path(p: pathlib.Path) -> str:
    """The path under wine's Z: drive (the Unix root)."""
    return "Z:" + str(p.resolve()).replace("/", "\\")


def windows_driver_args(fmu: fmu_info.FmuInfo, dll: pathlib.Path) -> list[str]:
    cfg = dict(fmu.cfg, so=windows_path(dll), res="file:///" + windows_path(fmu.unzip_dir / "resources").replace("\\", "/"))
    return [f"{k}={v}" for k, v in cfg.items()]


@pytest.fixture(scope="session")
def win_driver(tmp_path_factory) -> pathlib.Path:
    """fmi_driver.exe (static: no MinGW runtime DLL) and the bcryptprimitives.dll stand-in beside it."""
    if MINGW_GCC is None:
        _missing("x86_64-w64-mingw32-gcc not installed (Debian: gcc-mingw-w64-x86-64)")
    d = tmp_path_factory.mktemp("windriver")
    exe = d / "fmi_driver.exe"
    subprocess.run([MINGW_GCC, "-std=gnu11", "-O1", "-Wall", "-Wextra", "-Werror", "-static", "-o", str(exe),
                    str(FMI_DRIVER / "fmi_driver.c"), "-lm", "-lpthread"], check=True)
    subprocess.run([MINGW_GCC, "-shared", "-O2", "-Wall", "-Werror", "-o", str(d / "bcryptprimitives.dll"),
                    str(FMI_DRIVER / "bcryptprimitives_shim.c"), "-ladvapi32"], check=True)
    return exe


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    """Runs a command under wine in a private prefix, created (wineboot) once per session."""
    if WINE is None:
        _missing("wine not installed (Debian: wine64)")
    prefix = tmp_path_factory.mktemp("wineprefix")
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEARCH="win64",
               WINEDLLOVERRIDES="mscoree,mshtml=;winemenubuilder.exe=d")  # no Mono/Gecko installer, no menus
    env.pop("DISPLAY", None)
    t0 = time.monotonic()
    subprocess.run([WINE, "wineboot", "--init"], env=env, capture_output=True, timeout=300, check=True)
    print(f"wineboot of a fresh prefix: {time.monotonic() - t0:.1f} s")

    def run(cmd: list[str], timeout: float = 600) -> subprocess.CompletedProcess:
        return subprocess.run([WINE, *cmd], env=env, capture_output=True, text=True, timeout=timeout)

    yield run
    wineserver = shutil.which("wineserver") or next(
        (p for p in ("/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver") if os.access(p, os.X_OK)), None)
    if wineserver:  # the server of this prefix only
        subprocess.run([wineserver, "-k"], env=env, capture_output=True, timeout=60)


# ---------------------------------------------------------------- the DLL files themselves
def test_dll_imports_only_system_dlls(fmu):
    dll = dll_of(fmu)
    if fmi2_api.pe_objdump() is None:
        _missing("no objdump")
    imports = {n.lower() for n in fmi2_api.dll_imports(dll)}
    assert imports, f"{dll.name}: no imports read"
    assert not imports & MINGW_RUNTIME, f"{dll.name} needs the MinGW runtime: {sorted(imports & MINGW_RUNTIME)}"
    unknown = {n for n in imports if n not in SYSTEM_DLLS and not n.startswith("api-ms-win-")}
    assert not unknown, f"{dll.name} imports DLLs a Windows machine may lack: {sorted(unknown)}"


def test_dll_exports_every_fmi2_function(fmu):
    dll = dll_of(fmu)
    if fmi2_api.pe_objdump() is None:
        _missing("no objdump")
    exports = fmi2_api.dll_exports(dll)
    missing = fmi2_api.required(fmu.md) - exports
    assert not missing, f"{dll.name} lacks {sorted(missing)}"
    linux = fmi2_api.so_exports(fmu.so)
    assert exports == linux, f"{dll.name} vs the .so: only in the DLL {sorted(exports - linux)}, only in the .so {sorted(linux - exports)}"


# ---------------------------------------------------------------- the C driver under wine
def test_misuse_matrix_under_wine(fmu, win_driver, wine, driver):
    dll = dll_of(fmu)
    r = wine([str(win_driver), "matrix", *windows_driver_args(fmu, dll)])
    res = test_misuse._parse(r.stdout)
    missing = [c for c in test_misuse.CASES if c not in res]
    assert not missing, (f"rc {r.returncode}: no report from {missing[:5]}... (a crash ends the in-process run "
                         f"on Windows)\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    failed = {c: d for c, (s, d) in res.items() if s == "FAIL"}
    assert not failed and r.returncode == 0, f"under wine: {failed}\n{r.stderr[-2000:]}"
    native = test_misuse.matrix(driver, fmu)
    differ = {c: (res[c][0], native[c][0]) for c in test_misuse.CASES if res[c][0] != native[c][0]}
    assert not differ, f"wine vs Linux status per case: {differ}"


def test_eight_threads_under_wine(fmu, win_driver, wine):
    dll = dll_of(fmu)
    r = wine([str(win_driver), "concurrency", "threads=8", "steps=200", *windows_driver_args(fmu, dll)])
    assert r.returncode == 0 and "CONCURRENCY PASS" in r.stdout, r.stdout + r.stderr[-2000:]


# ---------------------------------------------------------------- plant + controller
def _closed_loop_args(plant: fmu_info.FmuInfo, ctrl: fmu_info.FmuInfo, so1: str, res1: str, so2: str, res2: str):
    """Driver arguments of the coupling of dist/hydroarm_system.ssp: plant q, dq -> controller
    q, dq; controller tau -> plant tau (value references looked up by name)."""
    vr = lambda info, name: next(v.valueReference for v in info.md.modelVariables if v.name == name)  # noqa: E731
    n = 7
    ys = [f"q[{i}]" for i in range(1, n + 1)] + [f"dq[{i}]" for i in range(1, n + 1)]
    taus = [f"tau[{i}]" for i in range(1, n + 1)]
    join = lambda info, names: ",".join(str(vr(info, x)) for x in names)  # noqa: E731
    return [f"so={so1}", f"guid={plant.guid}", f"res={res1}", f"so2={so2}", f"guid2={ctrl.guid}", f"res2={res2}",
            f"out1={join(plant, ys)}", f"in2={join(ctrl, ys)}", f"out2={join(ctrl, taus)}", f"in1={join(plant, taus)}",
            f"h={plant.step!r}", f"start={plant.start!r}", f"steps={COSIM_STEPS}"]


def _cosim_rows(out: str) -> list[list[float]]:
    return [[float(x) for x in line.split()[2:]] for line in out.splitlines() if line.startswith("COSIM ")]


def test_cosim_under_wine_equals_linux(unzip_root, driver, win_driver, wine):
    dist = fmu_info.dist_dir()
    paths = [dist / "hydroarm_plant.fmu", dist / "hydroarm_controller.fmu"]
    if not all(p.exists() for p in paths):
        pytest.fail(f"{paths} missing: run `hydroarm package --out dist`")
    plant, ctrl = (fmu_info.load(p, unzip_root) for p in paths)
    dlls = [dll_of(plant), dll_of(ctrl)]
    uri = lambda info: (info.unzip_dir / "resources").as_uri()  # noqa: E731
    native = subprocess.run([str(driver), "cosim", *_closed_loop_args(plant, ctrl, str(plant.so), uri(plant),
                                                                      str(ctrl.so), uri(ctrl))],
                            capture_output=True, text=True, timeout=600)
    assert native.returncode == 0, native.stderr
    wuri = lambda info: "file:///" + windows_path(info.unzip_dir / "resources").replace("\\", "/")  # noqa: E731
    win = wine([str(win_driver), "cosim", *_closed_loop_args(plant, ctrl, windows_path(dlls[0]), wuri(plant),
                                                             windows_path(dlls[1]), wuri(ctrl))])
    assert win.returncode == 0, win.stdout[-2000:] + win.stderr[-2000:]
    a, b = _cosim_rows(native.stdout), _cosim_rows(win.stdout)
    assert len(a) == COSIM_STEPS + 1 and len(b) == len(a), (len(a), len(b))
    moved = max(abs(x - y) for x, y in zip(a[-1][:7], a[0][:7]))
    assert moved > 1e-3, f"the arm moved {moved:.3g} rad in {COSIM_STEPS} steps: not the paper scenario"
    worst = max(abs(x - y) / max(1.0, abs(x)) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
    identical = native.stdout.split("\n") == win.stdout.replace("\r\n", "\n").split("\n")
    print(f"cosim {COSIM_STEPS} steps: wine vs Linux max relative difference {worst:.3g}, bit-identical: {identical}")
    assert worst <= TOLERANCE, f"wine vs Linux differ by {worst:.3g} (> {TOLERANCE})"


def test_windows_binaries_ship_without_the_shim():
    """The bcryptprimitives stand-in is for wine only: no FMU carries it."""
    fmus = fmu_info.packaged_fmus()
    assert fmus
    for p in fmus:
        with zipfile.ZipFile(p) as z:
            assert not [n for n in z.namelist() if "bcryptprimitives" in n.lower()], p.name
