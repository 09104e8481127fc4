//! A constant force P crossing an undamped simply supported beam: the
//! closed-form modal series (Frýba, "Vibration of solids and structures under
//! moving loads", §1.2), for 0 ≤ t ≤ L/v,
//!
//!   w(x,t) = Σₙ 2P/(mL) · [sin Ωₙt − (Ωₙ/ωₙ) sin ωₙt] / (ωₙ² − Ωₙ²) · sin(nπx/L),
//!
//! ωₙ = (nπ/L)²√(EI/m), Ωₙ = nπv/L, downward positive (vbi records up
//! positive). The beam is `configs/moving-force.toml`'s. Shared by
//! tests/all/moving_force.rs and implicit.rs.

use std::f64::consts::PI;

/// Span [m].
pub const L: f64 = 30.0;
/// Bending stiffness [N m²].
pub const EI: f64 = 2.5e10;
/// Mass per length [kg/m].
pub const M: f64 = 1.0e4;
/// The force [N].
pub const P: f64 = 1.0e5;

/// Midspan deflection at time t of a force at speed v, `terms` modes.
pub fn midspan(v: f64, t: f64, terms: usize) -> f64 {
    let x = 0.5 * L;
    (1..=terms)
        .map(|n| {
            let n = n as f64;
            let w = (n * PI / L).powi(2) * (EI / M).sqrt();
            let big = n * PI * v / L;
            let time_part = if (w - big).abs() < 1e-9 * w {
                // Resonance Ωₙ = ωₙ: the limit of the quotient.
                ((w * t).sin() / w - t * (w * t).cos()) / (2.0 * w)
            } else {
                ((big * t).sin() - big / w * (w * t).sin()) / (w * w - big * big)
            };
            2.0 * P / (M * L) * time_part * (n * PI * x / L).sin()
        })
        .sum()
}
