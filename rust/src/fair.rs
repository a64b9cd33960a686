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
//! - [`Step::solve`]: banded LU with partial pivoting (LAPACK `gbtf2` / `gbtrs`, column-major
//!   band storage) of the damped KKT matrix, the 2 x 2 Schur complement of the border.
//!
//! Every array is walked station by station or piece by piece; the only arrays are of the
//! size of the input (pieces x nodes) or the output (band, stations), so memory is O(n).
//! The sums run in the numpy reference's order where that is cheap, so the backends agree to
//! rounding (station placement amplifies it: see `tests/test_backends.py`).

use crate::basis;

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
            let sp2 = sp2v[i];
            let cross = di[0] * di[3] - di[1] * di[2];
            let k = cross / (sp2 * sp2.sqrt());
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

    /// The linearization of the re-sampled residuals at `s` (which must be `ok`): the
    /// `Problem.resampled_parts` quantities and the bordered KKT system of
    /// `ResampledLinearization`, assembled in band storage.
    pub fn linearize(&self, s: &Eval) -> Step {
        let (p, g, m, n) = (self.p, self.g, self.m, self.n);
        let w1 = p + 1;
        let np_ = self.pieces();
        // ---- arc-length gradients: G_j over whole pieces, spans, and up to each station.
        // The unit tangents at a piece's nodes are recomputed where needed (no pieces x nodes
        // array: the working set stays a few pieces).
        // unit tangents at every piece's nodes (pieces, g, 2): used by the whole pieces and
        // again by the stations' partial pieces
        let mut tang_all = vec![0.0; np_ * g * 2];
        // whole[k, r, :], inclusive running sums within the span, full per span
        let mut before = vec![0.0; np_ * w1 * 2];
        let mut full = vec![0.0; (n + 1) * w1 * 2];
        let mut whole = vec![0.0; w1 * 2];
        let mut run = vec![0.0; w1 * 2];
        let mut k = 0;
        while k < np_ {
            let sp = self.pspan[k];
            run.iter_mut().for_each(|v| *v = 0.0);
            let mut first = true;
            while k < np_ && self.pspan[k] == sp {
                let tang = &mut tang_all[k * g * 2..(k + 1) * g * 2];
                self.tangents(&s.cp, k, tang);
                for r in 0..w1 {
                    let (mut x, mut y) = (0.0, 0.0);
                    for e in 0..g {
                        let b = self.b1t[(k * w1 + r) * g + e] * (self.weights[e] * self.ph[k]);
                        x += b * tang[e * 2];
                        y += b * tang[e * 2 + 1];
                    }
                    whole[2 * r] = x;
                    whole[2 * r + 1] = y;
                }
                for q in 0..2 * w1 {
                    // numpy: cumsum(per_span) - per_span
                    run[q] = if first { whole[q] } else { run[q] + whole[q] };
                    before[k * w1 * 2 + q] = run[q] - whole[q];
                }
                first = false;
                k += 1;
            }
            full[sp * w1 * 2..(sp + 1) * w1 * 2].copy_from_slice(&run);
        }
        // c_j = G_j(b): every span's part of function j
        let mut c = vec![0.0; n * 2];
        let mut last_span = usize::MAX;
        for &sp in &self.pspan {
            if sp == last_span {
                continue;
            }
            last_span = sp;
            for r in 0..w1 {
                let j = sp - p + r;
                c[2 * j] += full[(sp * w1 + r) * 2];
                c[2 * j + 1] += full[(sp * w1 + r) * 2 + 1];
            }
        }
        // ---- per station: G(t_i), kappa', beta, the Jacobian row
        let mut vals = vec![0.0; m * w1 * 2];
        let mut beta = vec![0.0; m];
        let mut qv = vec![0.0; g];
        let mut gij = vec![0.0; w1 * 2];
        for i in 0..m {
            let sig = s.span[i];
            let (mut kp, mut u) = (s.piece[i], s.u[i]);
            if self.pspan[kp] != sig {
                kp = self.first_piece[sig];
                u = 0.0;
            }
            // the antiderivative weights up to u: the g sums side by side, each in power order
            qv.iter_mut().for_each(|v| *v = 0.0);
            let mut pw = 1.0;
            for l in 0..=g {
                for (e, v) in qv.iter_mut().enumerate() {
                    *v += pw * self.anti[l * g + e];
                }
                pw *= u;
            }
            for v in qv.iter_mut() {
                *v *= self.ph[kp];
            }
            let tang = &tang_all[kp * g * 2..(kp + 1) * g * 2];
            for r in 0..w1 {
                let (mut x, mut y) = (0.0, 0.0);
                for e in 0..g {
                    let b = self.b1t[(kp * w1 + r) * g + e] * qv[e];
                    x += b * tang[e * 2];
                    y += b * tang[e * 2 + 1];
                }
                // prior: whole earlier spans, function sig - p + r is function r + d of span sig - d
                let (mut px, mut py) = (0.0, 0.0);
                for dd in 1..=p - r {
                    if sig >= dd {
                        px += full[((sig - dd) * w1 + r + dd) * 2];
                        py += full[((sig - dd) * w1 + r + dd) * 2 + 1];
                    }
                }
                gij[2 * r] = x + before[(kp * w1 + r) * 2] + px;
                gij[2 * r + 1] = y + before[(kp * w1 + r) * 2 + 1] + py;
            }
            let di = &s.d[i * 6..i * 6 + 6];
            let (d1x, d1y, d2x, d2y, d3x, d3y) = (di[0], di[1], di[2], di[3], di[4], di[5]);
            let sp2 = d1x * d1x + d1y * d1y;
            let kap = s.kappa[i];
            let kt = (d1x * d3y - d1y * d3x) / (sp2 * sp2.sqrt()) - 3.0 * kap * (d1x * d2x + d1y * d2y) / sp2;
            let wi = self.w[i];
            let bi = wi * kt / sp2.sqrt();
            beta[i] = bi;
            let sp3 = sp2 * sp2.sqrt();
            let a = wi / sp3;
            let cc = 3.0 * wi * kap / sp2;
            let b = &s.bas[i * 3 * w1..(i + 1) * 3 * w1];
            for r in 0..w1 {
                let (b1, b2) = (b[r], b[w1 + r]);
                let jx = a * (b1 * d2y - b2 * d1y) - cc * b1 * d1x;
                let jy = a * (b2 * d1x - b1 * d2x) - cc * b1 * d1y;
                vals[(i * w1 + r) * 2] = jx - bi * gij[2 * r];
                vals[(i * w1 + r) * 2 + 1] = jy - bi * gij[2 * r + 1];
            }
        }
        // ---- the KKT band: station rows v v^T, then the constraint entries
        let (off, bw, size) = (self.off, self.bw, self.size);
        let ld = 3 * bw + 1;
        let kv = 2 * bw;
        let wid = 2 * w1 + 1;
        let mut ab = vec![0.0; ld * size];
        let mut pos = vec![0usize; m * wid];
        let mut v = vec![0.0; m * wid];
        let mut k12 = vec![0.0; size * 2];
        let mut bu = vec![0.0; m];
        let mut bubu = 0.0;
        for i in 0..m {
            let sig = s.span[i];
            let pi = &mut pos[i * wid..(i + 1) * wid];
            let vi = &mut v[i * wid..(i + 1) * wid];
            for r in 0..w1 {
                let j = sig - p + r;
                pi[2 * r] = off + 4 * j;
                pi[2 * r + 1] = off + 4 * j + 1;
                vi[2 * r] = vals[(i * w1 + r) * 2];
                vi[2 * r + 1] = vals[(i * w1 + r) * 2 + 1];
            }
            let has_u = sig > p;
            let nw = if has_u { wid } else { wid - 1 };
            if has_u {
                pi[wid - 1] = off + 4 * (sig - p - 1) + 2;
                vi[wid - 1] = -beta[i];
            } else {
                pi[wid - 1] = pi[0];
                vi[wid - 1] = 0.0;
            }
            for aa in 0..nw {
                let (ra, va) = (pi[aa], vi[aa]);
                for bb in 0..nw {
                    let cb = pi[bb];
                    ab[cb * ld + kv + ra - cb] += va * vi[bb];
                }
            }
            let b_u = beta[i] * self.grid[i];
            bu[i] = b_u;
            bubu += b_u * b_u;
            for aa in 0..nw {
                k12[pi[aa] * 2] += b_u * vi[aa];
            }
        }
        let mut cv = self.cval.clone();
        let half = self.slots.len() / 2;
        for q in 0..half {
            cv[self.slots[q]] = -c[q];
            cv[self.slots[half + q]] = -c[q];
        }
        for (q, &cvq) in cv.iter().enumerate() {
            let (ra, cb) = (self.crow[q], self.ccol[q]);
            ab[cb * ld + kv + ra - cb] += cvq;
        }
        k12[(off + 4 * (n - 1) + 2) * 2 + 1] = -1.0;
        let coord_pos: Vec<usize> = (0..n).flat_map(|j| [off + 4 * j, off + 4 * j + 1]).collect();
        let mut scale = 0.0;
        for &q in &coord_pos {
            scale += ab[q * ld + kv];
        }
        scale = (scale / coord_pos.len() as f64).max(f64::MIN_POSITIVE);
        // ---- the gradient in q: r^T (local rows) plus the running sums through c
        let mut gq = vec![0.0; n * 2];
        let mut gu = vec![0.0; n];
        let mut bur = 0.0;
        for i in 0..m {
            let sig = s.span[i];
            let ri = s.r[i];
            for r in 0..w1 {
                let j = sig - p + r;
                gq[2 * j] += ri * vals[(i * w1 + r) * 2];
                gq[2 * j + 1] += ri * vals[(i * w1 + r) * 2 + 1];
            }
            if sig > p {
                gu[sig - p - 1] += -(beta[i] * ri);
            }
            bur += bu[i] * ri;
        }
        let mut back = 0.0;
        for j in (0..n).rev() {
            back += gu[j];
            let bj = back + bur;
            gq[2 * j] += c[2 * j] * bj;
            gq[2 * j + 1] += c[2 * j + 1] * bj;
        }
        Step {
            n,
            m,
            wid,
            pos,
            v,
            vals,
            span: s.span.clone(),
            beta,
            c,
            bu,
            ab,
            k12,
            k22: [bubu, 1.0, 1.0, 0.0],
            scale,
            gradient_q: gq,
            coord_pos,
            bw,
            size,
            p,
            factor: None,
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

impl Step {
    fn factorize(&mut self, damping: f64) -> Option<()> {
        if let Some(f) = &self.factor {
            if f.damping == damping {
                return Some(());
            }
        }
        let (bw, size) = (self.bw, self.size);
        let ld = 3 * bw + 1;
        // a refactorization (another damping) reuses the previous factor's storage: no fresh
        // pages to fault in for every rejected trial of a long curve
        let mut lu = match self.factor.take() {
            Some(f) => {
                let mut v = f.lu;
                v.copy_from_slice(&self.ab);
                v
            }
            None => self.ab.clone(),
        };
        let shift = damping * self.scale;
        for &q in &self.coord_pos {
            lu[q * ld + 2 * bw] += shift;
        }
        let piv = band_lu(&mut lu, size, bw, bw)?;
        let mut y0: Vec<f64> = (0..size).map(|q| self.k12[2 * q]).collect();
        let mut y1: Vec<f64> = (0..size).map(|q| self.k12[2 * q + 1]).collect();
        band_solve(&lu, &piv, size, bw, bw, &mut y0);
        band_solve(&lu, &piv, size, bw, bw, &mut y1);
        let (mut s00, mut s01, mut s10, mut s11) = (0.0, 0.0, 0.0, 0.0);
        for q in 0..size {
            s00 += self.k12[2 * q] * y0[q];
            s01 += self.k12[2 * q] * y1[q];
            s10 += self.k12[2 * q + 1] * y0[q];
            s11 += self.k12[2 * q + 1] * y1[q];
        }
        let schur = [
            self.k22[0] - s00,
            self.k22[1] - s01,
            self.k22[2] - s10,
            self.k22[3] - s11,
        ];
        let mut y = vec![0.0; size * 2];
        for q in 0..size {
            y[2 * q] = y0[q];
            y[2 * q + 1] = y1[q];
        }
        self.factor = Some(Factor {
            damping,
            lu,
            piv,
            y,
            schur,
        });
        Some(())
    }

    /// The damped step dq (n, 2) for the residuals `res`, or None when the system is singular
    /// or the step is not finite.
    pub fn solve(&mut self, damping: f64, res: &[f64]) -> Option<Vec<f64>> {
        self.factorize(damping)?;
        let f = self.factor.as_ref()?;
        let (size, wid) = (self.size, self.wid);
        let mut x = vec![0.0; size];
        let mut bres = 0.0;
        for i in 0..self.m {
            let ri = res[i];
            let nw = if self.span[i] > self.p { wid } else { wid - 1 };
            for a in 0..nw {
                x[self.pos[i * wid + a]] -= ri * self.v[i * wid + a];
            }
            bres += self.bu[i] * ri;
        }
        band_solve(&f.lu, &f.piv, size, self.bw, self.bw, &mut x);
        let (mut t0, mut t1) = (-bres, 0.0);
        for (q, &xq) in x.iter().enumerate() {
            t0 -= self.k12[2 * q] * xq;
            t1 -= self.k12[2 * q + 1] * xq;
        }
        let s = f.schur;
        let det = s[0] * s[3] - s[1] * s[2];
        if !(det != 0.0) {
            return None;
        }
        let x20 = (s[3] * t0 - s[1] * t1) / det;
        let x21 = (s[0] * t1 - s[2] * t0) / det;
        let mut dq = vec![0.0; self.n * 2];
        for (o, &q) in dq.iter_mut().zip(&self.coord_pos) {
            *o = x[q] - (f.y[2 * q] * x20 + f.y[2 * q + 1] * x21);
        }
        if dq.iter().all(|v| v.is_finite()) {
            Some(dq)
        } else {
            None
        }
    }

    /// J dq for a displacement dq (n, 2) of the control points: the linear model's change.
    pub fn model_change(&self, dq: &[f64], s_bar: &[f64], out: &mut [f64]) {
        let (n, p) = (self.n, self.p);
        let w1 = p + 1;
        let mut u = vec![0.0; n];
        let mut acc = 0.0;
        for j in 0..n {
            acc += self.c[2 * j] * dq[2 * j] + self.c[2 * j + 1] * dq[2 * j + 1];
            u[j] = acc;
        }
        let total = u[n - 1];
        for i in 0..self.m {
            let sig = self.span[i];
            let mut o = 0.0;
            for r in 0..w1 {
                let j = sig - p + r;
                o += self.vals[(i * w1 + r) * 2] * dq[2 * j] + self.vals[(i * w1 + r) * 2 + 1] * dq[2 * j + 1];
            }
            if sig > p {
                o -= self.beta[i] * u[sig - p - 1];
            }
            out[i] = o + self.beta[i] * s_bar[i] * total;
        }
    }
}

// ---------------------------------------------------------------------- the damped trials
/// The control points Q = Q_0 + P z of `_fair_ends.Parametrization`: P the identity on the
/// interior coordinates and a small dense null-space basis on each end block.
pub struct Ends {
    pub q0: Vec<f64>,                                      // (n, 2) interleaved
    pub interior: Vec<usize>,                              // interleaved coordinates of the free points
    pub interior_start: usize,                             // their first unknown in z
    pub blocks: Vec<(Vec<usize>, usize, usize, Vec<f64>)>, // (coordinates, first unknown, unknowns, basis row-major)
    pub nz: usize,
}

impl Ends {
    /// P z: interleaved control-point displacements (2 n).
    pub fn apply(&self, z: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.q0.len()];
        for (i, &c) in self.interior.iter().enumerate() {
            out[c] = z[self.interior_start + i];
        }
        for (coords, z0, k, basis) in &self.blocks {
            for (a, &c) in coords.iter().enumerate() {
                let mut acc = 0.0;
                for b in 0..*k {
                    acc += basis[a * k + b] * z[z0 + b];
                }
                out[c] = acc;
            }
        }
        out
    }

    /// P^T v for interleaved coordinates v (2 n): the free unknowns' part (nz).
    pub fn apply_t(&self, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.nz];
        for (i, &c) in self.interior.iter().enumerate() {
            out[self.interior_start + i] = v[c];
        }
        for (coords, z0, k, basis) in &self.blocks {
            for b in 0..*k {
                let mut acc = 0.0;
                for (a, &c) in coords.iter().enumerate() {
                    acc += basis[a * k + b] * v[c];
                }
                out[z0 + b] = acc;
            }
        }
        out
    }
}

/// The constants of `_fair_step._damped_trials` (passed from Python, where they are defined).
#[derive(Clone, Copy)]
pub struct Rule {
    pub max_trials: usize,
    pub damping_max: f64,
    pub damping_min: f64,
    pub good: f64,
    pub accel_h: f64,
    pub accel_alpha: f64,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Step {
    fn solve_z(&mut self, ends: &Ends, damping: f64, res: &[f64]) -> Option<Vec<f64>> {
        self.solve(damping, res).map(|dq| ends.apply_t(&dq))
    }

    fn model_change_z(&self, ends: &Ends, dz: &[f64], s_bar: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.m];
        self.model_change(&ends.apply(dz), s_bar, &mut out);
        out
    }

    /// `_fair_step._accelerate`: the step v plus the second-order correction a / 2.
    #[allow(
        clippy::too_many_arguments,
        reason = "the trial loop's context (kernel, ends, rule, state, z), passed as `trials` has it"
    )]
    fn accelerate(
        &mut self,
        kern: &Kernel,
        ends: &Ends,
        rule: &Rule,
        state: &Eval,
        z: &[f64],
        v: Vec<f64>,
        damping: f64,
    ) -> Vec<f64> {
        let h = rule.accel_h;
        let zp: Vec<f64> = z.iter().zip(&v).map(|(a, b)| a + h * b).collect();
        let probe = kern.evaluate(&control_points(ends, &zp));
        if !probe.cost.is_finite() {
            return v;
        }
        let jv = self.model_change_z(ends, &v, &kern.grid);
        let rpp: Vec<f64> = (0..self.m)
            .map(|i| (2.0 / h) * ((probe.r[i] - state.r[i]) / h - jv[i]))
            .collect();
        match self.solve_z(ends, damping, &rpp) {
            Some(a) if 2.0 * dot(&a, &a).sqrt() <= rule.accel_alpha * dot(&v, &v).sqrt() => {
                v.iter().zip(&a).map(|(x, y)| x + 0.5 * y).collect()
            }
            _ => v,
        }
    }

    /// `_fair_step._damped_trials` in one call: raise the damping until a trial step lowers the
    /// cost.  Returns (the accepted trial and its z, or None; the damping after it; the number
    /// of rejected trials).
    #[allow(clippy::too_many_arguments)]
    pub fn trials(
        &mut self,
        kern: &Kernel,
        ends: &Ends,
        rule: &Rule,
        state: &Eval,
        z: &[f64],
        mut damping: f64,
        accel: bool,
    ) -> (Option<(Eval, Vec<f64>)>, f64, usize) {
        let mut growth = 2.0; // Nielsen: after each rejection the damping grows by 2, 4, 8, ...
        for trial_index in 0..rule.max_trials {
            let Some(mut step) = self.solve_z(ends, damping, &state.r) else {
                damping *= growth;
                growth *= 2.0;
                continue;
            };
            if accel {
                step = self.accelerate(kern, ends, rule, state, z, step, damping);
            }
            let z_new: Vec<f64> = z.iter().zip(&step).map(|(a, b)| a + b).collect();
            let trial = kern.evaluate(&control_points(ends, &z_new));
            if trial.cost < state.cost {
                let dz: Vec<f64> = z_new.iter().zip(z).map(|(a, b)| a - b).collect();
                let jd = self.model_change_z(ends, &dz, &kern.grid);
                let predicted = -(2.0 * dot(&state.r, &jd) + dot(&jd, &jd));
                let gain = if predicted > 0.0 {
                    (state.cost - trial.cost) / predicted
                } else {
                    0.0
                };
                damping *= if gain > 0.75 {
                    rule.good
                } else if gain > 0.25 {
                    0.5
                } else {
                    2.0
                };
                return (Some((trial, z_new)), damping.max(rule.damping_min), trial_index);
            }
            damping *= growth;
            growth *= 2.0;
            if damping > rule.damping_max {
                break;
            }
        }
        (None, damping, rule.max_trials)
    }
}

/// |rho - rho_hat| / |rho_hat| for curvature `k` (`Problem.errors`): rho = 1 / k, and +-limit
/// (the sign of k, +limit at 0) where |k| limit <= 1; NaN stays NaN.
fn radius_error(k: f64, rho_hat: f64, limit: f64) -> f64 {
    let rho = if k.abs() * limit <= 1.0 {
        if k < 0.0 {
            -limit
        } else {
            limit
        }
    } else {
        1.0 / k
    };
    (rho - rho_hat).abs() / rho_hat.abs()
}

fn control_points(ends: &Ends, z: &[f64]) -> Vec<f64> {
    let mut cp = ends.apply(z);
    for (c, q) in cp.iter_mut().zip(&ends.q0) {
        *c += q;
    }
    cp
}

// ---------------------------------------------------------------------- Python bindings
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn f64s<'a>(a: &'a PyReadonlyArray1<'a, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))
}

fn indices(a: &PyReadonlyArray1<'_, i64>, name: &str, below: usize) -> PyResult<Vec<usize>> {
    let s = a
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous int64 array")))?;
    if s.iter().any(|&v| v < 0 || v as usize >= below) {
        return Err(PyValueError::new_err(format!("{name} must lie in 0 ... {}", below - 1)));
    }
    Ok(s.iter().map(|&v| v as usize).collect())
}

fn points<'a>(a: &'a PyReadonlyArray2<'a, f64>, n: usize, name: &str) -> PyResult<&'a [f64]> {
    if a.shape() != [n, 2] {
        return Err(PyValueError::new_err(format!("{name} must have shape ({n}, 2)")));
    }
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))
}

/// The fixed data of one fairing run (see the module notes); `evaluate` and `linearize`.
#[pyclass(module = "fairspline._core", frozen)]
pub struct FairKernel {
    inner: Kernel,
    // set once, after construction (the kernel is shared read-only with the steps)
    ends: std::sync::OnceLock<Ends>,
}

/// One evaluated point (`_fair_model.State` on the compiled core).
#[pyclass(module = "fairspline._core", frozen)]
pub struct FairState {
    inner: Eval,
}

/// The linearization at one point and its damped solves (`ResampledLinearization`).
#[pyclass(module = "fairspline._core")]
pub struct FairStep {
    inner: Step,
    s_bar: Vec<f64>,
}

#[pymethods]
impl FairKernel {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (knots, degree, n, m, g, piece_start, piece_length, piece_span, b1t, anti, coef, span_length,
                        grid, w, kappa_hat, checks, offset, bandwidth, size, rows, cols, values, slots))]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        degree: usize,
        n: usize,
        m: usize,
        g: usize,
        piece_start: PyReadonlyArray1<'_, f64>,
        piece_length: PyReadonlyArray1<'_, f64>,
        piece_span: PyReadonlyArray1<'_, i64>,
        b1t: PyReadonlyArray1<'_, f64>,
        anti: PyReadonlyArray1<'_, f64>,
        coef: PyReadonlyArray1<'_, f64>,
        span_length: PyReadonlyArray1<'_, f64>,
        grid: PyReadonlyArray1<'_, f64>,
        w: PyReadonlyArray1<'_, f64>,
        kappa_hat: PyReadonlyArray1<'_, f64>,
        checks: Vec<(i64, PyReadonlyArray1<'_, f64>, (f64, f64))>,
        offset: usize,
        bandwidth: usize,
        size: usize,
        rows: PyReadonlyArray1<'_, i64>,
        cols: PyReadonlyArray1<'_, i64>,
        values: PyReadonlyArray1<'_, f64>,
        slots: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<Self> {
        let k = f64s(&knots, "knots")?;
        let w1 = degree + 1;
        if degree == 0 || degree > 15 || n <= degree || k.len() != n + degree + 1 || m < 2 || g == 0 || g > 64 {
            return Err(PyValueError::new_err(
                "knots, degree, n, m and g must describe a fairing problem",
            ));
        }
        let (pa, ph) = (f64s(&piece_start, "piece_start")?, f64s(&piece_length, "piece_length")?);
        let np_ = pa.len();
        let pspan = indices(&piece_span, "piece_span", n)?;
        if np_ == 0
            || ph.len() != np_
            || pspan.len() != np_
            || pspan.iter().any(|&s| s < degree)
            || pspan.windows(2).any(|q| q[1] < q[0])
        {
            return Err(PyValueError::new_err(
                "piece_start, piece_length and piece_span must match, spans sorted, >= degree",
            ));
        }
        let (b1, an, cf, th) = (
            f64s(&b1t, "b1t")?,
            f64s(&anti, "anti")?,
            f64s(&coef, "coef")?,
            f64s(&span_length, "span_length")?,
        );
        if b1.len() != np_ * w1 * g || an.len() != (g + 1) * g || cf.len() != n * w1 * 3 * w1 || th.len() != n {
            return Err(PyValueError::new_err(
                "b1t, anti, coef and span_length must have the sizes of the problem",
            ));
        }
        let (gr, ww, kh) = (f64s(&grid, "grid")?, f64s(&w, "w")?, f64s(&kappa_hat, "kappa_hat")?);
        if gr.len() != m || ww.len() != m || kh.len() != m {
            return Err(PyValueError::new_err("grid, w and kappa_hat must have m entries"));
        }
        let mut ch = Vec::new();
        for (first, b, d) in &checks {
            let b = f64s(b, "checks")?;
            if *first < 0 || *first as usize + w1 > n || b.len() != w1 {
                return Err(PyValueError::new_err(
                    "checks must hold (first control point, degree + 1 values, R')",
                ));
            }
            ch.push((*first as usize, b.to_vec(), [d.0, d.1]));
        }
        let (cr, cc) = (indices(&rows, "rows", size)?, indices(&cols, "cols", size)?);
        let cv = f64s(&values, "values")?;
        let sl = indices(&slots, "slots", cv.len().max(1))?;
        if cr.len() != cv.len() || cc.len() != cv.len() || sl.len() != 4 * n || offset + 4 * n > size {
            return Err(PyValueError::new_err(
                "rows, cols, values and slots must describe the KKT layout",
            ));
        }
        if cr.iter().zip(&cc).any(|(&a, &b)| a.abs_diff(b) > bandwidth) || bandwidth < 4 * degree + 3 {
            return Err(PyValueError::new_err("bandwidth must cover the KKT entries"));
        }
        let _ = np_;
        Ok(FairKernel {
            inner: Kernel::new(
                k, degree, n, m, g, pa, ph, &pspan, b1, an, cf, th, gr, ww, kh, ch, offset, bandwidth, size, &cr, &cc,
                cv, &sl,
            ),
            ends: std::sync::OnceLock::new(),
        })
    }

    /// The parametrization Q = Q_0 + P z (`_fair_ends.Parametrization`: ``q0``, the interior
    /// coordinates and their first unknown, the end blocks as (coordinates, first unknown,
    /// basis)), for `FairStep.trials`; set once, when the problem is built.
    #[allow(clippy::type_complexity)]
    fn set_ends(
        &self,
        q0: PyReadonlyArray2<'_, f64>,
        interior: PyReadonlyArray1<'_, i64>,
        interior_start: usize,
        blocks: Vec<(PyReadonlyArray1<'_, i64>, usize, PyReadonlyArray2<'_, f64>)>,
        nz: usize,
    ) -> PyResult<()> {
        let n = self.inner.n;
        let q = points(&q0, n, "q0")?.to_vec();
        let inner = indices(&interior, "interior", 2 * n)?;
        if interior_start + inner.len() > nz {
            return Err(PyValueError::new_err("interior must fit in the nz unknowns"));
        }
        let mut bl = Vec::new();
        for (coords, z0, basis) in &blocks {
            let c = indices(coords, "blocks", 2 * n)?;
            let shape = basis.shape();
            if shape[0] != c.len() || z0 + shape[1] > nz {
                return Err(PyValueError::new_err(
                    "blocks must hold (coordinates, first unknown, basis (coordinates x unknowns))",
                ));
            }
            let b: Vec<f64> = basis.as_array().iter().copied().collect();
            bl.push((c, *z0, shape[1], b));
        }
        self.ends
            .set(Ends {
                q0: q,
                interior: inner,
                interior_start,
                blocks: bl,
                nz,
            })
            .map_err(|_| PyValueError::new_err("the ends of a kernel are set once"))
    }

    /// The residuals at control points `cp` (n, 2): a FairState (``ok`` False, cost inf, for an unusable trial).
    fn evaluate(&self, py: Python<'_>, cp: PyReadonlyArray2<'_, f64>) -> PyResult<FairState> {
        let q = points(&cp, self.inner.n, "cp")?;
        let e = py.allow_threads(|| self.inner.evaluate(q));
        Ok(FairState { inner: e })
    }

    /// The linearization at a usable state.
    fn linearize(&self, py: Python<'_>, state: &FairState) -> PyResult<FairStep> {
        // a state of another kernel (other n, pieces or spans) would index out of bounds
        let (st, kern) = (&state.inner, &self.inner);
        let fits = st.cp.len() == 2 * kern.n
            && st.piece.iter().all(|&k| k < kern.pieces())
            && st.span.iter().all(|&j| j < kern.n && j >= kern.p);
        if !st.ok || st.r.len() != kern.m || !fits {
            return Err(PyValueError::new_err(
                "state must be a usable evaluation of this kernel",
            ));
        }
        let s = py.allow_threads(|| self.inner.linearize(&state.inner));
        Ok(FairStep {
            inner: s,
            s_bar: self.inner.grid.clone(),
        })
    }
}

#[pymethods]
impl FairState {
    #[getter]
    fn ok(&self) -> bool {
        self.inner.ok
    }
    #[getter]
    fn cost(&self) -> f64 {
        self.inner.cost
    }
    /// Relative radius errors |rho - rho_hat| / |rho_hat| at the stations (`Problem.errors`):
    /// rho = 1 / kappa, and +-limit (the sign of kappa, +limit at 0) where |kappa| limit <= 1;
    /// NaN stays NaN.  None for an unusable state.
    fn radius_errors<'py>(
        &self,
        py: Python<'py>,
        rho_hat: PyReadonlyArray1<'py, f64>,
        limit: f64,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let rh = f64s(&rho_hat, "rho_hat")?;
        if rh.len() != e.kappa.len() {
            return Err(PyValueError::new_err("rho_hat must have m entries"));
        }
        let out: Vec<f64> = e
            .kappa
            .iter()
            .zip(rh)
            .map(|(&k, &h)| radius_error(k, h, limit))
            .collect();
        Ok(Some(PyArray1::from_vec(py, out)))
    }
    /// The control points (n, 2) evaluated.
    fn control_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.cp.len() / 2;
        PyArray1::from_slice(py, &self.inner.cp).reshape([n, 2])
    }
    /// (rms, max) of `radius_errors` (NaN if any error is NaN; an rms that overflows is inf),
    /// or None for an unusable state: what the history records of every accepted state.
    fn radius_error_stats(&self, rho_hat: PyReadonlyArray1<'_, f64>, limit: f64) -> PyResult<Option<(f64, f64)>> {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let rh = f64s(&rho_hat, "rho_hat")?;
        if rh.len() != e.kappa.len() || rh.is_empty() {
            return Err(PyValueError::new_err("rho_hat must have m entries"));
        }
        let (mut sum, mut max) = (0.0f64, f64::NEG_INFINITY);
        for (&k, &h) in e.kappa.iter().zip(rh) {
            let err = radius_error(k, h, limit);
            sum += err * err;
            max = if err.is_nan() || max.is_nan() {
                f64::NAN
            } else {
                max.max(err)
            };
        }
        Ok(Some(((sum / rh.len() as f64).sqrt(), max)))
    }
    /// (r, kappa), or None for an unusable state: what the iteration reads of every trial.
    #[allow(
        clippy::type_complexity,
        reason = "a PyO3 method: its result is the tuple Python receives"
    )]
    fn residuals<'py>(&self, py: Python<'py>) -> Option<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let e = &self.inner;
        if !e.ok {
            return None;
        }
        Some((PyArray1::from_slice(py, &e.r), PyArray1::from_slice(py, &e.kappa)))
    }
    /// (r, kappa, t, piece, u, span, derivatives (m, 3, 2)), or None for an unusable state.
    #[allow(clippy::type_complexity)]
    fn arrays<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<
        Option<(
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<i64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<i64>>,
            Bound<'py, numpy::PyArray3<f64>>,
        )>,
    > {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let m = e.r.len();
        let piece: Vec<i64> = e.piece.iter().map(|&v| v as i64).collect();
        let span: Vec<i64> = e.span.iter().map(|&v| v as i64).collect();
        Ok(Some((
            PyArray1::from_slice(py, &e.r),
            PyArray1::from_slice(py, &e.kappa),
            PyArray1::from_slice(py, &e.t),
            PyArray1::from_vec(py, piece),
            PyArray1::from_slice(py, &e.u),
            PyArray1::from_vec(py, span),
            PyArray1::from_slice(py, &e.d).reshape([m, 3, 2])?,
        )))
    }
}

#[pymethods]
impl FairStep {
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale
    }
    /// The gradient of the cost / 2 in the control points (n, 2): J^T r.
    #[getter]
    fn gradient_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray1::from_slice(py, &self.inner.gradient_q).reshape([self.inner.n, 2])
    }
    /// The damped step dq (n, 2) for the residual vector ``res`` (m,), None when singular.
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        damping: f64,
        res: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let r = f64s(&res, "res")?;
        if r.len() != self.inner.m {
            return Err(PyValueError::new_err("res must have m entries"));
        }
        let inner = &mut self.inner;
        let dq = py.allow_threads(|| inner.solve(damping, r));
        match dq {
            Some(v) => Ok(Some(PyArray1::from_vec(py, v).reshape([self.inner.n, 2])?)),
            None => Ok(None),
        }
    }
    /// J dq: the linear model's change of the residuals for control-point moves dq (n, 2).
    fn model_change<'py>(
        &self,
        py: Python<'py>,
        dq: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = points(&dq, self.inner.n, "dq")?;
        let mut out = vec![0.0; self.inner.m];
        self.inner.model_change(q, &self.s_bar, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }
    /// The damped trials from `state` at unknowns `z` (`_fair_step._damped_trials`, the
    /// kernel's `set_ends` given), under `rule` (max trials, damping max and min, the decrease
    /// after a good step, the acceleration's h and alpha): ((the accepted FairState, its z) or
    /// None, the damping after it, the number of rejected trials).
    #[allow(
        clippy::type_complexity,
        clippy::too_many_arguments,
        reason = "a PyO3 method: its arguments and result are the Python signature's"
    )]
    fn trials<'py>(
        &mut self,
        py: Python<'py>,
        kernel: &FairKernel,
        state: &FairState,
        z: PyReadonlyArray1<'py, f64>,
        damping: f64,
        accelerate: bool,
        rule: (usize, f64, f64, f64, f64, f64),
    ) -> PyResult<(Option<(FairState, Bound<'py, PyArray1<f64>>)>, f64, usize)> {
        let (max_trials, damping_max, damping_min, good, accel_h, accel_alpha) = rule;
        let rule = Rule {
            max_trials,
            damping_max,
            damping_min,
            good,
            accel_h,
            accel_alpha,
        };
        let Some(ends) = kernel.ends.get() else {
            return Err(PyValueError::new_err(
                "kernel must have its ends set (set_ends) for trials",
            ));
        };
        let zz = f64s(&z, "z")?;
        let st = &state.inner;
        if zz.len() != ends.nz
            || !st.ok
            || st.r.len() != self.inner.m
            || st.cp.len() != 2 * kernel.inner.n
            || self.inner.n != kernel.inner.n
        {
            return Err(PyValueError::new_err(
                "state and z must be a usable evaluation of this kernel and step",
            ));
        }
        let inner = &mut self.inner;
        let kern = &kernel.inner;
        let (found, d, rejected) = py.allow_threads(|| inner.trials(kern, ends, &rule, st, zz, damping, accelerate));
        let found = found.map(|(e, zn)| (FairState { inner: e }, PyArray1::from_vec(py, zn)));
        Ok((found, d, rejected))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn clip01_clips_and_propagates_nan() {
        assert_eq!([clip01(-0.5), clip01(0.25), clip01(1.5)], [0.0, 0.25, 1.0]);
        assert!(clip01(f64::NAN).is_nan());
    }
}
