//! Gain sweep helper: `cargo run --release -p hydroarm-control --example tune`.
use hydroarm_control::closed_loop::{simulate, ClosedLoopConfig, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method};
use hydroarm_model::{trajectory::Trajectory, Model};

fn main() {
    let traj = Trajectory::paper();
    for scale in [100.0, 1.0, 0.1] {
        for scenario in [Scenario::Nominal, Scenario::Robustness] {
            let mut p = ControllerParams::paper(Method::Afsmc).unwrap();
            p.fuzzy_rho *= scale;
            let mut c = Controller::new(Model::paper(), p, traj.clone()).unwrap();
            let cfg = ClosedLoopConfig::scenario(scenario, &traj).unwrap();
            let r = simulate(&mut c, &cfg).unwrap();
            let m = r.metrics;
            println!("rho x{scale:<6} {:<11} CE {:.4} EC {:.5e} max7 {:.2e} maxff {:.2}", scenario.name(), m.paper.ce, m.paper.ec, m.error.max_abs[6],
                r.f_fuzzy.iter().map(|v| v.abs().max()).fold(0.0, f64::max));
        }
    }
}
