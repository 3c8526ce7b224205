//! The passive linear viscous (oil) damper and Krenk's optimum.

use super::{Controller, Placement};

/// Krenk's optimal coefficient \[N s/m\] of a viscous damper at distance `a` \[m\]
/// from a support of a taut cable, tuned to mode `n`:
/// `c_opt = sqrt(T mu) L / (n pi a)` (S. Krenk, *Vibrations of a taut cable with an
/// external damper*, J. Appl. Mech. 67, 2000, Eq. 27; asymptotic for small a/L).
pub fn krenk_optimal_coefficient(
    tension: f64,
    mass_per_length: f64,
    length: f64,
    a: f64,
    n: usize,
) -> f64 {
    (tension * mass_per_length).sqrt() * length / (n as f64 * std::f64::consts::PI * a)
}

/// Krenk's asymptotic maximum damping ratio `zeta_max = a / (2 L)` reached with
/// [`krenk_optimal_coefficient`].
pub fn krenk_optimal_damping_ratio(length: f64, a: f64) -> f64 {
    0.5 * a / length
}

/// A dashpot between the cable and the ground: `f = -c u'(x_a)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveDamper {
    /// Where it acts.
    pub placement: Placement,
    /// `c` \[N s/m\].
    pub coefficient: f64,
    /// Index of the node's velocity in the state vector.
    velocity_index: usize,
    /// Whether `coefficient` was Krenk's optimum, and for which mode.
    pub optimal_for_mode: Option<usize>,
}

impl PassiveDamper {
    /// A damper of coefficient `c` at `placement`; `velocity_offset` is the index of
    /// the first nodal velocity in the state vector.
    pub fn new(
        placement: Placement,
        coefficient: f64,
        velocity_offset: usize,
        optimal_for_mode: Option<usize>,
    ) -> Self {
        PassiveDamper {
            placement,
            coefficient,
            velocity_index: velocity_offset + placement.node,
            optimal_for_mode,
        }
    }
}

impl Controller for PassiveDamper {
    fn node(&self) -> usize {
        self.placement.node
    }

    #[inline]
    fn force(&self, _t: f64, z: &[f64]) -> f64 {
        -self.coefficient * z[self.velocity_index]
    }

    fn describe(&self) -> String {
        let how = match self.optimal_for_mode {
            Some(n) => format!(" (Krenk optimum for mode {n})"),
            None => String::new(),
        };
        format!(
            "passive viscous damper c = {:.4e} N s/m{how} at node {} (x = {:.3} m from the lower support; requested {:.3} m)",
            self.coefficient,
            self.placement.node + 1,
            self.placement.distance_m,
            self.placement.requested_m
        )
    }
}
