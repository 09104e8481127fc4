//! The bridge kind of a config (`bridge.type`): one builder per kind, each
//! ending in `assemble`, then the named `[[probes]]`. The files mirror
//! `model::bridge`.

mod beam;
pub mod fem;
pub mod plate;

use crate::config::build::Model;
use crate::config::load::{ConfigError, LoadedConfig};

/// Builds the physical model of a loaded config, with its `[[probes]]`.
/// The whole config is checked first, the model's memory estimate included
/// ([`crate::config::validate`]).
pub fn build_model(cfg: &LoadedConfig) -> Result<Model, ConfigError> {
    crate::config::validate::validate(cfg, crate::config::validate::memory_limit())?;
    let mut model = build_bridge_model(cfg)?;
    model.probes = crate::config::probes::point_probes(cfg, &model.problem)?;
    Ok(model)
}

/// The model of the bridge `type` (probes not yet attached).
fn build_bridge_model(cfg: &LoadedConfig) -> Result<Model, ConfigError> {
    let kind = cfg
        .config
        .bridge
        .get("type")
        .map_or(Some("beam"), |v| v.as_str());
    match kind {
        Some("beam") => beam::build_beam_model(cfg),
        Some("plate") => plate::build_plate_model(cfg),
        Some(k @ ("shell" | "girder" | "mesh")) => fem::build_fem_model(cfg, k),
        _ => Err(cfg.key_error(
            "bridge.type",
            format!(
                "unknown bridge type {}; the available types are `beam`, `plate`, `shell`, `girder` and `mesh`",
                kind.map_or_else(|| "(not a string)".into(), |k| format!("`{k}`"))
            ),
        )),
    }
}
