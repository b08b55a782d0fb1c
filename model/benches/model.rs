//! Criterion benchmarks of the dynamics and the plant step (time per call).
//! Run: `cargo bench -p hydroarm-model --bench model -- --warm-up-time 1 --measurement-time 3`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use hydroarm_model::dynamics::reference::{self, lagrange};
use hydroarm_model::dynamics::{self, aba};
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{Derived, Model, Vec7};

fn state() -> (Vec7, Vec7, Vec7) {
    let q = paper_waypoints()[2];
    let dq = Vec7::from([0.3, -0.2, 0.5, -0.4, 0.6, -0.7, 0.8]);
    let ddq = Vec7::from([1.0, -0.5, 0.7, -1.2, 2.0, -2.5, 3.0]);
    (q, dq, ddq)
}

/// The fast forward dynamics with the model's derived data and the work space kept, as one
/// call (not inlined into the benchmark loop), so that callgrind counts its instructions per
/// call (tools/bench/run.sh --callgrind).
#[inline(never)]
fn forward_dynamics_kept(
    arm: &Derived,
    ws: &mut aba::Articulated,
    q: &Vec7,
    dq: &Vec7,
    tau: &Vec7,
) -> Result<Vec7, hydroarm_model::ModelError> {
    ws.compute(arm, q)?;
    Ok(ws.acceleration(arm, dq, tau))
}

fn dynamics_benches(c: &mut Criterion) {
    let m = Model::paper();
    let (q, dq, ddq) = state();
    let tau = dynamics::inverse_dynamics(&m, &q, &dq, &ddq);
    // What follows from the model is built once (the plant keeps it; Pinocchio's Model holds
    // its inertias the same way): the row compared with Pinocchio's ABA.
    let arm = Derived::new(&m);
    let mut ws = aba::Articulated::default();
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| forward_dynamics_kept(black_box(&arm), &mut ws, black_box(&q), black_box(&dq), black_box(&tau)))
    });
    c.bench_function("forward_dynamics (Derived built per call)", |b| {
        b.iter(|| dynamics::forward_dynamics(black_box(&m), black_box(&q), black_box(&dq), black_box(&tau)))
    });
    c.bench_function("forward_dynamics_reference_aba (reference)", |b| {
        b.iter(|| reference::aba::forward_dynamics(black_box(&m), black_box(&q), black_box(&dq), black_box(&tau)))
    });
    c.bench_function("forward_dynamics_crba_cholesky (reference)", |b| {
        b.iter(|| {
            let p = dynamics::placement::Placements::new(black_box(&m), black_box(&q));
            dynamics::forward::forward_dynamics(black_box(&m), &p, black_box(&dq), black_box(&tau))
        })
    });
    c.bench_function("inverse_dynamics", |b| {
        b.iter(|| dynamics::inverse_dynamics(black_box(&m), black_box(&q), black_box(&dq), black_box(&ddq)))
    });
    c.bench_function("mass_matrix", |b| b.iter(|| dynamics::mass_matrix(black_box(&m), black_box(&q))));
    c.bench_function("coriolis_matrix", |b| {
        b.iter(|| dynamics::coriolis_matrix(black_box(&m), black_box(&q), black_box(&dq)))
    });
    c.bench_function("gravity", |b| b.iter(|| dynamics::gravity(black_box(&m), black_box(&q))));
    c.bench_function("lagrange_mass_matrix (reference)", |b| {
        b.iter(|| lagrange::mass_matrix(black_box(&m), black_box(&q)))
    });
}

fn plant_benches(c: &mut Criterion) {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let (q, dq, _) = state();
    let s0 = PlantState { q, dq };
    let inputs =
        PlantInputs { tau: Vec7::repeat(100.0), cylinder_force: [1e4, 5e3, 2e3, 500.0, 100.0], tau_ext: Vec7::zeros() };
    let plant = plant::Plant::new(&m, &cfg);
    let mut ws = plant::Workspace::default();
    c.bench_function("plant_rkn4_step (h = h_max = 0.5 ms)", |b| {
        b.iter(|| {
            let mut s = s0;
            plant.advance(&mut ws, &mut s, black_box(&inputs), 5e-4, |_, _, _| {}).unwrap();
            s
        })
    });
}

criterion_group!(benches, dynamics_benches, plant_benches);

fn part_benches(c: &mut Criterion) {
    let m = Model::paper();
    let (q, dq, ddq) = state();
    let p = dynamics::placement::Placements::new(&m, &q);
    c.bench_function("part/placements", |b| {
        b.iter(|| dynamics::placement::Placements::new(black_box(&m), black_box(&q)))
    });
    c.bench_function("part/rnea_given_placements", |b| {
        b.iter(|| dynamics::rnea::rnea(black_box(&m), black_box(&p), black_box(&dq), black_box(&ddq), 1.0))
    });
    c.bench_function("part/crba_given_placements", |b| b.iter(|| dynamics::crba::crba(black_box(&m), black_box(&p))));
    let d = dynamics::crba::crba(&m, &p);
    c.bench_function("part/cholesky_solve", |b| b.iter(|| black_box(&d).cholesky().map(|c| c.solve(black_box(&dq)))));
    c.bench_function("part/trig_sin_cos_x7", |b| b.iter(|| hydroarm_model::simd::sin_cos(black_box(&q.into()))));
    c.bench_function("part/friction_torque", |b| {
        b.iter(|| hydroarm_model::friction::friction_torque(black_box(&m.friction), black_box(&dq)))
    });
    c.bench_function("part/libm_tanh_x21", |b| {
        b.iter(|| {
            let (f, dq) = (black_box(&m.friction), black_box(&dq));
            let mut s = 0.0;
            for i in 0..7 {
                for k in 0..3 {
                    s += (f.b[i][k] * dq[i]).tanh();
                }
            }
            s
        })
    });
    c.bench_function("part/sin_cos_x7", |b| {
        b.iter(|| {
            let q = black_box(&q);
            let mut s = 0.0;
            for i in 0..7 {
                let (a, b) = q[i].sin_cos();
                s += a * b;
            }
            s
        })
    });
}
criterion_group!(parts, part_benches);
criterion_main!(benches, parts);
