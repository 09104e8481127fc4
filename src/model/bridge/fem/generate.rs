//! Parametric 3-D bridges: a rectangular shell deck ([`shell_deck`]) and a
//! shell deck on frame girders with rigid offsets ([`girder_bridge`], the
//! "two-beam mixed bridge" of the seed's section 4.3). The deck mid-plane is
//! z = 0, x ∈ [0, L] along the bridge, y ∈ [−b/2, b/2] across; deck nodes are
//! numbered row by row, `node = iy (nx + 1) + ix`.

use super::dof::{RX, RY, U, V, W};
use super::{FemDeck, FemError, FemMesh, FemModel, FrameSection, ShellSection};
use crate::model::bridge::plate::{EdgeSupport, PlateEdges};

/// A generated bridge: the validated model and its deck surface.
#[derive(Clone, Debug)]
pub struct FemBridge {
    /// The 3-D model.
    pub model: FemModel,
    /// The deck surface (z = 0).
    pub deck: FemDeck,
}

fn check_length(key: &'static str, v: f64) -> Result<f64, FemError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FemError::NotPositive { key, value: v })
    }
}

/// Adds the deck nodes at x = `xs`, y = −b/2 + b iy/ny and its shells.
fn deck_mesh(
    mesh: &mut FemMesh,
    xs: &[f64],
    width: f64,
    ny: usize,
    section: ShellSection,
) -> Result<(), FemError> {
    let cols = xs.len();
    for iy in 0..=ny {
        let y = -0.5 * width + width * iy as f64 / ny as f64;
        for &x in xs {
            mesh.add_node([x, y, 0.0]);
        }
    }
    for iy in 0..ny {
        for ix in 0..cols - 1 {
            let n0 = iy * cols + ix;
            mesh.add_shell([n0, n0 + 1, n0 + cols + 1, n0 + cols], section)?;
        }
    }
    Ok(())
}

/// A rectangular shell deck `length` L × `width` b \[m\] with `nx` × `ny`
/// elements and the given edge supports. A simple edge x = const holds w,
/// the tangential slope θx and the tangential displacement v (a diaphragm),
/// and the first simple x-edge also holds u; a simple edge y = const holds w,
/// θy and u (and v when no x-edge is supported). A clamped edge holds all six
/// dofs. Default [`PlateEdges`]: simply supported short edges, free sides.
pub fn shell_deck(
    length: f64,
    width: f64,
    nx: usize,
    ny: usize,
    section: ShellSection,
    edges: PlateEdges,
) -> Result<FemBridge, FemError> {
    check_length("length", length)?;
    check_length("width", width)?;
    if nx == 0 || ny == 0 {
        return Err(FemError::Layout {
            key: "elements",
            reason: format!("at least one element along x and y is needed (got {nx} × {ny})"),
        });
    }
    let xs: Vec<f64> = (0..=nx).map(|i| length * i as f64 / nx as f64).collect();
    let mut mesh = FemMesh::new();
    deck_mesh(&mut mesh, &xs, width, ny, section)?;
    let cols = nx + 1;
    let x_supported = edges.start != EdgeSupport::Free || edges.end != EdgeSupport::Free;
    let u_edge_start = edges.start != EdgeSupport::Free;
    let mut hold = |node: usize, s: EdgeSupport, along_x_edge: bool, holds_normal: bool| match s {
        EdgeSupport::Free => {}
        EdgeSupport::Clamped => (0..6).for_each(|d| mesh.fix(node, d)),
        EdgeSupport::Simple if along_x_edge => {
            [W, RX, V].into_iter().for_each(|d| mesh.fix(node, d));
            if holds_normal {
                mesh.fix(node, U);
            }
        }
        EdgeSupport::Simple => {
            [W, RY, U].into_iter().for_each(|d| mesh.fix(node, d));
            if holds_normal {
                mesh.fix(node, V);
            }
        }
    };
    for iy in 0..=ny {
        hold(iy * cols, edges.start, true, u_edge_start);
        hold(iy * cols + nx, edges.end, true, !u_edge_start);
    }
    for ix in 0..cols {
        hold(ix, edges.right, false, !x_supported);
        hold(ny * cols + ix, edges.left, false, !x_supported);
    }
    let model = FemModel::new(mesh)?;
    let deck = FemDeck::new(&model, 0.0)?;
    Ok(FemBridge { model, deck })
}

/// The layout of a girder bridge (see [`girder_bridge`]).
#[derive(Clone, Debug, PartialEq)]
pub struct GirderLayout {
    /// Span lengths \[m\], left to right (one for a simple span).
    pub spans: Vec<f64>,
    /// Deck width b \[m\].
    pub width: f64,
    /// Deck elements along x per span.
    pub elements_per_span: usize,
    /// Deck elements across.
    pub elements_y: usize,
    /// Deck material and thickness.
    pub deck: ShellSection,
    /// Lateral positions y of the girders \[m\]; each on a deck node line.
    pub girders_y: Vec<f64>,
    /// Girder section (local y horizontal across, z vertical).
    pub girder: FrameSection,
    /// Distance d \[m\] from the deck mid-plane down to the girder centroid
    /// (the rigid-link length; ≥ 0).
    pub offset: f64,
}

/// A shell deck on k ≥ 1 frame girders along x at `girders_y`, each girder
/// element joined to the deck nodes above it by rigid offsets (0, 0, −d),
/// so that composite action follows from the kinematics. Bearings at every
/// span end under each girder (at the deck node): w and v held everywhere,
/// u at x = 0 under every girder (a fixed abutment there, sliding bearings
/// elsewhere; holding u under one girder only would react the deck's
/// longitudinal inertia eccentrically and break the lateral symmetry);
/// with a single girder also θx (a fork bearing holding the torsion).
/// Spans are continuous over the intermediate bearings.
pub fn girder_bridge(layout: &GirderLayout) -> Result<FemBridge, FemError> {
    let l = layout;
    if l.spans.is_empty() {
        return Err(FemError::Layout {
            key: "spans",
            reason: "give at least one span length [m]".into(),
        });
    }
    for &s in &l.spans {
        check_length("spans", s)?;
    }
    check_length("width", l.width)?;
    if !(l.offset.is_finite() && l.offset >= 0.0) {
        return Err(FemError::Layout {
            key: "offset",
            reason: format!(
                "{} m: the girder centroid offset below the deck must be ≥ 0",
                l.offset
            ),
        });
    }
    if l.elements_per_span == 0 || l.elements_y == 0 {
        return Err(FemError::Layout {
            key: "elements",
            reason: "at least one deck element per span and across is needed".into(),
        });
    }
    if l.girders_y.is_empty() {
        return Err(FemError::Layout {
            key: "girders.y",
            reason: "give at least one girder position y [m]".into(),
        });
    }
    let ny = l.elements_y;
    let hy = l.width / ny as f64;
    let mut rows = Vec::with_capacity(l.girders_y.len());
    for &y in &l.girders_y {
        let f = (y + 0.5 * l.width) / hy;
        let j = f.round();
        if !(f.is_finite() && (f - j).abs() < 1e-6 && (0.0..=ny as f64).contains(&j)) {
            return Err(FemError::Layout {
                key: "girders.y",
                reason: format!(
                    "a girder at y = {y} m is not on a deck node line (y = −b/2 + j·{hy} m, \
                     j = 0..={ny}): change elements_y or the girder positions"
                ),
            });
        }
        rows.push(j as usize);
    }
    let mut xs = vec![0.0];
    let mut stations = vec![0];
    let mut x0 = 0.0;
    for &s in &l.spans {
        for i in 1..=l.elements_per_span {
            xs.push(x0 + s * i as f64 / l.elements_per_span as f64);
        }
        x0 += s;
        stations.push(xs.len() - 1);
    }
    let cols = xs.len();
    let mut mesh = FemMesh::new();
    deck_mesh(&mut mesh, &xs, l.width, ny, l.deck)?;
    let e = [0.0, 0.0, -l.offset];
    for &j in &rows {
        for ix in 0..cols - 1 {
            let n0 = j * cols + ix;
            mesh.add_frame([n0, n0 + 1], l.girder, [e, e], [0.0, 0.0, 1.0])?;
        }
    }
    for &j in &rows {
        for (s, &ix) in stations.iter().enumerate() {
            let node = j * cols + ix;
            mesh.fix(node, W);
            mesh.fix(node, V);
            if s == 0 {
                mesh.fix(node, U);
            }
            if rows.len() == 1 {
                mesh.fix(node, RX);
            }
        }
    }
    let model = FemModel::new(mesh)?;
    let deck = FemDeck::new(&model, 0.0)?;
    Ok(FemBridge { model, deck })
}
