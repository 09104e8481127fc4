//! Config → the probes of a model: the named point probes of `[[probes]]`
//! (names checked non-empty and unique, points checked on the deck) and the
//! midspan probe every model has, shared by plain and traffic assembly. ψ
//! is computed once from the deck's own interpolation and the modal basis.
//! Works for every deck the [`Problem`] carries (beam, plate, multi-span),
//! since it only asks the [`Deck`] trait.
//!
//! [`Deck`]: crate::model::deck::Deck

use super::load::{ConfigError, LoadedConfig};
use crate::model::deck::ShapeSample;
use crate::solver::probe::{InfluenceFn, MidspanProbe, PointProbe};
use crate::solver::problem::Problem;

/// The probes of `cfg` on `problem`'s deck, in config order.
pub(super) fn point_probes(
    cfg: &LoadedConfig,
    problem: &Problem,
) -> Result<Vec<PointProbe>, ConfigError> {
    let r = problem.mode_count();
    let (x0, x1) = problem.deck.x_range();
    let mut out: Vec<PointProbe> = Vec::with_capacity(cfg.config.probes.len());
    let mut shape = ShapeSample::EMPTY;
    for (i, p) in cfg.config.probes.iter().enumerate() {
        let key = |k: &str| format!("probes.{i}.{k}");
        if p.name.trim().is_empty() {
            return Err(cfg.key_error(&key("name"), "give the probe a non-empty name"));
        }
        if let Some(j) = out.iter().position(|q| q.name == p.name) {
            return Err(cfg.key_error(
                &key("name"),
                format!(
                    "probe name `{}` is already used by probes.{j}: names must be unique",
                    p.name
                ),
            ));
        }
        if !(p.x.is_finite() && (x0..=x1).contains(&p.x)) {
            return Err(cfg.key_error(
                &key("x"),
                format!("{} m is off the deck: choose x in [{x0}, {x1}] m", p.x),
            ));
        }
        if !p.y.is_finite() || !problem.deck.shape_at_into(p.x, p.y, &mut shape) {
            return Err(cfg.key_error(
                &key("y"),
                format!(
                    "({}, {}) m is off the deck: move y towards the centre line",
                    p.x, p.y
                ),
            ));
        }
        let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
        problem
            .modal
            .contact_vector_into(&shape, &mut psi, &mut dpsi);
        out.push(PointProbe {
            name: p.name.clone(),
            x: p.x,
            y: p.y,
            psi,
        });
    }
    Ok(out)
}

/// The probe at (x, y) of `problem`'s deck: its modal contact vector, the
/// static influence line and the static wheel loads of `problem`'s vehicles.
pub(super) fn midspan_probe(
    problem: &Problem,
    x: f64,
    y: f64,
    influence: InfluenceFn,
) -> MidspanProbe {
    let r = problem.mode_count();
    let mut shape = ShapeSample::EMPTY;
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    problem.deck.shape_at_into(x, y, &mut shape);
    problem
        .modal
        .contact_vector_into(&shape, &mut psi, &mut dpsi);
    MidspanProbe {
        x,
        y,
        psi,
        influence,
        static_loads: problem.static_wheel_loads(),
    }
}
