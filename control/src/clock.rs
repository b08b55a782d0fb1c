//! The controller time of a controller sampled by a host (an FMU's instance time).
//!
//! The reference is sampled at the controller time. While the host steps with one constant
//! step h from t0, the controller time after n steps is `t0 + n h` (a product, as the in-process
//! closed loop and fmpy compute it), not the rounded sum the host's time accumulates; the two
//! differ by rounding only, so the grid value is used only while it agrees with the host's time
//! to 1e-9 relative. Any other step re-anchors the grid at the host's time.

/// The grid of controller times.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SampleClock {
    /// Start (s) and step (s) of the grid.
    pub t0: f64,
    pub h: f64,
    /// Steps of size h taken since t0 (0: no grid yet).
    pub n: u64,
}

impl SampleClock {
    /// A clock whose grid starts at `t0` (s) with the first step.
    pub fn start(t0: f64) -> Self {
        SampleClock { t0, h: 0.0, n: 0 }
    }

    fn grid(&self) -> f64 {
        self.t0 + self.n as f64 * self.h
    }

    /// The controller time (s) for the host's time `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        let g = self.grid();
        if self.n > 0 && (g - t).abs() <= 1e-9 * t.abs().max(1.0) {
            g
        } else {
            t
        }
    }

    /// A step of `h` (s) from the controller time `t` (s) was taken.
    pub fn stepped(&mut self, t: f64, h: f64) {
        if self.n > 0 && h == self.h && t == self.grid() {
            self.n += 1;
        } else {
            *self = SampleClock { t0: t, h, n: 1 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Constant steps give the products k h, not the rounded sums; another step size or a
    /// time off the grid re-anchors it.
    #[test]
    fn constant_steps_follow_the_grid() {
        let (mut c, mut sum, h) = (SampleClock::start(0.0), 0.0, 1e-3);
        for k in 0..10_000u32 {
            let t = c.at(sum);
            assert_eq!(t.to_bits(), (k as f64 * h).to_bits(), "step {k}");
            c.stepped(t, h);
            sum += h;
        }
        assert_ne!(sum, 10_000.0 * h, "the sum is rounded");
        let t = c.at(sum);
        c.stepped(t, 2e-3);
        assert_eq!((c.t0, c.h, c.n), (t, 2e-3, 1));
        assert_eq!(c.at(5.0), 5.0, "far off the grid: the host's time");
    }
}
