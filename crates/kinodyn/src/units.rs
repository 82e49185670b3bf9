//! Units at the edges (placeholder until the units module lands).
