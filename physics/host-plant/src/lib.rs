//! The plant simulator (f64, std): both machines' dynamics, the ball-screw drives, the peg-in-hole
//! contact, built from plain parameters ([`params::PlantParams`]). Where the parameters come from
//! (the cell's scenario files) and what drives the plant (the cell's lockstep loop) live in the
//! cell crate; this crate is only the physics.
#![forbid(unsafe_code)]

pub mod contact;
pub mod cpu_dynamics;
pub mod digest;
pub mod drive;
pub mod energy;
pub mod params;
pub mod plant;
pub mod rcc_dynamics;
pub mod skeleton;
pub mod world;

pub use contact::ContactState;
pub use energy::Energy;
pub use params::{ParamError, PlantParams};
pub use plant::{ContactPoint, DriveCommands, Observation, Plant, PlantError, PlantSensors};
pub use skeleton::{MachineGeometry, Skeleton};
