//! The controller FMU (through its C ABI) in closed loop with the library plant against
//! hydroarm-control's in-process reference loop `closed_loop::simulate`: same settings, same
//! step sequence, bit-identical torques and errors; and the paper scenario's tracking bars.
mod common;
use common::{bits, ready, run_with_plant, with_method, ControllerCalls};
use hydroarm_control::closed_loop::{simulate, ClosedLoopConfig, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Model, N};

fn reference(method: Method, cfg: &ClosedLoopConfig) -> hydroarm_control::closed_loop::Record {
    let mut c = Controller::new(Model::paper(), ControllerParams::paper(method).unwrap(), Trajectory::paper()).unwrap();
    simulate(&mut c, cfg).unwrap()
}

/// Paper scenario, afsmc, 1 ms, over the whole 13.87 s trajectory: the FMU run equals the
/// in-process run bit for bit (tau, e, q_d, F_obs at every step; CE and EC), and meets the
/// issue's tracking bars (RMS < 2e-3 rad, max < 1e-2 rad per joint after 0.2 s).
#[test]
fn fmu_equals_in_process_closed_loop_and_tracks() {
    let traj = Trajectory::paper();
    let cfg = ClosedLoopConfig::scenario(Scenario::Nominal, &traj).unwrap();
    let rec = reference(Method::Afsmc, &cfg);
    let f = ready();
    let run = run_with_plant(&f, &cfg);
    assert_eq!(run.tau.len(), rec.tau.len());
    assert_eq!(run.tau.len(), 13871);
    for (k, (a, b)) in bits(&run.tau).iter().zip(bits(&rec.tau)).enumerate() {
        assert_eq!(*a, b, "tau differs at step {k}: {} vs {}", run.tau[k], rec.tau[k]);
    }
    assert_eq!(bits(&run.e), bits(&rec.e), "e");
    assert_eq!(bits(&run.q_d), bits(&rec.q_d), "q_d");
    assert_eq!(bits(&run.f_obs), bits(&rec.f_obs), "F_obs");
    assert_eq!(
        run.paper.ce.to_bits(),
        rec.metrics.paper.ce.to_bits(),
        "CE {} vs {}",
        run.paper.ce,
        rec.metrics.paper.ce
    );
    assert_eq!(
        run.paper.ec.to_bits(),
        rec.metrics.paper.ec.to_bits(),
        "EC {} vs {}",
        run.paper.ec,
        rec.metrics.paper.ec
    );
    assert_eq!(run.paper.samples, 1388);
    let (rms, max) = (run.error.rms(), run.error.max_abs);
    println!("afsmc through the FMU: CE = {:.6} rad, EC = {:.6e} N m", run.paper.ce, run.paper.ec);
    println!("RMS |e| after 0.2 s (rad): {:?}", rms.as_slice());
    println!("max |e| after 0.2 s (rad): {:?}", max.as_slice());
    for i in 0..N {
        assert!(rms[i] < 2e-3, "joint {}: RMS {} rad", i + 1, rms[i]);
        assert!(max[i] < 1e-2, "joint {}: max {} rad", i + 1, max[i]);
    }
    // Paper-style figures (SPEC.md): CE below the paper's, EC within 5 % of it.
    assert!(run.paper.ce < 5.3573, "CE {}", run.paper.ce);
    assert!((run.paper.ec / 2.2522e6 - 1.0).abs() < 0.05, "EC {}", run.paper.ec);
}

/// Every method through the FMU equals the in-process run with the same method (whole
/// trajectory); prints the paper-style figures of each.
#[test]
fn every_method_equals_in_process_run() {
    let traj = Trajectory::paper();
    let cfg = ClosedLoopConfig::scenario(Scenario::Nominal, &traj).unwrap();
    for m in Method::ALL {
        let rec = reference(m, &cfg);
        let f = with_method(m.code());
        assert_eq!(f.int("method"), m.code());
        let run = run_with_plant(&f, &cfg);
        assert_eq!(bits(&run.tau), bits(&rec.tau), "{m}: tau");
        assert_eq!(bits(&run.e), bits(&rec.e), "{m}: e");
        assert_eq!(run.paper.ce.to_bits(), rec.metrics.paper.ce.to_bits(), "{m}: CE");
        assert_eq!(run.paper.ec.to_bits(), rec.metrics.paper.ec.to_bits(), "{m}: EC");
        let (rms, max) = (run.error.rms(), run.error.max_abs);
        println!(
            "{m}: CE = {:.4} rad, EC = {:.5e} N m, max RMS |e| = {:.3e} rad, max |e| = {:.3e} rad (after 0.2 s)",
            run.paper.ce,
            run.paper.ec,
            rms.max(),
            max.max()
        );
    }
}

/// Robustness scenario (plant mass scale 1.1, sinusoidal disturbance) through the FMU, 3 s
/// prefix: still the in-process result.
#[test]
fn robustness_scenario_equals_in_process_run() {
    let traj = Trajectory::paper();
    let mut cfg = ClosedLoopConfig::scenario(Scenario::Robustness, &traj).unwrap();
    cfg.t_end = 3.0;
    cfg.t_metrics_end = 3.0;
    let rec = reference(Method::Afsmc, &cfg);
    let run = run_with_plant(&ready(), &cfg);
    assert_eq!(bits(&run.tau), bits(&rec.tau));
    assert_eq!(bits(&run.f_obs), bits(&rec.f_obs));
}
