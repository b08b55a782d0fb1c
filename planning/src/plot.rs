//! Convergence curve as a PNG (feature `plot`): best f and mean feasible f per generation.
//! Text is drawn with the bundled DejaVu Sans Mono (assets/, Bitstream Vera licence) through
//! plotters' `ab_glyph` backend, so no system font library (fontconfig/freetype) is needed.

use crate::ga::GenerationStats;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
static REGISTER: Once = Once::new();

/// Writes `path` (PNG, 900 x 560 px). Errors are returned as text (I/O or drawing).
pub fn convergence_png(history: &[GenerationStats], title: &str, path: &Path) -> Result<(), String> {
    REGISTER.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let best: Vec<(f64, f64)> = history
        .iter()
        .filter(|s| s.best_objective.is_finite() && s.best_violation <= 0.0)
        .map(|s| (s.generation as f64, s.best_objective))
        .collect();
    let mean: Vec<(f64, f64)> = history
        .iter()
        .filter(|s| s.mean_feasible_objective.is_finite())
        .map(|s| (s.generation as f64, s.mean_feasible_objective))
        .collect();
    if best.is_empty() {
        return Err("no feasible individual in the history: nothing to plot".into());
    }
    let gmax = history.last().map(|s| s.generation).unwrap_or(1).max(1) as f64;
    let ys = best.iter().chain(mean.iter()).map(|p| p.1);
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    // Mean of early generations can be far above the best: clip the axis to 3x the final span.
    let final_best = best.last().map(|p| p.1).unwrap_or(lo);
    let hi = hi.min(final_best + 3.0 * (best[0].1 - final_best).max(1e-3));
    let pad = 0.05 * (hi - lo).max(1e-9);

    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..gmax, (lo - pad)..(hi + pad))
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("generation")
        .y_desc("f = w1 S1 + w2 S2 + w3 S3 + w4 S4")
        .draw()
        .map_err(|e| err(&e))?;
    chart
        .draw_series(LineSeries::new(mean.iter().copied().filter(|p| p.1 <= hi + pad), &BLUE.mix(0.6)))
        .map_err(|e| err(&e))?
        .label("mean of feasible individuals")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.mix(0.6)));
    chart
        .draw_series(LineSeries::new(best.iter().copied(), RED.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label("best so far")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
