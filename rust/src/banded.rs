//! Banded linear algebra: the one home of the crate's banded solvers.
//!
//! - [`cholesky`] / [`cholesky_solve`]: symmetric positive-definite systems in LAPACK's lower
//!   band form (scipy's `solveh_banded(..., lower=True)`, `ab[i * n + j] = A[j + i, j]` for
//!   `0 <= i <= bw`), with the rank and condition figures the numpy solver reports.
//! - [`band_lu`] / [`band_solve`]: LU with partial pivoting in LAPACK's general band storage
//!   (`dgbtf2` / `dgbtrs`, column-major), factored once and solved for many right-hand sides:
//!   the damped KKT steps of the fairing (`fair::Step`), two border columns and one residual
//!   vector per damping.
//! - [`band_lu_solve`]: the same elimination (the same pivots) on working rows, applied to
//!   (n, d) right-hand sides as it goes: the interpolation systems (`interp::square_band`),
//!   solved once for all coordinates.
//!
//! The two LUs are kept apart on purpose.  They are not the same operations: [`band_solve`]
//! divides by each pivot in the back substitution where [`band_lu_solve`] multiplies by its
//! reciprocal, [`band_lu`] skips a column whose U entry is zero where [`band_lu_solve`] skips
//! a row whose multiplier is zero (which differ on signed zeros and on infinities), and
//! [`band_lu`] refuses a non-finite pivot; merging them would change the bits of one caller's
//! results (the interpolation and fairing results each backend reproduces).  They are also
//! laid out for their callers: the row form walks the rows and their d coordinates in
//! memory order; on the natural-end system (n = 10^6, kl = ku = 2, d = 2) it took about 90
//! ms against about 180 ms for the column form factoring and then solving the two coordinates
//! one at a time (best of five, on a shared machine) (`tests::time_the_two_band_lus`, `cargo test --release -- --ignored
//! --nocapture time_the`).  `interp::natural_band` streams a third, fused copy of the row
//! form's elimination (its rows evaluated as the elimination reaches them); its test checks
//! it against [`band_lu_solve`] bit for bit.

use crate::alloc::zeroed;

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

// ---------------------------------------------------------------------- general band LU

/// In-place banded LU with partial pivoting (LAPACK `dgbtf2`): `ab` column-major with
/// `ld = 2 kl + ku + 1` rows, A(i, j) at `ab[j * ld + kl + ku + i - j]`.  Returns the pivots,
/// or None when a pivot is zero or not finite (singular).
pub fn band_lu(ab: &mut [f64], n: usize, kl: usize, ku: usize) -> Option<Vec<usize>> {
    let ld = 2 * kl + ku + 1;
    let kv = kl + ku;
    let mut piv = vec![0usize; n];
    let mut ju = 0usize;
    let mut l = vec![0.0; kl + 1];
    for j in 0..n {
        let km = kl.min(n - 1 - j);
        let col = j * ld + kv;
        let mut jp = 0usize;
        let mut best = ab[col].abs();
        for i in 1..=km {
            let a = ab[col + i].abs();
            if a > best {
                best = a;
                jp = i;
            }
        }
        piv[j] = j + jp;
        if !(ab[col + jp] != 0.0 && ab[col + jp].is_finite()) {
            return None;
        }
        ju = ju.max((j + ku + jp).min(n - 1));
        if jp != 0 {
            for cc in j..=ju {
                let base = cc * ld + kv - cc;
                ab.swap(base + j, base + j + jp);
            }
        }
        let inv = 1.0 / ab[col];
        let sub = &mut ab[col + 1..col + 1 + km];
        for a in sub.iter_mut() {
            *a *= inv;
        }
        l[1..1 + km].copy_from_slice(sub);
        for cc in j + 1..=ju {
            let base = cc * ld + kv - cc;
            let f = ab[base + j];
            if f != 0.0 {
                let dst = &mut ab[base + j + 1..base + j + 1 + km];
                for (i, d) in dst.iter_mut().enumerate() {
                    *d -= l[i + 1] * f;
                }
            }
        }
    }
    Some(piv)
}

/// Solve with an LU from [`band_lu`] (LAPACK `dgbtrs`, no transpose), one right-hand side in place.
pub fn band_solve(lu: &[f64], piv: &[usize], n: usize, kl: usize, ku: usize, b: &mut [f64]) {
    let ld = 2 * kl + ku + 1;
    let kv = kl + ku;
    for j in 0..n {
        let lm = kl.min(n - 1 - j);
        let q = piv[j];
        if q != j {
            b.swap(q, j);
        }
        let bj = b[j];
        if bj != 0.0 {
            let col = j * ld + kv;
            for i in 1..=lm {
                b[j + i] -= lu[col + i] * bj;
            }
        }
    }
    for j in (0..n).rev() {
        let col = j * ld + kv;
        let bj = b[j] / lu[col];
        b[j] = bj;
        if bj != 0.0 {
            let i0 = j.saturating_sub(kv);
            for i in i0..j {
                b[i] -= lu[col + i - j] * bj;
            }
        }
    }
}

/// Gaussian elimination with partial pivoting on a band matrix (LAPACK `dgbtf2`'s choices:
/// the first largest |entry| of the column is the pivot), applied to the right-hand sides
/// (n, d) as it goes, then back substitution with U.  `lu` holds row i's columns
/// i - kl ... i + kl + ku at `lu[i * ww + (c + kl - i)]`.  Returns U's diagonal and LAPACK's
/// `info` (0, or 1 + the first column without a non-zero pivot, where it stops).
pub fn band_lu_solve(lu: &mut [f64], n: usize, kl: usize, ku: usize, b: &mut [f64], d: usize) -> (Vec<f64>, usize) {
    // constant widths for the usual cases (natural ends: kl = ku = 2), so that the compiler
    // unrolls the short loops of the body
    match (kl, ku, d) {
        (2, 2, 2) => band_lu_body(lu, n, 2, 2, b, 2),
        (2, 2, 3) => band_lu_body(lu, n, 2, 2, b, 3),
        _ => band_lu_body(lu, n, kl, ku, b, d),
    }
}

#[inline(always)]
fn band_lu_body(lu: &mut [f64], n: usize, kl: usize, ku: usize, b: &mut [f64], d: usize) -> (Vec<f64>, usize) {
    let ww = 2 * kl + ku + 1;
    let at = |i: usize, c: usize| i * ww + (c + kl - i);
    let mut udiag: Vec<f64> = zeroed(n);
    for j in 0..n {
        let last = (j + kl).min(n - 1);
        let mut piv = j;
        let mut best = lu[at(j, j)].abs();
        for i in j + 1..=last {
            let v = lu[at(i, j)].abs();
            if v > best {
                best = v;
                piv = i;
            }
        }
        if best == 0.0 {
            return (udiag, j + 1);
        }
        let right = (j + kl + ku).min(n - 1);
        if piv != j {
            for c in j..=right {
                lu.swap(at(j, c), at(piv, c));
            }
            for k in 0..d {
                b.swap(j * d + k, piv * d + k);
            }
        }
        let pv = lu[at(j, j)];
        udiag[j] = pv;
        let inv = 1.0 / pv;
        for i in j + 1..=last {
            let l = lu[at(i, j)] * inv;
            if l == 0.0 {
                continue;
            }
            lu[at(i, j)] = 0.0;
            for c in j + 1..=right {
                lu[at(i, c)] -= l * lu[at(j, c)];
            }
            for k in 0..d {
                b[i * d + k] -= l * b[j * d + k];
            }
        }
    }
    let inv_diag: Vec<f64> = udiag.iter().map(|&v| 1.0 / v).collect();
    // the farthest column first: x_{j+1}, solved just before, enters last, so that each row
    // waits on one multiply-subtract of the previous rather than on the whole sum
    for j in (0..n).rev() {
        let right = (j + kl + ku).min(n - 1);
        for k in 0..d {
            let mut s = b[j * d + k];
            for c in (j + 1..=right).rev() {
                s -= lu[at(j, c)] * b[c * d + k];
            }
            b[j * d + k] = s * inv_diag[j];
        }
    }
    (udiag, 0)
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

    /// Dense Gaussian elimination with partial pivoting, for reference.
    fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for j in 0..n {
            let p = (j..n).max_by(|&r, &s| a[r][j].abs().total_cmp(&a[s][j].abs())).unwrap();
            a.swap(j, p);
            b.swap(j, p);
            let (top, below) = a.split_at_mut(j + 1);
            let pr = &top[j];
            for (k, row) in below.iter_mut().enumerate() {
                let f = row[j] / pr[j];
                for (v, &pv) in row[j..].iter_mut().zip(&pr[j..]) {
                    *v -= f * pv;
                }
                b[j + 1 + k] -= f * b[j];
            }
        }
        for j in (0..n).rev() {
            let s: f64 = (j + 1..n).map(|c| a[j][c] * b[c]).sum();
            b[j] = (b[j] - s) / a[j][j];
        }
        b
    }

    #[test]
    fn band_lu_agrees_with_a_dense_solve_when_pivoting() {
        let (n, kl, ku) = (9usize, 2usize, 1usize);
        let ld = 2 * kl + ku + 1;
        // small diagonal, larger sub-diagonals: the elimination must pivot
        let mut a = vec![vec![0.0; n]; n];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if j + kl >= i && i + ku >= j {
                    *v = if i == j {
                        0.01 * (i as f64 + 1.0)
                    } else {
                        1.0 + ((3 * i + 5 * j) % 7) as f64 * 0.3
                    };
                }
            }
        }
        let mut ab = vec![0.0; n * ld];
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    ab[j * ld + kl + ku + i - j] = v;
                }
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
        let want = dense_solve(a.clone(), b.clone());
        let piv = band_lu(&mut ab, n, kl, ku).expect("non-singular");
        assert!(piv.iter().enumerate().any(|(j, &q)| q != j));
        let mut x = b.clone();
        band_solve(&ab, &piv, n, kl, ku, &mut x);
        for (i, (&g, &e)) in x.iter().zip(&want).enumerate() {
            assert!((g - e).abs() < 1e-12 * (1.0 + e.abs()), "x[{i}]: {g} vs {e}");
        }
        // and the residual of the original system is at rounding level
        for (i, row) in a.iter().enumerate() {
            let r: f64 = row.iter().zip(&x).map(|(p, q)| p * q).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-12, "row {i}: residual {r}");
        }
    }

    #[test]
    fn band_lu_reports_a_singular_matrix() {
        // a zero column
        let (n, kl, ku) = (4usize, 1usize, 1usize);
        let ld = 2 * kl + ku + 1;
        let mut ab = vec![0.0; n * ld];
        for j in [0usize, 1, 3] {
            for i in j.saturating_sub(ku)..(j + kl + 1).min(n) {
                ab[j * ld + kl + ku + i - j] = 1.0 + (i + j) as f64;
            }
        }
        assert!(band_lu(&mut ab, n, kl, ku).is_none());
    }

    #[test]
    fn band_lu_solves_a_tridiagonal_system_needing_pivots() {
        // [[0, 1, 0], [1, 0, 1], [0, 1, 1]] x = [1, 2, 2]  ->  x = [1, 1, 1]
        let (kl, ku, n) = (1usize, 1usize, 3usize);
        let ww = 2 * kl + ku + 1;
        let mut lu = vec![0.0; n * ww];
        let a = [[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
        for i in 0..n {
            for c in 0..n {
                if a[i][c] != 0.0 {
                    lu[i * ww + (c + kl - i)] = a[i][c];
                }
            }
        }
        let mut b = vec![1.0, 2.0, 2.0];
        let (_, info) = band_lu_solve(&mut lu, n, kl, ku, &mut b, 1);
        assert_eq!(info, 0);
        for v in b {
            assert!((v - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn the_two_band_lus_agree_to_rounding() {
        // the same system through both layouts: the same pivots, results equal to rounding
        // (not to the bit: see the module notes)
        let (n, kl, ku, d) = (40usize, 2usize, 2usize, 2usize);
        let (a, b) = random_band(n, kl, ku, d, 3);
        let (mut rows, mut cols) = (row_form(&a, n, kl, ku), col_form(&a, n, kl, ku));
        let mut x = b.clone();
        let (_, info) = band_lu_solve(&mut rows, n, kl, ku, &mut x, d);
        assert_eq!(info, 0);
        let piv = band_lu(&mut cols, n, kl, ku).expect("non-singular");
        for k in 0..d {
            let mut y: Vec<f64> = (0..n).map(|i| b[i * d + k]).collect();
            band_solve(&cols, &piv, n, kl, ku, &mut y);
            for i in 0..n {
                let (g, e) = (x[i * d + k], y[i]);
                assert!((g - e).abs() <= 1e-12 * (1.0 + e.abs()), "x[{i}, {k}]: {g} vs {e}");
            }
        }
    }

    /// A band matrix (entries (i, c) for |i - c| within the widths, as a function) with
    /// uneven entries that make the elimination pivot, and right-hand sides (n, d).
    #[allow(
        clippy::type_complexity,
        reason = "a test helper: the entries (row, column, value) and the right-hand sides"
    )]
    fn random_band(n: usize, kl: usize, ku: usize, d: usize, seed: u64) -> (Vec<(usize, usize, f64)>, Vec<f64>) {
        let mut s = seed;
        let mut rand = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut a = Vec::new();
        for i in 0..n {
            for c in i.saturating_sub(kl)..(i + ku + 1).min(n) {
                a.push((i, c, rand() - 0.3));
            }
        }
        let b = (0..n * d).map(|_| rand() - 0.5).collect();
        (a, b)
    }

    fn row_form(a: &[(usize, usize, f64)], n: usize, kl: usize, ku: usize) -> Vec<f64> {
        let ww = 2 * kl + ku + 1;
        let mut lu = vec![0.0; n * ww];
        for &(i, c, v) in a {
            lu[i * ww + (c + kl - i)] = v;
        }
        lu
    }

    fn col_form(a: &[(usize, usize, f64)], n: usize, kl: usize, ku: usize) -> Vec<f64> {
        let ld = 2 * kl + ku + 1;
        let mut ab = vec![0.0; n * ld];
        for &(i, c, v) in a {
            ab[c * ld + kl + ku + i - c] = v;
        }
        ab
    }

    /// The measurement behind keeping both LUs (module notes): a natural-end sized system,
    /// n = 10^6, kl = ku = 2, d = 2, solved by each (best of five).
    #[test]
    #[ignore]
    fn time_the_two_band_lus() {
        use std::time::{Duration, Instant};
        let (n, kl, ku, d) = (1_000_000usize, 2usize, 2usize, 2usize);
        let (a, b) = random_band(n, kl, ku, d, 11);
        let (rows0, cols0) = (row_form(&a, n, kl, ku), col_form(&a, n, kl, ku));
        let (mut best_row, mut best_col) = (Duration::MAX, Duration::MAX);
        for _ in 0..5 {
            let (mut rows, mut x) = (rows0.clone(), b.clone());
            let t0 = Instant::now();
            let (_, info) = band_lu_solve(&mut rows, n, kl, ku, &mut x, d);
            best_row = best_row.min(t0.elapsed());
            assert_eq!(info, 0);
            let mut cols = cols0.clone();
            let mut ys: Vec<Vec<f64>> = (0..d).map(|k| (0..n).map(|i| b[i * d + k]).collect()).collect();
            let t0 = Instant::now();
            let piv = band_lu(&mut cols, n, kl, ku).expect("non-singular");
            for y in ys.iter_mut() {
                band_solve(&cols, &piv, n, kl, ku, y);
            }
            best_col = best_col.min(t0.elapsed());
            std::hint::black_box((&ys, &x));
        }
        println!("band_lu_solve (rows, d = 2 at once) {best_row:?}; band_lu + band_solve x 2 (columns) {best_col:?}");
    }
}
