//! The results table of `hydroarm simulate` / `hydroarm demo` (Markdown, so it can be pasted
//! into the README): CE and EC beside the paper's figures, error statistics, wall time.

use crate::cosim::RunResult;
use hydroarm_control::closed_loop::Scenario;
use hydroarm_control::Method;
use hydroarm_model::N;
use std::fmt::Write as _;

/// The paper's CE (rad) and EC (N m) of each method (Sec. 6; SPEC.md), where it gives them.
pub fn paper_figures(m: Method) -> (Option<f64>, Option<f64>) {
    match m {
        Method::Afsmc => (Some(5.3573), Some(2.2522e6)),
        Method::SmcExp => (Some(6.2037), Some(2.2497e6)),
        Method::TsmcLeso => (Some(5.6341), Some(2.2342e6)),
        Method::AfsmcNoFuzzy => (Some(6.0872), None),
    }
}

fn opt(x: Option<f64>, f: impl Fn(f64) -> String) -> String {
    x.map(f).unwrap_or_else(|| "-".into())
}

/// One row per run: CE, EC, paper's CE/EC, worst joint's RMS and max |e| after 0.2 s, wall time
/// and real-time factor.
pub fn results_table(results: &[RunResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| scenario | method | CE (rad) | paper CE | EC (N m) | paper EC | max_i RMS e_i (rad) | max_i max e_i (rad) | h (ms) | wall (s) | real-time factor |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in results {
        // The paper's figures belong to its (nominal) scenario only.
        let (pce, pec) = if r.scenario == Scenario::Nominal { paper_figures(r.method) } else { (None, None) };
        let m = &r.metrics;
        let rms = m.error.rms();
        let (jr, jm) = (rms.imax(), m.error.max_abs.imax());
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {} | {:.4e} | {} | {:.2e} (j{}) | {:.2e} (j{}) | {} | {:.3} | {:.0}x |",
            r.scenario.name(),
            r.method.name(),
            m.paper.ce,
            opt(pce, |x| format!("{x:.4}")),
            m.paper.ec,
            opt(pec, |x| format!("{x:.4e}")),
            rms[jr],
            jr + 1,
            m.error.max_abs[jm],
            jm + 1,
            r.h * 1e3,
            r.loop_wall.as_secs_f64(),
            r.real_time_factor()
        );
    }
    s
}

/// Per run and joint: RMS and max |e| after 0.2 s (rad), peak |tau| (N m).
pub fn joint_table(results: &[RunResult]) -> String {
    let mut s = String::new();
    let _ = write!(s, "\n| run | quantity |");
    for i in 1..=N {
        let _ = write!(s, " j{i} |");
    }
    let _ = write!(s, "\n|---|---|");
    for _ in 0..N {
        let _ = write!(s, "---|");
    }
    s.push('\n');
    for r in results {
        let m = &r.metrics;
        let rows = [
            ("RMS e (rad)", m.error.rms(), true),
            ("max e (rad)", m.error.max_abs, true),
            ("peak tau (N m)", m.peak_tau, false),
        ];
        for (name, v, is_err) in rows {
            let _ = write!(s, "| {} | {name} |", r.tag());
            for x in v.iter() {
                if is_err {
                    let _ = write!(s, " {x:.2e} |");
                } else {
                    let _ = write!(s, " {x:.1} |");
                }
            }
            s.push('\n');
        }
    }
    s
}

/// CE against the communication step (the runs of one method and scenario, any order).
pub fn step_table(results: &[RunResult]) -> String {
    let ce_1ms = results.iter().find(|r| (r.h - 1e-3).abs() < 1e-15).map(|r| r.metrics.paper.ce);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| h (ms) | CE (rad) | CE / CE(1 ms) | EC (N m) | max_i RMS e_i (rad) | max_i max e_i (rad) | wall (s) | real-time factor |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in results {
        let m = &r.metrics;
        let _ = writeln!(
            s,
            "| {} | {:.4} | {} | {:.4e} | {:.2e} | {:.2e} | {:.3} | {:.0}x |",
            r.h * 1e3,
            m.paper.ce,
            opt(ce_1ms, |c| format!("{:.3}", m.paper.ce / c)),
            m.paper.ec,
            m.error.rms().max(),
            m.error.max_abs.max(),
            r.loop_wall.as_secs_f64(),
            r.real_time_factor()
        );
    }
    s
}

/// Where the loop's wall time goes: plant calls, controller calls (both sampled on every
/// `cosim::SPLIT_EVERY`-th step and scaled), the master itself (the rest, >= 0).
pub fn timing_table(results: &[RunResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| run | steps | loop wall (s) | plant FMI calls (s) | controller FMI calls (s) | master (s) | us per step | real-time factor |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in results {
        let (l, p, c) = (r.loop_wall.as_secs_f64(), r.plant_wall.as_secs_f64(), r.controller_wall.as_secs_f64());
        let steps = r.series.len().saturating_sub(1).max(1);
        let _ = writeln!(
            s,
            "| {} | {steps} | {l:.3} | {p:.3} | {c:.3} | {:.3} | {:.1} | {:.0}x |",
            r.tag(),
            (l - p - c).max(0.0),
            1e6 * l / steps as f64,
            r.real_time_factor()
        );
    }
    s
}
