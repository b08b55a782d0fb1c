"""hydraulic_circuit.fmu: the valve-controlled cylinders of joints 2..6, an FMI 2.0 co-simulation
FMU built by pythonfmu (not by this project's fmi-export): ``tools/hydraulic_circuit/build.sh``.

The FMU imports this file and ``hydroarm_hydraulics.py`` by module name inside the host's Python
process, so both carry names no host module has (a plain ``hydraulic_circuit`` collided with
tests/python/hydraulic_circuit.py in the same pytest process).

Interface per cylinder N = 2..6 (the physics and the force controller: ``hydroarm_hydraulics.py``):

    inputs      cylN.L (m), cylN.v (m/s)        from the plant's cylN.L, cylN.v
                cylN.F_demand (N)               from the controller's cylN.F
    outputs     cylN.F (N)                      rod force, to the plant's cylN.F
                cylN.pA, cylN.pB (Pa)           chamber pressures
                cylN.x_spool (m)                spool position
                cylN.x_cmd (m)                  force controller's spool command before saturation
                cylN.p_peak (Pa)                highest chamber pressure over the last step's sub-steps
                cylN.sat (1)                    fraction of the last step's sub-steps with |x_cmd| > x_max
    parameters  p_s, p_t, p_cr, beta, omega_F, h_max (global); cylN.bore, cylN.rod, cylN.stroke,
                cylN.L_min, cylN.w, cylN.x_max

The outputs are functions of the states only (no direct feedthrough of the inputs), so the
plant -> circuit -> plant loop has no algebraic loop. At exitInitializationMode the chambers
start in static balance with the cylN.F_demand present then (spool centred), so a master must
set the circuit's inputs in initialization mode (fmpy harness and libcosim both do).
"""
from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real

import hydroarm_hydraulics as hy

JOINTS = (2, 3, 4, 5, 6)
_GEOMETRY_PARAMS = (
    ("bore", "piston diameter (m)"),
    ("rod", "rod diameter (m)"),
    ("stroke", "stroke (m)"),
    ("l_min", "pin-to-pin length fully retracted (m)"),
    ("w", "valve area gradient (m)"),
    ("x_max", "spool travel (m)"),
)


class HydraulicCircuit(Fmi2Slave):
    author = "hydroarm"
    description = (
        "Valve-controlled differential cylinders of joints 2..6 of the hydroarm manipulator: 16 MPa supply, "
        "proportional 4/3 valves with first-order spools and a force controller each, turbulent orifices, "
        "chamber compliance, leakage, port relief valves, cavitation clamp; RK4 sub-steps <= h_max"
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.modelName = "hydraulic_circuit"
        self.fluid = hy.Fluid()
        self.h_max = 2e-4
        self.cyl = [hy.Cylinder(hy.Geometry(**vars(g)), self.fluid) for g in hy.DEFAULT_GEOMETRY]
        self.inputs = [[g.l_min + 0.5 * g.stroke, 0.0, 0.0] for g in hy.DEFAULT_GEOMETRY]  # L, v, F_d

        def par(name, obj, attr, desc):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.parameter,
                    variability=Fmi2Variability.fixed,
                    description=desc,
                    getter=lambda: getattr(obj, attr),
                    setter=lambda x: setattr(obj, attr, float(x)),
                )
            )

        par("p_s", self.fluid, "p_s", "supply pressure (Pa)")
        par("p_t", self.fluid, "p_t", "tank pressure (Pa)")
        par("p_cr", self.fluid, "p_cr", "port relief valves' cracking pressure (Pa)")
        par("beta", self.fluid, "beta", "effective bulk modulus (Pa)")
        par("omega_F", self.fluid, "omega_f", "force-loop bandwidth (rad/s)")
        par("h_max", self, "h_max", "largest RK4 sub-step inside a communication step (s)")
        for j, c in zip(JOINTS, self.cyl):
            for attr, desc in _GEOMETRY_PARAMS:
                name = "L_min" if attr == "l_min" else attr
                par(f"cyl{j}.{name}", c.g, attr, f"{desc} (joint {j})")
        for k, j in enumerate(JOINTS):
            for i, (name, desc) in enumerate(
                (("L", "pin-to-pin length from the plant (m)"), ("v", "extension rate dL/dt from the plant (m/s)"),
                 ("F_demand", "force demand from the controller (N)"))
            ):
                self.register_variable(
                    Real(
                        f"cyl{j}.{name}",
                        causality=Fmi2Causality.input,
                        variability=Fmi2Variability.continuous,
                        description=f"{desc} (joint {j})",
                        getter=lambda k=k, i=i: self.inputs[k][i],
                        setter=lambda x, k=k, i=i: self.inputs[k].__setitem__(i, float(x)),
                    )
                )
        for c, j in zip(self.cyl, JOINTS):
            for name, getter, desc in (
                ("F", c.force, "rod force, > 0 pushes the pins apart (N)"),
                ("pA", lambda c=c: c.pa, "piston-side chamber pressure (Pa)"),
                ("pB", lambda c=c: c.pb, "rod-side chamber pressure (Pa)"),
                ("x_spool", lambda c=c: c.xv, "spool position, > 0 opens P->A, B->T (m)"),
                ("x_cmd", lambda c=c: c.x_cmd, "spool command before saturation (m)"),
                ("p_peak", lambda c=c: c.peak_p, "highest chamber pressure over the last step (Pa)"),
                ("sat", lambda c=c: c.saturated, "fraction of the last step with the spool command saturated"),
            ):
                self.register_variable(
                    Real(
                        f"cyl{j}.{name}",
                        causality=Fmi2Causality.output,
                        variability=Fmi2Variability.continuous,
                        initial=Fmi2Initial.calculated,
                        description=f"{desc} (joint {j})",
                        getter=getter,
                    )
                )

    def to_xml(self, model_options=None) -> Element:
        """pythonfmu's modelDescription, with the ModelStructure completed: the outputs depend on
        the states only (dependencies=""), and after initialization each cylinder's outputs on
        its cylN.F_demand (the starting balance): the InitialUnknowns FMI 2.0 requires for
        outputs with initial="calculated", which pythonfmu 0.7 does not write."""
        root = super().to_xml(model_options or {})
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        for u in structure.find("Outputs"):
            u.set("dependencies", "")
        initial = SubElement(structure, "InitialUnknowns")
        for v in self.vars.values():
            if v.causality == Fmi2Causality.output:
                demand = index[v.name.split(".")[0] + ".F_demand"]
                SubElement(initial, "Unknown", index=str(index[v.name]), dependencies=str(demand))
        return root

    def exit_initialization_mode(self):
        for c, (_, _, f_d) in zip(self.cyl, self.inputs):
            c.configure()
            c.equilibrium(f_d)

    def do_step(self, current_time: float, step_size: float) -> bool:
        h_max = self.h_max
        for c, (length, v, f_d) in zip(self.cyl, self.inputs):
            c.advance(length, v, f_d, step_size, h_max)
        return True
