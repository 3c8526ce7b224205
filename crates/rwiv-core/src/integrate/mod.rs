//! Explicit time integration: the problem ([`OdeSystem`]), the options
//! ([`SolverOptions`]) and the outcome ([`Stats`] or an [`IntegrateError`]).
//!
//! Two methods: Dormand-Prince 5(4) with FSAL, Hairer's step-size controller
//! and the 4th-order dense output ([`dopri5`]), and the linearly implicit
//! Rosenbrock-W method ROS34PW2 ([`ros34pw2`]) for systems that can solve with
//! `I - gamma h J` ([`LinearlyImplicit`]).

mod dopri5;
mod driver;
mod rosenbrock;

pub use dopri5::{TABLEAU, Tableau, dopri5};
pub use rosenbrock::{
    LinearlyImplicit, ROS34PW2_ALPHA, ROS34PW2_B, ROS34PW2_BHAT, ROS34PW2_GAMMA, ROS34PW2_GAMMAS,
    Ros34pw2, ros34pw2,
};

pub use crate::error::IntegrateError;

/// A first-order system `dy/dt = f(t, y)`.
///
/// `rhs` takes `&mut self` so that an implementation can keep its scratch buffers
/// and never allocate while integrating.
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Writes `f(t, y)` into `dydt` (both of length [`OdeSystem::dim`]).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// True when the caller asked the integration to stop (Ctrl-C); polled every
    /// [`INTERRUPT_POLL_STEPS`] steps. Default: never.
    fn interrupted(&self) -> bool {
        false
    }
}

/// Steps between two polls of [`OdeSystem::interrupted`] (cheap: one atomic load).
pub const INTERRUPT_POLL_STEPS: u64 = 64;

/// Steps after which the step-count guard projects the total from the average
/// step so far (see [`crate::IntegrateError::StepCollapse`]).
pub const PROJECTION_AFTER_STEPS: u64 = 20_000;

/// What an output observer returns: `()` to go on, or a `Result` whose error
/// stops the integration (a divergence guard).
pub trait Observation {
    /// The observer's verdict.
    fn verdict(self) -> Result<(), IntegrateError>;
}

impl Observation for () {
    #[inline]
    fn verdict(self) -> Result<(), IntegrateError> {
        Ok(())
    }
}

impl Observation for Result<(), IntegrateError> {
    #[inline]
    fn verdict(self) -> Result<(), IntegrateError> {
        self
    }
}

/// Reports the requested output times at or before `t0` (the initial state)
/// and returns the index of the first one after it.
pub(crate) fn observe_start<R: Observation>(
    t0: f64,
    y: &[f64],
    t_out: &[f64],
    observe: &mut impl FnMut(f64, &[f64]) -> R,
) -> Result<usize, IntegrateError> {
    let mut out_idx = 0;
    while out_idx < t_out.len() && t_out[out_idx] <= t0 {
        observe(t_out[out_idx], y).verdict()?;
        out_idx += 1;
    }
    Ok(out_idx)
}

/// How the step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// Adaptive: Hairer's PI controller on the scaled error norm (the default).
    Adaptive,
    /// Fixed step `h` \[s\] (the last step is shortened to land on the end time);
    /// for convergence studies.
    Fixed(f64),
}

/// Integrator settings, for every method (one driver runs them all). The
/// defaults are rtol = 1e-6, atol = 1e-9 and each method's own step-size
/// controller: DOPRI5's (Hairer's PI controller, safety 0.9, step factor in
/// [0.2, 10], beta = 0.04) and ROS34PW2's (the integral controller, safety 0.9,
/// step factor in [0.2, 6]); a value set here replaces the method's.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest number of steps (accepted and rejected).
    pub max_steps: u64,
    /// Largest step \[s\]; `None`: the whole interval.
    pub max_step: Option<f64>,
    /// First step \[s\]; `None`: Hairer's starting-step estimate.
    pub initial_step: Option<f64>,
    /// Adaptive or fixed steps.
    pub step_control: StepControl,
    /// Safety factor of the controller, in (0, 1]; `None`: the method's.
    pub safety: Option<f64>,
    /// Smallest step-size factor per step, in (0, 1]; `None`: the method's.
    pub fac_min: Option<f64>,
    /// Largest step-size factor per step, `>= 1`; `None`: the method's.
    pub fac_max: Option<f64>,
    /// PI stabilisation exponent, in (-1, 1] (0 gives the classical I
    /// controller); `None`: the method's (ROS34PW2 then runs Hairer's PI
    /// controller instead of its integral one).
    pub beta: Option<f64>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 20_000_000,
            max_step: None,
            initial_step: None,
            step_control: StepControl::Adaptive,
            safety: None,
            fac_min: None,
            fac_max: None,
            beta: None,
        }
    }
}

/// Work done by one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Right-hand-side evaluations (including the starting-step estimate).
    pub n_rhs: u64,
    /// Accepted steps.
    pub n_accepted: u64,
    /// Rejected steps (not counting rejections before the first accepted step, as in
    /// Hairer's code).
    pub n_rejected: u64,
    /// Preparations of `I - gamma h J` (ROS34PW2: one per step; 0 for DOPRI5).
    pub n_jacobians: u64,
    /// Linear solves with `I - gamma h J` (ROS34PW2: four per step).
    pub n_solves: u64,
}
