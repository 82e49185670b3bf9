//! The `kinodyn` command: parse, run, map errors to exit codes.
//!
//! Exit status: 0 success; 1 no solution (IK out of reach, outside the limits,
//! not converged, a Cartesian path through an unreachable pose); 2 invalid input or any other error;
//! 130 interrupted (Ctrl-C, SIGTERM, SIGHUP: no file is left changed). A broken pipe exits 0.

mod bench;
mod cli;
mod cmd;
mod interrupt;
mod output;
mod scene;

use clap::Parser;
use clap::error::ErrorKind;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    interrupt::arm();
    match cmd::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let code = exit_code(&err);
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {}", one_line(&err));
                if let Some(hint) = cmd::hint(&err) {
                    eprintln!("hint: {hint}");
                }
            }
            ExitCode::from(code)
        }
    }
}

/// The error and its causes on one line, `a: b: c` as anyhow's `{:#}` prints
/// them, without a cause whose text already ends the message before it
/// (kinodyn's errors show their cause in their own message as well).
fn one_line(err: &anyhow::Error) -> String {
    let mut out = String::new();
    let mut prev = String::new();
    for e in err.chain() {
        let text = e.to_string();
        if out.is_empty() {
            out.clone_from(&text);
        } else if !prev.ends_with(&text) {
            out += ": ";
            out += &text;
        }
        prev = text;
    }
    out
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

/// A command-line usage error in the `error:` / `hint:` form of every other
/// error: clap's message on one line (with its list of possible values),
/// its suggestion (or where to look) as the hint; exit 2. Help and version
/// requests print as clap prints them.
fn usage_error(e: &clap::Error) -> ExitCode {
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit();
    }
    let text = e.render().to_string();
    let mut error = String::new();
    let mut tips = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with("Usage:") || line.starts_with("For more information")
        {
            continue;
        }
        if let Some(tip) = line.strip_prefix("tip:") {
            tips.push(tip.trim().to_string());
        } else if error.is_empty() {
            error = line
                .strip_prefix("error:")
                .unwrap_or(line)
                .trim()
                .to_string();
        } else {
            // the list of possible values, or the missing arguments
            let sep = if error.ends_with(':') || line.starts_with('[') {
                " "
            } else {
                ", "
            };
            error = format!("{error}{sep}{line}");
        }
    }
    let hint = if tips.is_empty() {
        "`kinodyn help` lists the commands, `kinodyn COMMAND --help` their options".to_string()
    } else {
        tips.join("; ")
    };
    #[allow(clippy::print_stderr)]
    {
        eprintln!("error: {error}");
        eprintln!("hint: {hint}");
    }
    ExitCode::from(2)
}
