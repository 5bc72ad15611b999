//! Figures reproducing the paper's Figs. 11–14 (mutual position errors in the task frame, peg
//! height, contact forces in the task frame, actuator efforts), as PNG and SVG, each panel shaded
//! by the cell's phases (the timeline: agents' states and the plant's contact state).

use crate::outputs::{OutputError, palette};
use crate::recorder::TickRecord;
use crate::timeline::{CellPhase, Timeline};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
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

/// A stretch of time the cell spent in one phase \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSpan {
    pub start_s: f64,
    pub end_s: f64,
    pub phase: CellPhase,
}

/// The phases as spans from each one's first entry to the next one's (the story the printed
/// timeline tells; contact states chatter tick by tick, which the force curves show), up to the
/// run's end `end_s`.
pub fn phase_spans(timeline: &Timeline, period_us: u32, end_s: f64) -> Vec<PhaseSpan> {
    let at = |tick: u32| f64::from(tick + 1) * f64::from(period_us) * 1e-6;
    let firsts = timeline.first_entries();
    firsts
        .iter()
        .enumerate()
        .map(|(i, &(tick, phase))| PhaseSpan {
            start_s: at(tick),
            end_s: firsts.get(i + 1).map_or(end_s, |n| at(n.0)),
            phase,
        })
        .filter(|s| s.end_s > s.start_s)
        .collect()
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

fn rgb(c: palette::Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Shades each phase span behind the curves; spans wide enough to read get the phase's name.
fn draw_phases<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    spans: &[PhaseSpan],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<(), String> {
    let shade = spans.iter().map(|s| {
        Rectangle::new(
            [(s.start_s.max(x0), y0), (s.end_s.min(x1), y1)],
            rgb(palette::phase(s.phase)).mix(0.12).filled(),
        )
    });
    chart.draw_series(shade).map_err(|e| e.to_string())?;
    // Names on two staggered rows, so that neighbours' names do not overlap.
    let min_width = 0.04 * (x1 - x0);
    let row = 0.06 * (y1 - y0);
    let names = spans
        .iter()
        .filter(|s| s.end_s - s.start_s >= min_width)
        .enumerate()
        .map(|(i, s)| {
            Text::new(
                s.phase.label(),
                (s.start_s.max(x0), y1 - row * (i % 2) as f64),
                ("sans-serif", 13)
                    .into_font()
                    .color(&rgb(palette::phase(s.phase))),
            )
        });
    chart.draw_series(names).map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    spans: &[PhaseSpan],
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
    draw_phases(&mut chart, spans, (x0, x1), (y0, y1))?;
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
    spans: &[PhaseSpan],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel, spans)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<base>.png` and `<base>.svg`, each panel shaded by `spans`; an error names the file.
pub fn figure(base: &Path, panels: &[Panel], spans: &[PhaseSpan]) -> Result<(), OutputError> {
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
        spans,
    )
    .map_err(failed(&png))?;
    draw_all(
        SVGBackend::new(&svg, (1000, h)).into_drawing_area(),
        panels,
        spans,
    )
    .map_err(failed(&svg))?;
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

/// Writes fig11..fig14 into `dir`, shaded by the phases of `timeline`.
pub fn paper_figures(
    dir: &Path,
    ticks: &[TickRecord],
    period_us: u32,
    timeline: &Timeline,
) -> Result<Vec<String>, OutputError> {
    let end_s = ticks.last().map_or(0.0, |t| time_s(t, period_us));
    let spans = phase_spans(timeline, period_us, end_s);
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
                // The wrist's accommodation: it turns the hole axis onto the peg's.
                Panel {
                    title: "Fig. 11c — mutual tilt (peg axis to hole axis)".into(),
                    y_label: "tilt [°]".into(),
                    series: vec![s("tilt", &|t| t.plant.tilt_rad.to_degrees())],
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
                    // What the run's peak force is taken from: the end-of-tick sample misses impacts a
                    // few sub-steps long.
                    s("|F|, peak over the tick's sub-steps", &|t| {
                        t.plant.peak_force_n.max(t.plant.contact_force_n())
                    }),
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
        figure(&dir.join(name), &panels, &spans)?;
        written.push(format!("{name}.png"));
        written.push(format!("{name}.svg"));
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::AgentView;
    use host_plant::ContactState as C;
    use protocol::AgentState as S;

    #[test]
    fn phase_spans_follow_first_entries_and_ignore_contact_chatter() {
        let mut t = Timeline::default();
        let v = |state| AgentView {
            state,
            ..AgentView::default()
        };
        let steps = [
            (S::GrossMotion, C::Free),
            (S::FineMotion, C::Free),
            (S::FineMotion, C::Free),
            (S::FineMotion, C::ChamferCrossing),
            (S::FineMotion, C::Free),
            (S::FineMotion, C::ChamferCrossing),
            (S::FineMotion, C::OnePoint),
            (S::Inserted, C::Free),
        ];
        for (k, (state, contact)) in (0u32..).zip(steps) {
            t.update(k, &v(state), &v(state), contact);
        }
        let spans = phase_spans(&t, 1000, 0.010);
        let got: Vec<(f64, f64, CellPhase)> = spans
            .iter()
            .map(|s| ((s.start_s * 1e3).round(), (s.end_s * 1e3).round(), s.phase))
            .collect();
        use CellPhase as P;
        assert_eq!(
            got,
            vec![
                (1.0, 2.0, P::GrossMotion),
                (2.0, 3.0, P::Switch),
                (3.0, 4.0, P::Approach),
                (4.0, 7.0, P::ChamferCrossing),
                (7.0, 8.0, P::OnePoint),
                (8.0, 10.0, P::Inserted),
            ]
        );
    }
}
