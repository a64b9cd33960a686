//! `fairspline._core`: the compiled backend of fairspline.
//!
//! Module layout (each mirrors a numpy reference in the Python package):
//! - [`basis`]: span search and basis functions (`_numeric.py`);
//! - [`taylor`]: the piecewise Taylor form, evaluation, derivatives, curvature, speed
//!   (`_numeric.PiecewisePolynomial`, `geometry`);
//! - [`arc`]: arc-length tables and station placement (`geometry.ArcLength`);
//! - [`banded`]: banded Cholesky with rank and condition figures;
//! - [`fair`]: the fairing linearization (`_fair_model.py`, `_fair_step.py`): one call per trial
//!   evaluation, one per iteration for residuals, Jacobian and band assembly, and the banded LU
//!   of the bordered KKT step;
//! - [`interp`]: point checks, chord/centripetal parameters and the natural-end interpolation
//!   solves (`generation.py`, `_solve.py`).
//!
//! Nothing here validates user input beyond shapes: the Python entry points have done that.

pub mod arc;
pub mod banded;
pub mod basis;
pub mod fair;
pub mod interp;
pub mod taylor;

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn slice<'a>(a: &'a PyReadonlyArray1<'a, f64>, name: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))
}

/// The Taylor form of one curve, built once and evaluated many times.
#[pyclass(module = "fairspline._core", frozen)]
struct TaylorForm {
    inner: taylor::Taylor,
}

#[pymethods]
impl TaylorForm {
    #[new]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        control_points: PyReadonlyArray2<'_, f64>,
        degree: usize,
    ) -> PyResult<Self> {
        let k = slice(&knots, "knots")?;
        let dim = control_points.shape()[1];
        if !(1..=3).contains(&dim) || degree > 15 {
            return Err(PyValueError::new_err(
                "control_points must have 1 to 3 columns and degree 0 to 15",
            ));
        }
        let cp = control_points
            .as_slice()
            .map_err(|_| PyValueError::new_err("control_points must be a contiguous float64 array"))?;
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
        let tt = slice(&t, "t")?;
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
        let tt = slice(&t, "t")?;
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
        let tt = slice(&t, "t")?;
        let out = unsafe { PyArray1::<f64>::new(py, [tt.len()], false) };
        {
            let o = unsafe { out.as_slice_mut()? };
            py.allow_threads(|| self.inner.curvature(tt, lo, hi, o));
        }
        Ok(out)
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
        let tt = slice(&t, "t")?;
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
        let tt = slice(&t, "t")?;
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
        let (a, b, x, w) = (slice(&a, "a")?, slice(&b, "b")?, slice(&x, "x")?, slice(&w, "w")?);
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
        let (xh, wh, xl, wl) = (
            slice(&xh, "xh")?,
            slice(&wh, "wh")?,
            slice(&xl, "xl")?,
            slice(&wl, "wl")?,
        );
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
            slice(&edges, "edges")?,
            slice(&cum, "cum")?,
            slice(&t, "t")?,
            slice(&x, "x")?,
            slice(&w, "w")?,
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
            slice(&edges, "edges")?,
            slice(&cum, "cum")?,
            slice(&s, "s")?,
            slice(&x, "x")?,
            slice(&w, "w")?,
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
fn params_ok(t: PyReadonlyArray1<'_, f64>, lo: f64, hi: f64) -> PyResult<bool> {
    let t = slice(&t, "t")?;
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
fn curve_ok(knots: PyReadonlyArray1<'_, f64>, control_points: PyReadonlyArray2<'_, f64>, degree: i64) -> bool {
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
fn find_spans<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    n_coef: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<isize>>> {
    let k = slice(&knots, "knots")?;
    let t = slice(&t, "t")?;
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
fn basis_function_derivatives<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    span: PyReadonlyArray1<'py, isize>,
    t: PyReadonlyArray1<'py, f64>,
    n_ders: usize,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let k = slice(&knots, "knots")?;
    let t = slice(&t, "t")?;
    let sp = span
        .as_slice()
        .map_err(|_| PyValueError::new_err("span must be contiguous"))?;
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
fn evaluate_spline<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    coefficients: PyReadonlyArray2<'py, f64>,
    degree: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let k = slice(&knots, "knots")?;
    let t = slice(&t, "t")?;
    let dim = coefficients.shape()[1];
    let c = coefficients
        .as_slice()
        .map_err(|_| PyValueError::new_err("coefficients must be contiguous"))?;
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
fn cholesky_banded_solve<'py>(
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
    let mut l = ab
        .as_slice()
        .map_err(|_| PyValueError::new_err("ab must be contiguous"))?
        .to_vec();
    let mut x = b
        .as_slice()
        .map_err(|_| PyValueError::new_err("b must be contiguous"))?
        .to_vec();
    let f = banded::cholesky(&mut l, n, rows - 1, rtol);
    if f.ok {
        banded::cholesky_solve(&l, n, rows - 1, &mut x, nrhs);
    } else {
        x.iter_mut().for_each(|v| *v = f64::NAN);
    }
    let arr = PyArray1::from_vec(py, x).reshape([n, nrhs])?;
    Ok((arr, f.rank, f.cond, f.ok))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<TaylorForm>()?;
    m.add_function(wrap_pyfunction!(params_ok, m)?)?;
    m.add_function(wrap_pyfunction!(curve_ok, m)?)?;
    m.add_function(wrap_pyfunction!(find_spans, m)?)?;
    m.add_function(wrap_pyfunction!(basis_function_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_spline, m)?)?;
    m.add_function(wrap_pyfunction!(cholesky_banded_solve, m)?)?;
    m.add_class::<fair::FairKernel>()?;
    m.add_class::<fair::FairState>()?;
    m.add_class::<fair::FairStep>()?;
    register_interp(m)?;
    Ok(())
}

// ---------------------------------------------------------------------------- interpolation

fn points_slice<'a>(a: &'a PyReadonlyArray2<'a, f64>, name: &str) -> PyResult<(&'a [f64], usize)> {
    let d = a.shape()[1];
    let s = a
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name} must be a contiguous float64 array")))?;
    if d == 0 || a.shape()[0] == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} must have at least one row and one column"
        )));
    }
    Ok((s, d))
}

/// (first non-finite row, first i with P[i] == P[i+1], min and max squared chord, largest side
/// of the bounding box) of the points (`interp::scan_points`); rows are -1 when there is none.
#[pyfunction]
#[pyo3(signature = (points, closed=false))]
fn scan_points(points: PyReadonlyArray2<'_, f64>, closed: bool) -> PyResult<(isize, isize, f64, f64, f64)> {
    let (p, d) = points_slice(&points, "points")?;
    Ok(interp::scan_points(p, d, closed))
}

/// `scan_points` and the chord-length (centripetal: square roots of the chords) parameters
/// from the same pass (`interp::scan_points_with_parameters`): (bad, repeat, lo, hi, extent, t);
/// t is complete only when no row is non-finite.
#[allow(clippy::type_complexity)]
#[pyfunction]
#[pyo3(signature = (points, closed=false, centripetal=false))]
fn scan_points_with_parameters<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
    centripetal: bool,
) -> PyResult<(isize, isize, f64, f64, f64, Bound<'py, PyArray1<f64>>)> {
    let (p, d) = points_slice(&points, "points")?;
    let ((bad, repeat, lo, hi, extent), t) =
        py.allow_threads(|| interp::scan_points_with_parameters(p, d, closed, centripetal));
    Ok((bad, repeat, lo, hi, extent, PyArray1::from_vec(py, t)))
}

/// Cumulative chord-length parameters (centripetal: square roots of the chords), closed: with
/// the closing chord (`generation.parameters`).
#[pyfunction]
#[pyo3(signature = (points, closed=false, centripetal=false))]
fn chord_parameters<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
    centripetal: bool,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (p, d) = points_slice(&points, "points")?;
    let t = py.allow_threads(|| interp::chord_parameters(p, d, closed, centripetal));
    Ok(PyArray1::from_vec(py, t))
}

/// Control points (m + 4, d) of the natural-end interpolant on uniform knots (`_solve.natural_uniform`).
#[pyfunction]
fn natural_uniform<'py>(py: Python<'py>, points: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (p, d) = points_slice(&points, "points")?;
    let m = p.len() / d;
    if m < 2 {
        return Err(PyValueError::new_err("points must have at least 2 rows"));
    }
    let q = py.allow_threads(|| interp::natural_uniform(p, d));
    PyArray1::from_vec(py, q).reshape([m + 4, d])
}

/// A square system of constraint rows, sorted by parameter, solved banded
/// (`interp::square_band`): None when a row is zero or the band is wider than `max_width`,
/// else (x, equilibrated general band (kl + ku + 1, n), kl, ku, U's diagonal, info), where
/// `solve` gives x (n, d), U's diagonal and info, and no band (0 rows); without it, the
/// band alone (x of 0 rows).
#[allow(
    clippy::type_complexity,
    clippy::too_many_arguments,
    reason = "a PyO3 function: its arguments and result are the Python signature's"
)]
#[pyfunction]
fn square_band_solve<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    params: PyReadonlyArray1<'py, f64>,
    orders: PyReadonlyArray1<'py, i64>,
    values: PyReadonlyArray2<'py, f64>,
    max_width: usize,
    solve: bool,
) -> PyResult<
    Option<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        usize,
        usize,
        Bound<'py, PyArray1<f64>>,
        usize,
    )>,
> {
    let k = slice(&knots, "knots")?;
    let t = slice(&params, "params")?;
    let o = orders
        .as_slice()
        .map_err(|_| PyValueError::new_err("orders must be a contiguous int64 array"))?;
    let (v, d) = points_slice(&values, "values")?;
    let n = t.len();
    if degree == 0 || degree > 15 || k.len() != n + degree + 1 || o.len() != n || v.len() != n * d {
        return Err(PyValueError::new_err(
            "the system must be square: len(knots) == len(params) + degree + 1, one order and value row per param",
        ));
    }
    let Some(res) = py.allow_threads(|| interp::square_band(k, degree, t, o, v, d, max_width, solve)) else {
        return Ok(None);
    };
    let (h, nx) = (if solve { 0 } else { res.kl + res.ku + 1 }, if solve { n } else { 0 });
    let x = PyArray1::from_vec(py, res.x).reshape([nx, d])?;
    let ab = PyArray1::from_vec(py, res.ab).reshape([h, n])?;
    Ok(Some((
        x,
        ab,
        res.kl,
        res.ku,
        PyArray1::from_vec(py, res.udiag),
        res.info,
    )))
}

/// The natural-end interpolant on the clamped quintic knots at the parameters t (m,) of the
/// points (m, d) (`interp::natural_band`, `_solve.natural_banded`): None when the general
/// path must take over, else (control points (m + 4, d), kl, ku, min |pivot|, max |pivot|,
/// info).
#[allow(clippy::type_complexity)]
#[pyfunction]
fn natural_band_solve<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    params: PyReadonlyArray1<'py, f64>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, usize, usize, f64, f64, usize)>> {
    let k = slice(&knots, "knots")?;
    let t = slice(&params, "params")?;
    let (p, d) = points_slice(&points, "points")?;
    let m = t.len();
    if m < 2 || k.len() != m + 10 || p.len() != m * d {
        return Err(PyValueError::new_err(
            "knots must have len(params) + 10 entries and points one row per param (at least 2)",
        ));
    }
    let Some(res) = py.allow_threads(|| interp::natural_band(k, t, p, d)) else {
        return Ok(None);
    };
    let x = PyArray1::from_vec(py, res.x).reshape([m + 4, d])?;
    Ok(Some((x, res.kl, res.ku, res.pivot_min, res.pivot_max, res.info)))
}

// ---------------------------------------------------------------------------- profile, small calls

/// (shortest piece, domain length) of the Taylor form: `BSpline._pp`'s test of whether the
/// form is used, without building the breaks array.
#[pyfunction]
fn taylor_piece_range(form: PyRef<'_, TaylorForm>) -> (f64, f64) {
    let br = &form.inner.breaks;
    let shortest = br.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    (shortest, br[br.len() - 1] - br[0])
}

/// The nine result arrays of a profile (t; points, tangents, normals (m, d); kappa, radius,
/// speed; knot points (nb, d), knot s), fresh and uninitialized: `arc::profile_into` writes
/// every entry.
struct ProfileArrays<'py> {
    t: Bound<'py, PyArray1<f64>>,
    pts: Bound<'py, PyArray2<f64>>,
    tan: Bound<'py, PyArray2<f64>>,
    nrm: Bound<'py, PyArray2<f64>>,
    kap: Bound<'py, PyArray1<f64>>,
    rad: Bound<'py, PyArray1<f64>>,
    spd: Bound<'py, PyArray1<f64>>,
    kpts: Bound<'py, PyArray2<f64>>,
    ks: Bound<'py, PyArray1<f64>>,
}

impl<'py> ProfileArrays<'py> {
    fn new(py: Python<'py>, m: usize, d: usize, nb: usize) -> Self {
        unsafe {
            ProfileArrays {
                t: PyArray1::new(py, [m], false),
                pts: PyArray2::new(py, [m, d], false),
                tan: PyArray2::new(py, [m, d], false),
                nrm: PyArray2::new(py, [m, d], false),
                kap: PyArray1::new(py, [m], false),
                rad: PyArray1::new(py, [m], false),
                spd: PyArray1::new(py, [m], false),
                kpts: PyArray2::new(py, [nb, d], false),
                ks: PyArray1::new(py, [nb], false),
            }
        }
    }

    /// Views for `arc::profile_into`: the arrays are fresh and only this call holds them.
    fn out(&self) -> PyResult<arc::ProfileOut<'_>> {
        unsafe {
            Ok(arc::ProfileOut {
                t: self.t.as_slice_mut()?,
                pts: self.pts.as_slice_mut()?,
                tan: self.tan.as_slice_mut()?,
                nrm: self.nrm.as_slice_mut()?,
                kap: self.kap.as_slice_mut()?,
                rad: self.rad.as_slice_mut()?,
                spd: self.spd.as_slice_mut()?,
                knot_pts: self.kpts.as_slice_mut()?,
                knot_s: self.ks.as_slice_mut()?,
            })
        }
    }
}

/// The stations of `geometry.profile` in one call, written straight into the results (no
/// temporaries of the stations' size): m stations equally spaced in arc length
/// (`ArcLength.equal_stations` from the table (edges, cum, total), its ends set to the domain
/// ends lo, hi), the frame at each (`TaylorForm.frame`), and the knots' positions and arc
/// lengths (`ArcLength._s`, the rule (xs, ws)).  Returns (t, points, tangents, normals,
/// kappa, radius, speed, knot points, knot s).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
#[pyfunction]
fn profile_stations<'py>(
    py: Python<'py>,
    form: PyRef<'py, TaylorForm>,
    edges: PyReadonlyArray1<'py, f64>,
    cum: PyReadonlyArray1<'py, f64>,
    total: f64,
    m: usize,
    lo: f64,
    hi: f64,
    x: PyReadonlyArray1<'py, f64>,
    w: PyReadonlyArray1<'py, f64>,
    xs: PyReadonlyArray1<'py, f64>,
    ws: PyReadonlyArray1<'py, f64>,
    limit: f64,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let (e, c, x, w, xs, ws) = (
        slice(&edges, "edges")?,
        slice(&cum, "cum")?,
        slice(&x, "x")?,
        slice(&w, "w")?,
        slice(&xs, "xs")?,
        slice(&ws, "ws")?,
    );
    if x.len() > 128 || xs.len() > 128 || e.len() < 2 || c.len() != e.len() || m < 2 {
        return Err(PyValueError::new_err(
            "edges and cum must match (>= 2 entries), rules at most 128 nodes, m >= 2",
        ));
    }
    // clamp below panics on a NaN bound: refuse it here
    if !(total.is_finite() && total >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "total must be a finite arc length >= 0; got {total}"
        )));
    }
    let tay = &form.inner;
    let a = ProfileArrays::new(py, m, tay.dim, tay.breaks.len());
    {
        let out = a.out()?;
        py.allow_threads(|| arc::profile_into(tay, e, c, total, lo, hi, x, w, xs, ws, limit, out));
    }
    Ok((a.t, a.pts, a.tan, a.nrm, a.kap, a.rad, a.spd, a.kpts, a.ks))
}

/// `geometry.profile` of a curve without a table yet, in one call: the arc-length table
/// (`ArcLength._build`: tolerance `tol`, rules (xh, wh) and (xl, wl), the caps on bisections
/// and pieces), the radius limit when `limit` is NaN (`default_radius_limit`: `factor` times
/// the sampled extent, `per_span` samples per piece, at least the smallest normal float), then
/// [`profile_stations`]' results and the stations' arc lengths s and s / total.  Returns
/// (rough total, total, limit, arrays): arrays is (t, s, s_bar, points, tangents, normals,
/// kappa, radius, speed, knot points, knot s), or None when the rough total or the total is
/// not finite (the caller reports it); s_bar is s itself (not divided) when the total is 0.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
#[pyfunction]
fn profile_curve<'py>(
    py: Python<'py>,
    form: PyRef<'py, TaylorForm>,
    m: usize,
    lo: f64,
    hi: f64,
    tol: f64,
    xh: PyReadonlyArray1<'py, f64>,
    wh: PyReadonlyArray1<'py, f64>,
    xl: PyReadonlyArray1<'py, f64>,
    wl: PyReadonlyArray1<'py, f64>,
    max_bisections: usize,
    max_pieces: usize,
    limit: f64,
    factor: f64,
    per_span: usize,
) -> PyResult<(f64, f64, f64, Option<Bound<'py, pyo3::types::PyTuple>>)> {
    let (xh, wh, xl, wl) = (
        slice(&xh, "xh")?,
        slice(&wh, "wh")?,
        slice(&xl, "xl")?,
        slice(&wl, "wl")?,
    );
    if xh.len() > 128 || xl.len() > 128 || xh.len() != wh.len() || xl.len() != wl.len() || m < 2 {
        return Err(PyValueError::new_err(
            "Gauss rules must have at most 128 nodes and their weights, m >= 2",
        ));
    }
    let tay = &form.inner;
    let (rough, e, c) = py.allow_threads(|| arc::build_table(tay, tol, xh, wh, xl, wl, max_bisections, max_pieces));
    let total = c.last().copied().unwrap_or(f64::NAN);
    if !(rough.is_finite() && total.is_finite()) {
        return Ok((rough, total, f64::NAN, None));
    }
    let limit = if limit.is_nan() {
        // Python's max(extent, tiny): tiny only where it is larger (a NaN extent stays NaN)
        let extent = tay.extent(per_span.max(1));
        factor
            * if f64::MIN_POSITIVE > extent {
                f64::MIN_POSITIVE
            } else {
                extent
            }
    } else {
        limit
    };
    let a = ProfileArrays::new(py, m, tay.dim, tay.breaks.len());
    let s_out = unsafe { PyArray1::<f64>::new(py, [m], false) };
    let sb_out = unsafe { PyArray1::<f64>::new(py, [m], false) };
    {
        let (sv, sb) = unsafe { (s_out.as_slice_mut()?, sb_out.as_slice_mut()?) };
        let out = a.out()?;
        py.allow_threads(|| {
            arc::profile_into(tay, &e, &c, total, lo, hi, xl, wl, xh, wh, limit, out);
            // numpy's arange(m) * (total / (m - 1)), the last one total, and its quotient by total
            let step = total / (m - 1) as f64;
            for (k, v) in sv.iter_mut().enumerate() {
                *v = k as f64 * step;
            }
            sv[m - 1] = total;
            for (q, &v) in sb.iter_mut().zip(sv.iter()) {
                *q = if total > 0.0 { v / total } else { v };
            }
        });
    }
    let arrays = pyo3::types::PyTuple::new(
        py,
        [
            a.t.into_any(),
            s_out.into_any(),
            sb_out.into_any(),
            a.pts.into_any(),
            a.tan.into_any(),
            a.nrm.into_any(),
            a.kap.into_any(),
            a.rad.into_any(),
            a.spd.into_any(),
            a.kpts.into_any(),
            a.ks.into_any(),
        ],
    )?;
    Ok((rough, total, limit, Some(arrays)))
}

fn register_interp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(taylor_piece_range, m)?)?;
    m.add_function(wrap_pyfunction!(profile_stations, m)?)?;
    m.add_function(wrap_pyfunction!(profile_curve, m)?)?;
    m.add_function(wrap_pyfunction!(scan_points, m)?)?;
    m.add_function(wrap_pyfunction!(chord_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(natural_uniform, m)?)?;
    m.add_function(wrap_pyfunction!(square_band_solve, m)?)?;
    m.add_function(wrap_pyfunction!(natural_band_solve, m)?)?;
    m.add_function(wrap_pyfunction!(scan_points_with_parameters, m)?)?;
    Ok(())
}
