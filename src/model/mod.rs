//! The physical model: bridge finite elements, modal basis, vehicles, roughness.

pub mod beam;
pub mod roughness;
