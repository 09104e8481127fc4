//! The conforming rectangular Kirchhoff plate element of Bogner, Fox and
//! Schmit (BFS, 1965): 4 nodes, 16 dofs, bicubic Hermite products.
//!
//! Each node carries `w` [m, up positive], `∂w/∂x` \[-\], `∂w/∂y` \[-\] and
//! `∂²w/∂x∂y` [1/m]. Every shape function is a product `H_a(x) H_b(y)` of
//! 1-D cubic Hermite functions, so `w` and both slopes are continuous across
//! element edges (exact C¹, a conforming element) and the element holds every
//! complete quadratic `w` exactly (constant curvature: the patch test). The
//! rigid motions `w = 1, x, y` are its only zero-energy modes.
//!
//! Stiffness from the Kirchhoff bending energy (Timoshenko & Woinowsky-Krieger,
//! eq. 117):
//! `U = ½ ∫ D [w_xx² + w_yy² + 2ν w_xx w_yy + 2(1−ν) w_xy²] dA`,
//! `D = E h³ / 12(1−ν²)`; consistent mass `M = ρh ∫ N Nᵀ dA`. Because the
//! functions are products, both integrals split into products of 1-D
//! integrals, computed exactly by 4-point Gauss–Legendre (exact to degree 7;
//! the integrands are at most degree 6).
//!
//! Nothing here knows of meshes, supports or modes (see [`super::mesh`]).

/// Dofs per node: `w`, `∂w/∂x`, `∂w/∂y`, `∂²w/∂x∂y`.
pub const NODE_DOFS: usize = 4;

/// Dofs per element: 4 nodes × 4.
pub const ELEMENT_DOFS: usize = 16;

/// A 16 × 16 element matrix, row-major.
pub type ElementMatrix = [[f64; ELEMENT_DOFS]; ELEMENT_DOFS];

/// Element nodes, counter-clockwise from (x₀, y₀): the (x end, y end) of each,
/// 0 at the low coordinate and 1 at the high one.
pub const NODE_CORNERS: [(usize, usize); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];

/// Per node dof: (x derivative order, y derivative order) of `w` it holds.
const DOF_ORDERS: [(usize, usize); NODE_DOFS] = [(0, 0), (1, 0), (0, 1), (1, 1)];

/// 4-point Gauss–Legendre points on [0, 1] and their weights.
const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

pub use crate::model::bridge::hermite::hermite_1d;

/// The 1-D integrals over [0, h] that the element matrices are made of:
/// `mass = ∫ H Hᵀ`, `slope = ∫ H′ H′ᵀ`, `curv = ∫ H″ H″ᵀ`, `mixed = ∫ H″ Hᵀ`.
struct Integrals1d {
    mass: [[f64; 4]; 4],
    slope: [[f64; 4]; 4],
    curv: [[f64; 4]; 4],
    mixed: [[f64; 4]; 4],
}

impl Integrals1d {
    fn new(h: f64) -> Self {
        let mut out = Self {
            mass: [[0.0; 4]; 4],
            slope: [[0.0; 4]; 4],
            curv: [[0.0; 4]; 4],
            mixed: [[0.0; 4]; 4],
        };
        for (xi, w) in GAUSS4 {
            let (n, d1, d2) = hermite_1d(xi, h);
            let w = w * h;
            for a in 0..4 {
                for c in 0..4 {
                    out.mass[a][c] += w * n[a] * n[c];
                    out.slope[a][c] += w * d1[a] * d1[c];
                    out.curv[a][c] += w * d2[a] * d2[c];
                    out.mixed[a][c] += w * d2[a] * n[c];
                }
            }
        }
        out
    }
}

/// Element dof k (node-major, [`NODE_CORNERS`] × (w, w_x, w_y, w_xy)) as
/// its pair of 1-D Hermite indices (along x, along y).
pub(super) fn split(k: usize) -> (usize, usize) {
    let (ex, ey) = NODE_CORNERS[k / NODE_DOFS];
    let (tx, ty) = DOF_ORDERS[k % NODE_DOFS];
    (2 * ex + tx, 2 * ey + ty)
}

/// An element matrix from its entry for the 1-D index pairs of p and q,
/// evaluated on the upper triangle and mirrored, so that it is symmetric to
/// the last bit (the 1-D quadrature sums are not, by rounding).
// Index loops: the entry is written at (p, q) and mirrored to (q, p).
#[allow(clippy::needless_range_loop)]
fn symmetric(entry: impl Fn((usize, usize), (usize, usize)) -> f64) -> ElementMatrix {
    let mut out = [[0.0; ELEMENT_DOFS]; ELEMENT_DOFS];
    for p in 0..ELEMENT_DOFS {
        for q in p..ELEMENT_DOFS {
            let v = entry(split(p), split(q));
            out[p][q] = v;
            out[q][p] = v;
        }
    }
    out
}

/// One BFS element of size `hx` × `hy` \[m\] (all elements of a uniform mesh
/// share it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BfsElement {
    /// Length along x \[m\].
    pub hx: f64,
    /// Width along y \[m\].
    pub hy: f64,
}

impl BfsElement {
    /// An element of `hx` × `hy` \[m\]; the caller guarantees both are positive.
    pub fn new(hx: f64, hy: f64) -> Self {
        Self { hx, hy }
    }

    /// Bending stiffness `K_e` [N/m …] for flexural rigidity `d` = D [N m]
    /// and Poisson's ratio `nu` \[-\]:
    /// `K_pq = D [Kx My + Mx Ky + ν (Cx_ac Cy_db + Cx_ca Cy_bd) + 2(1−ν) Gx Gy]`
    /// with p = (a, b), q = (c, d) the 1-D index pairs (module docs).
    pub fn stiffness(&self, d: f64, nu: f64) -> ElementMatrix {
        let (ix, iy) = (Integrals1d::new(self.hx), Integrals1d::new(self.hy));
        symmetric(|(a, b), (c, e)| {
            d * (ix.curv[a][c] * iy.mass[b][e]
                + ix.mass[a][c] * iy.curv[b][e]
                + nu * (ix.mixed[a][c] * iy.mixed[e][b] + ix.mixed[c][a] * iy.mixed[b][e])
                + 2.0 * (1.0 - nu) * ix.slope[a][c] * iy.slope[b][e])
        })
    }

    /// Consistent mass `M_e = ρh ∫ N Nᵀ dA` [kg …] for mass per area
    /// `rho_h` = ρh [kg/m²].
    pub fn mass(&self, rho_h: f64) -> ElementMatrix {
        let (ix, iy) = (Integrals1d::new(self.hx), Integrals1d::new(self.hy));
        symmetric(|(a, b), (c, e)| rho_h * ix.mass[a][c] * iy.mass[b][e])
    }

    /// Shape functions at local coordinates ξ = (x − x₀)/hx, η = (y − y₀)/hy
    /// in [0, 1]: values N_k [-, m or m² for the derivative dofs] and their x
    /// slopes ∂N_k/∂x, so that `w = Σ N_k u_k` and `∂w/∂x = Σ ∂N_k/∂x u_k`.
    pub fn shape(&self, xi: f64, eta: f64) -> ([f64; ELEMENT_DOFS], [f64; ELEMENT_DOFS]) {
        let (nx, dx, _) = hermite_1d(xi, self.hx);
        let (ny, _, _) = hermite_1d(eta, self.hy);
        let mut n = [0.0; ELEMENT_DOFS];
        let mut dn_dx = [0.0; ELEMENT_DOFS];
        for k in 0..ELEMENT_DOFS {
            let (a, b) = split(k);
            n[k] = nx[a] * ny[b];
            dn_dx[k] = dx[a] * ny[b];
        }
        (n, dn_dx)
    }

    /// The shape functions on the line η = `eta` across the element, as
    /// cubics in ξ: row k holds the coefficients of ξ⁰ … ξ³ of N_k(ξ, η)
    /// (the x Hermite cubic times the y Hermite value; see
    /// [`crate::model::bridge::LineSegment`]).
    pub fn line_coefficients(&self, eta: f64) -> [[f64; 4]; ELEMENT_DOFS] {
        let cx = crate::model::bridge::hermite::hermite_coefficients(self.hx);
        let (ny, _, _) = hermite_1d(eta, self.hy);
        let mut out = [[0.0; 4]; ELEMENT_DOFS];
        for (k, row) in out.iter_mut().enumerate() {
            let (a, b) = split(k);
            for (c, &x) in row.iter_mut().zip(&cx[a]) {
                *c = x * ny[b];
            }
        }
        out
    }

    /// The element dof vector that interpolates the polynomial field `w` given
    /// as its value and derivatives `(w, w_x, w_y, w_xy)` at each node's local
    /// position (x − x₀, y − y₀) \[m\]. Used by patch tests and rigid-mode checks.
    pub fn nodal_values(
        &self,
        field: impl Fn(f64, f64) -> [f64; NODE_DOFS],
    ) -> [f64; ELEMENT_DOFS] {
        let mut u = [0.0; ELEMENT_DOFS];
        for (node, &(ex, ey)) in NODE_CORNERS.iter().enumerate() {
            let v = field(ex as f64 * self.hx, ey as f64 * self.hy);
            u[node * NODE_DOFS..(node + 1) * NODE_DOFS].copy_from_slice(&v);
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_d_integrals_match_the_beam_matrices() {
        // ∫ H″H″ᵀ = (1/h³)[12 6h −12 6h; …] and ∫ HHᵀ = h/420 [156 22h 54 −13h; …]:
        // the Euler–Bernoulli element, exact (Gauss is exact here).
        let h = 2.5;
        let i = Integrals1d::new(h);
        let k_expect = [12.0 / h.powi(3), 6.0 / h.powi(2), 4.0 / h, 2.0 / h];
        let got = [i.curv[0][0], i.curv[0][1], i.curv[1][1], i.curv[1][3]];
        for (g, e) in got.iter().zip(k_expect) {
            assert!((g - e).abs() < 1e-13 * e.abs(), "{g} vs {e}");
        }
        let m_expect = [
            156.0 * h / 420.0,
            22.0 * h * h / 420.0,
            13.0 * h * h / 420.0,
        ];
        let got = [i.mass[0][0], i.mass[0][1], i.mass[1][2]];
        for (g, e) in got.iter().zip(m_expect) {
            assert!((g - e).abs() < 1e-13 * e.abs(), "{g} vs {e}");
        }
    }

    #[test]
    fn shape_functions_interpolate_nodal_values() {
        let el = BfsElement::new(3.0, 1.5);
        // w = x³ y³ is bicubic, so the element reproduces it exactly.
        let u = el.nodal_values(|x, y| {
            [
                x.powi(3) * y.powi(3),
                3.0 * x * x * y.powi(3),
                3.0 * x.powi(3) * y * y,
                9.0 * x * x * y * y,
            ]
        });
        let (n, dn) = el.shape(0.3, 0.8);
        let (x, y): (f64, f64) = (0.9, 1.2);
        let w: f64 = n.iter().zip(&u).map(|(a, b)| a * b).sum();
        let wx: f64 = dn.iter().zip(&u).map(|(a, b)| a * b).sum();
        assert!((w - x.powi(3) * y.powi(3)).abs() < 1e-12);
        assert!((wx - 3.0 * x * x * y.powi(3)).abs() < 1e-12);
    }
}
