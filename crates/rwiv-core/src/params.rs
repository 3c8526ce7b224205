//! Model parameters: plain serde structs with the paper's Table 1 as defaults.
//!
//! Every field states its symbol, SI unit, default and valid range. [`Params::validate`]
//! checks them all once, section by section; [`crate::CableRivuletModel::assemble`] calls it, so a model
//! never exists with invalid parameters.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;
use crate::integrate::SolverOptions;

/// Everything that defines one cable-rivulet study (except the data tables and the
/// wind speed, which are passed separately so that a sweep can share one `Params`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    pub cable: CableParams,
    pub wind: WindParams,
    pub rivulet: RivuletParams,
    pub damper: DamperParams,
    pub control: ControlParams,
    pub initial: InitialParams,
    pub solver: SolverParams,
    pub simulation: SimulationParams,
}

/// The taut cable (paper Section 2.1, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CableParams {
    /// `L` \[m\], cable chord length. Default 150. Valid: finite, > 0.
    pub length: f64,
    /// `D` \[m\], cable diameter (`R = D/2`). Default 0.140. Valid: finite, > 0.
    pub diameter: f64,
    /// `T` \[N\], cable tension. Default 1.147e6. Valid: finite, > 0.
    pub tension: f64,
    /// `mu` \[kg/m\], mass per unit length. Default 51. Valid: finite, > 0.
    pub mass_per_length: f64,
    /// `zeta_s` \[-\], structural damping ratio of modes 1 and 2 (Rayleigh fit).
    /// Default 0.005. Valid: 0 <= zeta_s < 1.
    pub damping_ratio: f64,
    /// `N` \[-\], number of linear finite elements (N - 1 free nodes, N rivulet DOFs).
    /// Default 50. Valid: 2 <= N <= 2000.
    pub elements: usize,
}

impl Default for CableParams {
    fn default() -> Self {
        CableParams {
            length: 150.0,
            diameter: 0.140,
            tension: 1.147e6,
            mass_per_length: 51.0,
            damping_ratio: 0.005,
            elements: 50,
        }
    }
}

/// Mean wind and air (paper Eqs. 5-7, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindParams {
    /// `alpha` \[deg\], cable inclination. Default 45. Valid: 0 <= alpha <= 90.
    pub inclination_deg: f64,
    /// `beta` \[deg\], yaw of the mean wind to the cable plane. Default 45.
    /// Valid: -90 <= beta <= 90.
    pub yaw_deg: f64,
    /// `epsilon` \[-\], influence factor on the wind angle gamma (Eq. 7). Default 0.4.
    /// Valid: 0 <= epsilon <= 1.
    pub influence_factor: f64,
    /// `rho` \[kg/m^3\], air density. Default 1.25. Valid: finite, >= 0
    /// (0 switches the aerodynamic load off: the cable in vacuo).
    pub air_density: f64,
}

impl Default for WindParams {
    fn default() -> Self {
        WindParams {
            inclination_deg: 45.0,
            yaw_deg: 45.0,
            influence_factor: 0.4,
            air_density: 1.25,
        }
    }
}

/// The oscillating upper rivulet (paper Eqs. 2-4, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RivuletParams {
    /// `zeta_r` \[-\], rivulet damping ratio. Default 10. Valid: finite, >= 0.
    pub damping_ratio: f64,
    /// `alpha_r` \[-\], damping exponent: 0 viscous, 1 fluid damping. Default 1.
    /// Valid: 0 <= alpha_r <= 4.
    pub damping_exponent: f64,
    /// `omega_r` \[rad/s\], rivulet circular eigenfrequency. Default: none, meaning the
    /// FE model's first circular frequency `omega_1` (as the paper suggests).
    /// Valid: finite, > 0.
    pub frequency_rad_s: Option<f64>,
}

impl Default for RivuletParams {
    fn default() -> Self {
        RivuletParams {
            damping_ratio: 10.0,
            damping_exponent: 1.0,
            frequency_rad_s: None,
        }
    }
}

/// Coefficient of the passive viscous damper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DamperCoefficient {
    /// A fixed coefficient `c` \[N s/m\]; valid: finite, >= 0.
    Value(f64),
    /// The literal string `"optimal"`: Krenk's optimum for `damper.target_mode`,
    /// `c = sqrt(T mu) L / (n pi a)` with the distance actually used.
    Named(OptimalTag),
}

/// The one accepted string for [`DamperCoefficient::Named`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OptimalTag {
    Optimal,
}

/// The passive viscous damper near the lower support (and, later, the actuator).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DamperParams {
    /// `a` \[m\], distance of the damper from the lower support. The damper acts at
    /// the free node nearest to `a`. Default 3.0 (= 0.02 L). Valid: 0 < a < L.
    pub position_m: f64,
    /// `c` \[N s/m\] or `"optimal"` (Krenk). Default `"optimal"`.
    pub coefficient: DamperCoefficient,
    /// `n` \[-\], the cable mode the optimal damper is tuned to. Default 1. Valid: >= 1.
    pub target_mode: usize,
}

impl Default for DamperParams {
    fn default() -> Self {
        DamperParams {
            position_m: 3.0,
            coefficient: DamperCoefficient::Named(OptimalTag::Optimal),
            target_mode: 1,
        }
    }
}

/// Which modes the active modal controller moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ModeSelection {
    /// Cable mode numbers `n` (1 = fundamental), e.g. `[1]` or `[1, 2]`.
    Modes(Vec<usize>),
    /// The string `"unstable"`: every open-loop pair with a positive real part.
    Named(UnstableTag),
}

/// The one accepted string for [`ModeSelection::Named`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnstableTag {
    Unstable,
}

/// Target damping of the controlled modes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DampingTarget {
    /// One damping ratio for every controlled mode.
    All(f64),
    /// One damping ratio per selected cable mode, in the order of `control.modes`.
    PerMode(Vec<f64>),
}

/// The active modal controller (paper Section 3): linearisation and pole placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlParams {
    /// `sigma` \[rad/s\], standard deviation of the rivulet angular velocity assumed
    /// by the stochastic linearisation of the rivulet damping,
    /// `c_eq = 2 zeta_r omega_r sigma^alpha_r 2^(alpha_r/2+1) Gamma((alpha_r+3)/2) / sqrt(pi)`.
    /// The paper does not give it; the default 0.01 rad/s is a small-amplitude
    /// design (the controller must stop the growth from equilibrium, where the
    /// rivulet barely moves). Default 0.01. Valid: finite, >= 0.
    pub rivulet_velocity_std: f64,
    /// Controlled modes: cable mode numbers or `"unstable"`. Default `[1]`.
    pub modes: ModeSelection,
    /// `zeta` \[-\], closed-loop damping ratio of each controlled mode, placed at
    /// the open-loop pair's natural frequency. Default 0.005. Valid: each in (-1, 1).
    pub target_damping_ratio: DampingTarget,
    /// Explicit closed-loop poles `[re, im]` \[1/s\] replacing the damping targets:
    /// as many as the controlled eigenvalues, closed under conjugation. Default: none.
    pub target_poles: Option<Vec<[f64; 2]>>,
    /// \[m\], actuator distance from the lower support (nearest free node).
    /// Default: none, meaning `damper.position_m` (the same point as the damper).
    pub actuator_position_m: Option<f64>,
    /// Leave a selected mode alone when its open-loop damping ratio already reaches
    /// its target, so the controller never takes damping away (at wind speeds
    /// without RWIV the first mode is well damped, and placing it at 0.5 % would
    /// lower its damping; on the nonlinear system that can even run away). With no
    /// mode left to move, the controller applies no force. False places every
    /// selected mode at its target regardless. Explicit `target_poles` are always
    /// placed. Default true.
    pub only_add_damping: bool,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlParams {
            rivulet_velocity_std: 0.01,
            modes: ModeSelection::Modes(vec![1]),
            target_damping_ratio: DampingTarget::All(0.005),
            target_poles: None,
            actuator_position_m: None,
            only_add_damping: true,
        }
    }
}

/// The initial state: static equilibrium plus a modal perturbation, rivulet at rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialParams {
    /// \[m\], amplitude at midspan of the cable-mode perturbation added to the static
    /// deflection (for an even mode, the amplitude of its sine shape). Default 0.005.
    /// Valid: finite.
    pub perturbation_m: f64,
    /// `n` \[-\], the cable mode of the perturbation, shape `sin(n pi x / L)`. Default 1.
    /// Valid: 1 <= n <= N - 1.
    pub perturbation_mode: usize,
    /// Start from the static deflection under the mean wind (`K0 u_s = P0`); if false,
    /// start from the undeflected cable. Default true.
    pub from_static: bool,
    /// `theta(0)` \[rad\], initial rivulet angle relative to theta0 (all elements).
    /// Default 0. Valid: finite.
    pub rivulet_angle_rad: f64,
}

impl Default for InitialParams {
    fn default() -> Self {
        InitialParams {
            perturbation_m: 0.005,
            perturbation_mode: 1,
            from_static: true,
            rivulet_angle_rad: 0.0,
        }
    }
}

/// Dormand-Prince 5(4) settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverParams {
    /// Relative tolerance \[-\]. Default 1e-6. Valid: 1e-13 <= rtol < 1.
    pub rtol: f64,
    /// Absolute tolerance \[state units: m, rad, m/s, rad/s\]. Default 1e-9. Valid: > 0.
    pub atol: f64,
    /// Largest number of steps (accepted + rejected) per simulation. Default 20,000,000.
    /// Valid: >= 1.
    pub max_steps: u64,
    /// \[s\], largest step. Default: none (the whole duration). Valid: finite, > 0.
    pub max_step_s: Option<f64>,
}

impl Default for SolverParams {
    /// The integrator's own defaults ([`SolverOptions::default`]).
    fn default() -> Self {
        let o = SolverOptions::default();
        SolverParams {
            rtol: o.rtol,
            atol: o.atol,
            max_steps: o.max_steps,
            max_step_s: o.max_step,
        }
    }
}

impl SolverParams {
    /// The integrator options these settings give (the controller constants at
    /// their defaults).
    pub fn options(&self) -> SolverOptions {
        SolverOptions {
            rtol: self.rtol,
            atol: self.atol,
            max_steps: self.max_steps,
            max_step: self.max_step_s,
            ..SolverOptions::default()
        }
    }
}

/// Length and sampling of the time series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulationParams {
    /// \[s\], simulated time. Default 600. Valid: finite, > 0.
    pub duration_s: f64,
    /// \[s\], interval of the output samples (dense output; it does not limit the
    /// integrator's step). Default 0.02. Valid: finite, > 0, <= duration.
    pub output_interval_s: f64,
}

impl Default for SimulationParams {
    fn default() -> Self {
        SimulationParams {
            duration_s: 600.0,
            output_interval_s: 0.02,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "must be finite and >= 0"))
    }
}

fn within(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            v,
            &format!("must lie in [{lo}, {hi}]"),
        ))
    }
}

fn finite(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "must be finite"))
    }
}

/// A distance from the lower support strictly inside the cable.
fn inside_cable(field: &str, v: f64, length: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 && v < length {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            v,
            &format!("must lie strictly between 0 and cable.length = {length}"),
        ))
    }
}

impl Params {
    /// Checks every field against its documented range, section by section; the
    /// first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = &self.cable;
        c.validate()?;
        self.wind.validate()?;
        self.rivulet.validate()?;
        self.damper.validate(c.length)?;
        self.control.validate(c)?;
        self.initial.validate(c.elements)?;
        self.solver.validate()?;
        self.simulation.validate()
    }
}

impl CableParams {
    fn validate(&self) -> Result<(), ParamError> {
        positive("cable.length", self.length)?;
        positive("cable.diameter", self.diameter)?;
        positive("cable.tension", self.tension)?;
        positive("cable.mass_per_length", self.mass_per_length)?;
        if !(self.damping_ratio.is_finite() && (0.0..1.0).contains(&self.damping_ratio)) {
            return Err(ParamError::new(
                "cable.damping_ratio",
                self.damping_ratio,
                "must lie in [0, 1)",
            ));
        }
        if !(2..=2000).contains(&self.elements) {
            return Err(ParamError::new(
                "cable.elements",
                self.elements,
                "must lie in [2, 2000]",
            ));
        }
        Ok(())
    }
}

impl WindParams {
    fn validate(&self) -> Result<(), ParamError> {
        within("wind.inclination_deg", self.inclination_deg, 0.0, 90.0)?;
        within("wind.yaw_deg", self.yaw_deg, -90.0, 90.0)?;
        within("wind.influence_factor", self.influence_factor, 0.0, 1.0)?;
        non_negative("wind.air_density", self.air_density)
    }
}

impl RivuletParams {
    fn validate(&self) -> Result<(), ParamError> {
        non_negative("rivulet.damping_ratio", self.damping_ratio)?;
        within("rivulet.damping_exponent", self.damping_exponent, 0.0, 4.0)?;
        if let Some(wr) = self.frequency_rad_s {
            positive("rivulet.frequency_rad_s", wr)?;
        }
        Ok(())
    }
}

impl DamperParams {
    fn validate(&self, length: f64) -> Result<(), ParamError> {
        inside_cable("damper.position_m", self.position_m, length)?;
        if let DamperCoefficient::Value(cv) = self.coefficient {
            non_negative("damper.coefficient", cv)?;
        }
        if self.target_mode < 1 {
            return Err(ParamError::new(
                "damper.target_mode",
                self.target_mode,
                "must be >= 1",
            ));
        }
        Ok(())
    }
}

impl ControlParams {
    fn validate(&self, cable: &CableParams) -> Result<(), ParamError> {
        non_negative("control.rivulet_velocity_std", self.rivulet_velocity_std)?;
        if let ModeSelection::Modes(m) = &self.modes {
            validate_mode_list(m, cable.elements)?;
        }
        let ratios: &[f64] = match &self.target_damping_ratio {
            DampingTarget::All(z) => std::slice::from_ref(z),
            DampingTarget::PerMode(v) => v,
        };
        if let Some(&bad) = ratios.iter().find(|z| !(z.is_finite() && z.abs() < 1.0)) {
            return Err(ParamError::new(
                "control.target_damping_ratio",
                bad,
                "must lie in (-1, 1)",
            ));
        }
        if let Some(poles) = &self.target_poles {
            if let Some(bad) = poles
                .iter()
                .find(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err(ParamError::new(
                    "control.target_poles",
                    format!("[{}, {}]", bad[0], bad[1]),
                    "must be finite",
                ));
            }
        }
        if let Some(a) = self.actuator_position_m {
            inside_cable("control.actuator_position_m", a, cable.length)?;
        }
        Ok(())
    }
}

fn validate_mode_list(modes: &[usize], elements: usize) -> Result<(), ParamError> {
    if modes.is_empty() {
        return Err(ParamError::new(
            "control.modes",
            "[]",
            "must name at least one cable mode",
        ));
    }
    if let Some(&bad) = modes.iter().find(|&&n| n < 1 || n >= elements) {
        return Err(ParamError::new(
            "control.modes",
            bad,
            &format!(
                "cable modes must lie in [1, cable.elements - 1 = {}]",
                elements - 1
            ),
        ));
    }
    Ok(())
}

impl InitialParams {
    fn validate(&self, elements: usize) -> Result<(), ParamError> {
        finite("initial.perturbation_m", self.perturbation_m)?;
        if !(1..elements).contains(&self.perturbation_mode) {
            return Err(ParamError::new(
                "initial.perturbation_mode",
                self.perturbation_mode,
                &format!("must lie in [1, cable.elements - 1 = {}]", elements - 1),
            ));
        }
        finite("initial.rivulet_angle_rad", self.rivulet_angle_rad)
    }
}

impl SolverParams {
    fn validate(&self) -> Result<(), ParamError> {
        if !(self.rtol.is_finite() && (1e-13..1.0).contains(&self.rtol)) {
            return Err(ParamError::new(
                "solver.rtol",
                self.rtol,
                "must lie in [1e-13, 1)",
            ));
        }
        positive("solver.atol", self.atol)?;
        if self.max_steps < 1 {
            return Err(ParamError::new(
                "solver.max_steps",
                self.max_steps,
                "must be >= 1",
            ));
        }
        if let Some(hm) = self.max_step_s {
            positive("solver.max_step_s", hm)?;
        }
        Ok(())
    }
}

impl SimulationParams {
    fn validate(&self) -> Result<(), ParamError> {
        positive("simulation.duration_s", self.duration_s)?;
        positive("simulation.output_interval_s", self.output_interval_s)?;
        if self.output_interval_s > self.duration_s {
            return Err(ParamError::new(
                "simulation.output_interval_s",
                self.output_interval_s,
                &format!(
                    "must not exceed simulation.duration_s = {}",
                    self.duration_s
                ),
            ));
        }
        Ok(())
    }
}

/// Reads a command-line word the way the same value in a config file is read:
/// numbers become TOML numbers, a comma-separated list of whole numbers a TOML
/// array, anything else a TOML string, and serde decides (so the CLI, the config
/// file and Python accept the same words, e.g. `optimal`, `unstable`).
fn from_config_word<T: serde::de::DeserializeOwned>(s: &str, as_list: bool) -> Option<T> {
    let s = s.trim();
    let ints: Option<Vec<toml::Value>> = s
        .split(',')
        .map(|x| x.trim().parse::<i64>().ok().map(toml::Value::Integer))
        .collect();
    let value = match (as_list, ints, s.parse::<f64>()) {
        (true, Some(items), _) => toml::Value::Array(items),
        (false, _, Ok(v)) => toml::Value::Float(v),
        _ => toml::Value::String(s.to_owned()),
    };
    T::deserialize(value).ok()
}

impl std::str::FromStr for DamperCoefficient {
    type Err = String;
    /// A coefficient \[N s/m\] or `optimal`.
    fn from_str(s: &str) -> Result<Self, String> {
        from_config_word(s, false)
            .ok_or_else(|| format!("`{s}` is neither a number [N s/m] nor `optimal`"))
    }
}

impl std::str::FromStr for ModeSelection {
    type Err = String;
    /// Cable mode numbers separated by commas (`1,2`) or `unstable`.
    fn from_str(s: &str) -> Result<Self, String> {
        from_config_word(s, true).ok_or_else(|| {
            format!(
                "`{s}` is not a cable mode number, a comma-separated list of them (e.g. `1,2`) or `unstable`"
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_read_as_in_a_config_file() {
        assert_eq!(
            "optimal".parse(),
            Ok(DamperCoefficient::Named(OptimalTag::Optimal))
        );
        assert_eq!("1.5e5".parse(), Ok(DamperCoefficient::Value(1.5e5)));
        assert!("best".parse::<DamperCoefficient>().is_err());
        assert_eq!("1, 2".parse(), Ok(ModeSelection::Modes(vec![1, 2])));
        assert_eq!("3".parse(), Ok(ModeSelection::Modes(vec![3])));
        assert_eq!(
            "unstable".parse(),
            Ok(ModeSelection::Named(UnstableTag::Unstable))
        );
        let e = "one".parse::<ModeSelection>().unwrap_err();
        assert!(e.contains("`one` is not a cable mode number"), "{e}");
    }

    #[test]
    fn defaults_are_table_1_and_valid() {
        let p = Params::default();
        assert_eq!(p.cable.length, 150.0);
        assert_eq!(p.cable.tension, 1.147e6);
        assert_eq!(p.rivulet.damping_ratio, 10.0);
        assert!(p.validate().is_ok());
    }

    type Mutation = Box<dyn Fn(&mut Params)>;

    #[test]
    fn each_invalid_field_is_named() {
        let cases: Vec<(&str, Mutation)> = vec![
            ("cable.tension", Box::new(|p| p.cable.tension = -1.0)),
            ("cable.tension", Box::new(|p| p.cable.tension = 0.0)),
            ("cable.length", Box::new(|p| p.cable.length = f64::NAN)),
            (
                "cable.mass_per_length",
                Box::new(|p| p.cable.mass_per_length = -51.0),
            ),
            (
                "cable.diameter",
                Box::new(|p| p.cable.diameter = f64::INFINITY),
            ),
            ("cable.elements", Box::new(|p| p.cable.elements = 1)),
            (
                "cable.damping_ratio",
                Box::new(|p| p.cable.damping_ratio = -0.1),
            ),
            ("wind.yaw_deg", Box::new(|p| p.wind.yaw_deg = 120.0)),
            (
                "wind.air_density",
                Box::new(|p| p.wind.air_density = f64::NAN),
            ),
            (
                "rivulet.damping_exponent",
                Box::new(|p| p.rivulet.damping_exponent = -1.0),
            ),
            (
                "rivulet.frequency_rad_s",
                Box::new(|p| p.rivulet.frequency_rad_s = Some(0.0)),
            ),
            (
                "damper.position_m",
                Box::new(|p| p.damper.position_m = 200.0),
            ),
            (
                "damper.coefficient",
                Box::new(|p| p.damper.coefficient = DamperCoefficient::Value(-5.0)),
            ),
            ("solver.rtol", Box::new(|p| p.solver.rtol = 0.0)),
            ("solver.atol", Box::new(|p| p.solver.atol = -1e-9)),
            (
                "simulation.duration_s",
                Box::new(|p| p.simulation.duration_s = 0.0),
            ),
            (
                "initial.perturbation_mode",
                Box::new(|p| p.initial.perturbation_mode = 50),
            ),
        ];
        for (field, mutate) in cases {
            let mut p = Params::default();
            mutate(&mut p);
            let err = p.validate().expect_err(field);
            assert_eq!(err.field, field);
            assert!(err.to_string().contains(field), "{err}");
        }
    }
}
