//! Inverse kinematics (placeholder until the solvers land).
