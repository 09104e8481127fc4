//! The plate as a [`Deck`]: the element under a point (x, y) from the
//! uniform grid in O(1) (two divisions, no search, no allocation), that
//! element's own BFS shape functions for ψ and ∂ψ/∂x (docs/formulation.md, "Contact vector", paper eq. 12),
//! and the full-stiffness static influence of a probe point (Maxwell–Betti),
//! the reference of the impact factor.

use faer::linalg::solvers::{LltError, Solve};
use faer::{Mat, Side};

use super::element::{hermite_1d, split, ELEMENT_DOFS};
use super::{PlateError, PlateModel};
use crate::model::deck::{Deck, LineSegment, ShapeSample};

impl PlateModel {
    /// The element (ex, ey) containing (x, y) and the local coordinates
    /// (ξ, η) ∈ [0, 1]² there; `None` off the deck or for non-finite input.
    /// On an interior element edge the element with the lower index is taken
    /// (any choice is right: the interpolation is C¹).
    pub fn locate(&self, x: f64, y: f64) -> Option<(usize, usize, f64, f64)> {
        let (_, ny) = self.elements();
        let half = 0.5 * self.width();
        if !(-half..=half).contains(&y) {
            return None;
        }
        // The span in O(1) (a pier belongs to the span on its left), then
        // the column within it by one division.
        let span = &self.spans()[self.span_index().find(x)?];
        let el = span.element;
        let (sx, sy) = ((x - span.start) / el.hx, (y + half) / el.hy);
        // ceil − 1 puts a point on an interior edge in the lower element;
        // the clamps take the span's own ends into its first/last one.
        let ex = ceil_index(sx).saturating_sub(1).min(span.columns - 1);
        let ey = ceil_index(sy).saturating_sub(1).min(ny - 1);
        let xi = (sx - ex as f64).clamp(0.0, 1.0);
        let eta = (sy - ey as f64).clamp(0.0, 1.0);
        Some((span.first_column + ex, ey, xi, eta))
    }

    /// The element (of its span) of element column `ex`.
    fn element_of_column(&self, ex: usize) -> crate::model::bridge::plate::BfsElement {
        let spans = self.spans();
        if let [only] = spans {
            return only.element;
        }
        let k = spans
            .partition_point(|s| s.first_column + s.columns <= ex)
            .min(spans.len() - 1);
        spans[k].element
    }

    /// Fills `out` with the vertical-displacement interpolation at (x, y)
    /// \[m\]: the free dofs of the element there with their BFS values N_k and
    /// slopes ∂N_k/∂x. Returns `false` with `out.len = 0` off the deck.
    /// Allocates nothing.
    pub fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        out.clear();
        let Some((ex, ey, xi, eta)) = self.locate(x, y) else {
            return false;
        };
        let (n, dn_dx) = self.element_of_column(ex).shape(xi, eta);
        let dofs = self.element_dofs(ex, ey);
        for k in 0..ELEMENT_DOFS {
            if let Some(d) = dofs[k] {
                out.push(d, n[k], dn_dx[k]);
            }
        }
        true
    }

    /// The element under (x, y) \[m\] as a [`LineSegment`]: its BFS shape
    /// functions on the line through y as cubics along x. `false` with
    /// `out.len = 0` off the deck. Allocates nothing.
    pub fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> bool {
        out.len = 0;
        let Some((ex, ey, _, eta)) = self.locate(x, y) else {
            return false;
        };
        let spans = self.spans();
        let k = spans
            .partition_point(|s| s.first_column + s.columns <= ex)
            .min(spans.len() - 1);
        let span = &spans[k];
        let el = span.element;
        out.x0 = span.start + (ex - span.first_column) as f64 * el.hx;
        out.h = el.hx;
        let coef = el.line_coefficients(eta);
        let dofs = self.element_dofs(ex, ey);
        for (dof, c) in dofs.iter().zip(&coef) {
            if let Some(d) = *dof {
                out.push(d, *c);
            }
        }
        true
    }

    /// The static influence surface of the deflection at (x_probe, y_probe):
    /// one Cholesky solve `K_b u = N(probe)` on the full free-dof stiffness,
    /// so that by Maxwell–Betti reciprocity `w(probe) = −N(load)ᵀ u` for a
    /// unit downward force anywhere on the deck.
    pub fn static_influence(&self, x: f64, y: f64) -> Result<PlateInfluence, PlateError> {
        let mut sample = ShapeSample::EMPTY;
        if !self.shape_at_into(x, y, &mut sample) {
            return Err(PlateError::ProbeOffDeck {
                x,
                y,
                length: self.length(),
                half_width: 0.5 * self.width(),
            });
        }
        let (k, _) = self.stiffness_and_mass();
        let llt =
            k.llt(Side::Lower)
                .map_err(|LltError::NonPositivePivot { index }| {
                    PlateError::NotPositiveDefinite { pivot: index }
                })?;
        let n = self.free_dof_count();
        let mut rhs = Mat::<f64>::zeros(n, 1);
        for k in 0..sample.len {
            rhs[(sample.dof[k], 0)] += sample.n[k];
        }
        llt.solve_in_place(rhs.as_mut());
        let u: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        let (nx, ny) = self.elements();
        let mut per_element = Vec::with_capacity(nx * ny);
        for ex in 0..nx {
            for ey in 0..ny {
                // Row in tensor order: entry 4a + b holds the dof whose
                // shape function is H_a(ξ) H_b(η).
                let dofs = self.element_dofs(ex, ey);
                let mut row = [0.0; ELEMENT_DOFS];
                for (k, dof) in dofs.iter().enumerate() {
                    let (a, b) = split(k);
                    row[4 * a + b] = dof.map_or(0.0, |d| u[d]);
                }
                per_element.push(row);
            }
        }
        Ok(PlateInfluence {
            x,
            y,
            u,
            per_element,
        })
    }
}

impl Deck for PlateModel {
    fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        PlateModel::shape_at_into(self, x, y, out)
    }
    fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> Option<bool> {
        Some(PlateModel::line_segment_into(self, x, y, out))
    }
    fn x_range(&self) -> (f64, f64) {
        (0.0, self.length())
    }
    fn y_range(&self) -> Option<(f64, f64)> {
        Some((-0.5 * self.width(), 0.5 * self.width()))
    }
}

/// The static influence surface of one probe point, from
/// [`PlateModel::static_influence`].
#[derive(Clone, Debug)]
pub struct PlateInfluence {
    x: f64,
    y: f64,
    /// `u = K_b⁻¹ N(probe)` on the free dofs [m/N].
    u: Vec<f64>,
    /// `u` at each element's 16 dofs (0 at a fixed dof) in tensor order
    /// (4a + b for H_a(ξ) H_b(η)), element (ex, ey) at `ex · ny + ey`: one
    /// contiguous row per element.
    per_element: Vec<[f64; ELEMENT_DOFS]>,
}

impl PlateInfluence {
    /// The probe point (x, y) \[m\].
    pub fn probe(&self) -> (f64, f64) {
        (self.x, self.y)
    }

    /// Deflection at the probe [m, up positive] caused by a unit downward
    /// force [1 N] at (x, y) \[m\]; zero off the deck. `plate` must be the
    /// model this surface was computed from. Allocates nothing.
    pub fn deflection_at(&self, plate: &PlateModel, x: f64, y: f64) -> f64 {
        let Some((ex, ey, xi, eta)) = plate.locate(x, y) else {
            return 0.0;
        };
        debug_assert_eq!(self.u.len(), plate.free_dof_count());
        let el = plate.element_of_column(ex);
        let (nx, _, _) = hermite_1d(xi, el.hx);
        let (ny, _, _) = hermite_1d(eta, el.hy);
        let Some(row) = self.per_element.get(ex * plate.elements().1 + ey) else {
            return 0.0;
        };
        // w = Σ_a H_a(ξ) Σ_b H_b(η) u_ab: 4 + 16 products, not 16 + 16.
        let mut w = 0.0;
        for (a, h) in nx.iter().enumerate() {
            let r = &row[4 * a..4 * a + 4];
            w += h * (ny[0] * r[0] + ny[1] * r[1] + ny[2] * r[2] + ny[3] * r[3]);
        }
        -w
    }
}

/// `s.ceil() as usize` without the libm call that `ceil` is on baseline
/// x86-64 (no SSE4.1 `roundsd`): the probe locates every contact on every
/// step. Equal for every s, including negative values and NaN (both 0).
#[inline]
fn ceil_index(s: f64) -> usize {
    let t = s as usize;
    if (t as f64) < s {
        t + 1
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::ceil_index;

    /// `ceil_index` is `ceil() as usize` on element edges, inside elements,
    /// near the float limits of an index, below zero and for NaN.
    #[test]
    fn ceil_index_matches_the_libm_ceiling() {
        let mut cases = vec![
            0.0,
            -0.0,
            1e-300,
            0.5,
            1.0,
            1.0 + f64::EPSILON,
            2.0 - f64::EPSILON,
            7.0,
            123.456,
            4503599627370495.5,
            9007199254740991.0,
            -0.3,
            -5.0,
            f64::NAN,
        ];
        cases.extend((0..2000).map(|k| k as f64 * 0.0137));
        for s in cases {
            assert_eq!(ceil_index(s), s.ceil() as usize, "s = {s}");
        }
    }
}
