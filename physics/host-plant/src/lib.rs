//! The plant simulator (f64, std): both machines' dynamics, the ball-screw drives, the peg-in-hole
//! contact, the scenario files.
#![forbid(unsafe_code)]

pub mod cell;
pub mod contact;
pub mod cpu_dynamics;
pub mod digest;
pub mod drive;
pub mod energy;
pub mod fonts;
pub mod plant;
pub mod rcc_dynamics;
pub mod scenario;
pub mod world;

pub use contact::ContactState;
pub use energy::Energy;
pub use plant::{DriveCommands, Observation, Plant, PlantError, Sensors};
pub use scenario::{Scenario, ScenarioError};
