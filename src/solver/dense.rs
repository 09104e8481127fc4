//! Small dense kernels shared by the steppers (row-major storage, no
//! allocation): the vehicle blocks and the m×m contact systems are a few
//! dofs wide, far below where a BLAS call pays.

use nalgebra::DMatrix;

/// aᵀb, summed left to right.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// aᵀb by four interleaved partial sums (entries k mod 4), added pairwise at
/// the end: equal to [`dot`] to rounding. The order the steppers' modal dots
/// keep (`solver::lanes`, [`dot4_with3`]); the reference their tests compare
/// with bit for bit.
#[cfg(test)]
pub(crate) fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (at, bt) = (ac.remainder(), bc.remainder());
    for (p, q) in ac.zip(bc) {
        for l in 0..4 {
            acc[l] += p[l] * q[l];
        }
    }
    for (l, (p, q)) in at.iter().zip(bt).enumerate() {
        acc[l] += p * q;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3])
}

/// (aᵀx, aᵀy, aᵀz) in one pass over a and the three vectors, each summed
/// as `dot4` (the same bits as three calls): a probe's displacement,
/// velocity and acceleration from one read of its mode shapes.
#[inline(always)]
pub(crate) fn dot4_with3(a: &[f64], x: &[f64], y: &[f64], z: &[f64]) -> (f64, f64, f64) {
    let n = a.len().min(x.len()).min(y.len()).min(z.len());
    let (a, x, y, z) = (&a[..n], &x[..n], &y[..n], &z[..n]);
    let (mut ax, mut ay, mut az) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
    let (ac, xc, yc, zc) = (
        a.chunks_exact(4),
        x.chunks_exact(4),
        y.chunks_exact(4),
        z.chunks_exact(4),
    );
    let tails = (
        ac.remainder(),
        xc.remainder(),
        yc.remainder(),
        zc.remainder(),
    );
    for (((p, u), v), q) in ac.zip(xc).zip(yc).zip(zc) {
        for l in 0..4 {
            ax[l] += p[l] * u[l];
            ay[l] += p[l] * v[l];
            az[l] += p[l] * q[l];
        }
    }
    let (at, xt, yt, zt) = tails;
    for (l, (((p, u), v), q)) in at.iter().zip(xt).zip(yt).zip(zt).enumerate() {
        ax[l] += p * u;
        ay[l] += p * v;
        az[l] += p * q;
    }
    let sum = |v: [f64; 4]| (v[0] + v[2]) + (v[1] + v[3]);
    (sum(ax), sum(ay), sum(az))
}

/// (aᵀx, aᵀy, bᵀx) in one pass over a, b, x, y, each summed as [`dot4`]
/// (the reference the lane kernels are tested against).
#[cfg(test)]
pub(crate) fn dot4x3(a: &[f64], b: &[f64], x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = a.len().min(b.len()).min(x.len()).min(y.len());
    let (a, b, x, y) = (&a[..n], &b[..n], &x[..n], &y[..n]);
    let (mut ax, mut ay, mut bx) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
    let full = n - n % 4;
    for i in (0..full).step_by(4) {
        for l in 0..4 {
            ax[l] += a[i + l] * x[i + l];
            ay[l] += a[i + l] * y[i + l];
            bx[l] += b[i + l] * x[i + l];
        }
    }
    for (l, i) in (full..n).enumerate() {
        ax[l] += a[i] * x[i];
        ay[l] += a[i] * y[i];
        bx[l] += b[i] * x[i];
    }
    let sum = |v: [f64; 4]| (v[0] + v[2]) + (v[1] + v[3]);
    (sum(ax), sum(ay), sum(bx))
}

/// y += scale · A x for a row-major n×n block A.
#[inline]
pub(crate) fn mat_vec_add(a: &[f64], x: &[f64], y: &mut [f64], scale: f64) {
    let n = x.len();
    for (i, yi) in y.iter_mut().enumerate() {
        let row = &a[i * n..(i + 1) * n];
        *yi += scale * dot(row, x);
    }
}

/// Square row-major storage for the steppers' small solves: a slice with a
/// run-time size ([`Strided`]), or an N×N array whose size the compiler
/// knows, so one algorithm unrolls into registers for the latter.
pub(crate) trait Square {
    fn size(&self) -> usize;
    fn at(&self, i: usize, j: usize) -> f64;
    fn put(&mut self, i: usize, j: usize, v: f64);
    fn swap_rows(&mut self, a: usize, b: usize);
}

/// The first size² entries of a slice as a row-major size×size matrix.
pub(crate) struct Strided<'a> {
    pub entries: &'a mut [f64],
    pub size: usize,
}

impl Square for Strided<'_> {
    #[inline(always)]
    fn size(&self) -> usize {
        self.size
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.entries[i * self.size + j]
    }
    #[inline(always)]
    fn put(&mut self, i: usize, j: usize, v: f64) {
        self.entries[i * self.size + j] = v;
    }
    #[inline(always)]
    fn swap_rows(&mut self, a: usize, b: usize) {
        for j in 0..self.size {
            self.entries.swap(a * self.size + j, b * self.size + j);
        }
    }
}

impl<const N: usize> Square for [[f64; N]; N] {
    #[inline(always)]
    fn size(&self) -> usize {
        N
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[i][j]
    }
    #[inline(always)]
    fn put(&mut self, i: usize, j: usize, v: f64) {
        self[i][j] = v;
    }
    #[inline(always)]
    fn swap_rows(&mut self, a: usize, b: usize) {
        self.swap(a, b);
    }
}

/// The first N² entries of row-major `s` as an N×N array.
#[inline(always)]
pub(crate) fn fixed_square<const N: usize>(s: &[f64]) -> Option<[[f64; N]; N]> {
    let s = s.get(..N * N)?;
    let mut out = [[0.0; N]; N];
    for (i, row) in out.iter_mut().enumerate() {
        row.copy_from_slice(&s[i * N..(i + 1) * N]);
    }
    Some(out)
}

/// A nalgebra matrix copied into row-major storage.
pub(crate) fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            out.push(m[(i, j)]);
        }
    }
    out
}

/// Cholesky S = L Lᵀ in place (row-major m×m, lower triangle); false if S is
/// not positive definite.
pub(crate) fn cholesky_in_place(s: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let mut d = s[j * m + j];
        for k in 0..j {
            d -= s[j * m + k] * s[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        s[j * m + j] = d;
        for i in j + 1..m {
            let mut v = s[i * m + j];
            for k in 0..j {
                v -= s[i * m + k] * s[j * m + k];
            }
            s[i * m + j] = v / d;
        }
    }
    true
}

/// b ← (L Lᵀ)⁻¹ b with the factor left by [`cholesky_in_place`].
pub(crate) fn cholesky_solve(l: &[f64], b: &mut [f64], m: usize) {
    for i in 0..m {
        let mut v = b[i];
        for k in 0..i {
            v -= l[i * m + k] * b[k];
        }
        b[i] = v / l[i * m + i];
    }
    for i in (0..m).rev() {
        let mut v = b[i];
        for k in i + 1..m {
            v -= l[k * m + i] * b[k];
        }
        b[i] = v / l[i * m + i];
    }
}
