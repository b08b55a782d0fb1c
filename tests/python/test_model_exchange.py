"""The plant FMU as Model Exchange (issue 17, item 1) against its Co-Simulation interface, and
its end stops under a strict master (item 6).

- fmpy's CVode on the ME plant gives the CS plant's trajectory (the CS plant's RKN4 with small
  steps is the reference): held at waypoint 1 by its gravity torque, and falling onto the end
  stops with zero input;
- the paper scenario with the ME plant (RK4 here, ``cosim_me.py``) and the CS controller gives
  the CS-coupled CE and EC;
- with zero input for 5 s every doStep is fmi2OK (a master that stops at the first status
  above fmi2OK runs through); ``stop_warning`` makes the entry steps fmi2Warning.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2OK, fmi2True, fmi2Warning

import cosim
import cosim_me

N = cosim.N
Q = [f"q[{i}]" for i in range(1, N + 1)]
STOPS = [f"stop_active[{i}]" for i in range(1, N + 1)]


@pytest.fixture(scope="module")
def plant_fmu() -> str:
    return str(cosim.fmu_path("hydroarm_plant"))


def columns(res, names) -> np.ndarray:
    return np.column_stack([np.asarray(res[n], dtype=float) for n in names])


def me_run(path: str, start_values: dict, stop_time: float = 5.0) -> np.ndarray:
    # Output every 1 ms: CVode's 500 steps per output interval are not enough in a contact
    # at 10 ms; the tolerance tight (absolute = relative * nominal 1).
    res = simulate_fmu(path, fmi_type="ModelExchange", stop_time=stop_time, output_interval=1e-3,
                       relative_tolerance=1e-10, start_values=start_values, output=Q + STOPS)
    return columns(res, Q + STOPS)


def cs_run(path: str, start_values: dict, h: float, stop_time: float = 5.0) -> np.ndarray:
    sv = {"h_max": h, "h_contact": h, **start_values}
    res = simulate_fmu(path, fmi_type="CoSimulation", stop_time=stop_time, step_size=1e-3, output_interval=1e-3,
                       start_values=sv, output=Q + STOPS)
    return columns(res, Q + STOPS)


def gravity_torque(path: str) -> np.ndarray:
    """G(q0) at waypoint 1 from the plant itself: ddq = D^-1 (tau - G) at rest is affine in tau,
    so its columns give D^-1 and tau = G makes ddq zero."""
    s = cosim.Slave(pathlib.Path(path), "gravity")
    try:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        ddq_vr = [s.vr(f"ddq[{i}]") for i in range(1, N + 1)]
        tau_vr = [s.vr(f"tau[{i}]") for i in range(1, N + 1)]
        s.fmu.setReal(tau_vr, [0.0] * N)
        a0 = np.array(s.fmu.getReal(ddq_vr))
        d_inv = np.empty((N, N))
        for j in range(N):
            e = np.zeros(N)
            e[j] = 100.0
            s.fmu.setReal(tau_vr, list(e))
            d_inv[:, j] = (np.array(s.fmu.getReal(ddq_vr)) - a0) / 100.0
        g = -np.linalg.solve(d_inv, a0)
        s.fmu.setReal(tau_vr, list(g))
        residual = np.abs(s.fmu.getReal(ddq_vr)).max()
        assert residual < 1e-9, f"ddq at tau = G: {residual}"
        return g
    finally:
        s.close()


def test_me_holds_waypoint_1_like_cs_under_its_gravity_torque(plant_fmu):
    g = gravity_torque(plant_fmu)
    sv = {f"tau[{i + 1}]": float(g[i]) for i in range(N)}
    me = me_run(plant_fmu, sv)
    cs = cs_run(plant_fmu, sv, 1e-4)
    d = np.abs(me[:, :N] - cs[:, :N]).max()
    drift = np.abs(me[:, :N] - me[0, :N]).max()
    print(f"gravity hold, 5 s: |ME - CS| <= {d:.3e} rad, drift from q0 {drift:.3e} rad")
    assert d < 1e-6
    assert drift < 1e-6


def test_me_falls_onto_the_stops_like_cs(plant_fmu):
    """Zero input for 5 s. Up to the first contact (0.45 s) ME and CS agree to 5e-9 rad; after
    it the stops' torque is only continuous (a kink where q crosses the stop, the unilateral
    clip), so the fixed-step RKN4 converges at first order there while CVode's error control
    resolves each kink, and the wrist's chaotic swing amplifies the difference: measured
    1.6e-3 rad at 5 s with h = 25 us (4.0e-3 between 100 us and 25 us), the boom (joints 2, 3)
    resting on its stops to 1.5e-5 rad."""
    me = me_run(plant_fmu, {})
    cs = cs_run(plant_fmu, {}, 2.5e-5)
    first = int(np.argmax(me[:, N:].any(axis=1)))
    assert 400 < first < 500, first  # joint 2's upper stop at 0.45 s
    assert cs[first, N:].any()
    d = np.abs(me[:, :N] - cs[:, :N])
    print(f"zero input: before the first contact (t < {first} ms) {d[:first].max():.3e} rad; "
          f"over 5 s per joint {np.array2string(d.max(axis=0), precision=2)} rad")
    assert d[:first].max() < 1e-6
    assert d[:, 1:3].max() < 1e-4
    assert d.max() < 5e-3
    # Both rest the boom on its upper stops.
    assert me[-1, N + 1] and me[-1, N + 2] and cs[-1, N + 1] and cs[-1, N + 2]


def test_me_plant_with_cs_controller_gives_the_paper_ce():
    cs = cosim.run("afsmc", "nominal", 1e-3)
    me = cosim_me.run_me("afsmc", 1e-3, substeps=1)
    rel_ce = abs(me.metrics.ce / cs.metrics.ce - 1.0)
    rel_ec = abs(me.metrics.ec / cs.metrics.ec - 1.0)
    print(f"CE: CS {cs.metrics.ce:.12g}, ME {me.metrics.ce:.12g} rad (rel {rel_ce:.1e}); EC rel {rel_ec:.1e}")
    assert rel_ce < 1e-4 and rel_ec < 1e-4
    np.testing.assert_allclose(me.q, cs.q, rtol=0, atol=1e-6)


def strict_steps(path: str, params: dict, seconds: float = 5.0, h: float = 1e-3) -> list[int]:
    """A master that stops at the first status above fmi2OK: the statuses until then."""
    s = cosim.Slave(pathlib.Path(path), "strict")
    statuses = []
    try:
        s.fmu.setupExperiment(startTime=0.0)
        for k, v in params.items():
            s.set(k, v)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        for k in range(round(seconds / h)):
            st = s.fmu.fmi2DoStep(s.c, k * h, h, fmi2True)
            statuses.append(st)
            if st != fmi2OK:
                break
    finally:
        s.close()
    return statuses


def test_strict_master_runs_through_the_end_stops(plant_fmu):
    st = strict_steps(plant_fmu, {})
    assert len(st) == 5000 and set(st) == {fmi2OK}
    # With stop_warning the first entry (joint 2, 0.45 s) stops it.
    st = strict_steps(plant_fmu, {"stop_warning": True})
    assert st[-1] == fmi2Warning and 400 < len(st) < 500, (len(st), st[-1])
