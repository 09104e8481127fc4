//! Configuration: TOML files (unknown keys denied) with `--set` overrides,
//! turned into a validated [`build::Scenario`].
//!
//! One file per concept: the bridge kinds (`bridge` dispatches to its
//! `beam`, [`bridge::plate`] and [`bridge::fem`], mirroring `model::bridge`),
//! `damping`, `vehicles`, `roughness`, `time_step`, `probes`, and
//! `assemble`, the one tail every bridge kind ends in (traffic → problem →
//! roughness → probe).

mod assemble;
pub mod bridge;
pub mod build;
mod damping;
pub mod load;
mod probes;
pub mod reuse;
mod roughness;
pub mod schema;
mod time_step;
pub mod traffic;
pub mod validate;
mod vehicles;

pub use bridge::build_model;
pub use build::{Model, Scenario};
pub use load::{load, ConfigError, LoadedConfig};
pub use time_step::build_scenario;
