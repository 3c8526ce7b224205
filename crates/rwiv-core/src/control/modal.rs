//! Modal pole placement (paper Eq. 12) and the active modal controller.
//!
//! For controlled open-loop eigenvalues `lambda_j` (a set closed under conjugation)
//! and targets `rho_k`, with `p_j = Psi_j^T b_c`:
//! `g_j = -prod_k (rho_k - lambda_j) / (p_j prod_{k != j} (lambda_k - lambda_j))`,
//! and the force `f_c = -sum_j g_j Psi_j^T z = -k z`. Since `Psi_j^T Phi_i = 0` for
//! every uncontrolled `i`, those eigenvalues stay where they are, and the
//! controlled ones move to the targets (a rank-one update of the modal subsystem).

use num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

use super::Controller;
use crate::error::RwivError;
use crate::linearize::{StateSpace, linearize};
use crate::modal::{ModalDecomposition, ModeInfo, classify, decompose, find_cable_mode};
use crate::params::{DampingTarget, ModeSelection};
use crate::system::CableRivuletModel;

/// Why a modal controller cannot be designed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// The controlled eigenvalues are not closed under conjugation.
    #[error(
        "the controlled eigenvalues are not closed under conjugation: {0} has no conjugate in the set (the gain would be complex)"
    )]
    NotConjugateClosed(String),
    /// The targets are not closed under conjugation.
    #[error("the target poles are not closed under conjugation: {0} has no conjugate in the set")]
    TargetsNotConjugateClosed(String),
    /// Two targets coincide.
    #[error("target poles must be distinct: {0} is repeated")]
    RepeatedTarget(String),
    /// Two controlled eigenvalues coincide.
    #[error("controlled eigenvalues must be distinct: {0} is repeated")]
    RepeatedEigenvalue(String),
    /// As many targets as controlled eigenvalues are needed.
    #[error("{targets} target poles for {controlled} controlled eigenvalues")]
    CountMismatch { targets: usize, controlled: usize },
    /// The actuator cannot move this mode (`|p_j|` ~ 0).
    #[error(
        "mode at {eigenvalue} is uncontrollable from the actuator node {node}: |p_j| = {p:.3e} (relative {relative:.3e})"
    )]
    Uncontrollable {
        eigenvalue: String,
        node: usize,
        p: f64,
        relative: f64,
    },
    /// No cable-dominated pair corresponds to the requested cable mode.
    #[error("no cable-dominated mode of the linearised system matches cable mode {0}")]
    NoSuchMode(usize),
    /// `unstable` was asked for but the open loop is stable.
    #[error(
        "`control.modes = \"unstable\"`: the open-loop system has no eigenvalue with a positive real part"
    )]
    NothingUnstable,
    /// A damping-ratio list of the wrong length.
    #[error("control.target_damping_ratio has {given} values for {modes} selected modes")]
    DampingCount { given: usize, modes: usize },
    /// The decomposition failed.
    #[error(transparent)]
    Modal(#[from] crate::modal::ModalError),
}

fn fmt_c(z: Complex64) -> String {
    format!("{:.6}{:+.6}i", z.re, z.im)
}

/// The gains of Eq. 12 for the controlled eigenvalue indices and the targets.
#[derive(Debug, Clone)]
pub struct PolePlacement {
    /// Indices of the controlled eigenvalues in the decomposition.
    pub controlled: Vec<usize>,
    /// The targets `rho_k` \[1/s\].
    pub targets: Vec<Complex64>,
    /// `g_j` for each controlled eigenvalue.
    pub modal_gains: Vec<Complex64>,
    /// `p_j = Psi_j^T b_c`.
    pub p: Vec<Complex64>,
    /// The real gain row `k = Re(sum_j g_j Psi_j^T)` (`f_c = -k z`).
    pub gain: Vec<f64>,
    /// `max |Im(sum_j g_j Psi_j^T)| / max |k|`: ~1e-16 for a conjugate-closed set.
    pub gain_imag_ratio: f64,
}

/// Relative closeness under which two eigenvalues count as equal or conjugate.
const MATCH_TOL: f64 = 1e-8;

fn close(a: Complex64, b: Complex64) -> bool {
    (a - b).norm() <= MATCH_TOL * a.norm().max(b.norm()).max(1e-12)
}

fn check_conjugate_closed(
    set: &[Complex64],
    err: impl Fn(String) -> ControlError,
) -> Result<(), ControlError> {
    for &z in set {
        if !set.iter().any(|&w| close(w, z.conj())) {
            return Err(err(fmt_c(z)));
        }
    }
    Ok(())
}

/// Eq. 12 for eigenvalues `controlled` of `dec` (closed under conjugation) moved to
/// `targets` (closed under conjugation, distinct) by a force through `b`.
pub fn place_poles(
    dec: &ModalDecomposition,
    b: &[f64],
    controlled: &[usize],
    targets: &[Complex64],
    actuator_node: usize,
) -> Result<PolePlacement, ControlError> {
    let n = dec.eigenvalues.len();
    if targets.len() != controlled.len() {
        return Err(ControlError::CountMismatch {
            targets: targets.len(),
            controlled: controlled.len(),
        });
    }
    let lam: Vec<Complex64> = controlled.iter().map(|&j| dec.eigenvalues[j]).collect();
    check_conjugate_closed(&lam, ControlError::NotConjugateClosed)?;
    check_conjugate_closed(targets, ControlError::TargetsNotConjugateClosed)?;
    for (i, &t) in targets.iter().enumerate() {
        if targets[..i].iter().any(|&u| close(u, t)) {
            return Err(ControlError::RepeatedTarget(fmt_c(t)));
        }
    }
    for (i, &l) in lam.iter().enumerate() {
        if lam[..i].iter().any(|&u| close(u, l)) {
            return Err(ControlError::RepeatedEigenvalue(fmt_c(l)));
        }
    }
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut p = Vec::with_capacity(lam.len());
    for &j in controlled {
        let pj: Complex64 = (0..n).map(|i| dec.left[(i, j)] * b[i]).sum();
        let psi_norm = (0..n)
            .map(|i| dec.left[(i, j)].norm_sqr())
            .sum::<f64>()
            .sqrt();
        let relative = pj.norm() / (psi_norm * b_norm).max(1e-300);
        if relative < 1e-10 {
            return Err(ControlError::Uncontrollable {
                eigenvalue: fmt_c(dec.eigenvalues[j]),
                node: actuator_node + 1,
                p: pj.norm(),
                relative,
            });
        }
        p.push(pj);
    }
    let modal_gains: Vec<Complex64> = (0..lam.len())
        .map(|j| {
            let num: Complex64 = targets.iter().map(|&r| r - lam[j]).product();
            let den: Complex64 = (0..lam.len())
                .filter(|&k| k != j)
                .map(|k| lam[k] - lam[j])
                .product();
            -num / (p[j] * den)
        })
        .collect();
    let mut row = vec![Complex64::new(0.0, 0.0); n];
    for (g, &j) in modal_gains.iter().zip(controlled) {
        for (i, r) in row.iter_mut().enumerate() {
            *r += g * dec.left[(i, j)];
        }
    }
    let gain: Vec<f64> = row.iter().map(|z| z.re).collect();
    let kmax = gain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let imax = row.iter().fold(0.0f64, |m, v| m.max(v.im.abs()));
    Ok(PolePlacement {
        controlled: controlled.to_vec(),
        targets: targets.to_vec(),
        modal_gains,
        p,
        gain,
        gain_imag_ratio: if kmax > 0.0 { imax / kmax } else { 0.0 },
    })
}

/// Full-state feedback `f_c = -k (z - z_s)` at one node: the active modal controller
/// applied to the nonlinear system.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveModalController {
    /// The gain row `k` (4N - 2).
    pub gain: Vec<f64>,
    /// The static state `z_s` the design linearised about.
    pub static_state: Vec<f64>,
    /// The actuator's free node (0-based).
    pub node: usize,
    /// The actuator's distance from the lower support \[m\].
    pub distance_m: f64,
    /// What it controls, for reports.
    pub summary: String,
}

impl Controller for ActiveModalController {
    fn node(&self) -> usize {
        self.node
    }

    #[inline]
    fn force(&self, _t: f64, z: &[f64]) -> f64 {
        let mut s = 0.0;
        for ((k, zi), zs) in self.gain.iter().zip(z).zip(&self.static_state) {
            s += k * (zi - zs);
        }
        -s
    }

    fn describe(&self) -> String {
        format!(
            "active modal controller ({}) at node {} (x = {:.3} m from the lower support)",
            self.summary,
            self.node + 1,
            self.distance_m
        )
    }
}

/// Everything `rwiv poles` reports: the linear system, its modes, the design and
/// the closed-loop eigenvalues recomputed from `A - b_c k`.
#[derive(Debug, Clone)]
pub struct ActiveDesign {
    pub state_space: StateSpace,
    pub decomposition: ModalDecomposition,
    /// Open-loop modes, by natural frequency.
    pub open_loop: Vec<ModeInfo>,
    /// The modes that were controlled (a subset of `open_loop`).
    pub controlled_modes: Vec<ModeInfo>,
    /// Selected modes left alone because their open-loop damping already reaches
    /// the target (`control.only_add_damping`).
    pub already_damped: Vec<ModeInfo>,
    pub placement: PolePlacement,
    /// Eigenvalues of `A - b_c k` (recomputed, not assumed).
    pub closed_loop_eigenvalues: Vec<Complex64>,
    pub controller: ActiveModalController,
}

fn nearest(set: &[Complex64], z: Complex64) -> Complex64 {
    *set.iter()
        .min_by(|a, b| (**a - z).norm().total_cmp(&(**b - z).norm()))
        .unwrap_or(&z)
}

impl ActiveDesign {
    /// For each target, the eigenvalue of `A - b k` nearest to it (matched
    /// without relying on eigenvalue order).
    pub fn closed_loop_at_targets(&self) -> Vec<Complex64> {
        self.placement
            .targets
            .iter()
            .map(|&t| nearest(&self.closed_loop_eigenvalues, t))
            .collect()
    }

    /// The largest distance from an uncontrolled open-loop eigenvalue to the
    /// nearest eigenvalue of `A - b k`, relative to its modulus (~1e-10: modal
    /// control leaves them in place).
    pub fn max_relative_shift_of_uncontrolled(&self) -> f64 {
        let ev = &self.decomposition.eigenvalues;
        (0..ev.len())
            .filter(|j| !self.placement.controlled.contains(j))
            .map(|j| {
                (nearest(&self.closed_loop_eigenvalues, ev[j]) - ev[j]).norm()
                    / ev[j].norm().max(1e-12)
            })
            .fold(0.0, f64::max)
    }
}

/// The target pole for a mode at damping ratio `zeta` and the mode's natural
/// frequency (the upper member; a real mode goes to `-|lambda|`).
fn target_for(mode: &ModeInfo, zeta: f64) -> Vec<Complex64> {
    let wn = mode.natural_frequency_rad_s;
    if mode.conjugate.is_none() {
        return vec![Complex64::new(-wn, 0.0)];
    }
    let up = Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
    vec![up, up.conj()]
}

/// Designs the active modal controller of `Params::control` for `model`:
/// linearise (without the passive damper) -> decompose -> select -> place.
///
/// # Example
/// ```
/// use rwiv_core::{AeroData, CableRivuletModel, Params};
/// use rwiv_core::control::design_active;
/// let mut p = Params::default();
/// p.cable.elements = 10;
/// let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
/// let d = design_active(&model).unwrap();
/// // The first-mode pair is unstable open loop and placed at 0.5 % damping.
/// assert!(d.controlled_modes[0].re > 0.0);
/// let target = d.placement.targets[0];
/// assert!(d.closed_loop_eigenvalues.iter().any(|l| (l - target).norm() < 1e-6 * target.norm()));
/// ```
pub fn design_active(model: &CableRivuletModel) -> Result<ActiveDesign, RwivError> {
    let cp = &model.params().control;
    let lin = linearize(model, false)?;
    let dec = decompose(lin.a.as_ref()).map_err(ControlError::from)?;
    let modes = classify(&dec, model.cable().elements);
    let controlled_modes: Vec<ModeInfo> = match &cp.modes {
        ModeSelection::Modes(ns) => ns
            .iter()
            .map(|&n| {
                find_cable_mode(&modes, n)
                    .cloned()
                    .ok_or(ControlError::NoSuchMode(n))
            })
            .collect::<Result<_, _>>()?,
        ModeSelection::Named(_) => {
            let u: Vec<ModeInfo> = modes.iter().filter(|m| m.re > 0.0).cloned().collect();
            if u.is_empty() {
                return Err(ControlError::NothingUnstable.into());
            }
            u
        }
    };
    let (controlled_modes, targets, already_damped) = match &cp.target_poles {
        Some(poles) => (
            controlled_modes,
            poles
                .iter()
                .map(|p| Complex64::new(p[0], p[1]))
                .collect::<Vec<_>>(),
            Vec::new(),
        ),
        None => {
            let zetas: Vec<f64> = match &cp.target_damping_ratio {
                DampingTarget::All(z) => vec![*z; controlled_modes.len()],
                DampingTarget::PerMode(v) => {
                    if v.len() != controlled_modes.len() {
                        return Err(ControlError::DampingCount {
                            given: v.len(),
                            modes: controlled_modes.len(),
                        }
                        .into());
                    }
                    v.clone()
                }
            };
            let (mut keep, mut targets, mut skipped) = (Vec::new(), Vec::new(), Vec::new());
            for (m, z) in controlled_modes.into_iter().zip(zetas) {
                if cp.only_add_damping && m.damping_ratio >= z {
                    skipped.push(m);
                } else {
                    targets.extend(target_for(&m, z));
                    keep.push(m);
                }
            }
            (keep, targets, skipped)
        }
    };
    let mut controlled = Vec::new();
    for m in &controlled_modes {
        controlled.push(m.index);
        if let Some(c) = m.conjugate {
            controlled.push(c);
        }
    }
    let placement = place_poles(&dec, &lin.b, &controlled, &targets, lin.actuator.node)?;
    // Recompute the closed loop: eig(A - b k).
    let nz = lin.a.nrows();
    let closed =
        faer::Mat::<f64>::from_fn(nz, nz, |i, j| lin.a[(i, j)] - lin.b[i] * placement.gain[j]);
    let closed_loop_eigenvalues = closed
        .eigenvalues()
        .map_err(|_| ControlError::Modal(crate::modal::ModalError::NoConvergence { n: nz }))?;
    let summary = if controlled_modes.is_empty() {
        "no force: every selected mode is already damped beyond its target".to_owned()
    } else {
        controlled_modes
            .iter()
            .map(|m| {
                format!(
                    "cable mode {} at {:.4} Hz",
                    m.cable_mode, m.natural_frequency_hz
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let controller = ActiveModalController {
        gain: placement.gain.clone(),
        static_state: lin.static_state.clone(),
        node: lin.actuator.node,
        distance_m: lin.actuator.distance_m,
        summary,
    };
    Ok(ActiveDesign {
        state_space: lin,
        decomposition: dec,
        open_loop: modes,
        controlled_modes,
        already_damped,
        placement,
        closed_loop_eigenvalues,
        controller,
    })
}

/// A complex number for reports (`re`, `im`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pole {
    pub re: f64,
    pub im: f64,
}

impl From<Complex64> for Pole {
    fn from(z: Complex64) -> Self {
        Pole { re: z.re, im: z.im }
    }
}
