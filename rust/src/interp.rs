//! Interpolation kernels (`generation.interpolate`, `_solve`): the checks of the given points,
//! their chord-length parameters, the natural-end solve on the paper's uniform knots, and
//! square banded constraint systems (collocation rows assembled and solved by banded LU).
//!
//! Each mirrors a numpy reference operation by operation where the result is compared
//! bit for bit (the scans and the parameters); the solves agree with the reference (LAPACK)
//! to rounding, since they factor the same matrices in a different order.

use crate::basis::span_bounds;
#[cfg(test)]
use crate::basis::{find_span, triangle};

/// A zero-filled vector for large buffers, backed by transparent huge pages where the
/// system offers them on request (Linux `madvise(MADV_HUGEPAGE)`, as numpy does for its own
/// arrays of 4 MiB and more): a million-row system otherwise spends more time in the
/// kernel's page faults than in its arithmetic.
pub(crate) fn zeroed<T: Copy + Default + Zero>(n: usize) -> Vec<T> {
    // calloc: large blocks come straight from the kernel, already zero and not yet touched,
    // so the advice applies before the first page fault and nothing is written twice
    let v: Vec<T> = vec![T::ZERO; n];
    let bytes = n * std::mem::size_of::<T>();
    if bytes >= 4 << 20 {
        advise_huge(v.as_ptr() as usize, bytes);
    }
    v
}

/// Types whose all-zero bytes are their zero (so `vec![ZERO; n]` is one calloc).
pub(crate) trait Zero {
    const ZERO: Self;
}

impl Zero for f64 {
    const ZERO: f64 = 0.0;
}

impl Zero for usize {
    const ZERO: usize = 0;
}

#[cfg(target_os = "linux")]
fn advise_huge(addr: usize, len: usize) {
    extern "C" {
        fn madvise(addr: *mut std::ffi::c_void, len: usize, advice: i32) -> i32;
    }
    const PAGE: usize = 4096;
    const MADV_HUGEPAGE: i32 = 14;
    let start = addr.div_ceil(PAGE) * PAGE;
    let end = (addr + len) / PAGE * PAGE;
    if end > start {
        // advice only: a refusal (no THP support) changes nothing but the speed
        unsafe {
            madvise(start as *mut std::ffi::c_void, end - start, MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge(_addr: usize, _len: usize) {}

/// What the checks of `generation._check_points` need, in one pass over the points (m, d):
/// the first row with a non-finite entry, the first i with `P[i] == P[i + 1]` (and, closed,
/// `P[m - 1] == P[0]` as `m - 1`), and the smallest and largest squared chord
/// |P[i+1] - P[i]|² (closed: the closing chord too).  Rows are -1 when none.
pub fn scan_points(p: &[f64], d: usize, closed: bool) -> (isize, isize, f64, f64) {
    // constant dimensions, so that the short loops over coordinates unroll
    match d {
        2 => scan_points_body(p, 2, closed),
        3 => scan_points_body(p, 3, closed),
        _ => scan_points_body(p, d, closed),
    }
}

#[inline(always)]
fn scan_points_body(p: &[f64], d: usize, closed: bool) -> (isize, isize, f64, f64) {
    let m = p.len() / d;
    let (mut bad, mut repeat, mut lo, mut hi) = (-1isize, -1isize, f64::INFINITY, f64::NEG_INFINITY);
    // one pass: finiteness of row i + 1 is checked with the chord that reaches it; a
    // non-finite row stops the scan (the caller then runs the full checks for the message)
    if !p[..d].iter().all(|v| v.is_finite()) {
        return (0, -1, lo, hi);
    }
    for i in 0..m.saturating_sub(1) {
        let (a, b) = (&p[i * d..i * d + d], &p[(i + 1) * d..(i + 2) * d]);
        if !b.iter().all(|v| v.is_finite()) {
            bad = (i + 1) as isize;
            break;
        }
        let c2 = chord2(a, b);
        if repeat < 0 && a == b {
            repeat = i as isize;
        }
        lo = lo.min(c2);
        hi = hi.max(c2);
    }
    if closed && bad < 0 && m >= 1 {
        let c2 = chord2(&p[(m - 1) * d..], &p[..d]);
        lo = lo.min(c2);
        hi = hi.max(c2);
    }
    (bad, repeat, lo, hi)
}

/// |b - a|² summed in coordinate order (numpy's `norm(..., axis=1)` before its square root).
#[inline(always)]
fn chord2(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in 0..a.len() {
        let v = b[k] - a[k];
        s += v * v;
    }
    s
}

/// Cumulative chord lengths (`generation.parameters`): t_0 = 0, t_{i+1} = t_i + h_i with
/// h_i = |P_{i+1} - P_i| (centripetal: its square root); closed, the closing chord as well.
pub fn chord_parameters(p: &[f64], d: usize, closed: bool, centripetal: bool) -> Vec<f64> {
    match d {
        2 => chord_parameters_body(p, 2, closed, centripetal),
        3 => chord_parameters_body(p, 3, closed, centripetal),
        _ => chord_parameters_body(p, d, closed, centripetal),
    }
}

#[inline(always)]
fn chord_parameters_body(p: &[f64], d: usize, closed: bool, centripetal: bool) -> Vec<f64> {
    let m = p.len() / d;
    let n = if closed { m + 1 } else { m };
    let mut t: Vec<f64> = zeroed(n);
    let mut acc = 0.0;
    for i in 0..n - 1 {
        let j = if i + 1 == m { 0 } else { i + 1 };
        let mut h = chord2(&p[i * d..i * d + d], &p[j * d..j * d + d]).sqrt();
        if centripetal {
            h = h.sqrt();
        }
        acc += h;
        t[i + 1] = acc;
    }
    t
}

/// Rows of the banded Cholesky factor computed in full before the steady state is used: the
/// factor of the Toeplitz part converges geometrically (rate about 0.185 per row, see
/// `_solve._natural_factor_head`), so by row 127 it is constant to the last bit.
const HEAD: usize = 128;

/// Control points q_0 ... q_{m+3} of the natural-end interpolant on the paper's uniform
/// knots (`_solve.natural_uniform`): Eq. (11) at t = 0 ... m-1, Eq. (14) substituted, the
/// SPD pentadiagonal system [1, 26, 66, 26, 1] (first and last diagonal entry 65) solved by
/// banded Cholesky, then the end control points from Eq. (14).  `p` is (m, d), m >= 2.
pub fn natural_uniform(p: &[f64], d: usize) -> Vec<f64> {
    match d {
        2 => natural_uniform_d::<2>(p),
        3 => natural_uniform_d::<3>(p),
        _ => {
            // one coordinate at a time
            let m = p.len() / d;
            let mut q = vec![0.0; (m + 4) * d];
            let mut col = vec![0.0; m];
            for k in 0..d {
                for i in 0..m {
                    col[i] = p[i * d + k];
                }
                let qk = natural_uniform_d::<1>(&col);
                for i in 0..m + 4 {
                    q[i * d + k] = qk[i];
                }
            }
            q
        }
    }
}

fn natural_uniform_d<const D: usize>(p: &[f64]) -> Vec<f64> {
    let m = p.len() / D;
    let pt = |i: usize| -> [f64; D] { std::array::from_fn(|k| p[i * D + k]) };
    let mut q: Vec<[f64; D]> = vec![[0.0f64; D]; 0];
    q.reserve_exact(m + 4);
    if (m + 4) * D * 8 >= 4 << 20 {
        advise_huge(q.as_mut_ptr() as usize, (m + 4) * D * 8);
    }
    q.resize(m + 4, [0.0; D]);
    q[2] = pt(0);
    q[m + 1] = pt(m - 1);
    let big_m = m - 2;
    if big_m == 1 {
        let (p0, p1, p2) = (pt(0), pt(1), pt(2));
        q[3] = std::array::from_fn(|k| (120.0 * p1[k] - 28.0 * p0[k] - 28.0 * p2[k]) / 64.0);
    } else if big_m >= 2 {
        // the factor: row i of L is (e_i, f_i, g_i) at columns i-2, i-1, i
        let rows = big_m.min(HEAD);
        let diag = |i: usize| -> f64 { 66.0 - if i == 0 { 1.0 } else { 0.0 } - if i == big_m - 1 { 1.0 } else { 0.0 } };
        let (mut e, mut f, mut g) = (vec![0.0f64; big_m.min(HEAD + 1)], vec![0.0f64; big_m.min(HEAD + 1)], vec![0.0f64; big_m.min(HEAD + 1)]);
        for i in 0..rows {
            let ei = if i >= 2 { 1.0 / g[i - 2] } else { 0.0 };
            let fi = if i >= 1 { (26.0 - if i >= 2 { ei * f[i - 1] } else { 0.0 }) / g[i - 1] } else { 0.0 };
            e[i] = ei;
            f[i] = fi;
            g[i] = (diag(i) - ei * ei - fi * fi).sqrt();
        }
        let (es, fs, gs) = (e[rows - 1], f[rows - 1], g[rows - 1]);
        if big_m > rows {
            // the last row: the steady state's e and f, its own diagonal (66 - 1)
            e[rows] = es;
            f[rows] = fs;
            g[rows] = (65.0 - es * es - fs * fs).sqrt();
        }
        let coef = |i: usize| -> (f64, f64, f64) {
            if i < rows {
                (e[i], f[i], g[i])
            } else if i == big_m - 1 {
                (e[rows], f[rows], g[rows])
            } else {
                (es, fs, gs)
            }
        };
        // right-hand sides: Eq. (11) times 120 at the given points 1 ... m-2, with the known
        // q_2 = P_0 and q_{m+1} = P_{m-1} and Eq. (14) moved over
        let (p0, pl) = (pt(0), pt(m - 1));
        for i in 1..m - 1 {
            q[i + 2] = std::array::from_fn(|k| 120.0 * p[i * D + k]);
        }
        let y = &mut q[3..m + 1];
        for k in 0..D {
            y[0][k] -= 28.0 * p0[k];
            y[big_m - 1][k] -= 28.0 * pl[k];
            y[1][k] -= p0[k];
            y[big_m - 2][k] -= pl[k];
        }
        // forward substitution L y = rhs: the transient rows, the steady rows, the last row
        let forward = |y: &mut [[f64; D]], i: usize, (ei, fi, gi): (f64, f64, f64)| {
            for k in 0..D {
                let mut v = y[i][k];
                if i >= 1 {
                    v -= fi * y[i - 1][k];
                }
                if i >= 2 {
                    v -= ei * y[i - 2][k];
                }
                y[i][k] = v / gi;
            }
        };
        for i in 0..rows.min(big_m - 1) {
            forward(y, i, coef(i));
        }
        // the steady rows multiply by 1 / g: a division in this recurrence's chain of
        // dependencies would set its pace
        let ig = 1.0 / gs;
        for i in rows..big_m.saturating_sub(1) {
            for k in 0..D {
                y[i][k] = (y[i][k] - fs * y[i - 1][k] - es * y[i - 2][k]) * ig;
            }
        }
        forward(y, big_m - 1, coef(big_m - 1));
        // back substitution L^T x = y
        for i in (0..big_m).rev() {
            let gi = coef(i).2;
            if i + 2 < big_m && i >= rows {
                for k in 0..D {
                    y[i][k] = (y[i][k] - fs * y[i + 1][k] - es * y[i + 2][k]) * ig;
                }
                continue;
            }
            for k in 0..D {
                let mut v = y[i][k];
                if i + 1 < big_m {
                    v -= coef(i + 1).1 * y[i + 1][k];
                }
                if i + 2 < big_m {
                    v -= coef(i + 2).0 * y[i + 2][k];
                }
                y[i][k] = v / gi;
            }
        }
    }
    // Eq. (14), in an order that also works for m = 2 (where the two ends share points)
    for k in 0..D {
        q[1][k] = 2.0 * q[2][k] - q[3][k];
        q[m + 2][k] = 2.0 * q[m + 1][k] - q[m][k];
        q[0][k] = 2.0 * q[2][k] - q[4][k];
        q[m + 3][k] = 2.0 * q[m + 1][k] - q[m - 1][k];
    }
    // (m + 4, D) rows as one flat vector, without a copy
    let mut q = std::mem::ManuallyDrop::new(q);
    let (ptr, len, cap) = (q.as_mut_ptr() as *mut f64, q.len() * D, q.capacity() * D);
    unsafe { Vec::from_raw_parts(ptr, len, cap) }
}

/// A square constraint system in band form, its solution and the pivots' verdict.
pub struct BandSolve {
    /// The equilibrated matrix in LAPACK's general band layout, (kl + ku + 1, n) row-major:
    /// A[i, j] at `ab[(ku + i - j) * n + j]`; filled only when asked for (`solve = false`).
    pub ab: Vec<f64>,
    pub kl: usize,
    pub ku: usize,
    /// Solution (n, d) when solved; NaN when `info` is not 0.
    pub x: Vec<f64>,
    /// Diagonal of U (the pivots), for the rank test.
    pub udiag: Vec<f64>,
    /// 1 + the index of the first exactly zero pivot (LAPACK's `info`), else 0.
    pub info: usize,
}

/// The rows d^nu R/dt^nu(params[r]) = values[r] on the B-spline (knots, degree), sorted by
/// parameter, as a square banded system (`_solve._square_banded_direct`): each row divided
/// by its largest entry, the band widths read from the non-zero entries.  With `solve`, the
/// system is solved by LU with partial pivoting (no band copy is kept); without, only the
/// band is returned (for the condition estimate, which is computed on demand).  None when a
/// row is zero or the band is wider than `max_width` (the caller's sparse path takes over).
#[allow(clippy::too_many_arguments)]
pub fn square_band(knots: &[f64], p: usize, params: &[f64], orders: &[i64], values: &[f64], d: usize, max_width: usize, solve: bool) -> Option<BandSolve> {
    // a constant degree for the quintic (generation's only degree): the per-row loops unroll
    if p == 5 {
        square_band_body(knots, 5, params, orders, values, d, max_width, solve)
    } else {
        square_band_body(knots, p, params, orders, values, d, max_width, solve)
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn square_band_body(knots: &[f64], p: usize, params: &[f64], orders: &[i64], values: &[f64], d: usize, max_width: usize, solve: bool) -> Option<BandSolve> {
    let n = params.len();
    let w = p + 1;
    let n_coef = knots.len() - p - 1;
    let bounds = span_bounds(knots, p, n_coef);
    let mut first: Vec<usize> = zeroed(n);
    let mut vals: Vec<f64> = zeroed(n * w);
    let mut b: Vec<f64> = if solve { zeroed(values.len()) } else { Vec::new() };
    if solve {
        b.copy_from_slice(values);
    }
    let mut scratch = Scratch::new(p);
    let mut hint = 0usize;
    let (mut kl, mut ku) = (0usize, 0usize);
    for r in 0..n {
        let nu = orders[r];
        if nu < 0 || nu as usize > p {
            return None; // a zero row (order above the degree)
        }
        let nu = nu as usize;
        let s = find_span_from(knots, bounds, params[r], &mut hint);
        let row = &mut vals[r * w..(r + 1) * w];
        scratch.derivative(knots, p, s, params[r], nu, row);
        let rmax = row.iter().fold(0.0f64, |a, &v| a.max(v.abs()));
        if !(rmax > 0.0) {
            return None;
        }
        let inv = 1.0 / rmax;
        for v in row.iter_mut() {
            *v *= inv;
        }
        if solve {
            for v in &mut b[r * d..(r + 1) * d] {
                *v *= inv;
            }
        }
        first[r] = s - p;
        for (a, &v) in row.iter().enumerate() {
            if v != 0.0 {
                let c = s - p + a;
                if c > r {
                    ku = ku.max(c - r);
                } else {
                    kl = kl.max(r - c);
                }
            }
        }
    }
    if kl + ku > max_width {
        return None;
    }
    if !solve {
        let mut ab: Vec<f64> = zeroed((kl + ku + 1) * n);
        for r in 0..n {
            for a in 0..w {
                let v = vals[r * w + a];
                if v != 0.0 {
                    let c = first[r] + a;
                    ab[(ku + r - c) * n + c] = v;
                }
            }
        }
        return Some(BandSolve { ab, kl, ku, x: Vec::new(), udiag: Vec::new(), info: 0 });
    }
    // working rows for the LU: row i holds columns i - kl ... i + kl + ku (fill from the
    // row interchanges reaches kl further right)
    let ww = 2 * kl + ku + 1;
    let mut lu: Vec<f64> = zeroed(n * ww);
    for r in 0..n {
        let dst = &mut lu[r * ww..(r + 1) * ww];
        for a in 0..w {
            let v = vals[r * w + a];
            if v != 0.0 {
                dst[first[r] + a + kl - r] = v;
            }
        }
    }
    drop(vals);
    drop(first);
    let (udiag, info) = band_lu_solve(&mut lu, n, kl, ku, &mut b, d);
    if info != 0 {
        b.iter_mut().for_each(|v| *v = f64::NAN);
    }
    Some(BandSolve { ab: Vec::new(), kl, ku, x: b, udiag, info })
}

/// [`find_span`] for parameters in increasing order: the search starts at the previous
/// answer (`hint`, the count of knots <= the previous parameter) and gallops forward, so a
/// million rows do not pay a million binary searches over the whole knot vector.  The same
/// count, hence the same span, as the plain search.
fn find_span_from(knots: &[f64], bounds: (usize, usize), t: f64, hint: &mut usize) -> usize {
    let h = *hint;
    let n = knots.len();
    let count = if t.is_nan() || h == 0 || h > n || knots[h - 1] > t {
        knots.partition_point(|&v| v <= t)
    } else {
        // knots[..h] are all <= t: find the end of the run of knots <= t after h
        let mut step = 1usize;
        let mut lo = h;
        while lo + step <= n && knots[lo + step - 1] <= t {
            lo += step;
            step *= 2;
        }
        let hi = (lo + step).min(n);
        lo + knots[lo..hi].partition_point(|&v| v <= t)
    };
    *hint = count;
    let s = count as isize - 1;
    (s.max(bounds.0 as isize) as usize).min(bounds.1)
}

/// Buffers for [`Scratch::derivative`], allocated once per system rather than per row.
struct Scratch {
    tri: Vec<f64>,
    dif: Vec<f64>,
    a: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    temp: Vec<f64>,
}

impl Scratch {
    fn new(p: usize) -> Scratch {
        let w = p + 1;
        let z = |n: usize| vec![0.0; n];
        Scratch { tri: z(w * w), dif: z(w * w), a: z(2 * w), left: z(w), right: z(w), temp: z(w) }
    }

    /// `basis::triangle` (basis functions of every degree 0 ... p, and with `dif` the
    /// denominators) with the same operations, on these buffers: that one clears fixed
    /// 32-entry arrays on every call, which a million rows feel.
    #[inline(always)]
    fn triangle(&mut self, knots: &[f64], p: usize, span: usize, t: f64, with_dif: bool) {
        let w = p + 1;
        let (out, dif, left, right, temp) = (&mut self.tri, &mut self.dif, &mut self.left, &mut self.right, &mut self.temp);
        out[0] = 1.0;
        for j in 1..=p {
            left[j - 1] = t - knots[span + 1 - j];
            right[j - 1] = knots[span + j] - t;
        }
        for q in 1..=p {
            for r in 0..q {
                let den = right[r] + left[q - 1 - r];
                if with_dif {
                    dif[q * w + r] = den;
                }
                temp[r] = out[(q - 1) * w + r] / den;
            }
            for r in 0..q {
                out[q * w + r] = right[r] * temp[r];
            }
            out[q * w + q] = 0.0;
            for r in 0..q {
                out[q * w + r + 1] += left[q - 1 - r] * temp[r];
            }
        }
    }

    /// The nu-th derivatives (nu <= p) of the p + 1 basis functions non-zero on `span` at t:
    /// `basis::basis_derivatives` (Piegl & Tiller A2.3) for the one order a row needs, the
    /// same operations in the same order, without its per-call buffers.
    #[inline(always)]
    fn derivative(&mut self, knots: &[f64], p: usize, span: usize, t: f64, nu: usize, out: &mut [f64]) {
        let w = p + 1;
        self.triangle(knots, p, span, t, nu > 0);
        let (tri, dif) = (&self.tri, &self.dif);
        if nu == 0 {
            out.copy_from_slice(&tri[p * w..p * w + w]);
            return;
        }
        let a = &mut self.a;
        for r in 0..=p {
            let (mut s1, mut s2) = (0usize, w);
            a[0] = 1.0;
            let mut d = 0.0;
            for k in 1..=nu {
                d = 0.0;
                let rk = r as isize - k as isize;
                let pk = p - k;
                if rk >= 0 {
                    let rk = rk as usize;
                    a[s2] = a[s1] / dif[(pk + 1) * w + rk];
                    d += a[s2] * tri[pk * w + rk];
                }
                let j1: isize = if rk >= -1 { 1 } else { -rk };
                let j2: isize = if r as isize - 1 <= pk as isize { k as isize - 1 } else { p as isize - r as isize };
                let mut j = j1;
                while j <= j2 {
                    let ju = j as usize;
                    let col = (rk + j) as usize;
                    a[s2 + ju] = (a[s1 + ju] - a[s1 + ju - 1]) / dif[(pk + 1) * w + col];
                    d += a[s2 + ju] * tri[pk * w + col];
                    j += 1;
                }
                if r <= pk {
                    a[s2 + k] = -a[s1 + k - 1] / dif[(pk + 1) * w + r];
                    d += a[s2 + k] * tri[pk * w + r];
                }
                std::mem::swap(&mut s1, &mut s2);
            }
            out[r] = d;
        }
        let mut factor = p as f64;
        for k in 1..nu {
            factor *= (p - k) as f64;
        }
        for v in out.iter_mut() {
            *v *= factor;
        }
    }
}

/// Gaussian elimination with partial pivoting on a band matrix (LAPACK `dgbtf2`'s choices:
/// the first largest |entry| of the column is the pivot), applied to the right-hand sides
/// (n, d) as it goes, then back substitution with U.  `lu` holds row i's columns
/// i - kl ... i + kl + ku at `lu[i * ww + (c + kl - i)]`.  Returns U's diagonal and LAPACK's
/// `info` (0, or 1 + the first column without a non-zero pivot, where it stops).
fn band_lu_solve(lu: &mut [f64], n: usize, kl: usize, ku: usize, b: &mut [f64], d: usize) -> (Vec<f64>, usize) {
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
    for j in (0..n).rev() {
        let right = (j + kl + ku).min(n - 1);
        for k in 0..d {
            let mut s = b[j * d + k];
            for c in j + 1..=right {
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
    fn natural_uniform_reproduces_a_line() {
        let m = 300;
        let p: Vec<f64> = (0..m).flat_map(|i| [i as f64, 2.0 * i as f64 + 1.0]).collect();
        let q = natural_uniform(&p, 2);
        // a straight line t -> (t, 2t + 1) has control points at the Greville abscissae i - 2
        for (i, c) in q.chunks(2).enumerate() {
            let g = i as f64 - 2.0;
            assert!((c[0] - g).abs() < 1e-10 && (c[1] - (2.0 * g + 1.0)).abs() < 1e-10, "{i}: {c:?}");
        }
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use std::time::Instant;

    #[test]
    #[ignore]
    fn time_phases() {
        let m = 1_000_000usize;
        let mut t = vec![0.0f64; m];
        let mut x = 0.0;
        let mut seed = 12345u64;
        for v in t.iter_mut() {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            x += 0.5 + (seed >> 11) as f64 / (1u64 << 53) as f64;
            *v = x;
        }
        let mut knots = vec![t[0]; 5];
        knots.extend_from_slice(&t);
        knots.extend(std::iter::repeat(t[m - 1]).take(5));
        let n = m + 4;
        let mut params = vec![t[0]; 3];
        params.extend_from_slice(&t[1..m - 1]);
        params.extend(std::iter::repeat(t[m - 1]).take(3));
        let mut orders = vec![0i64; n];
        orders[1] = 2;
        orders[2] = 4;
        orders[n - 3] = 4;
        orders[n - 2] = 2;
        let values: Vec<f64> = (0..2 * n).map(|i| (i as f64).sin()).collect();
        let t0 = Instant::now();
        let bounds = span_bounds(&knots, 5, n);
        let mut tri = vec![0.0; 36];
        let mut acc = 0.0;
        let mut hint = 0;
        for r in 0..n {
            let s = find_span_from(&knots, bounds, params[r], &mut hint);
            triangle(&knots, 5, s, params[r], &mut tri, None);
            acc += tri[31];
        }
        println!("spans + triangles {:?} {acc}", t0.elapsed());
        let t0 = Instant::now();
        let r = square_band(&knots, 5, &params, &orders, &values, 2, 64, true).unwrap();
        println!("square_band {:?} kl {} ku {}", t0.elapsed(), r.kl, r.ku);
    }
}
