//! Size of the disturbance the observer must follow, f = D^-1 F (rad/s^2), at waypoint 1 for
//! the observer check and the robustness amplitude, and the eigenvalues of D (coupling):
//! `cargo run --release -p hydroarm-control --example observer_sizing`.
use hydroarm_model::*;
fn main() {
    let m = Model::paper();
    let q = params::paper_waypoints()[0];
    let d = dynamics::mass_matrix(&m, &q);
    let f = Vec7::from_fn(|i, _| if i % 2 == 0 { -0.1 } else { 0.1 } * m.limits.tau_max[i]);
    println!("f = D^-1 F (obs check) {:?}", (d.try_inverse().unwrap() * f).as_slice());
    let f2 = m.limits.tau_max * 0.05;
    println!("f robustness amplitude {:?}", (d.try_inverse().unwrap() * f2).as_slice());
    println!("eig D {:?}", d.symmetric_eigenvalues().as_slice());
}
