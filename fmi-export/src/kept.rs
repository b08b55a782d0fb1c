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
    /// (first index into `vrs`, length) of each maximal run `vr, vr + 1, ...` of `vrs`, in
    /// order; together they cover `vrs`.
    runs: Vec<(u32, u32)>,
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
            self.runs.push((k as u32, j as u32));
            k += j;
        }
    }

    /// The Reals of the kept list into `out` (of its length), run by run: a run of the
    /// model's ([`FmuModel::real_run`]) copied at once, else one `get_real` per value.
    /// Exactly what [`read_reals`] gives for this list.
    #[inline]
    pub fn read<M: FmuModel>(&self, model: &M, out: &mut [f64]) -> Result<(), FmuError> {
        let out = &mut out[..self.vrs.len()];
        for &(k, n) in &self.runs {
            let (k, n) = (k as usize, n as usize);
            let (first, out) = (self.vrs[k], &mut out[k..k + n]);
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
        }
        Ok(())
    }

    /// `vals` (of the kept list's length) into the model, run by run: into a run of the
    /// model's ([`FmuModel::real_input_run_mut`]) at once, else one `set_real` per value,
    /// in the order of the list. The same writes as one `set_real` per value.
    #[inline]
    pub fn write<M: FmuModel>(&self, model: &mut M, vals: &[f64]) -> Result<(), FmuError> {
        let vals = &vals[..self.vrs.len()];
        for &(k, n) in &self.runs {
            let (k, n) = (k as usize, n as usize);
            let (first, vals) = (self.vrs[k], &vals[k..k + n]);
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
        }
        Ok(())
    }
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

/// `dst.copy_from_slice(src)` for the short runs of an FMU (7 joint values, say): whole
/// blocks of four and the rest one by one, inline, instead of a call into libc's memcpy,
/// which costs more than the copy at this length.
#[inline(always)]
pub(crate) fn copy_short(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len());
    let mut d = dst.chunks_exact_mut(4);
    let mut s = src.chunks_exact(4);
    for (d, s) in (&mut d).zip(&mut s) {
        let s: &[f64; 4] = s.try_into().unwrap();
        let d: &mut [f64; 4] = d.try_into().unwrap();
        *d = *s;
    }
    let (d, s) = (d.into_remainder(), s.remainder());
    // At most three values: as branches, so that it is not turned back into a memcpy call.
    if !s.is_empty() {
        d[0] = s[0];
        if s.len() > 1 {
            d[1] = s[1];
            if s.len() > 2 {
                d[2] = s[2];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_the_list() {
        let mut k = KeptList::default();
        k.keep(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0]);
        assert_eq!(k.runs, vec![(0, 3), (3, 2), (5, 1), (6, 2), (8, 2)]);
        assert!(k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX, 0]));
        assert!(!k.is(&[100, 101, 102, 120, 121, 7, 9, 10, u32::MAX]));
        k.keep(&[]);
        assert!(k.runs.is_empty() && k.is(&[]));
        k.keep(&[5, 5, 6]);
        assert_eq!(k.runs, vec![(0, 1), (1, 2)]);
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
