//! Modal vectors stored as four-lane chunks, zero-padded to a whole chunk.
//!
//! The steppers' r-long loops are short (r = 10…40), so a loop over plain
//! `f64` slices spends more on its scalar remainder, its aliasing checks and
//! its bounds checks than on the arithmetic. Stored as `[f64; 4]` chunks, every
//! loop runs whole chunks (one AVX2 operation each, or two SSE2 ones) and
//! nothing else. The padding entries are zero in every vector, so they add
//! nothing to a sum and stay zero through every update.
//!
//! The sums keep `dense::dot4`'s order (entry k in lane
//! k mod 4, lanes added pairwise at the end), so a stepper moved to lanes
//! gives the same bits as before.

/// Four consecutive entries of a modal vector.
pub(crate) type Lane = [f64; 4];

/// Dispatches on a contact count: `$fixed` with `const $N: usize` set to n
/// for n = 1 … 4 (one vehicle's wheels: code on N-sized arrays that the
/// compiler unrolls into registers), `$general` for any other count. The
/// fixed and general code must do the same operations in the same order.
macro_rules! by_contact_count {
    ($n:expr, $N:ident => $fixed:expr, _ => $general:expr $(,)?) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $fixed
            }
            2 => {
                const $N: usize = 2;
                $fixed
            }
            3 => {
                const $N: usize = 3;
                $fixed
            }
            4 => {
                const $N: usize = 4;
                $fixed
            }
            _ => $general,
        }
    };
}
pub(crate) use by_contact_count;

/// Chunks holding `r` entries.
#[inline]
pub(crate) fn lane_count(r: usize) -> usize {
    r.div_ceil(4)
}

/// `values` copied into zero-padded chunks.
pub(crate) fn to_lanes(values: &[f64]) -> Vec<Lane> {
    let mut out = vec![[0.0; 4]; lane_count(values.len())];
    out.as_flattened_mut()[..values.len()].copy_from_slice(values);
    out
}

/// A square matrix by columns, each column's entries in zero-padded lanes
/// (column k at lanes k·⌈n/4⌉ …), for [`matvec_columns`].
pub(crate) fn columns_in_lanes(m: &nalgebra::DMatrix<f64>) -> Vec<Lane> {
    m.column_iter()
        .flat_map(|col| to_lanes(&col.iter().copied().collect::<Vec<_>>()))
        .collect()
}

/// One four-lane register and the operations the kernels need, for the
/// instruction set a step is compiled for. [`Portable`] runs anywhere;
/// [`Avx2`] is one AVX register per lane (obtained only where the CPU has
/// it). Both round every operation alike (no fused multiply–add), so a
/// kernel gives the same bits with either.
pub(crate) trait Wide: Copy {
    type V: Copy;
    fn load(self, p: &Lane) -> Self::V;
    fn store(self, p: &mut Lane, v: Self::V);
    fn splat(self, x: f64) -> Self::V;
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// (v₀ + v₂) + (v₁ + v₃).
    fn sum(self, v: Self::V) -> f64;
}

/// Plain `f64` arithmetic, lane by lane.
#[derive(Clone, Copy)]
pub(crate) struct Portable;

impl Wide for Portable {
    type V = Lane;
    #[inline(always)]
    fn load(self, p: &Lane) -> Lane {
        *p
    }
    #[inline(always)]
    fn store(self, p: &mut Lane, v: Lane) {
        *p = v;
    }
    #[inline(always)]
    fn splat(self, x: f64) -> Lane {
        [x; 4]
    }
    #[inline(always)]
    fn add(self, a: Lane, b: Lane) -> Lane {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
    }
    #[inline(always)]
    fn sub(self, a: Lane, b: Lane) -> Lane {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
    }
    #[inline(always)]
    fn mul(self, a: Lane, b: Lane) -> Lane {
        [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]]
    }
    #[inline(always)]
    fn sum(self, v: Lane) -> f64 {
        (v[0] + v[2]) + (v[1] + v[3])
    }
}

/// AVX registers. A value exists only where the CPU runs AVX2
/// ([`Avx2::detect`]), which is what makes its intrinsics sound to call;
/// they are inlined into the callers compiled with `target_feature(avx2)`.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The token, if this CPU runs AVX2.
    #[inline]
    pub(crate) fn detect() -> Option<Self> {
        crate::solver::simd::has_avx2().then_some(Self(()))
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Avx2, Lane, Wide};
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd,
        _mm256_sub_pd,
    };

    // SAFETY (every block below): an `Avx2` exists only on a CPU with AVX2
    // (`Avx2::detect`), and `Lane` is four contiguous f64 (unaligned
    // loads and stores).
    impl Wide for Avx2 {
        type V = __m256d;
        #[inline(always)]
        fn load(self, p: &Lane) -> __m256d {
            unsafe { _mm256_loadu_pd(p.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, p: &mut Lane, v: __m256d) {
            unsafe { _mm256_storeu_pd(p.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn splat(self, x: f64) -> __m256d {
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        fn add(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(self, a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn sum(self, v: __m256d) -> f64 {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
            (out[0] + out[2]) + (out[1] + out[3])
        }
    }
}

/// aᵀb.
#[inline(always)]
pub(crate) fn dot<W: Wide>(w: W, a: &[Lane], b: &[Lane]) -> f64 {
    let mut acc = w.splat(0.0);
    for (p, q) in a.iter().zip(b) {
        acc = w.add(acc, w.mul(w.load(p), w.load(q)));
    }
    w.sum(acc)
}

/// y_b = l ∘ x_b into `y` (N consecutive vectors of x's length) and
/// g_ab = x_aᵀ y_b for b ≤ a (the lower triangle), in one pass over the
/// lanes: the products of [`product`] and the sums of [`dot`], bit for bit.
#[inline(always)]
pub(crate) fn scaled_gram_lower<W: Wide, const N: usize>(
    w: W,
    x: [&[Lane]; N],
    l: &[Lane],
    y: &mut [Lane],
) -> [[f64; N]; N] {
    let n = x[0].len().min(l.len()).min(y.len() / N.max(1));
    let mut xs = x;
    for v in &mut xs {
        *v = &v[..n];
    }
    let l = &l[..n];
    let zero = w.splat(0.0);
    let mut acc = [[zero; N]; N];
    for k in 0..n {
        let lk = w.load(&l[k]);
        let (mut xk, mut yk) = ([zero; N], [zero; N]);
        for b in 0..N {
            xk[b] = w.load(&xs[b][k]);
            yk[b] = w.mul(lk, xk[b]);
            w.store(&mut y[b * n + k], yk[b]);
        }
        for a in 0..N {
            for b in 0..=a {
                acc[a][b] = w.add(acc[a][b], w.mul(xk[a], yk[b]));
            }
        }
    }
    let mut out = [[0.0; N]; N];
    for a in 0..N {
        for b in 0..=a {
            out[a][b] = w.sum(acc[a][b]);
        }
    }
    out
}

/// g_ab = x_aᵀ y_b for all a, b, each sum as [`dot`]'s; the N vectors of
/// each side equally long. Two rows a per pass over the lanes: 2N
/// accumulators and the N loaded y_b stay in the sixteen AVX registers,
/// where N² of them (N = 4) spilled to the stack.
#[inline(always)]
pub(crate) fn gram_full<W: Wide, const N: usize>(
    w: W,
    x: [&[Lane]; N],
    y: [&[Lane]; N],
) -> [[f64; N]; N] {
    let n = x.iter().chain(&y).fold(usize::MAX, |n, v| n.min(v.len()));
    let (mut xs, mut ys) = (x, y);
    for v in xs.iter_mut().chain(ys.iter_mut()) {
        *v = &v[..n];
    }
    let zero = w.splat(0.0);
    let mut out = [[0.0; N]; N];
    for a0 in (0..N).step_by(2) {
        let rows = (N - a0).min(2);
        let mut acc = [[zero; N]; 2];
        for k in 0..n {
            let mut yk = [zero; N];
            for b in 0..N {
                yk[b] = w.load(&ys[b][k]);
            }
            for (r, acc_r) in acc.iter_mut().enumerate().take(rows) {
                let xa = w.load(&xs[a0 + r][k]);
                for b in 0..N {
                    acc_r[b] = w.add(acc_r[b], w.mul(xa, yk[b]));
                }
            }
        }
        for (r, acc_r) in acc.iter().enumerate().take(rows) {
            for b in 0..N {
                out[a0 + r][b] = w.sum(acc_r[b]);
            }
        }
    }
    out
}

/// (x_aᵀy)_a for N vectors x_a of y's length in one pass over y, each sum
/// as [`dot`]'s.
#[inline(always)]
pub(crate) fn dots_with<W: Wide, const N: usize>(w: W, x: [&[Lane]; N], y: &[Lane]) -> [f64; N] {
    let n = x.iter().fold(y.len(), |n, v| n.min(v.len()));
    let mut xs = x;
    for v in &mut xs {
        *v = &v[..n];
    }
    let y = &y[..n];
    let mut acc = [w.splat(0.0); N];
    for k in 0..n {
        let yk = w.load(&y[k]);
        for a in 0..N {
            acc[a] = w.add(acc[a], w.mul(w.load(&xs[a][k]), yk));
        }
    }
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(acc) {
        *o = w.sum(v);
    }
    out
}

/// out[j] = vⱼᵀx for the out.len() vectors vⱼ held one after another in
/// `vs` (each x.len() lanes), four at a time in one pass over the lanes
/// ([`dots_with`]); each sum as [`dot`]'s.
#[inline(always)]
pub(crate) fn dots_each<W: Wide>(w: W, vs: &[Lane], x: &[Lane], out: &mut [f64]) {
    let n = x.len();
    let Some(vs) = vs.get(..out.len() * n) else {
        return;
    };
    let mut first = 0;
    while first < out.len() {
        let v = |j: usize| &vs[(first + j) * n..(first + j + 1) * n];
        let taken = match out.len() - first {
            1 => {
                out[first] = dot(w, v(0), x);
                1
            }
            2 => {
                out[first..first + 2].copy_from_slice(&dots_with(w, [v(0), v(1)], x));
                2
            }
            3 => {
                out[first..first + 3].copy_from_slice(&dots_with(w, [v(0), v(1), v(2)], x));
                3
            }
            _ => {
                let d = dots_with(w, [v(0), v(1), v(2), v(3)], x);
                out[first..first + 4].copy_from_slice(&d);
                4
            }
        };
        first += taken;
    }
}

/// y ← y + (−c₀) x₀ + … + (−c_{N−1}) x_{N−1} for the N consecutive vectors
/// of `xs` (each y.len() lanes), added in that order: the bits of one
/// [`axpy`] with −c_b per vector, in one pass over y.
#[inline(always)]
pub(crate) fn subtract_combination<W: Wide, const N: usize>(
    w: W,
    c: &[f64],
    xs: &[Lane],
    y: &mut [Lane],
) {
    let n = y.len();
    let (Some(c), Some(xs)) = (c.get(..N), xs.get(..N * n)) else {
        return;
    };
    let mut scale = [w.splat(0.0); N];
    let mut x: [&[Lane]; N] = [&[]; N];
    for b in 0..N {
        scale[b] = w.splat(-c[b]);
        x[b] = &xs[b * n..(b + 1) * n];
    }
    for (k, yk) in y.iter_mut().enumerate() {
        let mut v = w.load(yk);
        for b in 0..N {
            v = w.add(v, w.mul(scale[b], w.load(&x[b][k])));
        }
        w.store(yk, v);
    }
}

/// (aᵀx, aᵀy, bᵀx) in one pass.
#[inline(always)]
pub(crate) fn dot3<W: Wide>(
    w: W,
    a: &[Lane],
    b: &[Lane],
    x: &[Lane],
    y: &[Lane],
) -> (f64, f64, f64) {
    let (mut ax, mut ay, mut bx) = (w.splat(0.0), w.splat(0.0), w.splat(0.0));
    for (((p, q), u), v) in a.iter().zip(b).zip(x).zip(y) {
        let (p, u) = (w.load(p), w.load(u));
        ax = w.add(ax, w.mul(p, u));
        ay = w.add(ay, w.mul(p, w.load(v)));
        bx = w.add(bx, w.mul(w.load(q), u));
    }
    (w.sum(ax), w.sum(ay), w.sum(bx))
}

/// y += s · x.
#[inline(always)]
pub(crate) fn axpy<W: Wide>(w: W, s: f64, x: &[Lane], y: &mut [Lane]) {
    let s = w.splat(s);
    for (p, q) in y.iter_mut().zip(x) {
        w.store(p, w.add(w.load(p), w.mul(s, w.load(q))));
    }
}

/// acc = A x for A by columns (column k's rows in `acc.len()` lanes at
/// `cols[k · acc.len()..]`): each row's sum runs over k in order from −0, as
/// [`crate::solver::dense::dot`] sums the row with x, four rows per lane.
#[inline(always)]
pub(crate) fn matvec_columns<W: Wide>(w: W, cols: &[Lane], x: &[f64], acc: &mut [Lane]) {
    let n = acc.len();
    acc.fill([-0.0; 4]);
    if n == 0 {
        return;
    }
    for (col, &xk) in cols.chunks_exact(n).zip(x) {
        let s = w.splat(xk);
        for (a, c) in acc.iter_mut().zip(col) {
            w.store(a, w.add(w.load(a), w.mul(w.load(c), s)));
        }
    }
}

/// y ← g + (y + x), entry by entry.
#[inline(always)]
pub(crate) fn sum_into<W: Wide>(w: W, g: &[Lane], x: &[Lane], y: &mut [Lane]) {
    for ((o, g), x) in y.iter_mut().zip(g).zip(x) {
        w.store(o, w.add(w.load(g), w.add(w.load(o), w.load(x))));
    }
}

/// out = a ∘ b (entry by entry).
#[inline(always)]
pub(crate) fn product<W: Wide>(w: W, a: &[Lane], b: &[Lane], out: &mut [Lane]) {
    for ((o, p), q) in out.iter_mut().zip(a).zip(b) {
        w.store(o, w.mul(w.load(p), w.load(q)));
    }
}

/// p = a ∘ x and q = x + s · y in one pass: the bits of [`product`] and
/// [`add_scaled`].
#[inline(always)]
pub(crate) fn product_and_add_scaled<W: Wide>(
    w: W,
    a: &[Lane],
    (x, s, y): (&[Lane], f64, &[Lane]),
    p: &mut [Lane],
    q: &mut [Lane],
) {
    let s = w.splat(s);
    for ((((pk, qk), ak), xk), yk) in p.iter_mut().zip(q).zip(a).zip(x).zip(y) {
        let xv = w.load(xk);
        w.store(pk, w.mul(w.load(ak), xv));
        w.store(qk, w.add(xv, w.mul(s, w.load(yk))));
    }
}

/// x ← b ∘ x.
#[inline(always)]
pub(crate) fn scale<W: Wide>(w: W, b: &[Lane], x: &mut [Lane]) {
    for (p, q) in x.iter_mut().zip(b) {
        w.store(p, w.mul(w.load(p), w.load(q)));
    }
}

/// out = x + s · y.
#[inline(always)]
#[cfg(test)]
pub(crate) fn add_scaled<W: Wide>(w: W, x: &[Lane], s: f64, y: &[Lane], out: &mut [Lane]) {
    let s = w.splat(s);
    for ((o, p), q) in out.iter_mut().zip(x).zip(y) {
        w.store(o, w.add(w.load(p), w.mul(s, w.load(q))));
    }
}

/// out = a ∘ x + b ∘ y.
#[inline(always)]
pub(crate) fn combine2<W: Wide>(
    w: W,
    (a, x): (&[Lane], &[Lane]),
    (b, y): (&[Lane], &[Lane]),
    out: &mut [Lane],
) {
    for (o, ((a, x), (b, y))) in out.iter_mut().zip(a.iter().zip(x).zip(b.iter().zip(y))) {
        let ax = w.mul(w.load(a), w.load(x));
        w.store(o, w.add(ax, w.mul(w.load(b), w.load(y))));
    }
}

/// out = a ∘ x + b ∘ y + f₀ z₀ + … + f_{N−1} z_{N−1} for the N vectors zⱼ
/// held one after another in `zs` (each `out.len()` lanes), added in that
/// order: the bits of [`combine2`] then one [`axpy`] per j, in one pass.
#[inline(always)]
pub(crate) fn combine2_and_combination<W: Wide, const N: usize>(
    w: W,
    (a, x): (&[Lane], &[Lane]),
    (b, y): (&[Lane], &[Lane]),
    (f, zs): (&[f64], &[Lane]),
    out: &mut [Lane],
) {
    let n = out.len();
    let (Some(f), Some(zs)) = (f.get(..N), zs.get(..N * n)) else {
        return;
    };
    let mut scale = [w.splat(0.0); N];
    let mut z: [&[Lane]; N] = [&[]; N];
    for j in 0..N {
        scale[j] = w.splat(f[j]);
        z[j] = &zs[j * n..(j + 1) * n];
    }
    let terms = a.iter().zip(x).zip(b.iter().zip(y));
    for (k, (o, ((a, x), (b, y)))) in out.iter_mut().zip(terms).enumerate() {
        let ax = w.mul(w.load(a), w.load(x));
        let mut acc = w.add(ax, w.mul(w.load(b), w.load(y)));
        for j in 0..N {
            acc = w.add(acc, w.mul(scale[j], w.load(&z[j][k])));
        }
        w.store(o, acc);
    }
}

/// out = a ∘ x + b ∘ y + c ∘ (Σⱼ fⱼ zⱼ) over the N vectors zⱼ held one
/// after another in `zs` (each `out.len()` lanes): the bits of zeroing a
/// vector s, one [`axpy`] of fⱼ zⱼ into it per j in order, then
/// (a ∘ x + b ∘ y) + c ∘ s, in one pass over the lanes without storing s.
#[inline(always)]
pub(crate) fn combine2_and_scaled_sum<W: Wide, const N: usize>(
    w: W,
    (a, x): (&[Lane], &[Lane]),
    (b, y): (&[Lane], &[Lane]),
    (c, f, zs): (&[Lane], &[f64], &[Lane]),
    out: &mut [Lane],
) {
    let n = out.len();
    let (Some(f), Some(zs)) = (f.get(..N), zs.get(..N * n)) else {
        return;
    };
    let mut scale = [w.splat(0.0); N];
    let mut z: [&[Lane]; N] = [&[]; N];
    for j in 0..N {
        scale[j] = w.splat(f[j]);
        z[j] = &zs[j * n..(j + 1) * n];
    }
    let terms = a.iter().zip(x).zip(b.iter().zip(y)).zip(c);
    for (k, (o, (((a, x), (b, y)), c))) in out.iter_mut().zip(terms).enumerate() {
        let mut sum = w.splat(0.0);
        for j in 0..N {
            sum = w.add(sum, w.mul(scale[j], w.load(&z[j][k])));
        }
        let ax = w.mul(w.load(a), w.load(x));
        let by = w.mul(w.load(b), w.load(y));
        w.store(o, w.add(w.add(ax, by), w.mul(w.load(c), sum)));
    }
}

/// out = a ∘ x + b ∘ y + c ∘ z, summed in that order.
#[inline(always)]
pub(crate) fn combine3<W: Wide>(
    w: W,
    (a, x): (&[Lane], &[Lane]),
    (b, y): (&[Lane], &[Lane]),
    (c, z): (&[Lane], &[Lane]),
    out: &mut [Lane],
) {
    let terms = a.iter().zip(x).zip(b.iter().zip(y)).zip(c.iter().zip(z));
    for (o, (((a, x), (b, y)), (c, z))) in out.iter_mut().zip(terms) {
        let ax = w.mul(w.load(a), w.load(x));
        let by = w.mul(w.load(b), w.load(y));
        w.store(o, w.add(w.add(ax, by), w.mul(w.load(c), w.load(z))));
    }
}

/// ψ = c₀ + ξ(c₁ + ξ(c₂ + ξ c₃)) and ∂ψ/∂x = e₀ + ξ(e₁ + ξ e₂) from the
/// seven coefficient lanes held side by side per lane of the modes
/// (`[c₀, c₁, c₂, c₃, e₀, e₁, e₂]`), in one pass.
#[inline(always)]
pub(crate) fn segment_shape<W: Wide>(
    w: W,
    coef: &[[Lane; 7]],
    xi: f64,
    psi: &mut [Lane],
    dpsi: &mut [Lane],
) {
    let x = w.splat(xi);
    for ((p, d), [c0, c1, c2, c3, e0, e1, e2]) in psi.iter_mut().zip(dpsi).zip(coef) {
        let acc = w.add(w.load(c2), w.mul(x, w.load(c3)));
        let acc = w.add(w.load(c1), w.mul(x, acc));
        w.store(p, w.add(w.load(c0), w.mul(x, acc)));
        let acc = w.add(w.load(e1), w.mul(x, w.load(e2)));
        w.store(d, w.add(w.load(e0), w.mul(x, acc)));
    }
}

/// Central differences of three levels: velocity (x₊ − x₋)/2Δt and
/// acceleration (x₊ − 2x + x₋)/Δt², `scale` = (1/2Δt, 1/Δt²).
#[inline(always)]
pub(crate) fn central_differences<W: Wide>(
    w: W,
    (prev, x, next): (&[Lane], &[Lane], &[Lane]),
    (inv_2dt, inv_dt2): (f64, f64),
    vel: &mut [Lane],
    acc: &mut [Lane],
) {
    let (h1, h2, two) = (w.splat(inv_2dt), w.splat(inv_dt2), w.splat(2.0));
    let levels = prev.iter().zip(x).zip(next);
    for ((v, a), ((p, x), n)) in vel.iter_mut().zip(acc.iter_mut()).zip(levels) {
        let (p, x, n) = (w.load(p), w.load(x), w.load(n));
        w.store(v, w.mul(w.sub(n, p), h1));
        w.store(a, w.mul(w.add(w.sub(n, w.mul(two, x)), p), h2));
    }
}

#[cfg(test)]
mod tests {
    use super::{
        add_scaled, axpy, combine2, combine2_and_combination, combine2_and_scaled_sum, combine3,
        dot, dot3, dots_each, dots_with, gram_full, matvec_columns, product,
        product_and_add_scaled, scaled_gram_lower, subtract_combination, to_lanes, Lane, Portable,
    };
    use crate::solver::dense;
    use crate::solver::dense::{dot4, dot4_with3, dot4x3};

    /// The bits of every entry, for exact comparisons.
    fn bits(v: &[Lane]) -> Vec<u64> {
        v.as_flattened().iter().map(|x| x.to_bits()).collect()
    }

    /// 19 entries of a sine of frequency `s`, in lanes (the last one padded).
    fn wave(s: f64) -> Vec<[f64; 4]> {
        to_lanes(
            &(0..19)
                .map(|k| (k as f64 * s).sin() * 1e2)
                .collect::<Vec<_>>(),
        )
    }

    /// The lane sums give dot4's bits for lengths on and off a chunk.
    #[test]
    fn lane_sums_give_the_bits_of_the_four_lane_dots() {
        for n in [1, 3, 4, 7, 10, 20, 23] {
            let a: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37).sin() * 1e3).collect();
            let b: Vec<f64> = (0..n).map(|k| (k as f64 * 1.91).cos() / 7.0).collect();
            let c: Vec<f64> = (0..n).map(|k| 1.0 / (k as f64 + 0.3)).collect();
            let d: Vec<f64> = (0..n).map(|k| (k as f64).sqrt() - 2.0).collect();
            let (la, lb, lc, ld) = (to_lanes(&a), to_lanes(&b), to_lanes(&c), to_lanes(&d));
            let w = Portable;
            assert_eq!(
                dot(w, &la, &lb).to_bits(),
                dot4(&a, &b).to_bits(),
                "n = {n}"
            );
            let (x, y, z) = dot3(w, &la, &lb, &lc, &ld);
            let (u, v, w) = dot4x3(&a, &b, &c, &d);
            assert_eq!(
                [x, y, z].map(f64::to_bits),
                [u, v, w].map(f64::to_bits),
                "n = {n}"
            );
            // The probe's one-pass triple: three dot4 calls' bits.
            let (p, q, s) = dot4_with3(&a, &b, &c, &d);
            assert_eq!(
                [p, q, s].map(f64::to_bits),
                [dot4(&a, &b), dot4(&a, &c), dot4(&a, &d)].map(f64::to_bits),
                "n = {n}"
            );
        }
    }

    /// A matrix by columns in lanes times x gives each row's dense dot
    /// with x bit for bit, a zero row included.
    #[test]
    fn column_lanes_give_the_bits_of_the_row_dots() {
        for n in [1, 2, 5, 7, 9] {
            let entry = |i: usize, k: usize| {
                if i == 1 {
                    0.0
                } else {
                    ((i * 7 + k * 3) as f64 * 0.61).sin() * 1e4
                }
            };
            let x: Vec<f64> = (0..n).map(|k| (k as f64 * 1.3).cos() - 0.2).collect();
            let cols: Vec<_> = (0..n)
                .flat_map(|k| to_lanes(&(0..n).map(|i| entry(i, k)).collect::<Vec<_>>()))
                .collect();
            let mut acc = vec![[0.0; 4]; n.div_ceil(4)];
            matvec_columns(Portable, &cols, &x, &mut acc);
            for i in 0..n {
                let row: Vec<f64> = (0..n).map(|k| entry(i, k)).collect();
                let want = dense::dot(&row, &x);
                assert_eq!(
                    acc.as_flattened()[i].to_bits(),
                    want.to_bits(),
                    "n = {n}, row {i}"
                );
            }
        }
    }

    /// The one-pass scaled vectors and lower triangle give product's and
    /// dot's bits.
    #[test]
    fn the_scaled_gram_triangle_gives_the_bits_of_product_and_dot() {
        let v = wave;
        let x = [v(0.3), v(1.1), v(2.7), v(0.05)];
        let l = v(0.77);
        let mut y = vec![[0.0; 4]; 4 * l.len()];
        let g = scaled_gram_lower(Portable, x.each_ref().map(|v| v.as_slice()), &l, &mut y);
        for a in 0..4 {
            let mut want = vec![[0.0; 4]; l.len()];
            product(Portable, &l, &x[a], &mut want);
            let got = &y[a * l.len()..(a + 1) * l.len()];
            assert_eq!(got.as_flattened(), want.as_flattened(), "{a}");
            for b in 0..=a {
                let yb = &y[b * l.len()..(b + 1) * l.len()];
                assert_eq!(
                    g[a][b].to_bits(),
                    dot(Portable, &x[a], yb).to_bits(),
                    "{a}, {b}"
                );
            }
        }
    }

    /// The one-pass dots and combination give dot's and axpy's bits.
    #[test]
    fn one_pass_dots_and_combination_give_the_bits_of_dot_and_axpy() {
        let v = wave;
        let x = [v(0.3), v(1.1), v(2.7), v(0.05)];
        let y = v(0.77);
        let d = dots_with(Portable, x.each_ref().map(|v| v.as_slice()), &y);
        let z = [v(0.9), v(1.7), v(0.2), v(3.3)];
        let g = gram_full(
            Portable,
            x.each_ref().map(|v| v.as_slice()),
            z.each_ref().map(|v| v.as_slice()),
        );
        for a in 0..4 {
            for b in 0..4 {
                assert_eq!(
                    g[a][b].to_bits(),
                    dot(Portable, &x[a], &z[b]).to_bits(),
                    "{a}, {b}"
                );
            }
        }
        for a in 0..4 {
            assert_eq!(d[a].to_bits(), dot(Portable, &x[a], &y).to_bits(), "{a}");
        }
        let c = [0.37, -2.5, 1e-3, 7.0];
        let xs: Vec<_> = x.iter().flat_map(|v| v.iter().copied()).collect();
        let (mut once, mut each) = (y.clone(), y.clone());
        subtract_combination::<_, 4>(Portable, &c, &xs, &mut once);
        for (cb, xb) in c.iter().zip(&x) {
            axpy(Portable, -cb, xb, &mut each);
        }
        assert_eq!(bits(&once), bits(&each));
    }

    /// The predictor's one pass gives the bits of Σ f ψ built by axpys from
    /// zero, then combined with the two state terms.
    #[test]
    fn the_one_pass_predictor_and_residual_give_the_bits_of_their_axpys() {
        let v = wave;
        let (a, x, b, y, l) = (v(0.21), v(1.3), v(2.2), v(0.6), v(0.017));
        let z = [v(0.9), v(1.7), v(0.2), v(3.3)];
        let f = [3.5e4, -2.0e-3, 1.0, -7.7e5];
        let zs: Vec<_> = z.iter().flat_map(|v| v.iter().copied()).collect();
        for n in 1..=4 {
            let mut sum = vec![[0.0; 4]; a.len()];
            for (fj, zj) in f.iter().zip(&z).take(n) {
                axpy(Portable, *fj, zj, &mut sum);
            }
            let mut each = vec![[0.0; 4]; a.len()];
            combine3(Portable, (&a, &x), (&b, &y), (&l, &sum), &mut each);
            let mut once = vec![[0.0; 4]; a.len()];
            let (sa, sb, sc) = (
                (&a[..], &x[..]),
                (&b[..], &y[..]),
                (&l[..], &f[..n], &zs[..]),
            );
            match n {
                1 => combine2_and_scaled_sum::<_, 1>(Portable, sa, sb, sc, &mut once),
                2 => combine2_and_scaled_sum::<_, 2>(Portable, sa, sb, sc, &mut once),
                3 => combine2_and_scaled_sum::<_, 3>(Portable, sa, sb, sc, &mut once),
                _ => combine2_and_scaled_sum::<_, 4>(Portable, sa, sb, sc, &mut once),
            }
            assert_eq!(bits(&once), bits(&each), "{n} vectors");
            // The implicit residual's: combine2, then one axpy per vector.
            let mut each = vec![[0.0; 4]; a.len()];
            combine2(Portable, (&a, &x), (&b, &y), &mut each);
            for (fj, zj) in f.iter().zip(&z).take(n) {
                axpy(Portable, *fj, zj, &mut each);
            }
            let mut once = vec![[0.0; 4]; a.len()];
            let sc = (&f[..n], &zs[..]);
            match n {
                1 => combine2_and_combination::<_, 1>(Portable, sa, sb, sc, &mut once),
                2 => combine2_and_combination::<_, 2>(Portable, sa, sb, sc, &mut once),
                3 => combine2_and_combination::<_, 3>(Portable, sa, sb, sc, &mut once),
                _ => combine2_and_combination::<_, 4>(Portable, sa, sb, sc, &mut once),
            }
            assert_eq!(bits(&once), bits(&each), "residual, {n} vectors");
        }
    }

    /// The implicit stepper's one pass gives product's and add_scaled's bits.
    #[test]
    fn product_and_add_scaled_gives_the_bits_of_each() {
        let (a, x, y) = (wave(0.4), wave(1.9), wave(0.13));
        let (mut p, mut q) = (vec![[0.0; 4]; a.len()], vec![[0.0; 4]; a.len()]);
        product_and_add_scaled(Portable, &a, (&x, -3.7e-2, &y), &mut p, &mut q);
        let (mut p1, mut q1) = (vec![[0.0; 4]; a.len()], vec![[0.0; 4]; a.len()]);
        product(Portable, &a, &x, &mut p1);
        add_scaled(Portable, &x, -3.7e-2, &y, &mut q1);
        assert_eq!(bits(&p), bits(&p1));
        assert_eq!(bits(&q), bits(&q1));
    }

    /// Dots of any number of vectors, four at a time: dot's bits.
    #[test]
    fn dots_each_gives_the_bits_of_dot_for_any_count() {
        let x = wave(0.77);
        for count in 1..=9 {
            let vs: Vec<_> = (0..count).flat_map(|j| wave(0.3 + j as f64)).collect();
            let mut out = vec![0.0; count];
            dots_each(Portable, &vs, &x, &mut out);
            for (j, got) in out.iter().enumerate() {
                let v = &vs[j * x.len()..(j + 1) * x.len()];
                assert_eq!(
                    got.to_bits(),
                    dot(Portable, v, &x).to_bits(),
                    "{j} of {count}"
                );
            }
        }
    }
}
