//! One nonlinear simulation: the record it keeps ([`Record`], [`Simulation`]),
//! the response measures ([`ResponseSummary`]) and [`simulate_with`], which
//! integrates a model with any controller.

use std::sync::atomic::AtomicBool;

use crate::aero::{ElementLoad, Inflow};
use crate::device::Device;
use crate::error::{IntegrateError, ModelError, Num, RwivError};
use crate::integrate::{Stats, dopri5, ros34pw2};
use crate::layout::StateLayout;
use crate::params::SolverMethod;
use crate::system::CableRivuletModel;

/// What a simulation keeps at each output time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Record {
    /// Midspan displacement and control force only.
    Midspan,
    /// Also every nodal displacement and velocity and every rivulet angle and rate.
    Full,
}

/// The outcome of one nonlinear simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Output times \[s\].
    pub t: Vec<f64>,
    /// Midspan displacement minus its static value \[m\].
    pub midspan: Vec<f64>,
    /// Force of the damper/actuator on the cable \[N\] (0 without one); with
    /// several ports, the first port's.
    pub force: Vec<f64>,
    /// The force the control law demanded before the actuator's limit and lag
    /// \[N\] (equal to `force` without them), at the first port.
    pub demand: Vec<f64>,
    /// With several ports, the force at each port after the first \[N\]
    /// (one record per port; empty with one port or none).
    pub more_forces: Vec<Vec<f64>>,
    /// The demand at each port after the first \[N\], as `more_forces`.
    pub more_demands: Vec<Vec<f64>>,
    /// The actuator's force limit \[N\], if any.
    pub force_limit_n: Option<f64>,
    /// With [`Record::Full`]: nodal displacements minus static \[m\], row-major
    /// `t.len() x (N-1)`.
    pub displacement: Option<Vec<f64>>,
    /// With [`Record::Full`]: rivulet angles `theta` \[rad\] (relative to theta0),
    /// row-major `t.len() x N`.
    pub rivulet_angle: Option<Vec<f64>>,
    /// With [`Record::Full`]: nodal velocities `u'` \[m/s\], `t.len() x (N-1)`.
    pub velocity: Option<Vec<f64>>,
    /// With [`Record::Full`]: rivulet rates `theta'` \[rad/s\], `t.len() x N`.
    pub rivulet_rate: Option<Vec<f64>>,
    /// Integrator work.
    pub stats: Stats,
    /// The integrator used.
    pub method: SolverMethod,
    /// The controller's description (`None` for the bare cable).
    pub controller: Option<String>,
    /// The device's warnings (a stiff observer), for the report.
    pub warnings: Vec<String>,
    /// The device's extra records ([`Device::channels`]: an MR damper's
    /// command, dissipated energy and electrical power), by name, one value
    /// per output time; empty for the other devices.
    pub channels: Vec<(String, Vec<f64>)>,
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
    /// Max over the record of |force| \[N\] (the applied force; with
    /// several ports, the largest at any of them).
    pub peak_force_n: f64,
    /// RMS of the applied force over the last 25 % of the record \[N\] (at
    /// the first port).
    pub rms_force_n: f64,
    /// Max over the record of the law's demanded force \[N\] (before the
    /// actuator's limit and lag; with several ports, the first port's, whose
    /// device's limit `force_limit_n` is).
    pub peak_demand_n: f64,
    /// The fraction of output samples at which the demand exceeded the force
    /// limit (0 without a limit).
    pub saturated_fraction: f64,
    /// The envelope (max |u_mid - u_static|) over the last 25 % of the record
    /// divided by that over the 25 % before it (1 when both are zero).
    pub envelope_ratio: f64,
    /// Whether the response settled: the envelope ratio lies within
    /// `1 +- SETTLING_TOLERANCE`, or the response has died out (its last-quarter
    /// envelope is below `REST_FRACTION` of the record's peak). False means the
    /// steady and RMS figures still describe a transient: simulate longer.
    pub settled: bool,
    /// Integrator work.
    pub stats: Stats,
    /// The integrator used.
    pub method: SolverMethod,
    /// The energy a semi-active damper took out of the cable over the run
    /// \[J\] (`None` for the other devices).
    pub dissipated_energy_j: Option<f64>,
    /// Its mean electrical power over the run \[W\] (`None` likewise).
    pub mean_power_w: Option<f64>,
}

impl ResponseSummary {
    /// Why the figures describe a transient, when the response has not
    /// settled (`None` when it has): the envelope ratio and its direction,
    /// for the CLI's warning and Python's message alike.
    pub fn unsettled_note(&self) -> Option<String> {
        (!self.settled).then(|| {
            format!(
                "the response has not settled: the envelope of the last 25 % is {:.3} times that of the 25 % before ({})",
                self.envelope_ratio,
                if self.envelope_ratio > 1.0 {
                    "still growing"
                } else {
                    "still decaying"
                }
            )
        })
    }
}

/// The largest relative change of the envelope between the last two quarters
/// of a record that still counts as settled (5 %).
pub const SETTLING_TOLERANCE: f64 = 0.05;

/// A response whose last-quarter envelope is below this fraction of its peak
/// has died out: settled at rest (1 %).
pub const REST_FRACTION: f64 = 0.01;

impl Simulation {
    /// An empty record for `nt` output times.
    fn with_capacity(nt: usize, layout: StateLayout, record: Record) -> Self {
        let full = record == Record::Full;
        Simulation {
            t: Vec::with_capacity(nt),
            midspan: Vec::with_capacity(nt),
            force: Vec::with_capacity(nt),
            demand: Vec::with_capacity(nt),
            more_forces: Vec::new(),
            more_demands: Vec::new(),
            force_limit_n: None,
            displacement: full.then(|| Vec::with_capacity(nt * layout.cable_dofs())),
            rivulet_angle: full.then(|| Vec::with_capacity(nt * layout.rivulet_dofs())),
            velocity: full.then(|| Vec::with_capacity(nt * layout.cable_dofs())),
            rivulet_rate: full.then(|| Vec::with_capacity(nt * layout.rivulet_dofs())),
            stats: Stats::default(),
            method: SolverMethod::Dopri5,
            controller: None,
            warnings: Vec::new(),
            channels: Vec::new(),
            final_state: Vec::new(),
            layout,
        }
    }

    /// The fraction \[-\] of the output samples in the last 25 % of the record
    /// (the window of the steady and RMS figures) at which `|u_mid -
    /// u_static|` exceeds `amplitude` \[m\]; 0 for an empty record.
    pub fn fraction_above(&self, amplitude: f64) -> f64 {
        let t_end = *self.t.last().unwrap_or(&0.0);
        let t_start = *self.t.first().unwrap_or(&0.0);
        let first = self
            .t
            .partition_point(|&t| t < t_start + 0.75 * (t_end - t_start));
        let tail = &self.midspan[first..];
        if tail.is_empty() {
            return 0.0;
        }
        tail.iter().filter(|x| x.abs() > amplitude).count() as f64 / tail.len() as f64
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
        let before = self
            .t
            .partition_point(|&t| t < t_start + 0.5 * (t_end - t_start));
        let (e_prev, e_last) = (absmax(&self.midspan[before..first]), absmax(tail));
        let peak = absmax(&self.midspan);
        let envelope_ratio = if e_prev > 0.0 {
            e_last / e_prev
        } else if e_last > 0.0 {
            f64::MAX
        } else {
            1.0
        };
        let settled =
            (envelope_ratio - 1.0).abs() <= SETTLING_TOLERANCE || e_last <= REST_FRACTION * peak;
        let rms_of = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
            }
        };
        let rms = rms_of(tail);
        let saturated_fraction = match self.force_limit_n {
            Some(limit) if !self.demand.is_empty() => {
                self.demand.iter().filter(|d| d.abs() > limit).count() as f64
                    / self.demand.len() as f64
            }
            _ => 0.0,
        };
        ResponseSummary {
            peak_midspan_m: peak,
            steady_midspan_m: e_last,
            rms_midspan_m: rms,
            peak_force_n: self
                .more_forces
                .iter()
                .map(|f| absmax(f))
                .fold(absmax(&self.force), f64::max),
            rms_force_n: rms_of(&self.force[first.min(self.force.len())..]),
            peak_demand_n: absmax(&self.demand),
            saturated_fraction,
            envelope_ratio,
            settled,
            stats: self.stats,
            method: self.method,
            dissipated_energy_j: self
                .channel("dissipated_energy_j")
                .and_then(|e| e.last().copied()),
            mean_power_w: self
                .channel("electrical_power_w")
                .filter(|p| !p.is_empty())
                .map(|p| p.iter().sum::<f64>() / p.len() as f64),
        }
    }

    /// The record of channel `name`, if the device keeps one.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

impl Record {
    /// Values kept per output sample for a layout (t, midspan, force, demanded
    /// force, and with [`Record::Full`] every displacement, velocity, rivulet
    /// angle and rivulet rate).
    pub fn columns(self, layout: &StateLayout) -> usize {
        match self {
            Record::Midspan => 4,
            Record::Full => 4 + 2 * (layout.cable_dofs() + layout.rivulet_dofs()),
        }
    }
}

/// Refuses a record larger than `simulation.max_record_mib`, before anything is
/// allocated.
///
/// # Errors
/// [`ModelError::RecordTooLarge`] with the estimated size and the limit.
pub fn check_record_size(model: &CableRivuletModel, record: Record) -> Result<(), ModelError> {
    let sp = &model.params().simulation;
    let samples = (sp.duration_s / sp.output_interval_s).floor() + 2.0;
    let columns = record.columns(&model.layout());
    let bytes = samples * columns as f64 * 8.0;
    if bytes > sp.max_record_mib * 1048576.0 {
        return Err(ModelError::RecordTooLarge {
            samples,
            columns,
            bytes,
            limit_mib: sp.max_record_mib,
        });
    }
    Ok(())
}

/// The model's range of validity, checked at each output sample: the dynamic
/// displacement within `simulation.max_displacement_ratio x L`, every element's
/// angle of attack inside the aerodynamic table (or outside it for no longer than
/// `simulation.max_time_outside_table_s`).
struct ValidityGuard<'a> {
    model: &'a CableRivuletModel,
    limit_m: f64,
    phi_range: (f64, f64),
    max_outside_s: f64,
    /// Since when some element has been outside the table (consecutive samples).
    outside_since: Option<f64>,
    velocities: Vec<f64>,
    /// Each element's inflow at the sample time (the steady one's without a field).
    inflows: Vec<Inflow>,
    /// Scratch for the field's speeds and vertical velocities.
    winds: Vec<f64>,
}

impl<'a> ValidityGuard<'a> {
    fn new(model: &'a CableRivuletModel) -> Self {
        let sp = &model.params().simulation;
        ValidityGuard {
            model,
            limit_m: sp.max_displacement_ratio * model.params().cable.length,
            phi_range: model.load().coefficients().range(),
            max_outside_s: sp.max_time_outside_table_s,
            outside_since: None,
            velocities: vec![0.0; model.layout().rivulet_dofs()],
            inflows: vec![model.load().steady_inflow(); model.layout().rivulet_dofs()],
            winds: vec![0.0; 2 * model.layout().rivulet_dofs()],
        }
    }

    /// The static deflection under the mean wind alone must already be valid
    /// (an absurd load or a slack cable is a divergence at t = 0).
    fn check_static(&self) -> Result<(), IntegrateError> {
        let d = self
            .model
            .static_displacement()
            .iter()
            .map(|u| u.abs())
            .fold(0.0f64, |m, u| if u > m || u.is_nan() { u } else { m });
        if d.is_nan() || d > self.limit_m {
            return Err(IntegrateError::Diverged {
                time: 0.0,
                reason: format!(
                    "the static deflection under the mean wind, {d:.4e} m, exceeds the validity limit {} m (simulation.max_displacement_ratio x L): the taut-cable model does not apply (check cable.tension, wind.air_density and the tables)",
                    Num(self.limit_m)
                ),
            });
        }
        Ok(())
    }

    fn check(&mut self, t: f64, z: &[f64]) -> Result<(), IntegrateError> {
        let layout = self.model.layout();
        let us = self.model.static_displacement();
        let worst = z[layout.u()]
            .iter()
            .zip(us)
            .map(|(u, s)| (u - s).abs())
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, d)) = worst {
            if d.is_nan() || d > self.limit_m {
                return Err(IntegrateError::Diverged {
                    time: t,
                    reason: format!(
                        "|u - u_s| = {} m at node {} exceeds the validity limit {} m (simulation.max_displacement_ratio = {} of L)",
                        Num(d),
                        k + 1,
                        Num(self.limit_m),
                        Num(self.model.params().simulation.max_displacement_ratio)
                    ),
                });
            }
        }
        self.check_table(t, z)
    }

    fn check_table(&mut self, t: f64, z: &[f64]) -> Result<(), IntegrateError> {
        let load = self.model.load();
        if !load.acts() {
            return Ok(());
        }
        self.model.element_velocities(z, &mut self.velocities);
        if self.model.wind_field().is_some() {
            self.model.inflows(t, &mut self.winds, &mut self.inflows);
        }
        let theta = &z[self.model.layout().theta()];
        let (lo, hi) = self.phi_range;
        let outside = self
            .velocities
            .iter()
            .zip(theta)
            .zip(&self.inflows)
            .enumerate()
            // In still air the angle is the cable's own motion's: no limit.
            .filter(|(_, (_, f))| !ElementLoad::still_air(f))
            .map(|(e, ((&v, &th), f))| (e, load.angle_of_attack_deg_in(f, v, th)))
            .find(|(_, phi)| !(lo..=hi).contains(phi));
        let Some((e, phi)) = outside else {
            self.outside_since = None;
            return Ok(());
        };
        let since = *self.outside_since.get_or_insert(t);
        if t - since > self.max_outside_s {
            return Err(IntegrateError::Diverged {
                time: t,
                reason: format!(
                    "the angle of attack of element {} (phi = {} deg) has been outside the aerodynamic table's range [{}, {}] deg for {} s, longer than simulation.max_time_outside_table_s = {} s",
                    e + 1,
                    Num((phi * 100.0).round() / 100.0),
                    Num(lo),
                    Num(hi),
                    Num(((t - since) * 1e4).round() / 1e4),
                    Num(self.max_outside_s)
                ),
            });
        }
        Ok(())
    }
}

/// The model's initial state, with the device's own states appended.
fn start_state(model: &CableRivuletModel, device: Option<&dyn Device>) -> Vec<f64> {
    let mut z = model.initial_state();
    if let Some(d) = device.filter(|d| d.states() > 0) {
        let n = z.len();
        z.resize(n + d.states(), 0.0);
        let (plant, own) = z.split_at_mut(n);
        d.initial_states(plant, own);
    }
    z
}

/// The device's forces and demands at one output time (0 without one).
struct Sample {
    forces: Vec<f64>,
    demands: Vec<f64>,
    channels: Vec<f64>,
}

impl Sample {
    fn new(ports: usize, channels: usize) -> Self {
        Sample {
            forces: vec![0.0; ports.max(1)],
            demands: vec![0.0; ports.max(1)],
            channels: vec![0.0; channels],
        }
    }
}

impl Simulation {
    /// Appends the output at time `t`, state `zt`.
    fn record(
        &mut self,
        model: &CableRivuletModel,
        device: Option<&dyn Device>,
        t: f64,
        zt: &[f64],
        sample: &mut Sample,
    ) {
        let layout = self.layout;
        self.t.push(t);
        self.midspan.push(model.midspan_dynamic(zt));
        if let Some(d) = device {
            let (plant, own) = zt.split_at(layout.dim());
            d.forces(t, plant, own, &mut sample.forces);
            d.demands(t, plant, own, &mut sample.demands);
            if !sample.channels.is_empty() {
                d.channel_values(t, plant, own, &mut sample.channels);
                for ((_, rec), &v) in self.channels.iter_mut().zip(&sample.channels) {
                    rec.push(v);
                }
            }
        }
        self.force.push(sample.forces[0]);
        self.demand.push(sample.demands[0]);
        for (rec, &f) in self.more_forces.iter_mut().zip(&sample.forces[1..]) {
            rec.push(f);
        }
        for (rec, &f) in self.more_demands.iter_mut().zip(&sample.demands[1..]) {
            rec.push(f);
        }
        let us = model.static_displacement();
        if let Some(d) = self.displacement.as_mut() {
            d.extend(zt[layout.u()].iter().zip(us).map(|(u, s)| u - s));
        }
        if let Some(r) = self.rivulet_angle.as_mut() {
            r.extend_from_slice(&zt[layout.theta()]);
        }
        if let Some(v) = self.velocity.as_mut() {
            v.extend_from_slice(&zt[layout.u_dot()]);
        }
        if let Some(r) = self.rivulet_rate.as_mut() {
            r.extend_from_slice(&zt[layout.theta_dot()]);
        }
    }
}

/// The integrator `method` means for a run with `device`: `auto` takes
/// ROS34PW2 where an explicit method is bound by stability rather than
/// accuracy (a dashpot, whose rate c / m_node is ~1200 1/s at N = 50, and the
/// bare cable's highest FE modes at sweep tolerances) and DOPRI5 for an
/// active controller that applies force: the modal gain's feedback on the
/// rivulet angles at 9 m/s, a slowly growing response, is resolved by the
/// order-3 method only at much tighter tolerances (19 % off at rtol 5e-5,
/// where DOPRI5 is within 0.01 %; benches/README.md). An MR damper is no
/// active controller here: its local Jacobian borders the W-method's solve,
/// which then steps over its hysteresis 4 to 13 times faster than DOPRI5.
///
/// In a wind field (`buffeted`: any [`crate::WindField`], a turbulent one in
/// practice) the bare cable never rests: ROS34PW2's
/// order-3 steps are then set by accuracy (130k at 14 m/s, I_u = 10 %)
/// while DOPRI5's stay at its stability bound (41k), so `auto` takes DOPRI5
/// there unless a dashpot or a device's own stiff states (an MR damper's)
/// are present (benches/README.md, issue 20).
pub fn resolve_method(
    method: SolverMethod,
    device: Option<&dyn Device>,
    buffeted: bool,
) -> SolverMethod {
    match method {
        // Dashpots only, or a controller that applies no force (every
        // selected mode already damped beyond its target), leave a damped
        // cable: stiff, not active.
        SolverMethod::Auto => match device.map(|d| d.linear_part()) {
            Some(part) if part.drives_actively() => SolverMethod::Dopri5,
            Some(part) if buffeted && part.is_mild() => SolverMethod::Dopri5,
            None if buffeted => SolverMethod::Dopri5,
            _ => SolverMethod::Ros34pw2,
        },
        m => m,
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
    device: Option<&dyn Device>,
    record: Record,
) -> Result<Simulation, RwivError> {
    simulate_with_stop(model, device, record, &AtomicBool::new(false))
}

/// [`simulate_with`] that stops with [`IntegrateError::Interrupted`] soon after
/// `stop` is set (polled every few dozen steps).
///
/// # Errors
/// As the integrator, plus [`ModelError::RecordTooLarge`] before integrating and
/// [`IntegrateError::Diverged`] when the response leaves the model's validity.
pub fn simulate_with_stop(
    model: &CableRivuletModel,
    device: Option<&dyn Device>,
    record: Record,
    stop: &AtomicBool,
) -> Result<Simulation, RwivError> {
    check_record_size(model, record)?;
    let sp = &model.params().simulation;
    let times = output_times(sp.duration_s, sp.output_interval_s);
    let layout = model.layout();
    let mut sim = Simulation::with_capacity(times.len(), layout, record);
    sim.controller = device.map(|d| d.describe());
    sim.warnings = device.map(|d| d.warnings()).unwrap_or_default();
    sim.force_limit_n = device.and_then(|d| d.force_limit());
    let ports = device.map_or(0, |d| d.ports().len());
    sim.more_forces = vec![Vec::with_capacity(times.len()); ports.saturating_sub(1)];
    sim.more_demands = sim.more_forces.clone();
    let channels = device.map(|d| d.channels()).unwrap_or_default();
    sim.channels = channels
        .iter()
        .map(|n| (n.clone(), Vec::with_capacity(times.len())))
        .collect();
    let mut z = start_state(model, device);
    let mut system = model.system(device).with_stop(stop);
    let mut guard = ValidityGuard::new(model);
    guard.check_static()?;
    let mut sample = Sample::new(ports, channels.len());
    let mut observe = |t: f64, zt: &[f64]| {
        sim.record(model, device, t, zt, &mut sample);
        guard.check(t, zt)
    };
    let opts = model.solver_options();
    let method = resolve_method(
        model.params().solver.method,
        device,
        model.wind_field().is_some(),
    );
    let stats = match method {
        SolverMethod::Dopri5 => dopri5(
            &mut system,
            0.0,
            &mut z,
            sp.duration_s,
            &times,
            &opts,
            &mut observe,
        ),
        SolverMethod::Ros34pw2 | SolverMethod::Auto => ros34pw2(
            &mut system,
            0.0,
            &mut z,
            sp.duration_s,
            &times,
            &opts,
            &mut observe,
        ),
    }?;
    sim.method = method;
    sim.stats = stats;
    z.truncate(layout.dim());
    sim.final_state = z;
    Ok(sim)
}
