//! The animation as a GIF: one global palette made of the colours Fig. 10 draws with (each
//! blended towards white and black, for the anti-aliased text and the tinted fills), each pixel
//! mapped to its nearest palette entry through a cache, and every frame after the first stored as
//! its change from the one before (cropped to the changed box, unchanged pixels transparent).

use super::canvas::Canvas;
use crate::outputs::palette::Rgb;
use std::io::Write;

/// Palette index kept for "unchanged since the last frame".
const TRANSPARENT: u8 = 255;
/// Blend steps from each colour to white (and to black).
const TINTS: usize = 8;
const SHADES: usize = 2;

/// The fixed palette (at most 255 colours; index 255 is transparent).
pub struct Palette {
    colors: Vec<Rgb>,
    /// Nearest entry of each 15-bit colour, filled on first use (`u16::MAX`: not yet).
    cache: Vec<u16>,
}

fn mix(a: Rgb, b: Rgb, t: f64) -> Rgb {
    let m = |x: u8, y: u8| (f64::from(x) + (f64::from(y) - f64::from(x)) * t).round() as u8;
    (m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

impl Palette {
    /// The greys, and each of `base` with its tints and shades.
    pub fn new(base: &[Rgb]) -> Palette {
        let mut colors: Vec<Rgb> = (0..=16u32)
            .map(|i| {
                let v = (i * 255 / 16) as u8;
                (v, v, v)
            })
            .collect();
        for &c in base {
            for i in 0..TINTS {
                colors.push(mix(c, (255, 255, 255), i as f64 / TINTS as f64));
            }
            for i in 1..=SHADES {
                colors.push(mix(c, (0, 0, 0), i as f64 / (SHADES + 1) as f64));
            }
        }
        colors.dedup();
        colors.truncate(usize::from(TRANSPARENT));
        Palette {
            colors,
            cache: vec![u16::MAX; 1 << 15],
        }
    }

    /// The palette as GIF wants it (RGB triples).
    pub fn bytes(&self) -> Vec<u8> {
        let mut out: Vec<u8> = self.colors.iter().flat_map(|c| [c.0, c.1, c.2]).collect();
        out.resize(3 * 256, 0);
        out
    }

    /// The entry nearest to `c`.
    pub fn index(&mut self, c: Rgb) -> u8 {
        let key =
            (usize::from(c.0 >> 3) << 10) | (usize::from(c.1 >> 3) << 5) | usize::from(c.2 >> 3);
        if self.cache[key] == u16::MAX {
            let d = |p: &Rgb| {
                let e = |a: u8, b: u8| (i32::from(a) - i32::from(b)).pow(2);
                // green weighs most for the eye
                2 * e(p.0, c.0) + 4 * e(p.1, c.1) + 3 * e(p.2, c.2)
            };
            let best = (0..self.colors.len())
                .min_by_key(|&i| d(&self.colors[i]))
                .unwrap_or(0);
            self.cache[key] = best as u16;
        }
        self.cache[key] as u8
    }
}

/// Writes frames into a GIF.
pub struct GifWriter<W: Write> {
    encoder: gif::Encoder<W>,
    palette: Palette,
    width: u16,
    height: u16,
    /// The last frame, as RGB and as palette indices.
    last: Option<(Vec<u8>, Vec<u8>)>,
}

impl<W: Write> GifWriter<W> {
    pub fn new(
        w: W,
        width: u16,
        height: u16,
        palette: Palette,
    ) -> Result<Self, gif::EncodingError> {
        let mut encoder = gif::Encoder::new(w, width, height, &palette.bytes())?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(GifWriter {
            encoder,
            palette,
            width,
            height,
            last: None,
        })
    }

    /// Maps `rgb` pixels to palette indices into `out` (runs of one colour looked up once).
    fn map(palette: &mut Palette, rgb: &[u8], out: &mut [u8]) {
        let mut run: Option<(Rgb, u8)> = None;
        for (p, o) in rgb.chunks_exact(3).zip(out.iter_mut()) {
            let px = (p[0], p[1], p[2]);
            *o = match run {
                Some((c, i)) if c == px => i,
                _ => {
                    let i = palette.index(px);
                    run = Some((px, i));
                    i
                }
            };
        }
    }

    /// Adds a frame shown for `delay_cs` hundredths of a second.
    pub fn frame(&mut self, c: &Canvas, delay_cs: u16) -> Result<(), gif::EncodingError> {
        let (w, h) = (usize::from(self.width), usize::from(self.height));
        let rgb = &c.rgb[..3 * w * h];
        let mut frame = gif::Frame {
            delay: delay_cs,
            dispose: gif::DisposalMethod::Keep,
            ..gif::Frame::default()
        };
        let Some((last_rgb, idx)) = &mut self.last else {
            let mut idx = vec![0u8; w * h];
            Self::map(&mut self.palette, rgb, &mut idx);
            frame.width = self.width;
            frame.height = self.height;
            frame.buffer = idx.as_slice().into();
            self.encoder.write_frame(&frame)?;
            self.last = Some((rgb.to_vec(), idx));
            return Ok(());
        };
        // Only the changed pixels are looked up, and only the box around them is stored.
        let (x0, y0, x1, y1) = changed_box(last_rgb, rgb, w, h);
        for y in y0..y1 {
            let (a, b) = (3 * (y * w + x0), 3 * (y * w + x1));
            Self::map(
                &mut self.palette,
                &rgb[a..b],
                &mut idx[y * w + x0..y * w + x1],
            );
        }
        let mut buf = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = y * w + x;
                let same = rgb[3 * i..3 * i + 3] == last_rgb[3 * i..3 * i + 3];
                buf.push(if same { TRANSPARENT } else { idx[i] });
            }
        }
        last_rgb.copy_from_slice(rgb);
        frame.left = x0 as u16;
        frame.top = y0 as u16;
        frame.width = (x1 - x0) as u16;
        frame.height = (y1 - y0) as u16;
        frame.transparent = Some(TRANSPARENT);
        frame.buffer = buf.into();
        self.encoder.write_frame(&frame)
    }

    /// Finishes the file and returns the writer.
    pub fn finish(self) -> Result<W, gif::EncodingError> {
        self.encoder.into_inner()
    }
}

/// The box (x0, y0, x1, y1), end exclusive, of the pixels that differ between two RGB images of
/// width `w` and height `h`; one pixel if none does.
fn changed_box(a: &[u8], b: &[u8], w: usize, h: usize) -> (usize, usize, usize, usize) {
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    let row = 3 * w;
    for y in 0..h {
        let (ra, rb) = (&a[y * row..(y + 1) * row], &b[y * row..(y + 1) * row]);
        if ra == rb {
            continue;
        }
        let first = ra.iter().zip(rb).position(|(p, q)| p != q).unwrap_or(0) / 3;
        let last = row
            - ra.iter()
                .rev()
                .zip(rb.iter().rev())
                .position(|(p, q)| p != q)
                .unwrap_or(0);
        x0 = x0.min(first);
        x1 = x1.max(last.div_ceil(3));
        y0 = y0.min(y);
        y1 = y + 1;
    }
    if x1 <= x0 {
        (0, 0, 1, 1)
    } else {
        (x0, y0, x1, y1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawing_colours_map_to_themselves_and_blends_to_a_near_tint() {
        let red = (0xd6, 0x27, 0x28);
        let mut p = Palette::new(&[red]);
        assert!(p.colors.len() < 255);
        let i = p.index(red);
        assert_eq!(p.colors[usize::from(i)], red);
        let half = mix(red, (255, 255, 255), 0.5);
        let i = p.index(half);
        let got = p.colors[usize::from(i)];
        let err = |a: u8, b: u8| (i32::from(a) - i32::from(b)).abs();
        assert!(
            err(got.0, half.0) + err(got.1, half.1) + err(got.2, half.2) <= 24,
            "{got:?}"
        );
        let white = p.index((255, 255, 255));
        assert_eq!(p.colors[usize::from(white)], (255, 255, 255));
    }

    #[test]
    fn the_changed_box_bounds_exactly_the_changed_pixels() {
        let (w, h) = (6, 4);
        let a = vec![0u8; 3 * w * h];
        let mut b = a.clone();
        b[3 * (w + 2)] = 1; // red of (2, 1)
        b[3 * (2 * w + 4) + 2] = 1; // blue of (4, 2)
        assert_eq!(changed_box(&a, &b, w, h), (2, 1, 5, 3));
        assert_eq!(changed_box(&a, &a, w, h), (0, 0, 1, 1));
    }

    #[test]
    fn a_written_gif_decodes_to_its_frames_with_the_second_as_a_change() {
        let blue = (0, 0, 255);
        let mut w = GifWriter::new(Vec::new(), 8, 4, Palette::new(&[blue])).unwrap();
        let mut c = Canvas::new(8, 4, (255, 255, 255));
        w.frame(&c, 10).unwrap();
        c.rgb[3 * 9..3 * 10].copy_from_slice(&[0, 0, 255]); // pixel (1, 1)
        w.frame(&c, 20).unwrap();
        let bytes = w.finish().unwrap();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut d = opts.read_info(bytes.as_slice()).unwrap();
        assert_eq!((d.width(), d.height()), (8, 4));
        let first = d.read_next_frame().unwrap().unwrap();
        assert_eq!((first.width, first.height, first.delay), (8, 4, 10));
        let second = d.read_next_frame().unwrap().unwrap().clone();
        assert_eq!(
            (second.left, second.top, second.width, second.height),
            (1, 1, 1, 1)
        );
        assert_eq!(second.delay, 20);
        let palette = d.global_palette().unwrap().to_vec();
        let i = usize::from(second.buffer[0]);
        assert_eq!(&palette[3 * i..3 * i + 3], &[0, 0, 255]);
        assert!(d.read_next_frame().unwrap().is_none());
    }
}
