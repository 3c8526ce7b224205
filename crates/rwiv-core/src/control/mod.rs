//! Forces applied to the cable at one node by a damper or an actuator.
//!
//! A [`Controller`] sees the full state `z = [u, theta, u', theta']` and returns the
//! force on the cable at its node; the simulation adds it to the nodal load vector
//! (`b_c f_c` of Eq. 11). The passive viscous damper is one; the active modal
//! controller plugs into the same loop.

mod modal;
mod passive;

use serde::{Deserialize, Serialize};

pub use modal::{
    ActiveDesign, ActiveModalController, ControlError, Pole, PolePlacement, design_active,
    place_poles,
};
pub use passive::{PassiveDamper, krenk_optimal_coefficient, krenk_optimal_damping_ratio};

use crate::cable::Cable;
use crate::error::ModelError;

/// A force law at one free node of the cable.
pub trait Controller: Send + Sync {
    /// The free node (0-based: node 1 of the paper is 0) where the force acts.
    fn node(&self) -> usize;
    /// Force on the cable \[N\] (positive in +y) at time `t` and state `z`.
    fn force(&self, t: f64, z: &[f64]) -> f64;
    /// A one-line description for reports (law, node, distance, coefficient).
    fn describe(&self) -> String;
}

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

/// Where a device near the lower support acts: the free node nearest to the
/// requested distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Free node index (0-based).
    pub node: usize,
    /// Distance of that node from the lower support \[m\] (the one actually used).
    pub distance_m: f64,
    /// The distance asked for \[m\].
    pub requested_m: f64,
}

impl Placement {
    /// The free node nearest to `requested_m` from the lower support.
    pub fn nearest(cable: &Cable, requested_m: f64) -> Result<Placement, ModelError> {
        if !(requested_m.is_finite() && requested_m > 0.0 && requested_m < cable.length) {
            return Err(ModelError::Placement(format!(
                "device position {requested_m} m must lie strictly inside the cable (0, {}) m",
                cable.length
            )));
        }
        let h = cable.element_length();
        let node = ((requested_m / h).round() as usize).clamp(1, cable.free_nodes()) - 1;
        Ok(Placement {
            node,
            distance_m: cable.node_position(node),
            requested_m,
        })
    }
}
