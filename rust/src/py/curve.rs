//! Bindings of the curve kernels: `TaylorForm` ([`crate::taylor`], [`crate::arc`]), the fast
//! paths of construction and parameter checks, spans and basis functions ([`crate::basis`]),
//! and the banded Cholesky solve ([`crate::banded`]).

use super::{data, f64s};
use crate::{arc, banded, basis, taylor};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Two arrays of one length, one value per parameter each.
type Columns<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The columns of [`TaylorForm::space_rates`], one value per parameter each.
type SpaceColumns<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// The Taylor form of one curve, built once and evaluated many times.
#[pyclass(module = "fairspline._core", frozen)]
pub(super) struct TaylorForm {
    pub(super) inner: taylor::Taylor,
}

#[pymethods]
impl TaylorForm {
    #[new]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        control_points: PyReadonlyArray2<'_, f64>,
        degree: usize,
    ) -> PyResult<Self> {
        let k = f64s(&knots, "knots")?;
        let dim = control_points.shape()[1];
        if !(1..=3).contains(&dim) || degree > 15 {
            return Err(PyValueError::new_err(
                "control_points must have 1 to 3 columns and degree 0 to 15",
            ));
        }
        let cp = f64s(&control_points, "control_points")?;
        if k.len() != cp.len() / dim + degree + 1 {
            return Err(PyValueError::new_err(
                "knots must have len(control_points) + degree + 1 entries",
            ));
        }
        Ok(TaylorForm {
            inner: taylor::Taylor::new(k, cp, dim, degree),
        })
    }

    #[getter]
    fn degree(&self) -> usize {
        self.inner.degree
    }

    #[getter]
    fn breaks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.breaks)
    }

    /// Taylor coefficients, shape (pieces, degree + 1, d): R^(r)(breaks[i]+) / r!.
    #[getter]
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let t = &self.inner;
        let a = PyArray1::from_slice(py, &t.coef);
        a.reshape([t.pieces(), t.degree + 1, t.dim])
    }

    fn all_finite(&self) -> bool {
        self.inner.all_finite()
    }

    /// The nu-th derivative at t (clipped to [lo, hi] on the fly), shape (len(t), d).
    #[pyo3(signature = (t, nu, lo=f64::NEG_INFINITY, hi=f64::INFINITY))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        nu: usize,
        lo: f64,
        hi: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let tt = f64s(&t, "t")?;
        let d = self.inner.dim;
        let out = unsafe { PyArray2::<f64>::new(py, [tt.len(), d], false) };
        {
            let o = unsafe { out.as_slice_mut()? };
            py.allow_threads(|| self.inner.evaluate(tt, nu, lo, hi, o));
        }
        Ok(out)
    }

    /// Orders nu_min ... nu_max at t, shape (nu_max - nu_min + 1, len(t), d).
    #[pyo3(signature = (t, nu_max, nu_min=0, lo=f64::NEG_INFINITY, hi=f64::INFINITY))]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        nu_max: usize,
        nu_min: usize,
        lo: f64,
        hi: f64,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let tt = f64s(&t, "t")?;
        if nu_min > nu_max {
            return Err(PyValueError::new_err("nu_min must be <= nu_max"));
        }
        let d = self.inner.dim;
        let out = unsafe { PyArray3::<f64>::new(py, [nu_max - nu_min + 1, tt.len(), d], false) };
        {
            let o = unsafe { out.as_slice_mut()? };
            py.allow_threads(|| self.inner.derivatives(tt, nu_max, nu_min, lo, hi, o));
        }
        Ok(out)
    }

    /// Curvature (Eq. 9) at t, written straight into the result (no derivative arrays).
    #[pyo3(signature = (t, lo=f64::NEG_INFINITY, hi=f64::INFINITY))]
    fn curvature<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        lo: f64,
        hi: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tt = f64s(&t, "t")?;
        let out = unsafe { PyArray1::<f64>::new(py, [tt.len()], false) };
        {
            let o = unsafe { out.as_slice_mut()? };
            py.allow_threads(|| self.inner.curvature(tt, lo, hi, o));
        }
        Ok(out)
    }

    /// (kappa, kappa^2 tau) of a space curve at t, both written straight into the results:
    /// |R' x R''| / |R'|^3 and det(R', R'', R''') / |R'|^6 (NaN where R' = 0).
    #[pyo3(signature = (t, lo=f64::NEG_INFINITY, hi=f64::INFINITY))]
    fn kappa_torsion<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        lo: f64,
        hi: f64,
    ) -> PyResult<Columns<'py>> {
        if self.inner.dim != 3 {
            return Err(PyValueError::new_err(format!(
                "the Taylor form must have dimension 3 for kappa_torsion (a space curve); got dimension {}",
                self.inner.dim
            )));
        }
        let tt = f64s(&t, "t")?;
        let kap = unsafe { PyArray1::<f64>::new(py, [tt.len()], false) };
        let k2t = unsafe { PyArray1::<f64>::new(py, [tt.len()], false) };
        {
            let (k, q) = unsafe { (kap.as_slice_mut()?, k2t.as_slice_mut()?) };
            py.allow_threads(|| self.inner.kappa_torsion(tt, lo, hi, k, q));
        }
        Ok((kap, k2t))
    }

    /// (kappa, kappa^2 tau, dkappa/ds, dtau/ds) of a space curve at t, the rates NaN where
    /// kappa <= `zero` (the columns `space.space_profile` adds to the profile).
    #[pyo3(signature = (t, zero, lo=f64::NEG_INFINITY, hi=f64::INFINITY))]
    fn space_rates<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        zero: f64,
        lo: f64,
        hi: f64,
    ) -> PyResult<SpaceColumns<'py>> {
        if self.inner.dim != 3 {
            return Err(PyValueError::new_err(format!(
                "the Taylor form must have dimension 3 for space_rates (a space curve); got dimension {}",
                self.inner.dim
            )));
        }
        let tt = f64s(&t, "t")?;
        let m = tt.len();
        let (mut k, mut q, mut dk, mut dt) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        py.allow_threads(|| {
            self.inner
                .space_rates(tt, zero, lo, hi, [&mut k, &mut q, &mut dk, &mut dt])
        });
        Ok((
            PyArray1::from_vec(py, k),
            PyArray1::from_vec(py, q),
            PyArray1::from_vec(py, dk),
            PyArray1::from_vec(py, dt),
        ))
    }

    /// (points, tangents, normals, kappa, radius capped at `limit`, speed) at t: the stations
    /// of a curvature profile.
    #[allow(clippy::type_complexity)]
    fn frame<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        limit: f64,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let tt = f64s(&t, "t")?;
        let (m, d) = (tt.len(), self.inner.dim);
        let mut p = vec![0.0; m * d];
        let mut ta = vec![0.0; m * d];
        let mut no = vec![0.0; m * d];
        let mut k = vec![0.0; m];
        let mut r = vec![0.0; m];
        let mut s = vec![0.0; m];
        self.inner
            .frame(tt, limit, &mut p, &mut ta, &mut no, &mut k, &mut r, &mut s);
        let shape = [m, d];
        Ok((
            PyArray1::from_vec(py, p).reshape(shape)?,
            PyArray1::from_vec(py, ta).reshape(shape)?,
            PyArray1::from_vec(py, no).reshape(shape)?,
            PyArray1::from_vec(py, k),
            PyArray1::from_vec(py, r),
            PyArray1::from_vec(py, s),
        ))
    }

    /// Diagonal of the sampled curve's bounding box (`geometry.curve_extent`).
    fn extent(&self, per_span: usize) -> f64 {
        self.inner.extent(per_span.max(1))
    }

    fn speed<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tt = f64s(&t, "t")?;
        let v: Vec<f64> = tt.iter().map(|&x| self.inner.speed_at(x)).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// ∫_{a_i}^{b_i} |R'| dt for each interval with the rule (x, w) on [0, 1]; each interval must lie
    /// inside one polynomial piece (the piece of its midpoint is used for every node).
    fn gl_integrate<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray1<'py, f64>,
        b: PyReadonlyArray1<'py, f64>,
        x: PyReadonlyArray1<'py, f64>,
        w: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (a, b, x, w) = (f64s(&a, "a")?, f64s(&b, "b")?, f64s(&x, "x")?, f64s(&w, "w")?);
        if x.len() > 128 || x.len() != w.len() || a.len() != b.len() {
            return Err(PyValueError::new_err(
                "x and w must have one length <= 128, a and b one length",
            ));
        }
        let v: Vec<f64> = a
            .iter()
            .zip(b)
            .map(|(&p, &q)| arc::gl(&self.inner, p, q, x, w))
            .collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// The adaptive arc-length table: (rough total, edges, cumulative lengths).
    #[allow(
        clippy::too_many_arguments,
        clippy::type_complexity,
        reason = "a PyO3 method: its arguments and result are the Python signature's"
    )]
    fn arc_table<'py>(
        &self,
        py: Python<'py>,
        tol: f64,
        xh: PyReadonlyArray1<'py, f64>,
        wh: PyReadonlyArray1<'py, f64>,
        xl: PyReadonlyArray1<'py, f64>,
        wl: PyReadonlyArray1<'py, f64>,
        max_bisections: usize,
        max_pieces: usize,
    ) -> PyResult<(f64, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let (xh, wh, xl, wl) = (f64s(&xh, "xh")?, f64s(&wh, "wh")?, f64s(&xl, "xl")?, f64s(&wl, "wl")?);
        if xh.len() > 128 || xl.len() > 128 {
            return Err(PyValueError::new_err("Gauss rules must have at most 128 nodes"));
        }
        let (rough, e, c) =
            py.allow_threads(|| arc::build_table(&self.inner, tol, xh, wh, xl, wl, max_bisections, max_pieces));
        Ok((rough, PyArray1::from_vec(py, e), PyArray1::from_vec(py, c)))
    }

    /// s(t) for each t from the table (edges, cum).
    fn arc_s<'py>(
        &self,
        py: Python<'py>,
        edges: PyReadonlyArray1<'py, f64>,
        cum: PyReadonlyArray1<'py, f64>,
        t: PyReadonlyArray1<'py, f64>,
        x: PyReadonlyArray1<'py, f64>,
        w: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (e, c, t, x, w) = (
            f64s(&edges, "edges")?,
            f64s(&cum, "cum")?,
            f64s(&t, "t")?,
            f64s(&x, "x")?,
            f64s(&w, "w")?,
        );
        if x.len() > 128 || e.len() < 2 || c.len() != e.len() {
            return Err(PyValueError::new_err(
                "edges and cum must match (>= 2 entries), x at most 128 nodes",
            ));
        }
        let v: Vec<f64> = t.iter().map(|&ti| arc::s_of_t(&self.inner, e, c, ti, x, w)).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    /// t(s) for each s in [0, total] from the table (edges, cum): station placement.
    #[allow(clippy::too_many_arguments)]
    fn arc_t<'py>(
        &self,
        py: Python<'py>,
        edges: PyReadonlyArray1<'py, f64>,
        cum: PyReadonlyArray1<'py, f64>,
        total: f64,
        s: PyReadonlyArray1<'py, f64>,
        x: PyReadonlyArray1<'py, f64>,
        w: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (e, c, s, x, w) = (
            f64s(&edges, "edges")?,
            f64s(&cum, "cum")?,
            f64s(&s, "s")?,
            f64s(&x, "x")?,
            f64s(&w, "w")?,
        );
        if x.len() > 128 || e.len() < 2 || c.len() != e.len() {
            return Err(PyValueError::new_err(
                "edges and cum must match (>= 2 entries), x at most 128 nodes",
            ));
        }
        let v: Vec<f64> = py.allow_threads(|| {
            let mut ends = arc::PieceEnds::default();
            s.iter()
                .map(|&si| arc::t_of_s(&self.inner, e, c, total, si, x, w, &mut ends))
                .collect()
        });
        Ok(PyArray1::from_vec(py, v))
    }
}

/// True when every t is finite and inside [lo, hi] (one pass, no temporaries): the fast
/// path of parameter checking; on False the caller runs the full check for its message.
#[pyfunction]
pub(super) fn params_ok(t: PyReadonlyArray1<'_, f64>, lo: f64, hi: f64) -> PyResult<bool> {
    let t = f64s(&t, "t")?;
    Ok(t.iter().all(|&x| x.is_finite() && x >= lo && x <= hi))
}

/// True when (knots, control points, degree) is a valid curve (`BSpline.__post_init__`'s
/// rules: dimension 2 or 3, at least degree + 1 finite points, finite non-decreasing knots of
/// the right count, a non-empty domain, no knot repeated more than degree + 1 times).  The
/// fast path of construction; on False the caller runs the full checks for their message.
#[pyfunction]
#[allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(k[p] < k[n])`: an empty domain fails, and so would NaN, whatever the checks above let through"
)]
pub(super) fn curve_ok(
    knots: PyReadonlyArray1<'_, f64>,
    control_points: PyReadonlyArray2<'_, f64>,
    degree: i64,
) -> bool {
    let (Ok(k), Ok(cp)) = (knots.as_slice(), control_points.as_slice()) else {
        return false;
    };
    let (n, dim) = (control_points.shape()[0], control_points.shape()[1]);
    if degree < 1 || !(dim == 2 || dim == 3) || (n as i64) < degree + 1 {
        return false;
    }
    let p = degree as usize;
    if k.len() != n + p + 1 || !cp.iter().all(|v| v.is_finite()) || !k.iter().all(|v| v.is_finite()) {
        return false;
    }
    if !(k[p] < k[n]) {
        return false;
    }
    let mut run = 1usize;
    for j in 1..k.len() {
        if k[j] < k[j - 1] {
            return false;
        }
        run = if k[j] == k[j - 1] { run + 1 } else { 1 };
        if run > p + 1 {
            return false;
        }
    }
    true
}

/// Span indices (`_numeric.find_spans`).
#[pyfunction]
pub(super) fn find_spans<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    n_coef: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<isize>>> {
    let k = f64s(&knots, "knots")?;
    let t = f64s(&t, "t")?;
    if k.len() < n_coef + 1 || n_coef <= degree {
        return Err(PyValueError::new_err(
            "knots must have more than n_coef entries and n_coef > degree",
        ));
    }
    let b = basis::span_bounds(k, degree, n_coef);
    let v: Vec<isize> = t.iter().map(|&x| basis::find_span(k, b, x) as isize).collect();
    Ok(PyArray1::from_vec(py, v))
}

fn check_spans(k: &[f64], degree: usize, span: &[isize]) -> PyResult<()> {
    if span
        .iter()
        .any(|&s| s < degree as isize || s as usize + degree + 1 > k.len())
    {
        return Err(PyValueError::new_err(
            "span must lie in degree ... len(knots) - degree - 1",
        ));
    }
    Ok(())
}

/// Basis functions and derivatives (`_numeric.basis_function_derivatives`), (n_ders + 1, m, degree + 1).
#[pyfunction]
pub(super) fn basis_function_derivatives<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    span: PyReadonlyArray1<'py, isize>,
    t: PyReadonlyArray1<'py, f64>,
    n_ders: usize,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let k = f64s(&knots, "knots")?;
    let t = f64s(&t, "t")?;
    let sp = data(&span, || "span must be contiguous".into())?;
    if degree == 0 || degree > 15 || n_ders > 30 || sp.len() != t.len() {
        return Err(PyValueError::new_err(
            "degree must be 1 to 15, n_ders <= 30, len(span) == len(t)",
        ));
    }
    check_spans(k, degree, sp)?;
    let (m, w) = (t.len(), degree + 1);
    let out = unsafe { PyArray3::<f64>::new(py, [n_ders + 1, m, w], false) };
    {
        let o = unsafe { out.as_slice_mut()? };
        let mut buf = vec![0.0; (n_ders + 1) * w];
        for (i, (&s, &x)) in sp.iter().zip(t).enumerate() {
            basis::basis_derivatives(k, degree, s as usize, x, n_ders, &mut buf);
            for d in 0..=n_ders {
                o[(d * m + i) * w..(d * m + i + 1) * w].copy_from_slice(&buf[d * w..(d + 1) * w]);
            }
        }
    }
    Ok(out)
}

/// sum_i N_{i,p}(t) c_i by the triangular scheme (`_numeric.evaluate_spline`).
#[pyfunction]
pub(super) fn evaluate_spline<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    coefficients: PyReadonlyArray2<'py, f64>,
    degree: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let k = f64s(&knots, "knots")?;
    let t = f64s(&t, "t")?;
    let dim = coefficients.shape()[1];
    let c = data(&coefficients, || "coefficients must be contiguous".into())?;
    if dim == 0 || degree > 15 || k.len() != c.len() / dim + degree + 1 {
        return Err(PyValueError::new_err(
            "knots must have len(coefficients) + degree + 1 entries",
        ));
    }
    let out = unsafe { PyArray2::<f64>::new(py, [t.len(), dim], false) };
    {
        let o = unsafe { out.as_slice_mut()? };
        py.allow_threads(|| basis::evaluate_deboor(k, c, dim, degree, t, o));
    }
    Ok(out)
}

/// Banded Cholesky solve (lower form, as scipy's `solveh_banded(lower=True)`):
/// returns (x, rank, condition lower bound, positive definite).
#[pyfunction]
pub(super) fn cholesky_banded_solve<'py>(
    py: Python<'py>,
    ab: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    rtol: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, usize, f64, bool)> {
    let (rows, n) = (ab.shape()[0], ab.shape()[1]);
    let nrhs = b.shape()[1];
    if b.shape()[0] != n || rows == 0 {
        return Err(PyValueError::new_err("b must have one row per column of ab"));
    }
    let mut l = data(&ab, || "ab must be contiguous".into())?.to_vec();
    let mut x = data(&b, || "b must be contiguous".into())?.to_vec();
    let f = banded::cholesky(&mut l, n, rows - 1, rtol);
    if f.ok {
        banded::cholesky_solve(&l, n, rows - 1, &mut x, nrhs);
    } else {
        x.iter_mut().for_each(|v| *v = f64::NAN);
    }
    let arr = PyArray1::from_vec(py, x).reshape([n, nrhs])?;
    Ok((arr, f.rank, f.cond, f.ok))
}

#[pyfunction]
pub(super) fn taylor_piece_range(form: PyRef<'_, TaylorForm>) -> (f64, f64) {
    let br = &form.inner.breaks;
    let shortest = br.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    (shortest, br[br.len() - 1] - br[0])
}
