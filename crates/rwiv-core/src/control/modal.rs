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

use crate::cable::CablePoint;
use crate::device::{Device, LinearPart};
use crate::error::{ControlError, ModalError, RwivError};
use crate::layout::{FreeNode, StateLayout};
use crate::linearize::{StateSpace, linearize};
use crate::modal::{
    CLASSIFY_CONDITION, ModalDecomposition, ModeInfo, classify, decompose_state_space,
    find_cable_mode, input_participation,
};
use crate::params::{ControlParams, DampingTarget, ModeSelection};
use crate::system::CableRivuletModel;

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

/// The controlled eigenvalues and the targets: each closed under conjugation,
/// each without repeats.
fn check_sets(lam: &[Complex64], targets: &[Complex64]) -> Result<(), ControlError> {
    check_conjugate_closed(lam, ControlError::NotConjugateClosed)?;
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
    Ok(())
}

/// Eq. 12 for eigenvalues `controlled` of `dec` (closed under conjugation) moved to
/// `targets` (closed under conjugation, distinct) by a force through `b`.
pub fn place_poles(
    dec: &ModalDecomposition,
    b: &[f64],
    controlled: &[usize],
    targets: &[Complex64],
    actuator_node: FreeNode,
) -> Result<PolePlacement, ControlError> {
    let n = dec.eigenvalues.len();
    if targets.len() != controlled.len() {
        return Err(ControlError::CountMismatch {
            targets: targets.len(),
            controlled: controlled.len(),
        });
    }
    let lam: Vec<Complex64> = controlled.iter().map(|&j| dec.eigenvalues[j]).collect();
    check_sets(&lam, targets)?;
    let mut p = Vec::with_capacity(lam.len());
    for &j in controlled {
        let (pj, relative) = input_participation(dec, j, b);
        if relative < 1e-10 {
            return Err(ControlError::Uncontrollable {
                eigenvalue: fmt_c(dec.eigenvalues[j]),
                node: actuator_node.number(),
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

/// A cable mode that a modal design moves, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlledMode {
    /// Cable mode number `n`.
    pub cable_mode: usize,
    /// Open-loop natural frequency \[Hz\].
    pub frequency_hz: f64,
}

/// Full-state feedback `f_c = -k (z - z_s)` at one node: the active modal
/// controller applied to the nonlinear system.
#[derive(Debug, Clone, PartialEq)]
pub struct StateFeedback {
    /// The gain row `k` (one entry per state of `layout`).
    pub gain: Vec<f64>,
    /// The static state `z_s` the design linearised about.
    pub static_state: Vec<f64>,
    /// Where the actuator acts.
    pub actuator: CablePoint,
    /// The layout of `gain` and `static_state`.
    pub layout: StateLayout,
    /// The modes the design moved (empty: no force).
    pub controlled: Vec<ControlledMode>,
}

impl Device for StateFeedback {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.actuator)
    }

    #[inline]
    fn forces(&self, _t: f64, z: &[f64], _own: &[f64], out: &mut [f64]) {
        let mut s = 0.0;
        for ((k, zi), zs) in self.gain.iter().zip(z).zip(&self.static_state) {
            s += k * (zi - zs);
        }
        out[0] = -s;
    }

    fn linear_part(&self) -> LinearPart {
        LinearPart::feedback(&self.gain, self.actuator)
    }

    fn describe(&self) -> String {
        let what = if self.controlled.is_empty() {
            "no force: every selected mode is already damped beyond its target".to_owned()
        } else {
            self.controlled
                .iter()
                .map(|m| format!("cable mode {} at {:.4} Hz", m.cable_mode, m.frequency_hz))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "active modal controller ({what}) at {}",
            self.actuator.describe()
        )
    }
}

/// A design and what it was made from: the linear system, its modes, the
/// selection and the gains.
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
    pub controller: StateFeedback,
}

/// The check of a design: the eigenvalues of `A - b_c k`, recomputed.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// Every eigenvalue of `A - b_c k`.
    pub eigenvalues: Vec<Complex64>,
    /// For each target, the closed-loop eigenvalue nearest to it (matched
    /// without relying on eigenvalue order).
    pub at_targets: Vec<Complex64>,
    /// The largest distance from an uncontrolled open-loop eigenvalue to the
    /// nearest closed-loop one, relative to its modulus (~1e-10: modal control
    /// leaves them in place).
    pub max_relative_shift_of_uncontrolled: f64,
    /// The closed-loop eigenvalues with a positive real part.
    pub unstable: Vec<Complex64>,
}

fn nearest(set: &[Complex64], z: Complex64) -> Complex64 {
    *set.iter()
        .min_by(|a, b| (**a - z).norm().total_cmp(&(**b - z).norm()))
        .unwrap_or(&z)
}

impl ActiveDesign {
    /// The closed-loop state matrix `A - b_c k`.
    pub fn closed_loop_matrix(&self) -> faer::Mat<f64> {
        let (a, b, k) = (
            &self.state_space.a,
            &self.state_space.b,
            &self.placement.gain,
        );
        let nz = a.nrows();
        faer::Mat::<f64>::from_fn(nz, nz, |i, j| a[(i, j)] - b[i] * k[j])
    }

    /// Recomputes the closed loop `eig(A - b_c k)` and matches it against the
    /// targets and the untouched open-loop eigenvalues. For reports and tests
    /// (`rwiv poles`, Python); the simulation does not need it.
    pub fn verify_closed_loop(&self) -> Result<ClosedLoop, ModalError> {
        let closed = self.closed_loop_matrix();
        let nz = closed.nrows();
        let eigenvalues = closed
            .eigenvalues()
            .map_err(|_| ModalError::NoConvergence { n: nz })?;
        let at_targets = self
            .placement
            .targets
            .iter()
            .map(|&t| nearest(&eigenvalues, t))
            .collect();
        let ev = &self.decomposition.eigenvalues;
        let max_relative_shift_of_uncontrolled = (0..ev.len())
            .filter(|j| !self.placement.controlled.contains(j))
            .map(|j| (nearest(&eigenvalues, ev[j]) - ev[j]).norm() / ev[j].norm().max(1e-12))
            .fold(0.0, f64::max);
        let unstable = eigenvalues.iter().copied().filter(|z| z.re > 0.0).collect();
        Ok(ClosedLoop {
            eigenvalues,
            at_targets,
            max_relative_shift_of_uncontrolled,
            unstable,
        })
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

/// Step 1, select: the modes `control.modes` names. A mode not found in an
/// ill-conditioned decomposition (`condition`) is blamed on the conditioning.
fn select_modes(
    cp: &ControlParams,
    modes: &[ModeInfo],
    condition: f64,
) -> Result<Vec<ModeInfo>, ControlError> {
    let missing = |n: usize| {
        if condition > CLASSIFY_CONDITION {
            ControlError::Modal(ModalError::IllConditioned {
                mode: n,
                condition,
                limit: CLASSIFY_CONDITION,
            })
        } else {
            ControlError::NoSuchMode(n)
        }
    };
    match &cp.modal.modes {
        ModeSelection::Modes(ns) => ns
            .iter()
            .map(|&n| find_cable_mode(modes, n).cloned().ok_or_else(|| missing(n)))
            .collect(),
        ModeSelection::Named(_) => {
            let u: Vec<ModeInfo> = modes.iter().filter(|m| m.re > 0.0).cloned().collect();
            if u.is_empty() {
                return Err(ControlError::NothingUnstable);
            }
            Ok(u)
        }
    }
}

/// The selection split into the modes to move, their targets and the modes left
/// alone.
struct Targets {
    moved: Vec<ModeInfo>,
    poles: Vec<Complex64>,
    left_alone: Vec<ModeInfo>,
}

/// Step 2, targets: explicit poles, or the damping ratio of each selected mode
/// at its natural frequency (skipping modes already damped beyond it when
/// `control.only_add_damping`).
fn targets(cp: &ControlParams, selected: Vec<ModeInfo>) -> Result<Targets, ControlError> {
    if let Some(poles) = &cp.modal.target_poles {
        return Ok(Targets {
            moved: selected,
            poles: poles.iter().map(|p| Complex64::new(p[0], p[1])).collect(),
            left_alone: Vec::new(),
        });
    }
    let zetas: Vec<f64> = match &cp.modal.target_damping_ratio {
        DampingTarget::All(z) => vec![*z; selected.len()],
        DampingTarget::PerMode(v) if v.len() == selected.len() => v.clone(),
        DampingTarget::PerMode(v) => {
            return Err(ControlError::DampingCount {
                given: v.len(),
                modes: selected.len(),
            });
        }
    };
    let mut t = Targets {
        moved: Vec::new(),
        poles: Vec::new(),
        left_alone: Vec::new(),
    };
    for (m, z) in selected.into_iter().zip(zetas) {
        if cp.modal.only_add_damping && m.damping_ratio >= z {
            t.left_alone.push(m);
        } else {
            t.poles.extend(target_for(&m, z));
            t.moved.push(m);
        }
    }
    Ok(t)
}

/// The eigenvalue indices of the moved modes (each with its conjugate).
fn eigen_indices(modes: &[ModeInfo]) -> Vec<usize> {
    modes
        .iter()
        .flat_map(|m| std::iter::once(m.index).chain(m.conjugate))
        .collect()
}

/// Designs the active modal controller of `Params::control` for `model`:
/// linearise (without the passive damper) -> decompose -> select -> targets ->
/// place (Eq. 12). Check it with [`ActiveDesign::verify_closed_loop`].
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
/// let cl = d.verify_closed_loop().unwrap();
/// assert!(cl.eigenvalues.iter().any(|l| (l - target).norm() < 1e-6 * target.norm()));
/// ```
pub fn design_active(model: &CableRivuletModel) -> Result<ActiveDesign, RwivError> {
    design_active_on(model, linearize(model, &[])?)
}

/// [`design_active`] on a given linearisation of `model` (e.g.
/// [`crate::linearize_cable_only`]).
pub fn design_active_on(
    model: &CableRivuletModel,
    lin: StateSpace,
) -> Result<ActiveDesign, RwivError> {
    let cp = &model.params().control;
    let dec = decompose_state_space(&lin).map_err(ControlError::from)?;
    let modes = classify(&dec).map_err(ControlError::from)?;
    let t = targets(cp, select_modes(cp, &modes, dec.condition)?)?;
    let controlled = eigen_indices(&t.moved);
    let placement = place_poles(&dec, &lin.b, &controlled, &t.poles, lin.actuator.node)?;
    let controller = StateFeedback {
        gain: placement.gain.clone(),
        static_state: lin.static_state.clone(),
        actuator: lin.actuator,
        layout: lin.layout,
        controlled: t
            .moved
            .iter()
            .map(|m| ControlledMode {
                cable_mode: m.cable_mode,
                frequency_hz: m.natural_frequency_hz,
            })
            .collect(),
    };
    Ok(ActiveDesign {
        state_space: lin,
        decomposition: dec,
        open_loop: modes,
        controlled_modes: t.moved,
        already_damped: t.left_alone,
        placement,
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
