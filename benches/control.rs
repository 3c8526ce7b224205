//! Criterion benches of the active modal controller: linearisation, the dense
//! eigen-decomposition (faer), the whole design, and a 600 s nonlinear run with the
//! designed controller. See benches/README.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rwiv::control::design_active;
use rwiv::modal::decompose;
use rwiv::{AeroData, CableRivuletModel, ControlCase, Params, Record, linearize, simulate};

fn design(c: &mut Criterion) {
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    let mut g = c.benchmark_group("design_N50");
    g.sample_size(20);
    g.bench_function("linearize", |b| {
        b.iter(|| linearize(black_box(&model), None).unwrap())
    });
    let lin = linearize(&model, None).unwrap();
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

criterion_group!(benches, design, active_simulation);
criterion_main!(benches);
