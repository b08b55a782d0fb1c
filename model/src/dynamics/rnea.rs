//! Recursive Newton-Euler inverse dynamics in world axes, O(n): outward pass for velocities
//! and accelerations, inward pass for forces and moments, `tau_i = z_i . n_i`.
//! Gravity enters as an upward acceleration of the base, `a_0 = (0, 0, g)`.

use super::placement::Placements;
use crate::{Model, Vec3, Vec7, N};

/// `tau = D(q) ddq + H(q, dq) dq + g_scale * G(q)` (N m) with the placements of q.
/// `g_scale` is 1 for full inverse dynamics, 0 to leave gravity out.
pub fn rnea(model: &Model, p: &Placements, dq: &Vec7, ddq: &Vec7, g_scale: f64) -> Vec7 {
    let mut force = [Vec3::zeros(); N];
    let mut moment = [Vec3::zeros(); N];
    let mut w = Vec3::zeros();
    let mut dw = Vec3::zeros();
    let mut a = Vec3::new(0.0, 0.0, g_scale * model.gravity);
    for i in 0..N {
        let z = p.axis[i];
        let r = p.origin_step[i];
        // Acceleration of o_i (carried by link i-1).
        a += dw.cross(&r) + w.cross(&w.cross(&r));
        let wz = z * dq[i];
        dw += z * ddq[i] + w.cross(&wz);
        w += wz;
        let rc = p.com_arm[i];
        let ac = a + dw.cross(&rc) + w.cross(&w.cross(&rc));
        let l = &model.links[i];
        let ii = &p.inertia[i];
        force[i] = ac * l.mass;
        moment[i] = ii * dw + w.cross(&(ii * w));
    }
    let mut tau = Vec7::zeros();
    let mut f = Vec3::zeros();
    let mut n = Vec3::zeros();
    for i in (0..N).rev() {
        // n_i about o_i: own moment, child's moment and force, own force at the CoM.
        let arm_child = if i + 1 < N { p.origin_step[i + 1] } else { Vec3::zeros() };
        n += moment[i] + arm_child.cross(&f) + p.com_arm[i].cross(&force[i]);
        f += force[i];
        tau[i] = p.axis[i].dot(&n);
    }
    tau
}
