//! Entries into the end stops: which joints went beyond a stop since the last accepted state,
//! so that a host reports each contact once when it begins (the plant FMU's warning).
use super::{joints_beyond_stops, PlantConfig};
use crate::{Model, Vec7, N};

/// One joint entering its end stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopEntry {
    /// Joint number (1-based).
    pub joint: usize,
    /// The upper stop (else the lower).
    pub upper: bool,
    /// Joint angle (rad) and the stop's position (rad).
    pub q: f64,
    pub limit: f64,
}

/// The joints beyond an active stop at the last accepted state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StopContacts {
    pub inside: [bool; N],
}

impl StopContacts {
    /// Update with the accepted state's joint angles `q` (rad); `stopped` is whether any joint
    /// is beyond an active stop there (`end_stops_on && beyond_any_stop`, what the step knows).
    /// `entered` is called for each joint that was not beyond its stop before, in joint order;
    /// true if there was one.
    #[inline(always)]
    pub fn update(
        &mut self,
        model: &Model,
        cfg: &PlantConfig,
        q: &Vec7,
        stopped: bool,
        entered: impl FnMut(StopEntry),
    ) -> bool {
        if !stopped {
            self.inside = [false; N];
            return false;
        }
        self.update_beyond(model, cfg, q, entered)
    }

    #[cold]
    #[inline(never)]
    fn update_beyond(
        &mut self,
        model: &Model,
        cfg: &PlantConfig,
        q: &Vec7,
        mut entered: impl FnMut(StopEntry),
    ) -> bool {
        let now = if cfg.end_stops_on { joints_beyond_stops(model, q) } else { [false; N] };
        let mut any = false;
        for i in (0..N).filter(|&i| now[i] && !self.inside[i]) {
            let (lo, hi) = (model.limits.q_min[i], model.limits.q_max[i]);
            let upper = q[i] > hi;
            entered(StopEntry { joint: i + 1, upper, q: q[i], limit: if upper { hi } else { lo } });
            any = true;
        }
        self.inside = now;
        any
    }
}
