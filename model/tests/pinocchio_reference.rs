//! Independent cross-check of our dynamics against Pinocchio 4.
//!
//! `tools/bench/pinocchio_reference.json` is written by `tools/bench/pinocchio_bench --reference`
//! (build it with `tools/bench/run.sh --reference`), which builds the arm in Pinocchio from the
//! same D-H and inertia tables. Here we check that
//! 1. the tables embedded in the JSON are still `Model::paper()`'s (else regenerate the JSON);
//! 2. D(q), inverse dynamics, G(q), the Coriolis matrix (Pinocchio's is Christoffel-consistent,
//!    like ours) and forward dynamics of both our formulations (recursive fast path and the
//!    Lagrange reference) agree with Pinocchio to 1e-9, relative to the largest entry of each
//!    quantity (at least 1 in its SI unit), at every state of the file.

// `!(err <= tol)` makes a NaN a mismatch; the loops index two tables at once.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use hydroarm_model::dynamics::{
    self,
    reference::{aba, crba, lagrange, rnea},
};
use hydroarm_model::{Mat7, Model, Vec7, N};
use serde_json::Value;

const REL_TOL: f64 = 1e-9;

fn reference() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tools/bench/pinocchio_reference.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path} is not JSON: {e}"))
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("expected a number, got {v}"))
}

fn vec7(v: &Value) -> Vec7 {
    let a = v.as_array().expect("expected an array of 7 numbers");
    assert_eq!(a.len(), N);
    Vec7::from_fn(|i, _| num(&a[i]))
}

fn mat7(v: &Value) -> Mat7 {
    let rows = v.as_array().expect("expected 7 rows");
    assert_eq!(rows.len(), N);
    let rows: Vec<Vec7> = rows.iter().map(vec7).collect();
    Mat7::from_fn(|r, c| rows[r][c])
}

/// Entries where `ours` and `theirs` differ by more than REL_TOL * max(max|theirs|, 1), as text
/// (the floor of 1 in the quantity's SI unit only matters for the all-zero vectors of a state at rest).
fn mismatches<const R: usize, const C: usize>(
    ours: &nalgebra::SMatrix<f64, R, C>,
    theirs: &nalgebra::SMatrix<f64, R, C>,
) -> Vec<String> {
    let scale = theirs.amax().max(1.0);
    let mut out = Vec::new();
    for r in 0..R {
        for c in 0..C {
            let (a, b) = (ours[(r, c)], theirs[(r, c)]);
            let err = (a - b).abs();
            if !(err <= REL_TOL * scale) {
                out.push(format!(
                    "[{}{}] ours {a:.12e} pinocchio {b:.12e} (|diff|/max|ref| = {:.2e})",
                    r + 1,
                    if C > 1 { format!(",{}", c + 1) } else { String::new() },
                    err / scale
                ));
            }
        }
    }
    out
}

/// Records the mismatching entries of one quantity in `failures` and prints its worst
/// `|diff| / max(max|ref|, 1)` (visible with `--nocapture`).
fn check<const R: usize, const C: usize>(
    failures: &mut Vec<String>,
    what: &str,
    ours: &nalgebra::SMatrix<f64, R, C>,
    theirs: &nalgebra::SMatrix<f64, R, C>,
) {
    let worst = (ours - theirs).amax() / theirs.amax().max(1.0);
    eprintln!("{what}: worst relative difference {worst:.2e}");
    for m in mismatches(ours, theirs) {
        failures.push(format!("{what} {m}"));
    }
}

#[test]
fn reference_file_uses_the_paper_tables() {
    let r = reference();
    let model = Model::paper();
    assert_eq!(num(&r["gravity"]), model.gravity, "gravity");
    let dh = r["dh"].as_array().expect("dh");
    let links = r["links"].as_array().expect("links");
    assert_eq!((dh.len(), links.len()), (N, N));
    for i in 0..N {
        let (ours, theirs) = (&model.dh[i], &dh[i]);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15;
        assert!(close(ours.alpha_prev, num(&theirs["alpha_prev"])), "alpha_{} differs", i);
        assert!(close(ours.a_prev, num(&theirs["a_prev"])), "a_{} differs", i);
        assert!(close(ours.d, num(&theirs["d"])), "d_{} differs", i + 1);
        let (l, t) = (&model.links[i], &links[i]);
        assert_eq!(l.mass, num(&t["mass"]), "mass of link {}", i + 1);
        let com = t["com"].as_array().expect("com");
        for k in 0..3 {
            assert_eq!(l.com[k], num(&com[k]), "com[{k}] of link {}", i + 1);
        }
        let inertia = t["inertia_com"].as_array().expect("inertia_com");
        for a in 0..3 {
            for b in 0..3 {
                assert_eq!(l.inertia_com[(a, b)], num(&inertia[a][b]), "I[{a},{b}] of link {}", i + 1);
            }
        }
    }
}

#[test]
fn waypoint1_inertia_diagonal_is_the_spec_figure() {
    // SPEC.md: D_ii at waypoint 1 is about (1816, 1639, 1181, 209, 42.8, 26.1, 0.78) kg m^2.
    let r = reference();
    let case = r["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .find(|c| c["name"] == "waypoint1_rest")
        .expect("case waypoint1_rest");
    let d = mat7(&case["mass_matrix"]);
    let spec = [1816.0, 1639.0, 1181.0, 209.0, 42.8, 26.1, 0.78];
    for i in 0..N {
        let rel = (d[(i, i)] - spec[i]).abs() / spec[i];
        assert!(rel < 5e-3, "Pinocchio D_{0}{0} = {1} against SPEC {2}", i + 1, d[(i, i)], spec[i]);
    }
}

#[test]
fn dynamics_match_pinocchio() {
    let r = reference();
    let model = Model::paper();
    let cases = r["cases"].as_array().expect("cases");
    assert!(cases.len() >= 3, "expected several reference states");
    let mut failures = Vec::new();
    for case in cases {
        let name = case["name"].as_str().expect("name");
        let (q, dq, ddq) = (vec7(&case["q"]), vec7(&case["dq"]), vec7(&case["ddq"]));
        let d_ref = mat7(&case["mass_matrix"]);
        let tau_ref = vec7(&case["inverse_dynamics"]);
        let g_ref = vec7(&case["gravity"]);
        let h_ref = mat7(&case["coriolis_matrix"]);
        let f = |what: &str| format!("{name}: {what}");

        // Recursive fast path (the public API).
        check(&mut failures, &f("mass_matrix"), &dynamics::mass_matrix(&model, &q), &d_ref);
        check(&mut failures, &f("inverse_dynamics"), &dynamics::inverse_dynamics(&model, &q, &dq, &ddq), &tau_ref);
        check(&mut failures, &f("gravity"), &dynamics::gravity(&model, &q), &g_ref);
        check(&mut failures, &f("coriolis_matrix"), &dynamics::coriolis_matrix(&model, &q, &dq), &h_ref);
        match dynamics::forward_dynamics(&model, &q, &dq, &tau_ref) {
            Ok(ddq_ours) => check(&mut failures, &f("forward_dynamics(tau_ref) vs ddq"), &ddq_ours, &ddq),
            Err(e) => failures.push(f(&format!("forward_dynamics failed: {e}"))),
        }

        // Featherstone's algorithms with 6x6 spatial matrices (the references of the fast path).
        check(&mut failures, &f("reference crba"), &crba::mass_matrix(&model, &q), &d_ref);
        check(&mut failures, &f("reference rnea"), &rnea::inverse_dynamics(&model, &q, &dq, &ddq), &tau_ref);
        match aba::forward_dynamics(&model, &q, &dq, &tau_ref) {
            Ok(a) => check(&mut failures, &f("reference aba(tau_ref) vs ddq"), &a, &ddq),
            Err(e) => failures.push(f(&format!("reference aba failed: {e}"))),
        }

        // Lagrange reference (Eqs. 9-15).
        check(&mut failures, &f("lagrange::mass_matrix"), &lagrange::mass_matrix(&model, &q), &d_ref);
        check(
            &mut failures,
            &f("lagrange::inverse_dynamics"),
            &lagrange::inverse_dynamics(&model, &q, &dq, &ddq),
            &tau_ref,
        );
        check(&mut failures, &f("lagrange::gravity"), &lagrange::gravity(&model, &q), &g_ref);
        check(&mut failures, &f("lagrange::coriolis_matrix"), &lagrange::coriolis_matrix(&model, &q, &dq), &h_ref);
    }
    assert!(failures.is_empty(), "{} entries differ from Pinocchio:\n{}", failures.len(), failures.join("\n"));
}
