//! The natural-end interpolant on chord/centripetal knots (`_solve.natural_banded`), solved
//! as [`super::square_band`] solves its rows but streamed: each row is evaluated when the
//! elimination reaches it.  A specialised, fused copy of [`crate::banded::band_lu_solve`]'s
//! elimination, kept for speed: on a million points it takes about half the time of
//! assembling the rows and calling the general solve (`timing::time_phases`:
//! `cargo test --release -- --ignored --nocapture time_phases`), with the same bits (the
//! test `natural_band_is_square_band_on_the_natural_rows`).

use crate::alloc::advise_huge;
use crate::basis::{find_span_from, span_bounds, Workspace};

/// The natural-end interpolant on knots at the parameters (`_solve.natural_banded`).
pub struct NaturalSolve {
    /// Control points (n, d), n = m + 4; NaN when `info` is not 0.
    pub x: Vec<f64>,
    /// Band widths read from the non-zero entries of the rows, as [`super::square_band`] gives them.
    pub kl: usize,
    pub ku: usize,
    /// Smallest and largest |pivot| of U (the rank test); NaN when a pivot is NaN.
    pub pivot_min: f64,
    pub pivot_max: f64,
    /// 1 + the index of the first exactly zero pivot (LAPACK's `info`), else 0.
    pub info: usize,
}

/// The rows of `_natural.natural_rows` (Eq. (11) at every point, R'' = R'''' = 0 at both
/// ends, Eqs. (12)-(13), each end's rows next to its end point) on `knots`, the clamped quintic
/// knots with one knot at every parameter t_0 ... t_{m-1}, solved as [`super::square_band`] solves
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
    // Gaussian elimination with partial pivoting as `banded::band_lu_solve` (LAPACK dgbtf2's choices)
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
    // back substitution with U: the sums in `banded::band_lu_solve`'s order (farthest column first)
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

/// The rows of `_natural.natural_rows`, evaluated NB_BLOCK at a time in row order (the
/// elimination asks for them in order): the position rows of a block side by side, so that
/// their divisions overlap instead of waiting on each other.
struct NaturalRows<'a> {
    knots: &'a [f64],
    t: &'a [f64],
    p: &'a [f64],
    d: usize,
    bounds: (usize, usize),
    hint: usize,
    scratch: Workspace,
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
            scratch: Workspace::new(NB_DEG),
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
/// at `t[l]`): [`crate::basis::triangle`]'s operations in its order for each, so the same values,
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
    // top (r = q) down, each entry as basis::triangle forms it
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

#[cfg(test)]
mod timing {
    use super::super::square_band;
    use super::*;
    use crate::basis::triangle;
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
        let (knots, params, orders) = crate::interp::tests::natural_layout(&t);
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
