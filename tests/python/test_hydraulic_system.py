"""Issue 18: hydraulic_circuit.fmu (pythonfmu) with the plant and the controller FMUs, in our fmpy
master and in libcosim, on the paper scenario.

    bash tools/hydraulic_circuit/build.sh && target/release/hydroarm ssp --dir dist
    tests/.venv/bin/pytest tests/python/test_hydraulic_system.py -q
"""
from __future__ import annotations

import importlib.util
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402
import hydraulic_system as hs  # noqa: E402


def _physics_module():
    """tools/hydraulic_circuit/hydroarm_hydraulics.py under another module name: the circuit FMU
    imports its own copy (from its resources/) by the plain name in this same process."""
    path = pathlib.Path(__file__).resolve().parents[2] / "tools" / "hydraulic_circuit" / "hydroarm_hydraulics.py"
    spec = importlib.util.spec_from_file_location("hydraulics_under_test", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is made
    spec.loader.exec_module(module)
    return module


hy = _physics_module()

_runs: dict = {}


def circuit_fmu() -> pathlib.Path:
    p = cosim.dist_dir() / f"{hs.CIRCUIT}.fmu"
    if not p.exists():
        pytest.fail(f"{p} missing (bash tools/hydraulic_circuit/build.sh)")
    return p


def coupled(method: str, schedule: str = "gauss_seidel", scenario: str = "nominal") -> hs.HydRun:
    key = (method, schedule, scenario)
    if key not in _runs:
        circuit_fmu()
        if schedule == "libcosim":
            _runs[key] = hs.run_libcosim(method, scenario)
        else:
            _runs[key] = hs.run(method, scenario, schedule=schedule)
    return _runs[key]


# ------------------------------------------------------------------- the circuit alone (no FMU)
def cylinder(geometry: dict | None = None, **fluid) -> hy.Cylinder:
    g = {**vars(hy.DEFAULT_GEOMETRY[1]), **(geometry or {})}
    return hy.Cylinder(hy.Geometry(**g), hy.Fluid(**fluid))


def test_edge_flow_is_turbulent_above_the_transition_and_continuous_at_it():
    k, x, lam = 3e-4, 5e-4, 0.5e6
    assert hy.edge_flow(k, x, 4e6, lam) == pytest.approx(k * x * math.sqrt(4e6), rel=1e-15)
    assert hy.edge_flow(k, x, -4e6, lam) == -hy.edge_flow(k, x, 4e6, lam)
    assert hy.edge_flow(k, x, lam * (1 - 1e-12), lam) == pytest.approx(hy.edge_flow(k, x, lam, lam), rel=1e-9)
    assert hy.edge_flow(k, x, 0.0, lam) == 0.0 and hy.edge_flow(k, 0.0, 4e6, lam) == 0.0


def test_equilibrium_holds_the_force_at_rest():
    c = cylinder(c_leak=0.0)
    c.equilibrium(-11e3)
    f = c.f
    assert c.force() == pytest.approx(-11e3, rel=1e-12)
    assert f.p_t < c.pa < f.p_s and f.p_t < c.pb < f.p_s
    pa, pb = c.pa, c.pb
    c.advance(c.g.l_min + 0.1, 0.0, -11e3, 1e-3, 2e-4)
    # Spool centred, piston at rest, demand met: nothing moves (but rounding in F_d - F).
    assert c.pa == pytest.approx(pa, rel=1e-12) and c.pb == pytest.approx(pb, rel=1e-12)
    assert abs(c.xv) < 1e-15


def test_blocked_piston_and_open_valve_stay_between_tank_and_supply_and_saturate_the_spool():
    c = cylinder()
    c.equilibrium(0.0)
    sat = 0.0
    for _ in range(300):  # 0.3 s, demand far above reach
        c.advance(c.g.l_min + 0.1, 0.0, 1e7, 1e-3, 2e-4)
        assert c.f.p_cav <= min(c.pa, c.pb) and max(c.pa, c.pb) <= c.f.p_s
        sat += c.saturated * 1e-3
    # The leakage A -> B (C_L p_s) through the open edges keeps both a few kPa off the rails.
    assert c.pa == pytest.approx(c.f.p_s, abs=0.02e6) and c.pb == pytest.approx(c.f.p_t, abs=0.02e6)
    assert c.xv == pytest.approx(c.g.x_max, rel=1e-9)
    assert sat == pytest.approx(0.3, rel=1e-9), "the command stays beyond x_max all along"


def test_sub_steps_shrink_at_a_stroke_end_and_keep_rk4_accurate():
    """Piston fully retracted (chamber A only its 0.1 L dead volume), valve driven to full
    opening and back, 1 ms steps asked as single sub-steps: the stiffness bound (beta / V times
    the open edges' laminar conductance, 17e3 1/s here) asks for 7 sub-steps, and the pressures
    follow a 10 us-sub-step reference to 0.01 MPa (a single RK4 step is outside RK4's stability
    interval there: 1.9 MPa off, measured)."""

    def run(h_max: float) -> np.ndarray:
        c = cylinder()
        c.equilibrium(0.0)
        out = []
        for k in range(100):
            c.advance(c.g.l_min, 0.0, (-1) ** (k // 20) * 1e7, 1e-3, h_max)
            out.append((c.pa, c.pb))
        return np.array(out)

    assert cylinder().stiffness(0.0, 0.0) * 1e-3 > 2.785
    err = np.max(np.abs(run(1e-3) - run(1e-5)))
    assert err < 0.01e6, f"{err / 1e6:.3f} MPa off the reference"


def test_cavitation_clamps_and_relief_limits_the_chamber_pressures():
    """The piston driven out at 0.05 m/s against a blocked valve (spool travel 0): chamber B is
    compressed up to the relief valves, chamber A is emptied down to the vapour pressure, never
    below."""
    c = cylinder({"x_max": 0.0})
    c.equilibrium(0.0)
    peak = 0.0
    x0 = c.g.l_min + 0.05
    for k in range(3000):
        c.advance(x0 + 0.05 * k * 1e-3, 0.05, 0.0, 1e-3, 2e-4)
        assert min(c.pa, c.pb) >= c.f.p_cav
        peak = max(peak, c.peak_p)
    assert c.pa == c.f.p_cav, "chamber A cavitates"
    # Relief flow k_relief (p - p_cr) = A_B v at 0.05 m/s: p_cr + A_B v / k_relief
    limit = c.f.p_cr + c.a_b * 0.05 / c.f.k_relief
    assert c.pb == pytest.approx(limit, rel=1e-3) and peak <= limit * (1 + 1e-6)


# ------------------------------------------------------------------------------- the FMU itself
def test_circuit_fmu_validates_with_fmpy_and_fmutool_and_is_pythonfmus():
    p = circuit_fmu()
    assert validate_fmu(str(p)) == []
    exe = shutil.which("fmutool", path=os.path.dirname(sys.executable)) or shutil.which("fmutool")
    assert exe, "fmutool (fmu-manipulation-toolbox) not installed"
    r = subprocess.run([exe, "-input", str(p), "-check"], capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert not [line for line in out.splitlines() if line.startswith(("ERROR", "WARNING", "CRITICAL"))], out
    assert "seems to be compliant with FMI-2.0" in out and "No semantic error against the FMI-2" in out, out
    md = read_model_description(str(p))
    assert md.generationTool.startswith("PythonFMU"), md.generationTool
    names = {v.name: v for v in md.modelVariables}
    for j in hs.JOINTS:
        for x in ("L", "v", "F_demand"):
            assert names[f"cyl{j}.{x}"].causality == "input"
        for x in hs.CIRCUIT_OUT:
            assert names[f"cyl{j}.{x}"].causality == "output"


# ---------------------------------------------------------- coupled with the plant and controller
def check_physical(r: hs.HydRun) -> None:
    f = hy.Fluid()
    for p in ("pA", "pB"):
        assert np.all(r.circuit[p] > 0.0), f"{p} not positive"
    assert np.max(r.circuit["p_peak"]) <= f.p_cr, "a chamber pressure above the relief valves' cracking pressure"
    assert np.all(np.abs(r.circuit["x_spool"]) <= max(g.x_max for g in hy.DEFAULT_GEOMETRY))
    # The plant's cylN.F over each step is the circuit's force at its start, every step.
    np.testing.assert_array_equal(r.f_plant[:-1], r.circuit["F"][:-1])


@pytest.mark.parametrize("method", cosim.METHODS)
def test_paper_scenario_on_hydraulics_every_method(method, capsys):
    r = coupled(method)
    check_physical(r)
    s = r.summary()
    with capsys.disabled():
        print(f"\nhydraulic {method}: CE {s['ce']:.6f} EC {s['ec']:.4e} peak p {s['peak_pressure_MPa']:.2f} MPa "
              f"saturation {s['valve_saturation_s']:.3f} s wall {s['wall_s']:.1f} s")
    (cosim.out_dir() / f"hydraulic_{method}_nominal.json").write_text(json.dumps(s, indent=1))
    # The cylinders deliver what the controller asks: RMS force error within 5 % of the peak
    # demand per cylinder, and the arm follows the trajectory on every joint.
    peak_demand = np.max(np.abs(r.f_demand), axis=0)
    assert np.all(np.array(s["rms_force_error_N"]) < 0.05 * peak_demand), s["rms_force_error_N"]
    assert np.all(np.abs(r.e) < 0.05), "a joint more than 0.05 rad off the trajectory"
    torque = cosim.run(method, "nominal")
    assert r.metrics.ce < 2.0 * torque.metrics.ce, f"CE {r.metrics.ce} vs torque-driven {torque.metrics.ce}"


def test_libcosim_and_the_fmpy_master_agree_on_the_paper_scenario():
    """libcosim (from dist/hydroarm_hydraulic.ssp) and our fmpy master on libcosim's Jacobi
    schedule, at 1 ms: the same CE and EC within 1e-6 relative and the same trajectory (both
    hand the FMUs the same communication points: they agree to the bit)."""
    a = coupled("afsmc", "libcosim")
    b = coupled("afsmc", "jacobi")
    assert a.metrics.samples == b.metrics.samples == 1388
    assert a.metrics.ce == pytest.approx(b.metrics.ce, rel=1e-6)
    assert a.metrics.ec == pytest.approx(b.metrics.ec, rel=1e-6)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-9)
    check_physical(a)
    # The plant's cylN.F observed in libcosim is the circuit's force of the step before: every step.
