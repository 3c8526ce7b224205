//! The active controller as it runs on the nonlinear cable: a gain row acting
//! on the measured state or on a Kalman observer's estimate, through an
//! actuator with an optional force limit and first-order lag.
//!
//! Controller states, appended to the plant's (see [`crate::Controller`]):
//! the observer's estimate `e_hat` of the deviation `z - z_s` (4N - 2 states,
//! with `feedback = "observer"`), then the actuator force `f_a` (one state,
//! with a lag). The observer sees only the sensor outputs with the static
//! offset removed (as a high-pass filter or a zero-offset calibration does on
//! a real cable): its model is the linearisation it was designed on, not the
//! plant.

use faer::Mat;

use super::lqg::PlacedSensor;
use crate::cable::CablePoint;
use crate::layout::StateLayout;
use crate::linearize::LinearDynamics;
use crate::params::{MAX_SENSORS, Quantity};
use crate::system::Controller;

/// The observer inside the running controller.
#[derive(Debug, Clone)]
pub struct RunningObserver {
    dynamics: LinearDynamics,
    /// `L`, row-major (states x sensors).
    gain: Vec<f64>,
    sensors: Vec<PlacedSensor>,
    /// Each displacement sensor's static reading (removed from the output).
    offsets: Vec<f64>,
}

impl RunningObserver {
    /// An observer with model `dynamics`, gain `l` and `sensors`, on a plant
    /// whose static state is `static_state`.
    pub fn new(
        dynamics: LinearDynamics,
        l: &Mat<f64>,
        sensors: Vec<PlacedSensor>,
        layout: StateLayout,
        static_state: &[f64],
    ) -> Self {
        let us = &static_state[layout.u()];
        let offsets = sensors
            .iter()
            .map(|s| match s.quantity {
                Quantity::Displacement => s.point.interpolate(us),
                _ => 0.0,
            })
            .collect();
        let gain = (0..l.nrows())
            .flat_map(|i| (0..l.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| l[(i, j)])
            .collect();
        RunningObserver {
            dynamics,
            gain,
            sensors,
            offsets,
        }
    }
}

/// Where the force limit and lag sit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Where the force acts.
    pub point: CablePoint,
    /// `|f| <= f_max` \[N\].
    pub force_limit_n: Option<f64>,
    /// `tau f' = f_cmd - f` \[s\].
    pub time_constant_s: Option<f64>,
}

impl Actuator {
    #[inline]
    fn limit(&self, f: f64) -> f64 {
        match self.force_limit_n {
            Some(m) => f.clamp(-m, m),
            None => f,
        }
    }
}

/// An active state-feedback law `f = -k e`, on the measured deviation or the
/// observer's estimate, through an [`Actuator`].
#[derive(Debug, Clone)]
pub struct ActiveController {
    /// The gain row `k`.
    pub gain: Vec<f64>,
    /// The plant's static state `z_s` (the deviation's origin).
    pub static_state: Vec<f64>,
    /// The plant's layout.
    pub layout: StateLayout,
    /// The actuator.
    pub actuator: Actuator,
    /// The observer (`None`: full-state feedback).
    pub observer: Option<RunningObserver>,
    /// The one-line description for reports.
    pub description: String,
}

impl ActiveController {
    /// Index of the lag state in the whole state.
    fn lag_index(&self) -> usize {
        self.layout.dim() + self.observer.as_ref().map_or(0, |_| self.layout.dim())
    }
}

impl Controller for ActiveController {
    fn point(&self) -> &CablePoint {
        &self.actuator.point
    }

    #[inline]
    fn demand(&self, _t: f64, z: &[f64]) -> f64 {
        let nz = self.layout.dim();
        let mut s = 0.0;
        if self.observer.is_some() {
            for (k, e) in self.gain.iter().zip(&z[nz..2 * nz]) {
                s += k * e;
            }
        } else {
            for ((k, zi), zs) in self.gain.iter().zip(&z[..nz]).zip(&self.static_state) {
                s += k * (zi - zs);
            }
        }
        -s
    }

    #[inline]
    fn force(&self, t: f64, z: &[f64]) -> f64 {
        if self.actuator.time_constant_s.is_some() {
            // The lag state stays inside the limit in exact arithmetic; the
            // integrator's stages may overshoot it by round-off.
            self.actuator.limit(z[self.lag_index()])
        } else {
            self.actuator.limit(self.demand(t, z))
        }
    }

    fn force_limit(&self) -> Option<f64> {
        self.actuator.force_limit_n
    }

    fn states(&self) -> usize {
        self.lag_index() - self.layout.dim() + usize::from(self.actuator.time_constant_s.is_some())
    }

    fn state_derivative(
        &self,
        t: f64,
        z: &[f64],
        accel: &[f64],
        force: f64,
        dx: &mut [f64],
        scratch: &mut [f64],
    ) {
        let layout = self.layout;
        let nz = layout.dim();
        if let Some(obs) = &self.observer {
            let (xhat, dxhat) = (&z[nz..2 * nz], &mut dx[..nz]);
            obs.dynamics.apply(xhat, force, dxhat, scratch);
            let (u, ud) = (&z[layout.u()], &z[layout.u_dot()]);
            let (hu, hud) = (&xhat[layout.u()], &dxhat[layout.u_dot()]);
            let m = obs.sensors.len();
            // Innovations first (they read the estimate's rates before L is added).
            let mut innovation = [0.0f64; MAX_SENSORS];
            for (i, s) in obs.sensors.iter().enumerate() {
                let p = &s.point;
                innovation[i] = match s.quantity {
                    Quantity::Displacement => p.interpolate(u) - obs.offsets[i] - p.interpolate(hu),
                    Quantity::Velocity => p.interpolate(ud) - p.interpolate(&xhat[layout.u_dot()]),
                    Quantity::Acceleration => p.interpolate(accel) - p.interpolate(hud),
                };
            }
            for (j, d) in dxhat.iter_mut().enumerate() {
                let row = &obs.gain[j * m..(j + 1) * m];
                *d += row
                    .iter()
                    .zip(&innovation[..m])
                    .map(|(l, v)| l * v)
                    .sum::<f64>();
            }
        }
        if let Some(tau) = self.actuator.time_constant_s {
            let cmd = self.actuator.limit(self.demand(t, z));
            let i = self.lag_index() - nz;
            dx[i] = (cmd - z[self.lag_index()]) / tau;
        }
    }

    /// Full-state feedback without a lag is linear (a force limit is not:
    /// a W-method tolerates the difference); an observer's or a lag's force is
    /// left explicit.
    fn linear_part(&self) -> crate::system::LinearPart<'_> {
        if self.observer.is_none() && self.actuator.time_constant_s.is_none() {
            crate::system::LinearPart::Feedback {
                gain: &self.gain,
                point: &self.actuator.point,
            }
        } else {
            crate::system::LinearPart::None
        }
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}
