//! Complex eigen-decomposition of the state matrix `A` (faer) with right and left
//! eigenvectors, and the classification of the modes an engineer selects by.
//!
//! Right eigenvectors `Phi_j` (`A Phi_j = lambda_j Phi_j`) come from faer's dense
//! real EVD; the left ones `Psi_j` (`Psi_j^T A = lambda_j Psi_j^T`) are the rows of
//! `Phi^-1`, so they are bi-orthonormal: `Psi_j^T Phi_k = delta_jk`.

use faer::linalg::solvers::{DenseSolveCore, Eigen};
use faer::{Mat, MatRef};
pub use num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

/// Number of elements `N` of a cable-rivulet state matrix of `n = 4N - 2` states.
pub fn elements_of_state_dim(n: usize) -> Option<usize> {
    ((n + 2) % 4 == 0 && n >= 6).then_some((n + 2) / 4)
}

/// A failure of the eigen-decomposition.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModalError {
    /// faer's QR iteration did not converge.
    #[error("the eigen-decomposition of A ({n} x {n}) did not converge")]
    NoConvergence { n: usize },
    /// The matrix has non-finite entries.
    #[error("the state matrix has a non-finite entry at ({row}, {col})")]
    NonFinite { row: usize, col: usize },
    /// The eigenvectors are (numerically) dependent: A is defective.
    #[error(
        "the right eigenvectors of A are numerically dependent (A is defective); modal control needs a diagonalisable A"
    )]
    Defective,
}

/// `A = Phi Lambda Psi^T` with `Psi^T Phi = I`.
#[derive(Debug, Clone)]
pub struct ModalDecomposition {
    /// `lambda_j` \[1/s\].
    pub eigenvalues: Vec<Complex64>,
    /// `Phi`: column j is the right eigenvector of `lambda_j`.
    pub right: Mat<Complex64>,
    /// `Psi`: column j is the left eigenvector of `lambda_j`, scaled so `Psi^T Phi = I`.
    pub left: Mat<Complex64>,
}

/// Decomposes a real square matrix.
///
/// # Example
/// ```
/// use rwiv_core::modal::decompose;
/// let a = faer::mat![[0.0, 1.0], [-4.0, -0.4]];
/// let d = decompose(a.as_ref()).unwrap();
/// assert!(d.eigenvalues.iter().all(|l| (l.re + 0.2).abs() < 1e-12 && (l.im.abs() - 3.96f64.sqrt()).abs() < 1e-12));
/// ```
pub fn decompose(a: MatRef<'_, f64>) -> Result<ModalDecomposition, ModalError> {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            if !a[(i, j)].is_finite() {
                return Err(ModalError::NonFinite { row: i, col: j });
            }
        }
    }
    let evd = Eigen::new_from_real(a).map_err(|_| ModalError::NoConvergence { n })?;
    let right = evd.U().to_owned();
    let eigenvalues: Vec<Complex64> = (0..n).map(|j| evd.S().column_vector()[j]).collect();
    let inv = right.partial_piv_lu().inverse();
    let left = inv.transpose().to_owned();
    for j in 0..n {
        for i in 0..n {
            if !(left[(i, j)].re.is_finite() && left[(i, j)].im.is_finite()) {
                return Err(ModalError::Defective);
            }
        }
    }
    Ok(ModalDecomposition {
        eigenvalues,
        right,
        left,
    })
}

/// What a mode mostly moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// Cable participation >= 0.5.
    Cable,
    /// Rivulet participation > 0.5.
    Rivulet,
}

/// One mode: a conjugate pair (or a real eigenvalue) of `A`, classified.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeInfo {
    /// Index of the member with `Im >= 0` in [`ModalDecomposition::eigenvalues`].
    pub index: usize,
    /// Index of its conjugate (`None` for a real eigenvalue).
    pub conjugate: Option<usize>,
    /// `Re(lambda)` \[1/s\] (positive: the mode grows).
    pub re: f64,
    /// `Im(lambda)` \[rad/s\] (>= 0).
    pub im: f64,
    /// `omega_n = |lambda|` \[rad/s\].
    pub natural_frequency_rad_s: f64,
    /// `omega_n / 2 pi` \[Hz\].
    pub natural_frequency_hz: f64,
    /// `zeta = -Re(lambda) / |lambda|` (negative: negative damping).
    pub damping_ratio: f64,
    /// Share of the cable states in the mode's participation factors
    /// `|Psi_ij Phi_ij|` (invariant to the units of the states).
    pub cable_participation: f64,
    /// Cable- or rivulet-dominated.
    pub kind: ModeKind,
    /// Cable mode number `n` whose shape `sin(n pi x / L)` best matches the cable
    /// displacement part (highest MAC).
    pub cable_mode: usize,
    /// That MAC, in [0, 1].
    pub mac: f64,
}

/// Relative tolerance below which an imaginary part counts as zero.
const REAL_TOL: f64 = 1e-9;

/// Groups the eigenvalues into conjugate pairs and classifies each, sorted by
/// natural frequency, for a state `[u (N-1), theta (N), u', theta']` of `N`
/// elements (`4N - 2` states).
pub fn classify(dec: &ModalDecomposition, elements: usize) -> Vec<ModeInfo> {
    let n = dec.eigenvalues.len();
    let nu = elements - 1;
    let nw = nu + elements;
    debug_assert_eq!(n, 2 * nw);
    // FE mode shapes sin(m pi x_k / L) at the free nodes x_k = k L / N.
    let shapes: Vec<Vec<f64>> = (1..=nu)
        .map(|m| {
            (1..=nu)
                .map(|k| (m as f64 * std::f64::consts::PI * k as f64 / elements as f64).sin())
                .collect()
        })
        .collect();
    let mut used = vec![false; n];
    let mut modes = Vec::new();
    for j in 0..n {
        if used[j] {
            continue;
        }
        let lam = dec.eigenvalues[j];
        let is_real = lam.im.abs() <= REAL_TOL * lam.norm().max(1e-300);
        let (index, conjugate) = if is_real {
            (j, None)
        } else {
            // The partner: the unused eigenvalue nearest to conj(lambda).
            let target = lam.conj();
            let partner = (0..n)
                .filter(|&k| k != j && !used[k])
                .min_by(|&a, &b| {
                    (dec.eigenvalues[a] - target)
                        .norm()
                        .total_cmp(&(dec.eigenvalues[b] - target).norm())
                })
                .unwrap_or(j);
            if lam.im >= 0.0 {
                (j, Some(partner))
            } else {
                (partner, Some(j))
            }
        };
        used[index] = true;
        if let Some(c) = conjugate {
            used[c] = true;
        }
        let lam = dec.eigenvalues[index];
        let (mut p_cable, mut p_all) = (0.0, 0.0);
        for i in 0..n {
            let p = (dec.left[(i, index)] * dec.right[(i, index)]).norm();
            p_all += p;
            if i < nu || (nw..nw + nu).contains(&i) {
                p_cable += p;
            }
        }
        let share = if p_all > 0.0 { p_cable / p_all } else { 0.0 };
        let phi_u: Vec<Complex64> = (0..nu).map(|i| dec.right[(i, index)]).collect();
        let norm_u: f64 = phi_u.iter().map(|v| v.norm_sqr()).sum();
        let (mut best, mut best_mac) = (1, 0.0);
        for (m, s) in shapes.iter().enumerate() {
            let dot: Complex64 = phi_u.iter().zip(s).map(|(a, &b)| a * b).sum();
            let ss: f64 = s.iter().map(|v| v * v).sum();
            let mac = if norm_u > 0.0 {
                dot.norm_sqr() / (norm_u * ss)
            } else {
                0.0
            };
            if mac > best_mac {
                best_mac = mac;
                best = m + 1;
            }
        }
        let wn = lam.norm();
        modes.push(ModeInfo {
            index,
            conjugate,
            re: lam.re,
            im: lam.im.abs(),
            natural_frequency_rad_s: wn,
            natural_frequency_hz: wn / (2.0 * std::f64::consts::PI),
            damping_ratio: if wn > 0.0 { -lam.re / wn } else { 0.0 },
            cable_participation: share,
            kind: if share >= 0.5 {
                ModeKind::Cable
            } else {
                ModeKind::Rivulet
            },
            cable_mode: best,
            mac: best_mac,
        });
    }
    modes.sort_by(|a, b| {
        a.natural_frequency_rad_s
            .total_cmp(&b.natural_frequency_rad_s)
    });
    modes
}

/// The cable-dominated mode that best represents cable mode `n` (highest cable
/// participation among those whose best MAC is mode `n`).
pub fn find_cable_mode(modes: &[ModeInfo], n: usize) -> Option<&ModeInfo> {
    modes
        .iter()
        .filter(|m| m.kind == ModeKind::Cable && m.cable_mode == n)
        .max_by(|a, b| (a.cable_participation * a.mac).total_cmp(&(b.cable_participation * b.mac)))
}
