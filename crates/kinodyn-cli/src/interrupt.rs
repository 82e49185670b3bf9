//! Ctrl-C, SIGTERM and SIGHUP: no output is left half-written. The handler
//! removes the temporary files of the outputs being written
//! ([`kinodyn::io::remove_unfinished_outputs`], and
//! [`kinodyn_viz::remove_unfinished_outputs`] for plots and pages) and a
//! study's unfinished
//! folder ([`crate::cmd::abandon_on_interrupt`]), so every file the user
//! had is as it was, says so, and exits with status 130 (128 + SIGINT).

/// Exit status after an interrupt.
pub const EXIT_STATUS: i32 = 130;

/// Installs the handler (once, at start). Where signals cannot be caught,
/// a warning says what an interrupt would leave.
pub fn arm() {
    if let Err(e) = ctrlc::set_handler(on_interrupt) {
        crate::output::warn(&format!(
            "cannot catch Ctrl-C ({e}): an interrupted run may leave temporary files"
        ));
    }
}

fn on_interrupt() {
    let study = crate::cmd::abandon_on_interrupt();
    kinodyn::io::remove_unfinished_outputs();
    kinodyn_viz::remove_unfinished_outputs();
    #[allow(clippy::print_stderr)]
    match study {
        Some(what) => eprintln!("error: interrupted; {what}"),
        None => eprintln!("error: interrupted"),
    }
    std::process::exit(EXIT_STATUS);
}
