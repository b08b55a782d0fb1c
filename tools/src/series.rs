//! The recorded time series of a co-simulation: one row of `f64` per communication instant,
//! laid out so that the master's FMI calls read and write the row in place.
//!
//! A row is `t`, then 12 groups of 7 values in the order of [`Group::ROW`]: the plant's outputs
//! (q, dq, tau_f: 21 values, one `fmi2GetReal`), the controller's outputs (tau ... F_fuzzy: 56
//! values, one `fmi2GetReal`), the disturbance tau_ext. The recording is then a single
//! sequential stream of 680 bytes per step, written where the FMUs put their values, instead
//! of 13 vectors filled by copies (measured: ~1.5 % of the loop's wall time on the paper run).
//! The CSV keeps its column order ([`Group::CSV`]), which is not the row order.

use anyhow::Context as _;
use hydroarm_model::N;
use std::ops::Range;
use std::path::Path;

/// One recorded quantity: 7 values, one per joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// Plant joint position (rad).
    Q,
    /// Plant joint velocity (rad/s).
    Dq,
    /// Plant friction torque Ff(dq) of Eq. 47 (N m).
    TauF,
    /// Controller joint torque command (N m).
    Tau,
    /// Reference position (rad).
    QD,
    /// Reference velocity (rad/s).
    DqD,
    /// Reference acceleration (rad/s^2).
    DdqD,
    /// Tracking error e = q_d - q (rad).
    E,
    /// Sliding variable s.
    S,
    /// Observer estimate of the lumped disturbance (N m).
    FObs,
    /// Fuzzy compensation (N m).
    FFuzzy,
    /// External disturbance torque applied to the plant (N m).
    TauExt,
}

use Group::*;

impl Group {
    /// The groups in the order of a row (after `t`).
    pub const ROW: [Group; 12] = [Q, Dq, TauF, Tau, QD, DqD, DdqD, E, S, FObs, FFuzzy, TauExt];
    /// The groups in the CSV's column order (after `t`).
    pub const CSV: [Group; 12] = [Q, Dq, QD, DqD, DdqD, E, Tau, S, FObs, FFuzzy, TauExt, TauF];
    /// The plant's outputs, consecutive in a row: one `fmi2GetReal`.
    pub const PLANT_OUT: [Group; 3] = [Q, Dq, TauF];
    /// The controller's outputs, consecutive in a row: one `fmi2GetReal`.
    pub const CONTROLLER_OUT: [Group; 8] = [Tau, QD, DqD, DdqD, E, S, FObs, FFuzzy];

    /// The FMI variable name without index (the CSV column prefix).
    pub fn name(self) -> &'static str {
        match self {
            Q => "q",
            Dq => "dq",
            TauF => "tau_f",
            Tau => "tau",
            QD => "q_d",
            DqD => "dq_d",
            DdqD => "ddq_d",
            E => "e",
            S => "s",
            FObs => "F_obs",
            FFuzzy => "F_fuzzy",
            TauExt => "tau_ext",
        }
    }

    /// The group's place in a row.
    pub const fn cols(self) -> Range<usize> {
        let start = 1 + N * self as usize;
        start..start + N
    }

    /// The place in a row of consecutive groups `first..=last` (in [`Group::ROW`] order).
    pub const fn span(first: Group, last: Group) -> Range<usize> {
        first.cols().start..last.cols().end
    }
}

/// Values per row: `t` and 12 groups of 7.
pub const ROW_LEN: usize = 1 + Group::ROW.len() * N;

/// One communication instant.
pub type Row = [f64; ROW_LEN];

/// The group's values in a row.
pub fn group(row: &Row, g: Group) -> &[f64; N] {
    row[g.cols()].try_into().expect("a group is N values")
}

/// The recorded series, one row per communication instant t_k.
#[derive(Debug, Clone, Default)]
pub struct Series {
    rows: Vec<Row>,
}

impl Series {
    /// `n` zero rows whose memory has been written, so that the operating system maps its
    /// pages here, before the timed loop, and not at the first write inside it (the paper run
    /// records 13,871 rows: 9 MB, ~2,300 page faults, ~3 ms of a ~70 ms loop). A real-time
    /// master sizes and touches its buffers up front the same way.
    pub fn zeroed(n: usize) -> Self {
        let mut rows = Vec::with_capacity(n);
        rows.resize(n, [0.0; ROW_LEN]);
        Series { rows }
    }

    /// Row k, to be filled by the master.
    pub fn row_mut(&mut self, k: usize) -> &mut Row {
        &mut self.rows[k]
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Time of instant k (s).
    pub fn t(&self, k: usize) -> f64 {
        self.rows[k][0]
    }

    /// Group g at instant k.
    pub fn at(&self, k: usize, g: Group) -> &[f64; N] {
        group(&self.rows[k], g)
    }

    /// The rows, in time order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }
}

/// Write the series as CSV: `t` then `<group>[i]` for every group of [`Group::CSV`] and
/// joint i = 1..7, every value in Rust's shortest round-trip scientific form (`{:e}`), so a
/// reader gets the exact f64 back.
pub fn write_csv(series: &Series, path: &Path) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let mut w = csv::Writer::from_path(path).with_context(|| format!("creating {}", path.display()))?;
    w.write_field("t")?;
    for g in Group::CSV {
        for i in 1..=N {
            w.write_field(format!("{}[{i}]", g.name()))?;
        }
    }
    w.write_record(None::<&[u8]>)?;
    let mut buf = String::with_capacity(32);
    for row in series.rows() {
        buf.clear();
        write!(buf, "{:e}", row[0])?;
        w.write_field(&buf)?;
        for g in Group::CSV {
            for x in group(row, g) {
                buf.clear();
                write!(buf, "{x:e}")?;
                w.write_field(&buf)?;
            }
        }
        w.write_record(None::<&[u8]>)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_tile_the_row_in_order() {
        let mut next = 1;
        for (i, g) in Group::ROW.iter().enumerate() {
            assert_eq!(*g as usize, i, "{g:?} is not at its place in ROW");
            assert_eq!(g.cols(), next..next + N);
            next += N;
        }
        assert_eq!(next, ROW_LEN);
        // Every group once in the CSV, and the FMU output blocks consecutive in the row.
        for g in Group::ROW {
            assert_eq!(Group::CSV.iter().filter(|c| **c == g).count(), 1, "{g:?}");
        }
        for block in [&Group::PLANT_OUT[..], &Group::CONTROLLER_OUT[..]] {
            for w in block.windows(2) {
                assert_eq!(w[0].cols().end, w[1].cols().start, "{:?} then {:?}", w[0], w[1]);
            }
            let span = Group::span(block[0], *block.last().unwrap());
            assert_eq!(span.len(), N * block.len());
        }
    }

    #[test]
    fn csv_has_the_csv_order_and_exact_values() {
        let mut s = Series::zeroed(2);
        for k in 0..2 {
            let row = s.row_mut(k);
            row[0] = k as f64 * 1e-3;
            for (j, x) in row[1..].iter_mut().enumerate() {
                *x = (k * 1000 + j) as f64 + 0.1;
            }
        }
        let dir = std::env::temp_dir().join(format!("hydroarm_series_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.csv");
        write_csv(&s, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let head: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(head.len(), ROW_LEN);
        assert_eq!(head[1], "q[1]");
        assert_eq!(head[1 + 2 * N], "q_d[1]");
        assert_eq!(head[ROW_LEN - 1], "tau_f[7]");
        let vals: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(vals[0], 1e-3);
        for (c, g) in Group::CSV.iter().enumerate() {
            for i in 0..N {
                assert_eq!(vals[1 + c * N + i], s.at(1, *g)[i], "{}[{}]", g.name(), i + 1);
            }
        }
    }
}
