//! Criterion benches of the active controllers: linearisation, the dense
//! eigen-decomposition (faer), the modal design, the LQR and Kalman designs (the
//! Riccati equations), and 600 s nonlinear runs with full-state and
//! observer-based feedback. See benches/README.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rwiv::control::{design_active, design_controller, kalman, lqr, lqr_weights, place_sensors};
use rwiv::modal::decompose;
use rwiv::{
    AeroData, CableRivuletModel, ControlCase, DesignMethod, Feedback, LinearModel, Params,
    Quantity, Record, SensorParams, linearize, linearize_cable_only, simulate, simulate_with,
};

/// The observer-based LQR of the README's must-show: the cable-only model, a
/// velocity sensor at the actuator and a displacement sensor at midspan.
fn lqg_params(feedback: Feedback) -> Params {
    let mut p = Params::default();
    p.control.design = DesignMethod::Lqr;
    p.control.model = LinearModel::Cable;
    p.control.feedback = feedback;
    p.control.sensors = vec![
        SensorParams {
            quantity: Quantity::Velocity,
            position_m: 3.0,
            noise_std: None,
        },
        SensorParams {
            quantity: Quantity::Displacement,
            position_m: 75.0,
            noise_std: None,
        },
    ];
    p
}

fn riccati(c: &mut Criterion) {
    let p = lqg_params(Feedback::Observer);
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let mut g = c.benchmark_group("riccati_N50");
    g.sample_size(10);
    let cable = linearize_cable_only(&model).unwrap();
    let full = linearize(&model, &[]).unwrap();
    for (name, lin) in [("cable", &cable), ("full", &full)] {
        let (q, r) = lqr_weights(&model, &p.control.lqr);
        g.bench_function(format!("lqr_{name}"), |b| {
            b.iter(|| lqr(black_box(lin), q.clone(), r).unwrap())
        });
        let sensors = place_sensors(&model, &p.control.sensors).unwrap();
        g.bench_function(format!("kalman_{name}"), |b| {
            b.iter(|| kalman(&model, black_box(lin), sensors.clone(), &p.control.observer).unwrap())
        });
    }
    g.bench_function("design_controller_lqr_observer", |b| {
        b.iter(|| design_controller(black_box(&model)).unwrap())
    });
    g.finish();
}

fn design(c: &mut Criterion) {
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    let mut g = c.benchmark_group("design_N50");
    g.sample_size(20);
    g.bench_function("linearize", |b| {
        b.iter(|| linearize(black_box(&model), &[]).unwrap())
    });
    let lin = linearize(&model, &[]).unwrap();
    g.bench_function("decompose", |b| {
        b.iter(|| decompose(black_box(lin.a.as_ref())).unwrap())
    });
    g.bench_function("linearize_decompose_design", |b| {
        b.iter(|| design_active(black_box(&model)).unwrap())
    });
    let d = design_active(&model).unwrap();
    g.bench_function("verify_closed_loop", |b| {
        b.iter(|| black_box(&d).verify_closed_loop().unwrap())
    });
    g.finish();
}

fn active_simulation(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate_600s_9mps");
    g.sample_size(10).measurement_time(Duration::from_secs(25));
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    g.bench_function("active_N50", |b| {
        b.iter(|| simulate(&model, ControlCase::Active, Record::Midspan).unwrap())
    });
    g.finish();
}

fn observer_simulation(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate_600s_9mps");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    for (name, fb) in [
        ("lqr_state_N50", Feedback::State),
        ("lqr_observer_N50", Feedback::Observer),
    ] {
        let p = lqg_params(fb);
        let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
        let d = design_controller(&model).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| simulate_with(&model, Some(&d.controller), Record::Midspan).unwrap())
        });
    }
    g.finish();
}

/// `rwiv tune`'s objectives over the default 17 x 11 plant set at N = 50:
/// the worst-case spectral abscissa and the mean H2 norm, each with its
/// gradient, for an order-2 controller on the default two sensors, with the
/// design model of 4 and of 12 cable modes.
fn tune_objectives(c: &mut Criterion) {
    use rwiv::tune::{Scaling, TuneOptions, design_plants, mean_h2, worst_abscissa};
    let mut g = c.benchmark_group("tune_N50");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    for modes in [4, 12] {
        let opts = TuneOptions {
            modes,
            ..TuneOptions::default()
        };
        let plants = design_plants(&model, &opts).unwrap();
        let sensors = opts.sensors_for(&model);
        let scaling = Scaling::new(&model, &sensors, opts.order, opts.force_limit_n);
        let x: Vec<f64> = (0..scaling.len()).map(|i| 0.01 * i as f64).collect();
        g.bench_function(format!("abscissa_17x11_modes{modes}"), |b| {
            b.iter(|| black_box(worst_abscissa(&plants, &scaling, &x)))
        });
        // At a stable point of the sigma >= 0.3 plants (the H2 norm needs one).
        let stable: Vec<_> = plants.iter().filter(|p| p.sigma >= 0.45).cloned().collect();
        g.bench_function(format!("h2_{}plants_modes{modes}", stable.len()), |b| {
            b.iter(|| black_box(mean_h2(&stable, &scaling, &x, opts.rho(), f64::INFINITY)))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    design,
    riccati,
    active_simulation,
    observer_simulation,
    tune_objectives
);
criterion_main!(benches);
