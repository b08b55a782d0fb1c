//! The declarations of a model expanded into the FMI 2.0 table: one [`Variable`] per scalar
//! (what modelDescription.xml lists), and per value reference a [`Slot`] with what every
//! fmi2Get*/fmi2Set* checks per value and where the value lives (declaration, element).
//! Built from `M::declare` once per process at the first fmi2Instantiate ([`Shared`]) and read
//! by every instance; the only place where declarations become value references, names,
//! starts and dependencies.
use crate::declare::{Access, Declaration, Declarations, Deps, Start, Starts, Typed};
use crate::description::check_table;
use crate::model::{FmuError, FmuModel};
use crate::state::{MachineState, ALL};
use crate::variable::{BaseType, Causality, Initial, Kind, Variable};
use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

/// What fmi2Get*/fmi2Set* check per value of one scalar, and where it lives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slot {
    /// [min, max] of a Real (-inf / +inf where absent); unused for the other types.
    pub lo: f64,
    pub hi: f64,
    /// Index of the scalar in [`Table::vars`] (`NONE`: no variable has this value reference).
    pub var: u32,
    /// Its declaration (index into [`Table::decls`]) and element in it.
    pub decl: u32,
    pub elem: u32,
    pub ty: BaseType,
    /// 1 + `ty` for a variable other than the independent one, 0 otherwise: the one byte the
    /// per-value check of fmi2GetReal compares.
    plain: u8,
    /// `MachineState::bit()` of every state in which fmi2Set* may write the variable
    /// (exactly [`Variable::settable_in`] of each state).
    settable: u16,
    /// The independent variable: its value is the instance time, not the model's.
    pub independent: bool,
    /// Causality input: written without a rollback copy of the model when stored as a field.
    pub input: bool,
    /// Stored in a field of the model (a slice): writing it cannot fail, and runs of Reals
    /// are copied at once.
    pub field: bool,
}

impl Slot {
    const NONE: u32 = u32::MAX;
    /// A value reference without a variable (a hole of the dense index).
    const ABSENT: Slot = Slot {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        var: Self::NONE,
        decl: 0,
        elem: 0,
        ty: BaseType::Real,
        plain: 0,
        settable: 0,
        independent: false,
        input: false,
        field: false,
    };

    fn of<M>(var: usize, v: &Variable, decl: usize, elem: usize, d: &Declaration<M>) -> Self {
        let settable = ALL.iter().filter(|&&s| v.settable_in(s)).fold(0u16, |m, &s| m | s.bit());
        let (lo, hi) = match v.kind {
            Kind::Real { min, max, .. } => (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY)),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let ty = v.kind.base_type();
        let independent = v.causality == Causality::Independent;
        let field = match &d.typed {
            Typed::Time => false,
            Typed::Real { access, .. } => matches!(access, Access::Field { .. }),
            Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => matches!(access, Access::Field { .. }),
            Typed::Boolean { access } => matches!(access, Access::Field { .. }),
            Typed::String { access } => matches!(access, Access::Field { .. }),
        };
        Slot {
            lo,
            hi,
            var: var as u32,
            decl: decl as u32,
            elem: elem as u32,
            ty,
            plain: if independent { 0 } else { 1 + ty as u8 },
            settable,
            independent,
            input: v.causality == Causality::Input,
            field,
        }
    }

    /// Whether fmi2Set* may write the variable in `state`.
    #[inline]
    pub fn settable_in(&self, state: MachineState) -> bool {
        self.settable & state.bit() != 0
    }

    /// Whether `x` may be written into this Real: finite and within [min, max].
    #[inline]
    pub fn real_ok(&self, x: f64) -> bool {
        x.is_finite() && x >= self.lo && x <= self.hi
    }
}

enum Index {
    /// By value reference, when they are small (< 2^16); holes are [`Slot::ABSENT`].
    Dense(Vec<Slot>),
    Hashed(HashMap<u32, Slot>),
}

/// The expanded table of a model.
pub(crate) struct Table<M> {
    /// The FMI 2.0 scalar variables in the order of the modelDescription.
    pub vars: Vec<Variable>,
    /// Per scalar: its declaration and element (parallel to `vars`).
    pub places: Vec<(u32, u32)>,
    pub decls: Vec<Declaration<M>>,
    /// Model Exchange: the continuous states in the order of their derivatives in `vars`
    /// (the state vector's order): (index of the state, index of its derivative) in `vars`.
    pub states: Vec<(u32, u32)>,
    /// Starts written into a new model: (scalar index, value).
    starts: Vec<(usize, Start)>,
    index: Index,
    /// A model as [`Table::new_model`] makes it (`M::new`, the starts written), built at its
    /// first call: every later one is a clone. (A controller's `M::new` builds its fuzzy rule
    /// base and trajectory: fmi2Reset and fmi2Instantiate cost 4x less with the clone.)
    prototype: OnceLock<Result<M, FmuError>>,
}

/// The value type of a base type, and its access in a declaration.
pub(crate) trait Typ: Clone + 'static {
    const BASE: BaseType;
    fn access<M>(t: &Typed<M>) -> Option<&Access<M, Self>>;
    fn from_start(s: &Start) -> Option<Self>;
}

impl Typ for f64 {
    const BASE: BaseType = BaseType::Real;
    fn access<M>(t: &Typed<M>) -> Option<&Access<M, f64>> {
        match t {
            Typed::Real { access, .. } => Some(access),
            _ => None,
        }
    }
    fn from_start(s: &Start) -> Option<f64> {
        match s {
            Start::Real(x) => Some(*x),
            _ => None,
        }
    }
}
impl Typ for i32 {
    const BASE: BaseType = BaseType::Integer;
    fn access<M>(t: &Typed<M>) -> Option<&Access<M, i32>> {
        match t {
            Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => Some(access),
            _ => None,
        }
    }
    fn from_start(s: &Start) -> Option<i32> {
        match s {
            Start::Integer(x) => Some(*x),
            _ => None,
        }
    }
}
impl Typ for bool {
    const BASE: BaseType = BaseType::Boolean;
    fn access<M>(t: &Typed<M>) -> Option<&Access<M, bool>> {
        match t {
            Typed::Boolean { access } => Some(access),
            _ => None,
        }
    }
    fn from_start(s: &Start) -> Option<bool> {
        match s {
            Start::Boolean(x) => Some(*x),
            _ => None,
        }
    }
}
impl Typ for String {
    const BASE: BaseType = BaseType::String;
    fn access<M>(t: &Typed<M>) -> Option<&Access<M, String>> {
        match t {
            Typed::String { access } => Some(access),
            _ => None,
        }
    }
    fn from_start(s: &Start) -> Option<String> {
        match s {
            Start::String(x) => Some(x.clone()),
            _ => None,
        }
    }
}

fn start_of<M>(d: &Declaration<M>, k: usize) -> Option<Start> {
    match &d.start {
        None => None,
        Some(Starts::All(s)) => Some(s.clone()),
        Some(Starts::Each(f)) => Some(f(d.first + k)),
    }
}

/// The start of element `k` as the model holds it (stored declarations only).
fn stored_start<M>(d: &Declaration<M>, m: &M, k: usize) -> Option<Start> {
    Some(match &d.typed {
        Typed::Time => return None,
        Typed::Real { access, .. } => Start::Real(access.stored(m, k)?),
        Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => Start::Integer(access.stored(m, k)?),
        Typed::Boolean { access } => Start::Boolean(access.stored(m, k)?),
        Typed::String { access } => Start::String(access.stored(m, k)?),
    })
}

/// The scalar's kind (FMI type attributes) with its start.
fn kind_of<M>(d: &Declaration<M>, start: Option<&Start>) -> Result<Kind, String> {
    let wrong = || format!("{}: start value of another type", d.name);
    Ok(match &d.typed {
        Typed::Time | Typed::Real { .. } => {
            let (unit, min, max) = match &d.typed {
                Typed::Real { unit, min, max, .. } => (*unit, *min, *max),
                _ => (Some("s"), None, None),
            };
            let start = start.map(|s| f64::from_start(s).ok_or_else(wrong)).transpose()?;
            Kind::Real { start, unit, min, max }
        }
        Typed::Integer { min, max, .. } => {
            let start = start.map(|s| i32::from_start(s).ok_or_else(wrong)).transpose()?;
            Kind::Integer { start, min: *min, max: *max }
        }
        Typed::Enumeration { declared_type, .. } => {
            let start = start.map(|s| i32::from_start(s).ok_or_else(wrong)).transpose()?;
            Kind::Enumeration { declared_type, start }
        }
        Typed::Boolean { .. } => {
            Kind::Boolean { start: start.map(|s| bool::from_start(s).ok_or_else(wrong)).transpose()? }
        }
        Typed::String { .. } => {
            Kind::String { start: start.map(|s| String::from_start(s).ok_or_else(wrong)).transpose()? }
        }
    })
}

/// Length of a field's slice in `m`, if the declaration is stored in a field.
fn field_len<M>(d: &Declaration<M>, m: &M) -> Option<usize> {
    fn len<M, T>(a: &Access<M, T>, m: &M) -> Option<usize> {
        match a {
            Access::Field { get, .. } => Some(get(m).len()),
            _ => None,
        }
    }
    match &d.typed {
        Typed::Time => None,
        Typed::Real { access, .. } => len(access, m),
        Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => len(access, m),
        Typed::Boolean { access } => len(access, m),
        Typed::String { access } => len(access, m),
    }
}

/// The table of a model and its GUID, built at the first fmi2Instantiate of the process and
/// shared by all its instances: both are functions of the declarations alone and never change
/// once built, so this is a constant computed late, not state the instances share. (Under
/// AddressSanitizer building the table cost a few ms per fmi2Instantiate.) One `static` per
/// exported model, emitted by [`export_fmi2!`](crate::export_fmi2).
pub struct Shared<M> {
    cell: OnceLock<Built<M>>,
}

/// The table and GUID, or why the declarations are invalid.
type Built<M> = Result<(Arc<Table<M>>, String), String>;

impl<M> Shared<M> {
    #[allow(clippy::new_without_default)]
    pub const fn new() -> Self {
        Shared { cell: OnceLock::new() }
    }
}

impl<M: FmuModel> Shared<M> {
    /// The table and GUID, or why the declarations are invalid (the same answer every call).
    pub(crate) fn get(&self) -> Result<(&Arc<Table<M>>, &str), &str> {
        let built = self.cell.get_or_init(|| {
            let table = Table::<M>::new().map_err(|errs| format!("invalid variable table: {}", errs.join("; ")))?;
            let guid = crate::description::guid_of(&M::info(), &table.vars)
                .map_err(|e| format!("cannot compute GUID: {e}"))?;
            Ok((Arc::new(table), guid))
        });
        match built {
            Ok((t, g)) => Ok((t, g)),
            Err(e) => Err(e),
        }
    }
}

impl<M: FmuModel> Table<M> {
    /// The table of `M`, or every problem of its declarations.
    pub fn new() -> Result<Self, Vec<String>> {
        let mut d = Declarations::<M>::default();
        M::declare(&mut d);
        let probe = M::new();
        Self::expand(d.list, &probe)
    }

    fn expand(decls: Vec<Declaration<M>>, probe: &M) -> Result<Self, Vec<String>> {
        let mut errs = Vec::new();
        let (mut vars, mut places, mut starts) = (Vec::new(), Vec::new(), Vec::new());
        // Value references of each declaration, by its name and by each element's name.
        let mut by_key: HashMap<String, Vec<u32>> = HashMap::new();
        let mut by_name: HashMap<String, u32> = HashMap::new();
        let mut next = 0u32;
        for (di, d) in decls.iter().enumerate() {
            errs.extend(d.errors.iter().cloned());
            let n = d.count();
            if let Some(len) = field_len(d, probe) {
                if len != n {
                    errs.push(format!("{}: declared with {n} elements, its field holds {len}", d.name));
                    continue;
                }
            }
            if d.len.is_some() && n == 0 {
                errs.push(format!("{}: an array of no elements", d.name));
                continue;
            }
            let vr0 = d.vr.unwrap_or(next);
            let Some(end) = vr0.checked_add(n as u32).filter(|_| n <= u32::MAX as usize) else {
                errs.push(format!("{}: value references beyond 2^32", d.name));
                continue;
            };
            next = end;
            let needs_start =
                d.causality == Causality::Input || matches!(d.initial, Some(Initial::Exact | Initial::Approx));
            for k in 0..n {
                let vr = vr0 + k as u32;
                let name = d.element_name(k);
                let given = start_of(d, k);
                if let Some(s) = &given {
                    starts.push((vars.len(), s.clone()));
                }
                let start = match given {
                    Some(s) => Some(s),
                    None if needs_start => match stored_start(d, probe, k) {
                        Some(s) => Some(s),
                        None => {
                            errs.push(format!("{name}: a computed variable cannot have a start"));
                            None
                        }
                    },
                    None => None,
                };
                let kind = match kind_of(d, start.as_ref()) {
                    Ok(k) => k,
                    Err(e) => {
                        errs.push(e);
                        continue;
                    }
                };
                if !d.typed.is_stored() && !matches!(d.typed, Typed::Time) && d.causality != Causality::Output {
                    errs.push(format!("{name}: only outputs can be computed"));
                }
                by_name.insert(name.clone(), vr);
                by_key.entry(d.name.clone()).or_default().push(vr);
                vars.push(Variable {
                    vr,
                    name,
                    description: d.element_description(k),
                    causality: d.causality,
                    variability: d.variability,
                    initial: d.initial,
                    kind,
                    dependencies: None,
                    initial_dependencies: None,
                    derivative: None,
                });
                places.push((di as u32, k as u32));
            }
        }
        // Dependencies by name: a declaration's name stands for all its elements.
        let resolve = |names: Vec<String>, of: &str, errs: &mut Vec<String>| -> Vec<u32> {
            let mut out = Vec::new();
            for n in names {
                match (by_key.get(&n), by_name.get(&n)) {
                    (Some(all), _) => out.extend(all),
                    (None, Some(&vr)) => out.push(vr),
                    (None, None) => errs.push(format!("{of}: dependency on unknown variable {n}")),
                }
            }
            out
        };
        let deps_of = |deps: &Option<Deps>, first: usize, k: usize| -> Option<Vec<String>> {
            deps.as_ref().map(|d| match d {
                Deps::Names(n) => n.clone(),
                Deps::Each(f) => f(first + k),
            })
        };
        for (v, &(di, k)) in vars.iter_mut().zip(&places) {
            let d = &decls[di as usize];
            if let Some(n) = deps_of(&d.dependencies, d.first, k as usize) {
                v.dependencies = Some(resolve(n, &v.name, &mut errs));
            }
            if let Some(n) = deps_of(&d.initial_dependencies, d.first, k as usize) {
                v.initial_dependencies = Some(resolve(n, &v.name, &mut errs));
            }
            if let Some(state) = &d.derivative {
                let n = d.count();
                let of = match (by_key.get(state), by_name.get(state)) {
                    (Some(all), _) if all.len() == n => Some(all[k as usize]),
                    (_, Some(&vr)) if n == 1 => Some(vr),
                    _ => None,
                };
                match of {
                    Some(vr) => v.derivative = Some(vr),
                    None => {
                        errs.push(format!("{}: derivative of {state}: no variable of that name and length", v.name))
                    }
                }
            }
        }
        let mut states = Vec::new();
        for (i, v) in vars.iter().enumerate() {
            if let Some(s) = v.derivative.and_then(|vr| vars.iter().position(|w| w.vr == vr)) {
                states.push((s as u32, i as u32));
            }
        }
        errs.extend(check_table(&M::info(), &vars));
        if !errs.is_empty() {
            return Err(errs);
        }
        let index = Self::index(&vars, &places, &decls);
        let t = Table { vars, places, decls, states, starts, index, prototype: OnceLock::new() };
        // The declared starts must be writable (an enumeration's setter may refuse one).
        let mut m = M::new();
        if let Err(e) = t.write_starts(&mut m) {
            return Err(vec![e.0]);
        }
        Ok(t)
    }

    fn index(vars: &[Variable], places: &[(u32, u32)], decls: &[Declaration<M>]) -> Index {
        const DENSE_MAX: u32 = 1 << 16;
        let max = vars.iter().map(|v| v.vr).max().unwrap_or(0);
        let slots = vars
            .iter()
            .zip(places)
            .enumerate()
            .map(|(i, (v, &(d, k)))| (v.vr, Slot::of(i, v, d as usize, k as usize, &decls[d as usize])));
        if max < DENSE_MAX && vars.len() < Slot::NONE as usize {
            let mut t = vec![Slot::ABSENT; max as usize + 1];
            for (vr, s) in slots {
                t[vr as usize] = s;
            }
            Index::Dense(t)
        } else {
            Index::Hashed(slots.collect())
        }
    }

    /// A new model with the declared starts written into it.
    pub fn new_model(&self) -> Result<M, FmuError> {
        self.prototype.get_or_init(|| self.build_model()).clone()
    }

    /// `M::new` with the starts written: what [`Table::new_model`] clones (the readable
    /// reference the tests compare it with).
    pub(crate) fn build_model(&self) -> Result<M, FmuError> {
        let mut m = M::new();
        self.write_starts(&mut m)?;
        m.parameters_changed();
        Ok(m)
    }

    fn write_starts(&self, m: &mut M) -> Result<(), FmuError> {
        for (i, s) in &self.starts {
            let (d, k) = self.places[*i];
            let typed = &self.decls[d as usize].typed;
            let name = &self.vars[*i].name;
            let r = match (typed, s) {
                (Typed::Real { access, .. }, Start::Real(x)) => access.write(m, k as usize, *x),
                (Typed::Integer { access, .. } | Typed::Enumeration { access, .. }, Start::Integer(x)) => {
                    access.write(m, k as usize, *x)
                }
                (Typed::Boolean { access }, Start::Boolean(x)) => access.write(m, k as usize, *x),
                (Typed::String { access }, Start::String(x)) => access.write(m, k as usize, x.clone()),
                _ => Err(FmuError::new("start value of another type")),
            };
            r.map_err(|e| FmuError::new(format!("start of {name}: {e}")))?;
        }
        Ok(())
    }
}

impl<M> Table<M> {
    /// The slot of `vr`; `None` if no variable has that value reference.
    #[inline]
    pub fn get(&self, vr: u32) -> Option<&Slot> {
        match &self.index {
            Index::Dense(t) => t.get(vr as usize).filter(|s| s.var != Slot::NONE),
            Index::Hashed(m) => hashed(m, vr),
        }
    }

    /// Whether `vr` is a variable of type `ty` other than the independent variable: the
    /// per-value check of the fast path of fmi2GetReal.
    #[inline]
    pub fn is_plain(&self, vr: u32, ty: BaseType) -> bool {
        let key = 1 + ty as u8;
        match &self.index {
            Index::Dense(t) => t.get(vr as usize).is_some_and(|s| s.plain == key),
            Index::Hashed(m) => hashed(m, vr).is_some_and(|s| s.plain == key),
        }
    }

    /// The access of a slot's declaration for values of type `T`.
    #[inline]
    pub fn access<T: Typ>(&self, s: &Slot) -> Option<&Access<M, T>> {
        T::access(&self.decls[s.decl as usize].typed)
    }

    /// The value of a known variable of type `T` (computed if it is a computed output).
    #[inline]
    pub fn read<T: Typ>(&self, m: &mut M, s: &Slot) -> Result<T, FmuError> {
        match self.access::<T>(s) {
            Some(a) => a.read(m, s.elem as usize),
            None => Err(FmuError::new(format!(
                "value reference of {} is not a {:?}",
                self.vars[s.var as usize].name,
                T::BASE
            ))),
        }
    }

    /// Write a known variable of type `T`.
    #[inline]
    pub fn write<T: Typ>(&self, m: &mut M, s: &Slot, x: T) -> Result<(), FmuError> {
        match self.access::<T>(s) {
            Some(a) => a.write(m, s.elem as usize, x),
            None => Err(FmuError::new(format!(
                "value reference of {} is not a {:?}",
                self.vars[s.var as usize].name,
                T::BASE
            ))),
        }
    }
}

#[inline(never)]
fn hashed(m: &HashMap<u32, Slot>, vr: u32) -> Option<&Slot> {
    m.get(&vr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Context, ModelInfo, StepOutcome};
    use crate::{field, place};

    #[derive(Clone, Default)]
    struct T {
        k: f64,
        u: [f64; 3],
        grid: [[f64; 2]; 3],
        on: bool,
        n: i32,
        label: String,
    }

    impl FmuModel for T {
        fn info() -> ModelInfo {
            ModelInfo {
                model_identifier: "t",
                model_name: "t",
                version: "0",
                stop_time: 1.0,
                step_size: 0.1,
                ..ModelInfo::default()
            }
        }
        fn declare(v: &mut Declarations<Self>) {
            v.time();
            v.real("k", "gain", field!(k)).tunable().start(2.0).min(0.0).max(10.0);
            v.reals("u", 3, "input {i}", field!(u)).input().vr(10);
            v.reals("g{i}.b", 3, "column 1 of row {i}", place!(|m, i| m.grid[i][1])).parameter().first(2);
            v.real("y", "k sum(u)", |at| at.computed(|m: &mut T, _| Ok(m.k * m.u.iter().sum::<f64>())))
                .output()
                .depends_on(&["u"])
                .initial_depends_on_each(|_| vec!["k".into(), "u[2]".into()]);
            v.boolean("on", "", field!(on)).input().start(true).vr(1 << 20);
            v.integer("n", "", field!(n)).parameter().min(1).max(5).start(3);
            v.string("label", "", field!(label)).parameter();
        }
        fn new() -> Self {
            T { u: [0.5, 0.25, 0.125], label: "x".into(), ..Default::default() }
        }
        fn do_step(&mut self, _: &Context, _: f64, _: f64) -> Result<StepOutcome, FmuError> {
            Ok(StepOutcome::Ok)
        }
    }

    /// Names, value references (given and following), starts (declared or from `new()`),
    /// dependencies by declaration and element name, and the slots agree with the variables.
    #[test]
    fn declarations_expand_into_the_fmi_table() {
        let t = Table::<T>::new().unwrap();
        let names: Vec<(&str, u32)> = t.vars.iter().map(|v| (v.name.as_str(), v.vr)).collect();
        assert_eq!(
            names,
            [
                ("time", 0),
                ("k", 1),
                ("u[1]", 10),
                ("u[2]", 11),
                ("u[3]", 12),
                ("g2.b", 13),
                ("g3.b", 14),
                ("g4.b", 15),
                ("y", 16),
                ("on", 1 << 20),
                ("n", (1 << 20) + 1),
                ("label", (1 << 20) + 2)
            ]
        );
        assert_eq!(t.vars[3].description, "input 2");
        assert_eq!(t.vars[6].description, "column 1 of row 3");
        assert_eq!(t.vars[3].kind, Kind::Real { start: Some(0.25), unit: None, min: None, max: None });
        assert_eq!(t.vars[1].kind, Kind::Real { start: Some(2.0), unit: None, min: Some(0.0), max: Some(10.0) });
        assert_eq!(t.vars[11].kind, Kind::String { start: Some("x".into()) });
        assert_eq!(t.vars[8].dependencies, Some(vec![10, 11, 12]));
        assert_eq!(t.vars[8].initial_dependencies, Some(vec![1, 11]));
        assert!(matches!(t.index, Index::Hashed(_)));
        for (i, v) in t.vars.iter().enumerate() {
            let s = t.get(v.vr).unwrap();
            assert_eq!((s.var as usize, s.ty), (i, v.kind.base_type()));
            assert_eq!(t.places[i], (s.decl, s.elem));
            for st in ALL {
                assert_eq!(s.settable_in(st), v.settable_in(st), "{} in {st:?}", v.name);
            }
        }
        assert!(t.get(17).is_none() && t.get(2).is_none());
        assert!(t.get(10).unwrap().field && t.get(10).unwrap().input && !t.get(13).unwrap().field);
        // Values through the slots: fields, places and the computed output.
        let mut m = t.new_model().unwrap();
        assert_eq!((m.k, m.on, m.n), (2.0, true, 3));
        let s = *t.get(14).unwrap();
        t.write(&mut m, &s, 7.5).unwrap();
        assert_eq!(m.grid[1][1], 7.5);
        assert_eq!(t.read::<f64>(&mut m, t.get(16).unwrap()).unwrap(), 2.0 * 0.875);
        assert!(t.write(&mut m, &t.get(16).copied().unwrap(), 1.0).is_err());
        assert!(t.read::<i32>(&mut m, t.get(16).unwrap()).is_err());
    }

    #[derive(Clone, Default)]
    struct Bad {
        u: [f64; 2],
    }
    impl FmuModel for Bad {
        fn info() -> ModelInfo {
            T::info()
        }
        fn declare(v: &mut Declarations<Self>) {
            v.reals("u", 3, "", field!(u)).input();
            v.real("w", "", place!(|m, i| m.u[i])).output().depends_on(&["nothing"]).unit("furlong");
            v.real("c", "", |at| at.computed(|_, _| Ok(1.0))).parameter();
            v.boolean("b", "", |at| at.value(|_, _| true, |_, _, _| Ok(()))).input().unit("m").start(1.0);
            v.real("u", "", place!(|m, i| m.u[i])).output().vr(0);
        }
        fn new() -> Self {
            Bad::default()
        }
        fn do_step(&mut self, _: &Context, _: f64, _: f64) -> Result<StepOutcome, FmuError> {
            Ok(StepOutcome::Ok)
        }
    }

    #[test]
    fn bad_declarations_are_reported() {
        let errs = Table::<Bad>::new().err().unwrap();
        let want = [
            "u: declared with 3 elements, its field holds 2",
            "w: dependency on unknown variable nothing",
            "w: unknown unit furlong",
            "c: a computed variable cannot have a start",
            "c: only outputs can be computed",
            "b: only Reals have a unit",
            "b: start value of another type",
        ];
        for w in want {
            assert!(errs.iter().any(|e| e.contains(w)), "{w} not in {errs:#?}");
        }
    }
}
