//! The piecewise Taylor form of a spline and everything evaluated on it: points, derivatives,
//! curvature, speed (`_numeric.PiecewisePolynomial` and `geometry`'s curvature formula) and a
//! space curve's torsion and its rates (`space`'s formulas).
//!
//! Coefficients are stored piece-major, `coef[(piece * (p + 1) + r) * d + k]`, so the
//! evaluation of one parameter reads one contiguous run of memory.  Every output is written
//! in place, parameter by parameter: no temporaries of the input's size exist.

use crate::basis::{search_right, triangle};
use std::sync::OnceLock;

/// Parameters evaluated together by the curvature kernels: their arithmetic is independent,
/// so it overlaps (measured at 1e6 parameters: 2 beats 1, 4 and 8 on the planar curvature and
/// on `kappa_torsion`, and ties 1 on the space curvature; the output is bit for bit the same).
const LANES: usize = 2;

pub struct Taylor {
    pub breaks: Vec<f64>,
    /// R^(r)(breaks[i]+) / r!, laid out (piece, r, coordinate).
    pub coef: Vec<f64>,
    pub degree: usize,
    pub dim: usize,
    unit: bool,
    /// Coefficients of the nu-th derivative, (piece, r - nu, coordinate), built on first use.
    scaled: Vec<OnceLock<Vec<f64>>>,
}

/// Control points of the hodograph (`bspline._hodograph_step`; 0/0 taken as 0).
fn hodograph_step(knots: &[f64], c: &[f64], dim: usize, k: usize) -> Vec<f64> {
    let n = c.len() / dim;
    let mut out = vec![0.0; (n - 1) * dim];
    for i in 0..n - 1 {
        let denom = knots[k + 1 + i] - knots[1 + i];
        let scale = if denom > 0.0 { k as f64 / denom } else { 0.0 };
        for j in 0..dim {
            out[i * dim + j] = (c[(i + 1) * dim + j] - c[i * dim + j]) * scale;
        }
    }
    out
}

impl Taylor {
    /// The exact Taylor form of the B-spline (knots, control points (n, dim), degree).
    pub fn new(knots: &[f64], cp: &[f64], dim: usize, p: usize) -> Taylor {
        let n_coef = cp.len() / dim;
        let (a, b) = (knots[p], knots[n_coef]);
        let mut breaks: Vec<f64> = Vec::new();
        for &x in knots {
            if x >= a && x <= b && breaks.last().is_none_or(|&l| x > l) {
                breaks.push(x);
            }
        }
        let pieces = breaks.len() - 1;
        let w = p + 1;
        // hodographs: hodo[r] holds n_coef - r control points of the r-th derivative
        let mut hodo: Vec<Vec<f64>> = vec![cp.to_vec()];
        for r in 1..=p {
            let prev = &hodo[r - 1];
            let step = hodograph_step(&knots[r - 1..knots.len() - r + 1], prev, dim, p - r + 1);
            hodo.push(step);
        }
        let gaps_equal = knots.windows(2).all(|g| g[1] - g[0] == knots[1] - knots[0]);
        let mut tri = vec![0.0; w * w];
        let mut fact = vec![1.0f64; w];
        for r in 1..w {
            fact[r] = fact[r - 1] * r as f64;
        }
        let mut coef = vec![0.0; pieces * w * dim];
        for i in 0..pieces {
            let left = breaks[i];
            let span = search_right(knots, left) - 1;
            if i == 0 || !gaps_equal {
                // equally spaced knots give the same triangle on every piece
                triangle(knots, p, span, left, &mut tri, None);
            }
            for r in 0..w {
                let q = p - r; // N_{., p - r}: weights tri[q][j], j <= q
                for k in 0..dim {
                    let mut acc = 0.0;
                    for j in 0..w {
                        let wgt = if j <= q { tri[q * w + j] } else { 0.0 };
                        let idx = span + j - p;
                        let h = if idx < n_coef - r { hodo[r][idx * dim + k] } else { 0.0 };
                        acc += wgt * h;
                    }
                    coef[(i * w + r) * dim + k] = acc / fact[r];
                }
            }
        }
        let unit = breaks[0] == breaks[0].floor() && breaks.iter().enumerate().all(|(i, &x)| x == breaks[0] + i as f64);
        Taylor {
            breaks,
            coef,
            degree: p,
            dim,
            unit,
            scaled: (0..w).map(|_| OnceLock::new()).collect(),
        }
    }

    pub fn pieces(&self) -> usize {
        self.breaks.len() - 1
    }

    pub fn all_finite(&self) -> bool {
        self.coef.iter().all(|v| v.is_finite())
    }

    fn scaled(&self, nu: usize) -> &[f64] {
        self.scaled[nu].get_or_init(|| {
            let (w, d, p) = (self.degree + 1, self.dim, self.degree);
            let wn = w - nu;
            let mut out = vec![0.0; self.pieces() * wn * d];
            for r in nu..=p {
                let mut falling = 1.0f64;
                for j in 0..nu {
                    falling *= (r - j) as f64;
                }
                for i in 0..self.pieces() {
                    for k in 0..d {
                        out[(i * wn + r - nu) * d + k] = self.coef[(i * w + r) * d + k] * falling;
                    }
                }
            }
            out
        })
    }

    /// Piece index and local parameter (`PiecewisePolynomial._locate`).
    #[inline(always)]
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let br = &self.breaks;
        let last = br.len() - 2;
        let i = if self.unit {
            let g = (t - br[0]) as i64; // truncation, as numpy's astype(intp)
            let mut i = g.clamp(0, last as i64) as usize;
            if t < br[i] && i > 0 {
                i -= 1;
            }
            i
        } else {
            let s = search_right(br, t) as i64 - 1;
            s.clamp(0, last as i64) as usize
        };
        (i, t - br[i])
    }

    /// [`Taylor::locate`] trying the previous piece first: sorted parameters (the usual
    /// case) then skip the search.  `br[i] <= t < br[i + 1]` is exactly the search's answer.
    #[inline(always)]
    fn locate_from(&self, t: f64, hint: &mut usize) -> (usize, f64) {
        let br = &self.breaks;
        let i = *hint;
        if i + 1 < br.len() && br[i] <= t && t < br[i + 1] {
            return (i, t - br[i]);
        }
        let (i, u) = self.locate(t);
        *hint = i;
        (i, u)
    }

    /// Points (nu = 0) or one derivative for a fixed dimension D: Horner's rule with the
    /// coordinates unrolled (the reference's operations, in its order).
    fn evaluate_d<const D: usize>(&self, c: &[f64], wn: usize, t: &[f64], lo: f64, hi: f64, out: &mut [f64]) {
        let top = wn - 1;
        let mut hint = 0usize;
        for (m, &x) in t.iter().enumerate() {
            let (i, u) = self.locate_from(clip(x, lo, hi), &mut hint);
            let row = &c[i * wn * D..(i + 1) * wn * D];
            let mut acc = [0.0f64; D];
            for k in 0..D {
                acc[k] = row[top * D + k];
            }
            for r in (0..top).rev() {
                let cr = &row[r * D..r * D + D];
                for k in 0..D {
                    acc[k] = acc[k] * u + cr[k];
                }
            }
            out[m * D..m * D + D].copy_from_slice(&acc);
        }
    }

    /// Curvature for a fixed dimension D: R' and R'' by Horner's rule for a polynomial and
    /// its derivatives, every order updated at every step (adding exact zeros changes no bit),
    /// [`LANES`] parameters at a time as in [`Taylor::kappa_torsion`] (no bit changed either).
    fn curvature_d<const D: usize>(&self, t: &[f64], lo: f64, hi: f64, out: &mut [f64]) {
        match self.degree {
            5 => self.curvature_dp::<D>(5, t, lo, hi, out),
            3 => self.curvature_dp::<D>(3, t, lo, hi, out),
            p => self.curvature_dp::<D>(p, t, lo, hi, out),
        }
    }

    /// [`Taylor::curvature_d`] for degree p, inlined into each call: a constant p (the
    /// quintic, the cubic) unrolls Horner's rule and drops the bounds checks.
    #[inline(always)]
    fn curvature_dp<const D: usize>(&self, p: usize, t: &[f64], lo: f64, hi: f64, out: &mut [f64]) {
        let wd = (p + 1) * D;
        let c = &self.coef;
        let mut hint = 0usize;
        for (tb, ob) in t.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let mut rows: [&[f64]; LANES] = [&c[..wd]; LANES];
            let mut u = [0.0f64; LANES];
            for (l, &x) in tb.iter().enumerate() {
                let (i, ul) = self.locate_from(clip(x, lo, hi), &mut hint);
                rows[l] = &c[i * wd..(i + 1) * wd];
                u[l] = ul;
            }
            let mut a0 = [[0.0f64; LANES]; D];
            let mut a1 = [[0.0f64; LANES]; D];
            let mut a2 = [[0.0f64; LANES]; D];
            for k in 0..D {
                for l in 0..LANES {
                    a0[k][l] = rows[l][p * D + k];
                }
            }
            for r in (0..p).rev() {
                for k in 0..D {
                    for l in 0..LANES {
                        a2[k][l] = a2[k][l] * u[l] + a1[k][l];
                        a1[k][l] = a1[k][l] * u[l] + a0[k][l];
                        a0[k][l] = a0[k][l] * u[l] + rows[l][r * D + k];
                    }
                }
            }
            for (l, o) in ob.iter_mut().enumerate() {
                let mut d1 = [0.0f64; D];
                let mut d2 = [0.0f64; D];
                for k in 0..D {
                    d1[k] = a1[k][l];
                    d2[k] = a2[k][l] * 2.0;
                }
                *o = kappa(&d1, &d2);
            }
        }
    }

    /// Space-curve curvature and the bounded torsion form at each t (dimension 3 only):
    /// `kap[n] = |a x b| / |a|^3` and `k2tau[n] = det(a, b, c) / |a|^6` with a, b, c = R',
    /// R'', R''' (`space.parts_from_derivatives`, its operations in its order; NaN where
    /// R' = 0).  R' ... R''' by Horner's rule for a polynomial and its derivatives, every order
    /// updated at every step as in [`Taylor::curvature_d`], so `kap` is bit for bit
    /// [`Taylor::curvature`]'s.
    pub fn kappa_torsion(&self, t: &[f64], lo: f64, hi: f64, kap: &mut [f64], k2tau: &mut [f64]) {
        assert_eq!(self.dim, 3, "kappa_torsion needs a space curve (dimension 3)");
        match self.degree {
            5 => self.kappa_torsion_p(5, t, lo, hi, kap, k2tau),
            3 => self.kappa_torsion_p(3, t, lo, hi, kap, k2tau),
            p => self.kappa_torsion_p(p, t, lo, hi, kap, k2tau),
        }
    }

    /// [`Taylor::kappa_torsion`] for degree p (inlined as [`Taylor::curvature_dp`]).
    #[inline(always)]
    fn kappa_torsion_p(&self, p: usize, t: &[f64], lo: f64, hi: f64, kap: &mut [f64], k2tau: &mut [f64]) {
        // LANES parameters at a time, accumulators indexed (coordinate, lane); each lane does
        // the one-parameter operations in their order, so the blocking changes no bit
        let w3 = (p + 1) * 3;
        let c = &self.coef;
        let mut hint = 0usize;
        for ((tb, kb), qb) in t.chunks(LANES).zip(kap.chunks_mut(LANES)).zip(k2tau.chunks_mut(LANES)) {
            let mut rows: [&[f64]; LANES] = [&c[..w3]; LANES];
            let mut u = [0.0f64; LANES];
            for (l, &x) in tb.iter().enumerate() {
                let (i, ul) = self.locate_from(clip(x, lo, hi), &mut hint);
                rows[l] = &c[i * w3..(i + 1) * w3];
                u[l] = ul;
            }
            let mut a0 = [[0.0f64; LANES]; 3];
            let mut a1 = [[0.0f64; LANES]; 3];
            let mut a2 = [[0.0f64; LANES]; 3];
            let mut a3 = [[0.0f64; LANES]; 3];
            for k in 0..3 {
                for l in 0..LANES {
                    a0[k][l] = rows[l][p * 3 + k];
                }
            }
            for r in (0..p).rev() {
                for k in 0..3 {
                    let mut cr = [0.0f64; LANES];
                    for l in 0..LANES {
                        cr[l] = rows[l][r * 3 + k];
                    }
                    for l in 0..LANES {
                        a3[k][l] = a3[k][l] * u[l] + a2[k][l];
                        a2[k][l] = a2[k][l] * u[l] + a1[k][l];
                        a1[k][l] = a1[k][l] * u[l] + a0[k][l];
                        a0[k][l] = a0[k][l] * u[l] + cr[l];
                    }
                }
            }
            let (mut kk, mut qq) = ([0.0f64; LANES], [0.0f64; LANES]);
            for l in 0..LANES {
                let (a, b, d) = (
                    [a1[0][l], a1[1][l], a1[2][l]],
                    [a2[0][l] * 2.0, a2[1][l] * 2.0, a2[2][l] * 2.0],
                    [a3[0][l] * 6.0, a3[1][l] * 6.0, a3[2][l] * 6.0],
                );
                // np.cross, then the row sums left to right as `kappa` (numpy's einsum may
                // group the three terms otherwise: the backends then differ by rounding only)
                let cx = a[1] * b[2] - a[2] * b[1];
                let cy = a[2] * b[0] - a[0] * b[2];
                let cz = a[0] * b[1] - a[1] * b[0];
                let sp2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
                let det = cx * d[0] + cy * d[1] + cz * d[2];
                kk[l] = (cx * cx + cy * cy + cz * cz).sqrt() / (sp2 * sp2.sqrt());
                qq[l] = det / (sp2 * sp2 * sp2);
            }
            let nb = tb.len();
            kb.copy_from_slice(&kk[..nb]);
            qb.copy_from_slice(&qq[..nb]);
        }
    }

    /// The columns a space profile adds to the curvature profile at each t (dimension 3
    /// only): kappa and kappa^2 tau as [`Taylor::kappa_torsion`], dkappa/ds and dtau/ds
    /// (`space.rates_from_derivatives`' formulas in its order, NaN where kappa <= `zero`).
    pub fn space_rates(&self, t: &[f64], zero: f64, lo: f64, hi: f64, out: [&mut [f64]; 4]) {
        assert_eq!(self.dim, 3, "space_rates needs a space curve (dimension 3)");
        match self.degree {
            5 => self.space_rates_p(5, t, zero, lo, hi, out),
            p => self.space_rates_p(p, t, zero, lo, hi, out),
        }
    }

    /// [`Taylor::space_rates`] for degree p (inlined as [`Taylor::curvature_dp`]).
    #[inline(always)]
    fn space_rates_p(&self, p: usize, t: &[f64], zero: f64, lo: f64, hi: f64, out: [&mut [f64]; 4]) {
        let [kap, k2t, dks, dts] = out;
        let w3 = (p + 1) * 3;
        let c = &self.coef;
        let mut hint = 0usize;
        let cross = |x: &[f64; 3], y: &[f64; 3]| {
            [
                x[1] * y[2] - x[2] * y[1],
                x[2] * y[0] - x[0] * y[2],
                x[0] * y[1] - x[1] * y[0],
            ]
        };
        let dot = |x: &[f64; 3], y: &[f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
        for (n, &x) in t.iter().enumerate() {
            let (i, u) = self.locate_from(clip(x, lo, hi), &mut hint);
            let row = &c[i * w3..(i + 1) * w3];
            // orders 0 to 4 by Horner's rule, every order updated at every step
            let mut acc = [[0.0f64; 3]; 5];
            acc[0].copy_from_slice(&row[p * 3..p * 3 + 3]);
            for r in (0..p).rev() {
                for k in 0..3 {
                    for j in (1..5).rev() {
                        acc[j][k] = acc[j][k] * u + acc[j - 1][k];
                    }
                    acc[0][k] = acc[0][k] * u + row[r * 3 + k];
                }
            }
            let d1 = acc[1];
            let (d2, d3, d4) = (
                acc[2].map(|v| v * 2.0),
                acc[3].map(|v| v * 6.0),
                acc[4].map(|v| v * 24.0),
            );
            let ab = cross(&d1, &d2);
            let sp2 = dot(&d1, &d1);
            let sp = sp2.sqrt();
            let c2 = dot(&ab, &ab);
            let cn = c2.sqrt();
            let det = dot(&ab, &d3);
            let kk = cn / (sp2 * sp);
            kap[n] = kk;
            k2t[n] = det / (sp2 * sp2 * sp2);
            if kk > zero {
                let abac = dot(&ab, &cross(&d1, &d3));
                let ddet = dot(&ab, &d4);
                dks[n] = (abac / (cn * sp2 * sp) - 3.0 * kk * dot(&d1, &d2) / sp2) / sp;
                dts[n] = (ddet * c2 - 2.0 * det * abac) / (c2 * c2) / sp;
            } else {
                dks[n] = f64::NAN;
                dts[n] = f64::NAN;
            }
        }
    }

    /// R', R'' and R''' at one parameter (dimension D), scaled as in [`Taylor::derivs_at`].
    #[inline(always)]
    pub fn d123<const D: usize>(&self, x: f64) -> ([f64; D], [f64; D], [f64; D]) {
        let p = self.degree;
        let w = p + 1;
        let (i, u) = self.locate(x);
        let row = &self.coef[i * w * D..(i + 1) * w * D];
        let mut a0 = [0.0f64; D];
        let mut a1 = [0.0f64; D];
        let mut a2 = [0.0f64; D];
        let mut a3 = [0.0f64; D];
        for k in 0..D {
            a0[k] = row[p * D + k];
        }
        for r in (0..p).rev() {
            let cr = &row[r * D..r * D + D];
            for k in 0..D {
                a3[k] = a3[k] * u + a2[k];
                a2[k] = a2[k] * u + a1[k];
                a1[k] = a1[k] * u + a0[k];
                a0[k] = a0[k] * u + cr[k];
            }
        }
        for k in 0..D {
            a2[k] *= 2.0;
            a3[k] *= 6.0;
        }
        (a1, a2, a3)
    }

    /// The nu-th derivative at each t into `out` (len(t) * dim); zero above the degree.
    pub fn evaluate(&self, t: &[f64], nu: usize, lo: f64, hi: f64, out: &mut [f64]) {
        let d = self.dim;
        if nu > self.degree {
            out.iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        if d == 2 || d == 3 {
            let c = self.scaled(nu);
            let wn = self.degree + 1 - nu;
            if d == 2 {
                self.evaluate_d::<2>(c, wn, t, lo, hi, out);
            } else {
                self.evaluate_d::<3>(c, wn, t, lo, hi, out);
            }
            return;
        }
        let c = self.scaled(nu);
        let wn = self.degree + 1 - nu;
        let top = wn - 1;
        for (m, &x) in t.iter().enumerate() {
            let (i, u) = self.locate(clip(x, lo, hi));
            let row = &c[i * wn * d..(i + 1) * wn * d];
            for k in 0..d {
                let mut acc = row[top * d + k];
                for r in (0..top).rev() {
                    acc = acc * u + row[r * d + k];
                }
                out[m * d + k] = acc;
            }
        }
    }

    /// Orders 0..=top of one parameter by Horner's rule for a polynomial and its derivatives
    /// (`PiecewisePolynomial.derivatives`); `acc[j * dim + k]` gets the j-th derivative.
    #[inline(always)]
    pub fn derivs_at(&self, x: f64, top: usize, acc: &mut [f64; 96]) {
        let (p, d) = (self.degree, self.dim);
        let w = p + 1;
        let (i, u) = self.locate(x);
        let row = &self.coef[i * w * d..(i + 1) * w * d];
        let top = top.min(p);
        for k in 0..d {
            acc[k] = row[p * d + k];
            for j in 1..=top {
                acc[j * d + k] = 0.0;
            }
            for r in (0..p).rev() {
                let jmax = top.min(p - r);
                for j in (1..=jmax).rev() {
                    acc[j * d + k] = acc[j * d + k] * u + acc[(j - 1) * d + k];
                }
                acc[k] = acc[k] * u + row[r * d + k];
            }
        }
        let mut fact = 1.0;
        for j in 2..=top {
            fact *= j as f64;
            for k in 0..d {
                acc[j * d + k] *= fact;
            }
        }
    }

    /// Orders nu_min..=nu_max into `out`, laid out (order, parameter, coordinate).
    pub fn derivatives(&self, t: &[f64], nu_max: usize, nu_min: usize, lo: f64, hi: f64, out: &mut [f64]) {
        let d = self.dim;
        let m = t.len();
        out.iter_mut().for_each(|v| *v = 0.0);
        let top = nu_max.min(self.degree);
        let mut acc = [0.0f64; 96];
        for (n, &x) in t.iter().enumerate() {
            self.derivs_at(clip(x, lo, hi), top, &mut acc);
            for j in nu_min..=top {
                for k in 0..d {
                    out[((j - nu_min) * m + n) * d + k] = acc[j * d + k];
                }
            }
        }
    }

    /// Curvature (Eq. 9): signed (x'y'' - y'x'') / |R'|^3 in 2D, |R' x R''| / |R'|^3 in 3D.
    pub fn curvature(&self, t: &[f64], lo: f64, hi: f64, out: &mut [f64]) {
        let d = self.dim;
        if self.degree >= 2 && d == 2 {
            return self.curvature_d::<2>(t, lo, hi, out);
        }
        if self.degree >= 2 && d == 3 {
            return self.curvature_d::<3>(t, lo, hi, out);
        }
        let mut acc = [0.0f64; 96];
        for (n, &x) in t.iter().enumerate() {
            self.derivs_at(clip(x, lo, hi), 2, &mut acc);
            let (d1, d2) = (&acc[d..2 * d], &acc[2 * d..3 * d]);
            out[n] = kappa(d1, d2);
        }
    }

    /// Sum of w_k |R'(a + h x_k)| over the rule's nodes, all on the piece holding the
    /// interval's midpoint (an arc-length table interval never crosses a breakpoint), so the
    /// piece is located once; the terms are written to `terms` for the caller's summation.
    #[inline(always)]
    pub fn speed_terms(&self, a: f64, h: f64, x: &[f64], w: &[f64], terms: &mut [f64]) {
        if self.degree == 0 {
            terms.iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        let d = self.dim;
        let c = self.scaled(1);
        let wn = self.degree;
        let (i, _) = self.locate(a + 0.5 * h);
        let b0 = self.breaks[i];
        let row = &c[i * wn * d..(i + 1) * wn * d];
        let top = wn - 1;
        // blocks of 8 nodes, innermost: the compiler vectorizes Horner's rule across them
        // (same roundings), and the small buffers cost nothing to set up
        for (xb, (wb, tb)) in x.chunks(8).zip(w.chunks(8).zip(terms.chunks_mut(8))) {
            let nb = xb.len();
            let mut u = [0.0f64; 8];
            let mut s2 = [0.0f64; 8];
            for k in 0..nb {
                u[k] = (a + h * xb[k]) - b0;
            }
            for j in 0..d {
                let mut acc = [row[top * d + j]; 8];
                for r in (0..top).rev() {
                    let cr = row[r * d + j];
                    for k in 0..8 {
                        acc[k] = acc[k] * u[k] + cr;
                    }
                }
                for k in 0..8 {
                    s2[k] += acc[k] * acc[k];
                }
            }
            for k in 0..nb {
                tb[k] = s2[k].sqrt() * wb[k];
            }
        }
    }

    /// Speed |R'(t)| (the arc-length integrand), from the first-derivative table.
    #[inline(always)]
    pub fn speed_at(&self, x: f64) -> f64 {
        if self.degree == 0 {
            return 0.0;
        }
        let d = self.dim;
        let c = self.scaled(1);
        let wn = self.degree;
        let (i, u) = self.locate(x);
        let row = &c[i * wn * d..(i + 1) * wn * d];
        let top = wn - 1;
        let mut s2 = 0.0;
        for k in 0..d {
            let mut acc = row[top * d + k];
            for r in (0..top).rev() {
                acc = acc * u + row[r * d + k];
            }
            s2 += acc * acc;
        }
        s2.sqrt()
    }
}

impl Taylor {
    /// Everything a curvature profile shows at each t (`geometry.profile`): points, unit
    /// tangents, unit normals (2D: the tangent turned counter-clockwise; 3D: towards the
    /// centre of curvature, zero where straight), curvature and speed.
    #[allow(clippy::too_many_arguments)]
    pub fn frame(
        &self,
        t: &[f64],
        limit: f64,
        pts: &mut [f64],
        tan: &mut [f64],
        nrm: &mut [f64],
        kap: &mut [f64],
        rad: &mut [f64],
        spd: &mut [f64],
    ) {
        let d = self.dim;
        if d == 2 {
            return self.frame_d::<2>(t, limit, pts, tan, nrm, kap, rad, spd);
        }
        if d == 3 {
            return self.frame_d::<3>(t, limit, pts, tan, nrm, kap, rad, spd);
        }
        let mut acc = [0.0f64; 96];
        for (n, &x) in t.iter().enumerate() {
            self.derivs_at(x, 2, &mut acc);
            let (d0, d1, d2) = (&acc[..d], &acc[d..2 * d], &acc[2 * d..3 * d]);
            let mut s2 = 0.0;
            for &v in d1 {
                s2 += v * v;
            }
            let speed = s2.sqrt();
            spd[n] = speed;
            let k = kappa(d1, d2);
            kap[n] = k;
            rad[n] = cap_radius(k, limit);
            for k in 0..d {
                pts[n * d + k] = d0[k];
                tan[n * d + k] = d1[k] / speed;
            }
            if d == 2 {
                nrm[n * 2] = -tan[n * 2 + 1];
                nrm[n * 2 + 1] = tan[n * 2];
            } else {
                let aa = speed * speed;
                let mut ab = 0.0;
                for k in 0..d {
                    ab += d1[k] * d2[k];
                }
                let mut kv = [0.0f64; 3];
                let mut nn = 0.0;
                for k in 0..d {
                    kv[k] = (d2[k] * aa - d1[k] * ab) / (aa * aa);
                    nn += kv[k] * kv[k];
                }
                let nn = nn.sqrt();
                for k in 0..d {
                    nrm[n * d + k] = if nn > 0.0 { kv[k] / nn } else { 0.0 };
                }
            }
        }
    }

    /// [`Taylor::frame`] for a fixed dimension D: R, R' and R'' by Horner's rule with every
    /// order updated at every step, as [`Taylor::curvature_d`] (the values of `derivs_at`:
    /// adding exact zeros changes no bit), then the same formulas in the same order.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    fn frame_d<const D: usize>(
        &self,
        t: &[f64],
        limit: f64,
        pts: &mut [f64],
        tan: &mut [f64],
        nrm: &mut [f64],
        kap: &mut [f64],
        rad: &mut [f64],
        spd: &mut [f64],
    ) {
        let p = self.degree;
        let w = p + 1;
        let c = &self.coef;
        let mut hint = 0usize;
        for (n, &x) in t.iter().enumerate() {
            let (i, u) = self.locate_from(x, &mut hint);
            let row = &c[i * w * D..(i + 1) * w * D];
            let mut d0 = [0.0f64; D];
            let mut d1 = [0.0f64; D];
            let mut d2 = [0.0f64; D];
            for k in 0..D {
                d0[k] = row[p * D + k];
            }
            for r in (0..p).rev() {
                let cr = &row[r * D..r * D + D];
                for k in 0..D {
                    d2[k] = d2[k] * u + d1[k];
                    d1[k] = d1[k] * u + d0[k];
                    d0[k] = d0[k] * u + cr[k];
                }
            }
            for k in 0..D {
                d2[k] *= 2.0;
            }
            let mut s2 = 0.0;
            for k in 0..D {
                s2 += d1[k] * d1[k];
            }
            let speed = s2.sqrt();
            spd[n] = speed;
            let kk = kappa(&d1, &d2);
            kap[n] = kk;
            rad[n] = cap_radius(kk, limit);
            for k in 0..D {
                pts[n * D + k] = d0[k];
                tan[n * D + k] = d1[k] / speed;
            }
            if D == 2 {
                nrm[n * 2] = -tan[n * 2 + 1];
                nrm[n * 2 + 1] = tan[n * 2];
            } else {
                let aa = speed * speed;
                let mut ab = 0.0;
                for k in 0..D {
                    ab += d1[k] * d2[k];
                }
                let mut kv = [0.0f64; D];
                let mut nn = 0.0;
                for k in 0..D {
                    kv[k] = (d2[k] * aa - d1[k] * ab) / (aa * aa);
                    nn += kv[k] * kv[k];
                }
                let nn = nn.sqrt();
                for k in 0..D {
                    nrm[n * D + k] = if nn > 0.0 { kv[k] / nn } else { 0.0 };
                }
            }
        }
    }

    /// Diagonal of the box of the curve sampled `per_span` times per piece and at the end
    /// (`geometry.curve_extent`).
    pub fn extent(&self, per_span: usize) -> f64 {
        let d = self.dim;
        let br = &self.breaks;
        let step = 1.0 / per_span as f64;
        // the samples, then all their points in one evaluation (the same values, point by point)
        let mut t = Vec::with_capacity((br.len() - 1) * per_span + 1);
        for j in 0..br.len() - 1 {
            for k in 0..per_span {
                t.push(br[j] + (br[j + 1] - br[j]) * (k as f64 * step));
            }
        }
        t.push(br[br.len() - 1]);
        let mut pts = vec![0.0f64; t.len() * d];
        self.evaluate(&t, 0, f64::NEG_INFINITY, f64::INFINITY, &mut pts);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for pt in pts.chunks_exact(d) {
            for k in 0..d {
                lo[k] = lo[k].min(pt[k]);
                hi[k] = hi[k].max(pt[k]);
            }
        }
        let mut e = hi[0] - lo[0];
        for k in 1..d {
            e = e.hypot(hi[k] - lo[k]);
        }
        e
    }
}

/// Radius 1/kappa with |radius| capped at `limit`, kappa's sign kept, 0 giving +limit and
/// NaN staying NaN (`geometry.cap_radius`).
#[inline]
pub fn cap_radius(k: f64, limit: f64) -> f64 {
    if k.is_nan() {
        f64::NAN
    } else if k.abs() * limit <= 1.0 {
        if k < 0.0 {
            -limit
        } else {
            limit
        }
    } else {
        1.0 / k
    }
}

/// numpy's `clip(x, lo, hi)`: parameters within round-off of the domain are moved onto it.
#[inline(always)]
pub fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    let y = if x < lo { lo } else { x };
    if y > hi {
        hi
    } else {
        y
    }
}

/// Curvature from R' and R'' with the reference's operation order.
#[inline(always)]
pub fn kappa(d1: &[f64], d2: &[f64]) -> f64 {
    let mut speed2 = 0.0;
    for &v in d1 {
        speed2 += v * v;
    }
    let speed3 = speed2 * speed2.sqrt();
    if d1.len() == 2 {
        (d1[0] * d2[1] - d1[1] * d2[0]) / speed3
    } else {
        let cx = d1[1] * d2[2] - d1[2] * d2[1];
        let cy = d1[2] * d2[0] - d1[0] * d2[2];
        let cz = d1[0] * d2[1] - d1[1] * d2[0];
        (cx * cx + cy * cy + cz * cz).sqrt() / speed3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Control points of the polynomial curve sum_j a[j][k] t^j (coordinate k) on (knots, p):
    /// point i is the blossom at knots[i + 1 ..= i + p], that of t^j being e_j / C(p, j)
    /// (e_j the elementary symmetric polynomial of the p arguments).
    fn blossom_points(knots: &[f64], p: usize, a: &[Vec<f64>]) -> Vec<f64> {
        let dim = a[0].len();
        let n = knots.len() - p - 1;
        let mut cp = vec![0.0; n * dim];
        for i in 0..n {
            let mut e = vec![0.0; p + 1];
            e[0] = 1.0;
            for &u in &knots[i + 1..=i + p] {
                for j in (1..=p).rev() {
                    e[j] += u * e[j - 1];
                }
            }
            let mut binom = 1.0;
            for (j, aj) in a.iter().enumerate() {
                for (k, &c) in aj.iter().enumerate() {
                    cp[i * dim + k] += c * e[j] / binom;
                }
                binom = binom * (p - j) as f64 / (j + 1) as f64;
            }
        }
        cp
    }

    /// The nu-th derivative of sum_j a[j][k] t^j at t.
    fn poly(a: &[Vec<f64>], nu: usize, t: f64, k: usize) -> f64 {
        let mut s = 0.0;
        for (j, aj) in a.iter().enumerate().skip(nu) {
            let falling: f64 = (j + 1 - nu..=j).map(|v| v as f64).product();
            s += aj[k] * falling * t.powi((j - nu) as i32);
        }
        s
    }

    #[test]
    fn taylor_form_reproduces_a_polynomial_curve_and_its_derivatives() {
        let p = 5;
        let knots = [
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 1.1, 1.1, 2.5, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0,
        ];
        let t: Vec<f64> = (0..=90).map(|i| 3.0 * i as f64 / 90.0).chain([0.4, 1.1, 2.5]).collect();
        for dim in 1..=3 {
            // a quintic in x, a quartic in y, a cubic in z
            let a: Vec<Vec<f64>> = [
                [1.0, -2.0, 0.5],
                [0.5, 1.0, -1.0],
                [-1.0, 0.25, 2.0],
                [0.75, -0.5, -0.4],
                [-0.2, 0.1, 0.0],
                [0.03, 0.0, 0.0],
            ]
            .iter()
            .map(|r| r[..dim].to_vec())
            .collect();
            let cp = blossom_points(&knots, p, &a);
            let tay = Taylor::new(&knots, &cp, dim, p);
            assert_eq!(tay.breaks, [0.0, 0.4, 1.1, 2.5, 3.0]);
            assert!(tay.all_finite());
            // rounding grows with the order (each hodograph step differences and divides by
            // knot gaps); above the degree the result is exactly zero
            let tols = [1e-14, 2e-14, 1e-13, 1e-12, 1e-11, 3e-11, 0.0];
            for (nu, &tol) in tols.iter().enumerate() {
                let mut out = vec![0.0; t.len() * dim];
                tay.evaluate(&t, nu, 0.0, 3.0, &mut out);
                for (m, &x) in t.iter().enumerate() {
                    for k in 0..dim {
                        let (g, e) = (out[m * dim + k], poly(&a, nu, x, k));
                        let err = (g - e).abs() / (1.0 + e.abs());
                        assert!(err <= tol, "dim {dim} nu {nu} t {x}: {g} vs {e}");
                    }
                }
            }
            // orders 1 ..= 3 in one pass agree with the one-order evaluation
            let mut all = vec![0.0; 3 * t.len() * dim];
            tay.derivatives(&t, 3, 1, 0.0, 3.0, &mut all);
            for nu in 1..=3 {
                let mut one = vec![0.0; t.len() * dim];
                tay.evaluate(&t, nu, 0.0, 3.0, &mut one);
                let part = &all[(nu - 1) * t.len() * dim..nu * t.len() * dim];
                for (&g, &e) in part.iter().zip(&one) {
                    assert!(
                        (g - e).abs() <= 1e-13 * (1.0 + e.abs()),
                        "dim {dim} nu {nu}: {g} vs {e}"
                    );
                }
            }
        }
    }

    #[test]
    fn curvature_of_a_parabola_on_a_cubic_spline() {
        // R(t) = (t, t^2) on a cubic with interior knots: kappa = 2 / (1 + 4 t^2)^(3/2)
        let p = 3;
        let knots = [-1.0, -1.0, -1.0, -1.0, -0.3, 0.2, 0.9, 2.0, 2.0, 2.0, 2.0];
        let a = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]];
        let cp = blossom_points(&knots, p, &a);
        let tay = Taylor::new(&knots, &cp, 2, p);
        let t: Vec<f64> = (0..=60).map(|i| -1.0 + 3.0 * i as f64 / 60.0).collect();
        let mut kap = vec![0.0; t.len()];
        tay.curvature(&t, -1.0, 2.0, &mut kap);
        for (&x, &k) in t.iter().zip(&kap) {
            let e = 2.0 / (1.0 + 4.0 * x * x).powf(1.5);
            assert!((k - e).abs() < 1e-13 * e, "t {x}: {k} vs {e}");
        }
        // mirrored, the curve turns the other way
        let flipped: Vec<f64> = cp.chunks(2).flat_map(|c| [c[0], -c[1]]).collect();
        let mut neg = vec![0.0; t.len()];
        Taylor::new(&knots, &flipped, 2, p).curvature(&t, -1.0, 2.0, &mut neg);
        assert!(neg.iter().zip(&kap).all(|(a, b)| *a == -*b));
        // parameters outside [lo, hi] are clipped onto it
        let mut end = [0.0];
        tay.curvature(&[5.0], -1.0, 2.0, &mut end);
        assert_eq!(end[0], kap[kap.len() - 1]);
    }

    #[test]
    fn kappa_and_kappa_squared_torsion_of_the_twisted_cubic() {
        // R(t) = (t, t^2, t^3) on a quintic with interior knots: a x b = (6t^2, -6t, 2),
        // det(a, b, c) = 12, |a|^2 = 1 + 4t^2 + 9t^4
        let p = 5;
        let knots = [
            -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -0.4, 0.1, 0.1, 0.7, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5,
        ];
        let a = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
        ];
        let cp = blossom_points(&knots, p, &a);
        let tay = Taylor::new(&knots, &cp, 3, p);
        // unsorted on purpose: the piece hint must not be trusted blindly
        let t: Vec<f64> = (0..=50)
            .map(|i| -1.0 + 2.5 * i as f64 / 50.0)
            .chain([0.1, -0.4, 1.5, 0.05, -1.0])
            .collect();
        let (mut kap, mut k2t) = (vec![0.0; t.len()], vec![0.0; t.len()]);
        tay.kappa_torsion(&t, -1.0, 1.5, &mut kap, &mut k2t);
        for (n, &x) in t.iter().enumerate() {
            let s2 = 1.0 + 4.0 * x * x + 9.0 * x.powi(4);
            let ek = (36.0 * x.powi(4) + 36.0 * x * x + 4.0).sqrt() / s2.powf(1.5);
            let eq = 12.0 / s2.powi(3);
            assert!((kap[n] - ek).abs() <= 1e-12 * ek, "t {x}: kappa {} vs {ek}", kap[n]);
            assert!((k2t[n] - eq).abs() <= 1e-12 * eq, "t {x}: k2tau {} vs {eq}", k2t[n]);
        }
        // kappa is the curvature kernel's, bit for bit, and evaluating the parameters one at a
        // time (or an odd count: a part-filled block of lanes) changes no bit either
        let mut curv = vec![0.0; t.len()];
        tay.curvature(&t, -1.0, 1.5, &mut curv);
        assert_eq!(kap, curv);
        for (n, &x) in t.iter().enumerate() {
            let (mut k1, mut q1) = ([0.0], [0.0]);
            tay.kappa_torsion(&[x], -1.0, 1.5, &mut k1, &mut q1);
            assert_eq!((k1[0], q1[0]), (kap[n], k2t[n]));
        }
        let (mut ko, mut qo) = (vec![0.0; 7], vec![0.0; 7]);
        tay.kappa_torsion(&t[3..10], -1.0, 1.5, &mut ko, &mut qo);
        assert_eq!((&ko[..], &qo[..]), (&kap[3..10], &k2t[3..10]));
        // a mirror image twists the other way; kappa is unchanged
        let mirrored: Vec<f64> = cp.chunks(3).flat_map(|c| [c[0], c[1], -c[2]]).collect();
        let (mut km, mut qm) = (vec![0.0; t.len()], vec![0.0; t.len()]);
        Taylor::new(&knots, &mirrored, 3, p).kappa_torsion(&t, -1.0, 1.5, &mut km, &mut qm);
        assert_eq!(km, kap);
        assert!(qm.iter().zip(&k2t).all(|(a, b)| *a == -*b));
        // parameters outside [lo, hi] are clipped onto it
        let (mut ke, mut qe) = ([0.0], [0.0]);
        tay.kappa_torsion(&[9.0], -1.0, 1.5, &mut ke, &mut qe);
        assert_eq!((ke[0], qe[0]), (kap[50], k2t[50]));
        // zero speed (all control points equal): both undefined, NaN
        let still = vec![0.5; cp.len()];
        let (mut kz, mut qz) = ([0.0; 2], [0.0; 2]);
        Taylor::new(&knots, &still, 3, p).kappa_torsion(&[0.0, 1.2], -1.0, 1.5, &mut kz, &mut qz);
        assert!(kz.iter().chain(&qz).all(|v| v.is_nan()));
    }

    #[test]
    fn space_rates_of_the_twisted_cubic() {
        let p = 5;
        let knots = [
            -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -0.4, 0.1, 0.1, 0.7, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5,
        ];
        let a = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
        ];
        let tay = Taylor::new(&knots, &blossom_points(&knots, p, &a), 3, p);
        let t: Vec<f64> = (0..=40).map(|i| -0.9 + 2.2 * i as f64 / 40.0).collect();
        let m = t.len();
        let (mut k, mut q, mut dk, mut dt) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        tay.space_rates(&t, 1e-9, -1.0, 1.5, [&mut k, &mut q, &mut dk, &mut dt]);
        let (mut k0, mut q0) = (vec![0.0; m], vec![0.0; m]);
        tay.kappa_torsion(&t, -1.0, 1.5, &mut k0, &mut q0);
        assert_eq!((&k, &q), (&k0, &q0));
        let kappa = |y: f64| {
            2.0 * (1.0 + 9.0 * y * y + 9.0 * y.powi(4)).sqrt() / (1.0 + 4.0 * y * y + 9.0 * y.powi(4)).powf(1.5)
        };
        for (n, &x) in t.iter().enumerate() {
            // tau = 3 / (1 + 9t^2 + 9t^4) and ds/dt = |R'|: dtau/ds in closed form; dkappa/ds
            // from the closed-form kappa by a central difference (h = 1e-6)
            let speed = (1.0 + 4.0 * x * x + 9.0 * x.powi(4)).sqrt();
            let g = 1.0 + 9.0 * x * x + 9.0 * x.powi(4);
            let e_dt = -3.0 * (18.0 * x + 36.0 * x.powi(3)) / (g * g) / speed;
            assert!(
                (dt[n] - e_dt).abs() <= 1e-11 * (1.0 + e_dt.abs()),
                "t {x}: {} vs {e_dt}",
                dt[n]
            );
            let e_dk = (kappa(x + 1e-6) - kappa(x - 1e-6)) / 2e-6 / speed;
            assert!(
                (dk[n] - e_dk).abs() <= 1e-7 * (1.0 + e_dk.abs()),
                "t {x}: {} vs {e_dk}",
                dk[n]
            );
        }
        // kappa counted as zero: the rates are undefined
        tay.space_rates(&t[..1], 1e9, -1.0, 1.5, [&mut k, &mut q, &mut dk, &mut dt]);
        assert!(dk[0].is_nan() && dt[0].is_nan() && k[0] == k0[0]);
    }
}
