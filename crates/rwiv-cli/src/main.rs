//! `rwiv`: rain-wind induced vibration of stay cables from the command line.
//!
//! Thin by design: parse arguments and files, call rwiv-core, write files, report.

mod bridge;
mod config;
mod interrupt;
mod netcdf;
mod output;
mod plot;
mod report;
mod tune;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rwiv_core::error::Num;
use rwiv_core::{
    AeroData, CableRivuletModel, ControlCase, DamperCoefficient, DampingTarget, ModeSelection,
    Params, Record, RwivError, SweepPoint, grid_points, sweep_points, wind_speed_grid,
};

use interrupt::EXIT_INTERRUPTED;
use output::SweepRow;

/// Exit code for bad input (as clap uses for bad arguments).
const EXIT_INPUT: u8 = 2;
/// Exit code for a failed computation (or a sweep with failed points).
const EXIT_FAILED: u8 = 1;
/// A write to stdout whose reader had gone (`| head`); never the exit code:
/// rwiv then ends quietly with 0, as `cat` does.
const EXIT_PIPE: u8 = 141;

#[derive(Parser)]
#[command(
    name = "rwiv",
    version,
    about = "Rain-wind induced vibration of bridge stay cables: nonlinear cable-rivulet simulation in three cases (none: the bare cable; passive: a viscous damper, Krenk's optimum; active: modal pole placement), and stability from the linear model",
    long_about = "Simulates a taut stay cable with an oscillating upper rivulet under quasi-steady wind \
                  (FE cable; by default `--method auto`: the Rosenbrock-W method ROS34PW2, its linear part \
                  implicit, for the bare cable, the damper and full-state feedback that applies no force, and Dormand-Prince 5(4) \
                  for any other controller) in three cases: `none` (the bare cable), `passive` \
                  (a linear viscous damper near the lower support, Krenk's optimum by default) and \
                  `active` (modal pole placement on the linearised system, applied to the nonlinear one).\n\
                  The built-in aerodynamic and rivulet-equilibrium tables are calibrated surrogates, not measurements."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Time series at one mean wind speed.
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
    /// Peak, steady and RMS response over a range of wind speeds, in parallel.
    #[command(allow_negative_numbers = true)]
    Sweep(SweepArgs),
    /// Open- and closed-loop poles of the linearised system and the modal gains.
    #[command(allow_negative_numbers = true)]
    Poles(PolesArgs),
    /// Damping ratio of a cable mode against the damper coefficient (FE, exact
    /// taut string, Krenk), and each curve's optimum.
    #[command(allow_negative_numbers = true)]
    Damper(DamperArgs),
    /// Stability from the linear model: the cable modes' damping against wind
    /// speed, the unstable bands and their edges, and yaw maps.
    #[command(allow_negative_numbers = true)]
    Stability(StabilityArgs),
    /// The MR damper alone under a sinusoidal stroke at constant commands
    /// (the standard damper test): force history, force-displacement and
    /// force-velocity loops, the equivalent linear damper, every parameter.
    #[command(allow_negative_numbers = true)]
    Device(DeviceArgs),
    /// A turbulent wind field along the cable on its own: U0 + u and w at
    /// every element midpoint, sample by sample (to check the generator).
    #[command(allow_negative_numbers = true)]
    Wind(WindArgs),
    /// A bridge's cables from a table: the PTI and Eurocode Scruton numbers
    /// with and without a damper, the damper each cable needs, and the
    /// model's galloping bands beside them; writes DIR/cables.csv,
    /// DIR/report.html and DIR/bridge.nc.
    Bridge(bridge::BridgeArgs),
    /// One fixed-order output-feedback controller for every wind speed and
    /// rivulet state of a grid (worst-case spectral abscissa, then H2, over
    /// reduced plants; checked on the full plants of the grid and of a grid
    /// twice as fine); writes it as JSON for `--controller`.
    Tune(tune::TuneArgs),
    /// Write a commented TOML config with every default.
    Init {
        /// Where to write it (`-` for stdout).
        #[arg(default_value = "rwiv.toml")]
        file: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
}

/// The time integration's options, for the commands that integrate
/// (`simulate`, `sweep`); they override the config file.
#[derive(Args, Clone, Default)]
struct Run {
    /// Simulated time [s].
    #[arg(long)]
    duration: Option<f64>,
    /// Output sampling interval [s].
    #[arg(long)]
    output_interval: Option<f64>,
    /// Relative tolerance of the integrator.
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integrator.
    #[arg(long)]
    atol: Option<f64>,
    /// The integrator: auto (ROS34PW2 for the bare cable, the damper and the
    /// MR damper, DOPRI5 for active control that applies force and for the
    /// bare cable in a turbulent wind), dopri5 or ros34pw2.
    #[arg(long, value_name = "auto|dopri5|ros34pw2")]
    method: Option<rwiv_core::SolverMethod>,
    /// Along-wind turbulence intensity I_u of a turbulent wind along the
    /// cable (0, the default: the steady wind; I_w defaults to I_u / 2; the
    /// spectrum, length scales, coherence and sampling in the config's
    /// [turbulence]).
    #[arg(long, value_name = "I")]
    turbulence_intensity: Option<f64>,
    /// The turbulent wind's seed: one realisation (default 1; a sweep's
    /// --seeds count up from it).
    #[arg(long)]
    seed: Option<u64>,
}

/// The model's options, shared by every command; they override the config file.
#[derive(Args, Clone)]
struct Common {
    /// TOML config (see `rwiv init`).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Own Cl/Cd table (CSV `phi_deg,cl,cd`, `#` notes allowed).
    #[arg(long, value_name = "FILE")]
    aero: Option<PathBuf>,
    /// Own rivulet-equilibrium table (CSV `u0_mps,theta0_deg`).
    #[arg(long, value_name = "FILE")]
    rivulet_equilibrium: Option<PathBuf>,
    /// Number of finite elements N.
    #[arg(long)]
    elements: Option<usize>,
    /// Cable tension T [N].
    #[arg(long)]
    tension: Option<f64>,
    /// Cable length L [m].
    #[arg(long)]
    length: Option<f64>,
    /// Mass per unit length mu [kg/m].
    #[arg(long)]
    mass_per_length: Option<f64>,
    /// Cable diameter D [m].
    #[arg(long)]
    diameter: Option<f64>,
    /// Structural damping ratio zeta_s (modes 1 and 2).
    #[arg(long)]
    damping_ratio: Option<f64>,
    /// Cable inclination alpha [deg].
    #[arg(long)]
    inclination: Option<f64>,
    /// Wind yaw beta [deg], from the normal of the cable plane (0: wind across the plane).
    #[arg(long)]
    yaw: Option<f64>,
    /// Damper distance from the lower support a [m].
    #[arg(long)]
    damper_position: Option<f64>,
    /// Damper coefficient [N s/m] or `optimal` (Krenk).
    #[arg(long)]
    damper_coefficient: Option<DamperCoefficient>,
}

/// The active controller's options, for the commands that design or run it
/// (`simulate`, `sweep`, `poles`, `stability`); they override the config file.
#[derive(Args, Clone, Default)]
struct Control {
    /// How the gain is made: modal (Eq. 12), lqr, or given (with --gain).
    #[arg(long, value_name = "modal|lqr|given")]
    design: Option<rwiv_core::DesignMethod>,
    /// A gain row k (f = -k (z - z_s)) from a file: .npy (float64) or text, 4N - 2
    /// entries in the layout [u, theta, u', theta']; implies --design given.
    #[arg(long, value_name = "FILE")]
    gain: Option<PathBuf>,
    /// A fixed-order controller written by `rwiv tune` (JSON), run by the
    /// `tuned` case at every wind speed; its actuator position is the
    /// actuator's.
    #[arg(long, value_name = "FILE")]
    controller: Option<PathBuf>,
    /// The linear model the gain and observer are designed on: full (cable and
    /// rivulet) or cable (the rivulet's load left out, treated as unknown).
    #[arg(long, value_name = "full|cable")]
    model: Option<rwiv_core::LinearModel>,
    /// Feed back a Kalman observer's estimate from the --sensor outputs instead of
    /// the full state.
    #[arg(long)]
    observer: bool,
    /// A sensor of the observer, repeatable: QUANTITY@POSITION[:NOISE_STD], e.g.
    /// `--sensor velocity@3 --sensor displacement@75` (displacement [m], velocity
    /// [m/s] or acceleration [m/s^2]; position [m] from the lower support).
    #[arg(long, value_name = "QUANTITY@POSITION")]
    sensor: Vec<String>,
    /// LQR force weight R [m/N].
    #[arg(long)]
    force_weight: Option<f64>,
    /// Design the controller once at this mean wind speed [m/s] and keep it fixed
    /// at every U0 (default: redesign at every U0, which needs U0 measured).
    #[arg(long, value_name = "U")]
    design_wind: Option<f64>,
    /// Actuator force limit f_max [N] (saturation).
    #[arg(long, value_name = "N")]
    force_limit: Option<f64>,
    /// First-order actuator lag tau [s].
    #[arg(long, value_name = "S")]
    actuator_lag: Option<f64>,
    /// Actively controlled cable modes of the modal design, comma-separated
    /// (e.g. `1,2`), or `unstable`.
    #[arg(long)]
    modes: Option<ModeSelection>,
    /// Closed-loop damping ratio of the modes of the modal design.
    #[arg(long)]
    target_damping: Option<f64>,
    /// Rivulet angular-velocity standard deviation of the stochastic linearisation [rad/s].
    #[arg(long)]
    rivulet_velocity_std: Option<f64>,
    /// Actuator distance from the lower support [m] (default: the damper's).
    #[arg(long)]
    actuator_position: Option<f64>,
    #[command(flatten)]
    mr: Mr,
}

/// The semi-active MR damper's options (`simulate`, `sweep`, `poles`,
/// `stability`, and alone for `device`).
#[derive(Args, Clone, Default)]
struct Mr {
    /// The semi-active MR damper's law (the `semiactive` case).
    #[arg(
        long,
        value_name = "passive-off|passive-on|clipped-optimal|clipped-viscous"
    )]
    semiactive_law: Option<rwiv_core::SemiactiveLaw>,
    /// The MR damper's model.
    #[arg(long, value_name = "bouc-wen|bingham")]
    mr_model: Option<rwiv_core::MrModelKind>,
    /// The MR damper's force capacity F_max [N] at V_max (its parameters are
    /// scaled to it; default 8500, the optimal viscous damper's peak at 9 m/s).
    #[arg(long, value_name = "N")]
    mr_max_force: Option<f64>,
}

impl Control {
    /// Applies the flags to `p.control`.
    fn apply(&self, p: &mut Params) -> Result<(), Failure> {
        let c = &mut p.control;
        if let Some(m) = &self.modes {
            c.modal.modes = m.clone();
        }
        if let Some(z) = self.target_damping {
            c.modal.target_damping_ratio = DampingTarget::All(z);
        }
        if let Some(v) = self.rivulet_velocity_std {
            c.rivulet_velocity_std = v;
        }
        if self.actuator_position.is_some() {
            c.actuator.position_m = self.actuator_position;
        }
        if let Some(path) = &self.controller {
            let t = tune::read_controller(path).map_err(Failure::input)?;
            if c.actuator.position_m.is_none() {
                c.actuator.position_m = Some(t.controller.actuator_position_m);
            }
            p.tuned = Some(t.controller);
        }
        let c = &mut p.control;
        if let Some(d) = self.design {
            c.design = d;
        }
        if let Some(m) = self.model {
            c.model = m;
        }
        if let Some(path) = &self.gain {
            if let Some(d) = self.design.filter(|&d| d != rwiv_core::DesignMethod::Given) {
                // As a config refuses control.gain with another design.
                return Err(Failure::input(format!(
                    "--gain gives the gain row, and --design {} would make its own: give one of them (--gain implies --design given)",
                    d.name()
                )));
            }
            c.gain = Some(config::read_gain(path).map_err(Failure::input)?);
            c.design = rwiv_core::DesignMethod::Given;
        }
        if self.observer {
            c.feedback = rwiv_core::Feedback::Observer;
        }
        if !self.sensor.is_empty() {
            c.sensors = self
                .sensor
                .iter()
                .map(|s| config::parse_sensor(s))
                .collect::<Result<_, _>>()
                .map_err(Failure::input)?;
        }
        if let Some(r) = self.force_weight {
            c.lqr.force_weight = r;
        }
        if self.design_wind.is_some() {
            c.schedule.design_wind_speed_mps = self.design_wind;
        }
        if self.force_limit.is_some() {
            c.actuator.force_limit_n = self.force_limit;
        }
        if self.actuator_lag.is_some() {
            c.actuator.time_constant_s = self.actuator_lag;
        }
        let (sa, mr) = (&mut p.semiactive, &self.mr);
        if let Some(l) = mr.semiactive_law {
            sa.law = l;
        }
        if let Some(m) = mr.mr_model {
            sa.model = m;
        }
        if let Some(f) = mr.mr_max_force {
            sa.max_force_n = f;
        }
        Ok(())
    }
}

#[derive(Args)]
struct SimulateArgs {
    /// Mean wind speed U0 [m/s].
    #[arg(long)]
    wind: f64,
    /// Control: none, passive, semiactive (the MR damper), active, or devices
    /// (the config's `[[device]]` list, e.g. a damper near each support);
    /// several, comma-separated (`none,passive,active`), run one after the
    /// other into one CSV and one overlaid plot.
    #[arg(long, value_delimiter = ',', default_value = "none")]
    control: Vec<ControlCase>,
    /// Also draw the midspan displacement and the force as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Output CSV (`-` for stdout).
    #[arg(long, default_value = "ts.csv")]
    out: PathBuf,
    /// Also write every nodal displacement and every rivulet angle.
    #[arg(long)]
    full: bool,
    #[command(flatten)]
    run: Run,
    #[command(flatten)]
    active: Control,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct WindArgs {
    /// Mean wind speed U0 [m/s].
    #[arg(long)]
    wind: f64,
    /// Output CSV (`-` for stdout): `t_s`, then `u_e<k>_mps` (U0 + u) and
    /// `w_e<k>_mps` per element k.
    #[arg(long, default_value = "field.csv")]
    out: PathBuf,
    #[command(flatten)]
    run: Run,
    #[command(flatten)]
    common: Common,
}

/// The mean wind speeds `--from`, `--from + --step`, ..., `--to` of the
/// commands that run a grid of them (`sweep`, `bridge`).
#[derive(Args, Clone, Copy)]
struct SpeedGrid {
    /// First wind speed [m/s].
    #[arg(long, default_value_t = 6.0)]
    from: f64,
    /// Last wind speed [m/s].
    #[arg(long, default_value_t = 14.0)]
    to: f64,
    /// Wind-speed step [m/s].
    #[arg(long, default_value_t = 0.5)]
    step: f64,
}

impl SpeedGrid {
    /// The speeds, or a refusal naming the bound.
    fn speeds(self) -> Result<Vec<f64>, Failure> {
        wind_speed_grid(self.from, self.to, self.step).map_err(|e| Failure::input(e.to_string()))
    }
}

#[derive(Args)]
struct SweepArgs {
    #[command(flatten)]
    grid: SpeedGrid,
    /// Cases to run, comma-separated: none, passive, semiactive (the MR
    /// damper), active, tuned (the --controller of `rwiv tune`), devices (the
    /// config's `[[device]]` list).
    #[arg(long, value_delimiter = ',', default_value = "none,passive,active")]
    cases: Vec<ControlCase>,
    /// Also draw peak midspan response vs wind speed as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Output CSV (`-` for stdout; the table then goes to stderr).
    #[arg(long, default_value = "sweep.csv")]
    out: PathBuf,
    /// Worker threads (default: all cores; at most 4 x the cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Keep the finished rows of an earlier (interrupted) run in `--out` computed
    /// from the same inputs, and compute only the missing points.
    #[arg(long)]
    resume: bool,
    /// In a turbulent wind (--turbulence-intensity): the realisations per
    /// (wind speed, case), seeds --seed, --seed + 1, ...; `--out` then holds
    /// their statistics and `--realisations` every run.
    #[arg(long, value_name = "N")]
    seeds: Option<usize>,
    /// The midspan amplitude [m] whose exceedance (fraction of the last
    /// quarter of a run) the turbulent statistics report (default 0.05).
    #[arg(long, value_name = "M")]
    above: Option<f64>,
    /// Where a turbulent sweep writes one row per (wind speed, case, seed)
    /// (default: `--out` with `_seeds` before its extension).
    #[arg(long, value_name = "FILE")]
    realisations: Option<PathBuf>,
    #[command(flatten)]
    run: Run,
    #[command(flatten)]
    active: Control,
    #[command(flatten)]
    common: Common,
}

/// How the linear-model commands report: a table or JSON on stdout, and
/// optionally a CSV and an SVG.
#[derive(Args)]
struct Report {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write the results as CSV (long format).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Also draw them as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

impl Report {
    /// True when the CSV or the SVG goes to stdout (`-`).
    fn data_on_stdout(&self) -> bool {
        let dash = Some(Path::new("-"));
        self.out.as_deref() == dash || self.plot.as_deref() == dash
    }

    /// Refuses a bad output path (or one that is an input) before any work.
    fn check(&self, inputs: &Inputs) -> Result<(), Failure> {
        check_outputs(
            &[
                ("--out", self.out.as_deref()),
                ("--plot", self.plot.as_deref()),
                ("--json", self.json.then_some(Path::new("-"))),
            ],
            inputs,
        )
    }

    /// Writes a result: the CSV to `--out`, the SVG to `--plot`, then the
    /// JSON (`--json`) or the table on stdout (stderr when a file is on `-`).
    fn write(
        &self,
        csv: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
        svg: impl FnOnce() -> Result<String, String>,
        json: impl FnOnce() -> Result<String, serde_json::Error>,
        table: impl FnOnce() -> String,
    ) -> Result<(), Failure> {
        if let Some(path) = &self.out {
            output::write_atomic(path, csv).map_err(write_failure)?;
        }
        if let Some(path) = &self.plot {
            let svg = svg().map_err(Failure::failed)?;
            output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(write_failure)?;
        }
        if self.json {
            let text = json().map_err(|e| Failure::failed(e.to_string()))?;
            out(&format!("{text}\n"))
        } else {
            report_out(&table(), self.data_on_stdout())
        }
    }
}

/// True when the CSV `out` or the SVG `plot` goes to stdout (`-`): the report
/// then goes to stderr, so that the pipe carries the data alone.
fn data_on_stdout(out: &Path, plot: Option<&Path>) -> bool {
    let dash = Path::new("-");
    out == dash || plot == Some(dash)
}

#[derive(Args)]
struct DamperArgs {
    /// The cable mode n.
    #[arg(long, default_value_t = 1)]
    mode: usize,
    /// Damper distance from the lower support [m] (same as --damper-position).
    #[arg(long)]
    position: Option<f64>,
    /// Include the rivulet and the wind at this mean wind speed [m/s] (default:
    /// the cable alone, the classic curve).
    #[arg(long)]
    wind: Option<f64>,
    /// Smallest coefficient [N s/m] (default: Krenk's optimum / 100).
    #[arg(long)]
    c_from: Option<f64>,
    /// Largest coefficient [N s/m] (default: Krenk's optimum x 100).
    #[arg(long)]
    c_to: Option<f64>,
    /// Coefficients, evenly spaced in log c.
    #[arg(long, default_value_t = 81)]
    points: usize,
    #[command(flatten)]
    report: Report,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct DeviceArgs {
    /// Stroke amplitude X [m].
    #[arg(long, default_value_t = 0.01)]
    amplitude: f64,
    /// Stroke frequency f [Hz] (default: the cable's first natural frequency).
    #[arg(long)]
    frequency: Option<f64>,
    /// Constant commands v [V], comma-separated (default: 0, V_max / 2, V_max).
    #[arg(long, value_delimiter = ',')]
    command: Vec<f64>,
    /// Cycles (the equivalent damper is the last one's).
    #[arg(long, default_value_t = 3)]
    cycles: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = 400)]
    samples_per_cycle: usize,
    #[command(flatten)]
    report: Report,
    #[command(flatten)]
    mr: Mr,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct StabilityArgs {
    /// First wind speed [m/s].
    #[arg(long, default_value_t = 0.0)]
    from: f64,
    /// Last wind speed [m/s].
    #[arg(long, default_value_t = 20.0)]
    to: f64,
    /// Wind-speed step [m/s].
    #[arg(long, default_value_t = 0.1)]
    step: f64,
    /// Control: none (open loop), passive (with the damper), semiactive (the
    /// MR damper at a constant command, as its equivalent damper), active
    /// (closed loop), tuned (the --controller of `rwiv tune`) or devices (the
    /// config's `[[device]]` list).
    #[arg(long, default_value = "none")]
    control: ControlCase,
    /// Cable modes to track.
    #[arg(long = "track-modes", default_value_t = 5)]
    track_modes: usize,
    /// A map over yaw instead: `FROM:TO:STEP` [deg].
    #[arg(long, value_name = "FROM:TO:STEP", allow_hyphen_values = true)]
    yaw_range: Option<String>,
    #[command(flatten)]
    report: Report,
    #[command(flatten)]
    active: Control,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct PolesArgs {
    /// Mean wind speed U0 [m/s].
    #[arg(long)]
    wind: f64,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// List every open-loop mode, by frequency (default: cable modes 1-12 and every unstable or controlled one, equal rivulet modes grouped).
    #[arg(long)]
    all: bool,
    /// Also draw open- and closed-loop poles in the complex plane as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Also write the gain row k to FILE (one entry per line, full precision, with
    /// its state label), for `--gain FILE` later: design once, run it fixed.
    #[arg(long, value_name = "FILE")]
    save_gain: Option<PathBuf>,
    /// Rivulet sigma values [rad/s] of the robustness table (`sigmas`),
    /// comma-separated, each finite in [0, 100] (default 0, 0.001, 0.003, 0.01,
    /// 0.03, 0.1, 0.3, 0.5).
    #[arg(long, value_delimiter = ',', value_name = "SIGMAS")]
    sigma_grid: Option<Vec<f64>>,
    /// Also tabulate the controller (fixed, as designed) across these wind speeds:
    /// `FROM:TO:STEP` [m/s].
    #[arg(long, value_name = "FROM:TO:STEP", allow_hyphen_values = true)]
    wind_range: Option<String>,
    #[command(flatten)]
    active: Control,
    #[command(flatten)]
    common: Common,
}

/// An error for the user, with its exit code.
struct Failure {
    message: String,
    code: u8,
}

impl Failure {
    fn input(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            code: EXIT_INPUT,
        }
    }

    fn failed(message: String) -> Self {
        Failure {
            message,
            code: EXIT_FAILED,
        }
    }
}

impl From<RwivError> for Failure {
    fn from(e: RwivError) -> Self {
        let code = if e.is_interrupted() {
            EXIT_INTERRUPTED
        } else if e.is_input_error() {
            EXIT_INPUT
        } else {
            EXIT_FAILED
        };
        Failure {
            message: e.to_string(),
            code,
        }
    }
}

/// Config file, then flags; then the tables (flags over `[data]`). `run`: the
/// integration flags of the commands that integrate; `control`: the active
/// controller's flags of the commands that use it.
/// The files a command reads, each with the flag or config key that named it.
type Inputs = Vec<(&'static str, PathBuf)>;

fn resolve(
    common: &Common,
    run: &Run,
    control: &Control,
) -> Result<(Params, AeroData, Inputs), Failure> {
    let cfg = match &common.config {
        Some(p) => config::read_config(p).map_err(Failure::input)?,
        None => rwiv_core::StudyConfig::default(),
    };
    let mut p = cfg.params;
    let set = |dst: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    if let Some(n) = common.elements {
        p.cable.elements = n;
    }
    set(&mut p.simulation.duration_s, run.duration);
    set(&mut p.simulation.output_interval_s, run.output_interval);
    set(&mut p.solver.rtol, run.rtol);
    set(&mut p.solver.atol, run.atol);
    if let Some(m) = run.method {
        p.solver.method = m;
    }
    set(&mut p.turbulence.intensity_u, run.turbulence_intensity);
    if let Some(seed) = run.seed {
        p.turbulence.seed = seed;
    }
    if run.seed.is_some() && !p.turbulence.is_on() {
        err_out(
            "warning: --seed is for a turbulent wind (--turbulence-intensity above 0); the steady wind has no realisations\n",
        );
    }
    set(&mut p.cable.tension, common.tension);
    set(&mut p.cable.length, common.length);
    set(&mut p.cable.mass_per_length, common.mass_per_length);
    set(&mut p.cable.diameter, common.diameter);
    set(&mut p.cable.damping_ratio, common.damping_ratio);
    set(&mut p.wind.inclination_deg, common.inclination);
    set(&mut p.wind.yaw_deg, common.yaw);
    set(&mut p.damper.position_m, common.damper_position);
    if let Some(c) = common.damper_coefficient {
        p.damper.coefficient = c;
    }
    control.apply(&mut p)?;
    p.validate().map_err(|e| Failure::input(e.to_string()))?;
    let aero = common.aero.as_deref().or(cfg.data.aero.as_deref());
    let eq = common
        .rivulet_equilibrium
        .as_deref()
        .or(cfg.data.rivulet_equilibrium.as_deref());
    let data = config::load_data(aero, eq).map_err(Failure::input)?;
    let named = |flag: &'static str, key: &'static str, given: bool, path: Option<&Path>| {
        path.map(|path| (if given { flag } else { key }, path.to_path_buf()))
    };
    let inputs: Inputs = [
        named("--config", "", true, common.config.as_deref()),
        named("--aero", "[data] aero", common.aero.is_some(), aero),
        named(
            "--rivulet-equilibrium",
            "[data] rivulet_equilibrium",
            common.rivulet_equilibrium.is_some(),
            eq,
        ),
        named("--gain", "", true, control.gain.as_deref()),
        named("--controller", "", true, control.controller.as_deref()),
    ]
    .into_iter()
    .flatten()
    .collect();
    Ok((p, data, inputs))
}

/// The `tuned` case without a controller: refused before any work.
fn check_tuned(params: &Params, cases: &[ControlCase]) -> Result<(), Failure> {
    if cases.contains(&ControlCase::Tuned) && params.tuned.is_none() {
        return Err(Failure::input(
            "the `tuned` case runs a fixed-order controller: give it with --controller FILE (written by `rwiv tune`)",
        ));
    }
    Ok(())
}

/// The settings no case of the run uses, as warnings on stderr.
fn warn_inert(params: &Params, cases: &[ControlCase]) {
    for w in rwiv_core::control::inert_settings(params, cases) {
        err_out(&format!("warning: {w}\n"));
    }
}

/// The linear tools' warning about a turbulent wind they do not use.
fn warn_linear(params: &Params) {
    if let Some(w) = rwiv_core::turbulence::linear_tools_note(&params.turbulence) {
        err_out(&format!("warning: {w}\n"));
    }
}

/// Checks every output path (writable, none twice, none an input) before
/// anything is computed.
fn check_outputs(outputs: &[(&str, Option<&Path>)], inputs: &Inputs) -> Result<(), Failure> {
    let given: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|(f, p)| p.map(|p| (*f, p)))
        .collect();
    output::check_distinct(&given).map_err(Failure::input)?;
    output::check_not_an_input(&given, inputs).map_err(Failure::input)?;
    for (flag, path) in &given {
        let svg = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
        if *flag == "--plot" && *path != Path::new("-") && !svg {
            return Err(Failure::input(format!(
                "--plot `{}`: rwiv draws SVG; name the file .svg (or `-` for stdout) and convert it if another format is needed (e.g. `rsvg-convert -o plot.png plot.svg`)",
                path.display()
            )));
        }
    }
    for (flag, path) in &given {
        output::check_writable(flag, path).map_err(Failure::input)?;
    }
    Ok(())
}

/// A write to a file that failed: an interrupt, or an I/O error.
fn write_failure(message: String) -> Failure {
    if interrupt::requested() {
        Failure {
            message: format!("interrupted while writing ({message}); nothing was left behind"),
            code: EXIT_INTERRUPTED,
        }
    } else if output::stdout_gone() {
        Failure {
            message,
            code: EXIT_PIPE,
        }
    } else {
        Failure::failed(message)
    }
}

/// The report of `simulate`: the case, the response and the integrator's work.
fn simulate_report(
    a: &SimulateArgs,
    case: ControlCase,
    params: &Params,
    sim: &rwiv_core::Simulation,
    elapsed: std::time::Duration,
    no_wrote: bool,
) -> String {
    let s = sim.summary();
    let t = &params.turbulence;
    let wind = if t.is_on() {
        format!(
            "turbulent wind: I_u = {}, I_w = {}, {} spectrum, seed {}\n",
            Num(t.intensity_u),
            Num(t.intensity_w()),
            t.spectrum.name(),
            t.seed
        )
    } else {
        String::new()
    };
    format!(
        "U0 = {} m/s, case {}, N = {}, {} s simulated in {:.2} s\n{wind}{}\
         peak midspan {:.4} m, steady (last 25 %) {:.4} m, RMS {:.4} m, peak force {:.1} N, RMS force (last 25 %) {:.1} N\n{}\
         integrator: {} (rtol {}), {} RHS evaluations, {} accepted and {} rejected steps{}\n{}",
        Num(a.wind),
        case,
        params.cable.elements,
        Num(params.simulation.duration_s),
        elapsed.as_secs_f64(),
        sim.controller
            .as_ref()
            .map(|c| format!("{c}\n"))
            .unwrap_or_default(),
        s.peak_midspan_m,
        s.steady_midspan_m,
        s.rms_midspan_m,
        s.peak_force_n,
        s.rms_force_n,
        match sim.force_limit_n {
            Some(limit) => format!(
                "actuator: peak demand {:.1} N against the limit {:.1} N, saturated {:.1} % of the time\n",
                s.peak_demand_n,
                limit,
                100.0 * s.saturated_fraction
            ),
            None if !sim.channels.is_empty() => format!(
                "MR damper: peak desired force {:.1} N, energy taken out of the cable {:.1} J, mean electrical power {:.2} W\n",
                s.peak_demand_n,
                s.dissipated_energy_j.unwrap_or(0.0),
                s.mean_power_w.unwrap_or(0.0)
            ),
            // (With several ports the peak force is the largest of them all.)
            None if sim.more_forces.is_empty()
                && (s.peak_demand_n - s.peak_force_n).abs() > 1e-9 * s.peak_demand_n.max(1.0) =>
            {
                format!(
                    "actuator: peak demand {:.1} N (the lag's peak force differs)\n",
                    s.peak_demand_n
                )
            }
            None => String::new(),
        },
        sim.method.name(),
        Num(params.solver.rtol),
        s.stats.n_rhs,
        s.stats.n_accepted,
        s.stats.n_rejected,
        if s.stats.n_solves > 0 {
            format!(
                ", {} Jacobian preparations, {} linear solves",
                s.stats.n_jacobians, s.stats.n_solves
            )
        } else {
            String::new()
        },
        if no_wrote {
            String::new()
        } else {
            format!("wrote {}\n", a.out.display())
        }
    )
}

/// `--control` lists each case once; `--full` takes one case.
fn check_simulate_cases(a: &SimulateArgs) -> Result<(), Failure> {
    if let Some((k, c)) = a
        .control
        .iter()
        .enumerate()
        .find(|(k, c)| a.control[..*k].contains(c))
    {
        return Err(Failure::input(format!(
            "--control lists `{c}` twice (entry {})",
            k + 1
        )));
    }
    if a.full && a.control.len() > 1 {
        return Err(Failure::input(
            "--full writes every node of one run: give one --control case with it".to_owned(),
        ));
    }
    Ok(())
}

/// The CSV (and the plot, both or neither) of the runs.
fn write_simulate_outputs(
    a: &SimulateArgs,
    sims: &[(ControlCase, rwiv_core::Simulation, std::time::Duration)],
) -> Result<(), Failure> {
    let runs: Vec<(ControlCase, &rwiv_core::Simulation)> =
        sims.iter().map(|(c, s, _)| (*c, s)).collect();
    let title = format!("U0 = {} m/s", Num(a.wind));
    let svg = match &a.plot {
        Some(_) => Some(plot::timeseries_svg(&runs, &title).map_err(Failure::failed)?),
        None => None,
    };
    let written = if runs.len() == 1 {
        output::write_atomic(&a.out, |w| output::write_timeseries(w, runs[0].1))
    } else {
        output::write_atomic(&a.out, |w| output::write_timeseries_cases(w, &runs))
    };
    written.map_err(write_failure)?;
    if let (Some(path), Some(svg)) = (&a.plot, &svg) {
        if let Err(e) = output::write_atomic(path, |w| w.write_all(svg.as_bytes())) {
            // Both or neither: the CSV must not stay without its plot.
            if a.out != Path::new("-") {
                let _ = std::fs::remove_file(&a.out);
            }
            return Err(write_failure(e));
        }
    }
    Ok(())
}

fn run_simulate(a: &SimulateArgs) -> Result<(), Failure> {
    let (params, data, inputs) = resolve(&a.common, &a.run, &a.active)?;
    check_simulate_cases(a)?;
    check_tuned(&params, &a.control)?;
    warn_inert(&params, &a.control);
    check_outputs(
        &[("--out", Some(&a.out)), ("--plot", a.plot.as_deref())],
        &inputs,
    )?;
    let model = CableRivuletModel::assemble(&params, &data, a.wind)?
        .with_turbulence(params.turbulence.seed)?;
    if let Some(note) = model.wind_field().and_then(|f| f.note()) {
        err_out(&format!("warning: {note}\n"));
    }
    let record = if a.full {
        Record::Full
    } else {
        Record::Midspan
    };
    let (sims, failure) = simulate_cases(a, &model, record);
    if sims.is_empty() {
        let mut f = failure.expect("a case ran or failed");
        f.message.push_str("; nothing was written");
        return Err(f);
    }
    if let Err(w) = write_simulate_outputs(a, &sims) {
        // A failed case outranks the write (a reader that left, say).
        return Err(failure.unwrap_or(w));
    }
    let to_stderr = data_on_stdout(&a.out, a.plot.as_deref());
    let mut report = String::new();
    for (k, (case, sim, elapsed)) in sims.iter().enumerate() {
        let last = k + 1 == sims.len();
        report.push_str(&simulate_report(
            a,
            *case,
            &params,
            sim,
            *elapsed,
            a.out == Path::new("-") || !last,
        ));
        if let Some(note) = sim.summary().unsettled_note() {
            report.push_str(&format!(
                "warning: {note}; the steady and RMS figures describe a transient, simulate longer (--duration)\n"
            ));
        }
    }
    report_out(&report, to_stderr)?;
    match failure {
        // The finished runs are written; the failed (or interrupted) one is
        // named, with the exit code it deserves.
        Some(mut f) => {
            let done: Vec<String> = sims.iter().map(|(c, _, _)| c.to_string()).collect();
            f.message.push_str(&format!(
                "; the finished {} {} written to {}",
                done.join(", "),
                if done.len() == 1 {
                    "run was"
                } else {
                    "runs were"
                },
                a.out.display()
            ));
            Err(f)
        }
        None => Ok(()),
    }
}

/// Each `--control` case in turn: the finished runs, and the first failure
/// (the cases after a failure still run; an interrupt stops them all).
fn simulate_cases(
    a: &SimulateArgs,
    model: &CableRivuletModel,
    record: Record,
) -> (Vec<SimRun>, Option<Failure>) {
    let mut sims = Vec::with_capacity(a.control.len());
    let mut failure: Option<Failure> = None;
    for &case in &a.control {
        let started = std::time::Instant::now();
        match simulate_warned(model, case, record) {
            Ok(sim) => sims.push((case, sim, started.elapsed())),
            Err(e) => {
                let mut f = Failure::from(e);
                f.message = format!("{case}: {}", f.message);
                let stop = f.code == EXIT_INTERRUPTED;
                if let Some(first) = &mut failure {
                    first.message.push_str(&format!("; {}", f.message));
                    if stop {
                        first.code = f.code;
                    }
                } else {
                    failure = Some(f);
                }
                if stop {
                    break;
                }
            }
        }
    }
    (sims, failure)
}

type SimRun = (ControlCase, rwiv_core::Simulation, std::time::Duration);

/// One case's run, its device's warnings (a stiff observer) printed before
/// it starts: they say why it may be slow or fail.
fn simulate_warned(
    model: &CableRivuletModel,
    case: ControlCase,
    record: Record,
) -> Result<rwiv_core::Simulation, RwivError> {
    rwiv_core::check_record_size(model, record)?;
    let device = rwiv_core::control::build(model, case)?;
    for w in device.as_ref().map(|d| d.warnings()).unwrap_or_default() {
        err_out(&format!("warning: {case}: {w}\n"));
    }
    rwiv_core::simulate_with_stop(model, device.as_deref(), record, &interrupt::STOP)
}

/// A progress bar of sweep points on a terminal, hidden otherwise.
fn progress_bar(total: u64) -> ProgressBar {
    progress_bar_of(total, "points")
}

/// A progress bar counting `unit` on a terminal, hidden otherwise.
fn progress_bar_of(total: u64, unit: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} [{{elapsed_precise}}] {{bar:40}} {{pos}}/{{len}} {unit}  {{msg}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// Runs `f` on a pool of `threads` threads (default: rayon's global pool).
fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, Failure> {
    if let Some(n) = threads {
        rwiv_core::check_threads("--threads", n).map_err(|e| Failure::input(e.to_string()))?;
    }
    match threads {
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Failure::input(format!("--threads = {n}: {e}")))?
            .install(f)),
        None => Ok(f()),
    }
}

/// Each distinct controller once, with the wind speeds it was used at (the
/// active one is designed per wind speed).
fn controller_report(points: &[SweepPoint]) -> String {
    let mut described: Vec<(ControlCase, &str, Vec<f64>)> = Vec::new();
    for p in points {
        let Some(c) = &p.controller else { continue };
        match described
            .iter_mut()
            .find(|(case, d, _)| *case == p.case && *d == c.as_str())
        {
            // A speed once, however many seeds ran there.
            Some((_, _, speeds)) if speeds.last() == Some(&p.wind_speed) => {}
            Some((_, _, speeds)) => speeds.push(p.wind_speed),
            None => described.push((p.case, c, vec![p.wind_speed])),
        }
    }
    let mut report = String::new();
    for (case, d, speeds) in &described {
        let list: Vec<String> = speeds.iter().map(|u| Num(*u).to_string()).collect();
        report.push_str(&format!("{case}: {d} [U0 = {} m/s]\n", list.join(", ")));
    }
    report
}

/// The fingerprint of everything a sweep row depends on besides its point.
fn sweep_inputs(params: &Params, data: &AeroData) -> String {
    output::fingerprint(&format!(
        "rwiv {}\n{}\n{data:?}",
        env!("CARGO_PKG_VERSION"),
        params.to_toml()
    ))
}

/// With `--resume`: the finished rows of the earlier run in `--out` (same
/// inputs), keyed by (wind speed, case) as written.
fn resumable_rows(a: &SweepArgs, inputs: &str) -> Result<Vec<SweepRow>, Failure> {
    if !a.resume {
        return Ok(Vec::new());
    }
    if a.out == Path::new("-") {
        return Err(Failure::input("--resume needs --out to name a file"));
    }
    if !a.out.exists() {
        err_out(&format!(
            "--resume: `{}` does not exist yet; computing every point\n",
            a.out.display()
        ));
        return Ok(Vec::new());
    }
    let Some(theirs) = output::read_journal(&a.out).map_err(Failure::input)? else {
        return Err(Failure::input(format!(
            "--resume: `{}` has no journal `{}`: it was not left by an interrupted sweep, so \
             nothing is known of its inputs; run without --resume to recompute it",
            a.out.display(),
            output::journal_path(&a.out).display()
        )));
    };
    let rows = output::read_sweep(&a.out).map_err(Failure::input)?;
    if theirs != inputs {
        return Err(Failure::input(format!(
            "--resume: `{}` was computed from other inputs (fingerprint {theirs}, now {inputs}): \
             use the same parameters and tables, or write elsewhere",
            a.out.display()
        )));
    }
    Ok(rows
        .into_iter()
        .filter(|r| r.status() != "interrupted")
        .collect())
}

/// `(wind speed, case)` as a sweep row writes them.
fn row_key(u: f64, c: ControlCase) -> (String, String) {
    (Num(u).to_string(), c.to_string())
}

/// The kept rows by their key, hashed: a grid of 10^5 points is matched at
/// once, not pairwise.
type KeptRows<'a> = std::collections::HashMap<(String, String), &'a SweepRow>;

fn kept_by_key(kept: &[SweepRow]) -> KeptRows<'_> {
    kept.iter()
        .map(|r| ((r.key().0.to_owned(), r.key().1.to_owned()), r))
        .collect()
}

fn find_kept<'a>(kept: &KeptRows<'a>, u: f64, c: ControlCase) -> Option<&'a SweepRow> {
    kept.get(&row_key(u, c)).copied()
}

/// Runs `todo` on the pool with a progress bar (on a terminal).
fn run_points(
    a: &SweepArgs,
    params: &Params,
    data: &AeroData,
    todo: &[(f64, ControlCase)],
) -> Result<Vec<SweepPoint>, Failure> {
    let bar = progress_bar(todo.len() as u64);
    let last = Mutex::new(String::new());
    let on_done = |p: &SweepPoint| {
        if let Ok(mut l) = last.lock() {
            *l = format!("last: {} m/s {}", Num(p.wind_speed), p.case);
            bar.set_message(l.clone());
        }
        bar.inc(1);
    };
    let points = in_pool(a.threads, || {
        sweep_points(params, data, todo, &on_done, &interrupt::STOP)
    })??;
    bar.finish_and_clear();
    Ok(points)
}

/// Every grid point in grid order: kept rows as they were, new ones computed.
fn merge_rows(
    grid: &[(f64, ControlCase)],
    kept: &[SweepRow],
    points: &[SweepPoint],
) -> Vec<SweepRow> {
    let kept = kept_by_key(kept);
    let computed: std::collections::HashMap<(u64, ControlCase), &SweepPoint> = points
        .iter()
        .map(|p| ((p.wind_speed.to_bits(), p.case), p))
        .collect();
    grid.iter()
        .map(|&(u, c)| {
            find_kept(&kept, u, c).cloned().unwrap_or_else(|| {
                computed.get(&(u.to_bits(), c)).copied().map_or_else(
                    || {
                        let (w, k) = row_key(u, c);
                        SweepRow::not_computed(w, k)
                    },
                    SweepRow::of,
                )
            })
        })
        .collect()
}

/// The CSV, the journal (if points are missing; removed otherwise), the plot.
fn write_sweep_outputs(
    a: &SweepArgs,
    params: &Params,
    rows: &[SweepRow],
    inputs: &str,
) -> Result<(), Failure> {
    let passive_optimal = matches!(params.damper.coefficient, DamperCoefficient::Named(_));
    let svg = match &a.plot {
        Some(_) => Some(plot::sweep_svg(rows, passive_optimal).map_err(Failure::failed)?),
        None => None,
    };
    output::write_atomic(&a.out, |w| output::write_sweep(w, rows)).map_err(write_failure)?;
    let journal = output::journal_path(&a.out);
    if rows.iter().any(|r| r.status() == "interrupted") && a.out != Path::new("-") {
        output::write_journal(&a.out, inputs).map_err(write_failure)?;
    } else if journal.exists() {
        let _ = std::fs::remove_file(&journal);
    }
    if let (Some(path), Some(svg)) = (&a.plot, &svg) {
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(write_failure)?;
    }
    Ok(())
}

/// Exit 130 with what was kept if points are missing, 1 if some failed.
fn sweep_outcome(a: &SweepArgs, rows: &[SweepRow]) -> Result<(), Failure> {
    let interrupted = rows.iter().filter(|r| r.status() == "interrupted").count();
    if interrupted > 0 {
        return Err(Failure {
            message: format!(
                "interrupted: {} of {} points finished and kept in `{}`, {interrupted} marked `interrupted`; \
                 run the same command with --resume to compute only those",
                rows.len() - interrupted,
                rows.len(),
                a.out.display()
            ),
            code: EXIT_INTERRUPTED,
        });
    }
    let failed = rows.iter().filter(|r| r.status() != "ok").count();
    if failed > 0 {
        return Err(Failure {
            message: format!(
                "{failed} of {} points failed or diverged (see `status`)",
                rows.len()
            ),
            code: EXIT_FAILED,
        });
    }
    Ok(())
}

fn run_sweep(a: &SweepArgs) -> Result<(), Failure> {
    let (params, data, inputs) = resolve(&a.common, &a.run, &a.active)?;
    let speeds = a.grid.speeds()?;
    let grid = grid_points(&speeds, &a.cases).map_err(|e| Failure::input(e.to_string()))?;
    if params.turbulence.is_on() {
        return run_turbulent_sweep(a, params, &data, &grid, &inputs, speeds.len());
    }
    if let Some(flag) = [
        ("--seeds", a.seeds.is_some()),
        ("--above", a.above.is_some()),
        ("--realisations", a.realisations.is_some()),
    ]
    .iter()
    .find(|f| f.1)
    {
        return Err(Failure::input(format!(
            "{} is for a turbulent wind: give --turbulence-intensity above 0 (or turbulence.intensity_u in the config)",
            flag.0
        )));
    }
    check_tuned(&params, &a.cases)?;
    warn_inert(&params, &a.cases);
    check_outputs(
        &[("--out", Some(&a.out)), ("--plot", a.plot.as_deref())],
        &inputs,
    )?;
    let inputs = sweep_inputs(&params, &data);
    let kept = resumable_rows(a, &inputs)?;
    let kept_keys = kept_by_key(&kept);
    let todo: Vec<(f64, ControlCase)> = grid
        .iter()
        .copied()
        .filter(|&(u, c)| find_kept(&kept_keys, u, c).is_none())
        .collect();
    let started = std::time::Instant::now();
    let points = run_points(a, &params, &data, &todo)?;
    for w in rwiv_core::point_warnings(&points) {
        err_out(&format!("warning: {w}\n"));
    }
    let elapsed = started.elapsed();
    let rows = merge_rows(&grid, &kept, &points);
    write_sweep_outputs(a, &params, &rows, &inputs)?;
    let finished = points
        .iter()
        .filter(|p| !p.result.as_ref().is_err_and(|e| e.is_interrupted()))
        .count();
    let to_stdout = a.out == Path::new("-");
    let data_to_stdout = data_on_stdout(&a.out, a.plot.as_deref());
    let report = format!(
        "{}{}{} points ({} wind speeds x {} cases, N = {}, {} s each; {finished} computed in {:.1} s wall, {} kept){}\n",
        controller_report(&points),
        output::sweep_table(&rows),
        rows.len(),
        speeds.len(),
        a.cases.len(),
        params.cable.elements,
        Num(params.simulation.duration_s),
        elapsed.as_secs_f64(),
        grid.len() - todo.len(),
        if to_stdout {
            String::new()
        } else {
            format!("; wrote {}", a.out.display())
        }
    );
    report_out(&report, data_to_stdout)?;
    sweep_outcome(a, &rows)
}

/// `--out` with `_seeds` before its extension.
fn realisations_path(a: &SweepArgs) -> Option<PathBuf> {
    if let Some(p) = &a.realisations {
        return Some(p.clone());
    }
    if a.out == Path::new("-") {
        return None;
    }
    let stem = a
        .out
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy());
    let name = match a.out.extension() {
        Some(ext) => format!("{stem}_seeds.{}", ext.to_string_lossy()),
        None => format!("{stem}_seeds"),
    };
    Some(a.out.with_file_name(name))
}

/// The sweep in a turbulent wind: every (wind speed, case, seed) in
/// parallel; `--out` gets the statistics over the seeds, the realisations
/// file every run.
fn run_turbulent_sweep(
    a: &SweepArgs,
    mut params: Params,
    data: &AeroData,
    grid: &[(f64, ControlCase)],
    inputs: &Inputs,
    speeds: usize,
) -> Result<(), Failure> {
    if a.resume {
        return Err(Failure::input(
            "--resume is not available for a turbulent sweep yet: run it whole".to_owned(),
        ));
    }
    if a.plot.is_some() {
        return Err(Failure::input(
            "--plot draws a steady sweep; for a turbulent one, plot the statistics CSV (docs/turbulence.md)".to_owned(),
        ));
    }
    if let Some(m) = a.above {
        params.turbulence.exceedance_m = m;
        params
            .validate()
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    let count = a.seeds.unwrap_or(1);
    if count == 0 || count > 10_000 {
        return Err(Failure::input(format!(
            "--seeds = {count}: must lie in [1, 10000]"
        )));
    }
    let first = params.turbulence.seed;
    let seeds: Vec<u64> = (0..count as u64).map(|k| first.wrapping_add(k)).collect();
    let realisations = realisations_path(a);
    check_outputs(
        &[
            ("--out", Some(&a.out)),
            ("--realisations", realisations.as_deref()),
        ],
        inputs,
    )?;
    check_tuned(&params, &a.cases)?;
    warn_inert(&params, &a.cases);
    let bar = progress_bar((grid.len() * seeds.len()) as u64);
    let on_done = |p: &SweepPoint| {
        bar.set_message(format!(
            "last: {} m/s {} seed {}",
            Num(p.wind_speed),
            p.case,
            p.seed.unwrap_or(0)
        ));
        bar.inc(1);
    };
    let started = std::time::Instant::now();
    let points = in_pool(a.threads, || {
        rwiv_core::sweep_realisations(&params, data, grid, &seeds, &on_done, &interrupt::STOP)
    })??;
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    for w in rwiv_core::point_warnings(&points) {
        err_out(&format!("warning: {w}\n"));
    }
    let stats = rwiv_core::realisation_stats(&points);
    // Both files or neither: the statistics without their runs would not
    // say which seeds they are over.
    if let Some(path) = &realisations {
        output::write_atomic(path, |w| output::write_realisations(w, &points))
            .map_err(write_failure)?;
    }
    if let Err(e) = output::write_atomic(&a.out, |w| output::write_stats(w, &stats)) {
        if let Some(path) = realisations.as_deref().filter(|p| *p != Path::new("-")) {
            let _ = std::fs::remove_file(path);
        }
        return Err(write_failure(e));
    }
    let t = &params.turbulence;
    let report = format!(
        "{}{}turbulent wind: I_u = {}, I_w = {}, {} spectrum, seeds {}..={}; above = fraction of the last quarter with |u_mid - u_static| > {} m\n\
         {} points ({speeds} wind speeds x {} cases x {count} seeds, N = {}, {} s each) in {:.1} s wall{}\n",
        controller_report(&points),
        output::stats_table(&stats),
        Num(t.intensity_u),
        Num(t.intensity_w()),
        t.spectrum.name(),
        first,
        first.wrapping_add(count as u64 - 1),
        Num(t.exceedance_m),
        points.len(),
        a.cases.len(),
        params.cable.elements,
        Num(params.simulation.duration_s),
        elapsed.as_secs_f64(),
        match (&realisations, a.out == Path::new("-")) {
            (Some(r), false) => format!("; wrote {} and {}", a.out.display(), r.display()),
            (Some(r), true) => format!("; wrote {}", r.display()),
            (None, false) => format!("; wrote {}", a.out.display()),
            (None, true) => String::new(),
        }
    );
    report_out(&report, a.out == Path::new("-"))?;
    let interrupted = points
        .iter()
        .filter(|p| p.result.as_ref().is_err_and(|e| e.is_interrupted()))
        .count();
    if interrupted > 0 {
        return Err(Failure {
            message: format!(
                "interrupted: {} of {} runs finished; the statistics count only those (see `ok`)",
                points.len() - interrupted,
                points.len()
            ),
            code: EXIT_INTERRUPTED,
        });
    }
    let failed = stats.iter().filter(|s| s.status != "ok").count();
    if failed > 0 {
        return Err(Failure::failed(format!(
            "{failed} of {} (wind speed, case) points had failed realisations (their `status` names them)",
            stats.len()
        )));
    }
    Ok(())
}

/// `rwiv wind`: the turbulent field alone.
fn run_wind(a: &WindArgs) -> Result<(), Failure> {
    // The field is not integrated: the integrator's flags would be ignored.
    let r = &a.run;
    for (flag, given, why) in [
        (
            "--output-interval",
            r.output_interval.is_some(),
            "the field is written at its own samples, turbulence.sample_rate_hz",
        ),
        ("--rtol", r.rtol.is_some(), "nothing is integrated"),
        ("--atol", r.atol.is_some(), "nothing is integrated"),
        ("--method", r.method.is_some(), "nothing is integrated"),
    ] {
        if given {
            return Err(Failure::input(format!(
                "{flag} does not apply to `rwiv wind`: {why}"
            )));
        }
    }
    let (params, data, inputs) = resolve(&a.common, &a.run, &Control::default())?;
    check_outputs(&[("--out", Some(&a.out))], &inputs)?;
    let t = &params.turbulence;
    if !t.is_on() {
        return Err(Failure::input(
            "`rwiv wind` writes a turbulent field: give --turbulence-intensity above 0 (or turbulence.intensity_u in the config)".to_owned(),
        ));
    }
    let model = CableRivuletModel::assemble(&params, &data, a.wind)?;
    let started = std::time::Instant::now();
    let field = model.turbulent_field(t.seed)?;
    if let Some(note) = field.variance_note() {
        err_out(&format!("warning: {note}\n"));
    }
    let elapsed = started.elapsed();
    let duration = params.simulation.duration_s;
    output::write_atomic(&a.out, |w| output::write_wind_field(w, &field, duration))
        .map_err(write_failure)?;
    let ne = field.elements();
    let [su, sw] = field.realised_std();
    let report = format!(
        "turbulent wind at U0 = {} m/s: {} spectrum, I_u = {}, I_w = {}, seed {}; {ne} elements, {} samples at {} s (period {} s), cut-off {} Hz; generated in {:.1} ms\n\
         realised over the period (mean of the elements): sigma_u = {:.4} m/s (target I_u U0 = {:.4}), sigma_w = {:.4} m/s (target {:.4}){}\n",
        Num(a.wind),
        t.spectrum.name(),
        Num(t.intensity_u),
        Num(t.intensity_w()),
        t.seed,
        field.samples(),
        Num(field.dt()),
        Num(field.samples() as f64 * field.dt()),
        Num(t.cutoff_hz),
        1e3 * elapsed.as_secs_f64(),
        su,
        t.intensity_u * a.wind,
        sw,
        t.intensity_w() * a.wind,
        if a.out == Path::new("-") {
            String::new()
        } else {
            format!("; wrote {}", a.out.display())
        }
    );
    report_out(&report, a.out == Path::new("-"))
}

fn run_poles(a: &PolesArgs) -> Result<(), Failure> {
    let (params, data, inputs) = resolve(&a.common, &Run::default(), &a.active)?;
    check_outputs(
        &[
            ("--plot", a.plot.as_deref()),
            ("--save-gain", a.save_gain.as_deref()),
            ("--json", a.json.then_some(Path::new("-"))),
        ],
        &inputs,
    )?;
    if params.tuned.is_some() {
        return tuned_poles(a, &params, &data);
    }
    // The report shows the active design and, with `[[device]]`s, the
    // devices case: settings either uses are not inert.
    let shown: &[ControlCase] = if params.devices.is_empty() {
        &[ControlCase::Active]
    } else {
        &[ControlCase::Active, ControlCase::Devices]
    };
    warn_inert(&params, shown);
    warn_linear(&params);
    let winds = a
        .wind_range
        .as_deref()
        .map(|r| parse_range("--wind-range", r))
        .transpose()?;
    let model = CableRivuletModel::assemble(&params, &data, a.wind)?;
    let sigmas = a
        .sigma_grid
        .clone()
        .unwrap_or_else(|| rwiv_core::control::SIGMA_GRID.to_vec());
    let assessment =
        rwiv_core::control::assess(&model, &sigmas, winds.as_deref().unwrap_or_default())?;
    let report = output::PolesReport::new(output::PolesInput {
        wind: a.wind,
        assessment: &assessment,
        devices: (!params.devices.is_empty())
            .then(|| rwiv_core::stability::case_modes(&model, ControlCase::Devices))
            .transpose()?,
        list_all: a.all,
    });
    if let Some(path) = &a.save_gain {
        output::write_atomic(path, |w| output::write_gain(w, &report)).map_err(write_failure)?;
    }
    if let Some(path) = &a.plot {
        let svg = plot::poles_svg(&report).map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(write_failure)?;
    }
    if a.json {
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| Failure::failed(e.to_string()))?;
        out(&format!("{text}\n"))?;
    } else {
        let dash = Some(Path::new("-"));
        let data_on_stdout = a.plot.as_deref() == dash || a.save_gain.as_deref() == dash;
        report_out(&report.table(), data_on_stdout)?;
        if let Some(path) = a.plot.as_deref().filter(|_| !data_on_stdout) {
            out(&format!("wrote {}\n", path.display()))?;
        }
    }
    Ok(())
}

/// `poles --controller FILE`: the tuned controller's closed loop on the full
/// plant at `--wind` (or each speed of `--wind-range`) and each sigma of
/// `--sigma-grid`; `--plot` draws it as a (wind, sigma) map.
fn tuned_poles(a: &PolesArgs, params: &Params, data: &AeroData) -> Result<(), Failure> {
    warn_linear(params);
    for (flag, given) in [("--save-gain", a.save_gain.is_some()), ("--all", a.all)] {
        if given {
            return Err(Failure::input(format!(
                "{flag} is for a designed controller's poles; with --controller, poles tabulates the tuned controller's closed loop (largest real part per wind speed and sigma)"
            )));
        }
    }
    let tuned = params
        .tuned
        .as_ref()
        .ok_or_else(|| Failure::input("--controller"))?;
    let winds = match a.wind_range.as_deref() {
        Some(r) => parse_range("--wind-range", r)?,
        None => vec![a.wind],
    };
    let sigmas = a
        .sigma_grid
        .clone()
        .unwrap_or_else(|| rwiv_core::control::SIGMA_GRID.to_vec());
    let model = CableRivuletModel::assemble(params, data, a.wind)?;
    let description = rwiv_core::control::FixedOrderController::on(&model, tuned)?;
    let grid = rwiv_core::tune::grid_check(&model, tuned, &winds, &sigmas, 0.0)?;
    if let Some(path) = &a.plot {
        let svg = plot::tune_map_svg(&grid).map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(write_failure)?;
    }
    if a.json {
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "controller": rwiv_core::Device::describe(&description),
            "closed_loop": grid,
        }))
        .map_err(|e| Failure::failed(e.to_string()))?;
        return out(&format!("{text}\n"));
    }
    let mut t = format!(
        "{}\nthe closed loop on the full plant: the largest real part of the movable eigenvalues [1/s]\n wind m/s  sigma rad/s    max Re\n",
        rwiv_core::Device::describe(&description)
    );
    for (i, u) in grid.wind_speeds_mps.iter().enumerate() {
        for (j, s) in grid.sigmas_rad_s.iter().enumerate() {
            let re = grid.max_real_part_per_s[i][j];
            t.push_str(&format!(
                "{:>9} {:>12} {:>+12.5e}  {}\n",
                Num(*u).to_string(),
                Num(*s).to_string(),
                re,
                if re < 0.0 { "stable" } else { "UNSTABLE" }
            ));
        }
    }
    if grid.neutral_fixed_modes > 0 {
        t.push_str(&format!(
            "({} eigenvalues at Re = 0 to round-off that the open loop has too are left out: the undamped rivulet patterns no force on the cable moves)\n",
            grid.neutral_fixed_modes
        ));
    }
    out(&t)
}

fn run_damper(a: &DamperArgs) -> Result<(), Failure> {
    let mut common = a.common.clone();
    if let (Some(p), Some(q)) = (a.position, common.damper_position) {
        if p != q {
            return Err(Failure::input(format!(
                "--position {} and --damper-position {} name the same damper position: give one",
                Num(p),
                Num(q)
            )));
        }
    }
    if a.position.is_some() {
        common.damper_position = a.position;
    }
    let (params, data, inputs) = resolve(&common, &Run::default(), &Control::default())?;
    a.report.check(&inputs)?;
    warn_linear(&params);
    let curve = rwiv_core::damper_curve::damper_curve_study(
        &params,
        &data,
        a.mode,
        a.wind,
        rwiv_core::damper_curve::Coefficients::LogSpaced {
            from: a.c_from,
            to: a.c_to,
            points: a.points,
        },
    )?;
    a.report.write(
        |w| output::write_damper_curve(w, &curve),
        || plot::damper_svg(&curve),
        || serde_json::to_string_pretty(&curve),
        || output::damper_table(&curve, params.cable.elements),
    )
}

fn run_device(a: &DeviceArgs) -> Result<(), Failure> {
    let only_mr = Control {
        mr: a.mr.clone(),
        ..Control::default()
    };
    let (params, _, inputs) = resolve(&a.common, &Run::default(), &only_mr)?;
    a.report.check(&inputs)?;
    let spec = rwiv_core::control::StrokeTestSpec {
        amplitude_m: a.amplitude,
        frequency_hz: a.frequency,
        commands_v: a.command.clone(),
        cycles: a.cycles,
        samples_per_cycle: a.samples_per_cycle,
    };
    let test = rwiv_core::control::device_test(&params, &spec)?;
    a.report.write(
        |w| output::write_device_test(w, &test),
        || plot::device_svg(&test),
        || serde_json::to_string_pretty(&test),
        || output::device_table(&test),
    )
}

/// `FROM:TO:STEP` as a grid.
fn parse_range(flag: &str, text: &str) -> Result<Vec<f64>, Failure> {
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            Failure::input(format!(
                "{flag} = `{text}`: expected FROM:TO:STEP in numbers"
            ))
        })?;
    let [from, to, step] = parts[..] else {
        return Err(Failure::input(format!(
            "{flag} = `{text}`: expected FROM:TO:STEP"
        )));
    };
    wind_speed_grid(from, to, step).map_err(|e| Failure::input(format!("{flag}: {e}")))
}

fn run_stability(a: &StabilityArgs) -> Result<(), Failure> {
    let (params, data, inputs) = resolve(&a.common, &Run::default(), &a.active)?;
    a.report.check(&inputs)?;
    let speeds =
        wind_speed_grid(a.from, a.to, a.step).map_err(|e| Failure::input(e.to_string()))?;
    check_tuned(&params, &[a.control])?;
    warn_inert(&params, &[a.control]);
    warn_linear(&params);
    if let Some(range) = &a.yaw_range {
        let yaws = parse_range("--yaw-range", range)?;
        let map = rwiv_core::stability::yaw_map(&params, &data, &speeds, &yaws, a.control)?;
        return write_yaw_map(a, &speeds, &yaws, &map);
    }
    let d =
        rwiv_core::stability::stability_diagram(&params, &data, &speeds, a.control, a.track_modes)?;
    a.report.write(
        |w| output::write_stability(w, &d),
        || plot::stability_svg(&d),
        || serde_json::to_string_pretty(&d),
        || output::stability_table(&d, params.cable.elements),
    )
}

fn write_yaw_map(
    a: &StabilityArgs,
    speeds: &[f64],
    yaws: &[f64],
    map: &[f64],
) -> Result<(), Failure> {
    let unstable = map.iter().filter(|&&r| r > 0.0).count();
    let worst = map.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    a.report.write(
        |w| output::write_yaw_map(w, speeds, yaws, map),
        || plot::yaw_map_svg(speeds, yaws, map, a.control),
        || {
            serde_json::to_string_pretty(&serde_json::json!({
                "case": a.control.to_string(),
                "wind_speed_mps": speeds,
                "yaw_deg": yaws,
                "max_real_part_per_s": map.chunks(speeds.len()).collect::<Vec<_>>(),
            }))
        },
        || {
            format!(
                "yaw map ({}): {} wind speeds x {} yaws, {unstable} cells unstable, largest real part {worst:.4e} 1/s\n",
                a.control,
                speeds.len(),
                yaws.len()
            )
        },
    )
}

fn run_init(file: &Path, force: bool) -> Result<(), Failure> {
    if file != Path::new("-") && file.exists() && !force {
        return Err(Failure::input(format!(
            "`{}` exists; use --force to overwrite",
            file.display()
        )));
    }
    output::write_atomic(file, |w| w.write_all(config::TEMPLATE.as_bytes()))
        .map_err(write_failure)?;
    if file != Path::new("-") {
        out(&format!("wrote {}\n", file.display()))?;
    }
    Ok(())
}

/// Prints to stdout; a failed write (a full disk, a closed stdout or pipe) is
/// an error: the report may be the only output.
fn out(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    if !output::stdout_open() {
        return Err(Failure::failed(
            "cannot write the report: stdout is closed".to_owned(),
        ));
    }
    let mut lock = std::io::stdout().lock();
    lock.write_all(text.as_bytes())
        .and_then(|_| lock.flush())
        .map_err(|e| {
            output::note_stdout_error(&e);
            write_failure(format!("cannot write the report to stdout: {e}"))
        })
}

/// A report on stdout (or on stderr, `to_stderr`, when stdout carries data),
/// its `warning:` lines always on stderr: a pipe gets only the report.
fn report_out(text: &str, to_stderr: bool) -> Result<(), Failure> {
    let (warnings, lines): (Vec<&str>, Vec<&str>) = text
        .split_inclusive('\n')
        .partition(|l| l.starts_with("warning: "));
    let lines = lines.concat();
    if to_stderr {
        err_out(&lines);
    } else if !lines.is_empty() {
        out(&lines)?;
    }
    err_out(&warnings.concat());
    Ok(())
}

/// Prints to stderr, ignoring a closed pipe.
fn err_out(text: &str) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

fn main() -> ExitCode {
    output::note_stdout();
    let cli = Cli::parse();
    // simulate and sweep stop gracefully (a sweep keeps its finished rows); the
    // design behind `poles` cannot be cut, so Ctrl-C ends it at once.
    interrupt::install(matches!(
        cli.command,
        Command::Simulate(_) | Command::Sweep(_) | Command::Bridge(_) | Command::Tune(_)
    ));
    let result = match &cli.command {
        Command::Simulate(a) => run_simulate(a),
        Command::Sweep(a) => run_sweep(a),
        Command::Poles(a) => run_poles(a),
        Command::Damper(a) => run_damper(a),
        Command::Device(a) => run_device(a),
        Command::Stability(a) => run_stability(a),
        Command::Wind(a) => run_wind(a),
        Command::Bridge(a) => bridge::run(a),
        Command::Tune(a) => tune::run(a),
        Command::Init { file, force } => run_init(file, *force),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout has gone (`| head`): what it read was whole
        // lines of finished work; end quietly.
        Err(f) if f.code == EXIT_PIPE => ExitCode::SUCCESS,
        Err(f) => {
            err_out(&format!("error: {}\n", f.message));
            ExitCode::from(f.code)
        }
    }
}
