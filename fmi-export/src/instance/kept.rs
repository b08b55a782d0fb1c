//! The value-reference lists a co-simulation master passes to fmi2GetReal / fmi2SetReal every
//! step, kept once validated: the list itself, compared with the next call's in one go, and
//! its runs (consecutive value references of one declaration stored in a field), through
//! which the values are copied slice by slice instead of one lookup per value. A model author
//! never sees this: it follows from the declarations.
use crate::declare::{Access, FieldGet, FieldGetMut, Typed};
use crate::model::{FmuError, FmuModel};
use crate::state::MachineState;
use crate::table::{Slot, Table};
use crate::variable::BaseType;

/// A validated list of value references and its runs.
pub(crate) struct KeptList<M> {
    vrs: Vec<u32>,
    /// In order, covering `vrs`.
    runs: Vec<Run<M>>,
}

impl<M> Default for KeptList<M> {
    fn default() -> Self {
        KeptList { vrs: Vec::new(), runs: Vec::new() }
    }
}

/// One run of a kept list: `len` values at `vrs[at..]`, elements `elem..elem + len` of one
/// declaration stored in a field (its accessors resolved when the list is kept); or (`field`
/// `None`) the one value of `vr`, read through its declaration.
struct Run<M> {
    at: u32,
    len: u32,
    elem: u32,
    vr: u32,
    field: Option<(FieldGet<M, f64>, FieldGetMut<M, f64>)>,
}

impl<M> Run<M> {
    /// The index range of the run in the list (and in the call's values).
    #[inline(always)]
    fn range(&self) -> std::ops::Range<usize> {
        self.at as usize..self.at as usize + self.len as usize
    }
    /// The index range of the run in its declaration's field.
    #[inline(always)]
    fn elems(&self) -> std::ops::Range<usize> {
        self.elem as usize..self.elem as usize + self.len as usize
    }
}

impl<M> KeptList<M> {
    /// Whether `vrs` is the kept list.
    #[inline]
    pub fn is(&self, vrs: &[u32]) -> bool {
        vrs == self.vrs.as_slice()
    }

    #[cfg(test)]
    pub fn vrs(&self) -> &[u32] {
        &self.vrs
    }

    /// Keep `vrs`, every one a known variable of `table` (the allocations reused: none once
    /// the longest list was seen).
    pub fn keep(&mut self, vrs: &[u32], table: &Table<M>) {
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        self.runs.clear();
        let mut k = 0;
        while k < vrs.len() {
            let s = *table.get(vrs[k]).expect("a checked list");
            let field = match &table.decls[s.decl as usize].typed {
                Typed::Real { access: Access::Field { get, get_mut }, .. } => Some((get.clone(), get_mut.clone())),
                _ => None,
            };
            let mut run = Run { at: k as u32, len: 1, elem: s.elem, vr: vrs[k], field };
            if s.field {
                // The next value references of the same declaration, element after element.
                while k + (run.len as usize) < vrs.len() {
                    let j = run.len;
                    let next = table.get(vrs[k + j as usize]);
                    match next {
                        Some(n) if n.decl == s.decl && n.elem == s.elem + j && vrs[k + j as usize] == run.vr + j => {
                            run.len += 1
                        }
                        _ => break,
                    }
                }
            }
            k += run.len as usize;
            self.runs.push(run);
        }
    }

    /// The Reals of the kept list into `out` (of its length), run by run: a field's run copied
    /// at once, any other value read through its declaration. Exactly what one read per value
    /// gives.
    #[inline]
    pub fn read(&self, table: &Table<M>, model: &mut M, out: &mut [f64]) -> Result<(), FmuError>
    where
        M: FmuModel,
    {
        let out = &mut out[..self.vrs.len()];
        for r in &self.runs {
            let out = &mut out[r.range()];
            match &r.field {
                Some((get, _)) => match get(model).get(r.elems()) {
                    Some(src) => copy_short(out, src),
                    None => return Err(short(r)),
                },
                None => out[0] = read_one(table, model, r.vr)?,
            }
        }
        Ok(())
    }

    /// `vals` (of the kept list's length) into the model, run by run, in the order of the
    /// list: the same writes as one per value.
    #[inline]
    pub fn write(&self, table: &Table<M>, model: &mut M, vals: &[f64]) -> Result<(), FmuError>
    where
        M: FmuModel,
    {
        let vals = &vals[..self.vrs.len()];
        for r in &self.runs {
            let vals = &vals[r.range()];
            match &r.field {
                Some((_, get_mut)) => match get_mut(model).get_mut(r.elems()) {
                    Some(dst) => copy_short(dst, vals),
                    None => return Err(short(r)),
                },
                None => {
                    let s = *table.get(r.vr).expect("a checked list");
                    table.write(model, &s, vals[0])?;
                }
            }
        }
        Ok(())
    }
}

#[cold]
fn short<M>(r: &Run<M>) -> FmuError {
    FmuError::new(format!("the model's field holds no elements {:?}", r.elems()))
}

#[inline(never)]
fn read_one<M: FmuModel>(table: &Table<M>, model: &mut M, vr: u32) -> Result<f64, FmuError> {
    let s = *table.get(vr).expect("a checked list");
    table.read(model, &s)
}

/// The list of the last fmi2SetReal of at least [`super::KEPT_LIST_MIN`] inputs (every vr a
/// Real input stored in a field, settable in `state`), with each value's [min, max]: the same
/// list in the same state is checked per value only for finiteness and bounds, and written run
/// by run ([`KeptList::write`]) without the per-value slot lookups and without a rollback
/// copy (a field cannot refuse a value).
pub(crate) struct KeptInputs<M> {
    /// The state the list was checked in; `None`: no list kept.
    pub state: Option<MachineState>,
    pub list: KeptList<M>,
    /// min and max of each value of the list, clamped to the finite range
    /// ([`KeptInputs::finite_bounds`]), apart so that the check of a call's values vectorises.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// No value of the list has a finite bound (every `lo` is -f64::MAX, every `hi`
    /// f64::MAX): the check of `lo <= x <= hi` is then exactly "finite".
    pub unbounded: bool,
}

impl<M> Default for KeptInputs<M> {
    fn default() -> Self {
        KeptInputs { state: None, list: KeptList::default(), lo: Vec::new(), hi: Vec::new(), unbounded: false }
    }
}

impl<M> KeptInputs<M> {
    /// [min, max] (-inf / +inf where absent) as [max(min, -f64::MAX), min(max, f64::MAX)]:
    /// `lo <= x <= hi` then holds exactly when x is finite and within [min, max] (NaN fails
    /// both comparisons, -inf the first, +inf the second), the check of `Slot::real_ok` in
    /// two comparisons. A NaN bound stays NaN (nothing passes, as in `real_ok`).
    pub fn finite_bounds(min: f64, max: f64) -> (f64, f64) {
        let lo = if min.is_nan() { min } else { min.max(-f64::MAX) };
        let hi = if max.is_nan() { max } else { max.min(f64::MAX) };
        (lo, hi)
    }

    /// Keep `vrs` if every one is a Real input stored in a field and settable in `state`.
    pub fn keep(&mut self, vrs: &[u32], table: &Table<M>, state: MachineState) {
        let ok = |s: &Slot| s.input && s.field && s.ty == BaseType::Real && s.settable_in(state);
        self.state = None;
        if !vrs.iter().all(|&vr| table.get(vr).is_some_and(ok)) {
            return;
        }
        self.list.keep(vrs, table);
        self.lo.clear();
        self.hi.clear();
        for s in vrs.iter().filter_map(|&vr| table.get(vr)) {
            let (lo, hi) = Self::finite_bounds(s.lo, s.hi);
            self.lo.push(lo);
            self.hi.push(hi);
        }
        self.unbounded = self.lo.iter().all(|&lo| lo == -f64::MAX) && self.hi.iter().all(|&hi| hi == f64::MAX);
        self.state = Some(state);
    }
}

/// `dst.copy_from_slice(src)` for the short runs of an FMU (7 joint values, say), inline,
/// instead of a call into libc's memcpy, which costs more than the copy at this length: 4 to
/// 8 values as two blocks of four, the first from the start, the second ending at the end
/// (they overlap unless the length is 8, and the overlap is written twice, the same); below
/// four one by one; longer runs by `copy_from_slice`.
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
    use crate::instance::test_model::Sum;

    /// Runs stop where the value references or the declaration change; values outside a
    /// field are runs of one.
    #[test]
    fn runs_follow_the_declarations() {
        let t = Table::<Sum>::new().unwrap();
        let mut k = KeptList::default();
        // u[1..8] are vr 1..=8 (one field), y 9 (computed), k 10 (a field of one).
        k.keep(&[1, 2, 3, 9, 10, 5, 6, 8, 7, 1], &t);
        let runs: Vec<(u32, u32, u32, bool)> = k.runs.iter().map(|r| (r.at, r.len, r.vr, r.field.is_some())).collect();
        assert_eq!(
            runs,
            vec![
                (0, 3, 1, true),
                (3, 1, 9, false),
                (4, 1, 10, true),
                (5, 2, 5, true),
                (7, 1, 8, true),
                (8, 1, 7, true),
                (9, 1, 1, true)
            ]
        );
        assert!(k.is(&[1, 2, 3, 9, 10, 5, 6, 8, 7, 1]) && !k.is(&[1, 2, 3]));
        k.keep(&[], &t);
        assert!(k.runs.is_empty() && k.is(&[]));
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

    /// The kept list's two comparisons accept exactly what `Slot::real_ok` accepts, for
    /// bounds absent, finite, infinite or NaN and values at and around them.
    #[test]
    fn finite_bounds_check_is_real_ok() {
        let inf = f64::INFINITY;
        let bounds = [-inf, -f64::MAX, -1.0, -0.0, 0.0, 1e-300, 2.5, f64::MAX, inf, f64::NAN];
        let xs = [f64::NAN, -inf, inf, -f64::MAX, f64::MAX, -1.0, -0.0, 0.0, 1e-300, 2.5, 3.0, -2.0];
        for &min in &bounds {
            for &max in &bounds {
                let (lo, hi) = KeptInputs::<()>::finite_bounds(min, max);
                for &x in &xs {
                    let real_ok = x.is_finite() && x >= min && x <= max;
                    assert_eq!((x >= lo) & (x <= hi), real_ok, "x {x} in [{min}, {max}]");
                }
            }
        }
    }
}
