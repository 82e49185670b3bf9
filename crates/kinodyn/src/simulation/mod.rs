//! Forward simulation (in progress).
