//! `hydroarm demo`: the README's main job. Until the FMUs exist it prints the model's facts
//! and the inverse-dynamics figures of the paper's trajectory.

use hydroarm_model::metrics::{is_sample_instant, PaperMetrics};
use hydroarm_model::params::{paper_waypoints, PAPER_WAYPOINT1_TOOL_MM};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{cylinders, dynamics, friction, kinematics, Model, Vec7, N};

#[derive(clap::Args, Debug)]
pub struct Args {}

fn fmt7(v: &Vec7, prec: usize) -> String {
    v.iter().map(|x| format!("{x:.prec$}")).collect::<Vec<_>>().join(", ")
}

pub fn run(_args: Args) -> anyhow::Result<()> {
    let m = Model::paper();
    let q1 = paper_waypoints()[0];
    println!(
        "hydroarm: {} links, total mass {:.3} kg, g = {} m/s^2",
        N,
        m.links.iter().map(|l| l.mass).sum::<f64>(),
        m.gravity
    );

    let p = kinematics::tool_pose(&m, &q1).translation.vector * 1e3;
    println!(
        "waypoint 1 tool origin: ({:.2}, {:.2}, {:.2}) mm   (paper: ({}, {}, {}) mm)",
        p.x, p.y, p.z, PAPER_WAYPOINT1_TOOL_MM[0], PAPER_WAYPOINT1_TOOL_MM[1], PAPER_WAYPOINT1_TOOL_MM[2]
    );
    let d = dynamics::mass_matrix(&m, &q1);
    println!("waypoint 1 inertia diagonal D_ii (kg m^2): {}", fmt7(&d.diagonal(), 3));
    println!(
        "waypoint 1 gravity torque G (N m):         {}",
        fmt7(&dynamics::gravity(&m, &q1), 1)
    );

    println!("hydraulic cylinders at waypoint 1 (joint: L (m), dL/dq (m)):");
    for (k, s) in cylinders::states(&m, &q1, &Vec7::zeros()).iter().enumerate() {
        println!("  joint {}: L = {:.4}, arm = {:.4}", m.cylinders[k].joint, s.length, s.arm);
    }

    // Inverse dynamics + friction along the planned trajectory, sampled every 10 ms.
    let traj = Trajectory::paper();
    let h = 1e-3;
    let steps = (traj.duration() / h).round() as usize;
    let mut metrics = PaperMetrics::default();
    let mut peak = Vec7::zeros();
    for k in 0..=steps {
        if !is_sample_instant(k, h) {
            continue;
        }
        let s = traj.sample(k as f64 * h);
        let tau = dynamics::inverse_dynamics(&m, &s.q, &s.dq, &s.ddq) + friction::friction_torque(&m.friction, &s.dq);
        peak = peak.sup(&tau.abs());
        metrics.add(&Vec7::zeros(), &tau);
    }
    println!(
        "planned trajectory ({:.2} s, {} samples every 10 ms): EC = {:.4e} N m (SPEC.md: about 2.31e6; paper's closed loop 2.2522e6)",
        traj.duration(),
        metrics.samples,
        metrics.ec
    );
    println!("peak |tau| along it (N m): {}", fmt7(&peak, 1));
    println!("torque limits (N m):       {}", fmt7(&m.limits.tau_max, 1));
    Ok(())
}
