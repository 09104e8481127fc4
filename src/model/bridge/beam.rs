//! The 2-D Euler–Bernoulli beam bridge: Hermite cubic elements, consistent
//! mass, supports at the span ends, and the deck interpolation that turns a
//! contact position into a [`ShapeSample`].
//!
//! Each node carries two dofs, the vertical displacement `w` [m, up positive]
//! and the rotation `θ = ∂w/∂x` \[rad\]. Constrained dofs are removed; the rest
//! are numbered node by node (`w` before `θ`) and form the free-dof space on
//! which [`BeamModel::stiffness_and_mass`] assembles `K_b`, `M_b`
//! (docs/formulation.md, "Bridge"). This module knows nothing of modes (see
//! [`crate::model::modal`]) or vehicles.

use faer::linalg::solvers::{LltError, Solve};
use faer::{Mat, Side};
use serde::Deserialize;

use crate::model::deck::{LineSegment, ShapeSample};

/// Support condition at a station (a span end). In this 2-D bending model a
/// node has the dofs `w` and `θ` only, so `pinned` and `roller` are the same
/// constraint (`w = 0`); axial restraint does not exist here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Support {
    /// Hinge: `w = 0`, `θ` free.
    Pinned,
    /// Roller: `w = 0`, `θ` free (identical to `Pinned` in bending).
    Roller,
    /// Clamp: `w = 0` and `θ = 0`.
    Fixed,
    /// No support: `w` and `θ` free (a cantilever tip or an overhang end).
    Free,
}

impl Support {
    /// Whether the vertical displacement `w` is held at zero.
    pub fn fixes_w(self) -> bool {
        !matches!(self, Support::Free)
    }

    /// Whether the rotation `θ` is held at zero.
    pub fn fixes_theta(self) -> bool {
        matches!(self, Support::Fixed)
    }
}

/// One matrix entry (row, column, value) of a sparse assembly.
pub type Triplet = (usize, usize, f64);

/// Cross-section properties, constant along the beam.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamSection {
    /// Bending stiffness E I [N m²].
    pub ei: f64,
    /// Mass per unit length m = ρ A [kg/m].
    pub mass_per_length: f64,
}

/// Why a beam model could not be built or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeamError {
    /// The span list is empty.
    #[error("a beam needs at least one span")]
    NoSpans,
    /// A span length is not a positive finite number.
    #[error("span {index} has length {length} m; lengths must be positive and finite")]
    SpanLength {
        /// Zero-based span index.
        index: usize,
        /// The offending length \[m\].
        length: f64,
    },
    /// E I is not a positive finite number.
    #[error("bending stiffness EI = {ei} N m² must be positive and finite")]
    Stiffness {
        /// The offending E I [N m²].
        ei: f64,
    },
    /// m is not a positive finite number.
    #[error("mass per length m = {mass_per_length} kg/m must be positive and finite")]
    Mass {
        /// The offending m [kg/m].
        mass_per_length: f64,
    },
    /// Zero elements per span were asked for.
    #[error("at least one element per span is needed")]
    NoElements,
    /// The support list does not have one entry per station.
    #[error("{spans} span(s) have {expected} stations but {found} supports were given")]
    SupportCount {
        /// Number of spans.
        spans: usize,
        /// Number of stations, `spans + 1`.
        expected: usize,
        /// Number of supports given.
        found: usize,
    },
    /// The supports leave a rigid-body motion free, so `K_b` is singular.
    #[error(
        "the supports leave the beam a mechanism ({vertical} vertical support(s), \
         {clamped} clamp(s)): it needs two vertical supports or one fixed support"
    )]
    Mechanism {
        /// Stations with `w = 0`.
        vertical: usize,
        /// Stations with `θ = 0`.
        clamped: usize,
    },
    /// Every dof is constrained (e.g. one element between two clamps).
    #[error("every dof is constrained; use more elements per span")]
    NoFreeDofs,
    /// The Cholesky factorisation of `K_b` met a non-positive pivot.
    #[error("the stiffness matrix is not positive definite (pivot {pivot})")]
    NotPositiveDefinite {
        /// Index of the failing pivot (free-dof numbering).
        pivot: usize,
    },
    /// A probe position lies outside the beam `[0, L]`.
    #[error("probe at x = {x} m lies outside the beam [0, {length}] m")]
    ProbeOffBeam {
        /// The probe position \[m\].
        x: f64,
        /// The beam length L \[m\].
        length: f64,
    },
}

/// Dofs per node: `w`, `θ`.
const NODE_DOFS: usize = 2;

/// A continuous Euler–Bernoulli beam on point supports, discretised into
/// Hermite cubic elements (validated at construction; immutable after).
#[derive(Clone, Debug)]
pub struct BeamModel {
    section: BeamSection,
    spans: Vec<f64>,
    supports: Vec<Support>,
    /// Node positions x \[m\] from the left end, strictly increasing.
    node_x: Vec<f64>,
    /// Elements per metre of the whole beam: where [`Self::element_at`]
    /// looks first (the element of a uniform mesh).
    elements_per_metre: f64,
    /// Node dof `2 node + (0: w, 1: θ)` → free index, `None` when constrained.
    dof_map: Vec<Option<usize>>,
    free_dofs: usize,
}

impl BeamModel {
    /// Builds the beam: `spans` \[m\] left to right, each divided into
    /// `elements_per_span` equal Hermite elements, with one support per
    /// station (`spans.len() + 1` stations at the span ends).
    ///
    /// The free-dof stiffness is positive definite exactly when the supports
    /// remove both rigid-body motions of the connected beam (`w = a + b x`):
    /// two stations with `w = 0`, or one clamp. That is checked here, so
    /// later factorisations cannot meet a singular `K_b`.
    pub fn new(
        spans: &[f64],
        elements_per_span: usize,
        section: BeamSection,
        supports: &[Support],
    ) -> Result<Self, BeamError> {
        if spans.is_empty() {
            return Err(BeamError::NoSpans);
        }
        if let Some((index, &length)) = spans
            .iter()
            .enumerate()
            .find(|(_, l)| !(l.is_finite() && **l > 0.0))
        {
            return Err(BeamError::SpanLength { index, length });
        }
        if !(section.ei.is_finite() && section.ei > 0.0) {
            return Err(BeamError::Stiffness { ei: section.ei });
        }
        if !(section.mass_per_length.is_finite() && section.mass_per_length > 0.0) {
            return Err(BeamError::Mass {
                mass_per_length: section.mass_per_length,
            });
        }
        if elements_per_span == 0 {
            return Err(BeamError::NoElements);
        }
        if supports.len() != spans.len() + 1 {
            return Err(BeamError::SupportCount {
                spans: spans.len(),
                expected: spans.len() + 1,
                found: supports.len(),
            });
        }
        let vertical = supports.iter().filter(|s| s.fixes_w()).count();
        let clamped = supports.iter().filter(|s| s.fixes_theta()).count();
        if vertical < 2 && clamped == 0 {
            return Err(BeamError::Mechanism { vertical, clamped });
        }

        let node_count = spans.len() * elements_per_span + 1;
        let mut node_x = Vec::with_capacity(node_count);
        node_x.push(0.0);
        let mut span_start = 0.0;
        for &span in spans {
            for e in 1..=elements_per_span {
                // Position within the span computed from its start, not by
                // accumulating h, so station nodes land on the exact sums.
                node_x.push(span_start + span * e as f64 / elements_per_span as f64);
            }
            span_start += span;
        }

        let mut constrained = vec![(false, false); node_count];
        for (station, support) in supports.iter().enumerate() {
            constrained[station * elements_per_span] = (support.fixes_w(), support.fixes_theta());
        }
        let mut dof_map = Vec::with_capacity(node_count * NODE_DOFS);
        let mut free_dofs = 0;
        for &(fix_w, fix_theta) in &constrained {
            for fixed in [fix_w, fix_theta] {
                if fixed {
                    dof_map.push(None);
                } else {
                    dof_map.push(Some(free_dofs));
                    free_dofs += 1;
                }
            }
        }
        if free_dofs == 0 {
            return Err(BeamError::NoFreeDofs);
        }

        let length = node_x.last().copied().unwrap_or(0.0);
        let elements_per_metre = (node_x.len() - 1) as f64 / length;
        Ok(Self {
            section,
            spans: spans.to_vec(),
            supports: supports.to_vec(),
            node_x,
            elements_per_metre,
            dof_map,
            free_dofs,
        })
    }

    /// Total length L \[m\] (sum of the spans).
    pub fn length(&self) -> f64 {
        self.node_x.last().copied().unwrap_or(0.0)
    }

    /// Number of free (unconstrained) dofs N.
    pub fn free_dof_count(&self) -> usize {
        self.free_dofs
    }

    /// Node positions x \[m\] from the left end, strictly increasing.
    pub fn node_x(&self) -> &[f64] {
        &self.node_x
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.node_x.len() - 1
    }

    /// The cross-section.
    pub fn section(&self) -> BeamSection {
        self.section
    }

    /// Span lengths \[m\], left to right.
    pub fn spans(&self) -> &[f64] {
        &self.spans
    }

    /// Supports, one per station, left to right.
    pub fn supports(&self) -> &[Support] {
        &self.supports
    }

    /// Free index of node `node`'s vertical displacement `w`, `None` when
    /// supported (or when `node` does not exist).
    pub fn w_dof(&self, node: usize) -> Option<usize> {
        self.dof_map.get(NODE_DOFS * node).copied().flatten()
    }

    /// Free index of node `node`'s rotation `θ`, `None` when clamped (or
    /// when `node` does not exist).
    pub fn theta_dof(&self, node: usize) -> Option<usize> {
        self.dof_map.get(NODE_DOFS * node + 1).copied().flatten()
    }

    /// Dense `K_b` [N/m, N, N m] and consistent `M_b` [kg, kg m, kg m²] on the
    /// free dofs, assembled from the Hermite element matrices
    /// `K_e = EI/h³ [12 6h −12 6h; 6h 4h² −6h 2h²; …]`,
    /// `M_e = m h/420 [156 22h 54 −13h; …]`. Fine up to a few thousand dofs.
    pub fn stiffness_and_mass(&self) -> (Mat<f64>, Mat<f64>) {
        let n = self.free_dofs;
        let mut k = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        self.for_each_entry(|i, j, kv, mv| {
            k[(i, j)] += kv;
            m[(i, j)] += mv;
        });
        (k, m)
    }

    /// The same K_b and M_b as [`Triplet`]s (duplicates to be
    /// summed), for sparse storage of long beams.
    pub fn stiffness_and_mass_triplets(&self) -> (Vec<Triplet>, Vec<Triplet>) {
        let cap = 16 * self.element_count();
        let (mut k, mut m) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        self.for_each_entry(|i, j, kv, mv| {
            k.push((i, j, kv));
            m.push((i, j, mv));
        });
        (k, m)
    }

    /// Calls `f(i, j, K_e[a][b], M_e[a][b])` for every element entry on free dofs.
    fn for_each_entry(&self, mut f: impl FnMut(usize, usize, f64, f64)) {
        for e in 0..self.element_count() {
            let h = self.node_x[e + 1] - self.node_x[e];
            let ke = element_stiffness(self.section.ei, h);
            let me = element_mass(self.section.mass_per_length, h);
            let dofs = self.element_dofs(e);
            for (a, da) in dofs.iter().enumerate() {
                let Some(i) = *da else { continue };
                for (b, db) in dofs.iter().enumerate() {
                    let Some(j) = *db else { continue };
                    f(i, j, ke[a][b], me[a][b]);
                }
            }
        }
    }

    /// Fills `out` with the deck's vertical-displacement interpolation at
    /// `x` \[m\] from the left end: the element's free dofs with their Hermite
    /// values N_k and slopes ∂N_k/∂x (docs/formulation.md, "Contact vector").
    /// Returns `false` and leaves `out.len = 0` when `x` is off the beam
    /// (outside `[0, L]` or not finite). Allocates nothing.
    pub fn shape_at_into(&self, x: f64, out: &mut ShapeSample) -> bool {
        out.clear();
        let Some(e) = self.element_at(x) else {
            return false;
        };
        let x0 = self.node_x[e];
        let h = self.node_x[e + 1] - x0;
        let (n, dn) = hermite(((x - x0) / h).clamp(0.0, 1.0), h);
        for (a, dof) in self.element_dofs(e).iter().enumerate() {
            if let Some(d) = *dof {
                out.push(d, n[a], dn[a]);
            }
        }
        true
    }

    /// The element under `x` \[m\] as a [`LineSegment`] (its Hermite cubics
    /// in ξ); `false` with `out.len = 0` off the beam. Allocates nothing.
    pub fn line_segment_into(&self, x: f64, out: &mut LineSegment) -> bool {
        out.len = 0;
        let Some(e) = self.element_at(x) else {
            return false;
        };
        out.x0 = self.node_x[e];
        out.h = self.node_x[e + 1] - out.x0;
        let coef = super::hermite::hermite_coefficients(out.h);
        for (a, dof) in self.element_dofs(e).iter().enumerate() {
            if let Some(d) = *dof {
                out.push(d, coef[a]);
            }
        }
        true
    }

    /// The static influence line of the vertical deflection at `x_probe` \[m\]:
    /// solves `K_b u = N(x_probe)` once (Cholesky), so that by Maxwell–Betti
    /// reciprocity `w(x_probe) = −N(x_load)ᵀ u` for a unit downward force at
    /// any `x_load`.
    pub fn static_influence(&self, x_probe: f64) -> Result<StaticInfluence, BeamError> {
        let mut sample = ShapeSample::EMPTY;
        if !self.shape_at_into(x_probe, &mut sample) {
            return Err(BeamError::ProbeOffBeam {
                x: x_probe,
                length: self.length(),
            });
        }
        let (k, _) = self.stiffness_and_mass();
        let llt = k
            .llt(Side::Lower)
            .map_err(
                |LltError::NonPositivePivot { index }| BeamError::NotPositiveDefinite {
                    pivot: index,
                },
            )?;
        let mut rhs = Mat::<f64>::zeros(self.free_dofs, 1);
        for k in 0..sample.len {
            rhs[(sample.dof[k], 0)] += sample.n[k];
        }
        llt.solve_in_place(rhs.as_mut());
        let u: Vec<f64> = (0..self.free_dofs).map(|i| rhs[(i, 0)]).collect();
        // Downward force: load vector −N(x_load), so by reciprocity
        // w_probe = −N(x_load)ᵀ u: minus the element's Hermite cubics
        // weighted by u at its dofs.
        let per_element = (0..self.element_count())
            .map(|e| {
                let row = self
                    .element_dofs(e)
                    .map(|d: Option<usize>| d.map_or(0.0, |d| u[d]));
                let (x0, h) = (self.node_x[e], self.node_x[e + 1] - self.node_x[e]);
                let shapes = super::hermite::hermite_coefficients(h);
                let mut c = [0.0; 4];
                for (p, cp) in c.iter_mut().enumerate() {
                    *cp = -(0..4).map(|a| row[a] * shapes[a][p]).sum::<f64>();
                }
                ElementCubic {
                    x0,
                    inv_h: 1.0 / h,
                    c,
                }
            })
            .collect();
        Ok(StaticInfluence {
            x_probe,
            u,
            per_element,
        })
    }

    /// The element containing `x`, by binary search on the node positions;
    /// `None` off the beam. At an interior node the element to its left
    /// (or the first element at x = 0) is returned.
    fn element_at(&self, x: f64) -> Option<usize> {
        let length = self.length();
        if !(0.0..=length).contains(&x) {
            return None;
        }
        // The element that ends at the first node with node_x >= x. Try the
        // element a uniform mesh would put x in first (exact for equal
        // elements, and every contact step asks again), then search.
        let ne = self.element_count();
        let node = &self.node_x;
        let guess = ((x * self.elements_per_metre) as usize).min(ne - 1);
        if (guess == 0 || node[guess] < x) && x <= node[guess + 1] {
            return Some(guess);
        }
        let right = node.partition_point(|&xn| xn < x);
        Some(right.saturating_sub(1).min(ne - 1))
    }

    /// The free indices of element `e`'s dofs `(w1, θ1, w2, θ2)`.
    fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        let base = NODE_DOFS * e;
        [
            self.dof_map[base],
            self.dof_map[base + 1],
            self.dof_map[base + 2],
            self.dof_map[base + 3],
        ]
    }
}

/// The static influence line of one probe point, from
/// [`BeamModel::static_influence`].
#[derive(Clone, Debug)]
pub struct StaticInfluence {
    x_probe: f64,
    /// `u = K_b⁻¹ N(x_probe)` on the free dofs [m/N].
    u: Vec<f64>,
    /// Per element: the influence line on it as a cubic in ξ = (x − x₀)/h,
    /// from `u` at its dofs `(w1, θ1, w2, θ2)` (0 at a fixed dof) and the
    /// Hermite shapes, for [`Self::deflection_at`].
    per_element: Vec<ElementCubic>,
}

/// The influence line on one element: w(ξ) = c₀ + ξ(c₁ + ξ(c₂ + ξ c₃)) at
/// ξ = (x − x₀)/h.
#[derive(Clone, Copy, Debug)]
struct ElementCubic {
    x0: f64,
    inv_h: f64,
    c: [f64; 4],
}

impl StaticInfluence {
    /// The probe position \[m\].
    pub fn x_probe(&self) -> f64 {
        self.x_probe
    }

    /// Vertical deflection at the probe [m, up positive] caused by a unit
    /// downward force [1 N] at `x_load` \[m\] (negative for a simple beam);
    /// zero when `x_load` is off the beam. `beam` must be the model this
    /// influence line was computed from. Allocates nothing.
    pub fn deflection_at(&self, beam: &BeamModel, x_load: f64) -> f64 {
        let Some(e) = beam.element_at(x_load) else {
            return 0.0;
        };
        debug_assert_eq!(self.u.len(), beam.free_dof_count());
        let Some(cubic) = self.per_element.get(e) else {
            return 0.0;
        };
        let xi = ((x_load - cubic.x0) * cubic.inv_h).clamp(0.0, 1.0);
        let [c0, c1, c2, c3] = cubic.c;
        c0 + xi * (c1 + xi * (c2 + xi * c3))
    }
}

/// Hermite cubic shape functions at ξ = (x − x₁)/h ∈ [0, 1] for the dofs
/// `(w1, θ1, w2, θ2)`: values N and slopes ∂N/∂x = (1/h) ∂N/∂ξ.
fn hermite(xi: f64, h: f64) -> ([f64; 4], [f64; 4]) {
    let (n, dn, _) = super::hermite::hermite_1d(xi, h);
    (n, dn)
}

/// Euler–Bernoulli element stiffness for dofs `(w1, θ1, w2, θ2)`, length h \[m\].
fn element_stiffness(ei: f64, h: f64) -> [[f64; 4]; 4] {
    let c = ei / (h * h * h);
    let h2 = h * h;
    [
        [12.0 * c, 6.0 * h * c, -12.0 * c, 6.0 * h * c],
        [6.0 * h * c, 4.0 * h2 * c, -6.0 * h * c, 2.0 * h2 * c],
        [-12.0 * c, -6.0 * h * c, 12.0 * c, -6.0 * h * c],
        [6.0 * h * c, 2.0 * h2 * c, -6.0 * h * c, 4.0 * h2 * c],
    ]
}

/// Consistent (Hermite) element mass for dofs `(w1, θ1, w2, θ2)`.
fn element_mass(mass_per_length: f64, h: f64) -> [[f64; 4]; 4] {
    let c = mass_per_length * h / 420.0;
    let h2 = h * h;
    [
        [156.0 * c, 22.0 * h * c, 54.0 * c, -13.0 * h * c],
        [22.0 * h * c, 4.0 * h2 * c, 13.0 * h * c, -3.0 * h2 * c],
        [54.0 * c, 13.0 * h * c, 156.0 * c, -22.0 * h * c],
        [-13.0 * h * c, -3.0 * h2 * c, -22.0 * h * c, 4.0 * h2 * c],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    const SECTION: BeamSection = BeamSection {
        ei: 2.0e3,
        mass_per_length: 10.0,
    };

    #[test]
    fn hermite_slopes_are_derivatives_of_values() {
        // Central difference of N vs dN/dx: cubic, so the O(δ²) error is
        // δ² N'''/6 ≈ 1e-10 for δ = 1e-5; 1e-8 leaves margin for rounding.
        let h = 0.7;
        let d = 1e-5;
        for &xi in &[0.1, 0.35, 0.5, 0.9] {
            let (_, dn) = hermite(xi, h);
            let (np, _) = hermite(xi + d / h, h);
            let (nm, _) = hermite(xi - d / h, h);
            for a in 0..4 {
                let fd = (np[a] - nm[a]) / (2.0 * d);
                assert!(
                    (fd - dn[a]).abs() < 1e-8,
                    "dof {a} at ξ = {xi}: {fd} vs {}",
                    dn[a]
                );
            }
        }
    }

    #[test]
    fn hermite_partition_of_rigid_motions() {
        // w = a + b x must be interpolated exactly: Σ N_w = 1 and
        // x₁ + h ξ = x₁ (N1 + N3) + h N3 + N2 + N4 (θ = 1), to rounding.
        let h = 1.3;
        for &xi in &[0.0, 0.2, 0.5, 0.77, 1.0] {
            let (n, dn) = hermite(xi, h);
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
            assert!((dn[0] + dn[2]).abs() < 1e-13);
            assert!((n[1] + n[3] + h * n[2] - h * xi).abs() < 1e-14);
            assert!((dn[1] + dn[3] + h * dn[2] - 1.0).abs() < 1e-13);
        }
    }

    #[test]
    fn validation_errors_are_structured() {
        let ss = [Support::Pinned, Support::Roller];
        assert_eq!(
            BeamModel::new(&[], 4, SECTION, &[Support::Pinned]).err(),
            Some(BeamError::NoSpans)
        );
        assert_eq!(
            BeamModel::new(&[-1.0], 4, SECTION, &ss).err(),
            Some(BeamError::SpanLength {
                index: 0,
                length: -1.0
            })
        );
        assert_eq!(
            BeamModel::new(&[1.0], 0, SECTION, &ss).err(),
            Some(BeamError::NoElements)
        );
        assert_eq!(
            BeamModel::new(&[1.0, 2.0], 2, SECTION, &ss).err(),
            Some(BeamError::SupportCount {
                spans: 2,
                expected: 3,
                found: 2
            })
        );
        let bad_ei = BeamSection { ei: 0.0, ..SECTION };
        assert_eq!(
            BeamModel::new(&[1.0], 2, bad_ei, &ss).err(),
            Some(BeamError::Stiffness { ei: 0.0 })
        );
        let bad_m = BeamSection {
            mass_per_length: f64::NAN,
            ..SECTION
        };
        assert!(matches!(
            BeamModel::new(&[1.0], 2, bad_m, &ss),
            Err(BeamError::Mass { .. })
        ));
        assert_eq!(
            BeamModel::new(&[1.0], 4, SECTION, &[Support::Roller, Support::Free]).err(),
            Some(BeamError::Mechanism {
                vertical: 1,
                clamped: 0
            })
        );
        assert_eq!(
            BeamModel::new(
                &[1.0, 1.0],
                4,
                SECTION,
                &[Support::Free, Support::Pinned, Support::Free]
            )
            .err(),
            Some(BeamError::Mechanism {
                vertical: 1,
                clamped: 0
            })
        );
        assert_eq!(
            BeamModel::new(&[1.0], 1, SECTION, &[Support::Fixed, Support::Fixed]).err(),
            Some(BeamError::NoFreeDofs)
        );
    }

    #[test]
    fn dof_numbering_skips_constrained_dofs() {
        let beam = BeamModel::new(
            &[1.0, 2.0],
            2,
            SECTION,
            &[Support::Fixed, Support::Pinned, Support::Free],
        )
        .unwrap();
        // 5 nodes × 2 dofs − 2 (clamp) − 1 (pin) = 7.
        assert_eq!(beam.free_dof_count(), 7);
        assert_eq!(beam.node_x(), &[0.0, 0.5, 1.0, 2.0, 3.0]);
        assert_eq!((beam.w_dof(0), beam.theta_dof(0)), (None, None));
        assert_eq!((beam.w_dof(1), beam.theta_dof(1)), (Some(0), Some(1)));
        assert_eq!((beam.w_dof(2), beam.theta_dof(2)), (None, Some(2)));
        assert_eq!((beam.w_dof(4), beam.theta_dof(4)), (Some(5), Some(6)));
        assert_eq!(beam.w_dof(5), None);
    }

    #[test]
    fn element_lookup_by_binary_search() {
        let beam = BeamModel::new(&[1.0], 4, SECTION, &[Support::Pinned, Support::Roller]).unwrap();
        assert_eq!(beam.element_at(0.0), Some(0));
        assert_eq!(beam.element_at(0.1), Some(0));
        assert_eq!(beam.element_at(0.25), Some(0));
        assert_eq!(beam.element_at(0.26), Some(1));
        assert_eq!(beam.element_at(1.0), Some(3));
        assert_eq!(beam.element_at(-1e-12), None);
        assert_eq!(beam.element_at(1.0 + 1e-12), None);
        assert_eq!(beam.element_at(f64::NAN), None);
    }
}
