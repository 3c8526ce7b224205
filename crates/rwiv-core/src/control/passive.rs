//! The passive linear viscous (oil) damper and Krenk's optimum.

use crate::cable::{CablePoint, Dashpot, TautString};
use crate::device::{Device, LinearPart};
use crate::error::RwivError;
use crate::layout::StateLayout;
use crate::params::DamperCoefficient;
use crate::system::CableRivuletModel;

/// Krenk's optimal coefficient \[N s/m\] of a viscous damper at distance `a` \[m\]
/// from a support of a taut string, tuned to mode `n`:
/// `c_opt = sqrt(T mu) L / (n pi a)` (S. Krenk, *Vibrations of a taut cable with an
/// external damper*, J. Appl. Mech. 67, 2000, Eq. 27; asymptotic for small a/L).
pub fn krenk_optimal_coefficient(string: &TautString, n: usize, a: f64) -> f64 {
    string.impedance() * string.length / (n as f64 * std::f64::consts::PI * a)
}

/// Krenk's asymptotic maximum damping ratio `zeta_max = a / (2 L)` reached with
/// [`krenk_optimal_coefficient`].
pub fn krenk_optimal_damping_ratio(string: &TautString, a: f64) -> f64 {
    0.5 * a / string.length
}

/// A dashpot between the cable and the ground: `f = -c u'(x_a)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PassiveDamper {
    /// Where it acts and its coefficient.
    pub dashpot: Dashpot,
    /// Whether the coefficient is Krenk's optimum, and for which mode.
    pub optimal_for_mode: Option<usize>,
    /// The velocity index in the state vector and the weight of each of the
    /// point's nodes.
    velocity_weights: [(usize, f64); 2],
}

impl PassiveDamper {
    /// The damper of `Params::damper` for `model`: at the free node nearest to
    /// `damper.position_m`; `"optimal"` resolves to Krenk's optimum at the
    /// distance actually used, measured to the nearer support (the string is
    /// symmetric: a damper 3 m from the upper anchorage is tuned as one 3 m from
    /// the lower).
    ///
    /// ```
    /// use rwiv_core::{AeroData, CableRivuletModel, Params};
    /// use rwiv_core::control::PassiveDamper;
    /// let m = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    /// let d = PassiveDamper::design(&m).unwrap();
    /// assert_eq!(d.optimal_for_mode, Some(1));
    /// assert!((d.dashpot.coefficient - 1.21727e5).abs() < 1.0);
    /// ```
    pub fn design(model: &CableRivuletModel) -> Result<Self, RwivError> {
        let d = &model.params().damper;
        Self::at(model, d.position_m, d.coefficient, d.target_mode)
    }

    /// A damper at `position_m` \[m\] from the lower support of `model`'s
    /// cable (placed as `damper.snap_to_node` says), of coefficient
    /// `coefficient`; `"optimal"` is Krenk's optimum for `target_mode` at the
    /// distance to the nearer support (a damper near the upper anchorage is
    /// tuned as its mirror image near the lower).
    ///
    /// # Errors
    /// A position off the cable.
    pub fn at(
        model: &CableRivuletModel,
        position_m: f64,
        coefficient: DamperCoefficient,
        target_mode: usize,
    ) -> Result<Self, RwivError> {
        let snap = model.params().damper.snap_to_node;
        let point = model.cable().locate(position_m, snap)?;
        let (coefficient, optimal_for_mode) = match coefficient {
            DamperCoefficient::Value(c) => (c, None),
            DamperCoefficient::Named(_) => (
                krenk_optimal_coefficient(
                    &model.cable().string(),
                    target_mode,
                    point.support_distance_m(model.cable().length),
                ),
                Some(target_mode),
            ),
        };
        Ok(PassiveDamper {
            dashpot: Dashpot { point, coefficient },
            optimal_for_mode,
            velocity_weights: velocity_weights(&model.layout(), &point),
        })
    }

    /// `c` \[N s/m\].
    pub fn coefficient(&self) -> f64 {
        self.dashpot.coefficient
    }
}

/// The point's velocity `sum_j w_j u'_j` as two (state index, weight) pairs (the
/// second of weight 0 for a single node).
fn velocity_weights(layout: &StateLayout, point: &CablePoint) -> [(usize, f64); 2] {
    let mut out = [(0, 0.0); 2];
    for (slot, (n, w)) in out.iter_mut().zip(point.weights()) {
        *slot = (layout.velocity_index(n), w);
    }
    out
}

impl Device for PassiveDamper {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.dashpot.point)
    }

    #[inline]
    fn forces(&self, _t: f64, z: &[f64], _own: &[f64], out: &mut [f64]) {
        let [(i, a), (j, b)] = self.velocity_weights;
        out[0] = -self.dashpot.coefficient * (a * z[i] + b * z[j]);
    }

    fn linear_part(&self) -> LinearPart {
        LinearPart::dashpot(self.dashpot)
    }

    fn describe(&self) -> String {
        let how = match self.optimal_for_mode {
            Some(n) => format!(" (Krenk optimum for mode {n})"),
            None => String::new(),
        };
        format!(
            "passive viscous damper c = {:.4e} N s/m{how} at {}",
            self.dashpot.coefficient,
            self.dashpot.point.describe()
        )
    }
}
