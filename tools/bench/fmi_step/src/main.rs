//! `fmi_step`: what one communication step of the paper scenario costs through the FMI 2.0
//! C ABI of the packaged FMUs. Not a test: timings only.
//!
//! The `.fmu` archives of `dist/` are opened with `hydroarm-fmi-host` (unzipped, their
//! `binaries/linux64/<id>.so` loaded with `dlopen`), exactly what the `hydroarm` master does;
//! nothing of the FMU crates is linked in.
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
use hydroarm_fmi_host::{Fmu, Instance};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const T_STOP: f64 = 13.87;
const H: f64 = 1e-3;
const N: usize = 7;

/// `dist/<id>.fmu`, unpacked and loaded.
fn load(dist: &Path, id: &str) -> Fmu {
    let path = dist.join(format!("{id}.fmu"));
    Fmu::open(&path).unwrap_or_else(|e| panic!("{e} (run `hydroarm package`)"))
}

/// Value references of `prefix[1] .. prefix[n]`.
fn vrs_of(fmu: &Fmu, prefix: &str, n: usize) -> Vec<u32> {
    (1..=n).map(|i| fmu.vr(&format!("{prefix}[{i}]"))).collect()
}

/// Panics (out of line) unless `status` is fmi2OK or fmi2Warning: a failed call ends the
/// measurement.
#[inline(always)]
fn ok(inst: &Instance, status: fmi2Status, call: &'static str) {
    if let Err(e) = inst.check(status, call) {
        failed(e)
    }
}

#[cold]
#[inline(never)]
fn failed(e: hydroarm_fmi_host::Error) -> ! {
    panic!("{e}")
}

/// Instantiated (logging off), experiment 0 .. t_stop, in initialization mode.
fn instantiate(fmu: &Fmu, t_stop: f64) -> Instance {
    let id = fmu.description().model_identifier().unwrap().to_string();
    let i = fmu.instantiate(&id, false).unwrap_or_else(|e| panic!("{e}"));
    ok(&i, i.setup_experiment(None, 0.0, Some(t_stop)), "fmi2SetupExperiment");
    ok(&i, i.enter_initialization_mode(), "fmi2EnterInitializationMode");
    i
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
    let p = instantiate(plant, T_STOP);
    let c = instantiate(ctrl, T_STOP);
    for (name, x) in [("h_max", h_max.h_max), ("h_contact", h_max.h_contact)] {
        if let Some(x) = x {
            ok(&p, p.set_real(&[plant.vr(name)], &[x]), "fmi2SetReal");
        }
    }
    ok(&p, p.exit_initialization_mode(), "fmi2ExitInitializationMode");
    ok(&c, c.exit_initialization_mode(), "fmi2ExitInitializationMode");
    let mut p_out_vr = vrs_of(plant, "q", N);
    p_out_vr.extend(vrs_of(plant, "dq", N));
    p_out_vr.extend(vrs_of(plant, "tau_f", N));
    let mut c_in_vr = vrs_of(ctrl, "q", N);
    c_in_vr.extend(vrs_of(ctrl, "dq", N));
    let mut c_out_vr = vrs_of(ctrl, "tau", N);
    for name in ["q_d", "dq_d", "ddq_d", "e", "s", "F_obs", "F_fuzzy"] {
        c_out_vr.extend(vrs_of(ctrl, name, N));
    }
    let mut p_in_vr = vrs_of(plant, "tau", N);
    p_in_vr.extend(vrs_of(plant, "tau_ext", N));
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
        timed!(sp.plant_get, ok(&p, p.get_real(&p_out_vr, &mut p_out), "fmi2GetReal"));
        timed!(sp.ctrl_set, ok(&c, c.set_real(&c_in_vr, &p_out[..2 * N]), "fmi2SetReal"));
        timed!(sp.ctrl_get, ok(&c, c.get_real(&c_out_vr, &mut c_out), "fmi2GetReal"));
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
        timed!(sp.plant_set, ok(&p, p.set_real(&p_in_vr, &p_in), "fmi2SetReal"));
        timed!(sp.plant_step, ok(&p, p.do_step(t, H, true), "fmi2DoStep"));
        timed!(sp.ctrl_step, ok(&c, c.do_step(t, H, true), "fmi2DoStep"));
        sp.steps += 1;
    }
    let wall = t0.elapsed();
    let e_max = e_lane.iter().fold(0.0f64, |a, &b| a.max(b));
    (wall, sp, e_max)
}

/// The oscillator: mean cost (ns) of one doStep (zero work: 1 sub-step of trivial dynamics) and
/// of one 1-variable set + get round trip, over `n` calls.
fn overhead(osc: &Fmu, n: usize) -> (f64, f64) {
    let o = instantiate(osc, 1e9);
    // the least work a step can do: one explicit sub-step
    ok(&o, o.set_integer(&[osc.vr("substeps")], &[1]), "fmi2SetInteger");
    ok(&o, o.exit_initialization_mode(), "fmi2ExitInitializationMode");
    let f = [osc.vr("F")];
    let x = [osc.vr("x")];
    let mut out = [0.0];
    let h = 1e-3;
    let t0 = Instant::now();
    for k in 0..n {
        ok(&o, o.do_step(k as f64 * h, h, true), "fmi2DoStep");
    }
    let step = t0.elapsed().as_nanos() as f64 / n as f64;
    let t1 = Instant::now();
    for k in 0..n {
        ok(&o, o.set_real(&f, &[(k & 7) as f64 * 1e-3]), "fmi2SetReal");
        ok(&o, o.get_real(&x, &mut out), "fmi2GetReal");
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
    let plant = load(&dist, "hydroarm_plant");
    let ctrl = load(&dist, "hydroarm_controller");
    let osc = load(&dist, "hydroarm_oscillator");

    if let Some(n) = profile {
        let (_, sp, _) = coupled(&plant, &ctrl, h_max, false, n);
        let o = overhead(&osc, n);
        println!("profile run: {} coupled steps, {n} oscillator steps ({o:?})", sp.steps);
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
            serde_json::json!({"what": "rust_master_loop", "master": "fmi_step (hydroarm-fmi-host, C ABI)", "scenario": scen,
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
        let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&path).expect("open --jsonl");
        for l in lines {
            writeln!(f, "{l}").unwrap();
        }
    }
}
