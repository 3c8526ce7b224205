//! Controllers, built from the model and its linearisation: the passive viscous
//! damper ([`PassiveDamper`], Krenk's optimum by default) and the active modal
//! state feedback ([`StateFeedback`], designed by [`design_active`] with the pole
//! placement of Eq. 12). Each implements [`Controller`], the force law the
//! nonlinear system takes (`b_c f_c` of Eq. 11).
//!
//! Designing computes only what the controller needs; checking a design (the
//! eigenvalues of `A - b k`) is a separate call, [`ActiveDesign::verify_closed_loop`].

mod design;
mod law;
mod lqg;
mod modal;
mod passive;
pub mod riccati;

use serde::{Deserialize, Serialize};

pub use design::{
    ControllerDesign, LinearClosedLoop, RobustnessRow, SIGMA_GRID, design_controller,
    sigma_robustness, wind_robustness,
};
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

pub use crate::error::ControlError;
pub use crate::system::Controller;

use crate::error::RwivError;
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
}

impl ControlCase {
    /// Every case, in report order.
    pub const ALL: [ControlCase; 3] =
        [ControlCase::None, ControlCase::Passive, ControlCase::Active];

    /// The lowercase name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ControlCase::None => "none",
            ControlCase::Passive => "passive",
            ControlCase::Active => "active",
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
        match s.trim().to_ascii_lowercase().as_str() {
            "none" => Ok(ControlCase::None),
            "passive" => Ok(ControlCase::Passive),
            "active" => Ok(ControlCase::Active),
            other => Err(format!(
                "unknown control case `{other}`: expected one of none, passive, active"
            )),
        }
    }
}

/// The controller of a case for `model` (`None` for the bare cable): the passive
/// damper of `Params::damper`, or the active controller of `Params::control`
/// ([`design_controller`]).
pub fn build(
    model: &CableRivuletModel,
    case: ControlCase,
) -> Result<Option<Box<dyn Controller>>, RwivError> {
    Ok(match case {
        ControlCase::None => None,
        ControlCase::Passive => Some(Box::new(PassiveDamper::design(model)?)),
        ControlCase::Active => Some(Box::new(design_controller(model)?.controller)),
    })
}
