//! Fig. 10 of the paper — "an animation of the final phases of the assembly, clearly showing the
//! relative accommodation of the peg into the hole" — for people who will not open a viewer:
//! `fig10_assembly.gif` and stills of the key moments (`fig10_first_contact.png`,
//! `fig10_two_point.png`, `fig10_inserted.png`; a run that does not insert ends with
//! `fig10_end.png`).
//!
//! Each frame: (a) both machines through the whole run; (b) a section through the hole axis, to
//! scale, in the hole frame; (c) the same section with the lateral deviations exaggerated (the
//! clearance and the tilt inside it drawn ×X; `section.rs`); the contacts and the force on the
//! peg at each, coloured by phase; the simulated time, the phase and the mutual tilt, offset,
//! depth and contact force. The animation spends a few frames on the gross motion and most on the final
//! phases (from shortly before the first contact), holding each key moment; the stills are drawn
//! at twice the resolution.
//!
//! The section plane holds the hole axis and turns with the contacts (both parts are solids of
//! revolution, so the hole part's section is the same in every plane through its axis): it
//! passes through a two-point contact's two points, or a one-sided contact's side, or else the
//! peg's deviation; each frame notes its azimuth.

mod canvas;
mod gif_file;
mod section;
mod view;

use crate::lockstep::RunResult;
use crate::outputs::fonts;
use crate::outputs::palette::{self, Rgb};
use crate::outputs::parts;
use crate::outputs::scene3d::configuration;
use crate::timeline::CellPhase;
use canvas::{Area, Canvas, Drawn, color};
use host_plant::contact::profile::Solid;
use host_plant::{ContactState, MachineGeometry, Skeleton};
use nalgebra::Vector3;
use plotters::prelude::*;
use section::Section;
use std::path::Path;
use view::{PartSizes, View};

/// What can go wrong writing Fig. 10.
#[derive(Debug, thiserror::Error)]
pub enum Fig10Error {
    #[error("drawing: {0}")]
    Draw(String),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("gif: {0}")]
    Gif(#[from] gif::EncodingError),
}

/// The animation's file name.
pub const GIF_NAME: &str = "fig10_assembly.gif";

/// Frame size at scale 1 (the animation; the stills are at scale 2).
const WIDTH: u32 = 960;
const HEIGHT: u32 = 520;
const TITLE_H: u32 = 44;
const FOOTER_H: u32 = 30;
/// Each panel's caption above its drawing.
const CAPTION_H: u32 = 22;
/// The panels' drawings: below the title and their captions, above the footer.
const PANEL_TOP: u32 = TITLE_H + CAPTION_H;
const PANEL_H: u32 = HEIGHT - PANEL_TOP - FOOTER_H;
/// Panels: (x, width).
const GLOBAL: (u32, u32) = (0, 470);
const SCALED: (u32, u32) = (476, 240);
const EXAGGERATED: (u32, u32) = (720, 240);

/// The section window: half its width and its top (hole frame, m).
const SECTION_HALF_WIDTH: f64 = 0.016;
const SECTION_TOP: f64 = 0.018;
/// Force arrows in the sections \[m per N\], and their longest.
const ARROW_M_PER_N: f64 = 4e-4;
const ARROW_MAX_M: f64 = 0.012;
/// The drawn clearance the exaggeration aims at \[m\].
const DRAWN_CLEARANCE: f64 = 1.5e-3;

/// Frames on the gross motion, on the final phases; their delays and the holds (1/100 s).
const GROSS_FRAMES: usize = 12;
const FINAL_FRAMES: usize = 32;
const GROSS_DELAY: u16 = 6;
const FINAL_DELAY: u16 = 8;
const HOLD_DELAY: u16 = 60;
const LAST_DELAY: u16 = 120;
/// The final phases start this long before the first contact \[ticks\].
const LEAD_IN_TICKS: usize = 300;

const WHITE: Rgb = (255, 255, 255);
const INK: Rgb = (30, 30, 30);
const GREY: Rgb = (150, 150, 150);

/// A key moment: file stem, caption, index into the recorded ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Moment {
    pub stem: &'static str,
    pub caption: String,
    pub index: usize,
}

/// The key moments of a run, in time order.
pub fn moments(r: &RunResult) -> Vec<Moment> {
    let ticks = &r.recorder.ticks;
    let at_tick = |t: u32| ticks.iter().position(|rec| rec.tick >= t);
    let mut m = Vec::new();
    if let Some(i) = ticks
        .iter()
        .position(|t| t.plant.contact != ContactState::Free)
    {
        m.push(Moment {
            stem: "first_contact",
            caption: "first contact".to_owned(),
            index: i,
        });
    }
    for (phase, stem) in [
        (CellPhase::TwoPoint, "two_point"),
        (CellPhase::Inserted, "inserted"),
    ] {
        if let Some(i) = r.timeline.first_tick(phase).and_then(at_tick) {
            m.push(Moment {
                stem,
                caption: phase.label().to_owned(),
                index: i,
            });
        }
    }
    if r.timeline.first_tick(CellPhase::Inserted).is_none() && !ticks.is_empty() {
        m.push(Moment {
            stem: "end",
            caption: format!("end of the run: {}", r.verdict.label()),
            index: ticks.len() - 1,
        });
    }
    m.sort_by_key(|x| x.index);
    m
}

/// The animation's frames: (index into the recorded ticks, delay in 1/100 s).
pub fn schedule(r: &RunResult, moments: &[Moment]) -> Vec<(usize, u16)> {
    let n = r.recorder.ticks.len();
    if n == 0 {
        return Vec::new();
    }
    let first_contact = moments
        .iter()
        .find(|m| m.stem == "first_contact")
        .map(|m| m.index);
    let switch = r
        .timeline
        .first_tick(CellPhase::Switch)
        .and_then(|t| r.recorder.ticks.iter().position(|rec| rec.tick >= t));
    let start = first_contact
        .map(|i| i.saturating_sub(LEAD_IN_TICKS))
        .or(switch)
        .unwrap_or(n * 3 / 5)
        .min(n - 1);
    let mut frames: Vec<(usize, u16)> = (0..GROSS_FRAMES)
        .map(|i| (i * start / GROSS_FRAMES, GROSS_DELAY))
        .filter(|f| f.0 < start)
        .collect();
    let span = (n - 1 - start) as f64;
    frames.extend((0..FINAL_FRAMES).map(|i| {
        let at = start + (span * i as f64 / (FINAL_FRAMES - 1) as f64).round() as usize;
        (at, FINAL_DELAY)
    }));
    // every phase entered in the final part gets its frame; the key moments are held
    for (tick, _) in r.timeline.first_entries() {
        if let Some(i) = r.recorder.ticks.iter().position(|rec| rec.tick >= tick)
            && i >= start
        {
            frames.push((i, FINAL_DELAY));
        }
    }
    frames.extend(moments.iter().map(|m| (m.index, HOLD_DELAY)));
    frames.sort_by_key(|f| (f.0, std::cmp::Reverse(f.1)));
    frames.dedup_by_key(|f| f.0);
    if let Some(last) = frames.last_mut() {
        last.1 = LAST_DELAY;
    }
    frames
}

/// The parts' sizes and section outlines from the contact model's solids.
fn part_sizes(g: &MachineGeometry) -> (PartSizes, f64, f64) {
    let (peg_r, peg_l) = match g.parts.peg.solid {
        Solid::Peg { r, length, .. } => (r, length),
        _ => (0.01, 0.08),
    };
    let (hole_r, hole_w, depth) = match g.parts.hole.solid {
        Solid::Hole { r, w, depth, .. } => (r, w, depth),
        _ => (0.01, 0.0, 0.03),
    };
    let sizes = PartSizes {
        peg_radius: peg_r,
        peg_length: peg_l,
        hole_radius: hole_r,
        hole_outer: parts::hole_outer_radius(hole_r, hole_w),
        hole_height: depth + 0.4 * depth.max(0.01),
    };
    (sizes, peg_r, hole_r - peg_r)
}

/// Pixel mapping of a section panel.
#[derive(Debug, Clone, Copy)]
struct Window {
    k: f64,
}

impl Window {
    fn px(&self, p: [f64; 2]) -> (i32, i32) {
        (
            ((p[0] + SECTION_HALF_WIDTH) * self.k).round() as i32,
            ((SECTION_TOP - p[1]) * self.k).round() as i32,
        )
    }
}

/// Draws Fig. 10 for one run at one scale.
struct Renderer<'a> {
    r: &'a RunResult,
    g: &'a MachineGeometry,
    s: u32,
    view: View,
    sizes: PartSizes,
    sections: [Section; 2],
    /// The bore's depth, over which the section plane weighs the tilt.
    reach: f64,
    window: Window,
    background: Canvas,
    section_bg: [Canvas; 2],
}

fn font(size: f64, s: u32) -> TextStyle<'static> {
    ("sans-serif", size * f64::from(s))
        .into_font()
        .color(&color(INK))
}

fn draw_err<E: std::fmt::Debug>(e: E) -> Fig10Error {
    Fig10Error::Draw(format!("{e:?}"))
}

impl<'a> Renderer<'a> {
    fn new(
        r: &'a RunResult,
        g: &'a MachineGeometry,
        frames: &[usize],
        s: u32,
    ) -> Result<Self, Fig10Error> {
        let (sizes, peg_r, clearance) = part_sizes(g);
        let scene = &r.recorder.scene.ticks;
        let skeleton = |i: usize| {
            let (p, q) = configuration(&scene[i]);
            g.at(&p, &q)
        };
        let view = View::fit(
            frames.iter().flat_map(|&i| view::points(&skeleton(i))),
            GLOBAL.1 * s,
            PANEL_H * s,
            f64::from(14 * s),
        );
        let section = |gain| Section {
            peg: parts::peg_meridian(&g.parts.peg.solid),
            hole: parts::hole_meridian(&g.parts.hole.solid),
            peg_radius: peg_r,
            clearance,
            gain,
        };
        let gain = section::gain_for(clearance, DRAWN_CLEARANCE);
        let sections = [section(1.0), section(gain)];
        let window = Window {
            k: f64::from(SCALED.1 * s) / (2.0 * SECTION_HALF_WIDTH),
        };
        let mut me = Renderer {
            r,
            g,
            s,
            view,
            sizes,
            sections,
            reach: sizes.hole_height,
            window,
            background: Canvas::new(WIDTH * s, HEIGHT * s, WHITE),
            section_bg: [
                Canvas::new(SCALED.1 * s, PANEL_H * s, WHITE),
                Canvas::new(EXAGGERATED.1 * s, PANEL_H * s, WHITE),
            ],
        };
        me.draw_backgrounds().map_err(Fig10Error::Draw)?;
        Ok(me)
    }

    fn draw_backgrounds(&mut self) -> Result<(), String> {
        let s = self.s;
        let gain = self.sections[1].gain;
        let clearance = self.sections[0].clearance;
        let captions = [
            "(b) section through the hole axis, to scale".to_owned(),
            format!("(c) the same, lateral ×{gain}"),
        ];
        for (i, bg) in self.section_bg.iter_mut().enumerate() {
            let sec = &self.sections[i];
            let win = self.window;
            bg.draw(|a| -> Drawn {
                for half in sec.hole_halves() {
                    let pts: Vec<(i32, i32)> = half.iter().map(|p| win.px(*p)).collect();
                    a.draw(&Polygon::new(pts.clone(), color(palette::STEEL).filled()))?;
                    let mut outline = pts;
                    outline.push(outline[0]);
                    a.draw(&PathElement::new(outline, color(GREY).stroke_width(s)))?;
                }
                // the hole axis
                let (_, h) = a.dim_in_pixel();
                let (x, _) = win.px([0.0, 0.0]);
                a.draw(&PathElement::new(
                    vec![(x, 0), (x, h as i32)],
                    color(GREY).stroke_width(1),
                ))?;
                // a 5 mm scale bar, bottom left
                let y = h as i32 - (10 * s) as i32;
                let x0 = (8 * s) as i32;
                let len = (0.005 * win.k).round() as i32;
                a.draw(&PathElement::new(
                    vec![(x0, y), (x0 + len, y)],
                    color(INK).stroke_width(2 * s),
                ))?;
                a.draw(&Text::new(
                    "5 mm",
                    (x0 + len + (4 * s) as i32, y - (7 * s) as i32),
                    font(11.0, s),
                ))?;
                Ok(())
            })?;
        }
        let footer = format!(
            "radial clearance {:.1} µm · contacts (at their radius) and the force on the peg at each, coloured by phase ({:.0} mm per 10 N) · simulated time",
            clearance * 1e6,
            ARROW_M_PER_N * 10.0 * 1e3
        );
        self.background.draw(|a| -> Drawn {
            a.draw(&Text::new(
                "(a) both machines",
                ((GLOBAL.0 + 8) as i32 * s as i32, ((TITLE_H + 6) * s) as i32),
                font(13.0, s),
            ))?;
            for (i, (x, _)) in [SCALED, EXAGGERATED].into_iter().enumerate() {
                a.draw(&Text::new(
                    captions[i].clone(),
                    ((x + 4) as i32 * s as i32, ((TITLE_H + 6) * s) as i32),
                    font(11.0, s),
                ))?;
            }
            for x in [SCALED.0 - 3, EXAGGERATED.0 - 2] {
                let x = (x * s) as i32;
                a.draw(&PathElement::new(
                    vec![
                        (x, (TITLE_H * s) as i32),
                        (x, ((PANEL_TOP + PANEL_H) * s) as i32),
                    ],
                    color(GREY).stroke_width(1),
                ))?;
            }
            a.draw(&Text::new(
                footer.clone(),
                (8 * s as i32, ((HEIGHT - FOOTER_H + 9) * s) as i32),
                font(12.0, s),
            ))?;
            Ok(())
        })
    }

    fn skeleton(&self, i: usize) -> Skeleton {
        let (p, q) = configuration(&self.r.recorder.scene.ticks[i]);
        self.g.at(&p, &q)
    }

    /// The frame of recorded tick `i`, with the section plane turned from `prev`'s; returns it
    /// and the plane's direction.
    fn frame(
        &self,
        i: usize,
        prev: Option<Vector3<f64>>,
    ) -> Result<(Canvas, Vector3<f64>), Fig10Error> {
        let s = self.s;
        let sk = self.skeleton(i);
        let mut out = self.background.clone();
        // (a) fits its panel by construction; (b) and (c) are drawn in canvases of their own,
        // which clip them
        let scene_tick = &self.r.recorder.scene.ticks[i];
        let contacts = self.r.recorder.scene.contacts_of(scene_tick);
        let phase = self.r.timeline.phase_at(scene_tick.tick);
        let pc = phase.map_or(GREY, palette::phase);
        out.draw(|root| -> Drawn {
            let a = root
                .clone()
                .shrink((GLOBAL.0 * s, PANEL_TOP * s), (GLOBAL.1 * s, PANEL_H * s));
            view::draw(&a, &self.view, &sk, &self.sizes, s)?;
            if !contacts.is_empty() {
                // where the contact is, the parts being a few pixels here
                let at = self
                    .view
                    .px(&nalgebra::Point3::from(sk.hole.translation.vector));
                a.draw(&Circle::new(at, 16 * s, color(pc).stroke_width(2 * s)))?;
            }
            Ok(())
        })
        .map_err(Fig10Error::Draw)?;
        // (b), (c)
        let pih = sk.hole.inverse() * sk.peg;
        let u = section::plane_direction(&pih, contacts, self.reach, prev);
        let azimuth = u.y.atan2(u.x).to_degrees();
        for (j, x) in [SCALED.0, EXAGGERATED.0].into_iter().enumerate() {
            let mut c = self.section_bg[j].clone();
            let sec = &self.sections[j];
            let win = self.window;
            let above = pih.translation.vector.z;
            c.draw(|a| -> Drawn {
                if above < SECTION_TOP {
                    let outline: Vec<(i32, i32)> = sec
                        .peg_outline(&u, &pih)
                        .iter()
                        .map(|p| win.px(*p))
                        .collect();
                    a.draw(&Polygon::new(outline, color(palette::PEG).filled()))?;
                }
                for ct in contacts {
                    let d = sec.contact(&u, &pih, ct);
                    let at = win.px(d.at);
                    let (fx, fz) = (d.force[0], d.force[1]);
                    let len = (fx.hypot(fz) * ARROW_M_PER_N).min(ARROW_MAX_M);
                    if len > 0.0 {
                        let n = fx.hypot(fz);
                        let tip = [d.at[0] + fx / n * len, d.at[1] + fz / n * len];
                        arrow(a, at, win.px(tip), color(pc), s)?;
                    }
                    a.draw(&Circle::new(at, 3 * s, color(pc).filled()))?;
                }
                if above > SECTION_TOP - 0.002 {
                    a.draw(&Text::new(
                        format!("peg tip {:.1} mm above ↑", above * 1e3),
                        ((8 * s) as i32, (4 * s) as i32),
                        font(12.0, s),
                    ))?;
                }
                let (w, h) = a.dim_in_pixel();
                a.draw(&Text::new(
                    format!("plane at {azimuth:.0}° from x"),
                    (w as i32 - (104 * s) as i32, h as i32 - (17 * s) as i32),
                    font(11.0, s),
                ))?;
                Ok(())
            })
            .map_err(Fig10Error::Draw)?;
            out.blit(&c, x * s, PANEL_TOP * s);
        }
        self.title(&mut out, i, phase)?;
        Ok((out, u))
    }

    fn title(
        &self,
        out: &mut Canvas,
        i: usize,
        phase: Option<CellPhase>,
    ) -> Result<(), Fig10Error> {
        let s = self.s;
        let rec = &self.r.recorder.ticks[i];
        let p = &rec.plant;
        let t = f64::from(rec.tick + 1) * f64::from(self.r.period_us) * 1e-6;
        let label = phase.map_or("", |p| p.label());
        let pc = phase.map_or(GREY, palette::phase);
        let numbers = format!(
            "tilt {:.3}°   offset {:.1} µm   depth {:.2} mm   |F| {:.1} N",
            p.tilt_rad.to_degrees(),
            p.tip_task[0].hypot(p.tip_task[1]) * 1e6,
            p.depth_m * 1e3,
            p.contact_force_n()
        );
        out.draw(|a| -> Drawn {
            let y = (12 * s) as i32;
            a.draw(&Text::new(
                format!("Fig. 10   t = {t:.3} s"),
                ((8 * s) as i32, y),
                font(18.0, s),
            ))?;
            let x = (230 * s) as i32;
            a.draw(&Rectangle::new(
                [
                    (x, y + (2 * s) as i32),
                    (x + (14 * s) as i32, y + (16 * s) as i32),
                ],
                color(pc).filled(),
            ))?;
            a.draw(&Text::new(label, (x + (20 * s) as i32, y), font(18.0, s)))?;
            a.draw(&Text::new(
                numbers.clone(),
                ((500 * s) as i32, y + (3 * s) as i32),
                font(13.0, s),
            ))?;
            Ok(())
        })
        .map_err(Fig10Error::Draw)
    }
}

/// An arrow from `from` to `to` with a head.
fn arrow(a: &Area<'_>, from: (i32, i32), to: (i32, i32), c: RGBColor, s: u32) -> Drawn {
    a.draw(&PathElement::new(vec![from, to], c.stroke_width(2 * s)))?;
    let (dx, dy) = (f64::from(to.0 - from.0), f64::from(to.1 - from.1));
    let n = dx.hypot(dy);
    if n < 1.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / n, dy / n);
    let (l, w) = (f64::from(7 * s).min(0.6 * n), f64::from(4 * s));
    let base = (f64::from(to.0) - ux * l, f64::from(to.1) - uy * l);
    let p = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    a.draw(&Polygon::new(
        vec![
            to,
            p(base.0 - uy * w, base.1 + ux * w),
            p(base.0 + uy * w, base.1 - ux * w),
        ],
        c.filled(),
    ))
}

/// The colours Fig. 10 draws with (the GIF's palette is made of them).
fn drawing_colors() -> Vec<Rgb> {
    let mut v = vec![
        INK,
        palette::RCC,
        palette::CPU,
        palette::STEEL,
        palette::PEG,
    ];
    for p in [
        CellPhase::Setup,
        CellPhase::Approach,
        CellPhase::ChamferCrossing,
        CellPhase::OnePoint,
        CellPhase::TwoPoint,
        CellPhase::LineContact,
        CellPhase::Inserted,
    ] {
        v.push(palette::phase(p));
    }
    v
}

/// Writes the animation and the stills into `dir`; returns the file names. A run without the
/// machines' geometry (a test plant) has no Fig. 10.
pub fn write(dir: &Path, r: &RunResult) -> Result<Vec<String>, Fig10Error> {
    let Some(g) = r.geometry.as_ref() else {
        return Ok(Vec::new());
    };
    let n = r.recorder.ticks.len().min(r.recorder.scene.ticks.len());
    if n == 0 {
        return Ok(Vec::new());
    }
    fonts::register();
    let moments = moments(r);
    let frames: Vec<(usize, u16)> = schedule(r, &moments)
        .into_iter()
        .filter(|f| f.0 < n)
        .collect();
    let indices: Vec<usize> = frames.iter().map(|f| f.0).collect();
    let mut written = Vec::new();

    let render = Renderer::new(r, g, &indices, 1)?;
    let file = std::io::BufWriter::new(std::fs::File::create(dir.join(GIF_NAME))?);
    let mut gif = gif_file::GifWriter::new(
        file,
        WIDTH as u16,
        HEIGHT as u16,
        gif_file::Palette::new(&drawing_colors()),
    )?;
    let mut u = None;
    for &(i, delay) in &frames {
        let (c, plane) = render.frame(i, u)?;
        gif.frame(&c, delay)?;
        u = Some(plane);
    }
    gif.finish()?.into_inner().map_err(|e| e.into_error())?;
    written.push(GIF_NAME.to_owned());

    let stills = Renderer::new(r, g, &indices, 2)?;
    for m in moments.iter().filter(|m| m.index < n) {
        let name = format!("fig10_{}.png", m.stem);
        let (c, _) = stills.frame(m.index, None)?;
        let path = dir.join(&name);
        let mut png = BitMapBackend::new(&path, (c.w, c.h));
        png.blit_bitmap((0, 0), (c.w, c.h), &c.rgb)
            .map_err(draw_err)?;
        png.present().map_err(draw_err)?;
        written.push(name);
    }
    Ok(written)
}
