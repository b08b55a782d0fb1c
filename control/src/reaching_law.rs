//! Reaching laws: the prescribed ds/dt (rad/s^2) as a function of s (rad/s). The fast reaching
//! law of Eq. 40 (proposed method, Eq. 41 term `F_RL = D rl(s)`), and the exponential reaching
//! law with a saturation function of the traditional SMC of Sec. 5.3 (Ref. \[22\]).
//!
//! Sign convention: `rl = -(k1 |s|^a + k2 |s|^b) sign(s) - k3 s` drives s to zero.

/// Parameters of the fast reaching law of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastReachingGains {
    /// k1 > k2 > 0 (rad/s^2 per (rad/s)^lambda), k3 > 0 (1/s).
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    /// Exponents for |s| >= 1: lambda1 > mu1 > 1.
    pub lambda1: f64,
    pub mu1: f64,
    /// Exponents for |s| < 1: 0 < lambda2 < mu2 < 1.
    pub lambda2: f64,
    pub mu2: f64,
    /// Linear layer (rad/s) for the sampled implementation, 0 = none: for |s| < layer the law
    /// is the chord `rl(layer) s / layer` (see [`fast_reaching`]).
    pub layer: f64,
}

/// Fast reaching law of one joint (rad/s^2), Eq. 40:
/// `rl = -k1 |s|^l1 sign(s) - k2 |s|^m1 sign(s) - k3 s` for |s| >= 1 (rad/s),
/// `rl = -k1 |s|^l2 sign(s) - k2 |s|^m2 sign(s) - k3 s` for |s| < 1. Eq. 40
/// Continuous (both branches give -(k1 + k2 + k3) sign(s) at |s| = 1) and zero at s = 0.
///
/// Sampled implementation: with exponent lambda2 < 1 the slope of the law is unbounded at
/// s = 0, so with a controller step h the discrete map `s <- s + h rl(s)` overshoots for
/// |s| < (h k1)^(1/(1-lambda2)) and settles into a period-2 limit cycle (for k1 = 5 1/s,
/// h = 1 ms: |s| = 6e-6 rad/s, i.e. +-40 N m alternating on joint 2). Inside `g.layer` the law
/// is therefore replaced by its chord through the origin, `rl(layer) s / layer`, whose slope
/// (about 530 1/s for layer = 1e-4 rad/s) keeps `h slope < 1`: no overshoot, no chattering.
#[inline]
pub fn fast_reaching(g: &FastReachingGains, s: f64) -> f64 {
    if g.layer > 0.0 && s.abs() < g.layer {
        return fast_reaching_exact(g, g.layer) * (s / g.layer);
    }
    fast_reaching_exact(g, s)
}

/// [`fast_reaching`] of one joint with the chord value `rl(layer)` computed once (the gains
/// are constant): the same numbers bit for bit, without the two `powf` inside the layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastReaching {
    gains: FastReachingGains,
    /// `fast_reaching_exact(gains, gains.layer)` (rad/s^2), 0 without a layer.
    chord: f64,
}

impl FastReaching {
    pub fn new(gains: FastReachingGains) -> Self {
        let chord = if gains.layer > 0.0 { fast_reaching_exact(&gains, gains.layer) } else { 0.0 };
        FastReaching { gains, chord }
    }

    /// `fast_reaching(&gains, s)` (rad/s^2). Eq. 40
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        let g = &self.gains;
        if g.layer > 0.0 && s.abs() < g.layer {
            return self.chord * (s / g.layer);
        }
        fast_reaching_exact(g, s)
    }
}

/// Eq. 40 exactly, without the linear layer.
#[inline]
pub fn fast_reaching_exact(g: &FastReachingGains, s: f64) -> f64 {
    let a = s.abs();
    let (l, m) = if a >= 1.0 { (g.lambda1, g.mu1) } else { (g.lambda2, g.mu2) };
    -(g.k1 * pow(a, l) + g.k2 * pow(a, m)) * sign(s) - g.k3 * s // Eq. 40
}

/// `a^p` for `a >= 0`: `sqrt(a)` for p = 0.5 (the paper's lambda2; correctly rounded, where
/// libm's `pow` is within 1 ulp of it and differs in ~0.1 % of arguments, at a third of the
/// cost), else `powf`.
#[inline(always)]
fn pow(a: f64, p: f64) -> f64 {
    if p == 0.5 {
        a.sqrt()
    } else {
        a.powf(p)
    }
}

/// Exponential reaching law with saturation (rad/s^2): `rl = -k_sw sat(s / phi) - k s`, where
/// `sat(x) = clamp(x, -1, 1)` replaces sign (Ref. \[22\]); phi (rad/s) is the boundary layer.
#[inline]
pub fn exponential_saturated(k_sw: f64, k: f64, phi: f64, s: f64) -> f64 {
    -k_sw * sat(s / phi) - k * s
}

/// sign(x) with sign(0) = 0.
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Saturation function clamp(x, -1, 1).
#[inline]
pub fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// `|x|^p sign(x)` ("sig" function), zero at x = 0.
#[inline]
pub fn sig(x: f64, p: f64) -> f64 {
    x.abs().powf(p) * sign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> FastReachingGains {
        FastReachingGains { k1: 5.0, k2: 2.0, k3: 20.0, lambda1: 1.5, mu1: 1.2, lambda2: 0.5, mu2: 0.8, layer: 0.0 }
    }

    /// pow: sqrt for p = 0.5, within 1 ulp of libm's pow there (and equal to it in all but a
    /// few arguments); libm's pow itself for every other exponent.
    #[test]
    fn pow_is_sqrt_for_one_half_and_powf_otherwise() {
        let mut differ = 0;
        for k in 0..100_000 {
            let a = 1e-6 + 3.0 * k as f64 / 100_000.0;
            let (got, libm) = (pow(a, 0.5), a.powf(0.5));
            assert_eq!(got.to_bits(), a.sqrt().to_bits());
            assert!((got.to_bits() as i64 - libm.to_bits() as i64).abs() <= 1, "a = {a}");
            differ += (got != libm) as usize;
            for p in [1.5, 1.2, 0.8, 0.49999999999999994] {
                assert_eq!(pow(a, p).to_bits(), a.powf(p).to_bits());
            }
        }
        assert!(differ < 1000, "{differ} of 100000 differ from libm");
        assert_eq!(pow(0.0, 0.5).to_bits(), 0.0f64.to_bits());
        assert_eq!(pow(f64::INFINITY, 0.5), f64::INFINITY);
    }

    #[test]
    fn fast_law_is_odd_continuous_and_opposes_s() {
        let g = gains();
        assert_eq!(fast_reaching(&g, 0.0), 0.0);
        for k in 1..400 {
            let s = k as f64 * 0.01;
            let r = fast_reaching(&g, s);
            assert!(r < 0.0);
            assert_eq!(r, -fast_reaching(&g, -s));
        }
        // Continuity at |s| = 1: value -(k1 + k2 + k3) from both sides.
        let below = fast_reaching(&g, 1.0 - 1e-12);
        let at = fast_reaching(&g, 1.0);
        assert!((below - at).abs() < 1e-9 && (at + 27.0).abs() < 1e-12);
    }

    #[test]
    fn fast_law_exponents_switch_at_one() {
        let g = gains();
        // Near the surface the power terms dominate the linear one: |rl|/|s| grows like
        // k1 |s|^(l2 - 1) as s -> 0 (finite-time reaching), 5/sqrt(1e-4) = 500 here.
        let s = 1e-4;
        let r = -fast_reaching(&g, s);
        let expect = 5.0 * s.powf(0.5) + 2.0 * s.powf(0.8) + 20.0 * s;
        assert!((r - expect).abs() < 1e-15);
        assert!(r / s > 500.0);
        // Far from the surface: exponents 1.5 and 1.2.
        let s = 3.0;
        let r = -fast_reaching(&g, s);
        let expect = 5.0 * s.powf(1.5) + 2.0 * s.powf(1.2) + 60.0;
        assert!((r - expect).abs() < 1e-12);
        // Faster than the double power law with the same k1, k2 on both sides of |s| = 1.
        // (double power law: k1 |s|^1.5 + k2 |s|^0.5, Ref. [20]).
        for &s in &[0.01f64, 0.3, 0.99, 1.5, 10.0] {
            let double_power = 5.0 * s.powf(1.5) + 2.0 * s.powf(0.5);
            assert!(-fast_reaching(&g, s) > double_power, "s = {s}");
        }
    }

    #[test]
    fn linear_layer_removes_discrete_chattering() {
        let h = 1e-3;
        let exact = gains();
        let layered = FastReachingGains { layer: 1e-4, ..exact };
        // Continuous at the layer edge, linear inside.
        assert!((fast_reaching(&layered, 1e-4) - fast_reaching_exact(&exact, 1e-4)).abs() < 1e-15);
        assert!((fast_reaching(&layered, 5e-5) - 0.5 * fast_reaching(&layered, 1e-4)).abs() < 1e-15);
        let run = |g: &FastReachingGains| {
            let mut s: f64 = 0.05;
            let mut tail = Vec::new();
            for k in 0..3000 {
                s += h * fast_reaching(g, s);
                if k >= 2990 {
                    tail.push(s);
                }
            }
            tail
        };
        // Pure Eq. 40 under sampling: period-2 orbit of amplitude ~ (h k1 / 2)^2 = 6.25e-6.
        let t = run(&exact);
        assert!(t.windows(2).all(|w| w[0] * w[1] < 0.0), "{t:?}");
        assert!(t.iter().all(|x| x.abs() > 1e-6));
        // With the layer: monotone convergence to zero.
        let t = run(&layered);
        assert!(t.iter().all(|x| x.abs() < 1e-12 && *x >= 0.0), "{t:?}");
    }

    #[test]
    fn precomputed_chord_is_bit_identical() {
        for layer in [0.0, 1e-4, 0.3] {
            let g = FastReachingGains { layer, ..gains() };
            let f = FastReaching::new(g);
            for k in -3000..=3000 {
                let s = k as f64 * 1.7e-7 * (1.0 + (k as f64).abs() * 0.01);
                assert_eq!(f.eval(s).to_bits(), fast_reaching(&g, s).to_bits(), "layer {layer}, s = {s}");
            }
            for s in [layer, -layer, 1.0, -1.0, 5.0, 0.0, -0.0] {
                assert_eq!(f.eval(s).to_bits(), fast_reaching(&g, s).to_bits(), "layer {layer}, s = {s}");
            }
        }
    }

    #[test]
    fn exponential_law_saturates() {
        assert_eq!(exponential_saturated(10.0, 2.0, 0.1, 0.0), 0.0);
        assert!((exponential_saturated(10.0, 2.0, 0.1, 0.05) - (-5.0 - 0.1)).abs() < 1e-12);
        assert!((exponential_saturated(10.0, 2.0, 0.1, 1.0) - (-10.0 - 2.0)).abs() < 1e-12);
        assert!((exponential_saturated(10.0, 2.0, 0.1, -1.0) - (10.0 + 2.0)).abs() < 1e-12);
    }
}
