//! `cell map rcc|cpu --out DIR`: workspace/singularity maps of both machines as PNG and SVG,
//! computed with the firmware's kinematics (what the controllers will actually do).
//!
//! - 3-RCC: 1/cond(J_t) over an x-y slice of the base frame at height p_z, with the safe set's
//!   boundary (ρ < e, stroke, joint limits), the circle ρ = e and the singular cylinder ρ = 2e.
//! - 3-CPU: det J_s / d³ over an α-β slice of the Euler angles at fixed γ, with the safe set's
//!   boundary (the 30° ball) and the singular set det = 0.
//!
//! Prints one JSON object: the files and the slice's statistics, or an error (a geometry that is
//! no machine, a file that cannot be written) with exit 1.
use clap::{Args, Subcommand};
use firmware_cpu::kinematics::{self as cpu};
use firmware_rcc::kinematics::{self as rcc};
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::json;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::args;
use crate::error::CliError;
use crate::kin::{CpuGeo, GeometryError, RccGeo};
use crate::stdio;
use firmware_rcc::kinematics::RccGeometry;
use pkm_cell::outputs::{self, OutputError};

#[derive(Subcommand)]
pub enum MapCmd {
    /// 3-RCC: 1/cond(J_t) over an x-y slice at height --pz (writes rcc_map.png/.svg).
    Rcc {
        #[command(flatten)]
        common: Common,
        /// Height of the slice, p_z (m, base frame), in (0, 2].
        #[arg(long, default_value_t = 0.30, allow_hyphen_values = true,
              value_parser = args::open_closed_f32(0.0, 2.0))]
        pz: f32,
        #[command(flatten)]
        geo: RccGeo,
    },
    /// 3-CPU: det J_s/d³ over an α-β slice at --gamma (writes cpu_map.png/.svg).
    Cpu {
        #[command(flatten)]
        common: Common,
        /// γ of the slice (degrees), in [−180, 180].
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true,
              value_parser = args::closed_f32(-180.0, 180.0))]
        gamma: f32,
        #[command(flatten)]
        geo: CpuGeo,
    },
}

#[derive(Args)]
pub struct Common {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Grid cells per axis, 10 to 1000.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(10..=1000))]
    res: u32,
}

/// A labelled polyline drawn over the map: (legend label, colour, points).
type Curve = (String, RGBColor, Vec<(f64, f64)>);

/// A scalar field on a square grid, with the safe-set mask and curves to overlay.
struct Field {
    title: String,
    x_label: String,
    y_label: String,
    value_label: String,
    /// Axis range (same for x and y).
    range: (f64, f64),
    res: usize,
    /// Row-major, y outer; `None` where the model is undefined (outside the working mode).
    value: Vec<Option<f64>>,
    safe: Vec<bool>,
    /// Colour scale limits of `value`.
    scale: (f64, f64),
    curves: Vec<Curve>,
    /// Text annotations at plot coordinates.
    notes: Vec<(String, (f64, f64))>,
}

impl Field {
    fn cell(&self, ix: usize, iy: usize) -> (f64, f64) {
        let (lo, hi) = self.range;
        let h = (hi - lo) / self.res as f64;
        (lo + (ix as f64 + 0.5) * h, lo + (iy as f64 + 0.5) * h)
    }
}

/// matplotlib's viridis, 8 anchors, linear in between.
fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 8] = [
        (68.0, 1.0, 84.0),
        (70.0, 50.0, 127.0),
        (54.0, 92.0, 141.0),
        (39.0, 127.0, 143.0),
        (31.0, 162.0, 136.0),
        (74.0, 194.0, 110.0),
        (160.0, 219.0, 57.0),
        (254.0, 232.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * 7.0;
    let i = (x.floor() as usize).min(6);
    let f = x - i as f64;
    let (a, b) = (A[i], A[i + 1]);
    let m = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// Colour of a cell: viridis inside the safe set, washed out outside it, grey where undefined.
fn shade(f: &Field, v: Option<f64>, safe: bool) -> RGBColor {
    match v {
        None => RGBColor(215, 215, 215),
        Some(v) => {
            let c = viridis((v - f.scale.0) / (f.scale.1 - f.scale.0));
            if safe {
                c
            } else {
                let w = |x: u8| ((x as f64) * 0.35 + 255.0 * 0.65).round() as u8;
                RGBColor(w(c.0), w(c.1), w(c.2))
            }
        }
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Field) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (plot, bar) = root.split_horizontally(w.saturating_sub(130));
    let (lo, hi) = f.range;
    let mut chart = ChartBuilder::on(&plot)
        .caption(&f.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(f.x_label.as_str())
        .y_desc(f.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()?;
    // Cells, merged into runs of equal colour along x (keeps the SVG small).
    let h = (hi - lo) / f.res as f64;
    let mut rects = Vec::new();
    for iy in 0..f.res {
        let mut ix = 0;
        while ix < f.res {
            let k = iy * f.res + ix;
            let c = shade(f, f.value[k], f.safe[k]);
            let start = ix;
            while ix < f.res && shade(f, f.value[iy * f.res + ix], f.safe[iy * f.res + ix]) == c {
                ix += 1;
            }
            let (x0, y0) = (lo + start as f64 * h, lo + iy as f64 * h);
            rects.push(Rectangle::new(
                [(x0, y0), (lo + ix as f64 * h, y0 + h)],
                c.filled(),
            ));
        }
    }
    chart.draw_series(rects)?;
    // Safe-set boundary: cell edges between safe and unsafe cells.
    let mut edges = Vec::new();
    for iy in 0..f.res {
        for ix in 0..f.res {
            let s = f.safe[iy * f.res + ix];
            let (x0, y0) = (lo + ix as f64 * h, lo + iy as f64 * h);
            if ix + 1 < f.res && f.safe[iy * f.res + ix + 1] != s {
                edges.push(vec![(x0 + h, y0), (x0 + h, y0 + h)]);
            }
            if iy + 1 < f.res && f.safe[(iy + 1) * f.res + ix] != s {
                edges.push(vec![(x0, y0 + h), (x0 + h, y0 + h)]);
            }
        }
    }
    let black = BLACK.stroke_width(2);
    let mut first = true;
    for e in edges {
        let s = chart.draw_series(std::iter::once(PathElement::new(e, black)))?;
        if first {
            s.label("safe-set boundary").legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
            });
            first = false;
        }
    }
    for (label, colour, pts) in &f.curves {
        let c = *colour;
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart.draw_series(
        f.notes
            .iter()
            .map(|(t, p)| Text::new(t.clone(), *p, ("sans-serif", 13).into_font().color(&BLACK))),
    )?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    // Colour bar.
    let (s0, s1) = f.scale;
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(45)
        .margin_bottom(57)
        .margin_right(10)
        .y_label_area_size(45)
        .caption(&f.value_label, ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, s0..s1)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 12))
        .draw()?;
    let n = 100;
    cb.draw_series((0..n).map(|i| {
        let v0 = s0 + (s1 - s0) * i as f64 / n as f64;
        let v1 = s0 + (s1 - s0) * (i + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            viridis(i as f64 / (n - 1) as f64).filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}

fn write(dir: &Path, stem: &str, f: &Field) -> Result<Vec<PathBuf>, OutputError> {
    let dir = outputs::prepare_dir(dir)?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let failed = |path: &Path| {
        let path = path.to_owned();
        move |e: Box<dyn Error>| OutputError::Draw {
            path,
            message: e.to_string(),
        }
    };
    draw(BitMapBackend::new(&png, (900, 760)).into_drawing_area(), f).map_err(failed(&png))?;
    draw(SVGBackend::new(&svg, (900, 760)).into_drawing_area(), f).map_err(failed(&svg))?;
    Ok(vec![png, svg])
}

fn circle(r: f64) -> Vec<(f64, f64)> {
    (0..=360)
        .map(|k| (k as f64).to_radians())
        .map(|t| (r * t.cos(), r * t.sin()))
        .collect()
}

fn rcc_field(g: RccGeometry, pz: f32, res: usize) -> (Field, serde_json::Value) {
    let e = g.e() as f64;
    let half = 2.2 * e;
    let mut f = Field {
        title: format!(
            "3-RCC: 1/cond(J_t) at p_z = {pz:.3} m (a = {}, b = {} m)",
            g.a, g.b
        ),
        x_label: "p_x (m, base frame)".into(),
        y_label: "p_y (m)".into(),
        value_label: "1/cond(J_t)".into(),
        range: (-half, half),
        res,
        value: Vec::with_capacity(res * res),
        safe: Vec::with_capacity(res * res),
        scale: (0.0, 1.0),
        curves: vec![
            (
                "rho = e (workspace limit)".into(),
                RGBColor(255, 255, 255),
                circle(e),
            ),
            ("rho = 2e (singular cylinder)".into(), RED, circle(2.0 * e)),
        ],
        // Leg i's side of the working-mode triangle (p·r_i = e) faces its base joint.
        notes: g
            .legs()
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let (x, y) = (l.r.x as f64 * e * 1.12, l.r.y as f64 * e * 1.12);
                (format!("leg {}", i + 1), (x - 0.025, y + 0.01))
            })
            .collect(),
    };
    let (mut min_safe, mut n_safe) = (f64::INFINITY, 0usize);
    for iy in 0..res {
        for ix in 0..res {
            let (x, y) = f.cell(ix, iy);
            let p = Vector3::new(x as f32, y as f32, pz);
            let v = rcc::jacobian(&g, &p)
                .ok()
                .map(|j| rcc::inverse_condition(&j) as f64);
            let safe = rcc::check_workspace(&g, &p).is_ok();
            if let (true, Some(v)) = (safe, v) {
                min_safe = min_safe.min(v);
                n_safe += 1;
            }
            f.value.push(v);
            f.safe.push(safe);
        }
    }
    // Colour scale up to the slice's best conditioning, rounded up to 0.1.
    let vmax = f.value.iter().flatten().fold(0.0f64, |m, v| m.max(*v));
    f.scale = (0.0, ((vmax * 10.0).ceil() / 10.0).clamp(0.1, 1.0));
    let stats = json!({ "slice_pz_m": pz, "safe_cells": n_safe, "min_inv_cond_in_safe_set": finite(min_safe) });
    (f, stats)
}

fn cpu_field(geo: CpuGeo, gamma_deg: f32, res: usize) -> (Field, serde_json::Value) {
    let g = geo.geometry();
    let mut f = Field {
        title: format!(
            "3-CPU: det J_s / d^3 at gamma = {gamma_deg:.1} deg (c = {}, d = {} m)",
            g.c, g.d
        ),
        x_label: "alpha (deg)".into(),
        y_label: "beta (deg)".into(),
        value_label: "det J_s / d^3".into(),
        range: (-90.0, 90.0),
        res,
        value: Vec::with_capacity(res * res),
        safe: Vec::with_capacity(res * res),
        scale: (0.0, 1.0),
        curves: Vec::new(),
        notes: Vec::new(),
    };
    let (mut min_safe, mut n_safe) = (f64::INFINITY, 0usize);
    for iy in 0..res {
        for ix in 0..res {
            let (al, be) = f.cell(ix, iy);
            let e = Vector3::new(al as f32, be as f32, gamma_deg).map(f32::to_radians);
            let r = cpu::rotation_from_euler(&e);
            let v = cpu::jacobian_det_ratio(&r) as f64;
            let safe = cpu::check_workspace(&g, &r).is_ok();
            if safe {
                min_safe = min_safe.min(v);
                n_safe += 1;
            }
            // Negative det (the other assembly modes) shown as undefined.
            f.value.push((v >= 0.0).then_some(v));
            f.safe.push(safe);
        }
    }
    // det = 0 on this slice at γ = 0 is |α ± β| = 90°: the edge of the grey region.
    f.curves.push((
        format!(
            "+-{:.0} deg Euler box (for comparison)",
            g.ball_max.to_degrees()
        ),
        RGBColor(255, 255, 255),
        {
            let b = g.ball_max.to_degrees() as f64;
            vec![(-b, -b), (b, -b), (b, b), (-b, b), (-b, -b)]
        },
    ));
    let stats = json!({ "slice_gamma_deg": gamma_deg, "safe_cells": n_safe, "min_det_over_d3_in_safe_set": finite(min_safe) });
    (f, stats)
}

fn finite(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// Why a map was not drawn (printed as the JSON error).
#[derive(Debug, thiserror::Error)]
enum MapError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

pub fn run(cmd: MapCmd) -> Result<ExitCode, CliError> {
    let stem = match cmd {
        MapCmd::Rcc { .. } => "rcc_map",
        MapCmd::Cpu { .. } => "cpu_map",
    };
    let (report, code) = match map(cmd, stem) {
        Ok((files, stats)) => {
            let files: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
            let v = json!({ "map": stem, "files": files, "stats": stats });
            (v, ExitCode::SUCCESS)
        }
        Err(e) => {
            let v = json!({ "map": stem, "error": { "message": e.to_string() } });
            (v, ExitCode::FAILURE)
        }
    };
    stdio::print(&format!("{report}\n"))?;
    Ok(code)
}

/// Computes the map of `cmd` and writes it as `stem`.png/.svg: the files and the slice's
/// statistics.
fn map(cmd: MapCmd, stem: &str) -> Result<(Vec<PathBuf>, serde_json::Value), MapError> {
    pkm_cell::outputs::fonts::register();
    let (dir, (field, stats)) = match cmd {
        MapCmd::Rcc { common, pz, geo } => {
            let g = geo.geometry()?;
            (common.out, rcc_field(g, pz, common.res as usize))
        }
        MapCmd::Cpu { common, gamma, geo } => {
            (common.out, cpu_field(geo, gamma, common.res as usize))
        }
    };
    Ok((write(&dir, stem, &field)?, stats))
}
