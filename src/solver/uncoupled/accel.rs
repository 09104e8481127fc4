//! The force update of the uncoupled iteration: interface quasi-Newton with
//! an inverse-Jacobian least-squares model (IQN-ILS; J. Degroote, K.-J. Bathe,
//! J. Vierendeels, Computers & Structures 87, 2009), i.e. Anderson mixing.
//!
//! With iterates F_k, images G_k = G(F_k) and residuals R_k = G_k − F_k, the
//! differences ΔR_j = R_{j+1} − R_j and ΔG_j = G_{j+1} − G_j of the current
//! step give
//!
//! ```text
//!     α = argmin ‖R_k + ΔR α‖₂,   F_{k+1} = G_k + ΔG α,
//! ```
//!
//! and the first update of a step is plain substitution F_1 = G_0. For an
//! affine G (the linear VBI problem) the (nt + 1)-th update is exact, so a
//! step takes at most nt + 2 evaluations (the last one confirming). The least squares are solved by modified Gram–Schmidt on the
//! newest columns first, dropping (filtering) a column whose part orthogonal
//! to the newer ones is below 1e-10 of its norm. History is reset each step.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

/// Relative size below which a difference column counts as dependent.
const FILTER: f64 = 1e-10;

pub(crate) struct InterfaceQuasiNewton {
    n: usize,
    cap: usize,
    /// Difference columns ΔR_j, ΔG_j in a ring of `cap` slots, n values each.
    dr: Vec<f64>,
    dg: Vec<f64>,
    cols: usize,
    head: usize,
    prev_r: Vec<f64>,
    prev_g: Vec<f64>,
    has_prev: bool,
    /// Orthonormal columns Q (n × cap) and upper-triangular R (cap × cap).
    q: Vec<f64>,
    r: Vec<f64>,
    /// Ring slot of each accepted column.
    used: Vec<usize>,
    alpha: Vec<f64>,
}

use crate::solver::dense::dot;

impl InterfaceQuasiNewton {
    /// Buffers for `n` interface unknowns (contacts); at most n columns are
    /// kept, more cannot be independent.
    pub fn new(n: usize) -> Self {
        let cap = n.max(1);
        Self {
            n,
            cap,
            dr: vec![0.0; n * cap],
            dg: vec![0.0; n * cap],
            cols: 0,
            head: 0,
            prev_r: vec![0.0; n],
            prev_g: vec![0.0; n],
            has_prev: false,
            q: vec![0.0; n * cap],
            r: vec![0.0; cap * cap],
            used: vec![0; cap],
            alpha: vec![0.0; cap],
        }
    }

    /// Forgets the history (start of a step).
    pub fn reset(&mut self) {
        self.cols = 0;
        self.head = 0;
        self.has_prev = false;
    }

    /// Given the iterate `f` (overwritten with the next one), its image `g` =
    /// G(f) and the residual `res` = g − f. Allocates nothing.
    pub fn update(&mut self, f: &mut [f64], g: &[f64], res: &[f64]) {
        let n = self.n;
        if self.has_prev {
            let slot = if self.cols == self.cap {
                let s = self.head;
                self.head = (self.head + 1) % self.cap;
                s
            } else {
                self.cols += 1;
                (self.head + self.cols - 1) % self.cap
            };
            for i in 0..n {
                self.dr[slot * n + i] = res[i] - self.prev_r[i];
                self.dg[slot * n + i] = g[i] - self.prev_g[i];
            }
        }
        self.prev_r.copy_from_slice(res);
        self.prev_g.copy_from_slice(g);
        self.has_prev = true;
        f.copy_from_slice(g);
        if self.cols == 0 {
            return;
        }

        // QR of the columns, newest first, with filtering.
        let cap = self.cap;
        let mut m = 0;
        for i in 0..self.cols {
            let slot = (self.head + self.cols - 1 - i) % cap;
            let col = &self.dr[slot * n..(slot + 1) * n];
            let norm0 = dot(col, col).sqrt();
            if norm0 == 0.0 || m == cap {
                continue;
            }
            let (done, rest) = self.q.split_at_mut(m * n);
            let v = &mut rest[..n];
            v.copy_from_slice(col);
            for a in 0..m {
                self.r[a * cap + m] = 0.0;
            }
            // Two Gram–Schmidt passes keep Q orthogonal to rounding.
            for _ in 0..2 {
                for a in 0..m {
                    let qa = &done[a * n..(a + 1) * n];
                    let c = dot(qa, v);
                    self.r[a * cap + m] += c;
                    for (vi, qi) in v.iter_mut().zip(qa) {
                        *vi -= c * qi;
                    }
                }
            }
            let nv = dot(v, v).sqrt();
            if nv <= FILTER * norm0 {
                continue;
            }
            for vi in v.iter_mut() {
                *vi /= nv;
            }
            self.r[m * cap + m] = nv;
            self.used[m] = slot;
            m += 1;
        }
        // R α = −Qᵀ res by back substitution.
        for a in 0..m {
            self.alpha[a] = -dot(&self.q[a * n..(a + 1) * n], res);
        }
        for a in (0..m).rev() {
            let mut s = self.alpha[a];
            for b in a + 1..m {
                s -= self.r[a * cap + b] * self.alpha[b];
            }
            self.alpha[a] = s / self.r[a * cap + a];
        }
        for a in 0..m {
            let slot = self.used[a];
            let dg = &self.dg[slot * n..(slot + 1) * n];
            for (fi, d) in f.iter_mut().zip(dg) {
                *fi += self.alpha[a] * d;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An affine map G(F) = J F + b in 3 unknowns with a contraction factor of
    /// about 40 (plain substitution diverges): IQN-ILS must reach the fixed
    /// point at the (n + 1)-th update: at most n + 2 = 5 evaluations.
    #[test]
    fn affine_map_converges_in_n_plus_two_evaluations() {
        let j = [[-40.0, 3.0, 0.5], [2.0, -25.0, 1.0], [0.0, 1.5, -0.2]];
        let b = [7.0, -3.0, 2.0];
        let g_of = |f: &[f64], out: &mut [f64]| {
            for i in 0..3 {
                out[i] = b[i] + (0..3).map(|k| j[i][k] * f[k]).sum::<f64>();
            }
        };
        let mut acc = InterfaceQuasiNewton::new(3);
        let mut f = [0.0; 3];
        let (mut g, mut r) = ([0.0; 3], [0.0; 3]);
        let mut evaluations = 0;
        loop {
            g_of(&f, &mut g);
            evaluations += 1;
            for i in 0..3 {
                r[i] = g[i] - f[i];
            }
            let rel = dot(&r, &r).sqrt() / dot(&g, &g).sqrt();
            if rel < 1e-12 || evaluations > 10 {
                break;
            }
            acc.update(&mut f, &g, &r);
        }
        println!("affine map, 3 unknowns: {evaluations} evaluations");
        assert!(evaluations <= 5, "{evaluations} evaluations");
    }
}
