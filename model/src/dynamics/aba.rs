//! Articulated-body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, Table 7.1)
//! for this arm: a chain of revolute joints about the local z axis, every quantity in its
//! own link frame (modified D-H, Sec. 2.1), so the motion subspace of joint i is `e_z`
//! (angular) and `U_i`, `D_i`, `u_i` are a column, an entry and a component. O(n), no
//! placements in world axes, no mass matrix. The textbook form is
//! [`super::reference::aba`]; the tests compare the two.
//!
//! - pass 2a, inward, depending on q only ([`Articulated::compute`]): `U_i = I^A_i e_z`,
//!   `D_i = U_i,z`, and to the parent `I^A_{i-1} += X_i^T I^a_i X_i` with
//!   `I^a_i = I^A_i - U_i U_i^T / D_i` (Eq. 7.43); the tool link's `I^A` is its rigid
//!   inertia, so its `U`, `D` and `I^a` are constants of the [`Chain`];
//! - pass 1, outward: `v_i = X_i v_{i-1} + e_z dq_i`, `c_i = v_i x e_z dq_i`, `p_i = v_i x* I_i v_i`
//!   (Eq. 2.32; from `v_0 = e_z dq_0`: `c_0 = 0`, and `p_0`'s only used component, the
//!   angular z, is zero, so the loop starts at link 1), and `p_i += I^a_i c_i` (its angular z
//!   component is zero, as `I^a_i`'s angular z row, so the `u_i` below are unchanged by it);
//! - pass 2b, inward: `u_i = tau_i - p^A_i,z` and `p^A_{i-1} += X_i^T (p^A_i + U_i u_i / D_i)`;
//! - pass 3, outward: `a'_i = X_i a_{i-1} + c_i`, `ddq_i = (u_i - U_i . a'_i) / D_i`,
//!   `a_i = a'_i + e_z ddq_i`, from `a_0 = (0, 0, 0; 0, 0, g)` (gravity as an upward
//!   acceleration of the base, as in the RNEA).
//!
//! Passes 1, 2b and 3 ([`Articulated::acceleration`]) reuse 2a's results for any (dq, tau) at
//! the same q: the plant's integrator evaluates its stages 2 and 3 at one position.
//!
//! Where joint 1's twist is zero, gravity (along -z_0) is along joint 1's axis, so that pass
//! 3's start `a'_0 = X_0 a_0` does not depend on q_1 (its x and y pairs are zero at any angle,
//! up to the sign of those zeros): the chain keeps it, and pass 2a takes neither joint 1's sin
//! and cos nor its rotation.
//!
//! The arithmetic is in two-lane pairs ([`crate::simd::Pair`], [`super::spatial`]): the angular
//! and linear parts of a spatial vector, and the A and M blocks of an inertia, rotate alike.
//! Where the links' [`Shape`]s are the paper arm's (twists 0 and +-90 deg, a = 0 or d = 0 at
//! known joints) the passes are compiled with them as constants; any other arm takes the
//! general passes, which look at each link's twist and offsets.
//!
//! `D_i > 0` for all i exactly when D(q) is positive definite (the D_i are the pivots of a
//! factorisation of D), so a non-positive or NaN D_i gives the same error as the Cholesky
//! factorisation of [`super::forward`]; non-finite rates or torques give a non-finite ddq, as
//! there (the plant checks it).

use super::spatial::{
    ArticulatedInertia, BiasForce, LinkFrame, ProjectedInertia, RigidInertia, Rot, Shape, Spatial, Twist,
};
use crate::simd::Pair;
use crate::{Derived, Model, ModelError, Vec7, N};

/// The arm in the link frames of the algorithm, a function of the model's D-H rows, link
/// inertias and gravity (built as part of [`Derived`]): per link the constant part of its
/// transform, its rigid inertia and bias-force coefficients; the tool link's articulated
/// inertia (its rigid one) projected across its joint; the links' shapes; and pass 3's start
/// where it does not depend on q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    frames: [LinkFrame; N],
    rigid: [RigidInertia; N],
    bias: [BiasForce; N],
    /// The tool link's `U`, `D`, `1 / D` and projected inertia.
    last_u: Spatial,
    last_d: f64,
    last_inv_d: f64,
    last_proj: ProjectedInertia,
    /// Joint 1's twist is zero: `base_a0` is pass 3's start `a'_0` at every q.
    base_fixed: bool,
    /// `X_0 a_0` at q_1 = 0, `a_0` the base's gravity acceleration (rad/s^2, m/s^2).
    base_a0: Spatial,
    /// The links' [`Shape`]s, link i in bits 8 i .. 8 i + 7 ([`shape_code`]).
    shape: u64,
}

/// The rate passes are unrolled over links 1..6 (literal indices, `links!`).
const _: () = assert!(N == 7);

/// `$body` for `$i` = each of the literal indices given, in order (unrolled, so that a link's
/// [`Shape`] taken from a constant code is a constant).
macro_rules! links {
    ($i:ident in [$($n:literal)*] $body:block) => {
        $( { let $i: usize = $n; $body } )*
    };
}

/// The [`Shape`]s of the D-H rows, link i in bits 8 i .. 8 i + 7.
fn shape_code(model: &Model, frames: &[LinkFrame; N]) -> u64 {
    (0..N).fold(0, |code, i| code | (Shape::of(&model.dh[i], frames[i].twist()).0 as u64) << (8 * i))
}

/// Link i's shape in a code of [`shape_code`].
#[inline(always)]
const fn link_shape(code: u64, i: usize) -> Shape {
    Shape((code >> (8 * i)) as u8)
}

/// The shape code of the paper's arm (`params::paper_dh`: twists 0, -90, 0, 0, 0, 90, 90 deg;
/// d = 0 at joints 2 to 5, a = 0 at joints 1 and 7), for which the passes are compiled with
/// every twist and zero translation known.
const PAPER_SHAPE: u64 = {
    const Z: u64 = (Shape::KNOWN | Shape::ZERO_TWIST) as u64;
    const H: u64 = (Shape::KNOWN | Shape::HALF_TWIST) as u64;
    const A: u64 = Shape::NO_A as u64;
    const D: u64 = Shape::NO_D as u64;
    let links = [Z | A, H | D, Z | D, Z | D, Z | D, H, H | A];
    let mut code = 0;
    let mut i = 0;
    while i < N {
        code |= links[i] << (8 * i);
        i += 1;
    }
    code
};

/// The base's upward gravity acceleration `a_0` (rad/s^2, m/s^2) in frame {0}.
#[inline(always)]
fn gravity_acceleration(model: &Model) -> Spatial {
    Spatial { z: Pair::new(0.0, model.gravity), ..Spatial::ZERO }
}

impl Chain {
    pub(crate) fn new(model: &Model) -> Chain {
        let frames: [LinkFrame; N] = core::array::from_fn(|i| LinkFrame::new(&model.dh[i]));
        let rigid = model.links.map(|l| RigidInertia::new(&l));
        let bias = model.links.map(|l| BiasForce::new(&l));
        let mut last = ArticulatedInertia::default();
        last.add_rigid(&rigid[N - 1]);
        let last_u = last.column_z();
        let last_d = last_u.z.lo();
        let last_inv_d = 1.0 / last_d;
        Chain {
            shape: shape_code(model, &frames),
            base_fixed: frames[0].twist() == Twist::Zero,
            base_a0: frames[0].motion_to_child(&Rot::new(0.0, 1.0), &gravity_acceleration(model)),
            frames,
            rigid,
            bias,
            last_u,
            last_d,
            last_inv_d,
            last_proj: last.project_z(&last_u, last_inv_d),
        }
    }
}

/// The work space of the algorithm: pass 2a's results at the joint angles of the last
/// [`Articulated::compute`] (the joint rotations, and per link `U_i`, `1 / D_i` and the
/// projected articulated inertia `I^a_i`), which [`Articulated::acceleration`] reads, and the
/// storage of the rate passes. It holds no model data: every entry a pass reads is written
/// before, by pass 2a or earlier in the same pass, so one work space serves any [`Derived`].
#[derive(Debug, Clone, Copy)]
pub struct Articulated {
    rot: [Rot; N],
    big_u: [Spatial; N],
    inv_d: [f64; N],
    /// `I^a_i` for links 1..N-2 (the base passes nothing on; the tool link's is the chain's).
    proj: [ProjectedInertia; N],
    /// Pass 3's start `a'_0 = X_0 a_0` where it depends on q (joint 1 twisted).
    a0: Spatial,
    /// `U_0 . a'_0`.
    u0_a0: f64,
    /// Pass 1's `c_i` (x and y pairs) and `p_i`, links 1..N-1.
    c: [[Pair; 2]; N],
    p: [Spatial; N],
}

impl Default for Articulated {
    fn default() -> Self {
        Articulated {
            rot: [Rot::new(0.0, 1.0); N],
            big_u: [Spatial::ZERO; N],
            inv_d: [0.0; N],
            proj: [ProjectedInertia::default(); N],
            a0: Spatial::ZERO,
            u0_a0: 0.0,
            c: [[Pair::ZERO; 2]; N],
            p: [Spatial::ZERO; N],
        }
    }
}

impl Articulated {
    /// Pass 2a at joint angles `q` (rad), written over `self`; a non-positive (or NaN) pivot
    /// `D_i` is the error of the Cholesky factorisation of D(q),
    /// [`ModelError::NotPositiveDefinite`] (then `self` holds no configuration to take the
    /// acceleration at). Out of line: the plant calls it at three stages.
    #[inline(never)]
    pub fn compute(&mut self, arm: &Derived, q: &Vec7) -> Result<(), ModelError> {
        if arm.chain.shape == PAPER_SHAPE {
            self.pass_2a::<PAPER_SHAPE>(arm, q)
        } else {
            self.pass_2a::<0>(arm, q)
        }
    }

    /// ddq (rad/s^2) at the joint angles of the last [`Articulated::compute`] (with the same
    /// `arm`), rates dq (rad/s) and torques tau (N m): passes 1, 2b and 3.
    #[inline]
    pub fn acceleration(&mut self, arm: &Derived, dq: &Vec7, tau: &Vec7) -> Vec7 {
        if arm.chain.shape == PAPER_SHAPE {
            rate_passes::<PAPER_SHAPE>(&arm.chain, self, dq, tau)
        } else {
            rate_passes::<0>(&arm.chain, self, dq, tau)
        }
    }

    /// Pass 2a for the links' shapes `SHAPE` ([`shape_code`]; 0 knows nothing, the transforms
    /// look at the twists then).
    #[inline(always)]
    fn pass_2a<const SHAPE: u64>(&mut self, arm: &Derived, q: &Vec7) -> Result<(), ModelError> {
        const L: usize = N - 1;
        let c = &arm.chain;
        let base_fixed = if SHAPE != 0 { link_shape(SHAPE, 0).has(Shape::ZERO_TWIST) } else { c.base_fixed };
        if base_fixed {
            let (sq, cq) = crate::simd::sin_cos_after_first(&q.data.0[0]);
            for i in 1..N {
                self.rot[i] = Rot::new(sq[i], cq[i]);
            }
        } else {
            let (sq, cq) = crate::simd::sin_cos(&q.data.0[0]);
            for i in 0..N {
                self.rot[i] = Rot::new(sq[i], cq[i]);
            }
        }
        // Articulated inertias, tool to base; `ia` holds what the children of link i have
        // passed to it. The tool link's are its rigid ones (the chain's).
        self.big_u[L] = c.last_u;
        self.inv_d[L] = c.last_inv_d;
        let mut positive = c.last_d > 0.0;
        let mut ia = c.frames[L].inertia_to_parent_as(&self.rot[L], &c.last_proj, link_shape(SHAPE, L));
        links!(i in [5 4 3 2 1] {
            ia.add_rigid(&c.rigid[i]);
            let ui_col = ia.column_z();
            let d = ui_col.z.lo();
            positive &= d > 0.0;
            let inv = 1.0 / d;
            self.big_u[i] = ui_col;
            self.inv_d[i] = inv;
            let proj = ia.project_z(&ui_col, inv);
            self.proj[i] = proj;
            ia = c.frames[i].inertia_to_parent_as(&self.rot[i], &proj, link_shape(SHAPE, i));
        });
        ia.add_rigid(&c.rigid[0]);
        self.big_u[0] = ia.column_z();
        let d = self.big_u[0].z.lo();
        positive &= d > 0.0;
        self.inv_d[0] = 1.0 / d;
        let a0 = if base_fixed {
            c.base_a0
        } else {
            self.a0 = c.frames[0].motion_to_child(&self.rot[0], &gravity_acceleration(arm.model()));
            self.a0
        };
        self.u0_a0 = self.big_u[0].dot(&a0);
        if !positive {
            return Err(ModelError::NotPositiveDefinite);
        }
        Ok(())
    }
}

/// Passes 1, 2b and 3 with the links' shapes `SHAPE` ([`shape_code`]; 0 knows nothing, the
/// transforms look at the twists then). (The tool link's last `a_i` is not read.) Out of
/// line: unrolled, each is ~5 kB of code, which the plant's four stages would copy.
#[inline(never)]
#[allow(unused_assignments)]
fn rate_passes<const SHAPE: u64>(chain: &Chain, art: &mut Articulated, dq: &Vec7, tau: &Vec7) -> Vec7 {
    let Articulated { rot, big_u, inv_d, proj, a0, u0_a0, c, p } = art;
    let frames = &chain.frames;
    // Pass 1: link velocities, velocity-product accelerations c_i (x and y pairs; the z
    // components are zero) and bias forces p_i, to which the projected inertia's I^a_i c_i is
    // added (for pass 2b; its angular z component is zero, as I^a_i's angular z row, so u_i
    // below is unchanged by it). The base link's v_0 = e_z dq_0 gives c_0 = 0 and a p_0
    // without angular z component, which is all of p_0 that is used.
    let mut v = Spatial { z: Pair::new(dq[0], 0.0), ..Spatial::ZERO };
    links!(i in [1 2 3 4 5 6] {
        v = frames[i].motion_to_child_as(&rot[i], &v, link_shape(SHAPE, i));
        let r = dq[i];
        // v x (e_z dq); the joint's own rate does not contribute.
        c[i] = [v.y * r, v.x * -r];
        v.z = v.z.add_lo(r);
        let ci = Spatial {
            x: c[i][0],
            y: c[i][1],
            z: Pair::ZERO,
        };
        let proj_i = if i == N - 1 { &chain.last_proj } else { &proj[i] };
        p[i] = chain.bias[i].at(&v) + proj_i.mul_xy(&ci);
    });
    // Pass 2b: bias forces, tool to base.
    let mut u = [0.0; N];
    let mut pa = Spatial::ZERO;
    links!(i in [6 5 4 3 2 1] {
        pa += p[i];
        let ui = tau[i] - pa.z.lo();
        u[i] = ui;
        let f = pa + big_u[i] * (ui * inv_d[i]);
        pa = frames[i].force_to_parent_as(&rot[i], &f, link_shape(SHAPE, i));
    });
    u[0] = tau[0] - pa.z.lo();
    // Pass 3: accelerations, base to tool (link 0's a'_0 and U_0 . a'_0 from pass 2a).
    let base_fixed = if SHAPE != 0 { link_shape(SHAPE, 0).has(Shape::ZERO_TWIST) } else { chain.base_fixed };
    let mut a = if base_fixed { chain.base_a0 } else { *a0 };
    let mut ddq = Vec7::zeros();
    let qdd = (u[0] - *u0_a0) * inv_d[0];
    a.z = a.z.add_lo(qdd);
    ddq[0] = qdd;
    links!(i in [1 2 3 4 5 6] {
        a = frames[i].motion_to_child_as(&rot[i], &a, link_shape(SHAPE, i));
        a.x += c[i][0];
        a.y += c[i][1];
        let ua = big_u[i].dot(&a);
        let qdd = (u[i] - ua) * inv_d[i];
        a.z = a.z.add_lo(qdd);
        ddq[i] = qdd;
    });
    ddq
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::reference;
    use rand::{Rng, SeedableRng};

    fn rel(a: &Vec7, b: &Vec7) -> f64 {
        (a - b).abs().max() / b.abs().max().max(1e-300)
    }

    /// The paper's arm, one with payload and mass scale, one with general twists and an
    /// offset (the general passes), and one whose joint 1 is twisted too (gravity no longer
    /// along its axis: its rotation and a'_0 are needed).
    fn models() -> [Model; 4] {
        let mut twisted = Model::paper().with_uncertainty(5.0, 1.1).unwrap();
        twisted.dh[2].alpha_prev = 0.4;
        twisted.dh[4].alpha_prev = -2.5;
        twisted.dh[3].d = 0.05;
        let mut base_twisted = twisted.clone();
        base_twisted.dh[0].alpha_prev = 0.3;
        base_twisted.gravity = 9.0;
        [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap(), twisted, base_twisted]
    }

    /// Against the reference ABA, on random states within and beyond the joint limits, with
    /// rates up to 3x the Table 2 limits and torques up to the torque limits, through one
    /// work space serving several (dq, tau) at each q and q after q; the paper's arm takes
    /// the passes compiled for its shape, the twisted ones the general passes.
    #[test]
    fn aba_equals_the_reference() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xaba);
        let mut worst: f64 = 0.0;
        for (k, model) in models().iter().enumerate() {
            let arm = Derived::new(model);
            assert_eq!(arm.chain.shape == PAPER_SHAPE, k < 2);
            assert_eq!(arm.chain.base_fixed, k < 3);
            let lim = model.limits;
            let mut ws = Articulated::default();
            for s in 0..1000 {
                let q = if s % 2 == 0 {
                    Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]))
                } else {
                    Vec7::from_fn(|_, _| r.gen_range(-3.2..3.2))
                };
                ws.compute(&arm, &q).unwrap();
                for _ in 0..2 {
                    let dq = Vec7::from_fn(|i, _| 3.0 * r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                    let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
                    let want = reference::aba::forward_dynamics(model, &q, &dq, &tau).unwrap();
                    let e = rel(&ws.acceleration(&arm, &dq, &tau), &want);
                    worst = worst.max(e);
                    assert!(e < 1e-13, "model {k}, state {s}: {e:e}\nq {q}\ndq {dq}\ntau {tau}");
                }
            }
        }
        eprintln!("ABA against the reference: worst relative difference {worst:e}");
    }

    /// The passes compiled for the paper arm's shape give the general passes' ddq bit for
    /// bit, at random states, at rest and with rates that are exactly zero at some joints: the
    /// result does not depend on which passes run.
    #[test]
    fn paper_shape_passes_equal_general_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x5ba9e);
        for model in [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()] {
            let arm = Derived::new(&model);
            let lim = model.limits;
            let (mut shaped, mut general) = (Articulated::default(), Articulated::default());
            for k in 0..1000 {
                let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]));
                shaped.pass_2a::<PAPER_SHAPE>(&arm, &q).unwrap();
                general.pass_2a::<0>(&arm, &q).unwrap();
                let mut dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                match k % 4 {
                    0 => dq = Vec7::zeros(),
                    1 => dq[k % N] = 0.0,
                    2 => dq[(k / 4) % N] = -0.0,
                    _ => {}
                }
                let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
                let want = rate_passes::<0>(&arm.chain, &mut general, &dq, &tau);
                let got = rate_passes::<PAPER_SHAPE>(&arm.chain, &mut shaped, &dq, &tau);
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "state {k}");
            }
        }
    }

    #[test]
    fn non_positive_inertia_is_an_error() {
        let mut model = Model::paper();
        model.links[6].mass = 0.0;
        model.links[6].inertia_com = crate::Mat3::zeros();
        let mut ws = Articulated::default();
        assert_eq!(ws.compute(&Derived::new(&model), &Vec7::zeros()), Err(ModelError::NotPositiveDefinite));
        let mut model = Model::paper();
        model.links[3].mass = f64::NAN;
        assert_eq!(ws.compute(&Derived::new(&model), &Vec7::zeros()), Err(ModelError::NotPositiveDefinite));
    }
}
