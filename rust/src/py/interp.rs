//! Bindings of the interpolation kernels ([`crate::interp`]): point checks, chord-length
//! parameters and the natural-end and square banded solves.

use super::{data, f64s, rows};
use crate::interp;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// (first non-finite row, first i with P[i] == P[i+1], min and max squared chord, largest side
/// of the bounding box) of the points (`interp::scan_points`); rows are -1 when there is none.
#[pyfunction]
#[pyo3(signature = (points, closed=false))]
pub(super) fn scan_points(points: PyReadonlyArray2<'_, f64>, closed: bool) -> PyResult<(isize, isize, f64, f64, f64)> {
    let (p, d) = rows(&points, "points")?;
    Ok(interp::scan_points(p, d, closed))
}

/// `scan_points` and the chord-length (centripetal: square roots of the chords) parameters
/// from the same pass (`interp::scan_points_with_parameters`): (bad, repeat, lo, hi, extent, t);
/// t is complete only when no row is non-finite.
#[allow(clippy::type_complexity)]
#[pyfunction]
#[pyo3(signature = (points, closed=false, centripetal=false))]
pub(super) fn scan_points_with_parameters<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
    centripetal: bool,
) -> PyResult<(isize, isize, f64, f64, f64, Bound<'py, PyArray1<f64>>)> {
    let (p, d) = rows(&points, "points")?;
    let ((bad, repeat, lo, hi, extent), t) =
        py.allow_threads(|| interp::scan_points_with_parameters(p, d, closed, centripetal));
    Ok((bad, repeat, lo, hi, extent, PyArray1::from_vec(py, t)))
}

/// Cumulative chord-length parameters (centripetal: square roots of the chords), closed: with
/// the closing chord (`generation.parameters`).
#[pyfunction]
#[pyo3(signature = (points, closed=false, centripetal=false))]
pub(super) fn chord_parameters<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
    centripetal: bool,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (p, d) = rows(&points, "points")?;
    let t = py.allow_threads(|| interp::chord_parameters(p, d, closed, centripetal));
    Ok(PyArray1::from_vec(py, t))
}

/// Control points (m + 4, d) of the natural-end interpolant on uniform knots (`_solve.natural_uniform`).
#[pyfunction]
pub(super) fn natural_uniform<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (p, d) = rows(&points, "points")?;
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
pub(super) fn square_band_solve<'py>(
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
    let k = f64s(&knots, "knots")?;
    let t = f64s(&params, "params")?;
    let o = data(&orders, || "orders must be a contiguous int64 array".into())?;
    let (v, d) = rows(&values, "values")?;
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
pub(super) fn natural_band_solve<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    params: PyReadonlyArray1<'py, f64>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, usize, usize, f64, f64, usize)>> {
    let k = f64s(&knots, "knots")?;
    let t = f64s(&params, "params")?;
    let (p, d) = rows(&points, "points")?;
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
