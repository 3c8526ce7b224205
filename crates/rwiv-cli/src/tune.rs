//! `rwiv tune`: one fixed-order controller for every wind speed and rivulet
//! state of a grid, written as JSON (`--controller FILE` runs it in the
//! `tuned` case of `simulate`, `sweep` and `stability`).

use std::path::{Path, PathBuf};

use clap::Args;
use rwiv_core::CableRivuletModel;
use rwiv_core::tune::{TuneOptions, TuneProgress, TunedController, tune};

use crate::interrupt;
use crate::{Common, Control, Failure, Run, config, output, parse_range, report_out, resolve};

/// `rwiv tune`'s arguments.
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub struct TuneArgs {
    /// A sensor the controller reads, repeatable: QUANTITY@POSITION[:NOISE_STD]
    /// (displacement or velocity; position [m] from the lower support).
    /// Default: velocity at the actuator and displacement at L/4.
    #[arg(long, value_name = "QUANTITY@POSITION")]
    sensor: Vec<String>,
    /// The actuator's force limit f_max [N]: the controller's saturation and
    /// the scale of its force.
    #[arg(long, value_name = "N", default_value_t = 1e4)]
    force_limit: f64,
    /// The plant set's wind speeds, FROM:TO:STEP [m/s].
    #[arg(long, value_name = "FROM:TO:STEP", default_value = "6:14:0.5")]
    wind_range: String,
    /// The plant set's rivulet velocity stds, FROM:TO:STEP [rad/s].
    #[arg(long, value_name = "FROM:TO:STEP", default_value = "0:0.5:0.05")]
    sigma_range: String,
    /// The controller's order n_k (0: static output feedback).
    #[arg(long, default_value_t = 2)]
    order: usize,
    /// Cable modes of the reduced design model (plus the static correction):
    /// it must hold every mode that is unstable on the plant set (at low
    /// sigma the linear model gallops in many modes; the check on the full
    /// plants shows a mode left out).
    #[arg(long, default_value_t = 12)]
    design_modes: usize,
    /// The stability margin every plant must reach [1/s] (Re lambda <= -margin).
    #[arg(long, default_value_t = 0.01)]
    margin: f64,
    /// The force's weight rho in the H2 objective [m/N] (default 0.02 m / f_max).
    #[arg(long, value_name = "M_PER_N")]
    force_weight: Option<f64>,
    /// Random starts besides the damper's and zero.
    #[arg(long, default_value_t = 3)]
    starts: usize,
    /// The random starts' seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// BFGS iterations per stage and start.
    #[arg(long, default_value_t = 150)]
    max_iterations: usize,
    /// The controller as JSON (`-` for stdout).
    #[arg(long, default_value = "ctrl.json")]
    out: PathBuf,
    /// Also draw the closed loop's largest real part on the full plants of
    /// the finer grid, over (wind speed, sigma), as SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    common: Common,
}

/// Reads a tuned controller written by `rwiv tune`.
pub fn read_controller(path: &Path) -> Result<TunedController, String> {
    let text = config::read_input_text("--controller", path, config::MAX_INPUT_BYTES)?;
    serde_json::from_str(&text).map_err(|e| {
        format!(
            "--controller `{}`: not a controller written by `rwiv tune`: {e}",
            path.display()
        )
    })
}

pub fn run(a: &TuneArgs) -> Result<(), Failure> {
    let (params, data, inputs) = resolve(&a.common, &Run::default(), &Control::default())?;
    crate::check_outputs(
        &[
            ("--out", Some(a.out.as_path())),
            ("--plot", a.plot.as_deref()),
        ],
        &inputs,
    )?;
    let sensors = a
        .sensor
        .iter()
        .map(|s| config::parse_sensor(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(Failure::input)?;
    let wind_speeds = parse_range("--wind-range", &a.wind_range)?;
    let sigmas = parse_range("--sigma-range", &a.sigma_range)?;
    let opts = TuneOptions {
        wind_speeds,
        sigmas,
        order: a.order,
        sensors,
        modes: a.design_modes,
        margin: a.margin,
        force_limit_n: a.force_limit,
        force_weight: a.force_weight,
        random_starts: a.starts,
        seed: a.seed,
        max_iterations: a.max_iterations,
    };
    let first = opts.wind_speeds[0];
    let model = CableRivuletModel::assemble(&params, &data, first)?;
    opts.validate(&model)
        .map_err(|e| Failure::input(e.to_string()))?;
    let bar = crate::progress_bar_of(0, "iterations");
    let started = std::time::Instant::now();
    let mut on = |p: &TuneProgress| {
        let stage = match p.stage {
            1 => "stage 1 (spectral abscissa)",
            2 => "stage 2 (H2)",
            _ => "checking the full plants",
        };
        let worst = if p.worst.0.is_finite() {
            format!(", worst plant {} m/s, sigma {} rad/s", p.worst.0, p.worst.1)
        } else {
            String::new()
        };
        bar.set_message(format!(
            "start {}/{}, {stage}, iteration {}: objective {:.5e}, abscissa {:+.4e} 1/s{worst}",
            p.start + 1,
            p.starts,
            p.iteration,
            p.objective,
            p.margin
        ));
        bar.inc(1);
        !interrupt::requested()
    };
    let result = crate::in_pool(a.threads, || tune(&model, &opts, &mut on))??;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let text = serde_json::to_string_pretty(&result).map_err(|e| Failure::failed(e.to_string()))?;
    output::write_atomic(&a.out, |w| w.write_all(format!("{text}\n").as_bytes()))
        .map_err(crate::write_failure)?;
    if let Some(path) = &a.plot {
        let svg =
            crate::plot::tune_map_svg(&result.achieved.finer_grid).map_err(Failure::failed)?;
        output::write_atomic(path, |w| w.write_all(svg.as_bytes()))
            .map_err(crate::write_failure)?;
    }
    let interrupted = interrupt::requested();
    report_out(
        &summary(&result, &a.out, wall, interrupted),
        a.out == Path::new("-"),
    )?;
    if interrupted {
        return Err(Failure {
            message: "interrupted: the best controller found so far is written".to_owned(),
            code: interrupt::EXIT_INTERRUPTED,
        });
    }
    let ach = &result.achieved;
    if !ach.finer_grid.stable {
        return Err(Failure::failed(format!(
            "the tuned controller is unstable on the finer grid's full plant at {} m/s, sigma {} rad/s (largest real part {:.4e} 1/s): it is written, but it is not robust on this plant set",
            ach.finer_grid.worst_at[0], ach.finer_grid.worst_at[1], ach.finer_grid.worst_per_s
        )));
    }
    Ok(())
}

fn summary(r: &TunedController, out: &Path, wall: f64, interrupted: bool) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let c = &r.controller;
    let ps = &r.plant_set;
    let _ = writeln!(
        s,
        "fixed-order controller: order {}, {} sensor(s) ({}), actuator at {} m, force limit {} N",
        c.order(),
        c.sensors.len(),
        c.sensors
            .iter()
            .map(|x| format!("{}@{}", x.quantity.name(), x.position_m))
            .collect::<Vec<_>>()
            .join(", "),
        c.actuator_position_m,
        c.force_limit_n
            .map_or("none".to_owned(), |f| format!("{f}")),
    );
    let _ = writeln!(
        s,
        "plant set: {} wind speeds x {} sigmas, N = {}; design model {} cable modes + static correction ({} states); margin {} 1/s, rho {:.3e} m/N",
        ps.wind_speeds_mps.len(),
        ps.sigmas_rad_s.len(),
        ps.elements,
        ps.design_modes,
        ps.design_states,
        ps.margin_per_s,
        ps.force_weight_m_per_n
    );
    let _ = writeln!(
        s,
        "start            stage-1 abscissa   stage-2 H2      final abscissa  iterations"
    );
    for (i, st) in r.starts.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:<16} {:>+14.5e}   {:>14}  {:>+14.5e}  {:>6}{}",
            st.label,
            st.stage1_abscissa_per_s,
            st.stage2_objective
                .map_or("-".to_owned(), |v| format!("{v:.5e}")),
            st.final_abscissa_per_s,
            st.iterations,
            if i == r.chosen_start {
                "  <- chosen"
            } else {
                ""
            }
        );
    }
    let a = &r.achieved;
    let _ = writeln!(
        s,
        "design model: worst-case abscissa {:+.5e} 1/s at {} m/s, sigma {} rad/s; RMS H2 displacement {}, force {}",
        a.design_abscissa_per_s,
        a.design_worst_at[0],
        a.design_worst_at[1],
        a.h2_displacement
            .map_or("-".to_owned(), |v| format!("{v:.4e}")),
        a.h2_force.map_or("-".to_owned(), |v| format!("{v:.4e}"))
    );
    for (name, g) in [
        ("full plants (tuning grid)", &a.full_plants),
        ("full plants (finer grid)", &a.finer_grid),
    ] {
        let _ = writeln!(
            s,
            "{name}: {} x {}, largest movable real part {:+.5e} 1/s at {} m/s, sigma {} rad/s; {}{}",
            g.wind_speeds_mps.len(),
            g.sigmas_rad_s.len(),
            g.worst_per_s,
            g.worst_at[0],
            g.worst_at[1],
            if g.margin_met {
                "margin met".to_owned()
            } else if g.stable {
                "stable, margin NOT met".to_owned()
            } else {
                "UNSTABLE".to_owned()
            },
            if g.neutral_fixed_modes > 0 {
                format!(
                    " ({} fixed neutral eigenvalues at Re = 0: the undamped rivulet patterns no force moves)",
                    g.neutral_fixed_modes
                )
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        s,
        "{} in {wall:.1} s{}",
        if out == Path::new("-") {
            "written to stdout".to_owned()
        } else {
            format!("wrote {}", out.display())
        },
        if interrupted {
            " (interrupted: the best so far)"
        } else {
            ""
        }
    );
    s
}
