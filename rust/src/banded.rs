//! Banded symmetric positive-definite solves (Cholesky), the linear algebra of the fairing
//! normal equations.  Phase 2 assembles the band in Rust and calls [`cholesky`] directly; the
//! rank and condition figures the numpy solver reports are kept here.
//!
//! Storage is LAPACK's lower band form (scipy's `solveh_banded(..., lower=True)`):
//! `ab[i * n + j] = A[j + i, j]` for `0 <= i <= bw`.

/// Outcome of a factorization: the pivots' range gives the rank and condition figures.
pub struct Factor {
    /// Diagonal of L (square roots of the pivots); NaN from the first non-positive pivot on.
    pub diag: Vec<f64>,
    /// Number of pivots above `rtol * largest pivot` (the numerical rank).
    pub rank: usize,
    /// (max L_jj / min L_jj)^2: a lower bound on the 2-norm condition number.
    pub cond: f64,
    /// False when a pivot was not positive (the matrix is not positive definite).
    pub ok: bool,
}

/// In-place lower-band Cholesky of an n x n matrix of half-bandwidth `bw`.
pub fn cholesky(ab: &mut [f64], n: usize, bw: usize, rtol: f64) -> Factor {
    let mut diag = vec![f64::NAN; n];
    let mut ok = true;
    for j in 0..n {
        let mut d = ab[j];
        let k0 = j.saturating_sub(bw);
        for k in k0..j {
            let l = ab[(j - k) * n + k];
            d -= l * l;
        }
        if !(d > 0.0) {
            ok = false;
            break;
        }
        let ljj = d.sqrt();
        ab[j] = ljj;
        diag[j] = ljj;
        for i in j + 1..(j + bw + 1).min(n) {
            let mut s = ab[(i - j) * n + j];
            let k0 = i.saturating_sub(bw);
            for k in k0..j {
                s -= ab[(i - k) * n + k] * ab[(j - k) * n + k];
            }
            ab[(i - j) * n + j] = s / ljj;
        }
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for &v in diag.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let rank = diag.iter().filter(|&&v| v.is_finite() && v * v > rtol * hi * hi).count();
    let cond = if ok && lo > 0.0 { (hi / lo) * (hi / lo) } else { f64::INFINITY };
    Factor { diag, rank, cond, ok }
}

/// Solve L L^T x = b in place for `nrhs` right-hand sides stored row-major (n, nrhs).
pub fn cholesky_solve(l: &[f64], n: usize, bw: usize, b: &mut [f64], nrhs: usize) {
    for c in 0..nrhs {
        for j in 0..n {
            let mut s = b[j * nrhs + c];
            for k in j.saturating_sub(bw)..j {
                s -= l[(j - k) * n + k] * b[k * nrhs + c];
            }
            b[j * nrhs + c] = s / l[j];
        }
        for j in (0..n).rev() {
            let mut s = b[j * nrhs + c];
            for i in j + 1..(j + bw + 1).min(n) {
                s -= l[(i - j) * n + j] * b[i * nrhs + c];
            }
            b[j * nrhs + c] = s / l[j];
        }
    }
}
