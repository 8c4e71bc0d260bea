//! What the reload benchmarks share.

#[path = "../../tests/support/scratch.rs"]
mod scratch;
pub use scratch::copy_dir;

/// A count from the environment (`RELOAD_SAVES`, `SOAK_SAVES`), else `default`.
pub fn env_count(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}
