//! The Riccati solver, LQR, sensors, the Kalman observer, the actuator's limits
//! and the fixed-gain schedule: exact answers, independent recomputation and
//! named errors.

use crate::common::same_spectrum;
use rwiv::control::{SIGMA_GRID, design_controller, sigma_robustness, solve_care, wind_robustness};
use rwiv::faer::Mat;
use rwiv::integrate::{OdeSystem, SolverOptions, dopri5};
use rwiv::modal::Complex64;
use rwiv::{
    AeroData, CableRivuletModel, ControlError, DesignMethod, Feedback, LinearDynamics, LinearModel,
    Params, Quantity, Record, RwivError, SensorParams, linearize, linearize_cable_only,
    simulate_with,
};

fn sensor(quantity: Quantity, position_m: f64) -> SensorParams {
    SensorParams {
        quantity,
        position_m,
        noise_std: None,
    }
}

fn params(n: usize) -> Params {
    let mut p = Params::default();
    p.cable.elements = n;
    p
}

fn lqg_params(n: usize) -> Params {
    let mut p = params(n);
    p.control.design = DesignMethod::Lqr;
    p.control.model = LinearModel::Cable;
    p.control.feedback = Feedback::Observer;
    p.control.sensors = vec![
        sensor(Quantity::Velocity, 3.0),
        sensor(Quantity::Displacement, 75.0),
    ];
    p
}

fn model(p: &Params, u: f64) -> CableRivuletModel {
    CableRivuletModel::assemble(p, &AeroData::default(), u).unwrap()
}

fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn double_integrator_lqr_is_exact() {
    // x'' = u, Q = I, R = 1: X = [[sqrt 3, 1], [1, sqrt 3]], K = [1, sqrt 3].
    let s = solve_care(
        m(&[&[0.0, 1.0], &[0.0, 0.0]]).as_ref(),
        m(&[&[0.0], &[1.0]]).as_ref(),
        m(&[&[1.0, 0.0], &[0.0, 1.0]]).as_ref(),
        m(&[&[1.0]]).as_ref(),
        "Q",
        "R",
    )
    .unwrap();
    let r3 = 3f64.sqrt();
    for (i, j, v) in [(0, 0, r3), (0, 1, 1.0), (1, 0, 1.0), (1, 1, r3)] {
        assert!((s.x[(i, j)] - v).abs() < 1e-12, "X = {:?}", s.x);
    }
    assert!(s.relative_residual < 1e-14, "{}", s.relative_residual);
    // Closed-loop poles of s^2 + sqrt3 s + 1: Re = -sqrt(3)/2.
    assert!((s.closed_loop_max_real_part + r3 / 2.0).abs() < 1e-12);
}

#[test]
fn riccati_errors_are_named() {
    let a = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
    let q = m(&[&[1.0, 0.0], &[0.0, 1.0]]);
    // The unstable state is not reachable from the input.
    let b = m(&[&[0.0], &[1.0]]);
    let e = solve_care(
        a.as_ref(),
        b.as_ref(),
        q.as_ref(),
        m(&[&[1.0]]).as_ref(),
        "Q",
        "R",
    )
    .unwrap_err();
    assert!(
        matches!(e, ControlError::NoStabilizingSolution { .. }),
        "{e}"
    );
    let b = m(&[&[1.0], &[1.0]]);
    let e = solve_care(
        a.as_ref(),
        b.as_ref(),
        q.as_ref(),
        m(&[&[-2.0]]).as_ref(),
        "Q",
        "R",
    )
    .unwrap_err();
    assert!(e.to_string().contains("R must be positive definite"), "{e}");
    assert!(e.to_string().contains("-2.0"), "{e}");
    let qa = m(&[&[1.0, 0.5], &[0.0, 1.0]]);
    let e = solve_care(
        a.as_ref(),
        b.as_ref(),
        qa.as_ref(),
        m(&[&[1.0]]).as_ref(),
        "Q",
        "R",
    )
    .unwrap_err();
    assert!(e.to_string().contains("Q is not symmetric"), "{e}");
    let qn = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
    let e = solve_care(
        a.as_ref(),
        b.as_ref(),
        qn.as_ref(),
        m(&[&[1.0]]).as_ref(),
        "Q",
        "R",
    )
    .unwrap_err();
    assert!(e.to_string().contains("positive semi-definite"), "{e}");
}

#[test]
fn lqr_on_the_cable_is_a_stabilizing_riccati_solution() {
    for n in [6, 12] {
        let mut p = params(n);
        p.control.design = DesignMethod::Lqr;
        let d = design_controller(&model(&p, 9.0)).unwrap();
        let l = d.lqr.as_ref().unwrap();
        assert!(
            l.riccati.relative_residual < 1e-8,
            "{}",
            l.riccati.relative_residual
        );
        assert!(l.riccati.closed_loop_max_real_part < 0.0);
        // k = R^-1 b^T X, recomputed.
        let nz = d.gain.len();
        for j in 0..nz {
            let k: f64 = (0..nz)
                .map(|i| d.state_space.b[i] * l.riccati.x[(i, j)])
                .sum::<f64>()
                / l.r;
            assert!(
                (k - d.gain[j]).abs() <= 1e-10 * d.gain.iter().fold(0.0f64, |m, g| m.max(g.abs()))
            );
        }
        // The closed loop on the design model equals eig(A - b k) and is stable.
        let cl = d.closed_loop().unwrap();
        assert!((cl.max_real_part - l.riccati.closed_loop_max_real_part).abs() < 1e-8);
    }
}

#[test]
fn separation_principle_to_1e_8() {
    for p in [lqg_params(10), {
        let mut p = lqg_params(10);
        p.control.model = LinearModel::Full;
        p.control.design = DesignMethod::Modal;
        p.control.sensors.push(sensor(Quantity::Acceleration, 37.5));
        p
    }] {
        let d = design_controller(&model(&p, 9.0)).unwrap();
        let cl = d.closed_loop().unwrap();
        let (reg, obs) = d.separated_poles().unwrap();
        let union: Vec<Complex64> = reg.iter().chain(&obs).copied().collect();
        let ours: Vec<Complex64> = cl
            .eigenvalues
            .iter()
            .map(|z| Complex64::new(z[0], z[1]))
            .collect();
        same_spectrum(&ours, &union, 1e-8);
        let k = d.kalman.as_ref().unwrap();
        assert!(k.riccati.relative_residual < 1e-8);
        assert!(k.riccati.closed_loop_max_real_part < 0.0);
    }
}

#[test]
fn sparse_linear_dynamics_equal_the_dense_state_matrix() {
    let mdl = model(&params(12), 9.0);
    for lin in [
        linearize(&mdl, &[]).unwrap(),
        linearize_cable_only(&mdl).unwrap(),
    ] {
        let op = LinearDynamics::new(&lin);
        let nz = lin.layout.dim();
        let x: Vec<f64> = (0..nz)
            .map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.4)
            .collect();
        let f = 123.0;
        let mut out = vec![0.0; nz];
        let mut scratch = vec![0.0; lin.layout.cable_dofs()];
        op.apply(&x, f, &mut out, &mut scratch);
        for (i, o) in out.iter().enumerate() {
            let dense: f64 = (0..nz).map(|j| lin.a[(i, j)] * x[j]).sum::<f64>() + lin.b[i] * f;
            // Round-off scale of the row: the sum of the magnitudes of its terms.
            let scale: f64 =
                (0..nz).map(|j| (lin.a[(i, j)] * x[j]).abs()).sum::<f64>() + (lin.b[i] * f).abs();
            assert!(
                (o - dense).abs() <= 1e-12 * scale.max(1e-300),
                "row {i}: {o} vs {dense} (scale {scale:e})"
            );
        }
    }
}

/// The linear plant and its observer, no feedback: `[e, e_hat]`.
struct LinearWithObserver {
    a: Mat<f64>,
    lc: Mat<f64>,
    nz: usize,
}

impl OdeSystem for LinearWithObserver {
    fn dim(&self) -> usize {
        2 * self.nz
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.nz;
        for i in 0..n {
            let mut de = 0.0;
            let mut dh = 0.0;
            for j in 0..n {
                de += self.a[(i, j)] * y[j];
                dh += self.a[(i, j)] * y[n + j] + self.lc[(i, j)] * (y[j] - y[n + j]);
            }
            dy[i] = de;
            dy[n + i] = dh;
        }
    }
}

#[test]
fn the_estimate_converges_at_the_rate_of_the_observer_poles() {
    let p = lqg_params(6);
    let d = design_controller(&model(&p, 9.0)).unwrap();
    let k = d.kalman.as_ref().unwrap();
    let a = d.state_space.a.clone();
    let lc = &k.gain * &k.output.c;
    let nz = a.nrows();
    let (_, obs) = d.separated_poles().unwrap();
    let rate = obs.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(rate < 0.0);
    let mut sys = LinearWithObserver { a, lc, nz };
    let mut y = vec![0.0; 2 * nz];
    for (i, v) in y.iter_mut().take(nz).enumerate() {
        *v = 1e-3 * (1.0 + (i % 3) as f64);
    }
    let times: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.01).collect();
    let mut err = Vec::new();
    let opts = SolverOptions {
        rtol: 1e-10,
        atol: 1e-14,
        ..SolverOptions::default()
    };
    dopri5(&mut sys, 0.0, &mut y, 40.0, &times, &opts, |t, yt| {
        let e: f64 = (0..nz)
            .map(|i| (yt[i] - yt[nz + i]).powi(2))
            .sum::<f64>()
            .sqrt();
        err.push((t, e));
    })
    .unwrap();
    let envelope = |t0: f64, t1: f64| {
        err.iter()
            .filter(|(t, _)| (t0..=t1).contains(t))
            .map(|(_, e)| *e)
            .fold(0.0f64, f64::max)
    };
    let measured = (envelope(35.0, 40.0) / envelope(20.0, 25.0)).ln() / 15.0;
    assert!(
        (measured - rate).abs() < 0.15 * rate.abs(),
        "error decays at {measured:.4} 1/s, slowest observer pole {rate:.4} 1/s"
    );
}

#[test]
fn saturation_is_never_exceeded_and_the_lag_delays_the_force() {
    let mut p = params(10);
    p.simulation.duration_s = 20.0;
    p.control.design = DesignMethod::Lqr;
    p.control.model = LinearModel::Cable;
    p.control.actuator.force_limit_n = Some(2000.0);
    let mdl = model(&p, 9.0);
    let d = design_controller(&mdl).unwrap();
    let sim = simulate_with(&mdl, Some(&d.controller), Record::Midspan).unwrap();
    let s = sim.summary();
    assert!(sim.force.iter().all(|f| f.abs() <= 2000.0 + 1e-9));
    assert!(s.peak_demand_n > 2000.0, "{}", s.peak_demand_n);
    assert!(s.saturated_fraction > 0.0 && s.saturated_fraction < 1.0);
    let n_sat = sim.demand.iter().filter(|d| d.abs() > 2000.0).count();
    assert!((s.saturated_fraction - n_sat as f64 / sim.demand.len() as f64).abs() < 1e-15);
    // With a lag: still within the limit, and the force trails the demand.
    p.control.actuator.time_constant_s = Some(0.05);
    let mdl = model(&p, 9.0);
    let d = design_controller(&mdl).unwrap();
    let sim = simulate_with(&mdl, Some(&d.controller), Record::Midspan).unwrap();
    assert!(sim.force.iter().all(|f| f.abs() <= 2000.0 + 1e-9));
    assert_eq!(sim.force[0], 0.0);
    assert!(sim.demand[0].abs() > 0.0);
}

#[test]
fn a_given_gain_runs_exactly_like_the_design_that_made_it() {
    let mut p = params(10);
    p.simulation.duration_s = 10.0;
    p.control.design = DesignMethod::Lqr;
    let mdl = model(&p, 9.0);
    let d = design_controller(&mdl).unwrap();
    let a = simulate_with(&mdl, Some(&d.controller), Record::Midspan).unwrap();
    p.control.design = DesignMethod::Given;
    p.control.gain = Some(d.gain.clone());
    let mdl = model(&p, 9.0);
    let g = design_controller(&mdl).unwrap();
    let b = simulate_with(&mdl, Some(&g.controller), Record::Midspan).unwrap();
    assert_eq!(a.midspan, b.midspan);
    assert_eq!(a.force, b.force);
    assert!(g.closed_loop().unwrap().max_real_part < 0.0);
}

#[test]
fn a_fixed_gain_is_the_design_at_the_design_wind_speed() {
    let mut p = params(10);
    p.control.design = DesignMethod::Lqr;
    p.control.schedule.design_wind_speed_mps = Some(9.0);
    let at11 = model(&p, 11.0);
    let fixed = design_controller(&at11).unwrap();
    assert_eq!(fixed.design_wind_speed, 9.0);
    let own = design_controller(&model(&p, 9.0)).unwrap();
    assert_eq!(fixed.gain, own.gain);
    // Its closed loop at 11 m/s: the fixed gain on the 11 m/s plant.
    let rows = wind_robustness(&model(&p, 9.0), &own, &[9.0, 11.0]).unwrap();
    let direct = fixed
        .closed_loop_on(&linearize(&at11, &[]).unwrap())
        .unwrap()
        .max_real_part;
    assert!((rows[1].max_real_part - direct).abs() < 1e-10);
    assert!((rows[0].max_real_part - own.closed_loop().unwrap().max_real_part).abs() < 1e-10);
    assert!(
        fixed
            .controller
            .description
            .contains("fixed gain designed at 9 m/s")
    );
}

#[test]
fn sigma_robustness_recomputes_the_design_point() {
    let p = lqg_params(8);
    let mdl = model(&p, 9.0);
    let mut full = p.clone();
    full.control.model = LinearModel::Full;
    let d = design_controller(&model(&full, 9.0)).unwrap();
    let rows = sigma_robustness(&mdl, &d, &SIGMA_GRID).unwrap();
    assert_eq!(rows.len(), SIGMA_GRID.len());
    // At the design sigma (0.01) the plant is the design model.
    let at = rows.iter().find(|r| r.at == 0.01).unwrap();
    assert!((at.max_real_part - d.closed_loop().unwrap().max_real_part).abs() < 1e-9);
}

fn design_err(p: &Params, u: f64) -> String {
    match CableRivuletModel::assemble(p, &AeroData::default(), u) {
        Err(e) => e.to_string(),
        Ok(m) => design_controller(&m).map(|_| ()).unwrap_err().to_string(),
    }
}

#[test]
fn bad_controller_input_is_named() {
    let mut p = lqg_params(10);
    p.control.sensors[0].position_m = 150.0;
    assert!(
        design_err(&p, 9.0).contains("control.sensor[1].position_m"),
        "{}",
        design_err(&p, 9.0)
    );
    p.control.sensors[0].position_m = -1.0;
    assert!(design_err(&p, 9.0).contains("control.sensor[1].position_m"));
    let mut p = lqg_params(10);
    p.control.sensors.clear();
    assert!(design_err(&p, 9.0).contains("needs at least one sensor"));
    let mut p = lqg_params(10);
    p.control.sensors[1].noise_std = Some(0.0);
    assert!(design_err(&p, 9.0).contains("control.sensor[2].noise_std"));
    let mut p = lqg_params(10);
    p.control.lqr.force_weight = -1.0;
    assert!(design_err(&p, 9.0).contains("control.lqr.force_weight"));
    let mut p = lqg_params(10);
    p.control.observer.process_noise = f64::NAN;
    assert!(design_err(&p, 9.0).contains("control.observer.process_noise"));
    let mut p = params(10);
    p.control.design = DesignMethod::Given;
    assert!(design_err(&p, 9.0).contains("needs a gain row"));
    p.control.gain = Some(vec![1.0; 5]);
    let e = design_err(&p, 9.0);
    assert!(
        e.contains("control.gain") && e.contains("4N - 2 = 38"),
        "{e}"
    );
    let mut g = vec![0.0; 38];
    g[7] = f64::NAN;
    p.control.gain = Some(g);
    assert!(design_err(&p, 9.0).contains("entry 8 must be finite"));
    let mut p = lqg_params(10);
    p.control.sensors.push(p.control.sensors[0].clone());
    assert!(design_err(&p, 9.0).contains("repeats an earlier sensor"));
    let mut p = params(10);
    p.control.actuator.time_constant_s = Some(1e-300);
    assert!(design_err(&p, 9.0).contains("control.actuator_time_constant_s"));
    let mut p = params(10);
    p.control.schedule.schedule = Some(rwiv::Schedule::Fixed);
    assert!(design_err(&p, 9.0).contains("control.schedule"));
    p.control.schedule.schedule = Some(rwiv::Schedule::PerWindSpeed);
    p.control.schedule.design_wind_speed_mps = Some(9.0);
    assert!(design_err(&p, 9.0).contains("contradicts control.design_wind_speed_mps = 9"));
}

#[test]
fn an_unseen_or_unreachable_unstable_mode_is_named() {
    // At 9 m/s cable mode 2 is unstable (full model); a displacement sensor at
    // midspan sits on its node. (The actuator at 15 m, a node of the uniform
    // N = 10 mesh: the mesh stays symmetric, so FE mode 2 has its node exactly
    // at midspan; a port at 3 m would grade the mesh and move it off.)
    let mut p = lqg_params(10);
    p.damper.position_m = 15.0;
    p.control.model = LinearModel::Full;
    p.control.sensors = vec![sensor(Quantity::Displacement, 75.0)];
    let e = design_err(&p, 9.0);
    assert!(
        e.contains("cannot see the unstable mode") && e.contains("cable mode 2"),
        "{e}"
    );
    // An actuator at midspan cannot move mode 2 (the damper, unused, at a
    // node too, for the same symmetric mesh).
    let mut p = params(10);
    p.damper.position_m = 15.0;
    p.control.design = DesignMethod::Lqr;
    p.control.actuator.position_m = Some(75.0);
    let e = design_err(&p, 9.0);
    assert!(
        e.contains("cannot move the unstable mode") && e.contains("cable mode 2"),
        "{e}"
    );
    let _: Option<RwivError> = None;
}
