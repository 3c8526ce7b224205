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
//! * Eq. 11: `z' = A z + f + b_c f_c` for `z = [w, w']` (4N - 2 states), `b_c` the
//!   input vector of a force at the actuator node.

use faer::Mat;

use crate::control::Placement;
use crate::error::RwivError;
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

/// The linearised cable-rivulet system of one model (Eqs. 8-11).
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// Cable DOFs `N - 1`.
    pub cable_dofs: usize,
    /// Rivulet DOFs `N`.
    pub rivulet_dofs: usize,
    /// `M` (2N-1 square), Eq. 10: `[[M0, 0], [-Mr_bar, I]]`.
    pub m: Mat<f64>,
    /// `C`, Eq. 10: `[[C0 + C_a (+ damper), 0], [0, c_eq I]]`.
    pub c: Mat<f64>,
    /// `K`, Eq. 10: `[[K0, K_a], [0, omega_r^2 I]]`.
    pub k: Mat<f64>,
    /// `C_a` \[N s/m\] (N-1 square), the aerodynamic damping of Eq. 8.
    pub aero_damping: Mat<f64>,
    /// `K_a` \[N/rad\] ((N-1) x N), the aerodynamic stiffness of Eq. 8.
    pub aero_stiffness: Mat<f64>,
    /// `Mr_bar` \[1/m\] (N x (N-1)), the rivulet inertia coupling at theta = 0.
    pub rivulet_coupling: Mat<f64>,
    /// `c_eq` \[1/s\], the equivalent linear rivulet damping.
    pub rivulet_damping: f64,
    /// `P_bar` \[N\] (2N-1), the mean load `[P0_bar, 0]`.
    pub mean_load: Vec<f64>,
    /// `A` (4N-2 square), Eq. 11.
    pub a: Mat<f64>,
    /// `f` (4N-2), the constant term of Eq. 11.
    pub f: Vec<f64>,
    /// `b_c` (4N-2), the input vector of a unit force at the actuator node.
    pub b: Vec<f64>,
    /// Where the actuator force acts.
    pub actuator: Placement,
    /// The static state `z_s` about which the system was linearised (`A z_s + f = 0`).
    pub static_state: Vec<f64>,
    /// Whether the passive damper's dashpot is part of `C`.
    pub includes_passive_damper: bool,
}

/// Linearises `model` about its static equilibrium (Eqs. 8-11). With
/// `include_passive_damper` the passive damper of `Params::damper` enters `C`.
/// The actuator acts at `control.actuator_position_m` (default: the damper's point).
///
/// # Example
/// ```
/// use rwiv_core::{linearize, AeroData, CableRivuletModel, Params};
/// let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
/// let lin = linearize(&model, false).unwrap();
/// assert_eq!(lin.a.nrows(), 4 * 50 - 2);
/// assert_eq!(lin.actuator.node, 0);
/// ```
pub fn linearize(
    model: &CableRivuletModel,
    include_passive_damper: bool,
) -> Result<StateSpace, RwivError> {
    let params = model.params();
    let cable = model.cable();
    let nu = model.cable_dofs();
    let ne = model.rivulet_dofs();
    let nw = nu + ne;
    let nz = 2 * nw;
    let h = cable.element_length();
    let riv = model.rivulet();

    // Eq. 8 at the static state: every element at v = 0, theta = 0.
    let (p0, p_v, p_theta) = model.load().eval_with_derivatives(0.0, 0.0);
    // S: element-midpoint averaging (ne x nu); G = h S^T: consistent nodal loads.
    let s = Mat::<f64>::from_fn(ne, nu, |e, k| if k + 1 == e || k == e { 0.5 } else { 0.0 });
    let g = Mat::<f64>::from_fn(nu, ne, |k, e| h * s[(e, k)]);
    let aero_damping = (&g * &s) * (-p_v);
    let aero_stiffness = &g * (-p_theta);
    let rivulet_coupling = &s * (riv.theta0.sin() / riv.radius);
    let rivulet_damping = equivalent_rivulet_damping(
        riv.damping_ratio,
        riv.omega,
        riv.damping_exponent,
        params.control.rivulet_velocity_std,
    );

    let dense = |t: &crate::cable::SymTridiag| {
        let d = t.to_dense();
        Mat::<f64>::from_fn(nu, nu, |i, j| d[i][j])
    };
    let m0 = dense(&cable.mass);
    let mut c0 = dense(&cable.damping);
    let k0 = dense(&cable.stiffness);
    if include_passive_damper {
        let d = model.passive_damper()?;
        c0[(d.placement.node, d.placement.node)] += d.coefficient;
    }

    let mut m = Mat::<f64>::zeros(nw, nw);
    let mut c = Mat::<f64>::zeros(nw, nw);
    let mut k = Mat::<f64>::zeros(nw, nw);
    for i in 0..nu {
        for j in 0..nu {
            m[(i, j)] = m0[(i, j)];
            c[(i, j)] = c0[(i, j)] + aero_damping[(i, j)];
            k[(i, j)] = k0[(i, j)];
        }
        for e in 0..ne {
            k[(i, nu + e)] = aero_stiffness[(i, e)];
        }
    }
    for e in 0..ne {
        for j in 0..nu {
            m[(nu + e, j)] = -rivulet_coupling[(e, j)];
        }
        m[(nu + e, nu + e)] = 1.0;
        c[(nu + e, nu + e)] = rivulet_damping;
        k[(nu + e, nu + e)] = riv.omega * riv.omega;
    }
    let mut mean_load = vec![0.0; nw];
    for (k_node, pk) in mean_load.iter_mut().take(nu).enumerate() {
        *pk = (0..ne).map(|e| g[(k_node, e)] * p0).sum();
    }

    // M^-1 is block lower triangular: [[M0^-1, 0], [Mr_bar M0^-1, I]].
    let m0_solver = cable.mass.factor();
    let m_inv_apply = |x: &[f64]| -> Vec<f64> {
        let mut top = x[..nu].to_vec();
        m0_solver.solve_in_place(&mut top);
        let mut out = vec![0.0; nw];
        out[..nu].copy_from_slice(&top);
        for e in 0..ne {
            let mut acc = x[nu + e];
            for (j, tj) in top.iter().enumerate() {
                acc += rivulet_coupling[(e, j)] * tj;
            }
            out[nu + e] = acc;
        }
        out
    };
    let mut a = Mat::<f64>::zeros(nz, nz);
    for i in 0..nw {
        a[(i, nw + i)] = 1.0;
    }
    for j in 0..nw {
        let kcol: Vec<f64> = (0..nw).map(|i| k[(i, j)]).collect();
        let ccol: Vec<f64> = (0..nw).map(|i| c[(i, j)]).collect();
        let mk = m_inv_apply(&kcol);
        let mc = m_inv_apply(&ccol);
        for i in 0..nw {
            a[(nw + i, j)] = -mk[i];
            a[(nw + i, nw + j)] = -mc[i];
        }
    }
    let mut f = vec![0.0; nz];
    f[nw..].copy_from_slice(&m_inv_apply(&mean_load));

    let position = params
        .control
        .actuator_position_m
        .unwrap_or(params.damper.position_m);
    let actuator = Placement::nearest(cable, position)?;
    let mut unit = vec![0.0; nw];
    unit[actuator.node] = 1.0;
    let mut b = vec![0.0; nz];
    b[nw..].copy_from_slice(&m_inv_apply(&unit));

    Ok(StateSpace {
        cable_dofs: nu,
        rivulet_dofs: ne,
        m,
        c,
        k,
        aero_damping,
        aero_stiffness,
        rivulet_coupling,
        rivulet_damping,
        mean_load,
        a,
        f,
        b,
        actuator,
        static_state: model.static_state(),
        includes_passive_damper: include_passive_damper,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_known_values() {
        let sp = std::f64::consts::PI.sqrt();
        for (x, g) in [
            (1.0, 1.0),
            (2.0, 1.0),
            (5.0, 24.0),
            (1.5, 0.5 * sp),
            (3.5, 15.0 / 8.0 * sp),
            (0.5, sp),
        ] {
            assert!(
                (gamma(x) / g - 1.0).abs() < 1e-14,
                "Gamma({x}) = {} vs {g}",
                gamma(x)
            );
        }
    }

    #[test]
    fn stochastic_linearisation_limits() {
        // alpha_r = 0: the viscous coefficient, whatever sigma.
        assert_eq!(equivalent_rivulet_damping(10.0, 3.0, 0.0, 0.7), 60.0);
        // alpha_r = 1: sqrt(8/pi) sigma.
        let c = equivalent_rivulet_damping(10.0, 3.0, 1.0, 0.01);
        assert!((c / (60.0 * (8.0 / std::f64::consts::PI).sqrt() * 0.01) - 1.0).abs() < 1e-14);
        // alpha_r = 2: E[v^4]/sigma^2 = 3 sigma^2.
        let c = equivalent_rivulet_damping(10.0, 3.0, 2.0, 0.1);
        assert!((c / (60.0 * 3.0 * 0.01) - 1.0).abs() < 1e-13);
    }
}
