//! Recursive fast path against the Lagrange reference (Eqs. 9-15), skew-symmetry of
//! dD/dt - 2H, energies, the paper's D_ii and EC cross-checks.

use hydroarm_model::dynamics::{self, reference::lagrange};
use hydroarm_model::metrics::{is_sample_instant, PaperMetrics};
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{friction, Mat7, Model, Vec7, N};
use rand::{Rng, SeedableRng};

fn rng() -> rand::rngs::SmallRng {
    rand::rngs::SmallRng::seed_from_u64(0x5eed_d1a6)
}

/// Random state: q anywhere in [-pi, pi], dq and ddq up to 3 rad/s (rad/s^2).
fn random_state(r: &mut impl Rng) -> (Vec7, Vec7, Vec7) {
    let pi = std::f64::consts::PI;
    (
        Vec7::from_fn(|_, _| r.gen_range(-pi..pi)),
        Vec7::from_fn(|_, _| r.gen_range(-3.0..3.0)),
        Vec7::from_fn(|_, _| r.gen_range(-3.0..3.0)),
    )
}

fn rel_mat(a: &Mat7, b: &Mat7) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

fn rel_vec(a: &Vec7, b: &Vec7) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

/// Models to test: the paper's arm and one with payload and mass scale.
fn models() -> Vec<Model> {
    vec![Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()]
}

#[test]
fn recursive_matches_lagrange_on_random_states() {
    let mut r = rng();
    for model in models() {
        for _ in 0..100 {
            let (q, dq, ddq) = random_state(&mut r);
            let d_ref = lagrange::mass_matrix(&model, &q);
            let d = dynamics::mass_matrix(&model, &q);
            assert!(rel_mat(&d, &d_ref) < 1e-9, "D: {:e}", rel_mat(&d, &d_ref));
            let h_ref = lagrange::coriolis_matrix(&model, &q, &dq);
            let h = dynamics::coriolis_matrix(&model, &q, &dq);
            // The fast H is the Christoffel matrix itself, not only the same product H dq.
            assert!(rel_mat(&h, &h_ref) < 1e-9, "H: {:e}", rel_mat(&h, &h_ref));
            let hdq_ref = h_ref * dq;
            let hdq = dynamics::inverse_dynamics(&model, &q, &dq, &Vec7::zeros()) - dynamics::gravity(&model, &q);
            assert!(rel_vec(&hdq, &hdq_ref) < 1e-9, "H dq (RNEA): {:e}", rel_vec(&hdq, &hdq_ref));
            assert!(rel_vec(&(h * dq), &hdq_ref) < 1e-9, "H dq (matrix): {:e}", rel_vec(&(h * dq), &hdq_ref));
            let g_ref = lagrange::gravity(&model, &q);
            let g = dynamics::gravity(&model, &q);
            assert!(rel_vec(&g, &g_ref) < 1e-9, "G: {:e}", rel_vec(&g, &g_ref));
            let tau_ref = lagrange::inverse_dynamics(&model, &q, &dq, &ddq);
            let tau = dynamics::inverse_dynamics(&model, &q, &dq, &ddq);
            assert!(rel_vec(&tau, &tau_ref) < 1e-9, "ID: {:e}", rel_vec(&tau, &tau_ref));
            let a_ref = lagrange::forward_dynamics(&model, &q, &dq, &tau_ref).unwrap();
            let a = dynamics::forward_dynamics(&model, &q, &dq, &tau_ref).unwrap();
            assert!(rel_vec(&a, &a_ref) < 1e-9, "FD: {:e}", rel_vec(&a, &a_ref));
            // Forward dynamics inverts inverse dynamics.
            assert!(rel_vec(&a, &ddq) < 1e-9, "FD(ID(ddq)) != ddq: {:e}", rel_vec(&a, &ddq));
            let ke_ref = lagrange::kinetic_energy(&model, &q, &dq);
            let ke = dynamics::kinetic_energy(&model, &q, &dq);
            assert!((ke - ke_ref).abs() < 1e-9 * ke_ref.abs(), "KE {ke} vs {ke_ref}");
            assert!((ke - 0.5 * dq.dot(&(d_ref * dq))).abs() < 1e-9 * ke_ref);
            let pe_ref = lagrange::potential_energy(&model, &q);
            let pe = dynamics::potential_energy(&model, &q);
            assert!((pe - pe_ref).abs() < 1e-9 * pe_ref.abs().max(1.0), "PE {pe} vs {pe_ref}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut r = rng();
    let model = Model::paper();
    for _ in 0..200 {
        let (q, _, _) = random_state(&mut r);
        let d = dynamics::mass_matrix(&model, &q);
        assert!(rel_mat(&d, &d.transpose()) < 1e-14);
        assert!(d.cholesky().is_some());
    }
}

/// dD/dt - 2H skew-symmetric, with dD/dt by a central difference along dq and analytically
/// from the Lagrange derivatives dD/dq_m.
#[test]
fn ddot_minus_2h_is_skew_symmetric() {
    let mut r = rng();
    let model = Model::paper();
    for _ in 0..50 {
        let (q, dq, _) = random_state(&mut r);
        let dd = lagrange::mass_matrix_derivatives(&model, &q);
        let mut ddot = Mat7::zeros();
        for m in 0..N {
            ddot += dd[m] * dq[m];
        }
        let eps = 1e-6;
        let ddot_fd = (dynamics::mass_matrix(&model, &(q + dq * eps)) - dynamics::mass_matrix(&model, &(q - dq * eps)))
            / (2.0 * eps);
        assert!(rel_mat(&ddot_fd, &ddot) < 1e-6, "dD/dt analytic vs finite difference: {:e}", rel_mat(&ddot_fd, &ddot));
        for h in [dynamics::coriolis_matrix(&model, &q, &dq), lagrange::coriolis_matrix(&model, &q, &dq)] {
            let n = ddot - 2.0 * h;
            let scale = ddot.abs().max() + 2.0 * h.abs().max();
            let asym = (n + n.transpose()).abs().max() / scale;
            assert!(asym < 1e-9, "dD/dt - 2H not skew: {asym:e}");
        }
        // Finite-difference D-dot too (looser: truncation error of the difference).
        let n = ddot_fd - 2.0 * dynamics::coriolis_matrix(&model, &q, &dq);
        assert!((n + n.transpose()).abs().max() / ddot.abs().max() < 1e-6);
    }
}

/// Gradient of the potential energy is G, and kinetic energy is 1/2 dq^T D dq.
#[test]
fn gravity_is_gradient_of_potential_energy() {
    let mut r = rng();
    let model = Model::paper();
    for _ in 0..20 {
        let (q, _, _) = random_state(&mut r);
        let g = dynamics::gravity(&model, &q);
        let eps = 1e-6;
        let fd = Vec7::from_fn(|j, _| {
            let mut e = Vec7::zeros();
            e[j] = eps;
            (dynamics::potential_energy(&model, &(q + e)) - dynamics::potential_energy(&model, &(q - e))) / (2.0 * eps)
        });
        assert!((fd - g).abs().max() < 1e-6 * g.abs().max(), "{fd} vs {g}");
    }
}

/// SPEC.md: D_ii at waypoint 1 is about (1816, 1639, 1181, 209, 42.8, 26.1, 0.78) kg m^2.
#[test]
fn inertia_diagonal_at_waypoint1_matches_spec() {
    let model = Model::paper();
    let q = paper_waypoints()[0];
    let d = dynamics::mass_matrix(&model, &q);
    let spec = [1816.0, 1639.0, 1181.0, 209.0, 42.8, 26.1, 0.78];
    println!("D_ii at waypoint 1: {:?}", (0..N).map(|i| d[(i, i)]).collect::<Vec<_>>());
    for i in 0..N {
        let rel = (d[(i, i)] - spec[i]).abs() / spec[i];
        assert!(rel < 0.01, "D_{i}{i} = {} vs SPEC {} ({:.2}%)", d[(i, i)], spec[i], 100.0 * rel);
    }
}

/// EC = sum_j sum_k (1/7)|tau_k(t_j)| of inverse dynamics plus friction along the paper's
/// trajectory, sampled every 10 ms: SPEC.md says about 2.31e6 N m.
#[test]
fn paper_trajectory_energy_figure() {
    let model = Model::paper();
    let traj = Trajectory::paper();
    let h = 1e-3;
    let steps = (traj.duration() / h).round() as usize;
    let mut m = PaperMetrics::default();
    let mut max_tau6: f64 = 0.0;
    for k in 0..=steps {
        if !is_sample_instant(k, h) {
            continue;
        }
        let s = traj.sample(k as f64 * h);
        let tau =
            dynamics::inverse_dynamics(&model, &s.q, &s.dq, &s.ddq) + friction::friction_torque(&model.friction, &s.dq);
        max_tau6 = max_tau6.max(tau[5].abs());
        m.add(&Vec7::zeros(), &tau);
    }
    println!("EC = {:.6e} N m over {} samples; max |tau_6| = {max_tau6:.1} N m", m.ec, m.samples);
    assert_eq!(m.samples, 1388);
    assert!(m.ec > 2.28e6 && m.ec < 2.34e6, "EC = {:e}", m.ec);
    // SPEC.md: joint 6 needs about 105 N m, above its 100 N m limit.
    assert!(max_tau6 > 100.0 && max_tau6 < 110.0, "max |tau_6| = {max_tau6}");
}
