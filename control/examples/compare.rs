//! Print CE/EC and per-joint error figures of every method in every scenario:
//! `cargo run --release -p hydroarm-control --example compare [csv_dir]`.

use hydroarm_control::closed_loop::{run_paper, Scenario};
use hydroarm_control::Method;

fn main() {
    let csv_dir = std::env::args().nth(1);
    for scenario in Scenario::ALL {
        for method in Method::ALL {
            let r = match run_paper(method, scenario) {
                Ok(r) => r,
                Err(e) => {
                    println!("{:<14} {:<15} error: {e}", method.name(), scenario.name());
                    continue;
                }
            };
            let m = &r.metrics;
            // Mean |e| per joint over the 10 ms samples: each joint's share of CE is sum/7.
            let mut share = [0.0; 7];
            for (k, e) in r.e.iter().enumerate() {
                if k % 10 == 0 {
                    for i in 0..7 {
                        share[i] += e[i].abs() / 7.0;
                    }
                }
            }
            println!(
                "{:<14} {:<15} CE {:>8.4} EC {:>11.5e} | CE share {}",
                method.name(),
                scenario.name(),
                m.paper.ce,
                m.paper.ec,
                share.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(" ")
            );
            println!("    max|e| {}", m.error.max_abs.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>().join(" "));
            println!("    rms|e| {}", m.error.rms().iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>().join(" "));
            println!("    peak|tau| {}", m.peak_tau.iter().map(|x| format!("{x:.1}")).collect::<Vec<_>>().join(" "));
            if scenario == Scenario::ObserverCheck {
                println!(
                    "    obs rms err {}",
                    m.observer_rms_error.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(" ")
                );
            }
            if let Some(d) = &csv_dir {
                let p = std::path::Path::new(d).join(format!("{}_{}.csv", method.name(), scenario.name()));
                r.write_csv(&p).expect("write csv");
            }
        }
    }
}
