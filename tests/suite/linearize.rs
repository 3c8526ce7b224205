//! The linearisation (Eqs. 8-11): analytic load derivatives against central
//! differences (proptest), and the state matrix A against the finite-difference
//! Jacobian of the nonlinear right-hand side.

use crate::common::UnitForce;
use proptest::prelude::*;
use rwiv::aero::{ElementLoad, WindGeometry};
use rwiv::linearize::equivalent_rivulet_damping;
use rwiv::{
    AeroCoefficients, AeroData, CableRivuletModel, OdeSystem, Params, PassiveDamper, linearize,
};

/// The load at wind speed u0 with theta0 from the shipped table.
fn load_at(u0: f64) -> ElementLoad {
    let data = AeroData::default();
    let theta0 = data.equilibrium.theta0_deg(u0).unwrap().to_radians();
    ElementLoad::new(
        1.25,
        0.07,
        WindGeometry::new(u0, 45.0, 45.0, 0.4),
        theta0,
        AeroCoefficients::default_surrogate(),
    )
}

/// True if phi moves across a table row within +-d of (v, theta) (a kink of the
/// piecewise-linear table, where central differences mean nothing).
fn near_kink(load: &ElementLoad, v: f64, theta: f64, dv: f64, dth: f64) -> bool {
    let phis = [
        load.angle_of_attack_deg(v - dv, theta - dth),
        load.angle_of_attack_deg(v + dv, theta + dth),
        load.angle_of_attack_deg(v - dv, theta + dth),
        load.angle_of_attack_deg(v + dv, theta - dth),
    ];
    let (lo, hi) = phis
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &p| (a.min(p), b.max(p)));
    // Rows every 0.5 deg: a kink lies in [lo, hi] if floor(2 lo) != floor(2 hi).
    (2.0 * lo).floor() != (2.0 * hi).floor()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn analytic_load_derivatives_match_central_differences(
        u0 in 0.5f64..19.5,
        v in -2.0f64..2.0,
        theta in -0.6f64..0.6,
    ) {
        let load = load_at(u0);
        let (h_v, h_t) = (1e-6, 1e-7);
        prop_assume!(!near_kink(&load, v, theta, h_v, h_t));
        let (p, dp_dv, dp_dt) = load.eval_with_derivatives(v, theta);
        prop_assert!((p - load.eval(v, theta)).abs() <= 1e-12 * p.abs().max(1.0));
        let fd_v = (load.eval(v + h_v, theta) - load.eval(v - h_v, theta)) / (2.0 * h_v);
        let fd_t = (load.eval(v, theta + h_t) - load.eval(v, theta - h_t)) / (2.0 * h_t);
        // Central differences: O(h^2) truncation plus eps |p| / h rounding.
        let scale_v = dp_dv.abs().max(1.0);
        let scale_t = dp_dt.abs().max(1.0);
        prop_assert!((dp_dv - fd_v).abs() <= 1e-6 * scale_v, "dp/dv {} vs {}", dp_dv, fd_v);
        prop_assert!((dp_dt - fd_t).abs() <= 1e-6 * scale_t, "dp/dtheta {} vs {}", dp_dt, fd_t);
    }
}

/// Central-difference Jacobian of the nonlinear RHS at z (column j).
fn jacobian_column(sys: &mut impl OdeSystem, z: &[f64], j: usize, h: f64) -> Vec<f64> {
    let n = z.len();
    let (mut zp, mut zm) = (z.to_vec(), z.to_vec());
    zp[j] += h;
    zm[j] -= h;
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    sys.rhs(0.0, &zp, &mut fp);
    sys.rhs(0.0, &zm, &mut fm);
    fp.iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

fn check_a_against_jacobian(params: &Params, u0: f64, passive: bool) {
    let model = CableRivuletModel::assemble(params, &AeroData::default(), u0).unwrap();
    let damper = PassiveDamper::design(&model).unwrap();
    let lin = linearize(
        &model,
        if passive {
            std::slice::from_ref(&damper.dashpot)
        } else {
            &[]
        },
    )
    .unwrap();
    let mut sys = model.system(if passive { Some(&damper) } else { None });
    let zs = model.static_state();
    let n = zs.len();
    // The static state is an equilibrium of both systems.
    let mut f0 = vec![0.0; n];
    sys.rhs(0.0, &zs, &mut f0);
    let fmax = f0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(fmax < 1e-9, "nonlinear RHS at the static state: {fmax:e}");
    for i in 0..n {
        let r: f64 = (0..n).map(|j| lin.a[(i, j)] * zs[j]).sum::<f64>() + lin.f[i];
        assert!(r.abs() < 1e-8, "A z_s + f = {r:e} in row {i}");
    }
    for j in 0..n {
        let h = 1e-6 * zs[j].abs().max(1e-3);
        let col = jacobian_column(&mut sys, &zs, j, h);
        let scale = col.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        for (i, &ci) in col.iter().enumerate() {
            assert!(
                (lin.a[(i, j)] - ci).abs() <= 1e-5 * scale,
                "U0 = {u0}, passive = {passive}: A[{i},{j}] = {} vs Jacobian {ci} (column scale {scale})",
                lin.a[(i, j)],
            );
        }
    }
}

#[test]
fn state_matrix_is_the_jacobian_for_viscous_rivulet_damping() {
    // With alpha_r = 0 the rivulet damping is linear and the stochastic
    // linearisation exact: A must equal the Jacobian of the nonlinear RHS.
    let mut p = Params::default();
    p.cable.elements = 8;
    p.rivulet.damping_exponent = 0.0;
    p.rivulet.damping_ratio = 0.3;
    for u0 in [7.0, 9.0, 10.5] {
        check_a_against_jacobian(&p, u0, false);
    }
    check_a_against_jacobian(&p, 9.0, true);
}

#[test]
fn fluid_rivulet_damping_differs_only_by_the_equivalent_coefficient() {
    // alpha_r = 1: the Jacobian of |v| v is 0 at rest; A carries c_eq instead.
    let mut p = Params::default();
    p.cable.elements = 6;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let lin = linearize(&model, &[]).unwrap();
    let c_eq = equivalent_rivulet_damping(10.0, model.rivulet().omega, 1.0, 0.01);
    assert!((lin.rivulet_damping - c_eq).abs() < 1e-15);
    assert!(
        (c_eq - 2.0 * 10.0 * model.rivulet().omega * (8.0 / std::f64::consts::PI).sqrt() * 0.01)
            .abs()
            < 1e-12
    );
    let layout = model.layout();
    let (nw, nu) = (layout.dofs(), layout.cable_dofs());
    for j in layout.theta_dot() {
        // The rivulet rate column: the only damping term is -c_eq on the diagonal.
        assert!((lin.a[(j, j)] + c_eq).abs() < 1e-12);
    }
    let zs = model.static_state();
    let mut sys = model.system(None);
    for j in 0..zs.len() {
        let h = 1e-6;
        let col = jacobian_column(&mut sys, &zs, j, h);
        let scale = col.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        for (i, &ci) in col.iter().enumerate() {
            let rivulet_rate = i == j && i >= nw + nu;
            let expected = if rivulet_rate {
                lin.a[(i, j)] + c_eq
            } else {
                lin.a[(i, j)]
            };
            // The central difference of |v| v at 0 is h itself (times 2 zeta_r omega_r).
            let fd_error = if rivulet_rate {
                2.0 * 10.0 * model.rivulet().omega * h
            } else {
                0.0
            };
            assert!(
                (expected - ci).abs() <= 1e-5 * scale + 1.01 * fd_error,
                "[{i},{j}] {expected} vs {ci}"
            );
        }
    }
}

#[test]
fn input_vector_is_a_unit_force_at_the_actuator_point() {
    // b = d(z')/d(f) of the nonlinear system with a constant unit force there.
    for snap in [false, true] {
        let mut p = Params::default();
        p.cable.elements = 10;
        p.control.actuator.position_m = Some(31.0);
        p.damper.snap_to_node = snap;
        let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
        let lin = linearize(&model, &[]).unwrap();
        let weights: Vec<(usize, f64)> = lin
            .actuator
            .weights()
            .map(|(n, w)| (n.index(), w))
            .collect();
        if snap {
            // The nearest node to 31 m with h = 15 m is x = 30 m.
            assert_eq!(weights, vec![(1, 1.0)]);
            assert_eq!(lin.actuator.distance_m, 30.0);
        } else {
            // The mesh puts a node at 31 m (an element of 1 m after the node at
            // 30 m): the force acts there, wholly.
            assert_eq!(weights.len(), 1);
            assert_eq!(weights[0].1, 1.0);
            assert!((model.cable().node_position(lin.actuator.node) - 31.0).abs() < 1e-12);
            assert_eq!(lin.actuator.distance_m, 31.0);
            // On the uniform mesh (h = 15 m) the same point is 1 m into the
            // element from x = 30 m to x = 45 m: shape functions 14/15, 1/15.
            let uniform = rwiv::cable::Cable::new(&p.cable);
            let point = uniform.locate(31.0, false).unwrap();
            let w: Vec<(usize, f64)> = point.weights().map(|(n, w)| (n.index(), w)).collect();
            assert_eq!((w[0].0, w[1].0), (1, 2));
            assert!((w[0].1 - 14.0 / 15.0).abs() < 1e-15);
            assert!((w[1].1 - 1.0 / 15.0).abs() < 1e-15);
        }
        let zs = model.static_state();
        let (mut with, mut without) = (vec![0.0; zs.len()], vec![0.0; zs.len()]);
        let unit = UnitForce(lin.actuator);
        model.system(Some(&unit)).rhs(0.0, &zs, &mut with);
        model.system(None).rhs(0.0, &zs, &mut without);
        for i in 0..zs.len() {
            assert!(
                (with[i] - without[i] - lin.b[i]).abs()
                    < 1e-12 * lin.b.iter().fold(1.0f64, |m, v| m.max(v.abs()))
            );
        }
    }
}
