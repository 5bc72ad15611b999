//! What ends a `cell` command with exit 1 and a message on stderr.

use pkm_cell::CellError;
use pkm_cell::outputs::OutputError;

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Cell(#[from] CellError),
    #[error("writing outputs: {0}")]
    Output(#[from] OutputError),
    #[error("stdout: {0}")]
    Stdout(#[source] std::io::Error),
}
