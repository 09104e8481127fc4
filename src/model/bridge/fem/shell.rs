//! The rectangular flat shell element: 4 nodes × 6 dofs (u, v, w, θx, θy, θz)
//! = 24 dofs, the superposition of three uncoupled parts in the element's own
//! plane (local x along edge 0→1, local y along edge 0→3):
//!
//! - **Bending**: the ACM (Adini–Clough–Melosh, 1961–63) 12-dof rectangular
//!   Kirchhoff plate over (w, θx, θy) with θx = ∂w/∂y, θy = −∂w/∂x: the
//!   12-term polynomial 1, x, y, x², xy, y², x³, x²y, xy², y³, x³y, xy³.
//!   Non-conforming (the normal slope is not continuous across an edge), but
//!   it passes the constant-curvature patch test, so it converges (O(h²) in
//!   the frequencies).
//! - **Membrane**: bilinear Q4 in plane stress with Wilson's incompatible
//!   modes (1 − s², 1 − t² per displacement component; "Q6"), condensed
//!   statically. On rectangles Q6 passes the constant-strain patch test and
//!   represents in-plane bending exactly, so the deck's in-plane flexure
//!   (lateral modes, composite action over girders) is free of the Q4's shear
//!   locking.
//! - **Drilling**: θz has no physical stiffness in a flat shell. A penalty
//!   γ Σᵢ (θz,i − ωᵢ)² ties each node's θz to the membrane's infinitesimal
//!   rotation ω = ½(∂v/∂x − ∂u/∂y) at that node, with γ = α G t A / 4,
//!   α = [`DRILLING_FACTOR`] = 10⁻³. Tied to ω (not to ground), it keeps the
//!   in-plane rigid rotation energy-free (exactly 6 zero-energy modes); small,
//!   it changes the membrane stiffness by O(α).
//!
//! Mass: consistent for bending (ρt ∫ N_w N_wᵀ over the ACM w interpolation;
//! no rotary inertia ρt³/12, negligible for a thin deck) and for the membrane
//! (bilinear functions; the incompatible modes carry no mass), plus a lumped
//! drilling inertia α ρ t A (a² + b²)/48 per node with the same α, so that the
//! spurious drilling modes sit at element shear-wave frequencies, far above
//! the modes a bridge keeps, and M is positive definite for the dense solver.

// Index loops mirror the quadrature sums and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};

/// Dofs per node: u, v, w, θx, θy, θz.
pub const NODE_DOFS: usize = 6;
/// Dofs of the shell element, 4 × 6.
pub const SHELL_DOFS: usize = 24;
/// Bending dofs of the ACM plate part, 4 × (w, θx, θy).
pub const ACM_DOFS: usize = 12;
/// Drilling penalty and inertia factor α [-] (module docs).
pub const DRILLING_FACTOR: f64 = 1e-3;

/// A 24 × 24 element matrix, dof order node 0 (u, v, w, θx, θy, θz), node 1, …
pub type ShellMatrix = [[f64; SHELL_DOFS]; SHELL_DOFS];

/// Local corners (ξ, η) ∈ {0, 1}² of nodes 0..4, counter-clockwise.
pub const CORNERS: [(f64, f64); 4] = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];

/// Material and thickness of a homogeneous isotropic shell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellSection {
    /// Young's modulus E \[Pa\].
    pub e: f64,
    /// Poisson's ratio ν \[-\].
    pub nu: f64,
    /// Thickness t \[m\].
    pub thickness: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

impl ShellSection {
    /// Flexural rigidity D = E t³ / 12(1 − ν²) [N m].
    pub fn flexural_rigidity(&self) -> f64 {
        self.e * self.thickness.powi(3) / (12.0 * (1.0 - self.nu * self.nu))
    }

    /// Shear modulus G = E / 2(1 + ν) \[Pa\].
    pub fn shear_modulus(&self) -> f64 {
        self.e / (2.0 * (1.0 + self.nu))
    }
}

/// 4-point Gauss–Legendre rule on [0, 1]: exact to degree 7 (the ACM mass
/// integrand has degree 6 per variable).
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The ACM polynomial basis at (ξ, η) and its derivatives, as
/// `[P, P_ξ, P_η, P_ξξ, P_ηη, P_ξη]`, 12 terms each.
fn acm_basis(xi: f64, eta: f64) -> [[f64; 12]; 6] {
    let (x, y) = (xi, eta);
    let (x2, y2, x3, y3) = (x * x, y * y, x * x * x, y * y * y);
    [
        [
            1.0,
            x,
            y,
            x2,
            x * y,
            y2,
            x3,
            x2 * y,
            x * y2,
            y3,
            x3 * y,
            x * y3,
        ],
        [
            0.0,
            1.0,
            0.0,
            2.0 * x,
            y,
            0.0,
            3.0 * x2,
            2.0 * x * y,
            y2,
            0.0,
            3.0 * x2 * y,
            y3,
        ],
        [
            0.0,
            0.0,
            1.0,
            0.0,
            x,
            2.0 * y,
            0.0,
            x2,
            2.0 * x * y,
            3.0 * y2,
            x3,
            3.0 * x * y2,
        ],
        [
            0.0,
            0.0,
            0.0,
            2.0,
            0.0,
            0.0,
            6.0 * x,
            2.0 * y,
            0.0,
            0.0,
            6.0 * x * y,
            0.0,
        ],
        [
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            2.0,
            0.0,
            0.0,
            2.0 * x,
            6.0 * y,
            0.0,
            6.0 * x * y,
        ],
        [
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            2.0 * x,
            2.0 * y,
            0.0,
            3.0 * x2,
            3.0 * y2,
        ],
    ]
}

/// A rectangular shell element a × b in its own plane (module docs). All
/// elements of a uniform mesh are equal, so one value serves them all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellElement {
    /// Side along local x, a \[m\].
    pub a: f64,
    /// Side along local y, b \[m\].
    pub b: f64,
    /// C⁻¹: ACM polynomial coefficients from the 12 bending dofs.
    c_inv: [[f64; 12]; 12],
}

/// Why an element could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ShellElementError {
    /// A side is not a positive finite length.
    #[error("shell element sides a = {a} m, b = {b} m must be finite and > 0")]
    Sides {
        /// Side a \[m\].
        a: f64,
        /// Side b \[m\].
        b: f64,
    },
}

impl ShellElement {
    /// The element with sides `a` × `b` \[m\].
    pub fn new(a: f64, b: f64) -> Result<Self, ShellElementError> {
        if !(a.is_finite() && b.is_finite() && a > 0.0 && b > 0.0) {
            return Err(ShellElementError::Sides { a, b });
        }
        // Rows: the nodal dofs (w, θx = w_y = P_η / b, θy = −w_x = −P_ξ / a)
        // of each basis term.
        let mut c = SMatrix::<f64, 12, 12>::zeros();
        for (i, &(xi, eta)) in CORNERS.iter().enumerate() {
            let p = acm_basis(xi, eta);
            for j in 0..12 {
                c[(3 * i, j)] = p[0][j];
                c[(3 * i + 1, j)] = p[2][j] / b;
                c[(3 * i + 2, j)] = -p[1][j] / a;
            }
        }
        // C is the classical non-singular ACM interpolation matrix for any
        // a, b > 0; LU with partial pivoting inverts it to rounding.
        let inv = c
            .lu()
            .try_inverse()
            .ok_or(ShellElementError::Sides { a, b })?;
        let mut c_inv = [[0.0; 12]; 12];
        for (i, row) in c_inv.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = inv[(i, j)];
            }
        }
        Ok(Self { a, b, c_inv })
    }

    /// Area a b \[m²\].
    pub fn area(&self) -> f64 {
        self.a * self.b
    }

    /// ACM interpolation at (ξ, η) = (x/a, y/b) ∈ [0, 1]²: per bending dof
    /// (node-major, (w, θx, θy)) the values N_k, ∂N_k/∂x [1/m] and
    /// ∂N_k/∂y [1/m], so that w = Σ N_k q_k. Allocates nothing.
    pub fn bending_shape(&self, xi: f64, eta: f64) -> ([f64; 12], [f64; 12], [f64; 12]) {
        let p = acm_basis(xi, eta);
        let (mut n, mut nx, mut ny) = ([0.0; 12], [0.0; 12], [0.0; 12]);
        for k in 0..12 {
            for j in 0..12 {
                let c = self.c_inv[j][k];
                n[k] += p[0][j] * c;
                nx[k] += p[1][j] * c / self.a;
                ny[k] += p[2][j] * c / self.b;
            }
        }
        (n, nx, ny)
    }

    /// Curvature rows (w_xx, w_yy, 2 w_xy) [1/m²] per bending dof at (ξ, η).
    fn curvature(&self, xi: f64, eta: f64) -> [[f64; 12]; 3] {
        let p = acm_basis(xi, eta);
        let mut bm = [[0.0; 12]; 3];
        let (a2, b2, ab) = (self.a * self.a, self.b * self.b, self.a * self.b);
        for k in 0..12 {
            for j in 0..12 {
                let c = self.c_inv[j][k];
                bm[0][k] += p[3][j] * c / a2;
                bm[1][k] += p[4][j] * c / b2;
                bm[2][k] += 2.0 * p[5][j] * c / ab;
            }
        }
        bm
    }

    /// ACM bending stiffness (12 × 12, node-major (w, θx, θy)):
    /// ∫ Bᵀ D B dA with B the curvature rows and D the isotropic plate law.
    pub fn bending_stiffness(&self, s: &ShellSection) -> [[f64; 12]; 12] {
        let d0 = s.flexural_rigidity();
        let d = [
            [d0, s.nu * d0, 0.0],
            [s.nu * d0, d0, 0.0],
            [0.0, 0.0, 0.5 * (1.0 - s.nu) * d0],
        ];
        let mut k = [[0.0; 12]; 12];
        for &(xi, wx) in &GAUSS4 {
            for &(eta, wy) in &GAUSS4 {
                let bm = self.curvature(xi, eta);
                let w = wx * wy * self.area();
                for i in 0..12 {
                    let db: [f64; 3] =
                        std::array::from_fn(|r| (0..3).map(|c| d[r][c] * bm[c][i]).sum());
                    for j in 0..12 {
                        k[i][j] += w * (0..3).map(|r| db[r] * bm[r][j]).sum::<f64>();
                    }
                }
            }
        }
        k
    }

    /// ACM consistent bending mass ρt ∫ N Nᵀ dA (12 × 12).
    pub fn bending_mass(&self, s: &ShellSection) -> [[f64; 12]; 12] {
        let mut m = [[0.0; 12]; 12];
        let rho_t = s.density * s.thickness;
        for &(xi, wx) in &GAUSS4 {
            for &(eta, wy) in &GAUSS4 {
                let (n, _, _) = self.bending_shape(xi, eta);
                let w = wx * wy * self.area() * rho_t;
                for i in 0..12 {
                    for j in 0..12 {
                        m[i][j] += w * n[i] * n[j];
                    }
                }
            }
        }
        m
    }

    /// Q6 membrane stiffness (8 × 8, node-major (u, v)), incompatible modes
    /// condensed: K = K_cc − K_ci K_ii⁻¹ K_ic, 2 × 2 Gauss (exact on a rectangle).
    pub fn membrane_stiffness(&self, s: &ShellSection) -> [[f64; 8]; 8] {
        let f = s.e * s.thickness / (1.0 - s.nu * s.nu);
        let d = [
            [f, s.nu * f, 0.0],
            [s.nu * f, f, 0.0],
            [0.0, 0.0, 0.5 * (1.0 - s.nu) * f],
        ];
        let g = 1.0 / 3f64.sqrt();
        let mut k = SMatrix::<f64, 12, 12>::zeros();
        for &sg in &[-g, g] {
            for &tg in &[-g, g] {
                // Strain rows (ε_x, ε_y, γ_xy) over 8 nodal + 4 incompatible dofs.
                let mut bm = SMatrix::<f64, 3, 12>::zeros();
                for (i, &(cx, cy)) in CORNERS.iter().enumerate() {
                    let (si, ti) = (2.0 * cx - 1.0, 2.0 * cy - 1.0);
                    let dx = 0.25 * si * (1.0 + tg * ti) * 2.0 / self.a;
                    let dy = 0.25 * ti * (1.0 + sg * si) * 2.0 / self.b;
                    bm[(0, 2 * i)] = dx;
                    bm[(1, 2 * i + 1)] = dy;
                    bm[(2, 2 * i)] = dy;
                    bm[(2, 2 * i + 1)] = dx;
                }
                // Incompatible modes P1 = 1 − s², P2 = 1 − t² for u (8, 9) and v (10, 11).
                let (p1x, p2y) = (-2.0 * sg * 2.0 / self.a, -2.0 * tg * 2.0 / self.b);
                bm[(0, 8)] = p1x;
                bm[(2, 9)] = p2y;
                bm[(1, 11)] = p2y;
                bm[(2, 10)] = p1x;
                let dm = SMatrix::<f64, 3, 3>::from_fn(|r, c| d[r][c]);
                // Weights 1 × 1 on [−1, 1]², Jacobian ab/4.
                k += bm.transpose() * dm * bm * (0.25 * self.area());
            }
        }
        let kcc = k.fixed_view::<8, 8>(0, 0).into_owned();
        let kci = k.fixed_view::<8, 4>(0, 8).into_owned();
        let kii = k.fixed_view::<4, 4>(8, 8).into_owned();
        // K_ii is the positive definite energy of the four bubble modes.
        let kii_inv = kii
            .cholesky()
            .map(|c| c.inverse())
            .unwrap_or_else(SMatrix::<f64, 4, 4>::zeros);
        let kc = kcc - kci * kii_inv * kci.transpose();
        std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (kc[(i, j)] + kc[(j, i)])))
    }

    /// Bilinear consistent membrane mass for one displacement component
    /// (4 × 4): ρt ab/36 [[4, 2, 1, 2], …] (node order counter-clockwise).
    pub fn membrane_mass(&self, s: &ShellSection) -> [[f64; 4]; 4] {
        let c = s.density * s.thickness * self.area() / 36.0;
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let (xi, yi) = CORNERS[i];
                let (xj, yj) = CORNERS[j];
                let fx = if xi == xj { 2.0 } else { 1.0 };
                let fy = if yi == yj { 2.0 } else { 1.0 };
                c * fx * fy
            })
        })
    }

    /// The drilling penalty rows g_i (module docs): θz,i − ωᵢ over the 24 dofs.
    fn drilling_rows(&self) -> [SVector<f64, SHELL_DOFS>; 4] {
        std::array::from_fn(|node| {
            let (s0, t0) = (2.0 * CORNERS[node].0 - 1.0, 2.0 * CORNERS[node].1 - 1.0);
            let mut g = SVector::<f64, SHELL_DOFS>::zeros();
            g[NODE_DOFS * node + 5] = 1.0;
            for (i, &(cx, cy)) in CORNERS.iter().enumerate() {
                let (si, ti) = (2.0 * cx - 1.0, 2.0 * cy - 1.0);
                let dx = 0.25 * si * (1.0 + t0 * ti) * 2.0 / self.a;
                let dy = 0.25 * ti * (1.0 + s0 * si) * 2.0 / self.b;
                // ω = ½(v_x − u_y)
                g[NODE_DOFS * i] += 0.5 * dy;
                g[NODE_DOFS * i + 1] -= 0.5 * dx;
            }
            g
        })
    }

    /// The 24 × 24 stiffness in the element's own axes (module docs).
    pub fn stiffness(&self, s: &ShellSection) -> ShellMatrix {
        let mut k = [[0.0; SHELL_DOFS]; SHELL_DOFS];
        let kb = self.bending_stiffness(s);
        let km = self.membrane_stiffness(s);
        for i in 0..12 {
            for j in 0..12 {
                k[bending_dof(i)][bending_dof(j)] += kb[i][j];
            }
        }
        for i in 0..8 {
            for j in 0..8 {
                k[membrane_dof(i)][membrane_dof(j)] += km[i][j];
            }
        }
        let gamma = DRILLING_FACTOR * s.shear_modulus() * s.thickness * self.area() / 4.0;
        for g in self.drilling_rows() {
            for i in 0..SHELL_DOFS {
                if g[i] == 0.0 {
                    continue;
                }
                for j in 0..SHELL_DOFS {
                    k[i][j] += gamma * g[i] * g[j];
                }
            }
        }
        symmetrised(k)
    }

    /// The 24 × 24 consistent mass in the element's own axes (module docs).
    pub fn mass(&self, s: &ShellSection) -> ShellMatrix {
        let mut m = [[0.0; SHELL_DOFS]; SHELL_DOFS];
        let mb = self.bending_mass(s);
        for i in 0..12 {
            for j in 0..12 {
                m[bending_dof(i)][bending_dof(j)] += mb[i][j];
            }
        }
        let mm = self.membrane_mass(s);
        for i in 0..4 {
            for j in 0..4 {
                for c in 0..2 {
                    m[NODE_DOFS * i + c][NODE_DOFS * j + c] += mm[i][j];
                }
            }
        }
        let drill = DRILLING_FACTOR
            * s.density
            * s.thickness
            * self.area()
            * (self.a * self.a + self.b * self.b)
            / 48.0;
        for i in 0..4 {
            m[NODE_DOFS * i + 5][NODE_DOFS * i + 5] += drill;
        }
        symmetrised(m)
    }
}

/// Shell dof (0..24) of ACM bending dof `k` (0..12: node-major w, θx, θy).
pub fn bending_dof(k: usize) -> usize {
    NODE_DOFS * (k / 3) + 2 + k % 3
}

/// Shell dof (0..24) of membrane dof `k` (0..8: node-major u, v).
pub fn membrane_dof(k: usize) -> usize {
    NODE_DOFS * (k / 2) + k % 2
}

/// ½(A + Aᵀ): removes the quadrature's rounding asymmetry, so that assembled
/// matrices are symmetric to the bit.
fn symmetrised(a: ShellMatrix) -> ShellMatrix {
    std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (a[i][j] + a[j][i])))
}
