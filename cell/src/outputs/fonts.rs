//! Fonts for the figures. plotters' `ttf` backend needs the system's fontconfig and freetype
//! (development packages at build time, fonts at run time), which a fresh machine lacks; so the
//! figures use plotters' pure-Rust `ab_glyph` text backend with DejaVu Sans embedded by the
//! `dejavu` crate, and look the same on every machine.

use plotters::style::{FontStyle, register_font};
use std::sync::Once;

/// Registers "sans-serif" (normal and bold). Idempotent; call before drawing any text.
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded bytes are a valid TrueType file; a failure would only lose the labels.
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;

    #[test]
    fn embedded_font_renders_text() {
        super::register();
        let mut buf = vec![255u8; 200 * 60 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (200, 60)).into_drawing_area();
            root.draw(&Text::new(
                "Fz [N]",
                (10, 10),
                ("sans-serif", 30).into_font(),
            ))
            .expect("draw text");
            root.present().expect("present");
        }
        // Text was drawn: some pixels are no longer white.
        let inked = buf.iter().filter(|&&b| b < 128).count();
        assert!(inked > 100, "only {inked} dark bytes: no glyphs rendered");
    }
}
