//! Model parameters: plain serde structs with the paper's Table 1 as defaults.
//!
//! Every field states its symbol, SI unit, default and valid range. [`Params::validate`]
//! checks them all once, section by section; [`crate::CableRivuletModel::assemble`] calls it, so a model
//! never exists with invalid parameters.

use serde::{Deserialize, Serialize};

use crate::error::{Num, ParamError};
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
    /// The MR damper of the `semiactive` case (and of `[[device]] kind = "mr"`).
    #[serde(skip_serializing_if = "SemiactiveParams::is_default")]
    pub semiactive: SemiactiveParams,
    /// The turbulent wind field (`[turbulence]`); off by default (both
    /// intensities 0: the steady wind of the paper).
    #[serde(skip_serializing_if = "TurbulenceParams::is_default")]
    pub turbulence: TurbulenceParams,
    /// The devices of the `devices` case (`[[device]]` in a config), in
    /// order. Default none. Valid: at most one `active` device.
    #[serde(rename = "device", skip_serializing_if = "Vec::is_empty")]
    pub devices: Vec<DeviceParams>,
    /// The fixed-order controller of the `tuned` case (`rwiv tune`'s
    /// result, `--controller ctrl.json`). Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tuned: Option<FixedOrderParams>,
}

/// The most states a fixed-order controller may have.
pub const MAX_CONTROLLER_ORDER: usize = 20;

/// A fixed-order output-feedback controller on sensors of the cable, acting
/// through one actuator: `x_k' = A_k x_k + B_k y`, `f = C_k x_k + D_k y`,
/// with `y` the sensor readings (displacement minus its static value \[m\],
/// velocity \[m/s\]) and `f` \[N\] the demanded force, through the
/// actuator's limit and lag. Order `n_k = 0` is static output feedback
/// (`f = D_k y`). `rwiv tune` makes one; the `tuned` case runs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedOrderParams {
    /// `A_k` \[1/s\] (`n_k` rows of `n_k`).
    pub a: Vec<Vec<f64>>,
    /// `B_k` (`n_k` rows of one entry per sensor).
    pub b: Vec<Vec<f64>>,
    /// `C_k` \[N\] (one row of `n_k`).
    pub c: Vec<Vec<f64>>,
    /// `D_k` \[N/m, N s/m\] (one row of one entry per sensor).
    pub d: Vec<Vec<f64>>,
    /// The sensors `y` reads, in order (displacement or velocity). Valid: 1
    /// to 16, each position strictly inside the cable.
    pub sensors: Vec<SensorParams>,
    /// `a_c` \[m\], the actuator's distance from the lower support. Valid as
    /// a force port.
    pub actuator_position_m: f64,
    /// `f_max` \[N\], the actuator's force limit. Default none. Valid: 1 to 1e8.
    #[serde(default)]
    pub force_limit_n: Option<f64>,
    /// `tau` \[s\], the actuator's first-order lag. Default none. Valid: 1e-5 to 1e3.
    #[serde(default)]
    pub time_constant_s: Option<f64>,
}

impl FixedOrderParams {
    /// The controller's order `n_k`.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// Checks the shapes (`A_k` square, `B_k`, `C_k`, `D_k` fitting the
    /// order and the sensors), every entry finite and within
    /// +-[`MAX_GAIN`], the sensors and the actuator, on a cable of
    /// `length` \[m\]; fields are named `tuned.<field>`.
    pub fn validate(&self, length: f64) -> Result<(), ParamError> {
        let (nk, p) = (self.order(), self.sensors.len());
        if nk > MAX_CONTROLLER_ORDER {
            return Err(ParamError::new(
                "tuned.a",
                format!("{nk} rows"),
                &format!("the order n_k must be at most {MAX_CONTROLLER_ORDER}"),
            ));
        }
        if p == 0 || p > MAX_SENSORS {
            return Err(ParamError::new(
                "tuned.sensors",
                format!("{p} sensors"),
                &format!("a fixed-order controller reads 1 to {MAX_SENSORS} sensors"),
            ));
        }
        for (name, m, rows, cols) in [
            ("tuned.a", &self.a, nk, nk),
            ("tuned.b", &self.b, nk, p),
            ("tuned.c", &self.c, 1, nk),
            ("tuned.d", &self.d, 1, p),
        ] {
            let shape_ok = m.len() == rows && m.iter().all(|r| r.len() == cols);
            if !shape_ok {
                let got: Vec<usize> = m.iter().map(Vec::len).collect();
                return Err(ParamError::new(
                    name,
                    format!("{} rows of {:?} entries", m.len(), got),
                    &format!(
                        "must be {rows} x {cols} (order n_k = {nk}, {p} sensors, one actuator)"
                    ),
                ));
            }
            if let Some(v) = m
                .iter()
                .flatten()
                .find(|v| !(v.is_finite() && v.abs() <= MAX_GAIN))
            {
                return Err(ParamError::number(
                    name,
                    *v,
                    &format!("every entry must be finite and within +-{MAX_GAIN:e}"),
                ));
            }
        }
        for (i, s) in self.sensors.iter().enumerate() {
            if s.quantity == Quantity::Acceleration {
                return Err(ParamError::new(
                    &format!("tuned.sensors[{}].quantity", i + 1),
                    "acceleration",
                    "a fixed-order controller reads displacement or velocity sensors (an accelerometer's feed-through of the force is not modelled in tuning)",
                ));
            }
            inside_cable(
                &format!("tuned.sensors[{}].position_m", i + 1),
                s.position_m,
                length,
            )?;
            positive(&format!("tuned.sensors[{}].noise_std", i + 1), s.noise())?;
        }
        port_position(
            "tuned.actuator_position_m",
            self.actuator_position_m,
            length,
        )?;
        if let Some(f) = self.force_limit_n {
            within("tuned.force_limit_n", f, 1.0, 1e8)?;
        }
        if let Some(t) = self.time_constant_s {
            within("tuned.time_constant_s", t, 1e-5, 1e3)?;
        }
        Ok(())
    }
}

/// One device of the `devices` case (`[[device]]`, told apart by `kind`).
/// Read through [`DeviceEntry`], so that a field a kind does not take is an
/// error, not ignored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DeviceEntry", into = "DeviceEntry")]
pub enum DeviceParams {
    /// A linear viscous damper between the cable and the ground.
    Viscous {
        /// `a` \[m\], distance from the lower support. Valid: 0 < a < L.
        position_m: f64,
        /// `c` \[N s/m\] or `"optimal"` (Krenk's optimum for `target_mode` at
        /// the distance to the nearer support). Default `"optimal"`. Valid as
        /// `damper.coefficient`.
        coefficient: DamperCoefficient,
        /// `n` \[-\], the mode an optimal coefficient is tuned to. Default 1.
        /// Valid: 1 <= n <= N - 1.
        target_mode: usize,
    },
    /// The active controller of `[control]` (its design, feedback, sensors,
    /// limit and lag), acting at `control.actuator_position_m`. It is
    /// designed as in the `active` case, on the cable without the other
    /// devices; they are in the plant it runs on and is checked on.
    Active,
    /// The MR damper of `[semiactive]` (its model, capacity and law), at
    /// `position_m` (default `semiactive.position_m`) with `law` (default
    /// `semiactive.law`).
    Mr {
        /// `a` \[m\]; `None`: the semi-active damper's position.
        position_m: Option<f64>,
        /// The law; `None`: `semiactive.law`.
        law: Option<SemiactiveLaw>,
    },
}

/// A `[[device]]` table as written: `kind` and the fields of every kind,
/// checked against the kind by `TryFrom`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceEntry {
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficient: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_mode: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<String>,
}

impl TryFrom<DeviceEntry> for DeviceParams {
    type Error = String;
    fn try_from(e: DeviceEntry) -> Result<Self, String> {
        match e.kind.as_str() {
            "viscous" => {
                let position_m = e.position_m.ok_or_else(|| {
                    "a viscous device needs position_m (its distance from the lower support, m)"
                        .to_owned()
                })?;
                let coefficient = match e.coefficient {
                    None => DamperCoefficient::Named(OptimalTag::Optimal),
                    Some(v) => DamperCoefficient::try_from(v)
                        .map_err(|m| m.replace("damper.coefficient", "a device's coefficient"))?,
                };
                Ok(DeviceParams::Viscous {
                    position_m,
                    coefficient,
                    target_mode: e.target_mode.unwrap_or(1),
                })
            }
            "mr" => {
                let extra: Vec<&str> = [
                    (e.coefficient.is_some(), "coefficient"),
                    (e.target_mode.is_some(), "target_mode"),
                ]
                .into_iter()
                .filter_map(|(given, name)| given.then_some(name))
                .collect();
                if !extra.is_empty() {
                    return Err(format!(
                        "an mr device takes no {}: its model and capacity are [semiactive]'s (it takes position_m and law)",
                        extra.join(", ")
                    ));
                }
                let law = e.law.as_deref().map(str::parse).transpose()?;
                Ok(DeviceParams::Mr {
                    position_m: e.position_m,
                    law,
                })
            }
            "active" => {
                let extra: Vec<&str> = [
                    (e.position_m.is_some(), "position_m"),
                    (e.coefficient.is_some(), "coefficient"),
                    (e.target_mode.is_some(), "target_mode"),
                    (e.law.is_some(), "law"),
                ]
                .into_iter()
                .filter_map(|(given, name)| given.then_some(name))
                .collect();
                if extra.is_empty() {
                    Ok(DeviceParams::Active)
                } else {
                    Err(format!(
                        "an active device takes no {}: it is the [control] controller, acting at control.actuator_position_m",
                        extra.join(", ")
                    ))
                }
            }
            other => Err(format!(
                "unknown device kind `{other}`: expected viscous, active or mr"
            )),
        }
    }
}

impl From<DeviceParams> for DeviceEntry {
    fn from(d: DeviceParams) -> Self {
        match d {
            DeviceParams::Viscous {
                position_m,
                coefficient,
                target_mode,
            } => DeviceEntry {
                kind: "viscous".to_owned(),
                position_m: Some(position_m),
                coefficient: Some(match coefficient {
                    DamperCoefficient::Value(c) => toml::Value::Float(c),
                    DamperCoefficient::Named(_) => toml::Value::String("optimal".to_owned()),
                }),
                target_mode: Some(target_mode),
                law: None,
            },
            DeviceParams::Active => DeviceEntry {
                kind: "active".to_owned(),
                position_m: None,
                coefficient: None,
                target_mode: None,
                law: None,
            },
            DeviceParams::Mr { position_m, law } => DeviceEntry {
                kind: "mr".to_owned(),
                position_m,
                coefficient: None,
                target_mode: None,
                law: law.map(|l| l.name().to_owned()),
            },
        }
    }
}

impl DeviceParams {
    /// Where the device acts \[m\] (an active one at the actuator).
    pub fn position_m(&self, params: &Params) -> f64 {
        match self {
            DeviceParams::Viscous { position_m, .. } => *position_m,
            DeviceParams::Active => params.actuator_position_m(),
            DeviceParams::Mr { position_m, .. } => {
                position_m.unwrap_or_else(|| params.semiactive.position(&params.damper))
            }
        }
    }

    /// `kind` as written in a config.
    pub fn kind(&self) -> &'static str {
        match self {
            DeviceParams::Viscous { .. } => "viscous",
            DeviceParams::Active => "active",
            DeviceParams::Mr { .. } => "mr",
        }
    }
}

/// The taut cable (paper Section 2.1, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CableParams {
    /// `L` \[m\], cable chord length. Default 150. Valid: 0.1 <= L <= 5000.
    pub length: f64,
    /// `D` \[m\], cable diameter (`R = D/2`). Default 0.140. Valid: 1e-3 <= D <= 2,
    /// and D < L / 10 (a slender cable).
    pub diameter: f64,
    /// `T` \[N\], cable tension. Default 1.147e6. Valid: finite, > 0, with the first
    /// taut-string frequency `f1 = sqrt(T/mu) / 2L` in [0.01, 100] Hz (outside it the
    /// model is not a stay cable and round-off eats the response).
    pub tension: f64,
    /// `mu` \[kg/m\], mass per unit length. Default 51. Valid: 1e-3 <= mu <= 1e4.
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
    /// `beta` \[deg\], yaw of the (horizontal) mean wind measured from the normal
    /// of the cable plane, the convention of the paper's Eq. 7: beta = 0 blows
    /// perpendicular to the cable plane (the whole `U0` is normal to the cable),
    /// beta = 90 along the cable plane (only `U0 sin alpha` is). Default 45.
    /// Valid: -90 <= beta <= 90.
    pub yaw_deg: f64,
    /// `epsilon` \[-\], influence factor on the wind angle gamma (Eq. 7). Default 0.4.
    /// Valid: 0 <= epsilon <= 1.
    pub influence_factor: f64,
    /// `rho` \[kg/m^3\], air density. Default 1.25. Valid: 0 <= rho <= 10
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
    /// `zeta_r` \[-\], rivulet damping ratio. Default 10. Valid: 0 <= zeta_r <= 1000.
    pub damping_ratio: f64,
    /// `alpha_r` \[-\], damping exponent: 0 viscous, 1 fluid damping. Default 1.
    /// Valid: 0 <= alpha_r <= 4.
    pub damping_exponent: f64,
    /// `omega_r` \[rad/s\], rivulet circular eigenfrequency. Default: none, meaning the
    /// FE model's first circular frequency `omega_1` (as the paper suggests).
    /// Valid: 0 < omega_r <= 1e4.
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
#[serde(untagged, try_from = "toml::Value")]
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
    /// `a` \[m\], distance of the damper from the lower support. The mesh puts a
    /// node there (see [`crate::cable::Mesh`]: elements a damper sits inside
    /// cannot bend the string at it and overstate its damping). Default 3.0
    /// (= 0.02 L, a node of the default uniform mesh).
    /// Valid: 0 < a < L.
    pub position_m: f64,
    /// `c` \[N s/m\] or `"optimal"` (Krenk). Default `"optimal"`. Valid: 0 <= c <=
    /// 1000 sqrt(T mu) L / a (a thousand times Krenk's mode-1 optimum; beyond it
    /// the damper is a fixed support and the explicit integrator cannot step).
    pub coefficient: DamperCoefficient,
    /// `n` \[-\], the cable mode the optimal damper is tuned to. Default 1.
    /// Valid: 1 <= n <= N - 1.
    pub target_mode: usize,
    /// Keep the uniform mesh and snap the damper and the actuator to the free node
    /// nearest their position (the older placement; results then depend on N).
    /// Default false.
    pub snap_to_node: bool,
}

impl Default for DamperParams {
    fn default() -> Self {
        DamperParams {
            position_m: 3.0,
            coefficient: DamperCoefficient::Named(OptimalTag::Optimal),
            target_mode: 1,
            snap_to_node: false,
        }
    }
}

/// Which modes the active modal controller moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "toml::Value")]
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
#[serde(untagged, try_from = "toml::Value")]
pub enum DampingTarget {
    /// One damping ratio for every controlled mode.
    All(f64),
    /// One damping ratio per selected cable mode, in the order of `control.modes`.
    PerMode(Vec<f64>),
}

/// The active controller (paper Section 3), by concern: the linear model it
/// is designed on, the design (modal, LQR or a given gain), what it feeds
/// back (the state, or an observer on sensors), the gain schedule and the
/// actuator. A config and Python keep its fields flat: see [`ControlFields`]
/// for each field's symbol, unit, default and range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ControlFields", into = "ControlFields")]
pub struct ControlParams {
    /// `sigma` \[rad/s\] of the rivulet's stochastic linearisation.
    pub rivulet_velocity_std: f64,
    /// The linear model designed on (full or cable).
    pub model: LinearModel,
    /// How the gain row is made.
    pub design: DesignMethod,
    /// The modal pole placement (with `design = "modal"`).
    pub modal: ModalParams,
    /// The LQR weights (with `design = "lqr"`).
    pub lqr: LqrParams,
    /// The given gain row (with `design = "given"`).
    pub gain: Option<Vec<f64>>,
    /// What the gain acts on: the state or the observer's estimate.
    pub feedback: Feedback,
    /// The observer's sensors.
    pub sensors: Vec<SensorParams>,
    /// The observer's noise model.
    pub observer: ObserverParams,
    /// The gain schedule.
    pub schedule: ScheduleParams,
    /// The actuator: its point, limit and lag.
    pub actuator: ActuatorParams,
}

/// What the modal pole placement moves, and where to.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalParams {
    /// `control.modes`.
    pub modes: ModeSelection,
    /// `control.target_damping_ratio`.
    pub target_damping_ratio: DampingTarget,
    /// `control.target_poles`.
    pub target_poles: Option<Vec<[f64; 2]>>,
    /// `control.only_add_damping`.
    pub only_add_damping: bool,
}

/// When the gain is designed: at every wind speed, or once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleParams {
    /// `control.schedule`.
    pub schedule: Option<Schedule>,
    /// `control.design_wind_speed_mps`.
    pub design_wind_speed_mps: Option<f64>,
}

/// The actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// `control.actuator_position_m`.
    pub position_m: Option<f64>,
    /// `control.force_limit_n`.
    pub force_limit_n: Option<f64>,
    /// `control.actuator_time_constant_s`.
    pub time_constant_s: Option<f64>,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlFields::default().into()
    }
}

impl From<ControlFields> for ControlParams {
    fn from(f: ControlFields) -> Self {
        ControlParams {
            rivulet_velocity_std: f.rivulet_velocity_std,
            model: f.model,
            design: f.design,
            modal: ModalParams {
                modes: f.modes,
                target_damping_ratio: f.target_damping_ratio,
                target_poles: f.target_poles,
                only_add_damping: f.only_add_damping,
            },
            lqr: f.lqr,
            gain: f.gain,
            feedback: f.feedback,
            sensors: f.sensors,
            observer: f.observer,
            schedule: ScheduleParams {
                schedule: f.schedule,
                design_wind_speed_mps: f.design_wind_speed_mps,
            },
            actuator: ActuatorParams {
                position_m: f.actuator_position_m,
                force_limit_n: f.force_limit_n,
                time_constant_s: f.actuator_time_constant_s,
            },
        }
    }
}

impl From<ControlParams> for ControlFields {
    fn from(c: ControlParams) -> Self {
        ControlFields {
            rivulet_velocity_std: c.rivulet_velocity_std,
            modes: c.modal.modes,
            target_damping_ratio: c.modal.target_damping_ratio,
            target_poles: c.modal.target_poles,
            actuator_position_m: c.actuator.position_m,
            only_add_damping: c.modal.only_add_damping,
            design: c.design,
            model: c.model,
            lqr: c.lqr,
            gain: c.gain,
            feedback: c.feedback,
            sensors: c.sensors,
            observer: c.observer,
            schedule: c.schedule.schedule,
            design_wind_speed_mps: c.schedule.design_wind_speed_mps,
            force_limit_n: c.actuator.force_limit_n,
            actuator_time_constant_s: c.actuator.time_constant_s,
        }
    }
}

/// The `[control]` section as a config and Python write it: one flat table
/// (a `ControlParams` is made from it, grouped by concern).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlFields {
    /// `sigma` \[rad/s\], standard deviation of the rivulet angular velocity assumed
    /// by the stochastic linearisation of the rivulet damping,
    /// `c_eq = 2 zeta_r omega_r sigma^alpha_r 2^(alpha_r/2+1) Gamma((alpha_r+3)/2) / sqrt(pi)`.
    /// The paper does not give it; the default 0.01 rad/s is a small-amplitude
    /// design (the controller must stop the growth from equilibrium, where the
    /// rivulet barely moves). Default 0.01. Valid: 0 <= sigma <= 100.
    pub rivulet_velocity_std: f64,
    /// Controlled modes: cable mode numbers or `"unstable"`. Default `[1]`.
    pub modes: ModeSelection,
    /// `zeta` \[-\], closed-loop damping ratio of each controlled mode, placed at
    /// the open-loop pair's natural frequency. Default 0.005. Valid: each in (-1, 1).
    pub target_damping_ratio: DampingTarget,
    /// Explicit closed-loop poles `[re, im]` \[1/s\] replacing the damping targets:
    /// as many as the controlled eigenvalues, closed under conjugation, each with
    /// a negative real part (a controller that destabilises is refused). Default: none.
    pub target_poles: Option<Vec<[f64; 2]>>,
    /// \[m\], actuator distance from the lower support (placed like the damper).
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
    /// How the active gain row is made: `"modal"` (Eq. 12, the paper's pole
    /// placement of `control.modes`), `"lqr"` (the linear-quadratic regulator
    /// of `control.lqr`) or `"given"` (the user's `control.gain`). Default `"modal"`.
    pub design: DesignMethod,
    /// The linear model the gain and the observer are designed on: `"full"`
    /// (Eq. 11, cable and rivulet) or `"cable"` (the cable with its aerodynamic
    /// damping; the rivulet's load left out and, for the observer, treated as an
    /// unknown force: the design does not trust the rivulet model, whose
    /// damping depends on the amplitude). Default `"full"`.
    pub model: LinearModel,
    /// The LQR weights (with `design = "lqr"`).
    pub lqr: LqrParams,
    /// With `design = "given"`: the gain row `k` (force `f_c = -k (z - z_s)`
    /// \[N per state unit\]), one entry per state of the layout
    /// `[u (N-1), theta (N), u' (N-1), theta' (N)]`, 4N - 2 in all. Default: none.
    pub gain: Option<Vec<f64>>,
    /// What the gain acts on: `"state"` (every state measured, the paper's
    /// assumption) or `"observer"` (a steady-state Kalman filter's estimate from
    /// the `control.sensor` outputs). Default `"state"`.
    pub feedback: Feedback,
    /// The sensors of the observer (`[[control.sensor]]` entries). Default: none.
    #[serde(rename = "sensor")]
    pub sensors: Vec<SensorParams>,
    /// The Kalman filter's noise model.
    pub observer: ObserverParams,
    /// The gain schedule: `"per-wind-speed"` (a new design at every `U0`; it
    /// needs `U0` measured) or `"fixed"` (designed once at
    /// `design_wind_speed_mps`). Default: none, meaning `"fixed"` when
    /// `design_wind_speed_mps` is given and `"per-wind-speed"` otherwise.
    pub schedule: Option<Schedule>,
    /// `U_d` \[m/s\]: design the gain (and observer) once, at this mean wind
    /// speed, and apply it unchanged at every `U0` (a fixed gain). Default: none,
    /// meaning the per-wind-speed schedule: a new design at every `U0`, which
    /// needs `U0` measured (an anemometer). Valid: inside the rivulet table.
    pub design_wind_speed_mps: Option<f64>,
    /// `f_max` \[N\]: the actuator force saturates at `|f| <= f_max`.
    /// Default: none (unlimited). Valid: > 0.
    pub force_limit_n: Option<f64>,
    /// `tau` \[s\]: first-order actuator lag, `tau f' = f_cmd - f`. Default: none
    /// (instantaneous). Valid: 1e-5 to 1000.
    pub actuator_time_constant_s: Option<f64>,
}

impl Default for ControlFields {
    fn default() -> Self {
        ControlFields {
            rivulet_velocity_std: 0.01,
            modes: ModeSelection::Modes(vec![1]),
            target_damping_ratio: DampingTarget::All(0.005),
            target_poles: None,
            actuator_position_m: None,
            only_add_damping: true,
            design: DesignMethod::Modal,
            model: LinearModel::Full,
            lqr: LqrParams::default(),
            gain: None,
            feedback: Feedback::State,
            sensors: Vec::new(),
            observer: ObserverParams::default(),
            schedule: None,
            design_wind_speed_mps: None,
            force_limit_n: None,
            actuator_time_constant_s: None,
        }
    }
}

/// How the active gain is designed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DesignMethod {
    /// Modal pole placement (Eq. 12).
    Modal,
    /// Linear-quadratic regulator.
    Lqr,
    /// The user's gain row (`control.gain`).
    Given,
}

impl DesignMethod {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            DesignMethod::Modal => "modal",
            DesignMethod::Lqr => "lqr",
            DesignMethod::Given => "given",
        }
    }
}

/// When the active controller is designed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Schedule {
    /// A new design at every mean wind speed.
    PerWindSpeed,
    /// One design at `control.design_wind_speed_mps`, kept at every `U0`.
    Fixed,
}

/// The linear model a controller is designed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinearModel {
    /// Eq. 11: cable and rivulet.
    Full,
    /// The cable and its aerodynamic damping, the rivulet's load left out.
    Cable,
}

impl LinearModel {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            LinearModel::Full => "full",
            LinearModel::Cable => "cable",
        }
    }
}

/// The hint for a word given in another case: every word (a design, a model,
/// a case, a method, a quantity) is lowercase on every surface, the command
/// line as TOML and Python, so `LQR` is refused everywhere with this hint.
pub fn lowercase_hint(word: &str, known: &[&str]) -> String {
    let low = word.to_ascii_lowercase();
    if low != word && known.contains(&low.as_str()) {
        format!(" (words are lowercase on the command line, in TOML and in Python alike: `{low}`)")
    } else {
        String::new()
    }
}

impl std::str::FromStr for DesignMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "modal" => Ok(DesignMethod::Modal),
            "lqr" => Ok(DesignMethod::Lqr),
            "given" => Ok(DesignMethod::Given),
            other => Err(format!(
                "control.design `{other}`: expected modal, lqr or given{}",
                lowercase_hint(other, &["modal", "lqr", "given"])
            )),
        }
    }
}

impl std::str::FromStr for LinearModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "full" => Ok(LinearModel::Full),
            "cable" => Ok(LinearModel::Cable),
            other => Err(format!(
                "control.model `{other}`: expected full or cable{}",
                lowercase_hint(other, &["full", "cable"])
            )),
        }
    }
}

/// What the active gain acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Feedback {
    /// The full state (every `u`, `theta` and their rates measured).
    State,
    /// The Kalman observer's estimate from the sensors.
    Observer,
}

/// The weights of the LQR cost `J = int (z^T Q z + R f^2) dt` in deviation
/// coordinates `z - z_s`. `Q = blockdiag(K0, q_theta I, M0, q_theta_dot I)`:
/// twice the cable's mechanical energy `u^T K0 u + u'^T M0 u'` plus a small
/// rivulet weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LqrParams {
    /// `R` \[m/N\], the weight on the squared actuator force (the cost is in
    /// joules x seconds). Larger: less force, less damping. The default 1e-6
    /// gives a peak force of about 10 kN at 9 m/s on the default cable with
    /// `control.model = "cable"`, the optimal damper's order (8.5 kN). Default
    /// 1e-6. Valid: > 0.
    pub force_weight: f64,
    /// `q_theta` \[J/rad^2\], the weight on each element's rivulet angle.
    /// Default 1. Valid: >= 0.
    pub rivulet_weight: f64,
    /// `q_theta_dot` \[J s^2/rad^2\], the weight on each rivulet's angular rate.
    /// Default 0. Valid: >= 0.
    pub rivulet_rate_weight: f64,
}

impl Default for LqrParams {
    fn default() -> Self {
        LqrParams {
            force_weight: 1e-6,
            rivulet_weight: 1.0,
            rivulet_rate_weight: 0.0,
        }
    }
}

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// Transverse displacement minus its static value \[m\].
    Displacement,
    /// Transverse velocity \[m/s\].
    Velocity,
    /// Transverse acceleration \[m/s^2\].
    Acceleration,
}

impl Quantity {
    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        }
    }

    /// The SI unit of the measurement.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Displacement => "m",
            Quantity::Velocity => "m/s",
            Quantity::Acceleration => "m/s^2",
        }
    }

    /// The default noise standard deviation: 1 mm, 1 mm/s, 0.01 m/s^2.
    pub fn default_noise_std(self) -> f64 {
        match self {
            Quantity::Displacement => 1e-3,
            Quantity::Velocity => 1e-3,
            Quantity::Acceleration => 1e-2,
        }
    }
}

impl std::str::FromStr for Quantity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "displacement" | "d" => Ok(Quantity::Displacement),
            "velocity" | "v" => Ok(Quantity::Velocity),
            "acceleration" | "a" => Ok(Quantity::Acceleration),
            other => Err(format!(
                "unknown sensor quantity `{other}`: expected displacement, velocity or acceleration{}",
                lowercase_hint(
                    other,
                    &["displacement", "velocity", "acceleration", "d", "v", "a"]
                )
            )),
        }
    }
}

/// The most sensors an observer takes (a fixed bound keeps the right-hand side
/// free of allocation).
pub const MAX_SENSORS: usize = 16;

/// One sensor on the cable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// What it measures.
    pub quantity: Quantity,
    /// \[m\] from the lower support, read through the element's shape
    /// functions. Valid: strictly between 0 and L.
    pub position_m: f64,
    /// \[SI unit of the quantity\], the standard deviation of its white
    /// measurement noise over `control.observer.sensor_bandwidth_hz`. Default:
    /// 1 mm, 1 mm/s or 0.01 m/s^2. Valid: > 0.
    #[serde(default)]
    pub noise_std: Option<f64>,
}

impl std::str::FromStr for SensorParams {
    type Err = String;
    /// `QUANTITY@POSITION[:NOISE_STD]`, e.g. `velocity@3` or
    /// `displacement@75:0.002`: the one sensor syntax of the CLI's
    /// `--sensor` and Python's sensor strings.
    fn from_str(text: &str) -> Result<Self, String> {
        let err = |why: &str| {
            format!(
                "sensor `{text}`: {why}; expected QUANTITY@POSITION[:NOISE_STD], e.g. velocity@3 or displacement@75:0.002"
            )
        };
        let (q, rest) = text.split_once('@').ok_or_else(|| err("no `@`"))?;
        let quantity: Quantity = q.parse().map_err(|e: String| err(&e))?;
        let (pos, noise) = match rest.split_once(':') {
            Some((p, n)) => (p, Some(n)),
            None => (rest, None),
        };
        let position_m: f64 = pos
            .trim()
            .parse()
            .map_err(|_| err(&format!("position `{pos}` is not a number")))?;
        let noise_std = noise
            .map(|n| {
                n.trim()
                    .parse::<f64>()
                    .map_err(|_| err(&format!("noise `{n}` is not a number")))
            })
            .transpose()?;
        Ok(SensorParams {
            quantity,
            position_m,
            noise_std,
        })
    }
}

impl SensorParams {
    /// The noise standard deviation, given or the quantity's default.
    pub fn noise(&self) -> f64 {
        self.noise_std
            .unwrap_or_else(|| self.quantity.default_noise_std())
    }
}

/// The noise model of the steady-state Kalman filter.
///
/// Process noise: a white distributed force `w(x, t)` on the cable (buffeting)
/// with `E[w(x,t) w(x',t')] = s_w^2 delta(x - x') delta(t - t')`, whose consistent
/// nodal loads have the covariance `QN_u = (s_w^2 / mu) M0`; and a white angular
/// acceleration of each rivulet (`s_theta^2 I`), the model's hedge against its
/// own rivulet equation. Measurement noise: `RN = diag(noise_std^2) / (2 B)`, the
/// two-sided density of white noise of that standard deviation in a band of
/// `B` Hz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverParams {
    /// `s_w` \[N/m sqrt(s)\], the buffeting force intensity. Larger: a faster
    /// observer that trusts the sensors more (10 puts an observer pole near
    /// 1400 rad/s, far above the FE's highest mode, and slows the explicit
    /// integrator sixfold). Default 1. Valid: > 0.
    pub process_noise: f64,
    /// `s_theta` \[rad/s^2 sqrt(s)\], the intensity of the rivulets' unmodelled
    /// forcing. Default 1. Valid: >= 0.
    pub rivulet_process_noise: f64,
    /// `B` \[Hz\], the sensors' bandwidth. Default 50. Valid: > 0.
    pub sensor_bandwidth_hz: f64,
}

impl Default for ObserverParams {
    fn default() -> Self {
        ObserverParams {
            process_noise: 1.0,
            rivulet_process_noise: 1.0,
            sensor_bandwidth_hz: 50.0,
        }
    }
}

/// The initial state: static equilibrium plus a modal perturbation, rivulet at rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialParams {
    /// \[m\], amplitude at midspan of the cable-mode perturbation added to the static
    /// deflection (for an even mode, the amplitude of its sine shape). Default 0.005.
    /// Valid: |a| <= simulation.max_displacement_ratio x L.
    pub perturbation_m: f64,
    /// `n` \[-\], the cable mode of the perturbation, shape `sin(n pi x / L)`. Default 1.
    /// Valid: 1 <= n <= N - 1.
    pub perturbation_mode: usize,
    /// Start from the static deflection under the mean wind (`K0 u_s = P0`); if false,
    /// start from the undeflected cable. Default true.
    pub from_static: bool,
    /// `theta(0)` \[rad\], initial rivulet angle relative to theta0 (all elements).
    /// Default 0. Valid: |theta(0)| <= pi.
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
    /// The integrator: `"dopri5"` (explicit Dormand-Prince 5(4)),
    /// `"ros34pw2"` (the linearly implicit Rosenbrock-W method of order 3, with
    /// the cable's linear part implicit) or `"auto"`: ROS34PW2 for the bare
    /// cable, the damper and the MR damper, DOPRI5 for an active controller
    /// that applies force and for the bare cable in a wind field (turbulent
    /// wind; [`crate::simulation::resolve_method`]). Default `"auto"`.
    pub method: SolverMethod,
    /// Relative tolerance \[-\]. Default 5e-5 ([`DEFAULT_RTOL`]). Valid:
    /// 1e-13 <= rtol < 1.
    pub rtol: f64,
    /// Absolute tolerance \[state units: m, rad, m/s, rad/s\]. Default 1e-9.
    /// Valid: 1e-15 <= atol <= 1.
    pub atol: f64,
    /// Largest number of steps (accepted + rejected) per simulation. Default 20,000,000.
    /// Valid: >= 1.
    pub max_steps: u64,
    /// \[s\], largest step. Default: none (the whole duration). Valid: finite, > 0,
    /// and >= duration / max_steps (else the run could never finish).
    pub max_step_s: Option<f64>,
}

impl Default for SolverParams {
    /// `auto` at [`DEFAULT_RTOL`]; the absolute tolerance and the step limits
    /// are the integrator's own defaults ([`SolverOptions::default`]).
    fn default() -> Self {
        let o = SolverOptions::default();
        SolverParams {
            method: SolverMethod::Auto,
            rtol: DEFAULT_RTOL,
            atol: o.atol,
            max_steps: o.max_steps,
            max_step_s: o.max_step,
        }
    }
}

/// The default relative tolerance of a simulation: 5e-5. Against DOPRI5 at
/// rtol 1e-9, the default sweep's peak and steady midspan amplitudes are then
/// within 0.47 % (or 1 mm) and its peak forces within 0.15 % (the test
/// `tests/suite/sweep_accuracy.rs` and `benches/README.md`), inside the 1 % (or
/// 1 mm) and 2 % that a design study needs, at a fifth of the work of 1e-6.
pub const DEFAULT_RTOL: f64 = 5e-5;

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverMethod {
    /// The faster of the two for the run's controller (see
    /// [`crate::simulation::resolve_method`]).
    Auto,
    /// Dormand-Prince 5(4), explicit.
    Dopri5,
    /// ROS34PW2, a linearly implicit Rosenbrock-W method of order 3(2).
    Ros34pw2,
}

impl SolverMethod {
    /// The name used in configs, flags and reports.
    pub fn name(self) -> &'static str {
        match self {
            SolverMethod::Auto => "auto",
            SolverMethod::Dopri5 => "dopri5",
            SolverMethod::Ros34pw2 => "ros34pw2",
        }
    }
}

impl std::str::FromStr for SolverMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "auto" => Ok(SolverMethod::Auto),
            "dopri5" => Ok(SolverMethod::Dopri5),
            "ros34pw2" => Ok(SolverMethod::Ros34pw2),
            other => Err(format!(
                "unknown solver method `{other}`: expected auto, dopri5 or ros34pw2{}",
                lowercase_hint(other, &["auto", "dopri5", "ros34pw2"])
            )),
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
    /// Validity limit \[-\]: a run whose dynamic displacement `|u - u_s|` at any
    /// node exceeds this fraction of L at an output sample ends as `diverged` (a
    /// linear taut-string FE model means nothing there). The static deflection
    /// must lie within it too. Default 0.05 (7.5 m on the 150 m cable, seven times
    /// the largest RWIV response). Valid: 0 < r <= 1.
    pub max_displacement_ratio: f64,
    /// Validity limit \[s\]: a run in which some element's angle of attack stays
    /// outside the aerodynamic table's `phi` range for longer than this (at
    /// consecutive output samples) ends as `diverged`: the table's end values are
    /// held there, an extrapolation the data does not support. Default 1.0.
    /// Valid: finite, >= 0.
    pub max_time_outside_table_s: f64,
    /// \[MiB\], the largest record a simulation may keep in memory (samples x
    /// recorded values x 8 bytes); a larger request is refused before integrating.
    /// Default 2048. Valid: 1 <= limit <= 1048576.
    pub max_record_mib: f64,
}

impl Default for SimulationParams {
    fn default() -> Self {
        SimulationParams {
            duration_s: 600.0,
            output_interval_s: 0.02,
            max_displacement_ratio: 0.05,
            max_time_outside_table_s: 1.0,
            max_record_mib: 2048.0,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::number(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::number(field, v, "must be finite and >= 0"))
    }
}

fn within(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::number(
            field,
            v,
            &format!("must lie in [{}, {}]", Num(lo), Num(hi)),
        ))
    }
}

/// A distance from the lower support strictly inside the cable.
fn inside_cable(field: &str, v: f64, length: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 && v < length {
        Ok(())
    } else {
        Err(ParamError::number(
            field,
            v,
            &format!(
                "must lie strictly between 0 and cable.length = {}",
                Num(length)
            ),
        ))
    }
}

/// The largest magnitude of a given gain entry: 1e12 N/m is ten million
/// times the default cable's `T / L` stiffness; beyond it the eigenproblem of
/// the closed loop loses every digit.
pub const MAX_GAIN: f64 = 1e12;

/// The least distance of a force port (a damper, the actuator, a device)
/// from either support, as a fraction of the length: the mesh puts a node at
/// every port, and a port closer than this would make an element so short
/// that its stiffness swamps the rest (a damper 1e-300 m from the anchorage
/// is no damper). 1e-3 L is 0.15 m on the default 150 m cable, where real
/// dampers sit at 1-3 % of the length.
pub const MIN_PORT_FRACTION: f64 = 1e-3;

/// A force port's distance from the lower support: inside the cable, at
/// least [`MIN_PORT_FRACTION`] x L from either end.
fn port_position(field: &str, v: f64, length: f64) -> Result<(), ParamError> {
    let (lo, hi) = (
        MIN_PORT_FRACTION * length,
        (1.0 - MIN_PORT_FRACTION) * length,
    );
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::number(
            field,
            v,
            &format!(
                "must lie in [{}, {}] m: at least 1e-3 x cable.length = {} m from either support (the mesh puts a node at each force port)",
                Num(lo),
                Num(hi),
                Num(length)
            ),
        ))
    }
}

impl Params {
    /// Where the actuator acts \[m\]: `control.actuator_position_m`, by
    /// default the damper's position (the one rule for it).
    pub fn actuator_position_m(&self) -> f64 {
        self.control
            .actuator
            .position_m
            .unwrap_or(self.damper.position_m)
    }

    /// The positions \[m\] where the FE mesh must have a node (its force
    /// *ports*): the damper's, the actuator's and each configured device's. Empty with
    /// `damper.snap_to_node`, which keeps the uniform mesh and moves the damper
    /// and the actuator to its nodes instead. The same for every case of a
    /// study, so that the cases share one mesh.
    ///
    /// Sensors are not ports: a sensor inside an element reads the FE field
    /// through the element's shape functions, which *is* the FE solution there,
    /// while a force inside an element puts a slope jump where the linear
    /// shape functions cannot have one (and overstates a damper). Sensors
    /// therefore do not change the plant they observe.
    pub fn port_positions(&self) -> Vec<f64> {
        let d = &self.damper;
        if d.snap_to_node {
            return Vec::new();
        }
        let mut ports = vec![
            d.position_m,
            self.actuator_position_m(),
            self.semiactive.position(d),
        ];
        ports.extend(self.devices.iter().map(|dev| dev.position_m(self)));
        ports
    }

    /// Checks every field against its documented range, section by section; the
    /// first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = &self.cable;
        c.validate()?;
        self.wind.validate()?;
        self.rivulet.validate()?;
        self.damper.validate(c)?;
        self.control.validate(c)?;
        self.simulation.validate()?;
        self.initial
            .validate(c, self.simulation.max_displacement_ratio)?;
        self.solver.validate(self.simulation.duration_s)?;
        self.semiactive.validate(self)?;
        self.turbulence.validate(self.simulation.duration_s)?;
        if let Some(t) = &self.tuned {
            t.validate(c.length)?;
            let here = self.actuator_position_m();
            if (t.actuator_position_m - here).abs() > 1e-9 * c.length {
                return Err(ParamError::number(
                    "tuned.actuator_position_m",
                    t.actuator_position_m,
                    &format!(
                        "the controller was tuned for an actuator there, but control.actuator_position_m is {} m: set it to the controller's (or leave it unset)",
                        Num(here)
                    ),
                ));
            }
        }
        self.validate_devices()
    }

    /// Each `[[device]]` (fields named `device[i].field`, 1-based), and at
    /// most one active.
    fn validate_devices(&self) -> Result<(), ParamError> {
        let c = &self.cable;
        let mut active = 0;
        for (i, dev) in self.devices.iter().enumerate() {
            let field = |f: &str| format!("device[{}].{f}", i + 1);
            match dev {
                DeviceParams::Viscous {
                    position_m,
                    coefficient,
                    target_mode,
                } => {
                    port_position(&field("position_m"), *position_m, c.length)?;
                    if let DamperCoefficient::Value(cv) = coefficient {
                        check_damper_coefficient(&field("coefficient"), *cv, *position_m, c)?;
                    }
                    check_target_mode(&field("target_mode"), *target_mode, c)?;
                }
                DeviceParams::Active => {
                    active += 1;
                    if active > 1 {
                        return Err(ParamError::new(
                            &field("kind"),
                            "active",
                            "at most one active device: it is the one controller of [control]",
                        ));
                    }
                }
                DeviceParams::Mr { position_m, .. } => {
                    if let Some(a) = position_m {
                        port_position(&field("position_m"), *a, c.length)?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A damper coefficient `cv` at `position` on `cable`: finite, >= 0, at most
/// 1000 x Krenk's mode-1 optimum there.
pub(crate) fn check_damper_coefficient(
    field: &str,
    cv: f64,
    position: f64,
    cable: &CableParams,
) -> Result<(), ParamError> {
    non_negative(field, cv)?;
    // Krenk's mode-1 optimum at the distance to the nearer support.
    let a = position.min(cable.length - position);
    let c1 =
        (cable.tension * cable.mass_per_length).sqrt() * cable.length / (std::f64::consts::PI * a);
    if cv > 1000.0 * c1 {
        return Err(ParamError::number(
            field,
            cv,
            &format!(
                "must be <= 1000 x Krenk's mode-1 optimum = {} N s/m (beyond it the damper is a fixed support)",
                Num(1000.0 * c1)
            ),
        ));
    }
    Ok(())
}

/// The mode `n` a damper is tuned to: 1 <= n <= N - 1.
fn check_target_mode(field: &str, n: usize, cable: &CableParams) -> Result<(), ParamError> {
    if !(1..cable.elements).contains(&n) {
        return Err(ParamError::new(
            field,
            n,
            &format!(
                "must lie in [1, cable.elements - 1 = {}]",
                cable.elements - 1
            ),
        ));
    }
    Ok(())
}

impl CableParams {
    fn validate(&self) -> Result<(), ParamError> {
        within("cable.length", self.length, 0.1, 5000.0)?;
        within("cable.diameter", self.diameter, 1e-3, 2.0)?;
        if self.diameter >= 0.1 * self.length {
            return Err(ParamError::number(
                "cable.diameter",
                self.diameter,
                &format!(
                    "must be < cable.length / 10 = {} m (a slender cable)",
                    Num(0.1 * self.length)
                ),
            ));
        }
        within("cable.mass_per_length", self.mass_per_length, 1e-3, 1e4)?;
        positive("cable.tension", self.tension)?;
        let f1 = (self.tension / self.mass_per_length).sqrt() / (2.0 * self.length);
        if !(0.01..=100.0).contains(&f1) {
            return Err(ParamError::number(
                "cable.tension",
                self.tension,
                &format!(
                    "gives a first taut-string frequency sqrt(T/mu)/2L = {} Hz outside [0.01, 100] Hz (with mu = {} kg/m, L = {} m): not a stay cable the model applies to",
                    Num(f1),
                    Num(self.mass_per_length),
                    Num(self.length)
                ),
            ));
        }
        if !(self.damping_ratio.is_finite() && (0.0..1.0).contains(&self.damping_ratio)) {
            return Err(ParamError::number(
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
        within("wind.air_density", self.air_density, 0.0, 10.0)
    }
}

impl RivuletParams {
    fn validate(&self) -> Result<(), ParamError> {
        within("rivulet.damping_ratio", self.damping_ratio, 0.0, 1000.0)?;
        within("rivulet.damping_exponent", self.damping_exponent, 0.0, 4.0)?;
        if let Some(wr) = self.frequency_rad_s {
            positive("rivulet.frequency_rad_s", wr)?;
            within("rivulet.frequency_rad_s", wr, 0.0, 1e4)?;
        }
        Ok(())
    }
}

impl DamperParams {
    fn validate(&self, cable: &CableParams) -> Result<(), ParamError> {
        port_position("damper.position_m", self.position_m, cable.length)?;
        if let DamperCoefficient::Value(cv) = self.coefficient {
            check_damper_coefficient("damper.coefficient", cv, self.position_m, cable)?;
        }
        check_target_mode("damper.target_mode", self.target_mode, cable)
    }
}

impl ControlParams {
    fn validate(&self, cable: &CableParams) -> Result<(), ParamError> {
        within(
            "control.rivulet_velocity_std",
            self.rivulet_velocity_std,
            0.0,
            100.0,
        )?;
        if let ModeSelection::Modes(m) = &self.modal.modes {
            validate_mode_list(m, cable.elements)?;
        }
        let ratios: &[f64] = match &self.modal.target_damping_ratio {
            DampingTarget::All(z) => std::slice::from_ref(z),
            DampingTarget::PerMode(v) => v,
        };
        if let Some(&bad) = ratios.iter().find(|z| !(z.is_finite() && z.abs() < 1.0)) {
            return Err(ParamError::number(
                "control.target_damping_ratio",
                bad,
                "must lie in (-1, 1)",
            ));
        }
        if let Some(poles) = &self.modal.target_poles {
            if let Some(bad) = poles
                .iter()
                .find(|p| !(p[0].is_finite() && p[1].is_finite()))
            {
                return Err(ParamError::new(
                    "control.target_poles",
                    format!("[{}, {}]", Num(bad[0]), Num(bad[1])),
                    "must be finite",
                ));
            }
            if let Some(bad) = poles.iter().find(|p| p[0] >= 0.0) {
                return Err(ParamError::new(
                    "control.target_poles",
                    format!("[{}, {}]", Num(bad[0]), Num(bad[1])),
                    "must have a negative real part (a stable closed-loop pole)",
                ));
            }
        }
        if let Some(a) = self.actuator.position_m {
            port_position("control.actuator_position_m", a, cable.length)?;
        }
        self.validate_active(cable)
    }

    /// The LQR, gain, observer, schedule and actuator fields.
    fn validate_active(&self, cable: &CableParams) -> Result<(), ParamError> {
        self.lqr.validate()?;
        self.validate_gain(cable)?;
        self.validate_observer(cable)?;
        self.schedule.validate()?;
        self.actuator.validate()
    }

    /// The given gain: one finite entry per state, and only with
    /// `design = "given"` (which needs one).
    fn validate_gain(&self, cable: &CableParams) -> Result<(), ParamError> {
        let states = 4 * cable.elements - 2;
        let Some(g) = &self.gain else {
            if self.design == DesignMethod::Given {
                return Err(ParamError::new(
                    "control.gain",
                    "none",
                    "control.design = \"given\" needs a gain row (control.gain, or --gain FILE)",
                ));
            }
            return Ok(());
        };
        if g.len() != states {
            return Err(ParamError::new(
                "control.gain",
                format!("{} entries", g.len()),
                &format!(
                    "must have one entry per state, 4N - 2 = {states} for cable.elements = {} (layout [u (N-1), theta (N), u' (N-1), theta' (N)])",
                    cable.elements
                ),
            ));
        }
        if let Some((i, &v)) = g
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && v.abs() <= MAX_GAIN))
        {
            return Err(ParamError::new(
                "control.gain",
                Num(v),
                &format!(
                    "entry {} must be finite and within +-{MAX_GAIN:e} (N/m, N s/m, N/rad, N s/rad: a larger gain is a clamp, not a controller)",
                    i + 1
                ),
            ));
        }
        if self.design != DesignMethod::Given {
            return Err(ParamError::new(
                "control.gain",
                format!("{} entries", g.len()),
                &format!(
                    "is only used with control.design = \"given\", not \"{}\"",
                    self.design.name()
                ),
            ));
        }
        Ok(())
    }

    /// The sensors (on the cable, distinct, at most `MAX_SENSORS`, one at
    /// least for an observer) and the observer's noise model.
    fn validate_observer(&self, cable: &CableParams) -> Result<(), ParamError> {
        for (i, s) in self.sensors.iter().enumerate() {
            inside_cable(
                &format!("control.sensor[{}].position_m", i + 1),
                s.position_m,
                cable.length,
            )?;
            positive(&format!("control.sensor[{}].noise_std", i + 1), s.noise())?;
        }
        if self.sensors.len() > MAX_SENSORS {
            return Err(ParamError::new(
                "control.sensor",
                format!("{} sensors", self.sensors.len()),
                &format!("at most {} sensors are supported", MAX_SENSORS),
            ));
        }
        if let Some((k, s)) = first_repeat(&self.sensors) {
            return Err(ParamError::new(
                &format!("control.sensor[{}]", k + 1),
                format!("{}@{}", s.quantity.name(), Num(s.position_m)),
                "repeats an earlier sensor (the noise covariance would be singular)",
            ));
        }
        if self.feedback == Feedback::Observer && self.sensors.is_empty() {
            return Err(ParamError::new(
                "control.sensor",
                "[]",
                "control.feedback = \"observer\" needs at least one sensor (a [[control.sensor]] entry, or --sensor QUANTITY@POSITION)",
            ));
        }
        self.observer.validate()
    }
}

impl LqrParams {
    fn validate(&self) -> Result<(), ParamError> {
        positive("control.lqr.force_weight", self.force_weight)?;
        non_negative("control.lqr.rivulet_weight", self.rivulet_weight)?;
        non_negative("control.lqr.rivulet_rate_weight", self.rivulet_rate_weight)
    }
}

impl ObserverParams {
    fn validate(&self) -> Result<(), ParamError> {
        positive("control.observer.process_noise", self.process_noise)?;
        non_negative(
            "control.observer.rivulet_process_noise",
            self.rivulet_process_noise,
        )?;
        positive(
            "control.observer.sensor_bandwidth_hz",
            self.sensor_bandwidth_hz,
        )
    }
}

impl ScheduleParams {
    /// A fixed schedule needs its design wind speed; a per-wind-speed one
    /// contradicts it.
    fn validate(&self) -> Result<(), ParamError> {
        if let Some(u) = self.design_wind_speed_mps {
            // U_d = 0 is a valid design point (still air), as U0 = 0 is.
            within("control.design_wind_speed_mps", u, 0.0, 100.0)?;
        }
        match (self.schedule, self.design_wind_speed_mps) {
            (Some(Schedule::Fixed), None) => Err(ParamError::new(
                "control.schedule",
                "\"fixed\"",
                "needs control.design_wind_speed_mps (or --design-wind U): the wind speed the fixed gain is designed at",
            )),
            (Some(Schedule::PerWindSpeed), Some(u)) => Err(ParamError::new(
                "control.schedule",
                "\"per-wind-speed\"",
                &format!(
                    "contradicts control.design_wind_speed_mps = {} (a fixed design wind speed): remove one",
                    Num(u)
                ),
            )),
            _ => Ok(()),
        }
    }
}

impl ActuatorParams {
    fn validate(&self) -> Result<(), ParamError> {
        if let Some(f) = self.force_limit_n {
            // Below 1 N an actuator is no actuator on a stay cable (its
            // weight alone is kilonewtons); above 1e8 N no limit at all.
            within("control.force_limit_n", f, 1.0, 1e8)?;
        }
        if let Some(t) = self.time_constant_s {
            // Below 10 us a lag is no lag, and its rate would overflow the state.
            within("control.actuator_time_constant_s", t, 1e-5, 1e3)?;
        }
        Ok(())
    }
}

/// The first entry equal to an earlier one, with its index.
pub fn first_repeat<T: PartialEq>(items: &[T]) -> Option<(usize, &T)> {
    items
        .iter()
        .enumerate()
        .find(|(k, x)| items[..*k].contains(x))
}

fn validate_mode_list(modes: &[usize], elements: usize) -> Result<(), ParamError> {
    if modes.is_empty() {
        return Err(ParamError::new(
            "control.modes",
            "[]",
            "must name at least one cable mode",
        ));
    }
    if let Some((k, &n)) = first_repeat(modes) {
        return Err(ParamError::new(
            "control.modes",
            n,
            &format!("mode {n} is listed twice (entry {})", k + 1),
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
    fn validate(&self, cable: &CableParams, max_ratio: f64) -> Result<(), ParamError> {
        let elements = cable.elements;
        let limit = max_ratio * cable.length;
        within("initial.perturbation_m", self.perturbation_m, -limit, limit)?;
        if !(1..elements).contains(&self.perturbation_mode) {
            return Err(ParamError::new(
                "initial.perturbation_mode",
                self.perturbation_mode,
                &format!("must lie in [1, cable.elements - 1 = {}]", elements - 1),
            ));
        }
        within(
            "initial.rivulet_angle_rad",
            self.rivulet_angle_rad,
            -std::f64::consts::PI,
            std::f64::consts::PI,
        )
    }
}

impl SolverParams {
    fn validate(&self, duration: f64) -> Result<(), ParamError> {
        if !(self.rtol.is_finite() && (1e-13..1.0).contains(&self.rtol)) {
            return Err(ParamError::number(
                "solver.rtol",
                self.rtol,
                "must lie in [1e-13, 1)",
            ));
        }
        within("solver.atol", self.atol, 1e-15, 1.0)?;
        if self.max_steps < 1 {
            return Err(ParamError::new(
                "solver.max_steps",
                self.max_steps,
                "must be >= 1",
            ));
        }
        if let Some(hm) = self.max_step_s {
            positive("solver.max_step_s", hm)?;
            let least = duration / self.max_steps as f64;
            if hm < least {
                return Err(ParamError::number(
                    "solver.max_step_s",
                    hm,
                    &format!(
                        "must be >= simulation.duration_s / solver.max_steps = {} s (the run could never finish)",
                        Num(least)
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl SimulationParams {
    fn validate(&self) -> Result<(), ParamError> {
        positive("simulation.duration_s", self.duration_s)?;
        positive("simulation.output_interval_s", self.output_interval_s)?;
        if self.output_interval_s > self.duration_s {
            return Err(ParamError::number(
                "simulation.output_interval_s",
                self.output_interval_s,
                &format!(
                    "must not exceed simulation.duration_s = {}",
                    Num(self.duration_s)
                ),
            ));
        }
        let r = self.max_displacement_ratio;
        if !(r.is_finite() && r > 0.0 && r <= 1.0) {
            return Err(ParamError::number(
                "simulation.max_displacement_ratio",
                r,
                "must lie in (0, 1]",
            ));
        }
        non_negative(
            "simulation.max_time_outside_table_s",
            self.max_time_outside_table_s,
        )?;
        within(
            "simulation.max_record_mib",
            self.max_record_mib,
            1.0,
            1048576.0,
        )
    }
}

/// A TOML value as a person wrote it, for messages.
fn shown(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("\"{s}\""),
        other => other.to_string(),
    }
}

fn number_of(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl TryFrom<toml::Value> for DamperCoefficient {
    type Error = String;
    fn try_from(v: toml::Value) -> Result<Self, String> {
        match (&v, number_of(&v)) {
            (_, Some(c)) => Ok(DamperCoefficient::Value(c)),
            (toml::Value::String(s), _) if s == "optimal" => {
                Ok(DamperCoefficient::Named(OptimalTag::Optimal))
            }
            _ => Err(format!(
                "damper.coefficient must be a number [N s/m] or \"optimal\" (Krenk's optimum), not {}",
                shown(&v)
            )),
        }
    }
}

impl TryFrom<toml::Value> for ModeSelection {
    type Error = String;
    fn try_from(v: toml::Value) -> Result<Self, String> {
        let accepted = "a list of cable mode numbers >= 1 (e.g. [1, 2]) or \"unstable\"";
        match &v {
            toml::Value::String(s) if s == "unstable" => {
                Ok(ModeSelection::Named(UnstableTag::Unstable))
            }
            toml::Value::Integer(n) if *n >= 0 => Ok(ModeSelection::Modes(vec![*n as usize])),
            toml::Value::Array(items) => items
                .iter()
                .map(|x| match x {
                    toml::Value::Integer(n) if *n >= 0 => Ok(*n as usize),
                    _ => Err(format!(
                        "control.modes must be {accepted}; the entry {} is not a mode number",
                        shown(x)
                    )),
                })
                .collect::<Result<_, _>>()
                .map(ModeSelection::Modes),
            _ => Err(format!(
                "control.modes must be {accepted}, not {}",
                shown(&v)
            )),
        }
    }
}

impl TryFrom<toml::Value> for DampingTarget {
    type Error = String;
    fn try_from(v: toml::Value) -> Result<Self, String> {
        let bad = || {
            format!(
                "control.target_damping_ratio must be a number or a list of numbers (one per selected mode), not {}",
                shown(&v)
            )
        };
        match &v {
            toml::Value::Array(items) => items
                .iter()
                .map(|x| number_of(x).ok_or_else(bad))
                .collect::<Result<_, _>>()
                .map(DampingTarget::PerMode),
            other => number_of(other).map(DampingTarget::All).ok_or_else(bad),
        }
    }
}

/// Reads a command-line word the way the same value in a config file is read:
/// numbers become TOML numbers, a comma-separated list of whole numbers a TOML
/// array, anything else a TOML string, and serde decides (so the CLI, the config
/// file and Python accept the same words, e.g. `optimal`, `unstable`).
fn from_config_word<T: TryFrom<toml::Value>>(s: &str, as_list: bool) -> Option<T> {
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
    T::try_from(value).ok()
}

impl std::str::FromStr for DamperCoefficient {
    type Err = String;
    /// A coefficient \[N s/m\] or `optimal`.
    fn from_str(s: &str) -> Result<Self, String> {
        from_config_word(s, false).ok_or_else(|| {
            format!(
                "`{s}` is neither a number [N s/m] nor `optimal`{}",
                lowercase_hint(s, &["optimal"])
            )
        })
    }
}

impl std::str::FromStr for ModeSelection {
    type Err = String;
    /// Cable mode numbers separated by commas (`1,2`) or `unstable`.
    fn from_str(s: &str) -> Result<Self, String> {
        from_config_word(s, true).ok_or_else(|| {
            format!(
                "`{s}` is not a cable mode number, a comma-separated list of them (e.g. `1,2`) or `unstable`{}",
                lowercase_hint(s, &["unstable"])
            )
        })
    }
}

/// The most wind speeds one sweep or stability diagram takes (the CLI's grid
/// and Python's lists alike).
pub const MAX_WIND_SPEEDS: usize = 100_000;

/// Refuses more than [`MAX_WIND_SPEEDS`] wind speeds, before anything is
/// assembled.
pub fn check_wind_speed_count(field: &str, n: usize) -> Result<(), ParamError> {
    if n > MAX_WIND_SPEEDS {
        return Err(ParamError::new(
            field,
            format!("{n} speeds"),
            &format!("at most {MAX_WIND_SPEEDS} wind speeds in one call: split the study"),
        ));
    }
    Ok(())
}

/// The semi-active magnetorheological (MR) damper of the `semiactive` case
/// (`[semiactive]`; see `docs/semiactive.md` for the sources and the scaling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SemiactiveParams {
    /// The damper's model. Default `"bouc-wen"`.
    pub model: MrModelKind,
    /// Its command law. Default `"clipped-optimal"`.
    pub law: SemiactiveLaw,
    /// `a` \[m\], distance from the lower support; `None`: the viscous
    /// damper's `damper.position_m`. Valid as `damper.position_m`.
    pub position_m: Option<f64>,
    /// `F_max` \[N\], the force capacity: the largest force of the damper at
    /// `V_max` under a sinusoidal stroke of velocity amplitude
    /// `reference_velocity_mps` at the cable's first natural frequency. The
    /// force parameters of `bouc_wen` (and `bingham`) are scaled to it.
    /// Default 8500 (the optimal viscous damper's peak force at 9 m/s on the
    /// default cable). Valid: 1 <= F_max <= 1e8.
    pub max_force_n: f64,
    /// `v_ref` \[m/s\], the damper's velocity amplitude at which the capacity
    /// is stated. Default 0.07 (the optimal viscous damper's peak force at
    /// 9 m/s over its coefficient, 8.5 kN / 1.22e5 N s/m). Valid: (0, 10].
    pub reference_velocity_mps: f64,
    /// `kappa = k a / T` \[-\], the negative stiffness the `clipped-viscous`
    /// law emulates, relative to the cable's stiffness at the damper.
    /// Default -0.3. Valid: -0.9 <= kappa <= 0.
    pub negative_stiffness_ratio: f64,
    /// `P_max` \[W\], the coil's electrical power at `V_max` (it scales with
    /// the command squared). Default 50 (Yang et al. 2002: the 200 kN damper
    /// draws under 50 W). Valid: [0, 1e5].
    pub power_at_max_w: f64,
    /// The modified Bouc-Wen parameters *before* scaling to `max_force_n`,
    /// SI units. Default: Spencer et al. 1997's laboratory damper.
    pub bouc_wen: BoucWenParams,
    /// `v_s` \[m/s\], the Bingham model's smoothing velocity: the friction
    /// force is `f_c tanh(x'/v_s)`. Default 0.005. Valid: [1e-6, 1].
    pub bingham_smoothing_mps: f64,
    /// `delta` \[-\], the clipped laws' switching band: the command is
    /// `V_max (1 + tanh(w / delta - 3)) / 2` with `w` Dyke's `(f_c - f) f`
    /// made relative to the forces ([`crate::control::switch_argument`];
    /// `F_max` only sets its floor `0.01 F_max`) instead of the exact step
    /// `V_max H(w)` (which chatters in a sliding mode no adaptive integrator
    /// steps through). Default 0.01.
    /// Valid: [1e-4, 1].
    pub switching_band: f64,
    /// `X_lin` \[m\], the stroke amplitude at which a constant-command
    /// damper is replaced by its equivalent linear damper in the linear
    /// tools (`stability`, `poles`, the sweep's linear prediction), at the
    /// cable's first frequency; `None`: the reference stroke,
    /// `reference_velocity_mps / (2 pi f_1)`. Valid: (0, 1].
    pub linearization_amplitude_m: Option<f64>,
}

impl Default for SemiactiveParams {
    fn default() -> Self {
        SemiactiveParams {
            model: MrModelKind::BoucWen,
            law: SemiactiveLaw::ClippedOptimal,
            position_m: None,
            max_force_n: 8500.0,
            reference_velocity_mps: 0.07,
            negative_stiffness_ratio: -0.3,
            power_at_max_w: 50.0,
            bouc_wen: BoucWenParams::SPENCER_1997,
            bingham_smoothing_mps: 0.005,
            switching_band: 0.01,
            linearization_amplitude_m: None,
        }
    }
}

/// Which model the MR damper follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MrModelKind {
    /// The modified Bouc-Wen model of Spencer et al. (1997): hysteresis with
    /// three own states (`y`, `z`, and the filtered command `u`).
    BoucWen,
    /// The Bingham model: friction plus viscous, fitted to the Bouc-Wen
    /// model's post-yield branch (one own state, `u`).
    Bingham,
}

impl MrModelKind {
    /// The name in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MrModelKind::BoucWen => "bouc-wen",
            MrModelKind::Bingham => "bingham",
        }
    }
}

/// How the MR damper's command `v` is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SemiactiveLaw {
    /// `v = 0`: the damper as a passive device with no current.
    PassiveOff,
    /// `v = V_max`: passive at full current.
    PassiveOn,
    /// Dyke et al. (1996): `v = V_max H((f_c - f) f)`, `f_c` the force the
    /// `[control]` design demands at the damper (its feedback, sensors and
    /// observer), `f` the measured damper force.
    ClippedOptimal,
    /// The same clipping of the force of a viscous damper with negative
    /// stiffness, `f_c = -c x' - k x` at the damper (its own stroke and
    /// velocity; no model of the cable or the rivulet): `k = kappa T / a`,
    /// `c` the optimum for mode 1 with that stiffness, `(1 + kappa)` times
    /// Krenk's.
    ClippedViscous,
}

impl SemiactiveLaw {
    /// Every law, in report order.
    pub const ALL: [SemiactiveLaw; 4] = [
        SemiactiveLaw::PassiveOff,
        SemiactiveLaw::PassiveOn,
        SemiactiveLaw::ClippedOptimal,
        SemiactiveLaw::ClippedViscous,
    ];

    /// The name in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SemiactiveLaw::PassiveOff => "passive-off",
            SemiactiveLaw::PassiveOn => "passive-on",
            SemiactiveLaw::ClippedOptimal => "clipped-optimal",
            SemiactiveLaw::ClippedViscous => "clipped-viscous",
        }
    }
}

impl std::str::FromStr for SemiactiveLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let names: Vec<&str> = SemiactiveLaw::ALL.iter().map(|l| l.name()).collect();
        SemiactiveLaw::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown semi-active law `{s}`: expected one of {}{}",
                    names.join(", "),
                    lowercase_hint(s, &names)
                )
            })
    }
}

impl std::str::FromStr for MrModelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bouc-wen" => Ok(MrModelKind::BoucWen),
            "bingham" => Ok(MrModelKind::Bingham),
            _ => Err(format!(
                "unknown MR damper model `{s}`: expected bouc-wen or bingham{}",
                lowercase_hint(s, &["bouc-wen", "bingham"])
            )),
        }
    }
}

/// The modified Bouc-Wen model's parameters (Spencer, Dyke, Sain and Carlson,
/// *Phenomenological model for magnetorheological dampers*, J. Eng. Mech.
/// 123(3), 1997, 230-238, Table 1), in SI units:
/// `F = c1 y' + k1 (x - x0)`,
/// `z' = -gamma |x' - y'| z |z|^(n-1) - beta (x' - y') |z|^n + A (x' - y')`,
/// `y' = (alpha z + c0 x' + k0 (x - y)) / (c0 + c1)`,
/// `alpha = alpha_a + alpha_b u` (and `c0`, `c1` alike), `u' = -eta (u - v)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BoucWenParams {
    /// `alpha_a` \[N/m\].
    pub alpha_a: f64,
    /// `alpha_b` \[N/(m V)\].
    pub alpha_b: f64,
    /// `c0_a` \[N s/m\].
    pub c0_a: f64,
    /// `c0_b` \[N s/(m V)\].
    pub c0_b: f64,
    /// `c1_a` \[N s/m\].
    pub c1_a: f64,
    /// `c1_b` \[N s/(m V)\].
    pub c1_b: f64,
    /// `k0` \[N/m\].
    pub k0: f64,
    /// `k1` \[N/m\], the accumulator's stiffness.
    pub k1: f64,
    /// `x0` \[m\], the accumulator's initial displacement (its preload
    /// `k1 x0` is taken at installation: the cable sees `k1 x`).
    pub x0: f64,
    /// `gamma` \[m^-n\].
    pub gamma: f64,
    /// `beta` \[m^-n\].
    pub beta: f64,
    /// `A` \[-\].
    pub a: f64,
    /// `n` \[-\].
    pub n: f64,
    /// `eta` \[1/s\], the command filter's rate.
    pub eta: f64,
    /// `V_max` \[V\], the largest command.
    pub v_max: f64,
}

impl BoucWenParams {
    /// Spencer et al. (1997), Table 1, converted from N, cm, s to SI.
    pub const SPENCER_1997: BoucWenParams = BoucWenParams {
        alpha_a: 140.0e2,
        alpha_b: 695.0e2,
        c0_a: 21.0e2,
        c0_b: 3.50e2,
        c1_a: 283.0e2,
        c1_b: 2.95e2,
        k0: 46.9e2,
        k1: 5.00e2,
        x0: 14.3e-2,
        gamma: 363.0e4,
        beta: 363.0e4,
        a: 301.0,
        n: 2.0,
        eta: 190.0,
        v_max: 2.25,
    };

    /// Every parameter by name, for reports (`alpha_a` ... `v_max`).
    pub fn named(&self) -> [(&'static str, f64); 15] {
        [
            ("alpha_a", self.alpha_a),
            ("alpha_b", self.alpha_b),
            ("c0_a", self.c0_a),
            ("c0_b", self.c0_b),
            ("c1_a", self.c1_a),
            ("c1_b", self.c1_b),
            ("k0", self.k0),
            ("k1", self.k1),
            ("x0", self.x0),
            ("gamma", self.gamma),
            ("beta", self.beta),
            ("a", self.a),
            ("n", self.n),
            ("eta", self.eta),
            ("v_max", self.v_max),
        ]
    }

    /// Each parameter finite and in [0, 1e12]; `c1_a`, `A`, `eta` and
    /// `V_max` > 0, `gamma + beta` > 0; `gamma`, `beta` <= 1e9 and
    /// `eta` <= 1e5; `n` in [1, 10].
    fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in self.named() {
            let field = format!("semiactive.bouc_wen.{name}");
            within(&field, v, 0.0, 1e12)?;
        }
        for (name, v) in [
            ("c1_a", self.c1_a),
            ("a", self.a),
            ("eta", self.eta),
            ("v_max", self.v_max),
        ] {
            positive(&format!("semiactive.bouc_wen.{name}"), v)?;
        }
        if self.gamma + self.beta <= 0.0 {
            return Err(ParamError::number(
                "semiactive.bouc_wen.gamma",
                self.gamma,
                "gamma + beta must be > 0 (the hysteresis's bound z_max = (A / (gamma + beta))^(1/n))",
            ));
        }
        // The rates an explicit step must resolve stay within what the
        // stroke tests' RK4 (at most 1e5 steps a sample) can follow.
        within("semiactive.bouc_wen.gamma", self.gamma, 0.0, 1e9)?;
        within("semiactive.bouc_wen.beta", self.beta, 0.0, 1e9)?;
        within("semiactive.bouc_wen.eta", self.eta, 0.0, 1e5)?;
        within("semiactive.bouc_wen.n", self.n, 1.0, 10.0)
    }
}

impl Default for BoucWenParams {
    fn default() -> Self {
        BoucWenParams::SPENCER_1997
    }
}

impl SemiactiveParams {
    /// The stroke amplitude of the equivalent linear damper \[m\] on a
    /// cable of first frequency `f1` \[Hz\].
    pub fn linearization_stroke(&self, f1: f64) -> f64 {
        self.linearization_amplitude_m
            .unwrap_or(self.reference_velocity_mps / (2.0 * std::f64::consts::PI * f1))
    }

    /// Where the MR damper acts \[m\].
    pub fn position(&self, damper: &DamperParams) -> f64 {
        self.position_m.unwrap_or(damper.position_m)
    }

    fn validate(&self, params: &Params) -> Result<(), ParamError> {
        let cable = &params.cable;
        if let Some(a) = self.position_m {
            port_position("semiactive.position_m", a, cable.length)?;
        }
        within("semiactive.max_force_n", self.max_force_n, 1.0, 1e8)?;
        positive(
            "semiactive.reference_velocity_mps",
            self.reference_velocity_mps,
        )?;
        within(
            "semiactive.reference_velocity_mps",
            self.reference_velocity_mps,
            0.0,
            10.0,
        )?;
        within(
            "semiactive.negative_stiffness_ratio",
            self.negative_stiffness_ratio,
            -0.9,
            0.0,
        )?;
        within("semiactive.power_at_max_w", self.power_at_max_w, 0.0, 1e5)?;
        within(
            "semiactive.bingham_smoothing_mps",
            self.bingham_smoothing_mps,
            1e-6,
            1.0,
        )?;
        within("semiactive.switching_band", self.switching_band, 1e-4, 1.0)?;
        if let Some(x) = self.linearization_amplitude_m {
            positive("semiactive.linearization_amplitude_m", x)?;
            within("semiactive.linearization_amplitude_m", x, 0.0, 1.0)?;
        }
        self.bouc_wen.validate()
    }
}

impl SemiactiveParams {
    /// Whether every field is the default (then a config written back
    /// leaves the section out).
    pub fn is_default(&self) -> bool {
        *self == SemiactiveParams::default()
    }
}

/// The one-point spectrum of the turbulent wind (`turbulence.spectrum`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpectrumKind {
    /// von Karman: `f S_u / sigma_u^2 = 4 n / (1 + 70.8 n^2)^(5/6)` and
    /// `f S_w / sigma_w^2 = 4 n (1 + 755.2 n^2) / (1 + 283.2 n^2)^(11/6)`,
    /// `n = f L / U` (ESDU 85020).
    VonKarman,
    /// The Kaimal form of EN 1991-1-4 Annex B for both components:
    /// `f S / sigma^2 = 6.8 n / (1 + 10.2 n)^(5/3)`, `n = f L / U`.
    Kaimal,
}

impl SpectrumKind {
    /// The name in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::VonKarman => "von-karman",
            SpectrumKind::Kaimal => "kaimal",
        }
    }
}

/// A turbulent wind along the cable (`[turbulence]`; `docs/turbulence.md`):
/// the along-wind `u(x, t)` and vertical `w(x, t)` components at every
/// element midpoint, generated by the spectral representation method
/// (Shinozuka and Deodatis 1991) from a one-point spectrum with Davenport
/// coherence. Off (the steady wind, to the bit) while both intensities are 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurbulenceParams {
    /// `I_u = sigma_u / U0` \[-\], the along-wind turbulence intensity.
    /// Default 0 (no turbulence). Valid: [0, 0.5].
    pub intensity_u: f64,
    /// `I_w = sigma_w / U0` \[-\]; `None`: `I_u / 2` (`sigma_w / sigma_u`
    /// about 0.5 over open terrain, ESDU 85020). Valid: [0, 0.5].
    pub intensity_w: Option<f64>,
    /// The one-point spectrum. Default `"von-karman"`.
    pub spectrum: SpectrumKind,
    /// `xL_u` \[m\], the along-wind integral length scale. Default 150
    /// (EN 1991-1-4 Annex B, `300 (z/200)^alpha` at z = 50 m over terrain
    /// category II, 146 m). Valid: (0, 10000].
    pub length_scale_u_m: f64,
    /// `xL_w` \[m\], the vertical integral length scale. Default 17.5
    /// (ESDU's `0.35 z` at z = 50 m, as Burton et al. 2001 quote it).
    /// Valid: (0, 10000].
    pub length_scale_w_m: f64,
    /// `C_u` \[-\], Davenport's decay coefficient of `u`: the root-coherence
    /// of two points `dx` apart is `exp(-C_u f dx / U0)`. Default 10.
    /// Valid: [0, 100].
    pub coherence_decay_u: f64,
    /// `C_w` \[-\], the same for `w`. Default 6.5 (a common choice for a
    /// lateral separation; see `docs/turbulence.md` on its source).
    /// Valid: [0, 100].
    pub coherence_decay_w: f64,
    /// `f_c` \[Hz\], the highest frequency generated. Default 4 (eight times
    /// the default cable's first frequency). Valid: (0, sample_rate_hz / 2].
    pub cutoff_hz: f64,
    /// `f_s` \[Hz\], the rate of the generated samples (interpolated in
    /// time between them, C1 cubic). Default 16. Valid: [2 f_c, 1000].
    pub sample_rate_hz: f64,
    /// `df` \[Hz\], the frequency resolution; the field repeats after
    /// `1 / df`. `None`: `1 / simulation.duration_s` (one period is the run).
    /// Valid: > 0 and `1 / df >= simulation.duration_s`, and at most
    /// 2^22 samples in a period.
    pub frequency_resolution_hz: Option<f64>,
    /// The seed of the random phases (a realisation). Default 1. The field is
    /// the same for a seed on any number of threads.
    pub seed: u64,
    /// `tau` \[s\], the time constant with which the rivulet's equilibrium
    /// angle `theta0` follows the cable-mean wind speed (a first-order
    /// low-pass filter); `inf` keeps it at the mean `U0`, 0 follows at once.
    /// `None`: `2 zeta_r / omega_r`, the rivulet's own (overdamped)
    /// relaxation time, 6.4 s on the default cable. Valid: >= 0.
    pub equilibrium_time_constant_s: Option<f64>,
    /// `a` \[m\], the midspan amplitude whose exceedance the statistics over
    /// realisations report (the fraction of the last quarter of each run
    /// with `|u_mid - u_static| > a`). Default 0.05. Valid: > 0.
    pub exceedance_m: f64,
}

impl Default for TurbulenceParams {
    fn default() -> Self {
        TurbulenceParams {
            intensity_u: 0.0,
            intensity_w: None,
            spectrum: SpectrumKind::VonKarman,
            length_scale_u_m: 150.0,
            length_scale_w_m: 17.5,
            coherence_decay_u: 10.0,
            coherence_decay_w: 6.5,
            cutoff_hz: 4.0,
            sample_rate_hz: 16.0,
            frequency_resolution_hz: None,
            seed: 1,
            equilibrium_time_constant_s: None,
            exceedance_m: 0.05,
        }
    }
}

/// The most samples one period of a turbulent field may hold.
pub const MAX_FIELD_SAMPLES: usize = 1 << 22;

impl TurbulenceParams {
    /// Whether every field is the default (then a config written back
    /// leaves the section out).
    pub fn is_default(&self) -> bool {
        *self == TurbulenceParams::default()
    }

    /// `I_w` \[-\]: the given one, or `I_u / 2`.
    pub fn intensity_w(&self) -> f64 {
        self.intensity_w.unwrap_or(0.5 * self.intensity_u)
    }

    /// Whether the wind is turbulent (an intensity above 0).
    pub fn is_on(&self) -> bool {
        self.intensity_u > 0.0 || self.intensity_w() > 0.0
    }

    /// `df` \[Hz\] for a run of `duration` \[s\].
    pub fn frequency_resolution(&self, duration: f64) -> f64 {
        self.frequency_resolution_hz.unwrap_or(1.0 / duration)
    }

    fn validate(&self, duration: f64) -> Result<(), ParamError> {
        if self.seed > i64::MAX as u64 {
            return Err(ParamError::new(
                "turbulence.seed",
                self.seed,
                &format!("must lie in [0, {}]", i64::MAX),
            ));
        }
        within("turbulence.intensity_u", self.intensity_u, 0.0, 0.5)?;
        positive("turbulence.exceedance_m", self.exceedance_m)?;
        if let Some(iw) = self.intensity_w {
            within("turbulence.intensity_w", iw, 0.0, 0.5)?;
        }
        for (field, l) in [
            ("turbulence.length_scale_u_m", self.length_scale_u_m),
            ("turbulence.length_scale_w_m", self.length_scale_w_m),
        ] {
            positive(field, l)?;
            within(field, l, 0.0, 1e4)?;
        }
        within(
            "turbulence.coherence_decay_u",
            self.coherence_decay_u,
            0.0,
            100.0,
        )?;
        within(
            "turbulence.coherence_decay_w",
            self.coherence_decay_w,
            0.0,
            100.0,
        )?;
        positive("turbulence.cutoff_hz", self.cutoff_hz)?;
        within(
            "turbulence.sample_rate_hz",
            self.sample_rate_hz,
            1e-6,
            1000.0,
        )?;
        let nyquist = 0.5 * self.sample_rate_hz;
        if self.cutoff_hz > nyquist {
            return Err(ParamError::number(
                "turbulence.cutoff_hz",
                self.cutoff_hz,
                &format!(
                    "must not exceed the Nyquist frequency of turbulence.sample_rate_hz = {} Hz, {} Hz",
                    Num(self.sample_rate_hz),
                    Num(nyquist)
                ),
            ));
        }
        if let Some(given) = self.frequency_resolution_hz {
            positive("turbulence.frequency_resolution_hz", given)?;
        }
        self.validate_time_constant()?;
        if !self.is_on() {
            // The field's length follows the run: checked only when it is made.
            return Ok(());
        }
        self.validate_sampling(duration)
    }

    /// The checks of the field's length for a run of `duration` \[s\]
    /// (made whenever a field is generated, turbulence on or not): `df`
    /// against the run, the cut-off against `df`, the samples in a period.
    ///
    /// # Errors
    /// A [`ParamError`] naming the field.
    pub fn validate_sampling(&self, duration: f64) -> Result<(), ParamError> {
        let df = self.frequency_resolution(duration);
        if let Some(given) = self.frequency_resolution_hz {
            // A small slack: `1 / (1 / T)` may round below T.
            if 1.0 / given < duration * (1.0 - 1e-12) {
                return Err(ParamError::number(
                    "turbulence.frequency_resolution_hz",
                    given,
                    &format!(
                        "must be <= 1 / simulation.duration_s = {} Hz: the field repeats after 1 / df = {} s, shorter than the run",
                        Num(1.0 / duration),
                        Num(1.0 / given)
                    ),
                ));
            }
        }
        if self.cutoff_hz < df {
            return Err(ParamError::number(
                "turbulence.cutoff_hz",
                self.cutoff_hz,
                &format!("must be >= the frequency resolution df = {} Hz", Num(df)),
            ));
        }
        let samples = (self.sample_rate_hz / df).ceil();
        if samples > MAX_FIELD_SAMPLES as f64 {
            return Err(ParamError::number(
                "turbulence.sample_rate_hz",
                self.sample_rate_hz,
                &format!(
                    "gives {} samples in the field's period 1 / df = {} s, more than {MAX_FIELD_SAMPLES}: lower the rate or raise df",
                    Num(samples),
                    Num(1.0 / df)
                ),
            ));
        }
        Ok(())
    }

    fn validate_time_constant(&self) -> Result<(), ParamError> {
        if let Some(tau) = self.equilibrium_time_constant_s {
            if tau.is_nan() || tau < 0.0 {
                return Err(ParamError::number(
                    "turbulence.equilibrium_time_constant_s",
                    tau,
                    "must be >= 0 (inf: the rivulet stays at the mean speed's equilibrium)",
                ));
            }
        }
        Ok(())
    }
}
