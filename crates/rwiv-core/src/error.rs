//! Every error of rwiv-core, in one module so that no other module has to import
//! from a sibling to name a failure (no import cycles): one enum per concern,
//! joined by [`RwivError`].
//!
//! Every message names the offending field, its value and what was expected, so that
//! the CLI and the Python layer can pass it to the user unchanged.

use thiserror::Error;

/// A parameter outside its valid range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{field}` = {value}: {expected}")]
pub struct ParamError {
    /// Dotted name of the field, as written in the TOML config (e.g. `cable.tension`).
    pub field: String,
    /// The value given, formatted.
    pub value: String,
    /// What a valid value looks like (e.g. "must be finite and > 0").
    pub expected: String,
}

impl ParamError {
    /// An error for `field` holding `value`, which should satisfy `expected`.
    pub fn new(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        ParamError {
            field: field.to_owned(),
            value: value.to_string(),
            expected: expected.to_owned(),
        }
    }
}

/// A config text that is not valid TOML or does not fit the parameter structs.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("config `{source_name}`: {message}")]
pub struct ConfigError {
    /// Where the text came from (a file name).
    pub source_name: String,
    /// The parser's message, with line and column in the user's text.
    pub message: String,
}

/// A malformed data table (aerodynamic coefficients or rivulet equilibrium).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    /// A row that is not a list of numbers of the right length.
    #[error("table `{table}`, line {line}: {message}")]
    Parse {
        table: String,
        line: usize,
        message: String,
    },
    /// Fewer rows than interpolation needs.
    #[error("table `{table}` has {rows} data row(s); at least {min} are needed")]
    TooShort {
        table: String,
        rows: usize,
        min: usize,
    },
    /// The abscissa does not increase strictly from one row to the next.
    #[error(
        "table `{table}`, line {line}: `{column}` = {value} does not increase strictly after the previous row ({previous}); rows must be sorted with no repeats"
    )]
    NotIncreasing {
        table: String,
        line: usize,
        column: String,
        value: f64,
        previous: f64,
    },
    /// A header other than the expected one.
    #[error("table `{table}`: header `{found}` does not match the expected `{expected}`")]
    Header {
        table: String,
        found: String,
        expected: String,
    },
}

/// A failure of the time integration (never a panic).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrateError {
    /// The adaptive step fell below what floating point can resolve at time `time`.
    #[error("step size too small ({step:.3e} s) at t = {time:.6} s")]
    StepSizeTooSmall { time: f64, step: f64 },
    /// More steps than `solver.max_steps` were needed.
    #[error(
        "more than {max_steps} steps needed; stopped at t = {time:.6} s (raise solver.max_steps)"
    )]
    MaxStepsExceeded { time: f64, max_steps: u64 },
    /// The state or its derivative became NaN or infinite.
    #[error("the state became non-finite (NaN or infinite) at t = {time:.6} s")]
    NonFiniteState { time: f64 },
    /// Inconsistent call (wrong state length, end before start).
    #[error("invalid integration request: {0}")]
    InvalidRequest(String),
}

/// A request that the physics cannot serve (e.g. a wind speed outside the data).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// The mean wind speed lies outside the rivulet-equilibrium table.
    #[error(
        "wind speed {wind_speed} m/s is outside the rivulet-equilibrium table's range [{min}, {max}] m/s"
    )]
    WindSpeedOutOfRange { wind_speed: f64, min: f64, max: f64 },
    /// The damper or actuator position does not map onto a free node.
    #[error("device position {requested_m} m must lie strictly inside the cable (0, {length_m}) m")]
    Placement { requested_m: f64, length_m: f64 },
}

/// A failure of the eigen-decomposition or of the mode classification.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModalError {
    /// faer's QR iteration did not converge.
    #[error("the eigen-decomposition of A ({n} x {n}) did not converge")]
    NoConvergence { n: usize },
    /// The matrix has non-finite entries.
    #[error("the state matrix has a non-finite entry at ({row}, {col})")]
    NonFinite { row: usize, col: usize },
    /// The eigenvectors are (numerically) dependent: A is defective.
    #[error(
        "the right eigenvectors of A are numerically dependent (A is defective); modal control needs a diagonalisable A"
    )]
    Defective,
    /// Classification needs to know which states are cable and which rivulet.
    #[error(
        "a {dim} x {dim} matrix without a cable-rivulet state layout: modes can only be classified for a linearised model"
    )]
    NoStateLayout { dim: usize },
    /// The layout given does not fit the matrix.
    #[error("the state layout has {layout} states but the matrix is {dim} x {dim}")]
    LayoutMismatch { layout: usize, dim: usize },
}

/// Why a modal controller cannot be designed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// The controlled eigenvalues are not closed under conjugation.
    #[error(
        "the controlled eigenvalues are not closed under conjugation: {0} has no conjugate in the set (the gain would be complex)"
    )]
    NotConjugateClosed(String),
    /// The targets are not closed under conjugation.
    #[error("the target poles are not closed under conjugation: {0} has no conjugate in the set")]
    TargetsNotConjugateClosed(String),
    /// Two targets coincide.
    #[error("target poles must be distinct: {0} is repeated")]
    RepeatedTarget(String),
    /// Two controlled eigenvalues coincide.
    #[error("controlled eigenvalues must be distinct: {0} is repeated")]
    RepeatedEigenvalue(String),
    /// As many targets as controlled eigenvalues are needed.
    #[error("{targets} target poles for {controlled} controlled eigenvalues")]
    CountMismatch { targets: usize, controlled: usize },
    /// The actuator cannot move this mode (`|p_j|` ~ 0).
    #[error(
        "mode at {eigenvalue} is uncontrollable from the actuator node {node}: |p_j| = {p:.3e} (relative {relative:.3e})"
    )]
    Uncontrollable {
        eigenvalue: String,
        /// 1-based node number.
        node: usize,
        p: f64,
        relative: f64,
    },
    /// No cable-dominated pair corresponds to the requested cable mode.
    #[error("no cable-dominated mode of the linearised system matches cable mode {0}")]
    NoSuchMode(usize),
    /// `unstable` was asked for but the open loop is stable.
    #[error(
        "`control.modes = \"unstable\"`: the open-loop system has no eigenvalue with a positive real part"
    )]
    NothingUnstable,
    /// A damping-ratio list of the wrong length.
    #[error("control.target_damping_ratio has {given} values for {modes} selected modes")]
    DampingCount { given: usize, modes: usize },
    /// The decomposition failed.
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// Every error rwiv-core returns.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RwivError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Control(#[from] ControlError),
}

impl From<ModalError> for RwivError {
    fn from(e: ModalError) -> Self {
        RwivError::Control(ControlError::Modal(e))
    }
}

impl RwivError {
    /// True for errors caused by the user's input (parameters, tables, requests), as
    /// opposed to a failure of the numerics on valid input.
    pub fn is_input_error(&self) -> bool {
        !matches!(
            self,
            RwivError::Integrate(
                IntegrateError::StepSizeTooSmall { .. }
                    | IntegrateError::MaxStepsExceeded { .. }
                    | IntegrateError::NonFiniteState { .. }
            )
        )
    }
}
