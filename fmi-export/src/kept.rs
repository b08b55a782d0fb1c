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
    /// Each maximal run `vr, vr + 1, ...` of `vrs`, in order; together they cover `vrs`.
    runs: Vec<Run>,
}

/// One run of a kept list: `len` value references `first, first + 1, ...` at `vrs[at..]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    at: u32,
    len: u32,
    first: u32,
}

impl Run {
    /// The index range of the run in the list (and in the call's values).
    #[inline(always)]
    fn range(self) -> std::ops::Range<usize> {
        self.at as usize..self.at as usize + self.len as usize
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

    /// Keep `vrs` (the allocations reused: none once the longest list was seen).
    pub fn keep(&mut self, vrs: &[u32]) {
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        self.runs.clear();
        let mut k = 0;
        while k < vrs.len() {
            let mut j = 1;
            while k + j < vrs.len() && vrs[k + j] == vrs[k].wrapping_add(j as u32) {
                j += 1;
            }
            self.runs.push(Run { at: k as u32, len: j as u32, first: vrs[k] });
            k += j;
        }
    }

    /// The Reals of the kept list into `out` (of its length), run by run: a run the model
    /// holds whole ([`FmuModel::real_run`] of its first vr at least as long) copied at once,
    /// any other through [`read_run`] (the model's shorter runs, else one `get_real` per
    /// value). Exactly what [`read_reals`] gives for this list.
    #[inline]
    pub fn read<M: FmuModel>(&self, model: &M, out: &mut [f64]) -> Result<(), FmuError> {
        let out = &mut out[..self.vrs.len()];
        for &r in &self.runs {
            let out = &mut out[r.range()];
            match model.real_run(r.first) {
                Some(run) if run.len() >= out.len() => copy_short(out, &run[..out.len()]),
                _ => read_run(model, r.first, out)?,
            }
        }
        Ok(())
    }

    /// `vals` (of the kept list's length) into the model, run by run: into a run the model
    /// holds whole ([`FmuModel::real_input_run_mut`]) at once, any other through
    /// [`write_run`], in the order of the list. The same writes as one `set_real` per value.
    #[inline]
    pub fn write<M: FmuModel>(&self, model: &mut M, vals: &[f64]) -> Result<(), FmuError> {
        let vals = &vals[..self.vrs.len()];
        for &r in &self.runs {
            let vals = &vals[r.range()];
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
/// instead of a call into libc's memcpy, which costs more than the copy at this length: from
/// four values on as blocks of four, the last block ending at the end (it overlaps the one
/// before unless the length is a multiple of four, and writes those values again, the same),
/// so a run of 5 to 8 values is two loads and two stores of four; below four one by one.
#[inline(always)]
pub(crate) fn copy_short(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len());
    let n = src.len();
    if n >= 4 {
        let mut i = 0;
        while i + 4 < n {
            copy4(dst, src, i);
            i += 4;
        }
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
        k.keep(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0]);
        let runs = |k: &KeptList| k.runs.iter().map(|r| (r.at, r.len, r.first)).collect::<Vec<_>>();
        assert_eq!(runs(&k), vec![(0, 3, 100), (3, 2, 120), (5, 1, 7), (6, 2, 9), (8, 2, u32::MAX)]);
        assert!(k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0]));
        assert!(!k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX]));
        k.keep(&[]);
        assert!(k.runs.is_empty() && k.is(&[]));
        k.keep(&[5, 5, 6]);
        assert_eq!(runs(&k), vec![(0, 1, 5), (1, 2, 5)]);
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
