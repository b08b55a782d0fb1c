//! Analytic inverse kinematics with the redundant joint q2 held fixed (Sec. 2.2), branch
//! selection by the Table 2 limits and joint distance, and a search over the redundant q2.
//!
//! Geometry (modified D-H, SPEC.md): joint 1 is vertical; joints 2..5 have parallel axes
//! `z_2 = z_3 = z_4 = z_5 = (-s1, c1, 0)`, so every origin o_2..o_5 lies in the vertical "arm
//! plane" through Z0 at azimuth q1; joint 6 is perpendicular to them, joint 7 perpendicular to 6.
//! Writing `th = q2 + q3 + q4 + q5` (q2345), `r = (c1, s1, 0)`, `k = (0, 0, 1)`:
//!
//! - `x_5 = cos(th) r - sin(th) k`, `y_5 = -sin(th) r - cos(th) k`,
//! - tool axes `a = z_7 = s6 x_5 - c6 z_5`, `n = x_7 = c7 (c6 x_5 + s6 z_5) - s7 y_5`,
//!   `o = y_7 = -s7 (c6 x_5 + s6 z_5) - c7 y_5`,
//! - tool origin `p = o_5 + a5 x_5 - d6 y_5 + d7 a` (a5 = 0.21, d6 = 0.13, d7 = 0.76 m).
//!
//! Hence (the paper's Eq. 3-5 with the minus signs restored):
//! 1. the wrist point `w = p - d7 a` lies in the arm plane: `q1 = atan2(w_y, w_x)` or `+ pi`;
//! 2. `c6 = -a . z_5 = s1 a_x - c1 a_y`, `|s6| = |a - (a . z_5) z_5|`: `q6 = atan2(+-|s6|, c6)`;
//! 3. `n . z_5 = c7 s6`, `o . z_5 = -s7 s6`: `q7 = atan2(-o . z_5, n . z_5) ` (sign of s6 applied);
//! 4. `-y_5 = s7 n + c7 o`: `th = atan2((s7 n + c7 o) . r, (s7 n + c7 o) . k)`;
//! 5. `o_5 = w - a5 x_5 + d6 y_5`, `o_3 = o_2 + a2 x_2` is fixed by q1 and q2; the planar
//!    two-link problem `o_5 - o_3 = a3 x(q23) + a4 x(q234)` gives `q4 = +-acos(...)` and q23.
//!
//! So with q2 fixed there are up to 2 x 2 x 2 = 8 branches (q1, wrist flip q6, elbow q4);
//! the paper reports four. At the wrist singularity
//! (`s6 = 0`, joint 7 parallel to joints 2..5) only `th - q7` or `th + q7` is defined: q7 is
//! then the first of 0, 5, 10, ... deg for which the arm triangle closes (one member of the
//! family). If `w` lies on the Z0 axis, q1 is free: 0 and pi are returned.
//!
//! All angles are wrapped to (-pi, pi]. No allocation except the returned `Vec`.

use crate::kinematics::wrap_angle;
use crate::{Iso3, Model, ModelError, Vec3, Vec7, N};
use core::f64::consts::PI;

/// Rounding tolerance (m) within which an out-of-reach arm triangle is clamped to the boundary.
const REACH_TOL_M: f64 = 1e-11;
/// Below this |s6| the wrist is treated as singular (q7 set to 0).
const WRIST_SINGULAR: f64 = 1e-12;
/// Below this horizontal distance (m) of the wrist point from Z0, q1 is free.
const SHOULDER_SINGULAR_M: f64 = 1e-12;
/// Tolerance (rad) on the joint limits in [`select`] (accepts rounding at a boundary).
const LIMIT_TOL: f64 = 1e-12;
/// Number of q7 candidates tried at the wrist singularity.
const WRIST_SINGULAR_SAMPLES: usize = 72;
/// Number of q2 samples of the scan in [`solve_redundant`].
pub const Q2_SCAN_POINTS: usize = 141;

/// Link lengths of the closed form, read from the D-H table (m).
#[derive(Debug, Clone, Copy)]
struct Geometry {
    d1: f64,
    a1: f64,
    a2: f64,
    a3: f64,
    a4: f64,
    a5: f64,
    d6: f64,
    d7: f64,
}

impl Geometry {
    /// The closed form needs the structure of Table 1: check it, read the lengths.
    fn of(model: &Model) -> Result<Self, ModelError> {
        let dh = &model.dh;
        let tol = 1e-12;
        let half = PI / 2.0;
        let alphas = [0.0, -half, 0.0, 0.0, 0.0, half, half];
        for i in 0..N {
            if (dh[i].alpha_prev - alphas[i]).abs() > tol {
                return Err(ModelError::InvalidParameter(format!(
                    "ik: closed form needs alpha_{} = {} rad, D-H table has {}",
                    i, alphas[i], dh[i].alpha_prev
                )));
            }
        }
        let zero_d = [1, 2, 3, 4];
        if dh[0].a_prev.abs() > tol || dh[6].a_prev.abs() > tol || zero_d.iter().any(|&i| dh[i].d.abs() > tol) {
            return Err(ModelError::InvalidParameter("ik: closed form needs a_0 = a_6 = 0 and d_2..d_5 = 0".into()));
        }
        let g = Geometry {
            d1: dh[0].d,
            a1: dh[1].a_prev,
            a2: dh[2].a_prev,
            a3: dh[3].a_prev,
            a4: dh[4].a_prev,
            a5: dh[5].a_prev,
            d6: dh[5].d,
            d7: dh[6].d,
        };
        if !(g.a3 > 0.0 && g.a4 > 0.0) {
            return Err(ModelError::InvalidParameter("ik: a_3 and a_4 must be > 0".into()));
        }
        Ok(g)
    }
}

/// One wrist solution (q1, q6 fixed) on the way to the elbow branches.
struct Arm<'a> {
    g: &'a Geometry,
    /// Wrist point, origin of {6} (m).
    w: Vec3,
    n: Vec3,
    o: Vec3,
    /// Radial unit vector of the arm plane.
    r: Vec3,
    q1: f64,
    q2: f64,
    q6: f64,
}

impl Arm<'_> {
    /// Steps 4 and 5 for a given q7: push the elbow branches into `out`, or report why the arm
    /// triangle does not close, as (distance joint 3 - joint 5 (m), q1 (rad), too far).
    fn elbow_branches(&self, q7: f64, out: &mut Vec<Vec7>) -> Result<Result<(), (f64, f64, bool)>, ModelError> {
        let (g, r, k) = (self.g, self.r, Vec3::z());
        let (q1, q2, q6) = (self.q1, self.q2, self.q6);
        let (s2, c2) = q2.sin_cos();
        let (s7, c7) = q7.sin_cos();
        // Step 4: th = q2345 from -y5 = s7 n + c7 o.
        let my5 = self.n * s7 + self.o * c7;
        let th = my5.dot(&r).atan2(my5.dot(&k));
        let (sth, cth) = th.sin_cos();
        let x5 = r * cth - k * sth;
        let y5 = -(r * sth) - k * cth;
        // Step 5: planar two-link problem between o3 and o5.
        let o5 = self.w - x5 * g.a5 + y5 * g.d6;
        let o3 = r * (g.a1 + g.a2 * c2) + k * (g.d1 - g.a2 * s2);
        let dv = o5 - o3;
        let (dr, dy) = (dv.dot(&r), -dv.dot(&k));
        let rho = dr.hypot(dy);
        let (a3, a4) = (g.a3, g.a4);
        let far = a3 + a4 - rho; // >= 0 if reachable
        let near = rho - (a3 - a4).abs(); // >= 0 if reachable
        if far < -REACH_TOL_M || near < -REACH_TOL_M {
            return Ok(Err((rho, q1, far < 0.0)));
        }
        // Law of cosines, factored for accuracy near the stretched and folded elbow.
        let c4 = ((rho * rho - a3 * a3 - a4 * a4) / (2.0 * a3 * a4)).clamp(-1.0, 1.0);
        let prod = far.max(0.0) * (a3 + a4 + rho) * near.max(0.0) * (rho + (a3 - a4).abs());
        let s4_abs = prod.sqrt() / (2.0 * a3 * a4);
        let signs4: &[f64] = if s4_abs > 0.0 { &[1.0, -1.0] } else { &[1.0] };
        for &sg4 in signs4 {
            let s4 = sg4 * s4_abs;
            let q4 = s4.atan2(c4);
            let q23 = dy.atan2(dr) - (a4 * s4).atan2(a3 + a4 * c4);
            let q3 = q23 - q2;
            let q5 = th - q23 - q4;
            let q = Vec7::from([q1, q2, q3, q4, q5, q6, q7].map(wrap_angle));
            if !q.iter().all(|x| x.is_finite()) {
                return Err(ModelError::NonFinite { what: "ik: solution branch" });
            }
            out.push(q);
        }
        Ok(Ok(()))
    }
}

/// Every solution branch for a tool pose with q2 given (rad). Branches may lie outside the
/// joint limits; see [`select`]. Errors: `NonFinite` (target or q2), `Unreachable` (no branch
/// closes the arm triangle), `InvalidParameter` (D-H table without the structure of Table 1).
pub fn solve_all(model: &Model, target: &Iso3, q2: f64) -> Result<Vec<Vec7>, ModelError> {
    let mut out = Vec::with_capacity(8);
    solve_all_into(model, target, q2, &mut out)?;
    Ok(out)
}

/// [`solve_all`] writing into a caller's buffer (cleared first), to avoid allocation in loops.
pub fn solve_all_into(model: &Model, target: &Iso3, q2: f64, out: &mut Vec<Vec7>) -> Result<(), ModelError> {
    out.clear();
    let g = Geometry::of(model)?;
    if !q2.is_finite() {
        return Err(ModelError::NonFinite { what: "ik: redundant joint angle q2" });
    }
    let rot = target.rotation.to_rotation_matrix();
    let m = rot.matrix();
    let p = target.translation.vector;
    if !(p.iter().all(|x| x.is_finite()) && m.iter().all(|x| x.is_finite())) {
        return Err(ModelError::NonFinite { what: "ik: target pose" });
    }
    let n: Vec3 = m.column(0).into();
    let o: Vec3 = m.column(1).into();
    let a: Vec3 = m.column(2).into();

    // Step 1: wrist point and q1 (Eq. 3, first line).
    let w = p - a * g.d7;
    let wh = w.x.hypot(w.y);
    let q1_base = if wh < SHOULDER_SINGULAR_M { 0.0 } else { w.y.atan2(w.x) };
    let mut worst_reach: Option<(f64, f64, bool)> = None; // (rho (m), q1 (rad), too far)

    for q1 in [q1_base, q1_base + PI] {
        let (s1, c1) = q1.sin_cos();
        let r = Vec3::new(c1, s1, 0.0);
        let z5 = Vec3::new(-s1, c1, 0.0);

        // Step 2: q6 from the approach vector.
        let c6 = -a.dot(&z5);
        let s6_abs = (a - z5 * a.dot(&z5)).norm();
        let wrist_singular = s6_abs < WRIST_SINGULAR;
        let signs6: &[f64] = if wrist_singular { &[1.0] } else { &[1.0, -1.0] };
        for &sg6 in signs6 {
            let s6 = sg6 * s6_abs;
            let q6 = s6.atan2(c6);
            let arm = Arm { g: &g, w, n, o, r, q1, q2, q6 };
            if !wrist_singular {
                // Step 3: q7 (the factor 1/s6 only contributes its sign).
                let q7 = (-sg6 * o.dot(&z5)).atan2(sg6 * n.dot(&z5));
                if let Err(fail) = arm.elbow_branches(q7, out)? {
                    worst_reach.get_or_insert(fail);
                }
            } else {
                // Only th -+ q7 is defined: the first q7 of 0, 5 deg, 10 deg... that closes
                // the arm triangle (q7 = 0 if it does).
                for j in 0..WRIST_SINGULAR_SAMPLES {
                    let q7 = 2.0 * PI * j as f64 / WRIST_SINGULAR_SAMPLES as f64;
                    match arm.elbow_branches(q7, out)? {
                        Ok(()) => break,
                        Err(fail) => {
                            worst_reach.get_or_insert(fail);
                        }
                    }
                }
            }
        }
    }
    if out.is_empty() {
        let (a3, a4) = (g.a3, g.a4);
        let reason = match worst_reach {
            Some((rho, q1, true)) => format!(
                "joint 5 origin {rho:.4} m from joint 3 (q1 = {q1:.4} rad, q2 = {q2:.4} rad), \
                 more than a3 + a4 = {:.4} m",
                a3 + a4
            ),
            Some((rho, q1, false)) => format!(
                "joint 5 origin {rho:.4} m from joint 3 (q1 = {q1:.4} rad, q2 = {q2:.4} rad), \
                 less than |a3 - a4| = {:.4} m",
                (a3 - a4).abs()
            ),
            None => "no branch closes the arm triangle".into(),
        };
        return Err(ModelError::Unreachable { reason });
    }
    Ok(())
}

/// Joint-space distance used for branch selection: Euclidean norm of `q - q_ref` (rad). The
/// joints are range-limited, so the plain (not wrapped) difference is the path the joint takes.
#[inline]
pub fn joint_distance(q: &Vec7, q_ref: &Vec7) -> f64 {
    (q - q_ref).norm()
}

/// `q` moved into the Table 2 limits by multiples of 2 pi per joint, choosing the
/// representative nearest to `q_ref`; `None` if some joint has no representative inside.
fn within_limits(model: &Model, q: &Vec7, q_ref: &Vec7) -> Option<Vec7> {
    let lim = &model.limits;
    let mut out = *q;
    for i in 0..N {
        let mut best: Option<f64> = None;
        for k in [-1.0, 0.0, 1.0] {
            let v = q[i] + k * 2.0 * PI;
            if v >= lim.q_min[i] - LIMIT_TOL && v <= lim.q_max[i] + LIMIT_TOL {
                let better = match best {
                    None => true,
                    Some(b) => (v - q_ref[i]).abs() < (b - q_ref[i]).abs(),
                };
                if better {
                    best = Some(v);
                }
            }
        }
        out[i] = best?;
    }
    Some(out)
}

/// The branch inside the Table 2 limits nearest (joint-space distance, [`joint_distance`]) to
/// `q_ref`. A joint may be shifted by 2 pi to fall inside its range. Errors: `NonFinite`
/// (q_ref or a branch), `NoFeasibleBranch`.
pub fn select(model: &Model, branches: &[Vec7], q_ref: &Vec7) -> Result<Vec7, ModelError> {
    if !q_ref.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: "ik: reference configuration q_ref" });
    }
    let mut best: Option<(f64, Vec7)> = None;
    for b in branches {
        if !b.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite { what: "ik: solution branch" });
        }
        if let Some(q) = within_limits(model, b, q_ref) {
            let d = joint_distance(&q, q_ref);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, q));
            }
        }
    }
    best.map(|(_, q)| q).ok_or(ModelError::NoFeasibleBranch)
}

/// Inverse kinematics with q2 given: the feasible branch nearest to `q_ref`.
pub fn solve(model: &Model, target: &Iso3, q2: f64, q_ref: &Vec7) -> Result<Vec7, ModelError> {
    let branches = solve_all(model, target, q2)?;
    select(model, &branches, q_ref)
}

/// Best feasible branch for a given q2 and its distance to q_ref, reusing `buf`.
fn best_for_q2(
    model: &Model,
    target: &Iso3,
    q2: f64,
    q_ref: &Vec7,
    buf: &mut Vec<Vec7>,
) -> Result<(f64, Vec7), ModelError> {
    solve_all_into(model, target, q2, buf)?;
    let q = select(model, buf, q_ref)?;
    Ok((joint_distance(&q, q_ref), q))
}

/// Inverse kinematics with the redundant joint free: q2 = `q_ref[1]` first; if that gives no
/// feasible branch (or lies outside its range), a scan of [`Q2_SCAN_POINTS`] values over the
/// q2 range, then a golden-section refinement around the best sample, minimising the
/// joint-space distance to `q_ref` of the selected branch.
/// Errors: `NonFinite`, `Unreachable` (no q2 reaches the target), `NoFeasibleBranch`.
pub fn solve_redundant(model: &Model, target: &Iso3, q_ref: &Vec7) -> Result<Vec7, ModelError> {
    if !q_ref.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: "ik: reference configuration q_ref" });
    }
    let (lo, hi) = (model.limits.q_min[1], model.limits.q_max[1]);
    let mut buf = Vec::with_capacity(8);
    if q_ref[1] >= lo && q_ref[1] <= hi {
        match best_for_q2(model, target, q_ref[1], q_ref, &mut buf) {
            Ok((_, q)) => return Ok(q),
            Err(ModelError::NoFeasibleBranch) | Err(ModelError::Unreachable { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let step = (hi - lo) / (Q2_SCAN_POINTS - 1) as f64;
    let mut best: Option<(f64, f64, Vec7)> = None; // (distance, q2, q)
    let mut reached = false;
    let mut last_unreachable: Option<ModelError> = None;
    let mut eval = |q2: f64, best: &mut Option<(f64, f64, Vec7)>| -> f64 {
        match best_for_q2(model, target, q2, q_ref, &mut buf) {
            Ok((d, q)) => {
                reached = true;
                if best.as_ref().is_none_or(|b| d < b.0) {
                    *best = Some((d, q2, q));
                }
                d
            }
            Err(e) => {
                if matches!(e, ModelError::NoFeasibleBranch) {
                    reached = true;
                } else {
                    last_unreachable = Some(e);
                }
                f64::INFINITY
            }
        }
    };
    for s in 0..Q2_SCAN_POINTS {
        eval(lo + step * s as f64, &mut best);
    }
    if let Some((_, q2c, _)) = best {
        // Golden-section refinement on [q2c - step, q2c + step] within the range.
        let (mut a, mut b) = ((q2c - step).max(lo), (q2c + step).min(hi));
        let gr = (5f64.sqrt() - 1.0) / 2.0;
        let mut x1 = b - gr * (b - a);
        let mut x2 = a + gr * (b - a);
        let mut f1 = eval(x1, &mut best);
        let mut f2 = eval(x2, &mut best);
        for _ in 0..40 {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - gr * (b - a);
                f1 = eval(x1, &mut best);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + gr * (b - a);
                f2 = eval(x2, &mut best);
            }
            if b - a < 1e-12 {
                break;
            }
        }
    }
    match best {
        Some((_, _, q)) => Ok(q),
        None if reached => Err(ModelError::NoFeasibleBranch),
        None => Err(last_unreachable
            .unwrap_or(ModelError::Unreachable { reason: "no q2 in its range reaches the target".into() })),
    }
}
