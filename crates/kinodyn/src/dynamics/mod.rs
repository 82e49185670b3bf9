//! Rigid-body dynamics (in progress).
