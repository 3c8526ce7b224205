//! The mode-by-mode eigenvalues of a uniform cable's linear model against
//! faer's eigenvalues of the dense state matrix: bare, with a dashpot at a
//! node (at the optimum, far above it, at midspan where the even modes have
//! a node), between nodes, inside and outside the band; and the cases it
//! declines (a graded mesh).
//!
//! Tolerances: each eigenvalue to 1e-9 relative (`same_spectrum`), the
//! largest real part to 1e-9 \[1/s\] on the default cable and 1e-8 relative
//! (of at least 1 1/s) through the scan: the dense route's eigenvalues carry
//! errors of order `eps ||A||`, with `||A||` about `12 T / (rho h^2) ~ 3e4`
//! for the bare cable at N = 50 and up to about 1e6 with a dashpot of
//! 1000 times the optimum.

use crate::common::same_spectrum;
use proptest::prelude::*;
use rwiv::modal::Complex64;
use rwiv::spectrum::{Declined, ModalBlocks};
use rwiv::stability::{
    band_scan, max_real_part, mode_by_mode_max_real_part, scan_max_real_part, stability_diagram,
};
use rwiv::{
    AeroData, CablePoint, CableRivuletModel, ControlCase, Dashpot, Params, linearize,
    wind_speed_grid,
};

fn model(n: usize, u: f64) -> CableRivuletModel {
    let mut p = Params::default();
    p.cable.elements = n;
    // The damper's point on a node, so that the mesh stays uniform.
    p.damper.position_m = p.cable.length / n as f64;
    CableRivuletModel::assemble(&p, &AeroData::default(), u).unwrap()
}

/// A dashpot `c` at `x` \[m\] of the model's (uniform) mesh, by the shape functions.
fn dashpot(m: &CableRivuletModel, x: f64, c: f64) -> Dashpot {
    // The uniform mesh's shape functions at x (with_params would grade the mesh).
    let h = m.params().cable.length / m.params().cable.elements as f64;
    let j = (x / h).floor();
    let t = x / h - j;
    let j = j as usize;
    let mut shares = [None, None];
    if j >= 1 {
        shares[0] = Some((rwiv::FreeNode::from_index(j - 1), 1.0 - t));
    }
    if t > 0.0 && j < m.params().cable.elements - 1 {
        shares[1] = Some((rwiv::FreeNode::from_index(j), t));
    }
    let node = shares[0].or(shares[1]).unwrap().0;
    Dashpot {
        point: CablePoint {
            node,
            distance_m: x,
            requested_m: x,
            shares,
        },
        coefficient: c,
    }
}

fn dense(m: &CableRivuletModel, d: Option<&Dashpot>) -> Vec<Complex64> {
    let ds: Vec<Dashpot> = d.into_iter().copied().collect();
    linearize(m, &ds).unwrap().a.eigenvalues().unwrap()
}

fn fast(m: &CableRivuletModel, d: Option<&Dashpot>) -> Vec<Complex64> {
    let blocks = ModalBlocks::of(m).expect("a uniform mesh decouples");
    blocks.eigenvalues(d).expect("the roots are certified")
}

fn largest(z: &[Complex64]) -> f64 {
    z.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn the_bare_cable_mode_by_mode_equals_the_dense_eigenvalues() {
    for (n, u) in [
        (50, 9.0),
        (50, 6.0),
        (50, 14.0),
        (20, 11.2),
        (10, 9.5),
        (2, 9.0),
    ] {
        let m = model(n, u);
        let (f, d) = (fast(&m, None), dense(&m, None));
        assert_eq!(f.len(), 4 * n - 2);
        same_spectrum(&f, &d, 1e-9);
        assert!((largest(&f) - largest(&d)).abs() < 1e-9, "N = {n}, U = {u}");
    }
}

#[test]
fn a_dashpot_mode_by_mode_equals_the_dense_eigenvalues() {
    let m = model(50, 9.0);
    let c_opt = 1.218e5;
    for (x, c) in [
        (3.0, c_opt),
        (3.0, 0.01 * c_opt),
        (3.0, 10.0 * c_opt),
        (3.0, 1000.0 * c_opt),
        (75.0, c_opt),
        (4.1, c_opt),
        (30.0, 3.0 * c_opt),
    ] {
        let d = dashpot(&m, x, c);
        let (f, e) = (fast(&m, Some(&d)), dense(&m, Some(&d)));
        same_spectrum(&f, &e, 1e-9);
        assert!((largest(&f) - largest(&e)).abs() < 1e-9, "x = {x}, c = {c}");
    }
    for u in [6.0, 8.8, 11.3, 14.0] {
        let m = model(50, u);
        let d = dashpot(&m, 3.0, c_opt);
        let (f, e) = (fast(&m, Some(&d)), dense(&m, Some(&d)));
        same_spectrum(&f, &e, 1e-9);
        assert!((largest(&f) - largest(&e)).abs() < 1e-9, "U = {u}");
    }
}

#[test]
fn a_graded_mesh_is_declined() {
    let mut p = Params::default();
    p.cable.elements = 20;
    p.damper.position_m = 4.1;
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    assert!(!m.cable().mesh.is_uniform());
    assert_eq!(ModalBlocks::of(&m).err(), Some(Declined::GradedMesh));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// Any wind speed of the tables, any point, any coefficient from 1e-3 to
    /// 1e3 times the optimum, N from 2 to 29.
    #[test]
    fn any_dashpot_mode_by_mode_equals_the_dense_eigenvalues(
        n in 2usize..30,
        u in 6.0f64..14.0,
        at in 0.01f64..0.99,
        log_c in -3.0f64..3.0,
    ) {
        let m = model(n, u);
        let x = at * m.params().cable.length;
        let d = dashpot(&m, x, 1.218e5 * 10f64.powf(log_c));
        let (f, e) = (fast(&m, Some(&d)), dense(&m, Some(&d)));
        same_spectrum(&f, &e, 1e-9);
        prop_assert!((largest(&f) - largest(&e)).abs() < 1e-9);
    }
}

#[test]
fn the_scan_takes_the_mode_by_mode_route_and_agrees_with_the_dense_one() {
    let data = AeroData::default();
    // N = 50 (uniform, the damper on node 1) and N = 20 (the damper at 3 m
    // inside an element: a graded mesh, the dense route).
    for n in [50, 20] {
        let mut p = Params::default();
        p.cable.elements = n;
        for u in [6.0, 9.0, 11.0, 14.0] {
            for case in [ControlCase::None, ControlCase::Passive, ControlCase::Active] {
                let scan = scan_max_real_part(&p, &data, u, case).unwrap();
                let dense = max_real_part(&p, &data, u, case).unwrap();
                // The route: mode by mode for the bare cable and the damper
                // on the uniform mesh; dense (bit for bit) otherwise.
                let m = CableRivuletModel::assemble(&p, &data, u).unwrap();
                let device = rwiv::control::build(&m, case).unwrap();
                let route = mode_by_mode_max_real_part(&m, device.as_deref());
                match (n, case) {
                    (50, ControlCase::None | ControlCase::Passive) => {
                        assert_eq!(route.ok(), Some(scan), "N = {n}, U = {u}, {case:?}");
                    }
                    (50, _) => assert_eq!(route, Err(Declined::NotOneDashpot)),
                    (_, ControlCase::Active) => {
                        assert_eq!(route, Err(Declined::NotOneDashpot));
                        assert_eq!(scan, dense, "N = {n}, U = {u}, {case:?}");
                    }
                    _ => {
                        assert_eq!(route, Err(Declined::GradedMesh));
                        assert_eq!(scan, dense, "N = {n}, U = {u}, {case:?}");
                    }
                }
                assert!(
                    (scan - dense).abs() <= 1e-8 * dense.abs().max(1.0),
                    "N = {n}, U = {u}, {case:?}: {scan} against {dense}"
                );
            }
        }
    }
    // The bands of the scan are the diagram's (dense) to the scan's tolerance.
    let p = Params::default();
    let speeds = wind_speed_grid(6.0, 14.0, 0.5).unwrap();
    for case in [ControlCase::None, ControlCase::Passive] {
        let scan = band_scan(&p, &data, &speeds, case, 0.01).unwrap();
        let diagram = stability_diagram(&p, &data, &speeds, case, 1).unwrap();
        assert_eq!(scan.bands.len(), 1);
        assert_eq!(scan.bands.len(), diagram.bands.len());
        for (a, b) in scan.bands.iter().zip(&diagram.bands) {
            assert!(
                (a.from_mps - b.from_mps).abs() <= 0.01,
                "{a:?} against {b:?}"
            );
            assert!((a.to_mps - b.to_mps).abs() <= 0.01, "{a:?} against {b:?}");
        }
        for (a, b) in scan.max_real_part.iter().zip(&diagram.max_real_part) {
            assert!((a - b).abs() <= 1e-8 * b.abs().max(1.0), "{a} against {b}");
        }
    }
}
