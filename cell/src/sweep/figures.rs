//! The sweep's figures (PNG + SVG, plotters with the embedded font as `cell run`'s Figs. 11–14):
//!
//! - `sweep_map`: success over lateral × tilt error, one panel per hole chamfer, with
//!   Whitney's boundaries for the sweep's nominal fit — chamfer capture (lateral < chamfer
//!   width + c_R), two-point contact before the programmed depth (h₂(θ) = depth), wedging
//!   (h₂(θ) = μD, ≈ c/μ);
//! - `sweep_clearance_mu`: success rate over clearance and over μ, with Wilson 95 % intervals;
//! - `sweep_distributions`: peak contact force (inserted and not) and first contact →
//!   inserted time.
//!
//! All from the rows and the sweep's description, so a merge draws what the unsharded run
//! draws.

use super::output::SweepMeta;
use super::row::TrialRow;
use super::summary::{Z95, chamfer_widths, wilson};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const BLUE: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const RED: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const GREEN: RGBColor = RGBColor(0x2c, 0xa0, 0x2c);
const ORANGE: RGBColor = RGBColor(0xff, 0x7f, 0x0e);
const PURPLE: RGBColor = RGBColor(0x94, 0x67, 0xbd);
const GREY: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);

/// Pixels beside the map for its legend.
const LEGEND_WIDTH: u32 = 380;
/// Cells per axis of the success map.
const MAP_CELLS: usize = 10;
/// Bins of the rate-over-factor panels and the histograms.
const RATE_BINS: usize = 8;
const HIST_BINS: usize = 20;

type Res = Result<(), String>;

fn e<E: std::fmt::Display>(err: E) -> String {
    err.to_string()
}

/// A figure drawn on any backend.
trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Res;
}

/// Writes `<name>.png` and `<name>.svg` into `dir`.
fn save(dir: &Path, name: &str, fig: &impl Figure) -> Result<Vec<String>, String> {
    crate::outputs::fonts::register();
    let (png, svg) = (
        dir.join(format!("{name}.png")),
        dir.join(format!("{name}.svg")),
    );
    {
        let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        fig.draw(&root)?;
        root.present().map_err(e)?;
    }
    {
        let root = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        fig.draw(&root)?;
        root.present().map_err(e)?;
    }
    Ok(vec![format!("{name}.png"), format!("{name}.svg")])
}

/// Draws every figure into `dir`.
pub fn all(dir: &Path, meta: &SweepMeta, rows: &[TrialRow]) -> Result<Vec<String>, String> {
    let mut files = save(dir, "sweep_map", &Map { meta, rows })?;
    files.extend(save(dir, "sweep_clearance_mu", &Rates { rows })?);
    files.extend(save(dir, "sweep_distributions", &Distributions { rows })?);
    Ok(files)
}

/// Red (0) → yellow → green (1).
fn rate_colour(rate: f64) -> RGBColor {
    let r = rate.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if r < 0.5 {
        let t = r / 0.5;
        RGBColor(
            mix(215.0, 250.0, t),
            mix(48.0, 220.0, t),
            mix(39.0, 80.0, t),
        )
    } else {
        let t = (r - 0.5) / 0.5;
        RGBColor(
            mix(250.0, 40.0, t),
            mix(220.0, 160.0, t),
            mix(80.0, 60.0, t),
        )
    }
}

/// The largest finite value, or `fallback`.
fn max_of(values: impl Iterator<Item = f64>, fallback: f64) -> f64 {
    values
        .filter(|v| v.is_finite())
        .fold(f64::NAN, f64::max)
        .max(fallback)
}

struct Map<'a> {
    meta: &'a SweepMeta,
    rows: &'a [TrialRow],
}

impl Figure for Map<'_> {
    fn size(&self) -> (u32, u32) {
        let panels = chamfer_widths(self.rows).len().max(1) as u32;
        (1000 + LEGEND_WIDTH, 620 * panels)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Res {
        let widths = chamfer_widths(self.rows);
        let widths = if widths.is_empty() { vec![0.0] } else { widths };
        for (area, w) in root.split_evenly((widths.len(), 1)).iter().zip(widths) {
            let rows: Vec<&TrialRow> = self
                .rows
                .iter()
                .filter(|r| r.inputs.hole_chamfer_width_m == w)
                .collect();
            self.panel(area, w, &rows)?;
        }
        Ok(())
    }
}

impl Map<'_> {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        w: f64,
        rows: &[&TrialRow],
    ) -> Res {
        let fit = self.meta.nominal;
        let capture_mm = fit.capture_lateral_m(w) * 1e3;
        let depth = self.meta.insertion_depth_m;
        let two_point = fit.tilt_for_two_point_depth_rad(depth).map(f64::to_degrees);
        let wedging = fit.wedging_tilt_rad().map(f64::to_degrees);
        let x_max = max_of(
            rows.iter().map(|r| r.inputs.lateral_error_m * 1e3),
            capture_mm,
        ) * 1.05;
        let y_max = max_of(
            rows.iter()
                .map(|r| r.inputs.tilt_error_deg)
                .chain(two_point)
                .chain(wedging),
            0.01,
        ) * 1.05;
        let chamfer = if w > 0.0 {
            format!("hole chamfer {:.2} mm wide", w * 1e3)
        } else {
            "no hole chamfer".to_owned()
        };
        let (chart_area, legend_area) =
            area.split_horizontally(area.dim_in_pixel().0.saturating_sub(LEGEND_WIDTH));
        let legend_area = &legend_area;
        let mut chart = ChartBuilder::on(&chart_area)
            .caption(
                format!(
                    "Success over lateral × tilt error, {chamfer} ({} trials)",
                    rows.len()
                ),
                ("sans-serif", 20),
            )
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..x_max, 0.0..y_max)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("lateral error [mm]")
            .y_desc("tilt error [°]")
            .draw()
            .map_err(e)?;
        // success rate per cell
        let (dx, dy) = (x_max / MAP_CELLS as f64, y_max / MAP_CELLS as f64);
        let mut cells = vec![(0u32, 0u32); MAP_CELLS * MAP_CELLS];
        for r in rows {
            let i = ((r.inputs.lateral_error_m * 1e3 / dx) as usize).min(MAP_CELLS - 1);
            let j = ((r.inputs.tilt_error_deg / dy) as usize).min(MAP_CELLS - 1);
            let c = &mut cells[j * MAP_CELLS + i];
            c.0 += 1;
            c.1 += u32::from(r.inserted());
        }
        chart
            .draw_series(cells.iter().enumerate().map(|(k, (n, ok))| {
                let (i, j) = ((k % MAP_CELLS) as f64, (k / MAP_CELLS) as f64);
                let colour = if *n == 0 {
                    GREY
                } else {
                    rate_colour(f64::from(*ok) / f64::from(*n))
                };
                Rectangle::new(
                    [(i * dx, j * dy), ((i + 1.0) * dx, (j + 1.0) * dy)],
                    colour.mix(0.55).filled(),
                )
            }))
            .map_err(e)?;
        chart
            .draw_series(rows.iter().map(|r| {
                let p = (r.inputs.lateral_error_m * 1e3, r.inputs.tilt_error_deg);
                let style = if r.inserted() {
                    GREEN.filled()
                } else {
                    BLACK.filled()
                };
                Circle::new(p, if r.inserted() { 2 } else { 3 }, style)
            }))
            .map_err(e)?;
        let vline = |x: f64| vec![(x, 0.0), (x, y_max)];
        let hline = |y: f64| vec![(0.0, y), (x_max, y)];
        let cr_um = fit.radial_clearance_m() * 1e6;
        let mut entries = vec![
            Entry::Dot(GREEN, "trial inserted".to_owned(), String::new()),
            Entry::Dot(BLACK, "trial not inserted".to_owned(), String::new()),
            Entry::Cell(
                "cell: success rate of its trials".to_owned(),
                "red 0 → yellow ½ → green 1; grey: none".to_owned(),
            ),
            Entry::Note(format!(
                "Whitney, for the nominal fit D = {:.4} mm,",
                fit.hole_diameter_m * 1e3
            )),
            Entry::Note(format!(
                "d = {:.4} mm, μ = {}:",
                fit.peg_diameter_m * 1e3,
                fit.mu
            )),
            Entry::Line(
                BLUE,
                format!("chamfer capture: lateral < {capture_mm:.3} mm"),
                format!("(chamfer width w + c_R, c_R = {cr_um:.1} µm)"),
            ),
        ];
        let mut lines = vec![(vline(capture_mm), BLUE)];
        if let Some(t) = two_point {
            lines.push((hline(t), ORANGE));
            entries.push(Entry::Line(
                ORANGE,
                format!(
                    "two-point contact before {:.1} mm: θ > {t:.3}°",
                    depth * 1e3
                ),
                "(h₂(θ) = the programmed depth)".to_owned(),
            ));
        }
        if let Some(t) = wedging {
            lines.push((hline(t), PURPLE));
            entries.push(Entry::Line(
                PURPLE,
                format!("wedging possible: θ > {t:.3}°"),
                format!(
                    "(h₂(θ) = μD; small angle c/μ = {:.3}°)",
                    fit.wedging_tilt_small_angle_rad().to_degrees()
                ),
            ));
        }
        for (points, colour) in lines {
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(3)))
                .map_err(e)?;
        }
        legend(legend_area, &entries)
    }
}

/// One line of a hand-drawn legend (beside the chart, where it hides no data).
enum Entry {
    Dot(RGBColor, String, String),
    Cell(String, String),
    Line(RGBColor, String, String),
    Note(String),
}

fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[Entry]) -> Res {
    let font = ("sans-serif", 15).into_font();
    let small = ("sans-serif", 13).into_font();
    let mut y = 60;
    for en in entries {
        let (text, detail) = match en {
            Entry::Dot(c, t, d) => {
                area.draw(&Circle::new((14, y + 8), 4, c.filled()))
                    .map_err(e)?;
                (t, d)
            }
            Entry::Cell(t, d) => {
                for (i, r) in [0.0, 0.5, 1.0].into_iter().enumerate() {
                    let x = 4 + 8 * i as i32;
                    area.draw(&Rectangle::new(
                        [(x, y), (x + 8, y + 16)],
                        rate_colour(r).mix(0.55).filled(),
                    ))
                    .map_err(e)?;
                }
                (t, d)
            }
            Entry::Line(c, t, d) => {
                area.draw(&PathElement::new(
                    vec![(2, y + 8), (26, y + 8)],
                    c.stroke_width(3),
                ))
                .map_err(e)?;
                (t, d)
            }
            Entry::Note(t) => {
                area.draw(&Text::new(t.clone(), (4, y), font.clone()))
                    .map_err(e)?;
                y += 22;
                continue;
            }
        };
        area.draw(&Text::new(text.clone(), (34, y), font.clone()))
            .map_err(e)?;
        y += 20;
        if !detail.is_empty() {
            area.draw(&Text::new(detail.clone(), (34, y), small.clone()))
                .map_err(e)?;
            y += 20;
        }
        y += 8;
    }
    Ok(())
}

struct Rates<'a> {
    rows: &'a [TrialRow],
}

impl Figure for Rates<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 840)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Res {
        let areas = root.split_evenly((2, 1));
        rate_panel(&areas[0], self.rows, "clearance D − d [µm]", &|r| {
            r.inputs.clearance_m * 1e6
        })?;
        rate_panel(&areas[1], self.rows, "friction coefficient μ", &|r| {
            r.inputs.mu
        })
    }
}

/// Success rate over `RATE_BINS` equal bins of `x` across its range, Wilson 95 % bars.
fn rate_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[TrialRow],
    x_desc: &str,
    x: &dyn Fn(&TrialRow) -> f64,
) -> Res {
    let xs: Vec<f64> = rows.iter().map(x).filter(|v| v.is_finite()).collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let span = if hi > lo {
        hi - lo
    } else {
        lo.abs().max(1.0) * 0.1
    };
    let bins = if hi > lo { RATE_BINS } else { 1 };
    let width = span / bins as f64;
    let start = if hi > lo { lo } else { lo - 0.5 * span };
    let mut counts = vec![(0u64, 0u64); bins];
    for r in rows {
        let v = x(r);
        if v.is_finite() {
            let b = (((v - start) / width) as usize).min(bins - 1);
            counts[b].0 += 1;
            counts[b].1 += u64::from(r.inserted());
        }
    }
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("Success rate over {x_desc} (bars: Wilson 95 % intervals)"),
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(start..start + span, 0.0..1.12)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("inserted (fraction)")
        .draw()
        .map_err(e)?;
    let points: Vec<(f64, f64, (f64, f64), u64)> = counts
        .iter()
        .enumerate()
        .filter_map(|(b, (n, k))| {
            let iv = wilson(*k, *n, Z95)?;
            Some((
                start + (b as f64 + 0.5) * width,
                *k as f64 / *n as f64,
                iv,
                *n,
            ))
        })
        .collect();
    chart
        .draw_series(points.iter().map(|(c, _, (l, h), _)| {
            PathElement::new(vec![(*c, *l), (*c, *h)], BLUE.stroke_width(2))
        }))
        .map_err(e)?;
    chart
        .draw_series(
            points
                .iter()
                .map(|(c, p, _, _)| Circle::new((*c, *p), 5, BLUE.filled())),
        )
        .map_err(e)?;
    chart
        .draw_series(
            points
                .iter()
                .map(|(c, _, _, n)| Text::new(format!("n = {n}"), (*c, 1.09), ("sans-serif", 13))),
        )
        .map_err(e)?;
    Ok(())
}

struct Distributions<'a> {
    rows: &'a [TrialRow],
}

impl Figure for Distributions<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 840)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Res {
        let areas = root.split_evenly((2, 1));
        let force = |ok: bool| -> Vec<f64> {
            self.rows
                .iter()
                .filter(|r| r.inserted() == ok)
                .map(|r| r.peak_force_n)
                .collect()
        };
        histogram(
            &areas[0],
            "Peak contact force (stacked)",
            "peak force [N]",
            &[
                ("inserted", GREEN, force(true)),
                ("not inserted", RED, force(false)),
            ],
        )?;
        let times: Vec<f64> = self
            .rows
            .iter()
            .filter(|r| r.inserted())
            .filter_map(|r| r.contact_to_inserted_s)
            .collect();
        histogram(
            &areas[1],
            "First contact → inserted (plant depth reached), inserted trials",
            "time [s]",
            &[("inserted", GREEN, times)],
        )
    }
}

/// Stacked histograms over `HIST_BINS` bins from 0 (or the smallest value, if negative) to
/// the largest value.
fn histogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    series: &[(&str, RGBColor, Vec<f64>)],
) -> Res {
    let all = || {
        series
            .iter()
            .flat_map(|s| s.2.iter().copied())
            .filter(|v| v.is_finite())
    };
    let lo = all().fold(0.0, f64::min);
    let hi = max_of(all(), lo + 1e-9);
    let width = (hi - lo) / HIST_BINS as f64;
    let count = |v: &[f64]| {
        let mut c = vec![0u32; HIST_BINS];
        for x in v.iter().filter(|x| x.is_finite()) {
            c[(((x - lo) / width) as usize).min(HIST_BINS - 1)] += 1;
        }
        c
    };
    let counts: Vec<Vec<u32>> = series.iter().map(|s| count(&s.2)).collect();
    let top = (0..HIST_BINS)
        .map(|b| counts.iter().map(|c| c[b]).sum::<u32>())
        .max()
        .unwrap_or(0)
        .max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi.max(lo + 1e-9), 0.0..f64::from(top) * 1.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("trials")
        .draw()
        .map_err(e)?;
    let mut below = vec![0u32; HIST_BINS];
    for ((label, colour, values), c) in series.iter().zip(&counts) {
        let colour = *colour;
        let base = below.clone();
        for (b, n) in below.iter_mut().zip(c) {
            *b += n;
        }
        chart
            .draw_series(c.iter().enumerate().filter(|(_, n)| **n > 0).map(|(b, n)| {
                let x0 = lo + b as f64 * width;
                let y0 = f64::from(base[b]);
                Rectangle::new(
                    [(x0, y0), (x0 + width, y0 + f64::from(*n))],
                    colour.mix(0.6).filled(),
                )
            }))
            .map_err(e)?
            .label(format!("{label} ({})", values.len()))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], colour.mix(0.6).filled())
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)
}
