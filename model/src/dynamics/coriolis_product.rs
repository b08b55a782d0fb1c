//! Products `D(q) a + H(q, dq) x + g_scale G(q)` without forming D or H, O(n): the Newton-Euler
//! pass in the Slotine-Li form, with the link velocities of dq and "reference" velocities of x.
//!
//! With the factorisation of [`super::coriolis`],
//! `H x = sum_i m_i Jv_i^T (dJv_i x) + Jw_i^T (I_i dJw_i x + B_i Jw_i x)`,
//! `B_i = 1/2 ([w_i]x I_i - I_i [w_i]x - [I_i w_i]x)`, the time derivatives along dq.
//! Per link, `wr_i = Jw_i x` (reference angular velocity) and, with `a` added,
//! `alpha_i = dJw_i x + Jw_i a = alpha_{i-1} + (w_{i-1} x z_i) x_i + z_i a_i` (dz_i = w_i x z_i
//! = w_{i-1} x z_i). For a point p fixed in link i, `ar(p) = dJv_i(p) x + Jv_i(p) a` follows
//! from `ar(p) = ar(o_i) + alpha_i x (p - o_i) + wr_i x (w_i x (p - o_i))` (the joint's own
//! term vanishes at o_i, so ar(o_i) is the same seen from link i-1 and link i). The link's
//! force `m_i ar(c_i)` and moment `I_i alpha_i + B_i wr_i` about c_i are then projected on the
//! joint axes by the usual inward pass. For x = dq this is exactly the RNEA of [`super::rnea`]
//! (`B_i w_i = w_i x I_i w_i`); for x != dq it is the Christoffel-consistent H of
//! [`super::coriolis`] times x, not the RNEA's velocity terms (which are not linear in a
//! second vector). Gravity enters, as in the RNEA, as an upward acceleration of the base.
//!
//! The moment uses `B_i wr = tr(I_i)/2 c - I_i c - (I_i w_i) x wr`, `c = w_i x wr`, from the
//! identity `(M a) x b + a x (M b) = (tr(M) 1 - M) (a x b)` for a symmetric M: one inertia
//! product per link, `n_i = I_i (alpha_i - c) + tr(I_i)/2 c - (I_i w_i) x wr_i`.
//!
//! [`with_bias`] also returns `H dq + G` (the RNEA's bias, x = dq: wr = w, c = 0) from the same
//! pass, sharing the placements, the link velocities and `I_i w_i`: a controller needs
//! `D ddq_r + H dq_r + G` (its control law) and `H dq + G` (its nominal acceleration). The two
//! chains do the same operations on different vectors (the bias chain is the chain of x = dq,
//! a = 0, where wr = w, alpha = dw and c = w x w = 0 exactly), so [`with_bias`] runs them as the
//! two lanes of one `V2` (a 3-vector of [`Pair`]s, packed SSE2 operations on x86-64), with
//! what they share (w, w x r, w x z, w x rc, I w) computed once.

use super::placement::Placements;
use crate::simd::Pair;
use crate::{Mat3, Model, Vec3, Vec7, N};

/// A 3-vector per lane: `x.lo()` is the x component of lane 0, `x.hi()` of lane 1 (lane 0:
/// the chain of x and a, lane 1: the chain of dq, the RNEA's). Each component is a [`Pair`]
/// (one SSE2 register on x86-64, as in the ABA), each operation lane by lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct V2 {
    x: Pair,
    y: Pair,
    z: Pair,
}

impl V2 {
    #[inline(always)]
    fn add(&self, o: &V2) -> V2 {
        V2 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
    #[inline(always)]
    fn sub(&self, o: &V2) -> V2 {
        V2 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
    /// Both lanes times one scalar.
    #[inline(always)]
    fn scale(&self, m: f64) -> V2 {
        V2 { x: self.x * m, y: self.y * m, z: self.z * m }
    }
    /// `v s_k` in lane k.
    #[inline(always)]
    fn outer(v: &Vec3, s: Pair) -> V2 {
        V2 { x: s * v.x, y: s * v.y, z: s * v.z }
    }
    /// `self x v` for one vector v in both lanes.
    #[inline(always)]
    fn cross_v(&self, v: &Vec3) -> V2 {
        V2 { x: self.y * v.z - self.z * v.y, y: self.z * v.x - self.x * v.z, z: self.x * v.y - self.y * v.x }
    }
    /// `v x self` for one vector v in both lanes.
    #[inline(always)]
    fn v_cross(v: &Vec3, o: &V2) -> V2 {
        V2 { x: o.z * v.y - o.y * v.z, y: o.x * v.z - o.z * v.x, z: o.y * v.x - o.x * v.y }
    }
    /// `M self` lane by lane (nalgebra's order: columns 0, 1, 2) for a symmetric M, read from
    /// its upper triangle (six broadcasts, not nine).
    #[inline(always)]
    fn mat_mul(m: &Mat3, v: &V2) -> V2 {
        let m = |i: usize, j: usize| if i <= j { m[(i, j)] } else { m[(j, i)] };
        let row = |i: usize| v.x * m(i, 0) + v.y * m(i, 1) + v.z * m(i, 2);
        V2 { x: row(0), y: row(1), z: row(2) }
    }
    /// `v . self` lane by lane.
    #[inline(always)]
    fn dot_v(&self, v: &Vec3) -> Pair {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

/// `M v` as nalgebra's `M * v` (columns 0, 1, 2 summed in order, bit for bit), rows 0 and 1
/// as one [`Pair`].
#[inline(always)]
fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    let col01 = |j: usize| Pair::new(m[(0, j)], m[(1, j)]);
    let r01 = col01(0) * v.x + col01(1) * v.y + col01(2) * v.z;
    let r2 = m[(2, 0)] * v.x + m[(2, 1)] * v.y + m[(2, 2)] * v.z;
    Vec3::new(r01.lo(), r01.hi(), r2)
}

/// The outward pass's per-link force f_i (N) and moment n_i + (c_i - o_i) x f_i about o_i
/// (N m) of [`with_bias_in`], both chains, for the inward pass: the pass's work space (every
/// entry written before it is read).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkWrenches {
    f: [V2; N],
    n: [V2; N],
}

/// [`with_bias`]: the chain of (x, a) in lane 0, the chain of (dq, 0) in lane 1.
#[inline(always)]
fn pass_pair(work: &mut LinkWrenches, model: &Model, p: &Placements, dq: &Vec7, x: &Vec7, a: &Vec7) -> (Vec7, Vec7) {
    // Per link, for the inward pass: force f_i and moment n_i + (c_i - o_i) x f_i about o_i.
    let LinkWrenches { f, n } = work;
    // Actual angular velocity w (of link i-1 at the top of the loop, then of link i).
    let mut w = Vec3::zeros();
    // Reference angular velocity (lane 1: w itself), alpha (lane 1: dw), acceleration of the
    // link origin, gravity as an upward acceleration of the base in both.
    let mut wr = V2::default();
    let mut al = V2::default();
    let mut ao = V2 { z: Pair::new(model.gravity, model.gravity), ..V2::default() };
    for i in 0..N {
        let z = p.axis[i];
        let r = p.origin_step[i];
        // o_i as a point of link i-1.
        let wxr = w.cross(&r);
        let dz = w.cross(&z);
        ao = ao.add(&al.cross_v(&r).add(&wr.cross_v(&wxr)));
        let xi = Pair::new(x[i], dq[i]);
        w += z * dq[i];
        al = al.add(&V2::outer(&dz, xi).add(&V2::outer(&z, Pair::new(a[i], 0.0))));
        wr = wr.add(&V2::outer(&z, xi));
        let rc = p.com_arm[i];
        let wxrc = w.cross(&rc);
        let ii = &p.inertia[i];
        let iw = mat_vec(ii, &w);
        let m = model.links[i].mass;
        let fi = ao.add(&al.cross_v(&rc)).add(&wr.cross_v(&wxrc)).scale(m);
        // c = w x wr: zero in lane 1 (w x w, exactly).
        let c = V2::v_cross(&w, &wr);
        let ni = V2::mat_mul(ii, &al.sub(&c)).add(&c.scale(0.5 * ii.trace())).sub(&V2::v_cross(&iw, &wr));
        f[i] = fi;
        n[i] = ni.add(&V2::v_cross(&rc, &fi));
    }
    // About o_i: own force and moment, child's moment and force.
    let (mut t, mut tb) = (Vec7::zeros(), Vec7::zeros());
    let (mut ft, mut nt) = (V2::default(), V2::default());
    for i in (0..N).rev() {
        let arm_child = if i + 1 < N { p.origin_step[i + 1] } else { Vec3::zeros() };
        nt = nt.add(&n[i].add(&V2::v_cross(&arm_child, &ft)));
        ft = ft.add(&f[i]);
        let ti = nt.dot_v(&p.axis[i]);
        t[i] = ti.lo();
        tb[i] = ti.hi();
    }
    (t, tb)
}

/// The outward and inward passes; `BIAS` adds the chain of x = dq, a = 0, gravity on: the
/// scalar form of [`pass_pair`], its reference (the same operations, tested bit for bit).
#[cfg(test)]
fn pass<const BIAS: bool>(model: &Model, p: &Placements, dq: &Vec7, x: &Vec7, a: &Vec7, g_scale: f64) -> (Vec7, Vec7) {
    // Per link, for the inward pass: force f_i (N) and moment about o_i of the link's own
    // force and moment, n_i + (c_i - o_i) x f_i (N m); chain of x and chain of dq.
    let mut f = [Vec3::zeros(); N];
    let mut n = [Vec3::zeros(); N];
    let mut fb = [Vec3::zeros(); N];
    let mut nb = [Vec3::zeros(); N];
    // Actual angular velocity w (of link i-1 at the top of the loop, then of link i).
    let mut w = Vec3::zeros();
    // Chain of x: reference angular velocity, alpha, ar at the link origin.
    let mut wr = Vec3::zeros();
    let mut al = Vec3::zeros();
    let mut ao = Vec3::new(0.0, 0.0, g_scale * model.gravity);
    // Chain of dq (the RNEA): dw and the acceleration of the link origin.
    let mut dw = Vec3::zeros();
    let mut aob = Vec3::new(0.0, 0.0, model.gravity);
    for i in 0..N {
        let z = p.axis[i];
        let r = p.origin_step[i];
        // o_i as a point of link i-1.
        let wxr = w.cross(&r);
        let dz = w.cross(&z);
        ao += al.cross(&r) + wr.cross(&wxr);
        if BIAS {
            aob += dw.cross(&r) + w.cross(&wxr);
            dw += dz * dq[i];
        }
        w += z * dq[i];
        al += dz * x[i] + z * a[i];
        wr += z * x[i];
        let rc = p.com_arm[i];
        let wxrc = w.cross(&rc);
        let ii = &p.inertia[i];
        let iw = ii * w;
        let m = model.links[i].mass;
        let fi = (ao + al.cross(&rc) + wr.cross(&wxrc)) * m;
        let c = w.cross(&wr);
        let ni = ii * (al - c) + c * (0.5 * ii.trace()) - iw.cross(&wr);
        f[i] = fi;
        n[i] = ni + rc.cross(&fi);
        if BIAS {
            let fi = (aob + dw.cross(&rc) + w.cross(&wxrc)) * m;
            let ni = ii * dw - iw.cross(&w);
            fb[i] = fi;
            nb[i] = ni + rc.cross(&fi);
        }
    }
    // About o_i: own force and moment, child's moment and force; both chains in one loop.
    let mut t = Vec7::zeros();
    let mut tb = Vec7::zeros();
    let (mut ft, mut nt) = (Vec3::zeros(), Vec3::zeros());
    let (mut ftb, mut ntb) = (Vec3::zeros(), Vec3::zeros());
    for i in (0..N).rev() {
        let arm_child = if i + 1 < N { p.origin_step[i + 1] } else { Vec3::zeros() };
        nt += n[i] + arm_child.cross(&ft);
        ft += f[i];
        t[i] = p.axis[i].dot(&nt);
        if BIAS {
            ntb += nb[i] + arm_child.cross(&ftb);
            ftb += fb[i];
            tb[i] = p.axis[i].dot(&ntb);
        }
    }
    (t, tb)
}

/// `D(q) a + H(q, dq) x + g_scale G(q)` (N m), H the Christoffel-consistent Coriolis matrix.
#[cfg(test)]
fn coriolis_product(model: &Model, p: &Placements, dq: &Vec7, x: &Vec7, a: &Vec7, g_scale: f64) -> Vec7 {
    pass::<false>(model, p, dq, x, a, g_scale).0
}

/// `(D(q) a + H(q, dq) x + G(q), H(q, dq) dq + G(q))` (N m) in one pass.
#[inline]
pub fn with_bias(model: &Model, p: &Placements, dq: &Vec7, x: &Vec7, a: &Vec7) -> (Vec7, Vec7) {
    with_bias_in(&mut LinkWrenches::default(), model, p, dq, x, a)
}

/// [`with_bias`] with its work space `work` (kept by the caller, see [`LinkWrenches`]): the same
/// numbers bit for bit.
#[inline]
pub fn with_bias_in(
    work: &mut LinkWrenches,
    model: &Model,
    p: &Placements,
    dq: &Vec7,
    x: &Vec7,
    a: &Vec7,
) -> (Vec7, Vec7) {
    pass_pair(work, model, p, dq, x, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{coriolis, crba, rnea};

    /// Deterministic pseudo-random numbers in [-1, 1) (xorshift), no dependency.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn vec(&mut self, scale: f64) -> Vec7 {
            Vec7::from_fn(|_, _| scale * self.next())
        }
    }

    fn rel(a: &Vec7, b: &Vec7) -> f64 {
        (a - b).abs().max() / b.abs().max().max(f64::MIN_POSITIVE)
    }

    /// H(q, dq) x against the matrix of `coriolis` for x != dq, D a + G against CRBA and RNEA,
    /// H dq + G against RNEA, on random states within and beyond the joint limits.
    #[test]
    fn equals_matrix_products_on_random_states() {
        let model = Model::paper();
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let (mut worst_h, mut worst_d, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..500 {
            let q = rng.vec(3.0);
            let dq = rng.vec(2.0);
            let x = rng.vec(2.0);
            let a = rng.vec(5.0);
            let p = Placements::new(&model, &q);
            let hm = coriolis::coriolis(&model, &p, &coriolis::Velocities::new(&p, &dq));
            let d = crba::crba(&model, &p);
            let g = rnea::rnea(&model, &p, &Vec7::zeros(), &Vec7::zeros(), 1.0);
            let z = Vec7::zeros();
            let hx = coriolis_product(&model, &p, &dq, &x, &z, 0.0);
            worst_h = worst_h.max(rel(&hx, &(hm * x)));
            let dag = coriolis_product(&model, &p, &dq, &z, &a, 1.0);
            worst_d = worst_d.max(rel(&dag, &(d * a + g)));
            let (full, rn) = with_bias(&model, &p, &dq, &x, &a);
            assert!(rel(&full, &(d * a + hm * x + g)) < 1e-12, "D a + H x + G: {full} vs {}", d * a + hm * x + g);
            worst_r = worst_r.max(rel(&rn, &rnea::rnea(&model, &p, &dq, &z, 1.0)));
        }
        println!("relative: H x {worst_h:.1e}, D a + G {worst_d:.1e}, H dq + G vs RNEA {worst_r:.1e}");
        assert!(worst_h < 1e-12, "H x: {worst_h}");
        assert!(worst_d < 1e-12, "D a + G: {worst_d}");
        assert!(worst_r < 1e-12, "H dq + G: {worst_r}");
    }

    /// The two-lane pass of with_bias does the scalar pass's operations: bit for bit.
    #[test]
    fn with_bias_is_the_scalar_pass_bit_for_bit() {
        let model = Model::paper();
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        for _ in 0..2000 {
            let (q, dq, x, a) = (rng.vec(3.0), rng.vec(2.0), rng.vec(2.0), rng.vec(5.0));
            let p = Placements::new(&model, &q);
            let (t, tb) = with_bias(&model, &p, &dq, &x, &a);
            let (want, want_b) = pass::<true>(&model, &p, &dq, &x, &a, 1.0);
            assert_eq!(t.map(f64::to_bits), want.map(f64::to_bits));
            assert_eq!(tb.map(f64::to_bits), want_b.map(f64::to_bits));
        }
    }

    /// mat_vec is nalgebra's `M * v` bit for bit.
    #[test]
    fn mat_vec_is_nalgebra_bit_for_bit() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for _ in 0..20_000 {
            let m = Mat3::from_fn(|_, _| 10.0 * rng.next());
            let v = Vec3::new(rng.next(), 3.0 * rng.next(), -7.0 * rng.next());
            assert_eq!(mat_vec(&m, &v).map(f64::to_bits), (m * v).map(f64::to_bits));
        }
    }

    /// The product is linear in x and in a, and a pure velocity term has no gravity.
    #[test]
    fn linear_in_x_and_a() {
        let model = Model::paper();
        let mut rng = Rng(12345);
        let (q, dq, x1, x2, a) = (rng.vec(1.5), rng.vec(1.0), rng.vec(1.0), rng.vec(1.0), rng.vec(3.0));
        let p = Placements::new(&model, &q);
        let z = Vec7::zeros();
        let sum = coriolis_product(&model, &p, &dq, &(x1 + x2 * 3.0), &(a * 2.0), 0.0);
        let parts = coriolis_product(&model, &p, &dq, &x1, &z, 0.0)
            + coriolis_product(&model, &p, &dq, &x2, &z, 0.0) * 3.0
            + coriolis_product(&model, &p, &dq, &z, &a, 0.0) * 2.0;
        assert!(rel(&sum, &parts) < 1e-12, "{sum} vs {parts}");
        assert_eq!(coriolis_product(&model, &p, &z, &x1, &z, 0.0), z);
    }
}
