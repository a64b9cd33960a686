//! Bindings of the fairing linearization ([`crate::fair`]): `FairKernel` (the fixed data of one
//! run), `FairState` (one evaluated point) and `FairStep` (the linearization and its solves).

use super::{f64s, indices, planar};
use crate::fair::{Ends, Eval, Kernel, Rule, Step};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The fixed data of one fairing run (see the module notes); `evaluate` and `linearize`.
#[pyclass(module = "fairspline._core", frozen)]
pub struct FairKernel {
    inner: Kernel,
    // set once, after construction (the kernel is shared read-only with the steps)
    ends: std::sync::OnceLock<Ends>,
}

/// One evaluated point (`_fair_model.State` on the compiled core).
#[pyclass(module = "fairspline._core", frozen)]
pub struct FairState {
    inner: Eval,
}

/// The linearization at one point and its damped solves (`ResampledLinearization`).
#[pyclass(module = "fairspline._core")]
pub struct FairStep {
    inner: Step,
    s_bar: Vec<f64>,
}

#[pymethods]
impl FairKernel {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (knots, degree, n, m, g, piece_start, piece_length, piece_span, b1t, anti, coef, span_length,
                        grid, w, kappa_hat, checks, offset, bandwidth, size, rows, cols, values, slots))]
    fn new(
        knots: PyReadonlyArray1<'_, f64>,
        degree: usize,
        n: usize,
        m: usize,
        g: usize,
        piece_start: PyReadonlyArray1<'_, f64>,
        piece_length: PyReadonlyArray1<'_, f64>,
        piece_span: PyReadonlyArray1<'_, i64>,
        b1t: PyReadonlyArray1<'_, f64>,
        anti: PyReadonlyArray1<'_, f64>,
        coef: PyReadonlyArray1<'_, f64>,
        span_length: PyReadonlyArray1<'_, f64>,
        grid: PyReadonlyArray1<'_, f64>,
        w: PyReadonlyArray1<'_, f64>,
        kappa_hat: PyReadonlyArray1<'_, f64>,
        checks: Vec<(i64, PyReadonlyArray1<'_, f64>, (f64, f64))>,
        offset: usize,
        bandwidth: usize,
        size: usize,
        rows: PyReadonlyArray1<'_, i64>,
        cols: PyReadonlyArray1<'_, i64>,
        values: PyReadonlyArray1<'_, f64>,
        slots: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<Self> {
        let k = f64s(&knots, "knots")?;
        let w1 = degree + 1;
        if degree == 0 || degree > 15 || n <= degree || k.len() != n + degree + 1 || m < 2 || g == 0 || g > 64 {
            return Err(PyValueError::new_err(
                "knots, degree, n, m and g must describe a fairing problem",
            ));
        }
        let (pa, ph) = (f64s(&piece_start, "piece_start")?, f64s(&piece_length, "piece_length")?);
        let np_ = pa.len();
        let pspan = indices(&piece_span, "piece_span", n)?;
        if np_ == 0
            || ph.len() != np_
            || pspan.len() != np_
            || pspan.iter().any(|&s| s < degree)
            || pspan.windows(2).any(|q| q[1] < q[0])
        {
            return Err(PyValueError::new_err(
                "piece_start, piece_length and piece_span must match, spans sorted, >= degree",
            ));
        }
        let (b1, an, cf, th) = (
            f64s(&b1t, "b1t")?,
            f64s(&anti, "anti")?,
            f64s(&coef, "coef")?,
            f64s(&span_length, "span_length")?,
        );
        if b1.len() != np_ * w1 * g || an.len() != (g + 1) * g || cf.len() != n * w1 * 3 * w1 || th.len() != n {
            return Err(PyValueError::new_err(
                "b1t, anti, coef and span_length must have the sizes of the problem",
            ));
        }
        let (gr, ww, kh) = (f64s(&grid, "grid")?, f64s(&w, "w")?, f64s(&kappa_hat, "kappa_hat")?);
        if gr.len() != m || ww.len() != m || kh.len() != m {
            return Err(PyValueError::new_err("grid, w and kappa_hat must have m entries"));
        }
        let mut ch = Vec::new();
        for (first, b, d) in &checks {
            let b = f64s(b, "checks")?;
            if *first < 0 || *first as usize + w1 > n || b.len() != w1 {
                return Err(PyValueError::new_err(
                    "checks must hold (first control point, degree + 1 values, R')",
                ));
            }
            ch.push((*first as usize, b.to_vec(), [d.0, d.1]));
        }
        let (cr, cc) = (indices(&rows, "rows", size)?, indices(&cols, "cols", size)?);
        let cv = f64s(&values, "values")?;
        let sl = indices(&slots, "slots", cv.len().max(1))?;
        if cr.len() != cv.len() || cc.len() != cv.len() || sl.len() != 4 * n || offset + 4 * n > size {
            return Err(PyValueError::new_err(
                "rows, cols, values and slots must describe the KKT layout",
            ));
        }
        if cr.iter().zip(&cc).any(|(&a, &b)| a.abs_diff(b) > bandwidth) || bandwidth < 4 * degree + 3 {
            return Err(PyValueError::new_err("bandwidth must cover the KKT entries"));
        }
        let _ = np_;
        Ok(FairKernel {
            inner: Kernel::new(
                k, degree, n, m, g, pa, ph, &pspan, b1, an, cf, th, gr, ww, kh, ch, offset, bandwidth, size, &cr, &cc,
                cv, &sl,
            ),
            ends: std::sync::OnceLock::new(),
        })
    }

    /// The parametrization Q = Q_0 + P z (`_fair_ends.Parametrization`: ``q0``, the interior
    /// coordinates and their first unknown, the end blocks as (coordinates, first unknown,
    /// basis)), for `FairStep.trials`; set once, when the problem is built.
    #[allow(clippy::type_complexity)]
    fn set_ends(
        &self,
        q0: PyReadonlyArray2<'_, f64>,
        interior: PyReadonlyArray1<'_, i64>,
        interior_start: usize,
        blocks: Vec<(PyReadonlyArray1<'_, i64>, usize, PyReadonlyArray2<'_, f64>)>,
        nz: usize,
    ) -> PyResult<()> {
        let n = self.inner.n;
        let q = planar(&q0, n, "q0")?.to_vec();
        let inner = indices(&interior, "interior", 2 * n)?;
        if interior_start + inner.len() > nz {
            return Err(PyValueError::new_err("interior must fit in the nz unknowns"));
        }
        let mut bl = Vec::new();
        for (coords, z0, basis) in &blocks {
            let c = indices(coords, "blocks", 2 * n)?;
            let shape = basis.shape();
            if shape[0] != c.len() || z0 + shape[1] > nz {
                return Err(PyValueError::new_err(
                    "blocks must hold (coordinates, first unknown, basis (coordinates x unknowns))",
                ));
            }
            let b: Vec<f64> = basis.as_array().iter().copied().collect();
            bl.push((c, *z0, shape[1], b));
        }
        self.ends
            .set(Ends {
                q0: q,
                interior: inner,
                interior_start,
                blocks: bl,
                nz,
            })
            .map_err(|_| PyValueError::new_err("the ends of a kernel are set once"))
    }

    /// The residuals at control points `cp` (n, 2): a FairState (``ok`` False, cost inf, for an unusable trial).
    fn evaluate(&self, py: Python<'_>, cp: PyReadonlyArray2<'_, f64>) -> PyResult<FairState> {
        let q = planar(&cp, self.inner.n, "cp")?;
        let e = py.allow_threads(|| self.inner.evaluate(q));
        Ok(FairState { inner: e })
    }

    /// The linearization at a usable state.
    fn linearize(&self, py: Python<'_>, state: &FairState) -> PyResult<FairStep> {
        // a state of another kernel (other n, pieces or spans) would index out of bounds
        let (st, kern) = (&state.inner, &self.inner);
        let fits = st.cp.len() == 2 * kern.n
            && st.piece.iter().all(|&k| k < kern.pieces())
            && st.span.iter().all(|&j| j < kern.n && j >= kern.p);
        if !st.ok || st.r.len() != kern.m || !fits {
            return Err(PyValueError::new_err(
                "state must be a usable evaluation of this kernel",
            ));
        }
        let s = py.allow_threads(|| self.inner.linearize(&state.inner));
        Ok(FairStep {
            inner: s,
            s_bar: self.inner.grid().to_vec(),
        })
    }
}

#[pymethods]
impl FairState {
    #[getter]
    fn ok(&self) -> bool {
        self.inner.ok
    }
    #[getter]
    fn cost(&self) -> f64 {
        self.inner.cost
    }
    /// Relative radius errors |rho - rho_hat| / |rho_hat| at the stations (`Problem.errors`):
    /// rho = 1 / kappa, and +-limit (the sign of kappa, +limit at 0) where |kappa| limit <= 1;
    /// NaN stays NaN.  None for an unusable state.
    fn radius_errors<'py>(
        &self,
        py: Python<'py>,
        rho_hat: PyReadonlyArray1<'py, f64>,
        limit: f64,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let rh = f64s(&rho_hat, "rho_hat")?;
        if rh.len() != e.kappa.len() {
            return Err(PyValueError::new_err("rho_hat must have m entries"));
        }
        let out = e.radius_errors(rh, limit);
        Ok(Some(PyArray1::from_vec(py, out)))
    }
    /// The control points (n, 2) evaluated.
    fn control_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.cp.len() / 2;
        PyArray1::from_slice(py, &self.inner.cp).reshape([n, 2])
    }
    /// (rms, max) of `radius_errors` (NaN if any error is NaN; an rms that overflows is inf),
    /// or None for an unusable state: what the history records of every accepted state.
    fn radius_error_stats(&self, rho_hat: PyReadonlyArray1<'_, f64>, limit: f64) -> PyResult<Option<(f64, f64)>> {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let rh = f64s(&rho_hat, "rho_hat")?;
        if rh.len() != e.kappa.len() || rh.is_empty() {
            return Err(PyValueError::new_err("rho_hat must have m entries"));
        }
        Ok(Some(e.radius_error_stats(rh, limit)))
    }
    /// (r, kappa), or None for an unusable state: what the iteration reads of every trial.
    #[allow(
        clippy::type_complexity,
        reason = "a PyO3 method: its result is the tuple Python receives"
    )]
    fn residuals<'py>(&self, py: Python<'py>) -> Option<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let e = &self.inner;
        if !e.ok {
            return None;
        }
        Some((PyArray1::from_slice(py, &e.r), PyArray1::from_slice(py, &e.kappa)))
    }
    /// (r, kappa, t, piece, u, span, derivatives (m, 3, 2)), or None for an unusable state.
    #[allow(clippy::type_complexity)]
    fn arrays<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<
        Option<(
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<i64>>,
            Bound<'py, PyArray1<f64>>,
            Bound<'py, PyArray1<i64>>,
            Bound<'py, numpy::PyArray3<f64>>,
        )>,
    > {
        let e = &self.inner;
        if !e.ok {
            return Ok(None);
        }
        let m = e.r.len();
        let piece: Vec<i64> = e.piece.iter().map(|&v| v as i64).collect();
        let span: Vec<i64> = e.span.iter().map(|&v| v as i64).collect();
        Ok(Some((
            PyArray1::from_slice(py, &e.r),
            PyArray1::from_slice(py, &e.kappa),
            PyArray1::from_slice(py, &e.t),
            PyArray1::from_vec(py, piece),
            PyArray1::from_slice(py, &e.u),
            PyArray1::from_vec(py, span),
            PyArray1::from_slice(py, &e.d).reshape([m, 3, 2])?,
        )))
    }
}

#[pymethods]
impl FairStep {
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale
    }
    /// The gradient of the cost / 2 in the control points (n, 2): J^T r.
    #[getter]
    fn gradient_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray1::from_slice(py, &self.inner.gradient_q).reshape([self.inner.n, 2])
    }
    /// The damped step dq (n, 2) for the residual vector ``res`` (m,), None when singular.
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        damping: f64,
        res: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let r = f64s(&res, "res")?;
        if r.len() != self.inner.m {
            return Err(PyValueError::new_err("res must have m entries"));
        }
        let inner = &mut self.inner;
        let dq = py.allow_threads(|| inner.solve(damping, r));
        match dq {
            Some(v) => Ok(Some(PyArray1::from_vec(py, v).reshape([self.inner.n, 2])?)),
            None => Ok(None),
        }
    }
    /// J dq: the linear model's change of the residuals for control-point moves dq (n, 2).
    fn model_change<'py>(
        &self,
        py: Python<'py>,
        dq: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = planar(&dq, self.inner.n, "dq")?;
        let mut out = vec![0.0; self.inner.m];
        self.inner.model_change(q, &self.s_bar, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }
    /// The damped trials from `state` at unknowns `z` (`_fair_step._damped_trials`, the
    /// kernel's `set_ends` given), under `rule` (max trials, damping max and min, the decrease
    /// after a good step, the acceleration's h and alpha): ((the accepted FairState, its z) or
    /// None, the damping after it, the number of rejected trials).
    #[allow(
        clippy::type_complexity,
        clippy::too_many_arguments,
        reason = "a PyO3 method: its arguments and result are the Python signature's"
    )]
    fn trials<'py>(
        &mut self,
        py: Python<'py>,
        kernel: &FairKernel,
        state: &FairState,
        z: PyReadonlyArray1<'py, f64>,
        damping: f64,
        accelerate: bool,
        rule: (usize, f64, f64, f64, f64, f64),
    ) -> PyResult<(Option<(FairState, Bound<'py, PyArray1<f64>>)>, f64, usize)> {
        let (max_trials, damping_max, damping_min, good, accel_h, accel_alpha) = rule;
        let rule = Rule {
            max_trials,
            damping_max,
            damping_min,
            good,
            accel_h,
            accel_alpha,
        };
        let Some(ends) = kernel.ends.get() else {
            return Err(PyValueError::new_err(
                "kernel must have its ends set (set_ends) for trials",
            ));
        };
        let zz = f64s(&z, "z")?;
        let st = &state.inner;
        if zz.len() != ends.nz
            || !st.ok
            || st.r.len() != self.inner.m
            || st.cp.len() != 2 * kernel.inner.n
            || self.inner.n != kernel.inner.n
        {
            return Err(PyValueError::new_err(
                "state and z must be a usable evaluation of this kernel and step",
            ));
        }
        let inner = &mut self.inner;
        let kern = &kernel.inner;
        let (found, d, rejected) = py.allow_threads(|| inner.trials(kern, ends, &rule, st, zz, damping, accelerate));
        let found = found.map(|(e, zn)| (FairState { inner: e }, PyArray1::from_vec(py, zn)));
        Ok((found, d, rejected))
    }
}
