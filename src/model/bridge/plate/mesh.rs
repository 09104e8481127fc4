//! The rectangular deck generator: L × b divided into nx × ny BFS elements,
//! supports per edge, free-dof numbering and dense assembly of `K_b`, `M_b`
//! (docs/formulation.md, "Bridge").
//!
//! A deck may be continuous over several spans ([`PlateModel::continuous`]):
//! the spans l_1 … l_s lie end to end, each meshed with its own number of
//! equal elements along x (so that a mesh line falls on every pier), and
//! every pier line x = l_1 + … + l_k is a line support (w = 0 across the full
//! width, hence also w_y = 0 along it; w_x and w_xy stay free: the plate is
//! continuous over the pier).
//!
//! Nodes are numbered row by row, `node = iy (nx + 1) + ix`, node (0, 0) at
//! (x, y) = (0, −b/2); each carries (w, w_x, w_y, w_xy). Constrained dofs are
//! removed and the rest numbered node by node.

use crate::model::bridge::beam::Triplet;
use faer::Mat;
use serde::Deserialize;

use super::element::{BfsElement, ElementMatrix, ELEMENT_DOFS, NODE_CORNERS, NODE_DOFS};
use super::spans::SpanIndex;
use super::PlateError;

/// Material and thickness of a homogeneous isotropic plate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSection {
    /// Young's modulus E \[Pa\].
    pub e: f64,
    /// Poisson's ratio ν \[-\].
    pub nu: f64,
    /// Thickness h \[m\].
    pub thickness: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

impl PlateSection {
    /// Flexural rigidity D = E h³ / 12(1 − ν²) [N m].
    pub fn flexural_rigidity(&self) -> f64 {
        self.e * self.thickness.powi(3) / (12.0 * (1.0 - self.nu * self.nu))
    }

    /// Mass per unit area ρh [kg/m²].
    pub fn mass_per_area(&self) -> f64 {
        self.density * self.thickness
    }
}

/// Support along one whole edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeSupport {
    /// Simply supported (hinged): w = 0 along the edge, hence also its
    /// tangential slope; the normal slope and the twist stay free.
    Simple,
    /// Clamped: w = 0 and the normal slope = 0, hence all four node dofs.
    Clamped,
    /// Free edge: no constraint.
    Free,
}

impl EdgeSupport {
    fn holds_w(self) -> bool {
        !matches!(self, Self::Free)
    }
}

/// The supports of the four edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlateEdges {
    /// The edge x = 0 (the abutment where forward traffic enters).
    pub start: EdgeSupport,
    /// The edge x = L.
    pub end: EdgeSupport,
    /// The edge y = +b/2 (a forward-travelling vehicle's left).
    pub left: EdgeSupport,
    /// The edge y = −b/2.
    pub right: EdgeSupport,
}

impl Default for PlateEdges {
    /// A bridge deck on two abutments: simply supported at x = 0 and x = L
    /// (the short edges of any deck longer than wide), free along its sides.
    fn default() -> Self {
        Self {
            start: EdgeSupport::Simple,
            end: EdgeSupport::Simple,
            left: EdgeSupport::Free,
            right: EdgeSupport::Free,
        }
    }
}

/// One span of a (continuous) plate deck: its place along x and its mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateSpan {
    /// x of its start support \[m\].
    pub start: f64,
    /// Span length l \[m\].
    pub length: f64,
    /// Index of its first element column (0-based, over the whole deck).
    pub first_column: usize,
    /// Elements along x in this span.
    pub columns: usize,
    /// Its (shared) element, l / columns × b / ny.
    pub element: BfsElement,
}

/// A rectangular plate deck meshed with BFS elements (validated; immutable).
#[derive(Clone, Debug)]
pub struct PlateModel {
    length: f64,
    width: f64,
    nx: usize,
    ny: usize,
    section: PlateSection,
    edges: PlateEdges,
    spans: Vec<PlateSpan>,
    index: SpanIndex,
    /// Node dof `4 node + d` → free index, `None` when constrained.
    dof_map: Vec<Option<usize>>,
    free_dofs: usize,
}

fn positive(key: &'static str, value: f64) -> Result<f64, PlateError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PlateError::NotPositive { key, value })
    }
}

impl PlateModel {
    /// Builds the deck `length` L × `width` b \[m\] with `nx` × `ny` elements
    /// and the given edge supports.
    ///
    /// `K_b` on the free dofs is positive definite exactly when the supports
    /// remove the three rigid motions w = a + b x + c y: two supported edges
    /// (simple or clamped) or one clamped edge. That is checked here.
    pub fn new(
        length: f64,
        width: f64,
        nx: usize,
        ny: usize,
        section: PlateSection,
        edges: PlateEdges,
    ) -> Result<Self, PlateError> {
        Self::continuous(&[length], &[nx], width, ny, section, edges)
    }

    /// A deck continuous over the spans `lengths` l_1 … l_s \[m\] (left to
    /// right, x from 0 to Σ l), span k meshed with `columns[k]` equal
    /// elements along x and the whole deck with `ny` across; `edges.start`
    /// and `edges.end` hold the abutments, every pier between two spans is a
    /// simple line support (module docs). One span is [`Self::new`].
    pub fn continuous(
        lengths: &[f64],
        columns: &[usize],
        width: f64,
        ny: usize,
        section: PlateSection,
        edges: PlateEdges,
    ) -> Result<Self, PlateError> {
        if lengths.is_empty() || lengths.len() != columns.len() {
            return Err(PlateError::SpanMesh {
                spans: lengths.len(),
                meshes: columns.len(),
            });
        }
        for &l in lengths {
            positive("length", l)?;
        }
        let nx: usize = columns.iter().sum();
        if columns.contains(&0) {
            return Err(PlateError::NoElements { nx: 0, ny });
        }
        let length: f64 = lengths.iter().sum();
        positive("width", width)?;
        positive("thickness", section.thickness)?;
        positive("E", section.e)?;
        positive("rho", section.density)?;
        if !(section.nu.is_finite() && section.nu > -1.0 && section.nu < 0.5) {
            return Err(PlateError::PoissonRatio { nu: section.nu });
        }
        if nx == 0 || ny == 0 {
            return Err(PlateError::NoElements { nx, ny });
        }
        let all = [edges.start, edges.end, edges.left, edges.right];
        let supported = all.iter().filter(|e| e.holds_w()).count();
        let clamped = all.iter().filter(|e| **e == EdgeSupport::Clamped).count();
        // A pier is a supported line across the deck.
        let supported = supported + lengths.len() - 1;
        if supported < 2 && clamped == 0 {
            return Err(PlateError::Mechanism { supported, clamped });
        }
        let index = SpanIndex::new(lengths);
        let mut spans = Vec::with_capacity(lengths.len());
        let mut first_column = 0;
        for (k, (&l, &n)) in lengths.iter().zip(columns).enumerate() {
            spans.push(PlateSpan {
                start: index.start(k),
                length: l,
                first_column,
                columns: n,
                element: BfsElement::new(l / n as f64, width / ny as f64),
            });
            first_column += n;
        }

        let (cols, rows) = (nx + 1, ny + 1);
        let mut fixed = vec![[false; NODE_DOFS]; cols * rows];
        // Dofs held by a support along an edge normal to x (x = 0, L): w and
        // its tangential slope w_y; a clamp also the normal slope w_x and w_xy.
        let hold = |f: &mut [bool; NODE_DOFS], s: EdgeSupport, tangential: usize| match s {
            EdgeSupport::Free => {}
            EdgeSupport::Simple => {
                f[0] = true;
                f[tangential] = true;
            }
            EdgeSupport::Clamped => *f = [true; NODE_DOFS],
        };
        for iy in 0..rows {
            hold(&mut fixed[iy * cols], edges.start, 2);
            hold(&mut fixed[iy * cols + nx], edges.end, 2);
        }
        for ix in 0..cols {
            hold(&mut fixed[ix], edges.right, 1);
            hold(&mut fixed[ny * cols + ix], edges.left, 1);
        }
        for span in &spans[1..] {
            for iy in 0..rows {
                hold(
                    &mut fixed[iy * cols + span.first_column],
                    EdgeSupport::Simple,
                    2,
                );
            }
        }
        let mut dof_map = Vec::with_capacity(cols * rows * NODE_DOFS);
        let mut free_dofs = 0;
        for node in &fixed {
            for &f in node {
                dof_map.push((!f).then(|| {
                    free_dofs += 1;
                    free_dofs - 1
                }));
            }
        }
        Ok(Self {
            length,
            width,
            nx,
            ny,
            section,
            edges,
            spans,
            index,
            dof_map,
            free_dofs,
        })
    }

    /// Deck length L along x \[m\].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Deck width b along y \[m\].
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Elements along x and along y.
    pub fn elements(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The element of the first span (of every element for a one-span deck).
    pub fn element(&self) -> BfsElement {
        self.spans[0].element
    }

    /// The spans, left to right (one for [`Self::new`]).
    pub fn spans(&self) -> &[PlateSpan] {
        &self.spans
    }

    /// The span lookup along x (O(1), see [`SpanIndex`]).
    pub fn span_index(&self) -> &SpanIndex {
        &self.index
    }

    /// The span holding element column `ex` (the last for `ex ≥ nx`).
    fn span_of_column(&self, ex: usize) -> &PlateSpan {
        let k = self
            .spans
            .partition_point(|s| s.first_column + s.columns <= ex)
            .min(self.spans.len() - 1);
        &self.spans[k]
    }

    /// Material and thickness.
    pub fn section(&self) -> PlateSection {
        self.section
    }

    /// Edge supports.
    pub fn edges(&self) -> PlateEdges {
        self.edges
    }

    /// Number of nodes (nx + 1)(ny + 1).
    pub fn node_count(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }

    /// Number of free dofs N.
    pub fn free_dof_count(&self) -> usize {
        self.free_dofs
    }

    /// Position (x, y) \[m\] of node `node`.
    pub fn node_xy(&self, node: usize) -> (f64, f64) {
        let (ix, iy) = (node % (self.nx + 1), node / (self.nx + 1));
        let x = if ix >= self.nx {
            self.length
        } else {
            // Node ix is the left node of element column ix.
            let span = self.span_of_column(ix);
            span.start + span.element.hx * (ix - span.first_column) as f64
        };
        (
            x,
            -0.5 * self.width + self.width * iy as f64 / self.ny as f64,
        )
    }

    /// Free index of dof `d` (0 w, 1 w_x, 2 w_y, 3 w_xy) of node `node`;
    /// `None` when constrained or out of range.
    pub fn dof(&self, node: usize, d: usize) -> Option<usize> {
        if d >= NODE_DOFS {
            return None;
        }
        self.dof_map.get(node * NODE_DOFS + d).copied().flatten()
    }

    /// Free indices of element (ex, ey)'s 16 dofs, in the element's order.
    pub(super) fn element_dofs(&self, ex: usize, ey: usize) -> [Option<usize>; ELEMENT_DOFS] {
        let mut out = [None; ELEMENT_DOFS];
        for (k, &(cx, cy)) in NODE_CORNERS.iter().enumerate() {
            let node = (ey + cy) * (self.nx + 1) + ex + cx;
            for d in 0..NODE_DOFS {
                out[k * NODE_DOFS + d] = self.dof_map[node * NODE_DOFS + d];
            }
        }
        out
    }

    /// Dense `K_b` and consistent `M_b` on the free dofs. All elements are
    /// equal, so the element matrices are computed once. O(N²) memory: fine up
    /// to a few thousand dofs.
    pub fn stiffness_and_mass(&self) -> (Mat<f64>, Mat<f64>) {
        let n = self.free_dofs;
        let mut k = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        for span in &self.spans {
            let (ke, me) = self.span_matrices(span);
            for ey in 0..self.ny {
                for ex in span.first_column..span.first_column + span.columns {
                    let dofs = self.element_dofs(ex, ey);
                    scatter(&mut k, &ke, &dofs);
                    scatter(&mut m, &me, &dofs);
                }
            }
        }
        (k, m)
    }

    /// The element stiffness and mass of one span's elements.
    fn span_matrices(&self, span: &PlateSpan) -> (ElementMatrix, ElementMatrix) {
        (
            span.element
                .stiffness(self.section.flexural_rigidity(), self.section.nu),
            span.element.mass(self.section.mass_per_area()),
        )
    }
}

impl PlateModel {
    /// The same K_b and M_b as (row, col, value) triplets, duplicates to be
    /// summed: sparse storage for meshes far beyond dense sizes.
    pub fn stiffness_and_mass_triplets(&self) -> (Vec<Triplet>, Vec<Triplet>) {
        let cap = self.nx * self.ny * ELEMENT_DOFS * ELEMENT_DOFS;
        let (mut k, mut m) = (Vec::with_capacity(cap), Vec::with_capacity(cap));
        for span in &self.spans {
            let (ke, me) = self.span_matrices(span);
            for ey in 0..self.ny {
                for ex in span.first_column..span.first_column + span.columns {
                    let dofs = self.element_dofs(ex, ey);
                    for (a, da) in dofs.iter().enumerate() {
                        let Some(i) = *da else { continue };
                        for (b, db) in dofs.iter().enumerate() {
                            let Some(j) = *db else { continue };
                            k.push((i, j, ke[a][b]));
                            m.push((i, j, me[a][b]));
                        }
                    }
                }
            }
        }
        (k, m)
    }
}

fn scatter(global: &mut Mat<f64>, local: &ElementMatrix, dofs: &[Option<usize>; ELEMENT_DOFS]) {
    for (a, da) in dofs.iter().enumerate() {
        let Some(i) = *da else { continue };
        for (b, db) in dofs.iter().enumerate() {
            let Some(j) = *db else { continue };
            global[(i, j)] += local[a][b];
        }
    }
}
