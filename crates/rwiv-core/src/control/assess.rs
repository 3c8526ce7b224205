//! One assessment of the active controller: designed for a model, then
//! checked on its plant under one rule. `rwiv poles` and Python's
//! `design_controller` render it; neither computes anything of its own.

use num_complex::Complex64;

use super::design::{
    ControllerDesign, LinearClosedLoop, RobustnessRow, sigma_robustness, wind_robustness,
};
use super::design_controller;
use super::modal::{ClosedLoop, Pole};
use crate::error::RwivError;
use crate::linearize::{StateSpace, linearize};
use crate::modal::{ModeInfo, classify, decompose_state_space};
use crate::params::LinearModel;
use crate::system::CableRivuletModel;

/// A controller and what it does on the plant at the model's wind speed.
#[derive(Debug, Clone)]
pub struct Assessment {
    /// The design (gain, observer, the controller the simulation runs).
    pub design: ControllerDesign,
    /// The full linear plant at the model's wind speed (no damper).
    pub plant: StateSpace,
    /// The plant's open-loop modes, by natural frequency.
    pub open_loop: Vec<ModeInfo>,
    /// The closed loop on the plant.
    pub closed_loop: LinearClosedLoop,
    /// The closed loop on the design's own model.
    pub own_closed_loop: LinearClosedLoop,
    /// `eig(A_d - b k)` and, with an observer, `eig(A_d - L C)`.
    pub regulator_poles: Vec<Pole>,
    pub observer_poles: Vec<Pole>,
    /// The modal design's target poles (empty otherwise).
    pub targets: Vec<Pole>,
    /// The plant's closed-loop eigenvalue nearest each target.
    pub closed_loop_at_targets: Vec<Pole>,
    /// The plant's closed-loop eigenvalues with `Re > 0`.
    pub closed_loop_unstable: usize,
    /// The modal design's own check, `eig(A - b k)` against the targets and
    /// the shift of the uncontrolled modes: made when the design's plant is
    /// the one assessed (full model, full-state feedback, the running wind
    /// speed), `None` otherwise.
    pub modal_check: Option<ClosedLoop>,
    /// The closed loop over the plant's rivulet sigma.
    pub sigma_robustness: Vec<RobustnessRow>,
    /// The closed loop over wind speed (empty unless asked for).
    pub wind_robustness: Vec<RobustnessRow>,
}

/// Designs the controller of `Params::control` for `model` and assesses it:
/// the closed loop on the full plant, the nearest pole to each target, the
/// unstable eigenvalues, the modal check (under the rule of
/// [`Assessment::modal_check`]) and the robustness tables over `sigmas`
/// \[rad/s\] and `wind_speeds` \[m/s\] (either may be empty).
///
/// # Errors
/// The design's, a failed linearisation or decomposition.
pub fn assess(
    model: &CableRivuletModel,
    sigmas: &[f64],
    wind_speeds: &[f64],
) -> Result<Assessment, RwivError> {
    let design = design_controller(model)?;
    let plant = linearize(model, &[])?;
    let open_loop = classify(&decompose_state_space(&plant)?)?;
    let closed_loop = design.closed_loop_on(&plant)?;
    let own_closed_loop = design.closed_loop()?;
    let (regulator, observer) = design.separated_poles()?;
    let poles = |v: Vec<Complex64>| -> Vec<Pole> { v.into_iter().map(Into::into).collect() };
    let targets: Vec<Pole> = design
        .modal
        .as_ref()
        .map_or(Vec::new(), |m| poles(m.placement.targets.clone()));
    let closed: Vec<Pole> = closed_loop
        .eigenvalues
        .iter()
        .map(|z| Pole { re: z[0], im: z[1] })
        .collect();
    let nearest = |t: &Pole| {
        *closed
            .iter()
            .min_by(|a, b| {
                (a.re - t.re)
                    .hypot(a.im - t.im)
                    .total_cmp(&(b.re - t.re).hypot(b.im - t.im))
            })
            .unwrap_or(t)
    };
    let own_plant = design.kalman.is_none()
        && design.design_wind_speed == model.wind_speed()
        && model.params().control.model == LinearModel::Full;
    let modal_check = match &design.modal {
        Some(m) if own_plant => Some(m.verify_closed_loop()?),
        _ => None,
    };
    Ok(Assessment {
        sigma_robustness: sigma_robustness(model, &design, sigmas)?,
        wind_robustness: if wind_speeds.is_empty() {
            Vec::new()
        } else {
            wind_robustness(model, &design, wind_speeds)?
        },
        closed_loop_at_targets: targets.iter().map(nearest).collect(),
        closed_loop_unstable: closed.iter().filter(|p| p.re > 0.0).count(),
        targets,
        regulator_poles: poles(regulator),
        observer_poles: poles(observer),
        modal_check,
        design,
        plant,
        open_loop,
        closed_loop,
        own_closed_loop,
    })
}
