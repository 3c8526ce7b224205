//! Modal decomposition (residuals, bi-orthonormality), modal pole placement (Eq. 12)
//! checked by recomputing eig(A - b k), against Ackermann's formula on a small
//! system, its refusals, and the active controller on the nonlinear system.

use faer::Mat;
use nalgebra::{DMatrix, DVector};
use rwiv::control::{ControlError, Device, PassiveDamper, design_active, place_poles};
use rwiv::modal::{
    Complex64, ModeKind, classify, decompose, decompose_state_space, find_cable_mode,
};
use rwiv::{
    AeroData, CableRivuletModel, ControlCase, ModeSelection, Params, RwivError, UnstableTag,
    linearize, sweep,
};

fn model(n: usize, u0: f64) -> CableRivuletModel {
    let mut p = Params::default();
    p.cable.elements = n;
    CableRivuletModel::assemble(&p, &AeroData::default(), u0).unwrap()
}

fn max_abs(m: &Mat<f64>) -> f64 {
    let mut s = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s = s.max(m[(i, j)].abs());
        }
    }
    s
}

/// Greedy nearest matching of `b` to `a`, each used once; the largest relative
/// distance (so no reliance on eigenvalue order).
fn match_sets(a: &[Complex64], b: &[Complex64]) -> f64 {
    let mut free: Vec<Complex64> = b.to_vec();
    let mut worst = 0.0f64;
    for &z in a {
        let (k, d) = free
            .iter()
            .enumerate()
            .map(|(k, w)| (k, (w - z).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        worst = worst.max(d / z.norm().max(1e-12));
        free.swap_remove(k);
    }
    worst
}

#[test]
fn decomposition_residuals_are_at_rounding_level() {
    for (n, u0) in [(10, 9.0), (50, 9.0), (50, 13.0)] {
        let m = model(n, u0);
        let damper = PassiveDamper::design(&m).unwrap();
        let lin = linearize(&m, std::slice::from_ref(&damper.dashpot)).unwrap();
        let d = decompose(lin.a.as_ref()).unwrap();
        let nz = lin.a.nrows();
        let tol = f64::EPSILON * (nz as f64).sqrt();
        let a_norm = max_abs(&lin.a) * nz as f64;
        let (mut right, mut left, mut bio) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..nz {
            let lam = d.eigenvalues[j];
            let phi_norm: f64 = (0..nz)
                .map(|i| d.right[(i, j)].norm_sqr())
                .sum::<f64>()
                .sqrt();
            let psi_norm: f64 = (0..nz)
                .map(|i| d.left[(i, j)].norm_sqr())
                .sum::<f64>()
                .sqrt();
            for i in 0..nz {
                // A Phi_j - lambda_j Phi_j and Psi_j^T A - lambda_j Psi_j^T.
                let ap: Complex64 = (0..nz).map(|k| d.right[(k, j)] * lin.a[(i, k)]).sum();
                right = right.max((ap - lam * d.right[(i, j)]).norm() / (a_norm * phi_norm));
                let pa: Complex64 = (0..nz).map(|k| d.left[(k, j)] * lin.a[(k, i)]).sum();
                left = left.max((pa - lam * d.left[(i, j)]).norm() / (a_norm * psi_norm));
            }
            for k in (0..nz).step_by(7) {
                let dot: Complex64 = (0..nz).map(|i| d.left[(i, j)] * d.right[(i, k)]).sum();
                let expected = if j == k { 1.0 } else { 0.0 };
                bio = bio.max((dot - expected).norm());
            }
        }
        // Measured: right ~1e-17, left ~2e-16 (relative), Psi^T Phi - I ~1e-10: the
        // ~50 nearly equal rivulet eigenvalues make Phi ill-conditioned, and the
        // left vectors inherit its condition number.
        assert!(
            right < tol,
            "N = {n}, {u0} m/s: right residual {right:e} (tol {tol:e})"
        );
        assert!(
            left < 100.0 * tol,
            "N = {n}, {u0} m/s: left residual {left:e}"
        );
        assert!(bio < 1e-8, "N = {n}, {u0} m/s: Psi^T Phi - I = {bio:e}");
    }
}

#[test]
fn eigenvalues_match_an_independent_solver() {
    // nalgebra's real Schur form, a different code path from faer's.
    let m = model(12, 9.0);
    let lin = linearize(&m, &[]).unwrap();
    let nz = lin.a.nrows();
    let a = DMatrix::from_fn(nz, nz, |i, j| lin.a[(i, j)]);
    let theirs: Vec<Complex64> = a
        .complex_eigenvalues()
        .iter()
        .map(|z| Complex64::new(z.re, z.im))
        .collect();
    let ours = decompose(lin.a.as_ref()).unwrap().eigenvalues;
    assert!(match_sets(&ours, &theirs) < 1e-9);
}

#[test]
fn the_first_mode_is_unstable_at_9_m_s_and_is_placed_at_the_target() {
    let m = model(50, 9.0);
    let d = design_active(&m).unwrap();
    let cl = d.verify_closed_loop().unwrap();
    let mode1 = &d.controlled_modes[0];
    assert_eq!(mode1.cable_mode, 1);
    assert_eq!(mode1.kind, ModeKind::Cable);
    assert!(
        mode1.re > 0.0,
        "open-loop mode 1: {} + {}i",
        mode1.re,
        mode1.im
    );
    // Targets at zeta = 0.5 % at the pair's natural frequency.
    let wn = mode1.natural_frequency_rad_s;
    let t = d.placement.targets[0];
    assert!((-t.re / t.norm() - 0.005).abs() < 1e-12 && (t.norm() - wn).abs() < 1e-12 * wn);
    // eig(A - b k): the targets to 1e-8 relative, every other eigenvalue unchanged.
    let controlled: Vec<Complex64> = d
        .placement
        .controlled
        .iter()
        .map(|&j| d.decomposition.eigenvalues[j])
        .collect();
    let others: Vec<Complex64> = d
        .decomposition
        .eigenvalues
        .iter()
        .copied()
        .filter(|z| !controlled.contains(z))
        .collect();
    let mut expected = d.placement.targets.clone();
    expected.extend(&others);
    assert_eq!(expected.len(), cl.eigenvalues.len());
    let worst = match_sets(&expected, &cl.eigenvalues);
    assert!(
        worst < 1e-8,
        "closed loop differs from targets + untouched eigenvalues by {worst:e}"
    );
    assert!(
        d.placement.gain_imag_ratio < 1e-10,
        "Im k / Re k = {:e}",
        d.placement.gain_imag_ratio
    );
    // The report helpers agree with the matching above.
    assert!(cl.max_relative_shift_of_uncontrolled < 1e-8);
    // Modes 2 and 3 stay unstable (only mode 1 is controlled): the check lists them.
    let uncontrolled_unstable = others.iter().filter(|z| z.re > 0.0).count();
    assert_eq!(cl.unstable.len(), uncontrolled_unstable);
    assert!(uncontrolled_unstable >= 4, "{uncontrolled_unstable}");
    for (t, c) in d.placement.targets.iter().zip(&cl.at_targets) {
        assert!((t - c).norm() < 1e-8 * t.norm());
    }
    assert!(d.placement.gain.iter().all(|g| g.is_finite()));
}

#[test]
fn the_design_survives_the_dense_rivulet_cluster_at_400_elements() {
    // At N = 400 the 400 nearly equal rivulet oscillators make the raw
    // eigenvectors' condition 5e16, beyond the defective limit: only the
    // cluster repair makes the design possible. (Was `rwiv poles --wind 9
    // --elements 400` in the CLI tests; here it runs beside this binary's
    // other tests instead of alone for 40 s, issue 23, finding 19.)
    let m = model(400, 9.0);
    let d = design_active(&m).unwrap();
    assert_eq!(d.controlled_modes[0].cable_mode, 1);
    assert_eq!(d.controlled_modes[0].kind, ModeKind::Cable);
    d.verify_closed_loop().unwrap();
}

#[test]
fn several_modes_and_explicit_poles() {
    let mut p = Params::default();
    p.cable.elements = 20;
    p.control.modal.modes = ModeSelection::Modes(vec![1, 2]);
    p.control.modal.target_damping_ratio = rwiv::DampingTarget::PerMode(vec![0.01, 0.02]);
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.5).unwrap();
    let d = design_active(&m).unwrap();
    assert_eq!(d.placement.targets.len(), 4);
    let zetas: Vec<f64> = d
        .placement
        .targets
        .iter()
        .map(|t| -t.re / t.norm())
        .collect();
    assert!(
        (zetas[0] - 0.01).abs() < 1e-12 && (zetas[2] - 0.02).abs() < 1e-12,
        "{zetas:?}"
    );
    let cl = d.verify_closed_loop().unwrap().eigenvalues;
    for t in &d.placement.targets {
        assert!(match_sets(&[*t], &cl) < 1e-8);
    }
    p.control.modal.target_poles = Some(vec![[-0.5, 3.0], [-0.5, -3.0], [-1.0, 4.5], [-1.0, -4.5]]);
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.5).unwrap();
    let cl = design_active(&m)
        .unwrap()
        .verify_closed_loop()
        .unwrap()
        .eigenvalues;
    for t in [Complex64::new(-0.5, 3.0), Complex64::new(-1.0, -4.5)] {
        assert!(match_sets(&[t], &cl) < 1e-8);
    }
}

#[test]
fn unstable_selection_leaves_no_unstable_closed_loop_eigenvalue() {
    let mut p = Params::default();
    p.control.modal.modes = ModeSelection::Named(UnstableTag::Unstable);
    for u0 in [9.0, 10.0] {
        let m = CableRivuletModel::assemble(&p, &AeroData::default(), u0).unwrap();
        let d = design_active(&m).unwrap();
        let expected = if u0 == 9.0 { 3 } else { 1 };
        assert_eq!(
            d.controlled_modes.len(),
            expected,
            "{u0} m/s: unstable pairs"
        );
        let worst = d
            .verify_closed_loop()
            .unwrap()
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .fold(f64::MIN, f64::max);
        assert!(worst < 0.0, "{u0} m/s: closed-loop max Re = {worst}");
        let open_worst = d
            .decomposition
            .eigenvalues
            .iter()
            .map(|z| z.re)
            .fold(f64::MIN, f64::max);
        assert!(open_worst > 0.0);
    }
    // At 7 m/s the cable is stable: nothing to control.
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 7.0).unwrap();
    assert!(matches!(
        design_active(&m),
        Err(RwivError::Control(ControlError::NothingUnstable))
    ));
}

/// Ackermann's formula k = e_n^T C^-1 Delta(A) for the full desired spectrum.
fn ackermann(a: &DMatrix<f64>, b: &DVector<f64>, poles: &[Complex64]) -> DVector<f64> {
    let n = a.nrows();
    // Real coefficients of prod (s - p).
    let mut coeffs = vec![Complex64::new(1.0, 0.0)];
    for &p in poles {
        let mut next = vec![Complex64::new(0.0, 0.0); coeffs.len() + 1];
        for (i, &c) in coeffs.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * p;
        }
        coeffs = next;
    }
    let mut delta = DMatrix::<f64>::zeros(n, n);
    for c in &coeffs {
        delta = &delta * a + DMatrix::<f64>::identity(n, n) * c.re;
    }
    let mut ctrb = DMatrix::<f64>::zeros(n, n);
    let mut col = b.clone();
    for j in 0..n {
        ctrb.set_column(j, &col);
        col = a * &col;
    }
    let mut en = DVector::<f64>::zeros(n);
    en[n - 1] = 1.0;
    let row = ctrb.transpose().lu().solve(&en).expect("controllable");
    delta.transpose() * row
}

#[test]
fn modal_gains_equal_ackermann_on_a_small_system() {
    // Single-input pole placement is unique on a controllable system: with the
    // untouched eigenvalues kept, Ackermann's formula must give the same gain.
    // At N = 2 the antisymmetric rivulet pattern (theta1 = -theta2) loads no node
    // and is driven equally on both elements: it is uncontrollable, so Ackermann
    // runs on the 4-state controllable part in coordinates
    // [u1, theta_s, u1', theta_s'] with theta_{1,2} = theta_s +- theta_a.
    // The actuator at midspan, the free node: the mesh stays uniform (a port
    // at 3 m would make its two elements unequal, and the antisymmetric
    // pattern would load the node).
    let mut p = Params::default();
    p.cable.elements = 2;
    p.damper.position_m = 75.0;
    for u0 in [9.0, 10.0] {
        let m = CableRivuletModel::assemble(&p, &AeroData::default(), u0).unwrap();
        let lin = linearize(&m, &[]).unwrap();
        let d = decompose_state_space(&lin).unwrap();
        let modes = classify(&d).unwrap();
        let mode1 = find_cable_mode(&modes, 1).unwrap();
        let controlled = [mode1.index, mode1.conjugate.unwrap()];
        let wn = mode1.natural_frequency_rad_s;
        let up = Complex64::new(-0.05 * wn, wn * (1.0f64 - 0.0025).sqrt());
        let targets = [up, up.conj()];
        let ours = place_poles(&d, &lin.b, &controlled, &targets, lin.actuator.node).unwrap();

        // z = T z' with z' = [u1, ts, ta, u1', ts', ta'].
        let t = DMatrix::from_row_slice(
            6,
            6,
            &[
                1., 0., 0., 0., 0., 0., //
                0., 1., 1., 0., 0., 0., //
                0., 1., -1., 0., 0., 0., //
                0., 0., 0., 1., 0., 0., //
                0., 0., 0., 0., 1., 1., //
                0., 0., 0., 0., 1., -1.,
            ],
        );
        let t_inv = t.clone().try_inverse().unwrap();
        let a = DMatrix::from_fn(6, 6, |i, j| lin.a[(i, j)]);
        let a_t = &t_inv * &a * &t;
        let b_t = &t_inv * DVector::from_vec(lin.b.clone());
        let keep = [0usize, 1, 3, 4];
        let drop = [2usize, 5];
        // The antisymmetric part is decoupled and unforced.
        for &i in &keep {
            for &j in &drop {
                assert!(
                    a_t[(i, j)].abs() < 1e-9 * a_t.amax(),
                    "A'[{i},{j}] = {}",
                    a_t[(i, j)]
                );
            }
        }
        for &j in &drop {
            assert!(b_t[j].abs() < 1e-12 * b_t.amax());
        }
        let a_sub = DMatrix::from_fn(4, 4, |i, j| a_t[(keep[i], keep[j])]);
        let b_sub = DVector::from_fn(4, |i, _| b_t[keep[i]]);
        // Spectrum: the targets plus the sub-system's other (rivulet) pair.
        let sub_eigs: Vec<Complex64> = a_sub
            .complex_eigenvalues()
            .iter()
            .map(|z| Complex64::new(z.re, z.im))
            .collect();
        let mut spectrum = targets.to_vec();
        for z in sub_eigs {
            if (z - d.eigenvalues[controlled[0]]).norm() > 1e-6
                && (z - d.eigenvalues[controlled[1]]).norm() > 1e-6
            {
                spectrum.push(z);
            }
        }
        assert_eq!(spectrum.len(), 4);
        let k_sub = ackermann(&a_sub, &b_sub, &spectrum);
        // Back to the original state: k z = k' z' = k' T^-1 z.
        let mut k_t = DVector::<f64>::zeros(6);
        for (i, &ki) in keep.iter().enumerate() {
            k_t[ki] = k_sub[i];
        }
        let theirs = t_inv.transpose() * k_t;
        let scale = theirs.amax();
        for i in 0..6 {
            assert!(
                (ours.gain[i] - theirs[i]).abs() <= 1e-8 * scale,
                "{u0} m/s, k[{i}]: modal {} vs Ackermann {}",
                ours.gain[i],
                theirs[i]
            );
        }
    }
}

#[test]
fn bad_designs_are_refused() {
    let m = model(10, 9.0);
    let lin = linearize(&m, &[]).unwrap();
    let d = decompose_state_space(&lin).unwrap();
    let modes = classify(&d).unwrap();
    let m1 = find_cable_mode(&modes, 1).unwrap();
    let (j, jc) = (m1.index, m1.conjugate.unwrap());
    let t = Complex64::new(-0.1, 3.0);
    let node = lin.actuator.node;
    // One member of a pair only.
    let e = place_poles(&d, &lin.b, &[j], &[Complex64::new(-1.0, 0.0)], node).unwrap_err();
    assert!(matches!(e, ControlError::NotConjugateClosed(_)), "{e}");
    // Targets not closed under conjugation.
    let e = place_poles(&d, &lin.b, &[j, jc], &[t, t], node).unwrap_err();
    assert!(
        matches!(
            e,
            ControlError::TargetsNotConjugateClosed(_) | ControlError::RepeatedTarget(_)
        ),
        "{e}"
    );
    let e = place_poles(&d, &lin.b, &[j, jc], &[t, Complex64::new(-0.2, -3.0)], node).unwrap_err();
    assert!(
        matches!(e, ControlError::TargetsNotConjugateClosed(_)),
        "{e}"
    );
    // Repeated targets (a closed set with a repeat).
    let r = Complex64::new(-1.0, 0.0);
    let e = place_poles(&d, &lin.b, &[j, jc], &[r, r], node).unwrap_err();
    assert!(matches!(e, ControlError::RepeatedTarget(_)), "{e}");
    // Wrong count.
    let e = place_poles(&d, &lin.b, &[j, jc], &[t], node).unwrap_err();
    assert!(matches!(e, ControlError::CountMismatch { .. }), "{e}");
    // An actuator that cannot push: b = 0.
    let zero = vec![0.0; lin.b.len()];
    let e = place_poles(&d, &zero, &[j, jc], &[t, t.conj()], node).unwrap_err();
    assert!(matches!(e, ControlError::Uncontrollable { .. }), "{e}");
    assert!(e.to_string().contains("uncontrollable"));
    // Through the parameters: a damping list of the wrong length.
    let mut p = Params::default();
    p.cable.elements = 10;
    p.control.modal.target_damping_ratio = rwiv::DampingTarget::PerMode(vec![0.01, 0.02]);
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let e = design_active(&m).unwrap_err();
    assert!(
        e.to_string().contains("2 values for 1 selected modes"),
        "{e}"
    );
    // A mode number beyond the model.
    p.control.modal.modes = ModeSelection::Modes(vec![10]);
    let e = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap_err();
    assert!(e.to_string().contains("`control.modes` = 10"), "{e}");
}

#[test]
fn active_beats_passive_beats_nothing_from_9_to_11_m_s() {
    let speeds = [9.0, 9.5, 10.0, 10.5, 11.0];
    let cases = [ControlCase::None, ControlCase::Passive, ControlCase::Active];
    let points = sweep(
        &Params::default(),
        &AeroData::default(),
        &speeds,
        &cases,
        &|_| {},
    )
    .unwrap();
    let steady = |u: f64, c: ControlCase| {
        points
            .iter()
            .find(|p| p.wind_speed == u && p.case == c)
            .unwrap()
            .result
            .as_ref()
            .unwrap()
            .steady_midspan_m
    };
    for u in speeds {
        let (none, passive, active) = (
            steady(u, ControlCase::None),
            steady(u, ControlCase::Passive),
            steady(u, ControlCase::Active),
        );
        assert!(
            active < passive && passive < none,
            "{u} m/s: active {active}, passive {passive}, none {none}"
        );
    }
    let ratio = steady(9.0, ControlCase::Active) / steady(9.0, ControlCase::None);
    assert!(ratio < 0.15, "active / uncontrolled at 9 m/s = {ratio}");
}

#[test]
fn the_controller_never_takes_damping_away() {
    // At 7 m/s mode 1 has ~8 % damping open loop: the 0.5 % target is left alone
    // and the controller applies no force; with only_add_damping = false it is
    // placed at 0.5 % (lower damping) as asked.
    let mut p = Params::default();
    p.cable.elements = 20;
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 7.0).unwrap();
    let d = design_active(&m).unwrap();
    assert!(d.controlled_modes.is_empty());
    assert_eq!(d.already_damped.len(), 1);
    assert!(
        d.already_damped[0].damping_ratio > 0.05,
        "{}",
        d.already_damped[0].damping_ratio
    );
    assert!(d.placement.gain.iter().all(|&g| g == 0.0));
    assert!(d.controller.describe().contains("no force"));
    p.control.modal.only_add_damping = false;
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 7.0).unwrap();
    let d = design_active(&m).unwrap();
    assert_eq!(d.controlled_modes.len(), 1);
    let t = d.placement.targets[0];
    assert!((-t.re / t.norm() - 0.005).abs() < 1e-12);
    let cl = d.verify_closed_loop().unwrap().eigenvalues;
    assert!(match_sets(&[t], &cl) < 1e-8);
}

/// With clusters of equal eigenvalues (still air: N identical rivulet
/// oscillators; N = 350 in wind: a dense rivulet band) the decomposition is
/// block-diagonal: `Psi^T Phi = I` and `Psi^T A Phi` vanishes outside the
/// clusters, eigenvector residuals stay at rounding level outside them, and the
/// cable mode 1 is found.
#[test]
fn clusters_of_equal_eigenvalues_decompose_block_diagonally() {
    for (n, u0) in [(50, 0.0), (350, 9.0)] {
        let m = model(n, u0);
        let lin = linearize(&m, &[]).unwrap();
        let d = decompose_state_space(&lin).unwrap();
        assert!(
            d.condition < 1e8,
            "N = {n}, {u0} m/s: condition {:e}",
            d.condition
        );
        let nz = lin.a.nrows();
        let a = Mat::<Complex64>::from_fn(nz, nz, |i, j| Complex64::new(lin.a[(i, j)], 0.0));
        let a_norm = max_abs(&lin.a) * nz as f64;
        let bio = d.left.transpose() * &d.right;
        let ap = &a * &d.right;
        let block = d.left.transpose() * &ap;
        let (mut worst_bio, mut worst_off, mut worst_res) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..nz {
            let lam = d.eigenvalues[j];
            let in_cluster =
                |k: usize| (d.eigenvalues[k] - lam).norm() <= 1e-3 * lam.norm().max(1e-12);
            let clustered = (0..nz).any(|k| k != j && in_cluster(k));
            for k in 0..nz {
                let expected = if j == k { 1.0 } else { 0.0 };
                worst_bio = worst_bio.max((bio[(k, j)] - expected).norm());
                if !in_cluster(k) {
                    worst_off = worst_off.max(block[(k, j)].norm() / a_norm);
                }
            }
            if !clustered {
                let norm: f64 = (0..nz)
                    .map(|i| d.right[(i, j)].norm_sqr())
                    .sum::<f64>()
                    .sqrt();
                for i in 0..nz {
                    let r = ap[(i, j)] - lam * d.right[(i, j)];
                    worst_res = worst_res.max(r.norm() / (a_norm * norm));
                }
            }
        }
        assert!(
            worst_bio < 1e-8,
            "N = {n}, {u0} m/s: Psi^T Phi - I = {worst_bio:e}"
        );
        assert!(
            worst_off < 1e-10,
            "N = {n}, {u0} m/s: off-block {worst_off:e}"
        );
        assert!(
            worst_res < 1e-12,
            "N = {n}, {u0} m/s: residual {worst_res:e}"
        );
        let modes = classify(&d).unwrap();
        assert!(find_cable_mode(&modes, 1).is_some(), "N = {n}, {u0} m/s");
    }
    // A Jordan block is no cluster to repair: refused by name.
    let jordan = faer::mat![[1.0, 1.0], [0.0, 1.0]];
    let e = decompose(jordan.as_ref()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("A is defective: the 2 eigenvalues at 1.000000"),
        "{e}"
    );
}
