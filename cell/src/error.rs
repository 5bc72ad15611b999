//! Errors that stop a cell run before it has a verdict.

use hal_sim::TransportError;

#[derive(Debug, thiserror::Error)]
pub enum CellError {
    #[error("scenario: {0}")]
    Scenario(String),
    #[error("plant: {0}")]
    Plant(String),
    #[error("bus: {0}")]
    Transport(#[from] TransportError),
    #[error("agent host: {0}")]
    Host(#[from] hal_sim::HostError),
    #[error("agent process: {0}")]
    Process(String),
    #[error("writing outputs: {0}")]
    Output(String),
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
}
