//! Interpolation kernels (`generation.interpolate`, `_solve`): the checks of the given points,
//! their chord-length parameters, the natural-end solve on the paper's uniform knots, square
//! banded constraint systems (collocation rows assembled and solved by banded LU), and the
//! natural-end solve on chord/centripetal knots, whose rows are evaluated inside that LU.
//!
//! Each mirrors a numpy reference operation by operation where the result is compared
//! bit for bit (the scans and the parameters); the solves agree with the reference (LAPACK)
//! to rounding, since they factor the same matrices in a different order.
//!
//! This module holds the scans, the parameters and the uniform-knot solve; `square` the
//! square banded systems ([`square_band`], rows from [`crate::basis::Workspace`], solved by
//! [`crate::banded::band_lu_solve`]); `natural` the streaming natural-end solve
//! ([`natural_band`]).

mod natural;
mod square;

pub use natural::{natural_band, NaturalSolve};
pub use square::{square_band, BandSolve};

use crate::alloc::{advise_huge, zeroed};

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
