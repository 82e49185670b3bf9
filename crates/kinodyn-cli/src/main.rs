//! The `kinodyn` command: parse, run, map errors to exit codes.
//!
//! Exit status: 0 success; 1 no solution (IK out of reach, outside the limits,
//! not converged, a Cartesian path through an unreachable pose); 2 invalid input or any other error. A broken pipe exits 0.

mod cli;
mod cmd;
mod output;
mod scene;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cmd::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let code = exit_code(&err);
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {err:#}");
                if let Some(hint) = cmd::hint(&err) {
                    eprintln!("hint: {hint}");
                }
            }
            ExitCode::from(code)
        }
    }
}

/// 1 when the input was valid but has no solution, else 2.
fn exit_code(err: &anyhow::Error) -> u8 {
    match err.downcast_ref::<kinodyn::Error>() {
        Some(
            kinodyn::Error::OutOfReach { .. }
            | kinodyn::Error::NoSolutionWithinLimits { .. }
            | kinodyn::Error::IkNotConverged { .. }
            | kinodyn::Error::UnreachableOrientation { .. }
            | kinodyn::Error::UnreachablePathSample { .. },
        ) => 1,
        _ => 2,
    }
}
