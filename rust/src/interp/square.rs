//! Square banded constraint systems (`_solve._square_banded_direct`): collocation rows
//! d^nu R/dt^nu(t_r) = v_r evaluated by [`crate::basis::Workspace`], equilibrated, and solved by
//! [`crate::banded::band_lu_solve`].

use crate::alloc::zeroed;
use crate::banded::band_lu_solve;
use crate::basis::{find_span_from, span_bounds, Workspace};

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
    let mut scratch = Workspace::new(p);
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
