//! One nonlinear simulation: the record it keeps ([`Record`], [`Simulation`]),
//! the response measures ([`ResponseSummary`]) and [`simulate_with`], which
//! integrates a model with any controller.

use crate::error::RwivError;
use crate::integrate::{Stats, dopri5};
use crate::layout::StateLayout;
use crate::system::{CableRivuletModel, Controller};

/// What a simulation keeps at each output time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Record {
    /// Midspan displacement and control force only.
    Midspan,
    /// Also every nodal displacement and every rivulet angle.
    Full,
}

/// The outcome of one nonlinear simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Output times \[s\].
    pub t: Vec<f64>,
    /// Midspan displacement minus its static value \[m\].
    pub midspan: Vec<f64>,
    /// Force of the damper/actuator on the cable \[N\] (0 without one).
    pub force: Vec<f64>,
    /// With [`Record::Full`]: nodal displacements minus static \[m\], row-major
    /// `t.len() x (N-1)`.
    pub displacement: Option<Vec<f64>>,
    /// With [`Record::Full`]: rivulet angles `theta` \[rad\] (relative to theta0),
    /// row-major `t.len() x N`.
    pub rivulet_angle: Option<Vec<f64>>,
    /// Integrator work.
    pub stats: Stats,
    /// The controller's description (`None` for the bare cable).
    pub controller: Option<String>,
    /// The final state `z(T)`.
    pub final_state: Vec<f64>,
    /// The layout of `final_state` (and the widths of the full records).
    pub layout: StateLayout,
}

/// Response measures of a midspan record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseSummary {
    /// Max over the record of |u_mid - u_static| \[m\].
    pub peak_midspan_m: f64,
    /// The same over the last 25 % of the record \[m\].
    pub steady_midspan_m: f64,
    /// RMS of u_mid - u_static over the last 25 % of the record \[m\].
    pub rms_midspan_m: f64,
    /// Max over the record of |force| \[N\].
    pub peak_force_n: f64,
    /// Integrator work.
    pub stats: Stats,
}

impl Simulation {
    /// An empty record for `nt` output times.
    fn with_capacity(nt: usize, layout: StateLayout, record: Record) -> Self {
        let full = record == Record::Full;
        Simulation {
            t: Vec::with_capacity(nt),
            midspan: Vec::with_capacity(nt),
            force: Vec::with_capacity(nt),
            displacement: full.then(|| Vec::with_capacity(nt * layout.cable_dofs())),
            rivulet_angle: full.then(|| Vec::with_capacity(nt * layout.rivulet_dofs())),
            stats: Stats::default(),
            controller: None,
            final_state: Vec::new(),
            layout,
        }
    }

    /// Peak, steady (last 25 %) and RMS (last 25 %) of the midspan response and the
    /// peak force.
    pub fn summary(&self) -> ResponseSummary {
        let t_end = *self.t.last().unwrap_or(&0.0);
        let t_start = *self.t.first().unwrap_or(&0.0);
        let t_steady = t_start + 0.75 * (t_end - t_start);
        let absmax = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let first = self.t.partition_point(|&t| t < t_steady);
        let tail = &self.midspan[first..];
        let rms = if tail.is_empty() {
            0.0
        } else {
            (tail.iter().map(|x| x * x).sum::<f64>() / tail.len() as f64).sqrt()
        };
        ResponseSummary {
            peak_midspan_m: absmax(&self.midspan),
            steady_midspan_m: absmax(tail),
            rms_midspan_m: rms,
            peak_force_n: absmax(&self.force),
            stats: self.stats,
        }
    }
}

/// Output times `0, dt, 2 dt, ..., T` (T included even if not a multiple of dt).
pub fn output_times(duration: f64, dt: f64) -> Vec<f64> {
    let n = (duration / dt + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|i| (i as f64 * dt).min(duration)).collect();
    if duration - t[n] > 1e-9 * dt {
        t.push(duration);
    }
    t
}

/// Integrates the nonlinear model from its initial state for
/// `Params::simulation.duration_s` with `controller` (none: the bare cable),
/// sampling the dense output every `simulation.output_interval_s`.
///
/// [`crate::simulate`] does the same for a [`crate::ControlCase`], building its
/// controller first.
///
/// # Example
/// ```
/// use rwiv_core::{simulate_with, AeroData, CableRivuletModel, Params, Record};
/// let mut p = Params::default();
/// p.simulation.duration_s = 2.0;
/// let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
/// let sim = simulate_with(&model, None, Record::Midspan).unwrap();
/// assert_eq!(sim.t.len(), 101);
/// assert!((sim.midspan[0] - 0.005).abs() < 1e-12);
/// ```
pub fn simulate_with(
    model: &CableRivuletModel,
    controller: Option<&dyn Controller>,
    record: Record,
) -> Result<Simulation, RwivError> {
    let sp = &model.params().simulation;
    let times = output_times(sp.duration_s, sp.output_interval_s);
    let layout = model.layout();
    let mut sim = Simulation::with_capacity(times.len(), layout, record);
    sim.controller = controller.map(|c| c.describe());
    let mut z = model.initial_state();
    let us = model.static_displacement();
    let mut system = model.system(controller);
    let stats = dopri5(
        &mut system,
        0.0,
        &mut z,
        sp.duration_s,
        &times,
        &model.solver_options(),
        |t, zt| {
            sim.t.push(t);
            sim.midspan.push(model.midspan_dynamic(zt));
            sim.force.push(controller.map_or(0.0, |c| c.force(t, zt)));
            if let Some(d) = sim.displacement.as_mut() {
                d.extend(zt[layout.u()].iter().zip(us).map(|(u, s)| u - s));
            }
            if let Some(r) = sim.rivulet_angle.as_mut() {
                r.extend_from_slice(&zt[layout.theta()]);
            }
        },
    )?;
    sim.stats = stats;
    sim.final_state = z;
    Ok(sim)
}
