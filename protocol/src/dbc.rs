//! Generates the bus's DBC file from the layout table ([`crate::layout`]) and the wire enums, so
//! the checked-in `protocol/pkm-cell.dbc` cannot drift from the code (a test regenerates and
//! compares it: `UPDATE_DBC=1 cargo test -p protocol --test dbc` rewrites it).
//!
//! Every field is a little-endian (Intel, `@1`) signal at its bit offset: f32 fields are IEEE
//! single signals (`SIG_VALTYPE_ … : 1`), enums and bools a byte (or the bits of a byte they
//! share) with a `VAL_` table of their wire codes, the activation a byte with factor 1/255, the
//! E2E CRC the u16 at bit 0. Frames are marked CAN FD (`VFrameFormat` `StandardCAN_FD`) with
//! their padded FD length as the DLC; each message's E2E data ID is its `E2EDataID` attribute.
//!
//! Written against `core::fmt::Write` so it needs neither std nor alloc (firmware never calls it).

use crate::e2e;
use crate::ids::{MessageId, Node};
use crate::layout::{EnumKind, MessageLayout, Range, Signal, SignalKind, max_code};
use crate::messages::*;
use core::fmt::{self, Write};

/// The DBC node name of a node.
pub const fn node_name(n: Node) -> &'static str {
    match n {
        Node::Plant => "Plant",
        Node::Rcc => "Rcc",
        Node::Cpu => "Cpu",
    }
}

/// Number of variants of a wire enum.
pub const fn variant_count(e: EnumKind) -> usize {
    match e {
        EnumKind::Node => Node::ALL.len(),
        EnumKind::FaultReason => FaultReason::ALL.len(),
        EnumKind::AgentState => AgentState::ALL.len(),
        EnumKind::Phase => Phase::ALL.len(),
        EnumKind::Command => Command::ALL.len(),
        EnumKind::ActivationKind => ActivationKind::ALL.len(),
    }
}

/// Writes `code "Name"` pairs for every variant (names from `Debug`, i.e. the Rust names).
fn write_variants(w: &mut impl Write, e: EnumKind) -> fmt::Result {
    fn each<T: fmt::Debug + Copy + Into<u8>>(w: &mut impl Write, all: &[T]) -> fmt::Result {
        for v in all {
            write!(w, " {} \"{v:?}\"", (*v).into())?;
        }
        Ok(())
    }
    match e {
        EnumKind::Node => each(w, Node::ALL),
        EnumKind::FaultReason => each(w, FaultReason::ALL),
        EnumKind::AgentState => each(w, AgentState::ALL),
        EnumKind::Phase => each(w, Phase::ALL),
        EnumKind::Command => each(w, Command::ALL),
        EnumKind::ActivationKind => each(w, ActivationKind::ALL),
    }
}

/// The DBC `(factor,offset)` of a signal.
pub const fn factor(s: &Signal) -> &'static str {
    match s.kind {
        // 1/255, to f64 precision (the tools compute in f64).
        SignalKind::UnitU8 => "(0.00392156862745098,0)",
        _ => "(1,0)",
    }
}

/// The DBC `[min|max]` of a signal, physical units.
fn write_range(w: &mut impl Write, s: &Signal) -> fmt::Result {
    match (s.range, s.kind) {
        (Range::PlusMinusOne, _) => w.write_str("[-1|1]"),
        (Range::Unit, _) => w.write_str("[0|1]"),
        (Range::Full, SignalKind::F32) => w.write_str("[-3.4028235e+38|3.4028235e+38]"),
        (Range::Full, SignalKind::U8) => write!(w, "[0|{}]", (1u16 << s.bits) - 1),
        (Range::Full, SignalKind::U16 | SignalKind::E2eCrc) => w.write_str("[0|65535]"),
        (Range::Full, SignalKind::U32) => w.write_str("[0|4294967295]"),
        (Range::Full, SignalKind::I32) => w.write_str("[-2147483648|2147483647]"),
        (Range::Full, SignalKind::Bool) => w.write_str("[0|1]"),
        (Range::Full, SignalKind::UnitU8) => w.write_str("[0|1]"),
        (Range::Full, SignalKind::Enum(e)) => write!(w, "[{}|{}]", min_code(e), max_code(e)),
    }
}

/// Lowest wire code of an enum's variants.
fn min_code(e: EnumKind) -> u8 {
    fn min<T: Copy + Into<u8>>(all: &[T]) -> u8 {
        all.iter().map(|v| (*v).into()).min().unwrap_or(0)
    }
    match e {
        EnumKind::Node => min(Node::ALL),
        EnumKind::FaultReason => min(FaultReason::ALL),
        EnumKind::AgentState => min(AgentState::ALL),
        EnumKind::Phase => min(Phase::ALL),
        EnumKind::Command => min(Command::ALL),
        EnumKind::ActivationKind => min(ActivationKind::ALL),
    }
}

const fn signed(k: SignalKind) -> bool {
    matches!(k, SignalKind::I32 | SignalKind::F32)
}

fn write_nodes(w: &mut impl Write, nodes: &[Node]) -> fmt::Result {
    for (i, n) in nodes.iter().enumerate() {
        if i > 0 {
            w.write_char(',')?;
        }
        w.write_str(node_name(*n))?;
    }
    Ok(())
}

fn write_message(w: &mut impl Write, m: &MessageLayout) -> fmt::Result {
    let sender = m.sender.map_or("Vector__XXX", node_name);
    writeln!(
        w,
        "BO_ {} {}: {} {}",
        m.id.raw(),
        m.name,
        m.frame_len,
        sender
    )?;
    let mut bit = 0usize;
    for s in m.signals {
        let sign = if signed(s.kind) { '-' } else { '+' };
        write!(
            w,
            " SG_ {} : {}|{}@1{} {} ",
            s.name,
            bit,
            s.bits,
            sign,
            factor(s)
        )?;
        write_range(w, s)?;
        write!(w, " \"{}\" ", s.unit)?;
        write_nodes(w, m.receivers)?;
        writeln!(w)?;
        bit += usize::from(s.bits);
    }
    writeln!(w)
}

/// Writes the whole DBC file.
pub fn write_dbc(w: &mut impl Write) -> fmt::Result {
    writeln!(
        w,
        "VERSION \"pkm-cell protocol {}\"",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(w)?;
    writeln!(w)?;
    w.write_str(NS)?;
    writeln!(w)?;
    writeln!(w, "BS_:")?;
    writeln!(w)?;
    w.write_str("BU_:")?;
    for n in Node::ALL {
        write!(w, " {}", node_name(*n))?;
    }
    writeln!(w)?;
    writeln!(w)?;
    writeln!(w)?;
    for id in MessageId::ALL {
        write_message(w, &id.layout())?;
    }
    for id in MessageId::ALL {
        let m = id.layout();
        if m.sender.is_none() {
            write!(w, "BO_TX_BU_ {} : ", id.raw())?;
            write_nodes(w, Node::ALL)?;
            writeln!(w, ";")?;
        }
    }
    writeln!(w)?;
    writeln!(
        w,
        "CM_ \"pkm-cell CAN FD bus, generated from the protocol crate (protocol/src/layout.rs). \
         Every field is little-endian at a fixed bit offset; padding bytes are zero. Every frame \
         is end-to-end protected after AUTOSAR E2E Profile 5 (offset 0): crc = \
         CRC-16/CCITT-FALSE over bytes 2..DLC and then the message's E2EDataID, low byte first; \
         alive is the E2E counter.\";"
    )?;
    for id in MessageId::ALL {
        let m = id.layout();
        writeln!(w, "CM_ BO_ {} \"{}\";", id.raw(), m.comment)?;
        for s in m.signals {
            writeln!(w, "CM_ SG_ {} {} \"{}\";", id.raw(), s.name, s.comment)?;
        }
    }
    w.write_str(ATTRIBUTE_DEFINITIONS)?;
    writeln!(w, "BA_ \"BusType\" \"CAN FD\";")?;
    for id in MessageId::ALL {
        // 14 = StandardCAN_FD in the VFrameFormat enum below.
        writeln!(w, "BA_ \"VFrameFormat\" BO_ {} 14;", id.raw())?;
    }
    for id in MessageId::ALL {
        writeln!(
            w,
            "BA_ \"E2EDataID\" BO_ {} {};",
            id.raw(),
            e2e::data_id(id.raw())
        )?;
    }
    for id in MessageId::ALL {
        for s in id.layout().signals {
            match s.kind {
                SignalKind::Enum(e) => {
                    write!(w, "VAL_ {} {}", id.raw(), s.name)?;
                    write_variants(w, e)?;
                    writeln!(w, " ;")?;
                }
                SignalKind::Bool => {
                    writeln!(w, "VAL_ {} {} 0 \"false\" 1 \"true\" ;", id.raw(), s.name)?
                }
                _ => {}
            }
        }
    }
    for id in MessageId::ALL {
        for s in id.layout().signals {
            if s.kind == SignalKind::F32 {
                writeln!(w, "SIG_VALTYPE_ {} {} : 1;", id.raw(), s.name)?;
            }
        }
    }
    Ok(())
}

const NS: &str = "NS_ :
\tNS_DESC_
\tCM_
\tBA_DEF_
\tBA_
\tVAL_
\tCAT_DEF_
\tCAT_
\tFILTER
\tBA_DEF_DEF_
\tEV_DATA_
\tENVVAR_DATA_
\tSGTYPE_
\tSGTYPE_VAL_
\tBA_DEF_SGTYPE_
\tBA_SGTYPE_
\tSIG_TYPE_REF_
\tVAL_TABLE_
\tSIG_GROUP_
\tSIG_VALTYPE_
\tSIGTYPE_VALTYPE_
\tBO_TX_BU_
\tBA_DEF_REL_
\tBA_REL_
\tBA_DEF_DEF_REL_
\tBU_SG_REL_
\tBU_EV_REL_
\tBU_BO_REL_
\tSG_MUL_VAL_
";

const ATTRIBUTE_DEFINITIONS: &str = "BA_DEF_ \"BusType\" STRING ;
BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";
BA_DEF_ BO_ \"E2EDataID\" INT 0 65535;
BA_DEF_DEF_ \"BusType\" \"CAN FD\";
BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN_FD\";
BA_DEF_DEF_ \"E2EDataID\" 0;
";
