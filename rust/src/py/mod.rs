//! The Python module `fairspline._core`: every `#[pyfunction]` and `#[pyclass]`, and the one
//! set of argument checks and array conversions they share.  The numerics live in the kernel
//! modules ([`crate::basis`], [`crate::taylor`], [`crate::arc`], [`crate::banded`],
//! [`crate::interp`], [`crate::fair`]), which know nothing of Python.
//!
//! - [`curve`]: `TaylorForm`, the construction fast paths, spans, basis, de Boor, the banded
//!   Cholesky solve;
//! - [`profile`]: curvature profiles in one call;
//! - [`interp`]: point checks, parameters and the interpolation solves;
//! - [`fair`]: `FairKernel`, `FairState`, `FairStep`;
//! - [`smooth`]: `Smoother` (automatic fairing's anchored smoothing), `closest_parameters`.
//!
//! Nothing here validates user input beyond shapes: the Python entry points have done that.

mod curve;
mod fair;
mod interp;
mod profile;
mod smooth;

use numpy::ndarray::Dimension;
use numpy::{Element, PyReadonlyArray, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The contiguous data of `a`, or a ValueError saying `message`.
fn data<'a, T: Element, D: Dimension>(
    a: &'a PyReadonlyArray<'a, T, D>,
    message: impl FnOnce() -> String,
) -> PyResult<&'a [T]> {
    a.as_slice().map_err(|_| PyValueError::new_err(message()))
}

/// The contiguous float64 data of `a` (any dimension), named `name` in the error.
fn f64s<'a, D: Dimension>(a: &'a PyReadonlyArray<'a, f64, D>, name: &str) -> PyResult<&'a [f64]> {
    data(a, || format!("{name} must be a contiguous float64 array"))
}

/// Indices `0 <= v < below` as `usize`, from a contiguous int64 array.
fn indices(a: &PyReadonlyArray1<'_, i64>, name: &str, below: usize) -> PyResult<Vec<usize>> {
    let s = data(a, || format!("{name} must be a contiguous int64 array"))?;
    if s.iter().any(|&v| v < 0 || v as usize >= below) {
        return Err(PyValueError::new_err(format!("{name} must lie in 0 ... {}", below - 1)));
    }
    Ok(s.iter().map(|&v| v as usize).collect())
}

/// Planar points of shape exactly (n, 2), contiguous.
fn planar<'a>(a: &'a PyReadonlyArray2<'a, f64>, n: usize, name: &str) -> PyResult<&'a [f64]> {
    if a.shape() != [n, 2] {
        return Err(PyValueError::new_err(format!("{name} must have shape ({n}, 2)")));
    }
    f64s(a, name)
}

/// Rows (m, d) with m, d >= 1, contiguous: the data and d.
fn rows<'a>(a: &'a PyReadonlyArray2<'a, f64>, name: &str) -> PyResult<(&'a [f64], usize)> {
    let d = a.shape()[1];
    let s = f64s(a, name)?;
    if d == 0 || a.shape()[0] == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} must have at least one row and one column"
        )));
    }
    Ok((s, d))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<curve::TaylorForm>()?;
    m.add_function(wrap_pyfunction!(curve::params_ok, m)?)?;
    m.add_function(wrap_pyfunction!(curve::curve_ok, m)?)?;
    m.add_function(wrap_pyfunction!(curve::find_spans, m)?)?;
    m.add_function(wrap_pyfunction!(curve::basis_function_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(curve::evaluate_spline, m)?)?;
    m.add_function(wrap_pyfunction!(curve::cholesky_banded_solve, m)?)?;
    m.add_class::<fair::FairKernel>()?;
    m.add_class::<fair::FairState>()?;
    m.add_class::<fair::FairStep>()?;
    m.add_function(wrap_pyfunction!(curve::taylor_piece_range, m)?)?;
    m.add_function(wrap_pyfunction!(profile::profile_stations, m)?)?;
    m.add_function(wrap_pyfunction!(profile::profile_curve, m)?)?;
    m.add_function(wrap_pyfunction!(interp::scan_points, m)?)?;
    m.add_function(wrap_pyfunction!(interp::chord_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(interp::natural_uniform, m)?)?;
    m.add_function(wrap_pyfunction!(interp::square_band_solve, m)?)?;
    m.add_function(wrap_pyfunction!(interp::natural_band_solve, m)?)?;
    m.add_function(wrap_pyfunction!(interp::scan_points_with_parameters, m)?)?;
    m.add_class::<smooth::Smoother>()?;
    m.add_function(wrap_pyfunction!(smooth::closest_parameters, m)?)?;
    Ok(())
}
