//! A 3-D model from a Gmsh mesh file (MSH 4.1, ASCII or binary, read with the
//! `mshio` crate): 4-node quadrangles become flat shells, 2-node lines frame
//! elements, and any element (points, lines, quads) of a support group fixes
//! the listed dofs of its nodes. Which elements are what is decided by their
//! physical groups, named either by the group's name (`$PhysicalNames`) or
//! by its tag as a decimal string; elements in no listed group are ignored.
//!
//! A quadrangle lying in a z = const plane is renumbered, keeping its
//! outline, so that its first edge runs along +x and its second along +y:
//! deck shells then have the global axes as local axes, as [`super::FemDeck`]
//! expects. Every quadrangle must be a rectangle (ACM and Q6 need one).

use std::collections::HashMap;

use super::{FemError, FemMesh, FrameSection, ShellSection, NODE_DOFS};
use mshio::ElementType;

/// One frame group: section, rigid offsets at the two ends \[m\] and orientation vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameGroup {
    /// Section.
    pub section: FrameSection,
    /// Offsets e_A, e_B (global) \[m\].
    pub offsets: [[f64; 3]; 2],
    /// Orientation vector: local z lies in the plane of the axis and `up`.
    pub up: [f64; 3],
}

/// What the physical groups of a mesh file mean.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MshGroups {
    /// Shell groups (by name or tag) and their sections.
    pub shells: Vec<(String, ShellSection)>,
    /// Frame groups and their sections.
    pub frames: Vec<(String, FrameGroup)>,
    /// Support groups and the dofs (0 u … 5 θz) they fix.
    pub supports: Vec<(String, Vec<usize>)>,
}

fn msh_error(reason: impl Into<String>) -> FemError {
    FemError::Msh {
        reason: reason.into(),
    }
}

/// `$PhysicalNames` (dim, tag) → name, read from the file's text (the
/// section is ASCII in both encodings; mshio does not parse it).
fn physical_names(bytes: &[u8]) -> HashMap<(i32, i32), String> {
    let mut out = HashMap::new();
    let text = String::from_utf8_lossy(bytes);
    let Some(start) = text.find("$PhysicalNames") else {
        return out;
    };
    let body = &text[start..];
    let end = body.find("$EndPhysicalNames").unwrap_or(body.len());
    for line in body[..end].lines().skip(2) {
        let mut parts = line.splitn(3, char::is_whitespace);
        let (Some(d), Some(t), Some(name)) = (parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        if let (Ok(d), Ok(t)) = (d.parse(), t.parse()) {
            out.insert((d, t), name.trim().trim_matches('"').to_string());
        }
    }
    out
}

/// The first group in `list` whose name is one of `keys`.
fn find<T>(list: &[(String, T)], keys: &[String]) -> Option<usize> {
    list.iter().position(|(g, _)| keys.iter().any(|k| k == g))
}

/// Builds the mesh of a MSH 4.1 file's `bytes` with the groups' meaning.
pub fn mesh_from_msh(bytes: &[u8], groups: &MshGroups) -> Result<FemMesh, FemError> {
    let file =
        mshio::parse_msh_bytes(bytes).map_err(|e| msh_error(format!("not a MSH 4.1 file: {e}")))?;
    let names = physical_names(bytes);
    let data = &file.data;
    // (dim, entity tag) → physical group keys (tag and, if any, name).
    let mut entity_groups: HashMap<(i32, i32), Vec<String>> = HashMap::new();
    if let Some(ent) = &data.entities {
        let mut add = |dim: i32, tag: i32, phys: &[i32]| {
            let keys = entity_groups.entry((dim, tag)).or_default();
            for &p in phys {
                keys.push(p.to_string());
                if let Some(n) = names.get(&(dim, p)) {
                    keys.push(n.clone());
                }
            }
        };
        for p in &ent.points {
            add(0, p.tag, &p.physical_tags);
        }
        for c in &ent.curves {
            add(1, c.tag, &c.physical_tags);
        }
        for s in &ent.surfaces {
            add(2, s.tag, &s.physical_tags);
        }
        for v in &ent.volumes {
            add(3, v.tag, &v.physical_tags);
        }
    }
    let nodes = data
        .nodes
        .as_ref()
        .ok_or_else(|| msh_error("the file has no $Nodes section"))?;
    let mut mesh = FemMesh::new();
    let mut index: HashMap<u64, usize> = HashMap::new();
    let mut next_tag = nodes.min_node_tag;
    for block in &nodes.node_blocks {
        let mut tags: Vec<(u64, usize)> = match &block.node_tags {
            Some(map) => map.iter().map(|(&t, &i)| (t, i)).collect(),
            None => (0..block.nodes.len())
                .map(|i| (next_tag + i as u64, i))
                .collect(),
        };
        tags.sort_unstable();
        let first = mesh.node_count();
        for n in &block.nodes {
            mesh.add_node([n.x, n.y, n.z]);
        }
        for (t, i) in tags {
            index.insert(t, first + i);
        }
        next_tag += block.nodes.len() as u64;
    }
    let elements = data
        .elements
        .as_ref()
        .ok_or_else(|| msh_error("the file has no $Elements section"))?;
    let mut used = vec![false; groups.shells.len() + groups.frames.len() + groups.supports.len()];
    let mut fixes: Vec<(usize, usize)> = Vec::new();
    for block in &elements.element_blocks {
        let keys = entity_groups
            .get(&(block.entity_dim, block.entity_tag))
            .cloned()
            .unwrap_or_default();
        let node_of = |tag: &u64| {
            index.get(tag).copied().ok_or_else(|| {
                msh_error(format!(
                    "an element refers to node tag {tag}, which is not in $Nodes"
                ))
            })
        };
        // An entity may be in several support groups (e.g. all bearings, and the fixed ones).
        for (s, (g, dofs)) in groups.supports.iter().enumerate() {
            if !keys.iter().any(|k| k == g) {
                continue;
            }
            used[groups.shells.len() + groups.frames.len() + s] = true;
            for el in &block.elements {
                for t in &el.nodes {
                    let n = node_of(t)?;
                    fixes.extend(dofs.iter().map(|&d| (n, d)));
                }
            }
        }
        match block.element_type {
            ElementType::Qua4 => {
                if let Some(s) = find(&groups.shells, &keys) {
                    used[s] = true;
                    for el in &block.elements {
                        let ns: Vec<usize> =
                            el.nodes.iter().map(node_of).collect::<Result<_, _>>()?;
                        let quad = deck_order(&mesh, [ns[0], ns[1], ns[2], ns[3]]);
                        mesh.add_shell(quad, groups.shells[s].1)?;
                    }
                }
            }
            ElementType::Lin2 => {
                if let Some(f) = find(&groups.frames, &keys) {
                    used[groups.shells.len() + f] = true;
                    let g = groups.frames[f].1;
                    for el in &block.elements {
                        let [ta, tb] = el.nodes.as_slice() else {
                            return Err(msh_error(format!(
                                "a line has {} nodes, not 2",
                                el.nodes.len()
                            )));
                        };
                        let (a, b) = (node_of(ta)?, node_of(tb)?);
                        mesh.add_frame([a, b], g.section, g.offsets, g.up)?;
                    }
                }
            }
            other => {
                let listed =
                    find(&groups.shells, &keys).is_some() || find(&groups.frames, &keys).is_some();
                if listed {
                    return Err(msh_error(format!(
                        "physical group {keys:?} holds {other:?} elements: shells must be 4-node \
                         quadrangles (Qua4) and frames 2-node lines (Lin2)"
                    )));
                }
            }
        }
    }
    let all: Vec<&String> = groups
        .shells
        .iter()
        .map(|g| &g.0)
        .chain(groups.frames.iter().map(|g| &g.0))
        .chain(groups.supports.iter().map(|g| &g.0))
        .collect();
    if let Some(k) = used.iter().position(|u| !u) {
        return Err(msh_error(format!(
            "physical group `{}` has no elements in the file (groups there: {:?})",
            all[k],
            names.values().collect::<Vec<_>>()
        )));
    }
    for (n, d) in fixes {
        if d < NODE_DOFS {
            mesh.fix(n, d);
        }
    }
    Ok(mesh)
}

/// For a quadrangle in a z = const plane: counter-clockwise seen from +z,
/// starting at the corner whose first edge runs along +x. Others unchanged.
fn deck_order(mesh: &FemMesh, q: [usize; 4]) -> [usize; 4] {
    let p = |i: usize| mesh.nodes[q[i]];
    let z0 = p(0)[2];
    let scale = (0..4)
        .map(|i| (p(i)[0] - p(0)[0]).abs() + (p(i)[1] - p(0)[1]).abs())
        .fold(0.0, f64::max);
    if (0..4).any(|i| (p(i)[2] - z0).abs() > 1e-9 * scale) {
        return q;
    }
    // Signed area from above: negative means clockwise.
    let area: f64 = (0..4)
        .map(|i| {
            let (a, b) = (p(i), p((i + 1) % 4));
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    let q = if area < 0.0 {
        [q[0], q[3], q[2], q[1]]
    } else {
        q
    };
    let pos = |i: usize| mesh.nodes[q[i]];
    for k in 0..4 {
        let (a, b) = (pos(k), pos((k + 1) % 4));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        if dx > 0.0 && dy.abs() <= 1e-9 * dx {
            return [q[k], q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]];
        }
    }
    q
}
