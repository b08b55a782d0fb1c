//! Closed-loop acceptance tests (in-process library plant + sampled controller,
//! 1 ms communication step, friction on). Run with
//! `cargo test --release -p hydroarm-control -- --nocapture` to see the numbers.

use hydroarm_control::closed_loop::{run_paper, Record, Scenario};
use hydroarm_control::Method;
use hydroarm_model::{Model, N};
use std::sync::OnceLock;

const PAPER_CE: f64 = 5.3573;
const PAPER_EC: f64 = 2.2522e6;

/// One run per (method, scenario), shared by the tests of this binary.
fn run(method: Method, scenario: Scenario) -> &'static Record {
    static CACHE: [[OnceLock<Record>; 3]; 4] = [const { [const { OnceLock::new() }; 3] }; 4];
    let mi = (method.code() - 1) as usize;
    let si = Scenario::ALL.iter().position(|s| *s == scenario).unwrap();
    CACHE[mi][si].get_or_init(|| run_paper(method, scenario).expect("closed loop runs"))
}

fn fmt7(v: &hydroarm_model::Vec7) -> String {
    v.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(" ")
}

#[test]
fn paper_scenario_afsmc_meets_tracking_bars() {
    let r = run(Method::Afsmc, Scenario::Nominal);
    let m = &r.metrics;
    let rms = m.error.rms();
    println!("afsmc nominal: CE {:.4} rad, EC {:.5e} N m ({} samples)", m.paper.ce, m.paper.ec, m.paper.samples);
    println!("  rms |e| after 0.2 s: {}", fmt7(&rms));
    println!("  max |e| after 0.2 s: {}", fmt7(&m.error.max_abs));
    println!("  peak |tau|:          {}", fmt7(&m.peak_tau));
    assert_eq!(m.paper.samples, 1388);
    for i in 0..N {
        assert!(rms[i] < 2e-3, "joint {}: rms {:e}", i + 1, rms[i]);
        assert!(m.error.max_abs[i] < 1e-2, "joint {}: max {:e}", i + 1, m.error.max_abs[i]);
    }
    assert!(m.paper.ce < PAPER_CE, "CE {}", m.paper.ce);
    assert!((m.paper.ec / PAPER_EC - 1.0).abs() < 0.05, "EC {:e}", m.paper.ec);
}

#[test]
fn afsmc_tracks_better_than_smc_exp() {
    let a = run(Method::Afsmc, Scenario::Nominal).metrics.paper.ce;
    let b = run(Method::SmcExp, Scenario::Nominal).metrics.paper.ce;
    println!("nominal CE: afsmc {a:.4}, smc_exp {b:.4}");
    assert!(a < b, "afsmc CE {a} not below smc_exp CE {b}");
}

#[test]
fn robustness_afsmc_keeps_error_small() {
    let r = run(Method::Afsmc, Scenario::Robustness);
    let m = &r.metrics;
    println!("afsmc robustness: CE {:.4}, EC {:.5e}", m.paper.ce, m.paper.ec);
    println!("  rms |e| after 0.2 s: {}", fmt7(&m.error.rms()));
    println!("  max |e| after 0.2 s: {}", fmt7(&m.error.max_abs));
    println!("  peak |tau|:          {}", fmt7(&m.peak_tau));
    println!("  joint 6 max |e| {:.3e} rad (torque-limited joint, reported only)", m.error.max_abs[5]);
    for i in [0, 1, 2, 3, 4, 6] {
        assert!(m.error.max_abs[i] < 5e-3, "joint {}: max {:e}", i + 1, m.error.max_abs[i]);
    }
}

#[test]
fn observer_converges_to_lumped_disturbance() {
    let r = run(Method::Afsmc, Scenario::ObserverCheck);
    let m = &r.metrics;
    let tau_max = Model::paper().limits.tau_max;
    let rel = m.observer_rms_error.component_div(&(tau_max * 0.1));
    println!("observer check (afsmc, +-10% tau_max): rms(F_obs - (Ff - tau_ext)) after 1 s");
    println!("  absolute (N m):            {}", fmt7(&m.observer_rms_error));
    println!("  relative to |tau_ext|:     {}", fmt7(&rel));
    println!("  max |e| after 0.2 s:       {}", fmt7(&m.error.max_abs));
    if let Ok(dir) = std::env::var("HYDROARM_CSV_DIR") {
        r.write_csv(&std::path::Path::new(&dir).join("observer_check.csv")).unwrap();
    }
    for i in [0, 1, 2, 3, 4, 6] {
        assert!(rel[i] < 0.2, "joint {}: rms error {:.3} of |tau_ext|", i + 1, rel[i]);
    }
}

#[test]
fn torque_saturation_is_respected() {
    let tau_max = Model::paper().limits.tau_max;
    for scenario in [Scenario::Nominal, Scenario::Robustness] {
        let r = run(Method::Afsmc, scenario);
        for tau in &r.tau {
            for i in 0..N {
                assert!(tau[i].abs() <= tau_max[i], "{scenario:?} joint {}: {}", i + 1, tau[i]);
            }
        }
    }
    // Joint 6 needs about 105 N m against gravity (SPEC.md): it must sit on its limit.
    let r = run(Method::Afsmc, Scenario::Nominal);
    assert!((r.metrics.peak_tau[5] - tau_max[5]).abs() < 1e-9, "joint 6 peak {}", r.metrics.peak_tau[5]);
}

#[test]
fn print_all_methods_nominal_and_robustness() {
    println!("method          scenario     CE (rad)   EC (N m)     max|e| after 0.2 s per joint");
    for scenario in [Scenario::Nominal, Scenario::Robustness] {
        for method in Method::ALL {
            let m = &run(method, scenario).metrics;
            println!(
                "{:<15} {:<12} {:>9.4} {:>12.5e}  {}",
                method.name(),
                scenario.name(),
                m.paper.ce,
                m.paper.ec,
                fmt7(&m.error.max_abs)
            );
            assert!(m.paper.ce.is_finite() && m.paper.ec.is_finite());
        }
    }
}

/// Fig. 13 of the paper: the fuzzy estimator lowers CE (with the exact nominal model the gain is
/// small, about 4 %; with the 1.1 mass scale and the sinusoidal disturbance about 10 %).
#[test]
fn fuzzy_term_lowers_ce() {
    for scenario in [Scenario::Nominal, Scenario::Robustness] {
        let a = run(Method::Afsmc, scenario).metrics.paper.ce;
        let b = run(Method::AfsmcNoFuzzy, scenario).metrics.paper.ce;
        println!("{}: CE afsmc {a:.4}, afsmc_nofuzzy {b:.4}", scenario.name());
        assert!(a < b, "{scenario:?}: afsmc {a} vs afsmc_nofuzzy {b}");
    }
}
