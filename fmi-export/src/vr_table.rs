//! Value reference -> the facts every fmi2Get*/fmi2Set* checks per value, derived once per
//! instance from the variable table: the fast path of those calls is one bounds-checked load
//! of a [`Slot`] (24 bytes) and two or three compares per value. The slow path (the error
//! messages) still reads the [`Variable`]; both answer from the same table (tested below).
use crate::state::{MachineState, ALL};
use crate::variable::{BaseType, Causality, Kind, Variable};
use std::collections::HashMap;

/// What fmi2Get*/fmi2Set* check per value of one variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slot {
    /// [min, max] of a Real (-inf / +inf where absent); unused for the other types.
    pub lo: f64,
    pub hi: f64,
    /// Index of the variable in the table (`NONE`: no variable has this value reference).
    pub var: u32,
    pub ty: BaseType,
    /// 1 + `ty` for a variable other than the independent one, 0 otherwise: the one byte the
    /// per-value check of fmi2GetReal compares.
    plain: u8,
    /// `MachineState::bit()` of every state in which fmi2Set* may write the variable
    /// (exactly [`Variable::settable_in`] of each state).
    pub settable: u8,
    /// The independent variable: its value is the instance time, not the model's.
    pub independent: bool,
    /// Causality input: written without a rollback copy of the model.
    pub input: bool,
}

impl Slot {
    const NONE: u32 = u32::MAX;
    /// A value reference without a variable (a hole of the dense index).
    const ABSENT: Slot = Slot {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        var: Self::NONE,
        ty: BaseType::Real,
        plain: 0,
        settable: 0,
        independent: false,
        input: false,
    };

    fn of(var: usize, v: &Variable) -> Self {
        let settable = ALL
            .iter()
            .filter(|&&s| v.settable_in(s))
            .fold(0u8, |m, &s| m | s.bit() as u8);
        let (lo, hi) = match v.kind {
            Kind::Real { min, max, .. } => (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY)),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let ty = v.kind.base_type();
        let independent = v.causality == Causality::Independent;
        Slot {
            lo,
            hi,
            var: var as u32,
            ty,
            plain: if independent { 0 } else { 1 + ty as u8 },
            settable,
            independent,
            input: v.causality == Causality::Input,
        }
    }

    /// Whether fmi2Set* may write the variable in `state`.
    #[inline]
    pub fn settable_in(&self, state: MachineState) -> bool {
        u16::from(self.settable) & state.bit() != 0
    }

    /// Whether `x` may be written into this Real: finite and within [min, max] (the fast form
    /// of the check `Instance::set_real` spells out with its messages).
    #[inline]
    pub fn real_ok(&self, x: f64) -> bool {
        x.is_finite() && x >= self.lo && x <= self.hi
    }
}

enum Index {
    /// By value reference, when they are small (< 2^16; every model of this workspace is
    /// below 1000); holes are [`Slot::ABSENT`].
    Dense(Vec<Slot>),
    Hashed(HashMap<u32, Slot>),
}

/// The slots of a variable table by value reference.
pub(crate) struct VrTable {
    index: Index,
}

impl VrTable {
    /// Largest value reference of the dense index.
    const DENSE_MAX: u32 = 1 << 16;

    pub fn new(vars: &[Variable]) -> Self {
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let slots = vars.iter().enumerate().map(|(i, v)| (v.vr, Slot::of(i, v)));
        // The last of aliases wins (in both forms).
        let index = if max < Self::DENSE_MAX && vars.len() < Slot::NONE as usize {
            let mut t = vec![Slot::ABSENT; max as usize + 1];
            for (vr, s) in slots {
                t[vr as usize] = s;
            }
            Index::Dense(t)
        } else {
            Index::Hashed(slots.collect())
        };
        VrTable { index }
    }

    /// The slot of `vr`; `None` if no variable has that value reference.
    #[inline]
    pub fn get(&self, vr: u32) -> Option<&Slot> {
        match &self.index {
            Index::Dense(t) => t.get(vr as usize).filter(|s| s.var != Slot::NONE),
            Index::Hashed(m) => Self::hashed(m, vr),
        }
    }

    /// Whether `vr` is a variable of type `ty` other than the independent variable: the
    /// per-value check of the fast path of fmi2GetReal.
    #[inline]
    pub fn is_plain(&self, vr: u32, ty: BaseType) -> bool {
        let key = 1 + ty as u8;
        match &self.index {
            Index::Dense(t) => t.get(vr as usize).is_some_and(|s| s.plain == key),
            Index::Hashed(m) => Self::hashed(m, vr).is_some_and(|s| s.plain == key),
        }
    }

    #[inline(never)]
    fn hashed(m: &HashMap<u32, Slot>, vr: u32) -> Option<&Slot> {
        m.get(&vr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variable::Variability;

    fn table() -> Vec<Variable> {
        vec![
            Variable::time(0),
            Variable::real(1, "m", "").parameter(1.0).min(1e-6),
            Variable::real(2, "k", "").tunable(4.0).min(0.0).max(10.0),
            Variable::real(3, "F", "").input(0.0),
            Variable::real(4, "x", "").output(),
            Variable::real(5, "c", "").output().variability(Variability::Constant),
            Variable::real(6, "p", "").calculated_parameter(),
            Variable::integer(7, "n", "").parameter(3).min(1.0),
            Variable::boolean(8, "on", "").input(true),
            Variable::string(9, "label", "").parameter("a"),
            Variable::enumeration(11, "e", "", "E").tunable(1),
            // an alias of x: the last one wins
            Variable::real(4, "x_alias", "").output(),
        ]
    }

    /// The slot agrees with the variable (found by a linear search, last alias winning) for
    /// every value reference, type and state: the fast path checks what the slow path checks.
    #[test]
    fn slots_agree_with_the_variables() {
        let vars = table();
        let t = VrTable::new(&vars);
        for vr in 0..20 {
            let v = vars.iter().enumerate().rev().find(|(_, v)| v.vr == vr);
            let s = t.get(vr);
            assert_eq!(s.is_some(), v.is_some(), "vr {vr}");
            let (Some(s), Some((i, v))) = (s, v) else { continue };
            assert_eq!(s.var as usize, i);
            assert_eq!(s.ty, v.kind.base_type());
            assert_eq!(s.independent, v.causality == Causality::Independent);
            assert_eq!(s.input, v.causality == Causality::Input);
            for st in ALL {
                assert_eq!(s.settable_in(st), v.settable_in(st), "vr {vr} in {st:?}");
            }
        }
        for vr in 0..20 {
            let v = vars.iter().rev().find(|v| v.vr == vr);
            for ty in [BaseType::Real, BaseType::Integer, BaseType::Boolean, BaseType::String] {
                let want = v.is_some_and(|v| v.kind.base_type() == ty && v.causality != Causality::Independent);
                assert_eq!(t.is_plain(vr, ty), want, "vr {vr} {ty:?}");
            }
        }
        let s = |vr| *t.get(vr).unwrap();
        assert!(s(2).real_ok(0.0) && s(2).real_ok(10.0) && s(2).real_ok(3.5));
        assert!(!s(2).real_ok(-1e-300) && !s(2).real_ok(10.000001));
        assert!(!s(3).real_ok(f64::NAN) && !s(3).real_ok(f64::INFINITY) && !s(3).real_ok(f64::NEG_INFINITY));
        assert!(s(3).real_ok(-1e300) && s(3).real_ok(1e300));
        assert!(!s(1).real_ok(0.0) && s(1).real_ok(1e-6));
    }

    #[test]
    fn large_value_references_are_hashed() {
        let vars = vec![
            Variable::time(0),
            Variable::real(1 << 20, "F", "").input(0.0),
            Variable::real(7, "x", "").output(),
        ];
        let t = VrTable::new(&vars);
        assert!(matches!(t.index, Index::Hashed(_)));
        assert_eq!(t.get(1 << 20).map(|s| (s.var, s.input)), Some((1, true)));
        assert!(t.get(1 << 19).is_none());
        assert_eq!(t.get(7).map(|s| s.var), Some(2));
        assert_eq!(t.get(8), None);
        assert!(t.get(0).unwrap().independent);
        assert!(t.is_plain(1 << 20, BaseType::Real) && !t.is_plain(1 << 20, BaseType::Integer));
        assert!(!t.is_plain(0, BaseType::Real) && !t.is_plain(8, BaseType::Real));
    }
}
