//! Criterion benches of the linear-model analyses: a 201-speed stability
//! diagram and a 41 x 25 yaw map at N = 50 (all cores), one damper curve, and
//! `rwiv bridge` on the shipped inventory, and one largest real part of the
//! cable with its damper at 9 m/s, dense against mode by mode.
//! See benches/README.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rwiv::damper_curve::{damper_curve, log_spaced};
use rwiv::stability::{max_real_part, scan_max_real_part, stability_diagram, yaw_map};
use rwiv::{AeroData, CableRivuletModel, ControlCase, Params, wind_speed_grid};

fn stability(c: &mut Criterion) {
    let (p, data) = (Params::default(), AeroData::default());
    let mut g = c.benchmark_group("stability_N50");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let speeds = wind_speed_grid(0.0, 20.0, 0.1).unwrap();
    g.bench_function("diagram_201_speeds", |b| {
        b.iter(|| stability_diagram(black_box(&p), &data, &speeds, ControlCase::None, 5).unwrap())
    });
    let speeds = wind_speed_grid(0.0, 20.0, 0.5).unwrap();
    let yaws = wind_speed_grid(-90.0, 90.0, 7.5).unwrap();
    g.bench_function("yaw_map_41x25", |b| {
        b.iter(|| yaw_map(black_box(&p), &data, &speeds, &yaws, ControlCase::None).unwrap())
    });
    let mut q = Params::default();
    q.cable.damping_ratio = 0.0;
    let model = CableRivuletModel::assemble(&q, &data, 9.0).unwrap();
    let cs = log_spaced(1.2e3, 1.2e7, 81);
    g.bench_function("damper_curve_81", |b| {
        b.iter(|| damper_curve(black_box(&model), 1, &cs, false).unwrap())
    });
    g.finish();
}

/// `rwiv bridge` on the shipped inventory (32 cables, N = 50, no
/// `--simulate`): the criterion, the damper design and three linear verdicts
/// a cable, rayon over the cables.
fn bridge(c: &mut Criterion) {
    use rwiv::bridge::{BridgeOptions, assess_bridge, parse_cables};
    let text = include_str!("../examples/bridge_inventory.csv");
    let table = parse_cables("bridge_inventory.csv", text).unwrap();
    let (p, data, o) = (
        Params::default(),
        AeroData::default(),
        BridgeOptions::default(),
    );
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut g = c.benchmark_group("bridge_N50");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("inventory_32_cables", |b| {
        b.iter(|| {
            assess_bridge(black_box(&p), &data, &table.cables, &o, "t", &|_| {}, &stop).unwrap()
        })
    });
    g.finish();
}

/// The largest real part of the default cable with its optimal damper at
/// 9 m/s (assembly included): faer's eigenvalues of the 198 x 198 state
/// matrix against the mode-by-mode roots of `rwiv_core::spectrum`.
fn one_speed(c: &mut Criterion) {
    let (p, data) = (Params::default(), AeroData::default());
    let mut g = c.benchmark_group("max_real_part_N50");
    for (name, case) in [
        ("bare", ControlCase::None),
        ("damper", ControlCase::Passive),
    ] {
        g.bench_function(format!("dense_{name}"), |b| {
            b.iter(|| max_real_part(black_box(&p), &data, 9.0, case).unwrap())
        });
        g.bench_function(format!("mode_by_mode_{name}"), |b| {
            b.iter(|| scan_max_real_part(black_box(&p), &data, 9.0, case).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, stability, bridge, one_speed);
criterion_main!(benches);
