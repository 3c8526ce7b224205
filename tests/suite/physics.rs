//! Physics of the assembled model: energy conservation in vacuo, structural damping
//! and Krenk's optimal damper from free decay, and the RWIV behaviour of the shipped
//! data (decay at 7 and 13 m/s, a ~1 m limit cycle at 9 and 10 m/s, reduced by the
//! passive damper).

use rwiv::exact::{damping_from_free_decay, string_with_damper, taut_string_frequency_hz};
use rwiv::{
    AeroData, CableRivuletModel, ControlCase, Params, PassiveDamper, Record, dopri5, simulate,
    sweep,
};

/// The cable in still air (rho = 0): no aerodynamic load, rivulet decoupled.
fn in_vacuo() -> Params {
    let mut p = Params::default();
    p.wind.air_density = 0.0;
    p
}

#[test]
fn undamped_cable_conserves_energy_to_the_tolerance() {
    let mut errors = Vec::new();
    for rtol in [1e-6, 1e-9] {
        let mut p = in_vacuo();
        p.cable.damping_ratio = 0.0;
        p.solver.rtol = rtol;
        p.solver.atol = rtol * 1e-3;
        let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
        // A plucked cable (triangle, 0.3 m at L/3): every mode takes part.
        let mut z = vec![0.0; model.layout().dim()];
        let c = model.cable();
        for (k, zk) in z.iter_mut().take(model.layout().cable_dofs()).enumerate() {
            let x = c.node_position(rwiv::FreeNode::from_index(k)) / c.length;
            *zk = 0.3
                * if x < 1.0 / 3.0 {
                    3.0 * x
                } else {
                    1.5 * (1.0 - x)
                };
        }
        let e0 = model.cable_energy(&z);
        let mut system = model.system(None);
        let mut worst: f64 = 0.0;
        let times: Vec<f64> = (0..=60).map(f64::from).collect();
        dopri5(
            &mut system,
            0.0,
            &mut z,
            60.0,
            &times,
            &model.solver_options(),
            |_, zt| {
                worst = worst.max((model.cable_energy(zt) - e0).abs() / e0);
            },
        )
        .unwrap();
        // 30 fundamental periods (and ~1600 of the highest FE mode): the energy
        // error is a small multiple of rtol (measured: 14 rtol and 7 rtol).
        assert!(
            worst < 30.0 * rtol,
            "rtol {rtol}: relative energy error {worst:e}"
        );
        errors.push(worst);
    }
    // ... and falls with the tolerance (1000x tighter: measured 1800x smaller).
    assert!(errors[1] < errors[0] / 500.0, "{errors:?}");
}

#[test]
fn free_decay_of_mode_1_gives_the_structural_damping() {
    let mut p = in_vacuo();
    p.simulation.duration_s = 100.0;
    p.simulation.output_interval_s = 0.01;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let sim = simulate(&model, ControlCase::None, Record::Midspan).unwrap();
    let (zeta, period) = damping_from_free_decay(&sim.t, &sim.midspan).unwrap();
    assert!((zeta / 0.005 - 1.0).abs() < 0.02, "zeta = {zeta}");
    let f1 = taut_string_frequency_hz(&model.cable().string(), 1);
    assert!(
        (1.0 / period / f1 - 1.0).abs() < 1e-3,
        "f = {} Hz",
        1.0 / period
    );
}

#[test]
fn krenk_optimal_damper_gives_the_optimal_mode_1_damping() {
    let mut p = in_vacuo();
    p.cable.damping_ratio = 0.0;
    p.simulation.duration_s = 60.0;
    p.simulation.output_interval_s = 0.01;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let damper = PassiveDamper::design(&model).unwrap();
    assert_eq!(damper.dashpot.point.node.index(), 0);
    assert!((damper.dashpot.point.distance_m - 3.0).abs() < 1e-12);
    let sim = simulate(&model, ControlCase::Passive, Record::Midspan).unwrap();
    // Skip the first second, where the higher modes excited by the damper die out.
    let start = sim.t.partition_point(|&t| t < 1.0);
    let (zeta, _) = damping_from_free_decay(&sim.t[start..], &sim.midspan[start..]).unwrap();
    assert!((zeta / 0.0102 - 1.0).abs() < 0.05, "zeta = {zeta}");
    // And against the exact damped taut string at the same coefficient.
    let (exact, _) =
        string_with_damper(&model.cable().string(), 1, 3.0, damper.coefficient()).unwrap();
    assert!(
        (zeta / exact - 1.0).abs() < 0.005,
        "zeta = {zeta}, exact string {exact}"
    );
}

#[test]
fn shipped_data_gives_rwiv_at_9_to_10_m_s_only() {
    let p = Params::default();
    let speeds = [7.0, 9.0, 10.0, 13.0];
    let points = sweep(
        &p,
        &AeroData::default(),
        &speeds,
        &[ControlCase::None, ControlCase::Passive],
        &|_| {},
    )
    .unwrap();
    let get = |u: f64, c: ControlCase| {
        points
            .iter()
            .find(|x| x.wind_speed == u && x.case == c)
            .unwrap()
            .result
            .clone()
            .unwrap()
    };
    for u in [7.0, 13.0] {
        let r = get(u, ControlCase::None);
        assert!(
            r.peak_midspan_m <= 0.005 * 1.001,
            "{u} m/s: peak {}",
            r.peak_midspan_m
        );
        assert!(
            r.steady_midspan_m < 0.1 * 0.005,
            "{u} m/s decays: steady {}",
            r.steady_midspan_m
        );
    }
    for u in [9.0, 10.0] {
        let none = get(u, ControlCase::None);
        let passive = get(u, ControlCase::Passive);
        assert!(
            none.steady_midspan_m > 0.5 && none.steady_midspan_m < 2.0,
            "{u} m/s: limit cycle {} m",
            none.steady_midspan_m
        );
        assert!(
            passive.steady_midspan_m < 0.8 * none.steady_midspan_m,
            "{u} m/s: passive {} vs none {}",
            passive.steady_midspan_m,
            none.steady_midspan_m
        );
        assert!(passive.peak_force_n > 0.0);
    }
    // 9 m/s is the worst.
    assert!(
        get(9.0, ControlCase::None).steady_midspan_m
            > get(10.0, ControlCase::None).steady_midspan_m
    );
}

#[test]
fn the_limit_cycle_is_stationary() {
    let mut p = Params::default();
    p.simulation.duration_s = 900.0;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let sim = simulate(&model, ControlCase::None, Record::Midspan).unwrap();
    let window = |a: f64, b: f64| {
        let (i, j) = (
            sim.t.partition_point(|&t| t < a),
            sim.t.partition_point(|&t| t < b),
        );
        sim.midspan[i..j].iter().fold(0.0f64, |m, x| m.max(x.abs()))
    };
    let (early, late) = (window(600.0, 750.0), window(750.0, 900.0));
    assert!(
        (late / early - 1.0).abs() < 0.05,
        "amplitude {early} m then {late} m"
    );
    assert!(late > 0.8 && late < 1.5, "limit cycle {late} m");
}

#[test]
fn a_damper_near_the_upper_support_is_tuned_and_damps_as_its_mirror() {
    let mut p = in_vacuo();
    p.cable.damping_ratio = 0.0;
    p.simulation.duration_s = 60.0;
    p.simulation.output_interval_s = 0.01;
    let decay = |position: f64| {
        let mut q = p.clone();
        q.damper.position_m = position;
        let model = CableRivuletModel::assemble(&q, &AeroData::default(), 9.0).unwrap();
        let c = PassiveDamper::design(&model).unwrap().coefficient();
        let sim = simulate(&model, ControlCase::Passive, Record::Midspan).unwrap();
        let start = sim.t.partition_point(|&t| t < 1.0);
        let (zeta, _) = damping_from_free_decay(&sim.t[start..], &sim.midspan[start..]).unwrap();
        (c, zeta)
    };
    let (c_low, zeta_low) = decay(3.0);
    let (c_up, zeta_up) = decay(147.0);
    // Krenk's optimum at the distance to the nearer support: 3 m both times.
    assert!((c_up / c_low - 1.0).abs() < 1e-12, "{c_low} vs {c_up}");
    // The string is symmetric: the same damping, to the integrator's tolerance.
    assert!(
        (zeta_up / zeta_low - 1.0).abs() < 1e-3,
        "{zeta_low} vs {zeta_up}"
    );
    assert!((zeta_low / 0.0102 - 1.0).abs() < 0.05, "{zeta_low}");
}
