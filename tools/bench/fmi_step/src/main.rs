//! `fmi_step`: what one communication step of the paper scenario costs through the FMI 2.0
//! C ABI of the packaged FMUs (issue 8, phase 2). Not a test: timings only.
//!
//! The `.fmu` archives of `dist/` are unzipped and their `binaries/linux64/<id>.so` opened with
//! `dlopen` (libloading), exactly what a master does; nothing of the FMU crates is linked in.
//! Measured, each as the best of `--repeats` runs (the machine is shared, the minimum is the
//! least disturbed figure):
//! - `coupled`: the nominal 13.87 s paper scenario at h = 1 ms with the afsmc controller, the
//!   step sequence of `hydroarm simulate` (tools/src/cosim.rs): plant get q, dq, tau_f;
//!   controller set q, dq; controller get tau (+ the 7 reference/diagnostic outputs the master
//!   records); plant set tau, tau_ext; plant doStep; controller doStep. Wall time of the loop
//!   and real-time factor 13.87 s / wall;
//! - `split`: the same loop with every FMI call timed (Instant around each), giving the mean
//!   cost of one plant doStep, one controller doStep and of the get/set calls at the states
//!   the paper scenario visits;
//! - `overhead`: the example oscillator FMU (fmi-export/oscillator, trivial dynamics): one
//!   doStep of (almost) zero work, and a one-variable fmi2SetReal + fmi2GetReal round trip.
//!
//! Output: a table on stdout and, with `--jsonl FILE`, one JSON object per line (the format of
//! tools/bench/build/cosim.jsonl).
use hydroarm_fmi_export::types::*;
use libloading::Library;
use std::collections::HashMap;
use std::ffi::{c_char, c_void, CString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const T_STOP: f64 = 13.87;
const H: f64 = 1e-3;
const N: usize = 7;

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Free = unsafe extern "C" fn(fmi2Component);
type Setup = unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
type Simple = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type GetReal = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
type SetReal = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
type SetInteger =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;

/// The C functions of one loaded FMU library.
struct Api {
    _lib: Library,
    instantiate: Instantiate,
    free: Free,
    setup: Setup,
    enter_init: Simple,
    exit_init: Simple,
    get_real: GetReal,
    set_real: SetReal,
    set_integer: SetInteger,
    do_step: DoStep,
}

/// A loaded FMU: its functions, GUID and variable names -> value references.
struct Fmu {
    api: Api,
    guid: CString,
    resources: CString,
    vrs: HashMap<String, u32>,
    id: String,
}

unsafe extern "C" fn quiet_logger(
    _env: *mut c_void,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _fmt: fmi2String,
    msg: *const c_char,
) {
    // Only errors reach here (logging off); print them, they abort the run anyway.
    if status >= fmi2Error {
        let s = |p: *const c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned();
        eprintln!("[{} {}] {}", s(name), s(category), s(msg));
    }
}

fn logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: the FMUs call the logger as (env, name, status, category, "%s", msg): the fixed
    // leading arguments are passed identically to a variadic and a non-variadic callee on
    // x86-64 and aarch64.
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(quiet_logger)
    })
}

static CALLBACKS: std::sync::LazyLock<CallbacksCell> = std::sync::LazyLock::new(|| {
    CallbacksCell(fmi2CallbackFunctions {
        logger: logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    })
});
struct CallbacksCell(fmi2CallbackFunctions);
// SAFETY: read-only after creation; the environment pointer is null.
unsafe impl Sync for CallbacksCell {}
unsafe impl Send for CallbacksCell {}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')?;
    Some(&tag[start..start + end])
}

impl Fmu {
    /// Unzip `dist/<id>.fmu` into `work/<id>` and dlopen its linux64 binary.
    fn load(dist: &Path, id: &str, work: &Path) -> Result<Fmu, String> {
        let fmu = dist.join(format!("{id}.fmu"));
        let dir = work.join(id);
        let file = std::fs::File::open(&fmu).map_err(|e| format!("{}: {e} (run `hydroarm package`)", fmu.display()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
        zip.extract(&dir).map_err(|e| format!("unzip {}: {e}", fmu.display()))?;
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| e.to_string())?;
        let head = &xml[xml.find("<fmiModelDescription").ok_or("no fmiModelDescription")?..];
        let guid = attr(&head[..head.find('>').unwrap_or(head.len())], "guid").ok_or("no guid")?;
        let mut vrs = HashMap::new();
        for chunk in xml.split("<ScalarVariable").skip(1) {
            let tag = &chunk[..chunk.find('>').unwrap_or(chunk.len())];
            if let (Some(n), Some(v)) = (attr(tag, "name"), attr(tag, "valueReference")) {
                vrs.insert(n.to_string(), v.parse::<u32>().map_err(|e| e.to_string())?);
            }
        }
        let so = dir.join("binaries/linux64").join(format!("{id}.so"));
        // SAFETY: loading a library runs its initialisers; these are our own FMUs.
        let lib = unsafe { Library::new(&so) }.map_err(|e| format!("dlopen {}: {e}", so.display()))?;
        macro_rules! sym {
            ($n:literal) => {
                // SAFETY: the FMI 2.0 function of that name has this signature.
                *unsafe { lib.get(concat!($n, "\0").as_bytes()) }.map_err(|e| format!("{id}: {}: {e}", $n))?
            };
        }
        let api = Api {
            instantiate: sym!("fmi2Instantiate"),
            free: sym!("fmi2FreeInstance"),
            setup: sym!("fmi2SetupExperiment"),
            enter_init: sym!("fmi2EnterInitializationMode"),
            exit_init: sym!("fmi2ExitInitializationMode"),
            get_real: sym!("fmi2GetReal"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            do_step: sym!("fmi2DoStep"),
            _lib: lib,
        };
        let resources = CString::new(format!("file://{}/resources", dir.display())).unwrap();
        Ok(Fmu {
            api,
            guid: CString::new(guid).unwrap(),
            resources,
            vrs,
            id: id.to_string(),
        })
    }

    fn vr(&self, name: &str) -> u32 {
        *self
            .vrs
            .get(name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.id))
    }
    /// Value references of `prefix[1] .. prefix[n]`.
    fn vrs_of(&self, prefix: &str, n: usize) -> Vec<u32> {
        (1..=n).map(|i| self.vr(&format!("{prefix}[{i}]"))).collect()
    }

    /// Instantiated, experiment 0 .. t_stop, in initialization mode.
    fn instantiate(&self, t_stop: f64) -> Inst<'_> {
        let name = CString::new(self.id.as_str()).unwrap();
        // SAFETY: valid C strings and callbacks that outlive the instance.
        let c = unsafe {
            (self.api.instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                self.guid.as_ptr(),
                self.resources.as_ptr(),
                &CALLBACKS.0,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null(), "{}: fmi2Instantiate failed", self.id);
        let i = Inst { fmu: self, c };
        i.ok(
            unsafe { (self.api.setup)(c, fmi2False, 0.0, 0.0, fmi2True, t_stop) },
            "fmi2SetupExperiment",
        );
        i.ok(unsafe { (self.api.enter_init)(c) }, "fmi2EnterInitializationMode");
        i
    }
}

/// One instance; freed on drop.
struct Inst<'a> {
    fmu: &'a Fmu,
    c: fmi2Component,
}

impl Inst<'_> {
    #[inline(always)]
    fn ok(&self, s: fmi2Status, what: &str) {
        if s > fmi2Warning {
            self.failed(s, what);
        }
    }
    #[cold]
    #[inline(never)]
    fn failed(&self, s: fmi2Status, what: &str) -> ! {
        panic!("{}: {what} returned status {s}", self.fmu.id);
    }
    fn exit_init(&self) {
        self.ok(
            unsafe { (self.fmu.api.exit_init)(self.c) },
            "fmi2ExitInitializationMode",
        );
    }
    #[inline(always)]
    fn get(&self, vrs: &[u32], out: &mut [f64]) {
        self.ok(
            unsafe { (self.fmu.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) },
            "fmi2GetReal",
        );
    }
    #[inline(always)]
    fn set(&self, vrs: &[u32], vals: &[f64]) {
        self.ok(
            unsafe { (self.fmu.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) },
            "fmi2SetReal",
        );
    }
    fn set_int(&self, vr: u32, x: i32) {
        self.ok(
            unsafe { (self.fmu.api.set_integer)(self.c, &vr, 1, &x) },
            "fmi2SetInteger",
        );
    }
    #[inline(always)]
    fn step(&self, t: f64, h: f64) {
        self.ok(unsafe { (self.fmu.api.do_step)(self.c, t, h, fmi2True) }, "fmi2DoStep");
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.api.free)(self.c) }
    }
}

/// Per-call timings of one coupled run (sums over the run).
#[derive(Debug, Default, Clone, Copy)]
struct Split {
    plant_step: Duration,
    ctrl_step: Duration,
    plant_get: Duration,
    plant_set: Duration,
    ctrl_get: Duration,
    ctrl_set: Duration,
    steps: usize,
}

/// The coupled paper run (nominal, afsmc, h = 1 ms) through the C ABI; `timed` wraps every call
/// in Instant::now(). Returns the loop wall time, the split, and the final |e| max (a check
/// that the run tracked: the paper scenario stays within millirad).
/// The plant's internal step bounds set by `--h-max` / `--h-contact` (None: the FMU's default).
#[derive(Debug, Clone, Copy, Default)]
struct PlantSteps {
    h_max: Option<f64>,
    h_contact: Option<f64>,
}

impl PlantSteps {
    fn describe(&self) -> String {
        let one = |name: &str, x: Option<f64>| x.map_or(format!("{name} default"), |x| format!("{name} {x} s"));
        format!("{}, {}", one("h_max", self.h_max), one("h_contact", self.h_contact))
    }
}

fn coupled(plant: &Fmu, ctrl: &Fmu, h_max: PlantSteps, timed: bool, max_steps: usize) -> (Duration, Split, f64) {
    let p = plant.instantiate(T_STOP);
    let c = ctrl.instantiate(T_STOP);
    for (name, x) in [("h_max", h_max.h_max), ("h_contact", h_max.h_contact)] {
        if let Some(x) = x {
            p.set(&[plant.vr(name)], &[x]);
        }
    }
    p.exit_init();
    c.exit_init();
    let mut p_out_vr = plant.vrs_of("q", N);
    p_out_vr.extend(plant.vrs_of("dq", N));
    p_out_vr.extend(plant.vrs_of("tau_f", N));
    let mut c_in_vr = ctrl.vrs_of("q", N);
    c_in_vr.extend(ctrl.vrs_of("dq", N));
    let mut c_out_vr = ctrl.vrs_of("tau", N);
    for name in ["q_d", "dq_d", "ddq_d", "e", "s", "F_obs", "F_fuzzy"] {
        c_out_vr.extend(ctrl.vrs_of(name, N));
    }
    let mut p_in_vr = plant.vrs_of("tau", N);
    p_in_vr.extend(plant.vrs_of("tau_ext", N));
    let mut p_out = vec![0.0; p_out_vr.len()];
    let mut c_out = vec![0.0; c_out_vr.len()];
    let mut p_in = vec![0.0; p_in_vr.len()];
    let n = ((T_STOP / H).round() as usize).min(max_steps);
    let mut sp = Split::default();
    let mut e_lane = [0.0f64; N];
    let e_at = 4 * N; // e = q - q_d block of c_out
    let t0 = Instant::now();
    macro_rules! timed {
        ($acc:expr, $e:expr) => {
            if timed {
                let s = Instant::now();
                $e;
                $acc += s.elapsed();
            } else {
                $e;
            }
        };
    }
    for k in 0..=n {
        let t = k as f64 * H;
        timed!(sp.plant_get, p.get(&p_out_vr, &mut p_out));
        timed!(sp.ctrl_set, c.set(&c_in_vr, &p_out[..2 * N]));
        timed!(sp.ctrl_get, c.get(&c_out_vr, &mut c_out));
        // Per joint (vectorised), the maximum over the joints after the loop; a NaN is
        // skipped, as by f64::max (the lanes start at 0 and never become NaN).
        for (m, e) in e_lane.iter_mut().zip(&c_out[e_at..e_at + N]) {
            let a = e.abs();
            *m = if a > *m { a } else { *m };
        }
        if k == n {
            break;
        }
        p_in[..N].copy_from_slice(&c_out[..N]);
        timed!(sp.plant_set, p.set(&p_in_vr, &p_in));
        timed!(sp.plant_step, p.step(t, H));
        timed!(sp.ctrl_step, c.step(t, H));
        sp.steps += 1;
    }
    let wall = t0.elapsed();
    let e_max = e_lane.iter().fold(0.0f64, |a, &b| a.max(b));
    (wall, sp, e_max)
}

/// The oscillator: mean cost (ns) of one doStep (zero work: 1 sub-step of trivial dynamics) and
/// of one 1-variable set + get round trip, over `n` calls.
fn overhead(osc: &Fmu, n: usize) -> (f64, f64) {
    let o = osc.instantiate(1e9);
    o.set_int(osc.vr("substeps"), 1); // the least work a step can do: one explicit sub-step
    o.exit_init();
    let f = [osc.vr("F")];
    let x = [osc.vr("x")];
    let mut out = [0.0];
    let h = 1e-3;
    let t0 = Instant::now();
    for k in 0..n {
        o.step(k as f64 * h, h);
    }
    let step = t0.elapsed().as_nanos() as f64 / n as f64;
    let t1 = Instant::now();
    for k in 0..n {
        o.set(&f, &[(k & 7) as f64 * 1e-3]);
        o.get(&x, &mut out);
    }
    let rt = t1.elapsed().as_nanos() as f64 / n as f64;
    std::hint::black_box(out);
    (step, rt)
}

fn main() {
    let mut dist = PathBuf::from("dist");
    let mut jsonl: Option<PathBuf> = None;
    let mut repeats = 5usize;
    let mut profile: Option<usize> = None;
    let mut h_max = PlantSteps::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--dist" => dist = args.next().expect("--dist DIR").into(),
            "--jsonl" => jsonl = Some(args.next().expect("--jsonl FILE").into()),
            "--repeats" => repeats = args.next().expect("--repeats N").parse().expect("--repeats N"),
            "--h-max" => h_max.h_max = Some(args.next().expect("--h-max S").parse().expect("--h-max S")),
            "--h-contact" => {
                h_max.h_contact = Some(args.next().expect("--h-contact S").parse().expect("--h-contact S"))
            }
            "--profile" => profile = Some(args.next().expect("--profile STEPS").parse().expect("--profile STEPS")),
            "-h" | "--help" => {
                println!("fmi_step [--dist DIR (dist)] [--repeats N (5)] [--h-max S (plant default)] [--h-contact S (plant default)] [--jsonl FILE]");
                println!("fmi_step --profile STEPS   (for valgrind: one untimed coupled run of STEPS steps, STEPS oscillator doSteps)");
                return;
            }
            x => panic!("unknown argument {x} (see --help)"),
        }
    }
    let work = std::env::temp_dir().join(format!("hydroarm_fmi_step_{}", std::process::id()));
    let load = |id: &str| Fmu::load(&dist, id, &work).unwrap_or_else(|e| panic!("{e}"));
    let plant = load("hydroarm_plant");
    let ctrl = load("hydroarm_controller");
    let osc = load("hydroarm_oscillator");

    if let Some(n) = profile {
        let (_, sp, _) = coupled(&plant, &ctrl, h_max, false, n);
        let o = overhead(&osc, n);
        println!("profile run: {} coupled steps, {n} oscillator steps ({o:?})", sp.steps);
        let _ = std::fs::remove_dir_all(&work);
        return;
    }
    let mut best_wall = Duration::MAX;
    let mut e_max = 0.0;
    for _ in 0..repeats {
        let (w, _, e) = coupled(&plant, &ctrl, h_max, false, usize::MAX);
        best_wall = best_wall.min(w);
        e_max = e;
    }
    let mut best: Option<Split> = None;
    for _ in 0..repeats {
        let (_, s, _) = coupled(&plant, &ctrl, h_max, true, usize::MAX);
        let total = |s: &Split| s.plant_step + s.ctrl_step + s.plant_get + s.plant_set + s.ctrl_get + s.ctrl_set;
        if best.is_none_or(|b| total(&s) < total(&b)) {
            best = Some(s);
        }
    }
    let sp = best.unwrap();
    let (mut osc_step, mut osc_rt) = (f64::MAX, f64::MAX);
    for _ in 0..repeats {
        let (a, b) = overhead(&osc, 200_000);
        osc_step = osc_step.min(a);
        osc_rt = osc_rt.min(b);
    }
    let _ = std::fs::remove_dir_all(&work);

    let steps = sp.steps as f64;
    let ns = |d: Duration| d.as_nanos() as f64 / steps;
    let wall = best_wall.as_secs_f64();
    let rtf = T_STOP / wall;
    let get_set = ns(sp.plant_get) + ns(sp.plant_set) + ns(sp.ctrl_get) + ns(sp.ctrl_set);
    println!(
        "paper scenario (nominal, afsmc), {T_STOP} s at h = {H} s, plant {}, {} steps, best of {repeats}:",
        h_max.describe(),
        sp.steps
    );
    println!(
        "  coupled loop through the C ABI: {:.1} ms wall = {:.0} ns per communication step, real-time factor {:.0}x (max |e| {:.2e} rad)",
        wall * 1e3,
        wall * 1e9 / steps,
        rtf,
        e_max
    );
    println!("  per call (mean over the run, each call timed):");
    println!("    plant fmi2DoStep           {:>8.0} ns", ns(sp.plant_step));
    println!("    controller fmi2DoStep      {:>8.0} ns", ns(sp.ctrl_step));
    println!("    plant get q,dq,tau_f (21)  {:>8.0} ns", ns(sp.plant_get));
    println!("    plant set tau,tau_ext (14) {:>8.0} ns", ns(sp.plant_set));
    println!("    controller set q,dq (14)   {:>8.0} ns", ns(sp.ctrl_set));
    println!(
        "    controller get tau.. (56)  {:>8.0} ns (direct feedthrough: the control law runs here)",
        ns(sp.ctrl_get)
    );
    println!(
        "  FMI overhead (oscillator FMU): doStep of zero work {osc_step:.0} ns, set+get of one Real {osc_rt:.0} ns"
    );

    if let Some(path) = jsonl {
        let hm = format!("plant {}", h_max.describe());
        let scen = format!("paper {T_STOP} s, {} ms step, nominal, afsmc, {hm}", H * 1e3);
        let lines = [
            serde_json::json!({"what": "rust_master_loop", "master": "fmi_step (libloading, C ABI)", "scenario": scen,
                "wall_s": wall, "rtf": rtf, "ns_per_step": wall * 1e9 / steps, "steps": sp.steps, "repeats": repeats}),
            serde_json::json!({"what": "dostep", "fmu": "plant", "ns_per_call": ns(sp.plant_step)}),
            serde_json::json!({"what": "dostep", "fmu": "controller", "ns_per_call": ns(sp.ctrl_step)}),
            serde_json::json!({"what": "getset", "fmu": "plant", "call": "get q,dq,tau_f", "ns_per_call": ns(sp.plant_get)}),
            serde_json::json!({"what": "getset", "fmu": "plant", "call": "set tau,tau_ext", "ns_per_call": ns(sp.plant_set)}),
            serde_json::json!({"what": "getset", "fmu": "controller", "call": "set q,dq", "ns_per_call": ns(sp.ctrl_set)}),
            serde_json::json!({"what": "getset", "fmu": "controller", "call": "get tau + 7 outputs (feedthrough)", "ns_per_call": ns(sp.ctrl_get)}),
            serde_json::json!({"what": "getset_total", "ns_per_step": get_set}),
            serde_json::json!({"what": "dostep", "fmu": "oscillator (zero work)", "ns_per_call": osc_step}),
            serde_json::json!({"what": "getset", "fmu": "oscillator", "call": "set + get one Real", "ns_per_call": osc_rt}),
        ];
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .expect("open --jsonl");
        for l in lines {
            writeln!(f, "{l}").unwrap();
        }
    }
}
