//! vbi's fuzz targets as a library for the AFL++ binaries (`src/bin/`).

#[path = "targets.rs"]
mod targets;

pub use targets::*;
