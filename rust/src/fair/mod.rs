//! The fairing linearization of `fairspline.fair` (`_fair_model.py`, `_fair_step.py`): one
//! call per trial evaluation and one per iteration.
//!
//! - [`Kernel::evaluate`]: stations at equal arc length (the composite Gauss–Legendre rule of
//!   `_fair_stations.StationPlacer`, Newton on the interpolant), the basis derivatives there
//!   from the tabulated span polynomials (`SpanPolynomials`), curvature and the relative
//!   curvature residuals r_i = w_i (kappa_i - kappa_hat_i) (Eqs. 17–18).
//! - [`Kernel::linearize`]: the exact Jacobian of the re-sampled residuals (Eq. 19 plus the
//!   sliding of the stations: `Problem.resampled_parts`), assembled straight into band storage
//!   as the bordered KKT matrix of `ResampledLinearization`, with the gradient and the border.
//! - [`Step::solve`]: banded LU with partial pivoting ([`crate::banded::band_lu`], LAPACK `gbtf2` /
//!   `gbtrs`, column-major band storage) of the damped KKT matrix, the 2 x 2 Schur complement
//!   of the border; [`Step::trials`]: the damped trials of one iteration.
//!
//! This module holds the types and the evaluation, `linearize` the Jacobian and the KKT
//! band, `step` the solves and the trials.
//!
//! Every array is walked station by station or piece by piece; the only arrays are of the
//! size of the input (pieces x nodes) or the output (band, stations), so memory is O(n).
//! The sums run in the numpy reference's order where that is cheap, so the backends agree to
//! rounding (station placement amplifies it: see `tests/test_backends.py`).

mod linearize;
mod step;

pub use step::{Ends, Rule};

use crate::{basis, taylor};

/// Everything fixed during one fairing run: the knots, the quadrature and basis tables, the
/// target, the weights and the KKT layout.
pub struct Kernel {
    pub p: usize,
    pub n: usize,
    pub m: usize,
    pub g: usize,
    knots: Vec<f64>,
    bounds: (usize, usize),
    // station placer: per piece its start, length and span; B'_r at its nodes (piece, r, node)
    pa: Vec<f64>,
    ph: Vec<f64>,
    pspan: Vec<usize>,
    b1t: Vec<f64>,
    weights: Vec<f64>,
    anti: Vec<f64>,          // (g + 1, g): node values -> antiderivative coefficients
    first_piece: Vec<usize>, // per span: its first piece (searchsorted(pl.span, span, "left"))
    // span polynomials: coef[span, power, order * (p + 1) + r], span lengths
    coef: Vec<f64>,
    th: Vec<f64>,
    // target
    grid: Vec<f64>,
    w: Vec<f64>,
    kappa_hat: Vec<f64>,
    // end tangents that may not flip: (first control point, B' there, R' of the input)
    checks: Vec<(usize, Vec<f64>, [f64; 2])>,
    // KKT layout
    off: usize,
    bw: usize,
    size: usize,
    crow: Vec<usize>,
    ccol: Vec<usize>,
    cval: Vec<f64>,
    slots: Vec<usize>,
}

/// One evaluated point: stations, derivatives there, residuals and cost.
pub struct Eval {
    pub cp: Vec<f64>,
    pub ok: bool,
    pub cost: f64,
    pub t: Vec<f64>,
    pub piece: Vec<usize>,
    pub u: Vec<f64>,
    pub span: Vec<usize>,
    pub d: Vec<f64>,   // (m, 3, 2): R', R'', R''' at the stations
    pub bas: Vec<f64>, // (m, 3, p + 1): basis derivatives of orders 1..3 at the stations
    pub kappa: Vec<f64>,
    pub r: Vec<f64>,
}

/// The linearization at one point and its damped solves.
pub struct Step {
    pub n: usize,
    pub m: usize,
    wid: usize,
    pos: Vec<usize>,    // (m, wid)
    v: Vec<f64>,        // (m, wid): station rows of the KKT matrix
    pub vals: Vec<f64>, // (m, p + 1, 2)
    span: Vec<usize>,
    pub beta: Vec<f64>,
    pub c: Vec<f64>, // (n, 2)
    bu: Vec<f64>,
    ab: Vec<f64>,  // band (column-major, ld rows)
    k12: Vec<f64>, // (size, 2)
    k22: [f64; 4],
    pub scale: f64,
    pub gradient_q: Vec<f64>, // (n, 2)
    coord_pos: Vec<usize>,
    bw: usize,
    size: usize,
    p: usize,
    factor: Option<Factor>,
}

struct Factor {
    damping: f64,
    lu: Vec<f64>,
    piv: Vec<usize>,
    y: Vec<f64>, // (size, 2)
    schur: [f64; 4],
}

#[allow(clippy::too_many_arguments)]
impl Kernel {
    pub fn new(
        knots: &[f64],
        p: usize,
        n: usize,
        m: usize,
        g: usize,
        pa: &[f64],
        ph: &[f64],
        pspan: &[usize],
        b1t: &[f64],
        anti: &[f64],
        coef: &[f64],
        th: &[f64],
        grid: &[f64],
        w: &[f64],
        kappa_hat: &[f64],
        checks: Vec<(usize, Vec<f64>, [f64; 2])>,
        off: usize,
        bw: usize,
        size: usize,
        crow: &[usize],
        ccol: &[usize],
        cval: &[f64],
        slots: &[usize],
    ) -> Kernel {
        let mut weights = vec![0.0; g];
        for l in 0..=g {
            for e in 0..g {
                weights[e] += anti[l * g + e];
            }
        }
        let mut first_piece = vec![usize::MAX; n + 1];
        for (k, &s) in pspan.iter().enumerate().rev() {
            first_piece[s] = k;
        }
        Kernel {
            p,
            n,
            m,
            g,
            knots: knots.to_vec(),
            bounds: basis::span_bounds(knots, p, n),
            pa: pa.to_vec(),
            ph: ph.to_vec(),
            pspan: pspan.to_vec(),
            b1t: b1t.to_vec(),
            weights,
            anti: anti.to_vec(),
            first_piece,
            coef: coef.to_vec(),
            th: th.to_vec(),
            grid: grid.to_vec(),
            w: w.to_vec(),
            kappa_hat: kappa_hat.to_vec(),
            checks,
            off,
            bw,
            size,
            crow: crow.to_vec(),
            ccol: ccol.to_vec(),
            cval: cval.to_vec(),
            slots: slots.to_vec(),
        }
    }

    /// R'(t) at Gauss node e of piece k: the basis-derivative table `b1t` against the control points.
    #[inline(always)]
    fn node_derivative(&self, cp: &[f64], k: usize, e: usize) -> (f64, f64) {
        let (p, g) = (self.p, self.g);
        let w1 = p + 1;
        let j0 = self.pspan[k] - p;
        let (mut x, mut y) = (0.0, 0.0);
        for r in 0..w1 {
            let b = self.b1t[(k * w1 + r) * g + e];
            x += b * cp[2 * (j0 + r)];
            y += b * cp[2 * (j0 + r) + 1];
        }
        (x, y)
    }

    /// Unit tangents R' / |R'| at the nodes of piece k (0 where R' = 0), into `out` (g, 2).
    /// The speed is sqrt(x^2 + y^2), not `hypot` (several times slower, and the extent
    /// limit of 1e50 keeps the squares far from overflow).
    fn tangents(&self, cp: &[f64], k: usize, out: &mut [f64]) {
        for e in 0..self.g {
            let (x, y) = self.node_derivative(cp, k, e);
            let sp = (x * x + y * y).sqrt();
            if sp > 0.0 {
                out[2 * e] = x / sp;
                out[2 * e + 1] = y / sp;
            } else {
                out[2 * e] = 0.0;
                out[2 * e + 1] = 0.0;
            }
        }
    }

    /// The stations' fractions of the arc length (the target's grid, s_bar).
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    pub fn pieces(&self) -> usize {
        self.pa.len()
    }

    fn failed(&self, cp: &[f64]) -> Eval {
        Eval {
            cp: cp.to_vec(),
            ok: false,
            cost: f64::INFINITY,
            t: vec![],
            piece: vec![],
            u: vec![],
            span: vec![],
            d: vec![],
            bas: vec![],
            kappa: vec![],
            r: vec![],
        }
    }

    /// Residuals and cost at the control points `cp` (n, 2); `ok` false (cost inf) for an
    /// unusable trial: not finite, a flipped end tangent, a cusp at a station.
    #[allow(
        clippy::neg_cmp_op_on_partial_ord,
        reason = "`!(tangent . end direction > 0.0)` deliberately rejects a NaN product as well"
    )]
    pub fn evaluate(&self, cp: &[f64]) -> Eval {
        let (p, g, m) = (self.p, self.g, self.m);
        let w1 = p + 1;
        if !cp.iter().all(|v| v.is_finite()) {
            return self.failed(cp);
        }
        for (first, b1, d_end) in &self.checks {
            let (mut x, mut y) = (0.0, 0.0);
            for r in 0..w1 {
                x += b1[r] * cp[2 * (first + r)];
                y += b1[r] * cp[2 * (first + r) + 1];
            }
            if !(x * d_end[0] + y * d_end[1] > 0.0) {
                return self.failed(cp);
            }
        }
        let np_ = self.pieces();
        // R' at the nodes, the antiderivative of the speed's interpolant per piece
        let mut pc = vec![0.0; np_ * (g + 1)];
        let mut piece_len = vec![0.0; np_];
        let mut speed = vec![0.0; g];
        for k in 0..np_ {
            for (e, s) in speed.iter_mut().enumerate() {
                let (x, y) = self.node_derivative(cp, k, e);
                *s = (x * x + y * y).sqrt();
            }
            // node values -> antiderivative coefficients; the loops run node-outer so the g + 1
            // sums proceed side by side (each still adds its terms in node order)
            let c = &mut pc[k * (g + 1)..(k + 1) * (g + 1)];
            for (e, &se) in speed.iter().enumerate() {
                for (l, cl) in c.iter_mut().enumerate() {
                    *cl += se * self.anti[l * g + e];
                }
            }
            let mut tot = 0.0;
            for cl in c.iter_mut() {
                *cl *= self.ph[k];
                tot += *cl;
            }
            piece_len[k] = tot;
        }
        let mut cum = vec![0.0; np_ + 1];
        for k in 0..np_ {
            cum[k + 1] = cum[k] + piece_len[k];
        }
        let total = cum[np_];
        let mut t = vec![0.0; m];
        let mut piece = vec![0usize; m];
        let mut uu = vec![0.0; m];
        for i in 0..m {
            let target = self.grid[i] * total;
            let kk = (basis::search_right(&cum, target) as isize - 1).max(0) as usize;
            let k = kk.min(np_ - 1);
            let rem = target - cum[k];
            let pk = piece_len[k];
            let mut u = if pk > 0.0 { rem / pk } else { 0.0 };
            u = clip01(u);
            let c = &pc[k * (g + 1)..(k + 1) * (g + 1)];
            for _ in 0..4 {
                // s(u) and s'(u) from the powers of u, all three recurrences in one pass
                let (mut f, mut fp, mut pw) = (0.0, 0.0, 1.0);
                for l in 0..g {
                    f += pw * c[l];
                    fp += pw * (c[l + 1] * (l + 1) as f64);
                    pw *= u;
                }
                f += pw * c[g];
                let f = f - rem;
                let step = if fp > 0.0 { f / fp } else { 0.0 };
                u = clip01(u - step);
            }
            t[i] = self.pa[k] + self.ph[k] * u;
            piece[i] = k;
            uu[i] = u;
        }
        t[0] = self.knots[p];
        t[m - 1] = self.knots[self.n];
        uu[0] = 0.0;
        uu[m - 1] = 1.0;
        // basis derivatives at the stations (the span polynomials), R', R'', R'''
        let mut span = vec![0usize; m];
        let mut bas = vec![0.0; m * 3 * w1];
        let mut d = vec![0.0; m * 6];
        let mut xp = [0.0f64; 32];
        let cw = 3 * w1;
        let mut smax = 0.0f64;
        let mut sp2v = vec![0.0; m];
        for i in 0..m {
            let s = basis::find_span(&self.knots, self.bounds, t[i]);
            span[i] = s;
            let x = (t[i] - self.knots[s]) / self.th[s];
            xp[0] = 1.0;
            for e in 1..w1 {
                xp[e] = xp[e - 1] * x;
            }
            let cs = &self.coef[s * w1 * cw..(s + 1) * w1 * cw];
            let b = &mut bas[i * cw..(i + 1) * cw];
            for col in 0..cw {
                let mut acc = 0.0;
                for e in 0..w1 {
                    acc += xp[e] * cs[e * cw + col];
                }
                b[col] = acc;
            }
            let j0 = s - p;
            for o in 0..3 {
                let (mut dx, mut dy) = (0.0, 0.0);
                for r in 0..w1 {
                    dx += b[o * w1 + r] * cp[2 * (j0 + r)];
                    dy += b[o * w1 + r] * cp[2 * (j0 + r) + 1];
                }
                d[i * 6 + 2 * o] = dx;
                d[i * 6 + 2 * o + 1] = dy;
            }
            let sp2 = d[i * 6] * d[i * 6] + d[i * 6 + 1] * d[i * 6 + 1];
            sp2v[i] = sp2;
            smax = smax.max(sp2);
        }
        if !sp2v.iter().all(|&v| v > 1e-20 * smax) {
            return self.failed(cp);
        }
        let mut kappa = vec![0.0; m];
        let mut r = vec![0.0; m];
        let mut cost = 0.0;
        for i in 0..m {
            let di = &d[i * 6..i * 6 + 6];
            // Eq. (9); its speed squared is sp2v[i], the same two squares summed in the same order
            let k = taylor::kappa(&di[..2], &di[2..4]);
            kappa[i] = k;
            let ri = self.w[i] * (k - self.kappa_hat[i]);
            r[i] = ri;
            cost += ri * ri;
        }
        let ok = cost.is_finite();
        Eval {
            cp: cp.to_vec(),
            ok,
            cost: if ok { cost } else { f64::INFINITY },
            t,
            piece,
            u: uu,
            span,
            d,
            bas,
            kappa,
            r,
        }
    }
}

#[inline]
#[allow(
    clippy::manual_clamp,
    reason = "mirrors np.maximum then np.minimum; f64::clamp need not treat -0.0 the same way"
)]
fn clip01(u: f64) -> f64 {
    // np.maximum / np.minimum: NaN propagates
    if u.is_nan() {
        u
    } else {
        u.max(0.0).min(1.0)
    }
}

impl Eval {
    /// Relative radius errors |rho - rho_hat| / |rho_hat| at the stations (`Problem.errors`),
    /// rho the radius capped at `limit` ([`taylor::cap_radius`]).  For a usable state (`ok`:
    /// the cost is finite, so every kappa is); `rho_hat` has m entries.
    pub fn radius_errors(&self, rho_hat: &[f64], limit: f64) -> Vec<f64> {
        self.kappa
            .iter()
            .zip(rho_hat)
            .map(|(&k, &h)| radius_error(k, h, limit))
            .collect()
    }

    /// (rms, max) of [`Eval::radius_errors`] (NaN if any error is NaN; an rms that overflows
    /// is inf): what the history records of every accepted state.  `rho_hat` is not empty.
    pub fn radius_error_stats(&self, rho_hat: &[f64], limit: f64) -> (f64, f64) {
        let (mut sum, mut max) = (0.0f64, f64::NEG_INFINITY);
        for (&k, &h) in self.kappa.iter().zip(rho_hat) {
            let err = radius_error(k, h, limit);
            sum += err * err;
            max = if err.is_nan() || max.is_nan() {
                f64::NAN
            } else {
                max.max(err)
            };
        }
        ((sum / rho_hat.len() as f64).sqrt(), max)
    }
}

/// |rho - rho_hat| / |rho_hat| for a finite curvature `k` (`Problem.errors`): rho = 1 / k,
/// and +-limit (the sign of k, +limit at 0) where |k| limit <= 1 -- [`taylor::cap_radius`],
/// whose NaN branch a finite k never takes (it used to be written out here as well).
fn radius_error(k: f64, rho_hat: f64, limit: f64) -> f64 {
    (taylor::cap_radius(k, limit) - rho_hat).abs() / rho_hat.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip01_clips_and_propagates_nan() {
        assert_eq!([clip01(-0.5), clip01(0.25), clip01(1.5)], [0.0, 0.25, 1.0]);
        assert!(clip01(f64::NAN).is_nan());
    }

    #[test]
    fn radius_errors_cap_the_radius_and_keep_its_sign() {
        let e = Eval {
            cp: vec![],
            ok: true,
            cost: 0.0,
            t: vec![],
            piece: vec![],
            u: vec![],
            span: vec![],
            d: vec![],
            bas: vec![],
            kappa: vec![0.5, -0.5, 0.0, -1e-9, 4.0],
            r: vec![],
        };
        // limit 100: |kappa| <= 0.01 gives +-100 (+100 at 0)
        let rho_hat = [2.0, -4.0, 50.0, -100.0, 0.5];
        let got = e.radius_errors(&rho_hat, 100.0);
        assert_eq!(got, vec![0.0, 0.5, 1.0, 0.0, 0.5]);
        let (rms, max) = e.radius_error_stats(&rho_hat, 100.0);
        assert_eq!(max, 1.0);
        assert!((rms - (1.5f64 / 5.0).sqrt()).abs() < 1e-15);
    }
}
