//! Criterion benchmarks of forward kinematics, the Jacobian and the analytic IK.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hydroarm_model::{ik, kinematics, params::paper_waypoints, Model};

fn bench(c: &mut Criterion) {
    let m = Model::paper();
    let q = paper_waypoints()[3];
    let target = kinematics::tool_pose(&m, &q);
    c.bench_function("fk_tool_pose", |b| b.iter(|| kinematics::tool_pose(black_box(&m), black_box(&q))));
    c.bench_function("fk_frames", |b| b.iter(|| kinematics::frames(black_box(&m), black_box(&q))));
    c.bench_function("jacobian", |b| b.iter(|| kinematics::jacobian(black_box(&m), black_box(&q))));
    c.bench_function("manipulability", |b| b.iter(|| kinematics::manipulability(black_box(&m), black_box(&q))));
    c.bench_function("jacobian_checked", |b| {
        b.iter(|| kinematics::jacobian_checked(black_box(&m), black_box(&q), kinematics::SINGULAR_TOL))
    });
    c.bench_function("ik_solve_all", |b| b.iter(|| ik::solve_all(black_box(&m), black_box(&target), black_box(q[1]))));
    let mut buf = Vec::with_capacity(8);
    c.bench_function("ik_solve_all_into", |b| {
        b.iter(|| ik::solve_all_into(black_box(&m), black_box(&target), black_box(q[1]), &mut buf))
    });
    c.bench_function("ik_solve", |b| {
        b.iter(|| ik::solve(black_box(&m), black_box(&target), black_box(q[1]), black_box(&q)))
    });
    let mut q_ref = q;
    q_ref[1] = m.limits.q_max[1];
    c.bench_function("ik_solve_redundant_scan", |b| {
        b.iter(|| ik::solve_redundant(black_box(&m), black_box(&target), black_box(&q_ref)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
