//! The one declaration of every FMU variable.
//!
//! A model lists its variables once, in [`crate::FmuModel::declare`]: name, value reference
//! (or none: the next free one), causality, variability, initial, start, unit, min, max,
//! description, and where the value lives in the model ([`Access`]). Everything else follows
//! from that list: fmi2Get*/fmi2Set* (checks and values), the FMU state (every stored variable
//! is serialized), modelDescription.xml, the documentation page and the README table.
//!
//! ```
//! use hydroarm_fmi_export::{field, Declarations};
//! #[derive(Clone, Default)]
//! struct Mass { force: f64, x: [f64; 3] }
//! let mut v = Declarations::<Mass>::default();
//! v.real("F", "applied force", field!(force)).input().unit("N").start(0.0);
//! v.reals("x", 3, "position, axis {i}", field!(x)).output().unit("m").depends_on(&[]);
//! ```
//!
//! Arrays stay arrays here (an FMI 3.0 description can keep them as such); the FMI 2.0 table
//! expands them into scalars `name[1]`..`name[n]` with consecutive value references.
use crate::model::FmuError;
use crate::variable::{Causality, Initial, Variability};
use std::marker::PhantomData;
use std::sync::Arc;

/// The accessors of [`Access`]: a field's values as a slice (and mutably), element `i` read
/// and written by value, element `i` computed.
pub type FieldGet<M, T> = Arc<dyn Fn(&M) -> &[T] + Send + Sync>;
pub type FieldGetMut<M, T> = Arc<dyn Fn(&mut M) -> &mut [T] + Send + Sync>;
pub type ValueGet<M, T> = Arc<dyn Fn(&M, usize) -> T + Send + Sync>;
pub type ValueSet<M, T> = Arc<dyn Fn(&mut M, usize, T) -> Result<(), FmuError> + Send + Sync>;
pub type Compute<M, T> = Arc<dyn Fn(&mut M, usize) -> Result<T, FmuError> + Send + Sync>;

/// Where the values of one declaration live in a model `M`, and how the machinery reaches
/// them. `T` is the value type of the FMI base type: `f64` (Real), `i32` (Integer and
/// enumeration), `bool` (Boolean), `String` (String).
pub enum Access<M, T> {
    /// Stored contiguously: element `i` is `get(model)[i]` (a field, an array, a vector).
    /// The fast path copies runs of consecutive value references as slices.
    Field { get: FieldGet<M, T>, get_mut: FieldGetMut<M, T> },
    /// Stored in another layout or type (a column of a matrix, an enum behind an integer):
    /// read and written by value; the setter may refuse a value with `Err`.
    Value { get: ValueGet<M, T>, set: ValueSet<M, T> },
    /// An output computed when it is read (not stored, so not part of the FMU state).
    Computed { get: Compute<M, T> },
}

impl<M, T> Clone for Access<M, T> {
    fn clone(&self) -> Self {
        match self {
            Access::Field { get, get_mut } => Access::Field { get: get.clone(), get_mut: get_mut.clone() },
            Access::Value { get, set } => Access::Value { get: get.clone(), set: set.clone() },
            Access::Computed { get } => Access::Computed { get: get.clone() },
        }
    }
}

impl<M, T: Clone> Access<M, T> {
    /// Whether the values live in the model (and so in its FMU state).
    pub fn is_stored(&self) -> bool {
        !matches!(self, Access::Computed { .. })
    }

    /// Element `i` of a stored declaration, without computing anything (for serialization).
    pub(crate) fn stored(&self, m: &M, i: usize) -> Option<T> {
        match self {
            Access::Field { get, .. } => get(m).get(i).cloned(),
            Access::Value { get, .. } => Some(get(m, i)),
            Access::Computed { .. } => None,
        }
    }

    /// Element `i`, computed if it is a computed output.
    pub(crate) fn read(&self, m: &mut M, i: usize) -> Result<T, FmuError> {
        match self {
            Access::Field { get, .. } => get(m).get(i).cloned().ok_or_else(|| short_field(i)),
            Access::Value { get, .. } => Ok(get(m, i)),
            Access::Computed { get } => get(m, i),
        }
    }

    /// Write element `i` (a computed output cannot be written).
    pub(crate) fn write(&self, m: &mut M, i: usize, x: T) -> Result<(), FmuError> {
        match self {
            Access::Field { get_mut, .. } => {
                *get_mut(m).get_mut(i).ok_or_else(|| short_field(i))? = x;
                Ok(())
            }
            Access::Value { set, .. } => set(m, i, x),
            Access::Computed { .. } => Err(FmuError::new("a computed output cannot be written")),
        }
    }

    /// The same access from a model `P` that holds an `M` (see [`Declarations::include`]).
    fn lens<P: 'static>(self, get: Lens<P, M>, get_mut: LensMut<P, M>) -> Access<P, T>
    where
        M: 'static,
        T: 'static,
    {
        match self {
            Access::Field { get: g, get_mut: s } => Access::Field {
                get: Arc::new(move |p: &P| g(get(p))),
                get_mut: Arc::new(move |p: &mut P| s(get_mut(p))),
            },
            Access::Value { get: g, set: s } => Access::Value {
                get: Arc::new(move |p: &P, i| g(get(p), i)),
                set: Arc::new(move |p: &mut P, i, x| s(get_mut(p), i, x)),
            },
            Access::Computed { get: g } => Access::Computed { get: Arc::new(move |p: &mut P, i| g(get_mut(p), i)) },
        }
    }
}

fn short_field(i: usize) -> FmuError {
    FmuError::new(format!("the model's field holds no element {i}"))
}

type Lens<P, M> = fn(&P) -> &M;
type LensMut<P, M> = fn(&mut P) -> &mut M;

/// What [`field!`](crate::field) and the access closures of [`Declarations`] build an
/// [`Access`] with: it carries the model type, so that the closures need no annotations.
pub struct At<M, T>(PhantomData<fn(&M) -> T>);

impl<M, T> At<M, T> {
    /// Stored contiguously: `get` and `get_mut` give the same slice (use [`field!`](crate::field)).
    pub fn field(
        self,
        get: impl Fn(&M) -> &[T] + Send + Sync + 'static,
        get_mut: impl Fn(&mut M) -> &mut [T] + Send + Sync + 'static,
    ) -> Access<M, T> {
        Access::Field { get: Arc::new(get), get_mut: Arc::new(get_mut) }
    }
    /// Stored in another form: element `i` read by value, written by `set` (which may refuse).
    pub fn value(
        self,
        get: impl Fn(&M, usize) -> T + Send + Sync + 'static,
        set: impl Fn(&mut M, usize, T) -> Result<(), FmuError> + Send + Sync + 'static,
    ) -> Access<M, T> {
        Access::Value { get: Arc::new(get), set: Arc::new(set) }
    }
    /// An output computed when read: element `i` (may fail, e.g. a state it cannot be computed at).
    pub fn computed(self, get: impl Fn(&mut M, usize) -> Result<T, FmuError> + Send + Sync + 'static) -> Access<M, T> {
        Access::Computed { get: Arc::new(get) }
    }
}

/// A field as a slice of values, for [`field!`](crate::field): scalars are one-element slices.
pub trait Slice<T> {
    fn slice(&self) -> &[T];
    fn slice_mut(&mut self) -> &mut [T];
}

macro_rules! slices {
    ($($t:ty),*) => {$(
        impl Slice<$t> for $t {
            fn slice(&self) -> &[$t] { std::slice::from_ref(self) }
            fn slice_mut(&mut self) -> &mut [$t] { std::slice::from_mut(self) }
        }
        impl<const N: usize> Slice<$t> for [$t; N] {
            fn slice(&self) -> &[$t] { self }
            fn slice_mut(&mut self) -> &mut [$t] { self }
        }
        impl Slice<$t> for [$t] {
            fn slice(&self) -> &[$t] { self }
            fn slice_mut(&mut self) -> &mut [$t] { self }
        }
        impl Slice<$t> for Vec<$t> {
            fn slice(&self) -> &[$t] { self }
            fn slice_mut(&mut self) -> &mut [$t] { self }
        }
    )*};
}
slices!(f64, i32, bool, String);

#[cfg(feature = "nalgebra")]
impl<const R: usize> Slice<f64> for nalgebra::SVector<f64, R> {
    fn slice(&self) -> &[f64] {
        self.as_slice()
    }
    fn slice_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

/// The access to a field of the model: `field!(inputs.tau)` is `model.inputs.tau` (an `f64`,
/// an array, a `Vec`, a nalgebra vector with feature `nalgebra`). Indices may be captured
/// variables: `field!(waypoints[j])` in a loop over `j`.
#[macro_export]
macro_rules! field {
    ($($path:tt)+) => {
        move |at: $crate::declare::At<_, _>| {
            at.field(
                move |m| $crate::declare::Slice::slice(&m.$($path)+),
                move |m| $crate::declare::Slice::slice_mut(&mut m.$($path)+),
            )
        }
    };
}

/// The access to a place computed from the element index: `place!(|m, i| m.friction.a[i][0])`
/// reads and writes that place (a column of a matrix, say).
#[macro_export]
macro_rules! place {
    (|$m:ident, $i:ident| $place:expr) => {
        move |at: $crate::declare::At<_, _>| {
            at.value(
                move |$m, $i| $place.clone(),
                move |$m, $i, x| {
                    $place = x;
                    Ok(())
                },
            )
        }
    };
}

/// A start value of any base type (checked against the declaration's type).
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl From<f64> for Start {
    fn from(x: f64) -> Self {
        Start::Real(x)
    }
}
impl From<i32> for Start {
    fn from(x: i32) -> Self {
        Start::Integer(x)
    }
}
impl From<bool> for Start {
    fn from(x: bool) -> Self {
        Start::Boolean(x)
    }
}
impl From<&str> for Start {
    fn from(x: &str) -> Self {
        Start::String(x.to_string())
    }
}

/// Start values given in the declaration (else: what `M::new()` holds).
#[derive(Clone)]
pub(crate) enum Starts {
    All(Start),
    /// By element number (see [`Declaration::first`]).
    Each(Arc<dyn Fn(usize) -> Start + Send + Sync>),
}

/// Dependencies named in a declaration: declaration names (all elements) or element names.
#[derive(Clone)]
pub(crate) enum Deps {
    Names(Vec<String>),
    /// By element number.
    Each(Arc<dyn Fn(usize) -> Vec<String> + Send + Sync>),
}

/// The typed part of a declaration.
pub(crate) enum Typed<M> {
    /// The independent variable: its value is the instance's time.
    Time,
    Real {
        access: Access<M, f64>,
        unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        access: Access<M, i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Enumeration {
        access: Access<M, i32>,
        declared_type: &'static str,
    },
    Boolean {
        access: Access<M, bool>,
    },
    String {
        access: Access<M, String>,
    },
}

impl<M> Clone for Typed<M> {
    fn clone(&self) -> Self {
        match self {
            Typed::Time => Typed::Time,
            Typed::Real { access, unit, min, max } => {
                Typed::Real { access: access.clone(), unit: *unit, min: *min, max: *max }
            }
            Typed::Integer { access, min, max } => Typed::Integer { access: access.clone(), min: *min, max: *max },
            Typed::Enumeration { access, declared_type } => {
                Typed::Enumeration { access: access.clone(), declared_type }
            }
            Typed::Boolean { access } => Typed::Boolean { access: access.clone() },
            Typed::String { access } => Typed::String { access: access.clone() },
        }
    }
}

impl<M> Typed<M> {
    pub(crate) fn is_stored(&self) -> bool {
        match self {
            Typed::Time => false,
            Typed::Real { access, .. } => access.is_stored(),
            Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => access.is_stored(),
            Typed::Boolean { access } => access.is_stored(),
            Typed::String { access } => access.is_stored(),
        }
    }
    fn lens<P: 'static>(self, get: Lens<P, M>, get_mut: LensMut<P, M>) -> Typed<P>
    where
        M: 'static,
    {
        match self {
            Typed::Time => Typed::Time,
            Typed::Real { access, unit, min, max } => Typed::Real { access: access.lens(get, get_mut), unit, min, max },
            Typed::Integer { access, min, max } => Typed::Integer { access: access.lens(get, get_mut), min, max },
            Typed::Enumeration { access, declared_type } => {
                Typed::Enumeration { access: access.lens(get, get_mut), declared_type }
            }
            Typed::Boolean { access } => Typed::Boolean { access: access.lens(get, get_mut) },
            Typed::String { access } => Typed::String { access: access.lens(get, get_mut) },
        }
    }
}

/// One declaration: a scalar variable or an array of them, built by the methods of
/// [`Declarations`] and finished by the builder methods below.
pub struct Declaration<M> {
    /// The name, or for an array the pattern of the element names: `{i}` stands for the
    /// element number; without `{i}` the elements are `name[1]`..`name[n]`.
    pub(crate) name: String,
    /// Number of elements; `None`: a scalar.
    pub(crate) len: Option<usize>,
    /// Number of the first element (1 unless [`Declaration::first`] says otherwise).
    pub(crate) first: usize,
    /// Description; `{i}` stands for the element number.
    pub(crate) description: String,
    /// Value reference of the first element; `None`: the one after the previous declaration's last.
    pub(crate) vr: Option<u32>,
    pub(crate) causality: Causality,
    pub(crate) variability: Variability,
    pub(crate) initial: Option<Initial>,
    pub(crate) typed: Typed<M>,
    pub(crate) start: Option<Starts>,
    pub(crate) dependencies: Option<Deps>,
    pub(crate) initial_dependencies: Option<Deps>,
    /// State derivative: the declaration (or scalar) whose elements this one's are the time
    /// derivatives of, element by element.
    pub(crate) derivative: Option<String>,
    /// Misuse of a builder method found while declaring (reported with the table's errors).
    pub(crate) errors: Vec<String>,
}

impl<M> Declaration<M> {
    fn new(name: &str, len: Option<usize>, description: &str, typed: Typed<M>) -> Self {
        let variability = match typed {
            Typed::Real { .. } | Typed::Time => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Declaration {
            name: name.to_string(),
            len,
            first: 1,
            description: description.to_string(),
            vr: None,
            causality: Causality::Local,
            variability,
            initial: Some(Initial::Calculated),
            typed,
            start: None,
            dependencies: None,
            initial_dependencies: None,
            derivative: None,
            errors: Vec::new(),
        }
    }

    /// Number of elements (1 for a scalar).
    pub fn count(&self) -> usize {
        self.len.unwrap_or(1)
    }

    /// Value reference of the first element (the others follow consecutively).
    pub fn vr(&mut self, vr: u32) -> &mut Self {
        self.vr = Some(vr);
        self
    }
    /// Number of the first element in names and descriptions (`cyl{i}.F` from 2: `cyl2.F`...).
    pub fn first(&mut self, number: usize) -> &mut Self {
        self.first = number;
        self
    }
    /// Fixed parameter: set before initialisation ends (`initial = exact`).
    pub fn parameter(&mut self) -> &mut Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Exact);
        self
    }
    /// Tunable parameter: may also change between steps.
    pub fn tunable(&mut self) -> &mut Self {
        self.parameter();
        self.variability = Variability::Tunable;
        self
    }
    /// Input (continuous for Reals, discrete otherwise); needs a start.
    pub fn input(&mut self) -> &mut Self {
        self.causality = Causality::Input;
        self.initial = None;
        self
    }
    /// Output computed by the model (`initial = calculated`).
    pub fn output(&mut self) -> &mut Self {
        self.causality = Causality::Output;
        self.initial = Some(Initial::Calculated);
        self
    }
    /// Calculated parameter (fixed, computed at initialisation from the parameters).
    pub fn calculated_parameter(&mut self) -> &mut Self {
        self.causality = Causality::CalculatedParameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Calculated);
        self
    }
    /// Local variable (not visible as input or output).
    pub fn local(&mut self) -> &mut Self {
        self.causality = Causality::Local;
        self
    }
    pub fn variability(&mut self, v: Variability) -> &mut Self {
        self.variability = v;
        self
    }
    pub fn initial(&mut self, i: Option<Initial>) -> &mut Self {
        self.initial = i;
        self
    }
    /// Unit of a Real (one of [`crate::description::si_unit`]'s names).
    pub fn unit(&mut self, u: &'static str) -> &mut Self {
        match &mut self.typed {
            Typed::Real { unit, .. } => *unit = Some(u),
            _ => self.errors.push(format!("{}: only Reals have a unit", self.name)),
        }
        self
    }
    /// Lower bound of a Real or Integer.
    pub fn min(&mut self, x: impl Into<f64>) -> &mut Self {
        let x = x.into();
        match &mut self.typed {
            Typed::Real { min, .. } => *min = Some(x),
            Typed::Integer { min, .. } => *min = Some(x as i32),
            _ => self.errors.push(format!("{}: only Reals and Integers have a min", self.name)),
        }
        self
    }
    /// Upper bound of a Real or Integer.
    pub fn max(&mut self, x: impl Into<f64>) -> &mut Self {
        let x = x.into();
        match &mut self.typed {
            Typed::Real { max, .. } => *max = Some(x),
            Typed::Integer { max, .. } => *max = Some(x as i32),
            _ => self.errors.push(format!("{}: only Reals and Integers have a max", self.name)),
        }
        self
    }
    /// The start of every element, written into the model when it is instantiated. Without
    /// one, the start is what the model's `new()` holds.
    pub fn start(&mut self, x: impl Into<Start>) -> &mut Self {
        self.start = Some(Starts::All(x.into()));
        self
    }
    /// The start by element number.
    pub fn starts<S: Into<Start>>(&mut self, f: impl Fn(usize) -> S + Send + Sync + 'static) -> &mut Self {
        self.start = Some(Starts::Each(Arc::new(move |i| f(i).into())));
        self
    }
    /// Outputs and state derivatives: the inputs and continuous states (declaration or
    /// element names) this one depends on directly; `&[]` = none; never called = all.
    pub fn depends_on(&mut self, names: &[&str]) -> &mut Self {
        self.dependencies = Some(Deps::Names(names.iter().map(|s| s.to_string()).collect()));
        self
    }
    /// [`Declaration::depends_on`] by element number.
    pub fn depends_on_each(&mut self, f: impl Fn(usize) -> Vec<String> + Send + Sync + 'static) -> &mut Self {
        self.dependencies = Some(Deps::Each(Arc::new(f)));
        self
    }
    /// Initial unknowns: the knowns (inputs, `initial = exact`) the initial value depends on;
    /// `&[]` = none; never called = all knowns.
    pub fn initial_depends_on(&mut self, names: &[&str]) -> &mut Self {
        self.initial_dependencies = Some(Deps::Names(names.iter().map(|s| s.to_string()).collect()));
        self
    }
    /// [`Declaration::initial_depends_on`] by element number.
    pub fn initial_depends_on_each(&mut self, f: impl Fn(usize) -> Vec<String> + Send + Sync + 'static) -> &mut Self {
        self.initial_dependencies = Some(Deps::Each(Arc::new(f)));
        self
    }

    /// Model Exchange: element `k` of this declaration is the time derivative of element `k`
    /// of the declaration `state` (of the same length; or a scalar of a scalar): `state`'s
    /// elements are continuous states, in the order of the derivatives in the
    /// modelDescription (`derivative` attribute, ModelStructure/Derivatives). A state may
    /// itself be the derivative of another (`dq` of `q`, `ddq` of `dq`). Its dependencies
    /// ([`Declaration::depends_on`]) name the inputs and states it depends on.
    pub fn derivative_of(&mut self, state: &str) -> &mut Self {
        self.derivative = Some(state.to_string());
        self
    }

    /// The name of element `k` (0-based).
    pub(crate) fn element_name(&self, k: usize) -> String {
        let n = self.first + k;
        match self.len {
            None => self.name.clone(),
            Some(_) if self.name.contains("{i}") => self.name.replace("{i}", &n.to_string()),
            Some(_) => format!("{}[{n}]", self.name),
        }
    }
    /// The description of element `k` (0-based).
    pub(crate) fn element_description(&self, k: usize) -> String {
        self.description.replace("{i}", &(self.first + k).to_string())
    }
}

impl<M> Clone for Declaration<M> {
    fn clone(&self) -> Self {
        Declaration {
            name: self.name.clone(),
            len: self.len,
            first: self.first,
            description: self.description.clone(),
            vr: self.vr,
            causality: self.causality,
            variability: self.variability,
            initial: self.initial,
            typed: self.typed.clone(),
            start: self.start.clone(),
            dependencies: self.dependencies.clone(),
            initial_dependencies: self.initial_dependencies.clone(),
            derivative: self.derivative.clone(),
            errors: self.errors.clone(),
        }
    }
}

/// The declarations of a model, in the order of its modelDescription.
pub struct Declarations<M> {
    pub(crate) list: Vec<Declaration<M>>,
}

impl<M> Default for Declarations<M> {
    fn default() -> Self {
        Declarations { list: Vec::new() }
    }
}

impl<M: 'static> Declarations<M> {
    fn push(&mut self, d: Declaration<M>) -> &mut Declaration<M> {
        self.list.push(d);
        self.list.last_mut().expect("just pushed")
    }

    /// The independent variable `time` (s).
    pub fn time(&mut self) -> &mut Declaration<M> {
        let mut d = Declaration::new("time", None, "simulation time", Typed::Time);
        d.causality = Causality::Independent;
        d.initial = None;
        self.push(d)
    }

    /// A Real scalar: `access` is [`field!`](crate::field), [`place!`](crate::place) or a
    /// closure on [`At`] (`|at| at.computed(...)`).
    pub fn real(
        &mut self,
        name: &str,
        description: &str,
        access: impl FnOnce(At<M, f64>) -> Access<M, f64>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Real { access: access(At(PhantomData)), unit: None, min: None, max: None };
        self.push(Declaration::new(name, None, description, typed))
    }
    /// `n` Reals (see [`Declaration::name`] for the element names).
    pub fn reals(
        &mut self,
        name: &str,
        n: usize,
        description: &str,
        access: impl FnOnce(At<M, f64>) -> Access<M, f64>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Real { access: access(At(PhantomData)), unit: None, min: None, max: None };
        self.push(Declaration::new(name, Some(n), description, typed))
    }
    pub fn integer(
        &mut self,
        name: &str,
        description: &str,
        access: impl FnOnce(At<M, i32>) -> Access<M, i32>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Integer { access: access(At(PhantomData)), min: None, max: None };
        self.push(Declaration::new(name, None, description, typed))
    }
    /// An enumeration of the model's type `declared_type` (an [`crate::EnumType`] of its
    /// [`crate::ModelInfo`]); values travel as the items' integers.
    pub fn enumeration(
        &mut self,
        name: &str,
        description: &str,
        declared_type: &'static str,
        access: impl FnOnce(At<M, i32>) -> Access<M, i32>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Enumeration { access: access(At(PhantomData)), declared_type };
        self.push(Declaration::new(name, None, description, typed))
    }
    pub fn boolean(
        &mut self,
        name: &str,
        description: &str,
        access: impl FnOnce(At<M, bool>) -> Access<M, bool>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Boolean { access: access(At(PhantomData)) };
        self.push(Declaration::new(name, None, description, typed))
    }
    /// `n` Booleans.
    pub fn booleans(
        &mut self,
        name: &str,
        n: usize,
        description: &str,
        access: impl FnOnce(At<M, bool>) -> Access<M, bool>,
    ) -> &mut Declaration<M> {
        let typed = Typed::Boolean { access: access(At(PhantomData)) };
        self.push(Declaration::new(name, Some(n), description, typed))
    }
    pub fn string(
        &mut self,
        name: &str,
        description: &str,
        access: impl FnOnce(At<M, String>) -> Access<M, String>,
    ) -> &mut Declaration<M> {
        let typed = Typed::String { access: access(At(PhantomData)) };
        self.push(Declaration::new(name, None, description, typed))
    }

    /// The declarations of a part `S` of the model (reached by `get` / `get_mut`), as
    /// `declare` writes them for `S` alone: a model built from parts declares each part once.
    pub fn include<S: 'static>(
        &mut self,
        get: fn(&M) -> &S,
        get_mut: fn(&mut M) -> &mut S,
        declare: impl FnOnce(&mut Declarations<S>),
    ) {
        let mut part = Declarations::<S>::default();
        declare(&mut part);
        for d in part.list {
            self.list.push(Declaration {
                name: d.name,
                len: d.len,
                first: d.first,
                description: d.description,
                vr: d.vr,
                causality: d.causality,
                variability: d.variability,
                initial: d.initial,
                typed: d.typed.lens(get, get_mut),
                start: d.start,
                dependencies: d.dependencies,
                initial_dependencies: d.initial_dependencies,
                derivative: d.derivative,
                errors: d.errors,
            });
        }
    }
}
