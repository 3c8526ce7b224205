//! One fixed controller for every wind speed and rivulet state: fixed-order
//! output feedback tuned over a set of plants (`rwiv tune`).
//!
//! ## The plant set
//! The model linearised ([`linearize_at_sigma`]) at every wind speed of a
//! grid and every rivulet velocity std `sigma` of another: the plants a
//! fixed controller meets (no anemometer, no rivulet sensor).
//!
//! ## The design model
//! Each plant is reduced by a Ritz (Galerkin) projection `u = Phi a`,
//! `theta = Psi r`: `Phi` the first `modes` cable modes and the static
//! deflection under the actuator's force (the static correction a force
//! near a support needs), `M0`-orthonormal; `Psi` an orthonormal basis of
//! `Mr_bar Phi`, the rivulet patterns the cable's motion drives. The
//! rivulet's equations are diagonal in space (`theta'' - Mr_bar u'' +
//! c_eq theta' + omega_r^2 theta = 0`), so on the uniform mesh (whose FE
//! modes are the sampled sines, shared by `M0`, `K0` and the aerodynamic
//! damping) the projection is exact for a cable motion in `span Phi`; on a
//! conforming mesh (a port off the uniform nodes) it is a Ritz
//! approximation; what it leaves out are the higher cable
//! modes and the rivulet patterns the cable cannot drive (the alternating
//! pairs, whose eigenvalues no force on the cable moves: at `sigma = 0`
//! they are undamped, `Re = 0` to round-off, in every closed loop).
//!
//! ## The controller and its closed loop
//! `x_k' = A_k x_k + B_k y`, `f = C_k x_k + D_k y` (order `n_k`; `n_k = 0`
//! is static output feedback). With `K = [[D_k, C_k], [B_k, A_k]]` the
//! closed loop is `A_cl = A_bar + B_bar K C_bar`, `A_bar = diag(A, 0)`,
//! `B_bar = diag(b, I)`, `C_bar = diag(C_y, I)` (HIFOO's form: Burke, Henrion,
//! Lewis and Overton 2006).
//!
//! ## The objectives and their gradients
//! 1. The worst-case spectral abscissa `alpha(K) = max_plants max_j Re
//!    lambda_j(A_cl)`; for a simple eigenvalue with right and left
//!    eigenvectors `v`, `u` (`u^H v = 1`): `d Re lambda / dK = Re((B_bar^T
//!    conj(u)) (C_bar v)^T)`.
//! 2. The mean over the plants of the squared H2 norm from a distributed
//!    wind force (unit white modal forces on the mass-normalised cable
//!    modes, the nodal density `M0 / mu` of the observer's process noise)
//!    to the cable's RMS displacement along its length, `z = |u|_M0 /
//!    sqrt(mu L)`, plus `rho^2` times the force's: `J = tr(C_cl P C_cl^T)`,
//!    `A_cl P + P A_cl^T + B_cl B_cl^T = 0`, and with `Q` from `A_cl^T Q + Q
//!    A_cl + C_cl^T C_cl = 0`: `dJ/dK = 2 (B_bar^T Q + D_bar^T C_cl) P
//!    C_bar^T` (the Lyapunov solves: the matrix sign function, on faer).
//!    It is `+inf` where a plant's abscissa is above the margin reached in
//!    stage 1: the stages keep the stability they found.
//!
//! Both are minimised by [`crate::optimize::minimize`] (BFGS with a weak
//! Wolfe line search, then gradient sampling) in scaled parameters (the
//! force in units of the force limit, each sensor in a typical reading),
//! from several starts: the optimal viscous damper as a collocated velocity
//! feedback (when a velocity sensor is at the actuator), zero, and random.
//! The chosen controller is then checked on the full plants of the tuning
//! grid and of a grid twice as fine.

use faer::Mat;
use faer::linalg::solvers::{DenseSolveCore, Eigen};
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cable::CablePoint;
use crate::control::{FixedOrderController, feedback};
use crate::error::{ParamError, RwivError};
use crate::hessenberg;
use crate::linearize::linearize_at_sigma;
use crate::optimize::{MinimizeOptions, Stop, minimize};
use crate::params::{FixedOrderParams, MAX_CONTROLLER_ORDER, MAX_SENSORS, Quantity, SensorParams};
use crate::system::CableRivuletModel;

/// The options of [`tune`] (serde: Python passes them by these names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TuneOptions {
    /// The plant set's mean wind speeds \[m/s\]. Default 6 to 14 in 0.5.
    pub wind_speeds: Vec<f64>,
    /// The plant set's rivulet velocity stds \[rad/s\]. Default 0 to 0.5 in 0.05.
    pub sigmas: Vec<f64>,
    /// `n_k`, the controller's order. Default 2. Valid: 0 to 20.
    pub order: usize,
    /// The sensors it reads (displacement or velocity). Default: the
    /// velocity at the actuator and the displacement at L/4.
    pub sensors: Vec<SensorParams>,
    /// The cable modes of the design model (plus the static correction).
    /// Default 12 (every mode that is unstable on the plant set must be in
    /// it; at low sigma the linear model gallops in many). Valid: 1 to 20,
    /// at most N - 2.
    pub modes: usize,
    /// The stability margin every plant must reach \[1/s\] (`alpha <=
    /// -margin`). Default 0.01. Valid: (0, 10].
    pub margin: f64,
    /// `f_max` \[N\], the actuator's limit: the scale of the force in the
    /// parameters, and the controller's saturation. Default 10 kN.
    pub force_limit_n: f64,
    /// `rho` \[m/N\], the force's weight in the H2 objective. Default
    /// `0.02 m / f_max` (a force at the limit costs what 2 cm of RMS
    /// displacement does). Valid: > 0.
    pub force_weight: Option<f64>,
    /// Random starts besides the damper's and zero. Default 3. Valid: 0 to 100.
    pub random_starts: usize,
    /// The random starts' seed. Default 1.
    pub seed: u64,
    /// BFGS iterations per stage and start. Default 150. Valid: 1 to 100000.
    pub max_iterations: usize,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            wind_speeds: (0..=16).map(|i| 6.0 + 0.5 * i as f64).collect(),
            sigmas: (0..=10).map(|i| 0.05 * i as f64).collect(),
            order: 2,
            sensors: Vec::new(),
            modes: 12,
            margin: 0.01,
            force_limit_n: 1e4,
            force_weight: None,
            random_starts: 3,
            seed: 1,
            max_iterations: 150,
        }
    }
}

impl TuneOptions {
    /// The sensors, or the default pair when none are given: velocity at
    /// the actuator (its own sensor) and displacement at L/4.
    pub fn sensors_for(&self, model: &CableRivuletModel) -> Vec<SensorParams> {
        if !self.sensors.is_empty() {
            return self.sensors.clone();
        }
        let p = model.params();
        vec![
            SensorParams {
                quantity: Quantity::Velocity,
                position_m: p.actuator_position_m(),
                noise_std: None,
            },
            SensorParams {
                quantity: Quantity::Displacement,
                position_m: 0.25 * p.cable.length,
                noise_std: None,
            },
        ]
    }

    /// `rho` \[m/N\].
    pub fn rho(&self) -> f64 {
        self.force_weight.unwrap_or(0.02 / self.force_limit_n)
    }

    /// Checks every option (named `tune.<field>`) for `model`.
    ///
    /// # Errors
    /// [`ParamError`] naming the option and its range.
    pub fn validate(&self, model: &CableRivuletModel) -> Result<(), ParamError> {
        let p = model.params();
        if self.wind_speeds.is_empty() || self.wind_speeds.len() > 1000 {
            return Err(ParamError::new(
                "tune.wind_speeds",
                format!("{} speeds", self.wind_speeds.len()),
                "1 to 1000 wind speeds",
            ));
        }
        if let Some(u) = self
            .wind_speeds
            .iter()
            .find(|u| !(u.is_finite() && **u >= 0.0))
        {
            return Err(ParamError::number(
                "tune.wind_speeds",
                *u,
                "each finite and >= 0 m/s",
            ));
        }
        if self.sigmas.is_empty() || self.sigmas.len() > 1000 {
            return Err(ParamError::new(
                "tune.sigmas",
                format!("{} values", self.sigmas.len()),
                "1 to 1000 rivulet sigmas",
            ));
        }
        if let Some(s) = self
            .sigmas
            .iter()
            .find(|s| !(s.is_finite() && (0.0..=100.0).contains(*s)))
        {
            return Err(ParamError::number(
                "tune.sigmas",
                *s,
                "each a finite rivulet velocity std in [0, 100] rad/s",
            ));
        }
        if self.order > MAX_CONTROLLER_ORDER {
            return Err(ParamError::new(
                "tune.order",
                self.order,
                &format!("0 (static output feedback) to {MAX_CONTROLLER_ORDER}"),
            ));
        }
        let sensors = self.sensors_for(model);
        if sensors.len() > MAX_SENSORS {
            return Err(ParamError::new(
                "tune.sensors",
                format!("{} sensors", sensors.len()),
                &format!("at most {MAX_SENSORS}"),
            ));
        }
        let n = p.cable.elements;
        if self.modes == 0 || self.modes > 20 || self.modes + 2 > n {
            return Err(ParamError::new(
                "tune.modes",
                self.modes,
                &format!(
                    "1 to {} (at most 20 and N - 2 for N = {n})",
                    20.min(n.saturating_sub(2))
                ),
            ));
        }
        if !(self.margin.is_finite() && self.margin > 0.0 && self.margin <= 10.0) {
            return Err(ParamError::number(
                "tune.margin",
                self.margin,
                "must lie in (0, 10] 1/s",
            ));
        }
        if !(self.force_limit_n.is_finite() && (1.0..=1e8).contains(&self.force_limit_n)) {
            return Err(ParamError::number(
                "tune.force_limit_n",
                self.force_limit_n,
                "must lie in [1, 1e8] N",
            ));
        }
        if let Some(r) = self.force_weight {
            if !(r.is_finite() && r > 0.0 && r < 1.0) {
                return Err(ParamError::number(
                    "tune.force_weight",
                    r,
                    "must lie in (0, 1) m/N",
                ));
            }
        }
        if self.random_starts > 100 {
            return Err(ParamError::new(
                "tune.random_starts",
                self.random_starts,
                "0 to 100",
            ));
        }
        if self.max_iterations == 0 || self.max_iterations > 100_000 {
            return Err(ParamError::new(
                "tune.max_iterations",
                self.max_iterations,
                "1 to 100000",
            ));
        }
        if let Some(t) = p.control.actuator.time_constant_s {
            return Err(ParamError::number(
                "control.actuator_time_constant_s",
                t,
                "the tuning's design model has no actuator lag: tune without one (a lag given to simulate applies to the tuned controller as to any)",
            ));
        }
        // The controller these options would make must be a valid one.
        FixedOrderParams {
            a: vec![vec![0.0; self.order]; self.order],
            b: vec![vec![0.0; sensors.len()]; self.order],
            c: vec![vec![0.0; self.order]],
            d: vec![vec![0.0; sensors.len()]],
            sensors,
            actuator_position_m: p.actuator_position_m(),
            force_limit_n: Some(self.force_limit_n),
            time_constant_s: None,
        }
        .validate(p.cable.length)
    }
}

/// One plant of the set, reduced: `s' = A s + b f + B_w w`, `y = C_y s`,
/// `z = C_z s`. Made by [`DesignPlant::new`], which also puts it in the
/// Hessenberg coordinates of [`abscissa`]; its matrices are read-only so
/// that the two cannot disagree.
#[derive(Debug, Clone)]
pub struct DesignPlant {
    /// Its mean wind speed \[m/s\].
    pub wind_speed: f64,
    /// Its rivulet velocity std \[rad/s\].
    pub sigma: f64,
    a: Mat<f64>,
    b: Vec<f64>,
    c_y: Mat<f64>,
    b_w: Mat<f64>,
    c_z: Mat<f64>,
    /// The same plant in the Hessenberg coordinates `Q` (made once, by `new`).
    reduced: ReducedPlant,
}

/// A plant in the orthogonal coordinates `Q` that make `Q^T A Q = H` upper
/// Hessenberg and `Q^T b = beta e1`: there the closed loop's plant block is
/// `H + beta e1 f^T`, still Hessenberg ([`crate::hessenberg`]).
#[derive(Debug, Clone)]
struct ReducedPlant {
    /// `H` (`n x n`, row by row).
    h: Vec<f64>,
    /// `beta`.
    beta: f64,
    /// `C_y Q` (`p x n`, row by row).
    c: Vec<f64>,
}

impl ReducedPlant {
    /// [`hessenberg::reduce`] of `[[0, 0], [b, A]]`, with `[0, C_y]` carried.
    fn new(a: &Mat<f64>, b: &[f64], c_y: &Mat<f64>) -> Self {
        let (n, p) = (a.nrows(), c_y.nrows());
        let m = n + 1;
        let mut aug = vec![0.0; m * m];
        let mut c = vec![0.0; p * m];
        for i in 0..n {
            aug[(i + 1) * m] = b[i];
            for j in 0..n {
                aug[(i + 1) * m + j + 1] = a[(i, j)];
            }
        }
        for s in 0..p {
            for j in 0..n {
                c[s * m + j + 1] = c_y[(s, j)];
            }
        }
        hessenberg::reduce(&mut aug, m, &mut c, p);
        Self {
            h: (0..n * n)
                .map(|ij| aug[(ij / n + 1) * m + ij % n + 1])
                .collect(),
            beta: aug[m],
            c: (0..p * n).map(|sj| c[(sj / n) * m + sj % n + 1]).collect(),
        }
    }
}

impl DesignPlant {
    /// The plant `s' = A s + b f + B_w w`, `y = C_y s`, `z = C_z s` at
    /// (`wind_speed`, `sigma`).
    pub fn new(
        wind_speed: f64,
        sigma: f64,
        a: Mat<f64>,
        b: Vec<f64>,
        c_y: Mat<f64>,
        b_w: Mat<f64>,
        c_z: Mat<f64>,
    ) -> Self {
        let reduced = ReducedPlant::new(&a, &b, &c_y);
        Self {
            wind_speed,
            sigma,
            a,
            b,
            c_y,
            b_w,
            c_z,
            reduced,
        }
    }

    /// `A` of the reduced model.
    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }

    /// `b`, the actuator's input (a column).
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// `C_y`, the sensors.
    pub fn c_y(&self) -> &Mat<f64> {
        &self.c_y
    }

    /// `B_w`, the modal wind forces.
    pub fn b_w(&self) -> &Mat<f64> {
        &self.b_w
    }

    /// `C_z`, the RMS displacement along the cable.
    pub fn c_z(&self) -> &Mat<f64> {
        &self.c_z
    }

    fn dim(&self) -> usize {
        self.a.nrows()
    }
}

/// An orthonormal basis of `cols` in the inner product `dot` (Gram-Schmidt
/// twice); a column whose remainder is below `1e-10` of the largest
/// column's norm is dropped.
fn orthonormal(cols: Vec<Vec<f64>>, dot: impl Fn(&[f64], &[f64]) -> f64) -> Vec<Vec<f64>> {
    let scale = cols.iter().map(|c| dot(c, c).sqrt()).fold(0.0, f64::max);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for mut v in cols {
        for _ in 0..2 {
            for q in &basis {
                let c = dot(q, &v);
                v.iter_mut().zip(q).for_each(|(vi, qi)| *vi -= c * qi);
            }
        }
        let nrm = dot(&v, &v).sqrt();
        if nrm.is_finite() && nrm > 1e-10 * scale && nrm > 0.0 {
            v.iter_mut().for_each(|x| *x /= nrm);
            basis.push(v);
        }
    }
    basis
}

/// The Ritz basis of the cable: modes `1..=modes` and the static deflection
/// under a unit force at `actuator`, `M0`-orthonormal.
fn cable_basis(model: &CableRivuletModel, modes: usize, actuator: &CablePoint) -> Vec<Vec<f64>> {
    let cable = model.cable();
    let mut raw: Vec<Vec<f64>> = (1..=modes).map(|n| cable.mode_shape(n)).collect();
    let mut stat = vec![0.0; cable.free_nodes()];
    actuator.spread(1.0, &mut stat);
    cable.stiffness.factor().solve_in_place(&mut stat);
    raw.push(stat);
    let m_dot = |x: &[f64], y: &[f64]| {
        let mut my = vec![0.0; y.len()];
        cable.mass.mul(y, &mut my);
        x.iter().zip(&my).map(|(a, b)| a * b).sum()
    };
    orthonormal(raw, m_dot)
}

/// The reduced design model of `model` at rivulet `sigma`, with
/// `modes` cable modes, for `sensors`.
///
/// # Errors
/// A linearisation's, a sensor off the cable.
pub fn design_plant(
    model: &CableRivuletModel,
    sigma: f64,
    modes: usize,
    sensors: &[SensorParams],
) -> Result<DesignPlant, RwivError> {
    let lin = linearize_at_sigma(model, &[], sigma)?;
    let layout = lin.layout;
    let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
    let actuator = model.actuator_point()?;
    let phi = cable_basis(model, modes, &actuator);
    let mc = phi.len();
    // Mr_bar Phi: the rivulet patterns the cable drives.
    let driven: Vec<Vec<f64>> = phi
        .iter()
        .map(|p| {
            (0..ne)
                .map(|e| (0..nu).map(|j| lin.rivulet_coupling[(e, j)] * p[j]).sum())
                .collect()
        })
        .collect();
    let psi = orthonormal(driven, |x, y| x.iter().zip(y).map(|(a, b)| a * b).sum());
    let mr = psi.len();
    let nq = mc + mr;
    // T: (nu + ne) x nq.
    let t = Mat::<f64>::from_fn(nu + ne, nq, |i, j| match (i < nu, j < mc) {
        (true, true) => phi[j][i],
        (false, false) => psi[j - mc][i - nu],
        _ => 0.0,
    });
    let tt = t.transpose();
    let mr_ = tt * &lin.m * &t;
    let cr = tt * &lin.c * &t;
    let kr = tt * &lin.k * &t;
    let minv = mr_.partial_piv_lu().inverse();
    let mk = &minv * &kr;
    let mc_ = &minv * &cr;
    let n = 2 * nq;
    let a = Mat::<f64>::from_fn(n, n, |i, j| match (i < nq, j < nq) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - nq == i)),
        (false, true) => -mk[(i - nq, j)],
        (false, false) => -mc_[(i - nq, j - nq)],
    });
    // The actuator's generalised force Phi^T e_a, and the modal forces.
    let mut ea = vec![0.0; nu];
    actuator.spread(1.0, &mut ea);
    let fa: Vec<f64> = (0..nq)
        .map(|j| {
            if j < mc {
                phi[j].iter().zip(&ea).map(|(p, e)| p * e).sum()
            } else {
                0.0
            }
        })
        .collect();
    let b: Vec<f64> = (0..n)
        .map(|i| {
            if i < nq {
                0.0
            } else {
                (0..nq).map(|j| minv[(i - nq, j)] * fa[j]).sum()
            }
        })
        .collect();
    let b_w = Mat::<f64>::from_fn(n, mc, |i, j| if i < nq { 0.0 } else { minv[(i - nq, j)] });
    let p = model.params();
    let zscale = 1.0 / (p.cable.mass_per_length * p.cable.length).sqrt();
    let c_z = Mat::<f64>::from_fn(mc, n, |i, j| if i == j { zscale } else { 0.0 });
    let mut c_y = Mat::<f64>::zeros(sensors.len(), n);
    for (r, s) in sensors.iter().enumerate() {
        let point = model.cable().locate(s.position_m, false)?;
        let off = match s.quantity {
            Quantity::Displacement => 0,
            _ => nq,
        };
        for j in 0..mc {
            c_y[(r, off + j)] = point.interpolate(&phi[j]);
        }
    }
    Ok(DesignPlant::new(
        model.wind_speed(),
        sigma,
        a,
        b,
        c_y,
        b_w,
        c_z,
    ))
}

/// The reduced plants of the grid, wind speeds outer, sigmas inner (in
/// parallel over the wind speeds).
///
/// # Errors
/// A wind speed outside the tables; a linearisation's.
pub fn design_plants(
    model: &CableRivuletModel,
    opts: &TuneOptions,
) -> Result<Vec<DesignPlant>, RwivError> {
    let sensors = opts.sensors_for(model);
    let per_wind: Vec<Result<Vec<DesignPlant>, RwivError>> = opts
        .wind_speeds
        .par_iter()
        .map(|&u| {
            let m = model.at_wind_speed(u)?;
            opts.sigmas
                .iter()
                .map(|&s| design_plant(&m, s, opts.modes, &sensors))
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for r in per_wind {
        out.extend(r?);
    }
    Ok(out)
}

/// The controller's matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// `K = [[D_k, C_k], [B_k, A_k]]`, `(1 + n_k) x (p + n_k)`.
    pub k: Mat<f64>,
    /// `n_k`.
    pub order: usize,
    /// `p`.
    pub sensors: usize,
}

impl Gains {
    /// The controller as parameters (its sensors, actuator, limit and lag).
    pub fn to_params(
        &self,
        sensors: Vec<SensorParams>,
        actuator_position_m: f64,
        force_limit_n: Option<f64>,
        time_constant_s: Option<f64>,
    ) -> FixedOrderParams {
        let (nk, p) = (self.order, self.sensors);
        let k = &self.k;
        FixedOrderParams {
            a: (0..nk)
                .map(|i| (0..nk).map(|j| k[(1 + i, p + j)]).collect())
                .collect(),
            b: (0..nk)
                .map(|i| (0..p).map(|j| k[(1 + i, j)]).collect())
                .collect(),
            c: vec![(0..nk).map(|j| k[(0, p + j)]).collect()],
            d: vec![(0..p).map(|j| k[(0, j)]).collect()],
            sensors,
            actuator_position_m,
            force_limit_n,
            time_constant_s,
        }
    }
}

/// The map between the optimiser's scaled parameters and `K`: `K_rs =
/// su_r x_rs sy_s` (`su_0` the force scale, `sy_s` one over a sensor's
/// typical reading; 1 on the controller's states).
#[derive(Debug, Clone)]
pub struct Scaling {
    su: Vec<f64>,
    sy: Vec<f64>,
}

impl Scaling {
    /// The scales for `sensors` on `model` with the force scale `force`.
    pub fn new(
        model: &CableRivuletModel,
        sensors: &[SensorParams],
        order: usize,
        force: f64,
    ) -> Self {
        let w1 = model.cable().circular_frequency(1);
        let mut su = vec![1.0; 1 + order];
        su[0] = force;
        let mut sy: Vec<f64> = sensors
            .iter()
            .map(|s| match s.quantity {
                Quantity::Displacement => 1.0 / 0.1,
                _ => 1.0 / (0.1 * w1),
            })
            .collect();
        sy.extend(std::iter::repeat_n(1.0, order));
        Scaling { su, sy }
    }

    /// Parameters.
    pub fn len(&self) -> usize {
        self.su.len() * self.sy.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `K` of the parameters `x`.
    pub fn gains(&self, x: &[f64]) -> Gains {
        let (r, c) = (self.su.len(), self.sy.len());
        Gains {
            k: Mat::from_fn(r, c, |i, j| self.su[i] * x[i * c + j] * self.sy[j]),
            order: r - 1,
            sensors: c - (r - 1),
        }
    }

    /// The parameters of `K`.
    pub fn params(&self, g: &Gains) -> Vec<f64> {
        let (r, c) = (self.su.len(), self.sy.len());
        (0..r * c)
            .map(|ij| g.k[(ij / c, ij % c)] / (self.su[ij / c] * self.sy[ij % c]))
            .collect()
    }

    /// The gradient in the parameters of a gradient in `K`.
    fn chain(&self, gk: &Mat<f64>) -> Vec<f64> {
        let (r, c) = (self.su.len(), self.sy.len());
        (0..r * c)
            .map(|ij| gk[(ij / c, ij % c)] * self.su[ij / c] * self.sy[ij % c])
            .collect()
    }
}

/// The controller's force as a row over the closed loop's states:
/// `f = [D_k C_y, C_k] [s; x_k]`.
fn force_row(plant: &DesignPlant, g: &Gains) -> Vec<f64> {
    let (n, nk, p) = (plant.dim(), g.order, g.sensors);
    let k = &g.k;
    (0..n + nk)
        .map(|j| {
            if j < n {
                (0..p).map(|s| k[(0, s)] * plant.c_y[(s, j)]).sum()
            } else {
                k[(0, p + j - n)]
            }
        })
        .collect()
}

/// The closed loop `A_bar + B_bar K C_bar` of `plant` with `g`.
pub fn closed_loop(plant: &DesignPlant, g: &Gains) -> Mat<f64> {
    let (n, nk, p) = (plant.dim(), g.order, g.sensors);
    let k = &g.k;
    let f = force_row(plant, g);
    Mat::from_fn(n + nk, n + nk, |i, j| match (i < n, j < n) {
        (true, true) => plant.a[(i, j)] + plant.b[i] * f[j],
        (true, false) => plant.b[i] * f[j],
        (false, true) => (0..p).map(|s| k[(1 + i - n, s)] * plant.c_y[(s, j)]).sum(),
        (false, false) => k[(1 + i - n, p + j - n)],
    })
}

/// `B_bar^T X` for `X` with `n + n_k` rows.
fn bbar_t(plant: &DesignPlant, x: &Mat<f64>, nk: usize) -> Mat<f64> {
    let n = plant.dim();
    Mat::from_fn(1 + nk, x.ncols(), |r, j| {
        if r == 0 {
            (0..n).map(|i| plant.b[i] * x[(i, j)]).sum()
        } else {
            x[(n + r - 1, j)]
        }
    })
}

/// `X C_bar^T` for `X` with `n + n_k` columns.
fn times_cbar_t(plant: &DesignPlant, x: &Mat<f64>, p: usize, nk: usize) -> Mat<f64> {
    let n = plant.dim();
    Mat::from_fn(x.nrows(), p + nk, |i, s| {
        if s < p {
            (0..n).map(|j| x[(i, j)] * plant.c_y[(s, j)]).sum()
        } else {
            x[(i, n + s - p)]
        }
    })
}

/// The spectral abscissa of one closed loop and its gradient in `K` (of the
/// rightmost eigenvalue; `None` when the decomposition fails).
pub fn abscissa_and_gradient(plant: &DesignPlant, g: &Gains) -> Option<(f64, Mat<f64>)> {
    let a = closed_loop(plant, g);
    let dim = a.nrows();
    let evd = Eigen::new_from_real(a.as_ref()).ok()?;
    let v = evd.U().to_owned();
    let s = evd.S().column_vector();
    let (jmax, lam) = (0..dim)
        .map(|j| (j, s[j]))
        .max_by(|x, y| x.1.re.total_cmp(&y.1.re).then(y.1.im.total_cmp(&x.1.im)))?;
    let vinv = v.partial_piv_lu().inverse();
    // u^H = row jmax of V^-1 (u^H v = 1).
    let (n, nk, p) = (plant.dim(), g.order, g.sensors);
    let uh: Vec<Complex64> = (0..dim).map(|i| vinv[(jmax, i)]).collect();
    let vj: Vec<Complex64> = (0..dim).map(|i| v[(i, jmax)]).collect();
    let ub: Vec<Complex64> = (0..=nk)
        .map(|r| {
            if r == 0 {
                (0..n).map(|i| uh[i] * plant.b[i]).sum()
            } else {
                uh[n + r - 1]
            }
        })
        .collect();
    let cv: Vec<Complex64> = (0..p + nk)
        .map(|s| {
            if s < p {
                (0..n).map(|j| vj[j] * plant.c_y[(s, j)]).sum()
            } else {
                vj[n + s - p]
            }
        })
        .collect();
    let grad = Mat::from_fn(1 + nk, p + nk, |r, s| (ub[r] * cv[s]).re);
    lam.re.is_finite().then_some((lam.re, grad))
}

/// The eigenvalues of one closed loop, from the plant's Hessenberg form
/// (`None` when they fail).
///
/// The closed loop is built in the plant's Hessenberg coordinates, the
/// controller's states first: `[[A_k, B_k C~], [beta e1 C_k, H + beta e1 D
/// C~]]` is Hessenberg but for a band `n_k` wide, which
/// [`hessenberg::reduce`] chases out in `O(n_k n^2)` before the QR
/// iteration. The same spectrum as faer's of [`closed_loop`], to round-off.
pub fn closed_loop_eigenvalues(plant: &DesignPlant, g: &Gains) -> Option<Vec<Complex64>> {
    let r = &plant.reduced;
    let (n, nk, p) = (plant.dim(), g.order, g.sensors);
    let k = &g.k;
    let dim = n + nk;
    let kc = |row: usize, j: usize| -> f64 { (0..p).map(|s| k[(row, s)] * r.c[s * n + j]).sum() };
    let mut a = vec![0.0; dim * dim];
    for i in 0..nk {
        for c in 0..nk {
            a[i * dim + c] = k[(1 + i, p + c)];
        }
        for j in 0..n {
            a[i * dim + nk + j] = kc(1 + i, j);
        }
    }
    for c in 0..nk {
        a[nk * dim + c] = r.beta * k[(0, p + c)];
    }
    for i in 0..n {
        let row = &mut a[(nk + i) * dim + nk..(nk + i + 1) * dim];
        row.copy_from_slice(&r.h[i * n..(i + 1) * n]);
    }
    for j in 0..n {
        a[nk * dim + nk + j] += r.beta * kc(0, j);
    }
    hessenberg::reduce(&mut a, dim, &mut [], 0);
    hessenberg::eigenvalues(&mut a, dim)
}

/// The spectral abscissa of one closed loop (eigenvalues only, by
/// [`closed_loop_eigenvalues`]; where its QR iteration does not converge,
/// faer's eigenvalues of [`closed_loop`] decide; `+inf` when they fail too).
pub fn abscissa(plant: &DesignPlant, g: &Gains) -> f64 {
    let largest = |ev: &[Complex64]| ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    match closed_loop_eigenvalues(plant, g) {
        Some(ev) => largest(&ev),
        None => closed_loop(plant, g)
            .eigenvalues()
            .ok()
            .filter(|ev: &Vec<Complex64>| ev.iter().all(|z| z.re.is_finite()))
            .map_or(f64::INFINITY, |ev| largest(&ev)),
    }
}

/// `A X + X A^T + W = 0` for a stable `A`, by the matrix sign function
/// (Roberts 1980; Frobenius-norm scaling, Higham 1986): `A_0 = A`, `W_0 =
/// W`, `A_{k+1} = (c A_k + A_k^-1 / c) / 2`, `W_{k+1} = (c W_k + A_k^-1 W_k
/// A_k^-T / c) / 2`; then `X = W_inf / 2`. `None` when it does not converge
/// (an unstable or singular `A`).
pub fn lyapunov(a: &Mat<f64>, w: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut ak = a.clone();
    let mut wk = w.clone();
    for _ in 0..60 {
        let inv = ak.partial_piv_lu().inverse();
        let (na, ni) = (ak.norm_l2(), inv.norm_l2());
        if !(na.is_finite() && ni.is_finite()) || ni == 0.0 {
            return None;
        }
        let c = (ni / na).sqrt();
        let next = (&ak * c + &inv * (1.0 / c)) * 0.5;
        wk = (&wk * c + &inv * &wk * inv.transpose() * (1.0 / c)) * 0.5;
        let change = (&next - &ak).norm_l2() / next.norm_l2();
        ak = next;
        if change < 1e-13 {
            // Converged: A_k = sign(A) = -I for a stable A.
            let off = (&ak + Mat::<f64>::identity(n, n)).norm_l2();
            return (off < 1e-8 * (n as f64).sqrt()).then(|| wk * 0.5);
        }
    }
    None
}

/// `A X + X A^T + W = 0` from the eigen-decomposition `A = V diag(lam) V^-1`:
/// `X = V Xt V^T`, `Xt_ij = -(V^-1 W V^-T)_ij / (lam_i + lam_j)` (the
/// eigenvector form of Bartels-Stewart; `v` and `vinv` may be swapped and
/// transposed for `A^T`). `None` when the residual is above `1e-9` of the
/// terms (ill-conditioned eigenvectors): the caller then takes
/// [`lyapunov`].
fn lyapunov_modal(
    a: &Mat<f64>,
    v: &Mat<Complex64>,
    vinv: &Mat<Complex64>,
    lam: &[Complex64],
    w: &Mat<f64>,
) -> Option<Mat<f64>> {
    let n = a.nrows();
    let wc = Mat::<Complex64>::from_fn(n, n, |i, j| Complex64::new(w[(i, j)], 0.0));
    let wt = vinv * &wc * vinv.transpose();
    let xt = Mat::<Complex64>::from_fn(n, n, |i, j| -wt[(i, j)] / (lam[i] + lam[j]));
    let xc = v * &xt * v.transpose();
    let x = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (xc[(i, j)].re + xc[(j, i)].re));
    let r = a * &x + &x * a.transpose() + w;
    let scale = a.norm_l2() * x.norm_l2() + w.norm_l2();
    (r.norm_l2() <= 1e-9 * scale && scale.is_finite()).then_some(x)
}

/// One closed loop's H2 terms: `J_z` (displacement), `J_f` (force, without
/// `rho^2`) and the gradient of `J_z + rho^2 J_f` in `K`; `None` when the
/// loop's spectral abscissa is above `barrier` (or not below 0).
pub fn h2_and_gradient(
    plant: &DesignPlant,
    g: &Gains,
    rho: f64,
    barrier: f64,
) -> Option<(f64, f64, Mat<f64>)> {
    let (n, nk, p) = (plant.dim(), g.order, g.sensors);
    let a = closed_loop(plant, g);
    let dim = n + nk;
    let evd = Eigen::new_from_real(a.as_ref()).ok()?;
    let lam: Vec<Complex64> = (0..dim).map(|j| evd.S().column_vector()[j]).collect();
    let alpha = lam.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if !(alpha < 0.0 && alpha <= barrier) {
        return None;
    }
    let v = evd.U().to_owned();
    let vinv = v.partial_piv_lu().inverse();
    let nw = plant.b_w.ncols();
    let bw = Mat::<f64>::from_fn(dim, nw, |i, j| if i < n { plant.b_w[(i, j)] } else { 0.0 });
    let nz = plant.c_z.nrows();
    // C_cl: the displacement rows, then rho f.
    let f = force_row(plant, g);
    let ccl = Mat::<f64>::from_fn(nz + 1, dim, |i, j| match (i < nz, j < n) {
        (true, true) => plant.c_z[(i, j)],
        (true, false) => 0.0,
        (false, _) => rho * f[j],
    });
    let wp = &bw * bw.transpose();
    let wq = ccl.transpose() * &ccl;
    let at = a.transpose().to_owned();
    // A^T = V^-T diag(lam) V^T.
    let (vt, vinvt) = (vinv.transpose().to_owned(), v.transpose().to_owned());
    let pm = lyapunov_modal(&a, &v, &vinv, &lam, &wp).or_else(|| lyapunov(&a, &wp))?;
    let qm = lyapunov_modal(&at, &vt, &vinvt, &lam, &wq).or_else(|| lyapunov(&at, &wq))?;
    let cpc = &ccl * &pm * ccl.transpose();
    let jz: f64 = (0..nz).map(|i| cpc[(i, i)]).sum();
    let jf = cpc[(nz, nz)] / (rho * rho);
    // 2 B_bar^T Q P C_bar^T + 2 D_bar^T C_cl P C_bar^T.
    let qp = &qm * &pm;
    let mut grad = times_cbar_t(plant, &bbar_t(plant, &qp, nk), p, nk) * 2.0;
    let crow = Mat::<f64>::from_fn(1, dim, |_, j| ccl[(nz, j)]);
    let fp = times_cbar_t(plant, &(&crow * &pm), p, nk);
    for s in 0..p + nk {
        grad[(0, s)] += 2.0 * rho * fp[(0, s)];
    }
    (jz.is_finite() && jf.is_finite()).then_some((jz, jf, grad))
}

/// The worst-case spectral abscissa over `plants`, its gradient in the
/// parameters, and the worst plant's index: the eigenvalues of every
/// closed loop, then the eigenvectors of the worst one only (the gradient of
/// a maximum is its active piece's).
pub fn worst_abscissa(
    plants: &[DesignPlant],
    scaling: &Scaling,
    x: &[f64],
) -> (f64, Vec<f64>, usize) {
    let g = scaling.gains(x);
    let each: Vec<f64> = plants.par_iter().map(|p| abscissa(p, &g)).collect();
    let (worst, value) = each
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::INFINITY));
    if !value.is_finite() {
        return (f64::INFINITY, vec![0.0; x.len()], worst);
    }
    match abscissa_and_gradient(&plants[worst], &g) {
        Some((a, gk)) => (a, scaling.chain(&gk), worst),
        None => (f64::INFINITY, vec![0.0; x.len()], worst),
    }
}

/// The H2 objective over `plants` (the mean of `J_z + rho^2 J_f`), its
/// gradient in the parameters; `+inf` where some plant's abscissa is above
/// `barrier`.
pub fn mean_h2(
    plants: &[DesignPlant],
    scaling: &Scaling,
    x: &[f64],
    rho: f64,
    barrier: f64,
) -> (f64, Vec<f64>) {
    let g = scaling.gains(x);
    let each: Vec<Option<(f64, f64, Mat<f64>)>> = plants
        .par_iter()
        .map(|p| h2_and_gradient(p, &g, rho, barrier))
        .collect();
    let (r, c) = (g.k.nrows(), g.k.ncols());
    let mut sum = 0.0;
    let mut gsum = Mat::<f64>::zeros(r, c);
    for e in each {
        let Some((jz, jf, gr)) = e else {
            return (f64::INFINITY, vec![0.0; x.len()]);
        };
        sum += jz + rho * rho * jf;
        gsum += gr;
    }
    let np = plants.len() as f64;
    (sum / np, scaling.chain(&(gsum * (1.0 / np))))
}

/// Where a tuning run is, for a progress report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneProgress {
    /// The start (from 0) and how many there are.
    pub start: usize,
    pub starts: usize,
    /// 1: the spectral abscissa; 2: the H2 norm; 3: the check on the full plants.
    pub stage: u8,
    /// The stage's iteration.
    pub iteration: usize,
    /// The stage's objective (the abscissa \[1/s\], or the mean H2 norm
    /// squared relative to the stage's start).
    pub objective: f64,
    /// The worst plant's wind speed \[m/s\] and sigma \[rad/s\].
    /// NaN when this iteration did not evaluate it (stage 2 does every 10th).
    pub worst: (f64, f64),
    /// The worst-case abscissa on the design model \[1/s\] (stage 2, on the
    /// iterations without a worst plant: the barrier it keeps below).
    pub margin: f64,
}

/// One start's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartReport {
    /// Where it started: `damper`, `zero` or `random <k>`.
    pub label: String,
    /// The worst-case abscissa after stage 1 \[1/s\] (design model).
    pub stage1_abscissa_per_s: f64,
    /// The mean H2 objective after stage 2 (`null` when stage 1 did not
    /// reach stability).
    pub stage2_objective: Option<f64>,
    /// The worst-case abscissa after stage 2 \[1/s\].
    pub final_abscissa_per_s: f64,
    /// Iterations and objective evaluations of both stages.
    pub iterations: usize,
    pub evaluations: usize,
    /// Why each stage stopped.
    pub stops: Vec<Stop>,
}

/// The closed loop of the controller on the full plants of a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridCheck {
    /// The grid.
    pub wind_speeds_mps: Vec<f64>,
    pub sigmas_rad_s: Vec<f64>,
    /// The largest real part of the movable closed-loop eigenvalues
    /// \[1/s\], `[wind][sigma]` (eigenvalues at `Re = 0` to round-off that
    /// the open loop has too, the undamped rivulet patterns no force on the
    /// cable moves, are counted apart).
    pub max_real_part_per_s: Vec<Vec<f64>>,
    /// Its maximum and where.
    pub worst_per_s: f64,
    pub worst_at: [f64; 2],
    /// The fixed neutral eigenvalues found (all plants).
    pub neutral_fixed_modes: usize,
    /// Every plant stable (movable eigenvalues `Re < 0`).
    pub stable: bool,
    /// Every plant with `Re <= -margin`.
    pub margin_met: bool,
}

/// `|Re lambda|` below which a closed-loop eigenvalue is neutral \[1/s\].
pub const NEUTRAL_TOLERANCE: f64 = 1e-8;

/// The movable largest real part of one full closed loop and its fixed
/// neutral eigenvalues (those at `|Re| <= NEUTRAL_TOLERANCE` that the open
/// loop has within 1e-6 |lambda|).
///
/// # Errors
/// A linearisation or eigenvalue failure.
pub fn full_plant_check(
    model: &CableRivuletModel,
    sigma: f64,
    controller: &FixedOrderController,
) -> Result<(f64, usize), RwivError> {
    let plant = linearize_at_sigma(model, &[], sigma)?;
    let a = feedback(&plant, std::slice::from_ref(controller.block()))?;
    let ev: Vec<Complex64> = a
        .eigenvalues()
        .map_err(|_| crate::error::ModalError::NoConvergence { n: a.nrows() })?;
    let neutral: Vec<Complex64> = ev
        .iter()
        .copied()
        .filter(|z| z.re.abs() <= NEUTRAL_TOLERANCE)
        .collect();
    let mut fixed = 0;
    if !neutral.is_empty() {
        let open: Vec<Complex64> = plant
            .a
            .eigenvalues()
            .map_err(|_| crate::error::ModalError::NoConvergence { n: plant.a.nrows() })?;
        fixed = neutral
            .iter()
            .filter(|z| {
                open.iter()
                    .any(|o| (*o - **z).norm() <= 1e-6 * z.norm().max(1.0))
            })
            .count();
    }
    let movable = ev
        .iter()
        .filter(|z| !(z.re.abs() <= NEUTRAL_TOLERANCE && fixed > 0 && neutral.contains(z)))
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    // A neutral eigenvalue the open loop does not have is the controller's.
    let unfixed = neutral.len() - fixed;
    let movable = if unfixed > 0 {
        movable.max(0.0)
    } else {
        movable
    };
    Ok((movable, fixed))
}

/// The check of `controller` on the full plants of the grid (in parallel
/// over the wind speeds).
///
/// # Errors
/// As [`full_plant_check`].
pub fn grid_check(
    model: &CableRivuletModel,
    params: &FixedOrderParams,
    wind_speeds: &[f64],
    sigmas: &[f64],
    margin: f64,
) -> Result<GridCheck, RwivError> {
    let rows: Vec<Result<Vec<(f64, usize)>, RwivError>> = wind_speeds
        .par_iter()
        .map(|&u| {
            let m = model.at_wind_speed(u)?;
            let c = FixedOrderController::on(&m, params)?;
            sigmas
                .iter()
                .map(|&s| full_plant_check(&m, s, &c))
                .collect()
        })
        .collect();
    let mut table = Vec::new();
    let mut neutral = 0;
    let (mut worst, mut at) = (f64::NEG_INFINITY, [0.0, 0.0]);
    for (i, r) in rows.into_iter().enumerate() {
        let r = r?;
        let mut row = Vec::new();
        for (j, (re, fixed)) in r.into_iter().enumerate() {
            neutral += fixed;
            if re > worst {
                worst = re;
                at = [wind_speeds[i], sigmas[j]];
            }
            row.push(re);
        }
        table.push(row);
    }
    Ok(GridCheck {
        wind_speeds_mps: wind_speeds.to_vec(),
        sigmas_rad_s: sigmas.to_vec(),
        max_real_part_per_s: table,
        worst_per_s: worst,
        worst_at: at,
        neutral_fixed_modes: neutral,
        stable: worst < 0.0,
        margin_met: worst <= -margin,
    })
}

/// A grid twice as fine: each interval halved. A midpoint is rounded to 13
/// significant digits, so that 0.05 and 0.1 give 0.075, not
/// 0.07500000000000001, in what the check reports.
pub fn refine(grid: &[f64]) -> Vec<f64> {
    let mid = |a: f64, b: f64| -> f64 {
        let m = 0.5 * (a + b);
        format!("{m:.12e}").parse().unwrap_or(m)
    };
    let mut out = Vec::with_capacity(2 * grid.len());
    for w in grid.windows(2) {
        out.push(w[0]);
        out.push(mid(w[0], w[1]));
    }
    out.extend(grid.last());
    out
}

/// What `rwiv tune` writes: the controller, the plant set, what it
/// achieved, how it was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunedController {
    /// `"rwiv fixed-order controller"`.
    pub kind: String,
    /// The controller (its matrices, sensors, actuator, limit and lag).
    pub controller: FixedOrderParams,
    /// The plant set it was tuned on.
    pub plant_set: PlantSet,
    /// The achieved margins and norms.
    pub achieved: Achieved,
    /// Each start's outcome, and the one chosen.
    pub starts: Vec<StartReport>,
    pub chosen_start: usize,
}

/// The plant set of a tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantSet {
    pub wind_speeds_mps: Vec<f64>,
    pub sigmas_rad_s: Vec<f64>,
    /// `N` of the full plants.
    pub elements: usize,
    /// The design model: cable modes (plus the static correction) and states.
    pub design_modes: usize,
    pub design_states: usize,
    /// The required margin \[1/s\] and the force weight `rho` \[m/N\].
    pub margin_per_s: f64,
    pub force_weight_m_per_n: f64,
}

/// What the chosen controller achieves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Achieved {
    /// The worst-case abscissa on the design models \[1/s\] and where.
    pub design_abscissa_per_s: f64,
    pub design_worst_at: [f64; 2],
    /// The root of the mean squared H2 norm to the RMS displacement \[m
    /// per unit modal force density\], and of the force's \[N per unit\].
    pub h2_displacement: Option<f64>,
    pub h2_force: Option<f64>,
    /// The full plants of the tuning grid.
    pub full_plants: GridCheck,
    /// The full plants of the grid twice as fine.
    pub finer_grid: GridCheck,
}

/// Tunes a fixed-order controller for `model`'s cable over the plant set
/// of `opts` (the model's own wind speed is not used), reporting progress
/// to `progress` (which returns `false` to stop: the best so far is kept).
///
/// # Errors
/// An option out of range ([`ParamError`]), a wind speed outside the
/// tables, a linearisation's or a check's failure.
pub fn tune(
    model: &CableRivuletModel,
    opts: &TuneOptions,
    progress: &mut dyn FnMut(&TuneProgress) -> bool,
) -> Result<TunedController, RwivError> {
    opts.validate(model)?;
    let sensors = opts.sensors_for(model);
    let plants = design_plants(model, opts)?;
    let scaling = Scaling::new(model, &sensors, opts.order, opts.force_limit_n);
    let rho = opts.rho();
    let starts = starting_points(model, opts, &sensors, &scaling);
    let mut reports = Vec::new();
    let mut results: Vec<(Vec<f64>, f64, Option<f64>)> = Vec::new();
    let mut stopped = false;
    let nstarts = starts.len();
    for (si, (label, x0)) in starts.into_iter().enumerate() {
        if stopped {
            break;
        }
        // The worst plant of the last evaluation, for the progress report.
        let worst_at = std::cell::Cell::new(0usize);
        let at = |i: usize| (plants[i].wind_speed, plants[i].sigma);
        let mut obj1 = |x: &[f64]| {
            let (a, g, w) = worst_abscissa(&plants, &scaling, x);
            worst_at.set(w);
            (a, g)
        };
        let o1 = MinimizeOptions {
            max_iterations: opts.max_iterations,
            target: -1.25 * opts.margin,
            ..MinimizeOptions::default()
        };
        let mut on1 = |it: &crate::optimize::Iteration| {
            let ok = progress(&TuneProgress {
                start: si,
                starts: nstarts,
                stage: 1,
                iteration: it.iteration,
                objective: it.f,
                worst: at(worst_at.get()),
                margin: it.f,
            });
            stopped |= !ok;
            ok
        };
        let m1 = minimize(&mut obj1, &x0, &o1, &mut on1);
        let alpha1 = m1.f;
        let mut report = StartReport {
            label,
            stage1_abscissa_per_s: alpha1,
            stage2_objective: None,
            final_abscissa_per_s: alpha1,
            iterations: m1.iterations,
            evaluations: m1.evaluations,
            stops: vec![m1.stop],
        };
        let mut x = m1.x;
        let mut h2 = None;
        if alpha1 < 0.0 && !stopped {
            let barrier = if alpha1 <= -opts.margin {
                -opts.margin
            } else {
                0.5 * alpha1
            };
            let (f0, _) = mean_h2(&plants, &scaling, &x, rho, barrier);
            if f0.is_finite() && f0 > 0.0 {
                let mut obj2 = |x: &[f64]| {
                    let (f, g) = mean_h2(&plants, &scaling, x, rho, barrier);
                    (f / f0, g.into_iter().map(|v| v / f0).collect())
                };
                // The stage-2 report names the plant nearest its barrier.
                let near = |x: &[f64]| worst_abscissa(&plants, &scaling, x);
                let o2 = MinimizeOptions {
                    max_iterations: opts.max_iterations,
                    relative_decrease: 1e-7,
                    sampling_iterations: 0,
                    ..MinimizeOptions::default()
                };
                let mut on2 = |it: &crate::optimize::Iteration| {
                    // Every 10th iteration: the abscissa costs an evaluation.
                    let (margin, w) = if it.iteration % 10 == 1 {
                        let (a, _, w) = near(it.x);
                        (a, at(w))
                    } else {
                        (barrier, (f64::NAN, f64::NAN))
                    };
                    let ok = progress(&TuneProgress {
                        start: si,
                        starts: nstarts,
                        stage: 2,
                        iteration: it.iteration,
                        objective: it.f,
                        worst: w,
                        margin,
                    });
                    stopped |= !ok;
                    ok
                };
                let m2 = minimize(&mut obj2, &x, &o2, &mut on2);
                report.iterations += m2.iterations;
                report.evaluations += m2.evaluations;
                report.stops.push(m2.stop);
                x = m2.x;
                h2 = Some(m2.f * f0);
                report.stage2_objective = h2;
            }
            report.final_abscissa_per_s = worst_abscissa(&plants, &scaling, &x).0;
        }
        results.push((x, report.final_abscissa_per_s, h2));
        reports.push(report);
    }
    // The best: the lowest H2 among those that met the margin; else the
    // lowest abscissa.
    let met = |r: &(Vec<f64>, f64, Option<f64>)| r.1 <= -opts.margin && r.2.is_some();
    let chosen = if results.iter().any(met) {
        (0..results.len())
            .filter(|&i| met(&results[i]))
            .min_by(|&i, &j| {
                results[i]
                    .2
                    .unwrap_or(f64::INFINITY)
                    .total_cmp(&results[j].2.unwrap_or(f64::INFINITY))
            })
    } else {
        (0..results.len()).min_by(|&i, &j| results[i].1.total_cmp(&results[j].1))
    }
    .unwrap_or(0);
    let x = results[chosen].0.clone();
    let gains = scaling.gains(&x);
    let p = model.params();
    let controller = gains.to_params(
        sensors,
        p.actuator_position_m(),
        Some(opts.force_limit_n),
        None,
    );
    let (design_abscissa, _, wi) = worst_abscissa(&plants, &scaling, &x);
    let (h2_displacement, h2_force) = match mean_h2(&plants, &scaling, &x, rho, f64::INFINITY) {
        (f, _) if f.is_finite() => {
            let g = &gains;
            let terms: Vec<(f64, f64)> = plants
                .par_iter()
                .filter_map(|pl| h2_and_gradient(pl, g, rho, f64::INFINITY).map(|(a, b, _)| (a, b)))
                .collect();
            let np = terms.len().max(1) as f64;
            (
                Some((terms.iter().map(|t| t.0).sum::<f64>() / np).sqrt()),
                Some((terms.iter().map(|t| t.1).sum::<f64>() / np).sqrt()),
            )
        }
        _ => (None, None),
    };
    progress(&TuneProgress {
        start: chosen,
        starts: nstarts,
        stage: 3,
        iteration: 0,
        objective: design_abscissa,
        worst: (plants[wi].wind_speed, plants[wi].sigma),
        margin: design_abscissa,
    });
    let full_plants = grid_check(
        model,
        &controller,
        &opts.wind_speeds,
        &opts.sigmas,
        opts.margin,
    )?;
    let finer_grid = grid_check(
        model,
        &controller,
        &refine(&opts.wind_speeds),
        &refine(&opts.sigmas),
        opts.margin,
    )?;
    Ok(TunedController {
        kind: "rwiv fixed-order controller".to_owned(),
        controller,
        plant_set: PlantSet {
            wind_speeds_mps: opts.wind_speeds.clone(),
            sigmas_rad_s: opts.sigmas.clone(),
            elements: p.cable.elements,
            design_modes: opts.modes,
            design_states: plants[0].dim(),
            margin_per_s: opts.margin,
            force_weight_m_per_n: rho,
        },
        achieved: Achieved {
            design_abscissa_per_s: design_abscissa,
            design_worst_at: [plants[wi].wind_speed, plants[wi].sigma],
            h2_displacement,
            h2_force,
            full_plants,
            finer_grid,
        },
        starts: reports,
        chosen_start: chosen,
    })
}

/// The starts: the optimal viscous damper as feedback of a velocity sensor
/// at the actuator (when there is one), zero, then random ones (seeded).
/// The project's LQG design (LQR and a Kalman observer on the full model,
/// the tuning sensors, the default weights), at `wind_speed` and `sigma`,
/// truncated to the order of `scaling`: a start of the search.
///
/// The observer-based controller is `e' = A_c e + L y`, `f = -k e` with
/// `A_c = A - b k - L C + L D k` (order `4N - 2`). It keeps the modes of
/// `A_c` that carry the most of its transfer function, `|c_i b_i| / |Re
/// lambda_i|` with `c_i = -k v_i` and `b_i = u_i^H L` (a conjugate pair
/// counts as two states and stays together), in real block form; states
/// left over (an odd order after pairs) are the `zero` start's. At an order
/// of `4N - 2` it is the LQG controller itself. `None` for order 0, and when
/// the design or the decomposition fails (the start is then left out).
pub fn lqg_start(
    model: &CableRivuletModel,
    sensors: &[SensorParams],
    scaling: &Scaling,
    wind_speed: f64,
    sigma: f64,
) -> Option<Gains> {
    use crate::params::{DesignMethod, Feedback, LinearModel};
    let order = scaling.su.len() - 1;
    if order == 0 || scaling.sy.len() != sensors.len() + order {
        return None;
    }
    let mut params = model.params().clone();
    let cp = &mut params.control;
    cp.design = DesignMethod::Lqr;
    cp.feedback = Feedback::Observer;
    cp.model = LinearModel::Full;
    cp.sensors = sensors.to_vec();
    cp.rivulet_velocity_std = sigma;
    cp.schedule.design_wind_speed_mps = None;
    let at = model
        .with_params(&params)
        .ok()?
        .at_wind_speed(wind_speed)
        .ok()?;
    let design = crate::control::design_controller(&at).ok()?;
    let kalman = design.kalman.as_ref()?;
    let (a, b, k) = (&design.state_space.a, &design.state_space.b, &design.gain);
    let (l, c, d) = (&kalman.gain, &kalman.output.c, &kalman.output.d);
    let (n, p) = (a.nrows(), sensors.len());
    // A_c = A - b k - L (C - D k).
    let ac = Mat::<f64>::from_fn(n, n, |i, j| {
        let lc: f64 = (0..p).map(|s| l[(i, s)] * (c[(s, j)] - d[s] * k[j])).sum();
        a[(i, j)] - b[i] * k[j] - lc
    });
    // Right and left eigenvectors, Psi^T Phi = I (the modal module's).
    let dec = crate::modal::decompose(ac.as_ref()).ok()?;
    let (v, u, lam) = (&dec.right, &dec.left, &dec.eigenvalues);
    let ci = |m: usize| -> Complex64 { -(0..n).map(|j| v[(j, m)] * k[j]).sum::<Complex64>() };
    let bi = |m: usize, s: usize| -> Complex64 { (0..n).map(|j| u[(j, m)] * l[(j, s)]).sum() };
    // One entry per real mode or conjugate pair (the one with Im > 0).
    let pair = |m: usize| lam[m].im.abs() > 1e-9 * lam[m].norm().max(1.0);
    let mut modes: Vec<(f64, usize, bool)> = (0..n)
        .filter(|&m| !pair(m) || lam[m].im > 0.0)
        .map(|m| {
            let gain = ci(m).norm() * (0..p).map(|s| bi(m, s).norm_sqr()).sum::<f64>().sqrt();
            (gain / lam[m].re.abs().max(1e-12), m, pair(m))
        })
        .filter(|t| t.0.is_finite())
        .collect();
    modes.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut g = Mat::<f64>::zeros(1 + order, p + order);
    let mut used = 0;
    for &(_, m, pair) in &modes {
        let size = if pair { 2 } else { 1 };
        if used + size > order {
            continue;
        }
        let lr = lam[m];
        // A real mode's residue c b is real: as |c| times b c / |c|.
        let (cm, bm): (Complex64, Vec<Complex64>) = if pair {
            (ci(m), (0..p).map(|s| bi(m, s)).collect())
        } else {
            let c = ci(m);
            let cn = c.norm().max(f64::MIN_POSITIVE);
            let b = (0..p).map(|s| Complex64::new((c * bi(m, s)).re / cn, 0.0));
            (Complex64::new(cn, 0.0), b.collect())
        };
        // The states scaled so that B_k's and C_k's entries are of one size
        // in the search's units (a modal realisation is badly scaled
        // otherwise, and so is the closed loop's eigenvalue problem).
        let bnorm = (0..p)
            .map(|s| (bm[s] * scaling.sy[s]).norm_sqr())
            .sum::<f64>()
            .sqrt();
        let alpha = if cm.norm() > 0.0 && bnorm > 0.0 {
            (scaling.su[0] * bnorm / cm.norm()).sqrt()
        } else {
            1.0
        };
        let cm = cm * alpha;
        let bm: Vec<Complex64> = bm.iter().map(|b| b / alpha).collect();
        let o = used;
        if pair {
            // z = xi_1 + i xi_2, z' = lambda z + b y, f = 2 Re(c z).
            g[(1 + o, p + o)] = lr.re;
            g[(1 + o, p + o + 1)] = -lr.im;
            g[(2 + o, p + o)] = lr.im;
            g[(2 + o, p + o + 1)] = lr.re;
            for s in 0..p {
                g[(1 + o, s)] = bm[s].re;
                g[(2 + o, s)] = bm[s].im;
            }
            g[(0, p + o)] = 2.0 * cm.re;
            g[(0, p + o + 1)] = -2.0 * cm.im;
        } else {
            g[(1 + o, p + o)] = lr.re;
            for s in 0..p {
                g[(1 + o, s)] = bm[s].re;
            }
            g[(0, p + o)] = cm.re;
        }
        used += size;
        if used == order {
            break;
        }
    }
    // A state left over: slow and weakly coupled, as the zero start's.
    weak_states(&mut g, used, model.cable().circular_frequency(1), scaling);
    let finite = (0..g.nrows()).all(|i| (0..g.ncols()).all(|j| g[(i, j)].is_finite()));
    finite.then_some(Gains {
        k: g,
        order,
        sensors: p,
    })
}

/// Controller states `from..` of `k` stable and slow (`A_k = -w1`), weakly
/// coupled to the loop: with `B_k = C_k = 0` the closed loop is
/// block-diagonal and every gradient in those states' `A_k`, `B_k`, `C_k` is
/// zero (they would never be used). The coupling is 1 % of the scales.
fn weak_states(k: &mut Mat<f64>, from: usize, w1: f64, scaling: &Scaling) {
    let order = k.nrows() - 1;
    let p = k.ncols() - order;
    for i in from..order {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        k[(1 + i, p + i)] = -w1;
        k[(0, p + i)] = 0.01 * sign * scaling.su[0];
        for j in 0..p {
            k[(1 + i, j)] = 0.01 * sign * scaling.sy[j];
        }
    }
}

fn starting_points(
    model: &CableRivuletModel,
    opts: &TuneOptions,
    sensors: &[SensorParams],
    scaling: &Scaling,
) -> Vec<(String, Vec<f64>)> {
    let (nk, p) = (opts.order, sensors.len());
    let w1 = model.cable().circular_frequency(1);
    let base = || {
        let mut k = Mat::<f64>::zeros(1 + nk, p + nk);
        weak_states(&mut k, 0, w1, scaling);
        k
    };
    let mut out = Vec::new();
    let here = model.params().actuator_position_m();
    let length = model.params().cable.length;
    if let Some(s) = sensors.iter().position(|s| {
        s.quantity == Quantity::Velocity && (s.position_m - here).abs() <= 1e-9 * length
    }) {
        if let Ok(d) = crate::control::PassiveDamper::design(model) {
            let mut k = base();
            k[(0, s)] = -d.dashpot.coefficient;
            out.push((
                "damper".to_owned(),
                scaling.params(&Gains {
                    k,
                    order: nk,
                    sensors: p,
                }),
            ));
        }
    }
    out.push((
        "zero".to_owned(),
        scaling.params(&Gains {
            k: base(),
            order: nk,
            sensors: p,
        }),
    ));
    let centre = |v: &[f64]| v[v.len() / 2];
    if let Some(g) = lqg_start(
        model,
        sensors,
        scaling,
        centre(&opts.wind_speeds),
        centre(&opts.sigmas),
    ) {
        out.push(("lqg".to_owned(), scaling.params(&g)));
    }
    for r in 0..opts.random_starts {
        let mut rng = crate::turbulence::SplitMix64::stream(opts.seed, r as u64);
        let mut x = scaling.params(&Gains {
            k: base(),
            order: nk,
            sensors: p,
        });
        for v in &mut x {
            // Uniform in [-0.5, 0.5] in scaled units.
            *v += rng.uniform() - 0.5;
        }
        out.push((format!("random {}", r + 1), x));
    }
    out
}
