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
///
/// The interval lies in one polynomial piece (that of its midpoint).  Planar and spatial
/// curves of degree 2 to 8 take [`speed_terms_d`], with the dimension and the degree fixed at
/// compile time (the operations of `Taylor::speed_terms`, in its order, so the same
/// roundings); the others take `Taylor::speed_terms`.
#[inline]
pub fn gl(tay: &Taylor, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64 {
    let h = b - a;
    let n = x.len();
    if n <= 32 {
        let mut terms = [0.0f64; 32];
        speed_terms(tay, a, h, x, w, &mut terms[..n]);
        h * pairwise_sum(&terms[..n])
    } else {
        let mut terms = vec![0.0f64; n];
        speed_terms(tay, a, h, x, w, &mut terms);
        h * pairwise_sum(&terms)
    }
}

/// w_k |R'(a + h x_k)| for each node into `terms`, on the piece holding the interval's midpoint.
#[inline]
fn speed_terms(tay: &Taylor, a: f64, h: f64, x: &[f64], w: &[f64], terms: &mut [f64]) {
    macro_rules! fixed {
        ($($d:literal, $p:literal);*) => {
            match (tay.dim, tay.degree) {
                $(($d, $p) => return speed_terms_fixed::<$d, $p>(tay, a, h, x, w, terms),)*
                _ => {}
            }
        };
    }
    fixed!(2, 2; 2, 3; 2, 4; 2, 5; 2, 6; 2, 7; 3, 2; 3, 3; 3, 4; 3, 5; 3, 6; 3, 7);
    tay.speed_terms(a, h, x, w, terms);
}

/// [`speed_terms_c1`] on the piece holding the interval's midpoint.
#[inline]
fn speed_terms_fixed<const D: usize, const P: usize>(
    tay: &Taylor,
    a: f64,
    h: f64,
    x: &[f64],
    w: &[f64],
    terms: &mut [f64],
) {
    let (i, _) = tay.locate(a + 0.5 * h);
    let row = &tay.coef[i * (P + 1) * D..(i + 1) * (P + 1) * D];
    speed_terms_c1::<D, P>(&first_derivative::<D, P>(row), tay.breaks[i], a, h, x, w, terms);
}

/// R' = sum_r r c_r u^(r - 1) from one piece's Taylor coefficients c_r: the products of the
/// first-derivative table `Taylor::scaled(1)`, so the same values.
#[inline(always)]
fn first_derivative<const D: usize, const P: usize>(row: &[f64]) -> [[f64; D]; P] {
    let mut c1 = [[0.0f64; D]; P];
    for r in 1..=P {
        for k in 0..D {
            c1[r - 1][k] = row[r * D + k] * r as f64;
        }
    }
    c1
}

/// [`gl`] on the piece starting at b0 with the first-derivative table c1: the same operations.
#[inline(always)]
fn gl_c1<const D: usize, const P: usize>(c1: &[[f64; D]; P], b0: f64, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64 {
    let h = b - a;
    let n = x.len();
    if n <= 32 {
        let mut terms = [0.0f64; 32];
        speed_terms_c1::<D, P>(c1, b0, a, h, x, w, &mut terms[..n]);
        h * pairwise_sum(&terms[..n])
    } else {
        let mut terms = vec![0.0f64; n];
        speed_terms_c1::<D, P>(c1, b0, a, h, x, w, &mut terms);
        h * pairwise_sum(&terms)
    }
}

/// [`speed_terms_d`] with AVX2 when the processor has it (wider vectors for the same
/// operations: the same results, bit for bit).
#[inline(always)]
fn speed_terms_c1<const D: usize, const P: usize>(
    c1: &[[f64; D]; P],
    b0: f64,
    a: f64,
    h: f64,
    x: &[f64],
    w: &[f64],
    terms: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above)
            unsafe { speed_terms_avx2::<D, P>(c1, b0, a, h, x, w, terms) };
            return;
        }
    }
    speed_terms_d::<D, P>(c1, b0, a, h, x, w, terms);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn speed_terms_avx2<const D: usize, const P: usize>(
    c1: &[[f64; D]; P],
    b0: f64,
    a: f64,
    h: f64,
    x: &[f64],
    w: &[f64],
    terms: &mut [f64],
) {
    speed_terms_d::<D, P>(c1, b0, a, h, x, w, terms);
}

/// w_k |R'(a + h x_k)| from the first-derivative coefficients c1 of the piece starting at b0:
/// Horner's rule per coordinate in blocks of 4 nodes, vectorized across the block, the
/// squares summed in coordinate order, then the square root times the weight.  Rules of a
/// multiple of 4 nodes (those `geometry` uses) fill every block; otherwise the last block is
/// padded and the padding dropped.
#[inline(always)]
fn speed_terms_d<const D: usize, const P: usize>(
    c1: &[[f64; D]; P],
    b0: f64,
    a: f64,
    h: f64,
    x: &[f64],
    w: &[f64],
    terms: &mut [f64],
) {
    let n = x.len();
    let full = n - n % 4;
    for k0 in (0..full).step_by(4) {
        let xb: &[f64; 4] = x[k0..k0 + 4].try_into().unwrap();
        let wb: &[f64; 4] = w[k0..k0 + 4].try_into().unwrap();
        let tb: &mut [f64; 4] = (&mut terms[k0..k0 + 4]).try_into().unwrap();
        *tb = speed_block::<D, P>(c1, b0, a, h, xb, wb);
    }
    if full < n {
        let nb = n - full;
        let (mut xb, mut wb) = ([0.0f64; 4], [0.0f64; 4]);
        xb[..nb].copy_from_slice(&x[full..]);
        wb[..nb].copy_from_slice(&w[full..]);
        let out = speed_block::<D, P>(c1, b0, a, h, &xb, &wb);
        terms[full..].copy_from_slice(&out[..nb]);
    }
}

/// One block of 4 nodes of [`speed_terms_d`].
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lanes and coordinates indexed alike, as in the formulas
fn speed_block<const D: usize, const P: usize>(
    c1: &[[f64; D]; P],
    b0: f64,
    a: f64,
    h: f64,
    xb: &[f64; 4],
    wb: &[f64; 4],
) -> [f64; 4] {
    let mut u = [0.0f64; 4];
    for k in 0..4 {
        u[k] = (a + h * xb[k]) - b0;
    }
    let mut s2 = [0.0f64; 4];
    for j in 0..D {
        let mut acc = [c1[P - 1][j]; 4];
        for r in (0..P - 1).rev() {
            let cr = c1[r][j];
            for k in 0..4 {
                acc[k] = acc[k] * u[k] + cr;
            }
        }
        for k in 0..4 {
            s2[k] += acc[k] * acc[k];
        }
    }
    let mut out = [0.0f64; 4];
    for k in 0..4 {
        out[k] = s2[k].sqrt() * wb[k];
    }
    out
}

/// The adaptive table of `ArcLength._build`: returns (rough total, edges, cumulative lengths).
///
/// Breadth-first like the reference (the piece cap applies per level), then sorted by start.
/// Every interval is a part of one polynomial piece, carried with it, so the integrals run
/// on that piece's first-derivative table without locating it again ([`gl`]'s values).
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
    macro_rules! fixed {
        ($($d:literal, $p:literal);*) => {
            match (tay.dim, tay.degree) {
                $(($d, $p) => {
                    let c1: Vec<[[f64; $d]; $p]> = (0..tay.pieces())
                        .map(|j| first_derivative::<$d, $p>(&tay.coef[j * ($p + 1) * $d..(j + 1) * ($p + 1) * $d]))
                        .collect();
                    let br = &tay.breaks;
                    let integral = |j: usize, a: f64, b: f64, x: &[f64], w: &[f64]| gl_c1::<$d, $p>(&c1[j], br[j], a, b, x, w);
                    return table_with(tay, integral, tol, xh, wh, xl, wl, max_bisections, max_pieces);
                })*
                _ => {}
            }
        };
    }
    fixed!(2, 2; 2, 3; 2, 4; 2, 5; 2, 6; 2, 7; 3, 2; 3, 3; 3, 4; 3, 5; 3, 6; 3, 7);
    let integral = |_: usize, a: f64, b: f64, x: &[f64], w: &[f64]| gl(tay, a, b, x, w);
    table_with(tay, integral, tol, xh, wh, xl, wl, max_bisections, max_pieces)
}

/// [`build_table`] with `integral(piece, a, b, x, w)`, the integral over [a, b] inside the piece.
#[allow(clippy::too_many_arguments)]
fn table_with<F: Fn(usize, f64, f64, &[f64], &[f64]) -> f64>(
    tay: &Taylor,
    integral: F,
    tol: f64,
    xh: &[f64],
    wh: &[f64],
    xl: &[f64],
    wl: &[f64],
    max_bisections: usize,
    max_pieces: usize,
) -> (f64, Vec<f64>, Vec<f64>) {
    let bp = &tay.breaks;
    let n0 = bp.len() - 1;
    // pending intervals (start, end, integral, polynomial piece); the next level's lefts and
    // rights are collected in two buffers reused from level to level
    let mut cur: Vec<(f64, f64, f64, usize)> = (0..n0)
        .map(|j| (bp[j], bp[j + 1], integral(j, bp[j], bp[j + 1], xh, wh), j))
        .collect();
    let whole: Vec<f64> = cur.iter().map(|v| v.2).collect();
    let rough = pairwise_sum(&whole);
    if !rough.is_finite() {
        return (rough, Vec::new(), Vec::new());
    }
    let scale = rough.max(f64::MIN_POSITIVE);
    let width = (bp[bp.len() - 1] - bp[0]).max(f64::MIN_POSITIVE);
    let mut acc: Vec<(f64, f64, f64)> = Vec::with_capacity(8 * n0); // (start, end, length)
    let mut lefts: Vec<(f64, f64, f64, usize)> = Vec::with_capacity(2 * n0);
    let mut rights: Vec<(f64, f64, f64, usize)> = Vec::with_capacity(2 * n0);
    let mut converged = false;
    for _ in 0..max_bisections {
        lefts.clear();
        rights.clear();
        for &(ai, bi, whole, j) in &cur {
            let m = 0.5 * (ai + bi);
            let left = integral(j, ai, m, xh, wh);
            let right = integral(j, m, bi, xh, wh);
            let low = integral(j, ai, bi, xl, wl);
            let err = (left + right - whole).abs().max((low - whole).abs());
            if err <= tol * scale * ((bi - ai) / width) {
                acc.push((ai, m, left));
                acc.push((m, bi, right));
            } else {
                lefts.push((ai, m, left, j));
                rights.push((m, bi, right, j));
            }
        }
        if lefts.is_empty() {
            converged = true;
            break;
        }
        if 2 * lefts.len() > max_pieces {
            for (l, r) in lefts.iter().zip(&rights) {
                acc.push((l.0, l.1, l.2));
                acc.push((r.0, r.1, r.2));
            }
            converged = true;
            break;
        }
        // the next level: left halves, then right halves (the reference's concatenation)
        cur.clear();
        cur.extend_from_slice(&lefts);
        cur.extend_from_slice(&rights);
    }
    if !converged {
        acc.extend(cur.iter().map(|v| (v.0, v.1, v.2)));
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
/// (|s(t) - s| <= 1e-13 of the perimeter), with two savings: the start is the quintic
/// Hermite interpolant of the inverse t(s) on the piece (t, dt/ds = 1 / |R'| and
/// d2t/ds2 = -(R'.R'') / |R'|^4 at both ends) rather than the chord, and the step is of
/// fourth order (the inverse of the Taylor series of s(t) to its fourth term, from R' to
/// the fourth derivative), accepted without one more quadrature when its predicted residual
/// (the next term of the series) is below 1e-2 of the tolerance.  The backends then differ
/// by about the tolerance divided by the speed at most (`tests/test_backends.py` bounds it
/// by 1e-10 of the domain).
///
/// `ends` caches what the start needs of the table piece, with the piece's index: sorted
/// stations mostly fall in the piece of the previous one, which is then not searched for.
#[allow(clippy::too_many_arguments)]
pub fn t_of_s(
    tay: &Taylor,
    edges: &[f64],
    cum: &[f64],
    total: f64,
    s: f64,
    x: &[f64],
    w: &[f64],
    ends: &mut PieceEnds,
) -> f64 {
    macro_rules! fixed {
        ($($d:literal, $p:literal);*) => {
            match (tay.dim, tay.degree) {
                $(($d, $p) => return place(tay, edges, cum, total, s, x, w, ends, |j| Fixed::<$d, $p>::new(tay, j)),)*
                _ => {}
            }
        };
    }
    fixed!(2, 2; 2, 3; 2, 4; 2, 5; 2, 6; 2, 7; 3, 2; 3, 3; 3, 4; 3, 5; 3, 6; 3, 7);
    place(tay, edges, cum, total, s, x, w, ends, |j| Generic { tay, j })
}

/// [`t_of_s`] with `piece(j)`, the evaluator of polynomial piece j.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn place<S: Speed, F: Fn(usize) -> S>(
    tay: &Taylor,
    edges: &[f64],
    cum: &[f64],
    total: f64,
    s: f64,
    x: &[f64],
    w: &[f64],
    ends: &mut PieceEnds,
    piece: F,
) -> f64 {
    let last = edges.len() - 2;
    let hint = ends.piece;
    // the search's answer (the last i with cum[i] <= s, clipped to the table) when the
    // previous station's piece holds s
    let i = if hint <= last && cum[hint] <= s && (hint == last || s < cum[hint + 1]) {
        hint
    } else {
        (search_right(cum, s) as i64 - 1).clamp(0, last as i64) as usize
    };
    let (lo, hi) = (edges[i], edges[i + 1]);
    let seg = cum[i + 1] - cum[i];
    let frac = if seg > 0.0 { (s - cum[i]) / seg } else { 0.0 };
    let mut t = lo + frac * (hi - lo);
    let sp = if ends.piece == i {
        piece(ends.poly)
    } else {
        // the piece gl integrates on: that of the interval's midpoint
        let (poly, _) = tay.locate(0.5 * (lo + hi));
        let sp = piece(poly);
        // the next table piece in the same polynomial piece starts where the last one ended
        let start = if ends.piece != usize::MAX && i == ends.piece + 1 && poly == ends.poly {
            (ends.v1, ends.c1)
        } else {
            inverse_derivatives(sp.dots(lo))
        };
        let end = inverse_derivatives(sp.dots(hi));
        *ends = PieceEnds {
            piece: i,
            poly,
            v0: start.0,
            c0: start.1,
            v1: end.0,
            c1: end.1,
        };
        sp
    };
    if seg > 0.0 && ends.v0 > 0.0 && ends.v1 > 0.0 {
        let th = ends.start(lo, hi, seg, frac);
        if th.is_finite() && th > lo && th < hi {
            t = th;
        }
    }
    let st = Station {
        lo,
        hi,
        s,
        base: cum[i],
        tol: 1e-13 * total.max(f64::MIN_POSITIVE),
    };
    st.solve(&sp, t, x, w)
}

/// What [`t_of_s`] evaluates on the polynomial piece holding a table piece: the arc-length
/// integral from the table piece's start, and the dot products of the derivatives that the
/// Taylor series of s(t) is made of.
trait Speed {
    /// ∫_a^b |R'(t)| dt with the rule (x, w): the value of [`gl`].
    fn integral(&self, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64;
    /// (R'.R', R'.R'', R''.R'' + R'.R''', 3 R''.R''' + R'.R^(4)) at t.
    fn dots(&self, t: f64) -> [f64; 4];
}

/// One polynomial piece of a curve of dimension D and degree P (2 <= P <= 7).
struct Fixed<const D: usize, const P: usize> {
    b0: f64,
    /// Taylor coefficients R^(r)(b0) / r!, r = 0..=P
    coef: [[f64; D]; 8],
    /// the first-derivative table of [`speed_terms_fixed`]
    c1: [[f64; D]; P],
}

impl<const D: usize, const P: usize> Fixed<D, P> {
    #[inline(always)]
    fn new(tay: &Taylor, j: usize) -> Self {
        let row = &tay.coef[j * (P + 1) * D..(j + 1) * (P + 1) * D];
        let mut coef = [[0.0f64; D]; 8];
        for r in 0..=P {
            for k in 0..D {
                coef[r][k] = row[r * D + k];
            }
        }
        Fixed {
            b0: tay.breaks[j],
            coef,
            c1: first_derivative::<D, P>(row),
        }
    }
}

impl<const D: usize, const P: usize> Speed for Fixed<D, P> {
    #[inline(always)]
    fn integral(&self, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64 {
        // a table piece never leaves its polynomial piece
        gl_c1::<D, P>(&self.c1, self.b0, a, b, x, w)
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn dots(&self, t: f64) -> [f64; 4] {
        let u = t - self.b0;
        // Horner's rule for the value and the first four derivatives (each divided by its
        // factorial), coordinate by coordinate
        let c = &self.coef;
        let mut a = [[0.0f64; D]; 5];
        a[0] = c[P];
        for r in (0..P).rev() {
            for k in 0..D {
                a[4][k] = a[4][k] * u + a[3][k];
                a[3][k] = a[3][k] * u + a[2][k];
                a[2][k] = a[2][k] * u + a[1][k];
                a[1][k] = a[1][k] * u + a[0][k];
                a[0][k] = a[0][k] * u + c[r][k];
            }
        }
        let mut d = [0.0f64; 4];
        for k in 0..D {
            let (r1, r2, r3, r4) = (a[1][k], 2.0 * a[2][k], 6.0 * a[3][k], 24.0 * a[4][k]);
            d[0] += r1 * r1;
            d[1] += r1 * r2;
            d[2] += r2 * r2 + r1 * r3;
            d[3] += 3.0 * r2 * r3 + r1 * r4;
        }
        d
    }
}

/// Polynomial piece j of a curve of any dimension and degree, through the general kernels.
struct Generic<'a> {
    tay: &'a Taylor,
    j: usize,
}

impl Speed for Generic<'_> {
    fn integral(&self, a: f64, b: f64, x: &[f64], w: &[f64]) -> f64 {
        gl(self.tay, a, b, x, w) // on piece j: that of the interval's midpoint
    }

    fn dots(&self, t: f64) -> [f64; 4] {
        let tay = self.tay;
        let (p, d, j) = (tay.degree, tay.dim, self.j);
        let row = &tay.coef[j * (p + 1) * d..(j + 1) * (p + 1) * d];
        let u = t - tay.breaks[j];
        let mut out = [0.0f64; 4];
        for k in 0..d {
            // Horner's rule for the value and the first four derivatives (each divided by
            // its factorial) of coordinate k
            let mut a = [row[p * d + k], 0.0, 0.0, 0.0, 0.0];
            for r in (0..p).rev() {
                for q in (1..5).rev() {
                    a[q] = a[q] * u + a[q - 1];
                }
                a[0] = a[0] * u + row[r * d + k];
            }
            let (r1, r2, r3, r4) = (a[1], 2.0 * a[2], 6.0 * a[3], 24.0 * a[4]);
            out[0] += r1 * r1;
            out[1] += r1 * r2;
            out[2] += r2 * r2 + r1 * r3;
            out[3] += 3.0 * r2 * r3 + r1 * r4;
        }
        out
    }
}

/// One station of [`t_of_s`]: its table piece [lo, hi] starting at arc length `base`, the
/// arc length `s` placed, and the tolerance on |s(t) - s|.
struct Station {
    lo: f64,
    hi: f64,
    s: f64,
    base: f64,
    tol: f64,
}

impl Station {
    #[inline(always)]
    fn solve<S: Speed>(&self, sp: &S, start: f64, x: &[f64], w: &[f64]) -> f64 {
        let (mut lo, mut hi) = (self.lo, self.hi);
        let mut t = start;
        for _ in 0..60 {
            let ti = t;
            let f = self.base + sp.integral(self.lo, ti, x, w) - self.s;
            let done = f.abs() <= self.tol;
            if f < 0.0 {
                lo = ti;
            }
            if f > 0.0 {
                hi = ti;
            }
            if done {
                break;
            }
            let mut step = Step::at(sp.dots(ti), f);
            t = step.next(ti, lo, hi);
            let stuck = (hi - lo) <= 4.0 * f64::EPSILON * 1.0f64.max(ti.abs());
            if stuck || step.converged(self.tol) {
                break;
            }
        }
        t
    }
}

/// The step of order four towards s(t) = s from a residual f = s(t) - s: with the Newton
/// step n = -f / s' and the series s(t + d) - s(t) = s' (d + a d^2 + b d^3 + c d^4 + ...),
/// the inverse series d = n - a n^2 + (2a^2 - b) n^3 leaves the residual
/// s' (5ab - 5a^3 - c) n^4 + O(n^5): the `predicted` residual.
struct Step {
    d: f64,
    predicted: f64,
}

impl Step {
    #[inline(always)]
    fn at([g, p, q, r]: [f64; 4], f: f64) -> Step {
        // s' = v = |R'|, s'' = p / v, s''' = q / v - p^2 / v^3, s'''' = r / v - 3 p q / v^3
        // + 3 p^3 / v^5, with g = v^2 = R'.R' and p, q, r from `Speed::dots`
        let v = g.sqrt();
        let iv = 1.0 / v;
        let ig = iv * iv;
        let s2 = p * iv;
        let s3 = (q - p * p * ig) * iv;
        let s4 = (r - 3.0 * p * q * ig + 3.0 * p * p * p * ig * ig) * iv;
        let (a, b, c) = (0.5 * s2 * iv, s3 * iv * (1.0 / 6.0), s4 * iv * (1.0 / 24.0));
        let n = -f * iv;
        let k3 = 2.0 * a * a - b;
        let d = n - a * n * n + k3 * n * n * n;
        // the prediction is trusted only where the series' terms fall quickly
        let predicted = if (a * n).abs() <= 0.1 && (k3 * n * n).abs() <= 0.1 {
            (v * (5.0 * a * b - 5.0 * a * a * a - c)).abs() * (n * n) * (n * n)
        } else {
            f64::INFINITY
        };
        Step { d, predicted }
    }

    /// The next iterate: ti plus the step, or the bracket's midpoint where that leaves it
    /// (the prediction is then void).
    #[inline(always)]
    fn next(&mut self, ti: f64, lo: f64, hi: f64) -> f64 {
        let tn = ti + self.d;
        if !tn.is_finite() || tn <= lo || tn >= hi {
            self.predicted = f64::INFINITY;
            return 0.5 * (lo + hi);
        }
        tn
    }

    /// True when the step lands within 1e-2 of the tolerance, as predicted: no quadrature
    /// is then needed to confirm it.
    #[inline(always)]
    fn converged(&self, tol: f64) -> bool {
        self.predicted.is_finite() && self.predicted <= 1e-2 * tol
    }
}

/// What the start of [`t_of_s`] needs of one table piece [lo, hi]: the polynomial piece that
/// holds it, and the speed s'(t) = |R'| and the second derivative of the inverse,
/// t''(s) = -(R'.R'') / |R'|^4, at both ends, from that polynomial piece (its own one-sided
/// values at a breakpoint).
#[derive(Clone, Copy, Debug)]
pub struct PieceEnds {
    piece: usize,
    poly: usize,
    v0: f64,
    v1: f64,
    c0: f64,
    c1: f64,
}

impl Default for PieceEnds {
    fn default() -> Self {
        PieceEnds {
            piece: usize::MAX,
            poly: 0,
            v0: 0.0,
            v1: 0.0,
            c0: 0.0,
            c1: 0.0,
        }
    }
}

impl PieceEnds {
    /// The quintic Hermite interpolant of t(s) on the piece (t, t' = 1 / s', t'' at both
    /// ends) at the fraction `frac` of its length `seg`: exact to O(seg^6), where the chord
    /// is exact to O(seg^2) and the cubic interpolant to O(seg^4).
    #[inline]
    fn start(&self, lo: f64, hi: f64, seg: f64, frac: f64) -> f64 {
        let x = frac;
        let (x2, y) = (x * x, 1.0 - x);
        let x3 = x2 * x;
        let y2 = y * y;
        let y3 = y2 * y;
        // basis: values h01, slopes h10 / h11, curvatures h20 / h21 (h00 = 1 - h01)
        let h01 = x3 * (10.0 - 15.0 * x + 6.0 * x2);
        let h10 = x * y3 * (1.0 + 3.0 * x);
        let h11 = -x3 * y * (4.0 - 3.0 * x);
        let h20 = 0.5 * x2 * y3;
        let h21 = 0.5 * x3 * y2;
        lo + (hi - lo) * h01 + seg * (h10 / self.v0 + h11 / self.v1) + seg * seg * (h20 * self.c0 + h21 * self.c1)
    }
}

/// (|R'|, t''(s) = -(R'.R'') / |R'|^4) from the dot products of [`Speed::dots`].
#[inline(always)]
fn inverse_derivatives([g, p, _, _]: [f64; 4]) -> (f64, f64) {
    (g.sqrt(), -p / (g * g))
}

/// The results of a curvature profile (`geometry.profile`), each of its final size: the
/// stations' parameters, points, unit tangents and normals, curvature, capped radius and
/// speed, and the knots' points and arc lengths.
pub struct ProfileOut<'a> {
    pub t: &'a mut [f64],
    pub pts: &'a mut [f64],
    pub tan: &'a mut [f64],
    pub nrm: &'a mut [f64],
    pub kap: &'a mut [f64],
    pub rad: &'a mut [f64],
    pub spd: &'a mut [f64],
    pub knot_pts: &'a mut [f64],
    pub knot_s: &'a mut [f64],
}

/// `geometry.profile` on the table (edges, cum, total), written straight into `out`: m =
/// len(out.t) stations equally spaced in arc length (`ArcLength.equal_stations`: numpy's
/// linspace(0, 1, m) * total, the ends set to the domain's ends lo, hi), the frame at each
/// (`Taylor::frame`), and the knots' positions and arc lengths (`ArcLength._s` with the
/// rule (xs, ws), the ends 0 and total).
#[allow(clippy::too_many_arguments)]
pub fn profile_into(
    tay: &Taylor,
    edges: &[f64],
    cum: &[f64],
    total: f64,
    lo: f64,
    hi: f64,
    x: &[f64],
    w: &[f64],
    xs: &[f64],
    ws: &[f64],
    limit: f64,
    out: ProfileOut,
) {
    let m = out.t.len();
    // numpy's linspace(0, 1, m) * total: k * (1 / (m - 1)), the last one exactly 1
    let step = 1.0 / (m - 1) as f64;
    let mut ends = PieceEnds::default();
    for (k, tk) in out.t.iter_mut().enumerate() {
        let u = if k == m - 1 { 1.0 } else { k as f64 * step };
        let si = (u * total).clamp(0.0, total);
        *tk = t_of_s(tay, edges, cum, total, si, x, w, &mut ends);
    }
    out.t[0] = lo;
    out.t[m - 1] = hi;
    tay.frame(out.t, limit, out.pts, out.tan, out.nrm, out.kap, out.rad, out.spd);
    tay.evaluate(&tay.breaks, 0, f64::NEG_INFINITY, f64::INFINITY, out.knot_pts);
    let nb = out.knot_s.len();
    for (j, v) in out.knot_s.iter_mut().enumerate() {
        *v = s_of_t(tay, edges, cum, tay.breaks[j], xs, ws);
    }
    out.knot_s[0] = 0.0;
    out.knot_s[nb - 1] = total;
}

/// The radius limit of `geometry.default_radius_limit`: `factor` times the sampled extent
/// ([`Taylor::extent`], `per_span` samples per piece, at least 1), the extent at least the
/// smallest normal float as Python's `max(extent, tiny)` has it (a NaN extent stays NaN).
pub fn default_radius_limit(tay: &Taylor, factor: f64, per_span: usize) -> f64 {
    let extent = tay.extent(per_span.max(1));
    factor
        * if f64::MIN_POSITIVE > extent {
            f64::MIN_POSITIVE
        } else {
            extent
        }
}

/// The arc lengths of m >= 2 equally spaced stations and their fractions of `total`: numpy's
/// `arange(m) * (total / (m - 1))` with the last one `total`, and `s / total` (s itself
/// when the total is 0).
pub fn station_lengths(total: f64, s: &mut [f64], s_bar: &mut [f64]) {
    let m = s.len();
    let step = total / (m - 1) as f64;
    for (k, v) in s.iter_mut().enumerate() {
        *v = k as f64 * step;
    }
    s[m - 1] = total;
    for (q, &v) in s_bar.iter_mut().zip(s.iter()) {
        *q = if total > 0.0 { v / total } else { v };
    }
}
