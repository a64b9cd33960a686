//! Bindings of the anchored smoothing of automatic fairing ([`crate::smooth`]): `Smoother` and
//! `closest_parameters`.

use super::f64s;
use crate::smooth;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The fixed data of one smoothing problem (`autofair._Smoother` on the compiled core).
#[pyclass(module = "fairspline._core")]
pub struct Smoother {
    inner: smooth::Smoother,
}

#[pymethods]
impl Smoother {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (knots, degree, n, n_free, border, anchors, u0, c_rows, c_rhs))]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        degree: usize,
        n: usize,
        n_free: usize,
        border: usize,
        anchors: PyReadonlyArray2<'_, f64>,
        u0: PyReadonlyArray1<'_, f64>,
        c_rows: PyReadonlyArray2<'_, f64>,
        c_rhs: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Self> {
        let dim = anchors.shape()[1];
        let k = c_rhs.len();
        if anchors.shape()[0] != u0.len() || knots.len() != n + degree + 1 || n_free > n || border >= n_free {
            return Err(PyValueError::new_err("inconsistent smoothing problem shapes"));
        }
        if c_rows.shape() != [k, dim * n_free] {
            return Err(PyValueError::new_err(
                "c_rows must have shape (len(c_rhs), dim * n_free)",
            ));
        }
        let mi = n_free - border;
        Ok(Smoother {
            inner: smooth::Smoother {
                knots: f64s(&knots, "knots")?.to_vec(),
                degree,
                n,
                n_free,
                border,
                dim,
                anchors: f64s(&anchors, "anchors")?.to_vec(),
                u0: f64s(&u0, "u0")?.to_vec(),
                energy: (
                    vec![0.0; (degree + 1) * mi],
                    vec![0.0; border * mi],
                    vec![0.0; border * border],
                ),
                c_rows: f64s(&c_rows, "c_rows")?.to_vec(),
                c_rhs: f64s(&c_rhs, "c_rhs")?.to_vec(),
            },
        })
    }

    /// Set the weighted energy: its lower band (degree + 1, n_free - border), the
    /// border-interior block (border, n_free - border) and the border block (border, border).
    fn set_energy(
        &mut self,
        band: PyReadonlyArray2<'_, f64>,
        cross: PyReadonlyArray2<'_, f64>,
        corner: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let s = &self.inner;
        let mi = s.n_free - s.border;
        if band.shape() != [s.degree + 1, mi]
            || cross.shape() != [s.border, mi]
            || corner.shape() != [s.border, s.border]
        {
            return Err(PyValueError::new_err(
                "energy blocks must match the problem's band and border",
            ));
        }
        self.inner.energy = (
            f64s(&band, "band")?.to_vec(),
            f64s(&cross, "cross")?.to_vec(),
            f64s(&corner, "corner")?.to_vec(),
        );
        Ok(())
    }

    /// One solve for `anchors` (m, dim) at parameters `u`, the end conditions homogeneous when
    /// `homogeneous` (a correction that keeps the ends): control points (n, dim), or None when
    /// the system is not positive definite.
    fn solve_for<'py>(
        &self,
        py: Python<'py>,
        u: PyReadonlyArray1<'py, f64>,
        lam: f64,
        anchors: PyReadonlyArray2<'py, f64>,
        homogeneous: bool,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let inner = &self.inner;
        if anchors.shape() != [inner.u0.len(), inner.dim] || u.len() != inner.u0.len() {
            return Err(PyValueError::new_err(
                "anchors must have shape (len(u0), dim) and u length len(u0)",
            ));
        }
        let (uu, aa) = (f64s(&u, "u")?, f64s(&anchors, "anchors")?);
        let zeros = vec![0.0; inner.c_rhs.len()];
        let rhs = if homogeneous { &zeros } else { &inner.c_rhs };
        let Some(q) = py.allow_threads(|| inner.solve_for(uu, lam, aa, rhs)) else {
            return Ok(None);
        };
        Ok(Some(PyArray1::from_vec(py, q).reshape([inner.n, inner.dim])?))
    }

    /// One trial at weight `lam`: (control points (n, dim), anchor parameters, anchor
    /// distances), or None when the system is not positive definite.
    #[allow(clippy::type_complexity)]
    fn solve<'py>(
        &self,
        py: Python<'py>,
        lam: f64,
        rounds: usize,
        newton: usize,
    ) -> PyResult<
        Option<(
            Bound<'py, PyArray2<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
        )>,
    > {
        let inner = &self.inner;
        let Some(trial) = py.allow_threads(|| inner.solve(lam, rounds, newton)) else {
            return Ok(None);
        };
        let q = PyArray1::from_vec(py, trial.q).reshape([inner.n, inner.dim])?;
        Ok(Some((
            q,
            PyArray1::from_vec(py, trial.u),
            PyArray1::from_vec(py, trial.dist),
        )))
    }
}

/// Parameters and distances, one of each per point.
type Closest<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Closest-point parameters of `points` on the curve (knots, degree, control points) by
/// `iterations` Newton steps from `t`, and the distances there.
#[pyfunction]
pub(super) fn closest_parameters<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    degree: usize,
    control_points: PyReadonlyArray2<'py, f64>,
    points: PyReadonlyArray2<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
    iterations: usize,
) -> PyResult<Closest<'py>> {
    let dim = control_points.shape()[1];
    let n = control_points.shape()[0];
    if points.shape()[1] != dim || points.shape()[0] != t.len() || knots.len() != n + degree + 1 {
        return Err(PyValueError::new_err("inconsistent closest-point shapes"));
    }
    let k = f64s(&knots, "knots")?;
    let q = f64s(&control_points, "control_points")?;
    let pts = f64s(&points, "points")?;
    let mut tt = f64s(&t, "t")?.to_vec();
    let dist = py.allow_threads(|| {
        smooth::closest(k, degree, q, dim, pts, &mut tt, iterations);
        smooth::distances(k, degree, q, dim, pts, &tt)
    });
    Ok((PyArray1::from_vec(py, tt), PyArray1::from_vec(py, dist)))
}
