"""Valve-controlled differential cylinders of joints 2..6: the physics of hydraulic_circuit.fmu.

Pure Python (``math`` only: the FMU embeds the interpreter and runs this in every do_step), one
:class:`Cylinder` per joint, all fed by one ideal supply p_s and one tank p_t. SI units.

Per cylinder, states (p_A, p_B, x_v), inputs L, v (plant) and F_d (controller):

    piston position      x = clip(L - L_min, 0, stroke)                       (m, 0 = retracted)
    chamber volumes      V_A = V_A0 + A_A x,  V_B = V_B0 + A_B (stroke - x)
    4/3 valve, critically centred, x_v > 0: P -> A, B -> T; x_v < 0: A -> T, P -> B, with an
    asymmetric spool matched to the area ratio (edges of port B w_B = w A_B / A_A: the flows
    A_A v and A_B v then need equal drops on both edges, so the chamber pressures settle at the
    same level extending and retracting instead of drifting towards tank on one side):
        Q = Cd w_port |x_v| sqrt(2/rho) g(dp),  g(dp) = sign(dp) sqrt(|dp|) (turbulent), and
        g(dp) = dp / sqrt(dp_lam) for |dp| < dp_lam (laminar transition: keeps dQ/dp finite at
        dp -> 0, which bounds the circuit's stiffness: see ``Cylinder.stiffness``)
    internal leakage     Q_L = C_L (p_A - p_B)                                (A -> B)
    port relief valves   Q_R = K_R max(p - p_cr, 0)                           (chamber -> tank)
    chambers             dp_A/dt = beta / V_A (Q_A - A_A v - Q_L - Q_RA)
                         dp_B/dt = beta / V_B (Q_B + A_B v + Q_L - Q_RB)
    cavitation           p >= p_cav: a chamber at p_cav whose oil is drawn out does not go
                         below it (dp/dt clamped to >= 0 there, and p clamped after each sub-step)
    spool                dx_v/dt = (sat(x_c) - x_v) / tau_v, sat = clip to +-x_max
    force controller     x_c = k_F (F_d - F) + A_A v / K_q,   K_q = Cd w sqrt(2/rho dp_edge)
                         (proportional force loop on the measured, i.e. pressure-fed-back, rod
                         force, plus the velocity feed-forward of the metering edge of chamber A;
                         k_F set from the force-loop bandwidth omega_F at mid-stroke)
    rod force            F = p_A A_A - p_B A_B                                (> 0 extends)

``Cylinder.advance`` integrates (p_A, p_B, x_v) over one communication step with classical RK4
sub-steps of at most ``h_max`` (and fewer near a stroke end: ``Cylinder.stiffness``), with v held and x = x_k + v t (the plant holds F the same way).
The five cylinders are independent inside the circuit (ideal supply), so each runs its own
sub-step loop on local floats.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

SQRT_2 = math.sqrt(2.0)
# Largest stiffness * sub-step (|lambda h|) the sub-stepping allows: RK4 is stable on the
# negative real axis up to 2.785.
RK4_STABLE = 2.5


@dataclass
class Fluid:
    """Supply, tank, oil and the valve data shared by the five cylinders (SI units)."""

    p_s: float = 16e6  # supply pressure (Pa), a pressure-compensated pump
    p_t: float = 0.1e6  # tank pressure (Pa)
    p_cr: float = 20e6  # port relief valves: cracking pressure (Pa), above p_s
    k_relief: float = 1e-9  # relief flow gain (m^3/(s Pa)): 60 L/min at 1 MPa above p_cr
    p_cav: float = 2e3  # cavitation (vapour) pressure of mineral oil (Pa), the lower clamp
    beta: float = 1.2e9  # effective bulk modulus of oil + hoses (Pa)
    rho: float = 860.0  # oil density (kg/m^3)
    cd: float = 0.61  # discharge coefficient of the metering edges
    dp_lam: float = 0.5e6  # laminar-turbulent transition pressure drop of the edges (Pa)
    c_leak: float = 2e-13  # internal cross-piston leakage (m^3/(s Pa))
    tau_v: float = 2e-3  # spool time constant (s): an 80 Hz proportional valve
    omega_f: float = 1000.0  # force-loop bandwidth (rad/s), well above the joint loops
    dp_ff_min: float = 0.5e6  # smallest edge pressure drop used in the feed-forward gain (Pa)


@dataclass
class Geometry:
    """One differential cylinder and its valve (m)."""

    bore: float
    rod: float
    stroke: float
    l_min: float  # pin-to-pin length fully retracted
    w: float  # valve area gradient (m of opening width per m of spool travel)
    x_max: float = 1e-3  # spool travel
    v_a0: float = 1e-4  # dead volume of chamber A incl. hose (m^3)
    v_b0: float = 1e-4  # dead volume of chamber B incl. hose (m^3)


# Joints 2..6. Sizes (bore/rod mm, standard ISO 3320 series) to deliver the paper scenario's
# peak cylinder forces at 16 MPa with margin: -16.2, -13.0, -4.7, -1.7, +-0.9 kN (controller
# cylN.F, afsmc nominal) against pulling stall forces p_s A_B of 55, 55, 22, 14, 8.8 kN; the
# strokes cover the plant's cylN.L ranges (0.776..1.040, 0.707..0.990, 0.494..0.849,
# 0.384..0.646, 0.285..0.445 m) with L_min a few mm below each; the valve gradients give
# 2..4 times the peak flows (A_A |v|max: 15, 25, 15, 5.5, 1.6 L/min) at 8 MPa drop.
DEFAULT_GEOMETRY = (
    Geometry(bore=0.080, rod=0.045, stroke=0.30, l_min=0.760, w=0.010),
    Geometry(bore=0.080, rod=0.045, stroke=0.34, l_min=0.680, w=0.010),
    Geometry(bore=0.050, rod=0.028, stroke=0.38, l_min=0.480, w=0.006),
    Geometry(bore=0.040, rod=0.022, stroke=0.28, l_min=0.370, w=0.003),
    Geometry(bore=0.032, rod=0.018, stroke=0.18, l_min=0.280, w=0.002),
)


def edge_flow(k_edge: float, opening: float, dp: float, dp_lam: float) -> float:
    """Flow (m^3/s) through a metering edge: k_edge = Cd w sqrt(2/rho), opening >= 0 (m),
    pressure drop dp (Pa) across it; turbulent, linear below dp_lam."""
    if dp >= dp_lam:
        return k_edge * opening * math.sqrt(dp)
    if dp <= -dp_lam:
        return -k_edge * opening * math.sqrt(-dp)
    return k_edge * opening * dp / math.sqrt(dp_lam)


class Cylinder:
    """One valve-controlled cylinder: parameters, states (p_A, p_B, x_v) and its sub-stepping."""

    def __init__(self, geometry: Geometry, fluid: Fluid):
        self.g = geometry
        self.f = fluid
        self.pa = 0.5 * fluid.p_s
        self.pb = 0.5 * fluid.p_s
        self.xv = 0.0
        self.x_cmd = 0.0  # the force controller's spool command before saturation (m)
        self.peak_p = 0.0  # highest chamber pressure over the sub-steps of the last step (Pa)
        self.saturated = 0.0  # fraction of the last step's sub-steps with |x_c| > x_max
        self.configure()

    def configure(self) -> None:
        """Derived constants; call again after changing a parameter."""
        g, f = self.g, self.f
        self.a_a = math.pi / 4.0 * g.bore**2
        self.a_b = math.pi / 4.0 * (g.bore**2 - g.rod**2)
        self.k_edge = f.cd * g.w * SQRT_2 / math.sqrt(f.rho)  # edges of port A
        self.k_edge_b = self.k_edge * self.a_b / self.a_a  # edges of port B (matched spool)
        # Force-loop gain: dF/dt = beta x_v (A_A K_q / V_A + A_B K_q / V_B) with the edges'
        # K_q = k_edge sqrt(dp) at dp = p_s / 2 and mid-stroke volumes, so the proportional loop
        # x_v = k_F (F_d - F) closes at omega_F.
        root_dp = math.sqrt(0.5 * (f.p_s - f.p_t))
        va = g.v_a0 + self.a_a * 0.5 * g.stroke
        vb = g.v_b0 + self.a_b * 0.5 * g.stroke
        self.k_f = f.omega_f / (f.beta * root_dp * (self.a_a * self.k_edge / va + self.a_b * self.k_edge_b / vb))

    def force(self) -> float:
        """Rod force F = p_A A_A - p_B A_B (N), > 0 pushes the pins apart."""
        return self.pa * self.a_a - self.pb * self.a_b

    def equilibrium(self, f0: float) -> None:
        """Start at rest, spool centred, in static balance with the rod force f0 (N), at the
        pressure level the matched valve holds in motion (equal drops on both metering edges,
        p_s - p_A = p_B - p_t): p_B = ((p_s + p_t) A_A - f0) / (A_A + A_B), p_A = p_s + p_t - p_B
        (clamped into [p_t, p_s])."""
        f = self.f
        self.pb = min(f.p_s, max(f.p_t, ((f.p_s + f.p_t) * self.a_a - f0) / (self.a_a + self.a_b)))
        self.pa = min(f.p_s, max(f.p_t, f.p_s + f.p_t - self.pb))
        self.xv = 0.0
        self.x_cmd = 0.0
        self.peak_p = max(self.pa, self.pb)
        self.saturated = 0.0

    def stiffness(self, x_lo: float, x_hi: float) -> float:
        """Bound on |d(dp/dt)/dp| (1/s) of the chamber equations for the piston in [x_lo, x_hi]
        (m): beta / V_min (k_edge x_max / sqrt(dp_lam) + C_L + K_R), the valve fully open with a
        drop inside the laminar transition (the edges' largest conductance; port A's edges are
        the wider ones)."""
        g, f = self.g, self.f
        x_lo, x_hi = min(g.stroke, max(0.0, x_lo)), min(g.stroke, max(0.0, x_hi))
        v_min = min(g.v_a0 + self.a_a * x_lo, g.v_b0 + self.a_b * (g.stroke - x_hi))
        cond = self.k_edge * g.x_max / math.sqrt(f.dp_lam) + f.c_leak + f.k_relief
        return f.beta / v_min * cond

    def advance(self, length: float, v: float, f_d: float, h: float, h_max: float) -> None:
        """Integrate (p_A, p_B, x_v) over h (s) with RK4 sub-steps <= h_max (s): v (m/s) and
        the force demand f_d (N) held, the piston moving as x = (length - L_min) + v t. Near a
        stroke end (small chamber) the sub-steps shrink further so that stiffness * sub-step
        stays <= RK4_STABLE (inside RK4's real stability interval, |lambda h| < 2.785)."""
        g, f = self.g, self.f
        x0 = length - g.l_min
        lam = self.stiffness(min(x0, x0 + v * h), max(x0, x0 + v * h))
        n = max(1, math.ceil(h / h_max - 1e-9), math.ceil(h * lam / RK4_STABLE))
        dt = h / n
        a_a, a_b, k_edge, k_edge_b, k_f = self.a_a, self.a_b, self.k_edge, self.k_edge_b, self.k_f
        p_s, p_t, p_cr, k_r, p_cav = f.p_s, f.p_t, f.p_cr, f.k_relief, f.p_cav
        beta, c_leak, dp_lam, tau_v, x_max = f.beta, f.c_leak, f.dp_lam, f.tau_v, g.x_max
        stroke, v_a0, v_b0 = g.stroke, g.v_a0, g.v_b0
        # Velocity feed-forward gain of the metering edge of chamber A (held over the step).
        dp_ff = (p_s - self.pa) if v >= 0.0 else (self.pa - p_t)
        ff = a_a * v / (k_edge * math.sqrt(max(dp_ff, f.dp_ff_min)))
        sat_count = 0
        peak = max(self.pa, self.pb)

        def rhs(pa: float, pb: float, xv: float, x: float):
            x = min(stroke, max(0.0, x))
            if xv >= 0.0:
                qa = edge_flow(k_edge, xv, p_s - pa, dp_lam)
                qb = -edge_flow(k_edge_b, xv, pb - p_t, dp_lam)
            else:
                qa = -edge_flow(k_edge, -xv, pa - p_t, dp_lam)
                qb = edge_flow(k_edge_b, -xv, p_s - pb, dp_lam)
            ql = c_leak * (pa - pb)
            qra = k_r * (pa - p_cr) if pa > p_cr else 0.0
            qrb = k_r * (pb - p_cr) if pb > p_cr else 0.0
            dpa = beta / (v_a0 + a_a * x) * (qa - a_a * v - ql - qra)
            dpb = beta / (v_b0 + a_b * (stroke - x)) * (qb + a_b * v + ql - qrb)
            if pa <= p_cav and dpa < 0.0:
                dpa = 0.0
            if pb <= p_cav and dpb < 0.0:
                dpb = 0.0
            xc = k_f * (f_d - (pa * a_a - pb * a_b)) + ff
            xs = x_max if xc > x_max else (-x_max if xc < -x_max else xc)
            return dpa, dpb, (xs - xv) / tau_v, xc

        pa, pb, xv = self.pa, self.pb, self.xv
        xc = 0.0
        for j in range(n):
            x = x0 + v * j * dt
            k1a, k1b, k1v, xc = rhs(pa, pb, xv, x)
            if xc > x_max or xc < -x_max:
                sat_count += 1
            hd = 0.5 * dt
            k2a, k2b, k2v, _ = rhs(pa + hd * k1a, pb + hd * k1b, xv + hd * k1v, x + hd * v)
            k3a, k3b, k3v, _ = rhs(pa + hd * k2a, pb + hd * k2b, xv + hd * k2v, x + hd * v)
            k4a, k4b, k4v, _ = rhs(pa + dt * k3a, pb + dt * k3b, xv + dt * k3v, x + dt * v)
            pa = max(p_cav, pa + dt / 6.0 * (k1a + 2.0 * (k2a + k3a) + k4a))
            pb = max(p_cav, pb + dt / 6.0 * (k1b + 2.0 * (k2b + k3b) + k4b))
            xv = min(x_max, max(-x_max, xv + dt / 6.0 * (k1v + 2.0 * (k2v + k3v) + k4v)))
            peak = max(peak, pa, pb)
        self.pa, self.pb, self.xv = pa, pb, xv
        self.x_cmd = xc
        self.peak_p = peak
        self.saturated = sat_count / n
