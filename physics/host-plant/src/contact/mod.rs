//! Peg-in-hole contact: exact geometry of a cylindrical peg in a cylindrical bore (with none,
//! linear or rounded chamfers on either part), the force law, and the contact state in the
//! paper's terms (Fig. 6).
pub mod detect;
pub mod law;
pub mod profile;

pub use detect::{ContactGeometry, ContactSet, GeomContact, MAX_CONTACTS, MAX_DEPTH};
pub use law::{ContactForces, ContactLaw, FrictionState};
pub use profile::{Profile, Surface};

/// Contact state of the peg in the hole (paper Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ContactState {
    /// no contact
    #[default]
    Free,
    /// touching a chamfer (or crossing the mouth edge with an inclined normal)
    ChamferCrossing,
    /// one contact (tip on the wall, side on the rim, or on the top face)
    OnePoint,
    /// tip on one side of the wall, peg side on the opposite rim
    TwoPoint,
    /// peg side along one side of the bore (tip and rim contacts on the same side)
    LineContact,
    /// tip face on the bottom
    Seated,
}

impl ContactState {
    /// Every state, in the order of an insertion.
    pub const ALL: [ContactState; 6] = [
        ContactState::Free,
        ContactState::ChamferCrossing,
        ContactState::OnePoint,
        ContactState::TwoPoint,
        ContactState::LineContact,
        ContactState::Seated,
    ];

    /// One word for files and logs.
    pub fn label(&self) -> &'static str {
        match self {
            ContactState::Free => "free",
            ContactState::ChamferCrossing => "chamfer-crossing",
            ContactState::OnePoint => "one-point",
            ContactState::TwoPoint => "two-point",
            ContactState::LineContact => "line-contact",
            ContactState::Seated => "seated",
        }
    }
}

/// Classify a contact set (hole frame).
pub fn classify(set: &ContactSet) -> ContactState {
    let cs = set.as_slice();
    if cs.is_empty() {
        return ContactState::Free;
    }
    if cs.iter().any(|c| c.surface == Surface::HoleBottom) {
        return ContactState::Seated;
    }
    if cs.iter().any(|c| {
        let nz = c.normal.z.abs();
        matches!(c.surface, Surface::HoleChamfer | Surface::PegChamfer) || (nz > 0.2 && nz < 0.98)
    }) {
        return ContactState::ChamferCrossing;
    }
    let tip = cs
        .iter()
        .find(|c| c.peg_probe && c.surface == Surface::HoleWall);
    let rim = cs
        .iter()
        .find(|c| !c.peg_probe && c.surface == Surface::PegSide);
    if let (Some(t), Some(r)) = (tip, rim) {
        let lat = t.point.x * r.point.x + t.point.y * r.point.y;
        return if lat < 0.0 {
            ContactState::TwoPoint
        } else {
            ContactState::LineContact
        };
    }
    ContactState::OnePoint
}

/// The peg rests on the hole part's top face (or its tip face on the mouth edge).
pub fn on_top_face(set: &ContactSet) -> bool {
    set.as_slice()
        .iter()
        .any(|c| matches!(c.surface, Surface::HoleTop | Surface::PegTip))
}
