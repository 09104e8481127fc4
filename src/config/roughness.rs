//! `[roughness]`: the deck's road profile (ISO 8608 class or PSD), its
//! tracks, generated over the length every wheel covers.

use super::build::check_non_negative;
use super::load::{ConfigError, LoadedConfig};
use crate::model::road_grids::RoadGrids;
use crate::model::roughness::{RoughnessProfile, RoughnessSpec, Tracks};
use crate::solver::problem::Problem;

pub(super) fn roughness(
    cfg: &LoadedConfig,
    problem: &Problem,
    crossing_time: f64,
    deck: (f64, f64),
) -> Result<RoughnessProfile, ConfigError> {
    roughness_in(cfg, problem, crossing_time, deck, None)
}

/// [`roughness`] with its grids taken from `grids` when given (runs of a
/// parameter study that share a road realisation).
pub(super) fn roughness_in(
    cfg: &LoadedConfig,
    problem: &Problem,
    crossing_time: f64,
    deck: (f64, f64),
    grids: Option<&RoadGrids>,
) -> Result<RoughnessProfile, ConfigError> {
    let Some((spec, tracks)) = roughness_spec(cfg)? else {
        return Ok(RoughnessProfile::flat());
    };
    let tail = cfg.config.solver.tail.max(0.0);
    let t_end = crossing_time + tail;
    let (mut lo, mut hi) = deck;
    for run in &problem.traffic {
        for i in 0..run.vehicle.contacts.len() {
            for t in [0.0, t_end] {
                let x = run.contact_x(i, t);
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    }
    RoughnessProfile::generate_tracks_in(&spec, tracks, lo, hi, 2.0 * (deck.1 - deck.0), grids)
        .map_err(|e| cfg.key_error("roughness", e.to_string()))
}

/// The `[roughness]` table's spectrum and tracks, checked (`None`: a smooth deck).
pub(super) fn roughness_spec(
    cfg: &LoadedConfig,
) -> Result<Option<(RoughnessSpec, Tracks)>, ConfigError> {
    let Some(table) = &cfg.config.roughness else {
        return Ok(None);
    };
    // `tracks` is the road's, not the spectrum's: split off before the spec.
    let mut table = table.clone();
    let length = table.remove("coherence_length");
    let tracks = match table.remove("tracks") {
        None => Tracks::Same,
        Some(v) => match v.as_str() {
            Some("same") => Tracks::Same,
            Some("independent") => Tracks::Independent,
            Some("coherent") => {
                let Some(length) = length
                    .as_ref()
                    .and_then(|l| l.as_float().or_else(|| l.as_integer().map(|i| i as f64)))
                else {
                    return Err(cfg.key_error(
                        "roughness.coherence_length",
                        "tracks = \"coherent\" needs coherence_length = λ_c [m] \
                         (γ(n) = exp(−n λ_c)), e.g. 2.0",
                    ));
                };
                check_non_negative(cfg, "roughness.coherence_length", length)?;
                Tracks::Coherent { length }
            }
            _ => {
                return Err(cfg.key_error(
                    "roughness.tracks",
                    format!(
                        "{v} is not a track mode: use \"same\", \"independent\" or \"coherent\""
                    ),
                ))
            }
        },
    };
    if length.is_some() && !matches!(tracks, Tracks::Coherent { .. }) {
        return Err(cfg.key_error(
            "roughness.coherence_length",
            "only used with tracks = \"coherent\"",
        ));
    }
    let spec: RoughnessSpec = cfg.parse_table("roughness", table)?;
    spec.validate()
        .map_err(|e| cfg.key_error("roughness", e.to_string()))?;
    Ok(Some((spec, tracks)))
}
