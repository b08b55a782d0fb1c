"""The ME + CS variant of the co-simulation master (``cosim.py``): the plant FMU instantiated
as Model Exchange and integrated here, the controller FMU stepped as Co-Simulation.

The plant's states x = (q, dq) (14) are integrated with the classical fourth-order
Runge-Kutta method, ``substeps`` equal steps per communication step, the controller's torque
held over the step (as the CS plant holds it). Each right-hand side evaluation is
fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives; each accepted step ends with the
accepted time and states set and fmi2CompletedIntegratorStep. The loop is ``cosim.run``'s:

    for k = 0..n, t_k = k h:
        1. plant q, dq (the states) and tau_f (fmi2GetReal) at t_k
        2. controller setReal (q, dq), getReal (tau, ...), record sample k; stop if k == n
        3. plant setReal (tau, held), RK4 from t_k to t_k + h; controller doStep(t_k, h)

Command line: ``python tests/python/cosim_me.py --method afsmc --step 1e-3 --substeps 2``.
"""
from __future__ import annotations

import ctypes
import pathlib
import sys
import tempfile
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, fmi2True

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402

N = cosim.N
NX = 2 * N


class MePlant:
    """The plant FMU as Model Exchange, in continuous-time mode after initialisation."""

    def __init__(self, path: pathlib.Path, instance: str, stop_time: float, params: dict | None = None):
        self.md = read_model_description(str(path), validate=False)
        assert self.md.modelExchange is not None, f"{path.name} has no ModelExchange interface"
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Model(
            guid=self.md.guid,
            unzipDirectory=extract(str(path), tempfile.mkdtemp(prefix="cosim_me_")),
            modelIdentifier=self.md.modelExchange.modelIdentifier,
            instanceName=instance,
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        for name, value in (params or {}).items():
            v = self.vars[name]
            if v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        # The initial event: no discrete state here, one call suffices (but loop as the standard says).
        while self.fmu.newDiscreteStates()[0]:
            pass
        self.fmu.enterContinuousTimeMode()
        self.x, self.x_np = cosim.real_buffer(NX)
        self.dx, self.dx_np = cosim.real_buffer(NX)
        self.fmu.getContinuousStates(self.x, NX)
        self.c = self.fmu.component
        self._set_time, self._set_x, self._get_dx = (
            self.fmu.fmi2SetTime,
            self.fmu.fmi2SetContinuousStates,
            self.fmu.fmi2GetDerivatives,
        )

    def vrs(self, names) -> ctypes.Array:
        names = list(names)
        return (cosim.fmi2ValueReference * len(names))(*[self.vars[n].valueReference for n in names])

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        """der(x) at (t, x), the inputs as last set."""
        self.x_np[:] = x
        self._set_time(self.c, t)
        self._set_x(self.c, self.x, NX)
        self._get_dx(self.c, self.dx, NX)
        return self.dx_np.copy()

    def rk4(self, t: float, h: float, substeps: int) -> None:
        """Integrate the states from t to t + h in ``substeps`` RK4 steps, each completed."""
        x = self.x_np.copy()
        dt = h / substeps
        for j in range(substeps):
            t0 = t + j * dt
            k1 = self.derivatives(t0, x)
            k2 = self.derivatives(t0 + dt / 2, x + dt / 2 * k1)
            k3 = self.derivatives(t0 + dt / 2, x + dt / 2 * k2)
            k4 = self.derivatives(t0 + dt, x + dt * k3)
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            self.x_np[:] = x
            self._set_time(self.c, t + (j + 1) * h / substeps)
            self._set_x(self.c, self.x, NX)
            self.fmu.completedIntegratorStep(fmi2True)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def run_me(method: str = "afsmc", step: float = 1e-3, substeps: int = 2, stop_time: float | None = None) -> cosim.Run:
    """The nominal paper scenario with the ME plant (RK4, ``substeps`` per step of ``step`` s)
    and the CS controller; the record and metrics as ``cosim.run``'s."""
    t_end = cosim.trajectory_duration() if stop_time is None else float(stop_time)
    n = round(t_end / step)
    plant = MePlant(cosim.fmu_path("hydroarm_plant"), "plant_me", t_end)
    ctrl = cosim.Slave(cosim.fmu_path("hydroarm_controller"), "controller")
    try:
        ctrl.fmu.setupExperiment(startTime=0.0, stopTime=t_end)
        ctrl.set("method", method)
        ctrl.fmu.enterInitializationMode()
        ctrl.fmu.exitInitializationMode()
        joint = [f"[{i + 1}]" for i in range(N)]
        c_in_vr = ctrl.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint])
        c_out_vr = ctrl.vrs([f"{g}{j}" for g in cosim.CONTROLLER_GROUPS for j in joint] + list(cosim.CYL_NAMES))
        tau_f_vr = plant.vrs([f"tau_f{j}" for j in joint])
        tau_vr = plant.vrs([f"tau{j}" for j in joint])
        n_u = len(c_out_vr)
        u, u_np = cosim.real_buffer(n_u)
        tau_f, tau_f_np = cosim.real_buffer(N)
        rec = np.empty((n + 1, 3 * N + n_u))
        t0 = time.perf_counter()
        for k in range(n + 1):
            t = k * step
            plant.fmu.fmi2GetReal(plant.c, tau_f_vr, N, tau_f)
            ctrl.fmu.fmi2SetReal(ctrl.c, c_in_vr, NX, plant.x)
            ctrl.fmu.fmi2GetReal(ctrl.c, c_out_vr, n_u, u)
            rec[k, :NX] = plant.x_np
            rec[k, NX : 3 * N] = tau_f_np
            rec[k, 3 * N :] = u_np
            if k == n:
                break
            plant.fmu.fmi2SetReal(plant.c, tau_vr, N, u)  # tau: the first 7 controller outputs
            plant.rk4(t, step, substeps)
            ctrl.fmu.fmi2DoStep(ctrl.c, t, step, fmi2True)
        wall = time.perf_counter() - t0
    finally:
        plant.close()
        ctrl.close()
    tt = np.arange(n + 1) * step
    groups = cosim.PLANT_GROUPS + cosim.CONTROLLER_GROUPS
    series = {g: rec[:, N * i : N * (i + 1)] for i, g in enumerate(groups)}
    series["cyl_F"] = rec[:, N * len(groups) :]
    metrics = cosim.paper_metrics(tt, series["e"], series["tau"], step, t_end)
    return cosim.Run(method, "nominal", step, t_end, tt, series, np.zeros((n + 1, N)), metrics, wall, n)


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="afsmc", choices=cosim.METHODS)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--substeps", type=int, default=2)
    a = ap.parse_args(argv)
    r = run_me(a.method, a.step, a.substeps)
    print(f"{a.method} ME plant: CE = {r.metrics.ce:.9g} rad, EC = {r.metrics.ec:.9g} N m, {r.wall_s:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
