//! Complex eigen-decomposition of the state matrix `A` (faer) with right and left
//! eigenvectors, and the classification of the modes an engineer selects by.
//!
//! Right eigenvectors `Phi_j` (`A Phi_j = lambda_j Phi_j`) come from faer's dense
//! real EVD; the left ones `Psi_j` (`Psi_j^T A = lambda_j Psi_j^T`) are the rows of
//! `Phi^-1`, so they are bi-orthonormal: `Psi_j^T Phi_k = delta_jk`.

use faer::linalg::solvers::{DenseSolveCore, Eigen, Solve};
use faer::{Mat, MatRef};
pub use num_complex::Complex64;
use serde::Serialize;

use crate::cable::{Mesh, fe_mode_shape};
pub use crate::error::ModalError;
use crate::layout::StateLayout;
use crate::linearize::StateSpace;

/// `A = Phi Lambda Psi^T` with `Psi^T Phi = I`.
#[derive(Debug, Clone)]
pub struct ModalDecomposition {
    /// `lambda_j` \[1/s\].
    pub eigenvalues: Vec<Complex64>,
    /// `Phi`: column j is the right eigenvector of `lambda_j`.
    pub right: Mat<Complex64>,
    /// `Psi`: column j is the left eigenvector of `lambda_j`, scaled so `Psi^T Phi = I`.
    pub left: Mat<Complex64>,
    /// The state layout when the matrix is a linearised model's `A` (needed to
    /// classify the modes); `None` for any other matrix.
    pub layout: Option<StateLayout>,
    /// The cable's mesh with the layout (its mode shapes classify the modes).
    pub mesh: Option<Mesh>,
    /// The largest eigenvalue condition number `||Psi_j|| ||Phi_j||` (1 for a
    /// normal matrix; large when eigenvectors are nearly parallel, as at repeated
    /// or clustered eigenvalues).
    pub condition: f64,
}

/// Above this eigenvalue condition number the eigenvectors are numerically
/// dependent: the matrix is treated as defective.
pub const DEFECTIVE_CONDITION: f64 = 1e13;

/// Above this one the modes are too ill-conditioned to be classified reliably.
pub const CLASSIFY_CONDITION: f64 = 1e8;

/// Decomposes the state matrix of a linearised model, keeping its layout so that
/// the modes can be classified.
pub fn decompose_state_space(ss: &StateSpace) -> Result<ModalDecomposition, ModalError> {
    let mut d = decompose(ss.a.as_ref())?;
    d.layout = Some(ss.layout);
    d.mesh = Some(ss.mesh.clone());
    Ok(d)
}

/// Decomposes a real square matrix (no layout: its modes cannot be classified;
/// see [`decompose_state_space`]).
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
    let mut right = evd.U().to_owned();
    let eigenvalues: Vec<Complex64> = (0..n).map(|j| evd.S().column_vector()[j]).collect();
    let mut left = right.partial_piv_lu().inverse().transpose().to_owned();
    let mut condition = eigenvalue_condition(&right, &left);
    if condition.is_nan() || condition > REPAIR_CONDITION {
        // Clusters of (nearly) equal eigenvalues: replace their nearly parallel
        // eigenvectors by a basis of the cluster's invariant subspace.
        let groups = clusters(&eigenvalues);
        for (upper, lower) in conjugate_groups(&eigenvalues, &groups) {
            repair_cluster(a, &eigenvalues, upper, lower, &mut right)?;
        }
        left = right.partial_piv_lu().inverse().transpose().to_owned();
        condition = eigenvalue_condition(&right, &left);
    }
    if condition.is_nan() || condition > DEFECTIVE_CONDITION {
        return Err(ModalError::Defective { condition });
    }
    Ok(ModalDecomposition {
        eigenvalues,
        right,
        left,
        layout: None,
        mesh: None,
        condition,
    })
}

/// Above this eigenvalue condition number the eigenvectors of clusters are
/// rebuilt ([`repair_cluster`]).
const REPAIR_CONDITION: f64 = 1e8;

/// Relative distance under which two eigenvalues belong to one cluster.
const CLUSTER_TOL: f64 = 1e-4;

/// Groups of at least two eigenvalues that lie (transitively) within
/// `CLUSTER_TOL |lambda|` of each other.
fn clusters(eigenvalues: &[Complex64]) -> Vec<Vec<usize>> {
    let n = eigenvalues.len();
    let mut group: Vec<usize> = (0..n).collect();
    fn root(g: &mut [usize], mut i: usize) -> usize {
        while g[i] != i {
            g[i] = g[g[i]];
            i = g[i];
        }
        i
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eigenvalues[i].im.total_cmp(&eigenvalues[j].im));
    for (k, &i) in order.iter().enumerate() {
        let li = eigenvalues[i];
        let tol = CLUSTER_TOL * li.norm().max(1e-12);
        for &j in &order[k + 1..] {
            let lj = eigenvalues[j];
            if lj.im - li.im > tol {
                break;
            }
            if (li - lj).norm() <= tol {
                let (ri, rj) = (root(&mut group, i), root(&mut group, j));
                group[ri] = rj;
            }
        }
    }
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for i in 0..n {
        let r = root(&mut group, i);
        let k = *seen.entry(r).or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[k].push(i);
    }
    out.retain(|c| c.len() >= 2);
    out
}

fn mean_of(eigenvalues: &[Complex64], group: &[usize]) -> Complex64 {
    group.iter().map(|&j| eigenvalues[j]).sum::<Complex64>() / group.len() as f64
}

/// Each group in the upper half-plane with its mirror image (same size, mean
/// at the conjugate), or alone (a self-conjugate group on the real axis, or one
/// without a mirror).
fn conjugate_groups<'g>(
    eigenvalues: &[Complex64],
    groups: &'g [Vec<usize>],
) -> Vec<(&'g [usize], Option<&'g [usize]>)> {
    let mut out = Vec::new();
    let mut paired = vec![false; groups.len()];
    for g in groups {
        let mean = mean_of(eigenvalues, g);
        let tol = CLUSTER_TOL * mean.norm().max(1e-12);
        if mean.im < -tol {
            continue;
        }
        let mirror = (mean.im > tol)
            .then(|| {
                (0..groups.len()).find(|&k| {
                    !paired[k]
                        && groups[k].len() == g.len()
                        && (mean_of(eigenvalues, &groups[k]) - mean.conj()).norm() <= tol
                })
            })
            .flatten();
        if let Some(k) = mirror {
            paired[k] = true;
        }
        out.push((g.as_slice(), mirror.map(|k| groups[k].as_slice())));
    }
    // Lower groups without a mirror are repaired alone.
    for (k, g) in groups.iter().enumerate() {
        let mean = mean_of(eigenvalues, g);
        if mean.im < -CLUSTER_TOL * mean.norm().max(1e-12) && !paired[k] {
            out.push((g.as_slice(), None));
        }
    }
    out
}

/// Replaces the eigenvector columns of `cluster` (and of its conjugate
/// cluster) by an orthonormal basis of the invariant subspace of its
/// eigenvalues, from block inverse iteration with `(A - mu I)` at the cluster's
/// mean (shifted off it by a hair so the factorisation stays regular).
///
/// # Errors
/// [`ModalError::DefectiveCluster`] when `A` restricted to that subspace is
/// not (close to) a multiple of the identity plus the cluster's spread: a
/// Jordan block, which has no eigenvector basis to repair.
fn repair_cluster(
    a: MatRef<'_, f64>,
    eigenvalues: &[Complex64],
    cluster: &[usize],
    mirror: Option<&[usize]>,
    right: &mut Mat<Complex64>,
) -> Result<(), ModalError> {
    let n = a.nrows();
    let m = cluster.len();
    let mean = mean_of(eigenvalues, cluster);
    let mu = mean + Complex64::new(1e-9, 1e-9) * mean.norm().max(1.0);
    let shifted = Mat::<Complex64>::from_fn(n, n, |i, j| {
        let v = Complex64::new(a[(i, j)], 0.0);
        if i == j { v - mu } else { v }
    });
    let lu = shifted.partial_piv_lu();
    // A deterministic start that is not in any special subspace.
    let mut basis = Mat::<Complex64>::from_fn(n, m, |i, k| {
        let t = (i * 7919 + k * 104_729) as f64;
        Complex64::new(
            (t * 0.618_033_988_7).fract() - 0.5,
            (t * 0.414_213_562_3).fract() - 0.5,
        )
    });
    for _ in 0..4 {
        let x = lu.solve(&basis);
        basis = x.qr().compute_thin_Q();
    }
    // B = U^H A U = U^H (A - mu I) U + mu I must be mean I up to the spread.
    let b = basis.adjoint() * (&shifted * &basis);
    let spread = cluster
        .iter()
        .map(|&j| (eigenvalues[j] - mean).norm())
        .fold(0.0f64, f64::max);
    let mut departure = 0.0f64;
    for k in 0..m {
        for l in 0..m {
            let d = if k == l {
                b[(l, k)] + mu - mean
            } else {
                b[(l, k)]
            };
            departure = departure.max(d.norm());
        }
    }
    if departure.is_nan() || departure > 1e4 * spread + 1e-8 * mean.norm().max(1.0) {
        return Err(ModalError::DefectiveCluster {
            eigenvalue: format!("{:.6}{:+.6}i", mean.re, mean.im),
            size: m,
            departure,
        });
    }
    for (k, &j) in cluster.iter().enumerate() {
        for i in 0..n {
            right[(i, j)] = basis[(i, k)];
        }
    }
    // The mirror cluster's subspace is the conjugate one.
    for (k, &j) in mirror.unwrap_or(&[]).iter().enumerate() {
        for i in 0..n {
            right[(i, j)] = basis[(i, k)].conj();
        }
    }
    Ok(())
}

/// `max_j ||Psi_j|| ||Phi_j||` (infinite if an entry is not finite).
fn eigenvalue_condition(right: &Mat<Complex64>, left: &Mat<Complex64>) -> f64 {
    let norm = |m: &Mat<Complex64>, j: usize| -> f64 {
        (0..m.nrows())
            .map(|i| m[(i, j)].norm_sqr())
            .sum::<f64>()
            .sqrt()
    };
    let mut worst = 0.0f64;
    for j in 0..right.ncols() {
        let c = norm(right, j) * norm(left, j);
        if !c.is_finite() {
            return f64::INFINITY;
        }
        worst = worst.max(c);
    }
    worst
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

/// `p_j = Psi_j^T b` of mode `j` and its size relative to `|Psi_j| |b|`: how
/// much an input `b` moves the mode (0: uncontrollable from it).
pub fn input_participation(dec: &ModalDecomposition, j: usize, b: &[f64]) -> (Complex64, f64) {
    let n = dec.eigenvalues.len();
    let p: Complex64 = (0..n).map(|i| dec.left[(i, j)] * b[i]).sum();
    let psi = (0..n)
        .map(|i| dec.left[(i, j)].norm_sqr())
        .sum::<f64>()
        .sqrt();
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    (p, p.norm() / (psi * b_norm).max(f64::MIN_POSITIVE))
}

/// Relative tolerance below which an imaginary part counts as zero.
const REAL_TOL: f64 = 1e-9;

/// Groups the eigenvalues into conjugate pairs (or single real eigenvalues):
/// `(index of the member with Im >= 0, index of its conjugate)`.
fn conjugate_pairs(eigenvalues: &[Complex64]) -> Vec<(usize, Option<usize>)> {
    let n = eigenvalues.len();
    let mut used = vec![false; n];
    let mut pairs = Vec::new();
    for j in 0..n {
        if used[j] {
            continue;
        }
        let lam = eigenvalues[j];
        let is_real = lam.im.abs() <= REAL_TOL * lam.norm().max(1e-300);
        let pair = if is_real {
            (j, None)
        } else {
            // The partner: the unused eigenvalue nearest to conj(lambda).
            let target = lam.conj();
            let partner = (0..n)
                .filter(|&k| k != j && !used[k])
                .min_by(|&a, &b| {
                    (eigenvalues[a] - target)
                        .norm()
                        .total_cmp(&(eigenvalues[b] - target).norm())
                })
                .unwrap_or(j);
            if lam.im >= 0.0 {
                (j, Some(partner))
            } else {
                (partner, Some(j))
            }
        };
        used[pair.0] = true;
        if let Some(c) = pair.1 {
            used[c] = true;
        }
        pairs.push(pair);
    }
    pairs
}

/// Share of the cable states in the participation factors `|Psi_ij Phi_ij|` of
/// mode `j`.
fn cable_share(dec: &ModalDecomposition, layout: &StateLayout, j: usize) -> f64 {
    let (mut p_cable, mut p_all) = (0.0, 0.0);
    for i in 0..layout.dim() {
        let p = (dec.left[(i, j)] * dec.right[(i, j)]).norm();
        p_all += p;
        if layout.is_cable(i) {
            p_cable += p;
        }
    }
    if p_all > 0.0 { p_cable / p_all } else { 0.0 }
}

/// The FE cable mode (1-based) whose shape best matches the displacement part of
/// eigenvector `j`, and that MAC.
fn best_cable_mode(dec: &ModalDecomposition, shapes: &[Vec<f64>], j: usize) -> (usize, f64) {
    let nu = shapes.len();
    let phi_u: Vec<Complex64> = (0..nu).map(|i| dec.right[(i, j)]).collect();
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
    (best, best_mac)
}

/// Groups the eigenvalues into conjugate pairs and classifies each, sorted by
/// natural frequency. Needs the layout of a linearised model
/// ([`decompose_state_space`]).
///
/// # Errors
/// [`ModalError::NoStateLayout`] for a decomposition of a bare matrix,
/// [`ModalError::LayoutMismatch`] if the layout does not fit it.
pub fn classify(dec: &ModalDecomposition) -> Result<Vec<ModeInfo>, ModalError> {
    let n = dec.eigenvalues.len();
    let layout = dec.layout.ok_or(ModalError::NoStateLayout { dim: n })?;
    if layout.dim() != n {
        return Err(ModalError::LayoutMismatch {
            layout: layout.dim(),
            dim: n,
        });
    }
    // The mesh's mode shapes (the uniform mesh's without one).
    let shapes: Vec<Vec<f64>> = (1..=layout.cable_dofs())
        .map(|m| match &dec.mesh {
            Some(mesh) => mesh.mode_shape(m),
            None => fe_mode_shape(layout.elements(), m),
        })
        .collect();
    let mut modes: Vec<ModeInfo> = conjugate_pairs(&dec.eigenvalues)
        .into_iter()
        .map(|(index, conjugate)| {
            let lam = dec.eigenvalues[index];
            let share = cable_share(dec, &layout, index);
            let (cable_mode, mac) = best_cable_mode(dec, &shapes, index);
            let wn = lam.norm();
            ModeInfo {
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
                cable_mode,
                mac,
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        a.natural_frequency_rad_s
            .total_cmp(&b.natural_frequency_rad_s)
    });
    Ok(modes)
}

/// The modal assurance criterion of two complex vectors,
/// `|u^H v|^2 / (|u|^2 |v|^2)` in [0, 1] (0 if either is zero).
pub fn mac(u: &[Complex64], v: &[Complex64]) -> f64 {
    let dot: Complex64 = u.iter().zip(v).map(|(a, b)| a.conj() * b).sum();
    let nu: f64 = u.iter().map(|x| x.norm_sqr()).sum();
    let nv: f64 = v.iter().map(|x| x.norm_sqr()).sum();
    if nu > 0.0 && nv > 0.0 {
        dot.norm_sqr() / (nu * nv)
    } else {
        0.0
    }
}

/// The cable-dominated mode that best represents cable mode `n` (highest cable
/// participation among those whose best MAC is mode `n`).
pub fn find_cable_mode(modes: &[ModeInfo], n: usize) -> Option<&ModeInfo> {
    modes
        .iter()
        .filter(|m| m.kind == ModeKind::Cable && m.cable_mode == n)
        .max_by(|a, b| (a.cable_participation * a.mac).total_cmp(&(b.cable_participation * b.mac)))
}
