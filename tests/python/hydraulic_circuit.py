"""Issue 6 item 5: a valve-controlled cylinder written in Python, coupled with the plant FMU.

The circuit drives cylinder 3 (joint 3) of ``hydroarm_plant.fmu``: a 4/3 proportional valve
(critically centred, supply p_s, tank p_t) feeds the two chambers of a differential cylinder
(bore, rod, stroke); the valve spool is positioned by a local force loop that tracks a force
demand. The other joints (and the force demand of joint 3) come from the controller FMU, so the
arm follows the controller's reference while joint 3 is moved and held against gravity by oil
pressure alone (the plant's ``tau[3]`` input stays 0).

Signals per communication step (``HYDRAULIC.md`` has the table):

    plant cyl3.L, cyl3.v  -> circuit piston position x = L - L_min and velocity v
    plant cyl3.arm        -> (only reported: the controller already divides by it)
    controller cyl3.F     -> circuit force demand F_d (tau[3] / arm)
    circuit F = p_A A_A - p_B A_B -> plant cyl3.F (> 0 extends the cylinder)

Equations (SI units):

    valve flows, x_v > 0: Q_A = Cd w x_v sqrt(2/rho |p_s - p_A|) sign(p_s - p_A),
                          Q_B = -Cd w x_v sqrt(2/rho |p_B - p_t|) sign(p_B - p_t);
              x_v < 0: Q_A = Cd w x_v sqrt(2/rho |p_A - p_t|) sign(p_A - p_t),
                          Q_B = -Cd w x_v sqrt(2/rho |p_s - p_B|) sign(p_s - p_B);
    internal leakage     Q_L = C_L (p_A - p_B);
    chambers             V_A = V_A0 + A_A x,  V_B = V_B0 + A_B (stroke - x),
                         dp_A/dt = beta / V_A (Q_A - A_A v - Q_L),
                         dp_B/dt = beta / V_B (Q_B + A_B v + Q_L);
    spool                dx_v/dt = (x_c - x_v) / tau_v, x_c clipped to +-x_max;
    force loop           x_c = K_F (F_d - F) + A_A v / K_q(p_A)   (velocity feed-forward,
                         K_q = Cd w sqrt(2/rho dp) of the metering edge of chamber A);
    rod force            F = p_A A_A - p_B A_B.

The circuit integrates its states (p_A, p_B, x_v) with RK4 sub-steps inside each communication
step, with the plant's v held and x = x_k + v (t - t_k) (the plant holds F the same way).

Command line: ``python tests/python/hydraulic_circuit.py [--step 1e-3] [--stop-time 3]``.
"""
from __future__ import annotations

import math
import pathlib
import sys
import time
from dataclasses import dataclass, field

import numpy as np
from fmpy.fmi2 import fmi2True

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402

N = cosim.N


@dataclass
class Circuit:
    """Valve, cylinder and fluid data (SI units). Defaults: a 100/56 mm cylinder on a 16 MPa
    supply with a 1 mm-stroke proportional spool (about 60 L/min at 3.5 MPa per edge)."""

    p_s: float = 16e6  # supply pressure (Pa)
    p_t: float = 0.1e6  # tank pressure (Pa)
    beta: float = 1.2e9  # effective bulk modulus of oil + hoses (Pa)
    rho: float = 860.0  # oil density (kg/m^3)
    cd: float = 0.61  # discharge coefficient
    w: float = 0.018  # valve area gradient (m of opening width per m of spool travel)
    x_max: float = 1e-3  # spool travel (m)
    tau_v: float = 2e-3  # spool time constant (s), an 80 Hz proportional valve
    bore: float = 0.100  # piston diameter (m)
    rod: float = 0.056  # rod diameter (m)
    l_min: float = 0.68  # pin-to-pin length fully retracted (m); cyl3.L spans 0.707..0.990 m
    stroke: float = 0.34  # (m)
    v_a0: float = 2e-4  # dead volume of chamber A incl. hose (m^3)
    v_b0: float = 2e-4  # dead volume of chamber B incl. hose (m^3)
    c_leak: float = 2e-13  # internal (cross-piston) leakage (m^3/(s Pa))
    # Force loop gain (m of spool per N of force error): closed-loop force bandwidth about
    # k_f * beta * (A_A K_q / V_A + A_B K_q / V_B) ~ 1e3 rad/s, i.e. well above the controller's
    # joint-3 loop (measured: 4e-8 .. 2e-7 track joint 3 to ~1e-6 rad; 3e-8 and below let the
    # hydraulic mode ring, max |e3| 1.4e-3 rad at 3e-8, 5.1e-3 rad at 1.5e-8).
    k_f: float = 1e-7
    dp_min: float = 0.5e6  # smallest pressure drop used in the feed-forward gain (Pa)

    @property
    def a_a(self) -> float:
        """Piston-side area (m^2)."""
        return math.pi / 4.0 * self.bore**2

    @property
    def a_b(self) -> float:
        """Rod-side (annulus) area (m^2)."""
        return math.pi / 4.0 * (self.bore**2 - self.rod**2)

    def orifice(self, x: float, dp: float) -> float:
        """Turbulent orifice flow Cd w x sqrt(2/rho |dp|) sign(dp) (m^3/s) for opening x >= 0."""
        return self.cd * self.w * x * math.copysign(math.sqrt(2.0 / self.rho * abs(dp)), dp)

    def flows(self, xv: float, pa: float, pb: float) -> tuple[float, float]:
        """Valve flows into chamber A and chamber B (m^3/s) of the 4/3 valve at spool xv (m)."""
        if xv >= 0.0:
            return self.orifice(xv, self.p_s - pa), -self.orifice(xv, pb - self.p_t)
        return -self.orifice(-xv, pa - self.p_t), self.orifice(-xv, self.p_s - pb)

    def force(self, pa: float, pb: float) -> float:
        """Rod force F = p_A A_A - p_B A_B (N), > 0 extends."""
        return pa * self.a_a - pb * self.a_b

    def spool_command(self, f_d: float, pa: float, pb: float, v: float) -> float:
        """Force loop with velocity feed-forward, clipped to the spool travel (m)."""
        dp = (self.p_s - pa) if v >= 0.0 else (pa - self.p_t)
        kq = self.cd * self.w * math.sqrt(2.0 / self.rho * max(dp, self.dp_min))
        xc = self.k_f * (f_d - self.force(pa, pb)) + self.a_a * v / kq
        return min(self.x_max, max(-self.x_max, xc))

    def rhs(self, pa: float, pb: float, xv: float, x: float, v: float, f_d: float):
        """d(p_A, p_B, x_v)/dt at piston position x (m from retracted) and velocity v (m/s)."""
        qa, qb = self.flows(xv, pa, pb)
        ql = self.c_leak * (pa - pb)
        va = self.v_a0 + self.a_a * x
        vb = self.v_b0 + self.a_b * (self.stroke - x)
        dpa = self.beta / va * (qa - self.a_a * v - ql)
        dpb = self.beta / vb * (qb + self.a_b * v + ql)
        dxv = (self.spool_command(f_d, pa, pb, v) - xv) / self.tau_v
        return dpa, dpb, dxv

    def advance(self, state: list, length: float, v: float, f_d: float, h: float, substeps: int) -> None:
        """Integrate state = [p_A, p_B, x_v] over h (s) with RK4 sub-steps, v (m/s) and the force
        demand f_d (N) held, piston position moving as x = (length - l_min) + v t."""
        dt = h / substeps
        pa, pb, xv = state
        x0 = length - self.l_min
        for j in range(substeps):
            x = x0 + v * j * dt
            k1 = self.rhs(pa, pb, xv, x, v, f_d)
            k2 = self.rhs(pa + 0.5 * dt * k1[0], pb + 0.5 * dt * k1[1], xv + 0.5 * dt * k1[2], x + 0.5 * dt * v, v, f_d)
            k3 = self.rhs(pa + 0.5 * dt * k2[0], pb + 0.5 * dt * k2[1], xv + 0.5 * dt * k2[2], x + 0.5 * dt * v, v, f_d)
            k4 = self.rhs(pa + dt * k3[0], pb + dt * k3[1], xv + dt * k3[2], x + dt * v, v, f_d)
            pa += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            pb += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
            xv += dt / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        state[:] = [pa, pb, xv]

    def initial_pressures(self, f0: float, pa0: float | None = None) -> tuple[float, float]:
        """Chamber pressures that balance the rod force f0 (N) with p_A = pa0 (default 0.3 p_s)."""
        pa = 0.3 * self.p_s if pa0 is None else pa0
        return pa, (pa * self.a_a - f0) / self.a_b


@dataclass
class CircuitRun:
    step: float
    t: np.ndarray
    q: np.ndarray  # (n+1, 7) rad
    q_d: np.ndarray  # (n+1, 7) rad, the controller's reference
    pa: np.ndarray  # Pa
    pb: np.ndarray  # Pa
    xv: np.ndarray  # m
    force: np.ndarray  # circuit rod force F (N), plant input cyl3.F
    force_demand: np.ndarray  # controller cyl3.F (N)
    length: np.ndarray  # plant cyl3.L (m)
    velocity: np.ndarray  # plant cyl3.v (m/s)
    arm: np.ndarray  # plant cyl3.arm (m)
    circuit: Circuit
    q3_step: float
    wall_s: float
    extra: dict = field(default_factory=dict)


def run_joint3_step(
    q3_step: float = 0.05,
    move_time: float = 1.0,
    stop_time: float = 3.0,
    step: float = 1e-3,
    substeps: int = 10,
    circuit: Circuit | None = None,
    method: str = "afsmc",
    controller_params: dict | None = None,
) -> CircuitRun:
    """Joint 3 moves by ``q3_step`` (rad) from waypoint 1 in ``move_time`` (s) on a 7th-order
    segment (the controller's reference: n_seg = 1, wp[2] = wp[1] + q3_step e3) and is held
    there; every other joint holds waypoint 1. The controller FMU's torques drive joints 1, 2,
    4..7; its cyl3.F is the circuit's force demand; the circuit's force drives plant cyl3.F."""
    c = circuit or Circuit()
    wp1 = cosim.WAYPOINTS[0]
    cp = {"method": method, "n_seg": 1, "t_seg[1]": move_time}
    for i in range(N):
        cp[f"wp[1].q[{i + 1}]"] = wp1[i]
        cp[f"wp[2].q[{i + 1}]"] = wp1[i] + (q3_step if i == 2 else 0.0)
    cp.update(controller_params or {})
    n = round(stop_time / step)
    plant = cosim.Slave(cosim.fmu_path("hydroarm_plant"), "plant")
    ctrl = cosim.Slave(cosim.fmu_path("hydroarm_controller"), "controller")
    try:
        for s, params in ((plant, {}), (ctrl, cp)):
            s.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
            for k, v in params.items():
                s.set(k, v)
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()
        joint = [f"[{i + 1}]" for i in range(N)]
        y_names = [f"q{j}" for j in joint] + [f"dq{j}" for j in joint] + ["cyl3.L", "cyl3.v", "cyl3.arm"]
        p_out_vr = plant.vrs(y_names)
        c_in_vr = ctrl.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint])
        c_out_vr = ctrl.vrs([f"tau{j}" for j in joint] + ["cyl3.F"] + [f"q_d{j}" for j in joint])
        p_in_vr = plant.vrs([f"tau{j}" for j in joint] + ["cyl3.F"])
        y, y_np = cosim.real_buffer(len(p_out_vr))
        u, u_np = cosim.real_buffer(len(c_out_vr))
        p_in, p_in_np = cosim.real_buffer(len(p_in_vr))
        pf, cf, pc, cc = plant.fmu, ctrl.fmu, plant.c, ctrl.c
        ny, nu, nin = len(p_out_vr), len(c_out_vr), len(p_in_vr)

        rec = np.empty((n + 1, ny + 2 * N + 1 + 4))
        state = None
        t0 = time.perf_counter()
        for k in range(n + 1):
            t = k * step
            pf.fmi2GetReal(pc, p_out_vr, ny, y)
            cf.fmi2SetReal(cc, c_in_vr, 2 * N, y)
            cf.fmi2GetReal(cc, c_out_vr, nu, u)
            length, v = y_np[2 * N], y_np[2 * N + 1]
            f_d = u_np[N]
            if state is None:
                # Start in equilibrium with the controller's first force demand, spool centred.
                state = [*c.initial_pressures(f_d), 0.0]
            f = c.force(state[0], state[1])
            rec[k, : ny] = y_np
            rec[k, ny : ny + N] = u_np[:N]
            rec[k, ny + N] = f_d
            rec[k, ny + N + 1 : ny + 2 * N + 1] = u_np[N + 1 :]
            rec[k, ny + 2 * N + 1 :] = (state[0], state[1], state[2], f)
            if k == n:
                break
            p_in_np[:N] = u_np[:N]
            p_in_np[2] = 0.0  # joint 3 is driven by the cylinder only
            p_in_np[N] = f
            pf.fmi2SetReal(pc, p_in_vr, nin, p_in)
            pf.fmi2DoStep(pc, t, step, fmi2True)
            cf.fmi2DoStep(cc, t, step, fmi2True)
            c.advance(state, length, v, f_d, step, substeps)
        wall = time.perf_counter() - t0
    finally:
        plant.close()
        ctrl.close()
    o = ny + 2 * N + 1
    return CircuitRun(
        step=step,
        t=np.arange(n + 1) * step,
        q=rec[:, :N],
        q_d=rec[:, ny + N + 1 : o],
        pa=rec[:, o],
        pb=rec[:, o + 1],
        xv=rec[:, o + 2],
        force=rec[:, o + 3],
        force_demand=rec[:, ny + N],
        length=rec[:, 2 * N],
        velocity=rec[:, 2 * N + 1],
        arm=rec[:, 2 * N + 2],
        circuit=c,
        q3_step=q3_step,
        wall_s=wall,
    )


def summary(r: CircuitRun) -> dict:
    e = r.q - r.q_d
    q3_0 = cosim.WAYPOINTS[0][2]
    return {
        "step_s": r.step,
        "steps": len(r.t) - 1,
        "wall_s": r.wall_s,
        "q3_final_rad": float(r.q[-1, 2]),
        "q3_target_rad": q3_0 + r.q3_step,
        "max_abs_e3_rad": float(np.max(np.abs(e[:, 2]))),
        "final_abs_e3_rad": float(abs(e[-1, 2])),
        "max_abs_e_other_rad": float(np.max(np.abs(np.delete(e, 2, axis=1)))),
        "p_a_range_MPa": [float(r.pa.min() / 1e6), float(r.pa.max() / 1e6)],
        "p_b_range_MPa": [float(r.pb.min() / 1e6), float(r.pb.max() / 1e6)],
        "max_abs_spool_mm": float(np.max(np.abs(r.xv)) * 1e3),
        "piston_x_range_m": [float(r.length.min() - r.circuit.l_min), float(r.length.max() - r.circuit.l_min)],
        "force_range_kN": [float(r.force.min() / 1e3), float(r.force.max() / 1e3)],
        "rms_force_error_N": float(np.sqrt(np.mean((r.force - r.force_demand) ** 2))),
        "max_abs_cyl_velocity_m_s": float(np.max(np.abs(r.velocity))),
    }


def main(argv=None) -> int:
    import argparse
    import json

    ap = argparse.ArgumentParser(description="joint 3 of the plant FMU on a valve-controlled cylinder")
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--stop-time", type=float, default=3.0)
    ap.add_argument("--q3-step", type=float, default=0.05)
    ap.add_argument("--substeps", type=int, default=10)
    a = ap.parse_args(argv)
    r = run_joint3_step(a.q3_step, stop_time=a.stop_time, step=a.step, substeps=a.substeps)
    print(json.dumps(summary(r), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
