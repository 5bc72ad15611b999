//! RGB pixel buffers the panels are drawn into (with plotters' bitmap backend) and composed from.
//! A panel drawn into its own buffer is clipped to it by construction.

use crate::outputs::palette::Rgb;
use plotters::coord::Shift;
use plotters::prelude::*;

/// An RGB image.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    pub w: u32,
    pub h: u32,
    pub rgb: Vec<u8>,
}

/// The root drawing area of a canvas.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// What drawing on an [`Area`] returns.
pub type Drawn =
    Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

impl Canvas {
    pub fn new(w: u32, h: u32, bg: Rgb) -> Canvas {
        let rgb = [bg.0, bg.1, bg.2].repeat((w * h) as usize);
        Canvas { w, h, rgb }
    }

    /// Draws on the canvas with plotters.
    pub fn draw<E: std::fmt::Debug>(
        &mut self,
        f: impl FnOnce(&Area<'_>) -> Result<(), E>,
    ) -> Result<(), String> {
        let area = BitMapBackend::with_buffer(&mut self.rgb, (self.w, self.h)).into_drawing_area();
        f(&area).map_err(|e| format!("{e:?}"))?;
        area.present().map_err(|e| e.to_string())
    }

    /// Copies `src` in with its top-left corner at (x, y) (what falls outside is dropped).
    pub fn blit(&mut self, src: &Canvas, x: u32, y: u32) {
        let cols = src.w.min(self.w.saturating_sub(x)) as usize;
        for row in 0..src.h.min(self.h.saturating_sub(y)) {
            let s = (row * src.w) as usize * 3;
            let d = (((y + row) * self.w + x) as usize) * 3;
            self.rgb[d..d + 3 * cols].copy_from_slice(&src.rgb[s..s + 3 * cols]);
        }
    }
}

/// A plotters colour.
pub fn color(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blitting_places_the_source_and_clips_at_the_edge() {
        let mut dst = Canvas::new(4, 3, (0, 0, 0));
        let src = Canvas::new(3, 2, (9, 9, 9));
        dst.blit(&src, 2, 2);
        let px = |c: &Canvas, x: u32, y: u32| c.rgb[((y * c.w + x) * 3) as usize];
        assert_eq!(px(&dst, 2, 2), 9);
        assert_eq!(px(&dst, 3, 2), 9);
        assert_eq!(px(&dst, 1, 2), 0);
        assert_eq!(px(&dst, 2, 1), 0);
    }
}
