//! Model Exchange: fmi2GetDirectionalDerivative in Continuous-Time Mode by the continuous
//! states q, dq (the Jacobian an implicit solver uses) against central differences of
//! fmi2GetDerivatives over fmi2SetContinuousStates, on the machinery's checked operations.
mod common;
use common::*;
use hydroarm_fmi_export::instance::Instance;
use hydroarm_fmi_export::logging::Logger;
use hydroarm_fmi_export::state::Interface;
use hydroarm_model::{Model, N};
use hydroarm_plant::Plant;
use rand::{Rng, SeedableRng};
use std::ptr::null_mut;

const NX: usize = 2 * N;

fn continuous() -> Instance<Plant> {
    let log = Logger::new(None, null_mut(), "test", false);
    let mut m = Instance::<Plant>::in_process_as(log, Interface::ModelExchange).unwrap();
    m.setup_experiment(None, 0.0, None).unwrap();
    m.enter_initialization().unwrap();
    m.exit_initialization().unwrap();
    m.new_discrete_states().unwrap();
    m.enter_continuous_time_mode().unwrap();
    m
}

/// The state vector's value references in fmi2GetContinuousStates order (q then dq) and the
/// derivatives' (dq then ddq: der(q) is dq, der(dq) is ddq).
fn state_vrs() -> (Vec<u32>, Vec<u32>) {
    let names = |b: &'static str| (1..=N).map(move |i| vr(&format!("{b}[{i}]")));
    (names("q").chain(names("dq")).collect(), names("dq").chain(names("ddq")).collect())
}

fn derivatives(m: &mut Instance<Plant>, x: &[f64; NX]) -> [f64; NX] {
    m.set_continuous_states(x).unwrap();
    let mut dx = [0.0; NX];
    m.get_derivatives(&mut dx).unwrap();
    dx
}

#[test]
fn state_jacobian_equals_central_differences_of_the_derivatives() {
    let (x_vrs, dx_vrs) = state_vrs();
    let mut r = rand::rngs::StdRng::seed_from_u64(17);
    let lim = Model::paper().limits;
    let mut m = continuous();
    for k in 0..20 {
        let mut x = [0.0; NX];
        for i in 0..N {
            x[i] = r.gen_range(lim.q_min[i] + 0.05..lim.q_max[i] - 0.05);
            x[N + i] = r.gen_range(-lim.dq_max[i]..lim.dq_max[i]);
        }
        if k % 2 == 1 {
            (x[2], x[N + 2]) = (lim.q_max[2] + 0.01, 0.2); // joint 3 in its upper stop, moving in
        }
        let tau: Vec<f64> = (0..N).map(|i| r.gen_range(-0.3..0.3) * lim.tau_max[i]).collect();
        let tau_vrs: Vec<u32> = (1..=N).map(|i| vr(&format!("tau[{i}]"))).collect();
        m.set_real(&tau_vrs, &tau).unwrap();
        m.set_continuous_states(&x).unwrap();
        for j in 0..NX {
            m.set_continuous_states(&x).unwrap();
            let mut exact = [f64::NAN; NX];
            m.get_directional_derivative(&dx_vrs, &[x_vrs[j]], &[1.0], &mut exact).unwrap();
            let h = 1e-5 * x[j].abs().max(1.0);
            let (mut p, mut n) = (x, x);
            p[j] += h;
            n[j] -= h;
            let (fp, fn_) = (derivatives(&mut m, &p), derivatives(&mut m, &n));
            let scale = exact.iter().fold(0.0f64, |a, e| a.max(e.abs())).max(1e-300);
            for i in 0..NX {
                let fd = (fp[i] - fn_[i]) / (2.0 * h);
                let err = (exact[i] - fd).abs() / scale;
                assert!(err < 1e-6, "state {k}: d der[{i}] / d x[{j}]: exact {} vs fd {fd} ({err:e})", exact[i]);
            }
            // der(q) by the states is the identity's lower block: d dq / d x_j exactly.
            for (i, &e) in exact.iter().enumerate().take(N) {
                assert_eq!(e, f64::from(j == N + i), "d der(q[{i}]) / d x[{j}]");
            }
        }
    }
}

/// A state is a known only where the standard allows it: not in Co-Simulation's Step Mode.
#[test]
fn states_are_no_knowns_in_co_simulation() {
    let (x_vrs, dx_vrs) = state_vrs();
    let log = Logger::new(None, null_mut(), "test", false);
    let mut m = Instance::<Plant>::in_process(log).unwrap();
    m.setup_experiment(None, 0.0, None).unwrap();
    m.enter_initialization().unwrap();
    m.exit_initialization().unwrap();
    let mut out = [0.0; NX];
    assert!(m.get_directional_derivative(&dx_vrs, &[x_vrs[0]], &[1.0], &mut out).is_err());
}
