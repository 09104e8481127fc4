//! General 3-D finite-element bridge models: nodes with 6 dofs each
//! (u, v, w, θx, θy, θz; x along the bridge, y across, z up), supports per
//! node and dof, flat shell ([`shell`]) and frame ([`frame`]) elements,
//! sparse triplet assembly, free-dof numbering, mechanism checks and modes
//! (dense up to [`DENSE_LIMIT`] free dofs, shift-invert Lanczos beyond). The
//! deck surface the contacts see is [`deck::FemDeck`]; parametric bridges come
//! from [`generate`].
//!
//! Not here: vehicles, time stepping, configs. Rotations follow the right-hand
//! rule about the global axes, so on a deck in a z = const plane
//! θx = ∂w/∂y and θy = −∂w/∂x.

pub mod deck;
pub mod frame;
pub mod generate;
pub mod gmsh;
pub mod shell;

use std::collections::HashMap;

use faer::linalg::solvers::LltError;
use faer::{Mat, Side};
use nalgebra::{Matrix3, SMatrix, Vector3};

use crate::model::bridge::beam::Triplet;
use crate::model::modal::{ModalBasis, ModalError};
use crate::model::sparse_modes::{lowest_modes, sparse_from_triplets};
pub use deck::{FemDeck, FemInfluence};
pub use frame::{FrameElement, FrameElementError, FrameSection};
pub use generate::{girder_bridge, shell_deck, FemBridge, GirderLayout};
pub use gmsh::{mesh_from_msh, FrameGroup, MshGroups};
pub use shell::{ShellElement, ShellElementError, ShellSection};

/// Dofs per node.
pub const NODE_DOFS: usize = 6;
/// Dof names in node order.
pub const DOF_NAMES: [&str; NODE_DOFS] = ["u", "v", "w", "θx", "θy", "θz"];
/// Largest free-dof count solved by the dense eigen reduction; above, sparse Lanczos.
pub const DENSE_LIMIT: usize = 1000;

/// Node dof indices.
pub mod dof {
    /// Displacement along x \[m\].
    pub const U: usize = 0;
    /// Displacement along y \[m\].
    pub const V: usize = 1;
    /// Displacement along z (up) \[m\].
    pub const W: usize = 2;
    /// Rotation about x \[rad\].
    pub const RX: usize = 3;
    /// Rotation about y \[rad\].
    pub const RY: usize = 4;
    /// Rotation about z \[rad\].
    pub const RZ: usize = 5;
}

/// Why a 3-D model could not be built or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FemError {
    /// An element refers to a node that does not exist.
    #[error("element {element} refers to node {node}, but the mesh has {nodes} nodes")]
    NodeIndex {
        /// Element index (shells first, then frames, in insertion order).
        element: usize,
        /// The missing node.
        node: usize,
        /// Nodes in the mesh.
        nodes: usize,
    },
    /// A shell's four nodes do not form a rectangle (ACM and Q6 need one).
    #[error("shell {element}: its nodes must form a rectangle, counter-clockwise ({reason})")]
    NotRectangular {
        /// Shell index.
        element: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A shell element's sides are invalid.
    #[error("shell {element}: {source}")]
    Shell {
        /// Shell index.
        element: usize,
        /// Cause.
        source: ShellElementError,
    },
    /// A frame element is degenerate.
    #[error("frame {element}: {source}")]
    Frame {
        /// Frame index.
        element: usize,
        /// Cause.
        source: FrameElementError,
    },
    /// A material or dimension is not a positive finite number.
    #[error("`{key}` = {value}: must be a finite number > 0")]
    NotPositive {
        /// Which parameter.
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Poisson's ratio outside (−1, 0.5).
    #[error("Poisson's ratio ν = {nu} must lie in (−1, 0.5)")]
    PoissonRatio {
        /// The offending ν \[-\].
        nu: f64,
    },
    /// The supports leave a rigid-body motion free.
    #[error("the supports leave the structure a mechanism: {motion} is free; support more dofs")]
    Mechanism {
        /// The free rigid motion, e.g. "translation along y".
        motion: String,
    },
    /// A free dof has no stiffness at all (no element reaches it).
    #[error(
        "node {node} dof {dof} is free but no element gives it stiffness: fix it or connect it"
    )]
    Unrestrained {
        /// Node index.
        node: usize,
        /// Dof name (`u` … `θz`).
        dof: &'static str,
    },
    /// K on the free dofs is not positive definite (a local mechanism).
    #[error("the stiffness matrix is not positive definite{}: a mechanism involving it", at.map_or(String::new(), |(n, d)| format!(" at node {n} dof {d}")))]
    NotPositiveDefinite {
        /// The failing pivot as (node, dof name), when known.
        at: Option<(usize, &'static str)>,
    },
    /// The eigen solution failed.
    #[error(transparent)]
    Modal(#[from] ModalError),
    /// A generator parameter is inconsistent.
    #[error("{key}: {reason}")]
    Layout {
        /// Which parameter.
        key: &'static str,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A Gmsh mesh file could not be read or does not fit the groups given.
    #[error("mesh file: {reason}")]
    Msh {
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// A point lies off the deck.
    #[error("point (x, y) = ({x}, {y}) m lies off the deck")]
    OffDeck {
        /// x \[m\].
        x: f64,
        /// y \[m\].
        y: f64,
    },
}

/// A shell or frame placed in the mesh, with its matrices' type index.
#[derive(Clone, Copy, Debug)]
struct Placed<const N: usize> {
    nodes: [usize; N],
    kind: usize,
}

/// A shell element type: element, section, rotation (rows: local axes).
#[derive(Clone, Copy, Debug)]
struct ShellKind {
    element: ShellElement,
    section: ShellSection,
    rotation: Matrix3<f64>,
}

/// A frame element type: element (length, axes, offsets) and section.
#[derive(Clone, Copy, Debug)]
struct FrameKind {
    element: FrameElement,
    section: FrameSection,
}

/// A mesh under construction: nodes, supports, elements. Element
/// matrices are shared between geometrically identical elements.
#[derive(Clone, Debug, Default)]
pub struct FemMesh {
    nodes: Vec<[f64; 3]>,
    fixed: Vec<[bool; NODE_DOFS]>,
    shells: Vec<Placed<4>>,
    shell_kinds: Vec<ShellKind>,
    shell_index: HashMap<Vec<u64>, usize>,
    frames: Vec<Placed<2>>,
    frame_kinds: Vec<FrameKind>,
    frame_index: HashMap<Vec<u64>, usize>,
}

fn bits(values: impl IntoIterator<Item = f64>) -> Vec<u64> {
    // +0.0 and −0.0 are the same geometry.
    values.into_iter().map(|v| (v + 0.0).to_bits()).collect()
}

impl FemMesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a node at `p` = (x, y, z) \[m\]; returns its index.
    pub fn add_node(&mut self, p: [f64; 3]) -> usize {
        self.nodes.push(p);
        self.fixed.push([false; NODE_DOFS]);
        self.nodes.len() - 1
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Fixes dof `d` (see [`dof`]) of `node`; out-of-range indices are ignored
    /// here and caught by [`FemModel::new`]'s node checks of the elements.
    pub fn fix(&mut self, node: usize, d: usize) {
        if let Some(f) = self.fixed.get_mut(node).and_then(|f| f.get_mut(d)) {
            *f = true;
        }
    }

    fn check_node(&self, element: usize, node: usize) -> Result<[f64; 3], FemError> {
        self.nodes.get(node).copied().ok_or(FemError::NodeIndex {
            element,
            node,
            nodes: self.nodes.len(),
        })
    }

    /// Adds a rectangular flat shell on `nodes` (counter-clockwise seen from
    /// its normal: local x along 0→1, local y along 0→3); returns its index.
    pub fn add_shell(
        &mut self,
        nodes: [usize; 4],
        section: ShellSection,
    ) -> Result<usize, FemError> {
        let element = self.shells.len();
        check_section(&section)?;
        let p: Vec<Vector3<f64>> = nodes
            .iter()
            .map(|&n| self.check_node(element, n).map(Vector3::from))
            .collect::<Result<_, _>>()?;
        let (d1, d3) = (p[1] - p[0], p[3] - p[0]);
        let (a, b) = (d1.norm(), d3.norm());
        let shell_err = |source| FemError::Shell { element, source };
        if !(a > 0.0 && b > 0.0) {
            return Err(shell_err(ShellElementError::Sides { a, b }));
        }
        let scale = a.max(b);
        if d1.dot(&d3).abs() > 1e-9 * a * b {
            return Err(FemError::NotRectangular {
                element,
                reason: "edges 0→1 and 0→3 are not perpendicular",
            });
        }
        if (p[2] - (p[0] + d1 + d3)).norm() > 1e-9 * scale {
            return Err(FemError::NotRectangular {
                element,
                reason: "node 2 is not at node 1 + node 3 − node 0",
            });
        }
        let (e1, e2) = (d1 / a, d3 / b);
        let rotation =
            Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e1.cross(&e2).transpose()]);
        let key = bits(
            [
                a,
                b,
                section.e,
                section.nu,
                section.thickness,
                section.density,
            ]
            .into_iter()
            .chain(rotation.iter().copied()),
        );
        let kind = match self.shell_index.get(&key) {
            Some(&k) => k,
            None => {
                let el = ShellElement::new(a, b).map_err(shell_err)?;
                self.shell_kinds.push(ShellKind {
                    element: el,
                    section,
                    rotation,
                });
                self.shell_index.insert(key, self.shell_kinds.len() - 1);
                self.shell_kinds.len() - 1
            }
        };
        self.shells.push(Placed { nodes, kind });
        Ok(element)
    }

    /// Adds a frame element between nodes `a` and `b` with rigid offsets
    /// `e_a`, `e_b` \[m\] (global) and orientation vector `up` (see
    /// [`frame`]); returns its index.
    pub fn add_frame(
        &mut self,
        nodes: [usize; 2],
        section: FrameSection,
        offsets: [[f64; 3]; 2],
        up: [f64; 3],
    ) -> Result<usize, FemError> {
        let element = self.frames.len();
        for (key, v) in [
            ("E", section.e),
            ("G", section.g),
            ("A", section.area),
            ("Iy", section.iy),
            ("Iz", section.iz),
            ("J", section.j),
            ("rho", section.density),
        ] {
            positive(key, v)?;
        }
        let pa = self.check_node(element, nodes[0])?;
        let pb = self.check_node(element, nodes[1])?;
        let el = FrameElement::new(pa, pb, offsets[0], offsets[1], up)
            .map_err(|source| FemError::Frame { element, source })?;
        let t = el.transformation();
        let key = bits(
            [
                el.length,
                section.e,
                section.g,
                section.area,
                section.iy,
                section.iz,
                section.j,
                section.density,
            ]
            .into_iter()
            .chain(t.iter().copied()),
        );
        let kind = match self.frame_index.get(&key) {
            Some(&k) => k,
            None => {
                self.frame_kinds.push(FrameKind {
                    element: el,
                    section,
                });
                self.frame_index.insert(key, self.frame_kinds.len() - 1);
                self.frame_kinds.len() - 1
            }
        };
        self.frames.push(Placed { nodes, kind });
        Ok(element)
    }
}

fn positive(key: &'static str, value: f64) -> Result<f64, FemError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FemError::NotPositive { key, value })
    }
}

fn check_section(s: &ShellSection) -> Result<(), FemError> {
    positive("E", s.e)?;
    positive("thickness", s.thickness)?;
    positive("rho", s.density)?;
    if !(s.nu.is_finite() && s.nu > -1.0 && s.nu < 0.5) {
        return Err(FemError::PoissonRatio { nu: s.nu });
    }
    Ok(())
}

/// A validated 3-D model: the mesh with its free-dof numbering, checked
/// against rigid-body mechanisms and dofs no element reaches.
#[derive(Clone, Debug)]
pub struct FemModel {
    mesh: FemMesh,
    /// Node dof `6 node + d` → free index, `None` when fixed.
    dof_map: Vec<Option<usize>>,
    /// Free index → (node, dof).
    free: Vec<(usize, usize)>,
}

impl FemModel {
    /// Numbers the free dofs node by node and checks the supports: no
    /// rigid-body motion may remain free ([`FemError::Mechanism`] names it),
    /// and every free dof must receive stiffness from some element
    /// ([`FemError::Unrestrained`]).
    pub fn new(mesh: FemMesh) -> Result<Self, FemError> {
        let mut dof_map = Vec::with_capacity(mesh.nodes.len() * NODE_DOFS);
        let mut free = Vec::new();
        for (node, f) in mesh.fixed.iter().enumerate() {
            for (d, &fixed) in f.iter().enumerate() {
                dof_map.push((!fixed).then(|| {
                    free.push((node, d));
                    free.len() - 1
                }));
            }
        }
        let model = Self {
            mesh,
            dof_map,
            free,
        };
        model.check_rigid_motions()?;
        model.check_reached()?;
        Ok(model)
    }

    /// The six rigid motions about the node centroid, each restricted to the
    /// fixed dofs: a combination vanishing there is a free mechanism.
    fn check_rigid_motions(&self) -> Result<(), FemError> {
        let nodes = &self.mesh.nodes;
        let count = nodes.len().max(1) as f64;
        let c = nodes
            .iter()
            .fold(Vector3::zeros(), |s, p| s + Vector3::from(*p))
            / count;
        let size = nodes
            .iter()
            .map(|p| (Vector3::from(*p) - c).norm())
            .fold(0.0, f64::max)
            .max(1.0);
        // G = Σ over fixed dofs of r rᵀ, r the 6 rigid motions' values there
        // (rotations scaled by the model size so that the columns are commensurate).
        let mut g = SMatrix::<f64, 6, 6>::zeros();
        for (node, f) in self.mesh.fixed.iter().enumerate() {
            let x = (Vector3::from(nodes[node]) - c) / size;
            for (d, &fixed) in f.iter().enumerate() {
                if !fixed {
                    continue;
                }
                let mut r = SMatrix::<f64, 6, 1>::zeros();
                if d < 3 {
                    // translation t_d + (ω × x)_d
                    r[d] = 1.0;
                    let e = Vector3::ith(d, 1.0);
                    // (ω × x)·e_d = ω · (x × e_d)
                    let w = x.cross(&e);
                    for k in 0..3 {
                        r[3 + k] = w[k];
                    }
                } else {
                    r[d] = 1.0;
                }
                g += r * r.transpose();
            }
        }
        let eig = g.symmetric_eigen();
        let names = [
            "translation along x",
            "translation along y",
            "translation along z",
            "rotation about x",
            "rotation about y",
            "rotation about z",
        ];
        for k in 0..6 {
            if eig.eigenvalues[k] <= 1e-10 {
                let v = eig.eigenvectors.column(k);
                let parts: Vec<&str> = (0..6)
                    .filter(|&i| v[i].abs() > 0.3)
                    .map(|i| names[i])
                    .collect();
                return Err(FemError::Mechanism {
                    motion: parts.join(" + "),
                });
            }
        }
        Ok(())
    }

    fn check_reached(&self) -> Result<(), FemError> {
        let mut reached = vec![false; self.dof_map.len()];
        // Element matrices once per kind (a uniform deck has one).
        let shell_diag: Vec<[bool; 24]> = (0..self.mesh.shell_kinds.len())
            .map(|kind| {
                let k = self.shell_matrices(kind).0;
                std::array::from_fn(|i| k[i][i] > 0.0)
            })
            .collect();
        let frame_diag: Vec<[bool; 12]> = self
            .mesh
            .frame_kinds
            .iter()
            .map(|f| {
                let k = f.element.stiffness(&f.section);
                std::array::from_fn(|i| k[i][i] > 0.0)
            })
            .collect();
        for s in &self.mesh.shells {
            for (a, &node) in s.nodes.iter().enumerate() {
                for d in 0..NODE_DOFS {
                    if shell_diag[s.kind][NODE_DOFS * a + d] {
                        reached[NODE_DOFS * node + d] = true;
                    }
                }
            }
        }
        for f in &self.mesh.frames {
            for (a, &node) in f.nodes.iter().enumerate() {
                for d in 0..NODE_DOFS {
                    if frame_diag[f.kind][NODE_DOFS * a + d] {
                        reached[NODE_DOFS * node + d] = true;
                    }
                }
            }
        }
        match self
            .free
            .iter()
            .find(|&&(node, d)| !reached[NODE_DOFS * node + d])
        {
            Some(&(node, d)) => Err(FemError::Unrestrained {
                node,
                dof: DOF_NAMES[d],
            }),
            None => Ok(()),
        }
    }

    /// Number of free dofs N.
    pub fn free_dof_count(&self) -> usize {
        self.free.len()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.mesh.nodes.len()
    }

    /// Position (x, y, z) \[m\] of `node`.
    pub fn node(&self, node: usize) -> [f64; 3] {
        self.mesh.nodes[node]
    }

    /// Number of shell and frame elements.
    pub fn element_counts(&self) -> (usize, usize) {
        (self.mesh.shells.len(), self.mesh.frames.len())
    }

    /// Free index of dof `d` of `node`; `None` when fixed or out of range.
    pub fn dof(&self, node: usize, d: usize) -> Option<usize> {
        if d >= NODE_DOFS {
            return None;
        }
        self.dof_map.get(NODE_DOFS * node + d).copied().flatten()
    }

    /// The (node, dof) of free index `i`.
    pub fn free_dof(&self, i: usize) -> Option<(usize, usize)> {
        self.free.get(i).copied()
    }

    /// Global (rotated) 24 × 24 stiffness and mass of shell kind `kind`.
    fn shell_matrices(&self, kind: usize) -> (shell::ShellMatrix, shell::ShellMatrix) {
        let s = &self.mesh.shell_kinds[kind];
        let (kl, ml) = (s.element.stiffness(&s.section), s.element.mass(&s.section));
        if s.rotation == Matrix3::identity() {
            return (kl, ml);
        }
        let mut t = SMatrix::<f64, 24, 24>::zeros();
        for b in 0..8 {
            t.fixed_view_mut::<3, 3>(3 * b, 3 * b)
                .copy_from(&s.rotation);
        }
        let rot = |l: &shell::ShellMatrix| {
            let lm = SMatrix::<f64, 24, 24>::from_fn(|i, j| l[i][j]);
            let g = t.transpose() * lm * t;
            std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (g[(i, j)] + g[(j, i)])))
        };
        (rot(&kl), rot(&ml))
    }

    /// Shell `index`: its nodes and local element (sides, ACM interpolation)
    /// with its rotation (rows: local axes in global components).
    pub fn shell(&self, index: usize) -> Option<([usize; 4], ShellElement, [[f64; 3]; 3])> {
        let s = self.mesh.shells.get(index)?;
        let k = &self.mesh.shell_kinds[s.kind];
        let r = k.rotation;
        let rows = std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]));
        Some((s.nodes, k.element, rows))
    }

    /// K and M on the free dofs as (row, col, value) triplets, duplicates to
    /// be summed, exact zeros dropped (the flat shell's bending and membrane
    /// blocks are uncoupled, so half its 24 × 24 entries vanish).
    pub fn stiffness_and_mass_triplets(&self) -> (Vec<Triplet>, Vec<Triplet>) {
        let (mut k, mut m) = (Vec::new(), Vec::new());
        let shell_mats: Vec<_> = (0..self.mesh.shell_kinds.len())
            .map(|i| self.shell_matrices(i))
            .collect();
        for s in &self.mesh.shells {
            let (ke, me) = &shell_mats[s.kind];
            self.scatter(&s.nodes, ke, me, &mut k, &mut m);
        }
        let frame_mats: Vec<_> = self
            .mesh
            .frame_kinds
            .iter()
            .map(|f| (f.element.stiffness(&f.section), f.element.mass(&f.section)))
            .collect();
        for f in &self.mesh.frames {
            let (ke, me) = &frame_mats[f.kind];
            self.scatter(&f.nodes, ke, me, &mut k, &mut m);
        }
        (k, m)
    }

    fn scatter<const N: usize, const D: usize>(
        &self,
        nodes: &[usize; N],
        ke: &[[f64; D]; D],
        me: &[[f64; D]; D],
        k: &mut Vec<Triplet>,
        m: &mut Vec<Triplet>,
    ) {
        let dofs: [Option<usize>; D] =
            std::array::from_fn(|a| self.dof_map[NODE_DOFS * nodes[a / NODE_DOFS] + a % NODE_DOFS]);
        for (a, da) in dofs.iter().enumerate() {
            let Some(i) = *da else { continue };
            for (b, db) in dofs.iter().enumerate() {
                let Some(j) = *db else { continue };
                if ke[a][b] != 0.0 {
                    k.push((i, j, ke[a][b]));
                }
                if me[a][b] != 0.0 {
                    m.push((i, j, me[a][b]));
                }
            }
        }
    }

    /// Dense K and M on the free dofs (O(N²) memory: for N up to a few thousand).
    pub fn stiffness_and_mass(&self) -> (Mat<f64>, Mat<f64>) {
        let n = self.free_dof_count();
        let (kt, mt) = self.stiffness_and_mass_triplets();
        let dense = |t: &[Triplet]| {
            let mut a = Mat::<f64>::zeros(n, n);
            for &(i, j, v) in t {
                a[(i, j)] += v;
            }
            a
        };
        (dense(&kt), dense(&mt))
    }

    /// Checks that K on the free dofs is symmetric positive definite (dense
    /// Cholesky up to [`DENSE_LIMIT`] dofs, naming the failing node and dof;
    /// sparse Cholesky beyond).
    pub fn check_positive_definite(&self) -> Result<(), FemError> {
        let n = self.free_dof_count();
        if n <= DENSE_LIMIT {
            let (k, _) = self.stiffness_and_mass();
            return k.llt(Side::Lower).map(|_| ()).map_err(
                |LltError::NonPositivePivot { index }| FemError::NotPositiveDefinite {
                    at: self.free.get(index).map(|&(node, d)| (node, DOF_NAMES[d])),
                },
            );
        }
        let (kt, _) = self.stiffness_and_mass_triplets();
        let k = sparse_from_triplets(n, &kt)?;
        k.sp_cholesky(Side::Lower)
            .map(|_| ())
            .map_err(|_| FemError::NotPositiveDefinite { at: None })
    }

    /// The lowest `r` mass-normalised modes: dense reduction
    /// ([`ModalBasis::compute`]) up to [`DENSE_LIMIT`] free dofs, sparse
    /// shift-invert Lanczos ([`lowest_modes`], σ = 0) beyond.
    pub fn modes(&self, r: usize) -> Result<ModalBasis, FemError> {
        let n = self.free_dof_count();
        if n <= DENSE_LIMIT {
            let (k, m) = self.stiffness_and_mass();
            return ModalBasis::compute(&k, &m, r).map_err(|e| self.name_pivot(e));
        }
        let (kt, mt) = self.stiffness_and_mass_triplets();
        let k = sparse_from_triplets(n, &kt)?;
        let m = sparse_from_triplets(n, &mt)?;
        Ok(lowest_modes(&k, &m, r, 0.0)?)
    }

    fn name_pivot(&self, e: ModalError) -> FemError {
        match e {
            ModalError::StiffnessNotPositiveDefinite { pivot } => FemError::NotPositiveDefinite {
                at: self.free.get(pivot).map(|&(node, d)| (node, DOF_NAMES[d])),
            },
            other => FemError::Modal(other),
        }
    }
}
