//! # rwiv-core
//!
//! Rain-wind induced vibration (RWIV) of a bridge stay cable: the physics and the
//! numerics of rwiv, without any I/O. It implements the model of *Active Modal
//! Control of Rain-Wind Induced Vibration of Stay Cables* (Sections 2-4).
//!
//! ## Module map
//!
//! Each module uses only modules above it in this list (no import cycles):
//!
//! | module | holds |
//! |---|---|
//! | [`error`] | every error enum, joined by [`RwivError`] |
//! | [`fastmath`] | the right-hand side's `atan` and `sin(theta0 + theta)`, inlined, to round-off |
//! | [`layout`] | [`StateLayout`] (the one owner of `z = [u, theta, u', theta']`), [`FreeNode`] (1-based for users, 0-based inside) and the element means of nodal quantities |
//! | [`integrate`] | the ODE trait, one step driver with Dormand-Prince 5(4) and the Rosenbrock-W method ROS34PW2 as steppers behind it, their options (the one home of the solver defaults) and statistics |
//! | [`params`] | the serde parameter structs, their defaults and their validation, section by section |
//! | [`config`] | the TOML config text (parameters plus `[data]` paths) |
//! | [`table`] | the CSV reader of the data tables and piecewise-linear interpolation |
//! | [`taut_string`] | the continuous string: [`TautString`], its frequencies and exact damped modes (one damper or several) |
//! | [`cable`] | FE cable `M0`, `K0`, `C0` (Eq. 1) on its [`cable::Mesh`] (a node at every force port), modes, device points |
//! | [`rivulet`] | the rivulet oscillator terms (Eqs. 2-4) |
//! | [`aero`] | `Cl, Cd(phi)` and `theta0(U0)` tables, wind geometry (Eq. 7), the load kernel (Eqs. 5-6), the [`WindField`] door |
//! | [`turbulence`] | a seeded turbulent field along the cable (spectral representation, von Karman or Kaimal, Davenport coherence): [`TurbulentField`], a [`WindField`] |
//! | [`optimize`] | BFGS with a weak Wolfe line search and gradient sampling, for nonsmooth objectives |
//! | [`implicit`] | `I - g J` of the cable-rivulet system in O(N), for ROS34PW2; the devices' [`LinearPart`] (dashpots, Woodbury feedback rows) |
//! | [`device`] | the [`Device`] trait (force ports, own states, linear part) and [`Devices`], several devices acting as one |
//! | [`system`] | the assembled model at one wind speed, its RHS, the [`Device`] input |
//! | [`simulation`] | one nonlinear run with any controller: [`simulate_with`], [`Simulation`]; the integrator `auto` picks |
//! | [`linearize`](mod@linearize) | the equivalent linear system and `A` (Eqs. 8-11) |
//! | [`modal`] | the complex eigen-decomposition (faer), left/right vectors, mode classification |
//! | [`hessenberg`] | eigenvalues only of a real matrix that is Hessenberg but for a band: the Householder reduction that skips exact zeros, the Francis double-shift QR (EISPACK `hqr`) |
//! | [`spectrum`] | eigenvalues of a uniform cable's linear model mode by mode: the discrete-sine blocks, one dashpot by the secular equation (Aberth-Ehrlich), its roots certified by inclusion discs |
//! | [`control`] | controllers built from the model and its linearisation: passive damper (Krenk), modal pole placement (Eq. 12), the closed-loop check |
//! | [`damper_curve`] | the damping a viscous damper adds to a cable mode against its coefficient: FE (mode tracked by MAC), exact taut string, Krenk |
//! | [`stability`] | the linear model over wind speed: tracked cable modes, unstable bands (edges bisected), yaw maps |
//! | [`sweep`](mod@sweep) | a study: [`simulate`] one case, [`sweep()`] many wind speeds x cases in parallel |
//! | [`bridge`] | a bridge's cables: the PTI and Eurocode Scruton numbers, the damper that meets the threshold (exact taut-string curve), the model's galloping bands beside them |
//! | [`tune`] | one fixed-order controller for a set of plants (wind speeds x rivulet sigmas): the reduced design models, the worst-case spectral abscissa and H2 objectives with their gradients, the check on the full plants |
//! | [`exact`] | exact reference solutions for the tests and benches |
//!
//! ## The flow
//!
//! Data flows one way: params -> model -> (simulate | linearize -> modal ->
//! design) -> controller -> simulate.
//!
//! 1. [`Params`] (serde, the paper's Table 1 by default) and [`AeroData`] (the
//!    `Cl, Cd(phi)` and `theta0(U0)` tables; the shipped ones are calibrated
//!    surrogates) describe a study. [`Params::validate`] checks every field.
//! 2. [`CableRivuletModel::assemble`] builds, for one mean wind speed `U0`, the FE
//!    cable ([`cable::Cable`]: consistent `M0`, `K0`, Rayleigh `C0`, Eq. 1), the
//!    rivulet oscillators ([`rivulet::Rivulet`], Eqs. 2-4), the quasi-steady load
//!    ([`aero::ElementLoad`], Eqs. 5-7) and the static deflection.
//! 3. [`simulate_with`] integrates the nonlinear system with the Dormand-Prince 5(4)
//!    integrator of [`integrate`], with no control or any [`Device`], and
//!    returns a [`Simulation`] (time series, integrator [`integrate::Stats`]).
//!    [`simulate`] does the same for a [`ControlCase`], building its controller
//!    with [`control::build`].
//! 4. [`linearize()`] gives the equivalent linear system of Eqs. 8-11 (`M`, `C`,
//!    `K`, the state matrix `A`, the actuator's `b_c`); [`modal::decompose_state_space`]
//!    its eigenvalues with right and left eigenvectors (faer); [`modal::classify`]
//!    names the modes; [`control::place_poles`] computes the gains of Eq. 12, and
//!    [`control::design_active`] does all of it for `Params::control`, handing
//!    back a [`control::StateFeedback`] that the simulation applies to the
//!    nonlinear system. [`control::ActiveDesign::verify_closed_loop`] checks a
//!    design by recomputing `eig(A - b k)`.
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
pub mod bridge;
pub mod cable;
pub mod config;
pub mod control;
pub mod damper_curve;
pub mod device;
pub mod error;
pub mod exact;
pub mod fastmath;
pub mod hessenberg;
pub mod implicit;
pub mod integrate;
pub mod layout;
pub mod linearize;
pub mod modal;
pub mod optimize;
pub mod params;
pub mod rivulet;
pub mod simulation;
pub mod spectrum;
pub mod stability;
pub mod sweep;
pub mod system;
pub mod table;
pub mod taut_string;
pub mod tune;
pub mod turbulence;

pub use aero::{AeroCoefficients, AeroData, Inflow, RivuletEquilibrium, WindField, WindGeometry};
pub use cable::{CablePoint, Dashpot};
pub use config::{DataPaths, StudyConfig};
pub use control::{ControlCase, PassiveDamper, StateFeedback};
pub use device::{Device, Devices, FeedbackRow, LinearPart};
pub use error::{
    ConfigError, ControlError, IntegrateError, ModalError, ModelError, ParamError, RwivError,
    TableError,
};
pub use integrate::{OdeSystem, SolverOptions, Stats, StepControl, dopri5};
pub use layout::{FreeNode, StateEntry, StateLayout};
pub use linearize::{
    LinearDynamics, StateSpace, linearize, linearize_at_sigma, linearize_cable_only,
};
pub use params::{
    ActuatorParams, BoucWenParams, CableParams, ControlFields, ControlParams, DamperCoefficient,
    DamperParams, DampingTarget, DesignMethod, DeviceParams, Feedback, FixedOrderParams,
    InitialParams, LinearModel, LqrParams, MAX_WIND_SPEEDS, ModeSelection, MrModelKind,
    ObserverParams, OptimalTag, Params, Quantity, RivuletParams, Schedule, SemiactiveLaw,
    SemiactiveParams, SensorParams, SimulationParams, SolverMethod, SolverParams, SpectrumKind,
    TurbulenceParams, UnstableTag, WindParams, check_wind_speed_count,
};
pub use simulation::{
    Record, ResponseSummary, Simulation, check_record_size, output_times, simulate_with,
    simulate_with_stop,
};
pub use sweep::{
    Cell, ColumnKind, RealisationStats, STATS_COLUMNS, SWEEP_COLUMNS, SWEEP_SCHEMA, SweepColumn,
    SweepPoint, SweepRecord, check_threads, grid_points, point_warnings, realisation_stats,
    simulate, simulate_stoppable, sweep, sweep_points, sweep_realisations, wind_speed_grid,
};
pub use system::{CableRivuletModel, CableRivuletSystem};
pub use taut_string::{StringDamper, TautString};
pub use turbulence::TurbulentField;
