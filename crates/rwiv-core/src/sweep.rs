//! A study: one (wind speed, case) point with [`simulate`], many with [`sweep`]
//! (in parallel, rayon), pure: the caller gets one [`SweepPoint`] per (speed,
//! case) and an optional callback per finished point (for a progress bar).

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::aero::AeroData;
use crate::control::{self, ControlCase};
use crate::error::{ModelError, Num, ParamError, RwivError};
use crate::params::{Params, first_repeat};
use crate::simulation::{
    Record, ResponseSummary, Simulation, check_record_size, simulate_with_stop,
};
use crate::stability::model_max_real_part;
use crate::system::CableRivuletModel;

/// Simulates the nonlinear model from its initial state for
/// `Params::simulation.duration_s` with the controller of `case`, built by
/// [`control::build`].
///
/// # Example
/// ```
/// use rwiv_core::{simulate, AeroData, CableRivuletModel, ControlCase, Params, Record};
/// let mut p = Params::default();
/// p.simulation.duration_s = 2.0;
/// let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
/// let sim = simulate(&model, ControlCase::Passive, Record::Midspan).unwrap();
/// assert_eq!(sim.t.len(), 101);
/// assert!((sim.midspan[0] - 0.005).abs() < 1e-12);
/// ```
pub fn simulate(
    model: &CableRivuletModel,
    case: ControlCase,
    record: Record,
) -> Result<Simulation, RwivError> {
    simulate_stoppable(model, case, record, &AtomicBool::new(false))
}

/// [`simulate`] that ends with [`crate::IntegrateError::Interrupted`] soon after
/// `stop` is set (a Ctrl-C handler's flag).
pub fn simulate_stoppable(
    model: &CableRivuletModel,
    case: ControlCase,
    record: Record,
    stop: &AtomicBool,
) -> Result<Simulation, RwivError> {
    // Before the controller is built: an active design costs an EVD.
    check_record_size(model, record)?;
    let controller = control::build(model, case)?;
    simulate_with_stop(model, controller.as_deref(), record, stop)
}

/// The columns of a sweep's table (the CLI's CSV, Python's `SweepResult`), in order.
pub const SWEEP_COLUMNS: [&str; 17] = [
    "wind_speed_mps",
    "case",
    "peak_midspan_m",
    "steady_midspan_m",
    "rms_midspan_m",
    "peak_force_n",
    "n_rhs",
    "n_accepted",
    "n_rejected",
    "linear_max_real_part_per_s",
    "settled",
    "rms_force_n",
    "peak_demand_n",
    "saturated_fraction",
    "method",
    "n_solves",
    "status",
];

/// One finished point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// `U0` \[m/s\].
    pub wind_speed: f64,
    /// The control case.
    pub case: ControlCase,
    /// The response, or why the point failed (the other points still run): a
    /// divergence, a failed design, or [`crate::IntegrateError::Interrupted`] for
    /// a point stopped or never started after a stop.
    pub result: Result<ResponseSummary, RwivError>,
    /// The controller's description, if any.
    pub controller: Option<String>,
    /// The linear prediction: the largest real part \[1/s\] of the eigenvalues
    /// of the system the point ran (open loop, with the damper, or closed
    /// loop); positive means linear theory expects growth. `None` if the
    /// linearisation or decomposition failed.
    pub linear_max_real_part: Option<f64>,
}

impl SweepPoint {
    /// The point's status word: `ok`, `interrupted`, `diverged: ...` or
    /// `error: ...` (the CSV's `status` column).
    pub fn status(&self) -> String {
        match &self.result {
            Ok(_) => "ok".to_owned(),
            Err(e) if e.is_interrupted() => "interrupted".to_owned(),
            Err(RwivError::Integrate(d @ crate::IntegrateError::Diverged { .. })) => d.to_string(),
            Err(e) => format!("error: {e}"),
        }
    }
}

/// Decimal places that represent `x` exactly enough (at most 9).
fn decimals(x: f64) -> i32 {
    (0..9)
        .find(|&d| {
            let s = 10f64.powi(d);
            ((x * s).round() - x * s).abs() <= 1e-9 * s.max(x.abs() * s)
        })
        .unwrap_or(9)
}

/// Wind speeds `from, from + step, ..., to` (the end included when it is a whole
/// number of steps away, within 1e-9 of a step), rounded to the decimals of
/// `from` and `step` (so `0.1 + 2 x 0.1` is `0.3`, not `0.30000000000000004`).
///
/// # Errors
/// A [`ParamError`] for a non-finite bound, `to < from` or `step <= 0`.
pub fn wind_speed_grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ParamError> {
    if !from.is_finite() {
        return Err(ParamError::number("sweep.from", from, "must be finite"));
    }
    if !(to.is_finite() && to >= from) {
        return Err(ParamError::number(
            "sweep.to",
            to,
            &format!("must be finite and >= sweep.from = {}", Num(from)),
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(ParamError::number(
            "sweep.step",
            step,
            "must be finite and > 0",
        ));
    }
    let n = ((to - from) / step + 1e-9).floor();
    if n > 100_000.0 {
        return Err(ParamError::number(
            "sweep.step",
            step,
            "gives more than 100000 wind speeds",
        ));
    }
    let scale = 10f64.powi(decimals(from).max(decimals(step)));
    // `+ 0.0` turns a -0 into 0.
    Ok((0..=n as usize)
        .map(|i| ((from + i as f64 * step) * scale).round() / scale + 0.0)
        .collect())
}

/// Refuses a worker-thread count outside [1, 4 x the cores] (`field` names the
/// option: `--threads`, `threads`).
pub fn check_threads(field: &str, n: usize) -> Result<(), ParamError> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    if (1..=4 * cores).contains(&n) {
        return Ok(());
    }
    Err(ParamError::new(
        field,
        n,
        &format!(
            "must lie in [1, {}] (4 x the {cores} cores of this machine)",
            4 * cores
        ),
    ))
}

/// Runs every (wind speed, case) pair; the results come back in the order of
/// `wind_speeds` x `cases`. See [`sweep_points`].
///
/// # Example
/// ```
/// use rwiv_core::{sweep, AeroData, ControlCase, Params};
/// let mut p = Params::default();
/// p.simulation.duration_s = 1.0;
/// let pts = sweep(&p, &AeroData::default(), &[7.0, 9.0], &[ControlCase::None], &|_| {}).unwrap();
/// assert_eq!(pts.len(), 2);
/// assert!(pts.iter().all(|p| p.result.is_ok()));
/// ```
pub fn sweep(
    params: &Params,
    data: &AeroData,
    wind_speeds: &[f64],
    cases: &[ControlCase],
    on_done: &(dyn Fn(&SweepPoint) + Sync),
) -> Result<Vec<SweepPoint>, RwivError> {
    let pairs = grid_points(wind_speeds, cases)?;
    sweep_points(params, data, &pairs, on_done, &AtomicBool::new(false))
}

/// The points `wind_speeds x cases` in that order, refusing an empty or
/// repeated case list.
pub fn grid_points(
    wind_speeds: &[f64],
    cases: &[ControlCase],
) -> Result<Vec<(f64, ControlCase)>, ParamError> {
    if cases.is_empty() {
        return Err(ParamError::new(
            "cases",
            "[]",
            "give at least one of none, passive, active",
        ));
    }
    if let Some((k, c)) = first_repeat(cases) {
        return Err(ParamError::new(
            "cases",
            c,
            &format!("is listed twice (entry {})", k + 1),
        ));
    }
    Ok(wind_speeds
        .iter()
        .flat_map(|&u| cases.iter().map(move |&c| (u, c)))
        .collect())
}

/// Runs the given (wind speed, case) points in parallel; the results come back
/// in the order given.
///
/// Parameters, tables and every wind speed are checked before any simulation
/// starts, so bad input fails the whole call (as does a point asked for twice);
/// a point whose design or integration fails carries its error and the others
/// complete. Once `stop` is set, running points end as interrupted and the
/// rest are not started (they come back interrupted too).
///
/// `on_done` is called (from worker threads) as each point finishes.
pub fn sweep_points(
    params: &Params,
    data: &AeroData,
    points: &[(f64, ControlCase)],
    on_done: &(dyn Fn(&SweepPoint) + Sync),
    stop: &AtomicBool,
) -> Result<Vec<SweepPoint>, RwivError> {
    params.validate()?;
    for (k, &(u, c)) in points.iter().enumerate() {
        if points[..k]
            .iter()
            .any(|&(v, d)| v.to_bits() == u.to_bits() && d == c)
        {
            return Err(ModelError::DuplicatePoint {
                wind_speed: u,
                case: c.to_string(),
            }
            .into());
        }
    }
    let mut speeds: Vec<f64> = Vec::new();
    for &(u, _) in points {
        if !speeds.iter().any(|v| v.to_bits() == u.to_bits()) {
            speeds.push(u);
        }
    }
    let models: Vec<CableRivuletModel> = speeds
        .iter()
        .map(|&u| CableRivuletModel::assemble(params, data, u))
        .collect::<Result<_, _>>()?;
    if let Some(m) = models.first() {
        check_record_size(m, Record::Midspan)?;
    }
    let model_of = |u: f64| {
        &models[speeds
            .iter()
            .position(|v| v.to_bits() == u.to_bits())
            .unwrap_or(0)]
    };
    let mut jobs: Vec<usize> = (0..points.len()).collect();
    // Longest first: the damped cases take several times more steps (the dashpot
    // limits the explicit step), so start them first to balance the threads.
    jobs.sort_by_key(|&k| (std::cmp::Reverse(points[k].1), k));
    let mut done: Vec<(usize, SweepPoint)> = jobs
        .par_iter()
        .map(|&k| {
            let (u, case) = points[k];
            let point = run_point(model_of(u), case, stop);
            on_done(&point);
            (k, point)
        })
        .collect();
    done.sort_by_key(|(k, _)| *k);
    Ok(done.into_iter().map(|(_, p)| p).collect())
}

/// One point: the controller built, then the run (nothing once `stop` is set).
fn run_point(model: &CableRivuletModel, case: ControlCase, stop: &AtomicBool) -> SweepPoint {
    let interrupted = || RwivError::from(crate::IntegrateError::Interrupted { time: 0.0 });
    let sim = if stop.load(Ordering::Relaxed) {
        Err(interrupted())
    } else {
        control::build(model, case)
            .and_then(|c| simulate_with_stop(model, c.as_deref(), Record::Midspan, stop))
    };
    let linear_max_real_part = if stop.load(Ordering::Relaxed) {
        None
    } else {
        // The largest real part of the eigenvalues of the point's linear system.
        model_max_real_part(model, case).ok()
    };
    SweepPoint {
        wind_speed: model.wind_speed(),
        case,
        controller: sim.as_ref().ok().and_then(|s| s.controller.clone()),
        result: sim.map(|s| s.summary()),
        linear_max_real_part,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_includes_the_end() {
        let g = wind_speed_grid(6.0, 14.0, 0.5).unwrap();
        assert_eq!(g.len(), 17);
        assert_eq!(g[16], 14.0);
        assert_eq!(wind_speed_grid(9.0, 9.0, 1.0).unwrap(), vec![9.0]);
        assert!(wind_speed_grid(9.0, 8.0, 1.0).is_err());
        assert_eq!(
            wind_speed_grid(6.0, 7.0, 0.0).unwrap_err().field,
            "sweep.step"
        );
        // Rounded to the decimals of from and step; no -0.
        assert_eq!(
            wind_speed_grid(0.1, 0.5, 0.1).unwrap(),
            vec![0.1, 0.2, 0.3, 0.4, 0.5]
        );
        let g = wind_speed_grid(-0.0, 0.0, 1.0).unwrap();
        assert!(g[0].is_sign_positive(), "{g:?}");
        assert_eq!(wind_speed_grid(9.0, 9.00002, 1e-5).unwrap()[2], 9.00002);
    }

    #[test]
    fn repeated_cases_and_points_are_refused() {
        let e = grid_points(&[9.0], &[ControlCase::None, ControlCase::None]).unwrap_err();
        assert_eq!(e.field, "cases");
        assert!(e.to_string().contains("listed twice (entry 2)"), "{e}");
        let e = sweep_points(
            &Params::default(),
            &AeroData::default(),
            &[(9.0, ControlCase::None), (9.0, ControlCase::None)],
            &|_| panic!("nothing may run"),
            &AtomicBool::new(false),
        )
        .unwrap_err();
        assert!(e.to_string().contains("requested twice"), "{e}");
    }

    #[test]
    fn a_stopped_sweep_returns_every_point_as_interrupted() {
        let mut p = Params::default();
        p.simulation.duration_s = 1.0;
        let pts = sweep_points(
            &p,
            &AeroData::default(),
            &[(8.0, ControlCase::None), (9.0, ControlCase::Passive)],
            &|_| {},
            &AtomicBool::new(true),
        )
        .unwrap();
        assert_eq!(pts.len(), 2);
        assert!(pts.iter().all(|p| p.status() == "interrupted"), "{pts:?}");
        assert_eq!(pts[1].wind_speed, 9.0);
    }

    #[test]
    fn a_wind_speed_outside_the_table_fails_before_running() {
        let err = sweep(
            &Params::default(),
            &AeroData::default(),
            &[9.0, 25.0],
            &[ControlCase::None],
            &|_| panic!("nothing may run"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("25 m/s"), "{err}");
    }
}
