//! `cell kin ...`: query the kinematic models.
use clap::Subcommand;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum KinCmd {}

pub fn run(cmd: KinCmd) -> ExitCode {
    match cmd {}
}
