//! A study: one (wind speed, case) point with [`simulate`], many with [`sweep`]
//! (in parallel, rayon), pure: the caller gets one [`SweepPoint`] per (speed,
//! case) and an optional callback per finished point (for a progress bar).

use rayon::prelude::*;

use crate::aero::AeroData;
use crate::control::{self, ControlCase, Controller};
use crate::error::{ParamError, RwivError};
use crate::params::Params;
use crate::simulation::{Record, ResponseSummary, Simulation, simulate_with};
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
    let controller = control::build(model, case)?;
    simulate_with(model, controller.as_deref(), record)
}

/// The columns of a sweep's table (the CLI's CSV, Python's `SweepResult`), in order.
pub const SWEEP_COLUMNS: [&str; 10] = [
    "wind_speed_mps",
    "case",
    "peak_midspan_m",
    "steady_midspan_m",
    "rms_midspan_m",
    "peak_force_n",
    "n_rhs",
    "n_accepted",
    "n_rejected",
    "status",
];

/// One finished point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// `U0` \[m/s\].
    pub wind_speed: f64,
    /// The control case.
    pub case: ControlCase,
    /// The response, or why the simulation failed (the other points still run).
    pub result: Result<ResponseSummary, RwivError>,
    /// The controller's description, if any.
    pub controller: Option<String>,
}

/// Wind speeds `from, from + step, ..., to` (the end included when it is a whole
/// number of steps away, within 1e-9 of a step).
///
/// # Errors
/// A [`ParamError`] for a non-finite bound, `to < from` or `step <= 0`.
pub fn wind_speed_grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ParamError> {
    if !from.is_finite() {
        return Err(ParamError::new("sweep.from", from, "must be finite"));
    }
    if !(to.is_finite() && to >= from) {
        return Err(ParamError::new(
            "sweep.to",
            to,
            &format!("must be finite and >= sweep.from = {from}"),
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(ParamError::new(
            "sweep.step",
            step,
            "must be finite and > 0",
        ));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(ParamError::new(
            "sweep.step",
            step,
            "gives more than 100000 wind speeds",
        ));
    }
    Ok((0..=n).map(|i| from + i as f64 * step).collect())
}

/// Runs every (wind speed, case) pair; the results come back in the order of
/// `wind_speeds` x `cases`.
///
/// Parameters, tables and every wind speed are checked before any simulation
/// starts, so bad input fails the whole call; a point whose integration fails
/// carries its error and the others complete.
///
/// `on_done` is called (from worker threads) as each point finishes.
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
    params.validate()?;
    let models: Vec<CableRivuletModel> = wind_speeds
        .iter()
        .map(|&u| CableRivuletModel::assemble(params, data, u))
        .collect::<Result<_, _>>()?;
    // Controllers are built (and active ones designed) once, before any run.
    let controllers: Vec<Vec<Option<Box<dyn Controller>>>> = models
        .iter()
        .map(|m| {
            cases
                .iter()
                .map(|&c| control::build(m, c))
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    let mut jobs: Vec<(usize, usize)> = (0..models.len())
        .flat_map(|i| (0..cases.len()).map(move |j| (i, j)))
        .collect();
    // Longest first: the damped cases take several times more steps (the dashpot
    // limits the explicit step), so start them first to balance the threads.
    jobs.sort_by_key(|&(i, j)| (std::cmp::Reverse(cases[j]), i));
    let mut done: Vec<(usize, SweepPoint)> = jobs
        .par_iter()
        .map(|&(i, j)| {
            let model = &models[i];
            let case = cases[j];
            let sim = simulate_with(model, controllers[i][j].as_deref(), Record::Midspan);
            let point = SweepPoint {
                wind_speed: wind_speeds[i],
                case,
                controller: sim.as_ref().ok().and_then(|s| s.controller.clone()),
                result: sim.map(|s| s.summary()),
            };
            on_done(&point);
            (i * cases.len() + j, point)
        })
        .collect();
    done.sort_by_key(|(k, _)| *k);
    Ok(done.into_iter().map(|(_, p)| p).collect())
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
