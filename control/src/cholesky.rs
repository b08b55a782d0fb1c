//! The nominal acceleration's solve `D x = b` (Sec. 5, `a_nom = D^-1 (tau - H dq - G)`) for the
//! symmetric positive-definite inertia matrix D(q): Cholesky factor `D = L L^T` written over D's
//! lower triangle, the forward substitution `L y = b` fused into the factorisation (step j needs
//! only column j of L), then the back substitution `L^T x = y`. The same operations in the same
//! order as nalgebra's `d.cholesky()` and `solve_mut` (tested bit for bit), in place over D.

use hydroarm_model::{Mat7, Vec7, N};

/// Solve `D x = b` (x in the units of b over kg m^2), D from its lower triangle: L overwrites
/// that triangle (the strict upper triangle is not touched) and x overwrites b. `None` if D is
/// not positive definite (a pivot zero, negative or NaN, where nalgebra's `cholesky` is `None`);
/// then D and b are partly overwritten.
#[inline(never)]
pub fn solve_in_place(d: &mut Mat7, b: &mut Vec7) -> Option<()> {
    // One call per column and row with the index a constant, so that every loop has constant
    // bounds.
    column::<0>(d, b)?;
    column::<1>(d, b)?;
    column::<2>(d, b)?;
    column::<3>(d, b)?;
    column::<4>(d, b)?;
    column::<5>(d, b)?;
    column::<6>(d, b)?;
    back::<6>(d, b);
    back::<5>(d, b);
    back::<4>(d, b);
    back::<3>(d, b);
    back::<2>(d, b);
    back::<1>(d, b);
    back::<0>(d, b);
    Some(())
}

/// Column J of L and step J of the forward substitution `L y = b`.
#[inline(always)]
fn column<const J: usize>(d: &mut Mat7, b: &mut Vec7) -> Option<()> {
    // D_iJ - sum_k L_Jk L_ik, k = 0..J in order (nalgebra's axpy `(-L_Jk) L_ik + D_iJ`), then
    // the pivot's square root and the division by it.
    for k in 0..J {
        let f = -d[(J, k)];
        for i in J..N {
            d[(i, J)] += f * d[(i, k)];
        }
    }
    let pivot = d[(J, J)];
    // nalgebra: zero -> None, then `try_sqrt` (None unless >= 0, so also for NaN).
    if pivot == 0.0 || !(pivot >= 0.0) {
        return None;
    }
    let r = pivot.sqrt();
    d[(J, J)] = r;
    for i in J + 1..N {
        d[(i, J)] /= r;
    }
    // Step J of `L y = b` (solve_lower_triangular): y_J, then `(-y_J) L_iJ + b_i` below.
    let y = b[J] / r;
    b[J] = y;
    for i in J + 1..N {
        b[i] += -y * d[(i, J)];
    }
    Some(())
}

/// Row I of the back substitution `L^T x = y` (ad_solve_lower_triangular):
/// x_I = (y_I - sum_k L_kI x_k) / L_II, the dot product summed from 0.0 upwards in k as
/// nalgebra's `dotc` of a column view.
#[inline(always)]
fn back<const I: usize>(d: &Mat7, b: &mut Vec7) {
    let mut dot = 0.0;
    for k in I + 1..N {
        dot += d[(k, I)] * b[k];
    }
    b[I] = (b[I] - dot) / d[(I, I)];
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydroarm_model::dynamics::{crba, placement::Placements};
    use hydroarm_model::Model;

    fn xorshift(mut x: u64) -> impl FnMut() -> f64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// nalgebra's factor and solve, the reference.
    fn nalgebra_solve(d: &Mat7, b: &Vec7) -> Option<Vec7> {
        let chol = d.cholesky()?;
        let mut x = *b;
        chol.solve_mut(&mut x);
        Some(x)
    }

    fn check(d: &Mat7, b: &Vec7) {
        let want = nalgebra_solve(d, b);
        let (mut l, mut x) = (*d, *b);
        let got = solve_in_place(&mut l, &mut x).map(|()| x);
        assert_eq!(got.map(|v| v.map(f64::to_bits)), want.map(|v| v.map(f64::to_bits)), "D = {d}, b = {b}");
        if want.is_some() {
            // L in the lower triangle as nalgebra's factor, D's upper triangle untouched.
            let lf = d.cholesky().unwrap().unpack();
            for j in 0..N {
                for i in 0..N {
                    let e = if i >= j { lf[(i, j)] } else { d[(i, j)] };
                    assert_eq!(l[(i, j)].to_bits(), e.to_bits(), "({i}, {j})");
                }
            }
        }
    }

    /// The paper's D(q) at random states and random right-hand sides: nalgebra's numbers bit for bit.
    #[test]
    fn paper_inertia_is_nalgebra_bit_for_bit() {
        let model = Model::paper();
        let mut next = xorshift(0x9E37_79B9_7F4A_7C15);
        for _ in 0..5000 {
            let q = Vec7::from_fn(|_, _| 4.0 * next());
            let d = crba::crba(&model, &Placements::new(&model, &q));
            let b = Vec7::from_fn(|_, _| 1e3 * next());
            check(&d, &b);
        }
    }

    /// Random symmetric matrices, positive definite or not (shifted diagonals of both signs),
    /// with zeros, NaN and infinities: the same solution or the same refusal as nalgebra.
    #[test]
    fn random_and_special_matrices_are_nalgebra_bit_for_bit() {
        let mut next = xorshift(0x2545_F491_4F6C_DD1D);
        for n in 0..20_000 {
            let a = Mat7::from_fn(|_, _| next());
            let shift = 7.0 * next() + 2.0;
            let mut d = a * a.transpose() * 0.5 + Mat7::identity() * shift;
            let mut b = Vec7::from_fn(|_, _| 10.0 * next());
            match n % 8 {
                1 => d[(3, 3)] = 0.0,
                2 => d[(5, 5)] = -1.0,
                3 => {
                    d[(4, 2)] = f64::NAN;
                    d[(2, 4)] = f64::NAN;
                }
                4 => d[(6, 6)] = f64::INFINITY,
                5 => b[2] = f64::NAN,
                6 => b[6] = -0.0,
                _ => {}
            }
            check(&d, &b);
        }
        // Zero and negative-zero right-hand sides keep nalgebra's signs of zero.
        let d = Mat7::identity() * 2.0;
        check(&d, &Vec7::zeros());
        check(&d, &Vec7::repeat(-0.0));
    }
}
