//! The wind-field door: a model loaded by a [`WindField`] instead of its steady
//! `U0`. A constant field equals the steady wind to the bit; a field that steps
//! from 9 to 10 m/s at t = 100 s gives, after the step, the response of a
//! 10 m/s model started from the state the stepped run had at 100 s.

use std::sync::Arc;

use rwiv::integrate::{OdeSystem, SolverOptions, dopri5};
use rwiv::{AeroData, CableRivuletModel, Params, Record, WindField, simulate_with};

/// The same speed everywhere: `before` until `at_s`, `after` from then on; the
/// rivulet's equilibrium follows it at once.
#[derive(Debug)]
struct Step {
    before: f64,
    after: f64,
    at_s: f64,
}

impl WindField for Step {
    fn speed(&self, t: f64, _element: usize) -> f64 {
        if t < self.at_s {
            self.before
        } else {
            self.after
        }
    }
    fn equilibrium_speed(&self, t: f64) -> f64 {
        self.speed(t, 0)
    }
}

fn params(n: usize) -> Params {
    let mut p = Params::default();
    p.cable.elements = n;
    p
}

fn model(p: &Params, u0: f64) -> CableRivuletModel {
    CableRivuletModel::assemble(p, &AeroData::default(), u0).unwrap()
}

/// A constant field at U0 is the steady wind: the right-hand side to the bit
/// at pseudo-random states, and a 20 s run's midspan record to the bit.
#[test]
fn a_constant_field_is_the_steady_wind_to_the_bit() {
    let p = params(12);
    let steady = model(&p, 9.0);
    let field = Arc::new(Step {
        before: 9.0,
        after: 9.0,
        at_s: 1e9,
    });
    let windy = steady.clone().with_wind_field(field);
    let n = steady.layout().dim();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..20 {
        let z: Vec<f64> = (0..n)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed as f64 / u64::MAX as f64 - 0.5) * 0.4
            })
            .collect();
        steady.system(None).rhs(3.0, &z, &mut a);
        windy.system(None).rhs(3.0, &z, &mut b);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    // Another parameter set keeps the field, unless it changes the mesh the
    // field speaks of.
    assert!(windy.with_params(&p).unwrap().wind_field().is_some());
    let mut other = p.clone();
    other.cable.elements = 14;
    let e = windy.with_params(&other).unwrap_err().to_string();
    assert!(e.contains("wind field") && e.contains("12-element"), "{e}");
    let mut q = p.clone();
    q.simulation.duration_s = 20.0;
    // `auto` takes DOPRI5 for a cable in any wind field (a field is buffeting
    // in general) and ROS34PW2 for the steady one: the comparison is of the
    // load, so one method for both, each in turn.
    for method in [rwiv::SolverMethod::Ros34pw2, rwiv::SolverMethod::Dopri5] {
        q.solver.method = method;
        constant_field_is_steady(&q);
    }
}

fn constant_field_is_steady(q: &Params) {
    let s1 = simulate_with(&model(q, 9.0), None, Record::Midspan).unwrap();
    let s2 = simulate_with(
        &model(q, 9.0).with_wind_field(Arc::new(Step {
            before: 9.0,
            after: 9.0,
            at_s: 1e9,
        })),
        None,
        Record::Midspan,
    )
    .unwrap();
    assert_eq!(s1.midspan, s2.midspan);
    assert_eq!(s1.stats, s2.stats);
}

/// The wind steps from 9 to 10 m/s at t = 100 s (both galloping speeds). After
/// the step the run must follow a 10 m/s model started at 100 s from the state
/// the stepped run had then (theta measured from theta0(10 m/s) from then on):
/// the midspan displacement sample by sample within 1e-6 of the response's
/// amplitude (DOPRI5 at rtol 1e-10, stepping across the jump on its own).
/// Before the step it is the 9 m/s response.
#[test]
fn a_step_in_the_wind_continues_as_the_new_speed_from_that_state() {
    let p = params(10);
    let opts = SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SolverOptions::default()
    };
    let field = Arc::new(Step {
        before: 9.0,
        after: 10.0,
        at_s: 100.0,
    });
    let stepped = model(&p, 9.0).with_wind_field(field);
    let (m9, m10) = (model(&p, 9.0), model(&p, 10.0));
    let mid = |z: &[f64]| m9.cable().midspan(&z[m9.layout().u()]);
    let times: Vec<f64> = (0..=400).map(|i| i as f64 * 0.5).collect();
    let run = |m: &CableRivuletModel, z0: &[f64], t_end: f64, t_out: &[f64]| {
        let mut z = z0.to_vec();
        let mut states: Vec<Vec<f64>> = Vec::new();
        dopri5(
            &mut m.system(None),
            0.0,
            &mut z,
            t_end,
            t_out,
            &opts,
            |_, zt| states.push(zt.to_vec()),
        )
        .unwrap();
        states
    };
    let all = run(&stepped, &m9.initial_state(), 200.0, &times);
    let before = run(&m9, &m9.initial_state(), 100.0, &times[..=200]);
    let z100 = &all[200];
    let after = run(&m10, z100, 100.0, &times[..=200]);
    let amplitude = all
        .iter()
        .map(|z| (mid(z) - mid(&all[0])).abs())
        .fold(0.0f64, f64::max);
    assert!(amplitude > 0.01, "the response gallops: {amplitude}");
    for (i, z) in before.iter().enumerate() {
        let d = (mid(z) - mid(&all[i])).abs();
        assert!(d <= 1e-6 * amplitude, "t = {}: {d:e}", times[i]);
    }
    let mut worst = 0.0f64;
    for (i, z) in after.iter().enumerate() {
        let d = (mid(z) - mid(&all[200 + i])).abs();
        worst = worst.max(d);
        assert!(
            d <= 1e-6 * amplitude,
            "t = {}: {d:e} of {amplitude}",
            times[200 + i]
        );
    }
    // The step matters: the 9 m/s response carried on differs by far more.
    let carried = run(&m9, z100, 100.0, &times[..=200]);
    let apart = carried
        .iter()
        .zip(&after)
        .map(|(a, b)| (mid(a) - mid(b)).abs())
        .fold(0.0f64, f64::max);
    assert!(apart > 1e3 * worst.max(1e-12), "{apart} vs {worst}");
}
