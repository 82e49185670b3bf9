//! Input and output at the edges: the TOML model format ([`model_file`]),
//! URDF import and export ([`urdf`]), command-line values with units
//! ([`values`]), trajectory and time-series CSV files ([`trajectory_csv`],
//! [`columns`]) and files written atomically. These produce models, values
//! or errors and call no algorithm (URDF export places each joint at its
//! offset with the joint model's `JointKind::motion`).
//! [`crate::library::load_robot`] resolves a `--robot` argument.

pub mod columns;
pub mod model_file;
pub mod trajectory_csv;
pub mod urdf;
pub mod values;

pub use model_file::{model_to_toml, parse_model_str, read_model_file, write_model_file};
pub use trajectory_csv::{
    TimeSeries, read_time_series_csv, read_trajectory_csv, write_trajectory_csv,
};
pub use urdf::{
    UrdfImport, UrdfOptions, model_to_urdf, parse_urdf_str, read_urdf, write_urdf_file,
};
pub use values::{
    JointQuantity, joint_dimension, parse_joint_rates, parse_joint_values, parse_joint_vector,
    parse_pose, parse_task_target, parse_vec3,
};

use crate::error::{Error, Result};
use std::path::Path;

/// Writes a file through `write` (given a buffered writer and the file's
/// name for errors) into a temporary file in the same directory, then moves
/// it to `path`. Refuses to replace an existing file unless `overwrite`
/// (without it, a file that appears meanwhile is not replaced either).
pub(crate) fn write_atomically(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&mut dyn std::io::Write, &str) -> Result<()>,
) -> Result<()> {
    let mut file = AtomicFile::create(path, overwrite)?;
    let shown = file.shown.clone();
    write(file.writer(), &shown)?;
    file.commit()
}

/// Writes `text` to `path` through a temporary file moved into place;
/// refuses to replace an existing file unless `overwrite`.
pub fn write_text_file(path: &Path, text: &str, overwrite: bool) -> Result<()> {
    write_atomically(path, overwrite, |w, name| {
        w.write_all(text.as_bytes()).map_err(|cause| Error::Io {
            path: name.to_string(),
            cause,
        })
    })
}

/// Writes `mesh` to `path` as binary STL ([`crate::geometry::stl_binary_bytes`]), through a
/// temporary file moved into place; refuses to replace an existing file
/// unless `overwrite`.
pub fn write_stl_binary(
    mesh: &crate::geometry::TriMesh,
    path: &Path,
    overwrite: bool,
) -> Result<()> {
    let bytes = crate::geometry::stl_binary_bytes(mesh);
    write_atomically(path, overwrite, |w, name| {
        w.write_all(&bytes).map_err(|cause| Error::Io {
            path: name.to_string(),
            cause,
        })
    })
}

/// The temporary files of the [`AtomicFile`]s being written.
static UNFINISHED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

fn unfinished() -> std::sync::MutexGuard<'static, Vec<std::path::PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary file of every output being written, for a program
/// about to exit on an interrupt (its destructors do not run then): the
/// files they would have replaced stay as they were.
pub fn remove_unfinished_outputs() {
    for tmp in unfinished().drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
}

/// A file written under a temporary name in its folder and moved to its
/// own by [`AtomicFile::commit`]; dropped uncommitted (an error, a panic),
/// the temporary file is removed and `path` is left as it was. While it is
/// written, [`remove_unfinished_outputs`] removes it too.
pub(crate) struct AtomicFile {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    /// `path` as the user gave it, for messages.
    pub(crate) shown: String,
    overwrite: bool,
    out: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Creates the temporary file for `path`. Refuses an existing `path`
    /// unless `overwrite`, and a folder always; names a missing folder.
    pub(crate) fn create(path: &Path, overwrite: bool) -> Result<Self> {
        let shown = path.display().to_string();
        let io_err = |cause| Error::Io {
            path: shown.clone(),
            cause,
        };
        // a folder is never replaced by a file, --force or not
        if path.is_dir() {
            return Err(io_err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "is a folder, not a file: give the output a file name",
            )));
        }
        if !overwrite && path.exists() {
            return Err(io_err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "the file exists and was left unchanged",
            )));
        }
        let file_name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or_else(|| Path::new("."));
        let tmp = dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
        unfinished().push(tmp.clone());
        // the temporary file is an implementation detail: name the target
        let file = std::fs::File::create(&tmp).map_err(|cause| {
            if cause.kind() == std::io::ErrorKind::NotFound && !dir.is_dir() {
                io_err(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("the folder {} does not exist", dir.display()),
                ))
            } else {
                io_err(cause)
            }
        });
        let file = match file {
            Ok(f) => f,
            Err(e) => {
                unfinished().retain(|p| *p != tmp);
                return Err(e);
            }
        };
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            shown,
            overwrite,
            out: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
        })
    }

    fn io_err(&self, cause: std::io::Error) -> Error {
        Error::Io {
            path: self.shown.clone(),
            cause,
        }
    }

    /// The buffered writer of the temporary file.
    pub(crate) fn writer(&mut self) -> &mut dyn std::io::Write {
        match &mut self.out {
            Some(w) => w,
            // `out` is taken only by `commit`, which consumes `self`
            None => unreachable!("AtomicFile::writer after commit"),
        }
    }

    /// Flushes the temporary file and moves it to `path` (without
    /// `overwrite`, never over a file that appeared meanwhile).
    pub(crate) fn commit(mut self) -> Result<()> {
        use std::io::Write as _;
        if let Some(mut w) = self.out.take() {
            w.flush().map_err(|e| self.io_err(e))?;
            w.into_inner().map_err(|e| self.io_err(e.into_error()))?;
        }
        let (tmp, path) = (&self.tmp, &self.path);
        let moved = if self.overwrite {
            std::fs::rename(tmp, path)
        } else {
            // a hard link does not replace a file that appeared meanwhile
            std::fs::hard_link(tmp, path).or_else(|e| match e.kind() {
                std::io::ErrorKind::AlreadyExists => Err(e),
                _ if !path.exists() => std::fs::rename(tmp, path),
                _ => Err(e),
            })
        };
        moved.map_err(|e| self.io_err(e))
        // the temporary name (a hard link's other name) goes in `drop`
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        drop(self.out.take());
        let _ = std::fs::remove_file(&self.tmp);
        let mut list = unfinished();
        if let Some(i) = list.iter().position(|p| *p == self.tmp) {
            list.swap_remove(i);
        }
    }
}
