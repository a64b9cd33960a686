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
#[allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(d > 0.0)` deliberately treats a NaN pivot as a failure, like a non-positive one"
)]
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
    let rank = diag
        .iter()
        .filter(|&&v| v.is_finite() && v * v > rtol * hi * hi)
        .count();
    let cond = if ok && lo > 0.0 {
        (hi / lo) * (hi / lo)
    } else {
        f64::INFINITY
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive-definite pentadiagonal matrix (diagonally dominant), dense.
    fn spd(n: usize) -> Vec<Vec<f64>> {
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            a[i][i] = 6.0 + 0.25 * i as f64;
            if i + 1 < n {
                (a[i][i + 1], a[i + 1][i]) = (-1.5 + 0.1 * i as f64, -1.5 + 0.1 * i as f64);
            }
            if i + 2 < n {
                (a[i][i + 2], a[i + 2][i]) = (0.5, 0.5);
            }
        }
        a
    }

    fn lower_band(a: &[Vec<f64>], bw: usize) -> Vec<f64> {
        let n = a.len();
        let mut ab = vec![0.0; (bw + 1) * n];
        for i in 0..=bw {
            for j in 0..n - i {
                ab[i * n + j] = a[j + i][j];
            }
        }
        ab
    }

    #[test]
    fn cholesky_solves_a_pentadiagonal_system() {
        let (n, bw, nrhs) = (7, 2, 2);
        let a = spd(n);
        let x: Vec<f64> = (0..n * nrhs).map(|k| (k as f64 * 0.7).sin() + 0.5).collect();
        let mut b = vec![0.0; n * nrhs];
        for i in 0..n {
            for c in 0..nrhs {
                b[i * nrhs + c] = (0..n).map(|j| a[i][j] * x[j * nrhs + c]).sum();
            }
        }
        let mut ab = lower_band(&a, bw);
        let f = cholesky(&mut ab, n, bw, 1e-12);
        assert!(f.ok && f.rank == n, "ok {} rank {}", f.ok, f.rank);
        assert!(f.cond.is_finite() && f.cond >= 1.0);
        // L L^T reproduces A inside the band
        let l = |r: usize, c: usize| if r == c { ab[c] } else { ab[(r - c) * n + c] };
        for (i, row) in a.iter().enumerate() {
            for (j, &aij) in row.iter().enumerate().take(i + 1).skip(i.saturating_sub(bw)) {
                let s: f64 = (i.saturating_sub(bw)..=j).map(|k| l(i, k) * l(j, k)).sum();
                assert!((s - aij).abs() < 1e-13, "({i}, {j}): {s} vs {aij}");
            }
        }
        cholesky_solve(&ab, n, bw, &mut b, nrhs);
        for (k, (&g, &e)) in b.iter().zip(&x).enumerate() {
            assert!((g - e).abs() < 1e-14, "entry {k}: {g} vs {e}");
        }
    }

    #[test]
    fn cholesky_stops_at_a_non_positive_or_nan_pivot() {
        let (n, bw) = (5, 2);
        for bad in [-1.0, 0.0, f64::NAN] {
            let mut a = spd(n);
            a[3][3] = bad;
            let mut ab = lower_band(&a, bw);
            let f = cholesky(&mut ab, n, bw, 1e-12);
            assert!(!f.ok, "pivot {bad}");
            assert_eq!(f.cond, f64::INFINITY);
            assert!(f.diag[..3].iter().all(|v| v.is_finite()) && f.diag[3..].iter().all(|v| v.is_nan()));
            assert_eq!(f.rank, 3);
        }
    }
}
