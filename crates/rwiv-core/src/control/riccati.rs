//! The continuous algebraic Riccati equation (CARE)
//! `A^T X + X A - X B R^-1 B^T X + Q = 0`, its stabilizing solution by the
//! matrix-sign function of the Hamiltonian.
//!
//! **Why the sign function.** The textbook backward-stable method (Laub's) needs
//! an *ordered* real Schur form of the Hamiltonian `H = [[A, -G], [-Q, -A^T]]`
//! (`G = B R^-1 B^T`); faer has no Schur reordering. The sign function
//! (Roberts 1971; Byers 1987; Kenney and Laub 1995) needs only LU inverses and
//! one QR least-squares solve, which faer does well: Newton's iteration
//! `Z <- (c Z + Z^-1 / c) / 2` with the Frobenius-norm scaling
//! `c = sqrt(||Z^-1||_F / ||Z||_F)` converges
//! quadratically to `W = sign(H)`, whose `-1` eigenspace is the stable
//! invariant subspace `[I; X]`, so `[W12; W22 + I] X = -[W11 + I; W21]`.
//! Each solution is checked by its relative residual, and the stabilizing
//! property by the eigenvalues of `A - G X`: nothing is assumed.
//!
//! The iteration fails to converge exactly when `H` has eigenvalues on (or,
//! numerically, very near) the imaginary axis, which is also when no
//! stabilizing solution exists: that is a named error, as is an unstabilizable
//! pair (`A - G X` left unstable).

use faer::linalg::solvers::{DenseSolveCore, SolveLstsqCore};
use faer::{Mat, MatRef, Side};
use num_complex::Complex64;

use crate::error::{ControlError, Num};

/// Largest number of Newton iterations for the sign function.
pub const SIGN_MAX_ITERATIONS: usize = 100;

/// The iteration has converged when the relative change of `Z` (1-norm) falls
/// below this.
pub const SIGN_TOLERANCE: f64 = 1e-13;

/// Scaling is switched off once the relative change falls below this (the
/// quadratic phase needs no scaling, and scaling there can stall it).
const SCALING_OFF_BELOW: f64 = 1e-2;

/// A solved CARE.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// The stabilizing solution `X` (symmetric, positive semi-definite).
    pub x: Mat<f64>,
    /// `||A^T X + X A - X G X + Q||_F / (||Q||_F + 2 ||A^T X||_F + ||X G X||_F)`.
    pub relative_residual: f64,
    /// Newton iterations of the sign function.
    pub iterations: usize,
    /// The largest real part of `eig(A - G X)` (negative: stabilizing).
    pub closed_loop_max_real_part: f64,
}

fn fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

fn norm1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Checks that `m` is square of size `n`, symmetric and finite, naming `what`.
fn check_symmetric(m: MatRef<'_, f64>, n: usize, what: &str) -> Result<(), ControlError> {
    if m.nrows() != n || m.ncols() != n {
        return Err(ControlError::BadMatrix {
            what: what.to_owned(),
            reason: format!("is {} x {}, expected {n} x {n}", m.nrows(), m.ncols()),
        });
    }
    let scale = m.norm_max().max(f64::MIN_POSITIVE);
    for i in 0..n {
        for j in 0..n {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if !a.is_finite() {
                return Err(ControlError::BadMatrix {
                    what: what.to_owned(),
                    reason: format!("entry ({}, {}) is {}", i + 1, j + 1, Num(a)),
                });
            }
            if (a - b).abs() > 1e-12 * scale {
                return Err(ControlError::BadMatrix {
                    what: what.to_owned(),
                    reason: format!(
                        "is not symmetric: entries ({0}, {1}) = {2} and ({1}, {0}) = {3}",
                        i + 1,
                        j + 1,
                        Num(a),
                        Num(b)
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Checks that `r` is symmetric positive definite (a Cholesky factor exists).
pub fn check_positive_definite(r: MatRef<'_, f64>, what: &str) -> Result<(), ControlError> {
    check_symmetric(r, r.nrows(), what)?;
    if r.nrows() == 0 || r.llt(Side::Lower).is_err() {
        let min = r
            .self_adjoint_eigenvalues(Side::Lower)
            .ok()
            .and_then(|v| v.first().copied())
            .unwrap_or(f64::NAN);
        return Err(ControlError::NotPositiveDefinite {
            what: what.to_owned(),
            smallest_eigenvalue: min,
        });
    }
    Ok(())
}

/// Checks that `q` is symmetric positive semi-definite.
pub fn check_positive_semidefinite(q: MatRef<'_, f64>, what: &str) -> Result<(), ControlError> {
    check_symmetric(q, q.nrows(), what)?;
    let ev = q
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| ControlError::BadMatrix {
            what: what.to_owned(),
            reason: "its eigenvalues did not converge".to_owned(),
        })?;
    let max = ev.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if let Some(&min) = ev.first() {
        if min < -1e-10 * max.max(f64::MIN_POSITIVE) {
            return Err(ControlError::NotPositiveDefinite {
                what: format!("{what} (must be positive semi-definite)"),
                smallest_eigenvalue: min,
            });
        }
    }
    Ok(())
}

/// The matrix sign function of `h` by the scaled Newton iteration.
fn sign(h: &Mat<f64>) -> Result<(Mat<f64>, usize), ControlError> {
    let n2 = h.nrows();
    let mut z = h.clone();
    let mut scaling = true;
    let mut last = f64::INFINITY;
    for it in 1..=SIGN_MAX_ITERATIONS {
        let zinv = z.partial_piv_lu().inverse();
        if !zinv.norm_max().is_finite() {
            return Err(ControlError::NoStabilizingSolution {
                reason: "the Hamiltonian matrix is singular: it has an eigenvalue at 0 (an unobservable or uncontrollable mode on the imaginary axis)".to_owned(),
            });
        }
        let c = if scaling {
            (fro(zinv.as_ref()) / fro(z.as_ref())).sqrt()
        } else {
            1.0
        };
        let next = Mat::<f64>::from_fn(n2, n2, |i, j| 0.5 * (c * z[(i, j)] + zinv[(i, j)] / c));
        let change = norm1((&next - &z).as_ref()) / norm1(next.as_ref());
        z = next;
        if !change.is_finite() {
            break;
        }
        if change < SCALING_OFF_BELOW {
            scaling = false;
        }
        if change <= SIGN_TOLERANCE || (change < 1e-9 && change >= last) {
            return Ok((z, it));
        }
        last = change;
    }
    Err(ControlError::NoStabilizingSolution {
        reason: format!(
            "the sign iteration of the Hamiltonian did not converge in {SIGN_MAX_ITERATIONS} iterations: it has eigenvalues on or too near the imaginary axis (a mode that neither the weights see nor the input can stabilise)"
        ),
    })
}

/// The stabilizing solution of `A^T X + X A - X B R^-1 B^T X + Q = 0` for
/// `A` (n x n), `B` (n x m), `Q` (n x n, symmetric positive semi-definite) and
/// `R` (m x m, symmetric positive definite).
///
/// # Errors
/// [`ControlError::BadMatrix`] for wrong shapes, non-finite or asymmetric
/// weights; [`ControlError::NotPositiveDefinite`] for `R` (or `Q` indefinite);
/// [`ControlError::NoStabilizingSolution`] when the Hamiltonian has eigenvalues
/// on the imaginary axis or `A - G X` stays unstable (an unstabilizable pair or
/// an undetectable one).
///
/// # Example
/// The scalar problem `x' = a x + b u` has `X = r (a + sqrt(a^2 + b^2 q / r)) / b^2`:
/// ```
/// use rwiv_core::control::solve_care;
/// use rwiv_core::faer::Mat;
/// let (a, b, q, r) = (0.5, 2.0, 3.0, 0.25);
/// let s = solve_care(
///     Mat::from_fn(1, 1, |_, _| a).as_ref(),
///     Mat::from_fn(1, 1, |_, _| b).as_ref(),
///     Mat::from_fn(1, 1, |_, _| q).as_ref(),
///     Mat::from_fn(1, 1, |_, _| r).as_ref(),
///     "Q",
///     "R",
/// )
/// .unwrap();
/// let exact = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
/// assert!((s.x[(0, 0)] - exact).abs() < 1e-12 * exact);
/// ```
pub fn solve_care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    q_name: &str,
    r_name: &str,
) -> Result<CareSolution, ControlError> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return Err(ControlError::BadMatrix {
            what: "A, B".to_owned(),
            reason: format!(
                "A is {} x {} and B is {} x {}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols()
            ),
        });
    }
    let m = b.ncols();
    check_symmetric(q, n, q_name)?;
    check_positive_semidefinite(q, q_name)?;
    check_symmetric(r, m, r_name)?;
    check_positive_definite(r, r_name)?;
    let g = input_weight(b, r, r_name)?;
    let (x, iterations) = stable_subspace_solution(a, g.as_ref(), q)?;
    let atx = a.transpose() * &x;
    let xgx = &x * &g * &x;
    let res = &atx + atx.transpose() - &xgx + q;
    let relative_residual = fro(res.as_ref())
        / (fro(q) + 2.0 * fro(atx.as_ref()) + fro(xgx.as_ref())).max(f64::MIN_POSITIVE);
    let worst = closed_loop_rightmost(a, g.as_ref(), &x)?;
    Ok(CareSolution {
        x,
        relative_residual,
        iterations,
        closed_loop_max_real_part: worst.re,
    })
}

/// `G = B R^-1 B^T`.
fn input_weight(
    b: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    r_name: &str,
) -> Result<Mat<f64>, ControlError> {
    let llt = r
        .llt(Side::Lower)
        .map_err(|_| ControlError::NotPositiveDefinite {
            what: r_name.to_owned(),
            smallest_eigenvalue: f64::NAN,
        })?;
    let rinv_bt = {
        use faer::linalg::solvers::Solve;
        llt.solve(b.transpose())
    };
    Ok(b * &rinv_bt)
}

/// `X` from the stable invariant subspace of the Hamiltonian
/// `[[A, -G], [-Q, -A^T]]` (its matrix sign function `W`):
/// `[W12; W22 + I] X = -[W11 + I; W21]`, symmetrised; and the sign
/// iteration's count.
fn stable_subspace_solution(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<(Mat<f64>, usize), ControlError> {
    let n = a.nrows();
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in 0..n {
            h[(i, j)] = a[(i, j)];
            h[(i, n + j)] = -g[(i, j)];
            h[(n + i, j)] = -q[(i, j)];
            h[(n + i, n + j)] = -a[(j, i)];
        }
    }
    let (w, iterations) = sign(&h)?;
    let lhs = Mat::<f64>::from_fn(2 * n, n, |i, j| {
        w[(i, n + j)] + if i == n + j { 1.0 } else { 0.0 }
    });
    let mut rhs = Mat::<f64>::from_fn(2 * n, n, |i, j| {
        -(w[(i, j)] + if i == j { 1.0 } else { 0.0 })
    });
    let qr = lhs.col_piv_qr();
    qr.solve_lstsq_in_place_with_conj(faer::Conj::No, rhs.as_mut());
    let x0 = rhs.subrows(0, n).to_owned();
    let x = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (x0[(i, j)] + x0[(j, i)]));
    if !x.norm_max().is_finite() {
        return Err(ControlError::NoStabilizingSolution {
            reason: "the stable invariant subspace of the Hamiltonian is not a graph [I; X] (no stabilizing solution)".to_owned(),
        });
    }
    Ok((x, iterations))
}

/// The rightmost eigenvalue of `A - G X`, refused unless it lies in the
/// open left half-plane (the solution must be stabilizing).
fn closed_loop_rightmost(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    x: &Mat<f64>,
) -> Result<Complex64, ControlError> {
    let closed = a - g * x;
    let ev = closed
        .eigenvalues()
        .map_err(|_| ControlError::NoStabilizingSolution {
            reason: "the eigenvalues of A - G X did not converge".to_owned(),
        })?;
    let worst = ev
        .iter()
        .copied()
        .max_by(|p, q| p.re.total_cmp(&q.re))
        .unwrap_or(Complex64::new(f64::NEG_INFINITY, 0.0));
    if worst.re >= 0.0 || worst.re.is_nan() {
        return Err(ControlError::NoStabilizingSolution {
            reason: format!(
                "the solution leaves A - G X with the eigenvalue {:.6}{:+.6}i: a mode with a non-negative real part is unstabilizable by the input or undetectable by the weights",
                worst.re, worst.im
            ),
        });
    }
    Ok(worst)
}
