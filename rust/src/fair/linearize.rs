//! The linearization of the re-sampled residuals (Eq. 19 plus the sliding of the stations:
//! `Problem.resampled_parts`): the arc-length gradients, the Jacobian rows at the stations,
//! and the bordered KKT matrix of `ResampledLinearization` assembled in band storage, with
//! the gradient in the control points.

use super::{Eval, Kernel, Step};

impl Kernel {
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
