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
use crate::device::{Device, LinearPart, Linearization, LtiBlock};
use crate::layout::StateLayout;
use crate::linearize::LinearDynamics;
use crate::params::{MAX_SENSORS, Quantity};

/// The observer inside the running controller.
#[derive(Debug, Clone)]
pub struct RunningObserver {
    dynamics: LinearDynamics,
    /// `L`, row-major (states x sensors).
    gain: Vec<f64>,
    sensors: Vec<PlacedSensor>,
    /// Each displacement sensor's static reading (removed from the output).
    offsets: Vec<f64>,
    /// The plant's layout.
    layout: StateLayout,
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
            layout,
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
    /// `f` clamped to the force limit, if there is one.
    #[inline]
    pub fn limit(&self, f: f64) -> f64 {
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
    /// Its linear model when the force has states of its own (observer,
    /// lag); `None` for a static gain.
    pub block: Option<LtiBlock>,
    /// What a user should know before running it (a stiff observer).
    pub warnings: Vec<String>,
}

impl ActiveController {
    /// Index of the lag state among the controller's own states.
    fn lag_index(&self) -> usize {
        self.observer.as_ref().map_or(0, |_| self.layout.dim())
    }

    /// `-k e`: the law's demand before the actuator.
    #[inline]
    fn demand(&self, plant: &[f64], own: &[f64]) -> f64 {
        let nz = self.layout.dim();
        let mut s = 0.0;
        if self.observer.is_some() {
            for (k, e) in self.gain.iter().zip(&own[..nz]) {
                s += k * e;
            }
        } else {
            for ((k, zi), zs) in self.gain.iter().zip(&plant[..nz]).zip(&self.static_state) {
                s += k * (zi - zs);
            }
        }
        -s
    }

    /// The applied force: the demand through the limit, or the lag state.
    #[inline]
    fn force(&self, plant: &[f64], own: &[f64]) -> f64 {
        if self.actuator.time_constant_s.is_some() {
            // The lag state stays inside the limit in exact arithmetic; the
            // integrator's stages may overshoot it by round-off.
            self.actuator.limit(own[self.lag_index()])
        } else {
            self.actuator.limit(self.demand(plant, own))
        }
    }
}

impl RunningObserver {
    /// `e_hat' = A e_hat + b f + L (y - C e_hat)` into `dxhat`.
    fn derivative(
        &self,
        z: &[f64],
        xhat: &[f64],
        accel: &[f64],
        force: f64,
        dxhat: &mut [f64],
        scratch: &mut [f64],
    ) {
        let layout = self.layout;
        self.dynamics.apply(xhat, force, dxhat, scratch);
        let (u, ud) = (&z[layout.u()], &z[layout.u_dot()]);
        let (hu, hud) = (&xhat[layout.u()], &dxhat[layout.u_dot()]);
        let m = self.sensors.len();
        // Innovations first (they read the estimate's rates before L is added).
        let mut innovation = [0.0f64; MAX_SENSORS];
        for (i, s) in self.sensors.iter().enumerate() {
            let p = &s.point;
            innovation[i] = match s.quantity {
                Quantity::Displacement => p.interpolate(u) - self.offsets[i] - p.interpolate(hu),
                Quantity::Velocity => p.interpolate(ud) - p.interpolate(&xhat[layout.u_dot()]),
                Quantity::Acceleration => p.interpolate(accel) - p.interpolate(hud),
            };
        }
        for (j, d) in dxhat.iter_mut().enumerate() {
            let row = &self.gain[j * m..(j + 1) * m];
            *d += row
                .iter()
                .zip(&innovation[..m])
                .map(|(l, v)| l * v)
                .sum::<f64>();
        }
    }
}

impl Device for ActiveController {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.actuator.point)
    }

    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    #[inline]
    fn forces(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        out[0] = self.force(plant, own);
    }

    #[inline]
    fn demands(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        out[0] = self.demand(plant, own);
    }

    fn force_limit(&self) -> Option<f64> {
        self.actuator.force_limit_n
    }

    fn states(&self) -> usize {
        self.lag_index() + usize::from(self.actuator.time_constant_s.is_some())
    }

    fn state_derivative(
        &self,
        _t: f64,
        plant: &[f64],
        own: &[f64],
        accel: &[f64],
        forces: &[f64],
        d_own: &mut [f64],
        scratch: &mut [f64],
    ) {
        let layout = self.layout;
        let nz = layout.dim();
        if let Some(obs) = &self.observer {
            let (xhat, dxhat) = (&own[..nz], &mut d_own[..nz]);
            obs.derivative(plant, xhat, accel, forces[0], dxhat, scratch);
        }
        if let Some(tau) = self.actuator.time_constant_s {
            let cmd = self.actuator.limit(self.demand(plant, own));
            let i = self.lag_index();
            d_own[i] = (cmd - own[i]) / tau;
        }
    }

    /// Full-state feedback without a lag is linear (a force limit is not:
    /// a W-method tolerates the difference); an observer's or a lag's force is
    /// left explicit.
    fn linear_part(&self) -> LinearPart {
        if self.observer.is_none() && self.actuator.time_constant_s.is_none() {
            LinearPart::feedback(&self.gain, self.actuator.point)
        } else {
            LinearPart::explicit()
        }
    }

    fn linearization(&self) -> Option<Linearization> {
        match &self.block {
            Some(b) => Some(Linearization {
                dashpots: Vec::new(),
                blocks: vec![b.clone()],
            }),
            None => Linearization::of_part(self.linear_part()),
        }
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}
