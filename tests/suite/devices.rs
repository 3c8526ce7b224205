//! Devices on the cable: a set of one device is that device, to the bit; two
//! viscous dampers (one near each support) give about twice one damper's
//! mode-1 damping and agree with the exact taut string with two dampers; the
//! implicit solve with several dashpots and several feedback rows (Woodbury)
//! inverts `I - g A` of the dense closed loop; `[[device]]` configs parse and
//! their errors name the device.

use crate::common::{UnitForce, check_inverse};
use rwiv::control::{self, Devices, PassiveDamper, StateFeedback, case_dashpots};
use rwiv::faer::Mat;
use rwiv::integrate::OdeSystem;
use rwiv::linearize::cable_state_matrix;
use rwiv::modal::Complex64;
use rwiv::stability::case_state_matrix;
use rwiv::taut_string::string_with_dampers;
use rwiv::{
    AeroData, CableRivuletModel, ControlCase, DamperCoefficient, Device, DeviceParams, OptimalTag,
    Params, Record, StringDamper, StudyConfig, linearize, simulate_with,
};

fn two_dampers(p: &mut Params) {
    let optimal = DamperCoefficient::Named(OptimalTag::Optimal);
    let l = p.cable.length;
    p.devices = vec![
        DeviceParams::Viscous {
            position_m: 3.0,
            coefficient: optimal,
            target_mode: 1,
        },
        DeviceParams::Viscous {
            position_m: l - 3.0,
            coefficient: optimal,
            target_mode: 1,
        },
    ];
}

/// The mode-1 eigenvalue (smallest positive imaginary part) of `a`.
fn mode_1(a: &Mat<f64>) -> Complex64 {
    let ev = a.eigenvalues().unwrap();
    ev.into_iter()
        .filter(|l| l.im > 1e-6)
        .min_by(|x, y| x.im.total_cmp(&y.im))
        .unwrap()
}

fn zeta(l: Complex64) -> f64 {
    -l.re / l.norm()
}

#[test]
fn a_set_of_one_device_is_that_device_to_the_bit() {
    let mut p = Params::default();
    p.simulation.duration_s = 20.0;
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let damper = PassiveDamper::design(&model).unwrap();
    let active = control::design_controller(&model).unwrap().controller;
    let alone: [&dyn Device; 2] = [&damper, &active];
    let sets = [
        Devices::new(vec![Box::new(damper.clone())]),
        Devices::new(vec![Box::new(active.clone())]),
    ];
    for (one, set) in alone.iter().zip(&sets) {
        let a = simulate_with(&model, Some(*one), Record::Midspan).unwrap();
        let b = simulate_with(&model, Some(set), Record::Midspan).unwrap();
        assert_eq!(a.midspan, b.midspan, "{}", one.describe());
        assert_eq!(a.force, b.force);
        assert_eq!(a.stats, b.stats);
        assert_eq!(a.method, b.method);
        assert!(b.more_forces.is_empty());
    }
}

#[test]
fn two_dampers_double_mode_1_damping_as_the_exact_string_says() {
    // The cable alone (no wind, no structural damping): the classic
    // damped-string eigenproblem, N = 50, dampers at 3 m and L - 3 m (nodes).
    let mut p = Params::default();
    p.cable.damping_ratio = 0.0;
    two_dampers(&mut p);
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 0.0).unwrap();
    let string = model.cable().string();
    let one = case_dashpots(&model, ControlCase::Passive).unwrap();
    let two = case_dashpots(&model, ControlCase::Devices).unwrap();
    assert_eq!(two.len(), 2);
    // Each at Krenk's optimum for its own support: the same coefficient.
    assert_eq!(two[0].coefficient, one[0].coefficient);
    assert!((two[1].coefficient - one[0].coefficient).abs() < 1e-9 * one[0].coefficient);
    let fe_one = zeta(mode_1(&cable_state_matrix(&model, &one)));
    let fe_two = zeta(mode_1(&cable_state_matrix(&model, &two)));
    let exact = |d: &[rwiv::Dashpot]| {
        let dampers: Vec<StringDamper> = d
            .iter()
            .map(|d| StringDamper {
                position_m: d.point.distance_m,
                coefficient: d.coefficient,
            })
            .collect();
        string_with_dampers(&string, 1, &dampers).unwrap().0
    };
    let (ex_one, ex_two) = (exact(&one), exact(&two));
    println!(
        "mode-1 zeta: one damper FE {fe_one:.6} exact {ex_one:.6}; two FE {fe_two:.6} exact {ex_two:.6}; ratio FE {:.4} exact {:.4}",
        fe_two / fe_one,
        ex_two / ex_one
    );
    // The FE model (a node at each damper) against the exact string.
    assert!((fe_one / ex_one - 1.0).abs() < 2e-3, "{fe_one} vs {ex_one}");
    assert!((fe_two / ex_two - 1.0).abs() < 2e-3, "{fe_two} vs {ex_two}");
    // About twice: each damper at its optimum gives about a / 2L = 1 %.
    let ratio = ex_two / ex_one;
    assert!((1.95..2.1).contains(&ratio), "{ratio}");
    assert!((fe_two / fe_one / ratio - 1.0).abs() < 2e-3);
}

#[test]
fn the_devices_case_at_still_air_has_the_two_dampers_damping() {
    // The whole linear model at U0 = 0 (rivulet included, default structural
    // damping): the devices' mode-1 damping against the single damper's.
    let mut p = Params::default();
    two_dampers(&mut p);
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 0.0).unwrap();
    let cable_mode_1 = |case| {
        let a = case_state_matrix(&model, case).unwrap();
        let mut dec = rwiv::modal::decompose(a.as_ref()).unwrap();
        dec.layout = Some(model.layout());
        dec.mesh = Some(model.cable().mesh.clone());
        let modes = rwiv::modal::classify(&dec).unwrap();
        rwiv::modal::find_cable_mode(&modes, 1)
            .unwrap()
            .damping_ratio
    };
    let z0 = cable_mode_1(ControlCase::None);
    let z1 = cable_mode_1(ControlCase::Passive);
    let z2 = cable_mode_1(ControlCase::Devices);
    let (added_1, added_2) = (z1 - z0, z2 - z0);
    println!(
        "U0 = 0, full model: bare {z0:.6}, one damper {z1:.6} (+{added_1:.6}), two {z2:.6} (+{added_2:.6}), added ratio {:.4}",
        added_2 / added_1
    );
    // What the dampers add is the exact string's figure (0.010211 and
    // 0.020852, the test above) to 1 %: structural damping and the rivulet in
    // still air barely change it.
    assert!((added_1 / 0.010211 - 1.0).abs() < 0.01, "{added_1}");
    assert!((added_2 / 0.020852 - 1.0).abs() < 0.01, "{added_2}");
    assert!((1.95..2.1).contains(&(added_2 / added_1)), "{z1} {z2}");
}

#[test]
fn the_implicit_solve_takes_several_dashpots_and_feedback_rows() {
    let mut p = Params::default();
    p.cable.elements = 10;
    p.rivulet.damping_exponent = 0.0;
    two_dampers(&mut p);
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    // Two dashpots: A with both in C.
    let set = control::build_devices(&model).unwrap();
    let dashpots = case_dashpots(&model, ControlCase::Devices).unwrap();
    let a = linearize(&model, &dashpots).unwrap().a;
    for g in [1e-4, 1e-2, 0.3] {
        check_inverse(&model, Some(&set), &a, g);
    }
    // Two feedback rows, at a node (39 m) and inside an element (100 m):
    // A - b1 k1 - b2 k2, by Woodbury in the W-solve. Each b_j is the RHS's
    // response to a unit force at its point (the RHS is affine in the force).
    let nz = model.layout().dim();
    let mut rows = Vec::new();
    let mut closed = linearize(&model, &[]).unwrap().a;
    let z = model.static_state();
    let rhs = |d: Option<&dyn Device>| {
        let mut dz = vec![0.0; nz];
        model.system(d).rhs(0.0, &z, &mut dz);
        dz
    };
    let free = rhs(None);
    for (j, x) in [39.0, 100.0].into_iter().enumerate() {
        let point = model.cable().locate(x, false).unwrap();
        let b: Vec<f64> = rhs(Some(&UnitForce(point)))
            .iter()
            .zip(&free)
            .map(|(f, g)| f - g)
            .collect();
        let gain: Vec<f64> = (0..nz)
            .map(|i| 1e3 * (((i * (7 + j)) % 13) as f64 / 13.0 - 0.4))
            .collect();
        for r in 0..nz {
            for c in 0..nz {
                closed[(r, c)] -= b[r] * gain[c];
            }
        }
        rows.push(StateFeedback {
            gain,
            static_state: z.clone(),
            actuator: point,
            layout: model.layout(),
            controlled: Vec::new(),
        });
    }
    let set = Devices::new(
        rows.into_iter()
            .map(|r| Box::new(r) as Box<dyn Device>)
            .collect(),
    );
    assert_eq!(set.linear_part().feedback.len(), 2);
    for g in [1e-4, 1e-2, 0.3] {
        check_inverse(&model, Some(&set), &closed, g);
    }
}

#[test]
fn device_configs_parse_and_their_errors_name_the_device() {
    let text = "[[device]]\nkind = \"viscous\"\nposition_m = 3.0\n\n[[device]]\nkind = \"viscous\"\nposition_m = 147.0\ncoefficient = 5e4\n\n[[device]]\nkind = \"active\"\n";
    let cfg = StudyConfig::from_toml(text, "d.toml").unwrap();
    let d = &cfg.params.devices;
    assert_eq!(d.len(), 3);
    assert_eq!(
        d[1],
        DeviceParams::Viscous {
            position_m: 147.0,
            coefficient: DamperCoefficient::Value(5e4),
            target_mode: 1
        }
    );
    assert_eq!(d[2], DeviceParams::Active);
    cfg.params.validate().unwrap();
    // The TOML round trip keeps them.
    let back = Params::from_toml(&cfg.params.to_toml(), "back").unwrap();
    assert_eq!(back.devices, cfg.params.devices);
    // Errors: a position off the cable, two actives, an unknown field.
    let bad = text.replace("147.0", "151.0");
    let e = Params::from_toml(&bad, "d.toml").unwrap_err().to_string();
    assert!(
        e.contains("device[2].position_m") && e.contains("151"),
        "{e}"
    );
    let e = Params::from_toml(
        &format!("{text}\n[[device]]\nkind = \"active\"\n"),
        "d.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("device[4].kind"), "{e}");
    let e = StudyConfig::from_toml("[[device]]\nkind = \"viscous\"\nposition = 3.0\n", "d.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("position") && e.contains("line"), "{e}");
    let e = StudyConfig::from_toml("[[device]]\nkind = \"magnetic\"\n", "d.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("magnetic"), "{e}");
    // A field the kind does not take is refused, not ignored.
    let e = StudyConfig::from_toml(
        "[[device]]\nkind = \"active\"\nposition_m = 5.0\n",
        "d.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("active device takes no position_m"), "{e}");
    let e = StudyConfig::from_toml(
        "[[device]]\nkind = \"viscous\"\nposition_m = 3.0\ncoefficient = \"big\"\n",
        "d.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("a device's coefficient must be a number") && e.contains("line"),
        "{e}"
    );
    let e = StudyConfig::from_toml("[[device]]\nkind = \"viscous\"\n", "d.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs position_m"), "{e}");
    // The devices case without devices.
    let model = CableRivuletModel::assemble(&Params::default(), &AeroData::default(), 9.0).unwrap();
    let e = control::build(&model, ControlCase::Devices)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("[[device]]"), "{e}");
    // The mesh puts a node at a device off the uniform mesh's nodes.
    let mut p = Params::default();
    p.cable.elements = 20;
    p.devices = vec![DeviceParams::Viscous {
        position_m: 140.0,
        coefficient: DamperCoefficient::Value(1e5),
        target_mode: 1,
    }];
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let set = control::build_devices(&model).unwrap();
    assert_eq!(set.ports()[0].weights().count(), 1);
    assert!((set.ports()[0].distance_m - 140.0).abs() < 1e-9);
}
