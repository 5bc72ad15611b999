//! Figures reproducing the paper's Figs. 11–14 (mutual position errors in the task frame, peg
//! height, contact forces in the task frame, actuator efforts), as PNG and SVG.

use crate::outputs::OutputError;
use crate::recorder::TickRecord;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One curve.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// One chart panel.
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
];

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        x = (0.0, 1.0);
        y = (0.0, 1.0);
    }
    if x.1 - x.0 < 1e-9 {
        x.1 = x.0 + 1e-3;
    }
    let pad = ((y.1 - y.0) * 0.08).max(1e-9);
    ((x.0, x.1), (y.0 - pad, y.1 + pad))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(panel.y_label.as_str())
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in panel.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                s.points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite()),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<base>.png` and `<base>.svg`; an error names the file.
pub fn figure(base: &Path, panels: &[Panel]) -> Result<(), OutputError> {
    crate::outputs::fonts::register();
    let h = 420 * panels.len().max(1) as u32;
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    let failed = |path: &Path| {
        let path = path.to_owned();
        move |message| OutputError::Draw { path, message }
    };
    draw_all(
        BitMapBackend::new(&png, (1000, h)).into_drawing_area(),
        panels,
    )
    .map_err(failed(&png))?;
    draw_all(SVGBackend::new(&svg, (1000, h)).into_drawing_area(), panels).map_err(failed(&svg))?;
    Ok(())
}

fn time_s(t: &TickRecord, period_us: u32) -> f64 {
    f64::from(t.tick + 1) * f64::from(period_us) * 1e-6
}

fn series(
    ticks: &[TickRecord],
    period_us: u32,
    label: &str,
    f: impl Fn(&TickRecord) -> f64,
) -> Series {
    // At most ~4000 points per curve (small SVGs), decimated by min/max per chunk so that
    // short spikes (impacts) stay visible.
    let stride = (ticks.len() / 2000).max(1);
    let mut points = Vec::with_capacity(2 * ticks.len() / stride + 2);
    for chunk in ticks.chunks(stride) {
        let vals: Vec<(f64, f64)> = chunk.iter().map(|t| (time_s(t, period_us), f(t))).collect();
        if stride == 1 {
            points.extend(vals);
            continue;
        }
        let lo = vals.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1));
        let hi = vals.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some(lo), Some(hi)) = (lo, hi) {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            points.push(a);
            points.push(b);
        }
    }
    Series {
        label: label.to_owned(),
        points,
    }
}

/// Writes fig11..fig14 into `dir`; `window` selects the ticks (e.g. from the switch on).
pub fn paper_figures(
    dir: &Path,
    ticks: &[TickRecord],
    period_us: u32,
) -> Result<Vec<String>, OutputError> {
    let mm = 1e3;
    let s = |label: &str, f: &dyn Fn(&TickRecord) -> f64| series(ticks, period_us, label, f);
    let figs = [
        (
            "fig11_mutual_position_errors",
            // Lateral errors are µm while z spans 50 mm: one panel each, or x and y vanish.
            vec![
                Panel {
                    title: "Fig. 11a — lateral mutual errors in the task frame".into(),
                    y_label: "error [µm]".into(),
                    series: vec![
                        s("x", &|t| t.plant.tip_task[0] * 1e6),
                        s("y", &|t| t.plant.tip_task[1] * 1e6),
                    ],
                },
                Panel {
                    title: "Fig. 11b — mutual distance along the hole axis".into(),
                    y_label: "z [mm]".into(),
                    series: vec![s("z (mutual distance)", &|t| t.plant.tip_task[2] * mm)],
                },
            ],
        ),
        (
            "fig12_peg_height",
            vec![Panel {
                title: "Fig. 12 — peg height during mating (tip above the hole mouth)".into(),
                y_label: "height [mm]".into(),
                series: vec![s("peg tip height", &|t| t.plant.peg_height_m * mm)],
            }],
        ),
        (
            "fig13_contact_forces",
            vec![Panel {
                title: "Fig. 13 — contact forces in the task frame".into(),
                y_label: "force [N]".into(),
                series: vec![
                    s("Fx", &|t| t.plant.wrench_task[0]),
                    s("Fy", &|t| t.plant.wrench_task[1]),
                    s("Fz", &|t| t.plant.wrench_task[2]),
                ],
            }],
        ),
        (
            "fig14_actuator_efforts",
            vec![
                Panel {
                    title: "Fig. 14 — actuator efforts, 3-RCC (peg)".into(),
                    y_label: "thrust [N]".into(),
                    series: vec![
                        s("leg 1", &|t| t.plant.rcc_forces[0]),
                        s("leg 2", &|t| t.plant.rcc_forces[1]),
                        s("leg 3", &|t| t.plant.rcc_forces[2]),
                    ],
                },
                Panel {
                    title: "Fig. 14 — actuator efforts, 3-CPU (hole)".into(),
                    y_label: "thrust [N]".into(),
                    series: vec![
                        s("leg 1", &|t| t.plant.cpu_forces[0]),
                        s("leg 2", &|t| t.plant.cpu_forces[1]),
                        s("leg 3", &|t| t.plant.cpu_forces[2]),
                    ],
                },
            ],
        ),
    ];
    let mut written = Vec::new();
    for (name, panels) in figs {
        figure(&dir.join(name), &panels)?;
        written.push(format!("{name}.png"));
        written.push(format!("{name}.svg"));
    }
    Ok(written)
}
