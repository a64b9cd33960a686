//! Span search and B-spline basis functions (Piegl & Tiller A2.1–A2.3), one parameter at a time:
//! the one home of the basis recursions.  [`triangle`] and [`basis_derivatives`] serve single
//! evaluations; [`Workspace`] and [`find_span_from`] evaluate the rows of a large system (in
//! increasing parameter order) with the same operations, without per-row buffers.
//!
//! Each function mirrors the numpy reference in `fairspline/_numeric.py` operation for
//! operation (same sums in the same order), so both backends agree to the last bits.

/// First and last knot span of positive length in the domain (`_numeric.span_bounds`).
pub fn span_bounds(knots: &[f64], degree: usize, n_coef: usize) -> (usize, usize) {
    let mut last = n_coef - 1;
    while knots[last] == knots[last + 1] && last > degree {
        last -= 1;
    }
    let mut first = degree;
    while knots[first] == knots[first + 1] && first < last {
        first += 1;
    }
    (first, last)
}

/// Number of entries `<= x` in a sorted slice (numpy's `searchsorted(side="right")`).
#[inline]
pub fn search_right(sorted: &[f64], x: f64) -> usize {
    if x.is_nan() {
        return sorted.len(); // numpy sorts NaN last
    }
    sorted.partition_point(|&v| v <= x)
}

/// Span index `s` with `knots[s] <= t < knots[s + 1]`, clipped to `bounds`.
#[inline]
pub fn find_span(knots: &[f64], bounds: (usize, usize), t: f64) -> usize {
    let s = search_right(knots, t) as isize - 1;
    (s.max(bounds.0 as isize) as usize).min(bounds.1)
}

/// Basis functions of every degree 0..=p at `t` on `span` (`_numeric.basis_triangle`).
///
/// `out[q * (p + 1) + r]` is N_{span - q + r, q}(t); `dif`, when given, receives the
/// denominators `dif[q * (p + 1) + r]` (r < q) that the derivatives need.
pub fn triangle(knots: &[f64], p: usize, span: usize, t: f64, out: &mut [f64], mut dif: Option<&mut [f64]>) {
    let w = p + 1;
    out[..w * w].iter_mut().for_each(|v| *v = 0.0);
    if let Some(d) = dif.as_deref_mut() {
        d[..w * w].iter_mut().for_each(|v| *v = 0.0);
    }
    let (mut left, mut right, mut temp) = ([0.0f64; 32], [0.0f64; 32], [0.0f64; 32]);
    triangle_into(knots, p, span, t, out, dif, &mut left, &mut right, &mut temp);
}

/// The recursion of [`triangle`] (Piegl & Tiller A2.2 for every degree) on the caller's
/// buffers: writes the entries r <= q of each row q (and the denominators r < q), reads no
/// other, so `out` and `dif` need no clearing.
#[inline(always)]
#[allow(
    clippy::too_many_arguments,
    reason = "the knots, the point, the outputs and the three work rows of one recursion"
)]
fn triangle_into(
    knots: &[f64],
    p: usize,
    span: usize,
    t: f64,
    out: &mut [f64],
    mut dif: Option<&mut [f64]>,
    left: &mut [f64],
    right: &mut [f64],
    temp: &mut [f64],
) {
    let w = p + 1;
    out[0] = 1.0;
    for j in 1..=p {
        left[j - 1] = t - knots[span + 1 - j];
        right[j - 1] = knots[span + j] - t;
    }
    for q in 1..=p {
        for r in 0..q {
            let den = right[r] + left[q - 1 - r];
            if let Some(d) = dif.as_deref_mut() {
                d[q * w + r] = den;
            }
            temp[r] = out[(q - 1) * w + r] / den;
        }
        for r in 0..q {
            out[q * w + r] = right[r] * temp[r];
        }
        out[q * w + q] = 0.0;
        for r in 0..q {
            out[q * w + r + 1] += left[q - 1 - r] * temp[r];
        }
    }
}

/// The derivative recursion of Piegl & Tiller A2.3 on a triangle and its denominators: for
/// each basis function r = 0 ... p and each order k = 1 ... n, `emit(k, r, d)` with d the
/// k-th derivative before its factor p! / (p - k)!.  `a` holds the two rows of coefficients,
/// `half` apart.
#[inline(always)]
fn derivative_sums(
    tri: &[f64],
    dif: &[f64],
    p: usize,
    n: usize,
    a: &mut [f64],
    half: usize,
    mut emit: impl FnMut(usize, usize, f64),
) {
    let w = p + 1;
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, half);
        a[0] = 1.0;
        for k in 1..=n {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if rk >= 0 {
                let rk = rk as usize;
                a[s2] = a[s1] / dif[(pk + 1) * w + rk];
                d += a[s2] * tri[pk * w + rk];
            }
            let j1: isize = if rk >= -1 { 1 } else { -rk };
            let j2: isize = if r as isize - 1 <= pk as isize {
                k as isize - 1
            } else {
                p as isize - r as isize
            };
            let mut j = j1;
            while j <= j2 {
                let ju = j as usize;
                let col = (rk + j) as usize;
                a[s2 + ju] = (a[s1 + ju] - a[s1 + ju - 1]) / dif[(pk + 1) * w + col];
                d += a[s2 + ju] * tri[pk * w + col];
                j += 1;
            }
            if r <= pk {
                a[s2 + k] = -a[s1 + k - 1] / dif[(pk + 1) * w + r];
                d += a[s2 + k] * tri[pk * w + r];
            }
            emit(k, r, d);
            std::mem::swap(&mut s1, &mut s2);
        }
    }
}

/// Non-zero basis functions and derivatives of orders 0..=n_ders at `t`
/// (`_numeric.basis_function_derivatives`): `out[k * (p + 1) + r]`.
pub fn basis_derivatives(knots: &[f64], p: usize, span: usize, t: f64, n_ders: usize, out: &mut [f64]) {
    let w = p + 1;
    let n = n_ders.min(p);
    let mut tri = [0.0f64; 1024];
    let mut dif = [0.0f64; 1024];
    triangle(knots, p, span, t, &mut tri, Some(&mut dif));
    out[..(n_ders + 1) * w].iter_mut().for_each(|v| *v = 0.0);
    out[..w].copy_from_slice(&tri[p * w..p * w + w]);
    let mut a = [0.0f64; 64];
    derivative_sums(&tri, &dif, p, n, &mut a, 32, |k, r, d| out[k * w + r] = d);
    let mut factor = p as f64;
    for k in 1..=n {
        for r in 0..w {
            out[k * w + r] *= factor;
        }
        factor *= (p - k) as f64;
    }
}

/// Buffers for one basis-function derivative at a time ([`Workspace::derivative`]), allocated
/// once for a whole system of rows rather than per row, and never cleared: the recursions
/// read only what they have written.
pub struct Workspace {
    tri: Vec<f64>,
    dif: Vec<f64>,
    a: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    temp: Vec<f64>,
}

impl Workspace {
    /// Buffers for degree `p`.
    pub fn new(p: usize) -> Workspace {
        let w = p + 1;
        let z = |n: usize| vec![0.0; n];
        Workspace {
            tri: z(w * w),
            dif: z(w * w),
            a: z(2 * w),
            left: z(w),
            right: z(w),
            temp: z(w),
        }
    }

    /// The nu-th derivatives (nu <= p) of the p + 1 basis functions non-zero on `span` at t,
    /// into `out`: [`basis_derivatives`]' row nu, by the same recursions in the same order,
    /// for the one order a row of a system needs.  `p` is the degree of [`Workspace::new`]
    /// (a constant at the call site lets the loops unroll).
    #[inline(always)]
    pub fn derivative(&mut self, knots: &[f64], p: usize, span: usize, t: f64, nu: usize, out: &mut [f64]) {
        let w = p + 1;
        let dif = if nu > 0 { Some(&mut self.dif[..]) } else { None };
        triangle_into(
            knots,
            p,
            span,
            t,
            &mut self.tri,
            dif,
            &mut self.left,
            &mut self.right,
            &mut self.temp,
        );
        let (tri, dif) = (&self.tri, &self.dif);
        if nu == 0 {
            out.copy_from_slice(&tri[p * w..p * w + w]);
            return;
        }
        derivative_sums(tri, dif, p, nu, &mut self.a, w, |k, r, d| {
            if k == nu {
                out[r] = d;
            }
        });
        let mut factor = p as f64;
        for k in 1..nu {
            factor *= (p - k) as f64;
        }
        for v in out.iter_mut() {
            *v *= factor;
        }
    }
}

/// [`find_span`] for parameters in increasing order: the search starts at the previous
/// answer (`hint`, the count of knots <= the previous parameter) and gallops forward, so a
/// million rows do not pay a million binary searches over the whole knot vector.  The same
/// count, hence the same span, as the plain search.
pub fn find_span_from(knots: &[f64], bounds: (usize, usize), t: f64, hint: &mut usize) -> usize {
    let h = *hint;
    let n = knots.len();
    // the usual next row: one knot further (a parameter at each knot), or in the same span
    let count = if h >= 1 && h < n && knots[h - 1] <= t && knots[h] > t {
        h
    } else if h >= 1 && h + 1 < n && knots[h] <= t && knots[h + 1] > t {
        h + 1
    } else if t.is_nan() || h == 0 || h > n || knots[h - 1] > t {
        knots.partition_point(|&v| v <= t)
    } else {
        // knots[..h] are all <= t: find the end of the run of knots <= t after h
        let mut step = 1usize;
        let mut lo = h;
        while lo + step <= n && knots[lo + step - 1] <= t {
            lo += step;
            step *= 2;
        }
        let hi = (lo + step).min(n);
        lo + knots[lo..hi].partition_point(|&v| v <= t)
    };
    *hint = count;
    let s = count as isize - 1;
    (s.max(bounds.0 as isize) as usize).min(bounds.1)
}

/// sum_i N_{i,p}(t) c_i by the triangular scheme (`_numeric.evaluate_spline`), `dim` coordinates.
pub fn evaluate_deboor(knots: &[f64], cp: &[f64], dim: usize, p: usize, t: &[f64], out: &mut [f64]) {
    let n_coef = cp.len() / dim;
    let bounds = span_bounds(knots, p, n_coef);
    let w = p + 1;
    let mut tri = vec![0.0f64; w * w];
    for (m, &x) in t.iter().enumerate() {
        let s = find_span(knots, bounds, x);
        triangle(knots, p, s, x, &mut tri, None);
        for k in 0..dim {
            // einsum("ij,ij->i") sums the degree + 1 products in order
            let mut acc = 0.0;
            for r in 0..w {
                acc += tri[p * w + r] * cp[(s - p + r) * dim + k];
            }
            out[m * dim + k] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clamped quintic knots on [0, 3] with uneven interior spacing and one double knot.
    const KNOTS5: [f64; 16] = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 1.1, 1.1, 2.5, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0,
    ];

    #[test]
    fn basis_is_a_partition_of_unity_with_derivatives_summing_to_zero() {
        let p = 5;
        let w = p + 1;
        let bounds = span_bounds(&KNOTS5, p, KNOTS5.len() - p - 1);
        assert_eq!(bounds, (5, 9)); // [knots[5], knots[10]] = [0, 3]: the domain's spans
        for i in 0..=60 {
            let t = 3.0 * i as f64 / 60.0;
            let s = find_span(&KNOTS5, bounds, t);
            assert!(KNOTS5[s] <= t && (t < KNOTS5[s + 1] || s == bounds.1), "t {t} span {s}");
            let mut out = [0.0; 4 * 6];
            basis_derivatives(&KNOTS5, p, s, t, 3, &mut out);
            assert!(out[..w].iter().all(|&v| v >= 0.0), "t {t}: {:?}", &out[..w]);
            let sum: f64 = out[..w].iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "t {t}: sum {sum}");
            for k in 1..=3 {
                let row = &out[k * w..(k + 1) * w];
                let size = row.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let sum: f64 = row.iter().sum();
                assert!(
                    size > 0.0 && sum.abs() < 1e-12 * size,
                    "t {t} order {k}: sum {sum} of {size}"
                );
            }
        }
    }

    #[test]
    fn bezier_knots_give_the_bernstein_polynomials_and_their_derivatives() {
        // knots [0^4, 1^4]: N_i = C(3, i) t^i (1 - t)^(3 - i)
        let knots = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0];
        let bounds = span_bounds(&knots, 3, 4);
        for &t in &[0.0, 0.1, 0.25, 0.5, 0.8, 1.0] {
            let s = find_span(&knots, bounds, t);
            assert_eq!(s, 3);
            let mut out = [0.0; 3 * 4];
            basis_derivatives(&knots, 3, s, t, 2, &mut out);
            let u = 1.0 - t;
            #[rustfmt::skip]
            let want = [
                u * u * u, 3.0 * t * u * u, 3.0 * t * t * u, t * t * t,
                -3.0 * u * u, 3.0 * u * (1.0 - 3.0 * t), 6.0 * t - 9.0 * t * t, 3.0 * t * t,
                6.0 * u, 18.0 * t - 12.0, 6.0 - 18.0 * t, 6.0 * t,
            ];
            for (j, (&g, &e)) in out.iter().zip(&want).enumerate() {
                assert!((g - e).abs() < 1e-13, "t {t} entry {j}: {g} vs {e}");
            }
            // the triangle's top row is the same basis, and de Boor sums it against the points
            let mut tri = [0.0; 16];
            triangle(&knots, 3, s, t, &mut tri, None);
            assert_eq!(&tri[12..16], &out[..4]);
            let cp = [0.0, 1.0, 3.0, -2.0];
            let mut r = [0.0];
            evaluate_deboor(&knots, &cp, 1, 3, &[t], &mut r);
            let e = 3.0 * t * u * u + 9.0 * t * t * u - 2.0 * t * t * t;
            assert!((r[0] - e).abs() < 1e-14, "t {t}: {} vs {e}", r[0]);
        }
    }

    #[test]
    fn the_workspace_gives_the_rows_of_basis_derivatives_bit_for_bit() {
        let p = 5;
        let w = p + 1;
        let bounds = span_bounds(&KNOTS5, p, KNOTS5.len() - p - 1);
        let mut ws = Workspace::new(p);
        let (mut hint, mut all, mut one) = (0usize, [0.0; 6 * 6], [0.0; 6]);
        for i in 0..=45 {
            let t = 3.0 * i as f64 / 45.0;
            let s = find_span_from(&KNOTS5, bounds, t, &mut hint);
            assert_eq!(s, find_span(&KNOTS5, bounds, t), "t {t}");
            basis_derivatives(&KNOTS5, p, s, t, p, &mut all);
            for nu in 0..=p {
                ws.derivative(&KNOTS5, p, s, t, nu, &mut one);
                let want: Vec<u64> = all[nu * w..(nu + 1) * w].iter().map(|v| v.to_bits()).collect();
                let got: Vec<u64> = one.iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, want, "t {t} order {nu}");
            }
        }
    }
}
