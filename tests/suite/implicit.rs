//! The Rosenbrock-W method (ROS34PW2) and the cable's `I - g J`: the operator
//! against the dense linearisation, the order of convergence, stiff stability,
//! and agreement with DOPRI5.

use crate::common::{buffeted_run, check_inverse, windy_params};
use rwiv::control::{PassiveDamper, design_active};

use rwiv::integrate::LinearlyImplicit;
use rwiv::{AeroData, CableRivuletModel, Params, linearize};

fn viscous(n: usize) -> Params {
    let mut p = Params::default();
    p.cable.elements = n;
    // alpha_r = 0: the rivulet damping is linear, so J is exactly A.
    p.rivulet.damping_exponent = 0.0;
    p
}

#[test]
fn the_structured_solve_inverts_i_minus_g_a() {
    for n in [4, 10, 30] {
        let p = viscous(n);
        let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
        let lin = linearize(&model, &[]).unwrap();
        for g in [1e-4, 1e-2, 0.3] {
            check_inverse(&model, None, &lin.a, g);
        }
        let damper = PassiveDamper::design(&model).unwrap();
        let with = linearize(&model, std::slice::from_ref(&damper.dashpot)).unwrap();
        for g in [1e-4, 1e-2, 0.3] {
            check_inverse(&model, Some(&damper), &with.a, g);
        }
        let d = design_active(&model).unwrap();
        let closed = d.closed_loop_matrix();
        for g in [1e-4, 1e-2, 0.3] {
            check_inverse(&model, Some(&d.controller), &closed, g);
        }
    }
}

use rwiv::integrate::{OdeSystem, SolverOptions, StepControl, ros34pw2};
use rwiv::{ControlCase, DamperCoefficient, IntegrateError, Record, SolverMethod, simulate};

/// `y'' = -w^2 y` as a first-order system, with `J` a fraction of the exact
/// Jacobian (a W-method keeps its order with any `J`).
struct Oscillator {
    w: f64,
    j_scale: f64,
    g: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -self.w * self.w * y[0];
    }
}

impl LinearlyImplicit for Oscillator {
    fn prepare(&mut self, _t: f64, _y: &[f64], g: f64) {
        self.g = g;
    }
    fn solve(&mut self, x: &mut [f64]) {
        // (I - g s J) with J = [[0, 1], [-w^2, 0]]: det = 1 + (g s w)^2.
        let (gs, w2) = (self.g * self.j_scale, self.w * self.w);
        let det = 1.0 + gs * gs * w2;
        let (a, b) = (x[0], x[1]);
        x[0] = (a + gs * b) / det;
        x[1] = (b - gs * w2 * a) / det;
    }
}

fn oscillator_error(h: f64, j_scale: f64) -> f64 {
    let mut sys = Oscillator {
        w: 2.0,
        j_scale,
        g: 0.0,
    };
    let mut y = [1.0, 0.0];
    let opts = SolverOptions {
        step_control: StepControl::Fixed(h),
        ..SolverOptions::default()
    };
    ros34pw2(&mut sys, 0.0, &mut y, 5.0, &[], &opts, |_, _| {}).unwrap();
    let exact = [(10.0f64).cos(), -2.0 * (10.0f64).sin()];
    ((y[0] - exact[0]).powi(2) + (y[1] - exact[1]).powi(2)).sqrt()
}

#[test]
fn ros34pw2_converges_with_order_3_with_exact_and_approximate_jacobians() {
    for j_scale in [1.0, 0.5, 0.0] {
        let e: Vec<f64> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&h| oscillator_error(h, j_scale))
            .collect();
        for k in 0..2 {
            let order = (e[k] / e[k + 1]).log2();
            assert!(
                (order - 3.0).abs() < 0.15,
                "J = {j_scale} x exact: observed order {order:.3} ({e:?})"
            );
        }
    }
}

#[test]
fn a_stiff_damper_is_integrated_in_few_steps_where_dopri5_cannot() {
    // c = 1e8 N s/m at node 1 (3 m, N = 50): c over the nodal mass is ~1e6 1/s.
    let mut p = Params::default();
    p.simulation.duration_s = 10.0;
    p.damper.coefficient = DamperCoefficient::Value(1e8);
    p.solver.method = SolverMethod::Ros34pw2;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let sim = simulate(&model, ControlCase::Passive, Record::Midspan).unwrap();
    assert!(sim.stats.n_accepted < 5_000, "{:?}", sim.stats);
    assert_eq!(
        sim.stats.n_solves,
        4 * (sim.stats.n_accepted + sim.stats.n_rejected)
    );
    // The damper all but pins its point (|v| = |f| / c) while the cable
    // still gallops over its remaining length.
    let s = sim.summary();
    assert!(s.peak_force_n / 1e8 < 2e-4, "{s:?}");
    assert!(
        s.peak_midspan_m > 0.05 && s.peak_midspan_m.is_finite(),
        "{s:?}"
    );
    // DOPRI5 would need millions of steps: the projection refuses at once.
    p.solver.method = SolverMethod::Dopri5;
    p.solver.max_steps = 1_000_000;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    match simulate(&model, ControlCase::Passive, Record::Midspan) {
        Err(rwiv::RwivError::Integrate(IntegrateError::StepCollapse { projected, .. })) => {
            assert!(projected > 1e6, "{projected}")
        }
        other => panic!(
            "expected DOPRI5's step collapse, got {:?}",
            other.map(|s| s.stats)
        ),
    }
}

#[test]
fn ros34pw2_agrees_with_dopri5_on_the_three_cases() {
    // 60 s at 9 m/s (the galloping speed), both methods at tight tolerance.
    for case in [ControlCase::None, ControlCase::Passive, ControlCase::Active] {
        let run = |m: SolverMethod| {
            let mut p = Params::default();
            p.cable.elements = 20;
            p.simulation.duration_s = 60.0;
            p.solver.method = m;
            p.solver.rtol = 1e-8;
            p.solver.atol = 1e-11;
            let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
            simulate(&model, case, Record::Midspan).unwrap()
        };
        let (a, b) = (run(SolverMethod::Dopri5), run(SolverMethod::Ros34pw2));
        let scale = a.midspan.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = a
            .midspan
            .iter()
            .zip(&b.midspan)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            worst < 1e-4 * scale,
            "{case}: max difference {worst:e} of {scale:e}"
        );
        assert_eq!(b.method, SolverMethod::Ros34pw2);
    }
}

#[test]
fn auto_picks_the_implicit_method_where_the_explicit_one_is_stability_bound() {
    let mut p = Params::default();
    p.cable.elements = 10;
    p.simulation.duration_s = 2.0;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let m = |c| simulate(&model, c, Record::Midspan).unwrap().method;
    assert_eq!(m(ControlCase::None), SolverMethod::Ros34pw2);
    assert_eq!(m(ControlCase::Passive), SolverMethod::Ros34pw2);
    // At 9 m/s the modal controller applies force: DOPRI5.
    assert_eq!(m(ControlCase::Active), SolverMethod::Dopri5);
    // At 7 m/s every mode is already damped: no force, the bare cable.
    let calm = CableRivuletModel::assemble(&p, &AeroData::default(), 7.0).unwrap();
    let sim = simulate(&calm, ControlCase::Active, Record::Midspan).unwrap();
    assert_eq!(sim.method, SolverMethod::Ros34pw2);
}

/// In a turbulent wind the cable never rests: `auto` takes DOPRI5 for the
/// bare cable and for a controller that applies no force (the order-3
/// method's steps are set by accuracy there, DOPRI5's by its stability
/// bound), and keeps ROS34PW2 where a dashpot or an MR damper's own states
/// are stiff.
#[test]
fn auto_picks_dopri5_for_the_buffeted_cable_unless_a_device_is_stiff() {
    let p = windy_params(10, 2.0);
    let m = |u0, c| buffeted_run(&p, u0, 1, c).method;
    assert_eq!(m(9.0, ControlCase::None), SolverMethod::Dopri5);
    assert_eq!(m(9.0, ControlCase::Active), SolverMethod::Dopri5);
    // At 7 m/s the controller applies no force: the bare cable, buffeted.
    assert_eq!(m(7.0, ControlCase::Active), SolverMethod::Dopri5);
    assert_eq!(m(9.0, ControlCase::Passive), SolverMethod::Ros34pw2);
    assert_eq!(m(9.0, ControlCase::Semiactive), SolverMethod::Ros34pw2);
}

/// The buffeted cable at the band's upper edge (11.5 m/s, I_u = 10 %), where
/// the growth is slow and a run's peak is sensitive: `auto` (DOPRI5 at the
/// default tolerances) gives the peak and the RMS of a run at 1e-4 times the
/// tolerances within 1e-4 relative.
#[test]
fn the_buffeted_cable_on_auto_matches_a_tight_run() {
    let p = windy_params(12, 120.0);
    let run = |p: &Params| buffeted_run(p, 11.5, 3, ControlCase::None);
    let auto = run(&p);
    assert_eq!(auto.method, SolverMethod::Dopri5);
    let mut tight = p.clone();
    tight.solver.rtol *= 1e-4;
    tight.solver.atol *= 1e-4;
    let (a, b) = (auto.summary(), run(&tight).summary());
    // The cable has galloped away from its start: the peak is not the
    // initial perturbation's.
    assert!(
        b.peak_midspan_m > 4.0 * p.initial.perturbation_m,
        "{}",
        b.peak_midspan_m
    );
    for (what, x, y) in [
        ("peak", a.peak_midspan_m, b.peak_midspan_m),
        ("rms", a.rms_midspan_m, b.rms_midspan_m),
    ] {
        assert!((x - y).abs() <= 1e-4 * y.abs(), "{what}: {x} vs {y}");
    }
}
