//! The TOML config of `rwiv --config` and `Params.from_toml`: the parameter
//! sections of [`Params`] plus a `[data]` table naming the user's own tables.
//!
//! Parsing is pure (text in, values out); reading the file and the tables is the
//! caller's. Errors carry the line and column of the user's text. A UTF-8
//! byte-order mark is accepted.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, RwivError};
use crate::params::{
    CableParams, ControlParams, DamperParams, DeviceParams, InitialParams, Params, RivuletParams,
    SemiactiveParams, SimulationParams, SolverParams, TurbulenceParams, WindParams,
};

/// The `[data]` table of a config file: paths of the user's own tables (relative
/// paths are relative to the config file; see [`StudyConfig::resolve_paths`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataPaths {
    /// The `Cl, Cd(phi)` table (header `phi_deg,cl,cd`).
    pub aero: Option<PathBuf>,
    /// The `theta0(U0)` table (header `u0_mps,theta0_deg`).
    pub rivulet_equilibrium: Option<PathBuf>,
}

/// A parsed config: the parameters (not yet validated) and the data paths.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyConfig {
    pub params: Params,
    pub data: DataPaths,
}

/// The file's shape: every section of [`Params`] plus `[data]`. Built into a
/// `Params` with a full struct literal, so a new section cannot be forgotten here.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
#[derive(Default)]
struct ConfigFile {
    cable: CableParams,
    wind: WindParams,
    rivulet: RivuletParams,
    damper: DamperParams,
    control: ControlParams,
    initial: InitialParams,
    solver: SolverParams,
    simulation: SimulationParams,
    semiactive: SemiactiveParams,
    turbulence: TurbulenceParams,
    #[serde(rename = "device")]
    devices: Vec<DeviceParams>,
    data: DataPaths,
}

impl StudyConfig {
    /// Parses config text; `source_name` labels the errors (e.g. the file name).
    /// Unknown keys and wrong types are errors naming the key, with its line.
    ///
    /// ```
    /// use rwiv_core::StudyConfig;
    /// let c = StudyConfig::from_toml("[cable]\ntension = 1.2e6\n", "x.toml").unwrap();
    /// assert_eq!(c.params.cable.tension, 1.2e6);
    /// let e = StudyConfig::from_toml("[cable]\ntension = \"big\"\n", "x.toml").unwrap_err();
    /// assert!(e.to_string().contains("line 2"), "{e}");
    /// ```
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let f: ConfigFile = parse(text, source_name)?;
        let params = Params {
            cable: f.cable,
            wind: f.wind,
            rivulet: f.rivulet,
            damper: f.damper,
            control: f.control,
            initial: f.initial,
            solver: f.solver,
            simulation: f.simulation,
            semiactive: f.semiactive,
            turbulence: f.turbulence,
            devices: f.devices,
            // A tuned controller comes from its own file (--controller).
            tuned: None,
        };
        Ok(StudyConfig {
            params,
            data: f.data,
        })
    }

    /// Makes relative data paths relative to `base` (the config file's folder).
    pub fn resolve_paths(mut self, base: &Path) -> Self {
        let resolve =
            |p: Option<PathBuf>| p.map(|p| if p.is_relative() { base.join(p) } else { p });
        self.data.aero = resolve(self.data.aero.take());
        self.data.rivulet_equilibrium = resolve(self.data.rivulet_equilibrium.take());
        self
    }
}

/// Config text (a UTF-8 byte-order mark accepted) into `T`, every top-level key
/// a section; errors carry the line and column of the text.
fn parse<T: serde::de::DeserializeOwned>(text: &str, source_name: &str) -> Result<T, ConfigError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |message: String| ConfigError {
        source_name: source_name.to_owned(),
        message,
    };
    check_sections(text).map_err(err)?;
    toml::from_str(text).map_err(|e| err(e.to_string().trim_end().to_owned()))
}

/// Every top-level key must be a section (`[cable]`, ...): a bare
/// `elements = 20` is a misplaced field, named as such.
fn check_sections(text: &str) -> Result<(), String> {
    // A text that does not parse is reported by the typed parse, with its line.
    let Ok(table) = text.parse::<toml::Table>() else {
        return Ok(());
    };
    // `[[device]]` is the one array of tables.
    let section = |key: &str, v: &toml::Value| {
        v.is_table()
            || (key == "device" && v.as_array().is_some_and(|a| a.iter().all(|t| t.is_table())))
    };
    match table.iter().find(|(k, v)| !section(k, v)) {
        Some((key, value)) => Err(format!(
            "top-level key `{key}` = {value} is not a section: fields go under their section, e.g. [cable] elements = 20"
        )),
        None => Ok(()),
    }
}

impl Params {
    /// Parses the parameter sections of a config text (a `[data]` table is
    /// refused here: use [`StudyConfig::from_toml`] for a whole config) and
    /// validates them.
    ///
    /// ```
    /// use rwiv_core::Params;
    /// let e = Params::from_toml("[cable]\ntension = nan\n", "x.toml").unwrap_err();
    /// assert!(e.to_string().contains("cable.tension"), "{e}");
    /// ```
    pub fn from_toml(text: &str, source_name: &str) -> Result<Params, RwivError> {
        let p: Params = parse(text, source_name)?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as TOML (every field; NaN and infinities kept as `nan`,
    /// `inf`), readable by [`Params::from_toml`] and `rwiv --config`.
    pub fn to_toml(&self) -> String {
        // Plain structs of numbers, strings and lists: serialisation cannot fail.
        toml::to_string(self).unwrap_or_default()
    }
}
