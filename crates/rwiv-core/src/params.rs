//! Model parameters: plain serde structs with the paper's Table 1 as defaults.
//!
//! Every field states its symbol, SI unit, default and valid range. [`Params::validate`]
//! checks them all once; [`crate::CableRivuletModel::assemble`] calls it, so a model
//! never exists with invalid parameters.

use serde::{Deserialize, Serialize};

use crate::error::ParamError;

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
    fn default() -> Self {
        SolverParams {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 20_000_000,
            max_step_s: None,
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

impl Params {
    /// Checks every field against its documented range; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = &self.cable;
        positive("cable.length", c.length)?;
        positive("cable.diameter", c.diameter)?;
        positive("cable.tension", c.tension)?;
        positive("cable.mass_per_length", c.mass_per_length)?;
        if !(c.damping_ratio.is_finite() && (0.0..1.0).contains(&c.damping_ratio)) {
            return Err(ParamError::new(
                "cable.damping_ratio",
                c.damping_ratio,
                "must lie in [0, 1)",
            ));
        }
        if !(2..=2000).contains(&c.elements) {
            return Err(ParamError::new(
                "cable.elements",
                c.elements,
                "must lie in [2, 2000]",
            ));
        }
        let w = &self.wind;
        within("wind.inclination_deg", w.inclination_deg, 0.0, 90.0)?;
        within("wind.yaw_deg", w.yaw_deg, -90.0, 90.0)?;
        within("wind.influence_factor", w.influence_factor, 0.0, 1.0)?;
        non_negative("wind.air_density", w.air_density)?;
        let r = &self.rivulet;
        non_negative("rivulet.damping_ratio", r.damping_ratio)?;
        within("rivulet.damping_exponent", r.damping_exponent, 0.0, 4.0)?;
        if let Some(wr) = r.frequency_rad_s {
            positive("rivulet.frequency_rad_s", wr)?;
        }
        let d = &self.damper;
        if !(d.position_m.is_finite() && d.position_m > 0.0 && d.position_m < c.length) {
            return Err(ParamError::new(
                "damper.position_m",
                d.position_m,
                &format!(
                    "must lie strictly between 0 and cable.length = {}",
                    c.length
                ),
            ));
        }
        if let DamperCoefficient::Value(cv) = d.coefficient {
            non_negative("damper.coefficient", cv)?;
        }
        if d.target_mode < 1 {
            return Err(ParamError::new(
                "damper.target_mode",
                d.target_mode,
                "must be >= 1",
            ));
        }
        let k = &self.control;
        non_negative("control.rivulet_velocity_std", k.rivulet_velocity_std)?;
        if let ModeSelection::Modes(m) = &k.modes {
            if m.is_empty() {
                return Err(ParamError::new(
                    "control.modes",
                    "[]",
                    "must name at least one cable mode",
                ));
            }
            if let Some(&bad) = m.iter().find(|&&n| n < 1 || n >= c.elements) {
                return Err(ParamError::new(
                    "control.modes",
                    bad,
                    &format!(
                        "cable modes must lie in [1, cable.elements - 1 = {}]",
                        c.elements - 1
                    ),
                ));
            }
        }
        let ratios: &[f64] = match &k.target_damping_ratio {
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
        if let Some(poles) = &k.target_poles {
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
        if let Some(a) = k.actuator_position_m {
            if !(a.is_finite() && a > 0.0 && a < c.length) {
                return Err(ParamError::new(
                    "control.actuator_position_m",
                    a,
                    &format!(
                        "must lie strictly between 0 and cable.length = {}",
                        c.length
                    ),
                ));
            }
        }
        let i = &self.initial;
        if !i.perturbation_m.is_finite() {
            return Err(ParamError::new(
                "initial.perturbation_m",
                i.perturbation_m,
                "must be finite",
            ));
        }
        if !(1..c.elements).contains(&i.perturbation_mode) {
            return Err(ParamError::new(
                "initial.perturbation_mode",
                i.perturbation_mode,
                &format!("must lie in [1, cable.elements - 1 = {}]", c.elements - 1),
            ));
        }
        if !i.rivulet_angle_rad.is_finite() {
            return Err(ParamError::new(
                "initial.rivulet_angle_rad",
                i.rivulet_angle_rad,
                "must be finite",
            ));
        }
        let s = &self.solver;
        if !(s.rtol.is_finite() && (1e-13..1.0).contains(&s.rtol)) {
            return Err(ParamError::new(
                "solver.rtol",
                s.rtol,
                "must lie in [1e-13, 1)",
            ));
        }
        positive("solver.atol", s.atol)?;
        if s.max_steps < 1 {
            return Err(ParamError::new(
                "solver.max_steps",
                s.max_steps,
                "must be >= 1",
            ));
        }
        if let Some(hm) = s.max_step_s {
            positive("solver.max_step_s", hm)?;
        }
        let m = &self.simulation;
        positive("simulation.duration_s", m.duration_s)?;
        positive("simulation.output_interval_s", m.output_interval_s)?;
        if m.output_interval_s > m.duration_s {
            return Err(ParamError::new(
                "simulation.output_interval_s",
                m.output_interval_s,
                &format!("must not exceed simulation.duration_s = {}", m.duration_s),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
