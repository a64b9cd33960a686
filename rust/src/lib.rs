//! `fairspline._core`: the compiled backend of fairspline.
//!
//! Kernel modules (plain Rust, each mirrors a numpy reference in the Python package, and
//! each is tested by `cargo test` without Python):
//! - [`basis`]: span search and basis functions with their derivatives (`_numeric.py`);
//! - [`taylor`]: the piecewise Taylor form, evaluation, derivatives, curvature, speed
//!   (`_numeric.PiecewisePolynomial`, `geometry`);
//! - [`arc`]: arc-length tables and station placement (`geometry.ArcLength`);
//! - [`banded`]: the banded solvers: Cholesky with rank and condition figures, LU with
//!   partial pivoting;
//! - [`fair`]: the fairing linearization (`_fair_model.py`, `_fair_step.py`): one call per trial
//!   evaluation, one per iteration for residuals, Jacobian and band assembly, and the banded LU
//!   of the bordered KKT step;
//! - [`smooth`]: the anchored smoothing of automatic fairing (`autofair.py`): one call per
//!   trial, assembly, banded solve and the anchors' reprojection;
//! - [`interp`]: point checks, chord/centripetal parameters and the natural-end interpolation
//!   solves (`generation.py`, `_solve.py`);
//! - [`alloc`]: large zero-filled buffers on huge pages.
//!
//! The Python module itself (every class and function, and their argument checks) is the
//! private module `py`.

pub mod alloc;
pub mod arc;
pub mod banded;
pub mod basis;
pub mod fair;
pub mod interp;
mod py;
pub mod smooth;
pub mod taylor;
