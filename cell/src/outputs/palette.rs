//! Colours shared by the 3-D scene and the Fig. 10 animation, so a phase looks the same in both.

use crate::timeline::CellPhase;

/// RGB.
pub type Rgb = (u8, u8, u8);

/// The 3-RCC (translator) and its peg.
pub const RCC: Rgb = (0x1f, 0x77, 0xb4);
/// The 3-CPU (wrist) and its hole part.
pub const CPU: Rgb = (0x8c, 0x56, 0x4b);
/// Machined steel: the parts.
pub const STEEL: Rgb = (0x9a, 0xa0, 0xa6);
/// The peg (darker than the hole part, so the two read apart in a section).
pub const PEG: Rgb = (0x4f, 0x5b, 0x66);

/// The colour of a phase (contact points and forces are drawn in it).
pub fn phase(p: CellPhase) -> Rgb {
    use CellPhase as P;
    match p {
        P::Setup | P::GrossMotion => (0x7f, 0x7f, 0x7f),
        P::Switch | P::Approach => (0x17, 0xbe, 0xcf),
        P::ChamferCrossing => (0xff, 0x7f, 0x0e),
        P::OnePoint => (0xd6, 0x27, 0x28),
        P::TwoPoint => (0x94, 0x67, 0xbd),
        P::LineContact => (0xe3, 0x77, 0xc2),
        P::Seated | P::Inserted => (0x2c, 0xa0, 0x2c),
        P::SafeStop => (0x00, 0x00, 0x00),
    }
}
