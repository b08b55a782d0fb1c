//! Test support (feature `testing`): a recording logger for driving an FMU through its exported
//! C functions from a Rust test, shared by the tests of every FMU crate.
use crate::types::*;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

/// Every message the FMU logged: (status, category, message).
pub type Log = Mutex<Vec<(fmi2Status, String, String)>>;

/// Non-variadic logger with the leading arguments of fmi2CallbackLogger. The machinery always
/// calls the logger as `(env, name, status, category, "%s", msg)`; for pointer and integer
/// arguments the x86-64 and aarch64 C ABIs pass that identically to a non-variadic callee.
/// Asserts that the format is `"%s"` (a message must never be used as a format string).
unsafe extern "C" fn record(
    env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    cat: fmi2String,
    fmt: fmi2String,
    msg: *const c_char,
) {
    // SAFETY: `env` is the `&Log` given to `callbacks`, alive as long as the instance; the FMU
    // passes NUL-terminated strings.
    let log = unsafe { &*(env as *const Log) };
    let fmt = unsafe { CStr::from_ptr(fmt) }.to_string_lossy().into_owned();
    assert_eq!(fmt, "%s", "the message must never be the format");
    let cat = unsafe { CStr::from_ptr(cat) }.to_string_lossy().into_owned();
    let msg = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, cat, msg));
}

/// The recording logger as an `fmi2CallbackLogger`.
pub fn logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    type Variadic = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    // SAFETY: see `record`.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(record) })
}

/// Callback functions that record into `log` (which must outlive the instance).
pub fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    })
}

/// Whether `vr` is a Real of the table `vars` (a Real input, if `input`): the checks below.
fn is_real_of(vars: &[crate::variable::Variable], vr: u32, input: bool) -> bool {
    use crate::variable::{BaseType, Causality};
    vars.iter()
        .any(|v| v.vr == vr && v.kind.base_type() == BaseType::Real && (!input || v.causality == Causality::Input))
}

/// The model's whole state as `serialize` writes it: two copies compared bit for bit.
fn serialized<M: crate::FmuModel>(m: &M) -> Vec<u8> {
    let mut w = crate::bytes::ByteWriter::default();
    m.serialize(&mut w);
    w.buf
}

/// Checks a model's [`crate::FmuModel::real_run`] against its `get_real`: for every Real value
/// reference of the table that begins a run, element j of the run is bit for bit what
/// `get_real(vr + j)` returns, and `vr + j` is a Real of the table. Returns how many value
/// references have a run (so that a test can also assert that the fast path is used).
pub fn check_real_runs<M: crate::FmuModel>(model: &M) -> usize {
    use crate::variable::BaseType;
    let vars = M::variables();
    let is_real = |vr: u32| is_real_of(&vars, vr, false);
    let mut with_run = 0;
    for v in vars.iter().filter(|v| v.kind.base_type() == BaseType::Real) {
        let Some(run) = model.real_run(v.vr) else { continue };
        with_run += 1;
        for (j, x) in run.iter().enumerate() {
            let r = v.vr + j as u32;
            assert!(
                is_real(r),
                "real_run({}) element {j}: vr {r} is not a Real of the table",
                v.vr
            );
            let y = model.get_real(r).unwrap_or_else(|e| panic!("get_real({r}): {e}"));
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "real_run({})[{j}] = {x}, get_real({r}) = {y}",
                v.vr
            );
        }
    }
    with_run
}

/// Checks a model's [`crate::FmuModel::real_input_run_mut`] against its `set_real`: for every
/// Real value reference of the table that begins a run and every element j of it, `vr + j` is
/// a Real input of the table, and writing a value into element j leaves the model exactly as
/// `set_real(vr + j, value)` does (compared through `serialize`, bit for bit). Returns how many
/// value references have a run.
pub fn check_real_input_runs<M: crate::FmuModel>(model: &M) -> usize {
    use crate::variable::BaseType;
    let vars = M::variables();
    let is_input = |vr: u32| is_real_of(&vars, vr, true);
    let mut with_run = 0;
    for v in vars.iter().filter(|v| v.kind.base_type() == BaseType::Real) {
        let mut probe = model.clone();
        let Some(n) = probe.real_input_run_mut(v.vr).map(|run| run.len()) else {
            continue;
        };
        with_run += 1;
        for j in 0..n {
            let r = v.vr + j as u32;
            assert!(
                is_input(r),
                "real_input_run_mut({}) element {j}: vr {r} is not a Real input",
                v.vr
            );
            // A value no variable starts at, distinct per element.
            let x = 0.375 + r as f64 * 1e-3;
            let (mut by_run, mut by_set) = (model.clone(), model.clone());
            by_run.real_input_run_mut(v.vr).expect("the same run")[j] = x;
            by_set.set_real(r, x).unwrap_or_else(|e| panic!("set_real({r}): {e}"));
            assert!(
                serialized(&by_run) == serialized(&by_set),
                "real_input_run_mut({})[{j}] = {x} differs from set_real({r})",
                v.vr
            );
            assert_eq!(
                by_run.get_real(r).map(f64::to_bits),
                Ok(x.to_bits()),
                "vr {r} after the write"
            );
        }
    }
    with_run
}

/// Checks a model's flat block of Reals ([`crate::FmuModel::real_block`],
/// [`crate::FmuModel::real_block_offset`]) against its `get_real`: for every Real value
/// reference of the table with an offset, the block holds its `len` values from there and
/// element j is bit for bit `get_real(vr + j)`, `vr + j` a Real of the table. Returns how many
/// value references have an offset. The offsets are a function of the type (no `self`), so one
/// check per model state the test visits covers every list kept in any state.
pub fn check_real_block<M: crate::FmuModel>(model: &M) -> usize {
    use crate::variable::BaseType;
    let vars = M::variables();
    let is_real = |vr: u32| is_real_of(&vars, vr, false);
    let block = model.real_block();
    let mut with_offset = 0;
    for v in vars.iter().filter(|v| v.kind.base_type() == BaseType::Real) {
        let Some((off, len)) = M::real_block_offset(v.vr) else {
            continue;
        };
        with_offset += 1;
        assert!(
            len > 0 && off + len <= block.len(),
            "real_block_offset({}) = ({off}, {len}), block of {}",
            v.vr,
            block.len()
        );
        for j in 0..len {
            let r = v.vr + j as u32;
            assert!(
                is_real(r),
                "real_block_offset({}) element {j}: vr {r} is not a Real of the table",
                v.vr
            );
            let (x, y) = (
                block[off + j],
                model.get_real(r).unwrap_or_else(|e| panic!("get_real({r}): {e}")),
            );
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "real_block()[{}] = {x}, get_real({r}) = {y}",
                off + j
            );
        }
    }
    with_offset
}

/// Checks a model's flat block of Real inputs ([`crate::FmuModel::real_input_block_mut`],
/// [`crate::FmuModel::real_input_block_offset`]) against its `set_real`, as
/// [`check_real_input_runs`] does for the runs: writing into element `off + j` of the block
/// leaves the model exactly as `set_real(vr + j, value)` does (through `serialize`, bit for
/// bit), `vr + j` a Real input. Returns how many value references have an offset.
pub fn check_real_input_block<M: crate::FmuModel>(model: &M) -> usize {
    use crate::variable::BaseType;
    let vars = M::variables();
    let is_input = |vr: u32| is_real_of(&vars, vr, true);
    let n_block = model.clone().real_input_block_mut().len();
    let mut with_offset = 0;
    for v in vars.iter().filter(|v| v.kind.base_type() == BaseType::Real) {
        let Some((off, len)) = M::real_input_block_offset(v.vr) else {
            continue;
        };
        with_offset += 1;
        assert!(
            len > 0 && off + len <= n_block,
            "real_input_block_offset({}) = ({off}, {len}), block of {n_block}",
            v.vr
        );
        for j in 0..len {
            let r = v.vr + j as u32;
            assert!(
                is_input(r),
                "real_input_block_offset({}) element {j}: vr {r} is not a Real input",
                v.vr
            );
            let x = 0.625 + r as f64 * 1e-3;
            let (mut by_block, mut by_set) = (model.clone(), model.clone());
            by_block.real_input_block_mut()[off + j] = x;
            by_set.set_real(r, x).unwrap_or_else(|e| panic!("set_real({r}): {e}"));
            assert!(
                serialized(&by_block) == serialized(&by_set),
                "real_input_block_mut()[{}] = {x} differs from set_real({r})",
                off + j
            );
            assert_eq!(
                by_block.get_real(r).map(f64::to_bits),
                Ok(x.to_bits()),
                "vr {r} after the write"
            );
        }
    }
    with_offset
}
