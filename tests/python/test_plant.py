"""The packaged plant FMU (dist/hydroarm_plant.fmu) simulated alone with fmpy, against the
library's own in-process simulation (fmu-plant/examples/plant_reference.rs: plant::advance with
the same configuration and communication step, no FMU involved)."""
from __future__ import annotations

import io
import pathlib
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

import fmu_info

REPO = pathlib.Path(__file__).resolve().parents[2]
N = 7
Q = [f"q[{i}]" for i in range(1, N + 1)]
DQ = [f"dq[{i}]" for i in range(1, N + 1)]
TAU_F = [f"tau_f[{i}]" for i in range(1, N + 1)]
STOP = [f"stop_active[{i}]" for i in range(1, N + 1)]
Q_MAX = np.array([3.14, -0.87, 1.39, 1.13, 1.46, 2.41, 3.14])  # Table 2


@pytest.fixture(scope="module")
def plant() -> str:
    path = fmu_info.dist_dir() / "hydroarm_plant.fmu"
    assert path.exists(), f"{path} missing: run `cargo run --release --bin hydroarm -- package --out dist`"
    return str(path)


def reference(stop: float, step: float, *opts: str) -> np.ndarray:
    """time, q[1..7], dq[1..7], energy of the library's simulation, one row per step."""
    out = subprocess.run(
        ["cargo", "run", "--release", "-q", "-p", "hydroarm-fmu-plant", "--example", "plant_reference", "--",
         repr(stop), repr(step), *opts],
        cwd=REPO, check=True, capture_output=True, text=True).stdout
    return np.loadtxt(io.StringIO(out), delimiter=",", skiprows=1)


def simulate(plant: str, stop: float, step: float, start_values=None, output=None):
    return simulate_fmu(plant, start_time=0.0, stop_time=stop, step_size=step, output_interval=step,
                        fmi_type="CoSimulation", start_values=start_values or {},
                        output=output or (Q + DQ + TAU_F + STOP + ["energy"]))


def states(res) -> np.ndarray:
    return np.column_stack([res[n] for n in Q + DQ])


def test_free_fall_equals_the_library_and_loses_energy(plant):
    res = simulate(plant, 0.3, 1e-3)
    ref = reference(0.3, 1e-3)
    assert len(res) == len(ref) == 301
    np.testing.assert_allclose(res["time"], ref[:, 0], rtol=0, atol=1e-12)
    diff = np.abs(states(res) - ref[:, 1:15]).max()
    print(f"max |FMU - library| over 0.3 s: {diff:.3e}")
    assert diff <= 1e-12
    # The arm falls under gravity.
    q = np.column_stack([res[n] for n in Q])
    assert np.abs(q[-1] - q[0]).max() > 0.05
    # Friction only removes energy: its power dq . tau_f is never negative, the energy never rises.
    power = sum(res[d] * res[t] for d, t in zip(DQ, TAU_F))
    assert power.min() >= 0.0 and power.max() > 0.0
    e = res["energy"]
    np.testing.assert_allclose(e, ref[:, 15], rtol=1e-12)
    assert np.diff(e).max() <= 1e-9 * abs(e[0]), np.diff(e).max()
    assert e[-1] < e[0] - 1e-3


def test_five_seconds_boom_rests_on_its_stops(plant):
    res = simulate(plant, 5.0, 1e-3)
    assert abs(res["time"][-1] - 5.0) < 1e-9
    for name in Q + DQ + ["energy"]:
        assert np.all(np.isfinite(res[name])), name
    last = res[-1]
    for i in (1, 2):  # joints 2 and 3: on their upper stops, at rest
        assert last[STOP[i]], f"joint {i + 1} not on its stop"
        assert 0.0 < last[Q[i]] - Q_MAX[i] < 1e-3
        assert abs(last[DQ[i]]) < 1e-3
    assert res["energy"][-1] < res["energy"][0] - 100.0
    # Same sources, same build: bit-identical. The swinging wrist amplifies any rounding
    # difference (e.g. dist/ packaged before a change of model/ that the reference picks up).
    np.testing.assert_allclose(states(res)[-1], reference(5.0, 1e-3)[-1, 1:15], rtol=0, atol=1e-6)


def test_communication_steps_agree(plant):
    finals = {h: states(simulate(plant, 0.6, h, output=Q + DQ))[-1] for h in (1e-3, 5e-3, 20e-3)}
    for h in (5e-3, 20e-3):
        d = np.abs(finals[h] - finals[1e-3]).max()
        print(f"{h * 1e3:g} ms vs 1 ms after 0.6 s: {d:.3e}")
        assert d <= 1e-12  # h_max = 1 ms (h_contact = 0.5 ms at a stop) divides every step: the same RKN4 sub-steps


def test_cylinder_force_input_moves_the_arm_like_the_joint_torque(plant):
    probe = simulate_fmu(plant, stop_time=1e-3, step_size=1e-3, output=["cyl3.arm"])
    arm = probe["cyl3.arm"][0]
    out = ["ddq[3]"] + Q
    a = simulate(plant, 0.01, 1e-3, start_values={"tau[3]": 2000.0}, output=out)
    b = simulate(plant, 0.01, 1e-3, start_values={"cyl3.F": 2000.0 / arm}, output=out)
    assert abs(a["ddq[3]"][0] - b["ddq[3]"][0]) <= 1e-12 * abs(a["ddq[3]"][0])
    # Over 10 ms the arm moves, so F dL/dq drifts from 2000 N m by a little only.
    assert np.abs(states_q(a) - states_q(b)).max() < 1e-6


def states_q(res) -> np.ndarray:
    return np.column_stack([res[n] for n in Q])


def test_derivatives_through_fmpy(plant):
    """fmpy's FMU2Slave wrappers of the three derivative calls: d ddq / d tau[j] against a central
    difference of ddq (relative 1e-6), q' = dq and dq' = ddq exactly, and a torque ramp set by
    setRealInputDerivatives changes the step."""
    md = read_model_description(plant)
    assert md.coSimulation.providesDirectionalDerivative and md.coSimulation.canInterpolateInputs
    assert md.coSimulation.maxOutputDerivativeOrder == 1
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(plant)
    try:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t = 0.0
        for _ in range(20):
            fmu.doStep(t, 1e-3)
            t += 1e-3
        ddq = [vr[f"ddq[{i}]"] for i in range(1, N + 1)]
        tau = [vr[f"tau[{i}]"] for i in range(1, N + 1)]
        for j in range(N):
            exact = np.array(fmu.getDirectionalDerivative(ddq, [tau[j]], [1.0]))
            h = 1e-2
            fmu.setReal([tau[j]], [h])
            plus = np.array(fmu.getReal(ddq))
            fmu.setReal([tau[j]], [-h])
            minus = np.array(fmu.getReal(ddq))
            fmu.setReal([tau[j]], [0.0])
            fd = (plus - minus) / (2 * h)
            assert np.abs(exact - fd).max() <= 1e-6 * np.abs(exact).max(), (j, exact, fd)
        q, dq = [vr[n] for n in Q], [vr[n] for n in DQ]
        assert fmu.getRealOutputDerivatives(q, [1] * N) == fmu.getReal(dq)
        assert fmu.getRealOutputDerivatives(dq, [1] * N) == fmu.getReal(ddq)
        state = fmu.getFMUstate()
        fmu.doStep(t, 1e-2)
        held = fmu.getReal(q)
        fmu.setFMUstate(state)
        fmu.setRealInputDerivatives([tau[1]], [1], [1e5])
        fmu.doStep(t, 1e-2)
        assert fmu.getReal(q)[1] > held[1], "a rising torque on joint 2 lifts it further"
        fmu.freeFMUstate(state)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
