//! Composite rigid body algorithm for the inertia matrix D(q), O(n^2), in world axes.
//!
//! Going from the tool to the base, the composite of links k..7 is kept as its mass, first
//! moment `h = sum m_i (c_i - o_k)` and second moment `I = sum I_ci + m_i S(c_i - o_k)` about
//! the joint origin o_k (S(r) = |r|^2 1 - r r^T), which keeps the numbers small. A unit rate of
//! joint k gives the composite a momentum `p = z_k x h` and an angular momentum about o_k
//! `L = I z_k`, so `D_jk = z_j . (L + (o_k - o_j) x p)` for j <= k, evaluated as
//! `z_j . (L + o_k x p) + (o_j x z_j) . p`.

use super::placement::Placements;
use super::spatial::Sym3;
use crate::simd::Pair;
use crate::{Mat7, Model, Vec3, N};

/// Inertia matrix D(q) (kg m^2) from the placements of q.
#[inline]
pub fn crba(model: &Model, p: &Placements) -> Mat7 {
    let mut d = Mat7::zeros();
    crba_into(model, p, &mut d);
    d
}

/// [`crba`] written into `d` (every entry), for a caller that keeps D in a work space.
#[inline]
pub fn crba_into(model: &Model, p: &Placements, d: &mut Mat7) {
    // v_j = o_j x z_j: with a = L + o_k x p (angular momentum about the world origin),
    // D_jk = z_j . (a - o_j x p) = z_j . a + v_j . p.
    // z_j and v_j by component (rows of [x, y, z]), so that the column loop below takes two
    // rows j, j+1 at a time as one pair of lanes.
    // Rows 2m, 2m + 1 as one Pair (16-byte aligned: the products below take them as memory
    // operands), the padding lane of the last pair zero.
    const PAIRS: usize = N.div_ceil(2);
    let v: [Vec3; N] = core::array::from_fn(|j| p.origin[j].cross(&p.axis[j]));
    let row = |w: &[Vec3; N], c: usize| -> [Pair; PAIRS] {
        core::array::from_fn(|m| Pair::new(w[2 * m][c], if 2 * m + 1 < N { w[2 * m + 1][c] } else { 0.0 }))
    };
    let zs = [row(&p.axis, 0), row(&p.axis, 1), row(&p.axis, 2)];
    let vs = [row(&v, 0), row(&v, 1), row(&v, 2)];
    composites(model, p, |k, d_kk, a, pk| {
        d[(k, k)] = d_kk;
        // Rows j, j+1 in the two lanes, each summed as `z_j.dot(&a) + v_j.dot(&pk)` (nalgebra's
        // order: (x + y) + z); for odd k the last pair's second lane (j + 1 = k) is not stored.
        let mut j = 0;
        while j < k {
            let ld = |r: &[Pair; PAIRS]| r[j / 2];
            let za = ld(&zs[0]) * a.x + ld(&zs[1]) * a.y + ld(&zs[2]) * a.z;
            let vp = ld(&vs[0]) * pk.x + ld(&vs[1]) * pk.y + ld(&vs[2]) * pk.z;
            let x = za + vp;
            d[(j, k)] = x.lo();
            d[(k, j)] = x.lo();
            if j + 1 < k {
                d[(j + 1, k)] = x.hi();
                d[(k, j + 1)] = x.hi();
            }
            j += 2;
        }
    });
}

/// The composite recursion, tool to base: for each joint k, `column(k, D_kk, a, p)` with the
/// composite's angular momentum about the world origin `a = L + o_k x p` and its momentum `p`
/// for a unit rate of joint k (module docs); the column's entries above the diagonal are
/// `D_jk = z_j . a + (o_j x z_j) . p`.
#[inline(always)]
fn composites(model: &Model, p: &Placements, mut column: impl FnMut(usize, f64, Vec3, Vec3)) {
    let mut m = 0.0;
    let mut h = Vec3::zeros();
    // Second moment I, symmetric: its six entries.
    let mut big_i = Sym3::default();
    for k in (0..N).rev() {
        if k + 1 < N {
            // Move the reference point from o_{k+1} to o_k: c - o_k = (c - o_{k+1}) + s,
            // I += (m |s|^2 + 2 h.s) 1 - g s^T - s h^T with g = m s + h.
            let s = p.origin_step[k + 1];
            let diag = m * s.dot(&s) + 2.0 * h.dot(&s);
            let g = s * m + h;
            let e = |a: usize, b: usize| g[a] * s[b] + s[a] * h[b];
            let t = &mut big_i;
            t.xx += diag - e(0, 0);
            t.yy += diag - e(1, 1);
            t.zz += diag - e(2, 2);
            t.xy -= e(0, 1);
            t.xz -= e(0, 2);
            t.yz -= e(1, 2);
            h += s * m;
        }
        let l = &model.links[k];
        // Link k about o_k: I_c + m (|rc|^2 1 - rc rc^T).
        let rc = p.com_arm[k];
        let mrc = rc * l.mass;
        let ic = &p.inertia[k];
        let t = &mut big_i;
        t.xx += ic[(0, 0)] + mrc.y * rc.y + mrc.z * rc.z;
        t.yy += ic[(1, 1)] + mrc.x * rc.x + mrc.z * rc.z;
        t.zz += ic[(2, 2)] + mrc.x * rc.x + mrc.y * rc.y;
        t.xy += ic[(0, 1)] - mrc.x * rc.y;
        t.xz += ic[(0, 2)] - mrc.x * rc.z;
        t.yz += ic[(1, 2)] - mrc.y * rc.z;
        h += mrc;
        m += l.mass;
        let z = p.axis[k];
        let lk = big_i.mul_vec(&z);
        let pk = z.cross(&h);
        column(k, z.dot(&lk), lk + p.origin[k].cross(&pk), pk);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The column loop of [`crba`] with one row at a time: the reference of the paired rows'
    /// bit-for-bit test.
    fn crba_rows_one_by_one(model: &Model, p: &Placements) -> Mat7 {
        let mut d = Mat7::zeros();
        let v: [Vec3; N] = core::array::from_fn(|j| p.origin[j].cross(&p.axis[j]));
        composites(model, p, |k, d_kk, a, pk| {
            d[(k, k)] = d_kk;
            for j in 0..k {
                let x = p.axis[j].dot(&a) + v[j].dot(&pk);
                d[(j, k)] = x;
                d[(k, j)] = x;
            }
        });
        d
    }

    /// Rows paired in two lanes: the same D bit for bit, on random states.
    #[test]
    fn paired_rows_are_bit_identical() {
        let model = Model::paper();
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for _ in 0..5000 {
            let q = crate::Vec7::from_fn(|_, _| 4.0 * next());
            let p = Placements::new(&model, &q);
            let (got, want) = (crba(&model, &p), crba_rows_one_by_one(&model, &p));
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "q = {q}");
        }
    }
}
