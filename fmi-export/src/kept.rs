//! The value-reference lists a co-simulation master passes to fmi2GetReal / fmi2SetReal every
//! step, kept once validated (`Instance::get_real`, `Instance::set_real`): the list itself,
//! compared with the next call's in one go, and its runs of consecutive value references,
//! through which the values are copied block by block ([`FmuModel::real_run`],
//! [`FmuModel::real_input_run_mut`]) instead of one `get_real` / `set_real` per value.
use crate::model::{FmuError, FmuModel};

/// A validated list of value references and its runs of consecutive ones.
#[derive(Debug, Default)]
pub(crate) struct KeptList {
    vrs: Vec<u32>,
    /// Each maximal run `vr, vr + 1, ...` of `vrs`, in order, split where a stretch the
    /// model's flat block holds begins or ends; together they cover `vrs`.
    runs: Vec<Run>,
}

/// One run of a kept list: `len` value references `first, first + 1, ...` at `vrs[at..]`,
/// and, if the model's flat block holds the whole run, its offset there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    at: u32,
    len: u32,
    first: u32,
    /// Offset of `first` in the model's flat block ([`FmuModel::real_block_offset`] /
    /// [`FmuModel::real_input_block_offset`], resolved when the list is kept; they depend on
    /// the model type only), or [`NO_BLOCK`].
    off: u32,
}

/// [`Run::off`] of a run the model's block does not hold whole.
const NO_BLOCK: u32 = u32::MAX;

impl Run {
    /// The index range of the run in the list (and in the call's values).
    #[inline(always)]
    fn range(self) -> std::ops::Range<usize> {
        self.at as usize..self.at as usize + self.len as usize
    }

    /// The index range of the run in the model's flat block, if it has one.
    #[inline(always)]
    fn block(self) -> Option<std::ops::Range<usize>> {
        (self.off != NO_BLOCK).then(|| self.off as usize..self.off as usize + self.len as usize)
    }
}

impl KeptList {
    /// Whether `vrs` is the kept list.
    #[inline]
    pub fn is(&self, vrs: &[u32]) -> bool {
        vrs == self.vrs.as_slice()
    }

    #[cfg(test)]
    pub fn vrs(&self) -> &[u32] {
        &self.vrs
    }

    /// Keep `vrs` (the allocations reused: none once the longest list was seen), each run's
    /// offset in the model's flat block resolved by `offset` (the model type's
    /// [`FmuModel::real_block_offset`] or [`FmuModel::real_input_block_offset`]).
    pub fn keep(&mut self, vrs: &[u32], offset: impl Fn(u32) -> Option<(usize, usize)>) {
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        self.runs.clear();
        let mut k = 0;
        while k < vrs.len() {
            let mut j = 1;
            while k + j < vrs.len() && vrs[k + j] == vrs[k].wrapping_add(j as u32) {
                j += 1;
            }
            // Split into the stretches the block holds (up to where it ends) and the others.
            let end = k + j;
            let in_block = |vr: u32| match offset(vr) {
                Some((off, len)) if len > 0 && off < NO_BLOCK as usize => Some((off as u32, len)),
                _ => None,
            };
            while k < end {
                let (m, off) = match in_block(vrs[k]) {
                    Some((off, len)) => (len.min(end - k), off),
                    None => {
                        let mut m = 1;
                        while k + m < end && in_block(vrs[k + m]).is_none() {
                            m += 1;
                        }
                        (m, NO_BLOCK)
                    }
                };
                self.runs.push(Run {
                    at: k as u32,
                    len: m as u32,
                    first: vrs[k],
                    off,
                });
                k += m;
            }
        }
    }

    /// The Reals of the kept list into `out` (of its length), run by run: a run in the
    /// model's flat block ([`FmuModel::real_block`], offset resolved at keep time) copied
    /// from there at once, bounds-checked; else a run the model
    /// holds whole ([`FmuModel::real_run`] of its first vr at least as long) copied at once,
    /// any other through [`read_run`] (the model's shorter runs, else one `get_real` per
    /// value). Exactly what [`read_reals`] gives for this list.
    #[inline]
    pub fn read<M: FmuModel>(&self, model: &M, out: &mut [f64]) -> Result<(), FmuError> {
        let out = &mut out[..self.vrs.len()];
        for &r in &self.runs {
            let out = &mut out[r.range()];
            if let Some(src) = r.block().and_then(|b| model.real_block().get(b)) {
                copy_short(out, src);
                continue;
            }
            match model.real_run(r.first) {
                Some(run) if run.len() >= out.len() => copy_short(out, &run[..out.len()]),
                _ => read_run(model, r.first, out)?,
            }
        }
        Ok(())
    }

    /// `vals` (of the kept list's length) into the model, run by run: into its flat block
    /// ([`FmuModel::real_input_block_mut`], offset resolved at keep time, bounds-checked),
    /// else into a run the model
    /// holds whole ([`FmuModel::real_input_run_mut`]) at once, any other through
    /// [`write_run`], in the order of the list. The same writes as one `set_real` per value.
    #[inline]
    pub fn write<M: FmuModel>(&self, model: &mut M, vals: &[f64]) -> Result<(), FmuError> {
        let vals = &vals[..self.vrs.len()];
        for &r in &self.runs {
            let vals = &vals[r.range()];
            if let Some(dst) = r.block().and_then(|b| model.real_input_block_mut().get_mut(b)) {
                copy_short(dst, vals);
                continue;
            }
            match model.real_input_run_mut(r.first) {
                Some(run) if run.len() >= vals.len() => copy_short(&mut run[..vals.len()], vals),
                _ => write_run(model, r.first, vals)?,
            }
        }
        Ok(())
    }
}

/// The values of `first, first + 1, ...` into `out`, through the model's runs where it has
/// them (shorter than `out` here), else one `get_real` each: a kept run the model does not
/// hold whole.
#[inline(never)]
fn read_run<M: FmuModel>(model: &M, first: u32, out: &mut [f64]) -> Result<(), FmuError> {
    let n = out.len();
    let mut j = 0;
    while j < n {
        let vr = first.wrapping_add(j as u32);
        match model.real_run(vr) {
            Some(run) if !run.is_empty() => {
                let m = run.len().min(n - j);
                copy_short(&mut out[j..j + m], &run[..m]);
                j += m;
            }
            _ => {
                out[j] = model.get_real(vr)?;
                j += 1;
            }
        }
    }
    Ok(())
}

/// `vals` into `first, first + 1, ...`, through the model's input runs where it has them
/// (shorter than `vals` here), else one `set_real` each, in order.
#[inline(never)]
fn write_run<M: FmuModel>(model: &mut M, first: u32, vals: &[f64]) -> Result<(), FmuError> {
    let n = vals.len();
    let mut j = 0;
    while j < n {
        let vr = first.wrapping_add(j as u32);
        match model.real_input_run_mut(vr) {
            Some(run) if !run.is_empty() => {
                let m = run.len().min(n - j);
                copy_short(&mut run[..m], &vals[j..j + m]);
                j += m;
            }
            _ => {
                model.set_real(vr, vals[j])?;
                j += 1;
            }
        }
    }
    Ok(())
}

/// The Reals of `vrs` into `out` (same length), every vr a known Real of the model other than
/// the independent variable: run by run from [`FmuModel::real_run`] where the value references
/// are consecutive, else one [`FmuModel::get_real`] per value (a list not kept).
#[inline]
pub(crate) fn read_reals<M: FmuModel>(model: &M, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
    let n = vrs.len().min(out.len());
    let mut k = 0;
    while k < n {
        let vr = vrs[k];
        match model.real_run(vr) {
            Some(run) if !run.is_empty() => {
                // run[j] is the value of vr + j: the call's vrs continue the run for j
                // values, which are then copied at once.
                let m = run.len().min(n - k);
                let want = &vrs[k..k + m];
                let mut j = 1;
                while j < m && want[j] == vr.wrapping_add(j as u32) {
                    j += 1;
                }
                copy_short(&mut out[k..k + j], &run[..j]);
                k += j;
            }
            _ => {
                out[k] = model.get_real(vr)?;
                k += 1;
            }
        }
    }
    Ok(())
}

/// `dst.copy_from_slice(src)` for the short runs of an FMU (7 joint values, say), inline,
/// instead of a call into libc's memcpy, which costs more than the copy at this length: 4 to
/// 8 values as two blocks of four, the first from the start, the second ending at the end
/// (they overlap unless the length is 8, and the overlap is written twice, the same); below
/// four one by one; longer runs (not an FMU's joint blocks) by `copy_from_slice`. Without a
/// loop, so that a length the compiler does not know (a kept run's) is not turned into a
/// memcpy call either.
#[inline(always)]
pub(crate) fn copy_short(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len());
    let n = src.len();
    if n > 8 {
        dst.copy_from_slice(src);
    } else if n >= 4 {
        copy4(dst, src, 0);
        copy4(dst, src, n - 4);
    } else if n > 0 {
        // At most three values: as branches, so that it is not turned back into a memcpy call.
        dst[0] = src[0];
        if n > 1 {
            dst[1] = src[1];
            if n > 2 {
                dst[2] = src[2];
            }
        }
    }
}

/// The four values from `at` (`at + 4 <= len`).
#[inline(always)]
fn copy4(dst: &mut [f64], src: &[f64], at: usize) {
    let s: &[f64; 4] = src[at..at + 4].try_into().unwrap();
    let d: &mut [f64; 4] = (&mut dst[at..at + 4]).try_into().unwrap();
    *d = *s;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_the_list() {
        let mut k = KeptList::default();
        k.keep(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0], |_| None);
        let runs = |k: &KeptList| k.runs.iter().map(|r| (r.at, r.len, r.first)).collect::<Vec<_>>();
        assert_eq!(
            runs(&k),
            vec![(0, 3, 100), (3, 2, 120), (5, 1, 7), (6, 2, 9), (8, 2, u32::MAX)]
        );
        assert!(k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0]));
        assert!(!k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX]));
        k.keep(&[], |_| None);
        assert!(k.runs.is_empty() && k.is(&[]));
        k.keep(&[5, 5, 6], |_| None);
        assert_eq!(runs(&k), vec![(0, 1, 5), (1, 2, 5)]);
        assert!(k.runs.iter().all(|r| r.off == NO_BLOCK));
    }

    /// A run is split where the block's stretches begin and end; each piece in the block
    /// gets its offset.
    #[test]
    fn block_offsets_of_whole_runs_only() {
        // vrs 10..=16 at offset 3 (7 values), 20..=22 at offset 40 (3 values).
        let offset = |vr: u32| match vr {
            10..=16 => Some((3 + (vr - 10) as usize, (17 - vr) as usize)),
            20..=22 => Some((40 + (vr - 20) as usize, (23 - vr) as usize)),
            _ => None,
        };
        let mut k = KeptList::default();
        k.keep(&[10, 11, 12, 13, 14, 15, 16, 21, 22, 20, 21, 22, 23, 5, 12, 13], offset);
        let offs = k.runs.iter().map(|r| (r.first, r.len, r.off)).collect::<Vec<_>>();
        assert_eq!(
            offs,
            vec![
                (10, 7, 3),
                (21, 2, 41),
                (20, 3, 40),
                (23, 1, NO_BLOCK),
                (5, 1, NO_BLOCK),
                (12, 2, 5)
            ]
        );
        assert_eq!(k.runs[0].block(), Some(3..10));
        assert_eq!(k.runs[3].block(), None);
        let covered = k.runs.iter().map(|r| r.range()).collect::<Vec<_>>();
        assert_eq!(covered, vec![0..7, 7..9, 9..12, 12..13, 13..14, 14..16]);
        // Outside the block, consecutive vrs up to where the block begins are one run.
        k.keep(&[7, 8, 9, 10, 11, 30, 31], offset);
        let offs = k.runs.iter().map(|r| (r.first, r.len, r.off)).collect::<Vec<_>>();
        assert_eq!(offs, vec![(7, 3, NO_BLOCK), (10, 2, 3), (30, 2, NO_BLOCK)]);
    }

    #[test]
    fn copy_short_copies_every_length() {
        for n in 0..20 {
            let src: Vec<f64> = (0..n).map(|i| i as f64 + 0.5).collect();
            let mut dst = vec![f64::NAN; n];
            copy_short(&mut dst, &src);
            assert_eq!(dst, src);
        }
    }
}
