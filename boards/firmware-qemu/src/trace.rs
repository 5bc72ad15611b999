//! The trace format the image replays: the `agent-trace` crate, shared with the cell's writer.
pub use agent_trace::*;
