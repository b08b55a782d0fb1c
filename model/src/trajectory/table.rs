//! The controller's reference at every step: [`Trajectory::sample`]'s q, dq and ddq from a
//! table laid out for the vectorised Horner steps (joint pairs as [`Pair`] lanes), bit for bit
//! the same numbers (tested against [`Trajectory::sample`]).

use super::{locate, Reference, Trajectory};
use crate::simd::Pair;
use crate::N;

/// Lanes of a [`TableSegment`] row: the joints padded to an even count (the padding lane is
/// zero), so the Horner steps vectorise in pairs without a scalar tail.
const LANES: usize = N + N % 2;
/// Joint pairs (j = 2m, 2m + 1) of a row.
const PAIRS: usize = LANES / 2;

/// One segment of a [`ReferenceTable`]: the coefficients of q, dq and ddq per power and joint.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TableSegment {
    /// Duration of each joint's septic (s).
    duration: [f64; LANES],
    /// `p[k][m] = c_k`, `v[k][m] = k c_k`, `a[k][m] = k (k - 1) c_k` of joints 2m, 2m + 1 as
    /// one [`Pair`].
    p: [[Pair; PAIRS]; 8],
    v: [[Pair; PAIRS]; 8],
    a: [[Pair; PAIRS]; 8],
}

/// [`Trajectory::sample`] without the jerk, with the derivative factors `k c_k`, `k (k - 1) c_k`
/// multiplied in once and the coefficients laid out power by power for the seven joints side
/// by side (contiguous, so the Horner steps vectorise): the same q, dq, ddq bit for bit (the
/// products are the ones `Septic::eval` rounds at every call). For a caller that samples the same
/// trajectory at every step (the controller).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTable {
    breaks: Vec<f64>,
    segments: Vec<TableSegment>,
}

impl ReferenceTable {
    pub fn new(tr: &Trajectory) -> Self {
        let segments = tr
            .segments
            .iter()
            .map(|seg| {
                let mut t = TableSegment {
                    duration: core::array::from_fn(|j| if j < N { seg[j].duration } else { 0.0 }),
                    p: [[Pair::default(); PAIRS]; 8],
                    v: [[Pair::default(); PAIRS]; 8],
                    a: [[Pair::default(); PAIRS]; 8],
                };
                for k in 0..8 {
                    let kf = k as f64;
                    // Joint j's coefficient (0 in the padding lane).
                    let c = |j: usize| if j < N { seg[j].c[k] } else { 0.0 };
                    for m in 0..PAIRS {
                        let (c0, c1) = (c(2 * m), c(2 * m + 1));
                        t.p[k][m] = Pair::new(c0, c1);
                        t.v[k][m] = Pair::new(kf * c0, kf * c1);
                        t.a[k][m] = Pair::new(kf * (kf - 1.0) * c0, kf * (kf - 1.0) * c1);
                    }
                }
                t
            })
            .collect();
        ReferenceTable { breaks: tr.breaks.clone(), segments }
    }

    /// q, dq, ddq of [`Trajectory::sample`] of the trajectory the table was built from.
    pub fn reference(&self, t: f64) -> Reference {
        let mut out = Reference::default();
        let n = self.segments.len();
        if n == 0 {
            return out;
        }
        let (s, local) = locate(&self.breaks, n, t);
        let seg = &self.segments[s];
        // Clamped to the joint's segment by selects (no branch; the padding lane gives 0).
        let tj: [f64; LANES] = core::array::from_fn(|j| {
            let x = if local < 0.0 { 0.0 } else { local };
            if x > seg.duration[j] {
                seg.duration[j]
            } else {
                x
            }
        });
        let tp: [Pair; PAIRS] = core::array::from_fn(|m| Pair::new(tj[2 * m], tj[2 * m + 1]));
        let zero = Pair::default();
        let (mut p, mut v, mut a) = ([zero; PAIRS], [zero; PAIRS], [zero; PAIRS]);
        for k in (0..8).rev() {
            for m in 0..PAIRS {
                p[m] = p[m] * tp[m] + seg.p[k][m];
                if k >= 1 {
                    v[m] = v[m] * tp[m] + seg.v[k][m];
                }
                if k >= 2 {
                    a[m] = a[m] * tp[m] + seg.a[k][m];
                }
            }
        }
        let lane = |x: &[Pair; PAIRS], j: usize| if j & 1 == 0 { x[j / 2].lo() } else { x[j / 2].hi() };
        for j in 0..N {
            out.q[j] = lane(&p, j);
            if local >= 0.0 && local <= seg.duration[j] {
                out.dq[j] = lane(&v, j);
                out.ddq[j] = lane(&a, j);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_table_is_sample_without_jerk_bit_for_bit() {
        let bits = |r: &Reference| [r.q, r.dq, r.ddq].map(|v| v.map(f64::to_bits));
        let sample = |tr: &Trajectory, t: f64| {
            let s = tr.sample(t);
            Reference { q: s.q, dq: s.dq, ddq: s.ddq }
        };
        let w = crate::params::paper_waypoints();
        let uneven = Trajectory::through_waypoints(&w, &[1.3, 0.7, 2.9, 1.1, 0.45, 3.3, 1.9]).unwrap();
        for tr in [Trajectory::paper(), uneven] {
            let table = ReferenceTable::new(&tr);
            for k in -100..=15_000 {
                let t = k as f64 * 1e-3 + if k % 7 == 0 { 3e-4 } else { 0.0 };
                assert_eq!(bits(&table.reference(t)), bits(&sample(&tr, t)), "t = {t}");
            }
            for t in tr.breaks.iter().chain(&[f64::INFINITY, -f64::INFINITY, -1e9]) {
                assert_eq!(bits(&table.reference(*t)), bits(&sample(&tr, *t)), "t = {t}");
            }
        }
        let empty = Trajectory { segments: vec![], breaks: vec![0.0] };
        assert_eq!(ReferenceTable::new(&empty).reference(1.0), Reference::default());
    }
}
