//! Bindings of the curvature profile in one call ([`crate::arc::profile_into`]): the stations
//! of `geometry.profile` written straight into fresh numpy arrays.

use super::curve::TaylorForm;
use super::f64s;
use crate::arc;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
pub(super) fn profile_stations<'py>(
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
        f64s(&edges, "edges")?,
        f64s(&cum, "cum")?,
        f64s(&x, "x")?,
        f64s(&w, "w")?,
        f64s(&xs, "xs")?,
        f64s(&ws, "ws")?,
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
pub(super) fn profile_curve<'py>(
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
    let (xh, wh, xl, wl) = (f64s(&xh, "xh")?, f64s(&wh, "wh")?, f64s(&xl, "xl")?, f64s(&wl, "wl")?);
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
        arc::default_radius_limit(tay, factor, per_span)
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
            arc::station_lengths(total, sv, sb);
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
