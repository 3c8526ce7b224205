//! The equivalent linear system (paper Eqs. 8-11) about the static equilibrium.
//!
//! * Eq. 8: the element load is expanded to first order, `p ~ p0 + p_v v + p_theta theta`,
//!   with analytic derivatives ([`crate::aero::ElementLoad::eval_with_derivatives`]);
//!   the consistent nodal loads give `P0 = P0_bar - C_a u' - K_a theta`.
//! * Eq. 9: the rivulet inertia coupling is taken at `theta = 0`
//!   (`Mr_bar = Mr(0)`), and the nonlinear damping `2 zeta_r omega_r |theta'|^alpha_r theta'`
//!   is replaced by its stochastic linearisation for a Gaussian `theta'` of standard
//!   deviation `sigma` ([`equivalent_rivulet_damping`]).
//! * Eq. 10: `M w'' + C w' + K w = P` for `w = [u, theta]` (2N - 1 DOFs).
//! * Eq. 11: `z' = A z + f + b_c f_c` for `z = [w, w']` (4N - 2 states, laid out by
//!   [`StateLayout`]), `b_c` the input vector of a force at the actuator node.

use faer::Mat;

use crate::cable::{CablePoint, Dashpot, Mesh, SymTridiag, TridiagSolver};
use crate::error::RwivError;
use crate::layout::StateLayout;
use crate::params::Quantity;
use crate::system::CableRivuletModel;

/// `Gamma(x)` for `x > 0` (Lanczos, g = 7, 9 terms; relative error ~1e-15).
pub fn gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        return std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x));
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

/// Stochastic linearisation of the rivulet damping `2 zeta_r omega_r |v|^alpha_r v`
/// for a zero-mean Gaussian `v` of standard deviation `sigma` \[rad/s\]:
/// `c_eq = E[v f(v)] / sigma^2 = 2 zeta_r omega_r sigma^alpha_r 2^(alpha_r/2 + 1)
/// Gamma((alpha_r + 3)/2) / sqrt(pi)` \[1/s\]. `alpha_r = 0` gives `2 zeta_r omega_r`
/// exactly; `alpha_r = 1` gives `2 zeta_r omega_r sqrt(8/pi) sigma`.
pub fn equivalent_rivulet_damping(zeta_r: f64, omega_r: f64, alpha_r: f64, sigma: f64) -> f64 {
    if alpha_r == 0.0 {
        return 2.0 * zeta_r * omega_r;
    }
    2.0 * zeta_r
        * omega_r
        * sigma.powf(alpha_r)
        * 2f64.powf(0.5 * alpha_r + 1.0)
        * gamma(0.5 * (alpha_r + 3.0))
        / std::f64::consts::PI.sqrt()
}

/// A dense matrix as serde sees it: rows, columns and the entries column by
/// column (the layout faer stores).
pub mod mat_serde {
    use faer::Mat;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    struct Dense {
        rows: usize,
        cols: usize,
        data: Vec<f64>,
    }

    /// `m` as `{rows, cols, data}`.
    pub fn serialize<S: Serializer>(m: &Mat<f64>, s: S) -> Result<S::Ok, S::Error> {
        let data = (0..m.ncols())
            .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
            .collect();
        Dense {
            rows: m.nrows(),
            cols: m.ncols(),
            data,
        }
        .serialize(s)
    }

    /// The matrix of `{rows, cols, data}`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Mat<f64>, D::Error> {
        let x = Dense::deserialize(d)?;
        if x.rows.checked_mul(x.cols) != Some(x.data.len()) {
            return Err(serde::de::Error::custom(format!(
                "a {} x {} matrix does not hold {} entries",
                x.rows,
                x.cols,
                x.data.len()
            )));
        }
        Ok(Mat::from_fn(x.rows, x.cols, |i, j| x.data[j * x.rows + i]))
    }
}

/// The linearised cable-rivulet system of one model (Eqs. 8-11). It
/// serialises whole (serde), so that a Python `LinearSystem` pickles.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct StateSpace {
    /// The layout of `z` (and, for its first half, of `w`).
    pub layout: StateLayout,
    /// `M` (2N-1 square), Eq. 10: `[[M0, 0], [-Mr_bar, I]]`.
    #[serde(with = "mat_serde")]
    pub m: Mat<f64>,
    /// `C`, Eq. 10: `[[C0 + C_a (+ dashpots), 0], [0, c_eq I]]`.
    #[serde(with = "mat_serde")]
    pub c: Mat<f64>,
    /// `K`, Eq. 10: `[[K0, K_a], [0, omega_r^2 I]]`.
    #[serde(with = "mat_serde")]
    pub k: Mat<f64>,
    /// `C_a` \[N s/m\] (N-1 square), the aerodynamic damping of Eq. 8.
    #[serde(with = "mat_serde")]
    pub aero_damping: Mat<f64>,
    /// `K_a` \[N/rad\] ((N-1) x N), the aerodynamic stiffness of Eq. 8.
    #[serde(with = "mat_serde")]
    pub aero_stiffness: Mat<f64>,
    /// `Mr_bar` \[1/m\] (N x (N-1)), the rivulet inertia coupling at theta = 0.
    #[serde(with = "mat_serde")]
    pub rivulet_coupling: Mat<f64>,
    /// `c_eq` \[1/s\], the equivalent linear rivulet damping.
    pub rivulet_damping: f64,
    /// `P_bar` \[N\] (2N-1), the mean load `[P0_bar, 0]`.
    pub mean_load: Vec<f64>,
    /// `A` (4N-2 square), Eq. 11.
    #[serde(with = "mat_serde")]
    pub a: Mat<f64>,
    /// `f` (4N-2), the constant term of Eq. 11.
    pub f: Vec<f64>,
    /// `b_c` (4N-2), the input vector of a unit force at the actuator node.
    pub b: Vec<f64>,
    /// Where the actuator force acts.
    pub actuator: CablePoint,
    /// The plant's force ports ([`CableRivuletModel::force_ports`]: the
    /// actuator first, then the damper and the configured devices), the
    /// inputs of `B`.
    pub ports: Vec<CablePoint>,
    /// `B` (4N-2 x ports): column `j` is the input vector of a unit force at
    /// `ports[j]` (column 0 is `b`).
    #[serde(with = "mat_serde")]
    pub inputs: Mat<f64>,
    /// The static state `z_s` about which the system was linearised (`A z_s + f = 0`).
    pub static_state: Vec<f64>,
    /// The dashpots that are part of `C` (none for the bare cable).
    pub dashpots: Vec<Dashpot>,
    /// The cable's FE mesh (where its free nodes are, for the mode shapes).
    pub mesh: Mesh,
}

/// The aerodynamic and rivulet terms of Eqs. 8-9 at the static state.
struct LinearLoads {
    aero_damping: Mat<f64>,
    aero_stiffness: Mat<f64>,
    rivulet_coupling: Mat<f64>,
    rivulet_damping: f64,
}

/// Eq. 8 at the static state (every element at v = 0, theta = 0) and the
/// rivulet's coupling and equivalent damping (Eq. 9).
fn linear_loads(model: &CableRivuletModel, sigma: f64) -> LinearLoads {
    let layout = model.layout();
    let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
    let mesh = &model.cable().mesh;
    let riv = model.rivulet();
    let (_, p_v, p_theta) = model.load().eval_with_derivatives(0.0, 0.0);
    // S: element-midpoint averaging (ne x nu); G = S^T diag(h_e): consistent nodal loads.
    let s = Mat::<f64>::from_fn(ne, nu, |e, k| if k + 1 == e || k == e { 0.5 } else { 0.0 });
    let g = Mat::<f64>::from_fn(nu, ne, |k, e| mesh.element_length(e) * s[(e, k)]);
    LinearLoads {
        aero_damping: (&g * &s) * (-p_v),
        aero_stiffness: &g * (-p_theta),
        rivulet_coupling: &s * (riv.theta0.sin() / riv.radius),
        rivulet_damping: equivalent_rivulet_damping(
            riv.damping_ratio,
            riv.omega,
            riv.damping_exponent,
            sigma,
        ),
    }
}

fn dense(t: &SymTridiag) -> Mat<f64> {
    let d = t.to_dense();
    let n = t.dim();
    Mat::<f64>::from_fn(n, n, |i, j| d[i][j])
}

/// The dashpot at its point: `c w w^T` on its element's free nodes.
fn add_dashpot(c0: &mut Mat<f64>, d: &Dashpot) {
    for (i, wi) in d.point.weights() {
        for (j, wj) in d.point.weights() {
            c0[(i.index(), j.index())] += d.coefficient * wi * wj;
        }
    }
}

/// The state matrix of the cable alone, `[[0, I], [-M0^-1 K0, -M0^-1 (C0 + c w w^T)]]`
/// for `z = [u, u']` (2 (N-1) states): no rivulet, no wind, the structural
/// damping and the dashpots (if any) at their points. The classic
/// damped-cable eigenproblem behind the damper curve.
pub fn cable_state_matrix(model: &CableRivuletModel, dashpots: &[Dashpot]) -> Mat<f64> {
    cable_state_matrix_with_springs(model, dashpots, &[])
}

/// [`cable_state_matrix`] with springs too: each `springs` entry adds
/// `k w w^T` (its `coefficient` is the stiffness `k` \[N/m\]) to `K0` (an MR
/// damper's equivalent stiffness beside its dashpot).
pub fn cable_state_matrix_with_springs(
    model: &CableRivuletModel,
    dashpots: &[Dashpot],
    springs: &[Dashpot],
) -> Mat<f64> {
    let cable = model.cable();
    let nu = cable.free_nodes();
    let mut c0 = dense(&cable.damping);
    for d in dashpots {
        add_dashpot(&mut c0, d);
    }
    let mut k0 = dense(&cable.stiffness);
    for s in springs {
        add_dashpot(&mut k0, s);
    }
    let solver = cable.mass.factor();
    let mut a = Mat::<f64>::zeros(2 * nu, 2 * nu);
    let mut col = vec![0.0; nu];
    for j in 0..nu {
        a[(j, nu + j)] = 1.0;
        for (src, off) in [(&k0, 0), (&c0, nu)] {
            for (i, v) in col.iter_mut().enumerate() {
                *v = -src[(i, j)];
            }
            solver.solve_in_place(&mut col);
            for (i, v) in col.iter().enumerate() {
                a[(nu + i, off + j)] = *v;
            }
        }
    }
    a
}

/// `M`, `C`, `K` of Eq. 10 at the configured rivulet sigma, without the
/// state matrix: what [`crate::spectrum::ModalBlocks::of`] projects.
pub fn second_order(model: &CableRivuletModel) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let loads = linear_loads(model, model.params().control.rivulet_velocity_std);
    second_order_blocks(model, &loads, &[])
}

/// `M`, `C`, `K` of Eq. 10 for `w = [u, theta]`.
fn second_order_blocks(
    model: &CableRivuletModel,
    loads: &LinearLoads,
    dashpots: &[Dashpot],
) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let layout = model.layout();
    let (nu, ne, nw) = (layout.cable_dofs(), layout.rivulet_dofs(), layout.dofs());
    let cable = model.cable();
    let riv = model.rivulet();
    let m0 = dense(&cable.mass);
    let mut c0 = dense(&cable.damping);
    let k0 = dense(&cable.stiffness);
    for d in dashpots {
        add_dashpot(&mut c0, d);
    }
    let mut m = Mat::<f64>::zeros(nw, nw);
    let mut c = Mat::<f64>::zeros(nw, nw);
    let mut k = Mat::<f64>::zeros(nw, nw);
    for i in 0..nu {
        for j in 0..nu {
            m[(i, j)] = m0[(i, j)];
            c[(i, j)] = c0[(i, j)] + loads.aero_damping[(i, j)];
            k[(i, j)] = k0[(i, j)];
        }
        for e in 0..ne {
            k[(i, nu + e)] = loads.aero_stiffness[(i, e)];
        }
    }
    for e in 0..ne {
        for j in 0..nu {
            m[(nu + e, j)] = -loads.rivulet_coupling[(e, j)];
        }
        m[(nu + e, nu + e)] = 1.0;
        c[(nu + e, nu + e)] = loads.rivulet_damping;
        k[(nu + e, nu + e)] = riv.omega * riv.omega;
    }
    (m, c, k)
}

/// `x -> M^-1 x` for Eq. 10's `M`, which is block lower triangular:
/// `M^-1 = [[M0^-1, 0], [Mr_bar M0^-1, I]]` (one banded solve).
struct MassInverse<'a> {
    m0: TridiagSolver,
    coupling: &'a Mat<f64>,
    layout: StateLayout,
}

impl MassInverse<'_> {
    fn apply(&self, x: &[f64]) -> Vec<f64> {
        let (nu, ne, nw) = (
            self.layout.cable_dofs(),
            self.layout.rivulet_dofs(),
            self.layout.dofs(),
        );
        let mut top = x[..nu].to_vec();
        self.m0.solve_in_place(&mut top);
        let mut out = vec![0.0; nw];
        out[..nu].copy_from_slice(&top);
        for e in 0..ne {
            let mut acc = x[nu + e];
            for (j, tj) in top.iter().enumerate() {
                acc += self.coupling[(e, j)] * tj;
            }
            out[nu + e] = acc;
        }
        out
    }
}

/// Eq. 11: `A = [[0, I], [-M^-1 K, -M^-1 C]]`.
fn state_matrix(minv: &MassInverse<'_>, k: &Mat<f64>, c: &Mat<f64>) -> Mat<f64> {
    let nw = minv.layout.dofs();
    let mut a = Mat::<f64>::zeros(2 * nw, 2 * nw);
    for i in 0..nw {
        a[(i, nw + i)] = 1.0;
    }
    for j in 0..nw {
        let kcol: Vec<f64> = (0..nw).map(|i| k[(i, j)]).collect();
        let ccol: Vec<f64> = (0..nw).map(|i| c[(i, j)]).collect();
        let mk = minv.apply(&kcol);
        let mc = minv.apply(&ccol);
        for i in 0..nw {
            a[(nw + i, j)] = -mk[i];
            a[(nw + i, nw + j)] = -mc[i];
        }
    }
    a
}

/// `[0, M^-1 x]`: a load `x` on `w` as a term of `z'`.
fn as_state_input(minv: &MassInverse<'_>, x: &[f64]) -> Vec<f64> {
    let nw = minv.layout.dofs();
    let mut out = vec![0.0; 2 * nw];
    out[nw..].copy_from_slice(&minv.apply(x));
    out
}

/// Linearises `model` about its static equilibrium (Eqs. 8-11). The
/// `dashpots` (for example the passive damper's,
/// [`crate::control::PassiveDamper::dashpot`], or both of two dampers) enter
/// `C`. The actuator acts at [`CableRivuletModel::actuator_point`].
///
/// # Example
/// ```
/// use rwiv_core::{linearize, AeroData, CableRivuletModel, Params};
/// let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
/// let lin = linearize(&model, &[]).unwrap();
/// assert_eq!(lin.a.nrows(), 4 * 50 - 2);
/// assert_eq!(lin.actuator.node.number(), 1);
/// ```
pub fn linearize(model: &CableRivuletModel, dashpots: &[Dashpot]) -> Result<StateSpace, RwivError> {
    linearize_at_sigma(model, dashpots, model.params().control.rivulet_velocity_std)
}

/// [`linearize()`] with the rivulet damping linearised for the rivulet velocity
/// standard deviation `sigma` \[rad/s\] instead of
/// `control.rivulet_velocity_std`: the plant a controller designed at one
/// `sigma` meets when the rivulet moves more (or less).
pub fn linearize_at_sigma(
    model: &CableRivuletModel,
    dashpots: &[Dashpot],
    sigma: f64,
) -> Result<StateSpace, RwivError> {
    state_space(model, dashpots, linear_loads(model, sigma))
}

/// The cable's part of [`linearize()`]: the same layout and the cable's
/// aerodynamic damping `C_a`, but the rivulet load (`K_a`) and the rivulet's
/// inertia coupling left out, so the rivulet states are decoupled oscillators.
/// A controller designed on it does not trust the rivulet model: the
/// rivulet's load is left to the observer's process noise (an unknown input).
pub fn linearize_cable_only(model: &CableRivuletModel) -> Result<StateSpace, RwivError> {
    let mut loads = linear_loads(model, model.params().control.rivulet_velocity_std);
    loads.aero_stiffness.fill(0.0);
    loads.rivulet_coupling.fill(0.0);
    state_space(model, &[], loads)
}

fn state_space(
    model: &CableRivuletModel,
    dashpots: &[Dashpot],
    loads: LinearLoads,
) -> Result<StateSpace, RwivError> {
    let layout = model.layout();
    let (nu, nw) = (layout.cable_dofs(), layout.dofs());
    let (m, c, k) = second_order_blocks(model, &loads, dashpots);
    let minv = MassInverse {
        m0: model.cable().mass.factor(),
        coupling: &loads.rivulet_coupling,
        layout,
    };
    let a = state_matrix(&minv, &k, &c);
    let mut mean_load = vec![0.0; nw];
    mean_load[..nu].copy_from_slice(&model.mean_nodal_load());
    let f = as_state_input(&minv, &mean_load);
    let actuator = model.actuator_point()?;
    // A unit force at the actuator's point, shared by its element's nodes.
    let mut unit = vec![0.0; nw];
    actuator.spread(1.0, &mut unit[..nu]);
    let b = as_state_input(&minv, &unit);
    let ports = model.force_ports()?;
    let columns: Vec<Vec<f64>> = ports
        .iter()
        .map(|p| {
            let mut unit = vec![0.0; nw];
            p.spread(1.0, &mut unit[..nu]);
            as_state_input(&minv, &unit)
        })
        .collect();
    let inputs = Mat::<f64>::from_fn(layout.dim(), ports.len(), |i, j| columns[j][i]);
    Ok(StateSpace {
        layout,
        m,
        c,
        k,
        aero_damping: loads.aero_damping,
        aero_stiffness: loads.aero_stiffness,
        rivulet_coupling: loads.rivulet_coupling,
        rivulet_damping: loads.rivulet_damping,
        mean_load,
        a,
        f,
        b,
        actuator,
        ports,
        inputs,
        static_state: model.static_state(),
        dashpots: dashpots.to_vec(),
        mesh: model.cable().mesh.clone(),
    })
}

/// A sparse matrix in compressed rows.
#[derive(Debug, Clone)]
struct Csr {
    start: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    /// The nonzeros of `m` (exact zeros dropped).
    fn of(m: &Mat<f64>) -> Self {
        let mut csr = Csr {
            start: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                if m[(i, j)] != 0.0 {
                    csr.col.push(j);
                    csr.val.push(m[(i, j)]);
                }
            }
            csr.start.push(csr.col.len());
        }
        csr
    }

    #[inline]
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        self.col[a..b]
            .iter()
            .zip(&self.val[a..b])
            .map(|(&j, v)| v * x[j])
            .sum()
    }
}

/// `x -> A x + b f` of a [`StateSpace`] in O(N), from its sparse `M`, `C`, `K`
/// (the dense `A` is `M^-1`-full): an observer's model, evaluated at every
/// right-hand side of the nonlinear simulation.
#[derive(Debug, Clone)]
pub struct LinearDynamics {
    layout: StateLayout,
    k: Csr,
    c: Csr,
    coupling: Csr,
    m0: TridiagSolver,
    actuator: CablePoint,
}

impl LinearDynamics {
    /// The operator of `lin` (its `M0` block is the cable's tridiagonal mass).
    pub fn new(lin: &StateSpace) -> Self {
        let layout = lin.layout;
        let nu = layout.cable_dofs();
        let m0 = SymTridiag {
            diag: (0..nu).map(|i| lin.m[(i, i)]).collect(),
            off: (1..nu).map(|i| lin.m[(i, i - 1)]).collect(),
        };
        LinearDynamics {
            layout,
            k: Csr::of(&lin.k),
            c: Csr::of(&lin.c),
            coupling: Csr::of(&lin.rivulet_coupling),
            m0: m0.factor(),
            actuator: lin.actuator,
        }
    }

    /// `out = A x + b f` (x, out of length 4N - 2); `scratch` of length N - 1.
    #[inline]
    pub fn apply(&self, x: &[f64], f: f64, out: &mut [f64], scratch: &mut [f64]) {
        let (nu, nw) = (self.layout.cable_dofs(), self.layout.dofs());
        let (w, wd) = x.split_at(nw);
        out[..nw].copy_from_slice(wd);
        for (i, r) in scratch.iter_mut().enumerate() {
            *r = -self.k.row_dot(i, w) - self.c.row_dot(i, wd);
        }
        self.actuator.spread(f, scratch);
        self.m0.solve_in_place(scratch);
        out[nw..nw + nu].copy_from_slice(scratch);
        for e in 0..nw - nu {
            let i = nu + e;
            out[nw + i] =
                self.coupling.row_dot(e, scratch) - self.k.row_dot(i, w) - self.c.row_dot(i, wd);
        }
    }
}

impl StateSpace {
    /// `C` and `D` of `sensors` (quantity, point) on this plant: `y = C e + D f`
    /// with `f` the forces at [`StateSpace::ports`] (`D` is non-zero for
    /// accelerometers only). With `A` and `B` (`a`, `inputs`), the plant as a
    /// true `(A, B, C, D)`.
    pub fn outputs(&self, sensors: &[(Quantity, CablePoint)]) -> (Mat<f64>, Mat<f64>) {
        sensor_matrices(self.layout, &self.a, &self.inputs, sensors)
    }

    /// The column of `B` for a unit force at `point`, if it is one of the
    /// plant's ports.
    pub fn input(&self, point: &CablePoint) -> Option<Vec<f64>> {
        let j = self.ports.iter().position(|p| p == point)?;
        Some(
            (0..self.inputs.nrows())
                .map(|i| self.inputs[(i, j)])
                .collect(),
        )
    }
}

/// `C`, `D` of `sensors` for a system `z' = a z + inputs f` whose first
/// states have `layout`: displacement and velocity read `u`, `u'`; an
/// accelerometer reads the `u''` rows of `a` and of `inputs`.
pub fn sensor_matrices(
    layout: StateLayout,
    a: &Mat<f64>,
    inputs: &Mat<f64>,
    sensors: &[(Quantity, CablePoint)],
) -> (Mat<f64>, Mat<f64>) {
    let (u0, ud0) = (layout.u().start, layout.u_dot().start);
    let dim = a.nrows();
    let mut c = Mat::<f64>::zeros(sensors.len(), dim);
    let mut d = Mat::<f64>::zeros(sensors.len(), inputs.ncols());
    for (i, (q, point)) in sensors.iter().enumerate() {
        for (node, w) in point.weights() {
            let k = node.index();
            match q {
                Quantity::Displacement => c[(i, u0 + k)] += w,
                Quantity::Velocity => c[(i, ud0 + k)] += w,
                Quantity::Acceleration => {
                    for j in 0..dim {
                        c[(i, j)] += w * a[(ud0 + k, j)];
                    }
                    for j in 0..inputs.ncols() {
                        d[(i, j)] += w * inputs[(ud0 + k, j)];
                    }
                }
            }
        }
    }
    (c, d)
}
