//! Unit tests of `rwiv_core::optimize` (BFGS with weak Wolfe, gradient
//! sampling, the least-norm point of a hull) on smooth and nonsmooth
//! functions with known minima.

use rwiv::optimize::{MinimizeOptions, min_norm_hull, minimize};

#[test]
fn bfgs_finds_the_minimum_of_a_smooth_quadratic() {
    // f = (x - 1)^2 + 10 (y + 2)^2.
    let mut f = |x: &[f64]| {
        let (a, b) = (x[0] - 1.0, x[1] + 2.0);
        (a * a + 10.0 * b * b, vec![2.0 * a, 20.0 * b])
    };
    let m = minimize(
        &mut f,
        &[5.0, 5.0],
        &MinimizeOptions::default(),
        &mut |_| true,
    );
    assert!(
        (m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] + 2.0).abs() < 1e-6,
        "{:?}",
        m.x
    );
}

#[test]
fn bfgs_and_sampling_minimise_a_nonsmooth_max() {
    // f = max(|x|, |y|) + 0.1 (x + y): minimum 0 at the origin (a kink).
    let mut f = |x: &[f64]| {
        let lin = 0.1 * (x[0] + x[1]);
        if x[0].abs() >= x[1].abs() {
            (x[0].abs() + lin, vec![x[0].signum() + 0.1, 0.1])
        } else {
            (x[1].abs() + lin, vec![0.1, x[1].signum() + 0.1])
        }
    };
    let m = minimize(
        &mut f,
        &[3.0, -2.0],
        &MinimizeOptions::default(),
        &mut |_| true,
    );
    assert!(m.f < 1e-6, "f = {} at {:?} ({:?})", m.f, m.x, m.stop);
}

#[test]
fn the_least_norm_hull_point_of_two_opposite_gradients_is_their_balance() {
    let d = min_norm_hull(&[vec![1.0, 1.0], vec![-1.0, 1.0]]);
    assert!(d[0].abs() < 1e-9 && (d[1] - 1.0).abs() < 1e-9, "{d:?}");
}

#[test]
fn an_infinite_trial_is_a_failed_decrease_not_a_step() {
    // f = x^2 on x > -1, +inf beyond: from 3 the search must not jump out.
    let mut f = |x: &[f64]| {
        if x[0] <= -1.0 {
            (f64::INFINITY, vec![0.0])
        } else {
            (x[0] * x[0], vec![2.0 * x[0]])
        }
    };
    let m = minimize(&mut f, &[3.0], &MinimizeOptions::default(), &mut |_| true);
    assert!(m.f.is_finite() && m.x[0].abs() < 1e-6, "{:?}", m.x);
}
