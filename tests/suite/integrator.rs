//! The Dormand-Prince integrator against exact solutions, its observed orders, and a
//! step-for-step cross-check against an independent DOPRI5 (the `ode_solvers`
//! crate, a port of Hairer's Fortran code).

use std::cell::RefCell;

use rwiv::exact::{ExponentialDecay, HarmonicOscillator};
use rwiv::integrate::{IntegrateError, StepControl};
use rwiv::{AeroData, CableRivuletModel, OdeSystem, Params, SolverOptions, dopri5};

fn opts(rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        rtol,
        atol,
        ..SolverOptions::default()
    }
}

/// RMS of the error scaled by `atol + rtol |y|`, with `|y|` the norm of the exact
/// state (for an oscillator, its amplitude; scipy's `compute_error` uses the
/// component, which is atol-dominated at every zero crossing).
fn scaled_error(y: &[f64], exact: &[f64], rtol: f64, atol: f64) -> f64 {
    let norm = exact.iter().map(|v| v * v).sum::<f64>().sqrt();
    let s: f64 = y
        .iter()
        .zip(exact)
        .map(|(a, b)| ((a - b) / (atol + rtol * norm)).powi(2))
        .sum();
    (s / y.len() as f64).sqrt()
}

#[test]
fn harmonic_oscillator_within_a_tolerance_scaled_error() {
    let mut sys = HarmonicOscillator { omega: 2.0 };
    for (rtol, atol) in [(1e-6, 1e-9), (1e-8, 1e-11), (1e-10, 1e-13)] {
        let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.1).collect();
        let mut y = [1.0, 0.5];
        let mut worst: f64 = 0.0;
        dopri5(
            &mut sys,
            0.0,
            &mut y,
            10.0,
            &times,
            &opts(rtol, atol),
            |t, yt| {
                let ex = sys_exact(t);
                worst = worst.max(scaled_error(yt, &ex, rtol, atol));
            },
        )
        .unwrap();
        // Over 3 periods the global error stays within a few tolerance units
        // (scipy's test_ivp uses < 5 for its problems).
        assert!(worst < 5.0, "rtol {rtol}: scaled error {worst}");
        assert!(scaled_error(&y, &sys_exact(10.0), rtol, atol) < 5.0);
    }
    fn sys_exact(t: f64) -> [f64; 2] {
        HarmonicOscillator { omega: 2.0 }.exact([1.0, 0.5], t)
    }
}

#[test]
fn exponential_decay_within_a_tolerance_scaled_error() {
    let exact = ExponentialDecay { rate: 0.7, dim: 3 };
    let mut sys = exact;
    let (rtol, atol) = (1e-7, 1e-10);
    let y0 = [1.0, -2.0, 1e-3];
    let mut y = y0;
    let times: Vec<f64> = (0..=40).map(|i| i as f64 * 0.25).collect();
    let mut n_out = 0;
    let stats = dopri5(
        &mut sys,
        0.0,
        &mut y,
        10.0,
        &times,
        &opts(rtol, atol),
        |t, yt| {
            let ex: Vec<f64> = y0.iter().map(|&v| exact.exact(v, t)).collect();
            assert!(scaled_error(yt, &ex, rtol, atol) < 5.0, "t = {t}");
            n_out += 1;
        },
    )
    .unwrap();
    assert_eq!(n_out, 41);
    assert!(stats.n_accepted > 10 && stats.n_rhs == 6 * (stats.n_accepted + stats.n_rejected) + 2);
}

/// Error at t = 2 of the oscillator with a fixed step.
fn fixed_step_error(h: f64) -> f64 {
    let mut sys = HarmonicOscillator { omega: 3.0 };
    let mut y = [1.0, 0.0];
    let o = SolverOptions {
        step_control: StepControl::Fixed(h),
        ..SolverOptions::default()
    };
    dopri5(&mut sys, 0.0, &mut y, 2.0, &[], &o, |_, _| {}).unwrap();
    let ex = sys.exact([1.0, 0.0], 2.0);
    ((y[0] - ex[0]).powi(2) + (y[1] - ex[1]).powi(2)).sqrt()
}

#[test]
fn fixed_steps_show_order_5() {
    // Measured: 5.38, 5.23, 5.12, 5.08 for h = 0.1 ... 0.0125 (omega h = 0.3 ... 0.04):
    // the next error term fades slowly, so test where it is small.
    for h in [0.025, 0.0125] {
        let order = (fixed_step_error(h) / fixed_step_error(h / 2.0)).log2();
        assert!(
            (order - 5.0).abs() < 0.15,
            "h = {h}: observed order {order}"
        );
    }
}

/// Local errors of one step of size h: (at the end, of the dense output at h/2).
fn one_step_errors(h: f64) -> (f64, f64) {
    let mut sys = HarmonicOscillator { omega: 1.0 };
    let mut y = [1.0, 0.0];
    let o = SolverOptions {
        step_control: StepControl::Fixed(h),
        ..SolverOptions::default()
    };
    let mut mid = [0.0; 2];
    dopri5(&mut sys, 0.0, &mut y, h, &[0.5 * h], &o, |_, yt| {
        mid.copy_from_slice(yt)
    })
    .unwrap();
    let err = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    (
        err(y, sys.exact([1.0, 0.0], h)),
        err(mid, sys.exact([1.0, 0.0], 0.5 * h)),
    )
}

#[test]
fn dense_output_has_order_4() {
    // Local error: O(h^6) at the step end (order 5), O(h^5) inside (order-4 interpolant).
    for h in [0.4, 0.2, 0.1] {
        let (end1, mid1) = one_step_errors(h);
        let (end2, mid2) = one_step_errors(h / 2.0);
        let p_end = (end1 / end2).log2();
        let p_mid = (mid1 / mid2).log2();
        assert!(
            (p_end - 6.0).abs() < 0.2,
            "h = {h}: end local order {p_end}"
        );
        assert!(
            (p_mid - 5.0).abs() < 0.2,
            "h = {h}: dense local order {p_mid}"
        );
    }
    // And over many adaptive steps the interpolated values are as good as the steps.
    let exact = HarmonicOscillator { omega: 2.0 };
    let mut sys = exact;
    let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    let mut y = [1.0, 0.0];
    let (rtol, atol) = (1e-8, 1e-11);
    dopri5(
        &mut sys,
        0.0,
        &mut y,
        10.0,
        &times,
        &opts(rtol, atol),
        |t, yt| {
            assert!(
                scaled_error(yt, &exact.exact([1.0, 0.0], t), rtol, atol) < 5.0,
                "t = {t}"
            );
        },
    )
    .unwrap();
}

// ---- cross-check against ode_solvers::Dopri5 ------------------------------------------

type State = ode_solvers::DVector<f64>;

/// Adapts any OdeSystem to ode_solvers' `System` (which takes `&self`).
struct Adapter<S>(RefCell<S>);

impl<S: OdeSystem> ode_solvers::System<f64, State> for Adapter<S> {
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        self.0.borrow_mut().rhs(t, y.as_slice(), dy.as_mut_slice());
    }
}

/// Van der Pol, mu = 5: nonlinear and mildly stiff, many rejections.
struct VanDerPol;

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = 5.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
}

/// Runs both integrators; returns (ours, theirs): final state, accepted, rejected, rhs.
fn both<S: OdeSystem>(
    mut ours: S,
    theirs: S,
    y0: &[f64],
    t_end: f64,
    rtol: f64,
    atol: f64,
) -> (
    (Vec<f64>, rwiv::Stats),
    (Vec<f64>, ode_solvers::dop_shared::Stats),
) {
    let mut y = y0.to_vec();
    let stats = dopri5(
        &mut ours,
        0.0,
        &mut y,
        t_end,
        &[],
        &opts(rtol, atol),
        |_, _| {},
    )
    .unwrap();
    let mut stepper = ode_solvers::Dopri5::from_param(
        Adapter(RefCell::new(theirs)),
        0.0,
        t_end,
        t_end,
        State::from_vec(y0.to_vec()),
        rtol,
        atol,
        0.9,
        0.04,
        0.2,
        10.0,
        t_end,
        0.0,
        u32::MAX,
        u32::MAX,
        ode_solvers::dop_shared::OutputType::Sparse,
    );
    let their_stats = stepper.integrate().unwrap();
    let their_y = stepper.y_out().last().unwrap().as_slice().to_vec();
    ((y, stats), (their_y, their_stats))
}

#[test]
fn matches_an_independent_dopri5_step_for_step_on_van_der_pol() {
    let ((y, s), (ty, ts)) = both(VanDerPol, VanDerPol, &[2.0, 0.0], 20.0, 1e-7, 1e-9);
    assert_eq!(s.n_accepted, u64::from(ts.accepted_steps));
    assert_eq!(s.n_rejected, u64::from(ts.rejected_steps));
    // ode_solvers evaluates f(t0, y0) twice (in its starting-step estimate and again).
    assert_eq!(s.n_rhs + 1, u64::from(ts.num_eval));
    assert!(
        s.n_rejected > 10,
        "a test with rejections: {}",
        s.n_rejected
    );
    for (a, b) in y.iter().zip(&ty) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn matches_an_independent_dopri5_on_the_cable_rivulet_system() {
    let mut p = Params::default();
    p.cable.elements = 10;
    let data = AeroData::default();
    let model = CableRivuletModel::assemble(&p, &data, 9.0).unwrap();
    let z0 = model.initial_state();
    let ((y, s), (ty, ts)) = both(
        model.system(None),
        model.system(None),
        &z0,
        30.0,
        1e-6,
        1e-9,
    );
    // The same arithmetic step for step: identical counts over 2,000+ steps of a
    // nonlinear 38-state system (ode_solvers evaluates f(t0, y0) once more).
    assert_eq!(s.n_accepted, u64::from(ts.accepted_steps));
    assert_eq!(s.n_rejected, u64::from(ts.rejected_steps));
    assert_eq!(s.n_rhs + 1, u64::from(ts.num_eval));
    assert!(s.n_accepted > 2000 && s.n_rejected > 100, "{s:?}");
    let scale = ty.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in y.iter().zip(&ty) {
        assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b} (scale {scale})");
    }
}

// ---- failures are errors with the time, never panics ------------------------------------

struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0]; // y = 1/(1 - t): singular at t = 1
    }
}

struct NanAfter(f64);
impl OdeSystem for NanAfter {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) {
        dy[0] = if t > self.0 { f64::NAN } else { 1.0 };
    }
}

#[test]
fn failures_are_reported_with_their_time() {
    let mut y = [1.0];
    match dopri5(
        &mut BlowUp,
        0.0,
        &mut y,
        2.0,
        &[],
        &opts(1e-6, 1e-9),
        |_, _| {},
    ) {
        Err(IntegrateError::StepSizeTooSmall { time, .. })
        | Err(IntegrateError::NonFiniteState { time }) => {
            assert!((time - 1.0).abs() < 1e-3, "stopped at {time}")
        }
        other => panic!("expected a step-size or non-finite failure, got {other:?}"),
    }

    let mut y = [0.0];
    let err = dopri5(
        &mut NanAfter(0.5),
        0.0,
        &mut y,
        1.0,
        &[],
        &opts(1e-6, 1e-9),
        |_, _| {},
    )
    .unwrap_err();
    match err {
        IntegrateError::NonFiniteState { time } => assert!((0.4..=0.5).contains(&time), "{time}"),
        other => panic!("{other:?}"),
    }

    let mut sys = HarmonicOscillator { omega: 1.0 };
    let mut y = [1.0, 0.0];
    let o = SolverOptions {
        max_steps: 10,
        ..opts(1e-10, 1e-12)
    };
    let err = dopri5(&mut sys, 0.0, &mut y, 100.0, &[], &o, |_, _| {}).unwrap_err();
    assert!(
        matches!(err, IntegrateError::MaxStepsExceeded { max_steps: 10, time } if time > 0.0 && time < 100.0)
    );
    assert!(err.to_string().contains("max_steps"), "{err}");

    for bad in [opts(0.0, 1e-9), opts(1e-6, -1.0), opts(f64::NAN, 1e-9)] {
        let mut y = [1.0, 0.0];
        let err = dopri5(&mut sys, 0.0, &mut y, 1.0, &[], &bad, |_, _| {}).unwrap_err();
        assert!(matches!(err, IntegrateError::InvalidRequest(_)), "{err}");
    }
    let err = dopri5(
        &mut sys,
        0.0,
        &mut [1.0, 0.0],
        1.0,
        &[0.5, 0.2],
        &opts(1e-6, 1e-9),
        |_, _| {},
    )
    .unwrap_err();
    assert!(err.to_string().contains("sorted"), "{err}");
}

/// `y' = -k y`, stiff for large k; `stop` answers `interrupted()`.
struct Stiff {
    k: f64,
    stop: bool,
}

impl OdeSystem for Stiff {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -self.k * y[0];
    }
    fn interrupted(&self) -> bool {
        self.stop
    }
}

#[test]
fn a_collapsed_step_is_reported_after_a_few_thousand_steps_not_the_budget() {
    // Explicit stability needs h < 3.3e-9 s: 1000 s would take 3e11 steps.
    let mut y = [1.0];
    let started = std::time::Instant::now();
    let err = dopri5(
        &mut Stiff {
            k: 1e9,
            stop: false,
        },
        0.0,
        &mut y,
        1000.0,
        &[],
        &SolverOptions::default(),
        |_, _| {},
    )
    .unwrap_err();
    match err {
        IntegrateError::StepCollapse {
            projected,
            max_steps,
            step,
            ..
        } => {
            assert_eq!(max_steps, 20_000_000);
            assert!(projected > 1e10, "{projected}");
            assert!(step < 1e-8, "{step}");
        }
        other => panic!("{other}"),
    }
    assert!(started.elapsed() < std::time::Duration::from_secs(5));
    // A legitimate run of many steps is not stopped early: 3e5 steps of 1e-4 s.
    let mut y = [1.0];
    let opts = SolverOptions {
        max_step: Some(1e-4),
        ..SolverOptions::default()
    };
    let stats = dopri5(
        &mut Stiff {
            k: 1.0,
            stop: false,
        },
        0.0,
        &mut y,
        30.0,
        &[],
        &opts,
        |_, _| {},
    )
    .unwrap();
    assert!(stats.n_accepted >= 300_000);
    assert!((y[0] - (-30.0f64).exp()).abs() < 1e-12);
}

#[test]
fn a_stop_request_and_an_observer_verdict_end_the_run() {
    let mut y = [1.0];
    let err = dopri5(
        &mut Stiff { k: 1.0, stop: true },
        0.0,
        &mut y,
        10.0,
        &[],
        &SolverOptions::default(),
        |_, _| {},
    )
    .unwrap_err();
    assert_eq!(err, IntegrateError::Interrupted { time: 0.0 });
    let times: Vec<f64> = (0..=10).map(f64::from).collect();
    let mut seen = 0;
    let err = dopri5(
        &mut Stiff {
            k: 1.0,
            stop: false,
        },
        0.0,
        &mut y,
        10.0,
        &times,
        &SolverOptions::default(),
        |t, _| {
            seen += 1;
            if t >= 3.0 {
                Err(IntegrateError::Diverged {
                    time: t,
                    reason: "test".into(),
                })
            } else {
                Ok(())
            }
        },
    )
    .unwrap_err();
    assert_eq!(seen, 4);
    assert_eq!(err.to_string(), "diverged: test at t = 3.0000 s");
}

/// One driver for both methods: the step-size options reach ROS34PW2 too (they
/// did not before), the defaults are each method's own (the default runs are
/// unchanged: the sweep CSV is byte-identical), and a factor outside its range
/// is refused by name for either method.
#[test]
fn the_step_size_options_reach_both_methods() {
    let mut p = Params::default();
    p.cable.elements = 10;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let run = |o: &SolverOptions, implicit: bool| {
        let mut z = model.initial_state();
        let mut sys = model.system(None);
        if implicit {
            rwiv::integrate::ros34pw2(&mut sys, 0.0, &mut z, 20.0, &[], o, |_, _| {})
                .map(|s| (s, z))
        } else {
            dopri5(&mut sys, 0.0, &mut z, 20.0, &[], o, |_, _| {}).map(|s| (s, z))
        }
    };
    for implicit in [false, true] {
        let base = opts(1e-6, 1e-9);
        let (s0, z0) = run(&base, implicit).unwrap();
        // Spelling out the method's own defaults changes nothing.
        let (safety, fac_max) = if implicit { (0.9, 6.0) } else { (0.9, 10.0) };
        let same = SolverOptions {
            safety: Some(safety),
            fac_min: Some(0.2),
            fac_max: Some(fac_max),
            ..base.clone()
        };
        let (s1, z1) = run(&same, implicit).unwrap();
        assert_eq!((s0, &z0), (s1, &z1), "implicit {implicit}");
        // A smaller safety factor takes more accepted steps, both methods.
        let careful = SolverOptions {
            safety: Some(0.5),
            ..base.clone()
        };
        let (s2, z2) = run(&careful, implicit).unwrap();
        // A step that may never grow (fac_max = 1) is allowed.
        let flat = SolverOptions {
            fac_max: Some(1.0),
            ..base.clone()
        };
        assert!(run(&flat, implicit).is_ok(), "implicit {implicit}");
        assert!(
            s2.n_accepted > s0.n_accepted + s0.n_accepted / 4,
            "implicit {implicit}: {s2:?} vs {s0:?}"
        );
        let scale = z0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = z0
            .iter()
            .zip(&z2)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            diff < 1e-4 * scale,
            "implicit {implicit}: {diff} of {scale}"
        );
        for bad in [
            SolverOptions {
                safety: Some(1.5),
                ..base.clone()
            },
            SolverOptions {
                fac_min: Some(0.0),
                ..base.clone()
            },
            SolverOptions {
                fac_max: Some(0.5),
                ..base.clone()
            },
            SolverOptions {
                beta: Some(f64::NAN),
                ..base.clone()
            },
        ] {
            let e = run(&bad, implicit).unwrap_err();
            assert!(
                matches!(e, IntegrateError::InvalidRequest(ref m) if m.contains("must lie in")),
                "{e}"
            );
        }
    }
}
