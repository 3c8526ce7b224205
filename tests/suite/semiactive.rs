//! The semi-active MR damper (issue 19): the model's exact linear limit, its
//! energy bookkeeping, its force scaling, and on the galloping cable the two
//! properties any semi-active device must have whatever its law: it never
//! puts net energy into the cable, and it never gives more force than it can
//! at full current.

use std::f64::consts::PI;

use rwiv::control::{
    self, BoucWen, CommandFilter, MrModel, SWITCH_OFFSET, Stroke, equivalent_linearization,
    force_scale, smooth_step, stroke_test, switch_argument,
};
use rwiv::modal::Complex64;
use rwiv::{
    AeroData, BoucWenParams, CableRivuletModel, ControlCase, DeviceParams, MrModelKind, Params,
    Record, SemiactiveLaw, SemiactiveParams, StudyConfig, simulate,
};

fn filter(p: &BoucWenParams) -> CommandFilter {
    CommandFilter {
        eta: p.eta,
        v_max: p.v_max,
    }
}

/// With `gamma = beta = 0`, `z = A (x - y)` and the model is linear: a
/// dashpot `c1` in series with a spring `K = alpha A + k0` beside a dashpot
/// `c0`, and the spring `k1` beside them. Its force under `X sin(w t)` is
/// `Re(H X e^{i w t})` with `H = k1 + i w c1 (K + i w c0) / (K + i w (c0 + c1))`.
#[test]
fn without_hysteresis_bouc_wen_is_the_exact_linear_damper_and_spring() {
    let mut p = BoucWenParams::SPENCER_1997;
    p.gamma = 0.0;
    p.beta = 0.0;
    p.a = 30.0; // a softer pre-yield spring: a slower, well-resolved transient
    let model = MrModel::BoucWen(BoucWen { p });
    let motion = Stroke {
        amplitude_m: 0.01,
        frequency_hz: 1.0,
        command_v: p.v_max,
    };
    let u = p.v_max;
    let (alpha, c0, c1) = (
        p.alpha_a + p.alpha_b * u,
        p.c0_a + p.c0_b * u,
        p.c1_a + p.c1_b * u,
    );
    let k = alpha * p.a + p.k0;
    let w = 2.0 * PI * motion.frequency_hz;
    let iw = Complex64::new(0.0, w);
    let h = p.k1 + iw * c1 * (k + iw * c0) / (k + iw * (c0 + c1));
    // The transient decays at K / (c0 + c1) ~ 1.9e5 / 3e4 = 6 1/s: after 12
    // cycles it is e^-72.
    let samples = stroke_test(&model, filter(&p), &motion, 12, 400, 10);
    let last = &samples[11 * 400..];
    let peak = h.norm() * motion.amplitude_m;
    for s in last {
        let exact = (h * motion.amplitude_m * Complex64::new(0.0, w * s.t).exp()).im;
        assert!(
            (s.force - exact).abs() < 1e-8 * peak,
            "t = {}: {} against the exact {exact}",
            s.t,
            s.force
        );
    }
    // The equivalent linearisation of a linear damper is the damper itself.
    let eq = equivalent_linearization(&model, filter(&p), &motion);
    assert!((eq.stiffness - h.re).abs() < 1e-5 * h.norm(), "{eq:?} {h}");
    assert!(
        (eq.coefficient - h.im / w).abs() < 1e-5 * h.norm() / w,
        "{eq:?} {h}"
    );
}

/// The energy the damper dissipates over a cycle, integrated with its
/// states, is the area of its force-displacement loop; and the equivalent
/// coefficient dissipates the same energy: `E = pi c_eq w X^2`.
#[test]
fn the_energy_per_cycle_is_the_loop_area() {
    let p = BoucWenParams::SPENCER_1997;
    let model = MrModel::BoucWen(BoucWen { p });
    for command in [0.0, 0.5 * p.v_max, p.v_max] {
        let motion = Stroke {
            amplitude_m: 0.01,
            frequency_hz: 2.5,
            command_v: command,
        };
        let per = 4000;
        let s = stroke_test(&model, filter(&p), &motion, 3, per, 4);
        let cycle = &s[2 * per..];
        let area: f64 = cycle
            .windows(2)
            .map(|w| 0.5 * (w[0].force + w[1].force) * (w[1].x - w[0].x))
            .sum();
        let energy = cycle[per].energy_j - cycle[0].energy_j;
        assert!(area > 0.0);
        assert!(
            (energy - area).abs() < 1e-3 * area,
            "{command} V: integrated {energy} J, loop area {area} J"
        );
        let eq = equivalent_linearization(&model, filter(&p), &motion);
        let w = 2.0 * PI * motion.frequency_hz;
        let from_c = PI * eq.coefficient * w * motion.amplitude_m.powi(2);
        assert!(
            (from_c - eq.energy_per_cycle_j).abs() < 2e-3 * from_c,
            "{command} V: {eq:?}, pi c w X^2 = {from_c}"
        );
    }
}

/// The scale factor makes the peak force at `V_max`, at the reference
/// stroke, the capacity (checked on a run resolved five times finer than the
/// one the factor came from), also on slow cables and at fast strokes; and
/// the scaled damper's force is the laboratory damper's times the factor at
/// every instant.
#[test]
fn the_force_is_scaled_to_the_capacity() {
    for (f1, v_ref) in [(0.5, 0.07), (0.25, 0.07), (0.45, 0.3)] {
        let sp = SemiactiveParams {
            reference_velocity_mps: v_ref,
            ..SemiactiveParams::default()
        };
        let lab = BoucWen { p: sp.bouc_wen };
        let s = force_scale(&lab, &sp, f1).unwrap();
        let motion = Stroke {
            amplitude_m: sp.reference_velocity_mps / (2.0 * PI * f1),
            frequency_hz: f1,
            command_v: sp.bouc_wen.v_max,
        };
        let scaled = MrModel::BoucWen(lab.scaled(s));
        // Resolved five times finer in h x rate than the scale's own run
        // (the rate is 2 (gamma + beta) z_max v_ref = 9.35e4 v_ref 1/s).
        let (per, sub) = (2000, 1 + (5e6 * v_ref / f1) as usize / 2000);
        let a = stroke_test(&scaled, filter(&sp.bouc_wen), &motion, 4, per, sub);
        let peak = a[3 * per..]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.force.abs()));
        assert!(
            (peak - sp.max_force_n).abs() < 1e-4 * sp.max_force_n,
            "f1 = {f1}, v_ref = {v_ref}: {peak}"
        );
        let [a, b] = [lab.scaled(s), lab].map(|m| {
            let sub = 1 + (1e6 * v_ref / f1) as usize / 200;
            stroke_test(
                &MrModel::BoucWen(m),
                filter(&sp.bouc_wen),
                &motion,
                3,
                200,
                sub,
            )
        });
        for (x, y) in a.iter().zip(&b) {
            assert!((x.force - s * y.force).abs() <= 1e-9 * sp.max_force_n);
        }
        // The laboratory damper gives about 1.2 kN at 0.07 m/s (Spencer et
        // al. 1997's Fig. 4 shows 1.0 to 1.5 kN at 2.25 V): a factor of several.
        assert!((2.0..12.0).contains(&s), "scale {s}");
    }
}

fn model(elements: usize, wind: f64, law: SemiactiveLaw, kind: MrModelKind) -> CableRivuletModel {
    let mut p = Params::default();
    p.cable.elements = elements;
    p.simulation.duration_s = 40.0;
    p.semiactive.law = law;
    p.semiactive.model = kind;
    CableRivuletModel::assemble(&p, &AeroData::default(), wind).unwrap()
}

/// At every galloping speed (9 to 11 m/s in steps of 0.5) and with every
/// law: the energy the damper has taken out of the cable is never negative,
/// and its force never exceeds its capacity at the instant's motion. The
/// energy counts from the static state at rest: at t = 0 it is what the
/// start's perturbation stored in the springs, `(k0 + k1) x(0)^2 / 2`
/// (recomputed here from the scaled model and the initial stroke, 1e-12);
/// without it the springs' release makes `int -f x' dt` dip below 0 by some
/// 1e-6 J in the first 0.04 s.
#[test]
fn a_semiactive_damper_never_feeds_the_cable_and_never_exceeds_its_capacity() {
    let mut runs: Vec<(f64, SemiactiveLaw, MrModelKind)> = Vec::new();
    for wind in [9.0, 9.5, 10.0, 10.5, 11.0] {
        runs.extend(SemiactiveLaw::ALL.map(|l| (wind, l, MrModelKind::BoucWen)));
    }
    runs.extend(
        [SemiactiveLaw::PassiveOn, SemiactiveLaw::ClippedViscous]
            .map(|l| (10.0, l, MrModelKind::Bingham)),
    );
    for (wind, law, kind) in runs {
        let m = model(12, wind, law, kind);
        let sim = simulate(&m, ControlCase::Semiactive, Record::Midspan).unwrap();
        let energy = sim.channel("dissipated_energy_j").unwrap();
        let capacity = sim.channel("capacity_n").unwrap();
        let tag = format!("{wind} m/s, {}, {}", law.name(), kind.name());
        // The springs' energy at the start, from the scaled model.
        let sp = &m.params().semiactive;
        let f1 = rwiv::taut_string::taut_string_frequency_hz(&m.cable().string(), 1);
        let position = sp.position_m.unwrap_or(m.params().damper.position_m);
        let point = m.cable().locate(position, false).unwrap();
        let u = m.layout().u();
        let x0 = point.interpolate(&m.initial_state()[u.clone()])
            - point.interpolate(&m.static_state()[u]);
        let stored = match MrModel::of(sp, f1).unwrap() {
            MrModel::BoucWen(b) => 0.5 * (b.p.k0 + b.p.k1) * x0 * x0,
            MrModel::Bingham(_) => 0.0,
        };
        assert!(
            (energy[0] - stored).abs() <= 1e-12 * stored.max(1e-300),
            "{tag}: E(0) = {} J, the springs hold {stored} J",
            energy[0]
        );
        if kind == MrModelKind::BoucWen {
            assert!(stored > 1e-5, "{tag}: {stored} J at a stroke of {x0} m");
        }
        let scale = energy.iter().fold(1.0f64, |m, e| m.max(e.abs()));
        for (i, e) in energy.iter().enumerate() {
            assert!(*e >= -1e-9 * scale, "{tag}: E = {e} J at t = {}", sim.t[i]);
        }
        assert!(energy.last().unwrap() > &0.0, "{tag}");
        for ((f, c), t) in sim.force.iter().zip(capacity).zip(&sim.t) {
            assert!(
                f.abs() <= c * (1.0 + 1e-9),
                "{tag}: |f| = {f} N > {c} N at t = {t}"
            );
        }
    }
}

/// The smoothed clip is Dyke et al.'s switch `H((f_c - f) f)` away from its
/// surfaces (`f = f_c`, `f = 0`): on (>= 99.75 % of V_max) wherever the
/// desired force asks for at least 10 % more than the applied one the same
/// way, however much more (a desired force a hundred or a thousand times the
/// damper's capacity included), and off (<= 0.25 %) wherever Dyke's switch
/// is off. Forces from 1 N to 1 MN, both signs, the default band and floor.
#[test]
fn the_smoothed_clip_is_dykes_switch_away_from_its_surfaces() {
    let sp = Params::default().semiactive;
    let (band, floor) = (sp.switching_band, 0.01 * sp.max_force_n);
    let v = |fc: f64, f: f64| smooth_step(switch_argument(fc, f, floor) / band - SWITCH_OFFSET);
    // Decades in tenths, and each of them times 1.1: the ratio 1.1 itself
    // is on the grid.
    let mags: Vec<f64> = (0..=60)
        .map(|k| 10f64.powf(k as f64 / 10.0))
        .flat_map(|m| [m, 1.1 * m])
        .collect();
    let mut checked = (0, 0);
    for &a in &mags {
        for &b in &mags {
            for (sf, sc) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let (f, fc) = (sf * a, sc * b);
                let dyke_on = (fc - f) * f > 0.0;
                let got = v(fc, f);
                if dyke_on && fc.abs() >= 1.1 * f.abs() && f.abs() >= floor {
                    assert!(got >= 0.9975, "on: f_c = {fc} N, f = {f} N: {got}");
                    checked.0 += 1;
                } else if !dyke_on {
                    assert!(got <= 0.0025, "off: f_c = {fc} N, f = {f} N: {got}");
                    checked.1 += 1;
                }
            }
        }
    }
    assert!(checked.0 > 1000 && checked.1 > 5000, "{checked:?}");
    // The case a band relative to the larger force got wrong: a demand far
    // beyond the capacity, the same way as the damper's force.
    assert!(v(7.0e5, 2.0e3) >= 0.9975 && v(-7.0e5, -2.0e3) >= 0.9975);
}

/// Passive-off and passive-on hold their command; a clipped law switches.
#[test]
fn the_laws_choose_the_command_they_say() {
    let vmax = BoucWenParams::SPENCER_1997.v_max;
    let run = |law| {
        let m = model(20, 9.0, law, MrModelKind::BoucWen);
        simulate(&m, ControlCase::Semiactive, Record::Midspan).unwrap()
    };
    let off = run(SemiactiveLaw::PassiveOff);
    assert!(off.channel("command_v").unwrap().iter().all(|&u| u == 0.0));
    assert!(
        off.channel("electrical_power_w")
            .unwrap()
            .iter()
            .all(|&p| p == 0.0)
    );
    let on = run(SemiactiveLaw::PassiveOn);
    assert!(
        on.channel("command_v")
            .unwrap()
            .iter()
            .all(|&u| (u - vmax).abs() < 1e-12)
    );
    let p = on.summary().mean_power_w.unwrap();
    assert!((p - 50.0).abs() < 1e-9, "{p}");
    for law in [SemiactiveLaw::ClippedOptimal, SemiactiveLaw::ClippedViscous] {
        let sim = run(law);
        let u = sim.channel("command_v").unwrap();
        let (lo, hi) = (0.05 * vmax, 0.95 * vmax);
        assert!(
            u.iter().any(|&x| x < lo) && u.iter().any(|&x| x > hi),
            "{}",
            law.name()
        );
    }
}

/// A damper at full current damps the galloping cable: at 9 m/s the bare
/// cable grows and the MR damper passive-on keeps it far below.
#[test]
fn passive_on_suppresses_the_galloping() {
    let mut m = model(20, 9.0, SemiactiveLaw::PassiveOn, MrModelKind::BoucWen);
    let mut p = m.params().clone();
    p.simulation.duration_s = 200.0;
    m = m.with_params(&p).unwrap();
    let bare = simulate(&m, ControlCase::None, Record::Midspan)
        .unwrap()
        .summary();
    let mr = simulate(&m, ControlCase::Semiactive, Record::Midspan)
        .unwrap()
        .summary();
    assert!(
        mr.steady_midspan_m < 0.5 * bare.steady_midspan_m,
        "{mr:?} {bare:?}"
    );
}

/// Bad parameters are named errors.
#[test]
fn bad_semiactive_input_is_refused_by_name() {
    let check = |toml: &str, field: &str| {
        let e = match StudyConfig::from_toml(toml, "x.toml") {
            Ok(c) => c.params.validate().unwrap_err().to_string(),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(field), "{toml}: {e}");
    };
    check(
        "[semiactive.bouc_wen]\nalpha_a = -1.0\n",
        "semiactive.bouc_wen.alpha_a",
    );
    check(
        "[semiactive.bouc_wen]\nv_max = 0.0\n",
        "semiactive.bouc_wen.v_max",
    );
    check(
        "[semiactive]\nmax_force_n = nan\n",
        "semiactive.max_force_n",
    );
    check("[semiactive]\nlaw = \"clipped\"\n", "law");
    check("[semiactive]\nmodel = \"Bingham\"\n", "model");
    check(
        "[semiactive]\nposition_m = 500.0\n",
        "semiactive.position_m",
    );
    check(
        "[[device]]\nkind = \"mr\"\nlaw = \"on\"\n",
        "semi-active law",
    );
    check(
        "[[device]]\nkind = \"mr\"\ncoefficient = 3.0\n",
        "coefficient",
    );
    // Inside the documented ranges but a hysteresis too fast to scale the
    // force (the scaling run would take minutes): refused at once, by name.
    for (toml, field) in [
        ("[semiactive.bouc_wen]\na = 1e12\n", "semiactive.bouc_wen.a"),
        (
            "[semiactive.bouc_wen]\nn = 10.0\ngamma = 1e9\nbeta = 1e9\n",
            "semiactive.bouc_wen.gamma",
        ),
    ] {
        let c = StudyConfig::from_toml(toml, "x.toml").unwrap();
        c.params.validate().unwrap();
        let m = CableRivuletModel::assemble(&c.params, &AeroData::default(), 9.0).unwrap();
        let e = control::mr_damper(&m, 3.0, SemiactiveLaw::PassiveOn)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field) && e.contains("too fast"), "{toml}: {e}");
    }
}

/// `[[device]] kind = "mr"` runs the same damper as the `semiactive` case.
#[test]
fn an_mr_device_is_the_semiactive_case() {
    let mut p = Params::default();
    p.cable.elements = 12;
    p.simulation.duration_s = 10.0;
    p.semiactive.law = SemiactiveLaw::PassiveOn;
    p.devices = vec![DeviceParams::Mr {
        position_m: None,
        law: None,
    }];
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let a = simulate(&m, ControlCase::Semiactive, Record::Midspan).unwrap();
    let b = simulate(&m, ControlCase::Devices, Record::Midspan).unwrap();
    assert_eq!(a.midspan, b.midspan);
    assert_eq!(a.channels, b.channels);
}

/// At a constant command the linear tools see the equivalent damper at the
/// linearisation stroke: the state matrix of the `semiactive` case is that of
/// a viscous damper of `c_eq` at the same point, less `k_eq b w^T` in the
/// displacement columns of the damper's nodes (an independent rebuild).
#[test]
fn the_linear_tools_see_the_equivalent_damper() {
    use rwiv::stability::case_state_matrix;
    use rwiv::{DamperCoefficient, linearize};
    let mut p = Params::default();
    p.cable.elements = 12;
    p.semiactive.law = SemiactiveLaw::PassiveOn;
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let mr = control::mr_damper(&m, 3.0, SemiactiveLaw::PassiveOn).unwrap();
    let eq = mr.equivalent().unwrap();
    assert!(
        eq.coefficient > 0.0 && eq.energy_per_cycle_j > 0.0,
        "{eq:?}"
    );
    let a_mr = case_state_matrix(&m, ControlCase::Semiactive).unwrap();
    let mut q = p.clone();
    q.damper.coefficient = DamperCoefficient::Value(eq.coefficient);
    let viscous = m.with_params(&q).unwrap();
    let mut expected = case_state_matrix(&viscous, ControlCase::Passive).unwrap();
    let lin = linearize(&m, &[]).unwrap();
    let layout = m.layout();
    for (node, w) in lin.actuator.weights() {
        let j = layout.u().start + node.index();
        for i in 0..expected.nrows() {
            expected[(i, j)] -= eq.stiffness * w * lin.b[i];
        }
    }
    let scale = (0..a_mr.nrows())
        .flat_map(|i| (0..a_mr.ncols()).map(move |j| (i, j)))
        .fold(0.0f64, |s, (i, j)| s.max(expected[(i, j)].abs()));
    for i in 0..a_mr.nrows() {
        for j in 0..a_mr.ncols() {
            let d = (a_mr[(i, j)] - expected[(i, j)]).abs();
            assert!(
                d <= 1e-12 * scale,
                "A[{i}, {j}]: {} against {}",
                a_mr[(i, j)],
                expected[(i, j)]
            );
        }
    }
    // A clipped law has no linear model: the sweep's prediction is empty.
    let clipped = control::mr_damper(&m, 3.0, SemiactiveLaw::ClippedViscous).unwrap();
    assert!(rwiv::Device::linearization(&clipped).is_none());
}

/// The command filter and the energy, from the device's own rates: with the
/// current off and the law on, `u' = eta (V_max - u)`; `E' = -f x'` with the
/// force the device applies; `y'` and `z'` as the model gives them.
#[test]
fn the_filter_and_the_energy_enter_the_rates_as_written() {
    let m = model(12, 9.0, SemiactiveLaw::PassiveOn, MrModelKind::BoucWen);
    let mr = control::mr_damper(&m, 3.0, SemiactiveLaw::PassiveOn).unwrap();
    let layout = m.layout();
    let mut plant = m.static_state();
    // A stroke velocity of 0.05 m/s at the damper's nodes.
    for i in layout.u_dot() {
        plant[i] = 0.05;
    }
    let n_own = rwiv::Device::states(&mr);
    assert_eq!(n_own, 4, "y, z, u, E");
    let own = [0.0, 1e-3, 0.0, 0.0]; // y, z, u = 0, E
    let mut f = [0.0];
    rwiv::Device::forces(&mr, 0.0, &plant, &own, &mut f);
    let mut d = [0.0; 4];
    let mut scratch = vec![0.0; layout.cable_dofs()];
    let accel = vec![0.0; layout.cable_dofs()];
    rwiv::Device::state_derivative(&mr, 0.0, &plant, &own, &accel, &f, &mut d, &mut scratch);
    let p = &m.params().semiactive.bouc_wen;
    assert!(
        (d[2] - p.eta * p.v_max).abs() < 1e-12 * p.eta * p.v_max,
        "{d:?}"
    );
    assert!(
        (d[3] - (-f[0] * 0.05)).abs() < 1e-12 * f[0].abs(),
        "{d:?} {f:?}"
    );
    // The model's own rates at that state: the damper force opposes the
    // stroke, and z grows with it (A (x' - y') > 0 dominates at small z).
    assert!(f[0] < 0.0 && d[1] > 0.0, "{d:?} {f:?}");
}

/// The W-method's operator bordered by the dampers' local Jacobians inverts
/// `I - g J`, with `J` the cable's linear part plus the dampers' exact
/// derivatives (central differences of the right-hand side) in their force
/// and in the rates of `y`, `z` and `u`: a Bingham damper, a Bouc-Wen one
/// and a Bouc-Wen one with the clipped viscous law (whose command depends on
/// the state) in one device set (so that the later ones' states are
/// shifted), at a state away from rest. The energies' rows stay explicit
/// (zero in `J`).
#[test]
fn the_bordered_solve_inverts_i_minus_g_j_with_the_dampers_derivatives() {
    use rwiv::integrate::{LinearlyImplicit, OdeSystem};
    use rwiv::{Device, Devices, linearize};

    let mut p = Params::default();
    p.cable.elements = 12;
    // alpha_r = 0: the rivulet damping is linear, so the plant's J is A.
    p.rivulet.damping_exponent = 0.0;
    let m = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let mut pb = p.clone();
    pb.semiactive.model = MrModelKind::Bingham;
    let mb = CableRivuletModel::assemble(&pb, &AeroData::default(), 9.0).unwrap();
    let bingham = control::mr_damper(&mb, 25.0, SemiactiveLaw::PassiveOn).unwrap();
    let bouc_wen = control::mr_damper(&m, 3.0, SemiactiveLaw::PassiveOn).unwrap();
    // The clipped viscous law's command enters J through its switch, made
    // wide here so that its slope is not zero at this state.
    let mut pv = p.clone();
    pv.semiactive.switching_band = 1.0;
    let mv = CableRivuletModel::assemble(&pv, &AeroData::default(), 9.0).unwrap();
    let clipped = control::mr_damper(&mv, 40.0, SemiactiveLaw::ClippedViscous).unwrap();
    let set = Devices::new(vec![
        Box::new(bingham),
        Box::new(bouc_wen),
        Box::new(clipped),
    ]);
    let layout = m.layout();
    let nz = layout.dim();
    let n_own = set.states();
    assert_eq!(n_own, 10, "Bingham u, E; twice Bouc-Wen y, z, u, E");
    let bw = &p.semiactive.bouc_wen;
    let z_max = (bw.a / (bw.gamma + bw.beta)).powf(1.0 / bw.n);
    let mut z = m.static_state();
    let nu = layout.cable_dofs();
    for (k, i) in layout.u().enumerate() {
        z[i] += 2e-3 * (PI * (k + 1) as f64 / (nu + 1) as f64).sin();
    }
    for (k, i) in layout.u_dot().enumerate() {
        z[i] = 0.04 * (PI * (k + 1) as f64 / (nu + 1) as f64).sin();
    }
    z.extend([0.7 * bw.v_max, 0.0, 4e-4, 0.5 * z_max, 0.6 * bw.v_max, 0.0]);
    z.extend([-2e-4, -0.3 * z_max, 0.4 * bw.v_max, 0.0]);
    let bordered = [nz, nz + 2, nz + 3, nz + 4, nz + 6, nz + 7, nz + 8];

    let lin = linearize(&m, &[]).unwrap();
    let dim = nz + n_own;
    let rhs = |dev: Option<&dyn Device>, y: &[f64]| {
        let mut sys = m.system(dev);
        let mut d = vec![0.0; y.len()];
        sys.rhs(0.0, y, &mut d);
        d
    };
    let mut j = vec![vec![0.0; dim]; dim];
    for c in 0..dim {
        let h = 1e-7 * z[c].abs().max(1e-2);
        let (mut up, mut dn) = (z.clone(), z.clone());
        up[c] += h;
        dn[c] -= h;
        let (fu, fd) = (rhs(Some(&set), &up), rhs(Some(&set), &dn));
        let (bu, bd) = (rhs(None, &up[..nz]), rhs(None, &dn[..nz]));
        // The plant's rows: its linear part, plus the dampers' forces in the
        // cable's states and theirs. (Not in the rivulet's: their coupling
        // to the cable's acceleration, `sin(theta0 + theta) / R`, varies
        // with `theta` and the damper's force is not zero here, but the
        // W-method's `J` takes that coupling at `theta = 0`.)
        let rivulet = layout.theta().contains(&c);
        for r in 0..nz {
            let base = if c < nz { lin.a[(r, c)] } else { 0.0 };
            let force = ((fu[r] - fd[r]) - (bu[r] - bd[r])) / (2.0 * h);
            j[r][c] = base + if rivulet { 0.0 } else { force };
        }
        for &r in &bordered {
            j[r][c] = (fu[r] - fd[r]) / (2.0 * h);
        }
    }
    let mut sys = m.system(Some(&set));
    let r: Vec<f64> = (0..dim)
        .map(|i| ((i * 37) % 11) as f64 / 11.0 - 0.5)
        .collect();
    for g in [1e-5, 1e-3, 0.1] {
        sys.prepare(0.0, &z, g);
        let mut x = r.clone();
        sys.solve(&mut x);
        for i in 0..dim {
            let back = x[i] - g * (0..dim).map(|k| j[i][k] * x[k]).sum::<f64>();
            // Relative to the row's terms: the differences carry ~1e-9 of
            // the largest (the pre-yield spring alpha A, ~1e8 N/m).
            let terms = r[i].abs() + g * (0..dim).map(|k| (j[i][k] * x[k]).abs()).sum::<f64>();
            assert!(
                (back - r[i]).abs() <= 1e-6 * terms,
                "g = {g}: row {i} of {dim}: (I - gJ) x = {back} vs r = {}",
                r[i]
            );
        }
    }
}
