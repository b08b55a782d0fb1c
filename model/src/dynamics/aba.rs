//! Articulated-body algorithm (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, Table 7.1)
//! for this arm: a chain of revolute joints about the local z axis, every quantity in its
//! own link frame (modified D-H, Sec. 2.1), so the motion subspace of joint i is `e_z`
//! (angular) and `U_i`, `D_i`, `u_i` are a column, an entry and a component. O(n), no
//! placements in world axes, no mass matrix.
//!
//! - pass 2a, inward, depending on q only ([`Articulated::compute`]): `U_i = I^A_i e_z`,
//!   `D_i = U_i,z`, and to the parent `I^A_{i-1} += X_i^T I^a_i X_i` with
//!   `I^a_i = I^A_i - U_i U_i^T / D_i` (Eq. 7.43); the tool link's `I^A` is its rigid
//!   inertia, so its `U`, `D` and `I^a` are precomputed ([`RigidLinks`]);
//! - pass 1, outward: `v_i = X_i v_{i-1} + e_z dq_i`, `c_i = v_i x e_z dq_i`, `p_i = v_i x* I_i v_i`
//!   (Eq. 2.32; from `v_0 = e_z dq_0`: `c_0 = 0`, and `p_0`'s only used component, the
//!   angular z, is zero, so the loop starts at link 1), and `p_i += I^a_i c_i` (its angular z
//!   component is zero, as `I^a_i`'s angular z row, so the `u_i` below are unchanged by it);
//! - pass 2b, inward: `u_i = tau_i - p^A_i,z` and `p^A_{i-1} += X_i^T (p^A_i + U_i u_i / D_i)`;
//! - pass 3, outward: `a'_i = X_i a_{i-1} + c_i`, `ddq_i = (u_i - U_i . a'_i) / D_i`,
//!   `a_i = a'_i + e_z ddq_i`, from `a_0 = (0, 0, 0; 0, 0, g)` (gravity as an upward
//!   acceleration of the base, as in the RNEA).
//!
//! Passes 1, 2b and 3 ([`forward_dynamics_articulated`]) reuse 2a's results for any (dq, tau)
//! at the same q.
//!
//! The arithmetic is in two-lane pairs ([`crate::simd::Pair`], [`super::spatial`]): the angular
//! and linear parts of a spatial vector, and the A and M blocks of an inertia, rotate alike.
//!
//! `D_i > 0` for all i exactly when D(q) is positive definite (the D_i are the pivots of a
//! factorisation of D), so a non-positive or NaN D_i gives the same error as the Cholesky
//! factorisation of [`super::forward`]; non-finite rates or torques give a non-finite ddq, as
//! there (the plant checks it).

use super::spatial::{BiasTerms, LinkTransform, PairInertia, PairProjected, RigidPairs, Rot, Shape, Spatial, Twist};
use crate::simd::Pair;
use crate::{Model, ModelError, Vec7, N};

/// What the algorithm needs of the links' inertial data, constant for a model: computed once
/// by [`RigidLinks::new`] for [`forward_dynamics_rigid`] (rigid inertias, bias-force
/// coefficients, the tool link's projection, and the D-H twists classified). A function of
/// `model.links` and the twists of `model.dh` only; build it again after changing them
/// (payload, mass scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidLinks {
    /// `Twist::new(model.dh[i].alpha_prev)`.
    twists: [Twist; N],
    /// Rigid spatial inertias in the links' own frames ([`RigidPairs`]).
    terms: [RigidPairs; N],
    /// For the bias forces of pass 1 ([`BiasTerms`]).
    bias: [BiasTerms; N],
    /// The tool link's articulated inertia is its rigid one: its `U`, `D`, `1 / D` and
    /// projection across its joint.
    last_u: Spatial,
    last_d: f64,
    last_inv_d: f64,
    last_proj: PairProjected,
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
fn shape_code(model: &Model, twists: &[Twist; N]) -> u64 {
    (0..N).fold(0, |code, i| {
        code | (Shape::of(&model.dh[i], twists[i]).0 as u64) << (8 * i)
    })
}

/// Link i's shape in a code of [`shape_code`].
#[inline(always)]
const fn link_shape(code: u64, i: usize) -> Shape {
    Shape((code >> (8 * i)) as u8)
}

/// The shape code of the paper's arm (`params::paper_dh`: twists 0, -90, 0, 0, 0, 90, 90 deg;
/// d = 0 at joints 2 to 5, a = 0 at joints 1 and 7), for which the rate passes are compiled
/// with every twist and zero translation known.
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

impl RigidLinks {
    pub fn new(model: &Model) -> Self {
        let mut terms = [RigidPairs::default(); N];
        let mut bias = [BiasTerms::default(); N];
        for (i, l) in model.links.iter().enumerate() {
            terms[i] = RigidPairs::new(l);
            bias[i] = BiasTerms::new(l);
        }
        let mut last = PairInertia::default();
        last.add_rigid(&terms[N - 1]);
        let last_u = last.column_z();
        let last_d = last_u.z.lo();
        let last_inv_d = 1.0 / last_d;
        let twists = core::array::from_fn(|i| Twist::new(model.dh[i].alpha_prev));
        RigidLinks {
            twists,
            shape: shape_code(model, &twists),
            terms,
            bias,
            last_u,
            last_d,
            last_inv_d,
            last_proj: last.project_z(&last_u, last_inv_d),
        }
    }
}

/// ddq (rad/s^2) at joint angles q (rad), rates dq (rad/s) and joint torques tau (N m):
/// `D(q) ddq + H(q, dq) dq + G(q) = tau` solved for ddq (Eq. 9).
pub fn forward_dynamics(model: &Model, q: &Vec7, dq: &Vec7, tau: &Vec7) -> Result<Vec7, ModelError> {
    forward_dynamics_rigid(model, &RigidLinks::new(model), q, dq, tau)
}

/// [`forward_dynamics`] with `rigid` = `RigidLinks::new(model)` kept by the caller (bit for
/// bit the same result).
#[inline]
pub fn forward_dynamics_rigid(
    model: &Model,
    rigid: &RigidLinks,
    q: &Vec7,
    dq: &Vec7,
    tau: &Vec7,
) -> Result<Vec7, ModelError> {
    let mut art = Articulated::default();
    art.compute(model, rigid, q)?;
    Ok(forward_dynamics_articulated(rigid, &mut art, dq, tau))
}

/// The half of the algorithm that depends on the joint angles only (pass 2a): the link
/// transforms, and per link `U_i`, `1 / D_i` and the projected articulated inertia
/// `I^a_i`. Computed once, it serves every (dq, tau) at the same q
/// ([`forward_dynamics_articulated`]): the integrator's stages 2 and 3 share their q
/// ([`crate::integrator::rkn4_step`]). (Apart, the two halves also take fewer instructions
/// than the one interleaved loop of before: 35.7k against 34.9k per coupled step measured.)
#[derive(Debug, Clone, Copy)]
pub struct Articulated {
    /// The link transforms at q.
    xs: [LinkTransform; N],
    big_u: [Spatial; N],
    inv_d: [f64; N],
    /// `I^a_i` for links 1..N-1 (index 0 unused: the base passes nothing on; the tool link's
    /// is [`RigidLinks`]'s, copied, so that pass 1 reads every link's from here).
    proj: [PairProjected; N],
    /// Pass 3's start, which depends on q only: `a'_0 = X_0 a_0` with `a_0` the base's
    /// gravity acceleration (rad/s^2, m/s^2), and `U_0 . a'_0`.
    a0: Spatial,
    u0_a0: f64,
    /// Storage of the rate passes (pass 1's `c_i` and `p_i`, links 1..N-1, written before
    /// they are read), lent to every [`forward_dynamics_articulated`] at this q, so that it
    /// is not zero-filled per call.
    c: [[Pair; 2]; N],
    p: [Spatial; N],
}

impl Default for Articulated {
    fn default() -> Self {
        Articulated {
            xs: [LinkTransform::new(
                &crate::params::DhRow {
                    alpha_prev: 0.0,
                    a_prev: 0.0,
                    d: 0.0,
                },
                0.0,
                1.0,
            ); N],
            big_u: [Spatial::ZERO; N],
            inv_d: [0.0; N],
            proj: [PairProjected::default(); N],
            a0: Spatial::ZERO,
            u0_a0: 0.0,
            c: [[Pair::ZERO; 2]; N],
            p: [Spatial::ZERO; N],
        }
    }
}

impl Articulated {
    /// The transform of link i.
    #[inline(always)]
    fn x(&self, _model: &Model, i: usize) -> &LinkTransform {
        &self.xs[i]
    }

    /// Pass 2a at joint angles `q` (rad), written over `self`; a non-positive (or NaN) pivot
    /// `D_i` is the error of the Cholesky factorisation of D(q),
    /// [`ModelError::NotPositiveDefinite`] (then `self` is not to be used).
    #[inline]
    pub fn compute(&mut self, model: &Model, rigid: &RigidLinks, q: &Vec7) -> Result<(), ModelError> {
        self.pass_2a::<true, true, 0>(model, rigid, q)
    }

    /// [`Articulated::compute`]; `ALL` false: only the joint rotations of the link transforms
    /// are written, their constant part (a, d, twist) being `model`'s and `rigid`'s already
    /// ([`Linked`]); `BASE` false (with `ALL` false): neither joint 1's rotation nor pass 3's
    /// start `a'_0` either, which do not depend on q where joint 1's twist is zero
    /// ([`Linked::new`] computed them once). `SHAPE`: the links' shapes ([`shape_code`]; 0
    /// knows nothing).
    #[inline(always)]
    fn pass_2a<const ALL: bool, const BASE: bool, const SHAPE: u64>(
        &mut self,
        model: &Model,
        rigid: &RigidLinks,
        q: &Vec7,
    ) -> Result<(), ModelError> {
        const L: usize = N - 1;
        let (sq, cq) = if BASE {
            crate::simd::sin_cos(&q.data.0[0])
        } else {
            crate::simd::sin_cos_after_first(&q.data.0[0])
        };
        for i in (if BASE { 0 } else { 1 })..N {
            if ALL {
                self.xs[i] = LinkTransform::with_twist(&model.dh[i], rigid.twists[i], sq[i], cq[i]);
            } else {
                self.xs[i].q = Rot::new(sq[i], cq[i]);
            }
        }
        // Articulated inertias, tool to base; `ia` holds what the children of link i have
        // passed to it. The tool link's are its rigid ones (precomputed).
        self.big_u[L] = rigid.last_u;
        self.inv_d[L] = rigid.last_inv_d;
        if ALL {
            self.proj[L] = rigid.last_proj;
        }
        let mut positive = rigid.last_d > 0.0;
        let mut ia = self
            .x(model, L)
            .inertia_to_parent_as(&rigid.last_proj, link_shape(SHAPE, L));
        links!(i in [5 4 3 2 1] {
            ia.add_rigid(&rigid.terms[i]);
            let ui_col = ia.column_z();
            let d = ui_col.z.lo();
            positive &= d > 0.0;
            let inv = 1.0 / d;
            self.big_u[i] = ui_col;
            self.inv_d[i] = inv;
            let proj = ia.project_z(&ui_col, inv);
            self.proj[i] = proj;
            ia = self.x(model, i).inertia_to_parent_as(&proj, link_shape(SHAPE, i));
        });
        ia.add_rigid(&rigid.terms[0]);
        self.big_u[0] = ia.column_z();
        let d = self.big_u[0].z.lo();
        positive &= d > 0.0;
        self.inv_d[0] = 1.0 / d;
        if BASE {
            self.a0 = self.base_acceleration(model);
        }
        self.u0_a0 = self.big_u[0].dot(&self.a0);
        if !positive {
            return Err(ModelError::NotPositiveDefinite);
        }
        Ok(())
    }

    /// Pass 3's start `a'_0 = X_0 a_0`, `a_0` the base's gravity acceleration (rad/s^2, m/s^2).
    #[inline(always)]
    fn base_acceleration(&self, model: &Model) -> Spatial {
        self.x(model, 0).motion_to_child(&Spatial {
            z: Pair::new(0.0, model.gravity),
            ..Spatial::ZERO
        })
    }
}

/// [`RigidLinks`] with an [`Articulated`] made for them (the plant's integrator keeps one): the
/// constant part of the link transforms (a, d and twist of each D-H row) is written once, so
/// that pass 2a ([`Linked::compute`]) writes only the joint rotations (bit for bit
/// [`Articulated::compute`]'s result). Where joint 1's twist is zero, gravity (along -z_0) is
/// along joint 1's axis, so that neither pass 3's start `a'_0 = X_0 a_0` nor anything else of
/// the result depends on joint 1's angle: then `a'_0` is computed here once and pass 2a takes
/// neither joint 1's sin and cos nor its rotation (`a'_0`'s x and y pairs are zero at any
/// angle, up to the sign of those zeros). A function of `model.links`, `model.dh` and
/// `model.gravity`; build it again after changing them.
#[derive(Debug, Clone)]
pub struct Linked {
    rigid: RigidLinks,
    /// The link transforms at q = 0 (what `art`'s constant parts are).
    rest: [LinkTransform; N],
    /// Joint 1's twist is zero: `art.a0` is kept, joint 1's rotation not written.
    base_fixed: bool,
    art: Articulated,
}

impl PartialEq for Linked {
    /// Equal what they were built from (the rotations and the rest of `art` are scratch).
    fn eq(&self, o: &Linked) -> bool {
        self.rigid == o.rigid
            && self.rest == o.rest
            && self.base_fixed == o.base_fixed
            && (!self.base_fixed || self.art.a0 == o.art.a0)
    }
}

impl Linked {
    pub fn new(model: &Model) -> Self {
        let rigid = RigidLinks::new(model);
        let rest = core::array::from_fn(|i| LinkTransform::with_twist(&model.dh[i], rigid.twists[i], 0.0, 1.0));
        let mut art = Articulated {
            xs: rest,
            ..Articulated::default()
        };
        // (Constant too: the tool link's projection, and with joint 1's twist zero a'_0.)
        art.proj[N - 1] = rigid.last_proj;
        let base_fixed = rigid.twists[0] == Twist::Zero;
        art.a0 = art.base_acceleration(model);
        Linked {
            rigid,
            rest,
            base_fixed,
            art,
        }
    }

    pub fn rigid(&self) -> &RigidLinks {
        &self.rigid
    }

    /// Pass 2a at `q` (rad), as [`Articulated::compute`] (`model` the one this was built for).
    /// (Out of line: inlined at its three stages it costs more than the calls.)
    #[inline(never)]
    pub fn compute(&mut self, model: &Model, q: &Vec7) -> Result<(), ModelError> {
        match (self.base_fixed, self.rigid.shape == PAPER_SHAPE) {
            (true, true) => self.art.pass_2a::<false, false, PAPER_SHAPE>(model, &self.rigid, q),
            (true, false) => self.art.pass_2a::<false, false, 0>(model, &self.rigid, q),
            (false, _) => self.art.pass_2a::<false, true, 0>(model, &self.rigid, q),
        }
    }

    /// [`forward_dynamics_articulated`] at the q of the last [`Linked::compute`].
    #[inline(always)]
    pub fn forward_dynamics(&mut self, dq: &Vec7, tau: &Vec7) -> Vec7 {
        forward_dynamics_articulated(&self.rigid, &mut self.art, dq, tau)
    }
}

/// ddq (rad/s^2) at the joint angles `art` was computed for, rates dq (rad/s) and torques tau
/// (N m): passes 1, 2b and 3 ([`forward_dynamics_rigid`] is pass 2a and this).
#[inline]
pub fn forward_dynamics_articulated(rigid: &RigidLinks, art: &mut Articulated, dq: &Vec7, tau: &Vec7) -> Vec7 {
    if rigid.shape == PAPER_SHAPE {
        rate_passes::<PAPER_SHAPE>(rigid, art, dq, tau)
    } else {
        rate_passes::<0>(rigid, art, dq, tau)
    }
}

/// Passes 1, 2b and 3 with the links' shapes `SHAPE` ([`shape_code`]; 0 knows nothing, the
/// transforms look at the twists then). (The tool link's last `a_i` is not read.) Out of
/// line: unrolled, each is ~5 kB of code, which the plant's four stages would copy.
#[inline(never)]
#[allow(unused_assignments)]
fn rate_passes<const SHAPE: u64>(rigid: &RigidLinks, art: &mut Articulated, dq: &Vec7, tau: &Vec7) -> Vec7 {
    let Articulated {
        xs,
        big_u,
        inv_d,
        proj,
        a0,
        u0_a0,
        c,
        p,
    } = art;
    // Pass 1: link velocities, velocity-product accelerations c_i (x and y pairs; the z
    // components are zero) and bias forces p_i, to which the projected inertia's I^a_i c_i is
    // added (for pass 2b; its angular z component is zero, as I^a_i's angular z row, so u_i
    // below is unchanged by it). The base link's v_0 = e_z dq_0 gives c_0 = 0 and a p_0
    // without angular z component, which is all of p_0 that is used.
    let mut v = Spatial {
        z: Pair::new(dq[0], 0.0),
        ..Spatial::ZERO
    };
    links!(i in [1 2 3 4 5 6] {
        v = xs[i].motion_to_child_as(&v, link_shape(SHAPE, i));
        let r = dq[i];
        // v x (e_z dq); the joint's own rate does not contribute.
        c[i] = [v.y * r, v.x * -r];
        v.z = v.z.add_lo(r);
        let ci = Spatial {
            x: c[i][0],
            y: c[i][1],
            z: Pair::ZERO,
        };
        p[i] = rigid.bias[i].bias(&v) + proj[i].mul_xy(&ci);
    });
    // Pass 2b: bias forces, tool to base.
    let mut u = [0.0; N];
    let mut pa = Spatial::ZERO;
    links!(i in [6 5 4 3 2 1] {
        pa += p[i];
        let ui = tau[i] - pa.z.lo();
        u[i] = ui;
        let f = pa + big_u[i] * (ui * inv_d[i]);
        pa = xs[i].force_to_parent_as(&f, link_shape(SHAPE, i));
    });
    u[0] = tau[0] - pa.z.lo();
    // Pass 3: accelerations, base to tool (link 0's a'_0 and U_0 . a'_0 from pass 2a).
    let mut a = *a0;
    let mut ddq = Vec7::zeros();
    let qdd = (u[0] - *u0_a0) * inv_d[0];
    a.z = a.z.add_lo(qdd);
    ddq[0] = qdd;
    links!(i in [1 2 3 4 5 6] {
        a = xs[i].motion_to_child_as(&a, link_shape(SHAPE, i));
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
    use crate::dynamics::{forward, inverse_dynamics, placement::Placements};
    use rand::{Rng, SeedableRng};

    fn rel(a: &Vec7, b: &Vec7) -> f64 {
        (a - b).abs().max() / b.abs().max().max(1e-300)
    }

    /// Against CRBA + Cholesky (bias by RNEA) on random states within the joint limits, with
    /// rates up to 3x the Table 2 limits (fast states) and torques up to the torque limits,
    /// for the paper's arm and one with payload and mass scale.
    #[test]
    fn aba_equals_crba_cholesky() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xaba);
        let mut worst: f64 = 0.0;
        for model in [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()] {
            let lim = model.limits;
            for k in 0..2000 {
                let fast = if k % 2 == 0 { 1.0 } else { 3.0 };
                let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]));
                let dq = Vec7::from_fn(|i, _| fast * r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
                let want = forward::forward_dynamics(&model, &Placements::new(&model, &q), &dq, &tau).unwrap();
                let got = forward_dynamics(&model, &q, &dq, &tau).unwrap();
                let e = rel(&got, &want);
                worst = worst.max(e);
                assert!(
                    e < 1e-10,
                    "state {k}: relative difference {e:e}\nq {q}\ndq {dq}\ntau {tau}"
                );
            }
        }
        eprintln!("ABA vs CRBA + Cholesky: worst relative difference {worst:e}");
    }

    /// Outside the limits too (q anywhere, also a general twist), and FD inverts the RNEA.
    #[test]
    fn aba_inverts_inverse_dynamics() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x1d);
        let pi = core::f64::consts::PI;
        let mut twisted = Model::paper();
        twisted.dh[2].alpha_prev = 0.4;
        twisted.dh[4].alpha_prev = -2.5;
        twisted.dh[3].d = 0.05;
        for model in [Model::paper(), twisted] {
            for _ in 0..500 {
                let q = Vec7::from_fn(|_, _| r.gen_range(-pi..pi));
                let dq = Vec7::from_fn(|_, _| r.gen_range(-6.0..6.0));
                let ddq = Vec7::from_fn(|_, _| r.gen_range(-6.0..6.0));
                let tau = inverse_dynamics(&model, &q, &dq, &ddq);
                let got = forward_dynamics(&model, &q, &dq, &tau).unwrap();
                assert!(rel(&got, &ddq) < 1e-10, "{:e}", rel(&got, &ddq));
            }
        }
    }

    /// One `Articulated` serves several (dq, tau) at its q, each bit for bit as computed
    /// afresh; computing it again at another q replaces it entirely.
    #[test]
    fn articulated_is_reused_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xa27);
        let model = Model::paper().with_uncertainty(3.0, 0.9).unwrap();
        let rigid = RigidLinks::new(&model);
        let lim = model.limits;
        let mut art = Articulated::default();
        for _ in 0..200 {
            let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]));
            art.compute(&model, &rigid, &q).unwrap();
            for _ in 0..3 {
                let dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
                let want = forward_dynamics_rigid(&model, &rigid, &q, &dq, &tau).unwrap();
                let got = forward_dynamics_articulated(&rigid, &mut art, &dq, &tau);
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
            }
        }
    }

    /// `Linked` (constant parts of the transforms written once, pass 2a writing the rotations
    /// only) gives `forward_dynamics_rigid`'s ddq bit for bit, at q after q, also for a general
    /// twist and offsets, and the same error for a non-positive inertia.
    #[test]
    fn linked_equals_articulated_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x11e4);
        let pi = core::f64::consts::PI;
        let mut twisted = Model::paper().with_uncertainty(5.0, 1.1).unwrap();
        twisted.dh[2].alpha_prev = 0.4;
        twisted.dh[4].alpha_prev = -2.5;
        twisted.dh[3].d = 0.05;
        // Joint 1 twisted too: gravity no longer along its axis, its rotation is needed.
        let mut base_twisted = twisted.clone();
        base_twisted.dh[0].alpha_prev = 0.3;
        base_twisted.gravity = 9.0;
        for model in [Model::paper(), twisted, base_twisted] {
            let rigid = RigidLinks::new(&model);
            let mut linked = Linked::new(&model);
            assert_eq!(linked.base_fixed, model.dh[0].alpha_prev == 0.0);
            assert!(linked == Linked::new(&model) && linked.rigid() == &rigid);
            for _ in 0..300 {
                let q = Vec7::from_fn(|_, _| r.gen_range(-pi..pi));
                linked.compute(&model, &q).unwrap();
                for _ in 0..2 {
                    let dq = Vec7::from_fn(|_, _| r.gen_range(-6.0..6.0));
                    let tau = Vec7::from_fn(|_, _| r.gen_range(-5e3..5e3));
                    let want = forward_dynamics_rigid(&model, &rigid, &q, &dq, &tau).unwrap();
                    let got = linked.forward_dynamics(&dq, &tau);
                    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
                }
            }
        }
        let mut model = Model::paper();
        model.links[3].mass = f64::NAN;
        assert_eq!(
            Linked::new(&model).compute(&model, &Vec7::zeros()),
            Err(ModelError::NotPositiveDefinite)
        );
    }

    /// The paper's arm (also with payload and mass scale) has the shape code the rate passes
    /// are compiled for, and those give the general passes' ddq bit for bit, at random states,
    /// at rest and with rates that are exactly zero at some joints.
    #[test]
    fn paper_shape_passes_equal_general_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x5ba9e);
        for model in [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()] {
            let mut linked = Linked::new(&model);
            assert_eq!(linked.rigid().shape, PAPER_SHAPE);
            assert_ne!(Linked::new(&twisted_copy(&model)).rigid().shape, PAPER_SHAPE);
            let lim = model.limits;
            for k in 0..1000 {
                let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]));
                linked.compute(&model, &q).unwrap();
                let mut dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                match k % 4 {
                    0 => dq = Vec7::zeros(),
                    1 => dq[k % N] = 0.0,
                    2 => dq[(k / 4) % N] = -0.0,
                    _ => {}
                }
                let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
                let general = rate_passes::<0>(&linked.rigid, &mut linked.art, &dq, &tau);
                let got = linked.forward_dynamics(&dq, &tau);
                assert_eq!(got.map(f64::to_bits), general.map(f64::to_bits), "state {k}");
            }
        }
    }

    fn twisted_copy(model: &Model) -> Model {
        let mut m = model.clone();
        m.dh[3].d = 0.05;
        m
    }

    #[test]
    fn non_positive_inertia_is_an_error() {
        let mut model = Model::paper();
        model.links[6].mass = 0.0;
        model.links[6].inertia_com = crate::Mat3::zeros();
        let e = forward_dynamics(&model, &Vec7::zeros(), &Vec7::zeros(), &Vec7::zeros());
        assert_eq!(e, Err(ModelError::NotPositiveDefinite));
        let mut model = Model::paper();
        model.links[3].mass = f64::NAN;
        let e = forward_dynamics(&model, &Vec7::zeros(), &Vec7::zeros(), &Vec7::zeros());
        assert_eq!(e, Err(ModelError::NotPositiveDefinite));
    }
}
