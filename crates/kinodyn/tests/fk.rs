//! FK tests.
