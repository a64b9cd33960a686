//! The anchored smoothing of automatic fairing (`autofair._Smoother`): one call per trial.
//!
//! For a smoothing weight λ the control points minimize
//! (1/m) Σ_i |R(u_i) - P_i|² + λ Σ_j w_j ∫_(span j) |R'''|² dt subject to linear end conditions
//! C v = c.  [`Smoother::solve`] assembles the normal matrix straight into lower band storage
//! from the degree + 1 basis functions of each anchor (the energy's band, already weighted, is
//! given), factors it once (banded Cholesky), solves the coordinates and the constraint columns
//! with that one factor, eliminates a periodic curve's border (its first `degree` unknowns,
//! which couple both ends) and the constraints through their small Schur complements, and then
//! moves every anchor's parameter to its closest point on the new curve (Newton's method on
//! (R(t) - P) . R'(t) = 0, as `analysis._closest_parameters`).  `rounds` such solves make a
//! trial; it returns the control points, the anchors' parameters and their distances.

use crate::banded;
use crate::basis::{find_span, span_bounds, Workspace};
use crate::taylor::Taylor;

/// The fixed data of one smoothing problem (see the module notes).
pub struct Smoother {
    pub knots: Vec<f64>,
    pub degree: usize,
    /// Control points of the curve (a periodic curve's last `degree` repeat the first).
    pub n: usize,
    /// Distinct unknown control points (n, or n - degree on a periodic curve).
    pub n_free: usize,
    /// Border size: `degree` on a periodic curve, else 0.
    pub border: usize,
    pub dim: usize,
    /// Anchor points (m, dim) and their parameters on the input.
    pub anchors: Vec<f64>,
    pub u0: Vec<f64>,
    /// The energy's lower band (degree + 1, n_free - border), border-interior (border, n_free -
    /// border) and border-border (border, border) blocks.
    pub energy: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// Constraint rows (k, dim * n_free) and right-hand sides (k).
    pub c_rows: Vec<f64>,
    pub c_rhs: Vec<f64>,
}

/// What one trial gives back.
pub struct Trial {
    /// Control points (n, dim).
    pub q: Vec<f64>,
    /// The anchors' parameters on the new curve.
    pub u: Vec<f64>,
    /// The anchors' distances to the new curve.
    pub dist: Vec<f64>,
}

impl Smoother {
    fn mi(&self) -> usize {
        self.n_free - self.border
    }

    /// The trial at weight `lam`: `rounds` solve-and-reproject rounds of `newton` Newton steps
    /// each, from the anchors' own parameters.  None when the matrix is not positive definite
    /// (or a Schur complement is singular).
    pub fn solve(&self, lam: f64, rounds: usize, newton: usize) -> Option<Trial> {
        let mut u = self.u0.clone();
        let mut q = Vec::new();
        for _ in 0..rounds.max(1) {
            q = self.solve_at(&u, lam)?;
            closest(&self.knots, self.degree, &q, self.dim, &self.anchors, &mut u, newton);
        }
        let dist = distances(&self.knots, self.degree, &q, self.dim, &self.anchors, &u);
        Some(Trial { q, u, dist })
    }

    /// Control points (n, dim) of the smoothed curve for the anchors at parameters `u`.
    pub fn solve_at(&self, u: &[f64], lam: f64) -> Option<Vec<f64>> {
        self.solve_for(u, lam, &self.anchors, &self.c_rhs)
    }

    /// [`Smoother::solve_at`] for other anchor points (m, dim) and constraint right-hand sides:
    /// residuals with homogeneous end conditions give a correction that keeps the ends.
    pub fn solve_for(&self, u: &[f64], lam: f64, anchors: &[f64], c_rhs: &[f64]) -> Option<Vec<f64>> {
        let (p, nb, dim, nf) = (self.degree, self.border, self.dim, self.n_free);
        let mi = self.mi();
        let w = p + 1;
        let k = self.c_rhs.len();
        let ncols = dim + k * dim;
        let (eb, ec, ecc) = &self.energy;
        let mut band: Vec<f64> = eb.iter().map(|v| lam * v).collect();
        let mut cross: Vec<f64> = ec.iter().map(|v| lam * v).collect();
        let mut corner: Vec<f64> = ecc.iter().map(|v| lam * v).collect();
        let mut cols = vec![0.0; nf * ncols];
        let bounds = span_bounds(&self.knots, p, self.n);
        let scale = 1.0 / u.len() as f64;
        let mut basis = vec![0.0; w];
        let mut idx = vec![0usize; w];
        let mut ws = Workspace::new(p);
        for (i, &t) in u.iter().enumerate() {
            let span = find_span(&self.knots, bounds, t);
            ws.derivative(&self.knots, p, span, t, 0, &mut basis);
            for (r, slot) in idx.iter_mut().enumerate() {
                *slot = (span + r - p) % nf;
            }
            let anchor = &anchors[i * dim..(i + 1) * dim];
            // the unknowns in order and none in the border (an open curve, or away from a
            // closed curve's seam): the lower triangle of the block straight into the band
            let plain = idx[0] >= nb && idx[w - 1] == idx[0] + p;
            for r in 0..w {
                let (a, br) = (idx[r], basis[r] * scale);
                for (c, &x) in anchor.iter().enumerate() {
                    cols[a * ncols + c] += br * x;
                }
                if plain {
                    let a0 = a - nb;
                    for s in 0..=r {
                        band[(r - s) * mi + a0 - (r - s)] += br * basis[s];
                    }
                    continue;
                }
                for s in 0..w {
                    let (b, v) = (idx[s], br * basis[s]);
                    if a >= nb && b >= nb {
                        let (ii, jj) = (a - nb, b - nb);
                        if ii >= jj {
                            band[(ii - jj) * mi + jj] += v;
                        }
                    } else if a < nb && b >= nb {
                        cross[a * mi + b - nb] += v;
                    } else if a < nb && b < nb {
                        corner[a * nb + b] += v;
                    }
                }
            }
        }
        for j in 0..k {
            for i in 0..nf {
                for c in 0..dim {
                    cols[i * ncols + dim + j * dim + c] = self.c_rows[j * dim * nf + i * dim + c];
                }
            }
        }
        let sol = bordered_solve(band, &cross, &corner, &cols, nf, nb, ncols, p)?;
        let mut v: Vec<f64> = (0..nf * dim).map(|e| sol[(e / dim) * ncols + e % dim]).collect();
        if k > 0 {
            // zt row j = (A ⊗ I)⁻¹ c_j, laid out like v
            let zt = |j: usize, e: usize| sol[(e / dim) * ncols + dim + j * dim + e % dim];
            let row = |j: usize| &self.c_rows[j * dim * nf..(j + 1) * dim * nf];
            let mut m = vec![0.0; k * k];
            let mut r = vec![0.0; k];
            for a in 0..k {
                for b in 0..k {
                    m[a * k + b] = (0..nf * dim).map(|e| row(a)[e] * zt(b, e)).sum();
                }
                r[a] = (0..nf * dim).map(|e| row(a)[e] * v[e]).sum::<f64>() - c_rhs[a];
            }
            let mu = dense_solve(m, r, k, 1)?;
            for (e, ve) in v.iter_mut().enumerate() {
                *ve -= (0..k).map(|j| zt(j, e) * mu[j]).sum::<f64>();
            }
        }
        Some((0..self.n * dim).map(|e| v[((e / dim) % nf) * dim + e % dim]).collect())
    }
}

/// Solve A X = B (B row-major (n, ncols)) for A = [[corner, cross], [crossᵀ, band]] SPD with
/// `band` the lower band (half-bandwidth `bw`) of the interior; the border (the first `nb`
/// rows) is eliminated through its Schur complement.
#[allow(clippy::too_many_arguments, reason = "the blocks of one bordered system")]
fn bordered_solve(
    mut band: Vec<f64>,
    cross: &[f64],
    corner: &[f64],
    b: &[f64],
    n: usize,
    nb: usize,
    ncols: usize,
    bw: usize,
) -> Option<Vec<f64>> {
    let mi = n - nb;
    let wide = ncols + nb;
    // interior right-hand sides: B's interior rows, then crossᵀ
    let mut z = vec![0.0; mi * wide];
    for i in 0..mi {
        z[i * wide..i * wide + ncols].copy_from_slice(&b[(nb + i) * ncols..(nb + i + 1) * ncols]);
        for a in 0..nb {
            z[i * wide + ncols + a] = cross[a * mi + i];
        }
    }
    if !banded::cholesky(&mut band, mi, bw.min(mi.saturating_sub(1)), 0.0).ok {
        return None;
    }
    banded::cholesky_solve(&band, mi, bw.min(mi.saturating_sub(1)), &mut z, wide);
    let mut out = vec![0.0; n * ncols];
    if nb == 0 {
        out.copy_from_slice(&z);
        return Some(out);
    }
    // S = corner - cross Y, rhs = B_b - cross X
    let mut s = corner.to_vec();
    let mut rhs = b[..nb * ncols].to_vec();
    for a in 0..nb {
        for i in 0..mi {
            let c = cross[a * mi + i];
            for e in 0..nb {
                s[a * nb + e] -= c * z[i * wide + ncols + e];
            }
            for e in 0..ncols {
                rhs[a * ncols + e] -= c * z[i * wide + e];
            }
        }
    }
    let xb = dense_solve(s, rhs, nb, ncols)?;
    out[..nb * ncols].copy_from_slice(&xb);
    for i in 0..mi {
        for e in 0..ncols {
            let y: f64 = (0..nb).map(|a| z[i * wide + ncols + a] * xb[a * ncols + e]).sum();
            out[(nb + i) * ncols + e] = z[i * wide + e] - y;
        }
    }
    Some(out)
}

/// Gaussian elimination with partial pivoting: A X = B, A (k, k), B (k, ncols) row-major.
fn dense_solve(mut a: Vec<f64>, mut b: Vec<f64>, k: usize, ncols: usize) -> Option<Vec<f64>> {
    for c in 0..k {
        let piv = (c..k).max_by(|&i, &j| a[i * k + c].abs().total_cmp(&a[j * k + c].abs()))?;
        if a[piv * k + c] == 0.0 || !a[piv * k + c].is_finite() {
            return None;
        }
        if piv != c {
            for e in 0..k {
                a.swap(c * k + e, piv * k + e);
            }
            for e in 0..ncols {
                b.swap(c * ncols + e, piv * ncols + e);
            }
        }
        for r in c + 1..k {
            let f = a[r * k + c] / a[c * k + c];
            if f != 0.0 {
                for e in c..k {
                    a[r * k + e] -= f * a[c * k + e];
                }
                for e in 0..ncols {
                    b[r * ncols + e] -= f * b[c * ncols + e];
                }
            }
        }
    }
    for c in (0..k).rev() {
        for e in 0..ncols {
            let s: f64 = (c + 1..k).map(|j| a[c * k + j] * b[j * ncols + e]).sum();
            b[c * ncols + e] = (b[c * ncols + e] - s) / a[c * k + c];
        }
    }
    Some(b)
}

/// Newton steps stop once a step is at most this fraction of the domain.
const NEWTON_STOP: f64 = 1e-15;

/// Closest-point parameters by `iterations` Newton steps on (R(t) - P) . R'(t) = 0 from `t`
/// (`analysis._closest_parameters`: no step where f' <= 0, t kept in the domain), on the
/// curve's Taylor form (as the Python path evaluates it).
pub fn closest(knots: &[f64], p: usize, q: &[f64], dim: usize, points: &[f64], t: &mut [f64], iterations: usize) {
    let n = q.len() / dim;
    let (a, b) = (knots[p], knots[n]);
    let form = Taylor::new(knots, q, dim, p);
    let mut d = [0.0f64; 96];
    for (i, ti) in t.iter_mut().enumerate() {
        let pt = &points[i * dim..(i + 1) * dim];
        for _ in 0..iterations {
            form.derivs_at(*ti, 2, &mut d);
            let (mut f, mut fp) = (0.0, 0.0);
            for c in 0..dim {
                let diff = d[c] - pt[c];
                f += diff * d[dim + c];
                fp += d[dim + c] * d[dim + c] + diff * d[2 * dim + c];
            }
            let step = if fp > 0.0 { f / fp } else { 0.0 };
            let step = if step.is_finite() { step } else { 0.0 };
            *ti = (*ti - step).clamp(a, b);
            if step.abs() <= NEWTON_STOP * (b - a) {
                break; // converged to rounding: further steps change nothing
            }
        }
    }
}

/// |R(t_i) - P_i| for every point.
pub fn distances(knots: &[f64], p: usize, q: &[f64], dim: usize, points: &[f64], t: &[f64]) -> Vec<f64> {
    let form = Taylor::new(knots, q, dim, p);
    let mut d = [0.0f64; 96];
    t.iter()
        .enumerate()
        .map(|(i, &ti)| {
            form.derivs_at(ti, 0, &mut d);
            (0..dim)
                .map(|c| (d[c] - points[i * dim + c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_solve_matches_a_known_system() {
        let a = vec![4.0, 1.0, 2.0, 1.0, 3.0, 0.0, 2.0, 0.0, 5.0];
        let x = [1.0, -2.0, 0.5];
        let b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum()).collect();
        let got = dense_solve(a, b, 3, 1).unwrap();
        for i in 0..3 {
            assert!((got[i] - x[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn bordered_solve_matches_a_dense_solve() {
        // a periodic-like SPD matrix: tridiagonal plus corner couplings, border of 1
        let n = 6;
        let mut dense = vec![0.0; n * n];
        for i in 0..n {
            dense[i * n + i] = 4.0;
            let j = (i + 1) % n;
            dense[i * n + j] = -1.0;
            dense[j * n + i] = -1.0;
        }
        let (nb, mi, bw) = (1, n - 1, 1);
        let mut band = vec![0.0; (bw + 1) * mi];
        for i in 0..mi {
            for k in 0..=bw {
                if i + k < mi {
                    band[k * mi + i] = dense[(nb + i + k) * n + nb + i];
                }
            }
        }
        let cross: Vec<f64> = (0..mi).map(|i| dense[nb + i]).collect();
        let corner = vec![dense[0]];
        let x: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
        let b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| dense[i * n + j] * x[j]).sum()).collect();
        let got = bordered_solve(band, &cross, &corner, &b, n, nb, 1, bw).unwrap();
        for i in 0..n {
            assert!((got[i] - x[i]).abs() < 1e-12, "{i}: {} vs {}", got[i], x[i]);
        }
    }
}
