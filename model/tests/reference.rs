//! The fast dynamics against the readable references of `dynamics::reference` (Featherstone's
//! algorithms with 6x6 spatial matrices, generic over the scalar; the paper's Lagrange
//! formulation), to 1e-13 relative (max-norm); and the references against each other.

use hydroarm_model::dynamics::{
    self,
    reference::{aba, crba, lagrange, rnea},
};
use hydroarm_model::{Mat7, Model, Vec7, N};
use rand::{Rng, SeedableRng};

fn rel_vec(a: &Vec7, b: &Vec7) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

fn rel_mat(a: &Mat7, b: &Mat7) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

/// The paper's arm, one with payload and mass scale, one with general twists and offsets,
/// and one whose joint 1 is twisted too (gravity no longer along its axis).
fn models() -> Vec<Model> {
    let mut twisted = Model::paper().with_uncertainty(5.0, 1.1).unwrap();
    twisted.dh[2].alpha_prev = 0.4;
    twisted.dh[4].alpha_prev = -2.5;
    twisted.dh[3].d = 0.05;
    let mut base_twisted = twisted.clone();
    base_twisted.dh[0].alpha_prev = 0.3;
    base_twisted.gravity = 9.0;
    vec![Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap(), twisted, base_twisted]
}

/// Random states: q over the joint ranges (and beyond, half of them), dq up to 3x the rate
/// limits, ddq up to 5 rad/s^2, tau up to the torque limits.
fn states(model: &Model, n: usize, seed: u64) -> Vec<(Vec7, Vec7, Vec7, Vec7)> {
    let mut r = rand::rngs::SmallRng::seed_from_u64(seed);
    let lim = model.limits;
    (0..n)
        .map(|k| {
            let pi = core::f64::consts::PI;
            let q = if k % 2 == 0 {
                Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i]..lim.q_max[i]))
            } else {
                Vec7::from_fn(|_, _| r.gen_range(-pi..pi))
            };
            let dq = Vec7::from_fn(|i, _| 3.0 * r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
            let ddq = Vec7::from_fn(|_, _| r.gen_range(-5.0..5.0));
            let tau = Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i]));
            (q, dq, ddq, tau)
        })
        .collect()
}

/// Featherstone's three algorithms agree with each other and with the paper's Lagrange
/// formulation (an independent derivation): the references are right.
#[test]
fn references_agree() {
    let (mut w_d, mut w_id, mut w_fd, mut w_aba) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for model in models() {
        for (q, dq, ddq, _) in states(&model, 200, 0x4ef) {
            let d = crba::mass_matrix(&model, &q);
            w_d = w_d.max(rel_mat(&d, &lagrange::mass_matrix(&model, &q)));
            let tau = rnea::inverse_dynamics(&model, &q, &dq, &ddq);
            w_id = w_id.max(rel_vec(&tau, &lagrange::inverse_dynamics(&model, &q, &dq, &ddq)));
            // RNEA = D ddq + (H dq + G).
            let bias = rnea::inverse_dynamics(&model, &q, &dq, &Vec7::zeros());
            w_fd = w_fd.max(rel_vec(&tau, &(d * ddq + bias)));
            // ABA inverts RNEA.
            let a = aba::forward_dynamics(&model, &q, &dq, &tau).unwrap();
            w_aba = w_aba.max(rel_vec(&a, &ddq));
        }
    }
    eprintln!("CRBA vs Lagrange {w_d:e}, RNEA vs Lagrange {w_id:e}, RNEA vs D ddq + bias {w_fd:e}, ABA(RNEA) vs ddq {w_aba:e}");
    assert!(w_d < 1e-12 && w_id < 1e-12 && w_fd < 1e-12 && w_aba < 1e-11);
}

/// Worst relative difference of `fast` against `reference` over the states of every model.
fn worst(n: usize, mut f: impl FnMut(&Model, &(Vec7, Vec7, Vec7, Vec7)) -> f64) -> f64 {
    let mut w = 0.0f64;
    for model in models() {
        for s in states(&model, n, 0xfa57) {
            w = w.max(f(&model, &s));
        }
    }
    w
}

const TOL: f64 = 1e-13;

#[test]
fn forward_dynamics_equals_the_reference_aba() {
    let aba_fast = worst(500, |m, (q, dq, _, tau)| {
        let want = aba::forward_dynamics(m, q, dq, tau).unwrap();
        rel_vec(&dynamics::forward_dynamics(m, q, dq, tau).unwrap(), &want)
    });
    let crba_cholesky = worst(500, |m, (q, dq, _, tau)| {
        let want = aba::forward_dynamics(m, q, dq, tau).unwrap();
        let p = dynamics::placement::Placements::new(m, q);
        rel_vec(&dynamics::forward::forward_dynamics(m, &p, dq, tau).unwrap(), &want)
    });
    eprintln!("forward dynamics against the reference ABA: ABA {aba_fast:e}, CRBA + Cholesky {crba_cholesky:e}");
    assert!(aba_fast < TOL && crba_cholesky < TOL, "{aba_fast:e} {crba_cholesky:e}");
}

#[test]
fn inverse_dynamics_and_mass_matrix_equal_the_references() {
    let z = Vec7::zeros();
    let id = worst(300, |m, (q, dq, ddq, _)| {
        rel_vec(&dynamics::inverse_dynamics(m, q, dq, ddq), &rnea::inverse_dynamics(m, q, dq, ddq))
    });
    let g = worst(300, |m, (q, ..)| rel_vec(&dynamics::gravity(m, q), &rnea::inverse_dynamics(m, q, &z, &z)));
    let d = worst(300, |m, (q, ..)| rel_mat(&dynamics::mass_matrix(m, q), &crba::mass_matrix(m, q)));
    eprintln!("against the references: RNEA {id:e}, G {g:e}, CRBA {d:e}");
    assert!(id < TOL && g < TOL && d < TOL, "{id:e} {g:e} {d:e}");
}

/// The Coriolis matrix and its products with a second vector against the Christoffel matrix
/// of the Lagrange reference (with D and G of Featherstone's references).
#[test]
fn coriolis_products_equal_the_references() {
    use dynamics::{coriolis_product, placement::Placements};
    let mut r = rand::rngs::SmallRng::seed_from_u64(0xc0);
    let h = worst(100, |m, (q, dq, ..)| {
        rel_mat(&dynamics::coriolis_matrix(m, q, dq), &lagrange::coriolis_matrix(m, q, dq))
    });
    let (mut law, mut bias) = (0.0f64, 0.0f64);
    for model in models() {
        for (q, dq, a, _) in states(&model, 100, 0xb1a5) {
            let x = Vec7::from_fn(|_, _| r.gen_range(-3.0..3.0));
            let p = Placements::new(&model, &q);
            let (got, got_bias) = coriolis_product::with_bias(&model, &p, &dq, &x, &a);
            let z = Vec7::zeros();
            let g = rnea::inverse_dynamics(&model, &q, &z, &z);
            let want = crba::mass_matrix(&model, &q) * a + lagrange::coriolis_matrix(&model, &q, &dq) * x + g;
            law = law.max(rel_vec(&got, &want));
            bias = bias.max(rel_vec(&got_bias, &rnea::inverse_dynamics(&model, &q, &dq, &z)));
        }
    }
    eprintln!("against the references: H {h:e}, D a + H x + G {law:e}, H dq + G {bias:e}");
    assert!(h < TOL && law < TOL && bias < TOL, "{h:e} {law:e} {bias:e}");
}

#[test]
fn energies_equal_the_references() {
    let ke = worst(300, |m, (q, dq, ..)| {
        let want = 0.5 * dq.dot(&(crba::mass_matrix(m, q) * dq));
        (dynamics::kinetic_energy(m, q, dq) - want).abs() / want
    });
    // Relative to the sum of the terms' magnitudes |m_i g z_ci| (the sum cancels).
    let pe = worst(300, |m, (q, ..)| {
        let frames = hydroarm_model::kinematics::frames(m, q);
        let scale: f64 = (0..N)
            .map(|i| (m.links[i].mass * m.gravity * (frames[i] * nalgebra::Point3::from(m.links[i].com)).z).abs())
            .sum();
        (dynamics::potential_energy(m, q) - lagrange::potential_energy(m, q)).abs() / scale
    });
    eprintln!("against the references: kinetic {ke:e}, potential {pe:e}");
    assert!(ke < TOL && pe < TOL, "{ke:e} {pe:e}");
}

/// The references are generic over the scalar: in f32 they give the f64 results to f32
/// precision.
#[test]
fn references_are_generic_over_the_scalar() {
    let model = Model::paper();
    for (q, dq, ddq, tau) in states(&model, 50, 0xf32) {
        let f = |v: &Vec7| v.map(|x| x as f32);
        let back = |v: nalgebra::SVector<f32, N>| v.map(f64::from);
        let tau32 = back(rnea::inverse_dynamics(&model, &f(&q), &f(&dq), &f(&ddq)));
        assert!(rel_vec(&tau32, &rnea::inverse_dynamics(&model, &q, &dq, &ddq)) < 1e-5);
        let a32 = back(aba::forward_dynamics(&model, &f(&q), &f(&dq), &f(&tau)).unwrap());
        assert!(rel_vec(&a32, &aba::forward_dynamics(&model, &q, &dq, &tau).unwrap()) < 1e-3);
        let d32 = crba::mass_matrix(&model, &f(&q)).map(f64::from);
        assert!(rel_mat(&d32, &crba::mass_matrix(&model, &q)) < 1e-5);
    }
}
