//! `rwiv tune`'s pieces against independent computations: the reduced design
//! model against the full plant's eigenvalues, the closed loop against
//! `feedback` on the full plant, the gradients of the spectral abscissa and
//! of the H2 objective against central differences, the Lyapunov solve by
//! its residual.

use crate::common::same_spectrum;
use proptest::prelude::*;
use rwiv::control::{ControlCase, FixedOrderController, feedback};
use rwiv::faer::Mat;
use rwiv::modal::Complex64;
use rwiv::tune::{
    DesignPlant, Gains, Scaling, TuneOptions, abscissa, closed_loop, closed_loop_eigenvalues,
    design_plant, lyapunov, mean_h2, worst_abscissa,
};
use rwiv::turbulence::SplitMix64;
use rwiv::{
    AeroData, CableRivuletModel, Params, Quantity, Record, SensorParams, linearize_at_sigma,
    simulate,
};

fn model(elements: usize, wind: f64) -> CableRivuletModel {
    let mut p = Params::default();
    p.cable.elements = elements;
    CableRivuletModel::assemble(&p, &AeroData::default(), wind).unwrap()
}

fn sensors(model: &CableRivuletModel) -> Vec<SensorParams> {
    TuneOptions::default().sensors_for(model)
}

fn rightmost(a: &Mat<f64>, k: usize) -> Vec<Complex64> {
    let mut ev: Vec<Complex64> = a.eigenvalues().unwrap();
    ev.retain(|z| z.im >= 0.0);
    ev.sort_by(|x, y| y.re.total_cmp(&x.re));
    ev.truncate(k);
    ev
}

#[test]
fn the_design_model_has_the_full_plants_rightmost_eigenvalues() {
    for (wind, sigma) in [(9.0, 0.0), (9.0, 0.3), (12.0, 0.1), (6.0, 0.5)] {
        let m = model(50, wind);
        let full = linearize_at_sigma(&m, &[], sigma).unwrap();
        let red = design_plant(&m, sigma, 4, &sensors(&m)).unwrap();
        let (f, r) = (rightmost(&full.a, 3), rightmost(red.a(), 3));
        for (x, y) in f.iter().zip(&r) {
            assert!(
                (x - y).norm() <= 1e-8 * x.norm(),
                "U = {wind}, sigma = {sigma}: full {x} vs reduced {y}"
            );
        }
    }
}

/// Central differences of `f` at `x`, against `grad`, to `rtol` of the
/// gradient's largest entry.
fn check_gradient(f: &dyn Fn(&[f64]) -> f64, x: &[f64], grad: &[f64], rtol: f64) {
    let scale = grad.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    assert!(scale > 0.0, "a zero gradient checks nothing");
    for i in 0..x.len() {
        let h = 1e-6 * (1.0 + x[i].abs());
        let (mut up, mut dn) = (x.to_vec(), x.to_vec());
        up[i] += h;
        dn[i] -= h;
        let fd = (f(&up) - f(&dn)) / (2.0 * h);
        assert!(
            (fd - grad[i]).abs() <= rtol * scale,
            "entry {i}: analytic {} vs central difference {fd} (scale {scale})",
            grad[i]
        );
    }
}

/// A point in the scaled parameters of a controller of order `nk`.
fn point(len: usize, amplitude: f64) -> Vec<f64> {
    (0..len)
        .map(|i| amplitude * (((i * 7 + 3) % 11) as f64 / 11.0 - 0.45))
        .collect()
}

/// A random point of `len` scaled parameters, each in `[-amplitude, amplitude]`.
fn random_point(len: usize, amplitude: f64, seed: u64) -> Vec<f64> {
    let mut r = SplitMix64::stream(seed, 0);
    (0..len)
        .map(|_| amplitude * (2.0 * r.uniform() - 1.0))
        .collect()
}

/// The one design plant at (`wind`, `sigma`) of a 12-element cable (4
/// modes), the scaling of order `nk`, and a random controller of it.
fn random_controller(
    wind: f64,
    sigma: f64,
    nk: usize,
    amplitude: f64,
    seed: u64,
) -> ([DesignPlant; 1], Scaling, Vec<f64>) {
    let m = model(12, wind);
    let sensors = sensors(&m);
    let plants = [design_plant(&m, sigma, 4, &sensors).unwrap()];
    let scaling = Scaling::new(&m, &sensors, nk, 1e4);
    let x = random_point(scaling.len(), amplitude, seed);
    (plants, scaling, x)
}

proptest! {
    // Each case builds small plants (N = 12, 4 modes): a handful of random
    // controllers, of order 0 and 2, is enough to catch a wrong term.
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn the_abscissa_gradient_matches_central_differences(
        seed in any::<u64>(),
        nk in prop_oneof![Just(0usize), Just(2usize)],
    ) {
        let (plants, scaling, x) = random_controller(9.0, 0.3, nk, 0.4, seed);
        let (_, grad, _) = worst_abscissa(&plants, &scaling, &x);
        // 1e-4: central differences' own error at random points reaches 1e-5
        // of the largest entry (300 draws); a wrong term is off by O(1).
        check_gradient(&|x| worst_abscissa(&plants, &scaling, x).0, &x, &grad, 1e-4);
    }

    #[test]
    fn the_h2_gradient_matches_central_differences(
        seed in any::<u64>(),
        nk in prop_oneof![Just(0usize), Just(2usize)],
    ) {
        // 6 m/s at sigma 0.5: a stable plant, so a small controller keeps it
        // stable. A draw without the margin is skipped: near the edge the H2
        // norm's curvature defeats the differences (at -9e-5 1/s, h = 1e-6
        // gives 169 against the analytic 134.57; h = 1e-8 gives 134.58), and
        // the search only evaluates H2 beyond the margin (its barrier).
        let (plants, scaling, x) = random_controller(6.0, 0.5, nk, 0.05, seed);
        prop_assume!(abscissa(&plants[0], &scaling.gains(&x)) <= -0.01);
        let (f0, grad) = mean_h2(&plants, &scaling, &x, 2e-6, f64::INFINITY);
        prop_assert!(f0 > 0.0, "J = {}", f0);
        check_gradient(
            &|x| mean_h2(&plants, &scaling, x, 2e-6, f64::INFINITY).0,
            &x,
            &grad,
            1e-4,
        );
    }
}

/// `abscissa` (from the plant's Hessenberg form and the banded closed loop)
/// against faer's eigenvalues of `cl`, the same closed loop built dense, to
/// round-off.
fn check_abscissa(plant: &DesignPlant, g: &Gains, cl: &Mat<f64>, what: &str) {
    let want = cl
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let got = abscissa(plant, g);
    assert!(
        (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
        "{what}: abscissa {got} against faer's {want}"
    );
}

#[test]
fn the_banded_abscissa_is_faers_on_the_design_plants() {
    // Every plant's abscissa comes from its Hessenberg form and the banded
    // closed loop (worst_abscissa's pass over the set); at sigma = 0 the
    // closed loop has the repeated neutral rivulet eigenvalues, at 0.3 not.
    let m = model(20, 9.0);
    let sensors = sensors(&m);
    for sigma in [0.0, 0.3] {
        let plant = design_plant(&m, sigma, 12, &sensors).unwrap();
        for (nk, amplitude) in [(0, 0.4), (2, 0.4), (6, 1.0)] {
            let scaling = Scaling::new(&m, &sensors, nk, 1e4);
            let g: Gains = scaling.gains(&point(scaling.len(), amplitude));
            let cl = closed_loop(&plant, &g);
            check_abscissa(&plant, &g, &cl, &format!("sigma {sigma}, order {nk}"));
            // The whole spectrum, each eigenvalue matched to a distinct one.
            let theirs = cl.eigenvalues().unwrap();
            let ours = closed_loop_eigenvalues(&plant, &g).unwrap();
            same_spectrum(&ours, &theirs, 1e-8);
        }
    }
}

#[test]
fn the_lyapunov_solution_has_a_small_residual() {
    let m = model(12, 6.0);
    let sensors = sensors(&m);
    let plant = design_plant(&m, 0.5, 4, &sensors).unwrap();
    let scaling = Scaling::new(&m, &sensors, 2, 1e4);
    let a = closed_loop(&plant, &scaling.gains(&point(scaling.len(), 0.05)));
    let n = a.nrows();
    let w = Mat::<f64>::from_fn(n, n, |i, j| if i == j { 1.0 + i as f64 } else { 0.0 });
    let x = lyapunov(&a, &w).expect("a stable closed loop");
    let r = &a * &x + &x * a.transpose() + &w;
    assert!(
        r.norm_l2() <= 1e-9 * (a.norm_l2() * x.norm_l2()),
        "residual {}",
        r.norm_l2()
    );
    let asym = (&x - x.transpose()).norm_l2();
    assert!(asym <= 1e-12 * x.norm_l2(), "X not symmetric: {asym}");
    // The H2 terms (their Lyapunov solves by eigenvectors) against the sign
    // function's P: J_z = tr(C_z P C_z^T).
    let g = scaling.gains(&point(scaling.len(), 0.05));
    let (jz, _, _) = rwiv::tune::h2_and_gradient(&plant, &g, 2e-6, f64::INFINITY).unwrap();
    let nw = plant.b_w().ncols();
    let np = plant.a().nrows();
    let bw = Mat::<f64>::from_fn(n, nw, |i, j| if i < np { plant.b_w()[(i, j)] } else { 0.0 });
    let pm = lyapunov(&a, &(&bw * bw.transpose())).unwrap();
    let cz = Mat::<f64>::from_fn(plant.c_z().nrows(), n, |i, j| {
        if j < np { plant.c_z()[(i, j)] } else { 0.0 }
    });
    let czp = &cz * &pm * cz.transpose();
    let want: f64 = (0..czp.nrows()).map(|i| czp[(i, i)]).sum();
    assert!(
        (jz - want).abs() <= 1e-9 * want,
        "J_z {jz} vs the sign function's {want}"
    );
    // An unstable A has no solution of this kind: refused, not a wrong X.
    let unstable = Mat::<f64>::from_fn(2, 2, |i, j| [[0.1, 1.0], [-1.0, 0.1]][i][j]);
    assert!(lyapunov(&unstable, &Mat::identity(2, 2)).is_none());
}

/// The controller `g` as the running `tuned` device, fed back on the full
/// plant `full` by `feedback` (what stability and poles see).
fn run_on(
    m: &CableRivuletModel,
    sensors: &[SensorParams],
    g: &Gains,
    full: &rwiv::StateSpace,
) -> Mat<f64> {
    let params = g.to_params(
        sensors.to_vec(),
        m.params().actuator_position_m(),
        None,
        None,
    );
    let device = FixedOrderController::on(m, &params).unwrap();
    feedback(full, std::slice::from_ref(device.block())).unwrap()
}

#[test]
fn the_closed_loop_is_feedbacks_on_the_full_plant() {
    // tune's closed loop, on the full plant as a design model, against the
    // running controller's block fed back by `feedback` (stability, poles).
    let m = model(12, 9.0);
    let sensors = sensors(&m);
    let full = linearize_at_sigma(&m, &[], 0.1).unwrap();
    let pts: Vec<(Quantity, rwiv::CablePoint)> = sensors
        .iter()
        .map(|s| (s.quantity, m.cable().locate(s.position_m, false).unwrap()))
        .collect();
    let (c_y, _) = full.outputs(&pts);
    let n = full.a.nrows();
    let plant = DesignPlant::new(
        9.0,
        0.1,
        full.a.clone(),
        full.b.clone(),
        c_y,
        Mat::zeros(n, 1),
        Mat::zeros(1, n),
    );
    for nk in [0, 3] {
        let scaling = Scaling::new(&m, &sensors, nk, 1e4);
        let g: Gains = scaling.gains(&point(scaling.len(), 0.3));
        let ours = closed_loop(&plant, &g);
        let theirs = run_on(&m, &sensors, &g, &full);
        let diff = (&ours - &theirs).norm_l2();
        assert!(
            diff <= 1e-12 * theirs.norm_l2(),
            "order {nk}: |difference| = {diff}"
        );
        check_abscissa(&plant, &g, &theirs, &format!("full plant, order {nk}"));
    }
}

#[test]
fn the_lqg_start_at_full_order_is_the_lqg_controller() {
    // On a 4-element cable the LQG controller has few enough states to be a
    // fixed-order controller whole: the start, run as the `tuned` device
    // and fed back on the full plant, has the separation principle's poles
    // (the regulator's and the observer's).
    use rwiv::control::design_controller;
    use rwiv::params::{DesignMethod, Feedback, LinearModel};
    let (wind, sigma) = (9.0, 0.1);
    let m = model(4, wind);
    let sensors = sensors(&m);
    let mut p = m.params().clone();
    p.control.design = DesignMethod::Lqr;
    p.control.feedback = Feedback::Observer;
    p.control.model = LinearModel::Full;
    p.control.sensors = sensors.clone();
    p.control.rivulet_velocity_std = sigma;
    let at = m.with_params(&p).unwrap();
    let design = design_controller(&at).unwrap();
    let n = design.state_space.a.nrows();
    assert!(n <= 20, "{n} states");
    let g = rwiv::tune::lqg_start(
        &m,
        &sensors,
        &Scaling::new(&m, &sensors, n, 1e4),
        wind,
        sigma,
    )
    .unwrap();
    let full = linearize_at_sigma(&m, &[], sigma).unwrap();
    let closed = run_on(&m, &sensors, &g, &full);
    let (regulator, observer) = design.separated_poles().unwrap();
    let want: Vec<Complex64> = regulator.into_iter().chain(observer).collect();
    same_spectrum(&closed.eigenvalues().unwrap(), &want, 1e-7);
    // Truncated, it is still a controller of the asked order.
    let three = Scaling::new(&m, &sensors, 3, 1e4);
    let small = rwiv::tune::lqg_start(&m, &sensors, &three, wind, sigma).unwrap();
    assert_eq!(
        (small.order, small.k.nrows(), small.k.ncols()),
        (3, 4, 3 + sensors.len())
    );
    let none = Scaling::new(&m, &sensors, 0, 1e4);
    assert!(rwiv::tune::lqg_start(&m, &sensors, &none, wind, sigma).is_none());
}

#[test]
fn a_collocated_velocity_feedback_runs_as_the_viscous_damper() {
    // f = -c v at the actuator (the damper's point) is the damper, in the
    // nonlinear run too: with DOPRI5, and with ROS34PW2 (the damper a
    // dashpot in C, the controller a feedback row of the W-method).
    for method in [rwiv::SolverMethod::Dopri5, rwiv::SolverMethod::Ros34pw2] {
        let mut p = Params::default();
        p.cable.elements = 12;
        p.simulation.duration_s = 20.0;
        p.solver.method = method;
        let base = CableRivuletModel::assemble(&p, &AeroData::default(), 10.0).unwrap();
        let damper = simulate(&base, ControlCase::Passive, Record::Midspan).unwrap();
        let c = rwiv::control::PassiveDamper::design(&base)
            .unwrap()
            .dashpot
            .coefficient;
        let mut q = p.clone();
        q.tuned = Some(rwiv::FixedOrderParams {
            a: vec![],
            b: vec![],
            c: vec![vec![]],
            d: vec![vec![-c]],
            sensors: vec![SensorParams {
                quantity: Quantity::Velocity,
                position_m: p.damper.position_m,
                noise_std: None,
            }],
            actuator_position_m: p.damper.position_m,
            force_limit_n: None,
            time_constant_s: None,
        });
        let tuned_model = CableRivuletModel::assemble(&q, &AeroData::default(), 10.0).unwrap();
        let tuned = simulate(&tuned_model, ControlCase::Tuned, Record::Midspan).unwrap();
        let (a, b) = (damper.summary(), tuned.summary());
        for (what, x, y) in [
            ("peak", a.peak_midspan_m, b.peak_midspan_m),
            ("steady", a.steady_midspan_m, b.steady_midspan_m),
            ("peak force", a.peak_force_n, b.peak_force_n),
        ] {
            assert!(
                (x - y).abs() <= 1e-7 * x.abs(),
                "{method:?} {what}: damper {x} vs tuned {y}"
            );
        }
    }
}

#[test]
fn at_sigma_zero_the_fixed_neutral_modes_are_the_open_loops() {
    // The undamped rivulet patterns no force moves: the same count of fixed
    // neutral eigenvalues with no controller (D_k = 0) and with one, and
    // the movable abscissa of the zero controller is the open loop's
    // largest real part off the imaginary axis.
    let m = model(12, 9.0);
    let sensors = sensors(&m);
    let pos = m.params().actuator_position_m();
    let zero = Gains {
        k: Mat::zeros(1, 2),
        order: 0,
        sensors: 2,
    }
    .to_params(sensors.clone(), pos, None, None);
    let scaling = Scaling::new(&m, &sensors, 1, 1e4);
    let some =
        scaling
            .gains(&point(scaling.len(), 0.3))
            .to_params(sensors.clone(), pos, None, None);
    let a = rwiv::tune::grid_check(&m, &zero, &[9.0], &[0.0], 0.01).unwrap();
    let b = rwiv::tune::grid_check(&m, &some, &[9.0], &[0.0], 0.01).unwrap();
    assert!(a.neutral_fixed_modes > 0, "{a:?}");
    assert_eq!(a.neutral_fixed_modes, b.neutral_fixed_modes);
    let open = linearize_at_sigma(&m, &[], 0.0).unwrap();
    let ev: Vec<Complex64> = open.a.eigenvalues().unwrap();
    let want = ev
        .iter()
        .filter(|z| z.re.abs() > rwiv::tune::NEUTRAL_TOLERANCE)
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (a.worst_per_s - want).abs() <= 1e-9 * want.abs(),
        "{} vs {want}",
        a.worst_per_s
    );
}

#[test]
fn bad_tuning_options_are_named() {
    let m = model(12, 9.0);
    let base = TuneOptions {
        modes: 4,
        ..TuneOptions::default()
    };
    base.validate(&m).unwrap();
    let cases: Vec<(TuneOptions, &str)> = vec![
        (
            TuneOptions {
                order: 21,
                ..base.clone()
            },
            "tune.order",
        ),
        (
            TuneOptions {
                margin: 0.0,
                ..base.clone()
            },
            "tune.margin",
        ),
        (
            TuneOptions {
                modes: 11,
                ..base.clone()
            },
            "tune.modes",
        ),
        (
            TuneOptions {
                sigmas: vec![-0.1],
                ..base.clone()
            },
            "tune.sigmas",
        ),
        (
            TuneOptions {
                force_limit_n: f64::NAN,
                ..base.clone()
            },
            "tune.force_limit_n",
        ),
        (
            TuneOptions {
                sensors: vec![SensorParams {
                    quantity: Quantity::Acceleration,
                    position_m: 10.0,
                    noise_std: None,
                }],
                ..base.clone()
            },
            "tuned.sensors[1].quantity",
        ),
    ];
    for (o, field) in cases {
        let e = o.validate(&m).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn tuning_a_small_set_checks_its_controller_on_the_full_plants() {
    // Two wind speeds x two sigmas at N = 20, static output feedback: the
    // tuned loop beats the damper it starts from, and the design model's
    // abscissa is the full plants' to 1 % (the nine cable modes left out
    // move it by 0.13 %: they are stable and the controller hardly excites
    // them).
    // N = 20 with 10 modes: the design model leaves 9 cable modes out.
    let m = model(20, 10.0);
    let opts = TuneOptions {
        wind_speeds: vec![10.0, 12.0],
        sigmas: vec![0.3, 0.5],
        order: 0,
        modes: 10,
        random_starts: 0,
        max_iterations: 40,
        ..TuneOptions::default()
    };
    let r = rwiv::tune::tune(&m, &opts, &mut |_| true).unwrap();
    // The optimal damper as the start: its worst-case abscissa.
    let sensors = opts.sensors_for(&m);
    let c = rwiv::control::PassiveDamper::design(&m)
        .unwrap()
        .dashpot
        .coefficient;
    let scaling = Scaling::new(&m, &sensors, 0, opts.force_limit_n);
    let k = Mat::from_fn(1, 2, |_, j| if j == 0 { -c } else { 0.0 });
    let x0 = scaling.params(&Gains {
        k,
        order: 0,
        sensors: 2,
    });
    let plants = rwiv::tune::design_plants(&m, &opts).unwrap();
    let a0 = worst_abscissa(&plants, &scaling, &x0).0;
    let chosen = &r.starts[r.chosen_start];
    let a = &r.achieved;
    assert!(
        chosen.final_abscissa_per_s < a0 - 1e-6,
        "the damper's {a0} vs tuned {:?}",
        r.starts
    );
    assert!(
        (a.full_plants.worst_per_s - a.design_abscissa_per_s).abs()
            <= 0.01 * a.design_abscissa_per_s.abs().max(1e-3),
        "design {} vs full {}",
        a.design_abscissa_per_s,
        a.full_plants.worst_per_s
    );
    assert_eq!(a.finer_grid.wind_speeds_mps, vec![10.0, 11.0, 12.0]);
    assert_eq!(a.finer_grid.sigmas_rad_s, vec![0.3, 0.4, 0.5]);
    // The finer grid's cells at the tuning grid's points are its cells.
    let fine = &a.finer_grid.max_real_part_per_s;
    for (i, row) in a.full_plants.max_real_part_per_s.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            assert_eq!(fine[2 * i][2 * j], *v);
        }
    }
}
