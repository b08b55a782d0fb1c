//! Prints S1..S4 and f under every candidate reading of Eqs. 26-28 for the paper's optimised
//! segment times, the 2.5 s baseline and a 3 s baseline (7 x 3 s = 21 s = the paper's
//! unoptimised S1), and the relative distance to the paper's figures.
//! `cargo run --release -p hydroarm-planning --example readings`
use hydroarm_model::params::{paper_waypoints, BASELINE_SEGMENT_TIMES, PAPER_SEGMENT_TIMES};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::Model;
use hydroarm_planning::objectives::{evaluate, Definitions, Measure, SingularityMeasure, Weights};

fn main() {
    fixed_q2_baseline();
    let m = Model::paper();
    let w = paper_waypoints();
    let cases: [(&str, [f64; 7], [f64; 3]); 3] = [
        ("paper GA times", PAPER_SEGMENT_TIMES, [3.0977, 10.4797, 1.2761]),
        ("2.5 s baseline", BASELINE_SEGMENT_TIMES, [6.6975, 23.2836, 9.3051]),
        ("3.0 s baseline", [3.0; 7], [6.6975, 23.2836, 9.3051]),
    ];
    let measures = [Measure::MeanAbs, Measure::MeanSquare, Measure::RmsSum, Measure::RmsNorm];
    println!("{:<16} {:<11} {:>9} {:>9}   paper S2 / S3", "case", "measure", "S2", "S3");
    for (name, t, paper) in &cases {
        let tr = Trajectory::through_waypoints(&w, t).unwrap();
        for meas in measures {
            let d = Definitions { jerk: meas, accel: meas, ..Definitions::default() };
            let o = evaluate(&m, &tr, &d, &Weights::default());
            println!(
                "{:<16} {:<11} {:>9.4} {:>9.4}   {} / {}",
                name,
                format!("{meas:?}"),
                o.s2,
                o.s3,
                paper[0],
                paper[1]
            );
        }
        for sm in [SingularityMeasure::SqrtDet, SingularityMeasure::Det] {
            let d = Definitions { singularity: sm, ..Definitions::default() };
            let o = evaluate(&m, &tr, &d, &Weights::default());
            println!(
                "{:<16} S4 {:<8} {:>9.4}   paper S4 {}   (S1 {:.2})",
                name,
                format!("{sm:?}"),
                o.s4,
                paper[2],
                o.s1
            );
        }
    }
}

/// The paper's unoptimised case holds q2 = -1.2217 rad at every waypoint (Sec. 4.3): the same
/// tool poses (FK of Tables 5/6) solved by the IK with that q2 give different joint waypoints.
fn fixed_q2_baseline() {
    use hydroarm_model::ik;
    use hydroarm_model::kinematics::tool_pose;
    let m = Model::paper();
    let w = paper_waypoints();
    let mut q_prev = w[0];
    let mut fixed = Vec::new();
    for (k, q) in w.iter().enumerate() {
        match ik::solve_all(&m, &tool_pose(&m, q), -1.2217).and_then(|b| ik::select(&m, &b, &q_prev)) {
            Ok(x) => {
                fixed.push(x);
                q_prev = x;
            }
            Err(e) => {
                println!("fixed-q2 baseline: waypoint {} has no admissible branch with q2 = -1.2217 ({e})", k + 1);
                return;
            }
        }
    }
    println!("fixed-q2 waypoints (q2 = -1.2217 rad at every waypoint):");
    for q in &fixed {
        println!("  {:?}", q.iter().map(|x| (x * 1e4).round() / 1e4).collect::<Vec<_>>());
    }
    for t in [2.5, 3.0] {
        let tr = Trajectory::through_waypoints(&fixed, &[t; 7]).unwrap();
        let o = evaluate(&m, &tr, &Definitions::default(), &Weights::default());
        let lim = hydroarm_planning::constraints::usage(tr.segments.iter(), &m.limits);
        println!(
            "  {t} s each: S1 {:.2} S2 {:.4} S3 {:.4} S4 {:.4} f {:.4} (feasible: {})",
            o.s1,
            o.s2,
            o.s3,
            o.s4,
            o.f,
            lim.feasible(1e-9)
        );
    }
}
