//! The damped solves of one linearization ([`Step::solve`]: the banded LU of the KKT matrix
//! and the Schur complement of its border), the linear model's change, and the damped trials
//! of one iteration (`_fair_step._damped_trials`, `_accelerate`) on the parametrization
//! Q = Q_0 + P z of the ends.

use super::{Eval, Factor, Kernel, Step};
use crate::banded::{band_lu, band_solve};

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

fn control_points(ends: &Ends, z: &[f64]) -> Vec<f64> {
    let mut cp = ends.apply(z);
    for (c, q) in cp.iter_mut().zip(&ends.q0) {
        *c += q;
    }
    cp
}
