//! The plant's derivative calls through its exported C ABI: directional derivatives against
//! central finite differences of what the FMU itself returns, output derivatives against the
//! values and a difference over a small step, input derivatives against many small steps.
mod common;
use common::*;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_export::variable::Causality;
use hydroarm_fmi_host::Instance;
use hydroarm_model::{Model, Vec7, N};
use rand::{Rng, SeedableRng};

/// The names of the inputs (tau, cyl{2..6}.F, tau_ext), of q0 and dq0 and of q, dq, ddq, tau_f.
fn names(bases: &[&str]) -> Vec<String> {
    bases
        .iter()
        .flat_map(|b| match *b {
            "cyl.F" => (2..=6).map(|j| format!("cyl{j}.F")).collect::<Vec<_>>(),
            b => (1..=N).map(|i| format!("{b}[{i}]")).collect(),
        })
        .collect()
}
const INPUTS: [&str; 3] = ["tau", "cyl.F", "tau_ext"];

fn vrs(names: &[String]) -> Vec<u32> {
    names.iter().map(|n| vr(n)).collect()
}

fn reals(f: &Instance, vrs: &[u32]) -> Vec<f64> {
    let mut v = vec![f64::NAN; vrs.len()];
    assert_eq!(f.get_real(vrs, &mut v), fmi2OK, "{:?}", f.messages());
    v
}

fn derivative(f: &Instance, unknowns: &[u32], known: u32) -> Vec<f64> {
    let mut out = vec![f64::NAN; unknowns.len()];
    assert_eq!(f.get_directional_derivative(unknowns, &[known], &[1.0], &mut out), fmi2OK, "{:?}", f.messages());
    out
}

/// Central difference of `unknowns` by the variable `known` (step `h`), set through fmi2SetReal.
fn central(f: &Instance, unknowns: &[u32], known: u32, h: f64) -> Vec<f64> {
    let x = reals(f, &[known])[0];
    let at = |e: f64| {
        assert_eq!(f.set_real(&[known], &[x + e]), fmi2OK, "{:?}", f.messages());
        reals(f, unknowns)
    };
    let (p, m) = (at(h), at(-h));
    assert_eq!(f.set_real(&[known], &[x]), fmi2OK);
    p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

/// Largest |exact - fd| over the largest |exact| of one direction (1e-300 floor: an all-zero
/// column must then be zero in the differences too).
fn relative(exact: &[f64], fd: &[f64]) -> f64 {
    let scale = exact.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    exact.iter().zip(fd).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale
}

/// A random plant in Initialization Mode: q0 within the ranges (every other one with joint 3
/// beyond its upper stop, moving out), dq0 and the inputs random.
fn random_plant(r: &mut impl Rng, k: usize) -> Instance {
    let lim = Model::paper().limits;
    let f = init_mode();
    let mut q0 = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] + 0.05..lim.q_max[i] - 0.05));
    let mut dq0 = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
    if k % 2 == 1 {
        (q0[2], dq0[2]) = (lim.q_max[2] + r.gen_range(1e-3..2e-2), r.gen_range(0.05..0.5));
    }
    f.put7("q0", &q0);
    f.put7("dq0", &dq0);
    f.put7("tau", &Vec7::from_fn(|i, _| r.gen_range(-0.5 * lim.tau_max[i]..0.5 * lim.tau_max[i])));
    for j in 2..=6 {
        f.put_ok(&format!("cyl{j}.F"), r.gen_range(-2e4..2e4));
    }
    f.put7("tau_ext", &Vec7::from_fn(|_, _| r.gen_range(-50.0..50.0)));
    f
}

/// At 20 random states, every seed direction (the 19 inputs, q0[1..7], dq0[1..7]) one at a
/// time: d(ddq, q, dq, tau_f) against central differences of the FMU's own outputs, relative
/// error per direction below 1e-6, in Initialization Mode (knowns: inputs, q0, dq0) and in
/// Step Mode (knowns: the inputs; q, dq, tau_f exactly 0 there).
#[test]
fn directional_derivatives_match_central_differences() {
    let mut r = rand::rngs::SmallRng::seed_from_u64(0xdd);
    let unknowns = vrs(&names(&["ddq", "q", "dq", "tau_f"]));
    let inputs = vrs(&names(&INPUTS));
    let states = vrs(&names(&["q0", "dq0"]));
    let mut worst = 0.0f64;
    for k in 0..20 {
        let f = random_plant(&mut r, k);
        let steps =
            inputs.iter().map(|&v| (v, 1e-2)).chain(states.iter().enumerate().map(|(d, &v)| (v, [1e-5, 1e-4][d / N])));
        for (known, h) in steps {
            let (exact, fd) = (derivative(&f, &unknowns, known), central(&f, &unknowns, known, h));
            let e = relative(&exact, &fd);
            worst = worst.max(e);
            assert!(e < 1e-6, "state {k}, known vr {known}: relative error {e:e}\n{exact:?}\n{fd:?}");
        }
        f.exit_init();
        for &known in &inputs {
            let (exact, fd) = (derivative(&f, &unknowns, known), central(&f, &unknowns, known, 1e-2));
            assert!(exact[N..].iter().all(|&x| x == 0.0), "q, dq, tau_f by an input: {exact:?}");
            let e = relative(&exact, &fd);
            worst = worst.max(e);
            assert!(e < 1e-6, "step mode, state {k}, known vr {known}: relative error {e:e}");
        }
    }
    println!("largest relative error of a direction: {worst:e}");
}

/// In Step Mode every Real output's partial by an input its ModelStructure does not list is
/// exactly 0, and a listed one is what the differences give (ddq: all inputs).
#[test]
fn derivatives_agree_with_the_model_structure() {
    let f = ready();
    f.put7("tau", &Vec7::repeat(100.0));
    let vars = hydroarm_fmi_export::description::variables::<hydroarm_plant::Plant>().unwrap();
    let real = |v: &&hydroarm_fmi_export::variable::Variable| {
        v.kind.base_type() == hydroarm_fmi_export::variable::BaseType::Real
    };
    let outputs: Vec<_> = vars.iter().filter(|v| v.causality == Causality::Output).filter(real).collect();
    let inputs: Vec<_> = vars.iter().filter(|v| v.causality == Causality::Input).collect();
    let out_vrs: Vec<u32> = outputs.iter().map(|v| v.vr).collect();
    for u in &inputs {
        let d = derivative(&f, &out_vrs, u.vr);
        let fd = central(&f, &out_vrs, u.vr, 1e-2);
        for ((o, &x), &y) in outputs.iter().zip(&d).zip(&fd) {
            let listed = o.dependencies.as_ref().is_none_or(|l| l.contains(&u.vr));
            if !listed {
                assert_eq!(x, 0.0, "d {} / d {}", o.name, u.name);
            }
            assert!((x - y).abs() <= 1e-6 * x.abs().max(1e-3), "d {} / d {}: {x} vs {y}", o.name, u.name);
        }
    }
}

/// The refusals: a parameter other than q0/dq0 with a nonzero seed, an unknown by q0 that is
/// not provided, NULL arrays, an unknown vr, an input as unknown, a parameter as known in Step
/// Mode, a call before initialisation.
#[test]
fn directional_derivative_refusals() {
    let f = fmu().instantiate("plant", true).unwrap();
    let (ddq, q0, g, tau) = (vr("ddq[1]"), vr("q0[1]"), vr("g"), vr("tau[1]"));
    let mut out = [0.0];
    assert_eq!(f.get_directional_derivative(&[ddq], &[tau], &[1.0], &mut out), fmi2Error, "in Instantiated");
    let f = init_mode();
    assert_eq!(f.get_directional_derivative(&[ddq], &[g], &[1.0], &mut out), fmi2Error);
    assert!(f.error().contains("not provided"), "{}", f.error());
    let f = init_mode();
    assert_eq!(f.get_directional_derivative(&[ddq], &[g], &[0.0], &mut out), fmi2OK, "a zero seed adds nothing");
    assert_eq!(f.get_directional_derivative(&[vr("ee.x")], &[q0], &[1.0], &mut out), fmi2Error);
    assert!(f.error().contains("not provided"), "{}", f.error());
    let f = ready();
    for (u, k) in [(tau, tau), (ddq, q0), (ddq, g), (999, tau), (ddq, 999), (vr("stop_active[1]"), tau)] {
        let f2 = ready();
        assert_eq!(f2.get_directional_derivative(&[u], &[k], &[1.0], &mut out), fmi2Error, "({u}, {k})");
    }
    // NULL arrays with counts > 0 (through the raw function).
    let fun = f.functions().fmi2GetDirectionalDerivative;
    let (u, k, s) = ([ddq], [tau], [1.0]);
    // SAFETY: the arrays are NULL or of one element, as the counts say.
    let st = unsafe { fun(f.raw(), std::ptr::null(), 1, k.as_ptr(), 1, s.as_ptr(), out.as_mut_ptr()) };
    assert_eq!(st, fmi2Error);
    let f = ready();
    let st = unsafe { fun(f.raw(), u.as_ptr(), 1, k.as_ptr(), 1, std::ptr::null(), out.as_mut_ptr()) };
    assert_eq!(st, fmi2Error);
    let f = ready();
    let st = unsafe { fun(f.raw(), u.as_ptr(), 1, k.as_ptr(), 1, s.as_ptr(), std::ptr::null_mut()) };
    assert_eq!(st, fmi2Error);
    let f = ready();
    let st = unsafe { fun(f.raw(), std::ptr::null(), 0, std::ptr::null(), 0, std::ptr::null(), std::ptr::null_mut()) };
    assert_eq!(st, fmi2OK, "nothing asked");
}

/// d q/dt = dq and d dq/dt = ddq bit for bit; d tau_f/dt and d cyl.L/dt against a difference
/// over a 1e-6 s step (relative 1e-4: the difference's own error is ~h |x''| / 2);
/// order 2, an input, ee.x: fmi2Error.
#[test]
fn output_derivatives() {
    let f = ready();
    f.put7("tau", &Vec7::from([300.0, -2000.0, 1500.0, 200.0, -50.0, 20.0, 1.0]));
    for _ in 0..50 {
        assert_eq!(f.step(1e-3), fmi2OK);
    }
    let names = names(&["q", "dq", "tau_f"]).into_iter().chain((2..=6).map(|j| format!("cyl{j}.L")));
    let out_vrs = vrs(&names.collect::<Vec<_>>());
    let mut d = vec![f64::NAN; out_vrs.len()];
    assert_eq!(f.get_real_output_derivatives(&out_vrs, &vec![1; out_vrs.len()], &mut d), fmi2OK, "{:?}", f.messages());
    let (dq, ddq) = (f.real7("dq"), f.real7("ddq"));
    for i in 0..N {
        assert_eq!(d[i].to_bits(), dq[i].to_bits());
        assert_eq!(d[N + i].to_bits(), ddq[i].to_bits());
    }
    let x0 = reals(&f, &out_vrs);
    let h = 1e-6;
    assert_eq!(f.step(h), fmi2OK);
    let x1 = reals(&f, &out_vrs);
    for (k, &vr) in out_vrs.iter().enumerate() {
        let fd = (x1[k] - x0[k]) / h;
        assert!((fd - d[k]).abs() <= 1e-4 * d[k].abs().max(1e-3), "vr {vr}: {} vs {fd}", d[k]);
    }
    let mut one = [0.0];
    for (name, order) in [("q[1]", 2), ("q[1]", 0), ("tau[1]", 1), ("ee.x", 1), ("energy", 1)] {
        let f = ready();
        assert_eq!(f.get_real_output_derivatives(&[vr(name)], &[order], &mut one), fmi2Error, "{name} order {order}");
    }
    let f = init_mode();
    assert_eq!(f.get_real_output_derivatives(&[vr("q[1]")], &[1], &mut one), fmi2Error, "not in Initialization Mode");
}

/// A torque ramp within one 20 ms step is the limit of many small steps with the torque set
/// to the ramp's value at each small step's middle. That reference is the midpoint rule on
/// each piece, so its distance from the exact ramp is `e(δ) = C δ^2 + O(δ^3)`: the distances
/// at δ = 0.5 ms and δ/2 must satisfy `|e(δ) - 4 e(δ/2)| = O(δ^3)`, checked as below 5 % of
/// e(δ) (a ramp result off by anything else, e.g. the stage times wrong, leaves a
/// δ-independent part and fails it), with e(δ) small (< 1e-5 rad, rad/s). The derivative
/// stays when the torque is set again; set to 0, the steps are the held ones bit for bit.
#[test]
fn input_derivatives_ramp_the_torque() {
    let tau0 = Vec7::from([0.0, -3000.0, 2000.0, 300.0, 0.0, 50.0, 0.0]);
    let rate = Vec7::from([2e4, -1e5, 5e4, 1e4, 2e3, -1e3, 10.0]);
    let tau_vrs = vrs(&names(&["tau"]));
    let (t_end, big) = (0.02, 0.02);
    let ramped = || {
        let f = ready();
        f.put7("tau", &tau0);
        assert_eq!(f.set_real_input_derivatives(&tau_vrs, &[1; N], rate.as_slice()), fmi2OK, "{:?}", f.messages());
        assert_eq!(f.step(big), fmi2OK);
        (f.q(), f.dq())
    };
    let (q_r, dq_r) = ramped();
    let pieces = |n: usize| {
        let f = ready();
        let d = t_end / n as f64;
        for m in 0..n {
            f.put7("tau", &(tau0 + rate * ((m as f64 + 0.5) * d)));
            assert_eq!(f.step(d), fmi2OK);
        }
        (f.q() - q_r).amax().max((f.dq() - dq_r).amax())
    };
    let (e1, e2) = (pieces(40), pieces(80));
    println!("ramp vs pieces: {e1:e} (0.5 ms), {e2:e} (0.25 ms), ratio {}", e1 / e2);
    assert!(e1 < 1e-5, "{e1:e}");
    assert!((e1 - 4.0 * e2).abs() < 0.05 * e1, "second order towards the ramp: {e1:e}, {e2:e}");
    // The derivative stays after the torque is set again.
    let f = ready();
    assert_eq!(f.set_real_input_derivatives(&tau_vrs, &[1; N], rate.as_slice()), fmi2OK);
    f.put7("tau", &tau0);
    assert_eq!(f.step(big), fmi2OK);
    assert_eq!(f.q(), q_r);
    // Back to 0: the held step, bit for bit the library's.
    assert_eq!(f.set_real_input_derivatives(&tau_vrs, &[1; N], &[0.0; N]), fmi2OK);
    let mut r = Reference::new(hydroarm_model::plant::PlantConfig::default());
    r.state = hydroarm_model::plant::PlantState { q: f.q(), dq: f.dq() };
    r.inputs.tau = tau0;
    assert_eq!(f.step(1e-3), fmi2OK);
    r.step(1e-3);
    assert_eq!(f.q().map(f64::to_bits), r.state.q.map(f64::to_bits));
    // Refused: order 2, an output, a parameter, NULL.
    for (name, order) in [("tau[1]", 2), ("q[1]", 1), ("g", 1)] {
        let f = ready();
        assert_eq!(f.set_real_input_derivatives(&[vr(name)], &[order], &[1.0]), fmi2Error, "{name} order {order}");
    }
}

/// Through the C ABI, d ddq / d tau is D(q)^-1 of the library's D: `D J_tau = 1` to 1e-12 at
/// 20 random states (Step Mode, after one step from each).
#[test]
fn torque_derivative_is_the_inverse_inertia() {
    let mut r = rand::rngs::SmallRng::seed_from_u64(0xd0);
    let model = Model::paper().with_uncertainty(0.0, 1.0).unwrap();
    let ddq = vrs(&names(&["ddq"]));
    let tau = vrs(&names(&["tau"]));
    for k in 0..20 {
        let f = random_plant(&mut r, k);
        f.exit_init();
        assert!(f.step(1e-3) <= fmi2Warning, "{:?}", f.messages());
        let j = hydroarm_model::Mat7::from_fn(|i, c| derivative(&f, &ddq, tau[c])[i]);
        let d = hydroarm_model::dynamics::mass_matrix(&model, &f.q());
        let err = (d * j - hydroarm_model::Mat7::identity()).amax();
        assert!(err < 1e-12, "state {k}: |D J_tau - 1| = {err:e}");
    }
}
