//! `[bridge.damping]`: the modal damping of the kept modes and the damping
//! of the full FE model, shared by every bridge kind.

use super::build::check_non_negative;
use super::load::{ConfigError, LoadedConfig};
use super::schema::*;
use crate::model::bridge::fe_matrices::FullDamping;
use crate::model::modal::{ModalBasis, RayleighDamping};

/// The modal damping 2ξ_jω_j of the kept modes and the damping the full FE
/// model (`uncoupled-full`) uses: Rayleigh C = a0 M + a1 K when Rayleigh pairs
/// are given, else the modal damping matrix of the kept modes (see [`FullDamping`]).
pub(super) fn modal_damping(
    cfg: &LoadedConfig,
    damping: Option<&DampingConfig>,
    modal: &ModalBasis,
) -> Result<(Vec<f64>, FullDamping), ConfigError> {
    let omega = modal.omega();
    let Some(d) = damping else {
        return Ok((vec![0.0; omega.len()], FullDamping::None));
    };
    match (d.ratio, d.modes, d.ratios) {
        (Some(xi), None, None) => {
            check_non_negative(cfg, "bridge.damping.ratio", xi)?;
            let two_xi_omega: Vec<f64> = omega.iter().map(|w| 2.0 * xi * w).collect();
            let fe = if xi > 0.0 {
                FullDamping::KeptModes
            } else {
                FullDamping::None
            };
            Ok((two_xi_omega, fe))
        }
        (None, Some([i, j]), Some([xi_i, xi_j])) => {
            for (key, mode) in [("bridge.damping.modes", i), ("bridge.damping.modes", j)] {
                if mode == 0 || mode > omega.len() {
                    return Err(cfg.key_error(
                        key,
                        format!("mode {mode} is not among the {} kept modes (1-based)", omega.len()),
                    ));
                }
            }
            check_non_negative(cfg, "bridge.damping.ratios", xi_i)?;
            check_non_negative(cfg, "bridge.damping.ratios", xi_j)?;
            let ray = RayleighDamping::from_two_modes(omega[i - 1], xi_i, omega[j - 1], xi_j)
                .map_err(|e| cfg.key_error("bridge.damping", e.to_string()))?;
            let mut out = vec![0.0; omega.len()];
            ray.modal_damping_into(omega, &mut out);
            if out.iter().any(|c| *c < 0.0) {
                return Err(cfg.key_error(
                    "bridge.damping.ratios",
                    "these Rayleigh ratios give negative damping on a kept mode; choose closer ratios",
                ));
            }
            Ok((
                out,
                FullDamping::Rayleigh {
                    a0: ray.a0,
                    a1: ray.a1,
                },
            ))
        }
        _ => Err(cfg.key_error(
            "bridge.damping",
            "give either `ratio = ξ` for all modes, or `modes = [i, j]` with `ratios = [ξi, ξj]` (Rayleigh)",
        )),
    }
}
