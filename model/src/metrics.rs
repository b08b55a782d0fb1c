//! The paper's figures of merit (Sec. 6), sampled every 10 ms (SPEC.md):
//! comprehensive error `CE = sum_j sum_i (1/7)|e_i(t_j)|` (rad) and
//! energy `EC = sum_j sum_k (1/7)|tau_k(t_j)|` (N m), plus per-joint RMS and max error.

use crate::{Vec7, N};

/// Sampling period of the paper's CE and EC (s).
pub const PAPER_SAMPLE_PERIOD: f64 = 0.01;

/// Accumulates CE, EC and per-joint error statistics from samples taken every
/// [`PAPER_SAMPLE_PERIOD`]; the caller decides which instants are samples (use
/// [`is_sample_instant`] with the step index to avoid floating-point drift).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PaperMetrics {
    /// Comprehensive error (rad).
    pub ce: f64,
    /// Energy figure (N m).
    pub ec: f64,
    /// Number of samples accumulated.
    pub samples: usize,
}

impl PaperMetrics {
    /// Add one sample of tracking error e = q - q_d (rad) and applied torque (N m).
    pub fn add(&mut self, e: &Vec7, tau: &Vec7) {
        self.ce += e.abs().sum() / N as f64;
        self.ec += tau.abs().sum() / N as f64;
        self.samples += 1;
    }
}

/// True when step `k` of a run with communication step `h` (s) falls on a 10 ms sample
/// instant (t = k h is a multiple of 10 ms to within 1e-9 s). Instants 0, 10 ms, ... up to and
/// including the end of the trajectory are samples.
pub fn is_sample_instant(k: usize, h: f64) -> bool {
    let t = k as f64 * h;
    let r = (t / PAPER_SAMPLE_PERIOD).round();
    (t - r * PAPER_SAMPLE_PERIOD).abs() < 1e-9
}

/// Running RMS and max of |e| per joint, over samples after a start time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorStats {
    sum_sq: Vec7,
    /// Max |e| per joint (rad).
    pub max_abs: Vec7,
    /// Number of samples.
    pub count: usize,
}

impl ErrorStats {
    pub fn add(&mut self, e: &Vec7) {
        for i in 0..N {
            self.sum_sq[i] += e[i] * e[i];
            self.max_abs[i] = self.max_abs[i].max(e[i].abs());
        }
        self.count += 1;
    }
    /// RMS |e| per joint (rad).
    pub fn rms(&self) -> Vec7 {
        if self.count == 0 {
            return Vec7::zeros();
        }
        (self.sum_sq / self.count as f64).map(f64::sqrt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_instants_every_10ms() {
        let n = (0..=13870).filter(|&k| is_sample_instant(k, 1e-3)).count();
        assert_eq!(n, 1388);
        let n = (0..=27740).filter(|&k| is_sample_instant(k, 5e-4)).count();
        assert_eq!(n, 1388);
        assert!(is_sample_instant(2, 5e-3) && !is_sample_instant(1, 5e-3));
    }

    #[test]
    fn ce_and_ec_average_over_joints() {
        let mut m = PaperMetrics::default();
        m.add(&Vec7::repeat(-0.5), &Vec7::from([7.0, -7.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!((m.ce - 0.5).abs() < 1e-15 && (m.ec - 2.0).abs() < 1e-15 && m.samples == 1);
        let mut s = ErrorStats::default();
        s.add(&Vec7::repeat(3.0));
        s.add(&Vec7::repeat(-4.0));
        assert!((s.rms()[0] - (12.5f64).sqrt()).abs() < 1e-12 && s.max_abs[6] == 4.0);
    }
}
