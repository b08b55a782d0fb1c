//! PNG figures of `hydroarm demo`, in the spirit of the paper's Figs. 9, 11, 12 and 13, plus
//! the observer check and a method comparison. Drawn with plotters (bitmap backend); text with
//! the DejaVu Sans Mono bundled in planning/assets (ab_glyph, no system font library).

use crate::cosim::RunResult;
use crate::series::{Group, Series};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Vec7, N};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../planning/assets/DejaVuSansMono.ttf");
static REGISTER: Once = Once::new();

/// One line of a panel: label, colour index, points (t, y).
pub struct Line {
    pub label: String,
    pub color: RGBColor,
    pub dashed: bool,
    pub points: Vec<(f64, f64)>,
}

/// One sub-plot.
pub struct Panel {
    pub title: String,
    pub y_desc: String,
    pub lines: Vec<Line>,
}

fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

/// Draw `panels` on a `rows x cols` grid into `path` (PNG).
pub fn grid(path: &Path, title: &str, rows: usize, cols: usize, panels: &[Panel]) -> anyhow::Result<()> {
    REGISTER.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let (w, h) = (720 * cols as u32, 60 + 250 * rows as u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(err)?;
    let areas = root.split_evenly((rows, cols));
    for (p, area) in panels.iter().zip(areas.iter()) {
        let xs = p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.0));
        let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let ys = p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.1)).filter(|y| y.is_finite());
        let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        if !(x0.is_finite() && x1 > x0 && y0.is_finite()) {
            continue;
        }
        let span = (y1 - y0).max(1e-12 * y0.abs().max(1e-9));
        y0 -= 0.05 * span;
        y1 += 0.05 * span;
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(p.y_desc.as_str())
            .y_label_formatter(&|y| tick(*y, span))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        for l in &p.lines {
            let style = ShapeStyle::from(&l.color).stroke_width(if l.dashed { 1 } else { 2 });
            let c = l.color;
            let anno = if l.dashed {
                chart.draw_series(DashedLineSeries::new(l.points.iter().copied(), 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(l.points.iter().copied(), style))
            }
            .map_err(err)?;
            if !l.label.is_empty() {
                anno.label(l.label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
            }
        }
        if p.lines.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Axis tick text: 0 below 1e-9 of the axis span, plain decimals in [1e-2, 1e4), else scientific.
fn tick(y: f64, span: f64) -> String {
    let a = y.abs();
    if a < 1e-9 * span {
        "0".into()
    } else if (1e-2..1e4).contains(&a) {
        let s = format!("{y:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{y:.2e}")
    }
}

fn line(label: &str, c: RGBColor, dashed: bool, points: Vec<(f64, f64)>) -> Line {
    Line { label: label.into(), color: c, dashed, points }
}

/// Points (t, f(sample)[i]) of a series, thinned to at most ~4000 points.
fn pts(s: &Series, g: Group, i: usize, scale: f64) -> Vec<(f64, f64)> {
    let every = (s.len() / 4000).max(1);
    (0..s.len()).step_by(every).map(|k| (s.t(k), scale * s.at(k, g)[i])).collect()
}

/// Fig. 9: planned position, velocity, acceleration and jerk of every joint.
pub fn trajectory(traj: &Trajectory, path: &Path) -> anyhow::Result<()> {
    let n = 2000;
    let t_end = traj.duration();
    let samples: Vec<(f64, hydroarm_model::trajectory::Sample)> = (0..=n)
        .map(|k| {
            let t = t_end * k as f64 / n as f64;
            (t, traj.sample(t))
        })
        .collect();
    type Pick = fn(&hydroarm_model::trajectory::Sample) -> &Vec7;
    let quantities: [(&str, &str, Pick); 4] = [
        ("position", "q (rad)", |s| &s.q),
        ("velocity", "dq (rad/s)", |s| &s.dq),
        ("acceleration", "ddq (rad/s^2)", |s| &s.ddq),
        ("jerk", "dddq (rad/s^3)", |s| &s.dddq),
    ];
    let panels: Vec<Panel> = quantities
        .iter()
        .map(|(name, y, f)| Panel {
            title: format!("planned joint {name}"),
            y_desc: y.to_string(),
            lines: (0..N)
                .map(|i| {
                    line(
                        &format!("joint {}", i + 1),
                        color(i),
                        false,
                        samples.iter().map(|(t, s)| (*t, f(s)[i])).collect(),
                    )
                })
                .collect(),
        })
        .collect();
    grid(path, &format!("Fig. 9: planned trajectory (7th-order segments, {t_end:.2} s)"), 2, 2, &panels)
}

/// Fig. 11: q vs q_d (left) and e = q - q_d (right, mrad) for every joint.
pub fn tracking(r: &RunResult, path: &Path) -> anyhow::Result<()> {
    let s = &r.series;
    let mut panels = Vec::new();
    for i in 0..N {
        panels.push(Panel {
            title: format!("joint {}: q and q_d", i + 1),
            y_desc: "rad".into(),
            lines: vec![
                line("q (plant)", color(0), false, pts(s, Group::Q, i, 1.0)),
                line("q_d (reference)", color(3), true, pts(s, Group::QD, i, 1.0)),
            ],
        });
        panels.push(Panel {
            title: format!("joint {}: tracking error e", i + 1),
            y_desc: "e (mrad)".into(),
            lines: vec![line("e", color(0), false, pts(s, Group::E, i, 1e3))],
        });
    }
    grid(path, &format!("Fig. 11: tracking, {} / {}", r.method.name(), r.scenario.name()), N, 2, &panels)
}

/// Fig. 12: joint torque of every joint with its limit.
pub fn torque(r: &RunResult, tau_max: &Vec7, path: &Path) -> anyhow::Result<()> {
    let s = &r.series;
    let (t0, t1) = (s.t(0), s.t(s.len().saturating_sub(1)));
    let panels: Vec<Panel> = (0..N)
        .map(|i| Panel {
            title: format!("joint {}: torque (limit {} N m)", i + 1, tau_max[i]),
            y_desc: "tau (N m)".into(),
            lines: vec![
                line("tau", color(0), false, pts(s, Group::Tau, i, 1.0)),
                line("+-tau_max", color(3), true, vec![(t0, tau_max[i]), (t1, tau_max[i])]),
                line("", color(3), true, vec![(t0, -tau_max[i]), (t1, -tau_max[i])]),
            ]
            .into_iter()
            .filter(|l| !l.dashed || r.metrics.peak_tau[i] > 0.5 * tau_max[i])
            .collect(),
        })
        .collect();
    grid(path, &format!("Fig. 12: joint torques, {} / {}", r.method.name(), r.scenario.name()), 4, 2, &panels)
}

/// Fig. 13: tracking error with and without the fuzzy estimator.
pub fn fuzzy(with: &RunResult, without: &RunResult, path: &Path) -> anyhow::Result<()> {
    let panels: Vec<Panel> = (0..N)
        .map(|i| Panel {
            title: format!("joint {}: e with / without fuzzy", i + 1),
            y_desc: "e (mrad)".into(),
            lines: vec![
                line(
                    &format!("{} (CE {:.4})", with.method.name(), with.metrics.paper.ce),
                    color(0),
                    false,
                    pts(&with.series, Group::E, i, 1e3),
                ),
                line(
                    &format!("{} (CE {:.4})", without.method.name(), without.metrics.paper.ce),
                    color(1),
                    true,
                    pts(&without.series, Group::E, i, 1e3),
                ),
            ],
        })
        .collect();
    grid(path, &format!("Fig. 13: with vs without fuzzy compensation, {}", with.scenario.name()), 4, 2, &panels)
}

/// Observer check: F_obs against the true lumped disturbance Ff(dq) - tau_ext.
pub fn observer(r: &RunResult, path: &Path) -> anyhow::Result<()> {
    let s = &r.series;
    // The true lumped disturbance Ff(dq) - tau_ext of joint i, thinned as pts does.
    let truth = |i: usize| -> Vec<(f64, f64)> {
        let every = (s.len() / 4000).max(1);
        (0..s.len()).step_by(every).map(|k| (s.t(k), s.at(k, Group::TauF)[i] - s.at(k, Group::TauExt)[i])).collect()
    };
    let panels: Vec<Panel> = (0..N)
        .map(|i| Panel {
            title: format!(
                "joint {}: observer (RMS error after 1 s {:.3} N m)",
                i + 1,
                r.metrics.observer_rms_error[i]
            ),
            y_desc: "N m".into(),
            lines: vec![
                line("F_obs", color(0), false, pts(s, Group::FObs, i, 1.0)),
                line("Ff(dq) - tau_ext", color(3), true, truth(i)),
            ],
        })
        .collect();
    grid(path, &format!("Observer check: {} / {}", r.method.name(), r.scenario.name()), 4, 2, &panels)
}

/// All methods of one scenario: the CE integrand (1/7) sum_i |e_i| and |e_6| over time.
pub fn methods(results: &[&RunResult], path: &Path) -> anyhow::Result<()> {
    let mk = |f: &dyn Fn(&[f64; N]) -> f64| -> Vec<Line> {
        results
            .iter()
            .enumerate()
            .map(|(j, r)| {
                let s = &r.series;
                let every = (s.len() / 4000).max(1);
                line(
                    &format!("{} (CE {:.4})", r.method.name(), r.metrics.paper.ce),
                    color(j),
                    false,
                    (0..s.len()).step_by(every).map(|k| (s.t(k), 1e3 * f(s.at(k, Group::E)))).collect(),
                )
            })
            .collect()
    };
    let panels = vec![
        Panel {
            title: "mean |e| over the joints (CE integrand)".into(),
            y_desc: "mrad".into(),
            lines: mk(&|e| e.iter().map(|x| x.abs()).sum::<f64>() / N as f64),
        },
        Panel { title: "|e| of joint 6 (torque-limited)".into(), y_desc: "mrad".into(), lines: mk(&|e| e[5].abs()) },
    ];
    let scen = results.first().map(|r| r.scenario.name()).unwrap_or("");
    grid(path, &format!("Methods compared, {scen}"), 2, 1, &panels)
}

/// Columns of the hydraulic run's CSV (written by `tests/python/hydraulic_study.py`): name ->
/// values, `t` (s) and per cylinder `cylN.pA`, `cylN.pB` (MPa), `cylN.x_spool` (mm), `cylN.F`,
/// `cylN.F_demand` (kN); `#` lines are comments.
fn read_columns(csv_path: &Path) -> anyhow::Result<Vec<(String, Vec<f64>)>> {
    let mut r = csv::ReaderBuilder::new().comment(Some(b'#')).from_path(csv_path)?;
    let mut cols: Vec<(String, Vec<f64>)> = r.headers()?.iter().map(|h| (h.to_string(), Vec::new())).collect();
    for rec in r.records() {
        let rec = rec?;
        for ((_, v), x) in cols.iter_mut().zip(rec.iter()) {
            v.push(x.trim().parse()?);
        }
    }
    Ok(cols)
}

/// The hydraulic page: per cylinder of joints 2..6, the chamber pressures, the spool position and
/// the rod force against the controller's demand, from the CSV of the three-FMU run (plant,
/// controller, pythonfmu circuit).
pub fn hydraulic(csv_path: &Path, path: &Path) -> anyhow::Result<()> {
    let cols = read_columns(csv_path)?;
    let col = |name: &str| -> anyhow::Result<&Vec<f64>> {
        cols.iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
            .ok_or_else(|| anyhow::anyhow!("{}: no column {name}", csv_path.display()))
    };
    let t = col("t")?;
    let series = |name: &str| -> anyhow::Result<Vec<(f64, f64)>> {
        Ok(t.iter().copied().zip(col(name)?.iter().copied()).collect())
    };
    let mut panels = Vec::new();
    for j in 2..=6 {
        let c = |x: &str| format!("cyl{j}.{x}");
        panels.push(Panel {
            title: format!("cylinder {j}: chamber pressures"),
            y_desc: "MPa".into(),
            lines: vec![
                line("p_A (piston side)", color(0), false, series(&c("pA"))?),
                line("p_B (rod side)", color(1), false, series(&c("pB"))?),
            ],
        });
        panels.push(Panel {
            title: format!("cylinder {j}: spool position"),
            y_desc: "mm".into(),
            lines: vec![line("x_spool", color(2), false, series(&c("x_spool"))?)],
        });
        panels.push(Panel {
            title: format!("cylinder {j}: rod force"),
            y_desc: "kN".into(),
            lines: vec![
                line("F (circuit)", color(0), false, series(&c("F"))?),
                line("F demand (controller)", color(3), true, series(&c("F_demand"))?),
            ],
        });
    }
    grid(path, "Hydraulics: joints 2..6 on valve-controlled cylinders (afsmc / nominal)", 5, 3, &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hydraulic_page_reads_the_study_csv_and_names_a_missing_column() {
        let dir = std::env::temp_dir().join(format!("hydroarm_plots_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut text = String::from("t");
        for j in 2..=6 {
            for x in ["pA", "pB", "x_spool", "F", "F_demand"] {
                text.push_str(&format!(",cyl{j}.{x}"));
            }
        }
        text.push_str("\n# units: s, MPa, MPa, mm, kN, kN per cylinder\n");
        for k in 0..3 {
            text.push_str(&format!("{}", 0.01 * k as f64));
            for c in 0..25 {
                text.push_str(&format!(",{}", c as f64 + 0.5 * k as f64));
            }
            text.push('\n');
        }
        let csv = dir.join("h.csv");
        std::fs::write(&csv, &text).unwrap();
        let cols = read_columns(&csv).unwrap();
        assert_eq!(cols.len(), 26);
        assert_eq!(cols[0].1, vec![0.0, 0.01, 0.02]);
        assert_eq!(cols[25], ("cyl6.F_demand".to_string(), vec![24.0, 24.5, 25.0]));
        let png = dir.join("h.png");
        hydraulic(&csv, &png).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        std::fs::write(&csv, text.replace("cyl4.x_spool", "cyl4.x")).unwrap();
        let e = hydraulic(&csv, &png).unwrap_err().to_string();
        assert!(e.contains("no column cyl4.x_spool"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
