"""Every packaged FMU passes fmpy's and fmu-manipulation-toolbox's checks and runs in fmpy."""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import fmu_info


def test_dist_has_fmus():
    fmus = fmu_info.packaged_fmus()
    assert fmus, f"no .fmu in {fmu_info.dist_dir()}: run `hydroarm package --out dist` first"
    for name in os.environ.get("HYDROARM_EXPECT_FMUS", "").split():
        assert (fmu_info.dist_dir() / name).is_file(), f"{name} was not packaged"


def test_fmpy_validate(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_fmutool_check(fmu_path):
    exe = shutil.which("fmutool", path=os.path.dirname(sys.executable)) or shutil.which("fmutool")
    assert exe, "fmutool (fmu-manipulation-toolbox) not installed"
    r = subprocess.run([exe, "-input", str(fmu_path), "-check"], capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    bad = [l for l in out.splitlines() if l.startswith(("ERROR", "WARNING", "CRITICAL"))]
    assert not bad, out
    assert "seems to be compliant with FMI-2.0" in out, out
    assert "No semantic error against the FMI-2" in out, out


def test_binary_exports_every_fmi2_function(fmu):
    """fmpy looks every function up; list the 34 of the common + Co-Simulation interface, and
    the 10 of Model Exchange where the FMU declares it."""
    import ctypes
    names = ("GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment "
             "EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean "
             "GetString SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate "
             "SerializedFMUstateSize SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative "
             "SetRealInputDerivatives GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus "
             "GetIntegerStatus GetBooleanStatus GetStringStatus").split()
    assert len(names) == 34
    if fmu.md.modelExchange is not None:
        names += ("EnterEventMode NewDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime "
                  "SetContinuousStates GetDerivatives GetEventIndicators GetContinuousStates "
                  "GetNominalsOfContinuousStates").split()
    lib = ctypes.CDLL(str(fmu.so))
    missing = [n for n in names if not hasattr(lib, "fmi2" + n)]
    assert not missing, f"{fmu.so.name} lacks " + ", ".join("fmi2" + n for n in missing)


def _outputs(md):
    return [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def test_fmpy_low_level_lifecycle(fmu):
    """Instantiate, initialise, step and terminate through fmpy's FMU2Slave."""
    slave = FMU2Slave(guid=fmu.guid, unzipDirectory=str(fmu.unzip_dir), modelIdentifier=fmu.model_identifier,
                      instanceName="lifecycle")
    slave.instantiate(loggingOn=False)
    slave.setupExperiment(startTime=fmu.start)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    vrs = [v.valueReference for v in _outputs(fmu.md)]
    t = fmu.start
    n = 20
    for k in range(n):
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=fmu.step)
        t = fmu.start + (k + 1) * fmu.step
    values = slave.getReal(vrs) if vrs else []
    assert all(math.isfinite(x) for x in values), values
    slave.terminate()
    slave.freeInstance()


def test_fmpy_simulate(fmu):
    stop = min(fmu.stop, fmu.start + 200 * fmu.step)
    res = simulate_fmu(str(fmu.path), start_time=fmu.start, stop_time=stop, step_size=fmu.step,
                       output_interval=fmu.step, fmi_type="CoSimulation")
    assert len(res) >= 2
    assert abs(res["time"][-1] - stop) <= 1e-9 * max(1.0, abs(stop))
    for name in res.dtype.names:
        col = res[name]
        if np.issubdtype(col.dtype, np.floating):
            assert np.all(np.isfinite(col)), f"{name} has non-finite values"


def test_fmpy_simulate_model_exchange(fmu):
    """An FMU with a ModelExchange element runs under fmpy's CVode too; fmpy refuses to run a
    Co-Simulation-only one as Model Exchange."""
    if fmu.md.modelExchange is None:
        with pytest.raises(Exception, match="ModelExchange.* not supported"):
            simulate_fmu(str(fmu.path), stop_time=fmu.start + fmu.step, fmi_type="ModelExchange")
        return
    stop = min(fmu.stop, fmu.start + 200 * fmu.step)
    res = simulate_fmu(str(fmu.path), start_time=fmu.start, stop_time=stop,
                       output_interval=fmu.step, fmi_type="ModelExchange")
    assert abs(res["time"][-1] - stop) <= 1e-9 * max(1.0, abs(stop))
    for name in res.dtype.names:
        col = res[name]
        if np.issubdtype(col.dtype, np.floating):
            assert np.all(np.isfinite(col)), f"{name} has non-finite values"
