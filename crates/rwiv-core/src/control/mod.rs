//! Controllers, built from the model and its linearisation: the passive viscous
//! damper ([`PassiveDamper`], Krenk's optimum by default) and the active modal
//! state feedback ([`StateFeedback`], designed by [`design_active`] with the pole
//! placement of Eq. 12). Each implements [`Device`], the force law the
//! nonlinear system takes (`b_c f_c` of Eq. 11); [`build`] makes the device of
//! a case, [`build_devices`] the configured list.
//!
//! Designing computes only what the controller needs; checking a design (the
//! eigenvalues of `A - b k`) is a separate call, [`ActiveDesign::verify_closed_loop`].

mod assess;
mod design;
pub mod feedback;
mod fixed_order;
mod law;
mod lqg;
mod modal;
mod passive;
pub mod riccati;
mod semiactive;

use serde::{Deserialize, Serialize};

pub use assess::{Assessment, assess};
pub use design::{
    ControllerDesign, LinearClosedLoop, RobustnessRow, SIGMA_GRID, apply_design, design_controller,
    run_design, sigma_robustness, wind_robustness,
};
pub use feedback::{closed_loop, controller_block, feedback};
pub use fixed_order::FixedOrderController;
pub use law::{ActiveController, Actuator, RunningObserver};
pub use lqg::{
    Kalman, Lqr, OutputEquation, PlacedSensor, kalman, lqr, lqr_weights, output_equation,
    place_sensors, process_noise,
};
pub use modal::{
    ActiveDesign, ClosedLoop, ControlledMode, Pole, PolePlacement, StateFeedback, design_active,
    design_active_on, place_poles,
};
pub use passive::{PassiveDamper, krenk_optimal_coefficient, krenk_optimal_damping_ratio};
pub use riccati::{CareSolution, solve_care};
pub use semiactive::{
    Bingham, BoucWen, CommandFilter, DeviceTest, EquivalentDamper, MR_CHANNELS, MrDamper, MrModel,
    MrRates, MrState, RunningLaw, SWITCH_OFFSET, Stroke, StrokeRun, StrokeSample, StrokeTestSpec,
    device_test, equivalent_linearization, force_scale, mr_damper, smooth_step, stroke_test,
    switch_argument,
};

pub use crate::device::{Device, Devices};
pub use crate::error::ControlError;

use crate::error::{ParamError, RwivError};
use crate::params::{ControlParams, DesignMethod, DeviceParams, Feedback, Params};
use crate::system::CableRivuletModel;

/// Which control a simulation or sweep point runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum ControlCase {
    /// No damper: the bare cable.
    None,
    /// The passive viscous damper of `Params::damper`.
    Passive,
    /// The active modal controller of `Params::control` (pole placement on the
    /// linearised system, applied to the nonlinear one).
    Active,
    /// The devices listed in `Params::devices` (`[[device]]` in a config),
    /// all at once: e.g. a viscous damper near each support.
    Devices,
    /// The semi-active MR damper of `Params::semiactive` with its law.
    Semiactive,
    /// The fixed-order controller of `Params::tuned` (`rwiv tune`'s result,
    /// `--controller ctrl.json`): one controller at every wind speed.
    Tuned,
}

impl ControlCase {
    /// Every case, in report order.
    pub const ALL: [ControlCase; 3] =
        [ControlCase::None, ControlCase::Passive, ControlCase::Active];

    /// The paper's cases and the configured devices, in report order.
    pub const EVERY: [ControlCase; 6] = [
        ControlCase::None,
        ControlCase::Passive,
        ControlCase::Semiactive,
        ControlCase::Active,
        ControlCase::Tuned,
        ControlCase::Devices,
    ];

    /// The lowercase name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ControlCase::None => "none",
            ControlCase::Passive => "passive",
            ControlCase::Active => "active",
            ControlCase::Devices => "devices",
            ControlCase::Semiactive => "semiactive",
            ControlCase::Tuned => "tuned",
        }
    }
}

impl std::fmt::Display for ControlCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ControlCase {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "none" => Ok(ControlCase::None),
            "passive" => Ok(ControlCase::Passive),
            "active" => Ok(ControlCase::Active),
            "devices" => Ok(ControlCase::Devices),
            "semiactive" => Ok(ControlCase::Semiactive),
            "tuned" => Ok(ControlCase::Tuned),
            other => Err(format!(
                "unknown control case `{other}`: expected one of none, passive, semiactive, active, tuned, devices{}",
                crate::params::lowercase_hint(
                    other,
                    &[
                        "none",
                        "passive",
                        "semiactive",
                        "active",
                        "tuned",
                        "devices"
                    ]
                )
            )),
        }
    }
}

/// The settings of `params` that differ from their defaults yet have no
/// effect on a run of `cases`: an observer's sensors under full-state
/// feedback, LQR weights with a modal design, an actuator limit when no case
/// runs the active controller. One rule on every surface: each is a warning
/// (the CLI's stderr, Python's `UserWarning`), since a config file or a
/// `Params` is shared between runs; settings that contradict each other
/// (a gain row with a design that makes its own) are refused instead.
pub fn inert_settings(params: &Params, cases: &[ControlCase]) -> Vec<String> {
    let active = cases.iter().any(|&c| runs_a_design(params, c));
    let mut out = if active {
        unused_by_the_design(&params.control)
    } else {
        unused_without_control(&params.control, cases)
    };
    out.extend(unused_semiactive(params, cases));
    if params.tuned.is_some() && !cases.contains(&ControlCase::Tuned) {
        out.push(format!(
            "tuned: a fixed-order controller is given (--controller), but no case of this run ({}) runs it: add `tuned` to the cases",
            cases.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
        ));
    }
    out
}

/// Whether `case` runs a `[control]` design: the active controller, an
/// active `[[device]]`, or a clipped-optimal MR damper (which clips the
/// design's force). The one rule for warnings and for the sweep's fixed
/// design.
pub fn runs_a_design(params: &Params, case: ControlCase) -> bool {
    use crate::params::SemiactiveLaw;
    let clipped = |law: Option<SemiactiveLaw>| {
        law.unwrap_or(params.semiactive.law) == SemiactiveLaw::ClippedOptimal
    };
    match case {
        ControlCase::Active => true,
        ControlCase::Semiactive => clipped(None),
        ControlCase::Devices => params.devices.iter().any(|d| match d {
            DeviceParams::Active => true,
            DeviceParams::Mr { law, .. } => clipped(*law),
            DeviceParams::Viscous { .. } => false,
        }),
        ControlCase::None | ControlCase::Passive | ControlCase::Tuned => false,
    }
}

/// `[semiactive]` set while no case runs an MR damper; a clipped-optimal
/// damper's design given an actuator limit or lag (the MR damper is the
/// actuator: they are not used).
fn unused_semiactive(params: &Params, cases: &[ControlCase]) -> Vec<String> {
    use crate::params::{SemiactiveLaw, SemiactiveParams};
    let mr_device = params
        .devices
        .iter()
        .any(|d| matches!(d, DeviceParams::Mr { .. }));
    let runs_mr = cases.contains(&ControlCase::Semiactive)
        || (cases.contains(&ControlCase::Devices) && mr_device);
    let sp = &params.semiactive;
    if !runs_mr {
        return if *sp != SemiactiveParams::default() {
            vec![format!(
                "semiactive: the MR damper's settings are set, but no case of this run ({}) runs it (--cases semiactive, or [[device]] kind = \"mr\"): they are not used",
                cases
                    .iter()
                    .map(|c| c.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )]
        } else {
            Vec::new()
        };
    }
    let a = &params.control.actuator;
    if sp.law == SemiactiveLaw::ClippedOptimal
        && !cases.contains(&ControlCase::Active)
        && (a.force_limit_n.is_some() || a.time_constant_s.is_some())
    {
        return vec!["control.force_limit_n/actuator_time_constant_s: the clipped-optimal MR damper clips its design's force itself (the damper is the actuator): the actuator's limit and lag are not used".to_owned()];
    }
    Vec::new()
}

/// With no case running the active controller: every control setting that
/// differs from its default, in one warning.
fn unused_without_control(c: &ControlParams, cases: &[ControlCase]) -> Vec<String> {
    let d = ControlParams::default();
    // The tuned controller runs through the actuator's limit and lag.
    let tuned = cases.contains(&ControlCase::Tuned);
    let set: Vec<&str> = [
        ("control.design", c.design != d.design),
        ("control.model", c.model != d.model),
        (
            "control.modes/target_damping_ratio/target_poles",
            c.modal != d.modal,
        ),
        ("control.lqr", c.lqr != d.lqr),
        ("control.feedback", c.feedback != d.feedback),
        ("control.sensor", !c.sensors.is_empty()),
        ("control.observer", c.observer != d.observer),
        ("control.design_wind_speed_mps", c.schedule != d.schedule),
        (
            "control.force_limit_n",
            c.actuator.force_limit_n.is_some() && !tuned,
        ),
        (
            "control.actuator_time_constant_s",
            c.actuator.time_constant_s.is_some() && !tuned,
        ),
    ]
    .into_iter()
    .filter_map(|(name, differs)| differs.then_some(name))
    .collect();
    if set.is_empty() {
        return Vec::new();
    }
    let one = set.len() == 1;
    vec![format!(
        "{} only {} on the active controller, and no case of this run ({}) runs it: {} not used",
        set.join(", "),
        if one { "acts" } else { "act" },
        cases
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join(", "),
        if one { "it is" } else { "they are" },
    )]
}

/// With the active controller running: the settings its design and
/// feedback do not read.
fn unused_by_the_design(c: &ControlParams) -> Vec<String> {
    let d = ControlParams::default();
    let mut out = Vec::new();
    if c.feedback == Feedback::State && !c.sensors.is_empty() {
        out.push(format!(
            "control.sensor: {} sensor(s) given, but control.feedback = \"state\" feeds back the full state: they are not read (feedback = \"observer\", --observer, uses them)",
            c.sensors.len()
        ));
    }
    if c.feedback == Feedback::State && c.observer != d.observer {
        out.push("control.observer: the observer's noise model is set, but control.feedback = \"state\" has no observer".to_owned());
    }
    if c.design != DesignMethod::Modal && c.modal != d.modal {
        out.push(format!(
            "control.modes/target_damping_ratio/target_poles/only_add_damping: the modal design's settings, but control.design = \"{}\"",
            c.design.name()
        ));
    }
    if c.design != DesignMethod::Lqr && c.lqr != d.lqr {
        out.push(format!(
            "control.lqr (force_weight, rivulet weights): the LQR weights, but control.design = \"{}\"",
            c.design.name()
        ));
    }
    out
}

/// The device of a case for `model` (`None` for the bare cable): the passive
/// damper of `Params::damper`, the active controller of `Params::control`
/// ([`design_controller`]), or the [`Devices`] of `Params::devices`.
///
/// # Errors
/// A design's failure, or the `devices` case without any `[[device]]`.
pub fn build(
    model: &CableRivuletModel,
    case: ControlCase,
) -> Result<Option<Box<dyn Device>>, RwivError> {
    Ok(match case {
        ControlCase::None => None,
        ControlCase::Passive => Some(Box::new(PassiveDamper::design(model)?)),
        ControlCase::Active => Some(Box::new(design_controller(model)?.controller)),
        ControlCase::Devices => Some(Box::new(build_devices(model)?)),
        ControlCase::Semiactive => {
            let sp = &model.params().semiactive;
            let at = sp.position(&model.params().damper);
            Some(Box::new(semiactive::mr_damper(model, at, sp.law)?))
        }
        ControlCase::Tuned => {
            let t = model.params().tuned.as_ref().ok_or_else(|| {
                ParamError::new(
                    "tuned",
                    "none",
                    "the `tuned` case needs a fixed-order controller (--controller ctrl.json from `rwiv tune`)",
                )
            })?;
            Some(Box::new(FixedOrderController::on(model, t)?))
        }
    })
}

/// The devices of `Params::devices` for `model`, in order.
///
/// # Errors
/// An empty list ([`ParamError`] on `device`), or a member's design failure.
pub fn build_devices(model: &CableRivuletModel) -> Result<Devices, RwivError> {
    let list = &model.params().devices;
    if list.is_empty() {
        return Err(ParamError::new(
            "device",
            "[]",
            "the `devices` case needs at least one [[device]] in the config",
        )
        .into());
    }
    let members = list
        .iter()
        .map(|d| build_device(model, d))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Devices::new(members))
}

/// One device of the config: the registry of device kinds.
fn build_device(model: &CableRivuletModel, d: &DeviceParams) -> Result<Box<dyn Device>, RwivError> {
    Ok(match d {
        DeviceParams::Viscous {
            position_m,
            coefficient,
            target_mode,
        } => Box::new(PassiveDamper::at(
            model,
            *position_m,
            *coefficient,
            *target_mode,
        )?),
        DeviceParams::Active => Box::new(design_controller(model)?.controller),
        DeviceParams::Mr { law, .. } => {
            let at = d.position_m(model.params());
            let law = law.unwrap_or(model.params().semiactive.law);
            Box::new(semiactive::mr_damper(model, at, law)?)
        }
    })
}

/// The dashpots of a case's devices, which enter the plant's `C`: those of
/// the devices' own linear model ([`Device::linearization`]), so the same
/// devices the simulation runs (none for the bare cable; an active case
/// designs its controller to find it has none).
///
/// # Errors
/// As [`build`].
pub fn case_dashpots(
    model: &CableRivuletModel,
    case: ControlCase,
) -> Result<Vec<crate::cable::Dashpot>, RwivError> {
    Ok(build(model, case)?
        .and_then(|d| d.linearization())
        .map_or_else(Vec::new, |l| l.dashpots))
}
