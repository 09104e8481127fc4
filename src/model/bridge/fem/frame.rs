//! The 3-D Euler–Bernoulli frame element: 2 nodes × 6 dofs (u, v, w, θx, θy,
//! θz) = 12, axial EA, Saint-Venant torsion GJ, bending EI_y (in the local
//! x–z plane) and EI_z (local x–y plane); consistent mass including the
//! torsional polar inertia ρ I_p, I_p = I_y + I_z (no rotary inertia of
//! bending, consistent with Euler–Bernoulli).
//!
//! Local axes: x from end A to end B (the offset ends), z the part of the
//! orientation vector `up` normal to x, y = z × x. For a girder along the
//! global x with `up` = global z the local axes are the global ones.
//!
//! Rigid offsets: the element's ends sit at node + e (e.g. a girder centroid
//! e = (0, 0, −d) below a deck node). The end motion follows the node's rigid
//! link, u_end = u_node + θ × e, θ_end = θ_node, so the global element matrix
//! is Tᵀ K_local T with T = R · [[I, −\[e\]×], [0, I]] per end.

use nalgebra::{Matrix3, SMatrix, Vector3};

/// Dofs of the frame element, 2 × 6.
pub const FRAME_DOFS: usize = 12;

/// A 12 × 12 frame element matrix, dof order node A (u, v, w, θx, θy, θz), node B.
pub type FrameMatrix = [[f64; FRAME_DOFS]; FRAME_DOFS];

/// Cross-section and material of a prismatic frame member.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSection {
    /// Young's modulus E \[Pa\].
    pub e: f64,
    /// Shear modulus G \[Pa\].
    pub g: f64,
    /// Area A \[m²\].
    pub area: f64,
    /// Second moment about the local y axis I_y \[m⁴\] (vertical bending of a girder).
    pub iy: f64,
    /// Second moment about the local z axis I_z \[m⁴\] (lateral bending).
    pub iz: f64,
    /// Saint-Venant torsion constant J \[m⁴\].
    pub j: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

/// Why a frame element could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FrameElementError {
    /// The two offset ends coincide.
    #[error("frame element of length {length} m: its ends (with offsets) must be apart")]
    ZeroLength {
        /// Distance between the offset ends \[m\].
        length: f64,
    },
    /// The orientation vector is (nearly) parallel to the element axis.
    #[error("the orientation vector {up:?} is parallel to the frame element axis {axis:?}")]
    Orientation {
        /// Orientation vector (global).
        up: [f64; 3],
        /// Element axis (unit, global).
        axis: [f64; 3],
    },
}

/// One frame element placed in space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameElement {
    /// Length between the offset ends \[m\].
    pub length: f64,
    /// Rows: local x, y, z axes in global components.
    rotation: Matrix3<f64>,
    /// Offsets e_A, e_B (global) \[m\].
    offsets: [Vector3<f64>; 2],
}

impl FrameElement {
    /// The element between nodes at `a`, `b` \[m\] with offsets `e_a`, `e_b`
    /// \[m\] (global components) and orientation vector `up`.
    pub fn new(
        a: [f64; 3],
        b: [f64; 3],
        e_a: [f64; 3],
        e_b: [f64; 3],
        up: [f64; 3],
    ) -> Result<Self, FrameElementError> {
        let (ea, eb) = (Vector3::from(e_a), Vector3::from(e_b));
        let d = (Vector3::from(b) + eb) - (Vector3::from(a) + ea);
        let length = d.norm();
        if !(length.is_finite() && length > 0.0) {
            return Err(FrameElementError::ZeroLength { length });
        }
        let x = d / length;
        let upv = Vector3::from(up);
        let zr = upv - x * upv.dot(&x);
        if zr.norm() <= 1e-9 * upv.norm() || !zr.norm().is_finite() {
            return Err(FrameElementError::Orientation {
                up,
                axis: [x[0], x[1], x[2]],
            });
        }
        let z = zr.normalize();
        let y = z.cross(&x);
        let rotation = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
        Ok(Self {
            length,
            rotation,
            offsets: [ea, eb],
        })
    }

    /// Local stiffness (12 × 12) in the element axes, at the offset ends.
    pub fn local_stiffness(&self, s: &FrameSection) -> FrameMatrix {
        let l = self.length;
        let mut k = [[0.0; FRAME_DOFS]; FRAME_DOFS];
        bar(&mut k, [0, 6], s.e * s.area / l);
        bar(&mut k, [3, 9], s.g * s.j / l);
        // x–y plane: v with slope θz = v'; x–z plane: w with slope −θy = w'.
        let kb = beam_stiffness(s.e * s.iz, l);
        hermite_block(&mut k, &kb, [1, 5, 7, 11], 1.0);
        let kb = beam_stiffness(s.e * s.iy, l);
        hermite_block(&mut k, &kb, [2, 4, 8, 10], -1.0);
        k
    }

    /// Local consistent mass (12 × 12): ρAL/6 [[2, 1], [1, 2]] axially,
    /// ρI_pL/6 [[2, 1], [1, 2]] in torsion, ρAL/420 [156, 22L, …] in bending.
    pub fn local_mass(&self, s: &FrameSection) -> FrameMatrix {
        let l = self.length;
        let m_l = s.density * s.area;
        let mut m = [[0.0; FRAME_DOFS]; FRAME_DOFS];
        let c = m_l * l / 6.0;
        for (p, q, f) in [(0, 0, 2.0), (0, 6, 1.0), (6, 0, 1.0), (6, 6, 2.0)] {
            m[p][q] += c * f;
        }
        let ct = s.density * (s.iy + s.iz) * l / 6.0;
        for (p, q, f) in [(3, 3, 2.0), (3, 9, 1.0), (9, 3, 1.0), (9, 9, 2.0)] {
            m[p][q] += ct * f;
        }
        let mb = beam_mass(m_l, l);
        hermite_block(&mut m, &mb, [1, 5, 7, 11], 1.0);
        hermite_block(&mut m, &mb, [2, 4, 8, 10], -1.0);
        m
    }

    /// T (12 × 12): element-local end dofs from the global node dofs (module docs).
    pub fn transformation(&self) -> SMatrix<f64, FRAME_DOFS, FRAME_DOFS> {
        let mut t = SMatrix::<f64, FRAME_DOFS, FRAME_DOFS>::zeros();
        let r = self.rotation;
        for end in 0..2 {
            let e = self.offsets[end];
            // u_end = u + θ × e = u − [e]× θ
            let s = -e.cross_matrix();
            let rs = r * s;
            let o = 6 * end;
            t.fixed_view_mut::<3, 3>(o, o).copy_from(&r);
            t.fixed_view_mut::<3, 3>(o, o + 3).copy_from(&rs);
            t.fixed_view_mut::<3, 3>(o + 3, o + 3).copy_from(&r);
        }
        t
    }

    /// Global stiffness Tᵀ K_local T (12 × 12) on the two nodes' dofs.
    pub fn stiffness(&self, s: &FrameSection) -> FrameMatrix {
        self.rotated_to_global(&self.local_stiffness(s))
    }

    /// Global consistent mass Tᵀ M_local T (12 × 12) on the two nodes' dofs.
    pub fn mass(&self, s: &FrameSection) -> FrameMatrix {
        self.rotated_to_global(&self.local_mass(s))
    }

    fn rotated_to_global(&self, local: &FrameMatrix) -> FrameMatrix {
        let t = self.transformation();
        let kl = SMatrix::<f64, FRAME_DOFS, FRAME_DOFS>::from_fn(|i, j| local[i][j]);
        let kg = t.transpose() * kl * t;
        std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (kg[(i, j)] + kg[(j, i)])))
    }
}

fn bar(k: &mut FrameMatrix, dofs: [usize; 2], c: f64) {
    k[dofs[0]][dofs[0]] += c;
    k[dofs[1]][dofs[1]] += c;
    k[dofs[0]][dofs[1]] -= c;
    k[dofs[1]][dofs[0]] -= c;
}

/// Euler–Bernoulli bending stiffness on (w₁, w₁′, w₂, w₂′).
fn beam_stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / l.powi(3);
    let (l2, l1) = (l * l, l);
    [
        [12.0 * c, 6.0 * l1 * c, -12.0 * c, 6.0 * l1 * c],
        [6.0 * l1 * c, 4.0 * l2 * c, -6.0 * l1 * c, 2.0 * l2 * c],
        [-12.0 * c, -6.0 * l1 * c, 12.0 * c, -6.0 * l1 * c],
        [6.0 * l1 * c, 2.0 * l2 * c, -6.0 * l1 * c, 4.0 * l2 * c],
    ]
}

/// Consistent bending mass on (w₁, w₁′, w₂, w₂′).
fn beam_mass(m: f64, l: f64) -> [[f64; 4]; 4] {
    let c = m * l / 420.0;
    let l2 = l * l;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Adds a (w, w′) Hermite block at `dofs`, the slope dofs being `sign` × the
/// frame rotation (+θz = v′, −θy = w′).
fn hermite_block(k: &mut FrameMatrix, kb: &[[f64; 4]; 4], dofs: [usize; 4], sign: f64) {
    let sg = [1.0, sign, 1.0, sign];
    for i in 0..4 {
        for j in 0..4 {
            k[dofs[i]][dofs[j]] += sg[i] * sg[j] * kb[i][j];
        }
    }
}
