//! The study's progress bar: the five stages (some of which overlap), the
//! files and the plots, each counting 1.

use kinodyn::study::StudyStage;

/// The bar's part for the CSV files.
pub const FILES: usize = 5;
/// The bar's part for the plots (done from the start when there are none).
pub const PLOTS: usize = 6;
const PARTS: usize = 7;

/// The progress bar over every part of the run.
pub struct Progress<'a> {
    bar: &'a indicatif::ProgressBar,
    parts: std::sync::Mutex<[f64; PARTS]>,
}

impl<'a> Progress<'a> {
    /// Progress on `bar`, with a part for the plots if there are `plots`.
    pub fn new(bar: &'a indicatif::ProgressBar, plots: bool) -> Self {
        let mut parts = [0.0; PARTS];
        if !plots {
            parts[PLOTS] = 1.0;
        }
        Progress {
            bar,
            parts: std::sync::Mutex::new(parts),
        }
    }
    /// Part `part` is `fraction` done; the bar shows `name`.
    pub fn set(&self, part: usize, name: &str, fraction: f64) {
        let done = {
            let mut parts = self.parts.lock().unwrap_or_else(|e| e.into_inner());
            parts[part] = fraction.clamp(0.0, 1.0);
            parts.iter().sum::<f64>()
        };
        self.bar.set_message(name.to_string());
        self.bar.set_position((1000.0 * done / PARTS as f64) as u64);
    }
    /// The study's `stage` is `fraction` done.
    pub fn stage(&self, stage: StudyStage, fraction: f64) {
        self.set(stage.index(), stage.name(), fraction);
    }
    /// One more of `of` tasks of `part` (files or plots) is done.
    pub fn task_done(&self, part: usize, of: usize) {
        let f = self.parts.lock().map_or(0.0, |p| p[part]) + 1.0 / of as f64;
        self.set(part, if part == FILES { "files" } else { "plots" }, f);
    }
}
