//! The physical model of a config: the whole config checked first (the
//! model's memory estimate included), then the bridge of its kind, then the
//! named `[[probes]]`.

use super::build::Model;
use super::load::{ConfigError, LoadedConfig};

/// Builds the physical model of a loaded config, with its `[[probes]]`.
/// The whole config is checked first, the model's memory estimate included
/// ([`super::validate`]).
pub fn build_model(cfg: &LoadedConfig) -> Result<Model, ConfigError> {
    super::validate::validate(cfg, super::validate::memory_limit())?;
    let mut model = super::bridge::build_bridge_model(cfg)?;
    model.probes = super::probes::point_probes(cfg, &model.problem)?;
    Ok(model)
}
