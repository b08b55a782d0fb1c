//! The byte format of a fuzz input: a sequence of FMI calls ([`Op`]), each an opcode byte and
//! its fields. Every byte string decodes (a field past the end reads as zero bytes, an opcode
//! beyond the table wraps), and [`encode`] writes the bytes that decode to given calls, so the
//! seed corpus is written from readable call sequences (`make_seeds`).
//!
//! Values are drawn from palettes of the interesting cases (NaN, infinities, subnormals,
//! huge and negative numbers, NULL) with an escape to raw bytes; value references are picked
//! from the FMU's own variables by type and causality, or raw (out of range). The Model
//! Exchange calls are a block of opcodes after the Co-Simulation and common ones; a new call
//! is a variant of [`Op`], a case in [`Op::decode`] / [`Op::encode`] and in the driver's
//! `Run::op`, numbered after the existing ones (which, and so the seeds, stay as they are).

/// Reads the input bytes; past the end every read is zero.
pub struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Cursor { bytes, at: 0 }
    }
    pub fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    fn array<const N: usize>(&mut self) -> [u8; N] {
        std::array::from_fn(|_| self.u8())
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.array())
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.array())
    }
    /// A byte string of up to 1023 bytes (length u16 mod 1024, then the bytes).
    pub fn bytes(&mut self) -> Vec<u8> {
        let n = (self.u16() % 1024) as usize;
        (0..n).map(|_| self.u8()).collect()
    }
    /// A count 0..=max.
    pub fn count(&mut self, max: usize) -> usize {
        self.u8() as usize % (max + 1)
    }
}

/// The special Reals: zeros, ones, the usual step sizes, huge and tiny, subnormals, NaN and
/// the infinities. Index 255 escapes to 8 raw bytes; other indices are small multiples of 1e-3.
pub const REALS: [f64; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-3,
    5e-3,
    2e-2,
    0.5,
    -1e-3,
    1e6,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e-310,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e12,
    -1e12,
    1e-7,
    0.1,
];
const RAW: u8 = 255;

pub fn real(c: &mut Cursor) -> f64 {
    let t = c.u8();
    match t {
        RAW => f64::from_le_bytes(c.array()),
        _ if (t as usize) < REALS.len() => REALS[t as usize],
        _ => (t as f64 - 128.0) * 1e-3,
    }
}

fn put_real(out: &mut Vec<u8>, x: f64) {
    match REALS.iter().position(|r| r.to_bits() == x.to_bits()) {
        Some(i) => out.push(i as u8),
        None => {
            out.push(RAW);
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
}

pub const INTEGERS: [i32; 8] = [0, 1, -1, 2, 10, i32::MAX, i32::MIN, 10_000];

pub fn integer(c: &mut Cursor) -> i32 {
    let t = c.u8();
    match t {
        RAW => c.u32() as i32,
        _ if (t as usize) < INTEGERS.len() => INTEGERS[t as usize],
        _ => t as i32 - 128,
    }
}

fn put_integer(out: &mut Vec<u8>, x: i32) {
    match INTEGERS.iter().position(|&v| v == x) {
        Some(i) => out.push(i as u8),
        None => {
            out.push(RAW);
            out.extend_from_slice(&(x as u32).to_le_bytes());
        }
    }
}

/// A string argument: NULL, empty, ASCII, not UTF-8, long.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Str {
    Null,
    Empty,
    Text,
    NotUtf8,
    Long,
}

impl Str {
    const ALL: [Str; 5] = [Str::Null, Str::Empty, Str::Text, Str::NotUtf8, Str::Long];
    fn decode(c: &mut Cursor) -> Str {
        Str::ALL[c.u8() as usize % Str::ALL.len()]
    }
    /// The bytes (without the NUL), `None` for NULL.
    pub fn bytes(self) -> Option<Vec<u8>> {
        match self {
            Str::Null => None,
            Str::Empty => Some(vec![]),
            Str::Text => Some(b"fuzz".to_vec()),
            Str::NotUtf8 => Some(vec![0xff, 0xfe, b'x']),
            Str::Long => Some(vec![b'%'; 5000]),
        }
    }
}

/// A value reference: the `index`th variable of the call's type (all of them, or only its
/// inputs or tunable parameters), or a raw number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vr {
    Any(u8),
    Input(u8),
    Tunable(u8),
    Raw(u32),
}

impl Vr {
    fn decode(c: &mut Cursor) -> Vr {
        let t = c.u8();
        match t {
            0..=0x7f => Vr::Any(t),
            0x80..=0xbf => Vr::Input(t - 0x80),
            0xc0..=0xef => Vr::Tunable(t - 0xc0),
            _ => Vr::Raw(c.u32()),
        }
    }
    fn encode(self, out: &mut Vec<u8>) {
        match self {
            Vr::Any(i) => out.push(i.min(0x7f)),
            Vr::Input(i) => out.push(0x80 + i.min(0x3f)),
            Vr::Tunable(i) => out.push(0xc0 + i.min(0x2f)),
            Vr::Raw(x) => {
                out.push(0xf0);
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
}

/// The base type of a get/set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

/// One value written by a set (of the call's type; a Real palette index also gives the
/// Integer, Boolean and String written).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Str(Str),
}

/// Where the time of a doStep comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Time {
    /// The instance's current time (the end of the last step), as a master passes it.
    Current,
    /// The current time plus this (s): in the past if negative, a gap if positive.
    Offset(f64),
}

/// Where the bytes handed to fmi2DeSerializeFMUstate come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Bytes {
    /// These bytes.
    Raw(Vec<u8>),
    /// A genuine serialization of FMU state slot `state` (taken now), with bytes at these
    /// positions (mod the length) XORed with these values, then cut to `keep` bytes (if less).
    Mutated { state: u8, flips: Vec<(u16, u8)>, keep: u16 },
}

/// The length of an array argument of a Model Exchange call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Len {
    /// What the FMU declares: nx (ni for the event indicators).
    Exact,
    /// This many (0..=63), right or wrong.
    Raw(u8),
}

impl Len {
    fn decode(c: &mut Cursor) -> Len {
        let b = c.u8();
        if b & 0x80 == 0 {
            Len::Exact
        } else {
            Len::Raw(b & 0x3f)
        }
    }
    fn encode(self, out: &mut Vec<u8>) {
        out.push(match self {
            Len::Exact => 0,
            Len::Raw(n) => 0x80 | (n & 0x3f),
        });
    }
    /// The length, given the declared one.
    pub fn of(self, exact: usize) -> usize {
        match self {
            Len::Exact => exact,
            Len::Raw(n) => n as usize,
        }
    }
}

/// The Model Exchange arrays fmi2Get* fills: derivatives, event indicators, states, nominals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeArray {
    Derivatives,
    EventIndicators,
    ContinuousStates,
    Nominals,
}

impl MeArray {
    const ALL: [MeArray; 4] =
        [MeArray::Derivatives, MeArray::EventIndicators, MeArray::ContinuousStates, MeArray::Nominals];
}

/// The FMI 2.0 calls the decoder produces (Co-Simulation, Model Exchange and the common
/// functions). `slot` is one of two instances (an empty slot calls with a NULL component);
/// `state` one of four FMU-state slots of that instance.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    Instantiate {
        slot: u8,
        name: Str,
        fmu_type: i32,
        guid: Str,
        callbacks: u8,
        logging: bool,
    },
    FreeInstance {
        slot: u8,
    },
    SetupExperiment {
        slot: u8,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode {
        slot: u8,
    },
    ExitInitializationMode {
        slot: u8,
    },
    Terminate {
        slot: u8,
    },
    Reset {
        slot: u8,
    },
    Get {
        slot: u8,
        ty: Ty,
        vrs: Vec<Vr>,
        null_vrs: bool,
        null_values: bool,
    },
    Set {
        slot: u8,
        ty: Ty,
        vrs: Vec<Vr>,
        values: Vec<Value>,
        null_vrs: bool,
        null_values: bool,
    },
    DoStep {
        slot: u8,
        time: Time,
        h: f64,
        no_prior: bool,
    },
    CancelStep {
        slot: u8,
    },
    /// fmi2Get{,Real,Integer,Boolean,String}Status (`which` 0..5) of `kind`.
    Status {
        slot: u8,
        which: u8,
        kind: i32,
        null_value: bool,
    },
    GetFMUstate {
        slot: u8,
        state: u8,
        null: bool,
    },
    SetFMUstate {
        slot: u8,
        state: Option<u8>,
    },
    FreeFMUstate {
        slot: u8,
        state: u8,
        null: bool,
    },
    /// fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate with the size off by `delta`.
    Serialize {
        slot: u8,
        state: Option<u8>,
        delta: i8,
        null_size: bool,
        null_bytes: bool,
    },
    DeSerialize {
        slot: u8,
        state: u8,
        bytes: Bytes,
        null_bytes: bool,
        null_state: bool,
    },
    /// `categories`: indices into the FMU's categories (>= their number: an unknown name).
    SetDebugLogging {
        slot: u8,
        on: bool,
        categories: Vec<u8>,
        null: bool,
    },
    DirectionalDerivative {
        slot: u8,
        unknowns: Vec<Vr>,
        knowns: Vec<Vr>,
        seed: Vec<f64>,
    },
    SetRealInputDerivatives {
        slot: u8,
        vrs: Vec<Vr>,
        orders: Vec<i32>,
        values: Vec<f64>,
    },
    GetRealOutputDerivatives {
        slot: u8,
        vrs: Vec<Vr>,
        orders: Vec<i32>,
    },
    VersionAndPlatform,
    // Model Exchange (opcodes 22..)
    SetTime {
        slot: u8,
        time: Time,
    },
    /// fmi2SetContinuousStates of the instance's current states (fmi2GetContinuousStates,
    /// zeros if it fails) with `edits` (index mod the length, value) applied.
    SetContinuousStates {
        slot: u8,
        len: Len,
        edits: Vec<(u8, f64)>,
        null: bool,
    },
    EnterEventMode {
        slot: u8,
    },
    NewDiscreteStates {
        slot: u8,
        null: bool,
    },
    EnterContinuousTimeMode {
        slot: u8,
    },
    /// `null`: NULL for enterEventMode and terminateSimulation.
    CompletedIntegratorStep {
        slot: u8,
        no_prior: bool,
        null: bool,
    },
    GetArray {
        slot: u8,
        which: MeArray,
        len: Len,
        null: bool,
    },
    /// One explicit Euler step as an ME master makes it, each call checked:
    /// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2SetTime(t + h),
    /// fmi2SetContinuousStates(x + h dx), fmi2CompletedIntegratorStep.
    EulerStep {
        slot: u8,
        h: f64,
    },
}

/// The opcodes in the order of [`Op`]'s variants.
const OPCODES: u8 = 30;

fn vrs(c: &mut Cursor, max: usize) -> Vec<Vr> {
    let n = c.count(max);
    (0..n).map(|_| Vr::decode(c)).collect()
}

fn put_vrs(out: &mut Vec<u8>, v: &[Vr]) {
    out.push(v.len() as u8);
    v.iter().for_each(|x| x.encode(out));
}

fn slot(c: &mut Cursor) -> u8 {
    c.u8() & 1
}

fn ty(c: &mut Cursor) -> Ty {
    [Ty::Real, Ty::Integer, Ty::Boolean, Ty::String][c.u8() as usize % 4]
}

fn put_ty(out: &mut Vec<u8>, t: Ty) {
    out.push(match t {
        Ty::Real => 0,
        Ty::Integer => 1,
        Ty::Boolean => 2,
        Ty::String => 3,
    });
}

fn put_str(out: &mut Vec<u8>, s: Str) {
    out.push(Str::ALL.iter().position(|&x| x == s).unwrap() as u8);
}

fn opt_state(c: &mut Cursor) -> Option<u8> {
    let b = c.u8();
    (b & 0x80 == 0).then_some(b & 3)
}

fn put_opt_state(out: &mut Vec<u8>, s: Option<u8>) {
    out.push(s.map_or(0x80, |s| s & 3));
}

impl Op {
    /// A Model Exchange call (made only on an FMU that exports those functions).
    pub fn is_model_exchange(&self) -> bool {
        matches!(
            self,
            Op::SetTime { .. }
                | Op::SetContinuousStates { .. }
                | Op::EnterEventMode { .. }
                | Op::NewDiscreteStates { .. }
                | Op::EnterContinuousTimeMode { .. }
                | Op::CompletedIntegratorStep { .. }
                | Op::GetArray { .. }
                | Op::EulerStep { .. }
        )
    }

    /// The next call from `c`.
    pub fn decode(c: &mut Cursor) -> Op {
        match c.u8() % OPCODES {
            0 => Op::Instantiate {
                slot: slot(c),
                name: Str::decode(c),
                fmu_type: [1, 0, 2, -1][c.u8() as usize % 4],
                guid: Str::decode(c),
                callbacks: c.u8() % 4,
                logging: c.bool(),
            },
            1 => Op::FreeInstance { slot: slot(c) },
            2 => {
                let slot = slot(c);
                let flags = c.u8();
                let (tol, start, stop) = (real(c), real(c), real(c));
                Op::SetupExperiment {
                    slot,
                    tolerance: (flags & 1 == 1).then_some(tol),
                    start,
                    stop: (flags & 2 == 2).then_some(stop),
                }
            }
            3 => Op::EnterInitializationMode { slot: slot(c) },
            4 => Op::ExitInitializationMode { slot: slot(c) },
            5 => Op::Terminate { slot: slot(c) },
            6 => Op::Reset { slot: slot(c) },
            7 => {
                let (slot, ty, flags) = (slot(c), ty(c), c.u8());
                Op::Get { slot, ty, vrs: vrs(c, 16), null_vrs: flags & 1 == 1, null_values: flags & 2 == 2 }
            }
            8 => {
                let (slot, ty, flags) = (slot(c), ty(c), c.u8());
                let vrs = vrs(c, 16);
                let values = vrs
                    .iter()
                    .map(|_| match ty {
                        Ty::Real => Value::Real(real(c)),
                        Ty::Integer | Ty::Boolean => Value::Integer(integer(c)),
                        Ty::String => Value::Str(Str::decode(c)),
                    })
                    .collect();
                Op::Set { slot, ty, vrs, values, null_vrs: flags & 1 == 1, null_values: flags & 2 == 2 }
            }
            9 => {
                let (slot, t, h, no_prior) = (slot(c), c.u8(), real(c), c.bool());
                let time = if t & 1 == 0 { Time::Current } else { Time::Offset(real(c)) };
                Op::DoStep { slot, time, h, no_prior }
            }
            10 => Op::CancelStep { slot: slot(c) },
            11 => Op::Status { slot: slot(c), which: c.u8() % 5, kind: c.u8() as i32 % 5 - 1, null_value: c.bool() },
            12 => Op::GetFMUstate { slot: slot(c), state: c.u8() & 3, null: c.bool() },
            13 => Op::SetFMUstate { slot: slot(c), state: opt_state(c) },
            14 => Op::FreeFMUstate { slot: slot(c), state: c.u8() & 3, null: c.bool() },
            15 => {
                let (slot, state, delta, flags) = (slot(c), opt_state(c), c.u8() as i8, c.u8());
                Op::Serialize { slot, state, delta, null_size: flags & 1 == 1, null_bytes: flags & 2 == 2 }
            }
            16 => {
                let (slot, state, flags) = (slot(c), c.u8() & 3, c.u8());
                let bytes = if flags & 4 == 0 {
                    Bytes::Raw(c.bytes())
                } else {
                    let from = c.u8() & 3;
                    let n = c.count(8);
                    let flips = (0..n).map(|_| (c.u16(), c.u8())).collect();
                    Bytes::Mutated { state: from, flips, keep: c.u16() }
                };
                Op::DeSerialize { slot, state, bytes, null_bytes: flags & 1 == 1, null_state: flags & 2 == 2 }
            }
            17 => {
                let (slot, on, null) = (slot(c), c.bool(), c.bool());
                let n = c.count(4);
                Op::SetDebugLogging { slot, on, categories: (0..n).map(|_| c.u8()).collect(), null }
            }
            18 => {
                let slot = slot(c);
                let (unknowns, knowns) = (vrs(c, 8), vrs(c, 8));
                let seed = knowns.iter().map(|_| real(c)).collect();
                Op::DirectionalDerivative { slot, unknowns, knowns, seed }
            }
            19 => {
                let slot = slot(c);
                let vrs = vrs(c, 8);
                let orders = vrs.iter().map(|_| integer(c)).collect();
                let values = vrs.iter().map(|_| real(c)).collect();
                Op::SetRealInputDerivatives { slot, vrs, orders, values }
            }
            20 => {
                let slot = slot(c);
                let vrs = vrs(c, 8);
                let orders = vrs.iter().map(|_| integer(c)).collect();
                Op::GetRealOutputDerivatives { slot, vrs, orders }
            }
            21 => Op::VersionAndPlatform,
            22 => {
                let (slot, t) = (slot(c), c.u8());
                Op::SetTime { slot, time: if t & 1 == 0 { Time::Current } else { Time::Offset(real(c)) } }
            }
            23 => {
                let (slot, len, null) = (slot(c), Len::decode(c), c.bool());
                let n = c.count(8);
                Op::SetContinuousStates { slot, len, edits: (0..n).map(|_| (c.u8(), real(c))).collect(), null }
            }
            24 => Op::EnterEventMode { slot: slot(c) },
            25 => Op::NewDiscreteStates { slot: slot(c), null: c.bool() },
            26 => Op::EnterContinuousTimeMode { slot: slot(c) },
            27 => Op::CompletedIntegratorStep { slot: slot(c), no_prior: c.bool(), null: c.bool() },
            28 => {
                let (slot, which) = (slot(c), MeArray::ALL[c.u8() as usize % 4]);
                Op::GetArray { slot, which, len: Len::decode(c), null: c.bool() }
            }
            _ => Op::EulerStep { slot: slot(c), h: real(c) },
        }
    }

    /// Append the bytes that [`Op::decode`] reads back as this call.
    pub fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Op::Instantiate { slot, name, fmu_type, guid, callbacks, logging } => {
                out.extend([0, *slot]);
                put_str(out, *name);
                out.push([1, 0, 2, -1].iter().position(|t| t == fmu_type).unwrap_or(3) as u8);
                put_str(out, *guid);
                out.extend([*callbacks, *logging as u8]);
            }
            Op::FreeInstance { slot } => out.extend([1, *slot]),
            Op::SetupExperiment { slot, tolerance, start, stop } => {
                out.extend([2, *slot, tolerance.is_some() as u8 | (stop.is_some() as u8) << 1]);
                put_real(out, tolerance.unwrap_or(0.0));
                put_real(out, *start);
                put_real(out, stop.unwrap_or(0.0));
            }
            Op::EnterInitializationMode { slot } => out.extend([3, *slot]),
            Op::ExitInitializationMode { slot } => out.extend([4, *slot]),
            Op::Terminate { slot } => out.extend([5, *slot]),
            Op::Reset { slot } => out.extend([6, *slot]),
            Op::Get { slot, ty, vrs, null_vrs, null_values } => {
                out.extend([7, *slot]);
                put_ty(out, *ty);
                out.push(*null_vrs as u8 | (*null_values as u8) << 1);
                put_vrs(out, vrs);
            }
            Op::Set { slot, ty, vrs, values, null_vrs, null_values } => {
                out.extend([8, *slot]);
                put_ty(out, *ty);
                out.push(*null_vrs as u8 | (*null_values as u8) << 1);
                put_vrs(out, vrs);
                for v in values {
                    match v {
                        Value::Real(x) => put_real(out, *x),
                        Value::Integer(x) => put_integer(out, *x),
                        Value::Str(s) => put_str(out, *s),
                    }
                }
            }
            Op::DoStep { slot, time, h, no_prior } => {
                out.extend([9, *slot, matches!(time, Time::Offset(_)) as u8]);
                put_real(out, *h);
                out.push(*no_prior as u8);
                if let Time::Offset(dt) = time {
                    put_real(out, *dt);
                }
            }
            Op::CancelStep { slot } => out.extend([10, *slot]),
            Op::Status { slot, which, kind, null_value } => {
                out.extend([11, *slot, *which, (*kind + 1) as u8, *null_value as u8])
            }
            Op::GetFMUstate { slot, state, null } => out.extend([12, *slot, *state, *null as u8]),
            Op::SetFMUstate { slot, state } => {
                out.extend([13, *slot]);
                put_opt_state(out, *state);
            }
            Op::FreeFMUstate { slot, state, null } => out.extend([14, *slot, *state, *null as u8]),
            Op::Serialize { slot, state, delta, null_size, null_bytes } => {
                out.extend([15, *slot]);
                put_opt_state(out, *state);
                out.extend([*delta as u8, *null_size as u8 | (*null_bytes as u8) << 1]);
            }
            Op::DeSerialize { slot, state, bytes, null_bytes, null_state } => {
                let mutated = matches!(bytes, Bytes::Mutated { .. });
                out.extend([16, *slot, *state, *null_bytes as u8 | (*null_state as u8) << 1 | (mutated as u8) << 2]);
                match bytes {
                    Bytes::Raw(b) => {
                        let b = &b[..b.len().min(1023)];
                        out.extend_from_slice(&(b.len() as u16).to_le_bytes());
                        out.extend_from_slice(b);
                    }
                    Bytes::Mutated { state, flips, keep } => {
                        out.extend([*state, flips.len().min(8) as u8]);
                        for (at, x) in flips.iter().take(8) {
                            out.extend_from_slice(&at.to_le_bytes());
                            out.push(*x);
                        }
                        out.extend_from_slice(&keep.to_le_bytes());
                    }
                }
            }
            Op::SetDebugLogging { slot, on, categories, null } => {
                out.extend([17, *slot, *on as u8, *null as u8, categories.len().min(4) as u8]);
                out.extend(categories.iter().take(4));
            }
            Op::DirectionalDerivative { slot, unknowns, knowns, seed } => {
                out.extend([18, *slot]);
                put_vrs(out, unknowns);
                put_vrs(out, knowns);
                seed.iter().for_each(|x| put_real(out, *x));
            }
            Op::SetRealInputDerivatives { slot, vrs, orders, values } => {
                out.extend([19, *slot]);
                put_vrs(out, vrs);
                orders.iter().for_each(|x| put_integer(out, *x));
                values.iter().for_each(|x| put_real(out, *x));
            }
            Op::GetRealOutputDerivatives { slot, vrs, orders } => {
                out.extend([20, *slot]);
                put_vrs(out, vrs);
                orders.iter().for_each(|x| put_integer(out, *x));
            }
            Op::VersionAndPlatform => out.push(21),
            Op::SetTime { slot, time } => {
                out.extend([22, *slot, matches!(time, Time::Offset(_)) as u8]);
                if let Time::Offset(dt) = time {
                    put_real(out, *dt);
                }
            }
            Op::SetContinuousStates { slot, len, edits, null } => {
                out.extend([23, *slot]);
                len.encode(out);
                out.extend([*null as u8, edits.len().min(8) as u8]);
                for (at, x) in edits.iter().take(8) {
                    out.push(*at);
                    put_real(out, *x);
                }
            }
            Op::EnterEventMode { slot } => out.extend([24, *slot]),
            Op::NewDiscreteStates { slot, null } => out.extend([25, *slot, *null as u8]),
            Op::EnterContinuousTimeMode { slot } => out.extend([26, *slot]),
            Op::CompletedIntegratorStep { slot, no_prior, null } => {
                out.extend([27, *slot, *no_prior as u8, *null as u8])
            }
            Op::GetArray { slot, which, len, null } => {
                out.extend([28, *slot, MeArray::ALL.iter().position(|w| w == which).unwrap() as u8]);
                len.encode(out);
                out.push(*null as u8);
            }
            Op::EulerStep { slot, h } => {
                out.extend([29, *slot]);
                put_real(out, *h);
            }
        }
    }
}

/// The bytes of a call sequence.
pub fn encode(ops: &[Op]) -> Vec<u8> {
    let mut out = Vec::new();
    ops.iter().for_each(|op| op.encode(&mut out));
    out
}

/// The calls of an input (at most `max`).
pub fn decode(bytes: &[u8], max: usize) -> Vec<Op> {
    let mut c = Cursor::new(bytes);
    let mut ops = Vec::new();
    while !c.done() && ops.len() < max {
        ops.push(Op::decode(&mut c));
    }
    ops
}

#[cfg(test)]
mod tests {
    use super::*;

    /// encode then decode gives the calls back (the seeds mean what they say).
    #[test]
    fn encode_decode_round_trip() {
        let ops = vec![
            Op::Instantiate { slot: 1, name: Str::Text, fmu_type: 1, guid: Str::Null, callbacks: 2, logging: true },
            Op::SetupExperiment { slot: 0, tolerance: Some(1e-6), start: 0.0, stop: None },
            Op::Set {
                slot: 0,
                ty: Ty::Real,
                vrs: vec![Vr::Input(1), Vr::Raw(4_000_000_000)],
                values: vec![Value::Real(f64::NAN), Value::Real(0.123)],
                null_vrs: false,
                null_values: true,
            },
            Op::DoStep { slot: 0, time: Time::Offset(-1e-3), h: 1e300, no_prior: true },
            Op::DoStep { slot: 0, time: Time::Current, h: 1e-3, no_prior: false },
            Op::DeSerialize {
                slot: 0,
                state: 2,
                bytes: Bytes::Mutated { state: 1, flips: vec![(7, 0x80)], keep: 40 },
                null_bytes: false,
                null_state: false,
            },
            Op::DeSerialize {
                slot: 1,
                state: 0,
                bytes: Bytes::Raw(vec![1, 2, 3]),
                null_bytes: true,
                null_state: false,
            },
            Op::Serialize { slot: 0, state: None, delta: -3, null_size: false, null_bytes: true },
            Op::Status { slot: 1, which: 4, kind: 3, null_value: false },
            Op::SetDebugLogging { slot: 0, on: true, categories: vec![0, 200], null: false },
            Op::DirectionalDerivative {
                slot: 0,
                unknowns: vec![Vr::Any(3)],
                knowns: vec![Vr::Input(0)],
                seed: vec![1.0],
            },
            Op::GetRealOutputDerivatives { slot: 0, vrs: vec![Vr::Any(0)], orders: vec![1] },
            Op::VersionAndPlatform,
            Op::SetTime { slot: 1, time: Time::Offset(-1e-3) },
            Op::SetContinuousStates { slot: 0, len: Len::Raw(13), edits: vec![(3, f64::NAN), (200, 0.5)], null: false },
            Op::EnterEventMode { slot: 0 },
            Op::NewDiscreteStates { slot: 1, null: true },
            Op::EnterContinuousTimeMode { slot: 0 },
            Op::CompletedIntegratorStep { slot: 0, no_prior: true, null: false },
            Op::GetArray { slot: 1, which: MeArray::Nominals, len: Len::Exact, null: true },
            Op::EulerStep { slot: 0, h: 1e-3 },
        ];
        // (Compared as text: NaN is not equal to itself.)
        assert_eq!(format!("{:?}", decode(&encode(&ops), 1000)), format!("{ops:?}"));
    }
}
