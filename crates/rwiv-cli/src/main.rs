//! `rwiv`: rain-wind induced vibration of stay cables from the command line.
//!
//! Thin by design: parse arguments and files, call rwiv-core, write files, report.

mod config;
mod output;
mod plot;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rwiv_core::{
    AeroData, CableRivuletModel, ControlCase, DamperCoefficient, DampingTarget, ModeSelection,
    Params, Record, RwivError, SweepPoint, simulate, sweep, wind_speed_grid,
};

/// Exit code for bad input (as clap uses for bad arguments).
const EXIT_INPUT: u8 = 2;
/// Exit code for a failed computation (or a sweep with failed points).
const EXIT_FAILED: u8 = 1;

#[derive(Parser)]
#[command(
    name = "rwiv",
    version,
    about = "Rain-wind induced vibration of bridge stay cables: nonlinear cable-rivulet simulation and vibration control",
    long_about = "Simulates a taut stay cable with an oscillating upper rivulet under quasi-steady wind \
                  (FE cable, Dormand-Prince 5(4)) in three cases: `none` (the bare cable), `passive` \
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

/// Options shared by `simulate` and `sweep`; they override the config file.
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
    /// Wind yaw angle beta [deg].
    #[arg(long)]
    yaw: Option<f64>,
    /// Damper distance from the lower support a [m].
    #[arg(long)]
    damper_position: Option<f64>,
    /// Damper coefficient [N s/m] or `optimal` (Krenk).
    #[arg(long)]
    damper_coefficient: Option<DamperCoefficient>,
    /// Actively controlled cable modes, comma-separated (e.g. `1,2`), or `unstable`.
    #[arg(long)]
    modes: Option<ModeSelection>,
    /// Closed-loop damping ratio of the controlled modes.
    #[arg(long)]
    target_damping: Option<f64>,
    /// Rivulet angular-velocity standard deviation of the stochastic linearisation [rad/s].
    #[arg(long)]
    rivulet_velocity_std: Option<f64>,
    /// Actuator distance from the lower support [m] (default: the damper's).
    #[arg(long)]
    actuator_position: Option<f64>,
}

#[derive(Args)]
struct SimulateArgs {
    /// Mean wind speed U0 [m/s].
    #[arg(long)]
    wind: f64,
    /// Control: none, passive or active.
    #[arg(long, default_value = "none")]
    control: ControlCase,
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
    common: Common,
}

#[derive(Args)]
struct SweepArgs {
    /// First wind speed [m/s].
    #[arg(long, default_value_t = 6.0)]
    from: f64,
    /// Last wind speed [m/s].
    #[arg(long, default_value_t = 14.0)]
    to: f64,
    /// Wind-speed step [m/s].
    #[arg(long, default_value_t = 0.5)]
    step: f64,
    /// Cases to run, comma-separated: none, passive, active.
    #[arg(long, value_delimiter = ',', default_value = "none,passive,active")]
    cases: Vec<ControlCase>,
    /// Also draw peak midspan response vs wind speed as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Output CSV (`-` for stdout; the table then goes to stderr).
    #[arg(long, default_value = "sweep.csv")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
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
    /// List every open-loop mode (default: the 12 lowest and the controlled ones).
    #[arg(long)]
    all: bool,
    /// Also draw open- and closed-loop poles in the complex plane as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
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
        let code = if e.is_input_error() {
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

/// Config file, then flags; then the tables (flags over `[data]`).
fn resolve(common: &Common) -> Result<(Params, AeroData), Failure> {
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
    set(&mut p.simulation.duration_s, common.duration);
    set(&mut p.simulation.output_interval_s, common.output_interval);
    set(&mut p.solver.rtol, common.rtol);
    set(&mut p.solver.atol, common.atol);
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
    if let Some(m) = &common.modes {
        p.control.modes = m.clone();
    }
    if let Some(z) = common.target_damping {
        p.control.target_damping_ratio = DampingTarget::All(z);
    }
    set(
        &mut p.control.rivulet_velocity_std,
        common.rivulet_velocity_std,
    );
    if common.actuator_position.is_some() {
        p.control.actuator_position_m = common.actuator_position;
    }
    p.validate().map_err(|e| Failure::input(e.to_string()))?;
    let aero = common.aero.as_deref().or(cfg.data.aero.as_deref());
    let eq = common
        .rivulet_equilibrium
        .as_deref()
        .or(cfg.data.rivulet_equilibrium.as_deref());
    let data = config::load_data(aero, eq).map_err(Failure::input)?;
    Ok((p, data))
}

fn run_simulate(a: &SimulateArgs) -> Result<(), Failure> {
    let (params, data) = resolve(&a.common)?;
    let model = CableRivuletModel::assemble(&params, &data, a.wind)?;
    let record = if a.full {
        Record::Full
    } else {
        Record::Midspan
    };
    let started = std::time::Instant::now();
    let sim = simulate(&model, a.control, record)?;
    let elapsed = started.elapsed();
    output::write_atomic(&a.out, |w| output::write_timeseries(w, &sim)).map_err(Failure::failed)?;
    if let Some(path) = &a.plot {
        let svg = plot::timeseries_svg(&sim, &format!("U0 = {} m/s, {}", a.wind, a.control))
            .map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(Failure::failed)?;
    }
    let s = sim.summary();
    let to_stderr = a.out == Path::new("-");
    let report = format!(
        "U0 = {} m/s, case {}, N = {}, {} s simulated in {:.2} s\n{}\
         peak midspan {:.4} m, steady (last 25 %) {:.4} m, RMS {:.4} m, peak force {:.1} N\n\
         integrator: {} RHS evaluations, {} accepted and {} rejected steps\n{}",
        a.wind,
        a.control,
        params.cable.elements,
        params.simulation.duration_s,
        elapsed.as_secs_f64(),
        sim.controller
            .as_ref()
            .map(|c| format!("{c}\n"))
            .unwrap_or_default(),
        s.peak_midspan_m,
        s.steady_midspan_m,
        s.rms_midspan_m,
        s.peak_force_n,
        s.stats.n_rhs,
        s.stats.n_accepted,
        s.stats.n_rejected,
        if to_stderr {
            String::new()
        } else {
            format!("wrote {}\n", a.out.display())
        }
    );
    if to_stderr {
        err_out(&report);
    } else {
        out(&report);
    }
    Ok(())
}

/// A progress bar on a terminal, hidden otherwise.
fn progress_bar(total: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} points  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// Runs `f` on a pool of `threads` threads (default: rayon's global pool).
fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, Failure> {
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
            Some((_, _, speeds)) => speeds.push(p.wind_speed),
            None => described.push((p.case, c, vec![p.wind_speed])),
        }
    }
    let mut report = String::new();
    for (case, d, speeds) in &described {
        let list: Vec<String> = speeds.iter().map(|u| format!("{u}")).collect();
        report.push_str(&format!("{case}: {d} [U0 = {} m/s]\n", list.join(", ")));
    }
    report
}

fn run_sweep(a: &SweepArgs) -> Result<(), Failure> {
    let (params, data) = resolve(&a.common)?;
    let speeds =
        wind_speed_grid(a.from, a.to, a.step).map_err(|e| Failure::input(e.to_string()))?;
    if a.cases.is_empty() {
        return Err(Failure::input(
            "--cases: give at least one of none, passive, active",
        ));
    }
    if a.threads == Some(0) {
        return Err(Failure::input("--threads = 0: must be >= 1"));
    }
    let bar = progress_bar((speeds.len() * a.cases.len()) as u64);
    let last = Mutex::new(String::new());
    let on_done = |p: &SweepPoint| {
        if let Ok(mut l) = last.lock() {
            *l = format!("last: {} m/s {}", p.wind_speed, p.case);
            bar.set_message(l.clone());
        }
        bar.inc(1);
    };
    let started = std::time::Instant::now();
    let points = in_pool(a.threads, || {
        sweep(&params, &data, &speeds, &a.cases, &on_done)
    })??;
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    output::write_atomic(&a.out, |w| output::write_sweep(w, &points)).map_err(Failure::failed)?;
    if let Some(path) = &a.plot {
        let svg = plot::sweep_svg(&points).map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(Failure::failed)?;
    }
    let to_stdout = a.out == Path::new("-");
    let report = format!(
        "{}{}{} points ({} wind speeds x {} cases, N = {}, {} s each) in {:.1} s wall{}\n",
        controller_report(&points),
        output::sweep_table(&points),
        points.len(),
        speeds.len(),
        a.cases.len(),
        params.cable.elements,
        params.simulation.duration_s,
        elapsed.as_secs_f64(),
        if to_stdout {
            String::new()
        } else {
            format!("; wrote {}", a.out.display())
        }
    );
    if to_stdout {
        err_out(&report);
    } else {
        out(&report);
    }
    let failed = points.iter().filter(|p| p.result.is_err()).count();
    if failed > 0 {
        return Err(Failure {
            message: format!("{failed} of {} points failed (see `status`)", points.len()),
            code: EXIT_FAILED,
        });
    }
    Ok(())
}

fn run_poles(a: &PolesArgs) -> Result<(), Failure> {
    let (params, data) = resolve(&a.common)?;
    let model = CableRivuletModel::assemble(&params, &data, a.wind)?;
    let design = rwiv_core::control::design_active(&model)?;
    let closed_loop = design.verify_closed_loop().map_err(RwivError::from)?;
    let report = output::PolesReport::new(&design, &closed_loop, a.wind, a.all);
    if a.json {
        let text =
            serde_json::to_string_pretty(&report).map_err(|e| Failure::failed(e.to_string()))?;
        out(&format!("{text}\n"));
    } else {
        out(&report.table());
    }
    if let Some(path) = &a.plot {
        let svg = plot::poles_svg(&design, &closed_loop, a.wind).map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes())).map_err(Failure::failed)?;
        if !a.json {
            out(&format!("wrote {}\n", path.display()));
        }
    }
    Ok(())
}

fn run_init(file: &Path, force: bool) -> Result<(), Failure> {
    if file != Path::new("-") && file.exists() && !force {
        return Err(Failure::input(format!(
            "`{}` exists; use --force to overwrite",
            file.display()
        )));
    }
    output::write_atomic(file, |w| w.write_all(config::TEMPLATE.as_bytes()))
        .map_err(Failure::input)?;
    if file != Path::new("-") {
        out(&format!("wrote {}\n", file.display()));
    }
    Ok(())
}

/// Prints to stdout; a closed pipe (`rwiv poles | head`) is not an error.
fn out(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Prints to stderr, ignoring a closed pipe.
fn err_out(text: &str) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(a) => run_simulate(a),
        Command::Sweep(a) => run_sweep(a),
        Command::Poles(a) => run_poles(a),
        Command::Init { file, force } => run_init(file, *force),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            err_out(&format!("error: {}\n", f.message));
            ExitCode::from(f.code)
        }
    }
}
