//! # rwiv-core
//!
//! Rain-wind induced vibration (RWIV) of a bridge stay cable: the physics and the
//! numerics of rwiv, without any I/O. It implements the model of *Active Modal
//! Control of Rain-Wind Induced Vibration of Stay Cables* (Sections 2-4).
//!
//! ## The flow
//!
//! 1. [`Params`] (serde, the paper's Table 1 by default) and [`AeroData`] (the
//!    `Cl, Cd(phi)` and `theta0(U0)` tables; the shipped ones are calibrated
//!    surrogates) describe a study. [`Params::validate`] checks every field.
//! 2. [`CableRivuletModel::assemble`] builds, for one mean wind speed `U0`, the FE
//!    cable ([`cable::Cable`]: consistent `M0`, `K0`, Rayleigh `C0`, Eq. 1), the
//!    rivulet oscillators ([`rivulet::Rivulet`], Eqs. 2-4), the quasi-steady load
//!    ([`aero::ElementLoad`], Eqs. 5-7) and the static deflection.
//! 3. [`simulate`] integrates the nonlinear system with the Dormand-Prince 5(4)
//!    integrator of [`integrate`], with no control, or a [`control::Controller`]
//!    such as the [`control::PassiveDamper`] (Krenk's optimum by default), and
//!    returns a [`Simulation`] (time series, integrator [`integrate::Stats`]).
//! 4. [`linearize()`] gives the equivalent linear system of Eqs. 8-11 (`M`, `C`,
//!    `K`, the state matrix `A`, the actuator's `b_c`); [`modal::decompose`] its
//!    eigenvalues with right and left eigenvectors (faer); [`modal::classify`]
//!    names the modes; [`control::place_poles`] computes the gains of Eq. 12, and
//!    [`control::design_active`] does all of it for `Params::control`, handing
//!    back an [`control::ActiveModalController`] that [`simulate_with`] applies
//!    to the nonlinear system ([`ControlCase::Active`] in [`simulate`]).
//! 5. [`sweep()`] runs many wind speeds and cases in parallel and returns one
//!    [`SweepPoint`] (peak, steady and RMS midspan response, peak force) each.
//!
//! ```
//! use rwiv_core::{simulate, AeroData, CableRivuletModel, ControlCase, Params, Record};
//! let mut params = Params::default();
//! params.simulation.duration_s = 5.0;
//! let model = CableRivuletModel::assemble(&params, &AeroData::default(), 9.0)?;
//! let sim = simulate(&model, ControlCase::None, Record::Midspan)?;
//! let s = sim.summary();
//! assert!(s.peak_midspan_m >= 0.005 && s.peak_midspan_m < 0.1);
//! # Ok::<(), rwiv_core::RwivError>(())
//! ```
//!
//! Exact reference solutions used by the tests and benches are in [`exact`].

/// faer, re-exported: the dense matrices of [`linearize()`] and [`modal`] are `faer::Mat`.
pub use faer;

pub mod aero;
pub mod cable;
pub mod control;
pub mod error;
pub mod exact;
pub mod integrate;
pub mod linearize;
pub mod modal;
pub mod params;
pub mod rivulet;
pub mod sweep;
pub mod system;

pub use aero::{AeroCoefficients, AeroData, RivuletEquilibrium, WindGeometry};
pub use control::{ControlCase, Controller, PassiveDamper, Placement};
pub use error::{IntegrateError, ModelError, ParamError, RwivError, TableError};
pub use integrate::{OdeSystem, SolverOptions, Stats, StepControl, dopri5};
pub use linearize::{StateSpace, linearize};
pub use params::{
    CableParams, ControlParams, DamperCoefficient, DamperParams, DampingTarget, InitialParams,
    ModeSelection, OptimalTag, Params, RivuletParams, SimulationParams, SolverParams, UnstableTag,
    WindParams,
};
pub use sweep::{SweepPoint, sweep, wind_speed_grid};
pub use system::{
    CableRivuletModel, CableRivuletSystem, Record, ResponseSummary, Simulation, output_times,
    simulate, simulate_with,
};
