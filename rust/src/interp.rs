//! Interpolation kernels (`generation.interpolate`, `_solve`): the checks of the given points,
//! their chord-length parameters, the natural-end solve on the paper's uniform knots, square
//! banded constraint systems (collocation rows assembled and solved by banded LU), and the
//! natural-end solve on chord/centripetal knots, whose rows are evaluated inside that LU.
//!
//! Each mirrors a numpy reference operation by operation where the result is compared
//! bit for bit (the scans and the parameters); the solves agree with the reference (LAPACK)
//! to rounding, since they factor the same matrices in a different order.

use crate::basis::span_bounds;
#[cfg(test)]
use crate::basis::triangle;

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
/// |P[i+1] - P[i]|² (closed: the closing chord too), and the largest side of the bounding
/// box (`generation._check_extent`'s extent; meaningful only when no row is non-finite).
/// Rows are -1 when none.
pub fn scan_points(p: &[f64], d: usize, closed: bool) -> (isize, isize, f64, f64, f64) {
    // constant dimensions, so that the short loops over coordinates unroll
    match d {
        2 => scan_points_body(p, 2, closed, None),
        3 => scan_points_body(p, 3, closed, None),
        _ => scan_points_body(p, d, closed, None),
    }
}

/// [`scan_points`] and, from the same chords, the parameters of [`chord_parameters`] (the
/// same sums in the same order); the parameters are complete only when no row is non-finite.
pub fn scan_points_with_parameters(
    p: &[f64],
    d: usize,
    closed: bool,
    centripetal: bool,
) -> ((isize, isize, f64, f64, f64), Vec<f64>) {
    let m = p.len() / d;
    let mut t: Vec<f64> = Vec::with_capacity(if closed { m + 1 } else { m });
    if t.capacity() * 8 >= 4 << 20 {
        advise_huge(t.as_ptr() as usize, t.capacity() * 8);
    }
    let scan = match d {
        2 => scan_points_body(p, 2, closed, Some((centripetal, &mut t))),
        3 => scan_points_body(p, 3, closed, Some((centripetal, &mut t))),
        _ => scan_points_body(p, d, closed, Some((centripetal, &mut t))),
    };
    (scan, t)
}

#[inline(always)]
fn scan_points_body(
    p: &[f64],
    d: usize,
    closed: bool,
    mut params: Option<(bool, &mut Vec<f64>)>,
) -> (isize, isize, f64, f64, f64) {
    let m = p.len() / d;
    // t_0 = 0, t_{i+1} = t_i + |P_{i+1} - P_i| (centripetal: its square root), as
    // chord_parameters
    if let Some((_, t)) = params.as_mut() {
        t.push(0.0);
    }
    let mut acc = 0.0;
    let mut param = |c2: f64| {
        if let Some((centripetal, t)) = params.as_mut() {
            let mut h = c2.sqrt();
            if *centripetal {
                h = h.sqrt();
            }
            acc += h;
            t.push(acc);
        }
    };
    let (mut bad, mut repeat, mut lo, mut hi) = (-1isize, -1isize, f64::INFINITY, f64::NEG_INFINITY);
    // one pass: finiteness of row i + 1 is checked with the chord that reaches it; a
    // non-finite row stops the scan (the caller then runs the full checks for the message)
    if !p[..d].iter().all(|v| v.is_finite()) {
        return (0, -1, lo, hi, f64::NAN);
    }
    // the bounding box in the same pass (numpy's max / min along the rows: 2-column
    // reductions along axis 0 cost several times this whole scan there)
    let (mut bmin, mut bmax) = (p[..d].to_vec(), p[..d].to_vec());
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
        param(c2);
        for k in 0..d {
            bmin[k] = bmin[k].min(b[k]);
            bmax[k] = bmax[k].max(b[k]);
        }
    }
    if closed && bad < 0 && m >= 1 {
        let c2 = chord2(&p[(m - 1) * d..], &p[..d]);
        lo = lo.min(c2);
        hi = hi.max(c2);
        param(c2);
    }
    let extent = (0..d).map(|k| bmax[k] - bmin[k]).fold(f64::NEG_INFINITY, f64::max);
    (bad, repeat, lo, hi, extent)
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

#[allow(
    clippy::needless_range_loop,
    reason = "each coordinate k reads and writes several rows of one array (rows that coincide for short \
              inputs): index loops keep the formulas and their order"
)]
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
        let (mut e, mut f, mut g) = (
            vec![0.0f64; big_m.min(HEAD + 1)],
            vec![0.0f64; big_m.min(HEAD + 1)],
            vec![0.0f64; big_m.min(HEAD + 1)],
        );
        for i in 0..rows {
            let ei = if i >= 2 { 1.0 / g[i - 2] } else { 0.0 };
            let fi = if i >= 1 {
                (26.0 - if i >= 2 { ei * f[i - 1] } else { 0.0 }) / g[i - 1]
            } else {
                0.0
            };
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
pub fn square_band(
    knots: &[f64],
    p: usize,
    params: &[f64],
    orders: &[i64],
    values: &[f64],
    d: usize,
    max_width: usize,
    solve: bool,
) -> Option<BandSolve> {
    // a constant degree for the quintic (generation's only degree): the per-row loops unroll
    if p == 5 {
        square_band_body(knots, 5, params, orders, values, d, max_width, solve)
    } else {
        square_band_body(knots, p, params, orders, values, d, max_width, solve)
    }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
#[allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(rmax > 0.0)` deliberately treats a NaN row as a zero row"
)]
fn square_band_body(
    knots: &[f64],
    p: usize,
    params: &[f64],
    orders: &[i64],
    values: &[f64],
    d: usize,
    max_width: usize,
    solve: bool,
) -> Option<BandSolve> {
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
        return Some(BandSolve {
            ab,
            kl,
            ku,
            x: Vec::new(),
            udiag: Vec::new(),
            info: 0,
        });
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
    Some(BandSolve {
        ab: Vec::new(),
        kl,
        ku,
        x: b,
        udiag,
        info,
    })
}

/// The natural-end interpolant on knots at the parameters (`_solve.natural_banded`).
pub struct NaturalSolve {
    /// Control points (n, d), n = m + 4; NaN when `info` is not 0.
    pub x: Vec<f64>,
    /// Band widths read from the non-zero entries of the rows, as [`square_band`] gives them.
    pub kl: usize,
    pub ku: usize,
    /// Smallest and largest |pivot| of U (the rank test); NaN when a pivot is NaN.
    pub pivot_min: f64,
    pub pivot_max: f64,
    /// 1 + the index of the first exactly zero pivot (LAPACK's `info`), else 0.
    pub info: usize,
}

/// The rows of `generation._natural_rows` (Eq. (11) at every point, R'' = R'''' = 0 at both
/// ends, Eqs. (12)-(13), each end's rows next to its end point) on `knots`, the clamped quintic
/// knots with one knot at every parameter t_0 ... t_{m-1}, solved as [`square_band`] solves
/// them: the same rows, the same equilibration and the same pivots, so the same result.
///
/// The rows are not stored: each is evaluated when the elimination reaches it and written
/// straight into a window of kl + 1 working rows, and only U (kl + ku + 1 entries a row) and
/// the right-hand sides are kept, in buffers written once (no zero fill) -- a million points
/// otherwise spend as long clearing and refilling fresh pages as computing.  `p` is (m, d).
/// None when a row is zero or reaches outside the band (kl, ku) = (2, 2) of these rows:
/// the caller then takes the general path.
pub fn natural_band(knots: &[f64], t: &[f64], p: &[f64], d: usize) -> Option<NaturalSolve> {
    match d {
        2 => natural_band_body::<2>(knots, t, p, 2),
        3 => natural_band_body::<3>(knots, t, p, 3),
        _ => natural_band_body::<0>(knots, t, p, d),
    }
}

/// The body of [`natural_band`] for `D` coordinates (0: `dd`, known only at run time).
#[inline(always)]
fn natural_band_body<const D: usize>(knots: &[f64], t: &[f64], p: &[f64], dd: usize) -> Option<NaturalSolve> {
    let d = if D > 0 { D } else { dd };
    let m = t.len();
    let n = m + 4;
    if m < 2 || knots.len() != n + NB_DEG + 1 || p.len() != m * d {
        return None;
    }
    // U's rows (1 / pivot first, for the back substitution) and the right-hand sides, both
    // filled in row order: pushed, never cleared first
    let mut u: Vec<f64> = Vec::with_capacity(n * NB_UW);
    let mut b: Vec<f64> = Vec::with_capacity(n * d);
    if n * NB_UW * 8 >= 4 << 20 {
        advise_huge(u.as_ptr() as usize, n * NB_UW * 8);
        advise_huge(b.as_ptr() as usize, n * d * 8);
    }
    let mut rows = NaturalRows::new(knots, t, p, d);
    rows.fill(0, &mut b)?;
    // win[k][c - j]: row j + k, columns j ... j + KL + KU at column j (entries left of j are
    // eliminated, and the row interchanges fill no further right); rows past the last stay zero
    let mut win = [[0.0f64; NB_UW]; NB_SLOTS];
    for (r, w) in win.iter_mut().enumerate().take(n) {
        // row r's columns r - KL ... r + KU, at column 0
        for (k, v) in w.iter_mut().enumerate() {
            if k + NB_KL >= r && k + NB_KL - r < NB_UW {
                *v = rows.ready[r][k + NB_KL - r];
            }
        }
    }
    let (mut pmin, mut pmax, mut nan) = (f64::INFINITY, 0.0f64, false);
    let mut info = 0usize;
    // Gaussian elimination with partial pivoting as `band_lu_body` (LAPACK dgbtf2's choices)
    for j in 0..n {
        let mut piv = 0usize;
        let mut best = win[0][0].abs();
        for (k, row) in win.iter().enumerate().skip(1) {
            let v = row[0].abs();
            if v > best {
                best = v;
                piv = k;
            }
        }
        if best == 0.0 {
            info = j + 1;
            break;
        }
        let top = win[piv];
        if piv != 0 {
            win[piv] = win[0];
            for k in 0..d {
                b.swap(j * d + k, (j + piv) * d + k);
            }
        }
        let pv = top[0];
        nan |= pv.is_nan();
        pmin = pmin.min(pv.abs());
        pmax = pmax.max(pv.abs());
        let inv = 1.0 / pv;
        for k in 1..NB_SLOTS {
            let l = win[k][0] * inv;
            if l == 0.0 {
                continue; // also every row past the last
            }
            for c in 1..NB_UW {
                win[k][c] -= l * top[c];
            }
            for e in 0..d {
                b[(j + k) * d + e] -= l * b[j * d + e];
            }
        }
        // row j of U is final; the window moves on by one row and one column
        u.push(inv);
        u.extend_from_slice(&top[1..]);
        for k in 0..NB_SLOTS - 1 {
            for c in 0..NB_UW - 1 {
                win[k][c] = win[k + 1][c + 1];
            }
            win[k][NB_UW - 1] = 0.0;
        }
        // row j + SLOTS's columns j + 1 ... j + SLOTS + KU, from slot index 0 on
        let r = j + NB_SLOTS;
        win[NB_SLOTS - 1] = if r < n {
            if r.is_multiple_of(NB_BLOCK) {
                rows.fill(r, &mut b)?;
            }
            rows.ready[r % NB_BLOCK]
        } else {
            [0.0; NB_UW]
        };
    }
    let (kl, ku) = (rows.kl, rows.ku);
    if info != 0 {
        b.clear();
        b.resize(n * d, f64::NAN);
        return Some(NaturalSolve {
            x: b,
            kl,
            ku,
            pivot_min: f64::NAN,
            pivot_max: f64::NAN,
            info,
        });
    }
    // back substitution with U: the sums in `band_lu_body`'s order (farthest column first)
    for j in (0..n).rev() {
        let urow = &u[j * NB_UW..(j + 1) * NB_UW];
        let right = (j + NB_KL + NB_KU).min(n - 1);
        if right == j + NB_KL + NB_KU {
            let (head, tail) = b.split_at_mut((j + 1) * d);
            let xj = &mut head[j * d..];
            for e in 0..d {
                let mut s = xj[e];
                for c in (1..NB_UW).rev() {
                    s -= urow[c] * tail[(c - 1) * d + e];
                }
                xj[e] = s * urow[0];
            }
        } else {
            for e in 0..d {
                let mut s = b[j * d + e];
                for c in (j + 1..=right).rev() {
                    s -= urow[c - j] * b[c * d + e];
                }
                b[j * d + e] = s * urow[0];
            }
        }
    }
    if nan {
        (pmin, pmax) = (f64::NAN, f64::NAN);
    }
    Some(NaturalSolve {
        x: b,
        kl,
        ku,
        pivot_min: pmin,
        pivot_max: pmax,
        info: 0,
    })
}

/// The degree, band widths and block of [`natural_band`]: quintic rows, (kl, ku) = (2, 2);
/// a working row holds columns j ... j + KL + KU; KL + 1 rows are candidates for a pivot.
const NB_DEG: usize = 5;
const NB_KL: usize = 2;
const NB_KU: usize = 2;
const NB_UW: usize = NB_KL + NB_KU + 1;
const NB_SLOTS: usize = NB_KL + 1;
/// Rows evaluated together.
const NB_BLOCK: usize = 8;

/// The rows of `generation._natural_rows`, evaluated NB_BLOCK at a time in row order (the
/// elimination asks for them in order): the position rows of a block side by side, so that
/// their divisions overlap instead of waiting on each other.
struct NaturalRows<'a> {
    knots: &'a [f64],
    t: &'a [f64],
    p: &'a [f64],
    d: usize,
    bounds: (usize, usize),
    hint: usize,
    scratch: Scratch,
    /// Band widths read from the non-zero entries so far.
    kl: usize,
    ku: usize,
    /// The block's rows, equilibrated: row r's columns r - KL ... r + KU at `ready[r % NB_BLOCK]`.
    ready: [[f64; NB_UW]; NB_BLOCK],
}

impl<'a> NaturalRows<'a> {
    fn new(knots: &'a [f64], t: &'a [f64], p: &'a [f64], d: usize) -> Self {
        let n = t.len() + 4;
        let bounds = span_bounds(knots, NB_DEG, n);
        NaturalRows {
            knots,
            t,
            p,
            d,
            bounds,
            hint: 0,
            scratch: Scratch::new(NB_DEG),
            kl: 0,
            ku: 0,
            ready: [[0.0; NB_UW]; NB_BLOCK],
        }
    }

    /// Row r: (parameter, derivative order, the given point it equals, None for zero).
    #[inline(always)]
    fn row(&self, r: usize) -> (f64, usize, Option<usize>) {
        let m = self.t.len();
        if r < 3 {
            (self.t[0], [0, 2, 4][r], if r == 0 { Some(0) } else { None })
        } else if r <= m {
            (self.t[r - 2], 0, Some(r - 2))
        } else {
            let k = r - (m + 1);
            (self.t[m - 1], [4, 2, 0][k], if k == 2 { Some(m - 1) } else { None })
        }
    }

    /// Rows start ... start + NB_BLOCK - 1 (those that exist) into `ready`, each divided by its
    /// largest entry (as `square_band`), their right-hand sides pushed onto `b`.  None: a zero
    /// row, or one outside the band.
    #[inline(always)]
    #[allow(
        clippy::neg_cmp_op_on_partial_ord,
        reason = "`!(v > 0.0)` deliberately treats a NaN row as a zero row"
    )]
    fn fill(&mut self, start: usize, b: &mut Vec<f64>) -> Option<()> {
        const W: usize = NB_DEG + 1;
        let m = self.t.len();
        let count = NB_BLOCK.min(m + 4 - start);
        let mut spans = [0usize; NB_BLOCK];
        let mut ts = [0.0f64; NB_BLOCK];
        for l in 0..count {
            ts[l] = self.row(start + l).0;
            spans[l] = find_span_from(self.knots, self.bounds, ts[l], &mut self.hint);
        }
        // vals[a][l]: basis function spans[l] - DEG + a (its derivative of the row's order)
        let mut vals = [[0.0f64; NB_BLOCK]; W];
        let positions = start >= 3 && start + NB_BLOCK <= m + 1;
        if positions {
            position_block(self.knots, &spans, &ts, &mut vals); // positions only
        } else {
            for l in 0..count {
                let (tr, nu, _) = self.row(start + l);
                let mut one = [0.0f64; W];
                self.scratch.derivative(self.knots, NB_DEG, spans[l], tr, nu, &mut one);
                for a in 0..W {
                    vals[a][l] = one[a];
                }
            }
        }
        let mut rmax = [0.0f64; NB_BLOCK];
        for row in &vals {
            for l in 0..NB_BLOCK {
                rmax[l] = rmax[l].max(row[l].abs());
            }
        }
        if rmax[..count].iter().any(|&v| !(v > 0.0)) {
            return None;
        }
        let mut inv = [0.0f64; NB_BLOCK];
        for l in 0..NB_BLOCK {
            inv[l] = 1.0 / rmax[l];
        }
        for row in vals.iter_mut() {
            for l in 0..NB_BLOCK {
                row[l] *= inv[l];
            }
        }
        let d = self.d;
        if positions
            && spans.iter().enumerate().all(|(l, &s)| s == start + l + 3)
            && vals[NB_DEG].iter().all(|&v| v == 0.0)
        {
            // the usual block: rows at consecutive knots, row r's entries at columns r - 2 ...
            // r + 2 (the function starting at its knot is zero there), right-hand sides the
            // points start - 2 ...
            let pts = &self.p[(start - 2) * d..(start - 2 + NB_BLOCK) * d];
            for l in 0..NB_BLOCK {
                for e in 0..d {
                    b.push(pts[l * d + e] * inv[l]);
                }
                for (k, row) in vals.iter().take(NB_UW).enumerate() {
                    self.ready[l][k] = row[l];
                }
            }
            for (k, row) in vals.iter().take(NB_UW).enumerate() {
                if row.iter().any(|&v| v != 0.0) {
                    if k > NB_KL {
                        self.ku = self.ku.max(k - NB_KL);
                    } else {
                        self.kl = self.kl.max(NB_KL - k);
                    }
                }
            }
            return Some(());
        }
        for l in 0..count {
            let r = start + l;
            match self.row(r).2 {
                Some(i) => {
                    for &v in &self.p[i * d..(i + 1) * d] {
                        b.push(v * inv[l]);
                    }
                }
                None => {
                    for _ in 0..d {
                        b.push(0.0);
                    }
                }
            }
            let mut slot = [0.0f64; NB_UW];
            for (a, row) in vals.iter().enumerate() {
                let v = row[l];
                if v != 0.0 {
                    // column spans[l] - DEG + a, at slot index (column) - (r - KL)
                    let k = (spans[l] + a + NB_KL).checked_sub(r + NB_DEG).filter(|&k| k < NB_UW)?;
                    if k > NB_KL {
                        self.ku = self.ku.max(k - NB_KL);
                    } else {
                        self.kl = self.kl.max(NB_KL - k);
                    }
                    slot[k] = v;
                }
            }
            self.ready[l] = slot;
        }
        Some(())
    }
}

/// The quintic basis functions at NB_BLOCK parameters (`out[a][l]`: function `span[l] - 5 + a`
/// at `t[l]`): [`Scratch::triangle`]'s operations in its order for each, so the same values,
/// with the parameters side by side (independent divisions, in vector registers).
#[inline(always)]
fn position_block(knots: &[f64], span: &[usize; NB_BLOCK], t: &[f64; NB_BLOCK], out: &mut [[f64; NB_BLOCK]; 6]) {
    const P: usize = 5;
    let mut left = [[0.0f64; NB_BLOCK]; P];
    let mut right = [[0.0f64; NB_BLOCK]; P];
    for l in 0..NB_BLOCK {
        let s = span[l];
        let k = &knots[s - P + 1..s + P + 1];
        for j in 1..=P {
            left[j - 1][l] = t[l] - k[P - j];
            right[j - 1][l] = k[P - 1 + j] - t[l];
        }
    }
    // out[r] holds N_{span - q + r, q} for the degree q reached; updated in place from the
    // top (r = q) down, each entry as Scratch::triangle forms it
    *out = [[0.0f64; NB_BLOCK]; 6];
    out[0] = [1.0; NB_BLOCK];
    let mut temp = [[0.0f64; NB_BLOCK]; P];
    for q in 1..=P {
        for r in 0..q - 1 {
            for l in 0..NB_BLOCK {
                temp[r][l] = out[r][l] / (right[r][l] + left[q - 1 - r][l]);
            }
        }
        // the top entry: at a knot (t = knots[span], the usual row) N_{span, q-1} is +0, and
        // +0 over a positive denominator is +0 without a division
        let mut den = [0.0f64; NB_BLOCK];
        for l in 0..NB_BLOCK {
            den[l] = right[q - 1][l] + left[0][l];
        }
        if (0..NB_BLOCK).all(|l| out[q - 1][l].to_bits() == 0 && den[l] > 0.0) {
            temp[q - 1] = [0.0; NB_BLOCK];
        } else {
            for l in 0..NB_BLOCK {
                temp[q - 1][l] = out[q - 1][l] / den[l];
            }
        }
        for l in 0..NB_BLOCK {
            out[q][l] = 0.0 + left[0][l] * temp[q - 1][l];
        }
        for r in (1..q).rev() {
            for l in 0..NB_BLOCK {
                out[r][l] = right[r][l] * temp[r][l] + left[q - r][l] * temp[r - 1][l];
            }
        }
        for l in 0..NB_BLOCK {
            out[0][l] = right[0][l] * temp[0][l];
        }
    }
}

/// [`crate::basis::find_span`] for parameters in increasing order: the search starts at the previous
/// answer (`hint`, the count of knots <= the previous parameter) and gallops forward, so a
/// million rows do not pay a million binary searches over the whole knot vector.  The same
/// count, hence the same span, as the plain search.
fn find_span_from(knots: &[f64], bounds: (usize, usize), t: f64, hint: &mut usize) -> usize {
    let h = *hint;
    let n = knots.len();
    // the usual next row: one knot further (a parameter at each knot), or in the same span
    let count = if h >= 1 && h < n && knots[h - 1] <= t && knots[h] > t {
        h
    } else if h >= 1 && h + 1 < n && knots[h] <= t && knots[h + 1] > t {
        h + 1
    } else if t.is_nan() || h == 0 || h > n || knots[h - 1] > t {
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
        Scratch {
            tri: z(w * w),
            dif: z(w * w),
            a: z(2 * w),
            left: z(w),
            right: z(w),
            temp: z(w),
        }
    }

    /// `basis::triangle` (basis functions of every degree 0 ... p, and with `dif` the
    /// denominators) with the same operations, on these buffers: that one clears fixed
    /// 32-entry arrays on every call, which a million rows feel.
    #[inline(always)]
    fn triangle(&mut self, knots: &[f64], p: usize, span: usize, t: f64, with_dif: bool) {
        let w = p + 1;
        let (out, dif, left, right, temp) = (
            &mut self.tri,
            &mut self.dif,
            &mut self.left,
            &mut self.right,
            &mut self.temp,
        );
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
                let j2: isize = if r as isize - 1 <= pk as isize {
                    k as isize - 1
                } else {
                    p as isize - r as isize
                };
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
    /// The quintic natural-end problem on parameters `t` as `square_band` rows: clamped knots
    /// at the parameters, the row parameters (each end three times: value, 2nd and 4th
    /// derivative) and the derivative order of each row.
    pub(crate) fn natural_layout(t: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<i64>) {
        let m = t.len();
        let mut knots = vec![t[0]; 5];
        knots.extend_from_slice(t);
        knots.extend(std::iter::repeat_n(t[m - 1], 5));
        let n = m + 4;
        let mut params = vec![t[0]; 3];
        params.extend_from_slice(&t[1..m - 1]);
        params.extend(std::iter::repeat_n(t[m - 1], 3));
        let mut orders = vec![0i64; n];
        (orders[1], orders[2], orders[n - 3], orders[n - 2]) = (2, 4, 4, 2);
        (knots, params, orders)
    }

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
    fn natural_band_is_square_band_on_the_natural_rows() {
        // the streaming solve and the general one: the same rows, pivots and sums, so the
        // same bits, for every dimension and for systems shorter than the working window
        let mut seed = 7u64;
        let mut rand = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for &m in &[2usize, 3, 4, 9, 17, 301] {
            for d in 1..=4usize {
                let mut t = vec![0.0f64; m];
                for i in 1..m {
                    t[i] = t[i - 1] + 0.01 + 3.0 * rand();
                }
                let p: Vec<f64> = (0..m * d).map(|_| rand() - 0.5).collect();
                let (knots, params, orders) = natural_layout(&t);
                let n = m + 4;
                let mut values = vec![0.0; n * d];
                values[..d].copy_from_slice(&p[..d]);
                values[3 * d..(m + 1) * d].copy_from_slice(&p[d..(m - 1) * d]);
                values[(m + 3) * d..].copy_from_slice(&p[(m - 1) * d..]);
                let a = natural_band(&knots, &t, &p, d).unwrap();
                let b = square_band(&knots, 5, &params, &orders, &values, d, 64, true).unwrap();
                assert_eq!((a.info, a.kl, a.ku), (b.info, b.kl, b.ku), "m {m} d {d}");
                assert_eq!(a.x, b.x, "m {m} d {d}");
                let lo = b.udiag.iter().fold(f64::INFINITY, |s, v| s.min(v.abs()));
                let hi = b.udiag.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                assert_eq!((a.pivot_min, a.pivot_max), (lo, hi));
            }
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
            assert!(
                (c[0] - g).abs() < 1e-10 && (c[1] - (2.0 * g + 1.0)).abs() < 1e-10,
                "{i}: {c:?}"
            );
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
        let (knots, params, orders) = super::tests::natural_layout(&t);
        let n = m + 4;
        let values: Vec<f64> = (0..2 * n).map(|i| (i as f64).sin()).collect();
        let t0 = Instant::now();
        let bounds = span_bounds(&knots, 5, n);
        let mut tri = vec![0.0; 36];
        let mut acc = 0.0;
        let mut hint = 0;
        for &pr in &params[..n] {
            let s = find_span_from(&knots, bounds, pr, &mut hint);
            triangle(&knots, 5, s, pr, &mut tri, None);
            acc += tri[31];
        }
        println!("spans + triangles {:?} {acc}", t0.elapsed());
        let t0 = Instant::now();
        let r = square_band(&knots, 5, &params, &orders, &values, 2, 64, true).unwrap();
        println!("square_band {:?} kl {} ku {}", t0.elapsed(), r.kl, r.ku);
        // the streaming natural-end solve, and its row evaluation alone (spans and basis)
        let pts: Vec<f64> = (0..2 * m).map(|i| (i as f64).sin()).collect();
        for _ in 0..5 {
            let t0 = Instant::now();
            let r = natural_band(&knots, &t, &pts, 2).unwrap();
            println!("natural_band {:?} {}", t0.elapsed(), r.x[7]);
        }
        let (mut ts, mut spans) = ([0.0; NB_BLOCK], [0usize; NB_BLOCK]);
        let (mut acc, mut hint) = (0.0, 0);
        let t0 = Instant::now();
        for r in (0..m - NB_BLOCK).step_by(NB_BLOCK) {
            for l in 0..NB_BLOCK {
                ts[l] = t[r + l];
                spans[l] = find_span_from(&knots, bounds, ts[l], &mut hint);
            }
            let mut out = [[0.0; NB_BLOCK]; 6];
            position_block(&knots, &spans, &ts, &mut out);
            acc += out[2][3];
        }
        println!("spans + position blocks {:?} {acc}", t0.elapsed());
    }
}
