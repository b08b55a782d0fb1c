//! Gain sweep helper: `cargo run --release -p hydroarm-control --example tune`.
//! Runs afsmc with the defaults, with a range of fuzzy rates, and in the "literal" sampled
//! form (pure sign injection with eps = 3 rad/s^2, Eq. 40 without the linear layer).
//! `tune steps`: afsmc in the nominal scenario at communication steps 0.5, 1, 2, 5 ms.
use hydroarm_control::closed_loop::{simulate, ClosedLoopConfig, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method};
use hydroarm_model::{trajectory::Trajectory, Model, Vec7};

fn run(label: &str, p: ControllerParams, traj: &Trajectory) {
    for scenario in Scenario::ALL {
        let mut c = Controller::new(Model::paper(), p.clone(), traj.clone()).unwrap();
        let cfg = ClosedLoopConfig::scenario(scenario, traj).unwrap();
        let r = simulate(&mut c, &cfg).unwrap();
        let m = r.metrics;
        let tau_ext = Model::paper().limits.tau_max * 0.1;
        let rel = m.observer_rms_error.component_div(&tau_ext);
        println!(
            "{label:<28} {:<15} CE {:.4} EC {:.5e} max|e| j1-5,7 {:.2e} j6 {:.2e} obs rel err max(j1-5,7) {:.3}",
            scenario.name(),
            m.paper.ce,
            m.paper.ec,
            [0, 1, 2, 3, 4, 6].iter().map(|&i| m.error.max_abs[i]).fold(0.0, f64::max),
            m.error.max_abs[5],
            [0, 1, 2, 3, 4, 6].iter().map(|&i| rel[i]).fold(0.0, f64::max),
        );
    }
}

fn main() {
    let traj = Trajectory::paper();
    if std::env::args().nth(1).as_deref() == Some("steps") {
        for h in [0.5e-3, 1e-3, 2e-3, 5e-3] {
            let p = ControllerParams::paper(Method::Afsmc).unwrap();
            let mut c = Controller::new(Model::paper(), p, traj.clone()).unwrap();
            let mut cfg = ClosedLoopConfig::scenario(Scenario::Nominal, &traj).unwrap();
            cfg.h = h;
            match simulate(&mut c, &cfg) {
                Ok(r) => println!(
                    "h = {h:e} s: CE {:.4} EC {:.5e} max|e| {:.2e} (joint 6 {:.2e})",
                    r.metrics.paper.ce,
                    r.metrics.paper.ec,
                    [0, 1, 2, 3, 4, 6].iter().map(|&i| r.metrics.error.max_abs[i]).fold(0.0, f64::max),
                    r.metrics.error.max_abs[5]
                ),
                Err(e) => println!("h = {h:e} s: error {e}"),
            }
        }
        return;
    }
    let base = ControllerParams::paper(Method::Afsmc).unwrap();
    run("defaults", base.clone(), &traj);
    for scale in [100.0, 10.0, 0.1] {
        let mut p = base.clone();
        p.fuzzy_rho *= scale;
        run(&format!("fuzzy rho x{scale}"), p, &traj);
    }
    let mut p = base.clone();
    p.eps = Vec7::repeat(3.0);
    p.eps_layer = Vec7::zeros();
    p.rl_layer = Vec7::zeros();
    run("literal (eps 3, no layers)", p, &traj);
    let mut p = base;
    p.eps = Vec7::repeat(3.0);
    p.eps_layer = Vec7::repeat(6e-3);
    run("eps 3 with layer", p, &traj);
}
