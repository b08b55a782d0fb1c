"""Issue 6 item 5: the valve-controlled cylinder of ``hydraulic_circuit.py`` coupled with the
plant FMU (and the controller FMU for the other joints and the force demand).

    tests/.venv/bin/pytest tests/python/test_hydraulic_circuit.py -q
"""
from __future__ import annotations

import json
import pathlib
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402
import fmu_info  # noqa: E402
import hydraulic_circuit as hc  # noqa: E402

Q3_STEP = 0.05  # rad, joint 3 moved on a 1 s 7th-order segment, then held
_runs: dict = {}


def coupled(step=1e-3) -> hc.CircuitRun:
    if step not in _runs:
        for stem in ("hydroarm_plant", "hydroarm_controller"):
            if not (fmu_info.dist_dir() / f"{stem}.fmu").exists():
                pytest.fail(f"{stem}.fmu missing in {fmu_info.dist_dir()} (hydroarm package --out dist)")
        _runs[step] = hc.run_joint3_step(Q3_STEP, move_time=1.0, stop_time=3.0, step=step)
    return _runs[step]


# ------------------------------------------------------------------- the circuit alone (no FMU)
def test_valve_flow_directions_and_orifice_law():
    c = hc.Circuit()
    assert c.flows(0.0, 5e6, 5e6) == (0.0, 0.0)
    qa, qb = c.flows(0.5e-3, 5e6, 5e6)  # P -> A, B -> T
    assert qa > 0 and qb < 0
    assert qa == pytest.approx(c.cd * c.w * 0.5e-3 * np.sqrt(2 / c.rho * (c.p_s - 5e6)), rel=1e-15)
    qa, qb = c.flows(-0.5e-3, 5e6, 5e6)  # A -> T, P -> B
    assert qa < 0 and qb > 0
    # Flow reverses when the chamber is above supply (no check valve).
    assert c.flows(0.5e-3, c.p_s + 1e6, 5e6)[0] < 0


def test_equilibrium_is_at_rest_and_force_balances():
    c = hc.Circuit(c_leak=0.0)
    pa, pb = c.initial_pressures(-11e3)
    assert c.force(pa, pb) == pytest.approx(-11e3, rel=1e-12)
    # Spool centred, piston at rest, force demand met: nothing moves.
    assert c.rhs(pa, pb, 0.0, 0.1, 0.0, -11e3) == (0.0, 0.0, 0.0)


def test_blocked_cylinder_with_open_valve_stays_between_tank_and_supply():
    """Piston held (v = 0), demand far above reach: the spool opens fully, p_A rises to p_s and
    p_B falls to p_t, approaching them without overshoot (turbulent orifice, no inertia)."""
    c = hc.Circuit()
    st = [5e6, 5e6, 0.0]
    pa_hist, pb_hist = [], []
    for _ in range(400):  # 0.4 s in 1 ms steps
        c.advance(st, c.l_min + 0.1, 0.0, 1e7, 1e-3, 10)
        pa_hist.append(st[0])
        pb_hist.append(st[1])
    assert max(pa_hist) <= c.p_s and min(pb_hist) >= c.p_t
    assert st[0] == pytest.approx(c.p_s, rel=1e-3) and st[1] == pytest.approx(c.p_t, rel=0.05)
    assert abs(st[2]) <= c.x_max * (1 + 1e-12) and st[2] == pytest.approx(c.x_max, rel=1e-3)


# ---------------------------------------------------------- coupled with the plant and controller
def test_circuit_moves_and_holds_joint3_against_gravity(capsys):
    r = coupled()
    c = r.circuit
    s = hc.summary(r)
    with capsys.disabled():
        print("\nhydraulic circuit on joint 3 (fmpy, 1 ms):\n" + json.dumps(s, indent=1))
    (cosim.out_dir() / "hydraulic_circuit.json").write_text(json.dumps(s, indent=1))

    # The controller's reference is the 7th-order segment wp1 -> wp1 + 0.05 e3 in 1 s
    # (evaluated independently here), then held.
    wp = np.vstack([cosim.WAYPOINTS[0], cosim.WAYPOINTS[0]])
    wp[1, 2] += Q3_STEP
    q_ref, _, _ = cosim.reference(r.t, wp, (1.0,))
    np.testing.assert_allclose(r.q_d, q_ref, rtol=0, atol=1e-12)
    e = r.q - q_ref
    # Joint 3 moves by the step and is held there by oil pressure alone (plant tau[3] = 0).
    assert r.q[-1, 2] - r.q[0, 2] == pytest.approx(Q3_STEP, abs=1e-4)
    assert np.max(np.abs(e[:, 2])) < 1e-3, "joint 3 tracking error above 1 mrad (2 % of the step)"
    assert abs(e[-1, 2]) < 1e-4
    assert np.max(np.abs(np.delete(e, 2, axis=1))) < 1e-3, "other joints not held"
    assert abs(r.velocity[-1]) < 1e-3, "cylinder still moving at the end"
    # The cylinder carries the arm: a pulling force of several kN, tracking the demand.
    assert np.all(r.force < -5e3)
    rms_err = np.sqrt(np.mean((r.force - r.force_demand) ** 2))
    assert rms_err < 0.01 * np.mean(np.abs(r.force_demand)), f"force loop RMS error {rms_err:.0f} N"
    # Physical ranges: pressures between tank and supply, spool inside its travel, piston inside
    # its stroke, and the piston really moved (arm * 0.05 rad ~ 2 cm).
    for p in (r.pa, r.pb):
        assert np.all(p > 0.0) and np.all(p < c.p_s)
    assert np.all(np.abs(r.xv) < c.x_max)
    x = r.length - c.l_min
    assert np.all(x > 0.0) and np.all(x < c.stroke)
    assert x[-1] - x[0] == pytest.approx(Q3_STEP * np.mean(r.arm), rel=0.05)


def test_circuit_coupling_converges_with_the_communication_step():
    a, b = coupled(1e-3), coupled(0.5e-3)
    qa, qb = a.q[:, 2], b.q[::2, 2]
    assert qa.shape == qb.shape
    assert np.max(np.abs(qa - qb)) < 1e-5, f"joint 3 differs by {np.max(np.abs(qa - qb)):.2e} rad"
    assert np.max(np.abs(a.pa - b.pa[::2])) < 0.05 * (a.circuit.p_s)
