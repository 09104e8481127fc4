//! The rectangular plate deck: conforming BFS Kirchhoff plate elements
//! ([`element`]), the n × m deck generator with per-edge supports, continuous
//! over one or more spans, and dense assembly ([`mesh`]), the deck
//! interpolation and static influence the contacts and the probe use
//! ([`deck`]), and decks of independent simply supported spans ([`spans`]).
//!
//! Coordinates: x ∈ [0, L] along the bridge, y ∈ [−b/2, b/2] across it, so
//! the centre line (a vehicle's default lane y = 0) runs down the middle;
//! w is vertical, up positive. The model knows nothing of modes beyond handing
//! dense `K_b`, `M_b` to its eigen reduction ([`modes`]), nor of vehicles.

pub mod deck;
pub mod element;
pub mod mesh;
pub mod modes;
pub mod spans;

pub use deck::PlateInfluence;
pub use element::BfsElement;
pub use mesh::{EdgeSupport, PlateEdges, PlateModel, PlateSection, PlateSpan};
pub use spans::{SimpleSpans, SimpleSpansInfluence, SpanIndex};

/// Why a plate model could not be built or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlateError {
    /// A dimension, modulus or density is not a positive finite number.
    #[error("`{key}` = {value}: must be a finite number > 0")]
    NotPositive {
        /// Which parameter (`length`, `width`, `thickness`, `E`, `rho`).
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Poisson's ratio outside the physical range of an isotropic solid.
    #[error("Poisson's ratio ν = {nu} must lie in (−1, 0.5)")]
    PoissonRatio {
        /// The offending ν \[-\].
        nu: f64,
    },
    /// The span lengths and the per-span element counts do not pair up.
    #[error(
        "{spans} span length(s) but {meshes} per-span element count(s): give one element \
         count along x per span (and at least one span)"
    )]
    SpanMesh {
        /// Number of span lengths given.
        spans: usize,
        /// Number of per-span element counts given.
        meshes: usize,
    },
    /// Independent spans laid end to end must share one deck width.
    #[error("the spans of one deck must have the same width: {first} m and {other} m")]
    SpanWidths {
        /// Width of the first span \[m\].
        first: f64,
        /// A different width \[m\].
        other: f64,
    },
    /// Zero elements along one direction.
    #[error("at least one element is needed along x and along y (got {nx} × {ny})")]
    NoElements {
        /// Elements along x.
        nx: usize,
        /// Elements along y.
        ny: usize,
    },
    /// The edge supports leave a rigid motion (w = a + b x + c y) free.
    #[error(
        "the edge supports leave the plate a mechanism ({supported} supported edge(s), \
         {clamped} clamped): support two edges, or clamp one"
    )]
    Mechanism {
        /// Edges with w = 0 (simple or clamped).
        supported: usize,
        /// Clamped edges.
        clamped: usize,
    },
    /// The Cholesky factorisation of `K_b` met a non-positive pivot.
    #[error("the plate stiffness matrix is not positive definite (pivot {pivot})")]
    NotPositiveDefinite {
        /// Index of the failing pivot (free-dof numbering).
        pivot: usize,
    },
    /// The eigen solution failed.
    #[error(transparent)]
    Modal(#[from] crate::model::modal::ModalError),
    /// A probe point lies off the deck.
    #[error("probe at (x, y) = ({x}, {y}) m lies off the deck [0, {length}] × [−{half_width}, {half_width}] m")]
    ProbeOffDeck {
        /// Probe x \[m\].
        x: f64,
        /// Probe y \[m\].
        y: f64,
        /// Deck length L \[m\].
        length: f64,
        /// Half the deck width b/2 \[m\].
        half_width: f64,
    },
}
