//! Model files (placeholder until the TOML reader lands).
