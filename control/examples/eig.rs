use hydroarm_model::*;
fn main() {
    let m = Model::paper();
    let tr = trajectory::Trajectory::paper();
    let mut ec = 0.0; let mut ec_sat = 0.0; let mut ecf = 0.0;
    for k in 0..=1387 {
        let s = tr.sample(k as f64 * 0.01);
        let tau = dynamics::inverse_dynamics(&m, &s.q, &s.dq, &s.ddq);
        let f = friction::friction_torque(&m.friction, &s.dq);
        ec += tau.abs().sum() / 7.0;
        ecf += (tau + f).abs().sum() / 7.0;
        ec_sat += (tau + f).zip_map(&m.limits.tau_max, |a, b| a.clamp(-b, b)).abs().sum() / 7.0;
    }
    println!("ID EC {ec:.5e}, with friction {ecf:.5e}, saturated {ec_sat:.5e}");
}
