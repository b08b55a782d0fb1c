"""The FMI 2.0 C functions a binary must export (FMI 2.0.x, sec. 2.1, 3.2, 4.2: every function of
each interface the modelDescription declares, also the optional ones, which then return an
error), and readers of a binary's exported names (Linux .so, Windows .dll)."""
from __future__ import annotations

import pathlib
import re
import shutil
import subprocess

COMMON = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
}
CO_SIMULATION = {
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}
MODEL_EXCHANGE = {
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode", "fmi2CompletedIntegratorStep",
    "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2GetEventIndicators",
    "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates",
}


def required(md) -> set[str]:
    """The functions the standard requires of a binary with this (fmpy) model description."""
    need = set(COMMON)
    if md.coSimulation is not None:
        need |= CO_SIMULATION
    if md.modelExchange is not None:
        need |= MODEL_EXCHANGE
    return need


def _run(cmd: list[str]) -> str:
    return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout


def so_exports(so: pathlib.Path) -> set[str]:
    """Defined dynamic symbols of an ELF shared library whose names start with fmi2."""
    out = _run(["nm", "-D", "--defined-only", str(so)])
    return {line.split()[-1] for line in out.splitlines() if line.split() and line.split()[-1].startswith("fmi2")}


def pe_objdump() -> str | None:
    """An objdump that reads PE files (mingw-w64's, or a multi-target binutils)."""
    return shutil.which("x86_64-w64-mingw32-objdump") or shutil.which("objdump")


def dll_exports(dll: pathlib.Path) -> set[str]:
    """Names in the export table of a PE DLL that start with fmi2 (`objdump -p`)."""
    out = _run([pe_objdump(), "-p", str(dll)])
    table = out.split("[Ordinal/Name Pointer] Table", 1)
    assert len(table) == 2, f"{dll.name}: objdump -p shows no export table"
    names = re.findall(r"^\s*\[\s*\d+\]\s+(\S+)\s*$", table[1], flags=re.M)
    return {n for n in names if n.startswith("fmi2")}


def dll_imports(dll: pathlib.Path) -> list[str]:
    """The DLLs a PE DLL imports (`objdump -p`: its "DLL Name:" lines)."""
    return re.findall(r"DLL Name:\s*(\S+)", _run([pe_objdump(), "-p", str(dll)]))
