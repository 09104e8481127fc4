//! Roughness generator against its spectrum (docs/formulation.md, "Roughness", paper eqs. 1–2).
//!
//! Run with `cargo test --test roughness_psd -- --nocapture` to see the
//! recovered/target ratios per frequency bin.

use std::f64::consts::PI;

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;
use vbi::model::roughness::{IsoClass, RoughnessProfile, RoughnessSeries, RoughnessSpec, SEED_N0};

/// A 100 m bridge with 30 m of approach and exit: travel range [-30, 130] m,
/// L_c = 2 × 100 m = 200 m, default band [0.01, 10] cycle/m.
const X_START: f64 = -30.0;
const X_END: f64 = 130.0;
const MIN_LENGTH: f64 = 200.0;

fn iso_b(seed: u64) -> RoughnessSpec {
    RoughnessSpec::Iso {
        class: IsoClass::B,
        seed,
        n_min: 0.01,
        n_max: 10.0,
    }
}

fn psd(a_r: f64, seed: u64) -> RoughnessSpec {
    RoughnessSpec::Psd {
        a_r,
        seed,
        n_min: 0.01,
        n_max: 10.0,
    }
}

/// Log-spaced bins over [lo, hi): `count` edges ratios, each bin a range of indices.
fn log_bins(lo: usize, hi: usize, count: usize) -> Vec<(usize, usize)> {
    let ratio = (hi as f64 / lo as f64).powf(1.0 / count as f64);
    let mut edges: Vec<usize> = (0..=count)
        .map(|b| (lo as f64 * ratio.powi(b as i32)).round() as usize)
        .collect();
    edges.dedup();
    edges.windows(2).map(|w| (w[0], w[1])).collect()
}

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn variance_equals_band_integral_of_s() {
    // Σ a_k²/2 = Σ S(n_k) Δn by construction of a_k = sqrt(2 S Δn); 1e-12 allows
    // the rounding of squaring a square root over ~2000 terms.
    let spec = psd(1e-6, 1);
    let series = RoughnessSeries::new(&spec, X_START, X_END, MIN_LENGTH).unwrap();
    let dn = 1.0 / series.period();
    let riemann: f64 = series.harmonics().iter().map(|h| spec.psd(h.n) * dn).sum();
    let var = series.variance();
    let rel = (var - riemann).abs() / riemann;
    println!("Σa²/2 = {var:.6e} m², Σ S Δn = {riemann:.6e} m², rel diff {rel:.1e}");
    assert!(rel <= 1e-12, "rel diff {rel:e}");

    // The sum is the midpoint rule for ∫ S dn over [n_first − Δn/2, n_last + Δn/2];
    // its error is at most Σ Δn³/24 max|S''| per cell, S'' = 6 A_r n0² n^-4.
    let a_n0 = 1e-6 * SEED_N0 * SEED_N0;
    let first = series.harmonics()[0].n;
    let last = series.harmonics().last().unwrap().n;
    let (lo, hi) = (first - dn / 2.0, last + dn / 2.0);
    let exact = a_n0 * (1.0 / lo - 1.0 / hi);
    let bound: f64 = series
        .harmonics()
        .iter()
        .map(|h| dn.powi(3) / 24.0 * 6.0 * a_n0 * (h.n - dn / 2.0).powi(-4))
        .sum();
    println!(
        "∫S dn over the cells = {exact:.6e} m², midpoint error {:.3e} ≤ bound {bound:.3e}",
        (var - exact).abs()
    );
    assert!((var - exact).abs() <= bound);

    // Eq. 2 as printed: a_k = sqrt(4 A_r (2πk/(L_c n0))^-2 · 2π/L_c); its
    // variance per harmonic is S(n_k) Δn / π.
    let l_c = series.period();
    for (i, h) in series.harmonics().iter().enumerate() {
        let k = (series.k_first() + i) as f64;
        let printed =
            (4.0 * 1e-6 * (2.0 * PI * k / (l_c * SEED_N0)).powi(-2) * 2.0 * PI / l_c).sqrt();
        let ratio = printed * printed / (h.amplitude * h.amplitude);
        assert!((ratio * PI - 1.0).abs() <= 1e-12, "k={k}: ratio {ratio}");
    }
}

#[test]
fn grid_variance_is_parseval() {
    // The grid holds exactly one period and every harmonic is below Nyquist, so
    // the sample mean of r² is Σ a_k²/2 up to rounding (1e-9 relative is ~1e6
    // ulps of slack for N = 65536 terms); likewise r'² and Σ (2π n a)²/2.
    for seed in [1, 2, 77] {
        let spec = iso_b(seed);
        let series = RoughnessSeries::new(&spec, X_START, X_END, MIN_LENGTH).unwrap();
        let p = RoughnessProfile::from_series(&series);
        let n = p.samples().len() as f64;
        let mean = p.samples().iter().map(|s| s.r).sum::<f64>() / n;
        let var = p.samples().iter().map(|s| s.r * s.r).sum::<f64>() / n;
        let dvar = p.samples().iter().map(|s| s.dr_dx * s.dr_dx).sum::<f64>() / n;
        let target = series.variance();
        let dtarget: f64 = series
            .harmonics()
            .iter()
            .map(|h| 0.5 * (2.0 * PI * h.n * h.amplitude).powi(2))
            .sum();
        println!(
            "seed {seed}: rms r = {:.4e} m, var rel err {:.1e}; rms r' = {:.4e}, rel err {:.1e}; mean/rms {:.1e}",
            target.sqrt(),
            (var - target).abs() / target,
            dtarget.sqrt(),
            (dvar - dtarget).abs() / dtarget,
            mean.abs() / target.sqrt()
        );
        assert!((var - target).abs() <= 1e-9 * target);
        assert!((dvar - dtarget).abs() <= 1e-9 * dtarget);
        assert!(mean.abs() <= 1e-12 * target.sqrt());
    }
}

/// One-sided PSD estimate of a real record by the periodogram with window w:
/// Ŝ(m / (M dx)) = 2 dx |Σ_j w_j r_j e^{−2πi mj/M}|² / Σ_j w_j², m = 1 … M/2 − 1.
fn periodogram_into(
    record: &[f64],
    window: &[f64],
    dx: f64,
    fft: &dyn rustfft::Fft<f64>,
    buf: &mut [Complex<f64>],
    out: &mut [f64],
) {
    let w2: f64 = window.iter().map(|w| w * w).sum();
    for ((b, &r), &w) in buf.iter_mut().zip(record).zip(window) {
        *b = Complex::new(r * w, 0.0);
    }
    fft.process(buf);
    for (o, b) in out.iter_mut().zip(buf.iter()) {
        *o = 2.0 * dx * b.norm_sqr() / w2;
    }
}

#[test]
fn full_period_periodogram_returns_s_exactly() {
    // Over exactly one period the rectangular-window periodogram at n_k = k/L_c is
    // a_k²/(2 Δn) = S(n_k): the random-phase series has deterministic amplitudes,
    // so there is no χ² scatter, only rounding (1e-9 relative). Eq. 2 as printed
    // would give 1/π = 0.318 here. Out of band the estimate must be ~0.
    let spec = iso_b(5);
    let series = RoughnessSeries::new(&spec, X_START, X_END, MIN_LENGTH).unwrap();
    let p = RoughnessProfile::from_series(&series);
    let n = p.samples().len();
    let record: Vec<f64> = p.samples().iter().map(|s| s.r).collect();
    let window = vec![1.0; n];
    let fft = FftPlanner::<f64>::new().plan_fft_forward(n);
    let mut buf = vec![Complex::new(0.0, 0.0); n];
    let mut est = vec![0.0; n];
    periodogram_into(&record, &window, p.dx(), fft.as_ref(), &mut buf, &mut est);
    let l_c = series.period();
    let k_first = series.k_first();
    let k_last = k_first + series.harmonics().len() - 1;
    let s_max = spec.psd(k_first as f64 / l_c);
    let mut worst: f64 = 0.0;
    for (k, &e) in est.iter().enumerate().take(n / 2).skip(1) {
        let nk = k as f64 / l_c;
        if (k_first..=k_last).contains(&k) {
            worst = worst.max((e / spec.psd(nk) - 1.0).abs());
        } else {
            assert!(e <= 1e-20 * s_max, "k={k}: out-of-band {e:e}");
        }
    }
    println!(
        "full period: max |Ŝ/S − 1| over {} harmonics = {worst:.2e}",
        k_last - k_first + 1
    );
    for (lo, hi) in log_bins(k_first, k_last + 1, 8) {
        let mean: f64 = (lo..hi)
            .map(|k| est[k] / spec.psd(k as f64 / l_c))
            .sum::<f64>()
            / (hi - lo) as f64;
        println!(
            "  n ∈ [{:.3}, {:.3}) cycle/m: Ŝ/S = {mean:.12}",
            lo as f64 / l_c,
            hi as f64 / l_c
        );
    }
    assert!(worst <= 1e-9);
}

#[test]
fn welch_estimate_recovers_s_within_statistics() {
    // A spectral estimate that does not know the period: Welch with periodic Hann
    // windows over 8 non-overlapping segments of L_c/8 = 25 m (they tile one
    // period), 32 seeds, so K = 256 segment periodograms per frequency.
    //
    // Expected value over the phases: E Ŝ(f_m) = (2 dx / Σw²) Σ_k S(n_k) Δn/2
    // (|W(m − k/8)|² + |W(m + k/8)|²), W(μ) = Σ_i w_i e^{−2πi μ i/M}, computed
    // from the TARGET S and the window alone (W by one zero-padded FFT), i.e.
    // the estimator's own leakage bias, not the generator's amplitudes.
    // Statistics: each Ŝ/EŜ is a random-phase sum at most as variable
    // as an exponential (χ²₂/2, relative variance 1); adjacent Hann bins correlate
    // with ρ = −2/3 and next ones 1/6 (power correlations 4/9, 1/36), so a mean
    // over J bins and K segments has relative std σ ≤ sqrt((1 + 8/9 + 1/18)/(J K)).
    // Tolerance 4σ per bin. Bins: f_m = m/25 m, m ∈ [8, 240): away from the band
    // edges 0.01 and 10 cycle/m by more than the Hann main lobe (2 bins).
    let seeds = 32u64;
    let segments = 8;
    let l_c = MIN_LENGTH;
    let first = RoughnessProfile::generate(&iso_b(1), X_START, X_END, MIN_LENGTH).unwrap();
    let n = first.samples().len();
    let dx = first.dx();
    let m_len = n / segments;
    let window: Vec<f64> = (0..m_len)
        .map(|i| (PI * i as f64 / m_len as f64).sin().powi(2))
        .collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(m_len);
    let mut buf = vec![Complex::new(0.0, 0.0); m_len];
    let mut est = vec![0.0; m_len];
    let mut sum = vec![0.0; m_len];
    let mut record = vec![0.0; m_len];
    for seed in 1..=seeds {
        let p = RoughnessProfile::generate(&iso_b(seed), X_START, X_END, MIN_LENGTH).unwrap();
        assert_eq!(p.samples().len(), n);
        for seg in p.samples().chunks_exact(m_len) {
            for (r, s) in record.iter_mut().zip(seg) {
                *r = s.r;
            }
            periodogram_into(&record, &window, dx, fft.as_ref(), &mut buf, &mut est);
            for (a, e) in sum.iter_mut().zip(&est) {
                *a += e;
            }
        }
    }
    let k_count = (seeds as usize * segments) as f64;

    // |W(p/8)|² for all p by one FFT of the window zero-padded to N = 8 M.
    let mut wbuf: Vec<Complex<f64>> = (0..n)
        .map(|i| Complex::new(if i < m_len { window[i] } else { 0.0 }, 0.0))
        .collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(n)
        .process(&mut wbuf);
    let w_pow: Vec<f64> = wbuf.iter().map(|z| z.norm_sqr()).collect();
    let spec = iso_b(1);
    let series = RoughnessSeries::new(&spec, X_START, X_END, MIN_LENGTH).unwrap();
    let dn = 1.0 / l_c;
    let expected = |m: usize| -> f64 {
        let mut e = 0.0;
        for (i, h) in series.harmonics().iter().enumerate() {
            let k = series.k_first() + i;
            let s_dn = spec.psd(h.n) * dn;
            let minus = (segments * m + n - k) % n;
            let plus = (segments * m + k) % n;
            e += s_dn / 2.0 * (w_pow[minus] + w_pow[plus]);
        }
        2.0 * dx * e / w2
    };

    let corr_factor: f64 = 1.0 + 8.0 / 9.0 + 1.0 / 18.0;
    println!(
        "Welch, {seeds} seeds × {segments} segments of {} m, Hann:",
        l_c / segments as f64
    );
    println!("  n band [cycle/m]     J   Ŝ/S      EŜ/S (bias)  Ŝ/EŜ − 1   4σ");
    for (lo, hi) in log_bins(8, 240, 6) {
        let j = (hi - lo) as f64;
        let (mut to_s, mut to_e, mut bias) = (0.0, 0.0, 0.0);
        for (m, s) in sum.iter().enumerate().take(hi).skip(lo) {
            let f = m as f64 / (m_len as f64 * dx);
            let mean = s / k_count;
            let e = expected(m);
            to_s += mean / spec.psd(f) / j;
            to_e += mean / e / j;
            bias += e / spec.psd(f) / j;
        }
        let tol = 4.0 * (corr_factor / (j * k_count)).sqrt();
        println!(
            "  [{:6.3}, {:6.3})  {:4}  {to_s:.4}   {bias:.5}      {:+.4}    {tol:.4}",
            lo as f64 / (m_len as f64 * dx),
            hi as f64 / (m_len as f64 * dx),
            hi - lo,
            to_e - 1.0
        );
        assert!((to_e - 1.0).abs() <= tol, "bin [{lo}, {hi}): Ŝ/EŜ = {to_e}");
        // The Hann leakage bias of an n^-2 spectrum is ≈ 1/m² (second moment of
        // the Hann kernel, 1/(3 L²)); at m ≥ 8 it stays below 1/64 = 1.6 %.
        assert!(
            (bias - 1.0).abs() <= 1.0 / (lo * lo) as f64,
            "bias {bias} at m = {lo}"
        );
    }
}

#[test]
fn iso_classes_and_seed_mapping() {
    // ISO 8608: class B's geometric mean Gd(0.1) = 64e-6 m³, ×4 per class.
    let b = iso_b(1);
    assert_eq!(b.psd(0.1), 64e-6);
    let expected = [
        16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6, 16384e-6, 65536e-6, 262144e-6,
    ];
    for (class, gd) in IsoClass::ALL.into_iter().zip(expected) {
        assert_eq!(class.gd_n0(), gd, "{class:?}");
    }
    // Waviness 2: Gd(n) = Gd(0.1) (n/0.1)^-2.
    assert!((b.psd(1.0) - 64e-8).abs() <= 1e-15 * 64e-8);
    // Seed's A_r: Gd(0.1) = A_r (0.1 · 2π)^-2 ≈ 2.533 A_r.
    let a_r = 3e-6;
    let s = psd(a_r, 1).psd(0.1);
    let mapped = a_r * (0.1 * 2.0 * PI).powi(-2);
    assert!((s - mapped).abs() <= 1e-15 * mapped);
    assert!((s / a_r - 2.533_029_591).abs() <= 1e-9, "{}", s / a_r);
    // And the seed's own reference point: S(n0) = A_r.
    assert!((psd(a_r, 1).psd(SEED_N0) - a_r).abs() <= 1e-15 * a_r);
}

#[test]
fn same_seed_same_profile_different_seed_different_profile() {
    let a = RoughnessProfile::generate(&iso_b(42), X_START, X_END, MIN_LENGTH).unwrap();
    let b = RoughnessProfile::generate(&iso_b(42), X_START, X_END, MIN_LENGTH).unwrap();
    assert!(a
        .samples()
        .iter()
        .zip(b.samples())
        .all(|(p, q)| p.r.to_bits() == q.r.to_bits() && p.dr_dx.to_bits() == q.dr_dx.to_bits()));
    let c = RoughnessProfile::generate(&iso_b(43), X_START, X_END, MIN_LENGTH).unwrap();
    // Different phases: the two profiles are uncorrelated. Compare slopes r':
    // their spectrum (2πn)² S is flat, so the correlation coefficient over one
    // period, Σ_k w_k cos(Δφ_k) with equal weights over K ≈ 2000 harmonics, has
    // std 1/sqrt(2K) ≈ 0.016; |ρ| < 0.1 is a 6σ margin. (r itself is dominated
    // by its few longest waves, std ≈ 0.3, too weak a test.)
    let (mut ac, mut aa, mut cc) = (0.0, 0.0, 0.0);
    for (p, q) in a.samples().iter().zip(c.samples()) {
        ac += p.dr_dx * q.dr_dx;
        aa += p.dr_dx * p.dr_dx;
        cc += q.dr_dx * q.dr_dx;
    }
    let rho = ac / (aa * cc).sqrt();
    println!("slope correlation of seeds 42 and 43: {rho:.4}");
    assert!(rho.abs() < 0.1);
    assert!(
        a.samples()
            .iter()
            .zip(c.samples())
            .filter(|(p, q)| p.r == q.r)
            .count()
            == 0
    );

    // The phase stream is ChaCha8's: pin seed 1's first phases so a change in
    // rand_chacha (or in the phase recipe) cannot pass silently.
    let series = RoughnessSeries::new(&psd(1e-6, 1), 0.0, 10.0, 100.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for h in series.harmonics().iter().take(3) {
        assert_eq!(h.phase, 2.0 * PI * uniform(&mut rng));
    }
    let pinned: Vec<u64> = series
        .harmonics()
        .iter()
        .take(3)
        .map(|h| h.phase.to_bits())
        .collect();
    println!("seed 1 first phases (bits): {pinned:?}");
    assert_eq!(pinned, PINNED_PHASES);
}

/// φ_1, φ_2, φ_3 for seed 1 (k_first = 1 with L_c = 100 m, n_min = 0.01),
/// recorded with rand_chacha 0.10.0.
const PINNED_PHASES: [u64; 3] = [
    4612876977353113587,
    4602724447292149450,
    4615622835906669942,
];

#[test]
fn eval_matches_direct_series_off_grid() {
    // Rigorous cubic Hermite bounds per cell: |r − p| ≤ h⁴/384 max|r⁗| and
    // |r' − p'| ≤ √3/216 h³ max|r⁗|, with max|r⁗| ≤ Σ a_k (2π n_k)⁴. The brief's
    // target, 1e-6 of the rms, is met by the typical error (≈ 3e-8 rms, maxima
    // ≈ 1e-7, for dx = 1/(32 n_max), see POINTS_PER_WAVELENGTH).
    let spec = iso_b(9);
    let series = RoughnessSeries::new(&spec, X_START, X_END, MIN_LENGTH).unwrap();
    let p = RoughnessProfile::from_series(&series);
    let h = p.dx();
    let r4: f64 = series
        .harmonics()
        .iter()
        .map(|k| k.amplitude * (2.0 * PI * k.n).powi(4))
        .sum();
    let rms = series.variance().sqrt();
    let drms: f64 = series
        .harmonics()
        .iter()
        .map(|k| 0.5 * (2.0 * PI * k.n * k.amplitude).powi(2))
        .sum::<f64>()
        .sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let (mut err_r, mut err_dr, mut err_fd) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..2000 {
        let x = X_START + (X_END - X_START) * uniform(&mut rng);
        let (r, dr) = p.eval(x);
        let (r_ref, dr_ref) = series.eval_direct(x);
        err_r = err_r.max((r - r_ref).abs());
        err_dr = err_dr.max((dr - dr_ref).abs());
        // Central difference of eval (ε = 1e-3 dx): truncation ε²/6 |p'''| ~
        // 1e-8 of r' rms, rounding 1e-16 |r| / ε ~ 1e-11.
        let eps = 1e-3 * h;
        let fd = (p.eval(x + eps).0 - p.eval(x - eps).0) / (2.0 * eps);
        err_fd = err_fd.max((fd - dr).abs());
    }
    let bound_r = h.powi(4) / 384.0 * r4;
    let bound_dr = 3f64.sqrt() / 216.0 * h.powi(3) * r4;
    println!(
        "eval vs series: max |Δr| = {err_r:.2e} m = {:.2e} rms (bound {:.2e} rms); \
         max |Δr'| = {err_dr:.2e} = {:.2e} r'-rms (bound {:.2e}); FD vs r' {:.2e} r'-rms",
        err_r / rms,
        bound_r / rms,
        err_dr / drms,
        bound_dr / drms,
        err_fd / drms
    );
    assert!(err_r <= bound_r);
    assert!(err_dr <= bound_dr);
    assert!(err_r <= 1e-6 * rms);
    assert!(err_fd <= 1e-6 * drms);
}

#[test]
fn profile_does_not_depend_on_where_the_range_starts() {
    // Phases refer to absolute x: two ranges with the same L_c give the same r(x)
    // on their overlap, up to the two grids' interpolation errors (1e-6 rms each).
    let a = RoughnessProfile::generate(&iso_b(4), 0.0, 100.0, MIN_LENGTH).unwrap();
    let b = RoughnessProfile::generate(&iso_b(4), -37.3, 90.0, MIN_LENGTH).unwrap();
    let series = RoughnessSeries::new(&iso_b(4), 0.0, 100.0, MIN_LENGTH).unwrap();
    let rms = series.variance().sqrt();
    let mut worst: f64 = 0.0;
    for i in 0..900 {
        let x = 0.1 * i as f64 + 0.0123;
        worst = worst.max((a.eval(x).0 - b.eval(x).0).abs());
    }
    assert!(worst <= 2e-6 * rms, "{}", worst / rms);
}

#[test]
fn none_and_zero_amplitude_give_exactly_zero() {
    let flat =
        RoughnessProfile::generate(&RoughnessSpec::None, X_START, X_END, MIN_LENGTH).unwrap();
    assert!(flat.is_flat());
    assert!(flat.samples().is_empty());
    for x in [-1e6, X_START, 0.0, 42.42, X_END, 1e9] {
        assert_eq!(flat.eval(x), (0.0, 0.0));
    }
    assert_eq!(RoughnessProfile::flat().eval(3.0), (0.0, 0.0));
    assert_eq!(RoughnessSpec::None.psd(0.1), 0.0);
    let zero = RoughnessProfile::generate(&psd(0.0, 1), X_START, X_END, MIN_LENGTH).unwrap();
    assert!(zero.samples().iter().all(|s| s.r == 0.0 && s.dr_dx == 0.0));
    assert_eq!(zero.eval(12.345), (0.0, 0.0));
}

/// One seed, one road: the three-span deck's two-way traffic at truck speeds
/// whose travel ranges differ (the car stays on the road as long as the
/// truck does, so its end moves with the truck's speed) but need the same
/// road length reads the same road, bit for bit, wherever both runs' wheels
/// go. Pairs in the band where the range is under 2L (road length 2L) and
/// in the one above it (4L).
#[test]
fn a_seed_is_one_road_at_every_speed_of_one_road_length() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("configs/three-span-two-lane.toml");
    let road = |speed: f64| {
        let loaded =
            vbi::config::load(&path, &[format!("vehicles.0.speed={speed}")]).expect("config");
        let scenario = vbi::config::build_scenario(&loaded).expect("scenario");
        scenario.model.problem.roughness
    };
    for (slow, fast) in [(20.0, 26.0), (10.0, 12.0)] {
        let (a, b) = (road(slow), road(fast));
        let period = |p: &RoughnessProfile| p.samples().len() as f64 * p.dx();
        assert_ne!(
            (a.x_start(), a.x_end()),
            (b.x_start(), b.x_end()),
            "the travel ranges differ"
        );
        assert_eq!(period(&a), period(&b), "{slow} and {fast} m/s: one period");
        let (lo, hi) = (a.x_start().max(b.x_start()), a.x_end().min(b.x_end()));
        for i in 0..=2000 {
            let x = lo + (hi - lo) * i as f64 / 2000.0;
            for side in [1.0, -1.0] {
                let (ra, rb) = (a.eval_at(x, side), b.eval_at(x, side));
                assert_eq!(
                    (ra.0.to_bits(), ra.1.to_bits()),
                    (rb.0.to_bits(), rb.1.to_bits()),
                    "{slow} and {fast} m/s at x = {x} m, side {side}"
                );
            }
        }
        println!(
            "{slow} / {fast} m/s: ranges [{:.1}, {:.1}] / [{:.1}, {:.1}] m, period {} m",
            a.x_start(),
            a.x_end(),
            b.x_start(),
            b.x_end(),
            period(&a)
        );
    }
}
