//! What a master adds to the coupled plant and controller beyond the FMUs' parameters: the
//! external torque on the plant's joints (input `tau_ext`) and the noise of the joint sensors
//! the controller reads (q, dq). Both are functions of the run's description alone, so that a
//! run is reproduced bit for bit wherever and in whatever order it is executed.

use hydroarm_control::closed_loop::Disturbance;
use hydroarm_model::{Vec7, N};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The external joint torque tau_ext(t) (N m).
#[derive(Debug, Clone)]
pub enum ExternalTorque {
    /// The disturbance of one of the paper's scenarios.
    Scenario(Disturbance),
    /// `amplitude_i sin(2 pi frequency_i t)` on joint i: amplitude (N m), frequency (Hz).
    Sinusoids { amplitude: Vec7, omega: Vec7 },
}

impl ExternalTorque {
    /// Per-joint sinusoids of `amplitude` (N m) and `frequency` (Hz), zero phase.
    pub fn sinusoids(amplitude: Vec7, frequency_hz: Vec7) -> Self {
        ExternalTorque::Sinusoids { amplitude, omega: frequency_hz * std::f64::consts::TAU }
    }

    /// Torque at time t (s).
    pub fn at(&self, t: f64) -> Vec7 {
        match self {
            ExternalTorque::Scenario(d) => d.at(t),
            ExternalTorque::Sinusoids { amplitude, omega } => Vec7::from_fn(|i, _| amplitude[i] * (omega[i] * t).sin()),
        }
    }
}

/// Zero-mean Gaussian noise on the measured joint positions (rad) and velocities (rad/s),
/// independent per joint and per communication step, from a seeded ChaCha8 stream.
pub struct SensorNoise {
    /// Standard deviation on q (rad) and on dq (rad/s).
    pub q_std: f64,
    pub dq_std: f64,
    rng: ChaCha8Rng,
}

impl SensorNoise {
    pub fn new(q_std: f64, dq_std: f64, seed: u64) -> Self {
        SensorNoise { q_std, dq_std, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// Add the noise of one instant to `qdq` = (q, dq).
    pub fn perturb(&mut self, qdq: &mut [f64; 2 * N]) {
        for pair in 0..N {
            let (a, b) = box_muller(self.rng.gen(), self.rng.gen());
            qdq[pair] += self.q_std * a;
            qdq[N + pair] += self.dq_std * b;
        }
    }
}

/// Two independent standard normal numbers from two uniform numbers in [0, 1) (Box-Muller).
fn box_muller(u1: f64, u2: f64) -> (f64, f64) {
    // 1 - u1 is in (0, 1]: the logarithm stays finite.
    let r = (-2.0 * (1.0 - u1).ln()).sqrt();
    let phi = std::f64::consts::TAU * u2;
    (r * phi.cos(), r * phi.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_standard_normal_and_seeded() {
        let mut a = SensorNoise::new(1.0, 2.0, 7);
        let (mut s1, mut s2, mut d1, mut d2) = (0.0, 0.0, 0.0, 0.0);
        let n = 20_000;
        for _ in 0..n {
            let mut x = [0.0; 2 * N];
            a.perturb(&mut x);
            s1 += x[0];
            s2 += x[0] * x[0];
            d1 += x[N + 3];
            d2 += x[N + 3] * x[N + 3];
        }
        let nf = f64::from(n);
        assert!((s1 / nf).abs() < 0.03 && (s2 / nf - 1.0).abs() < 0.05, "q: mean {} var {}", s1 / nf, s2 / nf);
        assert!((d1 / nf).abs() < 0.06 && (d2 / nf - 4.0).abs() < 0.2, "dq: mean {} var {}", d1 / nf, d2 / nf);
        let draw = |seed| {
            let mut x = [0.0; 2 * N];
            SensorNoise::new(1.0, 1.0, seed).perturb(&mut x);
            x
        };
        assert_eq!(draw(3), draw(3));
        assert_ne!(draw(3), draw(4));
    }

    #[test]
    fn sinusoids_per_joint() {
        let amp = Vec7::from_fn(|i, _| i as f64 + 1.0);
        let f = Vec7::from_fn(|i, _| 0.25 * (i as f64 + 1.0));
        let tau = ExternalTorque::sinusoids(amp, f);
        // joint 1 at 0.25 Hz peaks at t = 1 s; joint 2 at 0.5 Hz crosses zero there.
        let v = tau.at(1.0);
        assert!((v[0] - 1.0).abs() < 1e-12 && v[1].abs() < 1e-12);
        assert_eq!(tau.at(0.0), Vec7::zeros());
    }
}
