//! The deck surface of a 3-D model as a [`Deck`]: the shells lying in the
//! plane z = z_deck with their local axes along the global x and y. The shell
//! under a point (x, y) is found from a uniform grid of buckets (cell size the
//! smallest element side, so each bucket lists at most a few elements): two
//! divisions and a short scan, no search over the deck, no allocation. ψ and
//! ∂ψ/∂x come from that element's own ACM w interpolation over its 12 bending
//! dofs (docs/formulation.md, "Contact vector", paper eq. 12). The static influence of a probe point is one
//! sparse Cholesky solve on the full stiffness (Maxwell–Betti), the reference
//! of the impact factor.

use faer::linalg::solvers::SolveCore;
use faer::{Conj, MatMut, Side};

use super::shell::{bending_dof, ShellElement, ACM_DOFS, NODE_DOFS};
use super::{FemError, FemModel};
use crate::model::bridge::{Deck, ShapeSample};
use crate::model::sparse_modes::sparse_from_triplets;

/// One deck shell: its corner (x₀, y₀), sides, interpolation and free dofs.
#[derive(Clone, Debug)]
struct DeckCell {
    x0: f64,
    y0: f64,
    element: ShellElement,
    /// Free indices of the 12 bending dofs (w, θx, θy per node), `None` if fixed.
    dofs: [Option<usize>; ACM_DOFS],
}

/// The deck surface of a [`FemModel`] (module docs).
#[derive(Clone, Debug)]
pub struct FemDeck {
    cells: Vec<DeckCell>,
    /// Bucket grid origin (x, y) \[m\], cell sizes \[m\] and counts.
    origin: (f64, f64),
    size: (f64, f64),
    counts: (usize, usize),
    /// CSR lists: bucket b holds `items[start\[b\]..start[b + 1]]`.
    start: Vec<usize>,
    items: Vec<usize>,
    x_range: (f64, f64),
    y_range: (f64, f64),
}

/// Relative tolerance of "lies in the deck plane" and of "inside an element".
const GEOMETRY_TOL: f64 = 1e-9;

impl FemDeck {
    /// The deck of `model`: every shell in the plane z = `z_deck` \[m\] whose
    /// local axes are the global x and y. Error if there is none.
    pub fn new(model: &FemModel, z_deck: f64) -> Result<Self, FemError> {
        let mut cells = Vec::new();
        let (shells, _) = model.element_counts();
        for s in 0..shells {
            let Some((nodes, element, rot)) = model.shell(s) else {
                continue;
            };
            let p0 = model.node(nodes[0]);
            let flat = nodes.iter().all(|&n| {
                (model.node(n)[2] - z_deck).abs() <= GEOMETRY_TOL * element.a.max(element.b)
            });
            // Along the global axes (to the rounding of coordinates read from a file).
            let aligned = (rot[0][0] - 1.0).abs() < 1e-9 && (rot[1][1] - 1.0).abs() < 1e-9;
            if !(flat && aligned) {
                continue;
            }
            let dofs = std::array::from_fn(|k| {
                let sd = bending_dof(k);
                model.dof(nodes[sd / NODE_DOFS], sd % NODE_DOFS)
            });
            cells.push(DeckCell {
                x0: p0[0],
                y0: p0[1],
                element,
                dofs,
            });
        }
        if cells.is_empty() {
            return Err(FemError::Layout {
                key: "deck",
                reason: format!(
                    "no shell lies in the plane z = {z_deck} m with axes along x and y"
                ),
            });
        }
        let fold = |f: &dyn Fn(&DeckCell) -> f64, init: f64, op: fn(f64, f64) -> f64| {
            cells.iter().map(f).fold(init, op)
        };
        let x_range = (
            fold(&|c| c.x0, f64::INFINITY, f64::min),
            fold(&|c| c.x0 + c.element.a, f64::NEG_INFINITY, f64::max),
        );
        let y_range = (
            fold(&|c| c.y0, f64::INFINITY, f64::min),
            fold(&|c| c.y0 + c.element.b, f64::NEG_INFINITY, f64::max),
        );
        let hx = fold(&|c| c.element.a, f64::INFINITY, f64::min);
        let hy = fold(&|c| c.element.b, f64::INFINITY, f64::min);
        let nbx = (((x_range.1 - x_range.0) / hx).round() as usize).max(1);
        let nby = (((y_range.1 - y_range.0) / hy).round() as usize).max(1);
        let size = (
            (x_range.1 - x_range.0) / nbx as f64,
            (y_range.1 - y_range.0) / nby as f64,
        );
        // Each element goes into every bucket its (slightly grown) box touches.
        let mut lists = vec![Vec::new(); nbx * nby];
        let bucket =
            |v: f64, o: f64, h: f64, n: usize| (((v - o) / h).floor().max(0.0) as usize).min(n - 1);
        for (i, c) in cells.iter().enumerate() {
            let (ex, ey) = (GEOMETRY_TOL * c.element.a, GEOMETRY_TOL * c.element.b);
            let bx0 = bucket(c.x0 - ex, x_range.0, size.0, nbx);
            let bx1 = bucket(c.x0 + c.element.a + ex, x_range.0, size.0, nbx);
            let by0 = bucket(c.y0 - ey, y_range.0, size.1, nby);
            let by1 = bucket(c.y0 + c.element.b + ey, y_range.0, size.1, nby);
            for by in by0..=by1 {
                for bx in bx0..=bx1 {
                    lists[by * nbx + bx].push(i);
                }
            }
        }
        let mut start = Vec::with_capacity(lists.len() + 1);
        let mut items = Vec::new();
        start.push(0);
        for l in &lists {
            items.extend_from_slice(l);
            start.push(items.len());
        }
        Ok(Self {
            cells,
            origin: (x_range.0, y_range.0),
            size,
            counts: (nbx, nby),
            start,
            items,
            x_range,
            y_range,
        })
    }

    /// Number of deck shells.
    pub fn element_count(&self) -> usize {
        self.cells.len()
    }

    /// Extent across, (y_min, y_max) \[m\].
    pub fn y_range(&self) -> (f64, f64) {
        self.y_range
    }

    /// The deck shell containing (x, y) and the local coordinates (ξ, η) ∈
    /// [0, 1]² there; `None` off the deck (or over a hole) or for non-finite
    /// input. On a shared edge the first listed element is taken: w is
    /// continuous across ACM edges, so either gives the same ψ.
    pub fn locate(&self, x: f64, y: f64) -> Option<(usize, f64, f64)> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let (nbx, nby) = self.counts;
        let fx = (x - self.origin.0) / self.size.0;
        let fy = (y - self.origin.1) / self.size.1;
        let slack = GEOMETRY_TOL * nbx.max(nby) as f64;
        if fx < -slack || fy < -slack || fx > nbx as f64 + slack || fy > nby as f64 + slack {
            return None;
        }
        let bx = (fx.floor().max(0.0) as usize).min(nbx - 1);
        let by = (fy.floor().max(0.0) as usize).min(nby - 1);
        let b = by * nbx + bx;
        for &i in &self.items[self.start[b]..self.start[b + 1]] {
            let c = &self.cells[i];
            let xi = (x - c.x0) / c.element.a;
            let eta = (y - c.y0) / c.element.b;
            let t = GEOMETRY_TOL;
            if (-t..=1.0 + t).contains(&xi) && (-t..=1.0 + t).contains(&eta) {
                return Some((i, xi.clamp(0.0, 1.0), eta.clamp(0.0, 1.0)));
            }
        }
        None
    }

    /// Fills `out` with the vertical-displacement interpolation at (x, y)
    /// \[m\]: the free bending dofs of the shell there with their ACM values
    /// N_k and slopes ∂N_k/∂x. `false` with `out.len = 0` off the deck.
    /// Allocates nothing.
    pub fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        out.clear();
        let Some((i, xi, eta)) = self.locate(x, y) else {
            return false;
        };
        let c = &self.cells[i];
        let (n, dn_dx, _) = c.element.bending_shape(xi, eta);
        for k in 0..ACM_DOFS {
            if let Some(d) = c.dofs[k] {
                out.push(d, n[k], dn_dx[k]);
            }
        }
        true
    }

    /// The static influence surface of the deflection at (x, y) \[m\]: one
    /// sparse Cholesky solve `K u = N(probe)` on the full free-dof stiffness
    /// of `model`, so that by Maxwell–Betti `w(probe) = −N(load)ᵀ u` for a
    /// unit downward force anywhere on the deck.
    pub fn static_influence(
        &self,
        model: &FemModel,
        x: f64,
        y: f64,
    ) -> Result<FemInfluence, FemError> {
        let mut sample = ShapeSample::EMPTY;
        if !self.shape_at_into(x, y, &mut sample) {
            return Err(FemError::OffDeck { x, y });
        }
        let n = model.free_dof_count();
        let (kt, _) = model.stiffness_and_mass_triplets();
        let k = sparse_from_triplets(n, &kt)?;
        let llt = k
            .sp_cholesky(Side::Lower)
            .map_err(|_| FemError::NotPositiveDefinite { at: None })?;
        let mut u = vec![0.0; n];
        for k in 0..sample.len {
            u[sample.dof[k]] += sample.n[k];
        }
        llt.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut u, n, 1));
        Ok(FemInfluence { x, y, u })
    }
}

impl Deck for FemDeck {
    fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        FemDeck::shape_at_into(self, x, y, out)
    }
    fn x_range(&self) -> (f64, f64) {
        self.x_range
    }
    fn y_range(&self) -> Option<(f64, f64)> {
        Some(self.y_range)
    }
}

/// The static influence surface of one probe point, from
/// [`FemDeck::static_influence`].
#[derive(Clone, Debug)]
pub struct FemInfluence {
    x: f64,
    y: f64,
    /// `u = K⁻¹ N(probe)` on the free dofs [m/N].
    u: Vec<f64>,
}

impl FemInfluence {
    /// The probe point (x, y) \[m\].
    pub fn probe(&self) -> (f64, f64) {
        (self.x, self.y)
    }

    /// Deflection at the probe [m, up positive] caused by a unit downward
    /// force [1 N] at (x, y) \[m\]; zero off the deck. `deck` must be the deck
    /// this surface was computed on. Allocates nothing.
    pub fn deflection_at(&self, deck: &FemDeck, x: f64, y: f64) -> f64 {
        let mut sample = ShapeSample::EMPTY;
        if !deck.shape_at_into(x, y, &mut sample) {
            return 0.0;
        }
        -(0..sample.len)
            .map(|k| sample.n[k] * self.u.get(sample.dof[k]).copied().unwrap_or(0.0))
            .sum::<f64>()
    }
}
