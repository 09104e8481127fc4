//! The 1-D cubic Hermite functions shared by the beam element and the
//! tensor-product BFS plate element.

/// 1-D cubic Hermite functions on an interval of length `h` \[m\] at
/// ξ = s/h ∈ [0, 1], for the dofs (value at 0, slope at 0, value at h,
/// slope at h): values, first and second derivatives with respect to s.
pub fn hermite_1d(xi: f64, h: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let n = [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ];
    let d1 = [
        (6.0 * x2 - 6.0 * xi) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ];
    let d2 = [
        (12.0 * xi - 6.0) / (h * h),
        (6.0 * xi - 4.0) / h,
        (6.0 - 12.0 * xi) / (h * h),
        (6.0 * xi - 2.0) / h,
    ];
    (n, d1, d2)
}

/// The same four functions as cubics in ξ: row a holds the coefficients of
/// ξ⁰ … ξ³ of function a (slopes scaled by `h` \[m\], as in [`hermite_1d`]).
pub fn hermite_coefficients(h: f64) -> [[f64; 4]; 4] {
    [
        [1.0, 0.0, -3.0, 2.0],
        [0.0, h, -2.0 * h, h],
        [0.0, 0.0, 3.0, -2.0],
        [0.0, 0.0, -h, h],
    ]
}
