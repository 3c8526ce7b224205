//! Errors of rwiv-core: one enum per concern, joined by [`RwivError`].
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
    pub(crate) fn new(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        ParamError {
            field: field.to_owned(),
            value: value.to_string(),
            expected: expected.to_owned(),
        }
    }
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
    #[error("{0}")]
    Placement(String),
}

/// Every error rwiv-core returns.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RwivError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Control(#[from] crate::control::ControlError),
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
