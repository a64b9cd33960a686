//! Arc length: Gauss–Legendre integrals of the speed, the adaptive table and the inverse
//! t(s) by safeguarded Newton iteration (`geometry.ArcLength`), one interval or station at a
//! time so memory stays at the size of the result.

use crate::basis::search_right;
use crate::taylor::Taylor;

/// numpy's pairwise summation (`pairwise_sum` in its reduction loops), so sums of Gauss
/// weights and of per-piece lengths round exactly as the reference does.
pub fn pairwise_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut res = 0.0;
        for &x in a {
            res += x;
        }
        res
    } else if n <= 128 {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&a[..8]);
        let full = n - n % 8;
        let mut i = 8;
        while i < full {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &x in &a[full..] {
            res += x;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_sum(&a[..n2]) + pairwise_sum(&a[n2..])
    }
}

/// ∫_a^b |R'(t)| dt with the rule (x, w) on [0, 1] (`geometry._gl_integrate`, one interval).
#[inline]
pub fn gl(tay: &Taylor, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64 {
    let h = b - a;
    let n = x.len();
    if n <= 32 {
        let mut terms = [0.0f64; 32];
        tay.speed_terms(a, h, x, w, &mut terms[..n]);
        h * pairwise_sum(&terms[..n])
    } else {
        let mut terms = vec![0.0f64; n];
        tay.speed_terms(a, h, x, w, &mut terms);
        h * pairwise_sum(&terms)
    }
}

/// The adaptive table of `ArcLength._build`: returns (rough total, edges, cumulative lengths).
///
/// Breadth-first like the reference (the piece cap applies per level), then sorted by start.
#[allow(clippy::too_many_arguments)]
pub fn build_table(
    tay: &Taylor,
    tol: f64,
    xh: &[f64],
    wh: &[f64],
    xl: &[f64],
    wl: &[f64],
    max_bisections: usize,
    max_pieces: usize,
) -> (f64, Vec<f64>, Vec<f64>) {
    let bp = &tay.breaks;
    let mut a: Vec<f64> = bp[..bp.len() - 1].to_vec();
    let mut b: Vec<f64> = bp[1..].to_vec();
    let mut whole: Vec<f64> = a.iter().zip(&b).map(|(&x, &y)| gl(tay, x, y, xh, wh)).collect();
    let rough = pairwise_sum(&whole);
    if !rough.is_finite() {
        return (rough, Vec::new(), Vec::new());
    }
    let scale = rough.max(f64::MIN_POSITIVE);
    let width = (bp[bp.len() - 1] - bp[0]).max(f64::MIN_POSITIVE);
    let mut acc: Vec<(f64, f64, f64)> = Vec::new(); // (start, end, length)
    let mut converged = false;
    for _ in 0..max_bisections {
        let mut na = Vec::new();
        let mut nb = Vec::new();
        let mut nw = Vec::new();
        let mut pending_left = Vec::new();
        for i in 0..a.len() {
            let (ai, bi) = (a[i], b[i]);
            let m = 0.5 * (ai + bi);
            let left = gl(tay, ai, m, xh, wh);
            let right = gl(tay, m, bi, xh, wh);
            let low = gl(tay, ai, bi, xl, wl);
            let err = (left + right - whole[i]).abs().max((low - whole[i]).abs());
            if err <= tol * scale * ((bi - ai) / width) {
                acc.push((ai, m, left));
                acc.push((m, bi, right));
            } else {
                na.push(ai);
                nb.push(m);
                nw.push(left);
                pending_left.push((m, bi, right));
            }
        }
        if na.is_empty() {
            converged = true;
            break;
        }
        if 2 * na.len() > max_pieces {
            for i in 0..na.len() {
                acc.push((na[i], nb[i], nw[i]));
                acc.push(pending_left[i]);
            }
            converged = true;
            break;
        }
        // the next level: left halves, then right halves (the reference's concatenation)
        for &(m, bi, right) in &pending_left {
            na.push(m);
            nb.push(bi);
            nw.push(right);
        }
        a = na;
        b = nb;
        whole = nw;
    }
    if !converged {
        for i in 0..a.len() {
            acc.push((a[i], b[i], whole[i]));
        }
    }
    acc.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap());
    let mut edges: Vec<f64> = acc.iter().map(|v| v.0).collect();
    edges.push(acc[acc.len() - 1].1);
    let mut cum = Vec::with_capacity(acc.len() + 1);
    let mut s = 0.0;
    cum.push(0.0);
    for v in &acc {
        s += v.2;
        cum.push(s);
    }
    (rough, edges, cum)
}

/// s(t): the cumulative length up to the table piece plus the integral inside it (`ArcLength._s`).
pub fn s_of_t(tay: &Taylor, edges: &[f64], cum: &[f64], t: f64, x: &[f64], w: &[f64]) -> f64 {
    let last = edges.len() as i64 - 2;
    let i = (search_right(edges, t) as i64 - 1).clamp(0, last) as usize;
    cum[i] + gl(tay, edges[i], t, x, w)
}

/// t(s) by safeguarded Newton iteration inside the table piece (`ArcLength._t`, one station).
///
/// The same bracket and bisection fallback as the reference, stopping at the same tolerance
/// (|s(t) - s| <= 1e-13 of the perimeter), with two savings: the start is the inverse cubic
/// Hermite interpolant of s(t) on the piece (lengths and speeds at both ends) rather than
/// the chord, and the step is Chebyshev's (Newton's with the second-derivative correction,
/// third order), accepted without one more quadrature when its predicted residual (from the
/// second and third derivatives of s) is below 1e-2 of the tolerance.  The backends then
/// differ by about the tolerance divided by the speed at most (`tests/test_backends.py`
/// bounds it by 1e-10 of the domain).
///
/// `ends` caches (piece, speed at its start, speed at its end) between calls: sorted
/// stations mostly fall in the piece of the previous one.
#[allow(clippy::too_many_arguments)]
pub fn t_of_s(tay: &Taylor, edges: &[f64], cum: &[f64], total: f64, s: f64, x: &[f64], w: &[f64], ends: &mut (usize, f64, f64)) -> f64 {
    let last = edges.len() as i64 - 2;
    let i = (search_right(cum, s) as i64 - 1).clamp(0, last) as usize;
    let mut lo = edges[i];
    let mut hi = edges[i + 1];
    let seg = cum[i + 1] - cum[i];
    let frac = if seg > 0.0 { (s - cum[i]) / seg } else { 0.0 };
    let mut t = lo + frac * (hi - lo);
    if ends.0 != i {
        *ends = (i, tay.speed_at(lo), tay.speed_at(hi));
    }
    let (v0, v1) = (ends.1, ends.2);
    if seg > 0.0 && v0 > 0.0 && v1 > 0.0 {
        let (h00, h10, h01, h11) = hermite(frac);
        let th = h00 * lo + h10 * seg / v0 + h01 * hi + h11 * seg / v1;
        if th.is_finite() && th > lo && th < hi {
            t = th;
        }
    }
    let target_tol = 1e-13 * total.max(f64::MIN_POSITIVE);
    let mut acc = [0.0f64; 96];
    let d = tay.dim;
    for _ in 0..60 {
        let ti = t;
        let f = cum[i] + gl(tay, edges[i], ti, x, w) - s;
        let done = f.abs() <= target_tol;
        if f < 0.0 {
            lo = ti;
        }
        if f > 0.0 {
            hi = ti;
        }
        let (v2, d12, d22, d13) = match d {
            2 => products(tay.d123::<2>(ti)),
            3 => products(tay.d123::<3>(ti)),
            _ => {
                tay.derivs_at(ti, 3, &mut acc);
                let (mut v2, mut d12, mut d22, mut d13) = (0.0, 0.0, 0.0, 0.0);
                for k in 0..d {
                    let (a1, a2, a3) = (acc[d + k], acc[2 * d + k], acc[3 * d + k]);
                    v2 += a1 * a1;
                    d12 += a1 * a2;
                    d22 += a2 * a2;
                    d13 += a1 * a3;
                }
                (v2, d12, d22, d13)
            }
        };
        let v = v2.sqrt();
        let s2 = d12 / v; // second derivative of s(t)
        let s3 = (d22 + d13) / v - d12 * d12 / (v2 * v); // third derivative of s(t)
        let newton = -f / v;
        let step = newton - 0.5 * (s2 / v) * newton * newton;
        let mut tn = ti + step;
        let bad = !tn.is_finite() || tn <= lo || tn >= hi;
        if bad {
            tn = 0.5 * (lo + hi);
        }
        t = if done { ti } else { tn };
        let stuck = (hi - lo) <= 4.0 * f64::EPSILON * 1.0f64.max(ti.abs());
        if done || stuck {
            break;
        }
        if !bad {
            // Chebyshev's method: residual after the step ~ |s2^2 / (2 v) - s3 / 6| step^3
            let predicted = (s2 * s2 / (2.0 * v) - s3 / 6.0).abs() * step.abs().powi(3);
            if predicted.is_finite() && predicted <= 1e-2 * target_tol {
                break;
            }
        }
    }
    t
}

/// The dot products (R'.R', R'.R'', R''.R'', R'.R''') of the three derivatives.
#[inline(always)]
fn products<const D: usize>((a1, a2, a3): ([f64; D], [f64; D], [f64; D])) -> (f64, f64, f64, f64) {
    let (mut v2, mut d12, mut d22, mut d13) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..D {
        v2 += a1[k] * a1[k];
        d12 += a1[k] * a2[k];
        d22 += a2[k] * a2[k];
        d13 += a1[k] * a3[k];
    }
    (v2, d12, d22, d13)
}

/// Cubic Hermite basis at x in [0, 1]: (h00, h10, h01, h11).
#[inline]
fn hermite(x: f64) -> (f64, f64, f64, f64) {
    let x2 = x * x;
    let x3 = x2 * x;
    (2.0 * x3 - 3.0 * x2 + 1.0, x3 - 2.0 * x2 + x, -2.0 * x3 + 3.0 * x2, x3 - x2)
}
