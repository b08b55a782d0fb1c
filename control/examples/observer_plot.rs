//! Observer check plot: F_obs against the true lumped disturbance Ff - tau_ext per joint
//! (afsmc, constant +-10 % tau_max external torque), PNG:
//! `cargo run --release -p hydroarm-control --example observer_plot [out.png]`
//! (default control/observer_check.png).

use hydroarm_control::closed_loop::{run_paper, Scenario};
use hydroarm_control::Method;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

static FONT: &[u8] = include_bytes!("../../planning/assets/DejaVuSansMono.ttf");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out =
        std::env::args().nth(1).unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/observer_check.png").into());
    let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    let r = run_paper(Method::Afsmc, Scenario::ObserverCheck)?;
    let root = BitMapBackend::new(&out, (1400, 1600)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "observer check (afsmc): F_obs (red) vs Ff - tau_ext (black), tau_ext = +-10% tau_max",
        ("sans-serif", 24),
    )?;
    let areas = root.split_evenly((4, 2));
    let t_end = *r.t.last().unwrap_or(&1.0);
    for j in 0..7 {
        let obs: Vec<(f64, f64)> = r.t.iter().zip(&r.f_obs).map(|(t, f)| (*t, f[j])).collect();
        let tru: Vec<(f64, f64)> = r.t.iter().zip(&r.f_true).map(|(t, f)| (*t, f[j])).collect();
        let (lo, hi) = obs
            .iter()
            .chain(tru.iter())
            .filter(|p| p.0 >= 0.2)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let pad = 0.1 * (hi - lo).max(1e-6);
        let rms = r.metrics.observer_rms_error[j];
        let mut chart = ChartBuilder::on(&areas[j])
            .caption(format!("joint {}: rms error after 1 s {:.3} N m", j + 1, rms), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
        chart.configure_mesh().x_desc("t (s)").y_desc("N m").draw()?;
        chart.draw_series(LineSeries::new(tru, &BLACK))?;
        chart.draw_series(LineSeries::new(obs, &RED.mix(0.7)))?;
    }
    root.present()?;
    println!("wrote {out}");
    Ok(())
}
