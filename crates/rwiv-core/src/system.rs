//! The coupled nonlinear cable-rivulet system (paper Eqs. 1-7) and its simulation.
//!
//! State layout (Eq. 11): `z = [u (N-1), theta (N), u' (N-1), theta' (N)]`, length
//! `4N - 2`. The system is explicit in the accelerations: the cable's come from
//! `M0 u'' = P(u', theta) - C0 u' - K0 u + e_k f_c` (one banded solve), then each
//! rivulet's from Eq. 3 with the element-midpoint cable acceleration.

use crate::aero::{AeroData, ElementLoad, WindGeometry};
use crate::cable::{Cable, TridiagSolver};
use crate::control::{
    ControlCase, Controller, PassiveDamper, Placement, krenk_optimal_coefficient,
};
use crate::error::RwivError;
use crate::integrate::{OdeSystem, SolverOptions, Stats, dopri5};
use crate::params::{DamperCoefficient, Params};
use crate::rivulet::Rivulet;

/// A cable-rivulet model assembled for one mean wind speed; immutable and shareable
/// between threads.
#[derive(Debug, Clone)]
pub struct CableRivuletModel {
    params: Params,
    /// `U0` \[m/s\].
    wind_speed: f64,
    cable: Cable,
    mass_solver: TridiagSolver,
    rivulet: Rivulet,
    load: ElementLoad,
    /// Static deflection `u_s` \[m\] under the mean wind (`K0 u_s = P0`).
    static_displacement: Vec<f64>,
}

impl CableRivuletModel {
    /// Validates `params` and assembles the model at mean wind speed `wind_speed`
    /// \[m/s\] with the given tables.
    ///
    /// # Errors
    /// A [`crate::ParamError`] naming the first invalid field, or
    /// [`crate::ModelError::WindSpeedOutOfRange`].
    ///
    /// # Example
    /// ```
    /// use rwiv_core::{AeroData, CableRivuletModel, Params};
    /// let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    /// assert_eq!(model.state_dim(), 4 * 50 - 2);
    /// ```
    pub fn assemble(params: &Params, data: &AeroData, wind_speed: f64) -> Result<Self, RwivError> {
        params.validate()?;
        let theta0 = data.equilibrium.theta0_deg(wind_speed)?.to_radians();
        let cable = Cable::new(&params.cable);
        let radius = 0.5 * params.cable.diameter;
        let omega_r = params
            .rivulet
            .frequency_rad_s
            .unwrap_or_else(|| cable.circular_frequency(1));
        let rivulet = Rivulet::new(
            omega_r,
            params.rivulet.damping_ratio,
            params.rivulet.damping_exponent,
            radius,
            theta0,
        );
        let w = &params.wind;
        let geometry =
            WindGeometry::new(wind_speed, w.inclination_deg, w.yaw_deg, w.influence_factor);
        let load = ElementLoad::new(
            w.air_density,
            radius,
            geometry,
            theta0,
            data.coefficients.clone(),
        );
        // Static equilibrium: every element carries p(0, 0); each free node h p0.
        let h = cable.element_length();
        let p0 = load.eval(0.0, 0.0);
        let mut static_displacement = vec![h * p0; cable.free_nodes()];
        cable
            .stiffness
            .factor()
            .solve_in_place(&mut static_displacement);
        Ok(CableRivuletModel {
            params: params.clone(),
            wind_speed,
            mass_solver: cable.mass.factor(),
            cable,
            rivulet,
            load,
            static_displacement,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// `U0` \[m/s\].
    pub fn wind_speed(&self) -> f64 {
        self.wind_speed
    }

    /// The FE cable.
    pub fn cable(&self) -> &Cable {
        &self.cable
    }

    /// The rivulet constants.
    pub fn rivulet(&self) -> &Rivulet {
        &self.rivulet
    }

    /// The quasi-steady element load.
    pub fn load(&self) -> &ElementLoad {
        &self.load
    }

    /// Number of cable DOFs (free nodes) `N - 1`.
    pub fn cable_dofs(&self) -> usize {
        self.cable.free_nodes()
    }

    /// Number of rivulet DOFs (elements) `N`.
    pub fn rivulet_dofs(&self) -> usize {
        self.cable.elements
    }

    /// Length of `w = [u, theta]`, `2N - 1`.
    pub fn dofs(&self) -> usize {
        self.cable_dofs() + self.rivulet_dofs()
    }

    /// Length of the state `z = [w, w']`, `4N - 2`.
    pub fn state_dim(&self) -> usize {
        2 * self.dofs()
    }

    /// Static deflection `u_s` \[m\] at the free nodes.
    pub fn static_displacement(&self) -> &[f64] {
        &self.static_displacement
    }

    /// The static state `z_s = [u_s, 0, 0, 0]`.
    pub fn static_state(&self) -> Vec<f64> {
        let mut z = vec![0.0; self.state_dim()];
        z[..self.cable_dofs()].copy_from_slice(&self.static_displacement);
        z
    }

    /// The initial state of `Params::initial`: static deflection (if chosen) plus the
    /// modal perturbation, rivulet angle as given, at rest.
    pub fn initial_state(&self) -> Vec<f64> {
        let init = &self.params.initial;
        let mut z = if init.from_static {
            self.static_state()
        } else {
            vec![0.0; self.state_dim()]
        };
        let shape = self.cable.mode_shape(init.perturbation_mode);
        for (zi, s) in z.iter_mut().zip(shape) {
            *zi += init.perturbation_m * s;
        }
        let nu = self.cable_dofs();
        for th in &mut z[nu..nu + self.rivulet_dofs()] {
            *th = init.rivulet_angle_rad;
        }
        z
    }

    /// Mechanical energy of the cable \[J\], `u'^T M0 u' / 2 + u^T K0 u / 2`.
    pub fn cable_energy(&self, z: &[f64]) -> f64 {
        let nu = self.cable_dofs();
        let nw = self.dofs();
        0.5 * self.cable.mass.quadratic_form(&z[nw..nw + nu])
            + 0.5 * self.cable.stiffness.quadratic_form(&z[..nu])
    }

    /// Midspan displacement minus its static value \[m\].
    pub fn midspan_dynamic(&self, z: &[f64]) -> f64 {
        self.cable.midspan(&z[..self.cable_dofs()]) - self.cable.midspan(&self.static_displacement)
    }

    /// The device placement of `Params::damper` (the free node nearest to `a`).
    pub fn damper_placement(&self) -> Result<Placement, RwivError> {
        Ok(Placement::nearest(
            &self.cable,
            self.params.damper.position_m,
        )?)
    }

    /// The passive damper of `Params::damper`; `"optimal"` resolves to Krenk's
    /// optimum at the distance actually used.
    pub fn passive_damper(&self) -> Result<PassiveDamper, RwivError> {
        let placement = self.damper_placement()?;
        let d = &self.params.damper;
        let (c, optimal) = match d.coefficient {
            DamperCoefficient::Value(c) => (c, None),
            DamperCoefficient::Named(_) => (
                krenk_optimal_coefficient(
                    self.cable.tension,
                    self.cable.mass_per_length,
                    self.cable.length,
                    placement.distance_m,
                    d.target_mode,
                ),
                Some(d.target_mode),
            ),
        };
        Ok(PassiveDamper::new(placement, c, self.dofs(), optimal))
    }

    /// The controller of a case (`None` for the bare cable).
    pub fn controller(&self, case: ControlCase) -> Result<Option<Box<dyn Controller>>, RwivError> {
        Ok(match case {
            ControlCase::None => None,
            ControlCase::Passive => Some(Box::new(self.passive_damper()?)),
            ControlCase::Active => Some(Box::new(crate::control::design_active(self)?.controller)),
        })
    }

    /// The ODE right-hand side with the given controller, ready to integrate.
    pub fn system<'a>(&'a self, controller: Option<&'a dyn Controller>) -> CableRivuletSystem<'a> {
        CableRivuletSystem {
            model: self,
            controller,
            element_load: vec![0.0; self.rivulet_dofs()],
            accel: vec![0.0; self.cable_dofs()],
        }
    }

    /// Integrator options from `Params::solver`.
    pub fn solver_options(&self) -> SolverOptions {
        let s = &self.params.solver;
        SolverOptions {
            rtol: s.rtol,
            atol: s.atol,
            max_steps: s.max_steps,
            max_step: s.max_step_s,
            ..SolverOptions::default()
        }
    }
}

/// The nonlinear right-hand side `z' = F(t, z)` of one model with one controller.
/// Owns its scratch buffers: evaluating it does not allocate.
pub struct CableRivuletSystem<'a> {
    model: &'a CableRivuletModel,
    controller: Option<&'a dyn Controller>,
    element_load: Vec<f64>,
    accel: Vec<f64>,
}

impl CableRivuletSystem<'_> {
    /// The force of the controller \[N\] at state `z` (0 without one).
    pub fn control_force(&self, t: f64, z: &[f64]) -> f64 {
        self.controller.map_or(0.0, |c| c.force(t, z))
    }
}

impl OdeSystem for CableRivuletSystem<'_> {
    fn dim(&self) -> usize {
        self.model.state_dim()
    }

    fn rhs(&mut self, t: f64, z: &[f64], dz: &mut [f64]) {
        let m = self.model;
        let nu = m.cable_dofs();
        let ne = m.rivulet_dofs();
        let nw = nu + ne;
        let (u, theta) = z[..nw].split_at(nu);
        let (ud, theta_d) = z[nw..].split_at(nu);
        let p = &mut self.element_load;
        let a = &mut self.accel;

        // Eqs. 5-6 per element, with the element-midpoint cable velocity.
        for e in 0..ne {
            let vl = if e > 0 { ud[e - 1] } else { 0.0 };
            let vr = if e < nu { ud[e] } else { 0.0 };
            p[e] = m.load.eval(0.5 * (vl + vr), theta[e]);
        }
        // Residual P - C0 u' - K0 u with consistent nodal loads (h/2 from each side).
        let half_h = 0.5 * m.cable.element_length();
        let (cd, co) = (&m.cable.damping.diag, &m.cable.damping.off);
        let (kd, ko) = (&m.cable.stiffness.diag, &m.cable.stiffness.off);
        for k in 0..nu {
            let mut r = half_h * (p[k] + p[k + 1]) - cd[k] * ud[k] - kd[k] * u[k];
            if k > 0 {
                r -= co[k - 1] * ud[k - 1] + ko[k - 1] * u[k - 1];
            }
            if k + 1 < nu {
                r -= co[k] * ud[k + 1] + ko[k] * u[k + 1];
            }
            a[k] = r;
        }
        if let Some(c) = self.controller {
            a[c.node()] += c.force(t, z);
        }
        m.mass_solver.solve_in_place(a);

        dz[..nw].copy_from_slice(&z[nw..]);
        dz[nw..nw + nu].copy_from_slice(a);
        // Eq. 3: the rivulet driven by the element-midpoint cable acceleration.
        let riv = &m.rivulet;
        for e in 0..ne {
            let al = if e > 0 { a[e - 1] } else { 0.0 };
            let ar = if e < nu { a[e] } else { 0.0 };
            dz[nw + nu + e] = riv.acceleration(theta[e], theta_d[e], 0.5 * (al + ar));
        }
    }
}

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

/// Simulates the nonlinear model from its initial state for
/// `Params::simulation.duration_s` with the controller of `case`.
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
    let controller = model.controller(case)?;
    simulate_with(model, controller.as_deref(), record)
}

/// Like [`simulate`], with any controller (e.g. one designed by the caller).
pub fn simulate_with(
    model: &CableRivuletModel,
    controller: Option<&dyn Controller>,
    record: Record,
) -> Result<Simulation, RwivError> {
    let sp = &model.params.simulation;
    let times = output_times(sp.duration_s, sp.output_interval_s);
    let nt = times.len();
    let nu = model.cable_dofs();
    let ne = model.rivulet_dofs();
    let full = record == Record::Full;
    let mut sim = Simulation {
        t: Vec::with_capacity(nt),
        midspan: Vec::with_capacity(nt),
        force: Vec::with_capacity(nt),
        displacement: full.then(|| Vec::with_capacity(nt * nu)),
        rivulet_angle: full.then(|| Vec::with_capacity(nt * ne)),
        stats: Stats::default(),
        controller: controller.map(|c| c.describe()),
        final_state: Vec::new(),
    };
    let mut z = model.initial_state();
    let us = model.static_displacement();
    let mut system = model.system(controller);
    let opts = model.solver_options();
    let stats = dopri5(
        &mut system,
        0.0,
        &mut z,
        sp.duration_s,
        &times,
        &opts,
        |t, zt| {
            sim.t.push(t);
            sim.midspan.push(model.midspan_dynamic(zt));
            sim.force.push(controller.map_or(0.0, |c| c.force(t, zt)));
            if let Some(d) = sim.displacement.as_mut() {
                d.extend(zt[..nu].iter().zip(us).map(|(u, s)| u - s));
            }
            if let Some(r) = sim.rivulet_angle.as_mut() {
                r.extend_from_slice(&zt[nu..nu + ne]);
            }
        },
    )?;
    sim.stats = stats;
    sim.final_state = z;
    Ok(sim)
}
